import json
import os
import stat
from pathlib import Path

import numpy as np
import pytest

from selfmotion.io import (
    FIGURE_SUFFIXES,
    OutputError,
    check_output_paths,
    dumps_json,
    remove_stale_parts,
    save_figure,
    write_bytes,
    write_csv,
    write_json,
    write_text,
)


def test_writes_are_whole_or_nothing(tmp_path, monkeypatch):
    target = tmp_path / "out.txt"
    write_text(target, "first")

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(OutputError, match="cannot write"):
        write_text(target, "second")
    assert target.read_text() == "first"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]  # no temporary left behind


def test_files_get_the_usual_permissions(tmp_path):
    path = write_bytes(tmp_path / "a.bin", b"x")
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~mask


def test_unwritable_folder_is_a_clear_error():
    with pytest.raises(OutputError, match="choose a writable path"):
        write_text("/proc/selfmotion-no/x.txt", "x")


def test_json_is_strict_and_numpy_aware(tmp_path):
    data = {"a": np.array([1.0, np.nan, np.inf]), "b": np.float64(2.5), "c": np.bool_(True), "d": (1, 2)}
    text = dumps_json(data)
    assert json.loads(text) == {"a": [1.0, None, None], "b": 2.5, "c": True, "d": [1, 2]}
    write_json(tmp_path / "x.json", data)
    assert json.loads((tmp_path / "x.json").read_text())["b"] == 2.5


def test_csv_keeps_full_precision(tmp_path):
    value = 0.1 + 0.2
    write_csv(tmp_path / "t.csv", ["x"], [[value]])
    assert float((tmp_path / "t.csv").read_text().splitlines()[1]) == value


# -- no folder created, paths checked before computing ---------------------------------------


def test_no_parent_folder_is_created(tmp_path):
    target = tmp_path / "missing" / "deeper" / "x.csv"
    with pytest.raises(OutputError, match="does not exist"):
        write_csv(target, ["x"], [[1.0]])
    assert not (tmp_path / "missing").exists()


@pytest.mark.parametrize("outputs, message", [
    ([("--csv", "", (".csv",))], "--csv is empty"),
    ([("--out", "", None)], "--out is empty"),
    ([("--plot", "x.bmp", FIGURE_SUFFIXES)], r"--plot x.bmp has suffix '.bmp': give a file ending in .pdf, .png, .svg"),
    ([("--csv", "table", (".csv",))], "has no suffix"),
    ([("--csv", "/nonexistent/dir/x.csv", (".csv",))], "the folder /nonexistent/dir does not exist"),
    ([("--out", "/nonexistent/dir/out", None)], "/nonexistent/dir does not exist"),
    ([("--plot", "f.png", FIGURE_SUFFIXES), ("--csv", "f.png", (".png", ".csv"))], "--plot and --csv both name f.png"),
])
def test_bad_output_paths_are_one_line_errors(tmp_path, monkeypatch, outputs, message):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(OutputError, match=message) as caught:
        check_output_paths(outputs)
    assert "\n" not in str(caught.value)
    assert list(tmp_path.iterdir()) == []  # nothing created
    assert not os.path.exists("/nonexistent")


def test_output_paths_that_collide_through_links_or_folders(tmp_path):
    (tmp_path / "real").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "real")
    with pytest.raises(OutputError, match="both name"):
        check_output_paths([("--csv", tmp_path / "real" / "a.csv", (".csv",)),
                            ("--other", tmp_path / "link" / "a.csv", (".csv",))])
    (tmp_path / "real.csv").mkdir()
    with pytest.raises(OutputError, match="is a folder"):
        check_output_paths([("--csv", tmp_path / "real.csv", (".csv",))])
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(OutputError, match="cannot create the output folder .* is a file, not a folder"):
        check_output_paths([("--out", blocker / "sub", None)])
    with pytest.raises(OutputError, match="a file of that name exists"):
        check_output_paths([("--out", blocker, None)])


def test_good_output_paths_pass_and_create_nothing(tmp_path):
    paths = check_output_paths([("--csv", tmp_path / "a.CSV", (".csv",)), ("--plot", None, FIGURE_SUFFIXES),
                                ("--out", tmp_path / "new", None), ("--html", tmp_path / "a.html", (".html",))])
    assert paths == [tmp_path / "a.CSV", tmp_path / "new", tmp_path / "a.html"]
    assert list(tmp_path.iterdir()) == []


def test_unwritable_output_folder_is_refused(tmp_path):
    if os.geteuid() == 0:
        pytest.skip("root writes anywhere")
    locked = tmp_path / "locked"
    locked.mkdir(mode=0o500)
    with pytest.raises(OutputError, match="not writable"):
        check_output_paths([("--csv", locked / "a.csv", (".csv",))])


# -- temporaries of killed writers ----------------------------------------------------------


def _dead_pid() -> int:
    import subprocess
    import sys

    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_stale_temporaries_of_dead_writers_are_removed(tmp_path):
    from selfmotion.io import _host

    dead = tmp_path / f".out.txt.{_host()}-{_dead_pid()}.abc123.part"
    alive = tmp_path / f".out.txt.{_host()}-{os.getppid()}.def456.part"  # the writer still runs
    foreign = tmp_path / f".out.txt.otherhost-{_dead_pid()}.ghi789.part"  # cannot tell: keep
    unrelated = tmp_path / ".out.txt.x.part"  # not ours
    for path in (dead, alive, foreign, unrelated):
        path.write_bytes(b"half")
    write_text(tmp_path / "out.txt", "whole")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([alive.name, foreign.name, unrelated.name, "out.txt"])
    assert remove_stale_parts(tmp_path) == 0


def test_a_killed_writer_leaves_a_part_file_that_the_next_write_removes(tmp_path):
    import signal
    import subprocess
    import sys

    script = ("import os, signal, selfmotion.io as io\n"
              "os.replace = lambda a, b: os.kill(os.getpid(), signal.SIGKILL)\n"
              f"io.write_text({str(tmp_path / 'out.txt')!r}, 'x')\n")
    child = subprocess.run([sys.executable, "-c", script], env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)})
    assert child.returncode == -signal.SIGKILL
    assert [p.suffix for p in tmp_path.iterdir()] == [".part"]
    write_text(tmp_path / "out.txt", "whole")
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


# -- reproducible figures -------------------------------------------------------------------


@pytest.mark.parametrize("suffix", FIGURE_SUFFIXES)
def test_figures_are_byte_reproducible(tmp_path, suffix):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def draw(path):
        figure, axes = plt.subplots()
        axes.plot([0.0, 1.0, 2.0], [1.0, 0.0, 1.0], label="curve")
        axes.legend()
        save_figure(figure, path)
        plt.close(figure)
        return path.read_bytes()

    first = draw(tmp_path / f"a{suffix}")
    second = draw(tmp_path / f"b{suffix}")
    assert first == second
    assert b"<dc:date>" not in first and b"/CreationDate" not in first


# -- output folders written whole -------------------------------------------------------------


def test_a_new_output_folder_appears_whole(tmp_path):
    from selfmotion.io import publish_folder, staging_folder

    target = tmp_path / "out"
    staging = staging_folder(target)
    assert staging.parent == tmp_path and staging.name.startswith(".out.") and staging.name.endswith(".partial")
    write_text(staging / "a.txt", "a")
    write_text(staging / "report.json", "{}")
    assert not target.exists()
    publish_folder(staging, target, last=("report.json",))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]
    assert sorted(p.name for p in target.iterdir()) == ["a.txt", "report.json"]


def test_publishing_into_an_existing_folder_replaces_its_files_and_keeps_the_others(tmp_path, monkeypatch):
    from selfmotion.io import publish_folder, staging_folder

    target = tmp_path / "out"
    target.mkdir()
    for name, text in (("a.txt", "old"), ("report.json", "old"), ("mine.txt", "mine")):
        (target / name).write_text(text)
    staging = staging_folder(target)
    write_text(staging / "a.txt", "new")
    write_text(staging / "report.json", "new")
    moved = []
    original = os.replace

    def watching(source, destination):
        moved.append((Path(destination).name, (target / "report.json").exists()))
        original(source, destination)

    monkeypatch.setattr(os, "replace", watching)
    publish_folder(staging, target, last=("report.json",))
    # the old report was gone while the other files moved: a folder with a report is complete
    assert moved == [("a.txt", False), ("report.json", False)]
    assert {p.name: p.read_text() for p in target.iterdir()} == {"a.txt": "new", "report.json": "new",
                                                                 "mine.txt": "mine"}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out"]


def test_staging_folders_of_killed_runs_are_removed(tmp_path):
    from selfmotion.io import _host, staging_folder

    stale = tmp_path / f".out.{_host()}-{_dead_pid()}.abc_12.partial"
    stale.mkdir()
    (stale / "fig2.png").write_bytes(b"half")
    running = tmp_path / f".out.{_host()}-{os.getppid()}.def_34.partial"
    running.mkdir()
    fresh = staging_folder(tmp_path / "out")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([running.name, fresh.name])


def test_staging_needs_an_existing_parent(tmp_path):
    from selfmotion.io import staging_folder

    with pytest.raises(OutputError, match="does not exist"):
        staging_folder(tmp_path / "no" / "out")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("argv, message", [
    (["trace", "--target", "2", "0", "--csv", "ok.csv", "--plot", "x.bmp"], "--plot x.bmp has suffix '.bmp'"),
    (["trace", "--target", "2", "0", "--plot", "f.png", "--csv", "f.png"], "--csv f.png has suffix '.png'"),
    (["simulate", "--q", "0", "1", "1", "--csv", "/nonexistent/dir/x.csv"], "/nonexistent/dir does not exist"),
    (["fastest", "--q", "0", "1", "1", "--loop", "--csv", "ok.csv", "--plot", ""], "--plot is empty"),
    (["atlas", "--grid", "3", "--out", "", "--no-progress"], "--out is empty"),
    (["paper", "--out", "", "--no-progress"], "--out is empty"),
])
def test_commands_check_their_outputs_before_computing(tmp_path, monkeypatch, capsys, argv, message):
    from selfmotion.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err
    assert list(tmp_path.iterdir()) == []  # not even the outputs that were fine

"""``selfmotion atlas``: the table and map it writes, its help, one-line refusals and its exit statuses (a lost
worker, Ctrl-C, SIGTERM)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from selfmotion.atlases import WorkerLostError, atlas, grid, load_table
from selfmotion.errors import InvalidInputError
from selfmotion.robots.planar import paper_arm

from atlases.support import CLI_FAST, FAST, TORQUE, child_pids, is_running, run_cli, wait_for


@pytest.mark.slow
def test_cli_writes_table_and_map(tmp_path, capsys):
    from selfmotion.cli import main

    out = tmp_path / "atlas"
    status = main(["atlas", "--robot", "planar3", "--grid", "4", "--out", str(out), "--serial", "--no-progress",
                   "--torque-limit", "300", "200", "100", "--seeds", "8", "--max-step", "0.05", "--max-turn", "0.05",
                   "--json"])
    assert status == 0
    report = json.loads(capsys.readouterr().out)
    assert report["targets"] == 4 and report["status_counts"] == {"ok": 4}
    png = (out / "atlas.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000
    table = load_table(out / "atlas.csv")
    expected = atlas(paper_arm().with_limits(effort=TORQUE), grid(paper_arm(), 4), executor="serial", progress=False,
                     **FAST).table
    for name in expected:
        assert table[name].tolist() == expected[name].tolist(), name


def test_cli_help_and_errors(capsys):
    from selfmotion.cli import main

    with pytest.raises(SystemExit):
        main(["atlas", "--help"])
    text = capsys.readouterr().out
    assert "Example: selfmotion atlas" in text and "N m at 1 rad/s" in text and "rad/s" in text
    assert main(["atlas", "--robot", "panda", "--grid", "3", "--bounds", "0", "1", "--out", "unused",
                 "--no-progress"]) == 2
    assert "--bounds" in capsys.readouterr().err


def test_cli_exit_status_of_a_lost_worker(tmp_path, capsys, monkeypatch):
    import importlib

    from selfmotion.cli import main

    def lost(*args, **kwargs):
        raise WorkerLostError("a worker process died; 3 of 7 chunks are saved in X: run the same command again")

    monkeypatch.setattr(importlib.import_module("selfmotion.atlases"), "atlas", lost)
    assert main(["atlas", "--grid", "3", "--out", str(tmp_path / "a"), "--no-progress"]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "3 of 7 chunks are saved" in err and "internal error" not in err


def test_cli_refuses_an_empty_or_parentless_out(tmp_path, capsys, monkeypatch):
    from selfmotion.cli import main

    monkeypatch.chdir(tmp_path)
    assert main(["atlas", "--grid", "3", "--out", "", "--no-progress"]) == 2
    assert "--out is empty" in capsys.readouterr().err
    assert main(["atlas", "--grid", "3", "--out", str(tmp_path / "no" / "atlas"), "--no-progress"]) == 2
    assert "does not exist (no parent folder is created)" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("raised, status, text", [
    (RuntimeError("a bug"), 1, "internal error: RuntimeError: a bug"),
    (KeyboardInterrupt(), 130, "interrupted"),
    (InvalidInputError("bad targets"), 2, "error: bad targets"),
])
def test_cli_exit_statuses(tmp_path, capsys, monkeypatch, raised, status, text):
    import importlib

    from selfmotion.cli import main

    def failing(*args, **kwargs):
        raise raised

    monkeypatch.delenv("SELFMOTION_DEBUG", raising=False)
    monkeypatch.setattr(importlib.import_module("selfmotion.atlases"), "atlas", failing)
    assert main(["atlas", "--grid", "3", "--out", str(tmp_path / "a"), "--no-progress"]) == status
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and text in err


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="watches processes through /proc")
def test_sigterm_ends_the_run_and_its_workers_with_one_line(tmp_path):
    """SIGTERM is Ctrl-C's cleanup (issue 18, item 6): workers ended, no resource_tracker warning, one line that ends."""
    run = run_cli("atlas", "--grid", "12", "--out", str(tmp_path / "atlas"), "--workers", "2", *CLI_FAST,
               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    workers: list[int] = []
    try:
        wait_for(lambda: any((tmp_path / "atlas" / "chunks").glob("chunk-*.npz")))
        workers = child_pids(run.pid)
        run.send_signal(signal.SIGTERM)
        _, stderr = run.communicate(timeout=30)
        text = stderr.decode()
        assert run.returncode == 143, text
        assert text == "selfmotion atlas: terminated\n"  # nothing else: no warning, no traceback
        wait_for(lambda: not any(is_running(pid) for pid in workers), timeout=5.0)
    finally:
        for pid in workers:
            if is_running(pid):
                os.kill(pid, signal.SIGKILL)
        if run.poll() is None:
            run.kill()


def test_cli_exit_status_of_sigterm(tmp_path, capsys, monkeypatch):
    import importlib

    from selfmotion.cli import main

    def terminated(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(5)  # the handler raises before this ends
        raise AssertionError("SIGTERM was not turned into an exception")

    previous = signal.getsignal(signal.SIGTERM)
    monkeypatch.setattr(importlib.import_module("selfmotion.atlases"), "atlas", terminated)
    assert main(["atlas", "--grid", "3", "--out", str(tmp_path / "a"), "--no-progress"]) == 143
    assert capsys.readouterr().err == "selfmotion atlas: terminated\n"
    assert signal.getsignal(signal.SIGTERM) is previous  # the caller's handler comes back

"""Workspace atlas: same table serial / process pool / Dask, resume, failures recorded, CLI outputs."""

from __future__ import annotations

import json
import numpy as np
import pytest

from selfmotion.atlases import results as atlas_module
from selfmotion.atlases import (
    analyze_target,
    as_targets,
    atlas,
    grid,
    load_table,
    position_grid,
    poses_at,
    target_coordinates,
)
from selfmotion.errors import InvalidInputError
from selfmotion.robots.planar import paper_arm
from selfmotion.tracing import trace_all

#: Coarser tracing than the defaults keeps the suite fast; every run below uses the same options.
FAST = dict(seeds=8, max_step=0.05, max_turn=0.05)
TORQUE = [300.0, 200.0, 100.0]


def _targets(arm) -> np.ndarray:
    """13 grid targets (9 reachable, 4 beyond the reach) and one exactly on the boundary."""
    return np.vstack([grid(arm, 5), [[3.0, 0.0]]])


def assert_same_table(first, second) -> None:
    """Bit-for-bit equal tables (NaN where NaN)."""
    a, b = first.table, second.table
    assert list(a) == list(b)
    for name in a:
        assert a[name].dtype == b[name].dtype, name
        if a[name].dtype.kind == "f":
            assert a[name].tobytes() == b[name].tobytes(), name
        else:
            assert np.array_equal(a[name], b[name]), name


@pytest.fixture(scope="module")
def limited_arm():
    return paper_arm().with_limits(effort=TORQUE)


@pytest.fixture(scope="module")
def serial(limited_arm):
    return atlas(limited_arm, _targets(limited_arm), executor="serial", progress=False, chunk_size=3, **FAST)


def test_statuses_and_reasons(serial, limited_arm):
    radius = np.hypot(serial.table["x"], serial.table["y"])
    status = serial.table["status"]
    assert np.all(status[radius > limited_arm.reach + 1e-9] == "unreachable")
    assert np.all(status[radius < limited_arm.reach - 1e-9] == "ok")
    assert status[-1] == "point"  # (3, 0): the arm stretched out, a single singular configuration
    for row in serial.results:
        assert (row.reason == "") == (row.status == "ok")
    unreachable = [row for row in serial.results if row.status == "unreachable"]
    assert len(unreachable) == 4 and all("reaches the target" in row.reason for row in unreachable)
    assert all(np.isnan(row.length) and row.curves == 0 for row in unreachable)
    point = serial.results[-1]
    assert point.curves == 1 and point.length == 0.0 and np.isnan(point.max_speed)


def test_rows_aggregate_the_traced_curves(serial, limited_arm):
    """Each row against the curves traced directly, and the speed limit recomputed from t (eq 14-17)."""
    for row, target in zip(serial.results, serial.targets):
        if row.status != "ok":
            continue
        curves = trace_all(limited_arm, target, seeds=FAST["seeds"], max_step=FAST["max_step"],
                           max_turn=FAST["max_turn"])
        assert row.curves == len(curves)
        assert row.length == pytest.approx(sum(c.length for c in curves), rel=1e-12)
        assert row.stable_points == sum(len(c.stable_points) for c in curves)
        assert row.unstable_points == sum(len(c.unstable_points) for c in curves)
        torque = np.concatenate([c.kinetics.sustaining_torque for c in curves])
        kappa = np.concatenate([c.kinetics.curvature for c in curves])
        # The curves' refined extremes (see test_curve.py), at or beyond the sample extremes.
        assert row.sustaining_torque_max == max(c.sustaining_torque_range.maximum for c in curves)
        assert row.curvature_max == max(c.curvature_range.maximum for c in curves)
        assert row.curvature_min == min(c.curvature_range.minimum for c in curves)
        sampled_torque, sampled_kappa = np.max(np.linalg.norm(torque, axis=1)), np.max(np.linalg.norm(kappa, axis=1))
        assert sampled_torque <= row.sustaining_torque_max <= sampled_torque * (1 + 1e-2)
        assert sampled_kappa <= row.curvature_max <= sampled_kappa * (1 + 1e-2)
        # Largest |s| with |s^2 t_i| <= tau_i at every sample (no gravity here).
        expected_speed = np.min(np.sqrt(np.min(np.array(TORQUE) / np.abs(torque), axis=1)))
        assert row.max_speed == pytest.approx(expected_speed, rel=1e-12)
        # On every curve travel along +u is unstable exactly where travel along -u is stable.
        assert row.unstable_fraction_plus + row.unstable_fraction_minus == pytest.approx(1.0, abs=1e-12)
        if row.curves == 1:
            assert row.lap_factor_plus * row.lap_factor_minus == pytest.approx(1.0, rel=1e-9)
        assert row.within_limits_fraction == 1.0  # the paper's arm has no position limits


def test_rotating_the_target_about_the_base_changes_nothing(limited_arm):
    """The planar arm's dynamics do not depend on q1: a rotated target has the same curve (an invariance)."""
    target = np.array([1.3, 0.4])
    angle = 2.1
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    first, second = (analyze_target(limited_arm, t, atlas_module.AtlasOptions(**FAST)) for t in (target, rotation @ target))
    assert first.status == second.status == "ok"
    assert (first.curves, first.stable_points, first.unstable_points) == \
        (second.curves, second.stable_points, second.unstable_points)
    assert first.length == pytest.approx(second.length, rel=1e-7)
    # Extremes over samples: the samples fall at other arc lengths on the rotated curve.
    for name in ("curvature_min", "curvature_max", "sustaining_torque_max", "max_speed"):
        assert getattr(first, name) == pytest.approx(getattr(second, name), rel=1e-3), name


@pytest.mark.slow
def test_process_pool_and_dask_give_the_serial_table(serial, limited_arm):
    targets = _targets(limited_arm)
    pooled = atlas(limited_arm, targets, workers=2, progress=False, chunk_size=3, **FAST)
    assert_same_table(serial, pooled)
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                  dashboard_address=None) as cluster:
        on_dask = atlas(limited_arm, targets, scheduler=cluster.scheduler_address, progress=False, chunk_size=3,
                        **FAST)
    assert_same_table(serial, on_dask)


class Interrupted(Exception):
    pass


@pytest.mark.slow
@pytest.mark.parametrize("executor", ["serial", "process"])
def test_interrupted_atlas_resumes_to_the_same_table(serial, limited_arm, tmp_path, executor):
    targets = _targets(limited_arm)
    seen = []

    def stop_after_two(index, rows):
        seen.append(index)
        if len(seen) == 2:
            raise Interrupted

    with pytest.raises(Interrupted):
        atlas(limited_arm, targets, executor=executor, workers=2, progress=False, chunk_size=3, out_dir=tmp_path,
              on_chunk=stop_after_two, **FAST)
    written = sorted(p.name for p in (tmp_path / "chunks").iterdir())
    assert written == sorted(f"chunk-{index:05d}.npz" for index in seen)
    resumed = atlas(limited_arm, targets, workers=2, progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert resumed.resumed == sum(len(serial.results[3 * index:3 * index + 3]) for index in seen)
    assert_same_table(serial, resumed)


def test_deleted_or_damaged_chunks_are_recomputed(serial, limited_arm, tmp_path):
    targets = _targets(limited_arm)
    first = atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert first.resumed == 0
    (tmp_path / "chunks" / "chunk-00002.npz").unlink()
    again = atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert again.resumed == len(targets) - 3
    assert_same_table(serial, again)

    # A damaged chunk file is not trusted.
    (tmp_path / "chunks" / "chunk-00001.npz").write_bytes(b"not an npz file")
    repaired = atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert repaired.resumed == len(targets) - 3
    assert_same_table(serial, repaired)


def test_chunks_of_another_run_are_not_reused(serial, limited_arm, tmp_path):
    targets = _targets(limited_arm)[:6]
    atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    other_limits = limited_arm.with_limits(effort=[150.0, 100.0, 50.0])
    rerun = atlas(other_limits, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert rerun.resumed == 0
    # Halving the torque limits divides every sustainable speed by sqrt(2) (|s| = sqrt(tau_max / |t|)).
    ok = rerun.table["status"] == "ok"
    np.testing.assert_allclose(rerun.table["max_speed"][ok] * np.sqrt(2.0), serial.table["max_speed"][:6][ok],
                               rtol=1e-12)
    fewer = atlas(other_limits, targets[:3], executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert fewer.resumed == 3  # the first chunk is the same run's
    assert sorted(p.name for p in (tmp_path / "chunks").iterdir()) == ["chunk-00000.npz"]


class FailingArm:
    """The paper's arm, except that any target with x < -2 makes the task error raise (a bug, not a user error)."""

    def __init__(self) -> None:
        self._arm = paper_arm()

    def __getattr__(self, name):
        return getattr(self._arm, name)

    def task_error(self, q, target):
        if target[0] < -2.0:
            raise RuntimeError("simulated failure")
        return self._arm.task_error(q, target)


def test_a_failing_target_is_recorded_and_the_rest_go_on():
    arm = FailingArm()
    targets = np.array([[2.0, 0.0], [-2.5, 0.0], [0.5, 0.5], [9.0, 0.0]])
    result = atlas(arm, targets, executor="serial", progress=False, chunk_size=2, **FAST)
    assert [row.status for row in result.results] == ["ok", "error: RuntimeError", "ok", "unreachable"]
    assert result.results[1].reason == "simulated failure"


def test_written_tables_read_back(serial, limited_arm, tmp_path):
    npz = serial.write(tmp_path / "npz", table_format="npz")
    assert npz.table_format == "npz" and npz.table.name == "atlas.npz"
    expected = serial.table
    for path in (npz.csv, npz.table):
        loaded = load_table(path)
        assert list(loaded) == list(serial.columns)
        for name in serial.columns:
            if expected[name].dtype.kind == "f":
                np.testing.assert_array_equal(loaded[name], expected[name])  # repr() in CSV keeps every bit
            else:
                assert loaded[name].tolist() == expected[name].tolist()
    manifest = json.loads(npz.manifest.read_text())
    assert manifest["fingerprint"] == serial.fingerprint and manifest["targets"] == len(serial)


def test_parquet_table_reads_back(serial, tmp_path):
    pytest.importorskip("pyarrow")
    expected = serial.table
    parquet = serial.write(tmp_path / "parquet", table_format="parquet")
    assert parquet.table_format == "parquet" and parquet.table.name == "atlas.parquet"
    loaded = load_table(parquet.table)
    assert list(loaded) == list(serial.columns)
    for name in serial.columns:
        if expected[name].dtype.kind == "f":
            assert loaded[name].tobytes() == expected[name].tobytes(), name
        else:
            assert loaded[name].tolist() == expected[name].tolist(), name


def test_grid_covers_the_reachable_disc_and_beyond():
    arm = paper_arm()
    points = grid(arm, 21, margin=0.1)
    radius = np.hypot(points[:, 0], points[:, 1])
    assert radius.max() <= 1.1 * arm.reach + 1e-12
    assert np.any(radius > arm.reach) and np.any(radius < 0.5)
    # Symmetric under x -> -x and under x <-> y (a square lattice clipped to a disc).
    key = {tuple(np.round(p, 9)) for p in points}
    assert {(-x, y) for x, y in key} == key and {(y, x) for x, y in key} == key
    with pytest.raises(InvalidInputError):
        grid(arm, 1)


def test_pose_targets_and_their_coordinates():
    positions = position_grid([0.3, 0.4], [-0.1, 0.0, 0.1], 0.5)
    assert positions.shape == (6, 3) and np.all(positions[:, 2] == 0.5)
    poses = poses_at(positions, [np.pi, 0.2, -0.4])
    coordinates = target_coordinates(poses, "pose")
    from scipy.spatial.transform import Rotation

    rebuilt = Rotation.from_euler("xyz", coordinates[:, 3:]).as_matrix()
    np.testing.assert_allclose(rebuilt, poses[:, :3, :3], atol=1e-12)
    np.testing.assert_array_equal(coordinates[:, :3], positions)
    with pytest.raises(InvalidInputError):
        as_targets(paper_arm(), np.zeros((4, 3)))
    with pytest.raises(InvalidInputError):
        as_targets(paper_arm(), [[np.nan, 0.0]])


def test_panda_pose_atlas():
    """A URDF arm: the pose of a configuration is reachable; one far away is not."""
    from selfmotion.robots.catalog import load

    arm = load("panda")
    reachable = arm.task(np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.7]))
    far = reachable.copy()
    far[:3, 3] = [3.0, 0.0, 0.5]
    result = atlas(arm, np.stack([reachable, far]), executor="serial", progress=False, seeds=3, max_step=0.05,
                   max_turn=0.05)
    assert [row.status for row in result.results] == ["ok", "unreachable"]
    assert result.results[0].curves >= 1 and result.results[0].length > 0
    assert 0.0 <= result.results[0].within_limits_fraction <= 1.0
    assert result.columns[1:7] == ("x", "y", "z", "roll", "pitch", "yaw")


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


# -- one run per folder, what made the tables, workers that die or outlive their parent ------------------


import os  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import threading  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from selfmotion.atlases import FolderInUseError, WorkerLostError, read_metadata  # noqa: E402
from selfmotion.atlases.lock import LOCK_NAME, locked_folder  # noqa: E402

SRC = str(Path(__file__).resolve().parents[1] / "src")
CLI_FAST = ["--seeds", "8", "--max-step", "0.05", "--max-turn", "0.05", "--no-progress", "--no-plot"]


def _cli(*args, **options):
    """``python -m selfmotion`` in a subprocess of this tree, stdout/stderr to files (orphans hold no pipe)."""
    env = {**os.environ, "PYTHONPATH": SRC, "MPLBACKEND": "Agg"}
    return subprocess.Popen([sys.executable, "-m", "selfmotion", *args], env=env, **options)


def _children(pid: int) -> list[int]:
    out = []
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                stat = Path(f"/proc/{entry}/stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(entry))
    return out


def _running(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def _lock_is_held(folder: Path) -> bool:
    import fcntl

    path = folder / LOCK_NAME
    if not path.exists():
        return False
    with open(path, "a") as stream:
        try:
            fcntl.flock(stream.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return True
        fcntl.flock(stream.fileno(), fcntl.LOCK_UN)
        return False


def _wait_for(condition, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError("timed out")
        time.sleep(0.1)


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="watches processes through /proc")
def test_a_second_run_into_a_busy_folder_is_refused_and_a_killed_run_leaves_no_lock(tmp_path, limited_arm):
    out = tmp_path / "atlas"
    with open(tmp_path / "first.log", "wb") as log:
        first = _cli("atlas", "--grid", "12", "--out", str(out), "--serial", "--chunk-size", "1", *CLI_FAST,
                     stdout=log, stderr=log)
    try:
        _wait_for(lambda: _lock_is_held(out) and any((out / "chunks").glob("chunk-*.npz")))
        second = _cli("atlas", "--grid", "3", "--out", str(out), "--serial", *CLI_FAST,
                      stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        stdout, stderr = second.communicate(timeout=120)
        assert second.returncode == 2
        lines = stderr.decode().strip().splitlines()
        assert len(lines) == 1 and f"in use by another atlas run (pid {first.pid}" in lines[0], lines
        assert first.poll() is None  # the first run goes on
        first.send_signal(signal.SIGKILL)
        first.wait(timeout=30)
    finally:
        if first.poll() is None:
            first.kill()
    assert not (out / "manifest.json").exists()  # the killed run wrote no tables, and says nothing it did not do
    # The lock died with the process: the next run into the folder works and reuses nothing of another grid.
    again = atlas(limited_arm, grid(limited_arm, 3), executor="serial", progress=False, out_dir=out, **FAST)
    assert again.files is not None and again.files.manifest.is_file()


def test_another_thread_cannot_write_into_a_locked_folder(tmp_path, limited_arm):
    errors = []

    def other_run():
        try:
            atlas(limited_arm, [[2.0, 0.0]], executor="serial", progress=False, out_dir=tmp_path, **FAST)
        except FolderInUseError as exc:
            errors.append(str(exc))

    with locked_folder(tmp_path):
        thread = threading.Thread(target=other_run)
        thread.start()
        thread.join()
        # the same thread may re-enter (the command line holds the lock around the atlas and its map)
        inner = atlas(limited_arm, [[2.0, 0.0]], executor="serial", progress=False, out_dir=tmp_path, **FAST)
    assert len(errors) == 1 and "in use by another atlas run in this process" in errors[0]
    assert inner.results[0].status == "ok"
    with locked_folder(tmp_path):  # released
        pass


def test_tables_carry_every_setting(limited_arm, tmp_path):
    pytest.importorskip("pyarrow")
    targets = _targets(limited_arm)[:4]
    result = atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path / "p",
                   provenance={"grid": 5, "robot": "planar3"}, **FAST)
    npz = result.write(tmp_path / "n", table_format="npz")
    assert result.files is not None
    stored = [read_metadata(path) for path in (result.files.csv, result.files.table, npz.table)]
    assert stored[0] == stored[1] == stored[2]
    meta = stored[0]
    assert meta["fingerprint"] == result.fingerprint
    assert meta["robot"]["limits"]["effort"] == TORQUE and meta["robot"]["limits"]["velocity"] is None
    assert meta["robot"]["lengths"] == [1.0, 1.0, 1.0] and meta["robot"]["gravity"] == 0.0
    assert meta["options"] == {"seeds": 8, "max_step": 0.05, "max_turn": 0.05, "max_length": 500.0, "chunk_size": 3}
    assert meta["trace_options"]["max_step"] == 0.05 and meta["trace_options"]["tolerance"] > 0
    assert meta["provenance"] == {"grid": 5, "robot": "planar3"} and meta["targets"] == 4
    # An infinite limit is kept as such (strict JSON has no inf): "inf", not null (= no limit).
    unlimited = atlas(limited_arm.with_limits(velocity=[np.inf, 2.0, 3.0]), targets[:1], executor="serial",
                      progress=False, out_dir=tmp_path / "inf", **FAST)
    assert read_metadata(unlimited.files.table)["robot"]["limits"]["velocity"] == ["inf", 2.0, 3.0]
    # The CSV is still a plain table for NumPy (its metadata is the sidecar manifest.json).
    plain = np.genfromtxt(result.files.csv, delimiter=",", names=True, dtype=None, encoding="utf-8")
    assert len(plain) == 4


def test_the_manifest_always_describes_the_tables_beside_it(limited_arm, tmp_path, monkeypatch):
    targets = _targets(limited_arm)[:6]
    first = atlas(limited_arm, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)

    def consistent() -> dict:
        manifest = json.loads((tmp_path / "manifest.json").read_text())
        for name in manifest["tables"]:
            assert read_metadata(tmp_path / name)["fingerprint"] == manifest["fingerprint"]
        return manifest

    assert consistent()["fingerprint"] == first.fingerprint

    def stop(index, rows):
        raise Interrupted

    other = limited_arm.with_limits(effort=[150.0, 100.0, 50.0])
    with pytest.raises(Interrupted):  # a run of other settings, stopped after its first chunk
        atlas(other, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, on_chunk=stop, **FAST)
    assert consistent()["fingerprint"] == first.fingerprint  # still the first run's, and its tables

    import selfmotion.io

    original = selfmotion.io.write_bytes

    def table_disk_full(path, data, **options):  # atlas.csv is written, the binary table is not
        if Path(path).name.startswith("atlas."):
            raise selfmotion.io.OutputError("cannot write: No space left on device")
        return original(path, data, **options)

    monkeypatch.setattr(sys.modules["selfmotion.atlases.results"], "write_bytes", table_disk_full)  # as the atlas writes
    with pytest.raises(selfmotion.io.OutputError):  # the tables of a second run cannot be written completely
        atlas(other, targets, executor="serial", progress=False, chunk_size=3, out_dir=tmp_path, **FAST)
    assert not (tmp_path / "manifest.json").exists()  # the folder does not claim to be complete
    with pytest.raises(InvalidInputError, match="no manifest.json"):
        read_metadata(tmp_path / "atlas.csv")


class KillingArm:
    """The paper's arm, except that a worker process (not the test's) computing a target with x < -2 is killed."""

    def __init__(self) -> None:
        self._arm = paper_arm()
        self.parent = os.getpid()

    def __getattr__(self, name):
        if name.startswith("__"):
            raise AttributeError(name)
        return getattr(self._arm, name)

    def task_error(self, q, target):
        if target[0] < -2.0 and os.getpid() != self.parent:
            os.kill(os.getpid(), signal.SIGKILL)
        return self._arm.task_error(q, target)


@pytest.mark.slow
def test_a_killed_worker_says_how_many_chunks_are_saved_and_a_rerun_resumes(tmp_path):
    arm = KillingArm()
    targets = np.array([[2.0, 0.0], [0.5, 0.5], [-2.5, 0.0], [1.0, 1.0]])
    with pytest.raises(WorkerLostError) as caught:
        atlas(arm, targets, workers=1, chunk_size=1, progress=False, out_dir=tmp_path, **FAST)
    saved = sorted(p.name for p in (tmp_path / "chunks").glob("chunk-*.npz"))
    assert "chunk-00002.npz" not in saved
    message = str(caught.value)
    assert f"{len(saved)} of 4 chunks are saved in {tmp_path / 'chunks'}" in message
    assert "run the same command again to resume" in message and "\n" not in message
    resumed = atlas(arm, targets, executor="serial", chunk_size=1, progress=False, out_dir=tmp_path, **FAST)
    assert resumed.resumed == len(saved)
    assert [row.status for row in resumed.results] == ["ok", "ok", "ok", "ok"]
    with pytest.raises(WorkerLostError, match="0 of 1 chunks were computed but not kept: give out_dir"):
        atlas(arm, targets[2:3], workers=1, progress=False, **FAST)


def test_cli_exit_status_of_a_lost_worker(tmp_path, capsys, monkeypatch):
    import importlib

    from selfmotion.cli import main

    def lost(*args, **kwargs):
        raise WorkerLostError("a worker process died; 3 of 7 chunks are saved in X: run the same command again")

    monkeypatch.setattr(importlib.import_module("selfmotion.atlases"), "atlas", lost)
    assert main(["atlas", "--grid", "3", "--out", str(tmp_path / "a"), "--no-progress"]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "3 of 7 chunks are saved" in err and "internal error" not in err


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="watches processes through /proc")
def test_workers_end_with_a_killed_parent(tmp_path):
    with open(tmp_path / "run.log", "wb") as log:
        run = _cli("atlas", "--grid", "12", "--out", str(tmp_path / "atlas"), "--workers", "2", *CLI_FAST,
                   stdout=log, stderr=log)
    workers: list[int] = []
    try:
        _wait_for(lambda: any((tmp_path / "atlas" / "chunks").glob("chunk-*.npz")))
        workers = _children(run.pid)  # the two workers and multiprocessing's resource tracker
        assert len(workers) >= 2
        run.send_signal(signal.SIGKILL)
        run.wait(timeout=30)
        _wait_for(lambda: not any(_running(pid) for pid in workers), timeout=5.0)
    finally:
        for pid in workers:  # on failure, leave no orphan behind
            if _running(pid):
                os.kill(pid, signal.SIGKILL)
        if run.poll() is None:
            run.kill()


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
    run = _cli("atlas", "--grid", "12", "--out", str(tmp_path / "atlas"), "--workers", "2", *CLI_FAST,
               stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    workers: list[int] = []
    try:
        _wait_for(lambda: any((tmp_path / "atlas" / "chunks").glob("chunk-*.npz")))
        workers = _children(run.pid)
        run.send_signal(signal.SIGTERM)
        _, stderr = run.communicate(timeout=30)
        text = stderr.decode()
        assert run.returncode == 143, text
        assert text == "selfmotion atlas: terminated\n"  # nothing else: no warning, no traceback
        _wait_for(lambda: not any(_running(pid) for pid in workers), timeout=5.0)
    finally:
        for pid in workers:
            if _running(pid):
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

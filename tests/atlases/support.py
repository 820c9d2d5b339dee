"""What the atlas tests share: coarse tracing settings, the test targets, bit-for-bit table equality, the CLI
in a subprocess and the processes it starts (read through /proc)."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from selfmotion.atlases import grid
from selfmotion.atlases.lock import LOCK_NAME

#: Coarser tracing than the defaults keeps the suite fast; every run below uses the same options.
FAST = dict(seeds=8, max_step=0.05, max_turn=0.05)
TORQUE = [300.0, 200.0, 100.0]
SRC = str(Path(__file__).resolve().parents[2] / "src")
CLI_FAST = ["--seeds", "8", "--max-step", "0.05", "--max-turn", "0.05", "--no-progress", "--no-plot"]


def sample_targets(arm) -> np.ndarray:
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


class Interrupted(Exception):
    pass


def run_cli(*args, **options):
    """``python -m selfmotion`` in a subprocess of this tree, stdout/stderr to files (orphans hold no pipe)."""
    env = {**os.environ, "PYTHONPATH": SRC, "MPLBACKEND": "Agg"}
    return subprocess.Popen([sys.executable, "-m", "selfmotion", *args], env=env, **options)


def child_pids(pid: int) -> list[int]:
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


def is_running(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def lock_is_held(folder: Path) -> bool:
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


def wait_for(condition, timeout: float = 60.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError("timed out")
        time.sleep(0.1)

"""Bench run: the smoke bench end to end, a killed run resumed, a changed run recomputed, bad input refused."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import selfmotion
from selfmotion.bench import SMOKE_OPTIONS, nullspace_bench
from selfmotion.bench.metrics import TESTS
from selfmotion.errors import InvalidInputError

SMALL = dict(laws=("isaaclab-osc",), arms=("panda",), poses=3, options=SMOKE_OPTIONS, executor="serial",
             progress=False)


@pytest.mark.slow
def test_a_finished_run_is_read_back_whole(tmp_path):
    # (the smoke bench itself, 2 laws x 2 arms x 2 poses, runs in tests/cli/test_bench.py through `--smoke`)
    result = nullspace_bench(out=tmp_path, **{**SMALL, "poses": 2})
    assert len(result.rows) == 2 * len(TESTS)
    assert {(r["law"], r["arm"], r["pose"]) for r in result.rows} == {("isaaclab-osc", "panda", 0),
                                                                     ("isaaclab-osc", "panda", 1)}
    assert len(list((tmp_path / "chunks").glob("case-*.json"))) == 2
    again = nullspace_bench(out=tmp_path, **{**SMALL, "poses": 2})
    assert again.resumed == 2  # everything read back, nothing recomputed (NaN compared as NaN)
    assert json.dumps(again.rows) == json.dumps(result.rows)


@pytest.mark.slow
def test_a_killed_run_resumes_where_it_stopped(tmp_path):
    src = str(Path(selfmotion.__file__).resolve().parents[1])
    code = ("from selfmotion.bench import SMOKE_OPTIONS, nullspace_bench\n"
            f"nullspace_bench(laws=('isaaclab-osc',), arms=('panda',), poses=3, options=SMOKE_OPTIONS, "
            f"out={str(tmp_path)!r}, executor='serial', progress=False)\n")
    env = {**os.environ, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")}
    process = subprocess.Popen([sys.executable, "-c", code], env=env)
    chunks = tmp_path / "chunks"
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not list(chunks.glob("case-*.json")):
            assert process.poll() is None, "the run ended before it could be killed"
            time.sleep(0.05)
        os.kill(process.pid, signal.SIGKILL)
    finally:
        process.wait()
    saved = sorted(chunks.glob("case-*.json"))
    assert 1 <= len(saved) < 3, "kill the run after its first case and before its last"
    before = {path.name: path.read_bytes() for path in saved}
    result = nullspace_bench(out=tmp_path, **SMALL)
    assert result.resumed == len(saved)
    assert len(result.rows) == 3 * len(TESTS)
    for name, data in before.items():  # the saved cases were read, not computed again
        assert (chunks / name).read_bytes() == data
    rows = json.loads(before["case-00000.json"])["rows"]
    assert [r["simulated"] for r in result.rows[:len(TESTS)]] == [r["simulated"] for r in rows]


@pytest.mark.slow
def test_another_seed_recomputes(tmp_path):
    first = nullspace_bench(out=tmp_path, **{**SMALL, "poses": 1})
    other = nullspace_bench(out=tmp_path, seed=1, **{**SMALL, "poses": 1})
    assert first.resumed == 0 and other.resumed == 0
    assert first.rows[0]["q"] != other.rows[0]["q"] and other.rows[0]["seed"] == 1


@pytest.mark.parametrize("kwargs, message", [(dict(arms=()), "at least one arm"), (dict(seed=-1), "seed"),
                                             (dict(arms=("planar4",)), "one degree of redundancy"),
                                             (dict(laws=("nope",)), "unknown law")])
def test_bad_input_is_refused(kwargs, message):
    with pytest.raises(InvalidInputError, match=message):
        nullspace_bench(**{"laws": ("isaaclab-osc",), "arms": ("panda",), "poses": 1, **kwargs})


@pytest.mark.slow
def test_a_changed_test_definition_recomputes(tmp_path, monkeypatch):
    from selfmotion.bench import run as run_module

    nullspace_bench(out=tmp_path, **{**SMALL, "poses": 1})
    monkeypatch.setattr(run_module, "BENCH_FORMAT", run_module.BENCH_FORMAT + 1)
    assert nullspace_bench(out=tmp_path, **{**SMALL, "poses": 1}).resumed == 0


def test_a_worker_traces_each_pose_once(monkeypatch):
    """The laws of one pose share its curve: traced once per worker, its wall time in every row that predicts."""
    from selfmotion.bench import metrics
    from selfmotion.bench import run as run_module

    calls = []
    real = metrics.trace

    def counted(arm, q):
        calls.append(np.array(q))
        return real(arm, q)

    monkeypatch.setattr(metrics, "trace", counted)
    monkeypatch.setattr(run_module, "_WORKER_CURVES", type(run_module._WORKER_CURVES)())
    q = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
    first = run_module.compute_case("panda", "robosuite-osc", 0, q, SMOKE_OPTIONS)
    second = run_module.compute_case("panda", "isaaclab-osc", 0, q, SMOKE_OPTIONS)
    assert len(calls) == 1
    traced = {row["trace_seconds"] for row in first + second if np.isfinite(row["predict_seconds"])}
    assert len(traced) == 1 and next(iter(traced)) > 0
    assert all(np.isnan(row["trace_seconds"]) for row in first if np.isnan(row["predict_seconds"]))

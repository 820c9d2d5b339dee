"""``nullspace_bench``: every law on every arm at seeded poses, in MuJoCo and predicted, resumable.

A case is one law on one arm from one pose (:func:`~selfmotion.bench.metrics.run_case`); each runs as its own
chunk on the atlas's executors (:func:`selfmotion.atlases.engines.open_engine`: this process, a local process
pool, or Dask). With an output folder, each finished case is written whole to ``OUT/chunks/case-NNNNN.json``
with the run's fingerprint (laws, arms, poses, seed, options, MuJoCo substeps, :data:`BENCH_FORMAT`,
versions); a rerun into the same folder reads
the cases already there and computes the rest, so a killed run continues where it stopped. The folder is
locked for the run (:func:`selfmotion.atlases.lock.locked_folder`).
"""

from __future__ import annotations

import hashlib
import json
import time
from collections import OrderedDict
from concurrent.futures import as_completed
from dataclasses import asdict
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..errors import InvalidInputError
from ..curves.curve import SelfMotionCurve
from ..robots.base import Arm
from .laws import DEFAULT_LAWS, check_laws, control_rate
from .options import SMOKE_OPTIONS, BenchOptions
from .poses import sample_poses
from .results import BenchResult, versions
from .metrics import run_case, timed_trace
from ..io import write_bytes
from ..atlases.lock import locked_folder
from .._progress import progress_bar
from ..atlases.engines import WorkerLostError, is_lost_worker, open_engine

#: The default arms: Panda, xArm 7, TIAGo and Baxter (four 7-DOF catalog arms).
DEFAULT_ARMS = ("panda", "xarm7", "tiago", "baxter")
#: The smoke bench: 2 laws x 2 arms x 2 poses, short runs (CI, under a minute).
SMOKE_LAWS = ("isaaclab-osc", "robosuite-osc")
SMOKE_ARMS = ("panda", "baxter")
CHUNKS = "chunks"
#: The tests' definition, in every chunk's fingerprint: bump it when a test changes, so that a rerun recomputes.
BENCH_FORMAT = 4

_WORKER_ARMS: dict[str, Arm] = {}
#: This worker's latest traces, keyed by arm and pose: the cases come pose by pose (every law of a pose in a
#: row), so a worker traces each pose's curve once, not once per law; each keeps its trace's wall time.
_WORKER_CURVES: OrderedDict[tuple[str, tuple[float, ...]], tuple[SelfMotionCurve, float]] = OrderedDict()
WORKER_CURVES = 4


def _arm(name: str) -> Arm:
    arm = _WORKER_ARMS.get(name)
    if arm is None:
        from ..robots.catalog import load

        arm = _WORKER_ARMS[name] = load(name)
    return arm


def compute_case(arm_name: str, law: str, pose: int, q: list[float], options: BenchOptions) -> list[dict[str, Any]]:
    """One case in this (worker) process: its rows as dictionaries."""

    arm, key = _arm(arm_name), (arm_name, tuple(q))
    traced = _WORKER_CURVES.get(key)
    if traced is None:
        traced = _WORKER_CURVES[key] = timed_trace(arm, np.asarray(q, dtype=float))
        while len(_WORKER_CURVES) > WORKER_CURVES:
            _WORKER_CURVES.popitem(last=False)
    return [asdict(row) for row in run_case(arm, law, pose, np.asarray(q, dtype=float), options, traced)]


def _fingerprint(spec: dict[str, Any]) -> str:
    return hashlib.sha256(json.dumps(spec, sort_keys=True).encode()).hexdigest()[:16]


def _case_path(out: Path, index: int) -> Path:
    return out / CHUNKS / f"case-{index:05d}.json"


def _read_case(path: Path, fingerprint: str) -> list[dict[str, Any]] | None:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(data, dict) or data.get("fingerprint") != fingerprint:
        return None
    rows = data.get("rows")
    return rows if isinstance(rows, list) else None


def _write_case(path: Path, fingerprint: str, rows: list[dict[str, Any]]) -> None:

    text = json.dumps({"fingerprint": fingerprint, "rows": rows}, allow_nan=True)
    write_bytes(path, text.encode(), clean=False)


def nullspace_bench(laws: Sequence[str] = DEFAULT_LAWS, arms: Sequence[str] = DEFAULT_ARMS, poses: int = 25, *,
                    seed: int = 0, options: BenchOptions | None = None, out: str | Path | None = None,
                    executor: Any = None, scheduler: Any = None, workers: int | None = None,
                    progress: bool | None = None, smoke: bool = False) -> BenchResult:
    """The null-space benchmark (issue 22): ``laws`` x ``arms`` x ``poses`` cases, every test of each.

    Args:
        laws: controller names (default the six published presets, ``torque-min`` and ``stabilized``).
        arms: catalog names of 7-DOF arms with one degree of redundancy.
        poses: poses per arm (:func:`~selfmotion.bench.poses.sample_poses`).
        seed: the pose seed (written in every row).
        options: the tests' durations (:class:`BenchOptions`).
        out: a folder for resumable chunks (None: keep nothing, compute everything).
        executor: as :func:`selfmotion.atlases.atlas`: ``"serial"``, ``"process"`` (default), a Dask address or an
            Executor.
        scheduler: a Dask scheduler (address, Client or cluster), as :func:`selfmotion.atlases.atlas`.
        workers: processes of the local pool (default: all cores).
        progress: a bar over the cases (None: on a terminal).
        smoke: the smoke bench (2 laws x 2 arms x 2 poses, short runs), overriding laws, arms, poses, options.
    """
    from ..robots.catalog import load

    if smoke:
        laws, arms, poses, options = SMOKE_LAWS, SMOKE_ARMS, 2, SMOKE_OPTIONS
    chosen_laws = check_laws(laws)
    chosen_arms = tuple(arms)
    if not chosen_arms or len(set(chosen_arms)) != len(chosen_arms):
        raise InvalidInputError("give at least one arm, each once (e.g. panda xarm7)")
    if not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InvalidInputError(f"seed must be a non-negative integer, got {seed!r}")
    settings = options or BenchOptions()
    cases: list[tuple[str, str, int, list[float]]] = []
    for arm_index, name in enumerate(chosen_arms):
        arm = load(name)
        if arm.n - arm.m != 1:
            raise InvalidInputError(f"the bench needs one degree of redundancy; {name} has {arm.n - arm.m}")
        for pose, q in enumerate(sample_poses(arm, poses, int(seed), arm_index)):
            cases.extend((name, law, pose, q.tolist()) for law in chosen_laws)
    substeps = {arm: {law: settings.substeps(arm, control_rate(law)) for law in chosen_laws} for arm in chosen_arms}
    spec = {"laws": chosen_laws, "arms": chosen_arms, "cases": cases, "seed": int(seed), "format": BENCH_FORMAT,
            "options": settings.to_dict(), "substeps": substeps, "versions": versions()}
    fingerprint = _fingerprint(spec)
    started = time.perf_counter()
    folder = None if out is None else Path(out)
    results: dict[int, list[dict[str, Any]]] = {}
    if folder is None:
        return _compute(cases, list(range(len(cases))), results, None, fingerprint, settings, executor, scheduler,
                        workers, progress, spec, started, 0)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / CHUNKS).mkdir(exist_ok=True)
    with locked_folder(folder):
        for index in range(len(cases)):
            rows = _read_case(_case_path(folder, index), fingerprint)
            if rows is not None:
                results[index] = rows
        pending = [i for i in range(len(cases)) if i not in results]
        return _compute(cases, pending, results, folder, fingerprint, settings, executor, scheduler, workers,
                        progress, spec, started, len(results))


def _compute(cases: list[tuple[str, str, int, list[float]]], pending: list[int], results: dict[int, Any],
             folder: Path | None, fingerprint: str, settings: BenchOptions, executor: Any, scheduler: Any,
             workers: int | None, progress: bool | None, spec: dict[str, Any], started: float,
             resumed: int) -> BenchResult:

    def done(index: int, rows: list[dict[str, Any]]) -> None:
        results[index] = rows
        if folder is not None:
            _write_case(_case_path(folder, index), fingerprint, rows)
        bar.update(1)

    bar = progress_bar(len(cases), progress, desc="null-space bench", unit="case", initial=len(results))
    failed = True
    engine = open_engine(executor, scheduler, workers, max(1, len(pending))) if pending else None
    try:
        if engine is None or engine.executor is None:
            for index in pending:
                done(index, compute_case(*cases[index], settings))
        else:
            futures = {engine.executor.submit(compute_case, *cases[index], settings): index for index in pending}
            for future in as_completed(futures):
                done(futures[future], future.result())
        failed = False
    except Exception as exc:
        if is_lost_worker(exc):
            raise WorkerLostError("a bench worker died; rerun into the same folder to resume") from exc
        raise
    finally:
        bar.close()
        if engine is not None:
            engine.close(failed)
    rows = [row for index in range(len(cases)) for row in results[index]]
    return BenchResult.from_rows(rows, cases, spec, resumed=resumed, wall_seconds=time.perf_counter() - started,
                                 engine="serial" if engine is None else engine.description)

#!/usr/bin/env python
"""Panda atlases: the time per traced loop and the targets per second per worker (1 vs 2 workers).

    python benchmarks/panda_atlas.py                 # 7 repeats of the loop, 32 atlas targets
    python benchmarks/panda_atlas.py --targets 8 --repeats 3

Loop: ``selfmotion.trace(panda, READY)`` (continuation, kinetics at every
sample, landmarks) and the continuation alone, next to its peer, one
kinetics evaluation of the same samples: ``kinetics(panda, curve.q)`` (the
batched call) and ``[kinetics(panda, q) for q in curve.q]`` (their ratio is
about 1 where the batched call is a per-configuration loop inside). Targets: the
poses of random configurations inside the joint limits (seed 0, all
reachable), each analysed with the atlas defaults (24 inverse-kinematics seeds,
every distinct loop traced); each worker count runs on a process pool that
is started and warmed up (imports, the arm unpickled) before the timed run.
One thread per library. The machine's load average is printed: on a shared
machine the 2-worker speed-up is bounded by the idle cores.
"""

from __future__ import annotations

import os
import sys

if __name__ == "__main__":
    for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[_name] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from typing import Any, Callable  # noqa: E402

import numpy as np  # noqa: E402

import selfmotion as sm  # noqa: E402
from selfmotion.atlases import atlas  # noqa: E402
from selfmotion.curves.continuation import follow_curve  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from harness import machine_busy  # noqa: E402

READY = np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])


def median_time(function: Callable[[], object], repeats: int) -> float:
    """Median wall time of ``function``, s (one warm-up call first)."""
    return median_times(function, repeats)[0]


def median_times(function: Callable[[], object], repeats: int) -> tuple[float, float]:
    """Median wall time and median CPU time of this process per call, s (CPU time is less sensitive to load)."""
    function()  # warm-up
    walls, cpus = [], []
    for _ in range(repeats):
        start, cpu = time.perf_counter(), time.process_time()
        function()
        walls.append(time.perf_counter() - start)
        cpus.append(time.process_time() - cpu)
    return statistics.median(walls), statistics.median(cpus)


def reachable_poses(arm: sm.UrdfArm, count: int, rng_seed: int = 0) -> np.ndarray:
    """Poses (count, 4, 4) of random configurations inside the joint limits."""
    rng = np.random.default_rng(rng_seed)
    lower, upper = arm.limits.lower, arm.limits.upper
    return np.array([arm.task(lower + (upper - lower) * rng.random(arm.n)) for _ in range(count)])


def atlas_seconds(arm: sm.UrdfArm, targets: np.ndarray, workers: int) -> tuple[float, Any]:
    """Wall time of the atlas of ``targets`` on a warmed-up pool of ``workers`` processes."""
    import concurrent.futures as futures
    import multiprocessing

    with futures.ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        atlas(arm, targets[: 2 * workers], executor=pool, chunk_size=1, progress=False)  # warm-up
        start, busy = time.perf_counter(), machine_busy()
        result = atlas(arm, targets, executor=pool, chunk_size=1, progress=False)
        seconds, busy_after = time.perf_counter() - start, machine_busy()
    if busy is not None and busy_after is not None:
        idle = max(0.0, (os.cpu_count() or 1) * seconds - (busy_after - busy))
        print(f"  (during the {workers}-worker run the machine's CPUs were idle {idle:.1f} of "
              f"{(os.cpu_count() or 1) * seconds:.1f} CPU s)")
    return seconds, result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=7, help="repeats of each loop case (the median is printed)")
    parser.add_argument("--targets", type=int, default=32, help="atlas targets per worker-count run")
    args = parser.parse_args(argv)
    panda = sm.load("panda")
    curve = sm.trace(panda, READY)
    target = panda.task(READY)
    print(f"load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores; python {sys.version.split()[0]}")
    print(f"ready-pose loop: {curve.samples} samples, {curve.length:.3f} rad, closed {curve.closed}")
    trace_s, trace_cpu = median_times(lambda: sm.trace(panda, READY), args.repeats)
    follow_s = median_time(lambda: follow_curve(panda, READY, target), args.repeats)
    # The ready-pose loop leaves the joint limits (the trace records within_limits): no warnings here.
    batch_s = median_time(lambda: sm.kinetics(panda, curve.q, joint_limits="ignore"), args.repeats)
    loop_s = median_time(lambda: [sm.kinetics(panda, q, joint_limits="ignore") for q in curve.q], args.repeats)
    print(f"  trace (whole loop)                 {trace_s * 1e3:8.1f} ms   target < 100 ms "
          f"(CPU time {trace_cpu * 1e3:.1f} ms)")
    print(f"  continuation alone                 {follow_s * 1e3:8.1f} ms")
    print(f"  kinetics(panda, curve.q)           {batch_s * 1e3:8.1f} ms   (batched call)")
    print(f"  [kinetics(panda, q) for q in ...]  {loop_s * 1e3:8.1f} ms   (batched / loop {batch_s / loop_s:.2f}: "
          "about 1 where the batch is a loop inside)")
    print(f"  trace / batched kinetics           {trace_s / batch_s:8.1f} x    target <= 30 x")
    print(f"  trace / looped kinetics            {trace_s / loop_s:8.1f} x")

    targets = reachable_poses(panda, args.targets)
    cpu = time.process_time()
    atlas(panda, targets, executor="serial", progress=False)
    cpu = time.process_time() - cpu
    print(f"atlas in this process: {len(targets)} targets in {cpu:.2f} CPU s = {len(targets) / cpu:.2f} targets per "
          f"CPU second ({3600 * len(targets) / cpu:.0f} per CPU hour; a worker's rate on an idle core)")
    rates = {}
    tables = []
    for workers in (1, 2):
        seconds, result = atlas_seconds(panda, targets, workers)
        rates[workers] = len(targets) / seconds
        tables.append(result)
        counts = result.status_counts()
        loops = sum(row.curves for row in result.results)
        print(f"atlas, {workers} worker{'s' if workers > 1 else ' '}: {len(targets)} targets ({counts}, {loops} loops) "
              f"in {seconds:6.2f} s = {rates[workers]:5.2f} targets/s = {rates[workers] / workers:5.2f} per worker "
              f"({3600 * rates[workers] / workers:6.0f} per hour per worker)")
    same = all(a == b for a, b in zip(tables[0].results, tables[1].results))
    print(f"  speed-up 2 vs 1 workers            {rates[2] / rates[1]:8.2f} x    target >= 1.7 x; "
          f"same rows: {same}")
    return 0


if __name__ == "__main__":
    sys.exit(main())

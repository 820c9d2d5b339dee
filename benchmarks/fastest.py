#!/usr/bin/env python
"""Wall time of the time-optimal self-motion (selfmotion.fastest_self_motion, toppra underneath).

    python benchmarks/fastest.py              # 7 repeats of each case
    python benchmarks/fastest.py --repeats 3

Cases: the Panda holding the pose of its ready configuration, half a self-motion
loop under the URDF's effort and velocity limits with gravity, 1000 grid points
(the curve traced once beforehand; then once more with the tracing included),
and the paper's arm from E1 to E2 on its x = 2.00 m curve under 30/20/10 N m.
Prints the median and the spread of the repeats. One thread per library, as in
run.py.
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
from typing import Callable  # noqa: E402

import numpy as np  # noqa: E402

import selfmotion as sm  # noqa: E402

READY = np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])
GRID = 1000


def timed(function: Callable[[], object], repeats: int) -> tuple[list[float], object]:
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return times, result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=7, help="repeats of each case (the median is printed)")
    args = parser.parse_args(argv)
    panda = sm.load("panda")
    panda_curve = sm.trace(panda, READY)
    paper = sm.load("planar3")
    paper_curve = sm.trace(paper, target=[2.0, 0.0])
    e1, e2 = paper_curve.stable_points[:2]
    sm.fastest_self_motion(panda, panda_curve, distance=panda_curve.length / 2, grid_points=100)  # imports, warm-up
    cases = [
        ("panda half loop, 1000 grid points (curve traced before)",
         lambda: sm.fastest_self_motion(panda, panda_curve, distance=panda_curve.length / 2, grid_points=GRID)),
        ("panda half loop, 1000 grid points, tracing included",
         lambda: sm.fastest_self_motion(panda, READY, distance=sm.trace(panda, READY).length / 2, grid_points=GRID)),
        ("paper's arm E1 -> E2, 1000 grid points (curve traced before)",
         lambda: sm.fastest_self_motion(paper, paper_curve, e1.arc_length, e2.arc_length,
                                        torque_limit=[30.0, 20.0, 10.0], grid_points=GRID)),
    ]
    print(f"# selfmotion.fastest_self_motion, {args.repeats} repeats each, cpu count {os.cpu_count()}")
    print(f"{'case':62s} {'median s':>9s} {'min s':>8s} {'max s':>8s}  result")
    for name, function in cases:
        times, motion = timed(function, args.repeats)
        print(f"{name:62s} {statistics.median(times):9.4f} {min(times):8.4f} {max(times):8.4f}  "
              f"time {motion.duration:.6f} s, {motion.samples} samples")  # type: ignore[attr-defined]
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""How the time of ``selfmotion.fastest`` converges with the grid step, and what the automatic grid gives.

Run: ``PYTHONPATH=src python benchmarks/fastest_grid.py`` (about a minute on one core).
The paper's arm on its x = 2.00 m curve under 30/20/10 N m: one lap against a
20000-interval grid, then 50 laps with the automatic grid against twice as fine.
The numbers quoted in ``selfmotion.fastest.sizing`` come from this script.
"""

from __future__ import annotations

import time

import numpy as np

import selfmotion as sm
from selfmotion.fastest import fastest_self_motion


def main() -> None:
    arm = sm.load("planar3")
    curve = sm.trace(arm, target=[2.0, 0.0])
    limits = np.array([30.0, 20.0, 10.0])
    reference = fastest_self_motion(arm, curve, loop=True, torque_limit=limits, grid_points=20000).duration
    print(f"one lap ({curve.length:.6g} rad): {reference:.9g} s with 20000 intervals")
    for points in (4000, 1000, 400, 200, 142):
        motion = fastest_self_motion(arm, curve, loop=True, torque_limit=limits, grid_points=points)
        print(f"  {points:6d} intervals, step {curve.length / points:.4f} rad: {motion.duration:.9g} s "
              f"({100 * (motion.duration / reference - 1):+.3f} %)")
    laps = 50 * curve.length
    start = time.perf_counter()
    automatic = fastest_self_motion(arm, curve, distance=laps, torque_limit=limits)
    elapsed = time.perf_counter() - start
    fine = fastest_self_motion(arm, curve, distance=laps, torque_limit=limits, grid_points=2 * (automatic.samples - 1))
    print(f"50 laps: automatic grid {automatic.samples - 1} intervals ({elapsed:.1f} s) {automatic.duration:.9g} s, "
          f"twice as fine {fine.duration:.9g} s ({100 * (automatic.duration / fine.duration - 1):+.3f} %)")


if __name__ == "__main__":
    main()

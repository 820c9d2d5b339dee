"""Compare redundancy schemes from an unstable start (the paper's point F, Fig. 7).

Run: python examples/compare_schemes.py
"""

import numpy as np

import selfmotion as sm

arm = sm.load("planar3")
curve = sm.trace(arm, target=[2.0, 0.0])
start = curve.unstable_points[0]
# F is a ridge: torque minimization speeds up a self-motion leaving it in either direction.
for direction in ("+", "-"):
    print(f"start at {start.label}: q = {np.round(start.q, 4).tolist()} rad, moving {direction} at 1 rad/s")
    qd0 = sm.initial_self_motion(arm, start.q, 1.0, direction)
    for scheme in ("pseudoinverse", "torque-min", "stabilized", "null-space-damping"):
        run = sm.simulate(arm, start.q, qd0, scheme=scheme, duration=4.0, speed_cap=10.0)
        print(f"  {scheme:19s} {run.status:9s} final t = {run.final_time:5.2f} s  speed {run.speed[-1]:7.3f} rad/s  "
              f"peak torque {run.torque_norm.max():8.2f} N m  tip error {run.max_task_error:.1e}"
              + (f"  ({run.reason})" if run.reason else ""))

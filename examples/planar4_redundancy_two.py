"""A custom planar 4-link arm with a tip-position task: redundancy r = 2.

The self-motion is a surface; the growth rate of torque minimization is a
cubic form on the circle of null-space directions, odd, so the unstable
directions are the mirror images of the stable ones.

Run: python examples/planar4_redundancy_two.py
"""

import numpy as np

import selfmotion as sm

arm = sm.PlanarArm(lengths=[1.0, 0.8, 0.6, 0.4], masses=[10.0, 8.0, 6.0, 4.0], name="planar4-custom")
q = np.array([0.4, -0.9, 1.1, 0.7])

worst = sm.most_unstable_direction(arm, q)
print(f"{arm.name}: n = {arm.n}, m = {arm.m}, r = {arm.n - arm.m}")
print(f"most unstable null-space direction a* = {np.round(worst.direction, 4)}, joint velocity {np.round(worst.velocity, 4)}")
print(f"  growth rate a^T N^T qdd_H = {worst.rate:.4f} per (rad/s)^2 (its mirror -a* decays at the same rate)")

form = sm.growth_rate_form(arm, q, worst.null_basis)
angles = np.linspace(0, 2 * np.pi, 3601)
rates = form(np.stack([np.cos(angles), np.sin(angles)], axis=1))
print(f"  dense check over 3601 directions: max {rates.max():.4f}, min {rates.min():.4f}; "
      f"unstable on {100 * np.mean(rates > 0):.1f}% of directions")

along = sm.directional_kinetics(arm, q, worst.direction, worst.null_basis)
print(f"  sustaining torque along a*: {np.round(along.sustaining_torque, 3)} N m per (rad/s)^2")

run = sm.simulate(arm, q, 1.0 * worst.velocity, scheme="torque-min", duration=2.0, speed_cap=20.0)
print(f"torque minimization from 1 rad/s along a*: {run.status}, speed {run.speed[0]:.3f} -> {run.speed[-1]:.3f} rad/s "
      f"in {run.final_time:.2f} s" + (f" ({run.reason})" if run.reason else ""))

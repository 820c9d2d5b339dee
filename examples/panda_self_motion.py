"""Franka Panda holding a pose: is a null-space motion physically achievable, and is torque minimization stable?

Run: python examples/panda_self_motion.py
"""

import numpy as np

import selfmotion as sm

panda = sm.load("panda")  # 7 joints, fingers locked, task = full 6D pose of the tip
q = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.7])

k = sm.kinetics(panda, q)
print(f"{panda.name}: n = {panda.n}, task m = {panda.m}, redundancy r = {panda.n - panda.m}")
print("null vector u             ", np.round(k.null_vector, 4))
print("sustaining torque t (N m per (rad/s)^2)", np.round(k.sustaining_torque, 4))
print("gravity torque g (N m)    ", np.round(k.torque_gravity, 3))
print(f"radius of curvature       {k.radius_of_curvature:.4f} rad")
print(f"torque minimization slows travel along '{k.slowed_direction}' here (k = {k.speed_decay_rate:+.4f} 1/rad)")
print("largest sustainable self-motion speed (rad/s):")
for name in ("torque", "torque_without_gravity", "velocity", "overall"):
    print(f"  {name:24s} {getattr(k.max_speed, name):.4f}")

curve = sm.trace(panda, q)
plus, minus = sm.lap_speed_factors(curve)
print(f"self-motion loop: length {curve.length:.4f} rad, closed {curve.closed}, pose error {curve.max_task_error:.1e}")
print(f"  {len(curve.stable_points)} stable (E) and {len(curve.unstable_points)} unstable (F) points; "
      f"{100 * curve.summary()['within_limits_fraction']:.0f}% of the loop is inside the joint limits")
print(f"  torque minimization multiplies the speed per lap by {plus:.4f} along +u and {minus:.4f} along -u")
advice = sm.reduce_or_wait(curve, 0.0, "+")
if advice.reduce_now:
    print("  moving along +u here: torque minimization can reduce speed and torque now")
else:
    print(f"  moving along +u here: wait {advice.distance_to_stable:.3f} rad of arc before reducing the speed")

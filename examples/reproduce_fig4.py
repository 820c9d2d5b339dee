"""Reproduce the paper's Fig. 4: the torque to sustain a 1 rad/s self-motion around the x = 2 m curve.

Run: python examples/reproduce_fig4.py [OUTPUT_DIR]
"""

import sys
from pathlib import Path

import numpy as np

import selfmotion as sm
from selfmotion.plotting import plot_curve_kinetics

out = Path(sys.argv[1] if len(sys.argv) > 1 else "example-output")
arm = sm.load("planar3")  # three 1 m, 10 kg rods in a horizontal plane
curve = sm.trace(arm, target=[2.0, 0.0])

print(f"x = 2.00 m curve: length {curve.length:.4f} rad, closed: {curve.closed}, task error {curve.max_task_error:.1e}")
for mark in curve.curvature_extrema[:4]:
    print(f"  {mark.label}: {mark.kind:14s} arc {mark.arc_length:6.3f} rad, |kappa| = {mark.value:.4f} 1/rad, "
          f"rho = {1 / mark.value:.3f} rad, q = {np.round(mark.q, 3).tolist()}")
torque = np.linalg.norm(curve.kinetics.sustaining_torque, axis=1)
inertial = np.linalg.norm(curve.kinetics.torque_inertial, axis=1)
print(f"  torque at 1 rad/s: {torque.min():.3f} .. {torque.max():.3f} N m "
      f"(inertial part alone up to {inertial.max():.3f} N m: Coriolis terms partly cancel it)")

figure = plot_curve_kinetics(curve, speed=1.0)
out.mkdir(parents=True, exist_ok=True)
path = out / "fig4.png"
figure.savefig(path, dpi=150, bbox_inches="tight")
print(f"wrote {path}")

"""The fastest self-motion: how quickly can the elbow swing from here to there while the tip stays still?

Two time-optimal self-motions (toppra on the curve's exact torque coefficients):

1. the paper's arm on its x = 2.00 m curve, from one stable point E to the next along +u,
   from rest to rest under joint torque limits of 30, 20 and 10 N m (horizontal plane);
2. the Franka Panda holding the pose of its ready configuration, half a loop of its
   self-motion, under the URDF's effort and velocity limits, with gravity.

Run: python examples/fastest_self_motion.py [FOLDER]   (FOLDER: where to write the two figures)
"""

import sys
from pathlib import Path

import numpy as np

import selfmotion as sm


def report(name: str, motion: sm.FastestSelfMotion) -> None:
    print(f"{name}: {motion.distance:.4f} rad of self-motion in {motion.duration:.4f} s "
          f"(peak speed {motion.speed.max():.3f} rad/s, tip error {motion.max_task_error:.1e})")
    print(f"  best constant speed {motion.constant_speed:.4f} rad/s: {motion.cruise_duration:.4f} s if it could start "
          f"at that speed, {motion.constant_speed_duration:.4f} s with the same time-optimal ramps")
    if motion.pseudoinverse_duration is not None:
        print(f"  pseudoinverse at the velocity limits alone: {motion.pseudoinverse_speed:.4f} rad/s, "
              f"{motion.pseudoinverse_duration:.4f} s, needing {motion.pseudoinverse_torque_ratio:.3f} x the torque limit")
    ratios = [f"torque {motion.max_torque_ratio:.6f}"]
    if motion.max_velocity_ratio is not None:
        ratios.append(f"velocity {motion.max_velocity_ratio:.6f}")
    print("  largest |value| / limit: " + ", ".join(ratios))
    for item in motion.active_constraints():
        spans = ", ".join(f"{a:.2f}..{b:.2f}" for a, b in item["travelled"])
        print(f"  {item['limit']} limit of joint {item['joint']} active at arc {spans} rad")


folder = Path(sys.argv[1]) if len(sys.argv) > 1 else None

paper = sm.load("planar3")
curve = sm.trace(paper, target=[2.0, 0.0])
e1, e2 = curve.stable_points[:2]
swing = sm.fastest_self_motion(paper, curve, e1.q, e2.q, "+", torque_limit=[30.0, 20.0, 10.0])
report(f"paper's arm, x = 2.00 m, {e1.label} to {e2.label}", swing)

panda = sm.load("panda")
ready = np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])
loop = sm.trace(panda, ready)
half = sm.fastest_self_motion(panda, loop, distance=loop.length / 2)  # effort and velocity limits of the URDF
report("Panda, half a self-motion loop from the ready pose", half)

if folder is not None:
    import matplotlib.pyplot as plt

    from selfmotion.plotting import plot_fastest

    for motion, name in ((swing, "fastest_paper.png"), (half, "fastest_panda.png")):
        figure = plot_fastest(motion)
        figure.savefig(folder / name, dpi=120, bbox_inches="tight")
        plt.close(figure)
    print(f"figures written to {folder}")

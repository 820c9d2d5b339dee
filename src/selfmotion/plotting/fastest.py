"""The time-optimal self-motion: speed against arc length, and torques against time."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..fastest import FastestSelfMotion


def plot_fastest(motion: FastestSelfMotion, title: str | None = None) -> Any:
    """Two panels: the path speed (rad/s) against arc length with the maximum-velocity curve and the best
    constant speed; the joint torques (N m) against time with the torque limits (dashed). Returns the figure."""
    import matplotlib.pyplot as plt

    figure, (top, bottom) = plt.subplots(2, 1, figsize=(7.0, 6.5), constrained_layout=True)
    ceiling = float(np.max(motion.speed)) * 1.6
    # Wide and light, under the profile: where the profile rides on it, both stay visible.
    top.plot(motion.travelled, np.minimum(motion.max_speed_curve, ceiling), color="0.75", linewidth=4.0,
             solid_capstyle="butt", label="maximum-velocity curve")
    top.plot(motion.travelled, motion.speed, color="black", linewidth=1.6, label=f"time-optimal ({motion.duration:.4g} s)")
    top.axhline(motion.constant_speed, color="tab:blue", linewidth=1.0, linestyle=":",
                label=f"best constant speed {motion.constant_speed:.3g} rad/s")
    top.set_xlabel("arc length along the self-motion curve (rad)")
    top.set_ylabel("path speed |qd| (rad/s)")
    top.set_xlim(motion.travelled[0], motion.travelled[-1])
    top.set_ylim(0.0, ceiling)
    top.grid(True, alpha=0.3)
    top.legend(loc="upper right", fontsize=8, frameon=False)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for joint in range(motion.torque.shape[1]):
        color = colors[joint % len(colors)]
        bottom.plot(motion.t, motion.torque[:, joint], color=color, linewidth=1.3, label=f"joint {joint + 1}")
        if motion.torque_limit is not None:
            for sign in (1.0, -1.0):
                bottom.axhline(sign * motion.torque_limit[joint], color=color, linewidth=0.8, linestyle="--")
    bottom.set_xlabel("time (s)")
    bottom.set_ylabel("joint torque (N m)")
    bottom.set_xlim(motion.t[0], motion.t[-1])
    bottom.grid(True, alpha=0.3)
    bottom.legend(loc="best", fontsize=8, framealpha=0.8, ncol=2)
    figure.suptitle(title or f"Fastest self-motion of {motion.arm_name}: {motion.distance:.3g} rad in {motion.duration:.4g} s")
    return figure

"""Fig. 4 of the paper: acceleration, inertial torque and total torque around one curve."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..curves.curve import SelfMotionCurve


def plot_curve_kinetics(curve: SelfMotionCurve, speed: float = 1.0, title: str | None = None) -> Any:
    """Three stacked panels against arc length at self-motion speed ``speed`` rad/s.

    Acceleration norm ``s^2 |kappa|`` (rad/s^2; = 1/rho at 1 rad/s), inertial
    torque norm ``s^2 |H kappa|`` and total torque norm ``|s^2 t + g|`` (N m),
    with the curvature extremes (A..D) marked; the inertial torque is repeated
    faintly under the total, to show the part the Coriolis/centrifugal torque
    cancels. Returns the Matplotlib figure.
    """
    import matplotlib.pyplot as plt

    kin = curve.kinetics
    if kin is None:
        raise ValueError("a single-point curve has no kinetics to plot")
    arc = curve.arc_length
    s2 = speed**2
    panels = [
        ("acceleration norm\n(rad/s$^2$)", s2 * np.linalg.norm(kin.curvature, axis=-1)),
        ("inertial torque norm\n(N m)", s2 * np.linalg.norm(kin.torque_inertial, axis=-1)),
        ("total torque norm\n(N m)", np.linalg.norm(s2 * kin.sustaining_torque + kin.torque_gravity, axis=-1)),
    ]
    figure, axes = plt.subplots(3, 1, sharex=True, figsize=(7.0, 6.5), constrained_layout=True)
    # The inertial torque, faint under the total, shows how much the Coriolis/centrifugal part cancels.
    axes[-1].plot(arc, panels[1][1], color="0.65", linewidth=1.0, linestyle="--", label="inertial part alone")
    for axis, (label, values) in zip(axes, panels):
        axis.plot(arc, values, color="black", linewidth=1.4)
        axis.set_ylabel(label)
        axis.set_ylim(bottom=0.0, top=1.12 * float(np.max(values)))
        axis.grid(True, alpha=0.3)
        for mark in curve.curvature_extrema:
            axis.axvline(mark.arc_length, color="0.6", linewidth=0.8, linestyle="--")
    axes[-1].set_ylim(top=1.12 * float(max(np.max(panels[1][1]), np.max(panels[2][1]))))
    axes[-1].legend(loc="upper right", fontsize=8, frameon=False)
    top = axes[0]
    for mark in curve.curvature_extrema:
        top.annotate(mark.label, (mark.arc_length, 1.0), xycoords=("data", "axes fraction"),
                     xytext=(0, 3), textcoords="offset points", ha="center", va="bottom", fontsize=10, fontweight="bold")
    axes[-1].set_xlabel("arc length along the self-motion curve (rad)")
    axes[-1].set_xlim(arc[0], arc[-1])
    target = np.round(np.asarray(curve.target, dtype=float), 3).tolist() if np.ndim(curve.target) <= 1 else "pose"
    figure.suptitle(title or f"Sustaining a self-motion of {speed:g} rad/s, tip at {target}", y=1.04)
    return figure

"""The self-motion mode of a controller along a curve: ``V(sigma)``, its equilibria and basins, the arm at each.

Top: the posture potential ``V(sigma)`` (J) against arc length (rad), stable equilibria (minima) as filled
circles, unstable ones (maxima, cusps where the angle wraps) as open ones, each stable one's basin shaded,
the stretches outside the joint position limits hatched grey, and the start as a vertical line. Below: the
arm at each stable equilibrium (its skeleton, joint frames to tip, in 3D; in the plane for a planar arm).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..nullspace.results import NullspaceMode

#: Stable equilibria drawn with the arm (the first ones by arc length).
MAX_ARMS = 4


def _outside_spans(mode: NullspaceMode) -> list[tuple[float, float]]:
    inside = mode.curve.arm.limits.within_position(mode.q)
    spans, start = [], None
    for sigma, ok in zip(mode.arc_length, inside):
        if not ok and start is None:
            start = sigma
        elif ok and start is not None:
            spans.append((float(start), float(sigma)))
            start = None
    if start is not None:
        spans.append((float(start), float(mode.arc_length[-1])))
    return spans


def plot_nullspace_mode(mode: NullspaceMode, *, title: str | None = None) -> Any:
    """The figure described in the module docstring (Matplotlib), returned."""
    import matplotlib.pyplot as plt

    stable = [m for m in mode.modes][:MAX_ARMS]
    columns = max(len(stable), 1)
    figure = plt.figure(figsize=(max(8.0, 2.6 * columns), 7.0))
    grid = figure.add_gridspec(2, columns, height_ratios=[1.3, 1.0], hspace=0.45)
    axes = figure.add_subplot(grid[0, :])
    sigma, V = mode.arc_length, mode.potential
    axes.plot(sigma, V, color="C0", linewidth=1.6, label="$V(\\sigma)$, posture potential")
    if mode.gravity_potential is not None:
        axes.plot(sigma, mode.gravity_potential, color="C2", linewidth=1.0, linestyle="--",
                  label="gravity part (not compensated)")
    for lo, hi in _outside_spans(mode):
        axes.axvspan(lo, hi, color="0.85", hatch="//", linewidth=0, zorder=0)
    axes.axvspan(0, 0, color="0.85", hatch="//", label="outside the joint limits")
    low, high = float(sigma[0]), float(sigma[-1])
    for index, m in enumerate(mode.modes):
        lo, hi = m.basin
        spans = [(lo, hi)] if lo < hi else [(lo, high), (low, hi)]
        for a, b in spans:
            axes.axvspan(max(a, low), min(b, high), color=f"C{1 + index % 8}", alpha=0.12, linewidth=0)
    for e in mode.equilibria:
        value = float(np.interp(e.arc_length, sigma, V))
        axes.plot([e.arc_length], [value], "o", markersize=7, color="C3" if e.stable else "white",
                  markeredgecolor="C3", zorder=5)
    axes.plot([], [], "o", color="C3", label="stable equilibrium (min)")
    axes.plot([], [], "o", color="white", markeredgecolor="C3", label="unstable (max / wrap)")
    axes.axvline(mode.start_arc_length, color="k", linestyle=":", linewidth=1.0, label="start")
    axes.set_xlabel("arc length $\\sigma$ (rad)")
    axes.set_ylabel("$V$ (J)")
    axes.set_xlim(low, high)
    axes.legend(fontsize=8, loc="best")
    axes.set_title(title or f"{mode.curve.arm_name}: self-motion mode of {mode.controller}")
    if not stable:
        return figure
    from ..robot_view.frames import motion_frames

    frames = motion_frames(mode.curve.arm, np.array([m.equilibrium.q for m in stable]))
    skeleton = frames.joint_positions
    for index, m in enumerate(stable):
        e = m.equilibrium
        label = (f"$\\sigma$={e.arc_length:.3g}  k={e.stiffness:.3g}\n$\\zeta$={m.damping_ratio:.2g}  "
                 f"$t_s$={m.settle_time:.2g} s")
        if frames.planar:
            ax = figure.add_subplot(grid[1, index])
            points = np.vstack([[0.0, 0.0, 0.0], skeleton[index]])
            ax.plot(points[:, 0], points[:, 1], "-o", color=f"C{1 + index % 8}", markersize=3)
            ax.set_aspect("equal")
        else:
            ax = figure.add_subplot(grid[1, index], projection="3d")
            points = np.vstack([[0.0, 0.0, 0.0], skeleton[index]])
            ax.plot(points[:, 0], points[:, 1], points[:, 2], "-o", color=f"C{1 + index % 8}", markersize=3)
            span = float(np.max(np.ptp(points, axis=0))) or 1.0
            centre = points.mean(axis=0)
            for setter, c in zip((ax.set_xlim, ax.set_ylim, ax.set_zlim), centre):
                setter(c - span / 1.6, c + span / 1.6)
            ax.set_xticks([]), ax.set_yticks([]), ax.set_zticks([])
        ax.set_title(label, fontsize=8)
    return figure

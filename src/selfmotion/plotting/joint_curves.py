"""Self-motion curves drawn in 3D joint space: the paper's Figs. 2, 3 (:func:`plot_curve_family`) and 5
(:func:`plot_torque_reducing_direction`), in the view of :mod:`selfmotion.plotting.joint_view`.

Joint angles are shown in degrees, each wrapped to (-180, 180]; views are orthographic, given by the line of
sight ``d`` (the viewer at ``+d`` looks toward the origin; ``d = [3, 2, 1]`` is the paper's Fig. 3).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..curves.curve import SelfMotionCurve
from ..styles import DIRECTION_COLORS, VIEW_321, VIEW_OBLIQUE, segment_toward_plus, wrap_degrees, wrap_jumps
from ..typing import Array
from .joint_view import (DISPLAY_NOTE, FamilyMember, PointMark, draw_curve, draw_marks, finish_figure, joint_space_axes,
                         mark_handles, view_angles)


def plot_curve_family(members: Sequence[FamilyMember], *, direction: ArrayLike = VIEW_OBLIQUE,
                      marks: Sequence[PointMark] = (), title: str | None = None, axis_length: float = 90.0,
                      zoom: float = 1.0, legend: bool = True, label_distance: float = 5.0, cube: bool = True,
                      note: str | None = DISPLAY_NOTE, figsize: tuple[float, float] = (7.5, 7.0)) -> Any:
    """Self-motion curves of several targets in one orthographic joint-space view (Figs. 2 and 3).

    Args:
        members: the targets' curves and their styles.
        direction: line of sight (see :func:`view_angles`).
        marks: labelled points (singular configurations, curvature extremes, ...).
        title: figure title.
        axis_length: length of the drawn joint axes, deg.
        zoom: matplotlib box zoom.
        legend: add a legend of the members and of the mark kinds.
        label_distance: gap between a mark and its label, points.
        cube: draw the (-180, 180]^3 display box.
        note: a line of small print under the plot (None for none).

    Returns:
        the Matplotlib figure (its single 3D axes is ``figure.axes[0]``).
    """
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    view = view_angles(direction)
    figure = plt.figure(figsize=figsize)
    axes = joint_space_axes(figure, view, axis_length=axis_length, zoom=zoom, cube=cube)
    finish_figure(figure, title, note)
    handles = []
    for member in members:
        style = dict(color=member.color, linewidth=member.linewidth, linestyle=member.linestyle, zorder=3)
        for curve in member.curves:
            draw_curve(axes, curve, **style)
        handles.append(Line2D([], [], **{k: v for k, v in style.items() if k != "zorder"}, label=member.label))
    draw_marks(axes, marks, view, label_distance=label_distance)
    if legend and handles:
        axes.legend(handles=handles + mark_handles(marks), loc="upper left", bbox_to_anchor=(0.0, 1.0),
                    fontsize=8, frameon=False, title="tip at (x, 0)", title_fontsize=8)
    return figure


def direction_segments(curve: SelfMotionCurve) -> tuple[list[Array], list[bool]]:
    """Two-point segments (wrapped degrees) of a curve and, for each, whether the torque-reducing
    homogeneous acceleration ``-k u`` points along ``+u`` there (``k < 0``, mean of the two ends).

    Segments that straddle a wrap jump are dropped.
    """
    if curve.kinetics is None or curve.samples < 2:
        return [], []
    points = wrap_degrees(curve.q)
    keep = ~wrap_jumps(points)
    flags = segment_toward_plus(curve.kinetics.speed_decay_rate)
    segments = [points[i:i + 2] for i in np.nonzero(keep)[0]]
    return segments, [bool(flag) for flag in flags[keep]]


def merge_runs(segments: Sequence[Array], flags: Sequence[bool]) -> tuple[list[Array], list[bool]]:
    """Join consecutive two-point segments with the same flag (and a shared end) into polylines."""
    lines: list[Array] = []
    kinds: list[bool] = []
    for segment, flag in zip(segments, flags):
        if lines and kinds[-1] == flag and np.allclose(lines[-1][-1], segment[0]):
            lines[-1] = np.vstack([lines[-1], segment[1:]])
        else:
            lines.append(np.array(segment))
            kinds.append(flag)
    return lines, kinds


def plot_torque_reducing_direction(curves: Sequence[SelfMotionCurve], *, direction: ArrayLike = VIEW_321,
                                   marks: Sequence[PointMark] = (), title: str | None = None,
                                   axis_length: float = 90.0, zoom: float = 1.12, arrows_every: float = 1.2,
                                   label_distance: float = 4.0, cube: bool = False,
                                   note: str | None = DISPLAY_NOTE,
                                   figsize: tuple[float, float] = (8.5, 8.0)) -> Any:
    """The curves coloured by the direction of the torque-reducing homogeneous acceleration (Fig. 5).

    Blue where ``-k u`` points along ``+u`` (``k < 0``: travel along +u is
    sped up, unstable; travel along -u is slowed), orange where it points along
    ``-u`` (``k > 0``). Small arrowheads every ``arrows_every`` rad of arc show
    the way that acceleration points. Stable points E (where the arrows meet)
    and unstable points F (where they part) are given as ``marks``. The
    display box is off by default (these curves do not wrap) and the view
    zoomed in, to leave room for the labels.
    """
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Line3DCollection
    from matplotlib.lines import Line2D

    view = view_angles(direction)
    figure = plt.figure(figsize=figsize)
    axes = joint_space_axes(figure, view, axis_length=axis_length, zoom=zoom, cube=cube)
    finish_figure(figure, title, note, top=0.9)
    for curve in curves:
        if curve.is_point or curve.kinetics is None:
            draw_curve(axes, curve, color="black")
            continue
        segments, toward_plus = merge_runs(*direction_segments(curve))
        colors = [DIRECTION_COLORS[flag] for flag in toward_plus]
        axes.add_collection3d(Line3DCollection(segments, colors=colors, linewidths=1.6, zorder=3))
        _draw_direction_arrows(axes, curve, arrows_every)
    draw_marks(axes, marks, view, label_distance=label_distance, fontsize=7.5)
    handles = [
        Line2D([], [], color=DIRECTION_COLORS[True], linewidth=2.5, label="toward $+u$ ($k<0$)"),
        Line2D([], [], color=DIRECTION_COLORS[False], linewidth=2.5, label="toward $-u$ ($k>0$)"),
        *mark_handles([PointMark("", np.zeros(3), "stable"), PointMark("", np.zeros(3), "unstable")]),
    ]
    figure.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.955), ncol=4, fontsize=8,
                  frameon=False, title="torque-reducing homogeneous acceleration", title_fontsize=8,
                  columnspacing=1.2, handlelength=1.8)
    return figure


def _draw_direction_arrows(axes: Any, curve: SelfMotionCurve, spacing: float) -> None:
    """Arrowheads along the curve pointing the way of ``-k u`` (in wrapped degrees)."""
    kin = curve.kinetics
    if kin is None or spacing <= 0:
        return
    arcs = curve.arc_length
    for sigma in np.arange(0.5 * spacing, curve.length, spacing):
        i = int(np.clip(np.searchsorted(arcs, sigma), 0, curve.samples - 1))
        acceleration = kin.homogeneous_acceleration[i]
        norm = float(np.linalg.norm(acceleration))
        if norm < 1e-9:
            continue
        start = wrap_degrees(curve.q[i])
        step = 9.0 * acceleration / norm  # deg on screen-ish scale
        if np.any(np.abs(wrap_degrees(np.radians(start + step)) - (start + step)) > 1e-6):
            continue  # would cross a face of the display cube
        color = DIRECTION_COLORS[bool(kin.speed_decay_rate[i] < 0)]
        axes.quiver(*start, *step, color=color, linewidth=1.2, arrow_length_ratio=0.9, zorder=4)

"""Self-motion curves drawn in 3D joint space (the paper's Figs. 2, 3 and 5).

Joint angles are shown in degrees, each wrapped to (-180, 180]: a curve that
goes round a revolute joint is cut where it jumps from one face of the
(-180, 180]^3 cube to the opposite one, so no spurious chord crosses the
plot. Views are orthographic (the paper's "parallel projection"); a view is
given by the *line of sight* ``d``: the viewer sits at ``+d`` and looks
toward the origin, so ``d = [3, 2, 1]`` is the paper's Fig. 3.

The three joint axes are drawn from the origin, 90 degrees long, as in the
paper (they are a scale bar, not a frame around the data).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInputError
from ..styles import DIRECTION_COLORS, VIEW_321, VIEW_OBLIQUE, segment_toward_plus, wrap_degrees, wrap_jumps
from ..curve import SelfMotionCurve
from .labels import place_labels, text_size
from ..typing import Array


#: A piece of curve (or a point) this close to a +-180 deg face lies on both copies of that face.
FACE_TOLERANCE_DEG = 1e-4

#: Marker styles by landmark kind (matplotlib keywords).
MARK_STYLES: dict[str, dict[str, Any]] = {
    "singular": dict(marker="*", s=110, color="crimson", edgecolor="black", linewidth=0.5),
    "curvature-max": dict(marker="o", s=26, color="black", edgecolor="black", linewidth=0.5),
    "curvature-min": dict(marker="o", s=26, color="white", edgecolor="black", linewidth=0.9),
    "stable": dict(marker="o", s=30, color="black", edgecolor="white", linewidth=0.6),
    "unstable": dict(marker="X", s=40, color="white", edgecolor="black", linewidth=0.8),
    "point": dict(marker="o", s=18, color="black", edgecolor="black", linewidth=0.5),
}


@dataclass(frozen=True)
class ViewAngles:
    """Matplotlib camera angles (degrees) whose line of sight is ``direction``.

    Attributes:
        elev: elevation above the q1-q2 plane, deg.
        azim: azimuth about the q3 axis, from +q1 toward +q2, deg.
        direction: the unit line of sight (viewer at +direction looking at the origin).
    """

    elev: float
    azim: float
    direction: Array

    @property
    def right(self) -> Array:
        """Unit vector that points right on the screen."""
        a = np.radians(self.azim)
        return np.array([-np.sin(a), np.cos(a), 0.0])

    @property
    def up(self) -> Array:
        """Unit vector that points up on the screen."""
        e, a = np.radians(self.elev), np.radians(self.azim)
        return np.array([-np.sin(e) * np.cos(a), -np.sin(e) * np.sin(a), np.cos(e)])


def view_angles(direction: ArrayLike) -> ViewAngles:
    """Camera angles for the line of sight ``direction`` (3,): ``azim = atan2(d2, d1)``, ``elev = asin(d3/|d|)``."""
    d = np.asarray(direction, dtype=float)
    norm = float(np.linalg.norm(d)) if d.shape == (3,) else 0.0
    if not np.isfinite(norm) or norm == 0.0:
        raise InvalidInputError(f"a view direction must be a non-zero 3-vector, got {direction!r}")
    d = d / norm
    return ViewAngles(float(np.degrees(np.arcsin(d[2]))), float(np.degrees(np.arctan2(d[1], d[0]))), d)


def view_plane_coordinates(points_deg: ArrayLike, view: ViewAngles) -> Array:
    """Screen coordinates (right, up), deg, of joint-space points (..., 3) in an orthographic ``view``."""
    points = np.asarray(points_deg, dtype=float)
    return np.stack([points @ view.right, points @ view.up], axis=-1)


def display_segments(q: ArrayLike) -> list[Array]:
    """Wrapped-degree polylines (each (k, n)) of the samples ``q`` (S, n), rad, cut at every wrap jump.

    A jump is a step of more than 180 deg in some joint between consecutive
    wrapped samples (the curve left one face of the cube and re-entered at the
    opposite face); the unwrapped samples move far less than that per step.
    """
    points = wrap_degrees(q)
    if points.ndim != 2:
        raise InvalidInputError(f"q must be (samples, joints), got shape {points.shape}")
    if len(points) < 2:
        return [points]
    jumps = np.nonzero(wrap_jumps(points))[0] + 1
    pieces = [piece for piece in np.split(points, jumps) if len(piece) > 0]
    return [image for piece in pieces for image in face_images(piece)]


def face_images(points_deg: ArrayLike) -> list[Array]:
    """Every display copy of wrapped points (k, n) or a point (n,): one per combination of joints that sit
    on the +180 deg face for all of them (+180 and -180 deg are one angle, so such points show on both faces)."""
    points = np.asarray(points_deg, dtype=float)
    on_face = np.all(np.abs(np.atleast_2d(points) - 180.0) < FACE_TOLERANCE_DEG, axis=0)
    images = [points]
    for joint in np.flatnonzero(on_face):
        flipped = []
        for image in images:
            copy = np.array(image, copy=True)
            copy[..., joint] = -180.0
            flipped.append(copy)
        images += flipped
    return images


@dataclass(frozen=True)
class PointMark:
    """A labelled point to mark on a joint-space plot.

    Attributes:
        label: text drawn next to it ("" for none).
        q: configuration, rad.
        kind: a key of :data:`MARK_STYLES` ("singular", "curvature-max",
            "curvature-min", "stable", "unstable", "point").
    """

    label: str
    q: Array
    kind: str = "point"


@dataclass(frozen=True)
class FamilyMember:
    """The curves of one target, drawn with one style.

    Attributes:
        label: legend text (e.g. "x = 2.00 m").
        curves: the target's curves (several when the target has disjoint curves).
        color: any matplotlib color.
        linewidth: points.
        linestyle: matplotlib line style.
    """

    label: str
    curves: Sequence[SelfMotionCurve]
    color: Any = "black"
    linewidth: float = 1.0
    linestyle: str = "-"


def joint_space_axes(figure: Any, view: ViewAngles, position: Any = 111, *, axis_length: float = 90.0,
                     limit: float = 180.0, zoom: float = 1.0, cube: bool = True) -> Any:
    """Orthographic 3D axes in degrees: no box, the joint axes drawn from the origin ``axis_length`` long.

    The light cube outline is the (-180, 180]^3 display box where wrapped
    curves are cut.
    """
    spec = position if isinstance(position, tuple) else (position,)
    axes = figure.add_subplot(*spec, projection="3d")
    axes.set_proj_type("ortho")
    axes.view_init(elev=view.elev, azim=view.azim)
    for setter in (axes.set_xlim, axes.set_ylim, axes.set_zlim):
        setter(-limit, limit)
    axes.set_box_aspect((1.0, 1.0, 1.0), zoom=zoom)
    axes.set_axis_off()
    axes.computed_zorder = False
    if cube:
        _draw_cube(axes, limit)
    for index, name in enumerate(("$\\theta_1$", "$\\theta_2$", "$\\theta_3$")):
        tip = np.zeros(3)
        tip[index] = axis_length
        axes.quiver(0, 0, 0, *tip, color="0.25", linewidth=1.0, arrow_length_ratio=0.12, zorder=1)
        label_at = tip * 1.18
        axes.text(*label_at, name, fontsize=11, ha="center", va="center", color="0.15", zorder=6)
    return axes


def _draw_cube(axes: Any, limit: float) -> None:
    corners = np.array([[x, y, z] for x in (-limit, limit) for y in (-limit, limit) for z in (-limit, limit)])
    for i in range(8):
        for j in range(i + 1, 8):
            if np.count_nonzero(corners[i] != corners[j]) == 1:
                axes.plot(*corners[[i, j]].T, color="0.82", linewidth=0.5, zorder=0)


def draw_curve(axes: Any, curve: SelfMotionCurve, **style: Any) -> list[Any]:
    """Draw one curve (wrapped, cut at wrap jumps); a single-point curve is drawn as a dot."""
    if curve.is_point or curve.samples == 1:
        point = wrap_degrees(curve.q[0])
        return [axes.scatter(*point, color=style.get("color", "black"), s=22, zorder=4, depthshade=False)]
    lines = []
    for piece in display_segments(curve.q):
        lines.extend(axes.plot(*piece.T, **style))
    return lines


def _screen_offset(vector: Array, view: ViewAngles) -> Array:
    """The 3D displacement that moves a point by ``vector`` (right, up) deg on screen."""
    return vector[0] * view.right + vector[1] * view.up


def degrees_per_point(axes: Any, view: ViewAngles) -> float:
    """Joint-space degrees per typographic point on screen, for ``axes`` as laid out now (orthographic)."""
    from mpl_toolkits.mplot3d import proj3d

    axes.apply_aspect()
    projection = axes.get_proj()
    ends = [proj3d.proj_transform(*point, projection)[:2] for point in (np.zeros(3), 100.0 * view.right)]
    pixels = float(np.linalg.norm(np.subtract(*axes.transData.transform(ends))))
    return 100.0 / (pixels * 72.0 / axes.figure.dpi)


def mark_images(mark: "PointMark") -> list[Array]:
    """The wrapped-degree display positions of a mark (several when it lies on a +-180 deg face)."""
    return face_images(wrap_degrees(mark.q))


def draw_marks(axes: Any, marks: Sequence[PointMark], view: ViewAngles, *, label_distance: float = 6.0,
               fontsize: float = 8.0, center: Array | None = None) -> list[Any]:
    """Markers at the marks' wrapped positions (every face copy), labels placed so they do not overlap.

    ``label_distance`` is the gap between a point and its label, in points
    (typographic); a label pushed further away gets a thin leader line.
    Call after the figure layout is final (the label sizes depend on it).
    """
    artists = []
    anchors, texts = [], []
    for mark in marks:
        if mark.kind not in MARK_STYLES:
            raise InvalidInputError(f"unknown mark kind {mark.kind!r}; choose one of: {', '.join(MARK_STYLES)}")
        for point in mark_images(mark):
            artists.append(axes.scatter(*point, depthshade=False, zorder=7, **MARK_STYLES[mark.kind]))
            if mark.label:
                anchors.append(point)
                texts.append((mark.label, mark.kind))
    if not anchors:
        return artists
    scale = degrees_per_point(axes, view)
    anchors_array = np.array(anchors)
    here = view_plane_coordinates(anchors_array, view)
    sizes = np.array([text_size(text, fontsize) for text, _ in texts]) * scale
    middle = None if center is None else view_plane_coordinates(center, view)
    screen = place_labels(here, sizes, label_distance * scale, middle, marker_size=4.0 * scale)
    for anchor, position, start, size, (text, kind) in zip(anchors_array, screen, here, sizes, texts):
        where = anchor + _screen_offset(position - start, view)
        artists.append(axes.text(*where, text, fontsize=fontsize, ha="center", va="center", zorder=8,
                                 fontweight="normal" if kind == "singular" else "bold"))
        gap = float(np.linalg.norm(position - start))
        if gap > 1.8 * label_distance * scale + 0.5 * float(np.max(size)):
            # Far from its point: a leader line from the point toward the label's edge.
            direction = (position - start) / gap
            tail = start + direction * (gap - 0.45 * float(np.max(size)))
            line = np.array([anchor + _screen_offset(2.5 * scale * direction, view),
                             anchor + _screen_offset(tail - start, view)])
            artists.extend(axes.plot(*line.T, color="0.35", linewidth=0.5, zorder=6))
    return artists


#: Legend text of each mark kind.
MARK_LEGEND = {
    "singular": "singular configuration (S)",
    "curvature-max": "curvature maximum",
    "curvature-min": "curvature minimum",
    "stable": "E: stable (arrows meet)",
    "unstable": "F: unstable (arrows part)",
}

#: The note printed under every joint-space figure.
DISPLAY_NOTE = ("parallel projection; joint angles in degrees wrapped to (-180, 180]; "
                "axes drawn 90 deg long from the origin")


def _finish(figure: Any, title: str | None, note: str | None, top: float = 0.94) -> None:
    if title:
        figure.suptitle(title, fontsize=11)
    if note:
        figure.text(0.5, 0.01, note, ha="center", va="bottom", fontsize=7.5, color="0.35")
    figure.subplots_adjust(left=0.0, right=1.0, bottom=0.03 if note else 0.0, top=top if title else 1.0)


def _mark_handles(marks: Sequence[PointMark]) -> list[Any]:
    from matplotlib.lines import Line2D

    kinds = [kind for kind in MARK_LEGEND if any(mark.kind == kind for mark in marks)]
    return [Line2D([], [], linestyle="none", **_legend_marker(kind), label=MARK_LEGEND[kind]) for kind in kinds]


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
    _finish(figure, title, note)
    handles = []
    for member in members:
        style = dict(color=member.color, linewidth=member.linewidth, linestyle=member.linestyle, zorder=3)
        for curve in member.curves:
            draw_curve(axes, curve, **style)
        handles.append(Line2D([], [], **{k: v for k, v in style.items() if k != "zorder"}, label=member.label))
    draw_marks(axes, marks, view, label_distance=label_distance)
    if legend and handles:
        axes.legend(handles=handles + _mark_handles(marks), loc="upper left", bbox_to_anchor=(0.0, 1.0),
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
    _finish(figure, title, note, top=0.9)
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
        *_mark_handles([PointMark("", np.zeros(3), "stable"), PointMark("", np.zeros(3), "unstable")]),
    ]
    figure.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, 0.955), ncol=4, fontsize=8,
                  frameon=False, title="torque-reducing homogeneous acceleration", title_fontsize=8,
                  columnspacing=1.2, handlelength=1.8)
    return figure


def _legend_marker(kind: str) -> dict[str, Any]:
    style = MARK_STYLES[kind]
    return dict(marker=style["marker"], markersize=np.sqrt(style["s"]), markerfacecolor=style["color"],
                markeredgecolor=style["edgecolor"], markeredgewidth=style["linewidth"])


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

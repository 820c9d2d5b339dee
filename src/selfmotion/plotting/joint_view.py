"""The 3D joint-space view of the paper's Figs. 2, 3 and 5: projection, wrapped segments, marks, legends.

The plots drawn in it are in :mod:`selfmotion.plotting.joint_curves`.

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
from ..styles import wrap_degrees, wrap_jumps
from ..curves.curve import SelfMotionCurve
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


def finish_figure(figure: Any, title: str | None, note: str | None, top: float = 0.94) -> None:
    """The title above and the note below a joint-space figure, margins fitted to them."""
    if title:
        figure.suptitle(title, fontsize=11)
    if note:
        figure.text(0.5, 0.01, note, ha="center", va="bottom", fontsize=7.5, color="0.35")
    figure.subplots_adjust(left=0.0, right=1.0, bottom=0.03 if note else 0.0, top=top if title else 1.0)


def mark_handles(marks: Sequence[PointMark]) -> list[Any]:
    """Legend handles of the kinds of ``marks`` (in the order of :data:`MARK_LEGEND`)."""
    from matplotlib.lines import Line2D

    kinds = [kind for kind in MARK_LEGEND if any(mark.kind == kind for mark in marks)]
    return [Line2D([], [], linestyle="none", **legend_marker(kind), label=MARK_LEGEND[kind]) for kind in kinds]


def legend_marker(kind: str) -> dict[str, Any]:
    style = MARK_STYLES[kind]
    return dict(marker=style["marker"], markersize=np.sqrt(style["s"]), markerfacecolor=style["color"],
                markeredgecolor=style["edgecolor"], markeredgewidth=style["linewidth"])

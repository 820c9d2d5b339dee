"""The rotatable 3D figure of the report: self-motion curves in joint space (the paper's Figs. 3 and 5).

Joint angles in degrees, wrapped to (-180, 180]; the lines are cut where they
jump between faces of the cube and coloured by the direction of the
torque-reducing homogeneous acceleration ``-k u`` (18): toward ``+u`` where
``k < 0``, toward ``-u`` where ``k > 0`` (:mod:`selfmotion.styles`). An
orthographic camera looks along the paper's [3, 2, 1]. Hoverable markers at
A..D, E, F and S; the last trace is the cursor that the linked 2D panels move.

Every trace carries ``meta.role`` ("curve", "markers", "cursor") for the
page's script.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
import plotly.graph_objects as go
from numpy.typing import NDArray

from ..styles import DIRECTION_COLORS, VIEW_321, segment_toward_plus, wrap_degrees, wrap_jumps
from ..curves.curve import SelfMotionCurve
from .markers import ReportMarker, curve_norms, has_kinetics
from .text import marker_hover, plotly_label
from ..typing import Array


#: Legend entries of the two colours of the curves.
LEGEND_TOWARD_PLUS = "torque minimization accelerates toward +u (k<0)"
LEGEND_TOWARD_MINUS = "torque minimization accelerates toward -u (k>0)"

#: A group of markers with more than this many members is drawn without text labels (hover still works).
MAX_TEXT_LABELS = 16

#: Marker kinds: legend name, Plotly marker style.
MARKER_KINDS: dict[str, tuple[str, dict[str, Any]]] = {
    "curvature-max": ("curvature maxima of |κ|",
                      dict(symbol="circle", size=5, color="black", line=dict(color="black", width=1))),
    "curvature-min": ("curvature minima of |κ|",
                      dict(symbol="circle", size=5, color="white", line=dict(color="black", width=2))),
    "stable": ("E: stable points (arrows meet)",
               dict(symbol="diamond", size=5, color="#1b9e77", line=dict(color="black", width=1))),
    "unstable": ("F: unstable points (arrows part)",
                 dict(symbol="cross", size=6, color="#7b3294", line=dict(color="black", width=1))),
    "singular": ("S: singular configurations (ρ → 0)",
                 dict(symbol="square", size=5, color="crimson", line=dict(color="black", width=1))),
}

#: Colour of the linked cursor.
CURSOR_COLOR = "#ffd400"
#: The page's font.
FONT = dict(family="Helvetica, Arial, sans-serif", size=13, color="#222")


def direction_runs(points: Array, toward_plus: NDArray[np.bool_], flag: bool) -> list[tuple[int, int]]:
    """Sample ranges [start, stop] of maximal polylines whose segments all have ``toward_plus == flag``
    and no wrap jump."""
    keep = np.concatenate([(toward_plus == flag) & ~wrap_jumps(points), [False]])
    edges = np.diff(np.concatenate([[False], keep]).astype(int))
    return list(zip(np.nonzero(edges == 1)[0].tolist(), np.nonzero(edges == -1)[0].tolist()))


def _point_trace(points: Array, name: str) -> go.Scatter3d:
    return go.Scatter3d(
        mode="markers", x=points[:, 0], y=points[:, 1], z=points[:, 2], name=name,
        marker=dict(size=5, color="black"), showlegend=True,
        hovertemplate=f"<b>{plotly_label(name)}</b><br>a single point (the target is on the workspace boundary)"
                      "<br>q = (%{x:.2f}°, %{y:.2f}°, %{z:.2f}°)<extra></extra>")


def curve_traces(curves: Sequence[SelfMotionCurve], names: Sequence[str], joints: tuple[int, int, int]) -> list[go.Scatter3d]:
    """Line traces, one per curve and direction colour, cut (``None``) at wrap jumps and colour changes.

    ``customdata`` per vertex: curve index, sigma (rad), ``|kappa|`` (1/rad), ``|t|`` (N m), ``k`` (1/rad).
    """
    traces: list[go.Scatter3d] = []
    shown = {True: False, False: False}
    for index, (curve, name) in enumerate(zip(curves, names)):
        points = wrap_degrees(curve.q[:, list(joints)])
        if not has_kinetics(curve):
            traces.append(_point_trace(points, name))
            continue
        norms = curve_norms(curve)
        toward_plus = segment_toward_plus(norms["decay"])
        data = np.column_stack([np.full(curve.samples, index), curve.arc_length, norms["curvature"],
                                norms["sustaining"], norms["decay"]])
        hover = (f"<b>{plotly_label(name)}</b><br>σ = %{{customdata[1]:.4f}} rad<br>"
                 "q = (%{x:.2f}°, %{y:.2f}°, %{z:.2f}°)<br>|κ| = %{customdata[2]:.4g} 1/rad<br>"
                 "|t| = %{customdata[3]:.4g} N m at 1 rad/s<br>k = %{customdata[4]:.4g} 1/rad<extra></extra>")
        for flag in (True, False):
            xyz: list[Any] = []
            custom: list[Any] = []
            for start, stop in direction_runs(points, toward_plus, flag):
                if xyz:
                    xyz.append([None, None, None])
                    custom.append([None] * data.shape[1])
                xyz.extend(points[start:stop + 1].tolist())
                custom.extend(data[start:stop + 1].tolist())
            if not xyz:
                continue
            x, y, z = (list(axis) for axis in zip(*xyz))
            legend = not shown[flag]  # the first trace of each colour carries the legend entry
            shown[flag] = True
            traces.append(go.Scatter3d(
                mode="lines", x=x, y=y, z=z,
                name=(LEGEND_TOWARD_PLUS if flag else LEGEND_TOWARD_MINUS) if legend else name,
                legendgroup="toward-plus" if flag else "toward-minus", showlegend=legend,
                line=dict(color=DIRECTION_COLORS[flag], width=5), connectgaps=False, customdata=custom,
                hovertemplate=hover, meta=dict(role="curve", curve=index)))
    return traces


def marker_traces(markers: Sequence[ReportMarker], names: Sequence[str], joints: tuple[int, int, int]) -> list[go.Scatter3d]:
    """One trace per marker kind, hover text from :func:`~selfmotion.report.text.marker_hover`."""
    traces = []
    for kind, (legend, style) in MARKER_KINDS.items():
        group = [m for m in markers if m.kind == kind]
        if not group:
            continue
        points = np.array([wrap_degrees(m.q[list(joints)]) for m in group])
        labelled = len(group) <= MAX_TEXT_LABELS
        traces.append(go.Scatter3d(
            mode="markers+text" if labelled else "markers",
            x=points[:, 0].tolist(), y=points[:, 1].tolist(), z=points[:, 2].tolist(),
            text=[m.label for m in group] if labelled else None, textposition="top center",
            textfont=dict(size=13, color="#111"), marker=style, name=legend,
            hovertext=[marker_hover(m, names[m.curve_index]) for m in group], hoverinfo="text",
            hoverlabel=dict(bgcolor="white", bordercolor="#333", font=dict(color="#111", size=12), align="left"),
            meta=dict(role="markers", kind=kind, labels=[m.label for m in group])))
    return traces


def path_traces(paths: Sequence[tuple[str, Array]], joints: tuple[int, int, int]) -> list[go.Scatter3d]:
    """Joint-space paths of simulated runs (``(name, q (T, n) rad)``), wrapped and cut at wrap jumps,
    for a page without traced curves; ``meta.role`` "path"."""
    from ..styles import scheme_style

    traces = []
    for index, (name, q) in enumerate(paths):
        points = wrap_degrees(np.asarray(q, dtype=float)[:, list(joints)])
        cut = np.nonzero(wrap_jumps(points))[0] + 1
        pieces = np.split(points, cut)
        xyz = [row for piece in pieces for row in [*piece.tolist(), [None, None, None]]][:-1]
        x, y, z = (list(axis) for axis in zip(*xyz))
        traces.append(go.Scatter3d(
            mode="lines", x=x, y=y, z=z, name=plotly_label(name), connectgaps=False,
            line=dict(color=scheme_style(name.split(": ")[-1], index).color, width=5),
            hovertemplate=f"<b>{plotly_label(name)}</b><br>q = (%{{x:.2f}}°, %{{y:.2f}}°, %{{z:.2f}}°)<extra></extra>",
            meta=dict(role="path", path=index)))
    return traces


def cursor_trace() -> go.Scatter3d:
    """The (initially empty) cursor the linked panels move: the figure's last trace."""
    return go.Scatter3d(mode="markers", x=[None], y=[None], z=[None], name="cursor", showlegend=False,
                        hoverinfo="skip", marker=dict(size=9, color=CURSOR_COLOR, line=dict(color="black", width=2)),
                        meta=dict(role="cursor"))


def orthographic_camera(direction: Sequence[float], distance: float) -> dict[str, Any]:
    """A Plotly scene camera at ``distance`` along the line of sight ``direction``, z up, orthographic."""
    d = np.asarray(direction, dtype=float)
    d = distance * d / np.linalg.norm(d)
    return dict(eye=dict(x=d[0], y=d[1], z=d[2]), up=dict(x=0, y=0, z=1), center=dict(x=0, y=0, z=0),
                projection=dict(type="orthographic"))


def joint_space_figure(curves: Sequence[SelfMotionCurve], names: Sequence[str], markers: Sequence[ReportMarker],
                       joints: tuple[int, int, int], n: int,
                       paths: Sequence[tuple[str, Array]] = ()) -> go.Figure:
    """The 3D figure: curve lines, marker groups, simulated ``paths`` (see :func:`path_traces`), then the
    cursor (last)."""
    axis = dict(range=[-180, 180], tickvals=[-180, -90, 0, 90, 180], ticksuffix="°", showspikes=False,
                zeroline=True, zerolinecolor="#999", gridcolor="#e3e3e3", backgroundcolor="white",
                showbackground=True)
    scene = dict(
        xaxis=dict(axis, title=dict(text=f"θ{joints[0] + 1} (deg)")),
        yaxis=dict(axis, title=dict(text=f"θ{joints[1] + 1} (deg)")),
        zaxis=dict(axis, title=dict(text=f"θ{joints[2] + 1} (deg)")),
        aspectmode="manual", aspectratio=dict(x=1.3, y=1.3, z=1.3), camera=orthographic_camera(VIEW_321, 1.9),
        dragmode="orbit", domain=dict(x=[0.14, 1.0], y=[0.0, 1.0]),
    )
    subtitle = "" if n == 3 else f" (joints {', '.join(str(j + 1) for j in joints)} of {n})"
    layout = go.Layout(
        title=dict(text=f"{'Self-motion curves' if curves else 'Simulated paths'} in joint space{subtitle}; "
                        "view along [3, 2, 1], orthographic",
                   x=0.01, font=dict(size=16)),
        scene=scene, height=720, margin=dict(l=0, r=0, t=48, b=0), font=FONT, hovermode="closest",
        legend=dict(x=0.01, y=0.97, bgcolor="rgba(255,255,255,0.85)", bordercolor="#ccc", borderwidth=1,
                    font=dict(size=12)),
        paper_bgcolor="white", uirevision="joint-space", template="none",
    )
    data = [*curve_traces(curves, names, joints), *marker_traces(markers, names, joints),
            *path_traces(paths, joints), cursor_trace()]
    return go.Figure(data=data, layout=layout)

"""A self-contained interactive HTML report of self-motion curves (Plotly, works offline).

One ``.html`` file, with plotly.js bundled in it (no network needed), holding:

* the self-motion curves in 3D joint space, degrees, each joint wrapped to
  (-180, 180] and the lines cut where they jump between faces of the cube
  (as :mod:`selfmotion.plotting.joint_space`); an orthographic view that the
  reader can rotate, starting along the line of sight [3, 2, 1] (the paper's
  Figs. 3 and 5). The curves are coloured by the direction of the
  torque-reducing homogeneous acceleration ``-k u`` (18): toward ``+u`` where
  ``k < 0``, toward ``-u`` where ``k > 0`` (the colours of the paper's Fig. 5);
* hoverable markers at the curvature extremes A, B, C, D (, A', ...), the
  stable (E) and unstable (F) points of torque minimization and the singular
  configurations S1, S2, ...; the hover text gives the label, ``q`` (deg and
  rad), the arc length ``sigma`` and the kinetics there: ``|kappa|`` (1/rad),
  ``rho = 1/|kappa|`` (rad), the sustaining-torque norm ``|t|`` (N m at
  1 rad/s, (15)-(17)), ``k`` (1/rad, eq 24 over ``|H u|^2``) and the direction
  of travel torque minimization slows;
* the paper's Fig. 4 panels for one curve (acceleration norm ``|kappa|``,
  inertial torque norm ``|H kappa|`` and total torque norm ``|t + g|``
  against arc length, at 1 rad/s) and Figs. 6/7 panels (joint-velocity norm
  and torque norm against time, one line per scheme) for simulations;
* links between them: hovering (or clicking) a point of a 2D panel puts a
  cursor on the 3D plot at that configuration, and hovering the Fig. 4 curve
  in 3D draws a cursor line at its arc length in the Fig. 4 panels.

Marker kinetics are interpolated along the curve's samples (cubic in arc
length): the curve's kinetics are taken along the direction of travel (see
:mod:`selfmotion.tracing`), so the sign of ``k`` refers to that ``u``.
"""

from __future__ import annotations

import html
import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from .errors import InvalidInputError, MissingDependencyError
from .io import to_jsonable, write_text
from .plotting.joint_space import DIRECTION_COLORS, VIEW_321, wrap_degrees
from .simulation import SimulationResult
from .tracing import SelfMotionCurve

Array = NDArray[np.float64]

__all__ = ["ReportMarker", "report_markers", "build_html_report", "write_html_report",
           "LEGEND_TOWARD_PLUS", "LEGEND_TOWARD_MINUS"]

#: Legend entries of the two colours of the curves.
LEGEND_TOWARD_PLUS = "torque minimization accelerates toward +u (k<0)"
LEGEND_TOWARD_MINUS = "torque minimization accelerates toward -u (k>0)"

#: A step of more than this (deg) between wrapped samples is a wrap jump: the line is cut there.
WRAP_JUMP_DEG = 180.0
#: Singular points of different curves closer than this (rad, wrapped) are one configuration.
SAME_SINGULAR_POINT = 1e-3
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

#: Plotly line styles of the schemes (as in :mod:`selfmotion.plotting.simulation`).
SCHEME_LINES: dict[str, dict[str, Any]] = {
    "pseudoinverse": dict(color="#404040", dash="dash", width=2),
    "torque-min": dict(color="#c0392b", dash="solid", width=2.2),
    "stabilized": dict(color="#2471a3", dash="dashdot", width=2),
}
SCHEME_NAMES = {"pseudoinverse": "pseudoinverse (12)", "torque-min": "torque minimization (10)/(18)",
                "stabilized": "stabilized torque minimization"}
_FALLBACK_COLORS = ("#e69f00", "#009e73", "#cc79a7", "#56b4e9", "#d55e00", "#0072b2")

#: The table of marked points starts folded when it has more rows than this.
OPEN_TABLE_ROWS = 24

#: Colour of the linked cursor.
CURSOR_COLOR = "#ffd400"

_PLOT_CONFIG = {"displaylogo": False, "responsive": True, "scrollZoom": True}
_FONT = dict(family="Helvetica, Arial, sans-serif", size=13, color="#222")


@dataclass(frozen=True)
class ReportMarker:
    """A labelled point of a curve, with the kinetics shown in its hover text.

    Attributes:
        label: "A", "B'", "E1", "F2", "S1", ...
        kind: a key of :data:`MARKER_KINDS`.
        curve_index: index of the curve it belongs to (the first, for a singular
            point shared by several curves).
        arc_length: sigma along that curve, rad.
        q: configuration (n,), rad (unwrapped, as traced).
        curvature_norm: ``|kappa|``, 1/rad (NaN at a singular point).
        radius_of_curvature: ``rho = 1/|kappa|``, rad (0 at a singular point).
        sustaining_torque_norm: ``|t|``, N m at 1 rad/s (NaN at a singular point).
        speed_decay_rate: ``k``, 1/rad, along the curve's direction of travel (NaN at a singular point).
        slowed_direction: "+u" or "-u": the direction of travel torque
            minimization slows (the other is unstable); "" at a singular point.
        value: the landmark's own value: ``|kappa|`` at A..D, ``dk/dsigma``
            (1/rad^2) at E/F, the singularity measure at S.
    """

    label: str
    kind: str
    curve_index: int
    arc_length: float
    q: Array
    curvature_norm: float
    radius_of_curvature: float
    sustaining_torque_norm: float
    speed_decay_rate: float
    slowed_direction: str
    value: float


# -- data preparation -----------------------------------------------------------


def _as_curves(curves: SelfMotionCurve | Sequence[SelfMotionCurve]) -> list[SelfMotionCurve]:
    items = [curves] if isinstance(curves, SelfMotionCurve) else list(curves)
    if not items:
        raise InvalidInputError("write_html_report needs at least one SelfMotionCurve (got an empty sequence)")
    for item in items:
        if not isinstance(item, SelfMotionCurve):
            raise InvalidInputError(
                f"curves must be SelfMotionCurve objects (from selfmotion.trace), got {type(item).__name__}")
    return items


def _check_joints(joints: Sequence[int], n: int) -> tuple[int, int, int]:
    picked = tuple(int(j) for j in joints)
    if len(picked) != 3 or len(set(picked)) != 3 or not all(0 <= j < n for j in picked):
        raise InvalidInputError(
            f"joints must be three different joint indices in 0..{n - 1} (the axes of the 3D plot), got {list(joints)}")
    return picked  # type: ignore[return-value]


def _norms(curve: SelfMotionCurve) -> dict[str, Array]:
    kin = curve.kinetics
    assert kin is not None
    return {
        "curvature": np.linalg.norm(kin.curvature, axis=-1),
        "inertial": np.linalg.norm(kin.torque_inertial, axis=-1),
        "sustaining": np.linalg.norm(kin.sustaining_torque, axis=-1),
        "total": np.linalg.norm(kin.sustaining_torque + kin.torque_gravity, axis=-1),
        "decay": np.asarray(kin.speed_decay_rate, dtype=float),
    }


def _interpolate(arcs: Array, series: Array, sigma: float) -> float:
    """``series`` sampled at arc lengths ``arcs`` (increasing), at ``sigma``: the cubic through the 4 nearest samples."""
    if arcs.size < 4:
        return float(np.interp(sigma, arcs, series))
    i = int(np.clip(np.searchsorted(arcs, sigma) - 2, 0, arcs.size - 4))
    window = slice(i, i + 4)
    coefficients = np.polyfit(arcs[window] - sigma, series[window], 3)
    return float(coefficients[-1])


def _singular_points(curves: list[SelfMotionCurve]) -> list[ReportMarker]:
    """S1, S2, ...: the curves' singular points, one marker per distinct configuration."""
    found: list[ReportMarker] = []
    for index, curve in enumerate(curves):
        if curve.is_point:
            continue
        for point in curve.singular_points:
            if any(np.max(np.abs(np.radians(wrap_degrees(m.q - point.q)))) < SAME_SINGULAR_POINT for m in found):
                continue
            found.append(ReportMarker(f"S{len(found) + 1}", "singular", index, float(point.arc_length),
                                      np.asarray(point.q, dtype=float), np.nan, 0.0, np.nan, np.nan, "",
                                      float(point.singularity)))
    return found


def report_markers(curves: SelfMotionCurve | Sequence[SelfMotionCurve]) -> list[ReportMarker]:
    """Every marker the report shows: A..D, E, F of each curve, then S1, S2, ... (shared ones once)."""
    items = _as_curves(curves)
    markers: list[ReportMarker] = []
    for index, curve in enumerate(items):
        if curve.kinetics is None or curve.samples < 2:
            continue
        norms = _norms(curve)
        for mark in [*curve.curvature_extrema, *curve.stable_points, *curve.unstable_points]:
            kappa = _interpolate(curve.arc_length, norms["curvature"], mark.arc_length)
            if mark.kind.startswith("curvature"):
                kappa = float(mark.value)  # the tracer's own spline value at the extreme
            decay = _interpolate(curve.arc_length, norms["decay"], mark.arc_length)
            markers.append(ReportMarker(
                mark.label, mark.kind, index, float(mark.arc_length), np.asarray(mark.q, dtype=float), kappa,
                1.0 / kappa if kappa > 0 else np.inf, _interpolate(curve.arc_length, norms["sustaining"], mark.arc_length),
                decay, "+u" if decay >= 0 else "-u", float(mark.value)))
    return markers + _singular_points(items)


# -- text -------------------------------------------------------------------------


def _label(text: str) -> str:
    """Text for Plotly's HTML-like labels: ``<``, ``>`` and ``&`` escaped (quotes kept: Plotly shows them as typed)."""
    return html.escape(str(text), quote=False)


def _fmt(value: float, digits: int = 4) -> str:
    if value is None or not np.isfinite(value):
        return "inf" if value is not None and np.isinf(value) else "n/a"
    return f"{value:.{digits}g}"


def _degrees_text(q: Array) -> str:
    """Wrapped to (-180, 180] deg, as plotted (no "-0.00")."""
    return "(" + ", ".join(f"{round(float(v), 2) + 0.0:.2f}°" for v in wrap_degrees(q)) + ")"


def _radians_text(q: Array) -> str:
    """Wrapped to (-pi, pi] rad, the same angles as :func:`_degrees_text`."""
    return "(" + ", ".join(f"{round(float(v), 4) + 0.0:.4f}" for v in np.radians(wrap_degrees(q))) + ") rad"


KIND_DESCRIPTIONS = {
    "curvature-max": "curvature maximum",
    "curvature-min": "curvature minimum",
    "stable": "stable point of torque minimization (k crosses 0 upward)",
    "unstable": "unstable point of torque minimization (k crosses 0 downward)",
    "singular": "singular configuration (J loses rank, ρ → 0)",
}


def _marker_hover(marker: ReportMarker, curve_name: str) -> str:
    lines = [f"<b>{_label(marker.label)}</b>: {KIND_DESCRIPTIONS[marker.kind]}", _label(curve_name),
             f"q = {_degrees_text(marker.q)}", f"q = {_radians_text(marker.q)}",
             f"arc length σ = {marker.arc_length:.4f} rad"]
    if marker.kind == "singular":
        lines.append(f"singularity measure {_fmt(marker.value, 3)}; u undefined, flips sign here")
        return "<br>".join(lines)
    lines += [f"|κ| = {_fmt(marker.curvature_norm)} 1/rad,  ρ = {_fmt(marker.radius_of_curvature)} rad",
              f"|t| = {_fmt(marker.sustaining_torque_norm)} N m at 1 rad/s",
              f"k = {_fmt(marker.speed_decay_rate)} 1/rad",
              f"slowed direction: {marker.slowed_direction} (travel along "
              f"{'-u' if marker.slowed_direction == '+u' else '+u'} is sped up)"]
    if marker.kind in ("stable", "unstable"):
        lines.append(f"dk/dσ = {_fmt(marker.value)} 1/rad²")
    return "<br>".join(lines)


def _target_text(target: Any) -> str:
    values = np.asarray(target, dtype=float) if np.ndim(target) <= 1 else None
    if values is None or values.size > 3:
        return "a pose target"
    return "(" + ", ".join(f"{v:.3g}" for v in np.atleast_1d(values)) + ") m"


def _curve_names(curves: list[SelfMotionCurve], names: Sequence[str] | None) -> list[str]:
    if names is not None:
        names = [str(name) for name in names]
        if len(names) != len(curves):
            raise InvalidInputError(f"curve_names has {len(names)} names for {len(curves)} curves; give one per curve")
        return names
    return [f"curve {i + 1}: tip at {_target_text(c.target)}" for i, c in enumerate(curves)]


# -- figures ------------------------------------------------------------------------


def _direction_runs(points: Array, toward_plus: NDArray[np.bool_], flag: bool) -> list[tuple[int, int]]:
    """Index ranges [start, stop] of maximal polylines whose segments all have ``toward_plus == flag``
    and no wrap jump."""
    jumps = np.any(np.abs(np.diff(points, axis=0)) > WRAP_JUMP_DEG, axis=1)
    keep = (toward_plus == flag) & ~jumps
    runs, start = [], None
    for i, ok in enumerate(keep):
        if ok and start is None:
            start = i
        if not ok and start is not None:
            runs.append((start, i))
            start = None
    if start is not None:
        runs.append((start, len(keep)))
    return runs


def _curve_traces(curves: list[SelfMotionCurve], names: list[str], joints: tuple[int, int, int]) -> list[dict]:
    """Scatter3d line traces, one per curve and direction colour, cut at wrap jumps and colour changes."""
    traces: list[dict] = []
    shown = {True: False, False: False}
    for index, (curve, name) in enumerate(zip(curves, names)):
        hover = (f"<b>{_label(name)}</b><br>σ = %{{customdata[1]:.4f}} rad<br>"
                 "q = (%{x:.2f}°, %{y:.2f}°, %{z:.2f}°)<br>|κ| = %{customdata[2]:.4g} 1/rad<br>"
                 "|t| = %{customdata[3]:.4g} N m at 1 rad/s<br>k = %{customdata[4]:.4g} 1/rad<extra></extra>")
        points = wrap_degrees(curve.q[:, list(joints)])
        if curve.kinetics is None or curve.samples < 2:
            traces.append(dict(type="scatter3d", mode="markers", x=points[:, 0], y=points[:, 1], z=points[:, 2],
                               name=name, marker=dict(size=5, color="black"), showlegend=True,
                               hovertemplate=f"<b>{_label(name)}</b><br>a single point (the target is on the "
                                             "workspace boundary)<br>q = (%{x:.2f}°, %{y:.2f}°, %{z:.2f}°)<extra></extra>"))
            continue
        norms = _norms(curve)
        toward_plus = 0.5 * (norms["decay"][1:] + norms["decay"][:-1]) < 0.0
        data = np.column_stack([np.full(curve.samples, index), curve.arc_length, norms["curvature"],
                                norms["sustaining"], norms["decay"]])
        for flag in (True, False):
            xyz: list[Any] = []
            custom: list[Any] = []
            for start, stop in _direction_runs(points, toward_plus, flag):
                if xyz:
                    xyz.append([None, None, None])
                    custom.append([None] * data.shape[1])
                xyz.extend(points[start:stop + 1].tolist())
                custom.extend(data[start:stop + 1].tolist())
            if not xyz:
                continue
            columns = list(zip(*xyz))
            traces.append(dict(
                type="scatter3d", mode="lines", x=list(columns[0]), y=list(columns[1]), z=list(columns[2]),
                name=name, legendgroup="toward-plus" if flag else "toward-minus",
                showlegend=not shown[flag],
                line=dict(color=DIRECTION_COLORS[flag], width=5), connectgaps=False, customdata=custom,
                hovertemplate=hover, meta=dict(role="curve", curve=index),
            ))
            if not shown[flag]:  # the first trace of each colour carries the legend entry
                traces[-1]["name"] = LEGEND_TOWARD_PLUS if flag else LEGEND_TOWARD_MINUS
                shown[flag] = True
    return traces


def _marker_traces(markers: list[ReportMarker], names: list[str], joints: tuple[int, int, int]) -> list[dict]:
    traces = []
    for kind, (legend, style) in MARKER_KINDS.items():
        group = [m for m in markers if m.kind == kind]
        if not group:
            continue
        points = np.array([wrap_degrees(m.q[list(joints)]) for m in group])
        labelled = len(group) <= MAX_TEXT_LABELS
        traces.append(dict(
            type="scatter3d", mode="markers+text" if labelled else "markers",
            x=points[:, 0].tolist(), y=points[:, 1].tolist(), z=points[:, 2].tolist(),
            **({"text": [m.label for m in group]} if labelled else {}), textposition="top center",
            textfont=dict(size=13, color="#111"), marker=style, name=legend,
            hovertext=[_marker_hover(m, names[m.curve_index]) for m in group], hoverinfo="text",
            hoverlabel=dict(bgcolor="white", bordercolor="#333", font=dict(color="#111", size=12), align="left"),
            meta=dict(role="markers", kind=kind, labels=[m.label for m in group]),
        ))
    return traces


def _cursor_trace() -> dict:
    return dict(type="scatter3d", mode="markers", x=[None], y=[None], z=[None], name="cursor", showlegend=False,
                hoverinfo="skip", marker=dict(size=9, color=CURSOR_COLOR, line=dict(color="black", width=2)),
                meta=dict(role="cursor"))


def _camera(direction: Sequence[float], distance: float) -> dict:
    d = np.asarray(direction, dtype=float)
    d = distance * d / np.linalg.norm(d)
    return dict(eye=dict(x=d[0], y=d[1], z=d[2]), up=dict(x=0, y=0, z=1), center=dict(x=0, y=0, z=0),
                projection=dict(type="orthographic"))


def _joint_space_figure(curves: list[SelfMotionCurve], names: list[str], markers: list[ReportMarker],
                        joints: tuple[int, int, int], n: int) -> dict:
    axis = dict(range=[-180, 180], tickvals=[-180, -90, 0, 90, 180], ticksuffix="°", showspikes=False,
                zeroline=True, zerolinecolor="#999", gridcolor="#e3e3e3", backgroundcolor="white",
                showbackground=True)
    scene = dict(
        xaxis=dict(axis, title=dict(text=f"θ{joints[0] + 1} (deg)")),
        yaxis=dict(axis, title=dict(text=f"θ{joints[1] + 1} (deg)")),
        zaxis=dict(axis, title=dict(text=f"θ{joints[2] + 1} (deg)")),
        aspectmode="manual", aspectratio=dict(x=1.3, y=1.3, z=1.3), camera=_camera(VIEW_321, 1.9),
        dragmode="orbit", domain=dict(x=[0.14, 1.0], y=[0.0, 1.0]),
    )
    subtitle = "" if n == 3 else f" (joints {', '.join(str(j + 1) for j in joints)} of {n})"
    layout = dict(
        title=dict(text=f"Self-motion curves in joint space{subtitle}; view along [3, 2, 1], orthographic",
                   x=0.01, font=dict(size=16)),
        scene=scene, height=720, margin=dict(l=0, r=0, t=48, b=0), font=_FONT, hovermode="closest",
        legend=dict(x=0.01, y=0.97, bgcolor="rgba(255,255,255,0.85)", bordercolor="#ccc", borderwidth=1,
                    font=dict(size=12)),
        paper_bgcolor="white", uirevision="joint-space",
    )
    data = _curve_traces(curves, names, joints) + _marker_traces(markers, names, joints) + [_cursor_trace()]
    return dict(data=data, layout=layout)


def _fig4_figure(curve: SelfMotionCurve, name: str, markers: list[ReportMarker]) -> dict:
    """Fig. 4: acceleration, inertial torque and total torque norms against arc length, at 1 rad/s."""
    norms = _norms(curve)
    panels = [("acceleration norm |κ|", "rad/s²", norms["curvature"]),
              ("inertial torque norm |H κ|", "N m", norms["inertial"]),
              ("total torque norm |t + g|", "N m", norms["total"])]
    arcs = curve.arc_length
    extremes = [m for m in markers if m.kind.startswith("curvature")]
    data, layout_axes, shapes, annotations = [], {}, [], []
    gap = 0.05
    height = (1.0 - 2 * gap) / 3
    for row, (label, unit, values) in enumerate(panels):
        suffix = "" if row == 0 else str(row + 1)
        bottom = 1.0 - (row + 1) * height - row * gap
        layout_axes[f"yaxis{suffix}"] = dict(domain=[max(bottom, 0.0), bottom + height], rangemode="tozero",
                                             title=dict(text=f"{label}<br>({unit})", font=dict(size=12)),
                                             gridcolor="#e8e8e8", zeroline=False, anchor=f"x{suffix}")
        layout_axes[f"xaxis{suffix}"] = dict(
            anchor=f"y{suffix}", **({} if row == 0 else {"matches": "x"}), range=[float(arcs[0]), float(arcs[-1])],
            showticklabels=row == 2, gridcolor="#e8e8e8", showspikes=True, hoverformat=".3f", spikemode="across", spikethickness=1,
            spikecolor="#888", spikedash="dot",
            **({"title": dict(text="arc length σ along the self-motion curve (rad)")} if row == 2 else {}))
        data.append(dict(type="scatter", mode="lines", x=arcs.tolist(), y=values.tolist(), xaxis=f"x{suffix}",
                         yaxis=f"y{suffix}", name=label, showlegend=False, line=dict(color="black", width=2),
                         hovertemplate=f"σ = %{{x:.4f}} rad<br>{label} = %{{y:.4g}} {unit}<extra></extra>",
                         meta=dict(role="fig4")))
        if extremes:
            data.append(dict(
                type="scatter", mode="markers", xaxis=f"x{suffix}", yaxis=f"y{suffix}", showlegend=False,
                x=[m.arc_length for m in extremes], y=[_interpolate(curve.arc_length, values, m.arc_length) for m in extremes],
                marker=dict(size=8, color=["black" if m.kind == "curvature-max" else "white" for m in extremes],
                            line=dict(color="black", width=1.5)), name="curvature extremes",
                text=[m.label for m in extremes],
                hovertemplate=f"<b>%{{text}}</b><br>σ = %{{x:.4f}} rad<br>{label} = %{{y:.4g}} {unit}<extra></extra>",
                meta=dict(role="fig4")))
    for m in extremes:
        shapes.append(dict(type="line", xref="x", yref="paper", x0=m.arc_length, x1=m.arc_length, y0=0, y1=1,
                           line=dict(color="#999", width=1, dash="dash"), layer="below"))
        annotations.append(dict(x=m.arc_length, y=1.0, xref="x", yref="paper", text=f"<b>{_label(m.label)}</b>",
                                showarrow=False, yanchor="bottom", font=dict(size=13)))
    # The cursor line driven from the 3D plot (last shape; hidden until used).
    shapes.append(dict(type="line", xref="x", yref="paper", x0=float(arcs[0]), x1=float(arcs[0]), y0=0, y1=1,
                       visible=False, line=dict(color="#c99700", width=2)))
    layout = dict(
        title=dict(text=f"Fig. 4: sustaining a self-motion of 1 rad/s along {_label(name)}", x=0.01,
                   font=dict(size=15)),
        height=620, margin=dict(l=90, r=20, t=70, b=55), font=_FONT, hovermode="x", showlegend=False,
        shapes=shapes, annotations=annotations, paper_bgcolor="white", plot_bgcolor="white", **layout_axes,
    )
    return dict(data=data, layout=layout)


#: A simulation row whose values span more than this ratio gets a logarithmic axis (a diverging run).
LOG_THRESHOLD = 1000.0


def _series_needs_log(values: list[Array], threshold: float = LOG_THRESHOLD) -> bool:
    finite = [v[np.isfinite(v) & (v > 0)] for v in values]
    positive = np.concatenate(finite) if finite else np.array([])
    return positive.size > 0 and float(positive.max() / positive.min()) > threshold


def _simulation_figure(name: str, results: Sequence[SimulationResult], joints: tuple[int, int, int]) -> dict:
    """Figs. 6/7: joint-velocity norm and torque norm against time, one line per scheme."""
    data, annotations = [], []
    rows = (("speed", "joint velocity norm |q̇| (rad/s)", "rad/s"), ("torque_norm", "torque norm |τ| (N m)", "N m"))
    layout_axes: dict[str, Any] = {}
    for row, (field, title, unit) in enumerate(rows):
        suffix = "" if row == 0 else "2"
        logarithmic = _series_needs_log([np.asarray(getattr(r, field), dtype=float) for r in results])
        layout_axes[f"yaxis{suffix}"] = dict(domain=[0.55, 1.0] if row == 0 else [0.0, 0.45], anchor=f"x{suffix}",
                                             type="log" if logarithmic else "linear", gridcolor="#e8e8e8",
                                             **({"dtick": 1} if logarithmic else {}),
                                             title=dict(text=title, font=dict(size=12)))
        layout_axes[f"xaxis{suffix}"] = dict(anchor=f"y{suffix}", **({} if row == 0 else {"matches": "x"}),
                                             showticklabels=row == 1, gridcolor="#e8e8e8", showspikes=True,
                                             hoverformat=".3f",
                                             spikemode="across", spikethickness=1, spikecolor="#888",
                                             spikedash="dot", **({"title": dict(text="time (s)")} if row == 1 else {}))
        for index, result in enumerate(results):
            style = SCHEME_LINES.get(result.scheme, dict(color=_FALLBACK_COLORS[index % len(_FALLBACK_COLORS)],
                                                         dash="solid", width=2))
            label = SCHEME_NAMES.get(result.scheme, result.scheme)
            series = np.asarray(getattr(result, field), dtype=float)
            data.append(dict(
                type="scatter", mode="lines", x=np.asarray(result.t).tolist(), y=series.tolist(),
                xaxis=f"x{suffix}", yaxis=f"y{suffix}", name=label, legendgroup=result.scheme,
                showlegend=row == 0, line=style,
                hovertemplate=f"{_label(label)}<br>t = %{{x:.3f}} s<br>%{{y:.4g}} {unit}<extra></extra>",
                meta=dict(role="simulation", run=index)))
            if result.diverged:
                data.append(dict(type="scatter", mode="markers", x=[float(result.t[-1])], y=[float(series[-1])],
                                 xaxis=f"x{suffix}", yaxis=f"y{suffix}", showlegend=False, legendgroup=result.scheme,
                                 marker=dict(symbol="x", size=11, color=style["color"], line=dict(color="black", width=1)),
                                 hovertemplate=_label(f"{label} diverged: {result.reason or ''}") + "<extra></extra>",
                                 meta=dict(role="simulation-end", run=index)))
                if row == 0:
                    annotations.append(dict(x=float(result.t[-1]), y=float(np.log10(series[-1])) if logarithmic else float(series[-1]),
                                            xref="x", yref="y", text=f"{_label(result.scheme)} diverged<br>"
                                            f"at t = {result.t[-1]:.2f} s", showarrow=True, ax=-50, ay=20,
                                            font=dict(size=11, color=style["color"])))
    layout = dict(
        title=dict(text=_label(name), x=0.01, font=dict(size=15)), height=520,
        margin=dict(l=80, r=20, t=78, b=50), font=_FONT, hovermode="x", annotations=annotations,
        legend=dict(orientation="h", x=0.0, y=1.0, yanchor="bottom", xanchor="left", font=dict(size=12)),
        paper_bgcolor="white", plot_bgcolor="white", **layout_axes,
    )
    return dict(data=data, layout=layout)


def _check_simulations(simulations: Mapping[str, Sequence[SimulationResult]] | None) -> dict[str, list[SimulationResult]]:
    if simulations is None:
        return {}
    if not isinstance(simulations, Mapping):
        raise InvalidInputError("simulations must map a panel name to a list of SimulationResult (one per scheme)")
    checked = {}
    for name, results in simulations.items():
        items = [results] if isinstance(results, SimulationResult) else list(results)
        if not items or not all(isinstance(r, SimulationResult) for r in items):
            raise InvalidInputError(
                f"simulations[{name!r}] must be a non-empty list of SimulationResult (from selfmotion.simulate)")
        checked[str(name)] = items
    return checked


# -- page ---------------------------------------------------------------------------


def _plotly_js() -> str:
    try:
        from plotly.offline import get_plotlyjs
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise MissingDependencyError(
            "the HTML report needs Plotly: pip install plotly (or pip install 'selfmotion[test]')") from exc
    return get_plotlyjs()


def _script_json(value: Any) -> str:
    """JSON safe inside a <script> element (no "</" and no "<!--" sequences)."""
    text = json.dumps(to_jsonable(value), separators=(",", ":"), allow_nan=False)
    return text.replace("</", "<\\/").replace("<!--", "<\\!--")


def _landmark_table(markers: list[ReportMarker], names: list[str]) -> str:
    rows = []
    for m in markers:
        cells = [m.label, KIND_DESCRIPTIONS[m.kind], names[m.curve_index], f"{m.arc_length:.4f}", _degrees_text(m.q),
                 _radians_text(m.q), _fmt(m.curvature_norm), _fmt(m.radius_of_curvature),
                 _fmt(m.sustaining_torque_norm), _fmt(m.speed_decay_rate), m.slowed_direction or "–"]
        rows.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    head = ["label", "what", "curve", "σ (rad)", "q (deg, wrapped)", "q (rad)", "|κ| (1/rad)", "ρ (rad)",
            "|t| (N m at 1 rad/s)", "k (1/rad)", "slowed"]
    return ("<table class='marks'><thead><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr></thead><tbody>"
            + "".join(rows) + "</tbody></table>")


def _curve_table(curves: list[SelfMotionCurve], names: list[str]) -> str:
    rows = []
    for curve, name in zip(curves, names):
        summary = curve.summary()
        factors = summary.get("lap_speed_factors")
        cells = [name, "single point" if curve.is_point else ("closed" if curve.closed else f"open ({curve.stop_reason})"),
                 f"{curve.length:.4f}", str(curve.samples), _fmt(summary.get("curvature_max", np.nan)),
                 _fmt(summary.get("sustaining_torque_norm_max", np.nan)),
                 _fmt(curve.loop_integral) if curve.loop_integral is not None else "–",
                 f"×{factors['+']:.4g} / ×{factors['-']:.4g}" if factors else "–"]
        rows.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>")
    head = ["curve", "shape", "length (rad)", "samples", "max |κ| (1/rad)", "max |t| (N m at 1 rad/s)",
            "∮ k dσ", "speed per lap (+u / −u)"]
    return ("<table class='curves'><thead><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr></thead><tbody>"
            + "".join(rows) + "</tbody></table>")


_STYLE = """
body { font-family: Helvetica, Arial, sans-serif; color: #222; margin: 0 auto; max-width: 1200px; padding: 12px 20px 40px; }
h1 { font-size: 22px; margin: 8px 0 4px; }
h2 { font-size: 17px; margin: 26px 0 6px; border-bottom: 1px solid #ddd; padding-bottom: 3px; }
p.help { color: #555; font-size: 13.5px; margin: 4px 0 10px; line-height: 1.45; }
.plot { border: 1px solid #e2e2e2; border-radius: 4px; margin: 6px 0 14px; }
table { border-collapse: collapse; font-size: 12.5px; margin: 6px 0 12px; }
th, td { border: 1px solid #ddd; padding: 3px 7px; text-align: left; white-space: nowrap; }
th { background: #f4f4f4; }
.scroll { overflow-x: auto; }
code { background: #f3f3f3; padding: 0 3px; }
summary { font-size: 17px; font-weight: bold; margin: 22px 0 6px; cursor: pointer; }
"""

# Plots every figure, then links them. Every handler is guarded: a failure to
# link must never break the plots themselves.
_SCRIPT = r"""
(function () {
  "use strict";
  var spec = JSON.parse(document.getElementById("selfmotion-data").textContent);
  var report = { ready: false, links: spec.links, errors: [] };
  window.selfmotionReport = report;
  function guard(where, fn) {
    return function (ev) {
      try { fn(ev); } catch (err) { report.errors.push(where + ": " + err); if (window.console) console.warn(where, err); }
    };
  }
  function nearest(sorted, value) {
    var lo = 0, hi = sorted.length - 1;
    if (hi < 0) return -1;
    while (hi - lo > 1) { var mid = (lo + hi) >> 1; if (sorted[mid] < value) lo = mid; else hi = mid; }
    return Math.abs(sorted[hi] - value) < Math.abs(sorted[lo] - value) ? hi : lo;
  }
  var scene = document.getElementById("joint-space");
  var cursorIndex = spec.figures["joint-space"].data.length - 1;
  function moveCursor(point) {
    if (!point) return;
    Plotly.restyle(scene, { x: [[point[0]]], y: [[point[1]]], z: [[point[2]]] }, [cursorIndex]);
    report.cursor = point;
  }
  var pending = [];
  Object.keys(spec.figures).forEach(function (id) {
    var fig = spec.figures[id];
    pending.push(Plotly.newPlot(id, fig.data, fig.layout, fig.config));
  });
  Promise.all(pending).then(function () {
    var fig4 = document.getElementById("fig4");
    var link4 = spec.links.fig4;
    if (fig4 && link4) {
      var onFig4 = guard("fig4 hover", function (ev) {
        if (!ev || !ev.points || !ev.points.length) return;
        var i = nearest(link4.arc_length, ev.points[0].x);
        if (i >= 0) moveCursor(link4.points[i]);
      });
      fig4.on("plotly_hover", onFig4);
      fig4.on("plotly_click", onFig4);
      var lastShape = fig4.layout.shapes.length - 1;
      scene.on("plotly_hover", guard("3d hover", function (ev) {
        if (!ev || !ev.points || !ev.points.length) return;
        var p = ev.points[0], meta = p.data && p.data.meta;
        if (!meta || meta.role !== "curve" || meta.curve !== link4.curve || !p.customdata) return;
        var sigma = p.customdata[1];
        if (sigma === null || sigma === undefined) return;
        var update = {};
        update["shapes[" + lastShape + "].x0"] = sigma;
        update["shapes[" + lastShape + "].x1"] = sigma;
        update["shapes[" + lastShape + "].visible"] = true;
        Plotly.relayout(fig4, update);
        report.fig4Cursor = sigma;
      }));
    }
    (spec.links.simulations || []).forEach(function (panel) {
      var gd = document.getElementById(panel.id);
      if (!gd) return;
      var onSim = guard("simulation hover", function (ev) {
        if (!ev || !ev.points || !ev.points.length) return;
        var p = ev.points[0], meta = p.data && p.data.meta;
        if (!meta || meta.run === undefined) return;
        var run = panel.runs[meta.run];
        var i = nearest(run.t, p.x);
        if (i >= 0) moveCursor(run.points[i]);
      });
      gd.on("plotly_hover", onSim);
      gd.on("plotly_click", onSim);
    });
    report.ready = true;
  }).catch(function (err) {
    report.errors.push("plotting: " + err);
    if (window.console) console.error("selfmotion report: plotting failed", err);
  });
})();
"""


def build_html_report(
    curves: SelfMotionCurve | Sequence[SelfMotionCurve],
    *,
    fig4_curve: SelfMotionCurve | None = None,
    simulations: Mapping[str, Sequence[SimulationResult]] | None = None,
    title: str = "Self-motion curves and their kinetics",
    curve_names: Sequence[str] | None = None,
    joints: Sequence[int] = (0, 1, 2),
) -> str:
    """The report page as a string; see :func:`write_html_report`."""
    items = _as_curves(curves)
    if fig4_curve is not None:
        if not isinstance(fig4_curve, SelfMotionCurve):
            raise InvalidInputError(f"fig4_curve must be a SelfMotionCurve, got {type(fig4_curve).__name__}")
        if fig4_curve.kinetics is None or fig4_curve.samples < 2:
            raise InvalidInputError("fig4_curve is a single point: it has no kinetics to plot against arc length")
    names = _curve_names(items, curve_names)
    if fig4_curve is not None and not any(fig4_curve is c for c in items):
        items = items + [fig4_curve]  # drawn in 3D too, so the link has something to point at
        names = names + [f"Fig. 4 curve: tip at {_target_text(fig4_curve.target)}"]
    n = items[0].q.shape[1]
    if any(c.q.shape[1] != n for c in items):
        raise InvalidInputError("all curves must belong to arms with the same number of joints")
    picked = _check_joints(joints, n)
    runs = _check_simulations(simulations)
    markers = report_markers(items)

    figures: dict[str, dict] = {"joint-space": _joint_space_figure(items, names, markers, picked, n)}
    links: dict[str, Any] = {"simulations": []}
    sections = []
    if fig4_curve is not None:
        index = next(i for i, c in enumerate(items) if c is fig4_curve)
        figures["fig4"] = _fig4_figure(fig4_curve, names[index], [m for m in markers if m.curve_index == index])
        links["fig4"] = dict(curve=index, arc_length=fig4_curve.arc_length,
                             points=wrap_degrees(fig4_curve.q[:, list(picked)]))
        sections.append(
            "<h2>Kinetics along one curve (the paper's Fig. 4)</h2><p class='help'>At a self-motion speed of 1 rad/s. "
            "Hover a panel: the yellow cursor in the 3D plot shows that configuration; hover the curve in 3D: a "
            "cursor line shows its arc length here.</p><div id='fig4' class='plot'></div>")
    for number, (name, results) in enumerate(runs.items()):
        panel_id = f"simulation-{number + 1}"
        figures[panel_id] = _simulation_figure(name, results, picked)
        links["simulations"].append(dict(id=panel_id, runs=[
            dict(t=np.asarray(r.t, dtype=float), points=wrap_degrees(np.asarray(r.q)[:, list(picked)])) for r in results]))
        if number == 0:
            sections.append("<h2>Simulated self-motions (the paper's Figs. 6 and 7)</h2><p class='help'>Joint-velocity "
                            "and torque norms against time, one line per scheme; hover a line to see the arm's "
                            "configuration at that time in the 3D plot.</p>")
        sections.append(f"<div id='{panel_id}' class='plot'></div>")
    for figure in figures.values():
        figure["config"] = dict(_PLOT_CONFIG)

    payload = _script_json({"figures": figures, "links": links})
    body = f"""<h1>{html.escape(title)}</h1>
<p class='help'>Generated by <code>selfmotion</code> (Maciejewski 1991). Drag to rotate the 3D plot, scroll to zoom,
double-click to reset; click a legend entry to hide it. Joint angles are in degrees, wrapped to (−180°, 180°]
(lines are cut where a curve wraps round). Colour: the way the torque-minimizing homogeneous acceleration −k u
points (eq. 18). Hover a marker for its configuration and kinetics.</p>
<div id='joint-space' class='plot'></div>
{''.join(sections)}
<h2>Curves</h2><div class='scroll'>{_curve_table(items, names)}</div>
<details{' open' if len(markers) <= OPEN_TABLE_ROWS else ''}><summary>Marked points ({len(markers)}): configurations
and kinetics</summary><div class='scroll'>{_landmark_table(markers, names)}</div></details>"""
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>{html.escape(title)}</title>
<style>{_STYLE}</style>
<script type="text/javascript">{_plotly_js()}</script>
</head>
<body>
{body}
<script type="application/json" id="selfmotion-data">{payload}</script>
<script type="text/javascript">{_SCRIPT}</script>
</body>
</html>
"""


def write_html_report(
    path: str | os.PathLike[str],
    curves: SelfMotionCurve | Sequence[SelfMotionCurve],
    *,
    fig4_curve: SelfMotionCurve | None = None,
    simulations: Mapping[str, Sequence[SimulationResult]] | None = None,
    title: str = "Self-motion curves and their kinetics",
    curve_names: Sequence[str] | None = None,
    joints: Sequence[int] = (0, 1, 2),
) -> Path:
    """Write the interactive report (one self-contained ``.html`` file, plotly.js inside) atomically.

    Args:
        path: the output file.
        curves: the self-motion curves to draw in 3D joint space (one or several).
        fig4_curve: a curve for the Fig. 4 panels (drawn in 3D too if not among ``curves``).
        simulations: ``{panel name: [SimulationResult, ...]}`` (one result per
            scheme) for the Figs. 6/7 panels, e.g. ``{"Fig. 6: from E1 (+u)": [...]}``.
        title: page title.
        curve_names: one name per curve (default "curve i: tip at (x, y) m").
        joints: the three joints on the 3D axes (0-based; default the first three).

    Returns:
        the path written.

    Raises:
        InvalidInputError: no curves, a wrong type, a single-point ``fig4_curve``,
            bad ``joints`` or ``curve_names``.
        MissingDependencyError: Plotly is not installed.
    """
    page = build_html_report(curves, fig4_curve=fig4_curve, simulations=simulations, title=title,
                             curve_names=curve_names, joints=joints)
    return write_text(path, page)

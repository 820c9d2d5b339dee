"""The 2D panels of the report: the paper's Fig. 4 (kinetics along one curve) and Figs. 6/7 (simulations).

Fig. 4: acceleration norm ``|kappa|`` (rad/s^2), inertial torque norm
``|H kappa|`` and total torque norm ``|t + g|`` (N m) against arc length, at a
self-motion speed of 1 rad/s, with the curvature extremes A..D marked (their
values from the curve's spline, :func:`~selfmotion.report.markers.series_at`)
and a hidden cursor line (the last shape) that the 3D plot moves.

Figs. 6/7: joint-velocity norm ``|qd|`` (rad/s) and torque norm ``|tau|``
(N m) against time (s), one line per scheme (styles of
:mod:`selfmotion.styles`); a row whose values span more than
:data:`LOG_THRESHOLD` gets a logarithmic axis, and a diverged run ends with a
cross, and a hidden cursor line (the last shape) follows a robot view of a run. Traces carry ``meta.role`` ("fig4", "simulation", "simulation-end")
and, for simulations, ``meta.run`` (the index of the run).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
import plotly.graph_objects as go

from ..simulation.run import SimulationResult
from ..styles import scheme_style
from ..curves.curve import SelfMotionCurve
from .joint_figure import FONT
from .markers import ReportMarker, curve_norms, series_at
from .text import plotly_label
from ..typing import Array


#: A simulation row whose values span more than this ratio gets a logarithmic axis (a diverging run).
LOG_THRESHOLD = 1000.0

_GRID = "#e8e8e8"
_SPIKES = dict(showspikes=True, spikemode="across", spikethickness=1, spikecolor="#888", spikedash="dot",
               hoverformat=".3f")


def fig4_figure(curve: SelfMotionCurve, name: str, markers: Sequence[ReportMarker]) -> go.Figure:
    """Fig. 4 for ``curve`` (with kinetics); ``markers`` are the curve's (its curvature extremes are marked)."""
    norms = curve_norms(curve)
    panels = [("acceleration norm |κ|", "rad/s²", norms["curvature"]),
              ("inertial torque norm |H κ|", "N m", norms["inertial"]),
              ("total torque norm |t + g|", "N m", norms["total"])]
    arcs = curve.arc_length
    extremes = [m for m in markers if m.kind.startswith("curvature")]
    extreme_arcs = np.array([m.arc_length for m in extremes])
    figure = go.Figure()
    gap, height = 0.05, (1.0 - 2 * 0.05) / 3
    axes: dict[str, Any] = {}
    for row, (label, unit, values) in enumerate(panels):
        suffix = "" if row == 0 else str(row + 1)
        bottom = 1.0 - (row + 1) * height - row * gap
        axes[f"yaxis{suffix}"] = dict(domain=[max(bottom, 0.0), bottom + height], rangemode="tozero",
                                      title=dict(text=f"{label}<br>({unit})", font=dict(size=12)),
                                      gridcolor=_GRID, zeroline=False, anchor=f"x{suffix}")
        axes[f"xaxis{suffix}"] = dict(
            anchor=f"y{suffix}", range=[float(arcs[0]), float(arcs[-1])], showticklabels=row == 2, gridcolor=_GRID,
            **_SPIKES, **({} if row == 0 else {"matches": "x"}),
            **({"title": dict(text="arc length σ along the self-motion curve (rad)")} if row == 2 else {}))
        figure.add_trace(go.Scatter(
            mode="lines", x=arcs, y=values, xaxis=f"x{suffix}", yaxis=f"y{suffix}", name=label, showlegend=False,
            line=dict(color="black", width=2), meta=dict(role="fig4"),
            hovertemplate=f"σ = %{{x:.4f}} rad<br>{label} = %{{y:.4g}} {unit}<extra></extra>"))
        if extremes:
            figure.add_trace(go.Scatter(
                mode="markers", x=extreme_arcs, y=series_at(curve, values, extreme_arcs), xaxis=f"x{suffix}",
                yaxis=f"y{suffix}", showlegend=False, name="curvature extremes", text=[m.label for m in extremes],
                marker=dict(size=8, color=["black" if m.kind == "curvature-max" else "white" for m in extremes],
                            line=dict(color="black", width=1.5)), meta=dict(role="fig4"),
                hovertemplate=f"<b>%{{text}}</b><br>σ = %{{x:.4f}} rad<br>{label} = %{{y:.4g}} {unit}<extra></extra>"))
    shapes = [dict(type="line", xref="x", yref="paper", x0=m.arc_length, x1=m.arc_length, y0=0, y1=1,
                   line=dict(color="#999", width=1, dash="dash"), layer="below") for m in extremes]
    # The cursor line driven from the 3D plot (the last shape; hidden until used).
    shapes.append(dict(type="line", xref="x", yref="paper", x0=float(arcs[0]), x1=float(arcs[0]), y0=0, y1=1,
                       visible=False, line=dict(color="#c99700", width=2)))
    annotations = [dict(x=m.arc_length, y=1.0, xref="x", yref="paper", text=f"<b>{plotly_label(m.label)}</b>",
                        showarrow=False, yanchor="bottom", font=dict(size=13)) for m in extremes]
    figure.update_layout(
        title=dict(text=f"Fig. 4: sustaining a self-motion of 1 rad/s along {plotly_label(name)}", x=0.01,
                   font=dict(size=15)),
        height=620, margin=dict(l=90, r=20, t=70, b=55), font=FONT, hovermode="x", showlegend=False,
        shapes=shapes, annotations=annotations, paper_bgcolor="white", plot_bgcolor="white", template="none", **axes)
    return figure


def needs_log_axis(values: Sequence[Array], threshold: float = LOG_THRESHOLD) -> bool:
    """Whether the positive finite values span more than ``threshold`` (max / min)."""
    finite = [v[np.isfinite(v) & (v > 0)] for v in values]
    positive = np.concatenate(finite) if finite else np.array([])
    return positive.size > 0 and float(positive.max() / positive.min()) > threshold


def simulation_figure(name: str, results: Sequence[SimulationResult]) -> go.Figure:
    """Figs. 6/7: joint-velocity norm (top) and torque norm (bottom) against time, one line per scheme."""
    figure = go.Figure()
    rows = (("speed", "joint velocity norm |q̇| (rad/s)", "rad/s"), ("torque_norm", "torque norm |τ| (N m)", "N m"))
    axes: dict[str, Any] = {}
    for row, (field, title, unit) in enumerate(rows):
        suffix = "" if row == 0 else "2"
        logarithmic = needs_log_axis([np.asarray(getattr(r, field), dtype=float) for r in results])
        axes[f"yaxis{suffix}"] = dict(domain=[0.55, 1.0] if row == 0 else [0.0, 0.45], anchor=f"x{suffix}",
                                      type="log" if logarithmic else "linear", gridcolor=_GRID,
                                      **({"dtick": 1} if logarithmic else {}),
                                      title=dict(text=title, font=dict(size=12)))
        axes[f"xaxis{suffix}"] = dict(anchor=f"y{suffix}", showticklabels=row == 1, gridcolor=_GRID, **_SPIKES,
                                      **({} if row == 0 else {"matches": "x"}),
                                      **({"title": dict(text="time (s)")} if row == 1 else {}))
        for index, result in enumerate(results):
            style = scheme_style(result.scheme, index)
            line = dict(color=style.color, dash=style.dash, width=style.plotly_width)
            t = np.asarray(result.t, dtype=float)
            series = np.asarray(getattr(result, field), dtype=float)
            figure.add_trace(go.Scatter(
                mode="lines", x=t, y=series, xaxis=f"x{suffix}", yaxis=f"y{suffix}", name=style.label,
                legendgroup=result.scheme, showlegend=row == 0, line=line, meta=dict(role="simulation", run=index),
                hovertemplate=f"{plotly_label(style.label)}<br>t = %{{x:.3f}} s<br>%{{y:.4g}} {unit}<extra></extra>"))
            if not result.diverged:
                continue
            figure.add_trace(go.Scatter(
                mode="markers", x=[float(t[-1])], y=[float(series[-1])], xaxis=f"x{suffix}", yaxis=f"y{suffix}",
                showlegend=False, legendgroup=result.scheme, meta=dict(role="simulation-end", run=index),
                marker=dict(symbol="x", size=11, color=style.color, line=dict(color="black", width=1)),
                hovertemplate=plotly_label(f"{style.label} diverged: {result.reason or ''}") + "<extra></extra>"))
            if row == 0:
                figure.add_annotation(
                    x=float(t[-1]), y=float(np.log10(series[-1])) if logarithmic else float(series[-1]),
                    xref="x", yref="y", text=f"{plotly_label(result.scheme)} diverged<br>at t = {t[-1]:.2f} s",
                    showarrow=True, ax=-50, ay=20, font=dict(size=11, color=style.color))
    figure.update_layout(
        title=dict(text=plotly_label(name), x=0.01, font=dict(size=15)), height=520,
        margin=dict(l=80, r=20, t=78, b=50), font=FONT, hovermode="x",
        legend=dict(orientation="h", x=0.0, y=1.0, yanchor="bottom", xanchor="left", font=dict(size=12)),
        paper_bgcolor="white", plot_bgcolor="white", template="none", **axes,
        # The cursor line driven by a robot view of one of the runs (the only shape; hidden until used).
        shapes=[dict(type="line", xref="x", yref="paper", x0=0.0, x1=0.0, y0=0, y1=1, visible=False,
                     line=dict(color="#c99700", width=2))])
    return figure

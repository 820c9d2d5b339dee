"""The report's HTML tables: one row per curve, one row per marked point."""

from __future__ import annotations

import html
from typing import Sequence

import numpy as np

from ..styles import MARK_DESCRIPTIONS
from ..curves.curve import SelfMotionCurve
from .markers import ReportMarker
from .text import degrees_text, number_text, radians_text


def html_table(css_class: str, head: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    """A ``<table>`` of plain-text cells (every cell escaped)."""
    header = "".join(f"<th>{html.escape(h)}</th>" for h in head)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table class='{css_class}'><thead><tr>{header}</tr></thead><tbody>{body}</tbody></table>"


def marker_table(markers: Sequence[ReportMarker], names: Sequence[str]) -> str:
    """Label, kind, curve, sigma, q (deg, rad) and the kinetics of every marker."""
    rows = [[m.label, MARK_DESCRIPTIONS[m.kind], names[m.curve_index], f"{m.arc_length:.4f}", degrees_text(m.q),
             radians_text(m.q), number_text(m.curvature_norm), number_text(m.radius_of_curvature),
             number_text(m.sustaining_torque_norm), number_text(m.speed_decay_rate), m.slowed_direction or "–"]
            for m in markers]
    head = ["label", "what", "curve", "σ (rad)", "q (deg, wrapped)", "q (rad)", "|κ| (1/rad)", "ρ (rad)",
            "|t| (N m at 1 rad/s)", "k (1/rad)", "slowed"]
    return html_table("marks", head, rows)


def curve_table(curves: Sequence[SelfMotionCurve], names: Sequence[str]) -> str:
    """Shape, length, samples, largest ``|kappa|`` and ``|t|``, loop integral and lap speed factors per curve."""
    rows = []
    for curve, name in zip(curves, names):
        summary = curve.summary()
        factors = summary.get("lap_speed_factors")
        shape = "single point" if curve.is_point else ("closed" if curve.closed else f"open ({curve.stop_reason})")
        rows.append([name, shape, f"{curve.length:.4f}", str(curve.samples),
                     number_text(summary.get("curvature_max", np.nan)),
                     number_text(summary.get("sustaining_torque_norm_max", np.nan)),
                     number_text(curve.loop_integral) if curve.loop_integral is not None else "–",
                     f"×{factors['+']:.4g} / ×{factors['-']:.4g}" if factors else "–"])
    head = ["curve", "shape", "length (rad)", "samples", "max |κ| (1/rad)", "max |t| (N m at 1 rad/s)",
            "∮ k dσ", "speed per lap (+u / −u)"]
    return html_table("curves", head, rows)

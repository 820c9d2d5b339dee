"""Text of the report: Plotly labels, numbers, configurations, marker hover texts, curve names."""

from __future__ import annotations

import html
from typing import Any, Sequence

import numpy as np

from ..errors import InvalidInputError
from ..styles import MARK_DESCRIPTIONS, wrap_degrees
from ..curves.curve import SelfMotionCurve
from .markers import ReportMarker
from ..typing import Array



def plotly_label(text: str) -> str:
    """Text for Plotly's HTML-like labels: ``<``, ``>`` and ``&`` escaped (quotes kept: Plotly shows them as typed)."""
    return html.escape(str(text), quote=False)


def number_text(value: float | None, digits: int = 4) -> str:
    """``digits`` significant digits; "inf" or "n/a" for a non-finite value."""
    if value is None or not np.isfinite(value):
        return "inf" if value is not None and np.isinf(value) else "n/a"
    return f"{value:.{digits}g}"


def degrees_text(q: Array) -> str:
    """Wrapped to (-180, 180] deg, as plotted (no "-0.00")."""
    return "(" + ", ".join(f"{round(float(v), 2) + 0.0:.2f}°" for v in wrap_degrees(q)) + ")"


def radians_text(q: Array) -> str:
    """Wrapped to (-pi, pi] rad, the same angles as :func:`degrees_text`."""
    return "(" + ", ".join(f"{round(float(v), 4) + 0.0:.4f}" for v in np.radians(wrap_degrees(q))) + ") rad"


def slowed_text(marker: ReportMarker) -> str:
    """The hover line on the direction torque minimization slows at the marker."""
    if not marker.slowed_direction:
        return "slowed direction: neither (k = 0 here; it changes sign)"
    other = "-u" if marker.slowed_direction == "+u" else "+u"
    return f"slowed direction: {marker.slowed_direction} (travel along {other} is sped up)"


def marker_hover(marker: ReportMarker, curve_name: str) -> str:
    """The hover text of a marker: label, kind, curve, q (deg, rad), sigma and the kinetics there."""
    lines = [f"<b>{plotly_label(marker.label)}</b>: {MARK_DESCRIPTIONS[marker.kind]}", plotly_label(curve_name),
             f"q = {degrees_text(marker.q)}", f"q = {radians_text(marker.q)}",
             f"arc length σ = {marker.arc_length:.4f} rad"]
    if marker.kind == "singular":
        lines.append(f"singularity measure {number_text(marker.value, 3)}; u undefined, flips sign here")
        return "<br>".join(lines)
    lines += [f"|κ| = {number_text(marker.curvature_norm)} 1/rad,  ρ = {number_text(marker.radius_of_curvature)} rad",
              f"|t| = {number_text(marker.sustaining_torque_norm)} N m at 1 rad/s",
              f"k = {number_text(marker.speed_decay_rate)} 1/rad", slowed_text(marker)]
    if marker.kind in ("stable", "unstable"):
        lines.append(f"dk/dσ = {number_text(marker.value)} 1/rad²")
    return "<br>".join(lines)


def target_text(target: Any) -> str:
    """A position target as "(x, y) m"; "a pose target" otherwise."""
    values = np.asarray(target, dtype=float) if np.ndim(target) <= 1 else None
    if values is None or values.size > 3:
        return "a pose target"
    return "(" + ", ".join(f"{v:.3g}" for v in np.atleast_1d(values)) + ") m"


def curve_names(curves: list[SelfMotionCurve], names: Sequence[str] | None) -> list[str]:
    """The given names (one per curve) or "curve i: tip at (x, y) m"."""
    if names is not None:
        names = [str(name) for name in names]
        if len(names) != len(curves):
            raise InvalidInputError(f"curve_names has {len(names)} names for {len(curves)} curves; give one per curve")
        return names
    return [f"curve {i + 1}: tip at {target_text(c.target)}" for i, c in enumerate(curves)]

"""Cubic splines of a quantity sampled along a self-motion curve, and their extrema.

A closed curve gives periodic data (the last sample repeats the first), fitted
with a periodic cubic spline; an open curve gets a not-a-knot spline on the
traced interval. Both interpolate the samples with O(h^4) error between them.
:func:`refined_extremum` turns a spline extremum into a value of the exact
function: a bounded Brent search of the function itself (evaluated on the
curve, not on the spline) around the spline's extremum.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
from numpy.typing import ArrayLike
from scipy.interpolate import CubicSpline

from ..errors import SelfMotionError
from ..typing import Array


#: Brent's tolerance on the arc length of a refined extremum, rad. The value
#: error is second order in it, far below 1e-6 relative.
EXTREMUM_ARC_TOLERANCE = 1e-8

#: Half-width of Brent's bracket around the spline's extremum, in sample spacings
#: (the spline's extremum is within O(h^4) of the exact one).
EXTREMUM_BRACKET = 0.25


def arc_spline(arcs: Array, values: ArrayLike, closed: bool) -> CubicSpline:
    """Cubic spline of ``values`` (S, ...) over ``arcs`` (S,): periodic when ``closed``, not-a-knot otherwise.

    On a closed curve the last sample is the start again: its value is set to
    the first one's (they differ by round-off only), as the periodic fit needs.
    """
    values = np.array(values, dtype=float, copy=True)
    if closed:
        values[-1] = values[0]
        return CubicSpline(arcs, values, bc_type="periodic")
    return CubicSpline(arcs, values)


def spline_extrema(spline: CubicSpline, arcs: Array, closed: bool) -> Array:
    """Arc lengths where ``spline`` has a stationary point inside the traced interval (one lap if closed)."""
    roots = np.asarray(spline.derivative().roots(extrapolate=False), dtype=float)
    roots = roots[np.isfinite(roots)]
    if closed:
        roots = roots[roots < arcs[-1] - 1e-12]
    return roots


def refined_extremum(
    spline: CubicSpline,
    arcs: Array,
    values: Array,
    closed: bool,
    evaluate: Callable[[float], float],
    largest: bool,
    allowed: Callable[[float], bool] = lambda sigma: True,
) -> float:
    """The largest (or smallest) value of ``evaluate`` along the curve, refined between the samples.

    Args:
        spline: spline of ``values`` over ``arcs`` (see :func:`arc_spline`).
        arcs: the samples' arc lengths, rad.
        values: the quantity at the samples (exact values of ``evaluate``).
        closed: whether the curve is closed.
        evaluate: the quantity at an arc length (projected onto the curve);
            may raise an exception where it is undefined (a singular point).
        largest: maximum if True, minimum if False.
        allowed: arc lengths at which refining is allowed (not next to a singular point).

    The spline's best stationary point is refined by Brent's method on
    ``evaluate`` within :data:`EXTREMUM_BRACKET` sample spacings; the result is never worse than
    the best sample (the samples are on the curve, so that is a valid bound).
    """
    sign = 1.0 if largest else -1.0
    best_sample = float(np.max(sign * values)) * sign
    candidates = [s for s in spline_extrema(spline, arcs, closed) if allowed(float(s))]
    if not candidates:
        return best_sample
    at = max(candidates, key=lambda s: sign * float(spline(s)))
    if sign * float(spline(at)) <= sign * best_sample:
        return best_sample  # the extremum is at a sample (an end of an open curve, or a kink)
    index = int(np.clip(np.searchsorted(arcs, at), 1, arcs.size - 1))
    spacing = float(arcs[index] - arcs[index - 1])
    low, high = at - EXTREMUM_BRACKET * spacing, at + EXTREMUM_BRACKET * spacing
    if not closed:
        low, high = max(low, float(arcs[0])), min(high, float(arcs[-1]))
    from scipy.optimize import minimize_scalar

    try:
        found = minimize_scalar(lambda s: -sign * evaluate(float(s)), bounds=(low, high), method="bounded",
                                options={"xatol": EXTREMUM_ARC_TOLERANCE})
    except SelfMotionError:  # undefined somewhere in the bracket: the samples are the best we know
        return best_sample
    value = -float(found.fun) * sign
    if not np.isfinite(value):
        return best_sample
    return value if sign * value > sign * best_sample else best_sample

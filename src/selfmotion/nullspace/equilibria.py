"""Equilibria of the self-motion mode along a traced curve: where ``f(sigma) = 0``, how stiff, which basin.

THEORY.md, "The self-motion mode of a controller": the equilibria are the zeros of the generalized force
``f = -dV/dsigma``; a zero where ``f`` falls (``k = -df/dsigma > 0``) is a minimum of ``V`` (stable), one
where it rises a maximum (unstable). For a joint spring ``K_n`` with gravity compensated
``k = u^T K_n u + kappa^T K_n (q - q_n)`` (the curvature term); a mass-weighted law
``tau_0 = H kp (q_n - q)`` gives ``k = u^T H kp u + kappa^T H kp e + u^T (dH/dsigma) kp e`` (the last term,
and the gravity stiffness ``d(u^T g)/dsigma`` where gravity is not compensated, go into ``other``, by a
central difference of the exact ``f``). Where the physical angle jumps by 2 pi (outside the limits) a
fall of ``f`` from below to above zero is a cusp maximum of ``V`` (kind ``"cusp"``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from scipy.optimize import brentq

from ..result_table import Table, fields_summary, record_table
from ..curves.curve import SelfMotionCurve
from ..pointwise import kinetics
from ..typing import Array
from .along import AlongCurve, exact_point
from .law import ResolvedLaw

#: Arc step (rad) of the central difference ``-df/dsigma`` at an equilibrium.
STIFFNESS_STEP = 1e-3
#: Root tolerance in arc length, rad.
ARC_TOLERANCE = 1e-10


@dataclass(frozen=True, eq=False)
class Equilibrium:
    """A zero of the mode's generalized force.

    Attributes:
        arc_length: sigma*, rad.  q: physical configuration (n,), rad.
        kind: ``"minimum"`` (stable), ``"maximum"`` or ``"cusp"`` (unstable; a cusp where the angle wraps).
        stable: ``k > 0``.  within_limits: q* inside the joint position limits.
        potential: ``V(sigma*)`` (J), on the curve's scale (0 at the first sample).
        stiffness: ``k = -df/dsigma`` (N m/rad); nan at a cusp.
        stiffness_spring: ``u^T K_n u`` (or ``u^T H kp u``); ``None`` without a law (probe only).
        stiffness_curvature: ``kappa^T K_n (q - q_n)`` (or ``kappa^T H kp (q - q_n)``); ``None`` likewise.
        stiffness_other: the rest (mass-weighted ``dH/dsigma`` term, uncompensated gravity); ``None`` likewise.
        tangent: unit tangent ``u`` at q* along the travel (n,).  curvature: ``kappa`` (n,), 1/rad.
    """

    arc_length: float
    q: Array
    kind: str
    stable: bool
    within_limits: bool
    potential: float
    stiffness: float
    stiffness_spring: float | None
    stiffness_curvature: float | None
    stiffness_other: float | None
    tangent: Array
    curvature: Array

    def summary(self) -> dict[str, Any]:
        """The fields by name (units in the Attributes)."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row: ``arc_length`` (rad), ``q_i`` (rad), ``stable``/``within_limits`` (0/1), ``potential`` (J),
        the stiffnesses (N m/rad, NaN where unknown), ``tangent_i`` (1), ``curvature_i`` (1/rad)."""
        return record_table(self, {"arc_length": "rad", "q": "rad", "stable": "1", "within_limits": "1",
                                   "potential": "J", "stiffness": "N m/rad", "stiffness_spring": "N m/rad",
                                   "stiffness_curvature": "N m/rad", "stiffness_other": "N m/rad",
                                   "tangent": "1", "curvature": "1/rad"})


#: Forces below this fraction of the largest ``|f|`` along the curve count as zero (probe round-off).
ZERO_FRACTION = 1e-9


def zero_snapped(values: Array, scale: float) -> Array:
    """``values`` with those below ``ZERO_FRACTION * scale`` set to 0 (so round-off makes no spurious roots)."""
    return np.where(np.abs(values) <= ZERO_FRACTION * max(scale, 1e-300), 0.0, values)


def _crossings(along: AlongCurve) -> list[tuple[int, str]]:
    """Sample intervals ``i`` (between i and i+1) where ``f`` changes sign: ("root" | "cusp", index)."""
    f = zero_snapped(along.force, float(np.max(np.abs(along.force), initial=0.0)))
    found: list[tuple[int, str]] = []
    for i in range(f.size - 1):
        a, b = f[i], f[i + 1]
        if a == 0.0 or (a > 0) != (b > 0):
            if along.jumps[i]:
                if a < 0 < b:
                    found.append((i, "cusp"))
            else:
                found.append((i, "root"))
    return found


def find_equilibria(curve: SelfMotionCurve, along: AlongCurve, resolved: ResolvedLaw,
                    force: Callable[[float], float], method: str) -> list[Equilibrium]:
    """Every equilibrium along ``curve``, sorted by arc length (a closed curve's duplicate end dropped)."""
    sigma = along.arc_length
    posture = resolved.posture if resolved.posture is not None else curve.q[0]
    limits = curve.arm.limits
    result: list[Equilibrium] = []
    scale = float(np.max(np.abs(along.force), initial=0.0))

    def snapped(s: float) -> float:
        return float(zero_snapped(np.array([exact(s)]), scale)[0])

    exact, force = force, snapped
    for i, what in _crossings(along):
        a, b = float(sigma[i]), float(sigma[i + 1])
        if what == "cusp":
            star = 0.5 * (a + b)
        else:
            fa, fb = force(a), force(b)
            star = a if fa == 0.0 else b if fb == 0.0 else (
                brentq(force, a, b, xtol=ARC_TOLERANCE) if (fa > 0) != (fb > 0) else 0.5 * (a + b))
        if curve.closed and star >= float(sigma[-1]) - 1e-9:
            star = float(sigma[0])
        if result and abs(result[-1].arc_length - star) < 1e-7 or (
                curve.closed and result and abs(result[0].arc_length - star) < 1e-7):
            continue
        result.append(_equilibrium(curve, along, resolved, exact, star, what, posture, limits, method))
    return sorted(result, key=lambda e: e.arc_length)


def _equilibrium(curve: SelfMotionCurve, along: AlongCurve, resolved: ResolvedLaw, force: Callable[[float], float],
                 star: float, what: str, posture: Array, limits: object, method: str) -> Equilibrium:
    arm = curve.arm
    q, u = exact_point(curve, star, posture)
    kappa = np.asarray(kinetics(arm, q, joint_limits="ignore").curvature, dtype=float)
    potential = float(np.interp(star, along.arc_length, along.potential))
    inside = bool(arm.limits.within_position(q))
    if what == "cusp":
        return Equilibrium(star, q, "cusp", False, inside, potential, float("nan"), None, None, None, u, kappa)
    h = STIFFNESS_STEP
    if not curve.closed:
        h = min(h, max(star - float(along.arc_length[0]), 1e-6), max(float(along.arc_length[-1]) - star, 1e-6))
    numeric = -(force(star + h) - force(star - h)) / (2.0 * h)
    law = resolved.law
    spring = curvature_term = other = None
    stiffness = numeric
    if method == "analytic" and law is not None and law.posture is not None and law.posture_kind != "none":
        weight = np.diag(law.stiffness)
        if law.posture_kind == "mass-weighted":
            weight = arm.inertia(q) @ weight
        spring = float(u @ weight @ u)
        curvature_term = float(kappa @ weight @ (q - law.posture))
        exact_split = law.posture_kind == "joint-spring" and law.compensates_gravity
        other = 0.0 if exact_split else numeric - spring - curvature_term
        stiffness = spring + curvature_term + other
    stable = stiffness > 0
    return Equilibrium(star, q, "minimum" if stable else "maximum", stable, inside, potential, float(stiffness),
                       spring, curvature_term, other, u, kappa)


def basins(curve: SelfMotionCurve, equilibria: list[Equilibrium]) -> list[tuple[float, float]]:
    """For each equilibrium, the arc interval between the unstable equilibria (or the curve's ends) around it.

    On a closed curve an interval may wrap: ``(lo, hi)`` with ``hi < lo`` means ``[lo, end) + [start, hi]``.
    """
    start, end = float(curve.arc_length[0]), float(curve.arc_length[-1])
    ridges = [e.arc_length for e in equilibria if not e.stable]
    out: list[tuple[float, float]] = []
    for e in equilibria:
        if not e.stable:
            out.append((e.arc_length, e.arc_length))
            continue
        below = [r for r in ridges if r < e.arc_length]
        above = [r for r in ridges if r > e.arc_length]
        if curve.closed and ridges:
            out.append((below[-1] if below else ridges[-1], above[0] if above else ridges[0]))
        elif curve.closed:
            out.append((start, end))
        else:  # an open curve's ends bound a basin too (nudged outward: the ends belong to it)
            out.append((below[-1] if below else start - 1e-9, above[0] if above else end + 1e-9))
    return out


def in_basin(arc_length: float, basin: tuple[float, float], closed: bool) -> bool:
    """Whether ``arc_length`` lies inside ``basin`` (a wrapping interval on a closed curve, see :func:`basins`).

    The bounding maxima themselves belong to no basin (a start there is an unstable equilibrium); an open
    curve's ends do.
    """
    lo, hi = basin
    if closed and hi <= lo:
        return arc_length > lo or arc_length < hi
    return lo < arc_length < hi

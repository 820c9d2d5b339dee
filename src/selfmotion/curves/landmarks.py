"""The marked points of a self-motion curve: curvature extremes (A..D) and the E and F points.

From the curve's splines (see :class:`selfmotion.curves.curve.SelfMotionCurve`):

- A, B, C, D, then A', B', ...: local maxima and minima of ``|kappa|(sigma)``
  (the paper's Fig. 4), where the spline's derivative vanishes;
- E1, E2, ...: ``k`` crosses zero upward along the travel (a valley of the
  torque-minimization flow: stable, eq. (23)); F1, F2, ...: it crosses zero
  downward (a ridge: unstable).

Each configuration is :meth:`~selfmotion.curves.curve.SelfMotionCurve.configuration_at`
the landmark's arc length (on the task). Points within
:data:`~selfmotion.curves.curve.SINGULAR_EXCLUSION` of a singular point are left out.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .arc_splines import spline_extrema
from .curve import Landmark, SelfMotionCurve

#: Curvature extremes below this fraction of a curve's largest |kappa| lie on
#: straight stretches (round-off) and are not reported.
CURVATURE_FLOOR = 1e-6

#: |kappa| (1/rad) at or below which a stretch of curve counts as straight.
STRAIGHT_CURVATURE = 1e-9


def curvature_extrema(curve: SelfMotionCurve) -> list[Landmark]:
    """Local maxima and minima of ``|kappa|`` in order of arc length, labelled by :func:`extremum_label`."""
    if not curve.has_splines:
        return []
    spline = curve.norm_spline("curvature")
    # Where the curve is straight (|kappa| at round-off level) its "extremes" are noise.
    floor = max(CURVATURE_FLOOR * float(np.max(curve.norm_values("curvature"))), STRAIGHT_CURVATURE)
    found: list[Landmark] = []
    for sigma in spline_extrema(spline, curve.arc_length, curve.closed):
        value = float(spline(sigma))
        if value <= floor or curve.near_singular_point(float(sigma)):
            continue
        kind = "curvature-max" if float(spline(sigma, 2)) < 0 else "curvature-min"
        found.append(Landmark(extremum_label(len(found)), kind, float(sigma), curve.configuration_at(float(sigma)),
                              value))
    return found


def stable_and_unstable_points(curve: SelfMotionCurve) -> tuple[list[Landmark], list[Landmark]]:
    """The E points (``dk/dsigma > 0`` at ``k = 0``) and F points (``dk/dsigma < 0``), in order of arc length."""
    if not curve.has_splines:
        return [], []
    spline = curve.decay_rate_spline
    stable: list[Landmark] = []
    unstable: list[Landmark] = []
    for sigma in spline.roots(extrapolate=False):
        if not np.isfinite(sigma) or (curve.closed and sigma >= curve.arc_length[-1] - 1e-12):
            continue
        slope = float(spline(sigma, 1))
        if slope == 0.0 or curve.near_singular_point(float(sigma)):
            continue
        group = stable if slope > 0 else unstable
        group.append(Landmark(f"{'E' if slope > 0 else 'F'}{len(group) + 1}", "stable" if slope > 0 else "unstable",
                              float(sigma), curve.configuration_at(float(sigma)), slope))
    return stable, unstable


def with_landmarks(curve: SelfMotionCurve) -> SelfMotionCurve:
    """The same curve with its A..D, E and F points found."""
    stable, unstable = stable_and_unstable_points(curve)
    return replace(curve, curvature_extrema=curvature_extrema(curve), stable_points=stable, unstable_points=unstable)


def extremum_label(index: int) -> str:
    """A, B, C, D, then A', B', ... (a symmetric curve repeats its extremes)."""
    return "ABCD"[index % 4] + "'" * (index // 4)


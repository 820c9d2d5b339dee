"""The labelled points of the report (A..D, E/F, S) and the kinetics shown at each.

A landmark's own arc length, configuration and value are the tracer's refined
ones (:class:`~selfmotion.curves.tracing.Landmark`: a root of the spline of
``d|kappa|/dsigma`` or of ``k``, projected onto the task). The other kinetics
at that arc length (``|kappa|`` at E/F, ``|t|`` and ``k`` everywhere) come from
the same kind of interpolant the tracer refines with: a cubic spline of the
sampled series in arc length, periodic on a closed curve
(:func:`series_at`). ``k`` at E/F is 0 by definition (they are its roots).

Kinetics are along the curve's direction of travel (see
:mod:`selfmotion.curves.tracing`), so the sign of ``k`` refers to that ``u``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy.interpolate import CubicSpline

from ..errors import InvalidInputError
from ..styles import wrap_degrees
from ..curves.curve import SelfMotionCurve
from ..typing import Array


#: Singular points of different curves closer than this (rad, wrapped) are one configuration.
SAME_SINGULAR_POINT = 1e-3


@dataclass(frozen=True)
class ReportMarker:
    """A labelled point of a curve, with the kinetics shown in its hover text.

    Attributes:
        label: "A", "B'", "E1", "F2", "S1", ...
        kind: "curvature-max", "curvature-min", "stable", "unstable" or "singular".
        curve_index: index of the curve it belongs to (the first, for a singular
            point shared by several curves).
        arc_length: sigma along that curve, rad.
        q: configuration (n,), rad (unwrapped, as traced).
        curvature_norm: ``|kappa|``, 1/rad (NaN at a singular point).
        radius_of_curvature: ``rho = 1/|kappa|``, rad (0 at a singular point).
        sustaining_torque_norm: ``|t|``, N m at 1 rad/s (NaN at a singular point).
        speed_decay_rate: ``k``, 1/rad, along the curve's direction of travel
            (0 at E/F, NaN at a singular point).
        slowed_direction: "+u" (``k > 0``) or "-u" (``k < 0``): the direction of
            travel torque minimization slows (the other is sped up); "" where
            ``k = 0`` (E/F) or undefined (S).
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


def as_curves(curves: SelfMotionCurve | Sequence[SelfMotionCurve]) -> list[SelfMotionCurve]:
    """One curve or several, as a non-empty list (InvalidInputError otherwise)."""
    items = [curves] if isinstance(curves, SelfMotionCurve) else list(curves)
    if not items:
        raise InvalidInputError("write_html_report needs at least one SelfMotionCurve (got an empty sequence)")
    for item in items:
        if not isinstance(item, SelfMotionCurve):
            raise InvalidInputError(
                f"curves must be SelfMotionCurve objects (from selfmotion.trace), got {type(item).__name__}")
    return items


def has_kinetics(curve: SelfMotionCurve) -> bool:
    """Whether the curve is more than a point and carries kinetics along it."""
    return curve.kinetics is not None and curve.samples >= 2


def curve_norms(curve: SelfMotionCurve) -> dict[str, Array]:
    """Sampled series (S,) of a curve with kinetics, at 1 rad/s: ``|kappa|`` (1/rad), ``|H kappa|``,
    ``|t|``, ``|t + g|`` (N m) and ``k`` (1/rad)."""
    kin = curve.kinetics
    assert kin is not None
    return {
        "curvature": np.linalg.norm(kin.curvature, axis=-1),
        "inertial": np.linalg.norm(kin.torque_inertial, axis=-1),
        "sustaining": np.linalg.norm(kin.sustaining_torque, axis=-1),
        "total": np.linalg.norm(kin.sustaining_torque + kin.torque_gravity, axis=-1),
        "decay": np.asarray(kin.speed_decay_rate, dtype=float),
    }


def series_at(curve: SelfMotionCurve, values: Array, arc_length: float | Array) -> Array:
    """A series sampled along ``curve`` (S,), at arc lengths ``arc_length`` (rad): its cubic spline in arc length.

    Periodic (first sample's value closes the loop) on a closed curve, not-a-knot
    on an open one: the interpolant the tracer locates its landmarks on, so a
    curvature extreme's ``|kappa|`` series value equals the landmark's value.
    Fewer than 4 samples: linear.
    """
    arcs = curve.arc_length
    samples = np.asarray(values, dtype=float)
    if arcs.size < 4:
        return np.asarray(np.interp(arc_length, arcs, samples), dtype=float)
    if curve.closed:
        samples = samples.copy()
        samples[-1] = samples[0]
        spline = CubicSpline(arcs, samples, bc_type="periodic")
    else:
        spline = CubicSpline(arcs, samples)
    return np.asarray(spline(arc_length), dtype=float)


def _curve_markers(curve: SelfMotionCurve, index: int) -> list[ReportMarker]:
    norms = curve_norms(curve)
    marks = [*curve.curvature_extrema, *curve.stable_points, *curve.unstable_points]
    if not marks:
        return []
    arcs = np.array([mark.arc_length for mark in marks])
    kappa = series_at(curve, norms["curvature"], arcs)
    torque = series_at(curve, norms["sustaining"], arcs)
    decay = series_at(curve, norms["decay"], arcs)
    found = []
    for mark, kappa_i, torque_i, decay_i in zip(marks, kappa, torque, decay):
        is_extreme = mark.kind.startswith("curvature")
        curvature = float(mark.value) if is_extreme else float(kappa_i)  # the tracer's refined value
        k = float(decay_i) if is_extreme else 0.0  # E/F are the roots of k
        slowed = ("+u" if k > 0 else "-u") if k != 0.0 else ""
        found.append(ReportMarker(
            mark.label, mark.kind, index, float(mark.arc_length), np.asarray(mark.q, dtype=float), curvature,
            1.0 / curvature if curvature > 0 else np.inf, float(torque_i), k, slowed, float(mark.value)))
    return found


def _singular_markers(curves: list[SelfMotionCurve]) -> list[ReportMarker]:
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
    items = as_curves(curves)
    markers = [m for index, curve in enumerate(items) if has_kinetics(curve) for m in _curve_markers(curve, index)]
    return markers + _singular_markers(items)

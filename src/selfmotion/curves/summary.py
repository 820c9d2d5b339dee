"""The reports of a :class:`~selfmotion.curves.curve.SelfMotionCurve`: its JSON summary and its CSV table.

:meth:`~selfmotion.curves.curve.SelfMotionCurve.summary` and
:meth:`~selfmotion.curves.curve.SelfMotionCurve.table` call these. Every ``<name>_min`` /
``<name>_max`` of the summary is the refined extreme of
:meth:`~selfmotion.curves.curve.SelfMotionCurve.norm_range`, not a sample extreme.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from ..pointwise.tables import kinetics_parts
from ..result_table import Table, series_columns

if TYPE_CHECKING:
    from .curve import Landmark, SelfMotionCurve

#: The norms :func:`curve_summary` reports as ``<name>_min`` / ``<name>_max``: summary
#: name -> the :class:`~selfmotion.pointwise.result.Kinetics` field it is the norm of.
SUMMARY_NORMS = {"curvature": "curvature", "sustaining_torque_norm": "sustaining_torque",
                 "inertial_torque_norm": "torque_inertial", "coriolis_torque_norm": "torque_coriolis"}


def curve_summary(curve: SelfMotionCurve) -> dict[str, Any]:
    """The JSON summary (field names are part of the public interface); extremes are refined."""

    def marks(items: list[Landmark]) -> list[dict[str, Any]]:
        return [{"label": m.label, "kind": m.kind, "arc_length": m.arc_length, "q": m.q, "value": m.value}
                for m in items]

    out: dict[str, Any] = {
        "arm": curve.arm_name,
        "target": curve.target,
        "closed": curve.closed,
        "stop_reason": curve.stop_reason,
        "single_point": curve.is_point,
        "length": curve.length,
        "samples": curve.samples,
        "max_task_error": curve.max_task_error,
        "closure_error": curve.closure_error,
        "start": curve.q[0],
        "singular_points": [{"arc_length": p.arc_length, "q": p.q, "singularity": p.singularity}
                            for p in curve.singular_points],
        "limit_crossings": limit_crossings(curve),
        "within_limits_fraction": curve.within_limits_fraction,
        "loop_integral": curve.loop_integral,
        "lap_speed_factors": None,
        "curvature_extrema": marks(curve.curvature_extrema),
        "stable_points": marks(curve.stable_points),
        "unstable_points": marks(curve.unstable_points),
        "self_check": None if curve.self_check is None else curve.self_check.summary(),
    }
    if curve.kinetics is not None:
        for name, field_name in SUMMARY_NORMS.items():
            extent = curve.norm_range(field_name)
            assert extent is not None  # a curve with kinetics has every range
            out[f"{name}_min"], out[f"{name}_max"] = extent.minimum, extent.maximum
        fraction = unstable_fraction(curve)
        out["unstable_fraction"] = {"+": fraction[0], "-": fraction[1]}
        factors = lap_speed_factors_or_none(curve)
        if factors is not None:
            out["lap_speed_factors"] = {"+": factors[0], "-": factors[1]}
    return out


def lap_speed_factors_or_none(curve: SelfMotionCurve) -> tuple[float, float] | None:
    """``(exp(-loop), exp(+loop))``, the speed factor per lap along ``+u`` and ``-u``, or None without a lap.

    The one home of the formula; the public accessor is :func:`selfmotion.lap_speed_factors`, which refuses
    a curve without a lap instead (this form is for summaries, where an open curve is a ``null``).
    """
    loop = curve.loop_integral
    if not curve.closed or loop is None or curve.kinetics is None:
        return None
    return float(np.exp(-loop)), float(np.exp(loop))


def unstable_fraction(curve: SelfMotionCurve) -> tuple[float, float]:
    """Fraction of arc length where travel along ``+u`` (resp. ``-u``) is unstable under torque minimization."""
    if curve.kinetics is None or curve.samples < 2:
        return (0.0, 0.0)
    weights = np.diff(curve.arc_length)
    decay = 0.5 * (curve.kinetics.speed_decay_rate[1:] + curve.kinetics.speed_decay_rate[:-1])
    total = float(np.sum(weights))
    return float(np.sum(weights[decay < 0]) / total), float(np.sum(weights[decay > 0]) / total)


def curve_table(curve: SelfMotionCurve) -> Table:
    """Per-sample columns for CSV: ``arc_length`` (rad), ``q1..qn`` (rad) and every kinetics quantity with its unit
    (:mod:`selfmotion.pointwise.tables`), then ``speed_decay_potential`` (1) and ``task_error`` (m; m and rad
    combined for poses)."""
    parts: list[tuple[str, str, Any]] = [("arc_length", "rad", curve.arc_length), ("q", "rad", curve.q)]
    kin = curve.kinetics
    if kin is not None:
        parts += kinetics_parts(kin)
        pose = np.shape(curve.target) == (4, 4)  # a pose task's error stacks metres and radians
        parts += [("speed_decay_potential", "1", curve.speed_decay_potential),
                  ("task_error", "m and rad" if pose else "m", curve.task_error)]
    return series_columns(parts, rows=curve.q.shape[0])


def limit_crossings(curve: SelfMotionCurve) -> list[float]:
    """Arc lengths where the curve leaves the joint position limits."""
    inside = curve.within_limits.astype(int)
    leaving = np.nonzero(np.diff(inside) < 0)[0]
    return [float(curve.arc_length[i]) for i in leaving]

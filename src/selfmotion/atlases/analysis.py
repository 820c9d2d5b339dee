"""One target: trace its self-motion curves and summarize them in one row."""


from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..curves.curve import KineticsRange, SelfMotionCurve
from ..curves.summary import lap_speed_factors_or_none
from ..errors import SingularConfigurationError, UnreachableTargetError
from ..robots.base import Arm
from ..curves.tracing import trace_all
from ..typing import Array
from .results import AtlasOptions, TargetResult


def analyze_target(arm: Arm, target: Any, options: AtlasOptions = AtlasOptions(), index: int = 0) -> TargetResult:
    """Trace every self-motion curve reaching ``target`` and summarize them (never raises for a bad target)."""
    try:
        curves = trace_all(arm, target, options=options.trace)
        return _summarize(curves, index)
    except UnreachableTargetError as exc:
        return TargetResult(index, "unreachable", str(exc))
    except SingularConfigurationError as exc:
        return TargetResult(index, "singular", str(exc))
    except Exception as exc:  # recorded, so that one failing target does not stop the atlas
        return TargetResult(index, f"error: {type(exc).__name__}", str(exc) or type(exc).__name__)


def _summarize(curves: list[SelfMotionCurve], index: int) -> TargetResult:
    if not curves:
        return TargetResult(index, "unreachable", "inverse kinematics found no configuration")
    traced = [curve for curve in curves if not curve.is_point]
    if not traced:
        return TargetResult(index, "point", "the target is on the workspace boundary: its self-motion is a single "
                            "singular configuration", curves=len(curves), closed=True,
                            samples=sum(c.samples for c in curves), length=0.0,
                            singular_points=sum(len(c.singular_points) for c in curves))
    lengths = np.array([curve.length for curve in traced])
    total = float(np.sum(lengths))
    fractions = np.array([curve.unstable_fraction() for curve in traced])
    # Plain sums, no BLAS call: the same bits whatever the BLAS build or thread count.
    weighted = np.sum(lengths[:, None] * fractions, axis=0) / total if total > 0 else np.full(2, math.nan)
    lap_factors = [lap_speed_factors_or_none(curve) for curve in traced]
    laps = np.array([factors for factors in lap_factors if factors is not None]).reshape(-1, 2)
    lap_plus, lap_minus = (float(v) for v in laps.max(axis=0)) if laps.size else (math.nan, math.nan)
    curvature = [_range(curve.curvature_range) for curve in traced]
    sustaining = [_range(curve.sustaining_torque_range) for curve in traced]
    samples = [curve.samples for curve in traced]
    integrals = [float(curve.loop_integral) for curve in traced if curve.closed and curve.loop_integral is not None]
    return TargetResult(
        index=index,
        status="ok",
        reason="",
        curves=len(curves),
        closed=all(curve.closed for curve in traced),
        samples=int(sum(samples)),
        length=total,
        curvature_min=float(min(r.minimum for r in curvature)),
        curvature_max=float(max(r.maximum for r in curvature)),
        sustaining_torque_max=float(max(r.maximum for r in sustaining)),
        stable_points=int(sum(len(curve.stable_points) for curve in traced)),
        unstable_points=int(sum(len(curve.unstable_points) for curve in traced)),
        singular_points=int(sum(len(curve.singular_points) for curve in traced)),
        unstable_fraction_plus=float(weighted[0]),
        unstable_fraction_minus=float(weighted[1]),
        lap_factor_plus=lap_plus,
        lap_factor_minus=lap_minus,
        max_speed=_max_speed(traced),
        within_limits_fraction=float(sum(curve.within_limits_fraction * curve.samples for curve in traced)
                                     / sum(samples)),
        length_min=float(np.min(lengths)),
        length_max=float(np.max(lengths)),
        within_limits_fraction_min=float(min(curve.within_limits_fraction for curve in traced)),
        max_speed_median=_max_speed_median(traced),
        loop_integral_min=min(integrals) if integrals else math.nan,
        loop_integral_max=max(integrals) if integrals else math.nan,
    )


def _range(extent: KineticsRange | None) -> KineticsRange:
    if extent is None:  # only a single point has no kinetics, and those are filtered out above
        raise AssertionError("a traced curve without kinetics")
    return extent


def _max_speed(curves: list[SelfMotionCurve]) -> float:
    speeds = [curve.kinetics.max_speed.overall for curve in curves if curve.kinetics is not None]
    if any(speed is None for speed in speeds):
        return math.nan  # the arm has no velocity or torque limits
    values = np.concatenate([np.atleast_1d(np.asarray(speed, dtype=float)) for speed in speeds])
    # NaN there means even holding still exceeds a torque limit: no speed is sustainable along the curve.
    return float(np.min(np.where(np.isnan(values), 0.0, values)))



def _speeds(curve: SelfMotionCurve) -> Array | None:
    """Largest sustainable speed at each sample (0 where gravity alone exceeds a limit), None without limits."""
    speed = curve.kinetics.max_speed.overall if curve.kinetics is not None else None
    if speed is None:
        return None
    values = np.atleast_1d(np.asarray(speed, dtype=float))
    return np.where(np.isnan(values), 0.0, values)


def arc_weights(arc_length: Array) -> Array:
    """Arc length each sample stands for: half of each neighbouring interval (sums to the curve's length)."""
    steps = np.diff(arc_length)
    weights = np.zeros(arc_length.size)
    weights[:-1] += 0.5 * steps
    weights[1:] += 0.5 * steps
    return weights


def weighted_median(values: Array, weights: Array) -> float:
    """The value where the cumulative weight (values sorted) first reaches half the total."""
    order = np.argsort(values, kind="stable")
    cumulative = np.cumsum(weights[order])
    return float(values[order][np.searchsorted(cumulative, 0.5 * cumulative[-1])])


def _max_speed_median(curves: list[SelfMotionCurve]) -> float:
    """Arc-length weighted median of the largest sustainable speed over the samples of every curve, rad/s."""
    speeds = [_speeds(curve) for curve in curves]
    if any(speed is None for speed in speeds):
        return math.nan
    values = np.concatenate([speed for speed in speeds if speed is not None])
    weights = np.concatenate([arc_weights(curve.arc_length) for curve in curves])
    return weighted_median(values, weights)

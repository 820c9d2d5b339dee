"""One target: trace its self-motion curves and summarize them in one row."""


from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import SingularConfigurationError, UnreachableTargetError
from ..robots.base import Arm
from .results import AtlasOptions, TargetResult


def analyze_target(arm: Arm, target: Any, options: AtlasOptions = AtlasOptions(), index: int = 0) -> TargetResult:
    """Trace every self-motion curve reaching ``target`` and summarize them (never raises for a bad target)."""
    from ..tracing import trace_all

    try:
        curves = trace_all(arm, target, seeds=int(options.seeds), **options.trace_options())
        return _summarize(arm, curves, index)
    except UnreachableTargetError as exc:
        return TargetResult(index, "unreachable", str(exc))
    except SingularConfigurationError as exc:
        return TargetResult(index, "singular", str(exc))
    except Exception as exc:  # recorded, so that one failing target does not stop the atlas
        return TargetResult(index, f"error: {type(exc).__name__}", str(exc) or type(exc).__name__)


def _summarize(arm: Arm, curves: list[Any], index: int) -> TargetResult:
    if not curves:
        return TargetResult(index, "unreachable", "inverse kinematics found no configuration")
    traced = [curve for curve in curves if not curve.is_point]
    if not traced:
        return TargetResult(index, "point", "the target is on the workspace boundary: its self-motion is a single "
                            "singular configuration", curves=len(curves), closed=True,
                            samples=sum(c.samples for c in curves), length=0.0,
                            singular_points=sum(len(c.singular_points) for c in curves))
    summaries = [curve.summary() for curve in traced]
    lengths = np.array([s["length"] for s in summaries])
    total = float(np.sum(lengths))
    fractions = np.array([[s["unstable_fraction"]["+"], s["unstable_fraction"]["-"]] for s in summaries])
    # Plain sums, no BLAS call: the same bits whatever the BLAS build or thread count.
    weighted = np.sum(lengths[:, None] * fractions, axis=0) / total if total > 0 else np.full(2, math.nan)
    laps = np.array([[s["lap_speed_factors"]["+"], s["lap_speed_factors"]["-"]]
                     for s in summaries if s["lap_speed_factors"] is not None]).reshape(-1, 2)
    lap_plus, lap_minus = (float(v) for v in laps.max(axis=0)) if laps.size else (math.nan, math.nan)
    return TargetResult(
        index=index,
        status="ok",
        reason="",
        curves=len(curves),
        closed=all(s["closed"] for s in summaries),
        samples=int(sum(s["samples"] for s in summaries)),
        length=total,
        curvature_min=float(min(s["curvature_min"] for s in summaries)),
        curvature_max=float(max(s["curvature_max"] for s in summaries)),
        sustaining_torque_max=float(max(s["sustaining_torque_norm_max"] for s in summaries)),
        stable_points=int(sum(len(s["stable_points"]) for s in summaries)),
        unstable_points=int(sum(len(s["unstable_points"]) for s in summaries)),
        singular_points=int(sum(len(s["singular_points"]) for s in summaries)),
        unstable_fraction_plus=float(weighted[0]),
        unstable_fraction_minus=float(weighted[1]),
        lap_factor_plus=lap_plus,
        lap_factor_minus=lap_minus,
        max_speed=_max_speed(traced),
        within_limits_fraction=float(sum(s["within_limits_fraction"] * s["samples"] for s in summaries)
                                     / sum(s["samples"] for s in summaries)),
    )


def _max_speed(curves: list[Any]) -> float:
    speeds = [curve.kinetics.max_speed.overall for curve in curves]
    if any(speed is None for speed in speeds):
        return math.nan  # the arm has no velocity or torque limits
    values = np.concatenate([np.atleast_1d(np.asarray(speed, dtype=float)) for speed in speeds])
    # NaN there means even holding still exceeds a torque limit: no speed is sustainable along the curve.
    return float(np.min(np.where(np.isnan(values), 0.0, values)))


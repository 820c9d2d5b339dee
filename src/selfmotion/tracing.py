"""Tracing self-motion curves (r = 1) and the kinetics along them.

A self-motion curve is the set of configurations that put the tip at one
target: ``{q : x(q) = x0}``. :func:`trace` follows the one through a start
configuration (the continuation of :mod:`selfmotion.continuation`), then
evaluates the kinetics at every sample and finds the curve's landmarks
(:mod:`selfmotion.landmarks`); :func:`trace_all` does so for every disjoint
curve that reaches a target. Both return :class:`~selfmotion.curve.SelfMotionCurve`
records; the settings and their defaults are in :class:`TraceOptions`.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .continuation import ContinuationSamples, TraceOptions, follow_curve
from .curve import Array, Landmark, SelfMotionCurve, SingularPoint  # noqa: F401 (Landmark: re-exported)
from .errors import InvalidInputError, RedundancyError, SingularConfigurationError
from .ik import solve
from .kinetics import SINGULARITY_TOLERANCE, Kinetics, kinetics
from .landmarks import with_landmarks
from .linalg import singularity_measure
from .robots.base import Arm, wrap_angles
from .validation import as_vector


#: A target whose inverse-kinematics solutions all have a singularity measure
#: below this is on the workspace boundary: its "curve" is a single point.
#: (Newton stops within sqrt(task tolerance) of the exact singular point.)
POINT_TOLERANCE = 1e-4


class SeveralCurvesError(InvalidInputError):
    """``trace(arm, target=...)`` was asked for one curve of a target that has several (use ``trace_all``)."""


def _options(options: TraceOptions | None, overrides: dict[str, Any]) -> TraceOptions:
    base = options if options is not None else TraceOptions()
    unknown = sorted(set(overrides) - set(TraceOptions.__dataclass_fields__))
    if unknown:
        raise TypeError(f"unknown tracing option(s) {', '.join(unknown)}; see TraceOptions")
    return replace(base, **overrides) if overrides else base


def trace(
    arm: Arm,
    q0: ArrayLike | None = None,
    *,
    target: Any = None,
    options: TraceOptions | None = None,
    **settings: Any,
) -> SelfMotionCurve:
    """Trace the self-motion curve through ``q0``, or the one curve that reaches ``target``.

    Args:
        arm: an arm with one degree of redundancy (r = 1).
        q0: start configuration (rad); the curve holds ``x(q0)``.
        target: a task target instead of ``q0``: inverse kinematics finds
            configurations that reach it. The target must have one curve;
            :func:`trace_all` gives every curve of any target.
        options: the tracer's settings (:class:`TraceOptions`; its defaults if omitted).
        **settings: any :class:`TraceOptions` field by name (``max_step=0.01``),
            overriding ``options``.

    Returns:
        The :class:`~selfmotion.curve.SelfMotionCurve` through ``q0`` (or of
        ``target``). A target at the boundary of the workspace gives a
        single-point curve.

    Raises:
        SingularConfigurationError: ``q0`` is singular.
        UnreachableTargetError: no configuration reaches ``target``.
        SeveralCurvesError: ``target`` has several disjoint curves (use :func:`trace_all`).
        RedundancyError: the arm's task does not leave exactly one redundant joint.
    """
    if (q0 is None) == (target is None):
        raise InvalidInputError("give exactly one of q0 (a start configuration) or target (a task target)")
    if arm.n - arm.m != 1:
        raise RedundancyError(
            f"{arm.name} has redundancy r={arm.n - arm.m}; tracing needs r = 1 (a one-dimensional self-motion curve)"
        )
    chosen = _options(options, settings)
    if q0 is None:
        curves = trace_all(arm, target, options=chosen)
        if len(curves) > 1:
            raise SeveralCurvesError(
                f"the target has {len(curves)} disjoint self-motion curves: use trace_all(arm, target) for all of "
                "them, or trace(arm, q0) from a configuration on the one you want"
            )
        return curves[0]
    start = as_vector(q0, arm.n, "q0")
    return _trace_from(arm, start, arm.task(start), chosen)


def trace_all(arm: Arm, target: Any, seeds: int | None = None, *, options: TraceOptions | None = None,
              **settings: Any) -> list[SelfMotionCurve]:
    """Every disjoint self-motion curve reaching ``target`` (inverse kinematics from ``options.seeds`` starts).

    Args:
        arm: an arm with one degree of redundancy (r = 1).
        target: the task target (x y for planar arms, a position or a 4x4 pose).
        seeds: inverse-kinematics starts (overrides ``options.seeds``, default 24).
        options: the tracer's settings (:class:`TraceOptions`).
        **settings: any :class:`TraceOptions` field by name, overriding ``options``.

    Returns:
        The curves, the least singular start first; a target on the workspace
        boundary gives one single-point curve.

    Raises:
        UnreachableTargetError: no configuration reaches ``target``.
        RedundancyError: the arm's task does not leave exactly one redundant joint.
    """
    if arm.n - arm.m != 1:
        raise RedundancyError(
            f"{arm.name} has redundancy r={arm.n - arm.m}; tracing needs r = 1 (a one-dimensional self-motion curve)"
        )
    if seeds is not None:
        settings = {**settings, "seeds": seeds}
    chosen = _options(options, settings)
    if hasattr(target, "__len__") and not hasattr(target, "shape") and arm.m <= 3:
        target = np.asarray(target, dtype=float)
    if isinstance(target, np.ndarray) and target.ndim == 1:
        target = as_vector(target, arm.m, "target")
    solutions = solve(arm, target, count=chosen.seeds)
    curves: list[SelfMotionCurve] = []
    spacing = 4.0 * chosen.max_step
    for solution in sorted(solutions, key=lambda s: float(singularity_measure(arm.jacobian(s.q))), reverse=True):
        if any(_on_curve(arm, solution.q, curve, spacing) for curve in curves):
            continue
        if float(singularity_measure(arm.jacobian(solution.q))) <= POINT_TOLERANCE:
            # Every solution singular: the target is on the workspace boundary.
            if not curves:
                curves.append(_single_point(arm, solution.q, target))
            continue
        curves.append(_trace_from(arm, solution.q, target, chosen))
    return curves


def _trace_from(arm: Arm, q0: Array, target: Any, options: TraceOptions) -> SelfMotionCurve:
    measure = float(singularity_measure(arm.jacobian(q0)))
    if measure <= SINGULARITY_TOLERANCE:
        raise SingularConfigurationError(
            f"the start configuration {np.round(q0, 6).tolist()} is singular (singularity measure {measure:.2g}); "
            "start from a configuration with a full-rank task Jacobian", rank=int(np.linalg.matrix_rank(arm.jacobian(q0)))
        )
    return with_landmarks(_build_curve(arm, target, follow_curve(arm, q0, target, options)))


def _along_travel(kin: Kinetics, tangents: Array) -> Kinetics:
    """Kinetics with ``u`` taken along the direction of travel.

    Equal to the convention's ``u`` except past a singular point, where the
    convention flips; ``t`` and ``-k u`` are the same either way.
    """
    orientation = np.where(np.sum(kin.null_vector * tangents, axis=-1) >= 0, 1.0, -1.0)
    decay = kin.speed_decay_rate * orientation
    return replace(
        kin,
        null_vector=kin.null_vector * orientation[:, None],
        indicator=kin.indicator * orientation,
        speed_decay_rate=decay,
        gravity_coefficient=kin.gravity_coefficient * orientation,
        slowed_direction=np.where(decay >= 0, "+", "-"),
    )


def _build_curve(arm: Arm, target: Any, samples: ContinuationSamples) -> SelfMotionCurve:
    keep = np.concatenate([[True], np.diff(samples.arcs) > 1e-12])
    points, arcs, tangents = samples.points[keep], samples.arcs[keep], samples.tangents[keep]
    errors = np.array([np.linalg.norm(arm.task_error(p, target)) for p in points])
    singular = [SingularPoint(float(s), qs, float(singularity_measure(arm.jacobian(qs)))) for s, qs in samples.singular]
    return SelfMotionCurve(
        arm_name=arm.name, target=target, q=points, arc_length=arcs, length=float(arcs[-1]), closed=samples.closed,
        stop_reason=samples.reason, task_error=errors, closure_error=samples.closure, singular_points=singular,
        within_limits=arm.limits.within_position(points), kinetics=_along_travel(kinetics(arm, points, joint_limits="ignore"), tangents),
        arm=arm,
    )


def _single_point(arm: Arm, q: Array, target: Any) -> SelfMotionCurve:
    error = float(np.linalg.norm(arm.task_error(q, target)))
    return SelfMotionCurve(
        arm_name=arm.name, target=target, q=q[None, :], arc_length=np.zeros(1), length=0.0, closed=True,
        stop_reason="single point", task_error=np.array([error]), closure_error=0.0,
        singular_points=[SingularPoint(0.0, q, float(singularity_measure(arm.jacobian(q))))],
        within_limits=arm.limits.within_position(q[None, :]), kinetics=None, arm=arm,
    )


def _on_curve(arm: Arm, q: Array, curve: SelfMotionCurve, spacing: float) -> bool:
    distances = np.linalg.norm(wrap_angles(curve.q - q, arm.revolute), axis=1)
    return bool(np.min(distances) <= max(spacing, 1e-6))

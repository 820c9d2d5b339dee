"""Tracing self-motion curves (r = 1) and the kinetics along them.

A self-motion curve is the set of configurations that put the tip at one
target: ``{q : x(q) = x0}``. :func:`trace` follows the one through a start
configuration (the continuation of :mod:`selfmotion.curves.continuation`), then
evaluates the kinetics at every sample and finds the curve's landmarks
(:mod:`selfmotion.curves.landmarks`); :func:`trace_all` does so for every disjoint
curve that reaches a target. Both return :class:`~selfmotion.curves.curve.SelfMotionCurve`
records; the settings and their defaults are in :class:`TraceOptions`.

A curve traced at fine settings (``max_step`` or ``max_turn`` at most
:data:`PILOT_STEP` / :data:`PILOT_RATIO`) is traced first at :data:`PILOT_STEP`,
a quarter of the cost or less: the work estimate (the steps the trace will need,
:func:`~selfmotion.curves.continuation.expected_steps`); above ``max_steps`` tracing is
refused up front (:class:`StepBudgetError`, naming ``max_steps``), and a trace
expected to take more than :data:`PROGRESS_SECONDS` shows a progress bar when
asked (``progress=True``). A coarser trace costs about what its pilot would: it
runs at once, and stops with the same error at ``max_steps``. Every curve then
passes the self-check (:mod:`selfmotion.curves.check`, recorded on the curve as
:class:`~selfmotion.curves.continuation.TracingCheck`): the steps where the step size
matters most, traced again at half the step, bound the length's error, and the
curve meets its start only at its end; if not, the result depends on the step
and tracing fails with :class:`TracingCheckError` (never a curve that silently
looks fine).
"""

from __future__ import annotations

import time
from dataclasses import replace
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .continuation import STEP_CAP, ContinuationSamples, TraceOptions, TracingCheck, expected_steps, follow_curve
from .step import stepper
from .curve import Array, Landmark, SelfMotionCurve, SingularPoint  # noqa: F401 (Landmark: re-exported)
from ..errors import (InvalidInputError, SeveralCurvesError, StepBudgetError,  # noqa: F401 (re-exported)
                     TracingCheckError, UnreachableTargetError, require_redundancy, singular_configuration_error)
from .ik import solve
from ..kinematics.linalg import SINGULARITY_TOLERANCE
from ..pointwise import KineticsBatch, kinetics_batch
from .landmarks import with_landmarks
from ..kinematics.linalg import singularity_measure
from ..robots.base import Arm, wrap_angles
from ..kinematics.rotations import pose_from_position_rpy
from .check import check_samples
from ..validation import as_vector


#: A target whose inverse-kinematics solutions all have a singularity measure
#: below this is on the workspace boundary: its "curve" is a single point.
#: (Newton stops within sqrt(task tolerance) of the exact singular point.)
POINT_TOLERANCE = 1e-4


#: The pilot trace (the work estimate's) is this coarse (max_step and max_turn, rad).
PILOT_STEP = 0.08
#: The pilot runs when the requested max_step or max_turn is at least this many times finer than
#: :data:`PILOT_STEP` (it then costs at most about a quarter of the trace); a coarser trace costs
#: little more than its pilot would, and its loop stops at ``max_steps`` (a budget error).
PILOT_RATIO = 4.0

#: With ``progress=True``, a trace expected to take longer than this (s) shows a progress bar.
PROGRESS_SECONDS = 2.0


def _options(options: TraceOptions | None, overrides: dict[str, Any]) -> TraceOptions:
    base = options if options is not None else TraceOptions()
    unknown = sorted(set(overrides) - set(TraceOptions.__dataclass_fields__))
    if unknown:
        raise TypeError(f"unknown tracing option(s) {', '.join(unknown)}; see TraceOptions")
    return replace(base, **overrides) if overrides else base


def traced_curve(arm: Arm, q_or_curve: ArrayLike | SelfMotionCurve, options: TraceOptions | None = None,
                 what: str = "the start configuration") -> SelfMotionCurve:
    """``q_or_curve`` if it is a traced curve, else the curve traced through that configuration with ``options``.

    ``options`` with an already traced curve is refused (it would be ignored): trace the curve with them.
    """
    if isinstance(q_or_curve, SelfMotionCurve):
        if options is not None:
            raise InvalidInputError("options= sets how a curve is traced, and this curve is already traced: "
                                    "give a configuration instead, or trace the curve with these options")
        return q_or_curve
    return trace(arm, as_vector(q_or_curve, arm.n, what), options=options)


def trace(
    arm: Arm,
    q0: ArrayLike | None = None,
    *,
    target: Any = None,
    options: TraceOptions | None = None,
    progress: bool = False,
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
        progress: show a progress bar (stderr) if the trace is expected to take
            more than :data:`PROGRESS_SECONDS`.
        **settings: any :class:`TraceOptions` field by name (``max_step=0.01``),
            overriding ``options``.

    Returns:
        The :class:`~selfmotion.curves.curve.SelfMotionCurve` through ``q0`` (or of
        ``target``), with its self-check (``curve.self_check``). A target at
        the boundary of the workspace gives a single-point curve.

    Raises:
        StepBudgetError: the curve needs more than ``max_steps`` steps (refused
            before tracing it at the requested step).
        TracingCheckError: the length traced at twice the step differs (the self-check).
        SingularConfigurationError: ``q0`` is singular.
        UnreachableTargetError: no configuration reaches ``target``.
        SeveralCurvesError: ``target`` has several disjoint curves (use :func:`trace_all`).
        RedundancyError: the arm's task does not leave exactly one redundant joint.
    """
    if (q0 is None) == (target is None):
        raise InvalidInputError("give exactly one of q0 (a start configuration) or target (a task target)")
    require_redundancy(arm, 1, "tracing (a one-dimensional self-motion curve)")
    chosen = _options(options, settings)
    if q0 is None:
        curves = trace_all(arm, target, options=chosen, progress=progress)
        if len(curves) > 1:
            raise SeveralCurvesError(
                f"the target has {len(curves)} disjoint self-motion curves: use trace_all(arm, target) for all of "
                "them, or trace(arm, q0) from a configuration on the one you want"
            )
        return curves[0]
    start = as_vector(q0, arm.n, "q0")
    return _trace_from(arm, start, arm.task(start), chosen, progress)


def trace_all(arm: Arm, target: Any, seeds: int | None = None, *, options: TraceOptions | None = None,
              progress: bool = False, **settings: Any) -> list[SelfMotionCurve]:
    """Every disjoint self-motion curve reaching ``target`` (inverse kinematics from ``options.seeds`` starts).

    Args:
        arm: an arm with one degree of redundancy (r = 1).
        target: the task target (x y for planar arms, a position, or for a pose task a 4x4
            pose or x y z roll pitch yaw: m and rad, xyz Euler).
        seeds: inverse-kinematics starts (overrides ``options.seeds``, default 24).
        options: the tracer's settings (:class:`TraceOptions`).
        progress: show a progress bar for each curve expected to take more than :data:`PROGRESS_SECONDS`.
        **settings: any :class:`TraceOptions` field by name, overriding ``options``.

    Returns:
        The curves, the least singular start first; a target on the workspace
        boundary gives one single-point curve.

    Raises:
        StepBudgetError, TracingCheckError: as for :func:`trace`.
        UnreachableTargetError: no configuration reaches ``target``.
        RedundancyError: the arm's task does not leave exactly one redundant joint.
    """
    require_redundancy(arm, 1, "tracing (a one-dimensional self-motion curve)")
    if seeds is not None:
        settings = {**settings, "seeds": seeds}
    chosen = _options(options, settings)
    if hasattr(target, "__len__") and not hasattr(target, "shape") and arm.m <= 3:
        target = np.asarray(target, dtype=float)
    if arm.m == 6 and np.shape(target) == (6,):
        target = pose_from_position_rpy(as_vector(target, 6, "target"))
    if isinstance(target, np.ndarray) and target.ndim == 1:
        target = as_vector(target, arm.m, "target")
        if float(np.max(np.abs(target))) > MAX_TARGET_VALUE:  # overflows the inverse kinematics, far out of reach
            raise UnreachableTargetError(
                f"target {target.tolist()} is beyond {MAX_TARGET_VALUE:g} m from the base: no arm reaches it; "
                "choose a target inside the workspace")
    solutions = solve(arm, target, count=chosen.seeds)
    curves: list[SelfMotionCurve] = []
    for solution in sorted(solutions, key=lambda s: float(singularity_measure(arm.jacobian(s.q))), reverse=True):
        if any(_on_curve(arm, solution.q, curve, chosen.max_turn) for curve in curves):
            continue
        if float(singularity_measure(arm.jacobian(solution.q))) <= POINT_TOLERANCE:
            # Every solution singular: the target is on the workspace boundary.
            if not curves:
                curves.append(_single_point(arm, solution.q, target))
            continue
        curves.append(_trace_from(arm, solution.q, target, chosen, progress))
    return curves


def within_limits(arm: Arm, q: Array) -> NDArray[np.bool_]:
    """Whether each configuration (S, n) is inside the position limits, revolute joints modulo 2 pi.

    A traced curve's angles are continuous (unwrapped): a revolute joint at
    ``q_i + 2 pi k`` is at the same physical angle as ``q_i``, so it is inside
    ``[lower_i, upper_i]`` if some shift by a multiple of 2 pi is (its angle
    folded into ``[lower_i, lower_i + 2 pi)`` is at most ``upper_i``).
    """
    return arm.limits.within_position(q, wrap=arm.revolute)


def _trace_from(arm: Arm, q0: Array, target: Any, options: TraceOptions, progress: bool = False) -> SelfMotionCurve:
    measure = float(singularity_measure(arm.jacobian(q0)))
    if measure <= SINGULARITY_TOLERANCE:
        raise singular_configuration_error(
            arm.name, q0, measure, SINGULARITY_TOLERANCE, what="the start configuration has no unique self-motion",
            task_dimension=arm.m, remedy="start from a configuration with a full-rank task Jacobian")
    samples, check = _checked_samples(arm, q0, target, options, progress)
    return with_landmarks(_build_curve(arm, target, samples, check))


def _checked_samples(arm: Arm, q0: Array, target: Any, options: TraceOptions,
                     progress: bool) -> tuple[ContinuationSamples, TracingCheck | None]:
    """The continuation at ``options`` within the step budget (a coarse pilot trace first where that is
    cheap: the work estimate, refused up front if over budget), then the self-check."""
    pilot_options = replace(options, max_step=PILOT_STEP, max_turn=PILOT_STEP)
    needed, seconds_per_step = None, 0.0
    if min(options.max_step, STEP_CAP, options.max_turn) * PILOT_RATIO <= PILOT_STEP:
        started = time.perf_counter()
        pilot = follow_curve(arm, q0, target, pilot_options)
        seconds_per_step = (time.perf_counter() - started) / max(pilot.steps, 1)
        needed = expected_steps(pilot, options)
        if needed > options.max_steps:
            raise StepBudgetError(
                f"tracing this curve needs about {_count(needed)} steps (length about {pilot.arcs[-1]:.4g} rad at "
                f"max_step {options.max_step:g} rad and max_turn {options.max_turn:g} rad; about "
                f"{_duration(1.5 * needed * seconds_per_step)}), more than max_steps = {options.max_steps:,}: "
                + (f"raise max_steps (--max-steps) to at least {_round_up(1.1 * needed):,} to allow it, or use a "
                   "larger max_step" if needed < 1e12 else "no budget allows that: use a larger max_step"))
    bar = _Progress(needed, seconds_per_step, progress)
    try:
        samples = follow_curve(arm, q0, target, options, bar.follower())
    finally:
        bar.close()
    if samples.reason.startswith("step limit"):
        expected = "" if needed is None else f", about {needed:,.0f} steps expected"
        raise StepBudgetError(
            f"the curve did not close within max_steps = {options.max_steps:,} steps (traced {samples.arcs[-1]:.4g} "
            f"rad{expected}): raise max_steps (--max-steps), or use a larger max_step")
    if not options.self_check:
        return samples, None
    check = check_samples(stepper(arm, target, options.tolerance), samples, options.max_turn)
    if not check.passed:
        what = ("it passes through its start before its end (a lap counted twice)" if not check.first_return
                else f"its length is uncertain by {check.difference:.3g} rad (tolerance {check.tolerance:.3g} rad) "
                     f"at the {check.segments} steps traced again at half the step")
        raise TracingCheckError(
            f"the tracing self-check failed: at max_step {options.max_step:g} rad, max_turn {options.max_turn:g} rad "
            f"the curve is {_described(samples)}, and {what}: the result depends on the step; trace with a smaller "
            "max_turn (and max_step)")
    return samples, check


def _described(samples: ContinuationSamples) -> str:
    return (f"closed, length {samples.arcs[-1]:.8g} rad" if samples.closed
            else f"open ({samples.reason}) after {samples.arcs[-1]:.8g} rad")


#: Largest task coordinate a target may have, m: far past any arm's reach, and below where the
#: inverse kinematics' squares overflow.
MAX_TARGET_VALUE = 1e6


def _round_up(value: float) -> int:
    """``value`` rounded up to two significant digits (a budget to suggest)."""
    magnitude = 10 ** max(int(np.floor(np.log10(max(value, 1.0)))) - 1, 0)
    return int(np.ceil(value / magnitude) * magnitude)


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    return f"{seconds / 3600:.1f} h" if seconds < 3.6e7 else f"{seconds / 3.15e7:.2g} years"


def _count(value: float) -> str:
    """A step count for a message: exact below a trillion, in scientific notation above."""
    return f"{value:,.0f}" if value < 1e12 else f"{value:.2g}"


class _Progress:
    """A tqdm bar over the steps of a trace, shown only for a long one.

    With a work estimate (``expected`` steps, ``seconds_per_step``) the bar is shown from the start when
    the trace is expected to take more than :data:`PROGRESS_SECONDS`; without one (no pilot trace) it
    appears, counting steps, once the trace has run that long.
    """

    def __init__(self, expected: float | None, seconds_per_step: float, enabled: bool) -> None:
        self._bar: Any = None
        self._enabled = enabled
        self._started = time.perf_counter()
        if enabled and expected is not None and expected * seconds_per_step > PROGRESS_SECONDS:
            self._open(int(np.ceil(expected)))
        self._lazy = enabled and expected is None

    def _open(self, total: int | None) -> None:
        from tqdm.auto import tqdm

        self._bar = tqdm(total=total, unit="step", desc="tracing", leave=False)

    def follower(self) -> Callable[[int], None] | None:
        """A :func:`follow_curve` progress callback that moves the bar (None without a bar)."""
        if self._bar is None and not self._lazy:
            return None

        def update(steps: int) -> None:
            if self._bar is None:
                if time.perf_counter() - self._started < PROGRESS_SECONDS:
                    return
                self._open(None)
            total = self._bar.total
            self._bar.update((steps if total is None else min(steps, total)) - self._bar.n)

        return update

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def _along_travel(kin: KineticsBatch, tangents: Array) -> KineticsBatch:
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


def _build_curve(arm: Arm, target: Any, samples: ContinuationSamples, check: TracingCheck | None) -> SelfMotionCurve:
    keep = np.concatenate([[True], np.diff(samples.arcs) > 1e-12])
    points, arcs, tangents = samples.points[keep], samples.arcs[keep], samples.tangents[keep]
    errors = stepper(arm, target, 1.0).task_errors(points)
    singular = [SingularPoint(float(s), qs, float(singularity_measure(arm.jacobian(qs)))) for s, qs in samples.singular]
    return SelfMotionCurve(
        arm_name=arm.name, target=target, q=points, arc_length=arcs, length=float(arcs[-1]), closed=samples.closed,
        stop_reason=samples.reason, task_error=errors, closure_error=samples.closure, singular_points=singular,
        within_limits=within_limits(arm, points),
        kinetics=_along_travel(kinetics_batch(arm, points, joint_limits="ignore"), tangents), arm=arm, self_check=check,
    )


def _single_point(arm: Arm, q: Array, target: Any) -> SelfMotionCurve:
    error = float(np.linalg.norm(arm.task_error(q, target)))
    return SelfMotionCurve(
        arm_name=arm.name, target=target, q=q[None, :], arc_length=np.zeros(1), length=0.0, closed=True,
        stop_reason="single point", task_error=np.array([error]), closure_error=0.0,
        singular_points=[SingularPoint(0.0, q, float(singularity_measure(arm.jacobian(q))))],
        within_limits=within_limits(arm, q[None, :]), kinetics=None, arm=arm,
    )


def _on_curve(arm: Arm, q: Array, curve: SelfMotionCurve, max_turn: float) -> bool:
    """Whether ``q`` (on the task) lies on ``curve``: within the sagitta of one of its chords (modulo 2 pi).

    Between two samples a step ``h`` whose tangent turns by at most
    ``max_turn`` leaves its chord by at most ``h max_turn / 8`` (the sagitta);
    ``h max_turn / 4 + 1e-7`` rad allows for it and for Newton's tolerance.
    """
    offsets = wrap_angles(curve.q - q, arm.revolute)  # sample i relative to q, modulo 2 pi
    if curve.samples == 1:
        return bool(np.linalg.norm(offsets[0]) <= 1e-6)
    starts, chords = offsets[:-1], np.diff(curve.q, axis=0)
    lengths = np.linalg.norm(chords, axis=1)
    along = np.clip(-np.sum(starts * chords, axis=1) / np.maximum(lengths**2, 1e-300), 0.0, 1.0)
    distances = np.linalg.norm(starts + along[:, None] * chords, axis=1)
    allowed = lengths * min(max_turn, 1.0) / 4 + 1e-7
    return bool(np.any(distances <= allowed))

"""Predictor-corrector continuation along a self-motion curve (r = 1).

A self-motion curve ``{q : x(q) = x0}`` is tangent to the unit null vector
``u(q)`` of the task Jacobian; parameterized by arc length ``sigma`` it solves
``dq/dsigma = u(q)`` (docs/theory.md). :func:`follow_curve`
integrates it with a classical Runge-Kutta step along ``u`` (predictor), then
Newton steps ``dq = J+ e`` back onto the task (corrector).

The step adapts to the local size of the curve: it is capped by
``max_turn`` times the local radius of curvature (estimated from the turn of
the tangent over the previous step, and at the start by a finite difference
of ``u``), and a step is accepted only if the tangent turned by at most
``max_turn`` at every Runge-Kutta stage and its chord is as long as its arc
(``|dq| >= h cos(max_turn)``, which a step that jumps across a small loop
fails). The curve closes at its *first* return to the start: the first step
that crosses the hyperplane through the start normal to the start's tangent,
within two steps of it, and whose end, moved onto that hyperplane, is the
start to ``1e-3`` of the step (modulo 2 pi in every revolute joint). It passes
through isolated singular configurations (where the convention's ``u`` flips
sign against the direction of travel), locating each one.

:class:`TraceOptions` holds the tracer's settings and their defaults, shared by
:func:`selfmotion.curves.tracing.trace`, :func:`selfmotion.curves.tracing.trace_all`, the atlas
and the ``trace`` and ``atlas`` commands. :func:`expected_steps` estimates the
work of a trace from a coarser one (the step budget, ``max_steps``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..result_table import Table, record_table
from ..errors import InvalidInputError
from .step import Stepper, stepper
from ..kinematics.linalg import SINGULARITY_TOLERANCE
from ..kinematics.linalg import oriented_null_vector
from ..robots.base import Arm, wrap_angles
from ..typing import Array


#: Largest step (rad) whatever ``max_step`` says: a step must move each revolute joint by well under
#: pi/2 so that angles modulo 2 pi compare unambiguously with the start (closure).
STEP_CAP = 0.5
#: Smallest step (rad) before tracing gives up ("step size collapsed").
MIN_STEP = 1e-10
#: Below this step (rad) a step is accepted whatever its turn (a corner at a singular point).
CORNER_STEP = 1e-8
#: Target turn of the tangent per step, as a fraction of ``max_turn`` (the rest is a margin against rejection).
TURN_TARGET = 0.7
#: The curve has returned to its start when its end, moved onto the start's normal hyperplane, is
#: this close to the start relative to the last step.
CLOSURE_GAP = 1e-3
#: The self-check passes when its bound on the length's error is at most this fraction of the length
#: (the default settings give ~1e-8; a lap counted twice or a skipped step is infinite or 1e-3 or more).
CHECK_TOLERANCE = 1e-4
#: Steps tried between two calls of the progress callback.
PROGRESS_EVERY = 256


@dataclass(frozen=True)
class TraceOptions:
    """How a self-motion curve is traced (the one place for the defaults).

    Attributes:
        max_step: largest arc-length step, rad (above :data:`STEP_CAP` the cap
            applies: a larger value gives the same curve).
        max_turn: largest turn of the tangent per step, rad (sets the step
            where the curve bends; smaller is denser and more accurate).
        max_length: stop after this much arc length, rad (the curve is then open).
        max_steps: the step budget: :func:`selfmotion.curves.tracing.trace` refuses up
            front a curve it expects to need more steps (see :func:`expected_steps`),
            and fails if one does.
        tolerance: Newton tolerance on the task error (m; m and rad for poses).
        seeds: inverse-kinematics starts when tracing from a target
            (see :func:`selfmotion.curves.ik.seeds`).
        self_check: trace the steps where the step size matters most again at
            half the step and bound the length's error; require the first return to
            the start to be the end (:class:`TracingCheck`; a failure is an error).
    """

    max_step: float = 0.04
    max_turn: float = 0.04
    max_length: float = 500.0
    max_steps: int = 200_000
    tolerance: float = 1e-12
    seeds: int = 24
    self_check: bool = True

    def __post_init__(self) -> None:
        for name in ("max_step", "max_turn", "max_length"):
            value = getattr(self, name)
            if not isinstance(value, (int, float, np.integer, np.floating)) or not math.isfinite(value) or value <= 0:
                raise InvalidInputError(f"{name} must be a positive number, got {value!r}")
        for name in ("max_steps", "seeds"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 1:
                raise InvalidInputError(f"{name} must be a positive integer, got {value!r}")
        if not (isinstance(self.tolerance, (int, float, np.floating)) and self.tolerance > 0):
            raise InvalidInputError(f"tolerance must be a positive number, got {self.tolerance!r}")
        if not isinstance(self.self_check, (bool, np.bool_)):
            raise InvalidInputError(f"self_check must be True or False, got {self.self_check!r}")


@dataclass(frozen=True)
class ContinuationSamples:
    """The raw output of the continuation, before kinetics and landmarks.

    Attributes:
        points: configurations (S, n), rad, on the task to the Newton tolerance.
        arcs: arc length at each (S,), rad, increasing from 0.
        tangents: unit tangent along the direction of travel at each (S, n).
        closed: whether the curve returned to its start (the last point is the start, unwrapped).
        reason: "closed" or why tracing stopped.
        closure: distance from the last predicted point to the start (rad), NaN if open.
        singular: (arc length, configuration) of each singular point passed through.
        steps: Runge-Kutta steps tried (accepted and rejected): the work done.
    """

    points: Array
    arcs: Array
    tangents: Array
    closed: bool
    reason: str
    closure: float
    singular: list[tuple[float, Array]]
    steps: int = 0


@dataclass(frozen=True)
class TracingCheck:
    """The tracer's self-check (:func:`selfmotion.curves.check.check_samples`): step-size sensitivity where it can fail.

    The steps where the step size matters most (the largest turns of the tangent and the
    largest changes of curvature, the ones next to a singular point, the first and the
    closing one) are traced again as two steps of half the length from the same sample.
    Classical Runge-Kutta's local error is O(h^5), so the full step's error is
    ``16/15`` of the distance between the two ends (Richardson), and after the
    corrector it lies along the curve: an error of the step's arc length. The curve must
    also return to its start only at its end (no lap counted twice).

    Attributes:
        length: the curve's length, rad.
        check_length: the length with the re-checked steps' arcs corrected by their
            Richardson estimates, rad.
        check_closed: whether the curve closed and its closing step, traced at half the step,
            returns to the start too (False for an open curve).
        difference: the bound on the length's error, rad: ``length`` times the largest relative
            error (error / arc) of a re-checked step (every step as bad as the worst checked);
            infinite if a half step failed or the curve passes through its start before its end.
        tolerance: the largest difference that passes, rad (:data:`CHECK_TOLERANCE` of the length).
        passed: whether the check passed.
        segments: how many steps were traced again at half the step.
        first_return: whether the curve meets its start only at its end (False: a lap counted twice).
    """

    length: float
    check_length: float
    check_closed: bool
    difference: float
    tolerance: float
    passed: bool
    segments: int = 0
    first_return: bool = True

    def summary(self) -> dict[str, Any]:
        """The JSON form (the ``self_check`` key of :meth:`selfmotion.curves.curve.SelfMotionCurve.summary`)."""
        return {"length": self.length, "check_length": self.check_length, "check_closed": self.check_closed,
                "difference": self.difference, "tolerance": self.tolerance, "passed": self.passed,
                "segments": self.segments, "first_return": self.first_return}

    def table(self) -> Table:
        """One row: the lengths and difference (rad), ``check_closed``/``passed``/``first_return`` (0/1), ``segments``."""
        return record_table(self, {"length": "rad", "check_length": "rad", "check_closed": "1", "difference": "rad",
                                   "tolerance": "rad", "passed": "1", "segments": "1", "first_return": "1"})


def follow_curve(arm: Arm, q0: Array, target: Any, options: TraceOptions = TraceOptions(),
                 progress: Callable[[int], None] | None = None) -> ContinuationSamples:
    """Follow the self-motion curve through ``q0`` (on ``target``) along the convention's ``+u`` of ``q0``.

    ``q0`` must be non-singular (the caller checks). The step adapts between
    ``min(options.max_step, STEP_CAP)`` and :data:`MIN_STEP` to the local radius of curvature
    (see the module doc); tracing stops at the first return to ``q0``, at
    ``options.max_length`` or after ``options.max_steps`` tried steps.
    ``progress`` (if given) is called with the number of steps tried so far,
    every :data:`PROGRESS_EVERY` steps and at the end.
    """
    tracer = stepper(arm, target, options.tolerance)
    max_step, max_turn, max_length = min(options.max_step, STEP_CAP), options.max_turn, options.max_length
    u0 = oriented_null_vector(arm.jacobian(q0), SINGULARITY_TOLERANCE)
    points, arcs, tangents = [q0], [0.0], [u0]
    singular: list[tuple[float, Array]] = []
    tangent, q, sigma = u0, q0, 0.0
    h = _capped(max_step, max_turn, tracer.curvature(q0, u0))
    previous_offset = 0.0
    orientation = 1.0  # sign of (convention u) . (direction of travel)
    shortest_chord = math.cos(min(max_turn, 1.0))
    tried = 0
    revolute = arm.revolute

    def finish(closed: bool, reason: str, closure: float = np.nan) -> ContinuationSamples:
        if progress is not None:
            progress(tried)
        return ContinuationSamples(np.array(points), np.array(arcs), np.array(tangents), closed, reason, closure,
                                   singular, tried)

    while tried < options.max_steps:
        if sigma >= max_length:
            return finish(False, f"length limit ({max_length:g} rad) reached")
        tried += 1
        if progress is not None and tried % PROGRESS_EVERY == 0:
            progress(tried)
        step = tracer.step(q, tangent, h)
        corner = h <= CORNER_STEP
        if step is not None and step.turn > max_turn and not corner:
            h *= max(0.2, TURN_TARGET * max_turn / step.turn)
            continue
        if step is None or not (corner or shortest_chord * h <= _norm(step.q - q) <= (2 - shortest_chord) * h):
            h *= 0.25  # no null vector, Newton failed, or the chord is not the arc: the step left the curve
            if h < MIN_STEP:
                return finish(False, "step size collapsed (the curve cannot be followed)")
            continue
        if step.orientation != orientation:
            # The convention's u flipped against the travel direction: a singular point lies in this step.
            singular.append(_locate_singularity(tracer, q, step.q, sigma, h))
            orientation = step.orientation
        offset_vector = wrap_angles(step.q - q0, revolute)
        offset = float(offset_vector @ u0)
        if previous_offset < 0.0 <= offset and _norm(offset_vector) < 2.0 * h:
            # Crossed the start's normal hyperplane next to it: land on the hyperplane and compare with the start.
            landing = _land(tracer, q, tangent, h, previous_offset, offset, q0, u0)
            if landing is not None:
                fraction, end = landing
                gap = _norm(wrap_angles(end - q0, revolute))
                if gap <= CLOSURE_GAP * h:
                    points.append(end - wrap_angles(end - q0, revolute))  # the start, unwrapped
                    arcs.append(sigma + fraction * h)
                    tangents.append(u0)
                    return finish(True, "closed", gap)
        points.append(step.q)
        arcs.append(sigma + h)
        tangents.append(step.tangent)
        q, tangent, sigma, previous_offset = step.q, step.tangent, sigma + h, offset
        h = _capped(min(max_step, 2.0 * h), max_turn, step.turn / h)
    return finish(False, f"step limit ({options.max_steps} steps) reached")


def _norm(vector: Array) -> float:
    return math.sqrt(float(vector @ vector))


def _capped(step: float, max_turn: float, curvature: float) -> float:
    """``step`` capped so that the tangent turns by about ``TURN_TARGET * max_turn`` at ``curvature`` (1/rad)."""
    if curvature > 0:
        step = min(step, TURN_TARGET * max_turn / curvature)
    return max(step, 2 * MIN_STEP)


def _land(tracer: Stepper, q: Array, tangent: Array, h: float, before: float, after: float, q0: Array,
          u0: Array) -> tuple[float, Array] | None:
    """The fraction of the step from ``q`` that ends on the hyperplane ``u0 . (q - q0) = 0``, and that end.

    ``before < 0 <= after`` are the offsets at the two ends of the full step; a
    few secant (regula falsi) iterations on the fraction, each a Runge-Kutta step.
    """
    low, high, f_low, f_high = 0.0, 1.0, before, after
    fraction, end = 1.0, None
    for _ in range(8):
        fraction = low - f_low * (high - low) / (f_high - f_low)
        step = tracer.step(q, tangent, fraction * h)
        if step is None:
            return None
        end = step.q
        offset = float(wrap_angles(end - q0, tracer.arm.revolute) @ u0)
        if abs(offset) <= 1e-13 * max(h, 1e-3):
            break
        if offset < 0:
            low, f_low = fraction, offset
        else:
            high, f_high = fraction, offset
    return (fraction, end) if end is not None else None


def expected_steps(pilot: ContinuationSamples, options: TraceOptions) -> float:
    """Steps :func:`follow_curve` is expected to accept with ``options`` on the curve ``pilot`` traced.

    Each pilot step of arc ``ds`` whose tangent turned by ``theta`` has
    curvature about ``theta / ds``; with ``options`` the step there is about
    ``min(max_step, TURN_TARGET * max_turn * ds / theta)``, so the count is the
    sum of ``ds`` over that step. The pilot should be coarser than ``options``.
    """
    ds = np.diff(pilot.arcs)
    if ds.size == 0:
        return 1.0
    turns = np.arccos(np.clip(np.sum(pilot.tangents[1:] * pilot.tangents[:-1], axis=1), -1.0, 1.0))
    curvature = turns / np.maximum(ds, 1e-300)
    local = np.minimum(min(options.max_step, STEP_CAP), TURN_TARGET * options.max_turn / np.maximum(curvature, 1e-300))
    remaining = max(options.max_length - float(pilot.arcs[-1]), 0.0) if not pilot.closed else 0.0
    return float(np.sum(ds / local) + remaining / min(options.max_step, STEP_CAP))


def _locate_singularity(tracer: Stepper, q_a: Array, q_b: Array, sigma: float, h: float) -> tuple[float, Array]:
    """The singular configuration between two consecutive samples: least singularity measure on the chord."""
    from scipy.optimize import minimize_scalar

    def measure(fraction: float) -> float:
        return tracer.measure(q_a + fraction * (q_b - q_a))

    best = minimize_scalar(measure, bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-10})
    q_s = tracer.project(q_a + best.x * (q_b - q_a), max_iterations=50)[0]
    return sigma + float(best.x) * h, q_s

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
:func:`selfmotion.tracing.trace`, :func:`selfmotion.tracing.trace_all`, the atlas
and the ``trace`` and ``atlas`` commands. :func:`expected_steps` estimates the
work of a trace from a coarser one (the step budget, ``max_steps``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .errors import InvalidInputError
from .ik import project_to_task
from .kinetics import SINGULARITY_TOLERANCE
from .linalg import generalized_cross_product, oriented_null_vector, singularity_measure
from .robots.base import Arm, wrap_angles
from .typing import Array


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
#: The self-check passes when the length traced at twice the step differs by at most this fraction
#: (the default settings differ by ~2e-7; a lap counted twice or a skipped step by 1e-3 or more).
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
        max_steps: the step budget: :func:`selfmotion.tracing.trace` refuses up
            front a curve it expects to need more steps (see :func:`expected_steps`),
            and fails if one does.
        tolerance: Newton tolerance on the task error (m; m and rad for poses).
        seeds: inverse-kinematics starts when tracing from a target
            (see :func:`selfmotion.ik.seeds`).
        self_check: compare every curve with its trace at twice the step and
            turn and require the same length (:class:`TracingCheck`; a failure is
            an error). ``False`` skips the comparison only: that coarse trace still
            runs first, for the work estimate.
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
    """The tracer's self-check: the curve traced again at twice the step must have the same length.

    The second trace doubles ``max_step`` and ``max_turn`` (so it takes about
    half the steps, at half the cost); Richardson's estimate of the error of the
    reported length is then ``difference / (2^4 - 1)`` (classical Runge-Kutta).
    A step-dependent failure (a lap counted twice, a stretch skipped, a closure
    missed) changes the length by at least one step, far more than ``tolerance``.
    For an open curve (stopped at ``max_length``) ``difference`` is the distance
    between the two traces' configurations at the shorter one's end.

    Attributes:
        length: the curve's length, rad.
        check_length: the length traced at twice the step and turn, rad.
        check_closed: whether that second trace closed.
        difference: ``|length - check_length|`` (or the configuration gap of an open curve), rad.
        tolerance: the largest difference that passes, rad.
        passed: whether the check passed (the traces agree to ``tolerance``).
    """

    length: float
    check_length: float
    check_closed: bool
    difference: float
    tolerance: float
    passed: bool

    def summary(self) -> dict[str, Any]:
        """The JSON form (the ``self_check`` key of :meth:`selfmotion.curve.SelfMotionCurve.summary`)."""
        return {"length": self.length, "check_length": self.check_length, "check_closed": self.check_closed,
                "difference": self.difference, "tolerance": self.tolerance, "passed": self.passed}


@dataclass(frozen=True)
class _Step:
    q: Array
    tangent: Array
    orientation: float  # sign of the convention's u along the tangent
    turn: float  # largest angle of a Runge-Kutta stage's tangent from the start tangent, rad


@dataclass
class _Tracer:
    arm: Arm
    target: Any
    tolerance: float

    def direction(self, q: Array, reference: Array) -> Array | None:
        """Unit null vector at ``q`` oriented along ``reference`` (continuity, not the sign convention)."""
        oriented = self.oriented_direction(q, reference)
        return None if oriented is None else oriented[0]

    def oriented_direction(self, q: Array, reference: Array) -> tuple[Array, float] | None:
        """As :meth:`direction`, and the sign of the convention's u against it (+1 or -1)."""
        J = self.arm.jacobian(q)
        m, n = J.shape
        w, sweeps = np.empty(n), -1
        if m > 2:  # one compiled call instead of n determinants (the same unit vector)
            from .kernels import factor_jacobian  # numba loads on first use, not with selfmotion

            smallest, _, sweeps = factor_jacobian(J, np.empty((n + 2, m)), w)
            if sweeps > 0 and not smallest > 0.0:
                return None
        if m <= 2 or sweeps < 0:  # 2 x 3: the closed-form cross product; or the kernel's rotations failed
            w = generalized_cross_product(J)
            norm = math.sqrt(float(w @ w))
            if norm == 0.0 or not math.isfinite(norm):
                return None
            w = w / norm
        return (w, 1.0) if w @ reference >= 0 else (-w, -1.0)

    def measure(self, q: Array) -> float:
        return float(singularity_measure(self.arm.jacobian(q)))

    def curvature(self, q: Array, tangent: Array) -> float:
        """``|du/dsigma|`` at ``q`` (1/rad) by a central difference of ``u`` along ``tangent``."""
        delta = 1e-6
        ahead, behind = self.direction(q + delta * tangent, tangent), self.direction(q - delta * tangent, tangent)
        if ahead is None or behind is None:
            return math.inf
        return float(np.linalg.norm(ahead - behind)) / (2 * delta)

    def rk4(self, q: Array, tangent: Array, h: float) -> _Step | None:
        """One predictor (classical Runge-Kutta along u) and corrector (Newton onto the task) step."""
        k1 = tangent
        k2 = self.direction(q + 0.5 * h * k1, k1)
        if k2 is None:
            return None
        k3 = self.direction(q + 0.5 * h * k2, k2)
        if k3 is None:
            return None
        k4 = self.direction(q + h * k3, k3)
        if k4 is None:
            return None
        predicted = q + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
        corrected = project_to_task(self.arm, predicted, self.target, self.tolerance, max_iterations=8)
        if corrected.error > max(1e3 * self.tolerance, 1e-10):
            return None  # Newton did not reach the task: the step left the curve's neighbourhood
        oriented = self.oriented_direction(corrected.q, k4)
        if oriented is None:
            return None
        turn = max(_angle(k1, k) for k in (k2, k3, k4, oriented[0]))
        return _Step(corrected.q, oriented[0], oriented[1], turn)


def _angle(a: Array, b: Array) -> float:
    """Angle between unit vectors, rad."""
    return math.acos(max(-1.0, min(1.0, float(a @ b))))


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
    tracer = _Tracer(arm, target, options.tolerance)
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
        step = tracer.rk4(q, tangent, h)
        corner = h <= CORNER_STEP
        if step is not None and step.turn > max_turn and not corner:
            h *= max(0.2, TURN_TARGET * max_turn / step.turn)
            continue
        if step is None or not (corner or shortest_chord * h <= np.linalg.norm(step.q - q) <= (2 - shortest_chord) * h):
            h *= 0.25  # no null vector, Newton failed, or the chord is not the arc: the step left the curve
            if h < MIN_STEP:
                return finish(False, "step size collapsed (the curve cannot be followed)")
            continue
        if step.orientation != orientation:
            # The convention's u flipped against the travel direction: a singular point lies in this step.
            singular.append(_locate_singularity(tracer, q, step.q, sigma, h))
            orientation = step.orientation
        offset_vector = wrap_angles(step.q - q0, arm.revolute)
        offset = float(offset_vector @ u0)
        if previous_offset < 0.0 <= offset and np.linalg.norm(offset_vector) < 2.0 * h:
            # Crossed the start's normal hyperplane next to it: land on the hyperplane and compare with the start.
            landing = _land(tracer, q, tangent, h, previous_offset, offset, q0, u0)
            if landing is not None:
                fraction, end = landing
                gap = float(np.linalg.norm(wrap_angles(end - q0, arm.revolute)))
                if gap <= CLOSURE_GAP * h:
                    points.append(end - wrap_angles(end - q0, arm.revolute))  # the start, unwrapped
                    arcs.append(sigma + fraction * h)
                    tangents.append(u0)
                    return finish(True, "closed", gap)
        points.append(step.q)
        arcs.append(sigma + h)
        tangents.append(step.tangent)
        q, tangent, sigma, previous_offset = step.q, step.tangent, sigma + h, offset
        h = _capped(min(max_step, 2.0 * h), max_turn, step.turn / h)
    return finish(False, f"step limit ({options.max_steps} steps) reached")


def _capped(step: float, max_turn: float, curvature: float) -> float:
    """``step`` capped so that the tangent turns by about ``TURN_TARGET * max_turn`` at ``curvature`` (1/rad)."""
    if curvature > 0:
        step = min(step, TURN_TARGET * max_turn / curvature)
    return max(step, 2 * MIN_STEP)


def _land(tracer: _Tracer, q: Array, tangent: Array, h: float, before: float, after: float, q0: Array,
          u0: Array) -> tuple[float, Array] | None:
    """The fraction of the step from ``q`` that ends on the hyperplane ``u0 . (q - q0) = 0``, and that end.

    ``before < 0 <= after`` are the offsets at the two ends of the full step; a
    few secant (regula falsi) iterations on the fraction, each a Runge-Kutta step.
    """
    low, high, f_low, f_high = 0.0, 1.0, before, after
    fraction, end = 1.0, None
    for _ in range(8):
        fraction = low - f_low * (high - low) / (f_high - f_low)
        step = tracer.rk4(q, tangent, fraction * h)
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


def compare_traces(main: ContinuationSamples, check: ContinuationSamples, relative_tolerance: float) -> TracingCheck:
    """Compare a trace with the one at twice the step (see :class:`TracingCheck`).

    Closed curves compare lengths; open ones (both stopped by the length limit)
    the configurations at the shorter one's end, each interpolated by cubic
    Hermite segments on its samples and tangents (error O(step^4)). One closed
    and one open, or two stopped for different reasons, fails. The tolerance is ``relative_tolerance`` times the length
    (at least ``1e-9`` rad).
    """
    length, check_length = float(main.arcs[-1]), float(check.arcs[-1])
    tolerance = max(relative_tolerance * length, 1e-9)
    if main.closed and check.closed:
        difference = abs(length - check_length)
    elif not main.closed and main.reason == check.reason:
        common = min(length, check_length)
        difference = float(np.linalg.norm(_hermite_point(main, common) - _hermite_point(check, common)))
    else:
        difference = math.inf
    return TracingCheck(length, check_length, check.closed, difference, tolerance,
                        bool(difference <= tolerance))


def _hermite_point(samples: ContinuationSamples, sigma: float) -> Array:
    """The configuration at arc length ``sigma`` by cubic Hermite interpolation of the samples (q and dq/dsigma)."""
    arcs = samples.arcs
    i = int(np.clip(np.searchsorted(arcs, sigma), 1, arcs.size - 1))
    h = float(arcs[i] - arcs[i - 1])
    if h <= 0:
        return samples.points[i]
    s = (sigma - float(arcs[i - 1])) / h
    q_a, q_b, t_a, t_b = samples.points[i - 1], samples.points[i], samples.tangents[i - 1], samples.tangents[i]
    return ((2 * s**3 - 3 * s**2 + 1) * q_a + (s**3 - 2 * s**2 + s) * h * t_a
            + (-2 * s**3 + 3 * s**2) * q_b + (s**3 - s**2) * h * t_b)


def _locate_singularity(tracer: _Tracer, q_a: Array, q_b: Array, sigma: float, h: float) -> tuple[float, Array]:
    """The singular configuration between two consecutive samples: least singularity measure on the chord."""
    from scipy.optimize import minimize_scalar

    def measure(fraction: float) -> float:
        return tracer.measure(q_a + fraction * (q_b - q_a))

    best = minimize_scalar(measure, bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-10})
    q_s = project_to_task(tracer.arm, q_a + best.x * (q_b - q_a), tracer.target, tracer.tolerance).q
    return sigma + float(best.x) * h, q_s

"""Predictor-corrector continuation along a self-motion curve (r = 1).

A self-motion curve ``{q : x(q) = x0}`` is tangent to the unit null vector
``u(q)`` of the task Jacobian; parameterized by arc length ``sigma`` it solves
``dq/dsigma = u(q)`` (docs/theory.md). :func:`follow_curve`
integrates it with a classical Runge-Kutta step along ``u`` (predictor), then
Newton steps ``dq = J+ e`` back onto the task (corrector), with the step size
set by how fast the tangent turns. It stops when the curve closes (modulo
2 pi in every revolute joint) or at a length or step limit, and passes through
isolated singular configurations (where the convention's ``u`` flips sign
against the direction of travel), locating each one.

:class:`TraceOptions` holds the tracer's settings and their defaults, shared by
:func:`selfmotion.tracing.trace`, :func:`selfmotion.tracing.trace_all`, the atlas
and the ``trace`` and ``atlas`` commands.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .errors import InvalidInputError
from .ik import project_to_task
from .kinetics import SINGULARITY_TOLERANCE
from .linalg import generalized_cross_product, oriented_null_vector, singularity_measure
from .robots.base import Arm, wrap_angles

Array = NDArray[np.float64]


@dataclass(frozen=True)
class TraceOptions:
    """How a self-motion curve is traced (the one place for the defaults).

    Attributes:
        max_step: largest arc-length step, rad.
        max_turn: largest turn of the tangent per step, rad (sets the step
            where the curve bends; smaller is denser and more accurate).
        max_length: stop after this much arc length, rad.
        max_steps: stop after this many steps.
        tolerance: Newton tolerance on the task error (m; m and rad for poses).
        seeds: inverse-kinematics starts when tracing from a target
            (see :func:`selfmotion.ik.seeds`).
    """

    max_step: float = 0.04
    max_turn: float = 0.04
    max_length: float = 500.0
    max_steps: int = 200_000
    tolerance: float = 1e-12
    seeds: int = 24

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
    """

    points: Array
    arcs: Array
    tangents: Array
    closed: bool
    reason: str
    closure: float
    singular: list[tuple[float, Array]]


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
        w = generalized_cross_product(self.arm.jacobian(q))
        norm = np.linalg.norm(w)
        if norm == 0.0 or not np.isfinite(norm):
            return None
        w = w / norm
        return (w, 1.0) if w @ reference >= 0 else (-w, -1.0)

    def measure(self, q: Array) -> float:
        return float(singularity_measure(self.arm.jacobian(q)))

    def rk4(self, q: Array, tangent: Array, h: float) -> tuple[Array, Array, float] | None:
        """One predictor (classical Runge-Kutta along u) and corrector (Newton onto the task) step.

        Returns the new point, its tangent, and the sign of the convention's u along that tangent.
        """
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
        corrected = project_to_task(self.arm, predicted, self.target, self.tolerance, max_iterations=8).q
        oriented = self.oriented_direction(corrected, k4)
        if oriented is None:
            return None
        return corrected, oriented[0], oriented[1]


def follow_curve(arm: Arm, q0: Array, target: Any, options: TraceOptions = TraceOptions()) -> ContinuationSamples:
    """Follow the self-motion curve through ``q0`` (on ``target``) along the convention's ``+u`` of ``q0``.

    ``q0`` must be non-singular (the caller checks); the step size adapts
    between ``options.max_step`` and 1e-10 rad so that the tangent turns at
    most ``options.max_turn`` rad per step.
    """
    tracer = _Tracer(arm, target, options.tolerance)
    max_step, max_turn, max_length = options.max_step, options.max_turn, options.max_length
    u0 = oriented_null_vector(arm.jacobian(q0), SINGULARITY_TOLERANCE)
    points, arcs, tangents = [q0], [0.0], [u0]
    singular: list[tuple[float, Array]] = []
    tangent, q, sigma, h = u0, q0, 0.0, max_step / 4
    previous_offset = 0.0
    orientation = 1.0  # sign of (convention u) . (direction of travel)

    def finish(closed: bool, reason: str, closure: float = np.nan) -> ContinuationSamples:
        return ContinuationSamples(np.array(points), np.array(arcs), np.array(tangents), closed, reason, closure,
                                   singular)

    for _ in range(options.max_steps):
        if sigma >= max_length:
            return finish(False, f"length limit ({max_length:g} rad) reached")
        step = tracer.rk4(q, tangent, h)
        if step is None or np.linalg.norm(step[0] - q) > 1.5 * h:
            h *= 0.5
            if h < 1e-10:
                return finish(False, "step size collapsed (the curve cannot be followed)")
            continue
        q_new, tangent_new, new_orientation = step
        turn = float(np.arccos(np.clip(tangent @ tangent_new, -1.0, 1.0)))
        if turn > max_turn and h > 1e-8:
            h *= 0.5
            continue
        if new_orientation != orientation:
            # The convention's u flipped against the travel direction: a singular point lies in this step.
            singular.append(_locate_singularity(tracer, q, q_new, sigma, h))
            orientation = new_orientation
        offset_vector = wrap_angles(q_new - q0, arm.revolute)
        offset = float(offset_vector @ u0)
        if previous_offset < 0.0 <= offset and np.linalg.norm(offset_vector) < 2.0 * h and sigma > 2 * max_step:
            # Crossed the start: take the exact last step that lands on it.
            fraction = -previous_offset / (offset - previous_offset)
            last = tracer.rk4(q, tangent, fraction * h)
            end = last[0] if last is not None else q_new
            closure = float(np.linalg.norm(wrap_angles(end - q0, arm.revolute)))
            points.append(end - wrap_angles(end - q0, arm.revolute))  # the start, unwrapped
            arcs.append(sigma + fraction * h)
            tangents.append(u0)
            return finish(True, "closed", closure)
        points.append(q_new)
        arcs.append(sigma + h)
        tangents.append(tangent_new)
        q, tangent, sigma, previous_offset = q_new, tangent_new, sigma + h, offset
        if turn < max_turn / 4:
            h = min(max_step, 1.5 * h)
    return finish(False, f"step limit ({options.max_steps} steps) reached")


def _locate_singularity(tracer: _Tracer, q_a: Array, q_b: Array, sigma: float, h: float) -> tuple[float, Array]:
    """The singular configuration between two consecutive samples: least singularity measure on the chord."""
    from scipy.optimize import minimize_scalar

    def measure(fraction: float) -> float:
        return tracer.measure(q_a + fraction * (q_b - q_a))

    best = minimize_scalar(measure, bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-10})
    q_s = project_to_task(tracer.arm, q_a + best.x * (q_b - q_a), tracer.target, tracer.tolerance).q
    return sigma + float(best.x) * h, q_s

"""Tracing self-motion curves (r = 1) and the kinetics along them.

A self-motion curve is the set of configurations that put the tip at one
target: ``{q : x(q) = x0}``. For r = 1 it is a curve, tangent to the oriented
null vector ``u(q)``; parameterized by arc length ``sigma`` it solves
``dq/dsigma = u(q)``. :func:`trace` follows it with a predictor-corrector:
a Runge-Kutta step along ``u`` (predictor), then Newton steps
``dq = J+ e`` back onto the task (corrector), with the step size set by how
fast the tangent turns. It stops when the curve closes (modulo 2 pi in every
revolute joint) or at the step limit, and passes through isolated singular
configurations (where ``u`` is undefined and flips sign), reporting them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidInputError, RedundancyError, SingularConfigurationError
from .ik import project_to_task, solve
from .kinetics import SINGULARITY_TOLERANCE, Kinetics, kinetics
from .linalg import generalized_cross_product, singularity_measure
from .robots.base import Arm, wrap_angles
from .validation import as_vector

Array = NDArray[np.float64]


#: Curvature extremes below this fraction of a curve's largest |kappa| lie on
#: straight stretches (round-off) and are not reported.
CURVATURE_FLOOR = 1e-6

#: |kappa| (1/rad) at or below which a stretch of curve counts as straight.
STRAIGHT_CURVATURE = 1e-9

#: Landmarks closer than this (rad of arc) to a singular point are not reported.
SINGULAR_EXCLUSION = 0.05

#: A target whose inverse-kinematics solutions all have a singularity measure
#: below this is on the workspace boundary: its "curve" is a single point.
#: (Newton stops within sqrt(task tolerance) of the exact singular point.)
POINT_TOLERANCE = 1e-4


@dataclass(frozen=True)
class SingularPoint:
    """A singular configuration the curve passes through (rank of J drops, rho -> 0).

    Attributes:
        arc_length: where along the curve, rad.
        q: the configuration (rad), Newton-projected onto the task.
        singularity: singularity measure of J there (0 = exactly singular).
    """

    arc_length: float
    q: Array
    singularity: float


@dataclass(frozen=True)
class Landmark:
    """A marked point of a curve.

    Attributes:
        label: "A", "B", ... for curvature extremes; "E1", "F1", ... for the
            zero crossings of ``k``.
        kind: "curvature-max", "curvature-min", "stable" (E) or "unstable" (F).
        arc_length: position along the curve, rad.
        q: configuration, rad.
        value: curvature norm ``|kappa|`` (1/rad) for extremes; slope ``dk/dsigma``
            (1/rad^2) for E/F points.
    """

    label: str
    kind: str
    arc_length: float
    q: Array
    value: float


@dataclass(frozen=True)
class SelfMotionCurve:
    """A traced self-motion curve with the kinetics along it (see :mod:`selfmotion.kinetics`).

    Samples are ordered by arc length ``sigma`` along ``+u`` of the start.
    Joint angles are continuous (not wrapped), so a curve that wraps around
    ends 2 pi away from where it started in some joints.

    Attributes:
        arm_name: the arm's name.
        target: the task value the curve holds.
        q: samples (S, n), rad.
        arc_length: sigma at each sample (S,), rad.
        length: total arc length, rad (0 for a single point).
        closed: whether the curve returned to its start.
        stop_reason: "closed", "single point", or why tracing stopped.
        task_error: task error at each sample (S,).
        closure_error: distance from the last predicted point to the start (rad), NaN if open.
        singular_points: singular configurations passed through.
        within_limits: whether each sample is inside the joint position limits (S,).
        kinetics: batched :class:`~selfmotion.kinetics.Kinetics` at the samples
            (``None`` for a single singular point).
        speed_decay_potential: ``Phi(sigma) = integral_0^sigma k`` (S,): under torque
            minimization ``|s|(sigma) = |s0| exp(-(Phi(sigma) - Phi(sigma0)))``.
        loop_integral: closed integral of ``k dsigma`` (None if not closed).
        curvature_extrema: local maxima and minima of ``|kappa|`` (the paper's A..D).
        stable_points: E points (``k`` crosses zero upward along +u: a valley).
        unstable_points: F points (``k`` crosses zero downward: a ridge).
    """

    arm_name: str
    target: Any
    q: Array
    arc_length: Array
    length: float
    closed: bool
    stop_reason: str
    task_error: Array
    closure_error: float
    singular_points: list[SingularPoint]
    within_limits: NDArray[np.bool_]
    kinetics: Kinetics | None
    speed_decay_potential: Array
    loop_integral: float | None
    curvature_extrema: list[Landmark] = field(default_factory=list)
    stable_points: list[Landmark] = field(default_factory=list)
    unstable_points: list[Landmark] = field(default_factory=list)

    @property
    def samples(self) -> int:
        """Number of samples S."""
        return int(self.arc_length.size)

    @property
    def max_task_error(self) -> float:
        """Largest task error over the samples (m; m and rad for poses)."""
        return float(np.max(self.task_error)) if self.task_error.size else 0.0

    @property
    def is_point(self) -> bool:
        """Whether the "curve" is a single point (a target on the workspace boundary)."""
        return self.stop_reason == "single point"

    def summary(self) -> dict[str, Any]:
        """The JSON summary (field names are part of the public interface)."""
        from .speed_law import lap_speed_factors

        def marks(items: list[Landmark]) -> list[dict[str, Any]]:
            return [{"label": m.label, "kind": m.kind, "arc_length": m.arc_length, "q": m.q, "value": m.value} for m in items]

        out: dict[str, Any] = {
            "arm": self.arm_name,
            "target": self.target,
            "closed": self.closed,
            "stop_reason": self.stop_reason,
            "single_point": self.is_point,
            "length": self.length,
            "samples": self.samples,
            "max_task_error": self.max_task_error,
            "closure_error": self.closure_error,
            "start": self.q[0],
            "singular_points": [{"arc_length": p.arc_length, "q": p.q, "singularity": p.singularity} for p in self.singular_points],
            "limit_crossings": self.limit_crossings(),
            "within_limits_fraction": float(np.mean(self.within_limits)),
            "loop_integral": self.loop_integral,
            "lap_speed_factors": None,
            "curvature_extrema": marks(self.curvature_extrema),
            "stable_points": marks(self.stable_points),
            "unstable_points": marks(self.unstable_points),
        }
        kin = self.kinetics
        if kin is not None:
            norms = {
                "curvature": np.linalg.norm(kin.curvature, axis=-1),
                "sustaining_torque_norm": np.linalg.norm(kin.sustaining_torque, axis=-1),
                "inertial_torque_norm": np.linalg.norm(kin.torque_inertial, axis=-1),
                "coriolis_torque_norm": np.linalg.norm(kin.torque_coriolis, axis=-1),
            }
            for name, values in norms.items():
                out[f"{name}_min"] = float(np.min(values))
                out[f"{name}_max"] = float(np.max(values))
            fraction = self.unstable_fraction()
            out["unstable_fraction"] = {"+": fraction[0], "-": fraction[1]}
            if self.closed and self.loop_integral is not None:
                plus, minus = lap_speed_factors(self)
                out["lap_speed_factors"] = {"+": plus, "-": minus}
        return out

    def unstable_fraction(self) -> tuple[float, float]:
        """Fraction of arc length where travel along ``+u`` (resp. ``-u``) is unstable under torque minimization."""
        if self.kinetics is None or self.samples < 2:
            return (0.0, 0.0)
        weights = np.diff(self.arc_length)
        decay = 0.5 * (self.kinetics.speed_decay_rate[1:] + self.kinetics.speed_decay_rate[:-1])
        total = float(np.sum(weights))
        return float(np.sum(weights[decay < 0]) / total), float(np.sum(weights[decay > 0]) / total)

    def table(self) -> tuple[list[str], Array]:
        """Per-sample columns for CSV: arc length, q, and every kinetics quantity."""
        n = self.q.shape[1]
        header = ["arc_length"] + [f"q{i + 1}" for i in range(n)]
        columns = [self.arc_length[:, None], self.q]
        kin = self.kinetics
        if kin is not None:
            for name in ("null_vector", "curvature", "torque_inertial", "torque_coriolis", "torque_gravity",
                         "sustaining_torque", "homogeneous_acceleration"):
                header += [f"{name}_{i + 1}" for i in range(n)]
                columns.append(getattr(kin, name))
            for name in ("radius_of_curvature", "indicator", "speed_decay_rate", "gravity_coefficient", "singularity"):
                header.append(name)
                columns.append(np.asarray(getattr(kin, name), dtype=float)[:, None])
            header += ["speed_decay_potential", "task_error"]
            columns += [self.speed_decay_potential[:, None], self.task_error[:, None]]
        return header, np.hstack(columns)

    def limit_crossings(self) -> list[float]:
        """Arc lengths where the curve leaves the joint position limits."""
        inside = self.within_limits.astype(int)
        leaving = np.nonzero(np.diff(inside) < 0)[0]
        return [float(self.arc_length[i]) for i in leaving]


# -- the tracer ----------------------------------------------------------------


@dataclass
class _Tracer:
    arm: Arm
    target: Any
    max_step: float
    max_turn: float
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


def _validate_options(max_step: float, max_turn: float, max_length: float) -> None:
    for name, value in (("max_step", max_step), ("max_turn", max_turn), ("max_length", max_length)):
        if not np.isfinite(value) or value <= 0:
            raise InvalidInputError(f"{name} must be a positive number, got {value!r}")


@dataclass(frozen=True)
class _Samples:
    points: Array
    arcs: Array
    tangents: Array
    closed: bool
    reason: str
    closure: float
    singular: list[tuple[float, Array]]


def _trace_samples(
    arm: Arm,
    q0: Array,
    target: Any,
    max_step: float,
    max_turn: float,
    max_length: float,
    max_steps: int,
    tolerance: float,
) -> _Samples:
    from .linalg import oriented_null_vector

    tracer = _Tracer(arm, target, max_step, max_turn, tolerance)
    u0 = oriented_null_vector(arm.jacobian(q0), SINGULARITY_TOLERANCE)
    points, arcs, tangents = [q0], [0.0], [u0]
    singular: list[tuple[float, Array]] = []
    tangent, q, sigma, h = u0, q0, 0.0, max_step / 4
    previous_offset = 0.0
    orientation = 1.0  # sign of (convention u) . (direction of travel)

    def finish(closed: bool, reason: str, closure: float = np.nan) -> _Samples:
        return _Samples(np.array(points), np.array(arcs), np.array(tangents), closed, reason, closure, singular)

    for _ in range(max_steps):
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
    return finish(False, f"step limit ({max_steps} steps) reached")


def _locate_singularity(tracer: _Tracer, q_a: Array, q_b: Array, sigma: float, h: float) -> tuple[float, Array]:
    """The singular configuration between two consecutive samples: least singularity measure on the chord."""
    from scipy.optimize import minimize_scalar

    def measure(fraction: float) -> float:
        return tracer.measure(q_a + fraction * (q_b - q_a))

    best = minimize_scalar(measure, bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-10})
    q_s = project_to_task(tracer.arm, q_a + best.x * (q_b - q_a), tracer.target, tracer.tolerance).q
    return sigma + float(best.x) * h, q_s


# -- analysis along the curve ------------------------------------------------


def _spline(arcs: Array, values: Array, periodic: bool):
    from scipy.interpolate import CubicSpline

    if periodic:
        values = np.array(values, copy=True)
        values[-1] = values[0]
        return CubicSpline(arcs, values, bc_type="periodic")
    return CubicSpline(arcs, values)


def _landmarks(curve_arcs: Array, q: Array, kin: Kinetics, closed: bool, arm: Arm, target: Any,
               singular_arcs: Array) -> tuple[list[Landmark], list[Landmark], list[Landmark]]:
    position = _spline(curve_arcs, q - (q[-1] - q[0]) * (curve_arcs / curve_arcs[-1])[:, None] if closed else q, False)

    def near_singularity(sigma: float) -> bool:
        # Kinetics are not defined at a singular point and are round-off near it.
        if singular_arcs.size == 0:
            return False
        gap = np.abs(singular_arcs - sigma)
        if closed:
            gap = np.minimum(gap, curve_arcs[-1] - gap)
        return bool(np.min(gap) < SINGULAR_EXCLUSION)

    def configuration_at(sigma: float) -> Array:
        base = position(sigma)
        if closed:
            base = base + (q[-1] - q[0]) * (sigma / curve_arcs[-1])
        return project_to_task(arm, base, target).q

    curvature = np.linalg.norm(kin.curvature, axis=-1)
    curvature_spline = _spline(curve_arcs, curvature, closed)
    # Where the curve is straight (|kappa| at round-off level) its "extremes" are noise.
    floor = max(CURVATURE_FLOOR * float(np.max(curvature)), STRAIGHT_CURVATURE)
    extrema: list[Landmark] = []
    for sigma in curvature_spline.derivative().roots(extrapolate=False):
        if closed and sigma >= curve_arcs[-1] - 1e-12:
            continue
        if float(curvature_spline(sigma)) <= floor or near_singularity(float(sigma)):
            continue
        second = float(curvature_spline(sigma, 2))
        extrema.append(Landmark("", "curvature-max" if second < 0 else "curvature-min", float(sigma),
                                configuration_at(float(sigma)), float(curvature_spline(sigma))))
    extrema = [replace_label(mark, _letter(i)) for i, mark in enumerate(extrema)]

    decay_spline = _spline(curve_arcs, kin.speed_decay_rate, closed)
    stable, unstable = [], []
    for sigma in decay_spline.roots(extrapolate=False):
        if closed and sigma >= curve_arcs[-1] - 1e-12:
            continue
        slope = float(decay_spline(sigma, 1))
        if slope == 0.0 or near_singularity(float(sigma)):
            continue
        group = stable if slope > 0 else unstable
        group.append(Landmark(f"{'E' if slope > 0 else 'F'}{len(group) + 1}", "stable" if slope > 0 else "unstable",
                              float(sigma), configuration_at(float(sigma)), slope))
    return extrema, stable, unstable


def _letter(index: int) -> str:
    """A, B, C, D, then A', B', ... (a symmetric curve repeats its extremes)."""
    return "ABCD"[index % 4] + "'" * (index // 4)


def replace_label(mark: Landmark, label: str) -> Landmark:
    """The same landmark with another label."""
    from dataclasses import replace

    return replace(mark, label=label)


def _cumulative_integral(arcs: Array, values: Array, closed: bool) -> tuple[Array, float | None]:
    spline = _spline(arcs, values, closed)
    antiderivative = spline.antiderivative()
    potential = antiderivative(arcs) - antiderivative(arcs[0])
    return potential, (float(potential[-1]) if closed else None)


def _along_travel(kin: Kinetics, tangents: Array) -> Kinetics:
    """Kinetics with ``u`` taken along the direction of travel.

    Equal to the convention's ``u`` except past a singular point, where the
    convention flips; ``t`` and ``-k u`` are the same either way.
    """
    from dataclasses import replace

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


def _build_curve(arm: Arm, target: Any, samples: _Samples) -> SelfMotionCurve:
    keep = np.concatenate([[True], np.diff(samples.arcs) > 1e-12])
    points, arcs, tangents = samples.points[keep], samples.arcs[keep], samples.tangents[keep]
    closed = samples.closed
    errors = np.array([np.linalg.norm(arm.task_error(p, target)) for p in points])
    kin = _along_travel(kinetics(arm, points), tangents)
    enough = arcs.size > 3
    potential, loop = _cumulative_integral(arcs, kin.speed_decay_rate, closed) if enough else (np.zeros_like(arcs), None)
    singular_arcs = np.array([sigma for sigma, _ in samples.singular])
    extrema, stable, unstable = (_landmarks(arcs, points, kin, closed, arm, target, singular_arcs) if enough
                                 else ([], [], []))
    points_s = [SingularPoint(float(s), qs, float(singularity_measure(arm.jacobian(qs)))) for s, qs in samples.singular]
    return SelfMotionCurve(
        arm_name=arm.name, target=target, q=points, arc_length=arcs, length=float(arcs[-1]), closed=closed,
        stop_reason=samples.reason, task_error=errors, closure_error=samples.closure, singular_points=points_s,
        within_limits=arm.limits.within_position(points), kinetics=kin, speed_decay_potential=potential,
        loop_integral=loop, curvature_extrema=extrema, stable_points=stable, unstable_points=unstable,
    )


def _single_point(arm: Arm, q: Array, target: Any) -> SelfMotionCurve:
    error = float(np.linalg.norm(arm.task_error(q, target)))
    return SelfMotionCurve(
        arm_name=arm.name, target=target, q=q[None, :], arc_length=np.zeros(1), length=0.0, closed=True,
        stop_reason="single point", task_error=np.array([error]), closure_error=0.0,
        singular_points=[SingularPoint(0.0, q, float(singularity_measure(arm.jacobian(q))))],
        within_limits=arm.limits.within_position(q[None, :]), kinetics=None,
        speed_decay_potential=np.zeros(1), loop_integral=0.0,
    )


def trace(
    arm: Arm,
    q0: ArrayLike | None = None,
    *,
    target: Any = None,
    max_step: float = 0.04,
    max_turn: float = 0.04,
    max_length: float = 500.0,
    max_steps: int = 200_000,
    tolerance: float = 1e-12,
) -> SelfMotionCurve | list[SelfMotionCurve]:
    """Trace the self-motion curve through ``q0``, or every curve that reaches ``target``.

    Args:
        arm: an arm with one degree of redundancy (r = 1).
        q0: start configuration (rad); the curve holds ``x(q0)``.
        target: a task target instead of ``q0``: inverse kinematics finds
            configurations that reach it and every disjoint curve is traced.
        max_step: largest arc-length step, rad.
        max_turn: largest turn of the tangent per step, rad (sets the step
            where the curve bends; smaller is denser and more accurate).
        max_length: stop after this much arc length, rad.
        max_steps: stop after this many steps.
        tolerance: Newton tolerance on the task error (m; m and rad for poses).

    Returns:
        A :class:`SelfMotionCurve` for ``q0``; for ``target``, the curve, or a
        list when the target has several disjoint curves (use
        :func:`trace_all` to always get a list). A target at the boundary of
        the workspace gives a single-point curve.

    Raises:
        SingularConfigurationError: ``q0`` is singular.
        UnreachableTargetError: no configuration reaches ``target``.
        RedundancyError: the arm's task does not leave exactly one redundant joint.
    """
    if (q0 is None) == (target is None):
        raise InvalidInputError("give exactly one of q0 (a start configuration) or target (a task target)")
    if arm.n - arm.m != 1:
        raise RedundancyError(
            f"{arm.name} has redundancy r={arm.n - arm.m}; tracing needs r = 1 (a one-dimensional self-motion curve)"
        )
    _validate_options(max_step, max_turn, max_length)
    options = dict(max_step=max_step, max_turn=max_turn, max_length=max_length, max_steps=max_steps,
                   tolerance=tolerance)
    if target is not None:
        curves = trace_all(arm, target, **options)
        return curves[0] if len(curves) == 1 else curves
    q0 = as_vector(q0, arm.n, "q0")
    return _trace_from(arm, q0, arm.task(q0), **options)


_DEFAULTS = dict(max_step=0.04, max_turn=0.04, max_length=500.0, max_steps=200_000, tolerance=1e-12)


def _trace_from(arm: Arm, q0: Array, target: Any, **options: Any) -> SelfMotionCurve:
    options = {**_DEFAULTS, **options}
    measure = float(singularity_measure(arm.jacobian(q0)))
    if measure <= SINGULARITY_TOLERANCE:
        raise SingularConfigurationError(
            f"the start configuration {np.round(q0, 6).tolist()} is singular (singularity measure {measure:.2g}); "
            "start from a configuration with a full-rank task Jacobian", rank=int(np.linalg.matrix_rank(arm.jacobian(q0)))
        )
    return _build_curve(arm, target, _trace_samples(arm, q0, target, **options))


def trace_all(arm: Arm, target: Any, seeds: int = 24, **options: Any) -> list[SelfMotionCurve]:
    """Every disjoint self-motion curve reaching ``target`` (inverse kinematics from ``seeds`` starts)."""
    if hasattr(target, "__len__") and not hasattr(target, "shape") and arm.m <= 3:
        target = np.asarray(target, dtype=float)
    if isinstance(target, np.ndarray) and target.ndim == 1:
        target = as_vector(target, arm.m, "target")
    solutions = solve(arm, target, count=seeds)
    curves: list[SelfMotionCurve] = []
    spacing = 4.0 * options.get("max_step", _DEFAULTS["max_step"])
    for solution in sorted(solutions, key=lambda s: float(singularity_measure(arm.jacobian(s.q))), reverse=True):
        if any(_on_curve(arm, solution.q, curve, spacing) for curve in curves):
            continue
        if float(singularity_measure(arm.jacobian(solution.q))) <= POINT_TOLERANCE:
            # Every solution singular: the target is on the workspace boundary.
            if not curves:
                curves.append(_single_point(arm, solution.q, target))
            continue
        curves.append(_trace_from(arm, solution.q, target, **options))
    return curves


def _on_curve(arm: Arm, q: Array, curve: SelfMotionCurve, spacing: float) -> bool:
    distances = np.linalg.norm(wrap_angles(curve.q - q, arm.revolute), axis=1)
    return bool(np.min(distances) <= max(spacing, 1e-6))

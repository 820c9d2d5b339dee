"""``fastest_self_motion``: time-optimal travel along a self-motion curve, solved by toppra.

The problem (docs/theory.md, "Time-optimal self-motion"): move the arm along its
self-motion curve (tip still) from a start to an end in the least time, from
and to given path speeds, under joint torque limits (gravity included), joint
velocity limits and joint acceleration limits. With ``s`` the arc length along
the curve, ``u = dq/ds`` and ``kappa = du/ds``, (7) becomes

    tau = (H u) s_ddot + (H kappa + c(q, u)) s_dot^2 + g(q) = a(s) s_ddot + t(s) s_dot^2 + g(s),

``t`` the sustaining torque (15): the constraint form of time-optimal path
parameterization (Bobrow, Dubowsky & Gibson 1985; Shin & McKay 1985), solved by
TOPP-RA (Pham & Pham, IEEE T-RO 34(3), 2018) as implemented by the ``toppra``
package: reachability analysis on a grid of the path, one small linear program
per grid point (toppra's Seidel solver). Without gravity the problem is
homogeneous: scaling every torque limit by ``k`` scales the speeds by
``sqrt(k)`` and the time by ``1 / sqrt(k)``.

toppra's Seidel solver bounds ``s_dot^2`` internally (by 1e8, and the feasible
sets by ``toppra.constants.CVXPY_MAXX`` = 1e4), so the problem is solved in the
time unit of a reference speed ``v`` (the best constant speed, or a larger
start or end speed): with ``s_dot = v s_dot'`` and ``s_ddot = v^2 s_ddot'`` every
constraint ``|a s_ddot + b s_dot^2 + c| <= limit`` becomes
``|a s_ddot' + b s_dot'^2 + c / v^2| <= limit / v^2`` (exact, gravity included)
and the time is ``T' / v``; the speeds toppra sees are of order 1 whatever the
limits. A profile that still reaches the solver's bound is refused.
"""

from __future__ import annotations

import logging
from contextlib import contextmanager
from typing import Any, Iterator

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..curves.curve import SelfMotionCurve
from ..errors import InvalidInputError, RedundancyError, SolverRangeError
from ..curves.continuation import TraceOptions
from ..curves.tracing import traced_curve
from ..curves.travel import DIRECTIONS
from ..validation import as_vector
from .constraints import (PathLinearConstraint, SquaredSpeedBound, constant_speed_bound, joint_limit,
                          velocity_bound)
from .names import option
from .path import CurveSpline, PathGrid, SelfMotionPath, build_grid
from .sizing import check_grid_points, grid_intervals
from .stretch import place, refuse_singular_points, sign_of_u_along_arc, travel_to
from .result import ACTIVE_TOLERANCE, Baselines, FastestSelfMotion, InfeasibleMotionError
from ..typing import Array
from ..robots.base import Arm


#: The directions of travel :func:`fastest_self_motion` takes: those of :mod:`selfmotion.curves.travel`, or "shorter".
FASTEST_DIRECTIONS = (*DIRECTIONS, "shorter")

#: toppra's Seidel solver caps ``s_dot^2`` in its parameterization at this (``s_dot <= 1e4``; measured on
#: toppra 0.6.10, and checked by a test).
SOLVER_SQUARED_SPEED_CAP = 1e8
#: A scaled profile above this fraction of the cap is taken as capped (the solver's answer, not the limits').
CAP_MARGIN = 0.25


def fastest_self_motion(
    arm: Arm,
    curve_or_q: Any,
    start: ArrayLike | float | None = None,
    end: ArrayLike | float | None = None,
    direction: str = "+",
    *,
    distance: float | None = None,
    loop: bool = False,
    torque_limit: ArrayLike | float | None = None,
    velocity_limit: ArrayLike | float | None = None,
    acceleration_limit: ArrayLike | float | None = None,
    start_speed: float = 0.0,
    end_speed: float = 0.0,
    grid_points: int | None = None,
    allow_long: bool = False,
    options: TraceOptions | None = None,
) -> FastestSelfMotion:
    """The fastest motion along a self-motion curve between two of its points (tip held still).

    Args:
        arm: an arm with one degree of redundancy (r = 1).
        curve_or_q: a traced :class:`SelfMotionCurve`, or a configuration (n,) to trace it from.
        start: where the motion starts: a configuration on the curve (rad), or the curve's
            arc-length coordinate (rad, its ``arc_length`` axis); default the curve's first sample
            (the configuration given as ``curve_or_q``).
        end: where it ends: a configuration on the curve, or an arc-length coordinate of the curve.
            Give exactly one of ``end``, ``distance`` and ``loop``.
        direction: "+" (along the oriented null vector ``u`` at the start), "-" (against it), or
            "shorter" (the shorter way to ``end`` round a closed curve).
        distance: arc length to travel in ``direction`` instead of ``end``, rad (joint space).
        loop: travel once round the (closed) curve, back to the start.
        torque_limit: ``|tau_j| <= tau_max_j``, N m (one value or one per joint); default the arm's effort limits.
        velocity_limit: ``|qd_j| <= qd_max_j``, rad/s; default the arm's velocity limits.
        acceleration_limit: ``|qdd_j| <= qdd_max_j``, rad/s^2; default none.
        start_speed: path speed ``|qd|`` at the start, rad/s (default 0: from rest).
        end_speed: path speed at the end, rad/s (default 0: to rest).
        grid_points: number of intervals N of the path's grid (the profile has N + 1 samples); default
            sized to the distance (:func:`~selfmotion.fastest.sizing.grid_intervals`: 1000, or at most
            0.02 rad per interval); an explicit N coarser than 0.1 rad per interval is refused.
        allow_long: accept a grid of more than 100000 intervals (a travel of many laps).
        options: how the curve is traced from a configuration ``curve_or_q``
            (:class:`~selfmotion.curves.continuation.TraceOptions`; refused with a traced curve).

    Returns:
        a :class:`FastestSelfMotion`: the minimum time, the profile, the active limits and the comparisons.

    Raises:
        RedundancyError: the arm's redundancy is not 1 (no self-motion *curve*).
        InvalidInputError: start and end not on one curve, a limit of the wrong length or not
            positive, no limit at all, a bad direction or speed.
        SingularConfigurationError: the path passes through a singular configuration.
        InfeasibleMotionError: the limits cannot be met (e.g. not even holding still against
            gravity), with where along the curve.
        WorkEstimateError: the travel needs more than 100000 grid intervals and not ``allow_long``.
        SolverRangeError: the optimal profile reaches toppra's internal speed bound even in scaled units.
    """
    if arm.n - arm.m != 1:
        raise RedundancyError(
            f"{arm.name} has redundancy r = {arm.n - arm.m}; the fastest self-motion needs r = 1 "
            "(a one-dimensional self-motion curve to travel along)")
    if direction not in FASTEST_DIRECTIONS:
        raise InvalidInputError(f"direction must be one of {', '.join(FASTEST_DIRECTIONS)}; got {direction!r}")
    check_grid_points(grid_points)
    speeds = [_speed(start_speed, "start_speed"), _speed(end_speed, "end_speed")]
    limits = {
        "torque": joint_limit(arm.limits.effort if torque_limit is None else torque_limit, arm.n, "torque", "N m"),
        "velocity": joint_limit(arm.limits.velocity if velocity_limit is None else velocity_limit, arm.n,
                                "velocity", "rad/s"),
        "acceleration": joint_limit(acceleration_limit, arm.n, "acceleration", "rad/s^2"),
    }
    if all(value is None for value in limits.values()):
        raise InvalidInputError(f"{arm.name} has no torque or velocity limits and none were given: the motion could "
                                "be arbitrarily fast; give "
                                f"{option('torque_limit')}, {option('velocity_limit')} or {option('acceleration_limit')}")
    if isinstance(curve_or_q, (list, tuple, np.ndarray)):
        q_first = as_vector(curve_or_q, arm.n, "the start configuration")
        curve = traced_curve(arm, q_first, options)
    else:
        curve = traced_curve(arm, curve_or_q, options)  # a traced curve (options refused)
        q_first = np.asarray(curve.q[0], dtype=float)
    if curve.is_point or curve.kinetics is None or curve.samples < 4:
        raise InvalidInputError("the curve is a single point (a target on the workspace boundary): no self-motion")
    spline = CurveSpline(curve)
    start_sigma, start_q = place(arm, curve, spline, start, "start", default=(0.0, q_first))
    sign_of_u = sign_of_u_along_arc(arm, start_q if start_q is not None else spline(start_sigma), spline(start_sigma, 1))
    sign, travel, end_q = travel_to(arm, curve, spline, start_sigma, sign_of_u, end, direction, distance, loop)
    intervals = grid_intervals(travel, grid_points, allow_long, travel / curve.length if curve.closed else None)
    refuse_singular_points(curve, start_sigma, sign, travel)
    grid = build_grid(arm, curve, spline, start_sigma, sign, travel, intervals, start_q, end_q)
    with _quiet_toppra():  # its warnings are about states this module reports as errors itself
        return _solve(arm, curve, grid, limits, speeds, start_sigma, "+" if sign == sign_of_u else "-", spline)


@contextmanager
def _quiet_toppra() -> Iterator[None]:
    logger = logging.getLogger("toppra")
    level = logger.level
    logger.setLevel(logging.ERROR)
    try:
        yield
    finally:
        logger.setLevel(level)


def _speed(value: float, name: str) -> float:
    speed = float(value)
    if not np.isfinite(speed) or speed < 0.0:
        raise InvalidInputError(f"{option(name)} must be a finite non-negative path speed (rad/s), got {value!r}")
    return speed


def _solve(arm: Arm, curve: SelfMotionCurve, grid: PathGrid, limits: dict[str, Array | None], speeds: list[float],
           start_sigma: float, direction: str, spline: CurveSpline) -> FastestSelfMotion:
    import toppra.algorithm

    torque_limit, velocity_limit, acceleration_limit = limits["torque"], limits["velocity"], limits["acceleration"]
    arc, n = grid.travelled, arm.n
    a, t, g = grid.inertial_coefficient, grid.sustaining_torque, grid.gravity_torque
    if torque_limit is not None:
        _refuse_gravity_overload(grid, torque_limit)
    path = SelfMotionPath(grid)
    linear: list[tuple[Array, Array, Array, Array, str]] = []
    if torque_limit is not None:
        linear.append((a, t, g, torque_limit, "torque"))
    if acceleration_limit is not None:
        linear.append((grid.tangent, grid.curvature, np.zeros_like(g), acceleration_limit, "acceleration"))
    squared_speed_bound = velocity_bound(grid.tangent, velocity_limit) if velocity_limit is not None else None
    cruise_bound = constant_speed_bound(arc.size, [(b, c, limit) for _, b, c, limit, _ in linear], squared_speed_bound)
    constant_speed = float(np.sqrt(np.min(cruise_bound)))
    # toppra solves in the time unit of the reference speed v (module docstring): x' = x / v^2.
    reference = max([constant_speed if np.isfinite(constant_speed) and constant_speed > 0.0 else 1.0, *speeds])
    unit = reference**2
    constraints: list[Any] = [PathLinearConstraint(arc, a_, b_, c_ / unit, limit / unit, name)
                              for a_, b_, c_, limit, name in linear]
    if squared_speed_bound is not None:
        constraints.append(SquaredSpeedBound(arc, squared_speed_bound / unit, n))
    scaled_speeds = [speed / reference for speed in speeds]

    def parameterize(instance: Any) -> tuple[Any, Any]:
        _, sd, _, controllable = instance.compute_parameterization(*scaled_speeds, return_data=True)
        return sd, controllable

    instance = toppra.algorithm.TOPPRA(constraints, path, gridpoints=arc, solver_wrapper="seidel")
    feasible = _unscaled_feasible_sets(instance.compute_feasible_sets(), unit)
    _refuse_infeasible(grid, feasible, speeds)
    sd, controllable = parameterize(instance)
    if sd is None or np.any(~np.isfinite(sd)):
        raise _uncontrollable(grid, None if controllable is None else np.asarray(controllable) * unit, speeds)
    _refuse_solver_cap(grid, np.asarray(sd, dtype=float), reference)
    profile = _profile(grid, reference * np.asarray(sd, dtype=float), linear)
    constant_time = None
    if np.isfinite(constant_speed) and max(speeds) <= constant_speed:
        cap = SquaredSpeedBound(arc, np.full(arc.size, constant_speed**2 / unit * (1.0 - 1e-12)), n)
        capped, _ = parameterize(toppra.algorithm.TOPPRA(constraints + [cap], path, gridpoints=arc,
                                                         solver_wrapper="seidel"))
        if capped is not None and np.all(np.isfinite(capped)):
            constant_time = _duration(arc, reference * np.asarray(capped, dtype=float))
    pinv_speed = pinv_time = pinv_ratio = None
    if squared_speed_bound is not None:
        pinv_speed = float(np.sqrt(np.min(squared_speed_bound)))
        pinv_time = float(arc[-1] / pinv_speed)
        if torque_limit is not None:
            pinv_ratio = float(np.max(np.abs(pinv_speed**2 * t + g) / torque_limit))
    target = curve.target
    middle = path(0.5 * (arc[1:] + arc[:-1]))
    task_errors = [float(np.linalg.norm(arm.task_error(row, target))) for row in middle]
    task_errors.append(float(np.max(grid.task_error)))
    end_sigma = grid.arc_length[-1]
    return FastestSelfMotion(
        arm_name=arm.name, target=curve.target, direction=direction, closed_curve=bool(curve.closed),
        start_arc_length=float(start_sigma),
        end_arc_length=float(np.mod(end_sigma, curve.length) if curve.closed else end_sigma),
        distance=float(arc[-1]), start_speed=speeds[0], end_speed=speeds[1],
        torque_limit=torque_limit, velocity_limit=velocity_limit, acceleration_limit=acceleration_limit,
        duration=float(profile["t"][-1]), t=profile["t"], travelled=arc, speed=profile["speed"],
        acceleration=profile["acceleration"], q=grid.q, qd=profile["qd"], qdd=profile["qdd"], torque=profile["torque"],
        max_speed_curve=np.sqrt(np.maximum(feasible[:, 1], 0.0)),
        torque_active=profile["active"]["torque"], velocity_active=_velocity_active(profile["qd"], velocity_limit),
        acceleration_active=profile["active"]["acceleration"],
        max_torque_ratio=profile["ratio"]["torque"],
        max_velocity_ratio=None if velocity_limit is None else float(np.max(np.abs(profile["qd"]) / velocity_limit)),
        max_acceleration_ratio=profile["ratio"]["acceleration"], max_task_error=float(np.max(task_errors)),
        baselines=Baselines(constant_speed=constant_speed, cruise_duration=float(arc[-1] / constant_speed),
                            constant_speed_duration=constant_time, pseudoinverse_speed=pinv_speed,
                            pseudoinverse_duration=pinv_time, pseudoinverse_torque_ratio=pinv_ratio),
        path=path,
    )


def _unscaled_feasible_sets(scaled: Any, unit: float) -> Array:
    """toppra's feasible sets of ``x' = x / unit`` in ``x``; ``inf`` where the upper end is toppra's bound, not the limits'."""
    from toppra.constants import CVXPY_MAXX

    feasible = np.asarray(scaled, dtype=float) * unit
    with np.errstate(invalid="ignore"):
        feasible[:, 1] = np.where(np.asarray(scaled)[:, 1] >= CVXPY_MAXX * (1.0 - 1e-9), np.inf, feasible[:, 1])
    return feasible


def _refuse_solver_cap(grid: PathGrid, scaled_speed: Array, reference: float) -> None:
    """Refuse a profile that reached toppra's internal speed bound: the limits did not decide it there."""
    capped = scaled_speed**2 >= CAP_MARGIN * SOLVER_SQUARED_SPEED_CAP
    if np.any(capped):
        raise SolverRangeError(
            f"the path speed reaches toppra's internal bound ({np.sqrt(SOLVER_SQUARED_SPEED_CAP):g} x the reference "
            f"speed {reference:.6g} rad/s) {_where(grid, int(np.argmax(capped)))}: the limits do not bound the speed "
            "there within four orders of magnitude of the best constant speed; give limits that bound it everywhere "
            "(a velocity limit)")


def _duration(arc: Array, sd: Array) -> float:
    return float(np.sum(2.0 * np.diff(arc) / (sd[1:] + sd[:-1])))


def _profile(grid: PathGrid, sd: Array, linear: list[tuple[Array, Array, Array, Array, str]]) -> dict[str, Any]:
    """Times, accelerations, joint motion, torques and limit ratios at the samples of toppra's speeds ``sd``."""
    arc = grid.travelled
    x = sd**2
    step = np.diff(arc)
    # s_ddot from the squared speeds (toppra shaves x by up to 0.01 % per step against round-off; this keeps
    # x_{i+1} = x_i + 2 ds s_ddot_i exact, which is what the times assume).
    interval_acceleration = np.diff(x) / (2.0 * step)
    speed_sum = sd[1:] + sd[:-1]
    if np.any(speed_sum <= 0.0):
        where = int(np.argmax(speed_sum <= 0.0))
        raise InfeasibleMotionError(f"the motion would have to stop at arc {arc[where]:.6g} rad from the start: "
                                    "the limits allow no speed there")
    t = np.concatenate([[0.0], np.cumsum(2.0 * step / speed_sum)])
    after = np.append(interval_acceleration, interval_acceleration[-1])
    before = np.insert(interval_acceleration, 0, interval_acceleration[0])
    qd = grid.tangent * sd[:, None]
    qdd = grid.tangent * after[:, None] + grid.curvature * x[:, None]
    torque = grid.inertial_coefficient * after[:, None] + grid.sustaining_torque * x[:, None] + grid.gravity_torque
    n = grid.q.shape[1]
    active = {"torque": np.zeros((arc.size, n), dtype=bool), "acceleration": np.zeros((arc.size, n), dtype=bool)}
    ratio: dict[str, float | None] = {"torque": None, "acceleration": None}
    for a, b, c, limit, name in linear:
        both = np.stack([np.abs(a * acc[:, None] + b * x[:, None] + c) / limit for acc in (before, after)])
        ratio[name] = float(np.max(both))
        active[name] = np.max(both, axis=0) >= 1.0 - ACTIVE_TOLERANCE
    return {"t": t, "speed": sd, "acceleration": after, "qd": qd, "qdd": qdd, "torque": torque,
            "active": active, "ratio": ratio}


def _velocity_active(qd: Array, limit: Array | None) -> NDArray[np.bool_]:
    if limit is None:
        return np.zeros(qd.shape, dtype=bool)
    return np.abs(qd) / limit >= 1.0 - ACTIVE_TOLERANCE


def _where(grid: PathGrid, index: int) -> str:
    return f"at arc {grid.travelled[index]:.6g} rad from the start (q = {np.round(grid.q[index], 6).tolist()})"


def _refuse_gravity_overload(grid: PathGrid, torque_limit: Array) -> None:
    over = np.abs(grid.gravity_torque) > torque_limit
    if np.any(over):
        index, joint = (int(v) for v in np.argwhere(over)[0])
        raise InfeasibleMotionError(
            f"the torque limits cannot be met even at rest: holding still against gravity needs "
            f"|tau_{joint + 1}| = {abs(grid.gravity_torque[index, joint]):.6g} N m > {torque_limit[joint]:.6g} N m "
            f"{_where(grid, index)}")


def _refuse_infeasible(grid: PathGrid, feasible: Array, speeds: list[float]) -> None:
    bad = ~np.all(np.isfinite(feasible), axis=1)
    if np.any(bad):
        raise InfeasibleMotionError(f"no path speed meets the limits {_where(grid, int(np.argmax(bad)))}")
    for index, speed, name in ((0, speeds[0], "start"), (-1, speeds[1], "end")):
        largest = float(np.sqrt(max(feasible[index, 1], 0.0)))
        if speed > largest * (1.0 + 1e-9):
            raise InfeasibleMotionError(f"the {name} speed {speed:g} rad/s is above the largest feasible speed there, "
                                        f"{largest:.6g} rad/s")


def _uncontrollable(grid: PathGrid, controllable: Any, speeds: list[float]) -> InfeasibleMotionError:
    if controllable is not None:
        bad = ~np.all(np.isfinite(controllable), axis=1)
        if np.any(bad):
            index = int(np.flatnonzero(bad)[-1])
            return InfeasibleMotionError(
                f"the end speed {speeds[1]:g} rad/s cannot be reached under the limits: the arm cannot slow down "
                f"(or speed up) enough from {_where(grid, index)} on")
        low, high = float(controllable[0, 0]), float(controllable[0, 1])
        if speeds[0] ** 2 < low:
            return InfeasibleMotionError(
                f"the end speed {speeds[1]:g} rad/s cannot be reached from the start speed {speeds[0]:g} rad/s under the "
                f"limits: it needs at least {np.sqrt(low):.6g} rad/s at the start")
        if speeds[0] ** 2 > high:
            return InfeasibleMotionError(
                f"the start speed {speeds[0]:g} rad/s is too high to reach the end at {speeds[1]:g} rad/s under the "
                f"limits (at most {np.sqrt(high):.6g} rad/s)")
    return InfeasibleMotionError("toppra found no parameterization that meets the limits")

"""Time-optimal self-motion (selfmotion.fastest): every limit met, checked independently of the solver."""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.errors import InvalidInputError, RedundancyError, SingularConfigurationError
from selfmotion.fastest import InfeasibleMotionError, fastest_self_motion
from selfmotion.fastest.execute import execute_computed_torque
from selfmotion.io import dumps_json
from selfmotion.robots.base import wrap_angles
from selfmotion.curves.tracing import trace_all

PAPER_LIMITS = np.array([30.0, 20.0, 10.0])
READY = np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])
RELATIVE = 1e-6


@pytest.fixture(scope="module")
def paper():
    return sm.load("planar3")


@pytest.fixture(scope="module")
def curve(paper):
    return sm.trace(paper, target=[2.0, 0.0])


@pytest.fixture(scope="module")
def e_to_e(paper, curve):
    """The paper's x = 2.00 m curve from E1 to E2 (along +u) under 30/20/10 N m."""
    e1, e2 = curve.stable_points[:2]
    return fastest_self_motion(paper, curve, e1.arc_length, e2.arc_length, "+", torque_limit=PAPER_LIMITS,
                               grid_points=400)


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


@pytest.fixture(scope="module")
def panda_curve(panda):
    return sm.trace(panda, READY)


@pytest.fixture(scope="module")
def panda_half(panda, panda_curve):
    """Half a loop from the ready pose under the URDF's effort and velocity limits, with gravity."""
    return fastest_self_motion(panda, panda_curve, distance=panda_curve.length / 2, grid_points=400)


def closed_form_torque(arm, motion):
    """tau = H qdd + c + g (7) from the planar arm's closed-form dynamics, batched."""
    inertial = np.einsum("kij,kj->ki", arm.inertia(motion.q), motion.qdd)
    return inertial + arm.coriolis(motion.q, motion.qd) + arm.gravity(motion.q)


def rnea_torque(arm, motion):
    import pinocchio as pin

    data = arm.model.createData()
    return np.array([pin.rnea(arm.model, data, q, qd, qdd).copy() for q, qd, qdd in zip(motion.q, motion.qd, motion.qdd)])


# -- the torques and limits, recomputed ---------------------------------------


def test_paper_torques_recomputed_in_closed_form_meet_the_limits(paper, e_to_e):
    torque = closed_form_torque(paper, e_to_e)
    assert np.allclose(torque, e_to_e.torque, rtol=0.0, atol=RELATIVE * PAPER_LIMITS.max())
    assert np.all(np.abs(torque) <= PAPER_LIMITS * (1 + RELATIVE))
    assert e_to_e.max_torque_ratio <= 1 + RELATIVE
    # Time-optimal: some torque is at its limit almost everywhere (bang-bang).
    assert np.mean(e_to_e.torque_active.any(axis=1)) > 0.95


def test_paper_torques_with_gravity(paper, curve):
    arm = paper.with_gravity(9.81)
    limits = np.array([900.0, 400.0, 120.0])
    e1, e2 = curve.stable_points[:2]
    motion = fastest_self_motion(arm, curve, e1.arc_length, e2.arc_length, torque_limit=limits, grid_points=300)
    torque = closed_form_torque(arm, motion)
    assert np.allclose(torque, motion.torque, rtol=0.0, atol=RELATIVE * limits.max())
    assert np.all(np.abs(torque) <= limits * (1 + RELATIVE))
    # at rest at both ends the torque is the gravity torque
    assert np.allclose(motion.speed[[0, -1]], 0.0)
    assert np.max(np.abs(arm.gravity(motion.q[0]))) > 100.0


def test_panda_torques_by_pinocchio_rnea_meet_the_urdf_limits(panda, panda_half):
    torque = rnea_torque(panda, panda_half)
    effort, velocity = panda.limits.effort, panda.limits.velocity
    assert np.allclose(torque, panda_half.torque, rtol=0.0, atol=RELATIVE * effort.max())
    assert np.all(np.abs(torque) <= effort * (1 + RELATIVE))
    assert np.all(np.abs(panda_half.qd) <= velocity * (1 + RELATIVE))
    assert panda_half.max_velocity_ratio <= 1 + RELATIVE
    assert panda_half.max_velocity_ratio > 1 - 1e-3, "the velocity limits bind on the Panda"
    assert np.any(panda_half.velocity_active)


def test_the_path_derivatives_are_the_curve_tangent_and_curvature(paper, e_to_e):
    """qd = u s_dot and qdd = u s_ddot + kappa s_dot^2 with u = dq/ds, kappa = du/ds (finite differences)."""
    q, s = e_to_e.q, e_to_e.travelled
    slope = (q[2:] - q[:-2]) / (s[2:] - s[:-2])[:, None]
    interior = e_to_e.speed[1:-1] > 0.1
    tangent = e_to_e.qd[1:-1][interior] / e_to_e.speed[1:-1][interior, None]
    assert np.allclose(tangent, slope[interior], atol=1e-4)
    assert np.allclose(np.linalg.norm(e_to_e.path(s, 1), axis=1), 1.0, atol=1e-12)
    u = e_to_e.path(s, 1)
    bend = (u[2:] - u[:-2]) / (s[2:] - s[:-2])[:, None]
    assert np.allclose(e_to_e.path(s, 2)[1:-1], bend, atol=1e-3)
    assert np.allclose(np.diff(s), s[-1] / (s.size - 1), rtol=1e-3)


def test_the_tip_stays_still_along_the_path(paper, e_to_e, panda_half):
    assert e_to_e.max_task_error < 1e-6
    assert panda_half.max_task_error < 1e-6
    between = e_to_e.path(np.linspace(0.0, e_to_e.distance, 2345))
    errors = [np.linalg.norm(paper.task_error(q, e_to_e.target)) for q in between]
    assert max(errors) < 1e-6


def test_acceleration_and_velocity_limits(paper, curve):
    e1, e2 = curve.stable_points[:2]
    accel, vel = np.array([3.0, 2.0, 3.0]), np.array([2.0, 2.5, 3.0])
    motion = fastest_self_motion(paper, curve, e1.arc_length, e2.arc_length, torque_limit=PAPER_LIMITS,
                                 velocity_limit=vel, acceleration_limit=accel, grid_points=300)
    assert np.all(np.abs(motion.qd) <= vel * (1 + RELATIVE))
    # the acceleration at a sample on both sides (the path acceleration jumps there)
    before = np.insert(motion.acceleration[:-1], 0, motion.acceleration[0])
    for path_acceleration in (motion.acceleration, before):
        qdd = motion.qd / np.maximum(motion.speed, 1e-300)[:, None] * 0.0 + motion.path(motion.travelled, 1) * path_acceleration[:, None] \
            + motion.path(motion.travelled, 2) * motion.speed[:, None] ** 2
        assert np.all(np.abs(qdd) <= accel * (1 + RELATIVE))
    assert motion.max_acceleration_ratio <= 1 + RELATIVE
    assert np.any(motion.acceleration_active)
    slower = fastest_self_motion(paper, curve, e1.arc_length, e2.arc_length, torque_limit=PAPER_LIMITS, grid_points=300)
    assert motion.duration > slower.duration


# -- the execution ----------------------------------------------------------------


@pytest.mark.parametrize("which", ["paper", "panda"])
def test_executing_the_profile_keeps_the_tip_still_and_arrives_on_time(which, paper, curve, panda, panda_curve):
    if which == "paper":
        arm = paper
        e1, e2 = curve.stable_points[:2]
        motion = fastest_self_motion(paper, curve, e1.arc_length, e2.arc_length, torque_limit=PAPER_LIMITS,
                                     grid_points=150)
    else:
        arm = panda
        motion = fastest_self_motion(panda, panda_curve, distance=panda_curve.length / 2, grid_points=150)
    run = execute_computed_torque(arm, motion)
    assert run.max_task_error < 1e-5
    assert run.arrival_error < 1e-3
    assert run.arrival_time == pytest.approx(motion.duration, rel=1e-12)
    assert np.allclose(run.torque, motion.torque, rtol=0.0, atol=1e-6 * np.max(np.abs(motion.torque)))
    # the end of the motion is the end of the requested stretch of curve, at rest
    assert np.linalg.norm(run.qd[-1]) < 1e-3


# -- the laws -----------------------------------------------------------------------


@pytest.mark.parametrize("scale", [0.25, 3.0])
def test_time_scales_like_one_over_sqrt_of_the_torque_scale(paper, curve, e_to_e, scale):
    e1, e2 = curve.stable_points[:2]
    scaled = fastest_self_motion(paper, curve, e1.arc_length, e2.arc_length, torque_limit=scale * PAPER_LIMITS,
                                 grid_points=400)
    assert scaled.duration == pytest.approx(e_to_e.duration / np.sqrt(scale), rel=1e-6)
    assert np.allclose(scaled.speed, np.sqrt(scale) * e_to_e.speed, rtol=0.0, atol=1e-6 * e_to_e.speed.max() * np.sqrt(scale))


@pytest.mark.parametrize("stretch", ["E1-E3", "loop"])
def test_the_optimal_profile_touches_the_maximum_velocity_curve(paper, curve, stretch):
    e1, e3 = curve.stable_points[0], curve.stable_points[2]
    options = {"loop": True} if stretch == "loop" else {"end": e3.arc_length}
    motion = fastest_self_motion(paper, curve, e1.arc_length, torque_limit=PAPER_LIMITS, grid_points=400, **options)
    gap = 1.0 - motion.speed[1:-1] / motion.max_speed_curve[1:-1]
    assert np.all(gap >= -1e-9), "never above the maximum-velocity curve"
    assert np.min(gap) < 1e-6, "touches it somewhere inside"


def test_constant_speed_is_the_papers_kinetic_limit_along_the_path(paper, curve, e_to_e):
    limited = paper.with_limits(effort=PAPER_LIMITS)
    along = sm.kinetics_batch(limited, e_to_e.q).max_speed.overall
    assert e_to_e.constant_speed == pytest.approx(float(np.min(along)), rel=1e-9)
    assert e_to_e.cruise_duration == pytest.approx(e_to_e.distance / e_to_e.constant_speed)
    assert e_to_e.duration < e_to_e.constant_speed_duration
    assert e_to_e.cruise_duration < e_to_e.constant_speed_duration
    # the constant-speed motion with ramps never exceeds the constant speed
    assert e_to_e.pseudoinverse_duration is None and e_to_e.velocity_limit is None


def test_velocity_only_times_on_the_panda(panda, panda_half):
    u = panda_half.path(panda_half.travelled, 1)
    with np.errstate(divide="ignore"):
        cap = np.min(panda.limits.velocity / np.abs(u), axis=1)
    assert panda_half.pseudoinverse_speed == pytest.approx(float(np.min(cap)), rel=1e-12)
    assert panda_half.pseudoinverse_duration == pytest.approx(panda_half.distance / panda_half.pseudoinverse_speed)
    # no motion under the velocity limits is faster than the pointwise velocity cap allows
    lower_bound = float(np.sum(np.diff(panda_half.travelled) / np.minimum(cap[1:], cap[:-1])))
    assert panda_half.duration > lower_bound
    assert panda_half.duration <= panda_half.constant_speed_duration


def test_start_and_end_speeds(paper, curve, e_to_e):
    e1, e2 = curve.stable_points[:2]
    moving = fastest_self_motion(paper, curve, e1.arc_length, e2.arc_length, torque_limit=PAPER_LIMITS,
                                 start_speed=1.0, end_speed=0.5, grid_points=400)
    assert moving.speed[0] == pytest.approx(1.0, rel=1e-9)
    assert moving.speed[-1] == pytest.approx(0.5, rel=1e-6)
    assert moving.duration < e_to_e.duration


# -- where to go ---------------------------------------------------------------------


def test_end_by_configuration_direction_and_shorter(paper, curve, e_to_e):
    e1, e2 = curve.stable_points[:2]
    by_q = fastest_self_motion(paper, e1.q, end=e2.q, torque_limit=PAPER_LIMITS, grid_points=400)
    assert by_q.distance == pytest.approx(e_to_e.distance, abs=1e-5)
    assert by_q.duration == pytest.approx(e_to_e.duration, rel=1e-4)
    shorter = fastest_self_motion(paper, curve, e1.q, e2.q, "shorter", torque_limit=PAPER_LIMITS, grid_points=100)
    back = fastest_self_motion(paper, curve, e1.q, e2.q, "-", torque_limit=PAPER_LIMITS, grid_points=100)
    assert shorter.direction == "+" and back.direction == "-"
    assert shorter.distance + back.distance == pytest.approx(curve.length, abs=1e-6)
    assert np.linalg.norm(wrap_angles(back.q[-1] - e2.q, paper.revolute)) < 1e-5
    wrapped = fastest_self_motion(paper, curve, e1.q, np.mod(e2.q, 2 * np.pi), torque_limit=PAPER_LIMITS, grid_points=100)
    assert wrapped.distance == pytest.approx(shorter.distance, abs=1e-6)


def test_loop_and_distance(paper, curve):
    loop = fastest_self_motion(paper, curve, loop=True, torque_limit=PAPER_LIMITS, grid_points=500)
    assert loop.distance == pytest.approx(curve.length, rel=1e-7)
    assert np.linalg.norm(wrap_angles(loop.q[-1] - loop.q[0], paper.revolute)) < 1e-9
    part = fastest_self_motion(paper, curve, distance=1.0, direction="-", torque_limit=PAPER_LIMITS, grid_points=100)
    assert part.distance == pytest.approx(1.0, rel=1e-6)
    assert part.end_arc_length == pytest.approx(curve.length - 1.0, abs=1e-6)


def test_json_summary(e_to_e):
    summary = e_to_e.summary()
    for key in ("time", "constant_speed_time", "max_torque_ratio", "max_velocity_ratio", "max_task_error",
                "active_constraints"):
        assert key in summary
    assert set(summary["profile"]) >= {"t", "arc", "speed", "torque"}
    assert summary["profile"]["t"][-1] == summary["time"]
    assert '"time"' in dumps_json(summary)
    header, table = e_to_e.table()
    assert table.shape == (e_to_e.samples, len(header))
    intervals = summary["active_constraints"]
    assert {item["limit"] for item in intervals} == {"torque"}


# -- bad input -----------------------------------------------------------------------


def test_redundancy_two_is_refused():
    arm = sm.load("planar4")
    with pytest.raises(RedundancyError, match="r = 2"):
        fastest_self_motion(arm, [0.3, 0.4, 0.5, 0.6], distance=1.0, torque_limit=10.0)


def test_start_and_end_must_be_on_one_curve(paper, curve):
    with pytest.raises(InvalidInputError, match="not on one self-motion curve"):
        fastest_self_motion(paper, curve, end=[0.1, 0.2, 0.3], torque_limit=PAPER_LIMITS)
    first, second = trace_all(paper, [0.5, 0.0])
    with pytest.raises(InvalidInputError, match="another curve"):
        fastest_self_motion(paper, first, end=second.q[5], torque_limit=PAPER_LIMITS)


@pytest.mark.parametrize("limits, message", [
    ({"torque_limit": [30.0, 20.0]}, "needs 1 value or 3"),
    ({"torque_limit": [30.0, 0.0, 10.0]}, "positive"),
    ({"velocity_limit": -1.0}, "positive"),
    ({"acceleration_limit": [1.0, 2.0, 3.0, 4.0]}, "needs 1 value or 3"),
    ({}, "no torque or velocity limits"),
])
def test_bad_limits(paper, curve, limits, message):
    with pytest.raises(InvalidInputError, match=message):
        fastest_self_motion(paper, curve, distance=1.0, **limits)


def test_bad_directions_and_ends(paper, curve):
    with pytest.raises(InvalidInputError, match="exactly one"):
        fastest_self_motion(paper, curve, torque_limit=PAPER_LIMITS)
    with pytest.raises(InvalidInputError, match="direction"):
        fastest_self_motion(paper, curve, distance=1.0, direction="up", torque_limit=PAPER_LIMITS)
    with pytest.raises(InvalidInputError, match="shorter"):
        fastest_self_motion(paper, curve, distance=1.0, direction="shorter", torque_limit=PAPER_LIMITS)
    with pytest.raises(InvalidInputError, match="the end is the start"):
        fastest_self_motion(paper, curve, end=curve.q[0], torque_limit=PAPER_LIMITS)
    with pytest.raises(InvalidInputError, match="start_speed"):
        fastest_self_motion(paper, curve, distance=1.0, start_speed=-1.0, torque_limit=PAPER_LIMITS)


def test_path_through_a_singular_configuration_is_refused(paper):
    singular = next(c for c in trace_all(paper, [1.0, 0.0]) if c.singular_points)
    with pytest.raises(SingularConfigurationError, match="singular configuration"):
        fastest_self_motion(paper, singular, loop=True, torque_limit=PAPER_LIMITS)


def test_gravity_too_strong_to_hold_still_is_reported_with_where(paper, curve):
    arm = paper.with_gravity(9.81)
    with pytest.raises(InfeasibleMotionError, match=r"even at rest.*\|tau_1\|.*at arc"):
        fastest_self_motion(arm, curve, distance=1.0, torque_limit=PAPER_LIMITS)


def test_a_start_speed_above_the_maximum_velocity_curve(paper, curve):
    with pytest.raises(InfeasibleMotionError, match="start speed"):
        fastest_self_motion(paper, curve, distance=1.0, start_speed=50.0, torque_limit=PAPER_LIMITS)


def test_an_end_speed_that_cannot_be_reached(paper, curve):
    with pytest.raises(InfeasibleMotionError, match="end speed"):
        fastest_self_motion(paper, curve, distance=0.05, end_speed=2.0, torque_limit=PAPER_LIMITS, grid_points=50)


# -- invariants (hypothesis) ---------------------------------------------------------

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_limits = st.tuples(*[st.floats(5.0, 60.0) for _ in range(3)])


@pytest.mark.slow
@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(start=st.floats(0.0, 14.0), distance=st.floats(0.5, 6.0), limits=_limits, scale=st.floats(0.2, 5.0))
def test_reversal_and_scaling_invariants(paper, curve, start, distance, limits, scale):
    """Rest to rest, the reversed motion needs the same torques (c is quadratic in qd): the way back takes as long;
    without gravity, limits times k give times over sqrt(k)."""
    limits = np.array(limits)
    there = fastest_self_motion(paper, curve, start, distance=distance, direction="+", torque_limit=limits,
                                grid_points=200)
    back = fastest_self_motion(paper, curve, there.end_arc_length, distance=there.distance, direction="-",
                               torque_limit=limits, grid_points=200)
    assert back.duration == pytest.approx(there.duration, rel=1e-5)  # the same grid points, in reverse order
    assert np.linalg.norm(wrap_angles(back.q[-1] - there.q[0], paper.revolute)) < 1e-6
    faster = fastest_self_motion(paper, curve, start, distance=distance, direction="+", torque_limit=scale * limits,
                                 grid_points=200)
    # toppra's absolute round-off guard (1e-8 on s_dot^2) is not scale-free: 1e-5 for slow, short stretches
    assert faster.duration == pytest.approx(there.duration / np.sqrt(scale), rel=1e-5)
    assert there.max_torque_ratio <= 1 + RELATIVE and faster.max_torque_ratio <= 1 + RELATIVE


def test_an_open_curve_is_travelled_only_where_it_was_traced(paper, curve):
    stub = sm.trace(paper, curve.q[0], max_length=3.0)
    assert not stub.closed
    ahead = fastest_self_motion(paper, stub, distance=2.0, torque_limit=PAPER_LIMITS, grid_points=100)
    whole = fastest_self_motion(paper, curve, distance=2.0, torque_limit=PAPER_LIMITS, grid_points=100)
    assert ahead.duration == pytest.approx(whole.duration, rel=1e-5)
    back = fastest_self_motion(paper, stub, 2.5, 0.5, "-", torque_limit=PAPER_LIMITS, grid_points=100)
    assert back.distance == pytest.approx(2.0, abs=1e-6) and back.direction == "-"
    with pytest.raises(InvalidInputError, match="open"):
        fastest_self_motion(paper, stub, distance=1.0, direction="-", torque_limit=PAPER_LIMITS)
    with pytest.raises(InvalidInputError, match="cannot be reached in direction"):
        fastest_self_motion(paper, stub, 2.5, 0.5, "+", torque_limit=PAPER_LIMITS)
    with pytest.raises(InvalidInputError, match="not closed"):
        fastest_self_motion(paper, stub, loop=True, torque_limit=PAPER_LIMITS)
    with pytest.raises(InvalidInputError, match="outside the traced curve"):
        fastest_self_motion(paper, stub, 5.0, distance=0.1, torque_limit=PAPER_LIMITS)


# -- at the edges: long travels, huge limits (issue 18, item 4) ---------------------------------

from selfmotion.errors import WorkEstimateError  # noqa: E402
from selfmotion.fastest import solve as fastest_solve  # noqa: E402
from selfmotion.fastest.sizing import GRID_STEP, MAX_GRID_STEP  # noqa: E402


@pytest.mark.slow
def test_many_laps_get_a_grid_sized_to_the_distance(paper, curve):
    """Rest to rest over whole laps of a closed curve, every lap after the ramps takes the same time:
    T(4) - T(3) = T(3) - T(2). A fixed grid (coarser for longer travels) breaks this by its own error."""
    times = {}
    for laps in (2, 3, 4):
        motion = fastest_self_motion(paper, curve, distance=laps * curve.length, torque_limit=PAPER_LIMITS)
        assert motion.distance == pytest.approx(laps * curve.length, rel=1e-8)
        assert np.max(np.diff(motion.travelled)) <= GRID_STEP * (1 + 1e-6)
        times[laps] = motion.duration
    assert times[4] - times[3] == pytest.approx(times[3] - times[2], rel=1e-5)


def test_a_grid_too_coarse_or_too_large_is_refused(paper, curve):
    with pytest.raises(InvalidInputError, match=rf"grid_points 1000 over 14000 rad .* coarser than {MAX_GRID_STEP}"):
        fastest_self_motion(paper, curve, distance=14000.0, torque_limit=PAPER_LIMITS, grid_points=1000)
    with pytest.raises(WorkEstimateError, match=r"987.7 laps.*700000 grid intervals.*allow_long=True"):
        fastest_self_motion(paper, curve, distance=14000.0, torque_limit=PAPER_LIMITS)


def test_huge_velocity_limits_scale_the_time_exactly(paper, curve):
    """Velocity limits only: times scale as 1 / k, bounded by the pointwise cap and the pseudoinverse."""
    unit = fastest_self_motion(paper, curve, distance=5.0, velocity_limit=1.0, grid_points=200)
    huge = fastest_self_motion(paper, curve, distance=5.0, velocity_limit=1e9, grid_points=200)
    assert huge.duration == pytest.approx(unit.duration / 1e9, rel=1e-9)
    u = huge.path(huge.travelled, 1)
    cap = np.min(1e9 / np.abs(u), axis=1)  # the largest speed each grid point allows
    assert np.allclose(huge.max_speed_curve, cap, rtol=1e-9, atol=0.0)
    assert float(np.sum(np.diff(huge.travelled) / np.maximum(cap[1:], cap[:-1]))) < huge.duration <= huge.pseudoinverse_duration
    assert huge.max_velocity_ratio == pytest.approx(1.0, abs=1e-6)


def test_huge_torque_limits_follow_the_scaling_law(paper, curve, e_to_e):
    e1, e2 = curve.stable_points[:2]
    huge = fastest_self_motion(paper, curve, e1.arc_length, e2.arc_length, torque_limit=1e12 * PAPER_LIMITS,
                               grid_points=400)
    assert huge.duration == pytest.approx(e_to_e.duration / 1e6, rel=1e-6)
    assert huge.constant_speed_duration == pytest.approx(e_to_e.constant_speed_duration / 1e6, rel=1e-6)


def test_toppra_caps_the_squared_speed_where_the_module_says():
    """The solver bound the module guards against, measured on toppra itself (an unscaled problem)."""
    import toppra.algorithm
    from toppra.interpolator import SplineInterpolator

    from selfmotion.fastest.constraints import SquaredSpeedBound

    grid = np.linspace(0.0, 1.0, 21)
    path = SplineInterpolator(grid, np.stack([grid, grid], axis=1))
    bound = SquaredSpeedBound(grid, np.full(grid.size, 1e18), 2)
    sd = toppra.algorithm.TOPPRA([bound], path, gridpoints=grid, solver_wrapper="seidel").compute_parameterization(0, 0)[1]
    assert np.max(sd) ** 2 == pytest.approx(fastest_solve.SOLVER_SQUARED_SPEED_CAP, rel=1e-6)


def test_a_profile_at_the_solver_bound_is_refused(paper, curve, monkeypatch):
    monkeypatch.setattr(fastest_solve, "SOLVER_SQUARED_SPEED_CAP", 1.0)
    with pytest.raises(fastest_solve.SolverRangeError, match="internal bound"):
        fastest_self_motion(paper, curve, distance=1.0, torque_limit=PAPER_LIMITS, grid_points=50)


def test_the_baselines_are_a_sub_record_and_the_json_keeps_its_flat_keys(e_to_e):
    from dataclasses import fields

    from selfmotion.fastest import Baselines, FastestSelfMotion

    assert type(e_to_e.baselines) is Baselines
    assert len(fields(FastestSelfMotion)) == 31  # 36 before, six baselines in one record
    summary = e_to_e.summary(profile=False)
    for name in ("constant_speed", "cruise_duration", "constant_speed_duration", "pseudoinverse_speed", "pseudoinverse_duration",
                 "pseudoinverse_torque_ratio"):
        assert getattr(e_to_e, name) == getattr(e_to_e.baselines, name)
        assert summary[name] == summary["baselines"][name] == getattr(e_to_e.baselines, name)
    assert e_to_e.baselines.cruise_duration == pytest.approx(e_to_e.distance / e_to_e.baselines.constant_speed)


def test_renamed_fields_read_the_new_ones_with_a_warning_and_the_json_keeps_both_keys(e_to_e):
    # docs/conventions.md: a point of the curve is an arc_length, a distance from the start is travelled,
    # a total time is a duration; the old names still work (DeprecationWarning), the JSON has both keys.
    renamed = {"start_arc": "start_arc_length", "end_arc": "end_arc_length", "time": "duration", "arc": "travelled",
               "cruise_time": "cruise_duration", "constant_speed_time": "constant_speed_duration",
               "pseudoinverse_time": "pseudoinverse_duration"}
    summary = e_to_e.summary()
    for old, new in renamed.items():
        with pytest.warns(DeprecationWarning, match=f"FastestSelfMotion.{old} is deprecated: use .{new}"):
            assert np.array_equal(getattr(e_to_e, old), getattr(e_to_e, new))
        if new != "travelled":
            assert summary[old] == summary[new] == getattr(e_to_e, new)
    assert e_to_e.duration == pytest.approx(float(np.sum(2.0 * np.diff(e_to_e.travelled)
                                                         / (e_to_e.speed[1:] + e_to_e.speed[:-1]))), rel=1e-9)
    assert e_to_e.travelled[0] == 0.0 and e_to_e.travelled[-1] == pytest.approx(e_to_e.distance, rel=1e-12)
    assert np.array_equal(summary["profile"]["arc"], summary["profile"]["travelled"])
    assert summary["active_constraints"] and all(item["arc"] == item["travelled"] for item in summary["active_constraints"])
    with pytest.warns(DeprecationWarning, match="Baselines.cruise_time is deprecated"):
        assert e_to_e.baselines.cruise_time == e_to_e.baselines.cruise_duration
    baselines = e_to_e.baselines.summary()
    assert baselines["pseudoinverse_time"] is baselines["pseudoinverse_duration"] is None


def test_the_path_grid_names_the_travelled_distance_and_the_curves_arc_length(paper, curve):
    from selfmotion.fastest.path import CurveSpline, build_grid

    spline = CurveSpline(curve)
    grid = build_grid(paper, curve, spline, 0.5, -1.0, 1.0, 20, None, None)
    assert grid.arc_length == pytest.approx(0.5 - np.linspace(0.0, 1.0, 21), abs=1e-15)
    assert grid.travelled[0] == 0.0 and grid.travelled[-1] == pytest.approx(1.0, rel=1e-6)
    with pytest.warns(DeprecationWarning, match="PathGrid.sigma is deprecated: use .arc_length"):
        assert grid.sigma is grid.arc_length
    with pytest.warns(DeprecationWarning, match="PathGrid.arc is deprecated: use .travelled"):
        assert grid.arc is grid.travelled


def test_tracing_options_reach_the_curve_traced_from_a_configuration(paper, curve):
    options = sm.TraceOptions(max_step=0.02, max_turn=0.02)
    q = curve.q[5]
    motion = fastest_self_motion(paper, q, distance=1.0, torque_limit=PAPER_LIMITS, grid_points=100, options=options)
    same = fastest_self_motion(paper, sm.trace(paper, q, options=options), distance=1.0, torque_limit=PAPER_LIMITS,
                               grid_points=100)
    assert motion.duration == same.duration and np.array_equal(motion.q, same.q)
    coarse = fastest_self_motion(paper, q, distance=1.0, torque_limit=PAPER_LIMITS, grid_points=100)
    assert not np.array_equal(coarse.q, motion.q)  # the default tracer samples another spline
    with pytest.raises(InvalidInputError, match="this curve is already traced"):
        fastest_self_motion(paper, curve, distance=1.0, torque_limit=PAPER_LIMITS, options=options)

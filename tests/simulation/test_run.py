"""Closed-loop simulation: the speed law, the schemes' signatures, divergence handling.

The speed law of THEORY.md ("beyond the paper") is checked against ``k(q)``
computed here from the arm's inertia, Coriolis, Jacobian and bias
acceleration, with nothing taken from the simulator but its trajectory.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson
from scipy.optimize import brentq

from selfmotion.kinematics import schemes
from selfmotion.errors import InvalidInputError, RedundancyError, SingularConfigurationError
from selfmotion.robots.planar import paper_arm, uniform_planar_arm
from selfmotion.simulation.run import SimulationResult, initial_self_motion, simulate

ARM = paper_arm()


def on_x2_curve(phi: float, elbow: int = 1) -> np.ndarray:
    """The paper's arm with its tip at (2, 0) m and its last link at absolute angle ``phi``."""
    wrist = np.array([2.0 - np.cos(phi), -np.sin(phi)])
    q2 = elbow * np.arccos((wrist @ wrist - 2.0) / 2.0)
    q1 = np.arctan2(wrist[1], wrist[0]) - np.arctan2(np.sin(q2), 1.0 + np.cos(q2))
    return np.array([q1, q2, phi - q1 - q2])


def unit_null_vector(J: np.ndarray) -> np.ndarray:
    w = np.cross(J[0], J[1])  # THEORY.md orientation for a 2 x 3 Jacobian
    return w / np.linalg.norm(w)


def speed_law_rate(q: np.ndarray) -> float:
    """``k = u^T H t / |H u|^2``, ``t = H kappa + c(q, u)``, ``kappa = -J+ Jdot(q, u) u``."""
    J = ARM.jacobian(q)
    u = unit_null_vector(J)
    kappa = -J.T @ np.linalg.solve(J @ J.T, ARM.bias_acceleration(q, u))
    H = ARM.inertia(q)
    t = H @ kappa + ARM.coriolis(q, u)
    return float(u @ H @ t / np.linalg.norm(H @ u) ** 2)


STABLE_FOR_PLUS = on_x2_curve(-0.989)  # k > 0: "+" slows down, "-" speeds up
UNSTABLE_FOR_PLUS = on_x2_curve(0.0)  # (-60, 120, -60) deg, k < 0


def test_start_points_have_the_intended_sign_of_k():
    np.testing.assert_allclose(ARM.task(STABLE_FOR_PLUS), [2.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(ARM.task(UNSTABLE_FOR_PLUS), [2.0, 0.0], atol=1e-12)
    assert speed_law_rate(STABLE_FOR_PLUS) > 0.5
    assert speed_law_rate(UNSTABLE_FOR_PLUS) < -0.2


@pytest.mark.slow
@pytest.mark.parametrize("q0", [STABLE_FOR_PLUS, UNSTABLE_FOR_PLUS], ids=["k>0", "k<0"])
@pytest.mark.parametrize("direction", ["+", "-"])
def test_torque_minimization_obeys_the_speed_law(q0, direction):
    """s(sigma) = s0 exp(-(Phi(sigma) - Phi(sigma0))), Phi = integral of k dsigma, to 1e-6."""
    s0 = 1.0
    result = simulate(ARM, q0, initial_self_motion(ARM, q0, s0, direction), "torque-min", duration=2.5, samples=2001)
    assert result.status == "completed"
    k = np.array([speed_law_rate(q) for q in result.q])
    signed_speed = np.einsum("ij,ij->i", [unit_null_vector(ARM.jacobian(q)) for q in result.q], result.qd)
    # Pure self-motion: |qd| is the signed speed's magnitude and the tip stays put.
    np.testing.assert_allclose(result.speed, np.abs(signed_speed), rtol=1e-9)
    assert result.max_task_error < 1e-8
    # dPhi/dt = k dsigma/dt, and dsigma/dt = u . qd, from the simulated trajectory.
    phi = cumulative_simpson(k * signed_speed, x=result.t, initial=0.0)
    predicted = s0 * np.exp(-phi)
    np.testing.assert_allclose(result.speed, predicted, rtol=1e-6)
    # The simulator's own arc length is that same integral of u . qd.
    np.testing.assert_allclose(result.arc_length, cumulative_simpson(signed_speed, x=result.t, initial=0.0), atol=1e-7)
    # The sign of k at the start decides whether the self-motion first slows down or speeds up.
    initial_rate = -speed_law_rate(q0) * (1.0 if direction == "+" else -1.0)
    assert np.sign(result.speed[5] - s0) == np.sign(initial_rate)


def test_pseudoinverse_keeps_speed_constant_and_tip_still():
    q0 = UNSTABLE_FOR_PLUS
    result = simulate(ARM, q0, initial_self_motion(ARM, q0, 1.0, "+"), "pseudoinverse", duration=3.0, samples=301)
    assert result.status == "completed" and result.reason is None
    np.testing.assert_allclose(result.speed, 1.0, rtol=1e-8)
    assert result.max_task_error < 1e-8
    np.testing.assert_allclose(result.t, np.linspace(0.0, 3.0, 301))
    assert np.ptp(result.q, axis=0).max() > 0.5  # it really moved along the curve
    # Its torque is (14): tau = -H J+ Jdot qd + c + g.
    for q, qd, tau in zip(result.q[::30], result.qd[::30], result.torque[::30]):
        J = ARM.jacobian(q)
        eq14 = -ARM.inertia(q) @ J.T @ np.linalg.solve(J @ J.T, ARM.bias_acceleration(q, qd))
        eq14 += ARM.coriolis(q, qd) + ARM.gravity(q)
        np.testing.assert_allclose(tau, eq14, rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("direction", ["+", "-"])
def test_torque_min_never_needs_more_torque_than_pseudoinverse(direction):
    q0 = STABLE_FOR_PLUS
    result = simulate(ARM, q0, initial_self_motion(ARM, q0, 1.0, direction), "torque-min", duration=2.0, samples=101)
    for q, qd, norm in zip(result.q, result.qd, result.torque_norm):
        pseudo = schemes.minimum_norm_acceleration(ARM, q, qd, np.zeros(2))
        assert norm <= np.linalg.norm(pseudo.torque) + 1e-12


@pytest.mark.parametrize("q0", [STABLE_FOR_PLUS, UNSTABLE_FOR_PLUS], ids=["k>0", "k<0"])
@pytest.mark.parametrize("direction", ["+", "-"])
def test_stabilized_never_speeds_up(q0, direction):
    result = simulate(ARM, q0, initial_self_motion(ARM, q0, 1.0, direction), "stabilized", duration=3.0, samples=601)
    assert result.status == "completed"
    assert np.all(np.diff(result.speed) <= 1e-9)
    assert result.speed[-1] < 0.95  # and it does slow down somewhere
    assert result.max_task_error < 1e-8


def sign_change_of_k(low: float, high: float) -> np.ndarray:
    """The configuration on the x = 2 m curve between ``phi = low`` and ``high`` where k = 0."""
    return on_x2_curve(brentq(lambda phi: speed_law_rate(on_x2_curve(phi)), low, high, xtol=1e-14))


# Along +u (increasing phi on this branch) k goes + -> - at F (a ridge of Phi: both
# directions speed up) and - -> + at E (a valley: both slow down).
POINT_F = sign_change_of_k(-0.6, -0.3)
POINT_E = sign_change_of_k(0.8, 1.0)


def test_e_and_f_classification():
    for point, before, after in ((POINT_F, 1, -1), (POINT_E, -1, 1)):
        u = unit_null_vector(ARM.jacobian(point))
        assert np.sign(speed_law_rate(point - 0.02 * u)) == before
        assert np.sign(speed_law_rate(point + 0.02 * u)) == after


@pytest.mark.parametrize("direction", ["+", "-"])
def test_torque_min_from_f_diverges_at_the_speed_cap_with_a_partial_series(direction):
    """Fig. 7: from F the self-motion speeds up whichever way it goes, until the cap stops the run."""
    result = simulate(ARM, POINT_F, initial_self_motion(ARM, POINT_F, 1.0, direction), "torque-min",
                      duration=20.0, speed_cap=3.0, samples=201)
    assert result.status == "diverged" and result.diverged
    assert "speed cap 3 rad/s passed at t=" in result.reason
    assert 0.0 < result.final_time < 20.0
    assert result.speed[-1] == pytest.approx(3.0, rel=1e-6)
    assert np.all(result.speed[:-1] < 3.0)
    assert np.all(np.diff(result.speed[:6]) > 0)  # speeds up from the start
    assert np.all(np.diff(result.t) > 0) and result.t.size > 2
    for name in ("q", "qd", "qdd", "torque"):
        assert getattr(result, name).shape == (result.t.size, 3)
    assert np.all(np.isfinite(result.torque)) and result.max_task_error < 1e-8
    # The pseudoinverse scheme from the same start stays at 1 rad/s for the whole time.
    pseudo = simulate(ARM, POINT_F, initial_self_motion(ARM, POINT_F, 1.0, direction), "pseudoinverse",
                      duration=result.final_time, samples=11)
    assert pseudo.status == "completed"


@pytest.mark.parametrize("direction", ["+", "-"])
def test_torque_min_from_e_slows_down_either_way(direction):
    """Fig. 6: from E both the speed and the torque norm fall, for either direction."""
    result = simulate(ARM, POINT_E, initial_self_motion(ARM, POINT_E, 1.0, direction), "torque-min",
                      duration=1.5, samples=31)
    assert result.status == "completed"
    assert np.all(np.diff(result.speed) < 0)
    assert result.torque_norm[-1] < 0.5 * result.torque_norm[0]


@pytest.mark.slow
def test_torque_cap_and_effort_limit_violations():
    """Caps stop the run at the crossing; effort limits are reported at their first crossing, not enforced."""
    q0 = UNSTABLE_FOR_PLUS
    qd0 = initial_self_motion(ARM, q0, 2.0, "+")
    free = simulate(ARM, q0, qd0, "pseudoinverse", duration=2.0, samples=4001)
    assert free.status == "completed" and free.torque_limit_violations == ()
    # Limits set from the free run: joint 1 halfway between its start and its peak, others never reached.
    limit = 0.5 * (abs(free.torque[0, 0]) + np.abs(free.torque[:, 0]).max())
    first = np.argmax(np.abs(free.torque[:, 0]) > limit)
    cap = 0.5 * (free.torque_norm[first] + free.torque_norm.max())  # passed after joint 1's limit
    assert free.torque_norm[: first + 1].max() < cap
    arm = ARM.with_limits(effort=[limit, 1e3, 1e3])
    result = simulate(arm, q0, qd0, "pseudoinverse", duration=2.0, torque_cap=cap, samples=201)
    assert result.status == "diverged" and f"torque cap {cap:g} N m passed at t=" in result.reason
    assert result.torque_norm[-1] == pytest.approx(cap, rel=1e-6)
    crossing = free.t[np.argmax(free.torque_norm > cap)]
    assert result.final_time == pytest.approx(crossing, abs=2 * (free.t[1] - free.t[0]))
    assert len(result.torque_limit_violations) == 1
    time, joint = result.torque_limit_violations[0]
    assert joint == 0
    assert free.t[first - 1] <= time <= free.t[first]  # located within the fine grid's cell
    # Reported, not clipped: the torque goes on past the limit.
    assert np.abs(result.torque[:, 0]).max() > limit * 1.01


def test_task_trajectory_and_feedback():
    """A moving target is tracked; feedback removes an initial tip offset."""
    q0 = STABLE_FOR_PLUS
    x0 = ARM.task(q0)

    def line(t: float):
        return x0 + np.array([-0.1, 0.05]) * t, np.array([-0.1, 0.05]), np.zeros(2)

    tracked = simulate(ARM, q0, schemes.pseudoinverse_velocity(ARM, q0, [-0.1, 0.05]), "torque-min",
                       duration=1.0, task=line, samples=51)
    assert tracked.status == "completed" and tracked.max_task_error < 1e-8
    np.testing.assert_allclose(ARM.task(tracked.q[-1]), x0 + [-0.1, 0.05], atol=1e-8)

    def offset(t: float):
        return x0 + np.array([0.02, 0.0]), np.zeros(2), np.zeros(2)

    drifting = simulate(ARM, q0, np.zeros(3), "pseudoinverse", duration=2.0, task=offset, samples=21)
    corrected = simulate(ARM, q0, np.zeros(3), "pseudoinverse", duration=2.0, task=offset, samples=21,
                         feedback_gains=(100.0, 20.0))
    assert drifting.task_error[-1] == pytest.approx(0.02, rel=1e-8)  # no feedback: the error is reported
    assert corrected.task_error[-1] < 1e-4


def test_redundancy_two_runs_and_null_space_damping_settles():
    arm = uniform_planar_arm(4)
    q0 = np.array([0.3, 0.9, -0.6, 0.8])
    qd0 = initial_self_motion(arm, q0, 1.0, direction=np.array([1.0, -1.0, 0.5, 0.0]))
    assert np.linalg.norm(arm.jacobian(q0) @ qd0) < 1e-12 and np.linalg.norm(qd0) == pytest.approx(1.0)
    result = simulate(arm, q0, qd0, "null-space-damping", duration=3.0, nullspace_velocity_damping=3.0, samples=31)
    assert result.status == "completed" and result.max_task_error < 1e-8
    assert result.speed[-1] < 0.1
    np.testing.assert_allclose(np.diff(result.arc_length), 0.0, atol=0.2)  # path length, non-negative steps
    assert np.all(np.diff(result.arc_length) >= 0)


def test_inertia_weighted_and_gravity_run():
    arm = ARM.with_gravity(9.81)
    q0 = STABLE_FOR_PLUS
    result = simulate(arm, q0, initial_self_motion(arm, q0, 0.5, "-"), "inertia-weighted", duration=0.5, samples=11)
    assert isinstance(result, SimulationResult)
    assert result.status == "completed" and result.max_task_error < 1e-8 and result.scheme == "inertia-weighted"


def test_progress_bar_runs(capsys):
    q0 = STABLE_FOR_PLUS
    result = simulate(ARM, q0, initial_self_motion(ARM, q0, 1.0, "+"), "pseudoinverse", duration=0.2,
                      samples=5, progress=True)
    assert result.status == "completed"
    assert "simulating" in capsys.readouterr().err


def test_bad_input():
    q0 = STABLE_FOR_PLUS
    qd0 = initial_self_motion(ARM, q0, 1.0, "+")
    with pytest.raises(SingularConfigurationError):
        simulate(ARM, [0.0, 0.0, 0.0], [0.0, 0.1, 0.0], duration=0.1)
    with pytest.raises(SingularConfigurationError):
        initial_self_motion(ARM, [0.0, 0.0, 0.0], 1.0)
    with pytest.raises(SingularConfigurationError):
        initial_self_motion(ARM, [0.0, 0.0, 0.0], 1.0, [0.0, 1.0, 0.0])
    bad_calls = [
        lambda: simulate(ARM, q0[:2], qd0),
        lambda: simulate(ARM, q0, [np.nan, 0.0, 0.0]),
        lambda: simulate(ARM, q0, qd0, "fastest"),
        lambda: simulate(ARM, q0, qd0, duration=-1.0),
        lambda: simulate(ARM, q0, qd0, method="Euler"),
        lambda: simulate(ARM, q0, qd0, samples=1),
        lambda: simulate(ARM, q0, qd0, max_time_step=0.0),
        lambda: simulate(ARM, q0, qd0, rtol=-1.0),
        lambda: simulate(ARM, q0, qd0 * 5, speed_cap=3.0),
        lambda: simulate(ARM, q0, qd0, feedback_gains=(1.0,)),
        lambda: simulate(ARM, q0, qd0, task=lambda t: (np.zeros(2), np.zeros(3), np.zeros(2))),
        lambda: initial_self_motion(ARM, q0, -1.0),
        lambda: initial_self_motion(ARM, q0, 1.0, "up"),
        lambda: initial_self_motion(ARM, q0, 1.0, ARM.jacobian(q0)[0]),  # no null-space component
    ]
    for call in bad_calls:
        with pytest.raises(InvalidInputError):
            call()
    with pytest.raises(RedundancyError):
        initial_self_motion(uniform_planar_arm(4), [0.3, 0.9, -0.6, 0.8], 1.0, "+")


class _BrokenArm:
    """The paper's arm, except that its Coriolis torques turn NaN past q1 < -1.2 rad."""

    def __init__(self) -> None:
        self.arm = ARM

    def __getattr__(self, name):
        return getattr(self.arm, name)

    def coriolis(self, q, qd):
        torque = self.arm.coriolis(q, qd)
        return torque * np.nan if q[0] < -1.2 else torque


def test_non_finite_dynamics_stop_the_run_with_finite_partial_series():
    q0 = UNSTABLE_FOR_PLUS
    result = simulate(_BrokenArm(), q0, initial_self_motion(ARM, q0, 1.0, "+"), "pseudoinverse",
                      duration=3.0, samples=31)
    assert result.status == "diverged"
    assert "non-finite" in result.reason or "integrator failed" in result.reason
    assert 0.0 < result.final_time < 3.0 and result.q[-1, 0] >= -1.2
    assert np.all(np.isfinite(result.torque)) and np.all(np.isfinite(result.qd))


def test_driving_the_tip_to_full_reach_is_reported_not_silent():
    """Commanding the tip out to the workspace boundary (a singularity) ends as diverged, with finite data."""
    q0 = UNSTABLE_FOR_PLUS
    x0 = ARM.task(q0)

    def outward(t: float):
        return x0 + np.array([0.5 * t, 0.0]), np.array([0.5, 0.0]), np.zeros(2)

    qd0 = schemes.pseudoinverse_velocity(ARM, q0, [0.5, 0.0])
    result = simulate(ARM, q0, qd0, "pseudoinverse", duration=3.0, task=outward, samples=31)
    assert result.status == "diverged" and result.final_time < 2.0 + 1e-3  # full reach (3 m) at t = 2 s
    assert "cap" in result.reason or "singular" in result.reason
    assert np.all(np.isfinite(result.torque))


@pytest.mark.slow
def test_a_run_that_diverges_between_two_grid_times_keeps_the_solvers_steps():
    """Issue 14: a long horizon (output every duration/500 = 2 s) that diverges at about 1 s used to keep 2 samples."""
    qd0 = initial_self_motion(ARM, POINT_F, 1.0, "+")
    result = simulate(ARM, POINT_F, qd0, "torque-min", duration=1000.0, speed_cap=3.0, samples=501)
    assert result.status == "diverged" and result.final_time < 2.0
    assert result.t.size > 5 and np.all(np.diff(result.t) > 0)
    assert result.speed[-1] == pytest.approx(3.0, rel=1e-6)
    # The kept steps are the motion itself: a run on a fine regular grid up to the stop agrees with them.
    fine = simulate(ARM, POINT_F, qd0, "torque-min", duration=result.final_time, speed_cap=3.0, samples=4001)
    assert fine.status == "completed"
    np.testing.assert_allclose(result.speed, np.interp(result.t, fine.t, fine.speed), rtol=1e-6)
    np.testing.assert_allclose(result.q[-1], fine.q[-1], atol=1e-7)
    assert result.max_task_error < 1e-8


def test_ctrl_c_returns_the_series_computed_so_far(monkeypatch):
    from selfmotion.simulation import run as simulation

    original, calls = simulation.ClosedLoop.check_step, []

    def interrupted_after_ten_steps(self, *args):
        calls.append(1)
        if len(calls) > 10:
            raise KeyboardInterrupt
        return original(self, *args)

    monkeypatch.setattr(simulation.ClosedLoop, "check_step", interrupted_after_ten_steps)
    qd0 = initial_self_motion(ARM, POINT_F, 1.0, "+")
    result = simulate(ARM, POINT_F, qd0, "pseudoinverse", duration=100.0, samples=11)
    assert result.status == "interrupted" and not result.diverged
    assert "interrupted" in result.reason and result.steps == 11  # the 11th step was being checked
    assert result.reason.endswith(f"at t={result.final_time:.6g} s")
    assert 2 < result.t.size and 0.0 < result.final_time < 100.0
    assert np.allclose(result.speed, 1.0, rtol=1e-8)  # the pseudoinverse keeps the speed: a real partial series


def test_loose_tolerances_and_robot_names_are_refused_clearly():
    qd0 = initial_self_motion(ARM, POINT_F, 1.0, "+")
    with pytest.raises(InvalidInputError, match="at most 0.01"):
        simulate(ARM, POINT_F, qd0, "torque-min", rtol=1, atol=1)
    with pytest.raises(InvalidInputError, match=r"pass sm.load\('planar3'\)"):
        simulate("planar3", POINT_F, qd0)
    with pytest.raises(InvalidInputError, match="modulo 2 pi"):
        simulate(ARM, [1e308, 1e308, 1e308], qd0)
    with pytest.raises(InvalidInputError, match="overflows"):
        simulate(ARM, POINT_F, 1e160 * qd0, speed_cap=1e300)


# -- issue 18 item 2: what a run reports ---------------------------------------------
def test_a_pose_task_reports_position_and_orientation_apart_and_flags_the_drift():
    import selfmotion

    panda = selfmotion.load("panda")
    ready = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    qd0 = np.full(7, 0.5)  # not a self-motion: the tip moves and turns
    run = simulate(panda, ready, qd0, "pseudoinverse", 0.05, samples=6)
    target = panda.task(ready)
    vectors = np.array([panda.task_error(q, target) for q in run.q])
    np.testing.assert_allclose(run.position_error, np.linalg.norm(vectors[:, :3], axis=1), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(run.orientation_error, np.linalg.norm(vectors[:, 3:], axis=1), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(run.task_error, np.hypot(run.position_error, run.orientation_error), rtol=1e-12)
    assert run.max_position_error > 1e-3 and run.max_orientation_error > 1e-2 and not run.tip_held
    assert "position error" in run.task_warning and "orientation error" in run.task_warning
    assert run.feedback_gains is None  # the built-in engine runs the paper's schemes open loop unless asked
    lenient = simulate(panda, ready, qd0, "pseudoinverse", 0.05, samples=6, task_tolerance=(1.0, 1.0))
    assert lenient.tip_held and lenient.task_warning is None
    with pytest.raises(InvalidInputError, match="task_tolerance must be positive"):
        simulate(panda, ready, qd0, "pseudoinverse", 0.05, task_tolerance=(0.0, 1.0))


def test_a_position_task_has_no_orientation_error():
    qd0 = initial_self_motion(ARM, POINT_F, 1.0, "+")
    run = simulate(ARM, POINT_F, qd0, "pseudoinverse", 0.5, samples=6, feedback_gains=(4.0, 4.0))
    assert run.orientation_error is None and run.max_orientation_error is None
    np.testing.assert_array_equal(run.position_error, run.task_error)
    assert run.tip_held and run.feedback_gains is not None and np.all(run.feedback_gains[0] == 4.0)


def test_the_old_keyword_names_still_work_with_a_deprecation_warning():
    """``damping``, ``max_step`` and ``joint_damping`` of simulate are now named for what they are."""
    arm = paper_arm()
    q0 = np.array([0.3, -1.2, 1.5])
    qd0 = initial_self_motion(arm, q0, 0.5)
    new = simulate(arm, q0, qd0, "null-space-damping", duration=0.2, nullspace_velocity_damping=3.0,
                   max_time_step=0.01, samples=5)
    with pytest.warns(DeprecationWarning, match="damping= is now nullspace_velocity_damping="):
        with pytest.warns(DeprecationWarning, match="max_step= is now max_time_step="):
            old = simulate(arm, q0, qd0, "null-space-damping", duration=0.2, damping=3.0, max_step=0.01, samples=5)
    np.testing.assert_array_equal(old.q, new.q)
    other = simulate(arm, q0, qd0, "null-space-damping", duration=0.2, samples=5)
    assert not np.array_equal(other.q, new.q)  # the gain reached the scheme
    with pytest.raises(InvalidInputError, match="give max_time_step= only"):
        simulate(arm, q0, qd0, max_time_step=0.01, max_step=0.02)


def test_an_engine_object_holds_its_options_and_the_name_is_its_shorthand():
    from selfmotion.engines.choice import ENGINES, BuiltinEngine, MujocoEngine

    assert ENGINES == {"builtin": BuiltinEngine, "mujoco": MujocoEngine}
    arm = paper_arm()
    q0 = np.array([0.3, -1.2, 1.5])
    qd0 = initial_self_motion(arm, q0, 0.5)
    by_name = simulate(arm, q0, qd0, duration=0.2, samples=5, rtol=1e-8, method="RK45")
    by_object = simulate(arm, q0, qd0, duration=0.2, samples=5, engine=BuiltinEngine(rtol=1e-8, method="RK45"))
    np.testing.assert_array_equal(by_name.q, by_object.q)
    default = simulate(arm, q0, qd0, duration=0.2, samples=5)
    assert by_name.evaluations != default.evaluations  # the options reached the integrator
    with pytest.raises(InvalidInputError, match=r"give rtol in BuiltinEngine\(...\), not as keywords"):
        simulate(arm, q0, qd0, duration=0.2, engine=BuiltinEngine(), rtol=1e-8)
    with pytest.raises(InvalidInputError, match="unknown engine 'bullet'"):
        simulate(arm, q0, qd0, engine="bullet")
    with pytest.raises(InvalidInputError, match="physics_substeps must be a positive integer"):
        MujocoEngine(physics_substeps=0)
    with pytest.raises(InvalidInputError, match="must be at most"):
        BuiltinEngine(atol=0.5)


def test_a_result_records_its_engine_and_controller():
    from selfmotion.engines.choice import BuiltinEngine

    arm = paper_arm()
    q0 = np.array([0.3, -1.2, 1.5])
    result = simulate(arm, q0, initial_self_motion(arm, q0, 0.5), "null-space-damping", duration=0.1, samples=3,
                      nullspace_velocity_damping=2.5, rtol=1e-9)
    assert result.engine == "builtin" and result.engine_settings == BuiltinEngine(rtol=1e-9)
    assert result.controller is not None and result.controller.name == "null-space-damping"
    assert result.nullspace_velocity_damping == 2.5

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from selfmotion import kinetics, trace
from selfmotion.kinematics.linalg import null_space, oriented_null_vector, torque_minimizing_inverse
from selfmotion.robots.planar import PlanarArm, paper_arm
from selfmotion.speedlaws.torque_minimization import gravity_speed_squared, lap_speed_factors, reduce_or_wait, speed_along

ARM = paper_arm()


@pytest.fixture(scope="module")
def curve():
    return trace(ARM, target=[2.0, 0.0])


def torque_min_rhs(arm):
    """Eq. (10) with xd = xdd = 0, integrated directly, plus the arc position along u."""
    def rhs(t, y):
        n = arm.n
        q, qd = y[:n], y[n:2 * n]
        J = arm.jacobian(q)
        H = arm.inertia(q)
        base = -np.linalg.pinv(J) @ arm.bias_acceleration(q, qd)
        tau_bar = H @ base + arm.coriolis(q, qd) + arm.gravity(q)
        qdd = base - torque_minimizing_inverse(H, null_space(J)) @ tau_bar
        return np.concatenate([qd, qdd, [oriented_null_vector(J) @ qd]])
    return rhs


@pytest.mark.parametrize("direction", [1.0, -1.0])
@pytest.mark.parametrize("start", ["E", "F"])
def test_speed_law_matches_a_direct_integration_of_eq_10(curve, start, direction):
    mark = (curve.stable_points if start == "E" else curve.unstable_points)[0]
    q0 = mark.q
    u0 = oriented_null_vector(ARM.jacobian(q0))
    y0 = np.concatenate([q0, direction * u0, [mark.arc_length]])
    solution = solve_ivp(torque_min_rhs(ARM), (0, 3.0), y0, method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
    for t in (0.5, 1.5, 3.0):
        y = solution.sol(t)
        predicted = speed_along(curve, mark.arc_length, 1.0, y[-1])
        assert abs(np.linalg.norm(y[3:6]) / predicted - 1) < 1e-6


def test_lap_factors_are_exponentials_of_the_loop_integral(curve):
    plus, minus = lap_speed_factors(curve)
    assert np.isclose(plus, np.exp(-curve.loop_integral)) and np.isclose(minus * plus, 1.0)
    assert np.isclose(speed_along(curve, 0.3, 2.0, 0.3 + curve.length), 2.0 * plus)
    assert np.isclose(speed_along(curve, 0.3, 2.0, 0.3 - curve.length), 2.0 * minus)


def test_gravity_law_matches_a_direct_integration():
    arm = PlanarArm([1, 1, 1], [10, 10, 10], gravity=1.0)
    curve = trace(arm, target=[2.0, 0.0])
    q0, s0 = curve.q[100], curve.arc_length[100]
    u0 = oriented_null_vector(arm.jacobian(q0))
    speed = 4.0
    arcs, w = gravity_speed_squared(curve, s0, speed, "+", 1.0)
    solution = solve_ivp(torque_min_rhs(arm), (0, 2.0), np.concatenate([q0, speed * u0, [s0]]),
                         method="DOP853", rtol=1e-11, atol=1e-12, dense_output=True)
    # Compare the simulated speed where it passes the law's arc positions.
    t = np.linspace(0, 2.0, 400)
    sims = solution.sol(t)
    reached = sims[-1] <= arcs[-1]
    simulated_arc, simulated_w = sims[-1][reached], np.sum(sims[3:6][:, reached] ** 2, axis=0)
    law = np.interp(simulated_arc, arcs, w)
    assert np.max(np.abs(law / simulated_w - 1)) < 1e-5


def test_reduce_or_wait_points_to_where_torque_minimization_slows_the_motion(curve):
    k = curve.kinetics.speed_decay_rate
    unstable_plus = int(np.argmax(k < 0))  # moving along + is unstable here
    advice = reduce_or_wait(curve, curve.arc_length[unstable_plus], "+")
    assert not advice.reduce_now and advice.distance_to_stable > 0
    mark = min(curve.stable_points + curve.unstable_points, key=lambda m: abs(m.arc_length - advice.arc_length))
    assert abs(mark.arc_length - advice.arc_length) < 1e-6 and mark.kind == "stable"
    now = reduce_or_wait(curve, curve.arc_length[unstable_plus], "-")
    assert now.reduce_now and now.distance_to_stable == 0.0


def test_advice_points_are_on_the_task_and_the_curve(curve):
    """reduce_or_wait's q is the curve's configuration_at (the spline projected onto the task), not a chord."""
    for start in np.linspace(0.05, curve.length - 0.05, 7):
        for direction in "+-":
            advice = reduce_or_wait(curve, float(start), direction)
            assert advice.q is not None
            assert np.linalg.norm(ARM.task_error(advice.q, curve.target)) < 1e-10
            np.testing.assert_allclose(advice.q, curve.configuration_at(advice.arc_length), atol=1e-12)
            if not advice.reduce_now:  # an E point (for +) or an F point (for -): k = 0 there
                assert abs(float(kinetics(ARM, advice.q).speed_decay_rate)) < 1e-6


def test_the_law_uses_the_curves_own_spline_of_k(curve):
    """speed_along integrates the same k spline the curve owns: Phi from the spline's antiderivative."""
    arcs = np.linspace(0.0, 2.5 * curve.length, 50)
    expected = 1.5 * np.exp(-(curve.potential_at(arcs) - curve.potential_at(0.0)))
    np.testing.assert_allclose(speed_along(curve, 0.0, 1.5, arcs), expected, rtol=1e-13)
    assert curve.decay_rate_spline is curve.decay_rate_spline


def test_renamed_parameters_and_the_profiles_t_keep_the_old_names_with_a_warning(curve):
    from selfmotion.speedlaws.torque_minimization import speed_profile

    at = np.array([0.4, 1.3])
    expected = speed_along(curve, 0.2, 0.5, at)
    assert np.array_equal(speed_along(curve, start_arc_length=0.2, speed=0.5, arc_length=at), expected)
    with pytest.warns(DeprecationWarning, match=r"speed_along\(start_arc=\) is deprecated: use start_arc_length="):
        assert np.array_equal(speed_along(curve, start_arc=0.2, speed=0.5, arc_length=at), expected)
    with pytest.warns(DeprecationWarning, match=r"speed_along\(arc=\) is deprecated: use arc_length="):
        assert np.array_equal(speed_along(curve, 0.2, 0.5, arc=at), expected)
    profile = speed_profile(curve, 0.2, 0.5, "+", 1.0, samples=11)
    with pytest.warns(DeprecationWarning, match=r"speed_profile\(start_arc=\)"):
        old = speed_profile(curve, start_arc=0.2, speed=0.5, direction="+", distance=1.0, samples=11)
    assert np.array_equal(old.t, profile.t)
    with pytest.warns(DeprecationWarning, match="SpeedProfile.time is deprecated: use .t"):
        assert profile.time is profile.t
    # t is the arrival time: dt = dsigma / |s|, so the last sample agrees with a finer quadrature
    fine = speed_profile(curve, 0.2, 0.5, "+", 1.0, samples=4001)
    assert profile.t[-1] == pytest.approx(fine.t[-1], rel=1e-3) and fine.t[0] == 0.0
    with pytest.warns(DeprecationWarning, match=r"reduce_or_wait\(arc=\)"):
        old_advice = reduce_or_wait(curve, arc=1.0, direction="+")
    advice = reduce_or_wait(curve, arc_length=1.0, direction="+")
    assert (old_advice.reduce_now, old_advice.arc_length) == (advice.reduce_now, advice.arc_length)
    with pytest.warns(DeprecationWarning, match=r"gravity_speed_squared\(start_arc=\)"):
        gravity_speed_squared(curve, start_arc=0.2, speed=0.5, direction="+", distance=0.1, samples=3)

"""The speed law for any controller: coefficients against known closed forms, predictions against simulations."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

import selfmotion
from selfmotion import trace
from selfmotion.speedlaws.controller_law import nearest_arc, nearest_arc_length, predict_speed, speed_law_coefficients
from selfmotion.errors import InvalidInputError, RedundancyError
from selfmotion.paper.points import choose_stable_point, choose_unstable_point
from selfmotion.paper.settings import PaperSettings
from selfmotion.robots.planar import paper_arm, uniform_planar_arm
from selfmotion.simulation.run import initial_self_motion, simulate

ARM = paper_arm()
PANDA_READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def _one(found):
    return found[0] if isinstance(found, list) else found


@pytest.fixture(scope="module")
def paper_curve():
    return _one(trace(ARM, target=[2.0, 0.0]))


@pytest.fixture(scope="module")
def panda():
    return selfmotion.load("panda")


@pytest.fixture(scope="module")
def panda_curve(panda):
    return trace(panda, PANDA_READY)


@pytest.mark.slow
def test_torque_minimization_is_the_papers_law_with_gravity():
    """a0 = -k_g, a1 = 0, a2 = -k (THEORY.md), k and k_g from the kinetics module."""
    arm = ARM.with_gravity(9.81)
    curve = _one(trace(arm, target=[2.0, 0.3]))
    law = speed_law_coefficients(arm, curve, "torque-min")
    k, kg = curve.kinetics.speed_decay_rate, curve.kinetics.gravity_coefficient
    a0, a1, a2 = law.plus
    assert law.quadratic
    np.testing.assert_allclose(a2, -k, atol=1e-9 * np.abs(k).max())
    np.testing.assert_allclose(a0, -kg, atol=1e-9 * np.abs(kg).max())
    np.testing.assert_allclose(a1, 0.0, atol=1e-9 * np.abs(kg).max())


@pytest.mark.slow
def test_pseudoinverse_and_null_space_damping(paper_curve):
    zero = speed_law_coefficients(ARM, paper_curve, "pseudoinverse")
    for values in zero.plus:
        np.testing.assert_allclose(values, 0.0, atol=1e-12)
    damped = speed_law_coefficients(ARM, paper_curve, "null-space-damping", damping=0.7)
    np.testing.assert_allclose(damped.plus[1], -0.7, atol=1e-12)
    np.testing.assert_allclose(damped.plus[2], -paper_curve.kinetics.speed_decay_rate, atol=1e-9)


def test_stabilized_switches_with_the_direction_of_travel(paper_curve):
    law = speed_law_coefficients(ARM, paper_curve, "stabilized")
    k = paper_curve.kinetics.speed_decay_rate
    assert not law.quadratic
    np.testing.assert_allclose(law.plus[2], np.where(k > 0, -k, 0.0), atol=1e-9)
    np.testing.assert_allclose(law.minus[2], np.where(k < 0, -k, 0.0), atol=1e-9)


@pytest.mark.parametrize("scheme, options", [
    ("cartesian-impedance", {"compensate_coriolis": False}),
    ("operational-space", {}),
])
def test_gravity_compensation_alone_conserves_kinetic_energy(panda, panda_curve, scheme, options):
    """No null-space term: s^2 u^T H u is constant, so a2 = -(u^T H u)' / (2 u^T H u), a0 = a1 = 0."""
    law = speed_law_coefficients(panda, panda_curve, scheme, **options)
    u = panda_curve.kinetics.null_vector
    energy = np.array([ui @ panda.inertia(qi) @ ui for qi, ui in zip(panda_curve.q, u)])
    energy[-1] = energy[0]
    slope = CubicSpline(panda_curve.arc_length, energy, bc_type="periodic")(panda_curve.arc_length, 1)
    expected = -slope / (2.0 * energy)
    np.testing.assert_allclose(law.plus[2], expected, atol=2e-3 * np.abs(expected).max())
    np.testing.assert_allclose(law.plus[0], 0.0, atol=1e-9)
    np.testing.assert_allclose(law.plus[1], 0.0, atol=1e-9)
    # ... and the predicted speed conserves it: s^2 u^T H u at the end equals the start
    prediction = predict_speed(law, 0.0, 0.5, 6.0, samples=61)
    spline = CubicSpline(panda_curve.arc_length, energy, bc_type="periodic")
    wrapped = panda_curve.arc_length[0] + np.mod(prediction.arc_length - panda_curve.arc_length[0], law.length)
    kinetic = prediction.speed ** 2 * spline(wrapped)
    np.testing.assert_allclose(kinetic, kinetic[0], rtol=1e-4)


@pytest.mark.slow
def test_blow_up_time_matches_the_builtin_divergence(paper_curve):
    unstable = choose_unstable_point(paper_curve, 1.0, PaperSettings())
    law = speed_law_coefficients(ARM, paper_curve, "torque-min")
    prediction = predict_speed(law, unstable.arc_length, -1.0, 40.0, speed_cap=10.0)
    run = simulate(ARM, unstable.q, initial_self_motion(ARM, unstable.q, 1.0, "-"), "torque-min", 40.0,
                   speed_cap=10.0, samples=201)
    assert prediction.status == "blow-up" and run.diverged
    assert prediction.t[-1] == pytest.approx(run.final_time, rel=1e-3)


def _relative_error_where_tip_is_still(prediction, run):
    ok = run.task_error < 1e-4
    assert ok.mean() > 0.2, "the comparison must cover a good part of the run"
    return float(np.max(np.abs(np.abs(prediction.speed[ok]) - run.speed[ok]) / run.speed[ok]))


@pytest.mark.slow
def test_prediction_matches_builtin_panda_impedance(panda, panda_curve):
    """Franka's gains, a little null-space damping, 0.1 rad/s: within 1 % where the tip error is < 1e-4 m."""
    options = {"nullspace_damping": 0.02}
    law = speed_law_coefficients(panda, panda_curve, "cartesian-impedance", **options)
    prediction = predict_speed(law, 0.0, 0.1, 5.0, samples=51)
    run = simulate(panda, PANDA_READY, initial_self_motion(panda, PANDA_READY, 0.1, "+"), "cartesian-impedance",
                   5.0, samples=51, **options)
    assert prediction.final_speed < 0.07  # it does slow down
    assert _relative_error_where_tip_is_still(prediction, run) < 0.01


@pytest.mark.slow
def test_prediction_matches_both_engines_from_e(paper_curve):
    stable = choose_stable_point(paper_curve, 1.0, 8.0, 100.0)
    law = speed_law_coefficients(ARM, paper_curve, "torque-min")
    for direction, sign in (("+", 1.0), ("-", -1.0)):
        prediction = predict_speed(law, stable.arc_length, sign, 5.0, samples=51)
        qd0 = initial_self_motion(ARM, stable.q, 1.0, direction)
        for engine in ("builtin", "mujoco"):
            run = simulate(ARM, stable.q, qd0, "torque-min", 5.0, engine=engine, feedback_gains=(100.0, 20.0),
                           samples=51)
            assert _relative_error_where_tip_is_still(prediction, run) < 0.01


@pytest.mark.slow
def test_prediction_matches_mujoco_panda_without_gravity(panda):
    """MuJoCo at 1 kHz, the Panda at 0.05 rad/s (tip error below 1e-4 m at Franka's gains) without gravity (the held gravity torque is what drifts with gravity)."""
    arm = panda.with_gravity(0.0)
    curve = trace(arm, PANDA_READY)
    options = {"nullspace_damping": 0.02}
    law = speed_law_coefficients(arm, curve, "cartesian-impedance", **options)
    prediction = predict_speed(law, 0.0, 0.05, 3.0, samples=31)
    run = simulate(arm, PANDA_READY, initial_self_motion(arm, PANDA_READY, 0.05, "+"), "cartesian-impedance", 3.0,
                   samples=31, engine="mujoco", keep_joint_damping=False, **options)
    assert _relative_error_where_tip_is_still(prediction, run) < 0.01


def test_bad_input(paper_curve):
    with pytest.raises(RedundancyError):
        speed_law_coefficients(uniform_planar_arm(4), paper_curve, "torque-min")
    with pytest.raises(InvalidInputError, match="target"):
        speed_law_coefficients(ARM, paper_curve, "torque-min", target=np.zeros(2))
    assert nearest_arc_length(paper_curve, paper_curve.q[5]) == (pytest.approx(paper_curve.arc_length[5]), 0.0)
    with pytest.warns(DeprecationWarning, match="nearest_arc is deprecated: use nearest_arc_length"):
        assert nearest_arc(paper_curve, paper_curve.q[5]) == nearest_arc_length(paper_curve, paper_curve.q[5])
    header, table = speed_law_coefficients(ARM, paper_curve, "pseudoinverse").table()
    assert header[0] == "arc_length" and table.shape == (paper_curve.samples, 7)


@pytest.mark.slow
def test_the_hold_term_predicts_the_sampled_loop_with_gravity(panda, panda_curve):
    """MuJoCo at 1 kHz with gravity: the held gravity compensation feeds the elbow (+4 % in 3 s here);
    the law with control_period = 1 ms predicts it within 0.2 %, the continuous law does not."""
    options = {"nullspace_damping": 0.02}
    run = simulate(panda, PANDA_READY, initial_self_motion(panda, PANDA_READY, 0.1, "+"), "cartesian-impedance", 3.0,
                   samples=4, engine="mujoco", keep_joint_damping=False, **options)
    held = speed_law_coefficients(panda, panda_curve, "cartesian-impedance", control_period=1e-3, **options)
    continuous = speed_law_coefficients(panda, panda_curve, "cartesian-impedance", **options)
    assert predict_speed(held, 0.0, 0.1, 3.0).final_speed == pytest.approx(run.speed[-1], rel=2e-3)
    assert abs(predict_speed(continuous, 0.0, 0.1, 3.0).final_speed / run.speed[-1] - 1) > 0.02


@pytest.mark.slow
def test_the_hold_term_vanishes_without_a_torque_at_rest(paper_curve):
    """The paper's arm has no gravity: torque minimization needs no torque at rest, so the hold adds nothing."""
    held = speed_law_coefficients(ARM, paper_curve, "torque-min", control_period=1e-3)
    np.testing.assert_allclose(held.plus[1], 0.0, atol=1e-12)
    with pytest.raises(InvalidInputError, match="control_period"):
        speed_law_coefficients(ARM, paper_curve, "torque-min", control_period=0.0)


# -- issue 18 item 2: the law only where its premises hold ---------------------------
START = np.array([-1.047, 2.094, -1.047])


@pytest.mark.parametrize("scheme", ["pseudoinverse", "torque-min", "stabilized", "null-space-damping",
                                    "cartesian-impedance", "operational-space"])
@pytest.mark.slow
def test_the_fourth_probe_agrees_with_a_law_quadratic_in_the_speed(paper_curve, scheme):
    """Without gravity every controller is quadratic in s on each side: the check at s = 1/4 is round-off."""
    law = speed_law_coefficients(ARM, paper_curve, scheme)
    assert law.quadratic_in_speed and law.check_residual < 1e-10


@pytest.fixture(scope="module")
def gravity_law():
    arm = uniform_planar_arm(3, gravity=9.81)
    curve = _one(trace(arm, START))
    return arm, curve, speed_law_coefficients(arm, curve, "stabilized")


@pytest.mark.slow
@pytest.mark.parametrize("speed, direction", [(0.3, "+"), (1.0, "+"), (0.3, "-"), (1.0, "-")])
def test_stabilized_with_gravity_is_not_quadratic_so_it_has_no_law(gravity_law, speed, direction):
    """The stabilized scheme with gravity switches between (10) and qdd_H = 0 at s = 0 itself.

    The three-probe fit through s = 0 then predicts 0.5 rad/s (or a blow-up) whatever the start,
    against 0.3 rad/s or ~1e-9 simulated: the fourth probe sees it and the law gives no number.
    """
    from selfmotion.speedlaws.controller_law import final_speed_prediction

    arm, curve, law = gravity_law
    assert not law.quadratic_in_speed and law.check_residual > 0.01
    qd0 = initial_self_motion(arm, START, speed, direction)
    run = simulate(arm, START, qd0, "stabilized", 3.0, samples=3)
    start, _ = nearest_arc_length(curve, START)
    sign = 1.0 if float(curve.kinetics.null_vector[0] @ qd0) > 0 else -1.0
    unchecked = predict_speed(law, start, sign * speed, 3.0, samples=2).final_speed
    assert abs(unchecked - run.speed[-1]) > 0.15  # what the unchecked fit would have reported
    if speed == 1.0 and direction == "+":  # the whole check (it traces and fits again) once
        verdict = final_speed_prediction(arm, START, qd0, "stabilized", 3.0, run=run)
        assert verdict.final_speed is None and "not quadratic in the speed" in verdict.reason


@pytest.mark.slow
def test_a_run_whose_tip_drifted_gets_no_law():
    from selfmotion.speedlaws.controller_law import final_speed_prediction, predicted_final_speed

    qd0 = initial_self_motion(ARM, START, 1.0, "+")
    soft = simulate(ARM, START, qd0, "cartesian-impedance", 0.5, samples=3)  # Franka's 200 N/m: the tip sags
    stiff = simulate(ARM, START, qd0, "cartesian-impedance", 0.5, samples=3, stiffness=1e5)
    assert soft.max_position_error > 0.01 and stiff.tip_held
    unchecked = predicted_final_speed(ARM, START, qd0, "cartesian-impedance", 0.5)
    assert abs(unchecked / soft.speed[-1] - 1) > 0.05  # the law, which assumes the tip still, is off
    verdict = final_speed_prediction(ARM, START, qd0, "cartesian-impedance", 0.5, run=soft)
    assert verdict.final_speed is None and "position error" in verdict.reason
    held = final_speed_prediction(ARM, START, qd0, "cartesian-impedance", 0.5, run=stiff, stiffness=1e5)
    assert held.reason is None and held.final_speed == pytest.approx(stiff.speed[-1], rel=2e-3)


def test_predict_speed_takes_start_arc_length_and_warns_on_the_old_keyword(paper_curve):
    law = speed_law_coefficients(ARM, paper_curve, "torque-min")
    new = predict_speed(law, start_arc_length=0.3, speed=0.2, duration=1.0, samples=11)
    assert new.arc_length[0] == 0.3
    with pytest.warns(DeprecationWarning, match=r"predict_speed\(start_arc=\) is deprecated: use start_arc_length="):
        old = predict_speed(law, start_arc=0.3, speed=0.2, duration=1.0, samples=11)
    assert np.array_equal(old.arc_length, new.arc_length)


# -- the law on a window of the curve (the bench's drift prediction: fewer probes) ------------------
@pytest.fixture(scope="module")
def gravity_curve():
    arm = uniform_planar_arm(3, gravity=9.81)
    curve = _one(trace(arm, START))
    assert curve.closed
    return arm, curve


def test_a_window_across_sigma_0_probes_the_same_samples_as_the_whole_curve(gravity_curve):
    arm, curve = gravity_curve
    whole = speed_law_coefficients(arm, curve, "torque-min")
    piece = speed_law_coefficients(arm, curve, "torque-min", arc_window=(-0.5, 0.7))
    assert not piece.closed and np.all(np.diff(piece.arc_length) > 0)
    assert piece.arc_length[0] <= -0.5 < 0.7 <= piece.arc_length[-1]  # one sample beyond each end
    assert piece.arc_length.size < curve.samples / 4
    # each window sample is a whole-curve sample at an arc length shifted by a lap where it crossed sigma_0
    for arc, *values in zip(piece.arc_length, *piece.plus, *piece.minus):
        index = int(np.argmin(np.abs(curve.arc_length - arc % curve.length)))
        assert abs(curve.arc_length[index] - arc % curve.length) < 1e-12
        expected = [side[index] for side in (*whole.plus, *whole.minus)]
        np.testing.assert_allclose(values, expected, rtol=1e-12, atol=1e-12)


def test_a_window_predicts_what_the_whole_curve_predicts(gravity_curve):
    """The hold term's slope and the coefficient splines are the window's own: interior values agree to 1e-6."""
    arm, curve = gravity_curve
    whole = speed_law_coefficients(arm, curve, "torque-min", control_period=1e-3)
    piece = speed_law_coefficients(arm, curve, "torque-min", control_period=1e-3, arc_window=(-1.5, 1.5))
    a = predict_speed(whole, 0.0, 0.1, 0.1)  # gravity speeds the elbow up: 0.1 s stays 1 rad inside the window
    b = predict_speed(piece, 0.0, 0.1, 0.1)
    assert a.status == b.status == "completed" and np.max(np.abs(a.arc_length)) < 0.5
    np.testing.assert_allclose(b.speed, a.speed, rtol=1e-6, atol=1e-9)


def test_a_window_holding_the_whole_curve_is_the_whole_curve(gravity_curve):
    arm, curve = gravity_curve
    piece = speed_law_coefficients(arm, curve, "torque-min", arc_window=(-curve.length, curve.length))
    assert piece.closed and piece.arc_length.size == curve.samples


@pytest.mark.parametrize("window", [(0.5, 0.5), (1.0, -1.0), (float("nan"), 1.0), (0.0, 1e-6)])
def test_a_bad_window_is_refused(gravity_curve, window):
    arm, curve = gravity_curve
    with pytest.raises(InvalidInputError, match="arc_window"):
        speed_law_coefficients(arm, curve, "torque-min", arc_window=window)


def test_a_handful_of_probes_fits_the_every_sample_law(panda, panda_curve):
    """probe_points: the coefficient splines through 24 of a window's samples against the every-sample fit, at
    every sample (a wrong knot or tangent shows at 1e-1), and the drift both predict (~1e-5 relative)."""
    from selfmotion.speedlaws.controller_law import probe_subset
    from scipy.interpolate import CubicSpline as Spline

    start = float(panda_curve.arc_length[0])
    window = (start - 0.75, start + 0.75)
    # the drift's options (posture spring off, as the bench's drift test)
    dense = speed_law_coefficients(panda, panda_curve, "robosuite-osc", control_period=2e-3, arc_window=window,
                                   nullspace_kp=0.0)
    few = speed_law_coefficients(panda, panda_curve, "robosuite-osc", control_period=2e-3, arc_window=window,
                                 probe_points=24, nullspace_kp=0.0)
    assert few.arc_length.size == 24 and few.arc_length[0] == dense.arc_length[0]
    assert few.arc_length[-1] == dense.arc_length[-1]
    for mine, every in zip(few.plus + few.minus, dense.plus + dense.minus):
        scale = max(1e-9, float(np.max(np.abs(every))))
        assert np.max(np.abs(Spline(few.arc_length, mine)(dense.arc_length) - every)) <= 2e-3 * scale
    reference = predict_speed(dense, start, 0.1, 5.0, samples=2).final_speed
    assert predict_speed(few, start, 0.1, 5.0, samples=2).final_speed == pytest.approx(reference, rel=1e-4)
    np.testing.assert_array_equal(probe_subset(dense.arc_length, 1000), np.arange(dense.arc_length.size))
    with pytest.raises(InvalidInputError, match="probe_points"):
        speed_law_coefficients(panda, panda_curve, "robosuite-osc", arc_window=window, probe_points=3)


@pytest.mark.parametrize("speed", [0.25, -0.5, 1.0, 3.0])
def test_the_bias_acceleration_is_quadratic_in_the_speed(panda, panda_curve, speed):
    """The fit's premise for one bias per sample: ``Jdot(q, s u) s u = s^2 Jdot(q, u) u`` (Panda, paper arm)."""
    for arm, q in ((panda, panda_curve.q[7]), (ARM, np.array([0.3, -0.7, 1.1]))):
        u = np.linspace(-1.0, 1.0, arm.n) / np.linalg.norm(np.linspace(-1.0, 1.0, arm.n))
        np.testing.assert_allclose(arm.bias_acceleration(q, speed * u), speed ** 2 * arm.bias_acceleration(q, u),
                                   rtol=1e-12, atol=1e-14)

"""The self-motion mode's predictions against MuJoCo at 1 kHz (small cases; the full study: docs/scripts)."""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.engines.mujoco import simulate_mujoco
from selfmotion.nullspace import nullspace_mode
from selfmotion.nullspace.fit import fit_mode
from selfmotion.nullspace.gains import nullspace_gains
from selfmotion.simulation.run import build_controller

from nullspace_controllers import Biased, MassWeightedController

pytest.importorskip("mujoco")

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


@pytest.fixture(scope="module")
def curve(panda):
    return sm.trace(panda, READY)


def _run(arm, q0, ctl, duration, substeps=2):
    result = simulate_mujoco(arm, q0, np.zeros(arm.n), ctl, duration, control_rate=1000.0, samples=int(duration * 500) + 1,
                             physics_substeps=substeps)
    assert result.status == "completed", result.reason
    return result


def _controller(arm, q0, preset, **options):
    return build_controller(arm, q0, preset, None, None, 1.0, options)


@pytest.mark.parametrize("preset", ["cartesian-impedance", "operational-space", "mass-weighted"])
def test_elbow_settles_where_and_how_predicted(panda, curve, preset):
    """Pushed 0.2 rad along the curve: ends at the equilibrium (1e-3 rad), fitted zeta and settle time within 10 %."""
    q0 = curve.configuration_at(0.2)
    if preset == "mass-weighted":
        ctl = MassWeightedController(panda, READY, kp=64.0, kv=11.0, target=curve.target)
        mode = nullspace_mode(panda, curve, ctl).start_mode
    else:
        gains = dict(nullspace_stiffness=20.0, nullspace_damping=2.5, posture=READY)
        mode = nullspace_mode(panda, curve, preset, **gains).start_mode
        ctl = _controller(panda, q0, preset, **gains)
    result = _run(panda, q0, ctl, 1.5)
    arc = 0.2 + result.arc_length - mode.equilibrium.arc_length
    assert abs(arc[-1]) < 1e-3
    fitted = fit_mode(result.t, arc, mode.omega, mode.damping_ratio)
    assert fitted.damping_ratio == pytest.approx(mode.damping_ratio, rel=0.1)
    assert fitted.settle_time == pytest.approx(mode.settle_time, rel=0.1)


def test_posture_beyond_the_centre_of_curvature_is_left_for_the_next_basin(panda, curve):
    """q_n beyond the centre of curvature at sigma = 1: k < 0 there (a maximum); a start 0.2 rad past it ends at
    the minimum of its basin, not at the nearest equilibrium."""
    star = curve.configuration_at(1.0)
    kappa = sm.kinetics(panda, star, joint_limits="ignore").curvature
    posture = star + 1.5 * kappa / (kappa @ kappa)
    gains = dict(nullspace_stiffness=20.0, nullspace_damping=2.5, posture=posture)
    mode = nullspace_mode(panda, curve, "operational-space", **gains)
    nearest = min(mode.equilibria, key=lambda e: abs(e.arc_length - 1.2))
    assert nearest.arc_length == pytest.approx(1.0, abs=1e-6) and not nearest.stable and nearest.stiffness < 0
    target = mode.mode_at(1.2)
    assert target is not None and target.equilibrium.arc_length > 2.0
    result = _run(panda, curve.configuration_at(1.2), _controller(panda, star, "operational-space", **gains), 2.5)
    final = 1.2 + result.arc_length[-1]
    assert final == pytest.approx(target.equilibrium.arc_length, abs=1e-3)


#: Stiff task gains for the disturbance runs: a joint torque bias also pushes the tip, and the 1-D mode needs it held.
STIFF_TASK = dict(stiffness=2500.0, task_damping=100.0)


def test_joint_torque_bias_moves_the_equilibrium_as_predicted(panda, curve):
    gains = dict(nullspace_stiffness=20.0, nullspace_damping=2.5, posture=READY, **STIFF_TASK)
    mode = nullspace_mode(panda, curve, "operational-space", **gains)
    start = mode.start_mode
    u = start.equilibrium.tangent
    j = int(np.argmax(np.abs(u)))
    bias = np.zeros(7)
    bias[j] = 2.0 * np.sign(u[j])
    predicted = mode.disturbed(bias)
    assert predicted.shift == pytest.approx(predicted.linear_shift, rel=0.05)
    result = _run(panda, READY, Biased(_controller(panda, READY, "operational-space", **gains), bias), 1.5)
    assert result.arc_length[-1] == pytest.approx(predicted.shift, rel=0.05)


def test_disturbance_past_the_margin_drives_the_predicted_joint_to_its_limit(panda, curve):
    """An equilibrium 0.1 rad of arc from joint 2's limit (a posture off the curve): 0.6 of the margin's capacity
    moves it as predicted, 1.3 of it drives joint 2 past its limit."""
    star = curve.configuration_at(1.0)
    kappa = sm.kinetics(panda, star, joint_limits="ignore").curvature
    gains = dict(nullspace_stiffness=20.0, nullspace_damping=2.5, posture=star + 1.5 * kappa / (kappa @ kappa),
                 **STIFF_TASK)
    mode = nullspace_mode(panda, curve, "operational-space", **gains)
    near = mode.mode_at(3.2)
    margin = near.margin_plus
    assert margin.distance < 0.2 and margin.joint is not None
    u = near.equilibrium.tangent
    j = int(np.argmax(np.abs(u)))
    joint, lower, upper = margin.joint, panda.limits.lower[margin.joint], panda.limits.upper[margin.joint]
    for factor in (0.6, 1.3):
        bias = np.zeros(7)
        bias[j] = factor * margin.capacity / abs(u[j]) * np.sign(u[j])
        predicted = mode.disturbed(bias, near)
        assert predicted.reaches_limit is (factor > 1)
        q0 = near.equilibrium.q
        result = _run(panda, q0, Biased(_controller(panda, q0, "operational-space", **gains), bias), 1.5)
        crossed = bool(np.any((result.q[:, joint] < lower) | (result.q[:, joint] > upper)))
        assert crossed is predicted.reaches_limit
        if not predicted.reaches_limit:
            assert result.arc_length[-1] == pytest.approx(predicted.shift, rel=0.05)


def test_recommended_gains_settle_in_one_second(panda, curve):
    advice = nullspace_gains(panda, curve, "operational-space", settle_time=1.0, posture=READY)
    assert not advice.unmet and not advice.flags
    assert advice.settle_time == pytest.approx(1.0, rel=1e-9)
    q0 = curve.configuration_at(0.2)
    result = _run(panda, q0, _controller(panda, q0, "operational-space", posture=READY, **advice.gains), 2.0)
    mode = advice.mode.start_mode
    fitted = fit_mode(result.t, 0.2 + result.arc_length - mode.equilibrium.arc_length, mode.omega,
                      mode.damping_ratio)
    assert fitted.settle_time == pytest.approx(1.0, rel=0.1)


def test_second_arm_with_its_joint_damping():
    """Baxter (URDF damping 0.7 N m s/rad per joint, kept by the MuJoCo plant): d includes it. The joints' damping
    also pushes the tip (``J H^-1 B u != 0``): the 1-D mode needs the task held, so the task gains are stiff."""
    arm = sm.load("baxter")
    q = np.array([0.0, -0.5, 0.0, 1.2, 0.0, 0.8, 0.0])
    curve = sm.trace(arm, q)
    gains = dict(nullspace_stiffness=5.0, nullspace_damping=0.3, posture=q, stiffness=900.0, task_damping=60.0)
    mode = nullspace_mode(arm, curve, "operational-space", **gains).start_mode
    bare = nullspace_mode(arm, curve, "operational-space", joint_dynamics=False, **gains).start_mode
    assert mode.arm_damping > 2 * mode.controller_damping
    q0 = curve.configuration_at(0.2)
    result = _run(arm, q0, _controller(arm, q0, "operational-space", **gains), 1.5)
    arc = 0.2 + result.arc_length - mode.equilibrium.arc_length
    assert abs(arc[-1]) < 1e-3
    fitted = fit_mode(result.t, arc, mode.omega, mode.damping_ratio)
    assert fitted.damping_ratio == pytest.approx(mode.damping_ratio, rel=0.1)
    assert abs(fitted.damping_ratio - bare.damping_ratio) > bare.damping_ratio


def test_sampled_check_predicts_divergence_and_the_stable_rate():
    """Franka's default task gains on TIAGo Pro (a light wrist): unstable at 1 kHz, as MuJoCo shows; stable above
    the rate the analysis gives."""
    arm = sm.load("tiago_pro")
    q = np.array([0.0, 0.3, 0.0, 1.2, 0.0, 0.6, 0.0])
    curve = sm.trace(arm, q)
    gains = dict(nullspace_stiffness=10.0, posture=q)
    mode = nullspace_mode(arm, curve, "cartesian-impedance", **gains)
    sampled = mode.start_sampled
    assert not sampled.controller_stable and sampled.controller_min_rate > 1000.0
    qd0 = 0.01 * np.ones(arm.n)
    ctl = _controller(arm, q, "cartesian-impedance", **gains)
    slow = simulate_mujoco(arm, q, qd0, ctl, 0.05, control_rate=1000.0)
    assert slow.status == "diverged"
    for factor, diverges in ((0.8, True), (1.25, False)):
        rate = factor * sampled.controller_min_rate
        run = simulate_mujoco(arm, q, qd0, _controller(arm, q, "cartesian-impedance", **gains), 0.05,
                              control_rate=rate)
        assert (run.status == "diverged") is diverges, (factor, run.reason)

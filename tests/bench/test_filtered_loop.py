"""The filtered drift model: its schedule against the controller's own filter, its affine gain split against the
controller at other gains, and its drift against MuJoCo with franka-ros's filter on (Panda)."""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.bench.filtered_loop import _derivatives, filter_schedule, filtered_drift
from selfmotion.bench.laws import drift_options
from selfmotion.bench.metrics import _predict_drift, _simulate, predict_drift
from selfmotion.bench.options import BenchOptions
from selfmotion.bench.poses import sample_poses
from selfmotion.speedlaws.controller_law import speed_law_coefficients
from selfmotion.controllers import controller, sampled_options
from selfmotion.curves.tracing import trace


@pytest.fixture(scope="module")
def panda():
    arm = sm.load("panda")
    return arm, sample_poses(arm, 1, 0, 0)[0]  # the bench's Panda pose 0 (seed 0)


def test_schedules():
    ros = filter_schedule("franka-ros", {"nullspace_stiffness": 0.0})
    assert ros is not None and ros.gains_start_at_zero and ros.nullspace_start == 20.0
    assert ros.nullspace_target == 0.0 and ros.fraction == 0.005
    # franka-ros2's filter moves only the equilibrium, which the bench's target keeps still; the others have none
    for law in ("franka-ros2", "libfranka", "isaaclab-osc", "robosuite-osc", "torque-min"):
        assert filter_schedule(law, drift_options(law)) is None


def test_schedule_is_the_controllers_own_filter(panda):
    arm, q = panda
    ctl = controller(arm, "franka-ros", target=arm.task(q), posture=q, nullspace_stiffness=0.5,
                     **sampled_options("franka-ros"))
    schedule = filter_schedule("franka-ros", {"nullspace_stiffness": 0.5})
    for cycle in range(300):
        ramp, k_ns = schedule.at(np.array([cycle]))
        assert ctl._K == pytest.approx(ramp[0] * np.repeat([200.0, 10.0], 3), rel=1e-12, abs=1e-12)
        assert ctl._D == pytest.approx(ramp[0] * 2 * np.sqrt(np.repeat([200.0, 10.0], 3)), rel=1e-12, abs=1e-12)
        assert ctl._k_ns == pytest.approx(k_ns[0], rel=1e-12)
        ctl.step(q, np.zeros(arm.n), cycle * 1e-3)


def test_the_torque_is_affine_in_the_filtered_gains(panda):
    """The split the model uses: K, D scale together, k_ns and 2 sqrt(k_ns) enter linearly (and so do the 1-D
    law's coefficients: at k = 9 they are those of k = 0, 1, 4 combined in (k, sqrt k))."""
    arm, q = panda
    zero = np.zeros(6)
    rest = _derivatives(arm, "franka-ros", q, zero, 0.0)
    task = [a - b for a, b in zip(_derivatives(arm, "franka-ros", q, np.repeat([200.0, 10.0], 3), 0.0), rest)]
    null = [a - b for a, b in zip(_derivatives(arm, "franka-ros", q, zero, 1.0), rest)]
    ramp, k = 0.37, 9.0
    # ramp * (K*, D*) are the gains (ramp^2 K*, ramp D*) would not be: build the controller at K = ramp K*, whose
    # D = 2 sqrt(ramp K*) = sqrt(ramp) D*; so compare stiffness and damping parts with their own scalings
    both = _derivatives(arm, "franka-ros", q, ramp * np.repeat([200.0, 10.0], 3), k)
    assert both[0] == pytest.approx(rest[0] + ramp * task[0] + k * null[0], abs=1e-6)
    assert both[1] == pytest.approx(rest[1] + np.sqrt(ramp) * task[1] + np.sqrt(k) * null[1], abs=1e-6)
    window = trace(arm, q, max_length=0.1)
    c = {g: np.array(speed_law_coefficients(arm, window, "franka-ros", control_period=1e-3,
                                            nullspace_stiffness=g).plus) for g in (0.0, 1.0, 4.0, 9.0)}
    spring = (c[4.0] - 2 * c[1.0] + c[0.0]) / 2
    damping = c[1.0] - c[0.0] - spring
    scale = np.abs(c[9.0]).max()
    assert np.abs(c[0.0] + 9 * spring + 3 * damping - c[9.0]).max() < 1e-9 * scale


@pytest.mark.slow
def test_filtered_drift_matches_mujoco_with_the_filter_on(panda):
    """The bench's drift prediction for franka-ros (filter on in MuJoCo, as on the robot) within 2 %, no worse than
    the 1-D law against MuJoCo with the filter off; the 1-D law alone (the bench's prediction before) misses the
    filtered run by more than ten times as much."""
    arm, q = panda
    settings = BenchOptions(drift_time=2.0)
    curve = trace(arm, q)
    u = np.array(curve.kinetics.null_vector[0])
    options = drift_options("franka-ros")
    filtered_run = _simulate(arm, q, 0.1 * u, "franka-ros", 2.0, 1000.0, options, settings, joint_damping=False)
    predicted, note, _, _ = predict_drift(arm, q, curve, "franka-ros", 1000.0, settings)
    assert "per-cycle filter in the prediction" in note
    assert predicted == pytest.approx(filtered_run.speed[-1], rel=0.02)
    one_d, _, _, _ = _predict_drift(arm, q, curve, "franka-ros", 1000.0, settings)
    assert abs(one_d - filtered_run.speed[-1]) > 10 * abs(predicted - filtered_run.speed[-1])
    # the same accuracy as the 1-D law without the filter (the MuJoCo run with no per-cycle option)
    from selfmotion.engines.mujoco import simulate_mujoco
    from selfmotion.simulation.run import build_controller

    plain = simulate_mujoco(arm, q, 0.1 * u, build_controller(arm, q, "franka-ros", None, None, 1.0, options), 2.0,
                            control_rate=1000.0, physics_substeps=2, keep_damping=False, samples=3)
    plain_error = abs(one_d - plain.speed[-1]) / plain.speed[-1]  # 16 % here: unstable self-motion, 0.1 -> 0.28
    assert abs(predicted - filtered_run.speed[-1]) / filtered_run.speed[-1] <= max(0.02, plain_error)


def test_the_filtered_loop_refuses_bad_timing(panda):
    arm, q = panda
    schedule = filter_schedule("franka-ros", {"nullspace_stiffness": 0.0})
    with pytest.raises(sm.errors.InvalidInputError):
        filtered_drift(arm, "franka-ros", q, np.zeros(arm.n), 0.0, 1000.0, schedule)


def test_the_loop_diverges_where_the_sampled_control_check_says_unstable(panda):
    """At 100 Hz Franka's task damping on the Panda's wrist is past the sampled-control limit ``2 / T``: the
    linearized sampled loop grows without bound (no drift number), as the mode's check predicts; at 1 kHz it
    does not."""
    arm, q = panda
    from selfmotion.nullspace import nullspace_mode

    schedule = filter_schedule("franka-ros", {"nullspace_stiffness": 0.0})
    u = trace(arm, q, max_length=0.05).kinetics.null_vector[0]
    slow = filtered_drift(arm, "franka-ros", q, 0.1 * u, 2.0, 100.0, schedule)
    fast = filtered_drift(arm, "franka-ros", q, 0.1 * u, 2.0, 1000.0, schedule)
    assert slow.diverged and np.isnan(slow.final_speed) and not fast.diverged
    assert not nullspace_mode(arm, q, "franka-ros", control_rate=100.0).start_sampled.controller_stable
    assert nullspace_mode(arm, q, "franka-ros", control_rate=1000.0).start_sampled.controller_stable

"""Bench metrics: one case's tests against their premises."""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.bench.metrics import TESTS, run_case
from selfmotion.bench.options import BenchOptions

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def isaaclab_case():
    arm = sm.load("panda")
    options = BenchOptions(drift_time=1.0, settle_cap=3.0)
    return {row.test: row for row in run_case(arm, "isaaclab-osc", 0, READY, options)}


def test_one_case_gives_every_test(isaaclab_case):
    assert tuple(isaaclab_case) == TESTS
    assert all(row.control_rate == 120.0 and row.law == "isaaclab-osc" for row in isaaclab_case.values())


def test_drift_prediction_and_simulation_agree_at_the_ready_pose(isaaclab_case):
    drift = isaaclab_case["drift"]
    # no posture spring and no null-space damping: the elbow keeps roughly its 0.1 rad/s nudge
    assert 0.05 < drift.simulated < 0.2
    assert drift.predicted == pytest.approx(drift.simulated, rel=0.05)


def test_settle_end_and_rate_at_the_ready_pose(isaaclab_case):
    end, settle, rate = isaaclab_case["end"], isaaclab_case["settle"], isaaclab_case["rate"]
    assert end.predicted == pytest.approx(0.0, abs=1e-9)  # the posture is the pose: the elbow returns to it
    assert end.met and abs(end.simulated) <= 0.02 * 0.2
    assert settle.predicted == pytest.approx(settle.simulated, rel=0.15)
    assert rate.predicted == 1.0 and rate.simulated == 1.0 and rate.met
    assert isaaclab_case["min-rate"].predicted < 120.0


def test_coupling_effort_and_margin_are_physical(isaaclab_case):
    assert isaaclab_case["coupling-position"].predicted == 0.0
    assert isaaclab_case["coupling-position"].simulated > 0.0
    effort = isaaclab_case["effort"]
    assert effort.simulated > 0 and effort.predicted == pytest.approx(effort.simulated, rel=0.1)
    margin = isaaclab_case["margin"]
    assert 0 < margin.simulated <= margin.predicted + 0.01


def test_the_static_end_rows_at_the_ready_pose(isaaclab_case):
    """The posture is the pose: the static rest is the pose itself (tip on target), and MuJoCo's last
    configuration, projected on the curve, is within the settle band of it."""
    static, tip = isaaclab_case["end-static"], isaaclab_case["end-tip"]
    assert static.predicted == pytest.approx(0.0, abs=1e-8) and static.met
    assert abs(static.simulated - static.predicted) <= 0.02 * 0.2
    assert tip.predicted < 1e-12 and 0.0 <= tip.simulated < 1e-3


def test_the_drift_prediction_fits_a_window_of_the_case_curve():
    """A decelerating drift stays inside the first window: the whole curve is not fitted, and the prediction is
    the whole curve's to 1e-6 (before: the window was a second trace starting at its own open end, so its path
    'left the curve' at t = 0 and every case fitted the whole curve as well)."""
    from selfmotion.bench.metrics import _predict_drift
    from selfmotion.speedlaws.controller_law import predict_speed, speed_law_coefficients

    arm = sm.load("baxter")
    q = sm.bench.poses.sample_poses(arm, 2, 0, 3)[1]
    settings = BenchOptions()
    curve = sm.trace(arm, q)
    speed, note, path, whole = _predict_drift(arm, q, curve, "libfranka", 1000.0, settings)
    assert not whole and note == ""
    law = speed_law_coefficients(arm, curve, "libfranka", control_period=1e-3)
    reference = predict_speed(law, 0.0, settings.drift_speed, settings.drift_time, samples=51)
    assert speed == pytest.approx(reference.final_speed, rel=1e-6)
    np.testing.assert_allclose(path, reference.arc_length, rtol=0, atol=1e-6)


def test_path_singularity_covers_the_arc_travelled():
    """The smallest singularity measure over the samples a drift path covers: across sigma_0 of a closed curve
    (the samples just below its length included), over a lap every sample."""
    from selfmotion.bench.metrics import path_singularity

    arm = sm.load("panda")
    curve = sm.trace(arm, READY)
    measure, arcs = np.asarray(curve.kinetics.singularity), np.asarray(curve.arc_length)
    assert path_singularity(curve, np.array([0.0, 2 * curve.length])) == pytest.approx(measure.min())
    window = (arcs <= 0.1) | (arcs >= curve.length - 0.1)
    assert path_singularity(curve, np.array([-0.1, 0.1])) == pytest.approx(measure[window].min())
    middle = (arcs >= 1.0) & (arcs <= 1.5)
    assert path_singularity(curve, np.array([1.0, 1.5])) == pytest.approx(measure[middle].min())
    assert np.isnan(path_singularity(curve, np.array([np.nan, 1.0])))

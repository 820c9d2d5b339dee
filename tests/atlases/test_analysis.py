"""One target's row (selfmotion.atlases.analysis): statuses and reasons, aggregates against the curves traced
directly, an invariance, a failing target recorded, a URDF arm's poses."""

from __future__ import annotations

import numpy as np
import pytest

from selfmotion.atlases import analyze_target, atlas
from selfmotion.atlases import results as atlas_module
from selfmotion.curves.tracing import trace_all
from selfmotion.robots.planar import paper_arm

from .support import FAST, TORQUE


def test_statuses_and_reasons(serial, limited_arm):
    radius = np.hypot(serial.table["x"], serial.table["y"])
    status = serial.table["status"]
    assert np.all(status[radius > limited_arm.reach + 1e-9] == "unreachable")
    assert np.all(status[radius < limited_arm.reach - 1e-9] == "ok")
    assert status[-1] == "point"  # (3, 0): the arm stretched out, a single singular configuration
    for row in serial.results:
        assert (row.reason == "") == (row.status == "ok")
    unreachable = [row for row in serial.results if row.status == "unreachable"]
    assert len(unreachable) == 4 and all("reaches the target" in row.reason for row in unreachable)
    assert all(np.isnan(row.length) and row.curves == 0 for row in unreachable)
    point = serial.results[-1]
    assert point.curves == 1 and point.length == 0.0 and np.isnan(point.max_speed)


def test_rows_aggregate_the_traced_curves(serial, limited_arm):
    """Each row against the curves traced directly, and the speed limit recomputed from t (eq 14-17)."""
    for row, target in zip(serial.results, serial.targets):
        if row.status != "ok":
            continue
        curves = trace_all(limited_arm, target, seeds=FAST["seeds"], max_step=FAST["max_step"],
                           max_turn=FAST["max_turn"])
        assert row.curves == len(curves)
        assert row.length == pytest.approx(sum(c.length for c in curves), rel=1e-12)
        assert row.stable_points == sum(len(c.stable_points) for c in curves)
        assert row.unstable_points == sum(len(c.unstable_points) for c in curves)
        torque = np.concatenate([c.kinetics.sustaining_torque for c in curves])
        kappa = np.concatenate([c.kinetics.curvature for c in curves])
        # The curves' refined extremes (see test_curve.py), at or beyond the sample extremes.
        assert row.sustaining_torque_max == max(c.sustaining_torque_range.maximum for c in curves)
        assert row.curvature_max == max(c.curvature_range.maximum for c in curves)
        assert row.curvature_min == min(c.curvature_range.minimum for c in curves)
        sampled_torque, sampled_kappa = np.max(np.linalg.norm(torque, axis=1)), np.max(np.linalg.norm(kappa, axis=1))
        assert sampled_torque <= row.sustaining_torque_max <= sampled_torque * (1 + 1e-2)
        assert sampled_kappa <= row.curvature_max <= sampled_kappa * (1 + 1e-2)
        # Largest |s| with |s^2 t_i| <= tau_i at every sample (no gravity here).
        expected_speed = np.min(np.sqrt(np.min(np.array(TORQUE) / np.abs(torque), axis=1)))
        assert row.max_speed == pytest.approx(expected_speed, rel=1e-12)
        # On every curve travel along +u is unstable exactly where travel along -u is stable.
        assert row.unstable_fraction_plus + row.unstable_fraction_minus == pytest.approx(1.0, abs=1e-12)
        if row.curves == 1:
            assert row.lap_factor_plus * row.lap_factor_minus == pytest.approx(1.0, rel=1e-9)
        assert row.within_limits_fraction == 1.0  # the paper's arm has no position limits


def test_rotating_the_target_about_the_base_changes_nothing(limited_arm):
    """The planar arm's dynamics do not depend on q1: a rotated target has the same curve (an invariance)."""
    target = np.array([1.3, 0.4])
    angle = 2.1
    rotation = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    first, second = (analyze_target(limited_arm, t, atlas_module.AtlasOptions(**FAST)) for t in (target, rotation @ target))
    assert first.status == second.status == "ok"
    assert (first.curves, first.stable_points, first.unstable_points) == \
        (second.curves, second.stable_points, second.unstable_points)
    assert first.length == pytest.approx(second.length, rel=1e-7)
    # Extremes over samples: the samples fall at other arc lengths on the rotated curve.
    for name in ("curvature_min", "curvature_max", "sustaining_torque_max", "max_speed"):
        assert getattr(first, name) == pytest.approx(getattr(second, name), rel=1e-3), name


class FailingArm:
    """The paper's arm, except that any target with x < -2 makes the task error raise (a bug, not a user error)."""

    def __init__(self) -> None:
        self._arm = paper_arm()

    def __getattr__(self, name):
        return getattr(self._arm, name)

    def task_error(self, q, target):
        if target[0] < -2.0:
            raise RuntimeError("simulated failure")
        return self._arm.task_error(q, target)


def test_a_failing_target_is_recorded_and_the_rest_go_on():
    arm = FailingArm()
    targets = np.array([[2.0, 0.0], [-2.5, 0.0], [0.5, 0.5], [9.0, 0.0]])
    result = atlas(arm, targets, executor="serial", progress=False, chunk_size=2, **FAST)
    assert [row.status for row in result.results] == ["ok", "error: RuntimeError", "ok", "unreachable"]
    assert result.results[1].reason == "simulated failure"


def test_panda_pose_atlas():
    """A URDF arm: the pose of a configuration is reachable; one far away is not."""
    from selfmotion.robots.catalog import load

    arm = load("panda")
    reachable = arm.task(np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.7]))
    far = reachable.copy()
    far[:3, 3] = [3.0, 0.0, 0.5]
    result = atlas(arm, np.stack([reachable, far]), executor="serial", progress=False, seeds=3, max_step=0.05,
                   max_turn=0.05)
    assert [row.status for row in result.results] == ["ok", "unreachable"]
    assert result.results[0].curves >= 1 and result.results[0].length > 0
    assert 0.0 <= result.results[0].within_limits_fraction <= 1.0
    assert result.columns[1:7] == ("x", "y", "z", "roll", "pitch", "yaw")

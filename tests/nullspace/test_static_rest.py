"""The full static model of a controller's rest: against MuJoCo's final configuration (a soft task lets the tip
sag), the identity of the dynamically consistent projector (no sag), and the mode's warning."""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.engines.mujoco import simulate_mujoco
from selfmotion.nullspace import nullspace_mode
from selfmotion.nullspace.static_rest import project, static_rest
from selfmotion.simulation.run import build_controller
from selfmotion.curves.tracing import trace

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
POSTURE = READY + np.array([0.3, 0.0, 0.3, 0.0, 0.3, 0.0, 0.0])  # far from the curve: a large posture torque


@pytest.fixture(scope="module")
def panda():
    arm = sm.load("panda")
    return arm, trace(arm, READY)


def test_the_soft_task_sags_as_mujoco_does(panda):
    arm, curve = panda
    mode = nullspace_mode(arm, curve, "franka-ros2", posture=POSTURE)
    stable = mode.modes[0]
    assert stable.rest_tip_offset > 0.01 and "the tip sags" in stable.task_warning
    ctl = build_controller(arm, READY, "franka-ros2", None, None, 1.0, {"posture": POSTURE})
    rest = static_rest(arm, ctl, curve, stable.equilibrium.q, arm.task(READY))
    assert rest.converged and rest.tip_offset == pytest.approx(stable.rest_tip_offset, rel=1e-9)
    # MuJoCo (no per-cycle option) started at the static rest stays there; started at the 1-D equilibrium
    # (on the curve, tip on target) it does not: that is not the closed loop's rest
    held = simulate_mujoco(arm, rest.q, np.zeros(arm.n), ctl, 1.0, control_rate=1000.0, physics_substeps=2,
                           keep_damping=False, samples=3)
    assert held.status == "completed" and np.max(held.speed) < 1e-9
    assert np.max(np.abs(held.q[-1] - rest.q)) < 1e-9
    moved = simulate_mujoco(arm, stable.equilibrium.q, np.zeros(arm.n), ctl, 1.0, control_rate=1000.0,
                            physics_substeps=2, keep_damping=False, samples=3)
    assert np.max(moved.speed) > 1e-2
    final = project(arm, curve, rest.q, arm.task(READY))
    assert final.tip_offset == pytest.approx(rest.tip_offset, rel=1e-12) and final.off_curve > 0.1


def test_the_dynamically_consistent_projector_holds_the_tip_at_rest(panda):
    arm, curve = panda
    stable = nullspace_mode(arm, curve, "robosuite-osc", posture=POSTURE).modes[0]
    assert stable.rest_tip_offset < 1e-9 and stable.task_warning is None


def test_a_posture_callable_has_no_task_to_sag(panda):
    arm, curve = panda
    mode = nullspace_mode(arm, curve, lambda q, qd: 5.0 * (POSTURE - q) - 2.0 * qd)
    assert all(np.isnan(m.rest_tip_offset) and m.task_warning is None for m in mode.modes)


def test_project_finds_a_point_of_the_curve(panda):
    arm, curve = panda
    sigma = 0.37 * curve.length
    found = project(arm, curve, curve.configuration_at(sigma), arm.task(READY))
    assert found.arc_length == pytest.approx(sigma, abs=1e-6) and found.off_curve < 1e-8
    assert found.tip_offset < 1e-8


def test_the_mode_solves_the_static_rest_only_when_its_offsets_are_read(panda, monkeypatch):
    """nullspace_mode leaves the full static solve to the first read of task_warning (the bench never reads
    it): the same warning and offsets as the eager solve, solved once."""
    from selfmotion.nullspace import mode as mode_module

    arm, curve = panda
    calls = []
    solve = mode_module.static_rest
    monkeypatch.setattr(mode_module, "static_rest", lambda *a, **k: calls.append(1) or solve(*a, **k))
    mode = nullspace_mode(arm, curve, "franka-ros2", posture=POSTURE)
    assert calls == []
    stable = mode.modes[0]
    assert "the tip sags" in stable.task_warning and len(calls) == 1
    assert stable.rest_tip_offset > 0.01 and len(calls) == 1  # kept, not solved again
    ctl = build_controller(arm, READY, "franka-ros2", None, None, 1.0, {"posture": POSTURE})
    rest = static_rest(arm, ctl, curve, stable.equilibrium.q, arm.task(READY), locate=False)
    assert stable.rest_tip_offset == rest.tip_offset and stable.rest_orientation_offset == rest.orientation_offset
    summary = stable.summary()
    assert summary["task_warning"] == stable.task_warning and summary["rest_tip_offset"] == rest.tip_offset
    assert "rest_offsets" not in summary

"""The null-space law a controller reports is the one its torque contains: ``u^T tau = u^T (tau_0 + tau_comp)``."""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.kinematics.linalg import oriented_null_vector

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


@pytest.mark.parametrize("scheme", ["cartesian-impedance", "operational-space"])
def test_the_self_motion_mode_sees_exactly_the_reported_posture_law(panda, scheme):
    rng = np.random.default_rng(4)
    posture = READY + rng.uniform(-0.3, 0.3, 7)
    ctl = sm.controller(panda, scheme, nullspace_stiffness=3.0, nullspace_damping=0.7, posture=posture,
                        target=panda.task(READY))
    law = ctl.nullspace_law
    assert law.posture_kind == "joint-spring" and law.compensates_gravity
    np.testing.assert_array_equal(law.posture, posture)
    for _ in range(5):
        q = READY + rng.uniform(-0.05, 0.05, 7)
        qd = rng.uniform(-0.3, 0.3, 7)
        tau = ctl.step(q, qd, 0.0)
        u = oriented_null_vector(panda.jacobian(q))
        compensation = panda.gravity(q) + (panda.coriolis(q, qd) if law.compensates_coriolis else 0.0)
        expected = u @ (law.posture_torque(q, qd) + compensation)
        # The task force and (for OSC) Khatib's task-space Coriolis force J^T mu are invisible along u.
        assert u @ tau == pytest.approx(expected, abs=1e-9 * max(1.0, np.abs(tau).max()))


PRESET_OPTIONS = {"franka-ros": {"nullspace_stiffness": 3.0}, "franka-ros2": {"nullspace_stiffness": 3.0},
                  "libfranka": {}, "robosuite-osc": {"nullspace_kp": 7.0},
                  "isaaclab-osc": {"nullspace_control": "position", "inertial_dynamics_decoupling": True}}
CORIOLIS_COMPENSATED = {"franka-ros", "franka-ros2", "libfranka", "robosuite-osc"}


@pytest.mark.parametrize("preset", sorted(PRESET_OPTIONS))
def test_every_preset_reports_the_posture_law_its_torque_contains(panda, preset):
    """u^T tau = u^T (tau_0 + g + c) for the presets too, with the mass-weighted law of robosuite (tau_0 = H ...)
    (IsaacLab's too) and none at all for libfranka; the projector (damped, dynamically consistent) is invisible along u."""
    assert set(PRESET_OPTIONS) == set(sm.controllers.PRESETS)
    rng = np.random.default_rng(5)
    posture = READY + rng.uniform(-0.3, 0.3, 7)
    ctl = sm.controller(panda, preset, posture=posture, target=panda.task(READY), **PRESET_OPTIONS[preset])
    law = ctl.nullspace_law
    expected_kind = {"libfranka": "none", "robosuite-osc": "mass-weighted"}.get(preset, "joint-spring")
    expected_kind = "mass-weighted" if preset == "isaaclab-osc" else expected_kind
    assert law.posture_kind == expected_kind and law.compensates_gravity
    assert law.compensates_coriolis == (preset in CORIOLIS_COMPENSATED)
    if expected_kind != "none":
        np.testing.assert_array_equal(law.posture, posture)
    for _ in range(5):
        q = READY + rng.uniform(-0.05, 0.05, 7)
        qd = rng.uniform(-0.3, 0.3, 7)
        tau = ctl.step(q, qd, 0.0)
        u = oriented_null_vector(panda.jacobian(q))
        compensation = panda.gravity(q) + (panda.coriolis(q, qd) if law.compensates_coriolis else 0.0)
        expected = u @ (law.posture_torque(q, qd, panda.inertia(q)) + compensation)
        assert u @ tau == pytest.approx(expected, abs=1e-9 * max(1.0, np.abs(tau).max()))


def test_the_mass_weighted_law_needs_the_inertia():
    from selfmotion.controllers.nullspace_law import NullspaceLaw

    law = NullspaceLaw("mass-weighted", np.full(2, 10.0), np.full(2, 2.0), np.zeros(2), "kinematic", 0.0, True, True)
    H = np.array([[2.0, 0.5], [0.5, 1.0]])
    q, qd = np.array([0.1, -0.2]), np.array([0.3, 0.0])
    np.testing.assert_allclose(law.posture_torque(q, qd, H), H @ (10.0 * (0 - q) - 2.0 * qd))
    with pytest.raises(ValueError, match="inertia"):
        law.posture_torque(q, qd)

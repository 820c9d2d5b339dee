"""Controller step objects: the paper's schemes equal selfmotion.kinematics.schemes to 1e-12; the torque laws do what
their equations say (task force of the impedance spring, exact task acceleration of operational-space control,
projectors that keep the null-space torque out of the task)."""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion
from selfmotion.kinematics import schemes
from selfmotion.controllers import CONTROLLERS, PAPER_SCHEMES, PRESETS, controller
from selfmotion.errors import InvalidInputError, SingularConfigurationError
from selfmotion.robots.planar import paper_arm

ARM = paper_arm()
RNG = np.random.default_rng(7)


@pytest.fixture(scope="module")
def panda():
    return selfmotion.load("panda")


def _states(arm, count=5):
    q0 = np.zeros(arm.n) if arm.n == 3 else np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    for _ in range(count):
        yield q0 + RNG.uniform(-0.4, 0.4, arm.n), RNG.normal(size=arm.n)


@pytest.mark.parametrize("scheme", PAPER_SCHEMES)
@pytest.mark.parametrize("robot", ["planar3", "panda"])
def test_paper_schemes_match_the_schemes_module(scheme, robot, panda):
    arm = ARM if robot == "planar3" else panda
    for q, qd in _states(arm):
        q_target = q + RNG.uniform(-0.02, 0.02, arm.n)
        target = arm.task(q_target)
        ctl = controller(arm, scheme, target=target, feedback_gains=(50.0, 10.0), damping=0.7)
        tau = ctl.step(q, qd, 0.3)
        xdd = 10.0 * (0.0 - arm.jacobian(q) @ qd) + 50.0 * arm.task_error(q, target)
        expected = schemes.acceleration_scheme(scheme, damping=0.7)(arm, q, qd, xdd)
        scale = max(1.0, float(np.abs(expected.torque).max()))
        np.testing.assert_allclose(tau, expected.torque, rtol=0, atol=1e-12 * scale)
        np.testing.assert_allclose(ctl.last_qdd, expected.acceleration, rtol=0,
                                   atol=1e-12 * max(1.0, float(np.abs(expected.acceleration).max())))


def test_hold_at_first_call_and_reset():
    q, qd = np.array([-1.0, 2.0, -1.0]), np.array([0.1, -0.2, 0.3])
    ctl = controller(ARM, "pseudoinverse", feedback_gains=(100.0, 0.0))
    ctl.step(q, qd, 0.0)
    moved = q + np.array([0.05, 0.0, 0.0])
    ctl.step(moved, qd, 0.001)  # held at x(q): feedback pulls back
    expected = schemes.minimum_norm_acceleration(ARM, moved, qd, 100.0 * ARM.task_error(moved, ARM.task(q)))
    np.testing.assert_allclose(ctl.last_qdd, expected.acceleration, atol=1e-12)
    ctl.reset()
    ctl.step(moved, qd, 0.0)  # now held at x(moved): no correction
    expected = schemes.minimum_norm_acceleration(ARM, moved, qd, np.zeros(2))
    np.testing.assert_allclose(ctl.last_qdd, expected.acceleration, atol=1e-12)


def test_impedance_spring_pulls_the_tip_to_the_target_with_franka_signs(panda):
    """At rest, the task force (J+)^T (tau - g) is K (x_d - x) (Franka: -K e, e = x - x_d)."""
    q = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
    target = panda.task(q).copy()
    target[:3, 3] += [0.01, -0.02, 0.005]
    ctl = controller(panda, "cartesian-impedance", target=target, stiffness=(300.0, 20.0), nullspace_stiffness=0.0)
    tau = ctl.step(q, np.zeros(7), 0.0)
    J = panda.jacobian(q)
    force = np.linalg.pinv(J).T @ (tau - panda.gravity(q))
    np.testing.assert_allclose(force[:3], 300.0 * np.array([0.01, -0.02, 0.005]), atol=1e-9)
    np.testing.assert_allclose(force[3:], 0.0, atol=1e-9)
    # a rotated target: the moment is K_rot times the rotation vector from current to desired (world axes)
    from scipy.spatial.transform import Rotation
    rotated = panda.task(q).copy()
    rotated[:3, :3] = Rotation.from_rotvec([0.0, 0.0, 0.03]).as_matrix() @ rotated[:3, :3]
    ctl = controller(panda, "cartesian-impedance", target=rotated, stiffness=(300.0, 20.0))
    force = np.linalg.pinv(J).T @ (ctl.step(q, np.zeros(7), 0.0) - panda.gravity(q))
    np.testing.assert_allclose(force, [0, 0, 0, 0, 0, 20.0 * 0.03], atol=1e-9)


def test_impedance_damping_and_compensation_terms(panda):
    q, qd = np.array([0.1, -0.3, 0.2, -2.2, 0.1, 2.0, 0.8]), RNG.normal(size=7)
    options = dict(target=panda.task(q), stiffness=100.0, task_damping=7.0, nullspace_stiffness=4.0,
                   nullspace_damping=0.5, posture=q + 0.1)
    full = controller(panda, "cartesian-impedance", **options).step(q, qd, 0.0)
    bare = controller(panda, "cartesian-impedance", compensate_coriolis=False, compensate_gravity=False,
                      **options).step(q, qd, 0.0)
    np.testing.assert_allclose(full - bare, panda.coriolis(q, qd) + panda.gravity(q), atol=1e-10)
    J = panda.jacobian(q)
    P = np.eye(7) - J.T @ np.linalg.pinv(J).T
    expected = J.T @ (-7.0 * (J @ qd)) + P @ (4.0 * 0.1 * np.ones(7) - 0.5 * qd)
    np.testing.assert_allclose(bare, expected, atol=1e-10)
    np.testing.assert_allclose(np.linalg.pinv(J).T @ (P @ RNG.normal(size=7)), 0.0, atol=1e-10)


def test_operational_space_task_acceleration_is_exact_whatever_the_posture_torque(panda):
    q, qd = np.array([0.1, -0.3, 0.2, -2.2, 0.1, 2.0, 0.8]), RNG.normal(size=7)
    target = panda.task(q + 0.01)
    for stiffness in (0.0, 25.0):
        ctl = controller(panda, "operational-space", target=target, stiffness=100.0, task_damping=20.0,
                         nullspace_stiffness=stiffness, posture=q + 0.3)
        ctl.step(q, qd, 0.0)
        task_acceleration = panda.jacobian(q) @ ctl.last_qdd + panda.bias_acceleration(q, qd)
        wanted = 100.0 * panda.task_error(q, target) - 20.0 * (panda.jacobian(q) @ qd)
        np.testing.assert_allclose(task_acceleration, wanted, atol=1e-9)


def test_last_qdd_is_the_forward_dynamics_of_the_torque(panda):
    q, qd = np.array([0.1, -0.3, 0.2, -2.2, 0.1, 2.0, 0.8]), RNG.normal(size=7)
    for name in ("cartesian-impedance", "operational-space"):
        ctl = controller(panda, name, nullspace_stiffness=3.0, posture=q - 0.2)
        tau = ctl.step(q, qd, 0.0)
        np.testing.assert_allclose(panda.rnea(q, qd, ctl.last_qdd), tau, atol=1e-9)


def test_bad_options_and_singular_operational_space():
    with pytest.raises(InvalidInputError, match="unknown controller"):
        controller(ARM, "pd")
    with pytest.raises(InvalidInputError, match="unknown: stiffness"):
        controller(ARM, "torque-min", stiffness=3.0)
    with pytest.raises(InvalidInputError, match="stiffness"):
        controller(ARM, "cartesian-impedance", stiffness=-1.0)
    with pytest.raises(InvalidInputError, match="posture"):
        controller(ARM, "operational-space", posture=[1.0, 2.0])
    stretched = np.zeros(3)
    with pytest.raises(SingularConfigurationError):
        controller(ARM, "operational-space").step(stretched, np.zeros(3), 0.0)
    with pytest.raises(SingularConfigurationError):
        controller(ARM, "torque-min").step(stretched, np.zeros(3), 0.0)
    assert set(PAPER_SCHEMES) == set(schemes.SCHEMES) and len(CONTROLLERS) == 7 + len(PRESETS)


def test_franka_damped_projector_option(panda):
    """projector_damping = 0.2 is Franka's pseudoInverse: (J^T)# = (J J^T + 0.04 I)^-1 J; 0 is the exact projector."""
    q, qd = np.array([0.1, -0.3, 0.2, -2.2, 0.1, 2.0, 0.8]), RNG.normal(size=7)
    options = dict(target=panda.task(q), nullspace_stiffness=4.0, nullspace_damping=0.5, posture=q + 0.1,
                   compensate_coriolis=False, compensate_gravity=False, task_damping=0.0)
    J = panda.jacobian(q)
    tau0 = 4.0 * 0.1 * np.ones(7) - 0.5 * qd
    for damping in (0.0, 0.2):
        tau = controller(panda, "cartesian-impedance", projector_damping=damping, **options).step(q, qd, 0.0)
        jt_pinv = np.linalg.inv(J @ J.T + damping ** 2 * np.eye(6)) @ J
        np.testing.assert_allclose(tau, tau0 - J.T @ (jt_pinv @ tau0), atol=1e-10)


@pytest.mark.parametrize("name", ["cartesian-impedance", "operational-space"])
@pytest.mark.parametrize("robot", ["planar3", "panda"])
def test_the_compiled_torque_laws_equal_their_numpy_path(name, robot, panda, monkeypatch):
    """The one-call kernels of impedance and operational-space control against the NumPy/LAPACK code they replace
    (taken where a kernel declines: forced here), with every option that changes the law."""
    import sys

    arm = ARM if robot == "planar3" else panda
    module = sys.modules[f"selfmotion.controllers.{'impedance' if name == 'cartesian-impedance' else 'operational_space'}"]
    kernel = "impedance_step" if name == "cartesian-impedance" else "operational_space_step"
    extra = {"projector_damping": 0.2} if name == "cartesian-impedance" else {}
    for coriolis in (True, False):
        for gravity in (True, False):
            options = dict(nullspace_stiffness=5.0, compensate_coriolis=coriolis, compensate_gravity=gravity, **extra)
            for q, qd in _states(arm, 3):
                target = arm.task(q + RNG.uniform(-0.02, 0.02, arm.n))
                compiled = controller(arm, name, target=target, posture=q + 0.1, **options)
                tau = compiled.step(q, qd, 0.0)
                with monkeypatch.context() as patch:
                    patch.setattr(module, kernel, lambda *args: 1)
                    reference = controller(arm, name, target=target, posture=q + 0.1, **options)
                    expected = reference.step(q, qd, 0.0)
                scale = max(1.0, float(np.abs(expected).max()))
                np.testing.assert_allclose(tau, expected, rtol=0, atol=1e-12 * scale)
                np.testing.assert_allclose(compiled.last_qdd, reference.last_qdd, rtol=0,
                                           atol=1e-11 * max(1.0, float(np.abs(reference.last_qdd).max())))

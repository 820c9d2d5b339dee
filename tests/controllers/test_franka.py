"""The Franka presets against NumPy re-implementations written here from the files' own text.

Each reference below transcribes one update function line by line: Eigen's ``Quaterniond(Matrix3d)``
(the trace / largest-diagonal branches of ``quaternion_assign_impl``), the quaternion product and inverse,
the hemisphere flip, ``pseudoInverse`` of ``pseudo_inversion.h`` (a full SVD of ``J^T`` with each singular
value ``s -> s / (s^2 + 0.2^2)``), ``saturateTorqueRate``'s loop, the first-order filter and Eigen's
``slerp``. Pinocchio gives only the model terms libfranka's ``Model`` would (``zeroJacobian``, ``coriolis``,
``O_T_EE``, gravity). Nothing here imports ``selfmotion.controllers``' helpers. The C++ libraries are not
importable from Python, so there is no library-to-library comparison.

States: 50 random Panda states around the ready pose (q +- 0.3 rad, qd +- 0.5 rad/s), targets offset from
the tip by up to 5 cm and 0.5 rad, random gains; torques agree to 1e-10 relative.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import selfmotion as sm

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
COUNT = 50


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


# -- Eigen, transcribed -------------------------------------------------------------------------------
def eigen_quaternion(m):
    """Eigen's Quaterniond(Matrix3d): returns (x, y, z, w)."""
    q = np.zeros(4)  # x, y, z, w
    t = m[0, 0] + m[1, 1] + m[2, 2]
    if t > 0:
        t = np.sqrt(t + 1.0)
        q[3] = 0.5 * t
        t = 0.5 / t
        q[0] = (m[2, 1] - m[1, 2]) * t
        q[1] = (m[0, 2] - m[2, 0]) * t
        q[2] = (m[1, 0] - m[0, 1]) * t
    else:
        i = 0
        if m[1, 1] > m[0, 0]:
            i = 1
        if m[2, 2] > m[i, i]:
            i = 2
        j = (i + 1) % 3
        k = (j + 1) % 3
        t = np.sqrt(m[i, i] - m[j, j] - m[k, k] + 1.0)
        q[i] = 0.5 * t
        t = 0.5 / t
        q[3] = (m[k, j] - m[j, k]) * t
        q[j] = (m[j, i] + m[i, j]) * t
        q[k] = (m[k, i] + m[i, k]) * t
    return q


def eigen_product(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by + ay * bw + az * bx - ax * bz,
                     aw * bz + az * bw + ax * by - ay * bx,
                     aw * bw - ax * bx - ay * by - az * bz])


def eigen_inverse(a):
    return np.array([-a[0], -a[1], -a[2], a[3]]) / (a @ a)


def eigen_slerp(this, t, other):
    d = this @ other
    abs_d = abs(d)
    if abs_d >= 1.0 - 1e-12:
        scale0, scale1 = 1.0 - t, t
    else:
        theta = np.arccos(abs_d)
        sin_theta = np.sin(theta)
        scale0 = np.sin((1.0 - t) * theta) / sin_theta
        scale1 = np.sin(t * theta) / sin_theta
    if d < 0:
        scale1 = -scale1
    return scale0 * this + scale1 * other


def eigen_rotation(q):
    return pin.Quaternion(q[3], q[0], q[1], q[2]).normalized().toRotationMatrix()


def pseudo_inverse(M, damped=True):
    """pseudo_inversion.h: V S^T U^T with S_ii = s_i / (s_i^2 + lambda^2), full U and V."""
    lam = 0.2 if damped else 0.0
    U, s, Vt = np.linalg.svd(M, full_matrices=True)
    S = np.zeros_like(M)
    for i in range(s.size):
        S[i, i] = s[i] / (s[i] * s[i] + lam * lam)
    return Vt.T @ S.T @ U.T


# -- libfranka's model, from Pinocchio ----------------------------------------------------------------
def robot_state(arm, q, qd):
    model, data, frame = arm.model, arm.model.createData(), arm.tip_frame_id
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    jacobian = pin.getFrameJacobian(model, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    gravity = pin.computeGeneralizedGravity(model, data, q)
    coriolis = pin.nonLinearEffects(model, data, q, qd) - gravity
    return jacobian, coriolis, gravity, data.oMf[frame].homogeneous


def franka_update(arm, q, qd, position_d, orientation_d, K, D, k_ns, q_ns):
    """CartesianImpedanceExampleController::update (franka_ros; franka_ros2 the same law), tau_d."""
    jacobian, coriolis, _, transform = robot_state(arm, q, qd)
    position = transform[:3, 3]
    orientation = eigen_quaternion(transform[:3, :3])
    error = np.zeros(6)
    error[:3] = position - position_d
    if orientation_d @ orientation < 0.0:
        orientation = -orientation
    error_quaternion = eigen_product(eigen_inverse(orientation), orientation_d)
    error[3:] = error_quaternion[:3]
    error[3:] = -transform[:3, :3] @ error[3:]
    tau_task = jacobian.T @ (-K @ error - D @ (jacobian @ qd))
    if k_ns is None:  # libfranka's example: tau_d = tau_task + coriolis
        return tau_task + coriolis
    pinv = pseudo_inverse(jacobian.T)
    tau_nullspace = (np.eye(7) - jacobian.T @ pinv) @ (k_ns * (q_ns - q) - (2.0 * np.sqrt(k_ns)) * qd)
    return tau_task + tau_nullspace + coriolis


def gains(k_t, k_r):
    K = np.diag([k_t] * 3 + [k_r] * 3)
    D = np.diag([2.0 * np.sqrt(k_t)] * 3 + [2.0 * np.sqrt(k_r)] * 3)
    return K, D


def random_case(arm, rng):
    q = READY + rng.uniform(-0.3, 0.3, 7)
    qd = rng.uniform(-0.5, 0.5, 7)
    tip = arm.task(q)
    axis = rng.normal(size=3)
    offset = pin.exp3(axis / np.linalg.norm(axis) * rng.uniform(0.0, 0.5))
    target = np.eye(4)
    target[:3, :3] = offset @ tip[:3, :3]
    target[:3, 3] = tip[:3, 3] + rng.uniform(-1, 1, 3) * 0.05 / np.sqrt(3)
    return q, qd, target


def close(a, b):
    return np.abs(a - b).max() <= 1e-10 * max(1.0, np.abs(b).max())


@pytest.mark.parametrize("preset", ["franka-ros", "franka-ros2", "libfranka"])
def test_each_franka_preset_is_its_file_on_random_states(panda, preset):
    rng = np.random.default_rng({"franka-ros": 1, "franka-ros2": 2, "libfranka": 3}[preset])
    for _ in range(COUNT):
        q, qd, target = random_case(panda, rng)
        k_t, k_r, k_ns = rng.uniform(50, 400), rng.uniform(5, 30), rng.uniform(0, 30)
        posture = READY + rng.uniform(-0.3, 0.3, 7)
        options = {"stiffness": (k_t, k_r)}
        if preset != "libfranka":
            options.update(nullspace_stiffness=k_ns, posture=posture)
        ctl = sm.controller(panda, preset, target=target, **options)
        tau = ctl.step(q, qd, 0.0)
        K, D = gains(k_t, k_r)
        expected = franka_update(panda, q, qd, target[:3, 3], eigen_quaternion(target[:3, :3]), K, D,
                                 None if preset == "libfranka" else k_ns, posture)
        gravity = robot_state(panda, q, qd)[2]
        assert close(ctl.command_torque(), expected), preset
        assert close(tau, expected + gravity), "step() is the torque the joints feel: the command plus g"


@pytest.mark.parametrize("preset,k_t,k_ns", [("franka-ros", 200.0, 0.5), ("franka-ros2", 150.0, 20.0),
                                             ("libfranka", 150.0, None)])
def test_the_defaults_are_the_files(panda, preset, k_t, k_ns):
    rng = np.random.default_rng(9)
    q, qd, target = random_case(panda, rng)
    ctl = sm.controller(panda, preset, target=target, **({} if preset == "libfranka" else {"posture": READY}))
    K, D = gains(k_t, 10.0)
    expected = franka_update(panda, q, qd, target[:3, 3], eigen_quaternion(target[:3, :3]), K, D, k_ns, READY)
    assert close(ctl.step(q, qd, 0.0) - robot_state(panda, q, qd)[2], expected)


def test_franka_ros_with_its_torque_rate_saturation_and_filter_over_cycles(panda):
    """The whole ROS 1 update loop: K = D = 0 and k_ns = 20 at start, saturateTorqueRate against the last tau_d
    (tau_J_d), then the filter (gains, position, slerp) after each command, against a fixed equilibrium target."""
    rng = np.random.default_rng(5)
    q0 = READY + rng.uniform(-0.2, 0.2, 7)
    _, _, target = random_case(panda, rng)
    ctl = sm.controller(panda, "franka-ros", target=target, nullspace_stiffness=3.0, posture=READY,
                        delta_tau_max=1.0, filter_params=0.005)
    K_target, D_target = gains(200.0, 10.0)
    K, D, k_ns = np.zeros((6, 6)), np.zeros((6, 6)), 20.0
    position_d = orientation_d = None
    position_d_target, orientation_d_target = target[:3, 3], eigen_quaternion(target[:3, :3])
    tau_J_d = np.zeros(7)
    saturated = 0
    for cycle in range(COUNT):
        q = q0 + rng.uniform(-0.02, 0.02, 7)
        qd = rng.uniform(-0.5, 0.5, 7)
        if position_d is None:  # starting(): the equilibrium is the tip's pose when the controller starts
            start = panda.task(q)
            position_d, orientation_d = start[:3, 3].copy(), eigen_quaternion(start[:3, :3])
        tau_d = franka_update(panda, q, qd, position_d, orientation_d, K, D, k_ns, READY)
        saturated_tau = np.empty(7)
        for i in range(7):
            difference = tau_d[i] - tau_J_d[i]
            saturated_tau[i] = tau_J_d[i] + max(min(difference, 1.0), -1.0)
        saturated += int(np.any(saturated_tau != tau_d))
        tau = ctl.step(q, qd, cycle * 1e-3)
        assert close(ctl.command_torque(), saturated_tau), cycle
        assert close(tau, saturated_tau + robot_state(panda, q, qd)[2]), cycle
        tau_J_d = saturated_tau
        K = 0.005 * K_target + 0.995 * K
        D = 0.005 * D_target + 0.995 * D
        k_ns = 0.005 * 3.0 + 0.995 * k_ns
        position_d = 0.005 * position_d_target + 0.995 * position_d
        orientation_d = eigen_slerp(orientation_d, 0.005, orientation_d_target)
    assert saturated > 5, "the saturation was exercised"
    law = ctl.nullspace_law
    assert law.stiffness[0] == pytest.approx(k_ns, rel=1e-12) and law.projector_damping == 0.2


def test_franka_ros2_filter_moves_the_equilibrium_but_not_the_gains(panda):
    rng = np.random.default_rng(6)
    q0 = READY + rng.uniform(-0.2, 0.2, 7)
    _, _, target = random_case(panda, rng)
    ctl = sm.controller(panda, "franka-ros2", target=target, posture=READY, filter_params=0.005)
    K, D = gains(150.0, 10.0)
    position_d = orientation_d = None
    for cycle in range(20):
        q, qd = q0 + rng.uniform(-0.02, 0.02, 7), rng.uniform(-0.5, 0.5, 7)
        if position_d is None:  # on_activate(): the equilibrium is the tip's pose at activation
            start = panda.task(q)
            position_d, orientation_d = start[:3, 3].copy(), eigen_quaternion(start[:3, :3])
        expected = franka_update(panda, q, qd, position_d, orientation_d, K, D, 20.0, READY)
        ctl.step(q, qd, cycle * 1e-3)
        assert close(ctl.command_torque(), expected), cycle
        position_d = 0.005 * target[:3, 3] + 0.995 * position_d
        target_quaternion = eigen_quaternion(target[:3, :3])
        if orientation_d @ target_quaternion < 0.0:
            orientation_d = -orientation_d
        orientation_d = eigen_slerp(orientation_d, 0.005, target_quaternion)
        orientation_d /= np.linalg.norm(orientation_d)


def test_franka_options_are_per_preset(panda):
    with pytest.raises(sm.InvalidInputError, match="libfranka takes the options task, target, stiffness, posture"):
        sm.controller(panda, "libfranka", nullspace_stiffness=1.0)
    with pytest.raises(sm.InvalidInputError, match="unknown: delta_tau_max"):
        sm.controller(panda, "franka-ros2", delta_tau_max=1.0)
    with pytest.raises(sm.InvalidInputError, match="m = 6"):
        sm.controller(sm.load("planar3"), "franka-ros")
    with pytest.raises(sm.InvalidInputError, match="filter_params"):
        sm.controller(panda, "franka-ros", filter_params=2.0)


def test_cartesian_impedance_with_frankas_four_settings_is_franka_ros(panda):
    """The textbook law with the quaternion error, lambda = 0.2, k_ns = 0.5 and no g is franka_ros's file."""
    rng = np.random.default_rng(8)
    for _ in range(10):
        q, qd, target = random_case(panda, rng)
        general = sm.controller(panda, "cartesian-impedance", target=target, orientation_error="quaternion",
                                projector_damping=0.2, nullspace_stiffness=0.5, posture=READY,
                                compensate_gravity=False)
        K, D = gains(200.0, 10.0)
        expected = franka_update(panda, q, qd, target[:3, 3], eigen_quaternion(target[:3, :3]), K, D, 0.5, READY)
        assert close(general.step(q, qd, 0.0), expected)
        log = sm.controller(panda, "cartesian-impedance", target=target, projector_damping=0.2,
                            nullspace_stiffness=0.5, posture=READY, compensate_gravity=False)
        assert not close(log.step(q, qd, 0.0), expected), "log3 is not Franka's error away from the target"
    with pytest.raises(sm.InvalidInputError, match="orientation_error must be one of log, quaternion"):
        sm.controller(panda, "cartesian-impedance", orientation_error="euler")


def test_franka_ros2_demo_motion_is_update_motion_target(panda):
    """The file's updateMotionTarget (elapsed_time_ += period; a 0.1 m arc) then the filter toward it, per cycle."""
    rng = np.random.default_rng(12)
    q0 = READY + rng.uniform(-0.1, 0.1, 7)
    ctl = sm.controller(panda, "franka-ros2", posture=READY, filter_params=0.005, demo_motion=True)
    K, D = gains(150.0, 10.0)
    period, elapsed_time = 1e-3, 0.0
    position_d = orientation_d = None
    for cycle in range(COUNT):
        q, qd = q0 + rng.uniform(-0.02, 0.02, 7), rng.uniform(-0.5, 0.5, 7)
        if position_d is None:
            start = panda.task(q)
            initial_position, position_d = start[:3, 3].copy(), start[:3, 3].copy()
            orientation_d = target_orientation = eigen_quaternion(start[:3, :3])
        elapsed_time += period
        angle = np.pi / 4.0 * (1 - np.cos(np.pi / 5.0 * elapsed_time))
        target_position = initial_position + np.array([0.1 * np.sin(angle), 0.0, 0.1 * (np.cos(angle) - 1)])
        expected = franka_update(panda, q, qd, position_d, orientation_d, K, D, 20.0, READY)
        ctl.step(q, qd, elapsed_time)  # the file's clock: the periods summed, one ahead of a loop's t
        assert close(ctl.command_torque(), expected), cycle
        position_d = 0.005 * target_position + 0.995 * position_d
        orientation_d = eigen_slerp(orientation_d, 0.005, target_orientation)
    assert np.linalg.norm(position_d - initial_position) > 0, "the equilibrium moved"
    with pytest.raises(sm.InvalidInputError, match="demo_motion"):
        sm.controller(panda, "franka-ros2", demo_motion=True, target=panda.task(READY))

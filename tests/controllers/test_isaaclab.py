"""``isaaclab-osc`` against a NumPy re-implementation written here from IsaacLab 3.0.0's own text.

The reference transcribes ``OperationalSpaceController.compute`` (``isaaclab/controllers/operational_space.py``)
for ``target_types=["pose_abs"]``, its ``_compute_task_space_forces`` (the shifted-Cholesky certificate, the
eigenvalue damping with the smoothstep weights), and from ``isaaclab/utils/math.py`` ``quat_mul`` (its
16-product formula), ``quat_conjugate``, ``compute_pose_error`` and ``axis_angle_from_quat`` (hemisphere flip,
``atan2``, the Taylor branch). Pinocchio gives only what the simulator would: the Jacobian in root axes, the
mass matrix, gravity, the tip's pose (its quaternion) and twist. Nothing here imports
``selfmotion.controllers``' helpers.

IsaacLab itself is not compared against: it needs torch, warp and Isaac Sim / Newton, none of which are
dependencies of this project. IsaacLab runs the law in float32 (float64 inside the decoupling solve); both sides
here are float64, so the comparison is of the law, not of float32 round-off.

States: 50 random Panda states around the ready pose (q +- 0.3 rad, qd +- 0.5 rad/s), targets offset from the
tip by up to 5 cm and 0.5 rad, random gains; torques agree to 1e-10 relative.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import selfmotion as sm

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
COUNT = 50
SETTINGS = {"cfg class defaults": {"inertial_dynamics_decoupling": False, "nullspace_control": "none"},
            "reach task (the preset's defaults)": {"inertial_dynamics_decoupling": True, "nullspace_control": "position"},
            "partial": {"inertial_dynamics_decoupling": True, "partial_inertial_dynamics_decoupling": True,
                        "nullspace_control": "position"},
            "no decoupling, position null space": {"inertial_dynamics_decoupling": False},
            "decoupled, gravity compensated": {"inertial_dynamics_decoupling": True, "gravity_compensation": True}}


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


def quat_mul(q1, q2):
    x1, y1, z1, w1 = q1
    x2, y2, z2, w2 = q2
    ww = (z1 + x1) * (x2 + y2)
    yy = (w1 - y1) * (w2 + z2)
    zz = (w1 + y1) * (w2 - z2)
    xx = ww + yy + zz
    qq = 0.5 * (xx + (z1 - x1) * (x2 - y2))
    w = qq - ww + (z1 - y1) * (y2 - z2)
    x = qq - xx + (x1 + w1) * (x2 + w2)
    y = qq - yy + (w1 - x1) * (y2 + z2)
    z = qq - zz + (z1 + y1) * (w2 - x2)
    return np.array([x, y, z, w])


def quat_conjugate(q):
    return np.concatenate([-q[:3], q[3:4]])


def axis_angle_from_quat(quat, eps=1.0e-6):
    quat = quat * (1.0 - 2.0 * (quat[3:4] < 0.0))
    mag = np.linalg.norm(quat[:3])
    half_angle = np.arctan2(mag, quat[3])
    angle = 2.0 * half_angle
    sin_half_angles_over_angles = np.sin(half_angle) / angle if abs(angle) > eps else 0.5 - angle * angle / 48
    return quat[:3] / sin_half_angles_over_angles


def compute_pose_error(t01, q01, t02, q02):
    source_quat_norm = quat_mul(q01, quat_conjugate(q01))[3]
    source_quat_inv = quat_conjugate(q01) / source_quat_norm
    quat_error = quat_mul(q02, source_quat_inv)
    return t02 - t01, axis_angle_from_quat(quat_error)


def compute_task_space_forces(inverse_task_space_mass_matrix, accelerations, conditioning_thresholds):
    inverse_task_space_mass_matrix = 0.5 * (inverse_task_space_mass_matrix + inverse_task_space_mass_matrix.T)
    lower, upper = conditioning_thresholds
    shifted = inverse_task_space_mass_matrix.copy()
    shifted[np.diag_indices_from(shifted)] -= upper * np.linalg.norm(inverse_task_space_mass_matrix)
    try:
        np.linalg.cholesky(shifted)
        return np.linalg.solve(inverse_task_space_mass_matrix, accelerations)
    except np.linalg.LinAlgError:
        pass
    eigenvalues, eigenvectors = np.linalg.eigh(inverse_task_space_mass_matrix)
    tiny = np.finfo(eigenvalues.dtype).tiny
    eigenvalues = np.clip(eigenvalues, 0.0, None)
    scale = max(eigenvalues[-1], tiny)
    relative_eigenvalues = eigenvalues / scale
    weights = np.clip((relative_eigenvalues - lower) / (upper - lower), 0.0, 1.0)
    weights = weights ** 2 * (3.0 - 2.0 * weights)
    damping = lower * scale * (1.0 - weights)
    inverse_eigenvalues = 1.0 / np.clip(eigenvalues + damping, tiny, None)
    inverse_eigenvalues = np.where(eigenvalues[-1] > 0.0, inverse_eigenvalues, 0.0)
    return eigenvectors @ (inverse_eigenvalues[:, None] * (eigenvectors.T @ accelerations))


def compute(arm, q, qd, desired_pose, cfg):
    """OperationalSpaceController.compute, pose_abs, task frame = root, all motion axes (selection = I)."""
    model, data, frame = arm.model, arm.model.createData(), arm.tip_frame_id
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    jacobian_b = pin.getFrameJacobian(model, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    mass_matrix = pin.crba(model, data, q)
    mass_matrix = np.triu(mass_matrix) + np.triu(mass_matrix, 1).T
    gravity = pin.computeGeneralizedGravity(model, data, q)
    placement = data.oMf[frame]
    current_quat = pin.Quaternion(placement.rotation).coeffs()  # (x, y, z, w), as the simulator reports it
    current_ee_vel_b = jacobian_b @ qd
    desired_quat = pin.Quaternion(desired_pose[:3, :3]).coeffs()
    kp = np.broadcast_to(cfg.get("motion_stiffness", 100.0), (6,))
    p_gains = np.diag(kp)
    d_gains = np.diag(2 * np.sqrt(kp) * cfg.get("motion_damping_ratio", 1.0))
    decoupling = cfg["inertial_dynamics_decoupling"]
    partial = cfg.get("partial_inertial_dynamics_decoupling", False)
    thresholds = (1.0e-5, 1.0e-4)
    nullspace = cfg.get("nullspace_control", "position")
    k_ns = cfg.get("nullspace_stiffness", 10.0)
    d_ns = 2 * np.sqrt(k_ns) * cfg.get("nullspace_damping_ratio", 1.0)
    target = cfg["posture"]

    joint_efforts = np.zeros(7)
    if nullspace != "none":
        joint_acc_nullspace = (k_ns * (target - q) - d_ns * qd)[:, None]
    pose_error_b = np.concatenate(compute_pose_error(placement.translation, current_quat, desired_pose[:3, 3],
                                                     desired_quat))
    velocity_error_b = -current_ee_vel_b
    des_ee_acc_b = p_gains @ pose_error_b[:, None] + d_gains @ velocity_error_b[:, None]
    if decoupling:
        inverse_task_mass = jacobian_b @ np.linalg.solve(mass_matrix, jacobian_b.T)
        accelerations = des_ee_acc_b
        if partial:
            blocks = [inverse_task_mass[:3, :3], inverse_task_mass[3:, 3:]]
            os_command_forces_b = np.concatenate([
                compute_task_space_forces(blocks[0], accelerations[:3], thresholds),
                compute_task_space_forces(blocks[1], accelerations[3:], thresholds)])
        else:
            if nullspace == "position":
                accelerations = np.concatenate((accelerations, jacobian_b @ joint_acc_nullspace), axis=-1)
            task_forces_b = compute_task_space_forces(inverse_task_mass, accelerations, thresholds)
            os_command_forces_b = task_forces_b[:, :1]
    else:
        os_command_forces_b = des_ee_acc_b
    joint_efforts += (jacobian_b.T @ np.eye(6) @ os_command_forces_b)[:, 0]
    if cfg.get("gravity_compensation", False):
        joint_efforts += gravity
    if nullspace == "position":
        if decoupling and not partial:
            tau_null = mass_matrix @ joint_acc_nullspace - jacobian_b.T @ task_forces_b[:, 1:]
        else:
            nullspace_jacobian_transpose = np.eye(7) - jacobian_b.T @ np.linalg.pinv(jacobian_b).T
            tau_null = nullspace_jacobian_transpose @ (mass_matrix @ joint_acc_nullspace)
        joint_efforts += tau_null[:, 0]
    return joint_efforts, gravity


def random_case(arm, rng):
    q = READY + rng.uniform(-0.3, 0.3, 7)
    qd = rng.uniform(-0.5, 0.5, 7)
    tip = arm.task(q)
    axis = rng.normal(size=3)
    goal = np.eye(4)
    goal[:3, :3] = pin.exp3(axis / np.linalg.norm(axis) * rng.uniform(0.0, 0.5)) @ tip[:3, :3]
    goal[:3, 3] = tip[:3, 3] + rng.uniform(-1, 1, 3) * 0.05 / np.sqrt(3)
    return q, qd, goal


def close(a, b):
    return np.abs(a - b).max() <= 1e-10 * max(1.0, np.abs(b).max())


@pytest.mark.parametrize("setting", sorted(SETTINGS))
def test_isaaclab_osc_is_compute_on_random_states(panda, setting):
    rng = np.random.default_rng(sorted(SETTINGS).index(setting) + 31)
    for _ in range(COUNT):
        q, qd, goal = random_case(panda, rng)
        options = dict(SETTINGS[setting], motion_stiffness=rng.uniform(20, 300, 6),
                       motion_damping_ratio=rng.uniform(0.5, 2.0, 6), nullspace_stiffness=rng.uniform(1, 30),
                       nullspace_damping_ratio=rng.uniform(0.5, 2.0), posture=READY + rng.uniform(-0.3, 0.3, 7))
        ctl = sm.controller(panda, "isaaclab-osc", target=goal, **options)
        tau = ctl.step(q, qd, 0.0)
        expected, gravity = compute(panda, q, qd, goal, options)
        assert close(ctl.command_torque(), expected), setting
        simulator_gravity = 0.0 if options.get("gravity_compensation") else gravity
        assert close(tau, expected + simulator_gravity), "step() is what the joints feel: g removed by the sim"


def test_the_damped_branch_of_the_task_space_solve(panda):
    """An ill-conditioned Lambda^-1 (ratio below 1e-4) takes the eigenvalue branch; both sides agree there too."""
    from selfmotion.controllers.isaaclab import task_space_forces

    rng = np.random.default_rng(40)
    basis, _ = np.linalg.qr(rng.normal(size=(6, 6)))
    for ratio in (3e-5, 5e-6, 1e-9):
        matrix = basis @ np.diag([1.0, 0.5, 0.2, 0.1, 0.05, ratio]) @ basis.T
        rhs = rng.normal(size=(6, 2))
        np.testing.assert_allclose(task_space_forces(matrix, rhs, (1e-5, 1e-4)),
                                   compute_task_space_forces(matrix, rhs, (1e-5, 1e-4)), rtol=1e-10, atol=1e-12)
        assert not np.allclose(task_space_forces(matrix, rhs, (1e-5, 1e-4)), np.linalg.solve(matrix, rhs))


def test_isaaclab_options_are_checked(panda):
    with pytest.raises(sm.InvalidInputError, match="nullspace_control must be one of none, position"):
        sm.controller(panda, "isaaclab-osc", nullspace_control="velocity")
    with pytest.raises(sm.InvalidInputError, match="0 < lower < upper <= 1"):
        sm.controller(panda, "isaaclab-osc", inertia_conditioning_thresholds=(1e-3, 1e-4))
    assert sm.controller(panda, "isaaclab-osc").control_rate == 120.0


def test_the_preset_defaults_are_the_reach_task(panda):
    rng = np.random.default_rng(41)
    q, qd, goal = random_case(panda, rng)
    ctl = sm.controller(panda, "isaaclab-osc", target=goal, posture=READY)
    ctl.step(q, qd, 0.0)
    expected, _ = compute(panda, q, qd, goal, {"inertial_dynamics_decoupling": True, "posture": READY})
    assert close(ctl.command_torque(), expected)
    assert ctl.nullspace_law.projector == "dynamically-consistent"

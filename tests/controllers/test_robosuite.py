"""``robosuite-osc`` against a NumPy re-implementation written here from robosuite 1.5.2's own text.

The reference transcribes ``OperationalSpaceController.run_controller`` (``controllers/parts/arm/osc.py``)
and the three helpers it calls from ``utils/control_utils.py``: ``orientation_error`` (the column cross
products), ``opspace_matrices`` (``np.linalg.inv`` of the mass matrix, ``np.linalg.pinv`` of each
``J M^-1 J^T``, ``nullspace_matrix = I - Jbar J``) and ``nullspace_torques`` (``joint_kp = 10``,
``joint_kv = 2 sqrt(joint_kp)``, mass-weighted, ``nullspace_matrix^T`` applied); ``torque_compensation`` is
``qfrc_bias`` (Pinocchio's ``nonLinearEffects``, the same ``c + g``), the site Jacobian Pinocchio's frame
Jacobian in world axes. Nothing here imports ``selfmotion.controllers``' helpers.

robosuite itself is not compared against: it is not a dependency, and robosuite 1.5.2 cannot run with the
project's MuJoCo (its ``Controller.update`` calls ``mujoco.mj_fullM(model, M, sim.data.qM)``; MuJoCo >= 3.10
has no ``MjData.qM``, checked here on mujoco 4.2.0).

States: 50 random Panda states around the ready pose (q +- 0.3 rad, qd +- 0.5 rad/s), goals offset from the
tip by up to 5 cm and 0.5 rad, random kp and damping ratios; torques agree to 1e-10 relative.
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


def orientation_error(desired, current):
    rc1, rc2, rc3 = current[0:3, 0], current[0:3, 1], current[0:3, 2]
    rd1, rd2, rd3 = desired[0:3, 0], desired[0:3, 1], desired[0:3, 2]
    return 0.5 * (np.cross(rc1, rd1) + np.cross(rc2, rd2) + np.cross(rc3, rd3))


def opspace_matrices(mass_matrix, J_full, J_pos, J_ori):
    mass_matrix_inv = np.linalg.inv(mass_matrix)
    lambda_full_inv = np.dot(np.dot(J_full, mass_matrix_inv), J_full.transpose())
    lambda_pos_inv = np.dot(np.dot(J_pos, mass_matrix_inv), J_pos.transpose())
    lambda_ori_inv = np.dot(np.dot(J_ori, mass_matrix_inv), J_ori.transpose())
    lambda_full = np.linalg.pinv(lambda_full_inv)
    lambda_pos = np.linalg.pinv(lambda_pos_inv)
    lambda_ori = np.linalg.pinv(lambda_ori_inv)
    Jbar = np.dot(mass_matrix_inv, J_full.transpose()).dot(lambda_full)
    nullspace_matrix = np.eye(J_full.shape[-1], J_full.shape[-1]) - np.dot(Jbar, J_full)
    return lambda_full, lambda_pos, lambda_ori, nullspace_matrix


def nullspace_torques(mass_matrix, nullspace_matrix, initial_joint, joint_pos, joint_vel, joint_kp=10):
    joint_kv = np.sqrt(joint_kp) * 2
    pose_torques = np.dot(mass_matrix, (joint_kp * (initial_joint - joint_pos) - joint_kv * joint_vel))
    return np.dot(nullspace_matrix.transpose(), pose_torques)


def run_controller(arm, q, qd, goal_pos, goal_ori, kp, damping_ratio, uncoupling, initial_joint, joint_kp=10):
    model, data, frame = arm.model, arm.model.createData(), arm.tip_frame_id
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    J_full = pin.getFrameJacobian(model, data, frame, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
    J_pos, J_ori = J_full[:3], J_full[3:]
    mass_matrix = pin.crba(model, data, q)
    mass_matrix = np.triu(mass_matrix) + np.triu(mass_matrix, 1).T
    torque_compensation = pin.nonLinearEffects(model, data, q, qd)  # qfrc_bias
    ref_pos, ref_ori_mat = data.oMf[frame].translation, data.oMf[frame].rotation
    ref_pos_vel, ref_ori_vel = J_pos @ qd, J_ori @ qd
    kd = 2 * np.sqrt(kp) * damping_ratio

    desired_world_pos = np.zeros(3) + np.dot(np.eye(3), goal_pos)  # origin_pos + origin_ori goal_pos
    desired_world_ori = np.dot(np.eye(3), goal_ori)
    ori_error = orientation_error(desired_world_ori, ref_ori_mat)
    position_error = desired_world_pos - ref_pos
    vel_pos_error = -(ref_pos_vel - np.zeros(3))
    desired_force = np.multiply(np.array(position_error), np.array(kp[0:3])) + np.multiply(vel_pos_error, kd[0:3])
    vel_ori_error = -(ref_ori_vel - np.zeros(3))
    desired_torque = np.multiply(np.array(ori_error), np.array(kp[3:6])) + np.multiply(vel_ori_error, kd[3:6])
    lambda_full, lambda_pos, lambda_ori, nullspace_matrix = opspace_matrices(mass_matrix, J_full, J_pos, J_ori)
    if uncoupling:
        decoupled_wrench = np.concatenate([np.dot(lambda_pos, desired_force), np.dot(lambda_ori, desired_torque)])
    else:
        decoupled_wrench = np.dot(lambda_full, np.concatenate([desired_force, desired_torque]))
    torques = np.dot(J_full.T, decoupled_wrench) + torque_compensation
    torques += nullspace_torques(mass_matrix, nullspace_matrix, initial_joint, q, qd, joint_kp)
    return torques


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


@pytest.mark.parametrize("uncouple", [True, False])
def test_robosuite_osc_is_run_controller_on_random_states(panda, uncouple):
    rng = np.random.default_rng(21 if uncouple else 22)
    for _ in range(COUNT):
        q, qd, goal = random_case(panda, rng)
        kp, ratio = rng.uniform(20, 300, 6), rng.uniform(0.5, 2.0, 6)
        posture = READY + rng.uniform(-0.3, 0.3, 7)
        ctl = sm.controller(panda, "robosuite-osc", target=goal, kp=kp, damping_ratio=ratio,
                            uncouple_pos_ori=uncouple, posture=posture)
        tau = ctl.step(q, qd, 0.0)
        expected = run_controller(panda, q, qd, goal[:3, 3], goal[:3, :3], kp, ratio, uncouple, posture)
        assert close(tau, expected)
        np.testing.assert_array_equal(ctl.command_torque(), tau)  # gravity is in robosuite's command


def test_robosuite_defaults_and_its_posture_law(panda):
    rng = np.random.default_rng(23)
    q, qd, goal = random_case(panda, rng)
    ctl = sm.controller(panda, "robosuite-osc", target=goal, posture=READY)
    expected = run_controller(panda, q, qd, goal[:3, 3], goal[:3, :3], np.full(6, 150.0), 1.0, True, READY)
    assert close(ctl.step(q, qd, 0.0), expected)
    law = ctl.nullspace_law
    assert law.posture_kind == "mass-weighted" and law.projector == "dynamically-consistent"
    np.testing.assert_array_equal(law.stiffness, np.full(7, 10.0))
    assert ctl.control_rate == 500.0


def test_the_two_settings_differ_where_lambda_couples_position_and_orientation(panda):
    """The option is not a no-op: robosuite's default (block-diagonal Lambda) differs from the full Lambda."""
    rng = np.random.default_rng(24)
    q, qd, goal = random_case(panda, rng)
    torques = [sm.controller(panda, "robosuite-osc", target=goal, uncouple_pos_ori=flag).step(q, qd, 0.0)
               for flag in (True, False)]
    assert np.abs(torques[0] - torques[1]).max() > 0.1


def test_pinv_is_numpys_pinv():
    from selfmotion.controllers.robosuite import pinv

    rng = np.random.default_rng(3)
    for _ in range(50):
        a = rng.normal(size=(6, 7))
        spd = a @ a.T
        low_rank = spd @ np.diag([1.0, 1.0, 1.0, 1.0, 1.0, 0.0])  # a dropped singular value, as numpy drops it
        for matrix in (spd, spd[:3, :3], low_rank, np.zeros((3, 3))):
            expected = np.linalg.pinv(matrix)
            np.testing.assert_allclose(pinv(matrix), expected, rtol=0, atol=1e-13 * max(1.0, np.abs(expected).max()))

"""Placements along a motion: the drawn tip is the arm's own task point, the bodies a second implementation's."""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.errors import InvalidInputError
from selfmotion.robot_view.frames import motion_frames, task_point
from selfmotion.robots.planar_urdf import planar_urdf
from selfmotion.robots.urdf import UrdfArm


@pytest.fixture(scope="module")
def curve_q(arm):
    curve = sm.trace(arm, target=[2.0, 0.0])
    return (curve[0] if isinstance(curve, list) else curve).q


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


def panda_motion(panda, count=25, seed=3):
    rng = np.random.default_rng(seed)
    lower, upper = panda.limits.lower, panda.limits.upper
    return lower + (upper - lower) * rng.random((count, panda.n))


def test_planar_tip_is_the_arms_task_at_every_frame(arm, curve_q):
    frames = motion_frames(arm, curve_q)
    assert frames.count == len(curve_q)
    np.testing.assert_allclose(task_point(arm, frames), arm.task(curve_q), atol=1e-12, rtol=0)
    # a self-motion: the tip does not move, while the elbow does
    assert np.ptp(frames.tip_positions, axis=0).max() < 1e-9
    assert np.ptp(frames.joint_positions[:, 1], axis=0).max() > 0.1


def test_planar_bodies_equal_pinocchio_on_the_same_arm(arm, curve_q):
    twin = UrdfArm.from_xml(planar_urdf(arm), tip="tip", task="position")
    closed_form, pinocchio = motion_frames(arm, curve_q[::17]), motion_frames(twin, curve_q[::17])
    np.testing.assert_allclose(closed_form.body_poses, pinocchio.body_poses, atol=1e-12, rtol=0)
    np.testing.assert_allclose(closed_form.tip_poses, pinocchio.tip_poses, atol=1e-12, rtol=0)
    np.testing.assert_allclose(closed_form.joint_positions[..., :2], arm.link_positions(curve_q[::17]), atol=1e-12)
    assert closed_form.planar and not pinocchio.planar
    assert closed_form.body_names == ("base", "joint1", "joint2", "joint3")


def test_urdf_tip_pose_is_the_arms_pose(panda):
    Q = panda_motion(panda)
    frames = motion_frames(panda, Q)
    assert frames.body_poses.shape == (len(Q), panda.n + 1, 4, 4)
    expected = np.array([panda.task(q) for q in Q])
    np.testing.assert_allclose(task_point(panda, frames), expected, atol=1e-9, rtol=0)
    position_arm = sm.load("panda", task="position")
    np.testing.assert_allclose(task_point(position_arm, motion_frames(position_arm, Q)), expected[:, :3, 3], atol=1e-9)


def test_urdf_bodies_are_rigid_motions_of_the_joint_placements(panda):
    """Joint i's origin sits at the URDF joint origin in its parent's frame, whatever q (revolute joints)."""
    frames = motion_frames(panda, panda_motion(panda, 5))
    np.testing.assert_allclose(frames.body_poses[:, 0], np.broadcast_to(np.eye(4), (5, 4, 4)), atol=0)
    for i in range(1, panda.n + 1):
        relative = np.linalg.solve(frames.body_poses[:, panda.model.parents[i]], frames.body_poses[:, i])
        np.testing.assert_allclose(relative[:, :3, 3], np.broadcast_to(panda.model.jointPlacements[i].translation, (5, 3)),
                                   atol=1e-12)
        rotations = frames.body_poses[:, i, :3, :3]
        np.testing.assert_allclose(rotations @ rotations.transpose(0, 2, 1), np.broadcast_to(np.eye(3), (5, 3, 3)),
                                   atol=1e-12)


def test_one_configuration_is_one_frame(arm):
    assert motion_frames(arm, [0.1, 0.2, 0.3]).count == 1


@pytest.mark.parametrize("Q, message", [
    (np.zeros((4, 2)), "shape"), ([[0.0, np.nan, 0.0]], "NaN"), (np.zeros((0, 3)), "at least one"),
])
def test_bad_configurations(arm, Q, message):
    with pytest.raises(InvalidInputError, match=message):
        motion_frames(arm, Q)


def test_an_arm_the_view_cannot_draw():
    class Other:
        n = 3

    with pytest.raises(InvalidInputError, match="planar arms .* and URDF arms"):
        motion_frames(Other(), np.zeros((2, 3)))

"""selfmotion.kinematics.rotations: roll, pitch, yaw about the fixed x, y, z axes (URDF's rpy), against the matrices."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from selfmotion.kinematics.rotations import matrix_to_rpy, pose_from_position_rpy, rpy_to_matrix


def rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


angle = st.floats(-3.1, 3.1)


@settings(max_examples=50, deadline=None)
@given(roll=angle, pitch=st.floats(-1.5, 1.5), yaw=angle)
def test_rpy_is_yaw_after_pitch_after_roll_about_fixed_axes(roll, pitch, yaw):
    expected = rz(yaw) @ ry(pitch) @ rx(roll)
    np.testing.assert_allclose(rpy_to_matrix([roll, pitch, yaw]), expected, atol=1e-12)
    np.testing.assert_allclose(matrix_to_rpy(expected), [roll, pitch, yaw], atol=1e-9)


def test_stacks_and_poses():
    rpy = np.array([[0.1, -0.2, 0.3], [np.pi, 0.0, 0.0]])
    stack = rpy_to_matrix(rpy)
    assert stack.shape == (2, 3, 3)
    np.testing.assert_allclose(stack[1], np.diag([1.0, -1.0, -1.0]), atol=1e-15)  # "down": roll pi
    pose = pose_from_position_rpy([0.4, -0.1, 0.5, 0.1, -0.2, 0.3])
    np.testing.assert_allclose(pose[:3, :3], stack[0], atol=1e-15)
    np.testing.assert_array_equal(pose[:3, 3], [0.4, -0.1, 0.5])
    np.testing.assert_array_equal(pose[3], [0, 0, 0, 1])


def test_a_pose_target_must_hold_a_rotation():
    import pytest

    from selfmotion.errors import InvalidInputError
    from selfmotion.kinematics.rotations import check_rotation, pose_parts

    pose = pose_from_position_rpy([0.1, 0.2, 0.3, 0.4, -0.5, 0.6])
    rotation, position = pose_parts(pose)
    np.testing.assert_array_equal(rotation, pose[:3, :3]) and np.testing.assert_array_equal(position, [0.1, 0.2, 0.3])
    with pytest.raises(InvalidInputError, match="not a rotation matrix"):
        check_rotation(np.diag([1.0, 1.0, -1.0]))  # orthonormal, det -1: a reflection
    with pytest.raises(InvalidInputError, match="not a rotation matrix"):
        check_rotation(1.01 * np.eye(3))
    with pytest.raises(InvalidInputError, match="finite 4x4"):
        pose_parts(np.eye(3))

"""JointLimits.outside / within_position: the one joint-limit check, with angles compared modulo 2 pi on request."""

from __future__ import annotations

import numpy as np
import pytest

from selfmotion.robots.base import JointLimits


def test_outside_marks_each_joint_beyond_a_bound():
    limits = JointLimits.create(3, lower=[-1.0, -2.0, 0.0], upper=[1.0, 2.0, 0.5])
    q = np.array([[0.0, 0.0, 0.25], [1.5, -2.5, 0.25], [-1.0, 2.0, 0.6]])
    np.testing.assert_array_equal(limits.outside(q), [[False] * 3, [True, True, False], [False, False, True]])
    np.testing.assert_array_equal(limits.within_position(q), [True, False, False])
    assert bool(limits.within_position(q[0])) and not bool(limits.within_position(q[1]))


def test_wrapped_joints_are_inside_when_a_shift_by_two_pi_is():
    limits = JointLimits.create(2, lower=[-1.0, -1.0], upper=[1.0, 1.0])
    q = np.array([0.5 + 2 * np.pi, 0.5 - 4 * np.pi])
    assert limits.outside(q).all()  # compared as they are
    assert not limits.outside(q, wrap=[True, True]).any()
    np.testing.assert_array_equal(limits.outside(q, wrap=[True, False]), [False, True])  # a prismatic joint is not
    assert limits.outside([np.pi, 0.0], wrap=[True, True]).tolist() == [True, False]  # pi is outside [-1, 1]


@pytest.mark.parametrize("limits", [JointLimits(), JointLimits.create(2, upper=[1.0, 1.0])])
def test_a_missing_bound_never_binds(limits):
    q = np.array([[-50.0, -50.0]])
    assert not limits.outside(q).any() and limits.within_position(q).tolist() == [True]

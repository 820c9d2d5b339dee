"""Bench poses: inside the inset limits, away from singularities, seeded and reproducible."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import selfmotion as sm
from selfmotion.bench.poses import DEFAULT_INSET, sample_poses
from selfmotion.errors import InvalidInputError
from selfmotion.kinematics.linalg import SINGULARITY_TOLERANCE, singularity_measure


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1))
def test_poses_are_inside_the_inset_limits_and_nonsingular(panda, seed):
    poses = sample_poses(panda, 3, seed)
    lo, hi = panda.limits.lower, panda.limits.upper
    span = hi - lo
    assert poses.shape == (3, 7)
    assert np.all(poses >= lo + DEFAULT_INSET * span) and np.all(poses <= hi - DEFAULT_INSET * span)
    assert all(singularity_measure(panda.jacobian(q)) >= 10 * SINGULARITY_TOLERANCE for q in poses)


def test_same_seed_same_poses_other_arm_index_other_poses(panda):
    np.testing.assert_array_equal(sample_poses(panda, 4, 7), sample_poses(panda, 4, 7))
    assert not np.allclose(sample_poses(panda, 4, 7, 0), sample_poses(panda, 4, 7, 1))
    # the first poses of a longer draw are the shorter draw: more poses extend the bench, they do not reshuffle it
    np.testing.assert_array_equal(sample_poses(panda, 2, 7), sample_poses(panda, 4, 7)[:2])


def test_a_threshold_no_pose_meets_is_refused(panda):
    with pytest.raises(InvalidInputError, match="singularity"):
        sample_poses(panda, 1, 0, singularity_factor=2e9)  # s_min / s_max <= 1 < 2e9 * 1e-9


@pytest.mark.parametrize("count", [0, -1, 1.5])
def test_bad_count_is_refused(panda, count):
    with pytest.raises(InvalidInputError, match="poses"):
        sample_poses(panda, count, 0)

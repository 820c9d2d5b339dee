"""Tip targets (selfmotion.atlases.targets): the grid over the reachable disc, pose targets and their coordinates."""

from __future__ import annotations

import numpy as np
import pytest

from selfmotion.atlases import as_targets, grid, position_grid, poses_at, target_coordinates
from selfmotion.errors import InvalidInputError
from selfmotion.robots.planar import paper_arm


def test_grid_covers_the_reachable_disc_and_beyond():
    arm = paper_arm()
    points = grid(arm, 21, margin=0.1)
    radius = np.hypot(points[:, 0], points[:, 1])
    assert radius.max() <= 1.1 * arm.reach + 1e-12
    assert np.any(radius > arm.reach) and np.any(radius < 0.5)
    # Symmetric under x -> -x and under x <-> y (a square lattice clipped to a disc).
    key = {tuple(np.round(p, 9)) for p in points}
    assert {(-x, y) for x, y in key} == key and {(y, x) for x, y in key} == key
    with pytest.raises(InvalidInputError):
        grid(arm, 1)


def test_pose_targets_and_their_coordinates():
    positions = position_grid([0.3, 0.4], [-0.1, 0.0, 0.1], 0.5)
    assert positions.shape == (6, 3) and np.all(positions[:, 2] == 0.5)
    poses = poses_at(positions, [np.pi, 0.2, -0.4])
    coordinates = target_coordinates(poses, "pose")
    from scipy.spatial.transform import Rotation

    rebuilt = Rotation.from_euler("xyz", coordinates[:, 3:]).as_matrix()
    np.testing.assert_allclose(rebuilt, poses[:, :3, :3], atol=1e-12)
    np.testing.assert_array_equal(coordinates[:, :3], positions)
    with pytest.raises(InvalidInputError):
        as_targets(paper_arm(), np.zeros((4, 3)))
    with pytest.raises(InvalidInputError):
        as_targets(paper_arm(), [[np.nan, 0.0]])

import numpy as np
import pytest

from selfmotion.errors import UnreachableTargetError
from selfmotion.curves.ik import project_to_task, seeds, solve
from selfmotion.robots.catalog import load
from selfmotion.robots.planar import paper_arm

ARM = paper_arm()


def test_newton_projection_reaches_the_target_with_a_minimum_norm_correction():
    q0 = np.array([0.3, -1.0, 0.8])
    target = ARM.task(q0) + np.array([1e-3, -2e-3])
    result = project_to_task(ARM, q0, target)
    assert result.converged and result.error <= 1e-12
    np.testing.assert_allclose(ARM.task(result.q), target, atol=1e-12)
    # A small correction stays (to first order) in the row space of J: no null-space component.
    u = np.cross(*ARM.jacobian(q0))
    assert abs((result.q - q0) @ u) / np.linalg.norm(u) < 1e-5


def test_solve_finds_configurations_for_a_pose_target():
    panda = load("panda")
    q_true = np.array([0.1, -0.4, 0.2, -2.1, 0.1, 1.6, 0.5])
    target = panda.task(q_true)
    for solution in solve(panda, target, count=8)[:3]:
        pose = panda.task(solution.q)
        np.testing.assert_allclose(pose, target, atol=1e-10)


def test_unreachable_targets_raise_with_the_closest_error():
    with pytest.raises(UnreachableTargetError, match="closest task error"):
        solve(ARM, [3.5, 0.0], count=6)


def test_seeds_are_deterministic_and_inside_the_limits():
    panda = load("panda")
    a, b = seeds(panda, 50, rng_seed=3), seeds(panda, 50, rng_seed=3)
    np.testing.assert_array_equal(a, b)
    assert np.all(a >= np.maximum(panda.limits.lower, -np.pi)) and np.all(a <= np.minimum(panda.limits.upper, np.pi))

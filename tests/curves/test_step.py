"""The continuation's step kernels (selfmotion.curves.step) against the arm's public, checked methods."""

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.curves.step import Planar3Stepper, Stepper, stepper
from selfmotion.errors import InvalidInputError
from selfmotion.curves.ik import project_to_task
from selfmotion.robots.planar import paper_arm

ARM = paper_arm()


def _reference(arm, target):
    """The step on the arm's public methods (validated at every call): the NumPy path."""
    return Stepper(arm, arm.jacobian, lambda q: arm.task_error(q, target), 1e-12)


def _states(arm, target, count, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = project_to_task(arm, rng.uniform(-np.pi, np.pi, arm.n), target).q
        yield q, _reference(arm, target).direction(q, rng.normal(size=arm.n))


@pytest.mark.parametrize("h", [1e-6, 0.01, 0.04, 0.3])
def test_the_compiled_planar_step_is_the_numpy_step(h):
    target = np.array([2.0, 0.0])
    fast, slow = stepper(ARM, target, 1e-12), _reference(ARM, target)
    assert isinstance(fast, Planar3Stepper)
    for q, tangent in _states(ARM, target, 20):
        a, b = fast.step(q, tangent, h), slow.step(q, tangent, h)
        assert (a is None) == (b is None)
        if a is not None:
            assert np.max(np.abs(a.q - b.q)) < 1e-12 and np.max(np.abs(a.tangent - b.tangent)) < 1e-12
            assert a.orientation == b.orientation and a.turn == pytest.approx(b.turn, abs=1e-9)


def test_the_compiled_planar_projection_is_newton_of_ik():
    target = np.array([1.2, 0.7])
    fast = stepper(ARM, target, 1e-12)
    rng = np.random.default_rng(3)
    for _ in range(30):
        seed = rng.uniform(-np.pi, np.pi, 3)
        q, error, iterations = fast.project(seed, max_iterations=50)
        reference = project_to_task(ARM, seed, target)
        assert error == pytest.approx(reference.error, abs=1e-13) and iterations == reference.iterations
        assert np.max(np.abs(q - reference.q)) < 1e-10


def test_next_to_a_singular_point_the_planar_step_takes_the_numpy_path():
    target = np.array([3.0 - 1e-9, 0.0])  # the outstretched arm: J J^T nearly singular
    fast = stepper(ARM, target, 1e-12)
    q = np.array([1e-5, -2e-5, 1e-5])
    assert fast.project(q, 50)[1] == pytest.approx(project_to_task(ARM, q, target).error, abs=1e-12)


def test_the_target_is_checked_once_with_a_clear_error():
    with pytest.raises(InvalidInputError, match="target"):
        stepper(ARM, [1.0, 2.0, 3.0], 1e-12)


def test_the_urdf_step_is_the_numpy_step():
    panda = sm.load("panda")
    ready = np.array([0.0, -np.pi / 4, 0.0, -3 * np.pi / 4, 0.0, np.pi / 2, np.pi / 4])
    target = panda.task(ready)
    fast, slow = stepper(panda, target, 1e-12), _reference(panda, target)
    tangent = slow.direction(ready, np.ones(7))
    for h in (0.01, 0.1):
        a, b = fast.step(ready, tangent, h), slow.step(ready, tangent, h)
        # The same null vectors; Newton by QR instead of the Gram matrix's Cholesky factor: round-off apart.
        assert np.max(np.abs(a.q - b.q)) < 1e-13 and np.max(np.abs(a.tangent - b.tangent)) < 1e-12
        assert a.orientation == b.orientation and a.turn == pytest.approx(b.turn, abs=1e-12)
    points = np.array([ready, ready + 0.1, ready - 0.3])
    assert np.max(np.abs(fast.task_errors(points) - slow.task_errors(points))) < 1e-15
    for point in points:
        assert np.max(np.abs(fast.task_error(point) - panda.task_error(point, target))) < 1e-15

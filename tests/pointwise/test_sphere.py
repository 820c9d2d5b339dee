import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st
from hypothesis.extra.numpy import arrays
from scipy.stats import special_ortho_group

from selfmotion.pointwise.sphere import maximize_cubic_on_sphere


def symmetric(F: np.ndarray) -> np.ndarray:
    from itertools import permutations

    return np.sum([np.transpose(F, axes) for axes in permutations(range(3))], axis=0) / 6.0


def value(F: np.ndarray, a: np.ndarray) -> np.ndarray:
    return np.einsum("ijk,...i,...j,...k->...", F, a, a, a)


def test_one_coordinate_is_the_sign_of_the_coefficient():
    for coefficient in (2.5, -2.5):
        a, best, residual = maximize_cubic_on_sphere(np.full((1, 1, 1), coefficient))
        np.testing.assert_array_equal(a, [np.sign(coefficient)])
        assert best == 2.5 and residual == 0.0


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, (2, 2, 2), elements=st.floats(-2, 2, allow_nan=False)))
@example(np.array([[[1.0, 2.22507386e-311], [2.22507386e-311, 2.22507386e-311]],
                   [[2.22507386e-311, 2.22507386e-311], [2.22507386e-311, 2.22507386e-311]]]))  # np.roots overflowed
def test_circle_maximum_beats_a_dense_scan(F):
    F = symmetric(F)
    a, best, residual = maximize_cubic_on_sphere(F)
    theta = np.linspace(0.0, 2.0 * np.pi, 20001)
    scan = value(F, np.stack([np.cos(theta), np.sin(theta)], axis=-1))
    assert np.isclose(np.linalg.norm(a), 1.0, atol=1e-12)
    assert best >= scan.max() - 1e-9 and np.isclose(best, value(F, a), atol=1e-12)
    assert residual <= 1e-9 * max(1.0, np.abs(F).max())


@pytest.mark.parametrize("r, seed", [(3, 0), (3, 1), (4, 2), (5, 3)])
def test_higher_dimensions_beat_random_directions_and_are_stationary(r, seed):
    rng = np.random.default_rng(seed)
    F = symmetric(rng.normal(size=(r, r, r)))
    a, best, residual = maximize_cubic_on_sphere(F)
    samples = rng.normal(size=(20000, r))
    samples /= np.linalg.norm(samples, axis=-1, keepdims=True)
    assert best >= value(F, samples).max() - 1e-12
    gradient = 3.0 * np.einsum("ijk,j,k->i", F, a, a)
    np.testing.assert_allclose(gradient, 3.0 * best * a, atol=1e-9)  # KKT: grad f = 3 f a
    assert residual <= 1e-9


def test_the_maximum_does_not_depend_on_the_basis():
    """A rotated form a -> f(Q a) has the same maximum, reached at Q^T a*."""
    rng = np.random.default_rng(7)
    F = symmetric(rng.normal(size=(3, 3, 3)))
    Q = special_ortho_group.rvs(3, random_state=8)
    rotated = np.einsum("ia,jb,kc,ijk->abc", Q, Q, Q, F)
    a, best, _ = maximize_cubic_on_sphere(F)
    b, best_rotated, _ = maximize_cubic_on_sphere(rotated)
    assert best_rotated == pytest.approx(best, rel=1e-10)
    assert value(F, Q @ b) == pytest.approx(best, rel=1e-10)

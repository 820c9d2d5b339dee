import numpy as np
import pytest
from hypothesis import given, strategies as st
from hypothesis.extra.numpy import arrays

from selfmotion.errors import RedundancyError, SingularConfigurationError
from selfmotion.linalg import (
    decompose, generalized_cross_product, null_projector, null_space, oriented_null_vector,
    singularity_measure, torque_minimizing_inverse,
)

matrices = arrays(np.float64, (3, 5), elements=st.floats(-3, 3, allow_nan=False))


@given(matrices)
def test_decompose_is_a_moore_penrose_pseudoinverse(J):
    d = decompose(J)
    P = d.pseudoinverse
    if d.rank == 3:
        np.testing.assert_allclose(J @ P @ J, J, atol=1e-8)
        np.testing.assert_allclose(P @ J @ P, P, atol=1e-8 * max(1.0, np.abs(P).max() ** 2))
    np.testing.assert_allclose(J @ d.null_basis, 0.0, atol=1e-9 * max(1.0, np.abs(J).max()))
    np.testing.assert_allclose(d.null_basis.T @ d.null_basis, np.eye(5 - d.rank), atol=1e-12)


def test_projector_is_hermitian_and_idempotent():
    J = np.random.default_rng(1).normal(size=(2, 4))
    P = null_projector(J)
    np.testing.assert_allclose(P, P.T, atol=1e-14)
    np.testing.assert_allclose(P @ P, P, atol=1e-14)
    np.testing.assert_allclose(P, np.eye(4) - np.linalg.pinv(J) @ J, atol=1e-13)


def test_rank_is_reported_at_a_singularity():
    J = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0]])
    d = decompose(J)
    assert d.rank == 1 and d.null_basis.shape == (3, 2)
    assert np.all(np.isfinite(d.pseudoinverse))
    with pytest.raises(SingularConfigurationError) as info:
        oriented_null_vector(J)
    assert info.value.rank == 1


@given(st.sampled_from([(3, 4), (4, 5), (5, 6)]).flatmap(
    lambda shape: arrays(np.float64, shape, elements=st.floats(-2, 2, allow_nan=False))))
def test_generalized_cross_product_is_in_the_null_space_with_determinant_signs(J):
    w = generalized_cross_product(J)
    scale = max(1.0, np.abs(J).max()) ** 4
    np.testing.assert_allclose(J @ w, 0.0, atol=1e-9 * scale)
    # Orientation: det([w^T; J]) = |w|^2 >= 0 (Laplace expansion along the first row).
    np.testing.assert_allclose(np.linalg.det(np.vstack([w, J])), w @ w, rtol=1e-7, atol=1e-9 * scale)
    np.testing.assert_allclose(np.linalg.norm(w) ** 2, np.linalg.det(J @ J.T), rtol=1e-7, atol=1e-9 * scale)


def test_two_by_three_is_the_cross_product_of_the_rows():
    J = np.random.default_rng(2).normal(size=(2, 3))
    np.testing.assert_allclose(generalized_cross_product(J), np.cross(J[0], J[1]), atol=1e-15)
    u = oriented_null_vector(J)
    assert np.isclose(np.linalg.norm(u), 1.0) and u @ np.cross(J[0], J[1]) > 0


def test_oriented_null_vector_needs_one_redundant_joint():
    with pytest.raises(RedundancyError):
        generalized_cross_product(np.ones((2, 4)))


def test_singularity_measure_is_inverse_condition_number():
    J = np.random.default_rng(3).normal(size=(6, 7))
    s = np.linalg.svd(J, compute_uv=False)
    assert np.isclose(singularity_measure(J), s[-1] / s[0], rtol=1e-10)
    assert singularity_measure(np.array([[0.0, 0.0, 0.0], [3.0, 2.0, 1.0]])) == 0.0


@given(st.integers(1, 3), st.integers(0, 10_000))
def test_torque_minimizing_inverse_equals_rank_aware_pseudoinverse(r, seed):
    rng = np.random.default_rng(seed)
    n = 6
    A = rng.normal(size=(n, n))
    H = A @ A.T + n * np.eye(n)
    N = null_space(rng.normal(size=(n - r, n)))
    closed = torque_minimizing_inverse(H, N)
    M = H @ N @ N.T
    reference = np.linalg.pinv(M, rcond=1e-8)  # M has rank r; tolerance well above round-off
    np.testing.assert_allclose(closed, reference, atol=1e-9 * np.abs(reference).max())
    if r == 1:
        v = N[:, 0]
        np.testing.assert_allclose(closed, np.outer(v, v @ H) / (v @ H @ H @ v), atol=1e-14)  # eq (22)


@given(st.integers(3, 6), st.integers(0, 10_000))
def test_oriented_null_vector_is_the_normalized_generalized_cross_product(m, seed):
    J = np.random.default_rng(seed).normal(size=(m, m + 1))
    w = generalized_cross_product(J)
    single = oriented_null_vector(J)
    np.testing.assert_allclose(single, w / np.linalg.norm(w), atol=1e-10)
    batch = oriented_null_vector(np.stack([J, -J, 2 * J]))  # the batched (SVD stack) path
    np.testing.assert_allclose(batch[0], single, atol=1e-10)
    np.testing.assert_allclose(batch[2], single, atol=1e-10)
    # Each minor of -J is (-1)^m times that of J: flipping every row flips u when m is odd.
    np.testing.assert_allclose(batch[1], (-1) ** m * single, atol=1e-10)

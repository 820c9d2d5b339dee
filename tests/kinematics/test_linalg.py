import numpy as np
import pytest
from hypothesis import given, strategies as st
from hypothesis.extra.numpy import arrays

from selfmotion.errors import RedundancyError, SingularConfigurationError
from selfmotion.kinematics.linalg import (
    SINGULARITY_TOLERANCE, decompose, generalized_cross_product, minimum_norm_solve, null_projector, null_space,
    numerical_rank, oriented_null_vector, require_nonsingular, oriented_null_vector_and_measure, singularity_measure,
    torque_minimizing_inverse,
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


@given(st.sampled_from([(2, 3), (2, 4), (3, 4), (6, 7)]), st.floats(0.0, 1e-6), st.integers(0, 10_000))
def test_singularity_measure_is_accurate_to_round_off_near_a_singularity(shape, smallest, seed):
    """Built with known singular values down to 0: the measure is within a few eps of ``s_min / s_max``.

    The Gram-matrix eigenvalues it once used could not resolve anything below ``sqrt(eps) ~ 1.5e-8``
    (the Panda's zero configuration, ``s_min = 2e-17``, was reported as 1.4e-8).
    """
    m, n = shape
    rng = np.random.default_rng(seed)
    U, _ = np.linalg.qr(rng.normal(size=(m, m)))
    V, _ = np.linalg.qr(rng.normal(size=(n, n)))
    s = np.sort(rng.uniform(0.5, 2.0, m))[::-1]
    s[-1] = smallest
    J = (U * s) @ V[:m]
    exact = smallest / s[0]
    assert abs(singularity_measure(J) - exact) < 20 * np.finfo(float).eps
    batched = singularity_measure(np.stack([J, J]))
    assert batched.shape == (2,) and np.all(np.abs(batched - exact) < 20 * np.finfo(float).eps)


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


entries = st.floats(-3, 3, allow_nan=False).filter(lambda x: x == 0.0 or abs(x) > 1e-6)


@given(arrays(np.float64, (3, 5), elements=entries), arrays(np.float64, (3,), elements=entries))
def test_minimum_norm_solve_is_the_pseudoinverse_solution(J, b):
    """Cholesky fast path and SVD fallback both give J+ b (NumPy's pinv at the same rank tolerance)."""
    expected = np.linalg.pinv(J, rcond=1e-10) @ b
    scale = 1.0 + float(np.linalg.norm(expected))
    np.testing.assert_allclose(minimum_norm_solve(J, b), expected, atol=1e-6 * scale)


def test_minimum_norm_solve_at_and_near_a_singularity():
    rank_one = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0]])
    b = np.array([1.0, 2.0])  # in the range: an exact solution of least norm
    x = minimum_norm_solve(rank_one, b)
    np.testing.assert_allclose(rank_one @ x, b, atol=1e-12)
    np.testing.assert_allclose(x, np.linalg.pinv(rank_one) @ b, atol=1e-12)
    # Ill-conditioned (cond(J J^T) = 1e12 > the Cholesky limit): the SVD path, still exact.
    J = np.array([[1.0, 0.0, 0.0], [0.0, 1e-6, 0.0]])
    np.testing.assert_allclose(minimum_norm_solve(J, np.array([1.0, 1e-6])), [1.0, 1.0, 0.0], rtol=1e-12)
    # A coarse rank tolerance truncates the small direction instead of inverting it.
    np.testing.assert_allclose(minimum_norm_solve(J, np.array([1.0, 1e-6]), 1e-4), [1.0, 0.0, 0.0], atol=1e-15)


def test_numerical_rank_counts_relative_to_the_largest_singular_value():
    assert numerical_rank([2.0, 1.0, 1e-12]) == 2
    assert numerical_rank([2.0, 1.0, 1e-12], 1e-13) == 3
    assert numerical_rank([]) == 0


def test_a_nearly_singular_jacobian_is_refused_with_a_consistent_rank():
    """Measure 5e-10 <= tolerance while NumPy's matrix_rank still says 2: the message must not say "rank 2 < 2"."""
    J = np.array([[1.0, 0.0, 0.0], [0.0, 5e-10, 0.0]])
    assert np.linalg.matrix_rank(J) == 2 and singularity_measure(J) <= SINGULARITY_TOLERANCE
    for jacobian in (J, J[None], np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 5e-10, 0.0]])):
        with pytest.raises(SingularConfigurationError, match=r"rank (1 < 2|2 < 3)") as info:
            oriented_null_vector_and_measure(jacobian, arm_name="test arm", q=np.zeros(jacobian.shape[:-2] + (3,)))
        assert info.value.rank == jacobian.shape[-2] - 1
        assert "test arm" in str(info.value) and "5e-10 <= 1e-09" in str(info.value)
    with pytest.raises(SingularConfigurationError, match="at batch index 1"):
        oriented_null_vector_and_measure(np.stack([np.array([[1.0, 0, 0], [0, 1, 0]]), J]))


def test_require_nonsingular_returns_the_measure_or_refuses_with_it():
    J = np.array([[1.0, 0.0, 0.0], [0.0, 0.5, 0.0]])
    assert require_nonsingular(decompose(J)) == pytest.approx(singularity_measure(J), rel=1e-12)
    nearly = np.array([[1.0, 0.0, 0.0], [0.0, 5e-10, 0.0]])  # full rank for decompose, refused by the measure
    assert decompose(nearly).rank == 2
    with pytest.raises(SingularConfigurationError, match=r"of arm at q = \[1.0, 2.0, 3.0\] is singular .*rank 1 < 2\)"
                       r": what; remedy") as info:
        require_nonsingular(decompose(nearly), arm_name="arm", q=[1.0, 2.0, 3.0], what="what", remedy="remedy")
    assert info.value.rank == 1

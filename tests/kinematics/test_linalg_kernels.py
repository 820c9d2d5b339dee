"""The compiled kernels (selfmotion.kinematics.linalg_kernels) against LAPACK, NumPy and the definitions they implement."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from selfmotion.kinematics import linalg_kernels as kernels
from selfmotion.controllers import law_kernels
from selfmotion.pointwise import kinetic_kernels
from selfmotion.kinematics.linalg import generalized_cross_product
from selfmotion.pointwise.speed_limits import max_speed
from selfmotion.robots.base import JointLimits

EPS = np.finfo(float).eps


def jacobian_with(singular_values: np.ndarray, n: int, seed: int) -> np.ndarray:
    """An m x n Jacobian with the given singular values and random singular vectors."""
    rng = np.random.default_rng(seed)
    m = len(singular_values)
    left, _ = np.linalg.qr(rng.normal(size=(m, m)))
    right, _ = np.linalg.qr(rng.normal(size=(n, n)))
    return left @ np.diag(singular_values) @ right[:m]


def factor(J: np.ndarray) -> tuple[np.ndarray, np.ndarray, float, float, int]:
    m, n = J.shape
    factors, u = np.empty((n + 2, m)), np.empty(n)
    smallest, largest, sweeps = kernels.factor_jacobian(J, factors, u)
    return factors, u, smallest, largest, sweeps


def minimum_norm(factors: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    out = np.empty(n)
    kernels._minimum_norm(factors, b, out)
    return out


@settings(max_examples=300, deadline=None)
@given(m=st.integers(1, 7), log_condition=st.floats(0.0, 8.0), log_scale=st.floats(-3.0, 3.0),
       seed=st.integers(0, 2**31 - 1))
def test_factor_jacobian_against_lapack(m, log_condition, log_scale, seed):
    """Singular values to LAPACK's accuracy (eps s_max absolute), J+ b to eps/measure^2, u to eps/measure."""
    rng = np.random.default_rng(seed)
    n = m + 1
    values = np.sort(10.0 ** rng.uniform(-log_condition, 0.0, m))[::-1] * 10.0**log_scale
    values[0] = 10.0**log_scale
    J = jacobian_with(values, n, seed)
    factors, u, smallest, largest, sweeps = factor(J)
    reference = np.linalg.svd(J, compute_uv=False)
    assert 0 < sweeps <= kernels.MAX_SWEEPS
    np.testing.assert_allclose(largest, reference[0], rtol=50 * EPS)
    np.testing.assert_allclose(smallest, reference[-1], rtol=0, atol=50 * EPS * reference[0])
    measure = reference[-1] / reference[0]
    # u: unit, in the null space, along the generalized cross product (same sign).
    assert abs(np.linalg.norm(u) - 1.0) < 10 * EPS
    np.testing.assert_allclose(J @ u, 0.0, atol=50 * EPS * reference[0])
    w = generalized_cross_product(J)
    assert float(w @ u) > 0.0
    np.testing.assert_allclose(u, w / np.linalg.norm(w), atol=100 * EPS / measure)
    b = rng.normal(size=m)
    expected = np.linalg.pinv(J, rcond=1e-15) @ b
    np.testing.assert_allclose(minimum_norm(factors, b, n), expected,
                               atol=100 * EPS / measure**2 * np.abs(expected).max())


def test_factor_jacobian_of_a_wide_matrix_gives_the_pseudoinverse():
    """n > m + 1 (a 3 x 7 position Jacobian): J+ b and the singular values; u is not defined."""
    J = jacobian_with(np.array([2.0, 0.7, 0.05]), 7, seed=4)
    factors, _, smallest, largest, _ = factor(J)
    np.testing.assert_allclose([smallest, largest], np.linalg.svd(J, compute_uv=False)[[-1, 0]], rtol=1e-13)
    b = np.array([0.3, -1.0, 2.0])
    np.testing.assert_allclose(minimum_norm(factors, b, 7), np.linalg.pinv(J) @ b, rtol=1e-12, atol=1e-13)


def test_a_rank_deficient_jacobian_has_measure_zero_to_round_off():
    J = jacobian_with(np.array([3.0, 1.0, 0.0]), 4, seed=2)
    _, _, smallest, largest, sweeps = factor(J)
    assert sweeps > 0 and smallest / largest < 1e-15
    J[:] = 0.0
    _, _, smallest, largest, _ = factor(J)
    assert smallest == largest == 0.0


def test_a_nan_jacobian_does_not_converge():
    J = jacobian_with(np.array([3.0, 1.0]), 3, seed=2)
    J[0, 1] = np.nan
    *_, sweeps = factor(J)
    assert sweeps == -1


def test_determinant_sign():
    rng = np.random.default_rng(0)
    for size in (1, 2, 5, 7):
        for _ in range(20):
            M = rng.normal(size=(size, size))
            assert kernels._determinant_sign(M.copy()) == np.sign(np.linalg.det(M))
    assert kernels._determinant_sign(np.zeros((3, 3))) == 0.0


def test_kinetic_terms_against_numpy():
    rng = np.random.default_rng(3)
    m, n = 6, 7
    J = jacobian_with(np.array([2.0, 1.5, 1.0, 0.8, 0.5, 0.3]), n, seed=5)
    factors, u, *_ = factor(J)
    A = rng.normal(size=(n, n))
    H = A @ A.T + n * np.eye(n)
    H_upper = np.triu(H) + np.tril(rng.normal(size=(n, n)), -1)  # the kernel reads the upper triangle only
    bias, gravity, coriolis = rng.normal(size=m), rng.normal(size=n) * 10, rng.normal(size=n)
    q = rng.uniform(-1, 1, n)
    effort, velocity = rng.uniform(5, 50, n), rng.uniform(1, 3, n)
    limits = np.stack([effort, velocity, -np.ones(n), np.ones(n)])
    out, scalars = np.empty((5, n)), np.empty(10)
    kinetic_kernels.kinetic_terms(H_upper, factors, bias, coriolis + gravity, gravity, u, q, limits, out, scalars)
    kappa = -np.linalg.pinv(J) @ bias
    t = H @ kappa + coriolis
    np.testing.assert_allclose(out[0], kappa, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(out[1], H @ kappa, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(out[2], t, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(out[3], coriolis, rtol=1e-12, atol=1e-13)
    Hu = H @ u
    np.testing.assert_allclose(scalars[:4], [Hu @ t, Hu @ Hu, Hu @ gravity, kappa @ kappa], rtol=1e-12)
    k = (Hu @ t) / (Hu @ Hu)
    assert scalars[9] == pytest.approx(k, rel=1e-12)
    np.testing.assert_allclose(out[4], -k * u, rtol=1e-12, atol=1e-15)
    speeds = max_speed(JointLimits(velocity=velocity, effort=effort), u, t, gravity)
    assert scalars[4] == pytest.approx(speeds.velocity, rel=1e-14)
    assert np.sqrt(scalars[5]) == pytest.approx(speeds.torque_without_gravity, rel=1e-14)
    assert scalars[7] == (1.0 if not np.isnan(speeds.torque) else 0.0)
    if scalars[7]:
        assert np.sqrt(scalars[6]) == pytest.approx(speeds.torque, rel=1e-14)
    assert scalars[8] == 0.0
    q[3] = 1.5  # above the upper limit
    kinetic_kernels.kinetic_terms(H_upper, factors, bias, coriolis + gravity, gravity, u, q, limits, out, scalars)
    assert scalars[8] == 1.0
    limits[:] = np.nan  # no limits at all: NaN bounds, never outside
    kinetic_kernels.kinetic_terms(H_upper, factors, bias, coriolis + gravity, gravity, u, q, limits, out, scalars)
    assert np.isnan(scalars[4:8]).all() and scalars[8] == 0.0


@pytest.mark.parametrize("law", list(law_kernels.LAW_CODES))
def test_redundancy_one_step_against_numpy(law):
    rng = np.random.default_rng(8)
    m, n = 2, 3
    J = rng.normal(size=(m, n))
    A = rng.normal(size=(n, n))
    H = A @ A.T + np.eye(n)
    bias, nonlinear, qd = rng.normal(size=m), rng.normal(size=n), rng.normal(size=n)
    error, xd, xdd = rng.normal(size=m), rng.normal(size=m), rng.normal(size=m)
    gains = np.array([[100.0, 90.0], [20.0, 15.0]])
    out = np.empty((3, n))
    law_kernels.redundancy_one_step(J, bias, H, nonlinear, qd, error, xd, xdd, gains, law_kernels.LAW_CODES[law], 0.7,
                                np.empty((n + 2, m)), np.empty(n), out)
    required = xdd + gains[1] * (xd - J @ qd) + gains[0] * error - bias
    particular = np.linalg.pinv(J) @ required
    u = generalized_cross_product(J)
    u /= np.linalg.norm(u)
    tau_bar = H @ particular + nonlinear
    Hu = H @ u
    a = -(Hu @ tau_bar) / (Hu @ Hu)
    weighted = np.linalg.solve(H, J.T)  # H^-1 J^T
    inertia_weighted = weighted @ np.linalg.solve(J @ weighted, required)
    a = {"pseudoinverse": 0.0, "torque-min": a, "stabilized": 0.0 if (u @ qd) * a > 0 else a,
         "null-space-damping": a - 0.7 * (u @ qd), "inertia-weighted": u @ (inertia_weighted - particular)}[law]
    np.testing.assert_allclose(out[0], particular + a * u, rtol=1e-12, atol=1e-13)
    np.testing.assert_allclose(out[1], H @ (particular + a * u) + nonlinear, rtol=1e-12, atol=1e-12)
    if law == "inertia-weighted":
        np.testing.assert_allclose(out[0], inertia_weighted, rtol=1e-12, atol=1e-13)


def test_cholesky_based_steps_refuse_what_is_not_positive_definite():
    """Statuses, not wrong numbers: 1 where the task matrix is singular, 2 where H is not positive definite."""
    J = np.array([[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])  # rank 1
    H, n = np.eye(3), np.zeros(3)
    two, out = np.zeros(2), np.empty((2, 3))
    gains = np.ones(2)
    assert law_kernels.impedance_step(J, H, n, n, n, two, two, gains, gains, n, 0.0, 3, out) == 1
    assert law_kernels.operational_space_step(J, two, H, n, n, n, two, two, two, gains, gains, n, True, True, out) == 1
    J = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    indefinite = np.diag([1.0, -1.0, 1.0])
    assert law_kernels.impedance_step(J, indefinite, n, n, n, two, two, gains, gains, n, 0.0, 3, out) == 2
    assert law_kernels.operational_space_step(J, two, indefinite, n, n, n, two, two, two, gains, gains, n, True, True,
                                          out) == 2


def test_one_configuration_terms_are_kinetic_terms_with_the_speeds_of_speeds_from_bounds():
    """Bit-identical to kinetic_terms followed by the Python arithmetic of the result (speeds_from_bounds)."""
    from selfmotion.pointwise.speed_limits import speeds_from_bounds

    rng = np.random.default_rng(4)
    n = 7
    J = jacobian_with(np.array([2.0, 1.5, 1.0, 0.8, 0.5, 0.3]), n, seed=6)
    factors, u, *_ = factor(J)
    A = rng.normal(size=(n, n))
    H = A @ A.T + n * np.eye(n)
    bias, gravity, coriolis = rng.normal(size=6), rng.normal(size=n) * 10, rng.normal(size=n)
    q = rng.uniform(-1, 1, n)
    effort, velocity = rng.uniform(5, 50, n), rng.uniform(1, 3, n)
    for case, (with_effort, with_velocity) in enumerate([(True, True), (True, False), (False, True), (False, False)]):
        limits = np.stack([effort if with_effort else np.full(n, np.nan),
                           velocity if with_velocity else np.full(n, np.nan), -np.ones(n), np.ones(n)])
        if case == 1:
            limits[0, 2] = abs(gravity[2]) / 2  # gravity alone exceeds joint 2's effort: torque NaN
        out, scalars = np.empty((5, n)), np.empty(10)
        kinetic_kernels.kinetic_terms(H, factors, bias, coriolis + gravity, gravity, u, q, limits, out, scalars)
        values = np.full((kinetic_kernels.values_rows(n), n), np.nan)
        values[kinetic_kernels.NULL_VECTOR] = u
        pinocchio_gravity = gravity.copy()
        result = kinetic_kernels.one_configuration_terms(H, coriolis + gravity, pinocchio_gravity, bias, factors, q,
                                                         limits, values)
        rows = (kinetic_kernels.CURVATURE, kinetic_kernels.TORQUE_INERTIAL, kinetic_kernels.SUSTAINING_TORQUE,
                kinetic_kernels.TORQUE_CORIOLIS, kinetic_kernels.HOMOGENEOUS)
        for row, expected in zip(rows, out):
            np.testing.assert_array_equal(values[row], expected)
        np.testing.assert_array_equal(values[kinetic_kernels.TORQUE_GRAVITY], gravity)
        assert not np.shares_memory(values, pinocchio_gravity)
        speeds = speeds_from_bounds(scalars[4] if with_velocity else None, scalars[5] if with_effort else None,
                                    scalars[6] if with_effort else None, scalars[7] == 1.0)
        expected = (scalars[0], scalars[9], scalars[2] / scalars[1], 1.0 / np.sqrt(scalars[3]),
                    speeds.torque, speeds.torque_without_gravity, speeds.velocity, speeds.overall, scalars[8])
        np.testing.assert_array_equal(np.array(result, dtype=float),
                                      np.array([np.nan if x is None else x for x in expected], dtype=float))
        assert np.isnan(result[4]) == (case != 0)  # case 1: gravity too heavy; 2, 3: no effort limits


def test_factor_configuration_is_factor_jacobian_and_refuses_what_the_validation_refuses():
    from selfmotion.validation import MAX_JOINT_VALUE

    J = jacobian_with(np.array([2.0, 1.5, 1.0, 0.8, 0.5, 0.3]), 7, seed=2)
    reference_factors, reference_u, smallest, largest, _ = factor(J)
    factors, u = np.empty((9, 6)), np.empty(7)
    q = np.zeros(7)
    assert kinetic_kernels.factor_configuration(J, q, factors, u) == smallest / largest
    np.testing.assert_array_equal(factors, reference_factors)
    np.testing.assert_array_equal(u, reference_u)
    q[6] = MAX_JOINT_VALUE
    assert kinetic_kernels.factor_configuration(J, q, factors, u) == smallest / largest
    for bad in (np.nan, np.inf, -np.inf, np.nextafter(MAX_JOINT_VALUE, np.inf), -1e300):
        q[6] = bad
        assert kinetic_kernels.factor_configuration(J, q, factors, u) == kinetic_kernels.REFUSED_Q


def test_kernels_refuse_work_arrays_too_small_instead_of_writing_past_them():
    J = jacobian_with(np.array([2.0, 1.0]), 3, seed=1)
    with pytest.raises(ValueError, match="work arrays"):
        kernels.factor_jacobian(J, np.empty((4, 2)), np.empty(3))
    factors, u, *_ = factor(J)
    n3 = np.ones(3)
    with pytest.raises(ValueError, match="work arrays"):
        kinetic_kernels.kinetic_terms(np.eye(3), factors, np.ones(2), n3, n3, u, n3, np.ones((4, 3)), np.empty((4, 3)),
                              np.empty(10))
    with pytest.raises(ValueError, match="work arrays"):
        kinetic_kernels.kinetic_terms(np.eye(3), factors, np.ones(2), n3, n3, u, n3, np.ones((4, 3)), np.empty((5, 3)),
                              np.empty(9))
    with pytest.raises(ValueError, match="values must be"):
        kinetic_kernels.one_configuration_terms(np.eye(3), n3, n3, np.ones(2), factors, n3, np.ones((4, 3)),
                                                np.empty((7, 3)))
    with pytest.raises(ValueError, match="work arrays"):
        law_kernels.redundancy_one_step(J, np.ones(2), np.eye(3), n3, n3, np.ones(2), np.ones(2), np.ones(2),
                                    np.ones((2, 2)), 1, 0.0, factors, u, np.empty((2, 3)))


def test_batched_kernels_equal_the_single_ones():
    rng = np.random.default_rng(1)
    J = np.stack([jacobian_with(np.sort(rng.uniform(0.1, 2.0, 6))[::-1], 7, seed=s) for s in range(5)])
    factors, u, measure = kernels.factor_jacobians(J)
    assert not np.isnan(measure).any()
    for i in range(5):
        single_factors, single_u, smallest, largest, _ = factor(J[i])
        np.testing.assert_array_equal(factors[i], single_factors)
        np.testing.assert_array_equal(u[i], single_u)
        assert measure[i] == smallest / largest


def test_task_inertia_inverse_is_h_inverse_j_transpose_and_j_h_inverse_j_transpose():
    """W = H^-1 J^T and G = J W from the Cholesky factor of H, against NumPy's solve (random SPD H)."""
    from selfmotion.kinematics.linalg_kernels import cholesky, task_inertia_inverse

    rng = np.random.default_rng(7)
    for n, m in ((7, 6), (6, 6), (9, 3)):
        A = rng.normal(size=(n, n))
        H = A @ A.T + n * np.eye(n)
        J = rng.normal(size=(m, n))
        L = np.empty((n, n))
        assert cholesky(H, L)
        W, G = np.empty((n, m)), np.empty((m, m))
        task_inertia_inverse(L, J, W, G)
        reference = np.linalg.solve(H, J.T)
        np.testing.assert_allclose(W, reference, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(G, J @ reference, rtol=1e-12, atol=1e-13)

"""The continuation's compiled null vector and Newton step (selfmotion.curves.step_kernels) against factor_jacobian and NumPy."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from selfmotion.kinematics.linalg_kernels import factor_jacobian
from selfmotion.kinematics.linalg import generalized_cross_product
from selfmotion.curves.step_kernels import QR_CONDITION_FLOOR, minimum_norm_step, oriented_null_direction

finite = st.floats(-3.0, 3.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, (6, 7), elements=finite), arrays(np.float64, (7,), elements=finite))
def test_the_null_vector_is_factor_jacobians_oriented_along_the_reference(J, reference):
    F, w, u = np.empty((9, 6)), np.empty(7), np.empty(7)
    sign = oriented_null_direction(J, reference, F, u)
    cross = generalized_cross_product(J)  # the convention's orientation, independently
    if np.linalg.matrix_rank(J) < 6 or np.linalg.norm(cross) < 1e-6:
        return
    smallest, _, _ = factor_jacobian(J, np.empty((9, 6)), w)
    assert smallest > 0
    expected = w if w @ reference >= 0 else -w
    assert np.array_equal(u, expected) and sign == (1.0 if w @ reference >= 0 else -1.0)
    assert np.sign(cross @ w) == 1.0  # factor_jacobian's u is the convention's
    assert np.max(np.abs(J @ u)) < 1e-12 * max(1.0, np.abs(J).max()) and abs(u @ u - 1) < 1e-14


def test_a_rank_deficient_or_non_finite_jacobian_has_no_direction():
    F, u = np.empty((9, 6)), np.empty(7)
    J = np.random.default_rng(0).normal(size=(6, 7))
    singular = np.vstack([J[:5], np.zeros((1, 7))])
    assert oriented_null_direction(singular, np.ones(7), F, u) == 0.0
    broken = J.copy()
    broken[2, 3] = np.nan
    assert oriented_null_direction(broken, np.ones(7), F, u) == 0.0


def test_the_newton_step_is_the_pseudoinverse_where_well_conditioned_and_refuses_elsewhere():
    rng = np.random.default_rng(1)
    F, out = np.empty((9, 6)), np.empty(7)
    for _ in range(20):
        J, e = rng.normal(size=(6, 7)), rng.normal(size=6)
        assert minimum_norm_step(J, e, F, out)
        assert np.max(np.abs(out - np.linalg.pinv(J) @ e)) < 1e-12
    J = rng.normal(size=(6, 7))
    J[5] = J[4] + 0.1 * QR_CONDITION_FLOOR * rng.normal(size=7)  # cond(J) ~ 1e5: beyond the floor
    assert not minimum_norm_step(J, rng.normal(size=6), F, out)


def test_the_work_arrays_are_checked():
    with pytest.raises(ValueError, match="factors"):
        oriented_null_direction(np.ones((6, 7)), np.ones(7), np.empty((3, 6)), np.empty(7))

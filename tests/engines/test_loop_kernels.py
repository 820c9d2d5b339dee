"""The MuJoCo loop's compiled bookkeeping (selfmotion.engines.loop_kernels) against the NumPy statements it replaces."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from selfmotion.engines.loop_kernels import ABOVE_EFFORT, NOT_FINITE, RECORDED, finite_state, record_update

N = 7
VALUES = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64), st.floats(-1e3, 1e3))


@settings(max_examples=200, deadline=None)
@given(arrays(float, N, elements=VALUES), arrays(float, N, elements=VALUES))
def test_finite_state_is_numpys(q, qd):
    assert finite_state(q, qd) == bool(np.isfinite(q).all() and np.isfinite(qd).all())


@settings(max_examples=200, deadline=None)
@given(arrays(float, N, elements=VALUES), arrays(float, N, elements=st.floats(0.0, 1e3)), st.integers(0, 4))
def test_record_update_is_the_numpy_record(tau, effort, index):
    rng = np.random.default_rng(index)
    q, qd, qdd = rng.normal(size=(3, N))
    times, rows = np.zeros(5), tuple(np.zeros((5, N)) for _ in range(4))
    status = record_update(index, 0.25, q, qd, tau, qdd, times, *rows, effort)
    if not np.isfinite(tau).all():
        assert status == NOT_FINITE
        assert not times.any() and not any(row.any() for row in rows)
        return
    assert status == (ABOVE_EFFORT if (np.abs(tau) > effort).any() else RECORDED)
    assert times[index] == 0.25
    for row, value in zip(rows, (q, qd, tau, qdd)):
        np.testing.assert_array_equal(row[index], value)
        assert not np.delete(row, index, axis=0).any()


def test_record_update_refuses_a_row_past_the_record():
    vectors = np.zeros((4, N))
    with pytest.raises(ValueError, match="wrong size"):
        record_update(5, 0.0, *vectors[:3], vectors[3], np.zeros(5), *(np.zeros((5, N)) for _ in range(4)),
                      np.full(N, np.inf))


def test_arc_length_is_the_svd_arc_length():
    """The engine's arc length from the compiled QR's null vector equals the batched-SVD one it replaced."""
    import selfmotion as sm
    from selfmotion.engines.mujoco import _arc_length
    from selfmotion.kinematics.linalg import oriented_null_vector
    from scipy.integrate import cumulative_trapezoid

    arm = sm.load("panda")
    rng = np.random.default_rng(1)
    ready = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    q = ready + np.cumsum(rng.normal(scale=0.02, size=(400, 7)), axis=0)
    qd = rng.normal(size=(400, 7))
    t = np.arange(400) * 1e-3
    jacobians = np.array([arm.jacobian(qi) for qi in q])
    expected = cumulative_trapezoid(np.einsum("kn,kn->k", oriented_null_vector(jacobians), qd), t, initial=0.0)
    got = _arc_length(arm, t, q, qd)
    assert np.max(np.abs(got - expected)) <= 1e-12 * np.max(np.abs(expected))
    singular = q.copy()
    singular[200] = 0.0  # the stretched Panda: the SVD path, which falls back to the path length
    np.testing.assert_array_equal(_arc_length(arm, t, singular, qd),
                                  cumulative_trapezoid(np.linalg.norm(qd, axis=1), t, initial=0.0))

"""Tests of selfmotion.pointwise.speed_limits: the largest sustainable self-motion speed under joint limits."""

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from selfmotion.robots.base import JointLimits
from selfmotion.pointwise.speed_limits import max_speed, max_speed_batch

finite = st.one_of(st.just(0.0), st.floats(1e-3, 50.0), st.floats(-50.0, -1e-3))  # no subnormal torques
nonzero_u = st.one_of(st.floats(0.01, 0.99), st.floats(-0.99, -0.01))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(finite, finite, st.floats(0.5, 40.0), nonzero_u, st.floats(0.1, 5.0)),
                min_size=2, max_size=6))
def test_the_limit_speed_is_the_largest_one_every_joint_allows(rows):
    """At s = max_speed every |s^2 t_i + g_i| <= tau_max_i, one joint is at its limit, and the batch agrees."""
    t, g, effort, u, velocity = (np.array(column) for column in zip(*rows))
    assume(np.any(t != 0.0))  # a finite limit (t = 0 everywhere: any speed is free)
    g = np.clip(g, -0.9 * effort, 0.9 * effort)  # holdable at rest
    limits = JointLimits.create(len(t), effort=effort, velocity=velocity)
    result = max_speed(limits, u, t, g)
    s = result.torque
    assert np.all(np.abs(s**2 * t + g) <= effort * (1 + 1e-12) + 1e-12)
    assert np.max(np.abs(s**2 * t + g) / effort) > 1 - 1e-9  # a faster speed breaks a limit
    assert result.torque_without_gravity == min(math.sqrt(e / abs(x)) for e, x in zip(effort, t) if x)
    assert math.isclose(result.velocity, float(np.min(velocity / np.abs(u))), rel_tol=1e-15)
    assert result.overall == min(result.torque, result.velocity)
    with np.errstate(divide="ignore"):  # t_i = 0: that joint sets no bound
        batch = max_speed_batch(limits, u[None], t[None], g[None])
    for name in ("torque", "torque_without_gravity", "velocity", "overall"):
        assert math.isclose(getattr(batch, name)[0], getattr(result, name), rel_tol=1e-12)


def test_gravity_beyond_a_limit_is_nan_and_no_limits_are_none():
    limits = JointLimits.create(2, effort=np.array([10.0, 10.0]))
    held = max_speed(limits, np.array([0.6, 0.8]), np.array([1.0, -2.0]), np.array([11.0, 0.0]))
    assert math.isnan(held.torque) and math.isnan(held.overall) and held.velocity is None
    free = max_speed(JointLimits.create(2), np.array([0.6, 0.8]), np.array([1.0, -2.0]), np.zeros(2))
    assert free.torque is None and free.velocity is None and free.overall is None

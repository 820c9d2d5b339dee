"""The compiled planar kernels (selfmotion.kinematics.planar_kernels): the closed-form kinetics against the NumPy reference.

The continuation step kernel is tested against the NumPy step in tests/curves/test_step.py.
"""

from __future__ import annotations

from dataclasses import fields

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from selfmotion.pointwise import kinetics, kinetics_batch
from selfmotion.pointwise.planar import planar3_kinetics, planar3_kinetics_reference
from selfmotion.kinematics.planar_kernels import planar3_kinetics_kernel
from selfmotion.robots.planar import PlanarArm, paper_arm

ARMS = {
    "paper": paper_arm(),
    "gravity and both limits": PlanarArm([0.7, 1.1, 0.4], [3.0, 5.0, 1.5], com=[0.3, 0.6, 0.1],
                                         inertias=[0.2, 0.4, 0.05], gravity=9.81).with_limits(
        effort=[250.0, 100.0, 10.0], velocity=[2.0, 3.0, 4.0]),  # gravity holdable
    "velocity limit only": paper_arm().with_limits(velocity=[1.0, 0.5, 2.0]),
    "effort limit only, gravity": paper_arm().with_gravity(-3.0).with_limits(effort=[500.0, 1.0, 300.0]),
}


def _assert_same(fast, reference, rtol: float = 1e-12) -> None:
    for field in fields(fast):
        a, b = getattr(fast, field.name), getattr(reference, field.name)
        if field.name == "max_speed":
            for speed in fields(a):
                x, y = getattr(a, speed.name), getattr(b, speed.name)
                assert (x is None) == (y is None), speed.name
                if x is not None:
                    np.testing.assert_allclose(x, y, rtol=rtol, atol=1e-300, err_msg=speed.name)
        elif a.dtype.kind in "Ub":
            np.testing.assert_array_equal(a, b, err_msg=field.name)
        else:
            assert a.shape == b.shape, field.name
            np.testing.assert_allclose(a, b, rtol=rtol, atol=1e-12 * max(1.0, np.nanmax(np.abs(b), initial=0.0)),
                                       err_msg=field.name)


@pytest.mark.parametrize("name", list(ARMS))
def test_the_compiled_kinetics_is_the_numpy_reference(name):
    arm = ARMS[name]
    rng = np.random.default_rng(7)
    q = rng.uniform(-np.pi, np.pi, (2000, 3))
    q[3] = [0.4, 0.0, 0.0]  # stretched out: singular
    q[4] = [0.1, np.pi, 0.0]  # folded back: singular
    q[5] = [0.2, 1e-6, -1e-6]  # next to the singular point
    fast, reference = planar3_kinetics(arm, q), planar3_kinetics_reference(arm, q)
    assert fast.singular[[3, 4]].all() and not fast.singular[5]
    _assert_same(fast, reference)


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, (5, 3), elements=st.floats(-20.0, 20.0, allow_nan=False)))
def test_the_compiled_kinetics_is_the_numpy_reference_anywhere(q):
    for arm in ARMS.values():
        _assert_same(planar3_kinetics(arm, q), planar3_kinetics_reference(arm, q))


def test_a_large_batch_is_one_call_and_matches_the_single_configurations():
    arm = ARMS["gravity and both limits"]
    q = np.random.default_rng(2).uniform(-np.pi, np.pi, (70_000, 3))  # more than kinetics' block of 65536
    batch = kinetics_batch(arm, q, on_singular="nan", joint_limits="ignore")
    for index in (0, 65_536, 69_999):
        one = kinetics(arm, q[index])
        np.testing.assert_allclose(batch.sustaining_torque[index], one.sustaining_torque, rtol=1e-9, atol=1e-9)
        assert batch.speed_decay_rate[index] == pytest.approx(one.speed_decay_rate, rel=1e-9, abs=1e-12)
        assert batch.max_speed.velocity[index] == pytest.approx(one.max_speed.velocity, rel=1e-9)
        assert batch.max_speed.torque[index] == pytest.approx(one.max_speed.torque, rel=1e-9, nan_ok=True)


def test_the_kernel_checks_its_work_arrays():
    arm = paper_arm()
    with pytest.raises(ValueError, match="vectors"):
        planar3_kinetics_kernel(np.zeros((4, 3)), arm.lengths, arm.mass_matrix, arm.inertias, 0.0,
                                arm.gravity_moment, np.full((2, 3), np.nan), 1e-10, np.empty((7, 2, 3)),
                                np.empty((9, 4)))

"""The orientation errors of the presets are theta a, sin(theta/2) a and sin(theta) a of the rotation still to go,
R_d R^T = exp(theta a), built here from exp3 of a random axis and angle; slerp follows the geodesic."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
from hypothesis import given, settings
from hypothesis import strategies as st

from selfmotion.controllers.orientation import (cross_product_error, log_error, quaternion_error, quaternion_of,
                                                slerp)

vectors = st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 1e-3)
angles = st.floats(0.0, 3.1)


@settings(max_examples=200, deadline=None)
@given(vectors, angles, vectors, angles)
def test_each_error_is_its_function_of_the_angle_still_to_go(axis, angle, base_axis, base_angle):
    axis = np.array(axis) / np.linalg.norm(axis)
    current = pin.exp3(np.array(base_axis) / np.linalg.norm(base_axis) * base_angle)
    target = pin.exp3(angle * axis) @ current  # R_d R^T = exp(angle axis), in world axes
    np.testing.assert_allclose(log_error(target, current), angle * axis, atol=1e-9)
    np.testing.assert_allclose(quaternion_error(target, current), np.sin(angle / 2) * axis, atol=1e-12)
    np.testing.assert_allclose(cross_product_error(target, current), np.sin(angle) * axis, atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(vectors, angles, st.floats(0.0, 1.0))
def test_slerp_moves_a_fraction_of_the_angle_along_the_shorter_arc(axis, angle, fraction):
    axis = np.array(axis) / np.linalg.norm(axis)
    start = pin.exp3(np.array([0.3, -0.2, 0.5]))
    end = pin.exp3(angle * axis) @ start
    np.testing.assert_allclose(slerp(start, end, fraction), pin.exp3(fraction * angle * axis) @ start, atol=1e-9)


def test_the_quaternion_is_on_the_w_nonnegative_hemisphere():
    half_turn_plus = pin.exp3(np.array([0.0, 0.0, 3.14159]))
    assert quaternion_of(half_turn_plus)[3] >= 0.0
    np.testing.assert_allclose(np.linalg.norm(quaternion_of(half_turn_plus)), 1.0)

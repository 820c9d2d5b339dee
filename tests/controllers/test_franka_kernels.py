"""The compiled Franka step (selfmotion.controllers.franka_kernels) against the NumPy step it replaces.

The NumPy step (``compiled = False``) is the reference: two controllers, one of each, step through the same
random states (and sequences of them, so that the torque-rate saturation and the per-cycle filter carry
state from call to call), and every torque, acceleration, command and filtered state agrees to 1e-12
relative. The quaternion and slerp kernels are checked against Pinocchio/Eigen's directly.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import selfmotion as sm
from selfmotion.controllers.franka import FRANKA_PRESETS
from selfmotion.controllers.franka_kernels import quaternion_of, rotation_of, slerp
from selfmotion.controllers.orientation import slerp as numpy_slerp

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
RELATIVE = 1e-12


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


def _close(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert np.linalg.norm(a - b) <= RELATIVE * max(np.linalg.norm(b), 1e-300), (a, b)


def _pair(panda, name, **options):
    cls = FRANKA_PRESETS[name]
    reference, compiled = cls(panda, **options), cls(panda, **options)
    reference.compiled = False
    return reference, compiled


CASES = [("franka-ros", {}), ("franka-ros", {"delta_tau_max": 1.0, "filter_params": 0.005}),
         ("franka-ros", {"delta_tau_max": 0.05}), ("franka-ros", {"filter_params": 0.3}),
         ("franka-ros2", {}), ("franka-ros2", {"filter_params": 0.005}), ("franka-ros2", {"demo_motion": True}),
         ("libfranka", {})]


@pytest.mark.parametrize("name,options", CASES)
def test_compiled_step_is_the_numpy_step(panda, name, options):
    rng = np.random.default_rng(22)
    target = panda.task(READY + rng.uniform(-0.3, 0.3, 7))  # an equilibrium away from the first tip
    if "demo_motion" not in options:
        options = {**options, "target": target}
    reference, compiled = _pair(panda, name, **options)
    compiled._numpy_step = lambda *args: pytest.fail("the compiled step fell back to NumPy")
    for k in range(40):  # one trajectory of random states: the saturation and the filter carry state
        q = READY + rng.uniform(-0.4, 0.4, 7)
        qd = rng.uniform(-0.8, 0.8, 7)
        t = 0.001 * k
        expected = reference.step(q, qd, t)
        got = compiled.step(q, qd, t)
        _close(got, expected)
        _close(compiled.last_qdd, reference.last_qdd)
        _close(compiled.command_torque(), reference.command_torque())
        _close(compiled._K, reference._K)
        _close(compiled._D, reference._D)
        assert (compiled._k_ns is None) == (reference._k_ns is None)
        if reference._k_ns is not None:
            _close(compiled._k_ns, reference._k_ns)
        for a, b in zip(compiled._pose_d, reference._pose_d):
            _close(a, b)
        _close(compiled.nullspace_law.stiffness, reference.nullspace_law.stiffness)
    compiled.reset()
    reference.reset()
    q = READY + 0.1
    _close(compiled.step(q, np.zeros(7), 0.0), reference.step(q, np.zeros(7), 0.0))


def test_returned_torques_are_not_overwritten(panda):
    """Each step returns a fresh array: a caller that keeps the torque keeps its value."""
    ctl = FRANKA_PRESETS["franka-ros"](panda, delta_tau_max=1.0, filter_params=0.005)
    first = ctl.step(READY, np.zeros(7), 0.0)
    kept = first.copy()
    ctl.step(READY + 0.1, np.ones(7), 0.001)
    np.testing.assert_array_equal(first, kept)


def test_a_nan_state_takes_the_numpy_path(panda):
    reference, compiled = _pair(panda, "franka-ros")
    q = READY.copy()
    q[2] = np.nan
    with np.errstate(invalid="ignore"):
        try:
            expected = reference.step(q, np.zeros(7), 0.0)
        except Exception as error:  # noqa: BLE001 - the same error from both paths
            with pytest.raises(type(error)):
                compiled.step(q, np.zeros(7), 0.0)
            return
        np.testing.assert_array_equal(np.isnan(compiled.step(q, np.zeros(7), 0.0)), np.isnan(expected))


def _random_rotation(rng):
    return pin.exp3(rng.uniform(-np.pi, np.pi, 3) * rng.uniform(0.0, 1.0))


def test_quaternion_and_rotation_are_eigens():
    rng = np.random.default_rng(5)
    rotations = [_random_rotation(rng) for _ in range(200)]
    rotations += [np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0]), np.diag([-1.0, -1.0, 1.0]), np.eye(3)]
    for R in rotations:  # every branch of Eigen's method: trace > 0 and each largest diagonal
        out = np.empty(4)
        quaternion_of(R, out)
        np.testing.assert_allclose(out, pin.Quaternion(R).coeffs(), rtol=0, atol=1e-15)
        back = np.empty((3, 3))
        rotation_of(out, back)
        x, y, z, w = out
        np.testing.assert_allclose(back, pin.Quaternion(w, x, y, z).toRotationMatrix(), rtol=0, atol=1e-15)


@pytest.mark.parametrize("fraction", [0.0, 0.005, 0.5, 1.0])
def test_slerp_is_the_numpy_slerp(fraction):
    rng = np.random.default_rng(7)
    for _ in range(100):
        start = _random_rotation(rng)
        end = start @ pin.exp3(rng.uniform(-1.0, 1.0, 3) * 10.0 ** rng.uniform(-14, 0.5))  # near and far
        out = np.empty((3, 3))
        slerp(start, end, fraction, out)
        np.testing.assert_allclose(out, numpy_slerp(start, end, fraction), rtol=0, atol=1e-14)

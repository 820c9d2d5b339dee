"""The compiled robosuite OSC step (selfmotion.controllers.robosuite_kernels) against the NumPy step it replaces.

The NumPy step (``compiled = False``, robosuite's ``inv``/``pinv``) is the reference: two controllers, one of
each, step through the same random states with random goals and gains, coupled and uncoupled, and torques and
accelerations agree to 1e-12 relative. Near a singularity the kernel hands over to the NumPy path.
"""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.controllers.robosuite import RobosuiteOscController

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
RELATIVE = 1e-12


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


def _close(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert np.linalg.norm(a - b) <= RELATIVE * np.linalg.norm(b), (a, b)


@pytest.mark.parametrize("options", [{}, {"uncouple_pos_ori": False}, {"nullspace_kp": 0.0},
                                     {"kp": [300.0, 50.0, 150.0, 80.0, 200.0, 10.0], "damping_ratio": 0.7}])
def test_compiled_step_is_the_numpy_step(panda, options):
    rng = np.random.default_rng(3)
    for k in range(40):
        target = panda.task(READY + rng.uniform(-0.3, 0.3, 7))
        posture = READY + rng.uniform(-0.3, 0.3, 7)
        reference = RobosuiteOscController(panda, target=target, posture=posture, **options)
        compiled = RobosuiteOscController(panda, target=target, posture=posture, **options)
        reference.compiled = False
        compiled._numpy_step = lambda *args: pytest.fail("the compiled step fell back to NumPy")
        q = READY + rng.uniform(-0.4, 0.4, 7)
        qd = rng.uniform(-0.8, 0.8, 7)
        expected = reference.step(q, qd, 0.002 * k)
        _close(compiled.step(q, qd, 0.002 * k), expected)
        _close(compiled.last_qdd, reference.last_qdd)
        _close(compiled.command_torque(), reference.command_torque())


def test_near_a_singularity_the_numpy_path_decides(panda):
    q = np.zeros(7)  # the Panda stretched upright: J loses rank
    reference, compiled = RobosuiteOscController(panda), RobosuiteOscController(panda)
    reference.compiled = False
    calls = []
    numpy_step = compiled._numpy_step
    compiled._numpy_step = lambda *args: calls.append(1) or numpy_step(*args)
    qd = np.full(7, 0.1)
    np.testing.assert_array_equal(compiled.step(q, qd, 0.0), reference.step(q, qd, 0.0))
    assert calls == [1]


def test_returned_torques_are_not_overwritten(panda):
    ctl = RobosuiteOscController(panda)
    first = ctl.step(READY, np.zeros(7), 0.0)
    kept = first.copy()
    ctl.step(READY + 0.1, np.ones(7), 0.002)
    np.testing.assert_array_equal(first, kept)

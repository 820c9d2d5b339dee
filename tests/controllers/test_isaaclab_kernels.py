"""The compiled IsaacLab OSC step (selfmotion.controllers.isaaclab_kernels) against the NumPy step it replaces.

The NumPy step (``compiled = False``) is the reference: two controllers, one of each, step through the same
random states with random targets and gains, with and without gravity compensation and the null-space
term, and torques, accelerations and commands agree to 1e-12 relative. Where IsaacLab's direct-solve test
is not certain (near a singularity) and for partial decoupling, the NumPy step runs.
"""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.controllers.isaaclab import IsaacLabOscController

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
RELATIVE = 1e-12


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


def _close(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert np.linalg.norm(a - b) <= RELATIVE * np.linalg.norm(b), (a, b)


@pytest.mark.parametrize("options", [{}, {"gravity_compensation": True}, {"nullspace_control": "none"},
                                     {"motion_stiffness": [300.0, 50.0, 150.0, 80.0, 200.0, 10.0],
                                      "motion_damping_ratio": 0.7, "nullspace_stiffness": 3.0,
                                      "nullspace_damping_ratio": 0.5}])
def test_compiled_step_is_the_numpy_step(panda, options):
    rng = np.random.default_rng(11)
    for k in range(40):
        target = panda.task(READY + rng.uniform(-0.3, 0.3, 7))
        posture = READY + rng.uniform(-0.3, 0.3, 7)
        reference = IsaacLabOscController(panda, target=target, posture=posture, **options)
        compiled = IsaacLabOscController(panda, target=target, posture=posture, **options)
        reference.compiled = False
        compiled._numpy_step = lambda *args: pytest.fail("the compiled step fell back to NumPy")
        q = READY + rng.uniform(-0.4, 0.4, 7)
        qd = rng.uniform(-0.8, 0.8, 7)
        _close(compiled.step(q, qd, k / 120.0), reference.step(q, qd, k / 120.0))
        _close(compiled.last_qdd, reference.last_qdd)
        _close(compiled.command_torque(), reference.command_torque())


@pytest.mark.parametrize("q, options", [(np.zeros(7), {}), (READY, {"partial_inertial_dynamics_decoupling": True}),
                                        (READY, {"inertial_dynamics_decoupling": False})])
def test_the_numpy_step_decides_where_the_kernel_does_not_apply(panda, q, options):
    reference, compiled = IsaacLabOscController(panda, **options), IsaacLabOscController(panda, **options)
    reference.compiled = False
    calls = []
    numpy_step = compiled._numpy_step
    compiled._numpy_step = lambda *args: calls.append(1) or numpy_step(*args)
    qd = np.full(7, 0.1)
    np.testing.assert_array_equal(compiled.step(q, qd, 0.0), reference.step(q, qd, 0.0))
    assert calls == [1]


def test_returned_torques_are_not_overwritten(panda):
    ctl = IsaacLabOscController(panda)
    first = ctl.step(READY, np.zeros(7), 0.0)
    kept = first.copy()
    ctl.step(READY + 0.1, np.ones(7), 1 / 120)
    np.testing.assert_array_equal(first, kept)

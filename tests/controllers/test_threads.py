"""One controller object shared between threads returns, for every call, the torque of that call's own state
(issue 18, item 2: before the step lock, 4 threads on 400 Panda states got torques wrong by up to 88 N m), and
bad inputs to ``step`` / ``controller`` are one-line ``InvalidInputError``s (issue 18, item 6)."""

from __future__ import annotations

import sys
import threading

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.controllers import CONTROLLERS
from selfmotion.errors import InvalidInputError

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


def _states(count):
    rng = np.random.default_rng(11)
    return [(READY + rng.uniform(-0.3, 0.3, 7), rng.uniform(-0.5, 0.5, 7)) for _ in range(count)]


@pytest.mark.parametrize("scheme", CONTROLLERS)
def test_a_controller_shared_between_threads_returns_each_states_own_torque(panda, scheme):
    target = panda.task(READY)
    options = {"posture": READY} if scheme not in sm.controllers.PAPER_SCHEMES else {}
    ctl = sm.controller(panda, scheme, target=target, **options)
    states = _states(120)
    expected = [np.array(ctl.step(q, qd, 0.0)) for q, qd in states]  # stateless presets: the same at any call
    got: list = [None] * len(states)
    old = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)  # switch threads as often as possible: a shared workspace shows at once
    try:
        barrier = threading.Barrier(4)

        def work(offset):
            barrier.wait()
            for index in range(offset, len(states), 4):
                got[index] = np.array(ctl.step(*states[index], 0.0))

        threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join()
    finally:
        sys.setswitchinterval(old)
    worst = max(float(np.abs(a - b).max()) for a, b in zip(got, expected))
    assert worst <= 1e-9, f"{scheme}: a shared controller returned a torque off by {worst:.3g} N m"


@pytest.mark.parametrize("scheme", ["cartesian-impedance", "operational-space", "pseudoinverse"])
def test_step_converts_lists_and_refuses_a_batch(panda, scheme):
    ctl = sm.controller(panda, scheme, target=panda.task(READY))
    from_lists = ctl.step(READY.tolist(), [0.0] * 7, 0)
    np.testing.assert_array_equal(from_lists, ctl.step(READY, np.zeros(7), 0.0))
    with pytest.raises(InvalidInputError, match="one state"):
        ctl.step(np.tile(READY, (3, 1)), np.zeros((3, 7)), 0.0)
    with pytest.raises(InvalidInputError, match=r"shape \(7,\)"):
        ctl.step(READY[:6], np.zeros(7), 0.0)
    with pytest.raises(InvalidInputError, match="NaN"):
        ctl.step(READY, [float("nan")] * 7, 0.0)
    with pytest.raises(InvalidInputError, match="numbers"):
        ctl.step(READY, ["fast"] * 7, 0.0)
    with pytest.raises(InvalidInputError, match="t must be a number"):
        ctl.step(READY, np.zeros(7), "now")


def test_controller_refuses_a_robot_name_with_the_fix():
    with pytest.raises(InvalidInputError, match=r"sm.load\('panda'\)"):
        sm.controller("panda", "cartesian-impedance")


@pytest.mark.parametrize("scheme", CONTROLLERS)
def test_every_controller_has_a_command_torque_which_differs_from_step_by_what_its_robot_adds(panda, scheme):
    ctl = sm.controller(panda, scheme, target=panda.task(READY))
    q = READY + 0.05
    tau = ctl.step(q, np.full(7, 0.1), 0.0)
    robot_adds = panda.gravity(q) if scheme in ("franka-ros", "franka-ros2", "libfranka", "isaaclab-osc") else 0.0
    np.testing.assert_allclose(tau - ctl.command_torque(), robot_adds, rtol=0, atol=1e-12)

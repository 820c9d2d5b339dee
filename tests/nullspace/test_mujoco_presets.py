"""The presets' self-motion modes against MuJoCo at each preset's own control rate (small cases; the full study:
docs/scripts/nullspace_gains.py).

A start pushed 0.2 rad of arc along the curve: MuJoCo's final elbow is the predicted equilibrium (1e-3 rad of
arc) and the response fitted by :func:`~selfmotion.nullspace.fit.fit_mode` has the predicted damping ratio
and settle time (10 %). The second arm is the Unitree G1's (no declared joint damping) for the OSC presets;
Franka's non-decoupled task gains diverge on its light wrist at 1 kHz (as predicted), so franka-ros's second
arm is the Baxter.
"""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.controllers import sampled_options
from selfmotion.engines.mujoco import simulate_mujoco
from selfmotion.nullspace import nullspace_mode
from selfmotion.nullspace.fit import fit_mode
from selfmotion.simulation.run import build_controller

pytest.importorskip("mujoco")

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
BAXTER = np.array([0.0, -0.5, 0.0, 1.2, 0.0, 0.8, 0.0])
PUSH = 0.2


def g1_pose(arm):
    """A pose inside the G1 arm's joint ranges (the docs script's rule for arms without a named pose)."""
    lo, hi = np.maximum(arm.limits.lower, -np.pi), np.minimum(arm.limits.upper, np.pi)
    return 0.5 * (lo + hi) + 0.3 * (hi - lo) * (np.random.default_rng(0).random(arm.n) - 0.5)


def _pushed(robot, preset, options, duration, per_cycle=False):
    arm = sm.load(robot)
    q = {"panda": READY, "baxter": BAXTER}.get(robot)
    q = g1_pose(arm) if q is None else q
    curve = sm.trace(arm, q)
    mode = nullspace_mode(arm, curve, preset, posture=q, **options)
    start = mode.start_mode
    rate = start.sampled.control_rate
    q0 = curve.configuration_at(PUSH)
    extra = sampled_options(preset) if per_cycle else {}
    ctl = build_controller(arm, q0, preset, None, None, 1.0, {"posture": q, **options, **extra})
    result = simulate_mujoco(arm, q0, np.zeros(arm.n), ctl, duration, control_rate=rate,
                             samples=int(duration * 500) + 1)
    assert result.status == "completed", result.reason
    x = PUSH + result.arc_length - start.equilibrium.arc_length
    return start, x, fit_mode(result.t, x, start.omega, start.damping_ratio)


CASES = [("panda", "robosuite-osc", {}, 4.0), ("g1", "robosuite-osc", {}, 3.0),
         ("panda", "isaaclab-osc", {"nullspace_damping_ratio": 0.7}, 3.0),
         ("g1", "isaaclab-osc", {"nullspace_damping_ratio": 0.7}, 3.0)]


@pytest.mark.parametrize(("robot", "preset", "options", "duration"), CASES)
def test_osc_presets_settle_where_and_how_predicted(robot, preset, options, duration):
    """robosuite-osc (500 Hz, its defaults: kp = 10, kv = 2 sqrt(kp)) and isaaclab-osc (120 Hz, k_ns = 10)."""
    start, x, fitted = _pushed(robot, preset, options, duration)
    assert start.sampled.control_rate == {"robosuite-osc": 500.0, "isaaclab-osc": 120.0}[preset]
    assert abs(x[-1]) < 1e-3
    assert fitted.damping_ratio == pytest.approx(start.damping_ratio, rel=0.1)
    assert fitted.settle_time == pytest.approx(start.settle_time, rel=0.1)


def test_franka_ros_defaults_damping_ratio_and_settle_time():
    """franka-ros as shipped (k_ns = 0.5, D_n = 2 sqrt(k_ns), 200 N/m) at 1 kHz on the Panda: zeta = 1 / sqrt(m) =
    2.53 and the 10.9 s settle time, fitted over the first 4 s (the slow pole is well inside them)."""
    start, _, fitted = _pushed("panda", "franka-ros", {}, 4.0)
    assert start.damping_ratio == pytest.approx(1.0 / np.sqrt(start.mass), rel=0.01)
    assert fitted.damping_ratio == pytest.approx(start.damping_ratio, rel=0.1)
    assert fitted.settle_time == pytest.approx(start.settle_time, rel=0.1)


@pytest.mark.slow
@pytest.mark.parametrize(("robot", "per_cycle"), [("panda", False), ("panda", True), ("baxter", False)])
def test_franka_ros_settles_where_and_as_slowly_as_predicted(robot, per_cycle):
    """franka-ros at 1 kHz, k_ns = 20 (the value its filter starts from, so the filter leaves k_ns alone), with
    and without the torque-rate saturation and filter the MuJoCo engine turns on. The equilibrium and the
    settle time (the slow pole of zeta = 1 / sqrt(m) = 2.5) are met; the fitted damping ratio is not: the fast
    pole (55 1/s on the Panda) is faster than the 200 N/m task holds the tip, so it is a 7-D motion, not the
    1-D mode (Panda: 2.12 without the per-cycle options, 1.59 with them, against 2.52; Baxter 1.16 against 3.66;
    at the default k_ns = 0.5 the fast pole is 8.7 1/s and the gap 5 %, the test above).
    """
    start, x, fitted = _pushed(robot, "franka-ros", {"nullspace_stiffness": 20.0}, 3.0, per_cycle)
    assert start.sampled.control_rate == 1000.0 and start.damping_ratio > 2.0
    assert abs(x[-1]) < 1e-3
    assert fitted.settle_time == pytest.approx(start.settle_time, rel=0.1)
    assert fitted.damping_ratio < 0.9 * start.damping_ratio  # the documented gap (docs/nullspace-gains.md)


def test_franka_ros_on_a_light_wrist_diverges_at_1_khz_as_predicted():
    """The G1's arm: Franka's default task gains need a faster loop than 1 kHz (the sampled check); MuJoCo agrees."""
    arm = sm.load("g1")
    q = g1_pose(arm)
    sampled = nullspace_mode(arm, q, "franka-ros", nullspace_stiffness=20.0, posture=q).start_sampled
    assert sampled.control_rate == 1000.0 and not sampled.controller_stable and sampled.controller_min_rate > 5000
    ctl = build_controller(arm, q, "franka-ros", None, None, 1.0, {"nullspace_stiffness": 20.0})
    result = simulate_mujoco(arm, q, 0.01 * np.ones(arm.n), ctl, 0.1, control_rate=1000.0)
    assert result.status == "diverged"

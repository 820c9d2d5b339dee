"""nullspace_gains: the recommended gains give the requested mode; conflicts and dangers are reported."""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.errors import InvalidInputError
from selfmotion.nullspace import nullspace_mode
from selfmotion.nullspace.gains import gain_flags, nullspace_gains

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


@pytest.fixture(scope="module")
def curve(panda):
    return sm.trace(panda, READY)


@pytest.mark.parametrize("zeta", [0.5, 0.7, 1.0, 2.0])
def test_settle_time_and_damping_ratio_are_met(panda, curve, zeta):
    advice = nullspace_gains(panda, curve, "cartesian-impedance", settle_time=0.8, damping_ratio=zeta)
    assert advice.settle_time == pytest.approx(0.8, rel=1e-9)
    assert advice.damping_ratio == pytest.approx(zeta, rel=1e-9)
    check = nullspace_mode(panda, curve, "cartesian-impedance", **advice.gains).start_mode
    assert check.settle_time == pytest.approx(0.8, rel=1e-9)
    assert not advice.unmet


def test_disturbance_sets_the_smallest_stiffness(panda, curve):
    tau = np.array([0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0])
    advice = nullspace_gains(panda, curve, "operational-space", damping_ratio=0.7, disturbance=tau)
    start = advice.mode.start_mode
    push = start.equilibrium.tangent @ tau
    margin = start.margin_plus if push > 0 else start.margin_minus
    assert abs(push) / start.equilibrium.stiffness == pytest.approx(margin.distance, rel=1e-9)
    slow = nullspace_gains(panda, curve, "operational-space", settle_time=20.0, disturbance=tau)
    assert slow.unmet and "disturbance needs" in slow.unmet[0]
    assert slow.gains["nullspace_stiffness"] == pytest.approx(advice.gains["nullspace_stiffness"], rel=1e-9)


def test_flags(panda, curve):
    low = nullspace_mode(panda, curve, "cartesian-impedance", nullspace_stiffness=50.0, nullspace_damping=0.1)
    assert any("damping ratio" in f for f in gain_flags(low))
    none = nullspace_mode(panda, curve, lambda q, qd: 20.0 * (READY - q) + 0.5 * qd)  # crisp's -1: negative damping
    assert any("<= 0" in f for f in gain_flags(none))
    tiago = sm.load("tiago_pro")
    q = np.array([0.0, 0.3, 0.0, 1.2, 0.0, 0.6, 0.0])
    fast = nullspace_mode(tiago, q, "cartesian-impedance", nullspace_stiffness=10.0)
    assert any("past its limit" in f for f in gain_flags(fast))
    star = curve.configuration_at(0.0)
    kappa = sm.kinetics(panda, star, joint_limits="ignore").curvature
    beyond = nullspace_mode(panda, curve, "cartesian-impedance", nullspace_stiffness=10.0,
                            posture=star + 1.5 * kappa / (kappa @ kappa))
    assert any("k = " in f for f in gain_flags(beyond))


def test_refusals(panda, curve):
    with pytest.raises(InvalidInputError, match="give a settle_time"):
        nullspace_gains(panda, curve)
    with pytest.raises(InvalidInputError, match="settle_time must be"):
        nullspace_gains(panda, curve, settle_time=-1.0)
    with pytest.raises(InvalidInputError, match="not a torque controller with a posture spring"):
        nullspace_gains(panda, curve, "torque-min", settle_time=1.0)


def test_tracing_options_trace_the_curve_once_for_every_trial():
    planar = sm.load("planar3")
    q = np.array([0.3, 1.2, 1.0])
    options = sm.TraceOptions(max_step=0.02, max_turn=0.02)
    advice = nullspace_gains(planar, q, "cartesian-impedance", settle_time=2.0, options=options)
    assert np.array_equal(advice.mode.curve.arc_length, sm.trace(planar, q, options=options).arc_length)
    assert advice.settle_time == pytest.approx(2.0, rel=1e-9)
    with pytest.raises(InvalidInputError, match="this curve is already traced"):
        nullspace_gains(planar, advice.mode.curve, "cartesian-impedance", settle_time=2.0, options=options)

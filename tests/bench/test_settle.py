"""The settle test: the exact linear settle time against an ODE solver, the arc measurement against the curve's
own projection, and the two predictions against each other where the 1-D premise holds."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import selfmotion as sm
from selfmotion.bench.settle import arc_positions, linear_settle_time, measured_settle, predict_settle
from selfmotion.nullspace.mode import settle_time
from selfmotion.nullspace.static_rest import project

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def panda_curve():
    arm = sm.load("panda")
    return arm, sm.trace(arm, READY)


@pytest.mark.parametrize("zeta", [0.3, 0.7, 1.0, 1.5, 4.0])
def test_linear_settle_time_matches_an_integrated_response(zeta):
    omega = 3.0

    def rate(_, y):
        return [y[1], -2 * zeta * omega * y[1] - omega ** 2 * y[0]]

    t = np.linspace(0.0, 40.0, 400_001)
    x = solve_ivp(rate, (0, 40), [1.0, 0.0], t_eval=t, rtol=1e-11, atol=1e-13).y[0]
    expected = measured_settle(t, x, 0.02)
    assert linear_settle_time(omega, zeta) == pytest.approx(expected, abs=2e-4)


def test_the_envelope_formula_is_short_at_critical_damping():
    omega = 2.0  # (1 + w t) e^(-w t) = 0.02 at w t = 5.83, against the envelope's 4
    assert linear_settle_time(omega, 1.0) * omega == pytest.approx(5.834, abs=2e-3)
    assert settle_time(omega, 1.0) * omega == pytest.approx(4.0)


def test_measured_settle():
    t = np.linspace(0, 1, 11)
    x = np.array([1, 0.5, 0.1, 0.03, 0.01, 0.0, 0, 0, 0, 0, 0])
    assert measured_settle(t, x, 0.02) == pytest.approx(0.3)
    assert np.isnan(measured_settle(t, np.ones(11), 0.02))  # still outside at the end: not settled


def test_arc_positions_agree_with_the_spline_projection(panda_curve):
    """The polyline's nearest point against :func:`project` (a bounded minimization on the curve's spline), on
    points on the curve between samples and up to 0.02 rad off it: the same arc to 1e-4 rad."""
    arm, curve = panda_curve
    rng = np.random.default_rng(3)
    sigmas = rng.uniform(0.0, curve.length, 12)
    points = np.array([curve.configuration_at(float(s)) for s in sigmas]) + rng.normal(0.0, 0.01, (12, arm.n))
    arcs, distances = arc_positions(curve, points)
    target = arm.task(READY)
    for point, arc, distance in zip(points, arcs, distances):
        exact = project(arm, curve, point, target)
        gap = (arc - exact.arc_length + 0.5 * curve.length) % curve.length - 0.5 * curve.length
        assert abs(gap) < 1e-4 and distance == pytest.approx(exact.off_curve, abs=1e-4)
    on, off = arc_positions(curve, np.array([curve.configuration_at(1.0)]))
    assert on[0] == pytest.approx(1.0, abs=1e-5) and off[0] < 1e-4


def test_the_1d_band_is_relative_to_the_push_from_sigma_star(panda_curve):
    """The run settles when within ``band`` of sigma*: from a push 0.1 rad from sigma* that is 4 % of the
    displacement, not 2 % (folded on the closed curve: sigma* just below its length)."""
    arm, curve = panda_curve
    stable = SimpleNamespace(omega=3.0, damping_ratio=0.7, settle_time=4.0 / 2.1,
                             equilibrium=SimpleNamespace(arc_length=curve.length - 0.1 + 0.2 - 0.2))
    prediction = predict_settle(arm, curve, "isaaclab-osc", READY, 0.0, {}, stable, 120.0, 0.004)
    assert prediction.one_d == pytest.approx(linear_settle_time(3.0, 0.7, 0.04))
    none = predict_settle(arm, curve, "isaaclab-osc", READY, 0.2, {}, None, 120.0, 0.004)
    assert np.isnan(none.one_d) and np.isnan(none.full) and np.isnan(none.longest) and none.rest is None


def test_both_predictions_agree_where_the_task_is_stiff(panda_curve):
    """isaaclab-osc at the Panda ready pose: the static rest is the pose, and the whole linearized loop's settle
    time is the 1-D mode's (within 5 %: no slow coupled mode)."""
    arm, curve = panda_curve
    mode = sm.nullspace_mode(arm, curve, "isaaclab-osc", control_rate=120.0)
    prediction = predict_settle(arm, curve, "isaaclab-osc", READY, 0.2, {}, mode.mode_at(0.2), 120.0, 0.004)
    assert prediction.rest is not None and np.max(np.abs(prediction.rest.q - READY)) < 1e-8
    assert prediction.loop is not None and prediction.loop.stable
    assert prediction.full == pytest.approx(prediction.one_d, rel=0.05)
    assert prediction.longest == max(prediction.full, prediction.one_d)

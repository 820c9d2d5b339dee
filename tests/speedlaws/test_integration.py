"""The speed law's integration: the compiled RK4 against SciPy's adaptive DOP853 (the reference, rtol 1e-10) on
the paper's arm and the Panda, on open windows and closed curves, to a blow-up and to an open end; its step
halved agrees with it (the run-time check is the same test)."""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion
from selfmotion import trace
from selfmotion.speedlaws import integration
from selfmotion.speedlaws.controller_law import predict_speed, predict_speed_scipy, speed_law_coefficients
from selfmotion.robots.planar import paper_arm

PANDA_READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def laws():
    curve = trace(paper_arm(), target=[2.0, 0.0])
    curve = curve[0] if isinstance(curve, list) else curve
    panda = selfmotion.load("panda")
    panda_curve = trace(panda, PANDA_READY)
    start = float(panda_curve.arc_length[0])
    return {
        "paper torque-min": (speed_law_coefficients(paper_arm(), curve, "torque-min"), float(curve.arc_length[0])),
        "panda osc window": (speed_law_coefficients(panda, panda_curve, "robosuite-osc", control_period=2e-3,
                                                    arc_window=(start - 0.75, start + 0.75),
                                                    nullspace_kp=0.0), start),
        "panda libfranka closed": (speed_law_coefficients(panda, panda_curve, "libfranka", control_period=1e-3),
                                   start),
    }


@pytest.mark.parametrize("name", ["paper torque-min", "panda osc window", "panda libfranka closed"])
@pytest.mark.parametrize("speed", [0.1, -0.3, 2.0])
def test_rk4_matches_the_adaptive_solver(laws, name, speed):
    law, start = laws[name]
    fast = predict_speed(law, start, speed, 3.0, samples=31)
    reference = predict_speed_scipy(law, start, speed, 3.0, samples=31)
    assert fast.status == reference.status
    assert fast.t.size == reference.t.size
    np.testing.assert_allclose(fast.t, reference.t, rtol=0, atol=1e-7)
    scale = max(1.0, float(np.max(np.abs(reference.speed))))
    np.testing.assert_allclose(fast.speed, reference.speed, rtol=0, atol=1e-6 * scale)
    np.testing.assert_allclose(fast.arc_length, reference.arc_length, rtol=0, atol=1e-6 * max(1.0, scale))


def test_the_statuses_are_reached(laws):
    law, start = laws["panda osc window"]
    assert predict_speed(law, start, 2.0, 3.0).status == "left the curve"
    law, start = laws["paper torque-min"]
    assert predict_speed(law, start, 5.0, 3.0, speed_cap=6.0).status == \
        predict_speed_scipy(law, start, 5.0, 3.0, speed_cap=6.0).status


def test_half_the_first_step_gives_the_same_prediction(laws, monkeypatch):
    law, start = laws["panda libfranka closed"]
    coarse = predict_speed(law, start, 0.3, 5.0, samples=11)
    monkeypatch.setattr(integration, "RK4_FIRST_STEP", integration.RK4_FIRST_STEP / 2.0)
    fine = predict_speed(law, start, 0.3, 5.0, samples=11)
    np.testing.assert_allclose(fine.speed, coarse.speed, rtol=1e-9, atol=0)
    np.testing.assert_allclose(fine.arc_length, coarse.arc_length, rtol=1e-9, atol=1e-12)


def test_the_fallback_is_the_adaptive_solver(laws, monkeypatch):
    """Where the halvings never agree (none allowed), the SciPy solver answers."""
    law, start = laws["paper torque-min"]
    monkeypatch.setattr(integration, "RK4_HALVINGS", 0)
    fallback = predict_speed(law, start, 0.1, 2.0, samples=5)
    reference = predict_speed_scipy(law, start, 0.1, 2.0, samples=5)
    np.testing.assert_array_equal(fallback.speed, reference.speed)

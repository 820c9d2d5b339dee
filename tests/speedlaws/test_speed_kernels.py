"""The compiled RK4 of the speed law against closed forms of constant coefficients (exponential decay, the
quadratic blow-up at ``t = 1 / (a2 s0)``, the open curve's end reached at constant speed)."""

from __future__ import annotations

import numpy as np
import pytest

from selfmotion.speedlaws.speed_kernels import rk4_speed_law


def _constant(a0: float, a1: float, a2: float, minus: tuple[float, float, float] | None = None, knots: int = 5,
              low: float = 0.0, high: float = 10.0):
    """Knots and piecewise coefficients of constant splines (both sides ``(a0, a1, a2)`` unless ``minus``)."""
    x = np.linspace(low, high, knots)
    c = np.zeros((2, 3, 4, knots - 1))
    for side, values in enumerate(((a0, a1, a2), minus or (a0, a1, a2))):
        for which, value in enumerate(values):
            c[side, which, 3, :] = value
    return x, c


def test_linear_damping_decays_exponentially():
    x, c = _constant(0.0, -2.0, 0.0)
    t, sigma, s, status = rk4_speed_law(x, c, True, 10.0, 1.0, 0.5, 1e-3, 3000, 100.0)
    assert status == 0 and t[-1] == pytest.approx(3.0, rel=1e-12)
    np.testing.assert_allclose(s, 0.5 * np.exp(-2.0 * t), rtol=1e-10)
    np.testing.assert_allclose(sigma, 1.0 + 0.25 * (1.0 - np.exp(-2.0 * t)), rtol=1e-10)


def test_the_quadratic_term_blows_up_at_its_closed_form_time():
    # ds/dt = s^2: s = s0 / (1 - s0 t), |s| = cap at t = (1 - s0 / cap) / s0
    x, c = _constant(0.0, 0.0, 1.0)
    t, sigma, s, status = rk4_speed_law(x, c, True, 10.0, 0.0, 1.0, 1e-4, 20000, 50.0)
    assert status == 1
    assert t[-1] == pytest.approx(1.0 - 1.0 / 50.0, rel=1e-6) and abs(s[-1]) == pytest.approx(50.0, rel=1e-6)
    assert sigma[-1] == pytest.approx(-np.log(1.0 - t[-1]), rel=1e-6)


def test_an_open_curve_ends_where_the_arc_runs_out_and_the_sign_picks_the_side():
    # along -u the minus side's a0 = 0 holds the speed: sigma = 2 - t reaches the open end 0 at t = 2
    x, c = _constant(1.0, 0.0, 0.0, minus=(0.0, 0.0, 0.0))
    t, sigma, s, status = rk4_speed_law(x, c, False, 10.0, 2.0, -1.0, 0.01, 500, 100.0)
    assert status == 2 and t[-1] == pytest.approx(2.0, rel=1e-9) and sigma[-1] == pytest.approx(0.0, abs=1e-9)
    np.testing.assert_allclose(s, -1.0, rtol=0, atol=1e-12)
    # the same start along +u: the plus side accelerates, s = 1 + t, sigma = 2 + t + t^2 / 2 reaches 10 at
    # t = sqrt(17) - 1, at s = sqrt(17)
    t, sigma, s, status = rk4_speed_law(x, c, False, 10.0, 2.0, 1.0, 0.01, 500, 100.0)
    assert status == 2 and t[-1] == pytest.approx(np.sqrt(17.0) - 1.0, rel=1e-9)
    assert s[-1] == pytest.approx(np.sqrt(17.0), rel=1e-9)

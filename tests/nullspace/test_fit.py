"""The fit of a response to the linear mode recovers omega and zeta of exact free responses."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, strategies as st

from selfmotion.nullspace.fit import fit_mode, free_response
from selfmotion.nullspace.mode import settle_time


@given(omega=st.floats(1.0, 30.0), zeta=st.floats(0.1, 3.0), x0=st.floats(0.05, 0.5))
def test_fit_recovers_the_mode(omega, zeta, x0):
    t = np.linspace(0.0, 8.0 / (zeta * omega) if zeta < 1 else 8.0 * zeta / omega, 400)
    x = free_response(t, omega, zeta, x0, 0.0)
    fitted = fit_mode(t, x, 1.3 * omega, min(1.5 * zeta, 5.0))
    assert fitted.omega == pytest.approx(omega, rel=1e-3)
    assert fitted.damping_ratio == pytest.approx(zeta, rel=1e-3)


def test_free_response_solves_the_ode():
    t = np.linspace(0, 2, 20001)
    for zeta in (0.3, 1.0, 2.0):
        x = free_response(t, 5.0, zeta, 0.2, -0.1)
        v, a = np.gradient(x, t), np.gradient(np.gradient(x, t), t)
        residual = a + 2 * zeta * 5.0 * v + 25.0 * x
        assert np.max(np.abs(residual[5:-5])) < 1e-3
        assert x[0] == pytest.approx(0.2) and v[0] == pytest.approx(-0.1, abs=1e-3)


def test_settle_time_formula():
    assert settle_time(10.0, 0.5) == pytest.approx(0.8)
    assert settle_time(10.0, 2.0) == pytest.approx(4.0 / (10.0 * (2.0 - np.sqrt(3.0))))
    assert settle_time(10.0, 0.0) == float("inf")

"""Compiled fixed-step RK4 of the 1-D speed law (numba): ``dsigma/dt = s``, ``ds/dt = a0 + a1 s + a2 s^2``.

The coefficients are the cubic splines of :func:`selfmotion.speedlaws.controller_law.speed_law_coefficients`
(one set for ``s >= 0``, one for ``s < 0``), passed as their knots ``x`` (K,) and piecewise-polynomial
coefficients ``c`` (2 sides, 3 coefficients, 4 powers, K - 1 intervals; SciPy's ``PPoly`` layout: highest power
first, in ``sigma - x[i]``). A closed curve's arc length is wrapped into ``[x[0], x[0] + span)``.

The integration stops where ``|s|`` reaches ``speed_cap`` (status 1, a blow-up) or, on an open curve, where
``sigma`` leaves ``[x[0], x[-1]]`` (status 2); the crossing is placed inside the step by the cubic Hermite
interpolant of the step's end states (error O(dt^4), like the step). Units: rad, rad/s, s.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..typing import Array

_jit = njit(cache=True, error_model="numpy", nogil=True)


@_jit
def _coefficient(x: Array, c: Array, side: int, which: int, sigma: float) -> float:
    """One spline's value at ``sigma`` (extrapolated from the end intervals, as ``CubicSpline``)."""
    intervals = x.size - 1
    i = int(np.searchsorted(x, sigma, side="right")) - 1
    i = min(max(i, 0), intervals - 1)
    h = sigma - x[i]
    return ((c[side, which, 0, i] * h + c[side, which, 1, i]) * h + c[side, which, 2, i]) * h + c[side, which, 3, i]


@_jit
def _acceleration(x: Array, c: Array, closed: bool, span: float, sigma: float, s: float) -> float:
    if closed:
        sigma = x[0] + (sigma - x[0]) % span
    side = 0 if s >= 0.0 else 1
    a0 = _coefficient(x, c, side, 0, sigma)
    a1 = _coefficient(x, c, side, 1, sigma)
    a2 = _coefficient(x, c, side, 2, sigma)
    return a0 + a1 * s + a2 * s * s


@_jit
def _event(closed: bool, low: float, high: float, cap: float, sigma: float, s: float) -> tuple[float, float]:
    """The two event functions (positive inside): the speed cap and, open curves only, the ends."""
    ends = 1.0 if closed else (sigma - low) * (high - sigma)
    return cap - abs(s), ends


@_jit
def _hermite(t0: float, y0: float, d0: float, y1: float, d1: float, dt: float, tau: float) -> float:
    """The cubic Hermite interpolant through ``(y0, d0)`` at 0 and ``(y1, d1)`` at ``dt``, at ``tau`` in it."""
    u = tau / dt
    h00 = (1.0 + 2.0 * u) * (1.0 - u) ** 2
    h10 = u * (1.0 - u) ** 2
    h01 = u * u * (3.0 - 2.0 * u)
    h11 = u * u * (u - 1.0)
    return h00 * y0 + h10 * dt * d0 + h01 * y1 + h11 * dt * d1


@_jit
def rk4_speed_law(x: Array, c: Array, closed: bool, span: float, sigma0: float, s0: float, dt: float, steps: int,
                  cap: float) -> tuple[Array, Array, Array, int]:
    """``steps`` RK4 steps of ``dt`` from ``(sigma0, s0)``: times, arc lengths and speeds at every step end
    (``steps + 1`` entries, the last the event's if one stopped it early) and the status (0 completed, 1 the
    speed cap, 2 the open curve's end); the arrays are cut after the last valid entry."""
    t = np.empty(steps + 1)
    sig = np.empty(steps + 1)
    spd = np.empty(steps + 1)
    t[0], sig[0], spd[0] = 0.0, sigma0, s0
    low, high = x[0], x[-1]
    for k in range(steps):
        a, b = sig[k], spd[k]
        k1s, k1v = b, _acceleration(x, c, closed, span, a, b)
        k2s, k2v = b + 0.5 * dt * k1v, _acceleration(x, c, closed, span, a + 0.5 * dt * k1s, b + 0.5 * dt * k1v)
        k3s, k3v = b + 0.5 * dt * k2v, _acceleration(x, c, closed, span, a + 0.5 * dt * k2s, b + 0.5 * dt * k2v)
        k4s, k4v = b + dt * k3v, _acceleration(x, c, closed, span, a + dt * k3s, b + dt * k3v)
        a1 = a + dt / 6.0 * (k1s + 2.0 * k2s + 2.0 * k3s + k4s)
        b1 = b + dt / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
        cap_left, ends_left = _event(closed, low, high, cap, a1, b1)
        if cap_left <= 0.0 or ends_left <= 0.0:
            # the first crossing inside the step, by bisection on the Hermite interpolant of the step
            d1 = _acceleration(x, c, closed, span, a1, b1)
            lo, hi = 0.0, dt
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                am = _hermite(0.0, a, b, a1, b1, dt, mid)
                bm = _hermite(0.0, b, k1v, b1, d1, dt, mid)
                cm, em = _event(closed, low, high, cap, am, bm)
                if cm <= 0.0 or em <= 0.0:
                    hi = mid
                else:
                    lo = mid
            t[k + 1] = t[k] + hi
            sig[k + 1] = _hermite(0.0, a, b, a1, b1, dt, hi)
            spd[k + 1] = _hermite(0.0, b, k1v, b1, d1, dt, hi)
            cm, _ = _event(closed, low, high, cap, sig[k + 1], spd[k + 1])
            status = 1 if cm <= 0.0 else 2
            return t[:k + 2], sig[:k + 2], spd[:k + 2], status
        t[k + 1], sig[k + 1], spd[k + 1] = (k + 1) * dt, a1, b1
    return t, sig, spd, 0

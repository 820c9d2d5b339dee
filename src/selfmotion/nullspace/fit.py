"""Fit a simulated elbow response to the linear mode ``m x'' + d x' + k x = 0``: ``omega``, ``zeta``, settle time.

Used to check :func:`~selfmotion.nullspace.mode.nullspace_mode` against a simulation (MuJoCo): the arc position
``x(t) = sigma(t) - sigma*`` is fitted, by least squares, to the free response of
``x'' + 2 zeta omega x' + omega^2 x = 0`` from its own initial position and velocity (fitted too),
``x = A e^{r1 t} + B e^{r2 t}``, ``r = -zeta omega +- omega sqrt(zeta^2 - 1)`` (complex when underdamped).
The settle time is THEORY.md's formula of the fitted pair (:func:`~selfmotion.nullspace.mode.settle_time`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..typing import Array
from .mode import settle_time


@dataclass(frozen=True)
class FittedMode:
    """The fitted linear mode: ``omega`` (rad/s), ``zeta``, ``settle_time`` (s), ``residual`` (rms, rad)."""

    omega: float
    damping_ratio: float
    settle_time: float
    residual: float


def free_response(t: Array, omega: float, zeta: float, x0: float, v0: float) -> Array:
    """``x(t)`` of ``x'' + 2 zeta omega x' + omega^2 x = 0`` from ``x(0) = x0``, ``x'(0) = v0``."""
    root = omega * np.sqrt(complex(zeta * zeta - 1.0))
    r1, r2 = -zeta * omega + root, -zeta * omega - root
    if abs(r1 - r2) < 1e-9 * max(omega, 1e-300):  # critically damped
        r = -zeta * omega
        return np.asarray((x0 + (v0 - r * x0) * t) * np.exp(r * t), dtype=float)
    b = (v0 - r1 * x0) / (r2 - r1)
    a = x0 - b
    return np.asarray((a * np.exp(r1 * t) + b * np.exp(r2 * t)).real, dtype=float)


def fit_mode(t: Array, x: Array, omega_guess: float, zeta_guess: float) -> FittedMode:
    """Least-squares ``(omega, zeta, x0, v0)`` of the free response to the samples ``x(t)`` (rad)."""
    t, x = np.asarray(t, dtype=float), np.asarray(x, dtype=float)
    v_guess = float((x[1] - x[0]) / (t[1] - t[0])) if t.size > 1 else 0.0

    def residual(p: Array) -> Array:
        return free_response(t, p[0], p[1], p[2], p[3]) - x

    start = np.array([omega_guess, zeta_guess, x[0], v_guess])
    fitted = least_squares(residual, start, bounds=([1e-6, 1e-4, -np.inf, -np.inf], [np.inf, 1e3, np.inf, np.inf]),
                           x_scale="jac")
    omega, zeta = float(fitted.x[0]), float(fitted.x[1])
    return FittedMode(omega, zeta, settle_time(omega, zeta), float(np.sqrt(np.mean(fitted.fun ** 2))))

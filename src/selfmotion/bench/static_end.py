"""Where a run with a posture law ends, from the full static model: the configuration where the controller's
torque at rest balances gravity, the tip free to sag under the soft task.

The 1-D null-space mode puts the equilibrium on the self-motion curve (``sigma*``, the tip exactly on its
target). A controller with a finite task stiffness balances its posture torque against the task spring
instead, so its rest lies off the curve: the ``n`` equations in ``n`` unknowns

    tau(q, 0) - g(q) = 0          (the closed loop's acceleration at rest vanishes, N m)

are solved by ``scipy.optimize.root`` (Powell's hybrid method) from the configuration at ``sigma*``. The
result is reported as its arc position (the nearest point of the curve, rad) and its tip offset
``|p(q) - p*|`` (m); :func:`project` does the same for MuJoCo's final configuration.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar, root

from ..robots.base import Arm
from ..typing import Array

#: Largest residual torque (N m, any joint) of an accepted static solution.
RESIDUAL_TOLERANCE = 1e-8


@dataclass(frozen=True)
class StaticEnd:
    """A rest configuration ``q`` (n,), rad; its arc position on the curve (rad), its distance to the curve (rad,
    joint space), the tip's position offset from the target (m) and the largest residual torque (N m)."""

    q: Array
    arc_length: float
    off_curve: float
    tip_offset: float
    residual: float
    converged: bool


def project(arm: Arm, curve: Any, q: Array, target: Array) -> StaticEnd:
    """``q``'s nearest point on ``curve`` (arc length), its joint-space distance to it and its tip offset (m)."""
    distances = np.linalg.norm(curve.q - q, axis=1)
    index = int(np.argmin(distances))
    sigma0 = float(curve.arc_length[index])
    step = float(np.max(np.diff(curve.arc_length))) if curve.samples > 1 else 0.1
    lo, hi = sigma0 - step, sigma0 + step
    if not curve.closed:
        lo, hi = max(lo, float(curve.arc_length[0])), min(hi, float(curve.arc_length[-1]))
    best = minimize_scalar(lambda s: float(np.linalg.norm(curve.configuration_at(float(s)) - q)), bounds=(lo, hi),
                           method="bounded", options={"xatol": 1e-10})
    sigma = float(best.x)
    tip = np.asarray(arm.task(q))[:3, 3] if arm.m == 6 else np.asarray(arm.task(q))[:3]
    return StaticEnd(q=np.asarray(q, dtype=float), arc_length=sigma, off_curve=float(best.fun),
                     tip_offset=float(np.linalg.norm(tip - target)), residual=float("nan"), converged=True)


def static_end(arm: Arm, ctl: Any, curve: Any, start: Array, target: Array) -> StaticEnd:
    """The rest of ``ctl`` (a controller built with its target and posture, no per-cycle option) near ``start``
    (the configuration at ``sigma*``): ``tau(q, 0) = g(q)`` (module docstring). ``target``: the tip's (3,), m."""
    zero = np.zeros(arm.n)

    def residual(q: Array) -> Array:
        return np.asarray(ctl.step(q, zero, 0.0), dtype=float) - arm.gravity(q)

    solution = root(residual, np.asarray(start, dtype=float), method="hybr", options={"xtol": 1e-12})
    q = np.asarray(solution.x, dtype=float)
    left = float(np.max(np.abs(residual(q))))
    found = project(arm, curve, q, target)
    return StaticEnd(q=q, arc_length=found.arc_length, off_curve=found.off_curve, tip_offset=found.tip_offset,
                     residual=left, converged=bool(left <= RESIDUAL_TOLERANCE))

"""Where a controller with a posture law comes to rest, from the full static model: the configuration where
its torque at rest balances gravity, the tip free to sag under a soft task.

The 1-D null-space mode puts the equilibrium on the self-motion curve (``sigma*``, the tip exactly on its
target). A controller with a finite task stiffness balances its posture torque against the task spring
instead, so its rest lies off the curve: the ``n`` equations in ``n`` unknowns

    tau(q, 0) - g(q) = 0          (the closed loop's acceleration at rest vanishes, N m)

are solved by ``scipy.optimize.root`` (Powell's hybrid method) from the configuration at ``sigma*``. The
result is reported as its arc position (the nearest point of the curve, rad) and its tip offset
``|p(q) - p*|`` (m) and, for a pose task, its orientation offset (rad); :func:`project` does the same for any
configuration (the bench: MuJoCo's last one). Used by :func:`selfmotion.nullspace.nullspace_mode` (each stable
mode's ``rest_tip_offset`` and ``task_warning``, solved on their first read) and the bench's ``end-static`` test.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar, root

from ..curves.curve import SelfMotionCurve
from ..robots.base import Arm
from ..typing import Array

#: Largest residual torque (N m, any joint) of an accepted static solution.
RESIDUAL_TOLERANCE = 1e-8


@dataclass(frozen=True)
class StaticRest:
    """A rest configuration ``q`` (n,), rad; its arc position on the curve (rad), its distance to the curve (rad,
    joint space), the tip's position offset from the target (m), its orientation offset (rad; NaN for a position
    task), the largest residual torque (N m; NaN for a projection) and whether it is below
    :data:`RESIDUAL_TOLERANCE`."""

    q: Array
    arc_length: float
    off_curve: float
    tip_offset: float
    orientation_offset: float
    residual: float
    converged: bool


def _offsets(arm: Arm, q: Array, target: Any) -> tuple[float, float]:
    """Position (m) and orientation (rad; NaN for a position task) offsets of the tip at ``q`` from ``target``
    (a 4x4 pose for a pose task, a position (3,) otherwise)."""
    x, goal = np.asarray(arm.task(q), dtype=float), np.asarray(target, dtype=float)
    if x.shape == (4, 4):
        cosine = (np.trace(goal[:3, :3].T @ x[:3, :3]) - 1.0) / 2.0
        return float(np.linalg.norm(x[:3, 3] - goal[:3, 3])), float(np.arccos(np.clip(cosine, -1.0, 1.0)))
    return float(np.linalg.norm(x - goal)), float("nan")


def project(arm: Arm, curve: SelfMotionCurve, q: Array, target: Any) -> StaticRest:
    """``q``'s nearest point on ``curve`` (arc length), its joint-space distance to it and its tip offsets from
    ``target`` (the curve's: a 4x4 pose for a pose task, a position otherwise)."""
    distances = np.linalg.norm(curve.q - q, axis=1)
    index = int(np.argmin(distances))
    sigma0 = float(curve.arc_length[index])
    step = float(np.max(np.diff(curve.arc_length))) if curve.samples > 1 else 0.1
    lo, hi = sigma0 - step, sigma0 + step
    if not curve.closed:
        lo, hi = max(lo, float(curve.arc_length[0])), min(hi, float(curve.arc_length[-1]))
    best = minimize_scalar(lambda s: float(np.linalg.norm(curve.configuration_at(float(s)) - q)), bounds=(lo, hi),
                           method="bounded", options={"xatol": 1e-8})
    position, orientation = _offsets(arm, q, target)
    return StaticRest(q=np.asarray(q, dtype=float), arc_length=float(best.x), off_curve=float(best.fun),
                      tip_offset=position, orientation_offset=orientation, residual=float("nan"), converged=True)


def static_rest(arm: Arm, ctl: Any, curve: SelfMotionCurve, start: Array, target: Any, *, locate: bool = True) -> StaticRest:
    """The rest of ``ctl`` (a controller built with its target and posture, no per-cycle option) near ``start``
    (the configuration at ``sigma*``): ``tau(q, 0) = g(q)`` (module docstring); ``target`` as :func:`project`.
    ``locate=False`` skips the projection on the curve (``arc_length`` NaN, ``off_curve`` the joint-space
    distance from ``start``): the offsets alone, faster."""
    zero = np.zeros(arm.n)

    def residual(q: Array) -> Array:
        return np.asarray(ctl.step(q, zero, 0.0), dtype=float) - arm.gravity(q)

    solution = root(residual, np.asarray(start, dtype=float), method="hybr", options={"xtol": 1e-12})
    q = np.asarray(solution.x, dtype=float)
    left = float(np.max(np.abs(residual(q))))
    if locate:
        found = project(arm, curve, q, target)
    else:
        position, orientation = _offsets(arm, q, target)
        found = StaticRest(q=q, arc_length=float("nan"), off_curve=float(np.linalg.norm(q - start)),
                           tip_offset=position, orientation_offset=orientation, residual=float("nan"), converged=True)
    return StaticRest(q=q, arc_length=found.arc_length, off_curve=found.off_curve, tip_offset=found.tip_offset,
                      orientation_offset=found.orientation_offset, residual=left,
                      converged=bool(left <= RESIDUAL_TOLERANCE))

"""Where a constant unmodelled joint torque moves the elbow (THEORY.md, "How far it is pushed").

A constant joint torque ``tau_d`` adds ``u(sigma)^T tau_d`` to the mode's generalized force; the
disturbed equilibrium is the zero of ``f(sigma) + u(sigma)^T tau_d`` reached from ``sigma*`` in the
direction it is pushed, ``u^T tau_d / k`` to first order. If the joint-limit crossing that way comes
first, the disturbance drives that joint into its limit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Callable

import numpy as np
from scipy.optimize import brentq

from ..curves.curve import SelfMotionCurve
from ..typing import Array
from .along import AlongCurve, exact_point
from .margins import walk

if TYPE_CHECKING:  # annotation only: results imports this module for StableMode.disturbed
    from .results import StableMode


@dataclass(frozen=True)
class DisturbedEquilibrium:
    """The equilibrium under ``tau_d``.

    Attributes:
        torque: ``tau_d`` (n,), N m.  generalized: ``u*^T tau_d``, N m.
        linear_shift: ``u*^T tau_d / k``, rad of arc.
        arc_length: the disturbed equilibrium's arc, rad (``None`` if the elbow reaches a limit first).
        shift: ``arc_length - sigma*`` along the push, rad (``None`` likewise).
        reaches_limit: the push reaches the joint-limit crossing before any equilibrium.
        limit_joint: the joint that crosses (if ``reaches_limit``).
    """

    torque: Array
    generalized: float
    linear_shift: float
    arc_length: float | None
    shift: float | None
    reaches_limit: bool
    limit_joint: int | None


def disturbed_equilibrium(curve: SelfMotionCurve, along: AlongCurve, force: Callable[[float], float],
                          posture: Array, mode: StableMode, torque: Array) -> DisturbedEquilibrium:
    """:class:`DisturbedEquilibrium` of ``mode`` under the constant joint torque ``torque``."""
    star, u_star, k = mode.equilibrium.arc_length, mode.equilibrium.tangent, mode.equilibrium.stiffness
    generalized = float(u_star @ torque)
    linear = generalized / k
    if generalized == 0.0:
        return DisturbedEquilibrium(torque, 0.0, 0.0, star, 0.0, False, None)
    direction = 1 if generalized > 0 else -1
    margin = mode.margin_plus if direction > 0 else mode.margin_minus
    total = along.force + along.u @ torque
    order, arcs = walk(along.arc_length, star, direction, curve.closed)

    def pushed(s: float) -> float:
        return force(s) + float(exact_point(curve, s, posture)[1] @ torque)

    previous = 0.0
    for i, a in zip(order, arcs):
        if a > margin.distance:
            break
        if direction * total[i] < 0:  # the law now pulls back harder than the push: the zero is before i
            lo, hi = sorted((star + direction * previous, star + direction * a))
            root = brentq(pushed, lo, hi, xtol=1e-10) if np.sign(pushed(lo)) != np.sign(pushed(hi)) else (lo + hi) / 2
            return DisturbedEquilibrium(torque, generalized, linear, float(curve.wrap_arc_length(root)),
                                        float(direction * abs(root - star)), False, None)
        previous = a
    return DisturbedEquilibrium(torque, generalized, linear, None, None, margin.joint is not None, margin.joint)

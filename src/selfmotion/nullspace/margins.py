"""How much room an equilibrium has: the arc to the first joint-limit crossing each way, and what it absorbs.

THEORY.md, "How much room it has": the null-space margin is the arc length from ``sigma*`` to the first
joint-limit crossing along the curve, each way. A constant unmodelled torque ``tau_d`` moves the
equilibrium by ``u^T tau_d / k`` (linear), so the margin absorbs ``k * margin`` N m of generalized force
(the linear estimate, ``LimitMargin.linear_capacity``); the exact figure is the largest restoring force
``|f|`` the law supplies between ``sigma*`` and the crossing (``LimitMargin.capacity``): a larger
disturbance has no equilibrium before the limit and drives the elbow into it.
"""

from __future__ import annotations

from dataclasses import dataclass

from typing import Any

import numpy as np

from ..result_table import Table, fields_summary, record_table
from .._deprecation import renamed_field
from ..robots.base import Arm
from ..typing import Array
from .along import AlongCurve


@dataclass(frozen=True)
class LimitMargin:
    """The room one way (``direction`` +1 along the travel, -1 against it).

    Attributes:
        direction: +1 or -1.
        distance: arc length travelled to the first limit crossing, rad (inf: none within a lap / before the
            curve's end; ``arc``: its deprecated name, also the old JSON key).
        joint: index of the joint that crosses (None if none).
        capacity: largest restoring generalized force on the way, N m (exact, from the samples of ``f``).
        linear_capacity: ``k * distance``, N m.
    """

    direction: int
    distance: float
    joint: int | None
    capacity: float
    linear_capacity: float

    arc = renamed_field("distance", "arc")
    #: Old JSON keys written beside the renamed fields (old: new).
    OLD_JSON_KEYS = {"arc": "distance"}  # unannotated: not a dataclass field

    def summary(self) -> dict[str, Any]:
        """The fields by name (units in the Attributes), the old key ``arc`` beside ``distance``."""
        out = fields_summary(self)
        for old, new in self.OLD_JSON_KEYS.items():
            out[old] = out[new]
        return out

    def table(self) -> Table:
        """One row: ``direction`` (+1/-1), ``distance`` (rad), ``joint`` (index, NaN if none), capacities (N m)."""
        return record_table(self, {"direction": "1", "distance": "rad", "joint": "1", "capacity": "N m",
                                   "linear_capacity": "N m"})


def _slack(arm: Arm, q: Array) -> Array:
    """Signed distance to the nearest position limit per sample and joint (S, n); negative outside."""
    limits = arm.limits
    lower = np.full(arm.n, -np.inf) if limits.lower is None else limits.lower
    upper = np.full(arm.n, np.inf) if limits.upper is None else limits.upper
    return np.minimum(q - lower, upper - q)


def walk(sigma: Array, star: float, direction: int, closed: bool) -> tuple[list[int], list[float]]:
    """The sample indices from ``star`` one way (one lap at most on a closed curve) and their arc distances."""
    length = float(sigma[-1] - sigma[0])
    if closed:
        count = sigma.size - 1  # one lap: the duplicate end sample dropped
        base = int(np.searchsorted(sigma, star, side="right")) - 1
        order = [(base + direction * k + (1 if direction > 0 else 0)) % count for k in range(count)]
        return order, [float((sigma[i] - star) * direction % length) if length > 0 else 0.0 for i in order]
    if direction > 0:
        order = list(range(int(np.searchsorted(sigma, star, side="right")), sigma.size))
    else:
        order = list(range(int(np.searchsorted(sigma, star, side="left")) - 1, -1, -1))
    return order, [float(abs(sigma[i] - star)) for i in order]


def limit_margins(arm: Arm, along: AlongCurve, closed: bool, star: float, q_star: Array,
                  stiffness: float) -> tuple[LimitMargin, LimitMargin]:
    """The margins against (-1) and along (+1) the travel from the equilibrium at ``star``."""
    sigma = along.arc_length
    slack = _slack(arm, along.q)
    star_slack = _slack(arm, q_star[None, :])[0]
    out = []
    for direction in (-1, 1):
        order, arcs = walk(sigma, star, direction, closed)
        previous_arc, previous = 0.0, star_slack
        arc, joint, capacity = float("inf"), None, 0.0
        for i, a in zip(order, arcs):
            restoring = -direction * float(along.force[i])
            if np.any(slack[i] < 0):
                j = int(np.argmin(slack[i]))
                s0, s1 = float(previous[j]), float(slack[i, j])
                arc = previous_arc + (a - previous_arc) * (s0 / (s0 - s1) if s0 > s1 and s0 > 0 else 0.0)
                joint = j
                break
            capacity = max(capacity, restoring)
            previous_arc, previous = float(a), slack[i]
        out.append(LimitMargin(direction, float(arc), joint, float(capacity), float(stiffness * arc)))
    return out[0], out[1]

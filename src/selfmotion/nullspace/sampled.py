"""Sampled-control limits of the self-motion mode and of the whole controller (THEORY.md, last bullet).

A torque held for a control period ``T`` lags by ``T / 2`` on average:

* **null space**: the held spring ``-k sigma(t - T/2)`` adds ``(T/2) k`` of negative damping, so the mode
  is unstable when ``d < (T/2) k`` (``d`` the whole damping, the joints' own included, ``k`` the sampled
  stiffness); and a held damper alone is unstable past the discrete limit ``d_ctrl T / m >= 2``
  (``d_ctrl`` the controller's damping). Stable rate: above ``max(k / (2 d), d_ctrl / (2 m))``.
* **whole controller**: a held velocity feedback ``tau = -G qd`` is unstable at period ``T`` when the largest
  eigenvalue of ``H^-1 G`` exceeds ``2 / T``; stable rate above ``lambda_max / 2``. ``G = -d tau/d qd`` is
  probed by central differences at ``qd = 0`` (exact: the Coriolis terms are quadratic); for the impedance
  laws it is ``J^T D J + P D_n``. A light wrist (a small eigenvalue of ``H``) makes ``lambda_max`` large.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..result_table import Table, fields_summary, record_table
from ..typing import Array

#: Velocity step of the feedback-matrix probe, rad/s.
PROBE_SPEED = 1e-3


@dataclass(frozen=True)
class SampledLimits:
    """The sampled-control check at one configuration and control rate.

    Attributes:
        control_rate: Hz.  period: ``T``, s.
        delay_damping: ``(T/2) k`` (N m s/rad), the damping the hold takes away.
        discrete_number: ``d_ctrl T / m`` (limit 2).
        nullspace_stable: ``d > (T/2) k`` and ``d_ctrl T / m < 2``.
        nullspace_min_rate: the lowest stable rate of the null-space mode, Hz (inf if ``d = 0 < k``).
        controller_eigenvalue: largest real part of the eigenvalues of ``H^-1 G``, 1/s.
        controller_stable: ``lambda_max < 2 / T``.
        controller_min_rate: ``lambda_max / 2``, Hz.
        stable: both stable.  min_rate: the larger of the two lowest rates, Hz.
    """

    control_rate: float
    period: float
    delay_damping: float
    discrete_number: float
    nullspace_stable: bool
    nullspace_min_rate: float
    controller_eigenvalue: float
    controller_stable: bool
    controller_min_rate: float
    stable: bool
    min_rate: float

    def summary(self) -> dict[str, Any]:
        """The fields by name (units in the Attributes)."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row of the fields (booleans as 0/1; rates Hz, period s, damping N m s/rad, eigenvalue 1/s)."""
        return record_table(self, {"control_rate": "Hz", "period": "s", "delay_damping": "N m s/rad",
                                   "discrete_number": "1", "nullspace_stable": "1", "nullspace_min_rate": "Hz",
                                   "controller_eigenvalue": "1/s", "controller_stable": "1",
                                   "controller_min_rate": "Hz", "stable": "1", "min_rate": "Hz"})


def feedback_matrix(controller: Any, q: Array) -> Array:
    """``G = -d tau / d qd`` at ``(q, 0)`` (n, n), N m s/rad, by central differences of the controller's torque."""
    n = q.shape[0]
    G = np.empty((n, n))
    for j in range(n):
        step = np.zeros(n)
        step[j] = PROBE_SPEED
        plus = np.asarray(controller.step(q, step, 0.0), dtype=float)
        minus = np.asarray(controller.step(q, -step, 0.0), dtype=float)
        G[:, j] = -(plus - minus) / (2.0 * PROBE_SPEED)
    return G


def largest_rate(H: Array, G: Array) -> float:
    """Largest real part of the eigenvalues of ``H^-1 G``, 1/s."""
    return float(np.max(np.linalg.eigvals(np.linalg.solve(H, G)).real))


def sampled_limits(control_rate: float, stiffness: float, damping: float, controller_damping: float, mass: float,
                   eigenvalue: float) -> SampledLimits:
    """:class:`SampledLimits` from the mode's ``k, d, d_ctrl, m`` and ``lambda_max(H^-1 G)``."""
    period = 1.0 / control_rate
    delay = 0.5 * period * max(stiffness, 0.0)
    discrete = controller_damping * period / mass
    nullspace_stable = bool(damping > delay and discrete < 2.0)
    spring_rate = 0.0 if stiffness <= 0 else (float("inf") if damping <= 0 else stiffness / (2.0 * damping))
    null_rate = max(spring_rate, controller_damping / (2.0 * mass))
    controller_rate = max(eigenvalue, 0.0) / 2.0
    controller_stable = bool(eigenvalue < 2.0 / period)
    return SampledLimits(control_rate=float(control_rate), period=period, delay_damping=delay,
                         discrete_number=float(discrete), nullspace_stable=nullspace_stable,
                         nullspace_min_rate=float(null_rate), controller_eigenvalue=float(eigenvalue),
                         controller_stable=controller_stable, controller_min_rate=float(controller_rate),
                         stable=nullspace_stable and controller_stable,
                         min_rate=float(max(null_rate, controller_rate)))

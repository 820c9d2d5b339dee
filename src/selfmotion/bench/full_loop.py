"""The settle run's whole closed loop, linearized at its rest: every mode, not only the self-motion's.

The 1-D null-space mode (:mod:`selfmotion.nullspace.mode`) holds the tip rigidly on the curve. Under a finite
task gain the self-motion couples to the task directions, and a mode slower than the 1-D one can appear that
it cannot see: through the joints' own damping (a URDF's ``<dynamics damping>``, which the self-motion feels
while the soft task spring lets the tip give), or a task law that treats position and orientation apart
(robosuite's ``uncouple_pos_ori``). This module linearizes the n-D loop that MuJoCo runs at the static rest
``q_r`` (``tau(q_r, 0) = g(q_r)``, :mod:`selfmotion.nullspace.static_rest`),

    H(q_r) dq'' = dtau_j - G dq - diag(b) dq',      dtau_j = S dq_j + D dq'_j   (held over each period T),

with ``G = dg/dq``, ``b`` the joints' own damping (MuJoCo keeps it in the settle runs) and ``S = dtau/dq``,
``D = dtau/dqd`` at ``(q_r, 0)`` by central differences of the controller itself (the Coriolis terms vanish
at rest; ``dH/dq qdd_r = 0``). The plant is discretized exactly (zero-order hold over ``T = 1 / rate``,
:func:`~selfmotion.bench.filtered_loop.hold_discretization`), so ``x_{j+1} = M x_j``, ``x = (dq, dq')``. The
pushed response is ``x_j = M^j x_0`` from ``x_0 = (q_0 - q_r, 0)``; its arc deviation is ``t^T dq_j``, ``t`` the
unit self-motion tangent at ``q_r`` (rad), and its 2 % settle time is the last ``j T`` with
``|t^T dq_j| > band``, from the eigen-decomposition of ``M`` (one term per mode, every cycle evaluated).

Left out (and said so where the bench uses it): the terms of second order in the push (the 1-D mode keeps
the curve's nonlinearity, this model the coupling: each is exact where the other's premise holds) and the
presets' per-cycle options (filters, torque clipping), as the static rest leaves them out.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ..kinematics.linalg import oriented_null_vector
from ..nullspace.joint_dynamics import declared_joint_dynamics
from ..robots.base import Arm
from ..typing import Array
from ..validation import as_positive, as_vector
from .filtered_loop import gravity_gradient, hold_discretization, net_torque_derivatives

#: Cycles evaluated per block when scanning the response for its last exit from the band.
_BLOCK = 65_536


@dataclass(frozen=True)
class LinearLoop:
    """The linearized sampled loop at a rest (module docstring).

    Attributes:
        rest: ``q_r`` (n,), rad.  control_rate: Hz.
        multipliers: the eigenvalues ``mu_k`` of the one-period map ``M`` (2n,), complex.
        modes: the eigenvectors of ``M`` (2n, 2n), columns.
        tangent: ``t``, the unit self-motion tangent at ``q_r`` (n,).
    """

    rest: Array
    control_rate: float
    multipliers: Array
    modes: Array
    tangent: Array

    @property
    def rates(self) -> Array:
        """The continuous-time rates ``log(mu_k) / T`` (2n,), 1/s (real part < 0: decaying)."""
        return np.asarray(np.log(self.multipliers.astype(complex)) * self.control_rate)

    @property
    def stable(self) -> bool:
        """Every ``|mu_k| < 1``."""
        return bool(np.max(np.abs(self.multipliers)) < 1.0)

    @property
    def slowest_decay(self) -> float:
        """The smallest ``-Re(rate)`` over the modes, 1/s (negative: a growing mode)."""
        return float(-np.max(self.rates.real))

    def _weights(self, start: Array) -> Array:
        """``t^T dq_j = sum_k w_k mu_k^j``: the modes' weights ``w_k`` in the arc deviation from ``start``."""
        n = self.rest.size
        x0 = np.concatenate([np.asarray(start, dtype=float) - self.rest, np.zeros(n)])
        return np.asarray((self.tangent @ self.modes[:n]) * np.linalg.solve(self.modes, x0.astype(complex)))

    def arc_response(self, start: Array, cycles: Array) -> Array:
        """``t^T dq_j`` at the cycles ``j`` of the response from ``x_0 = (start - q_r, 0)``, rad."""
        j = np.asarray(cycles, dtype=float)[:, None]
        return np.asarray((np.power(self.multipliers[None, :].astype(complex), j) @ self._weights(start)).real)

    def settle_time(self, start: Array, band: float) -> float:
        """The last time the arc deviation from ``start`` is outside ``band`` (rad), s; ``inf`` if a mode grows."""
        start, band = as_vector(start, self.rest.size, "start"), as_positive(band, "band")  # else the scans never end
        if not self.stable:
            return float("inf")
        weights, magnitudes = np.abs(self._weights(start)), np.abs(self.multipliers)
        if float(np.sum(weights)) <= band:
            return 0.0
        high = self._envelope_exit(weights, magnitudes, band) + 1
        while high > 0:
            low = max(0, high - _BLOCK)
            cycles = np.arange(low, high, dtype=float)
            outside = np.flatnonzero(np.abs(self.arc_response(start, cycles)) > band)
            if outside.size:
                return (float(cycles[outside[-1]]) + 1.0) / self.control_rate
            high = low
        return 0.0


    @staticmethod
    def _envelope_exit(weights: Array, magnitudes: Array, band: float) -> int:
        """The first cycle ``j`` with ``sum_k |w_k| |mu_k|^j <= band`` (the envelope decreases in ``j``): the arc's
        last exit from the band is before it. Bisection, so that a slow mode of tiny weight (decaying at 1e-9 1/s
        but below the band from the start) does not send the scan back from 1e12 cycles."""
        def inside(j: float) -> bool:
            return float(np.sum(weights * magnitudes ** j)) <= band

        high = 1.0
        while not inside(high):
            high *= 2.0
        low = high / 2.0 if high > 1.0 else 0.0
        while high - low > 1.0:
            middle = np.floor(0.5 * (low + high))
            low, high = (low, middle) if inside(middle) else (middle, high)
        return int(high)


def linear_loop(arm: Arm, ctl: Any, rest: Array, control_rate: float, *, joint_damping: bool = True) -> LinearLoop:
    """The loop of ``ctl`` (built with its target and posture, no per-cycle option) linearized at ``rest`` and
    sampled at ``control_rate`` Hz (module docstring); ``joint_damping``: the arm's declared damping in the plant."""
    n = arm.n
    rest = np.asarray(rest, dtype=float)
    stiffness, damping = net_torque_derivatives(arm, ctl, rest)
    own = declared_joint_dynamics(arm).damping if joint_damping else np.zeros(n)
    phi, gamma = hold_discretization(arm.inertia(rest), gravity_gradient(arm, rest), np.diag(own),
                                     1.0 / float(control_rate))
    one_period = phi + gamma @ np.hstack([stiffness, damping])
    multipliers, modes = np.linalg.eig(one_period)
    return LinearLoop(rest=rest, control_rate=float(control_rate), multipliers=multipliers, modes=modes,
                      tangent=oriented_null_vector(arm.jacobian(rest)))

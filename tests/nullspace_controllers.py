"""Controllers for the null-space mode tests: a mass-weighted posture law (robosuite's) and a torque bias."""

from __future__ import annotations

from typing import Any

import numpy as np

from selfmotion.controllers import CartesianImpedanceController
from selfmotion.controllers.nullspace_law import NullspaceLaw


class MassWeightedController:
    """Franka-style task impedance plus ``P H (kp (q_n - q) - kv qd)`` (robosuite's ``nullspace_torques``).

    ``P = I - J^T Jbar^T`` the dynamically consistent projector (robosuite's OSC), ``Jbar = H^-1 J^T Lambda``;
    gravity and Coriolis compensated.
    """

    name = "mass-weighted-test"

    def __init__(self, arm: Any, posture: np.ndarray, kp: float, kv: float, target: Any = None) -> None:
        self.arm = arm
        self.inner = CartesianImpedanceController(arm, target=target, nullspace_stiffness=0.0)
        self.posture = np.asarray(posture, dtype=float)
        self.kp, self.kv = float(kp), float(kv)
        self.last_qdd = np.zeros(arm.n)
        self.last_tau = np.zeros(arm.n)

    @property
    def nullspace_law(self) -> NullspaceLaw:
        n = self.arm.n
        return NullspaceLaw("mass-weighted", np.full(n, self.kp), np.full(n, self.kv), self.posture.copy(),
                            "dynamically-consistent", 0.0, True, True)

    def reset(self) -> None:
        self.inner.reset()

    def step(self, q: np.ndarray, qd: np.ndarray, t: float) -> np.ndarray:
        tau = self.inner.step(q, qd, t)
        J, H = self.arm.jacobian(q), self.arm.inertia(q)
        tau0 = H @ (self.kp * (self.posture - q) - self.kv * qd)
        weighted = np.linalg.solve(H, J.T)  # H^-1 J^T
        jbar = weighted @ np.linalg.inv(J @ weighted)  # H^-1 J^T Lambda
        tau = tau + tau0 - J.T @ (jbar.T @ tau0)
        self.last_tau = tau
        self.last_qdd = np.linalg.solve(H, tau - self.arm.coriolis(q, qd) - self.arm.gravity(q))
        return tau


class Biased:
    """A controller whose torque carries a constant bias ``tau_d`` (an unmodelled joint torque)."""

    def __init__(self, inner: Any, bias: np.ndarray) -> None:
        self.inner, self.bias = inner, np.asarray(bias, dtype=float)
        self.name, self.arm = inner.name, inner.arm

    @property
    def last_qdd(self) -> np.ndarray:
        return self.inner.last_qdd

    @property
    def last_tau(self) -> np.ndarray:
        return self.inner.last_tau + self.bias

    def reset(self) -> None:
        self.inner.reset()

    def step(self, q: np.ndarray, qd: np.ndarray, t: float) -> np.ndarray:
        return self.inner.step(q, qd, t) + self.bias

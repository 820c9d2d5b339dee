"""Operational-space control (Khatib 1987) with the dynamically consistent null-space projector.

O. Khatib, "A unified approach for motion and force control of robot manipulators: the
operational space formulation", IEEE J. Robotics and Automation 3(1), 1987. The law:

    Lambda = (J H^-1 J^T)^-1,   Jbar = H^-1 J^T Lambda   (dynamically consistent inverse)
    F      = Lambda (xdd + K e + D (xd - J qd) - Jdot qd) + mu,   mu = Lambda J H^-1 c
    tau    = J^T F + (I - J^T Jbar^T) tau_0 [+ g]

* ``e = task_error(q, x)`` is *target minus current* (so ``+K e``; in Franka's
  sign ``e_F = -e`` this is Franka's ``-K e_F``, docs/controllers.md); ``K`` (1/s^2) and ``D`` (1/s)
  are acceleration gains (they multiply ``Lambda``), default 100 and 20 (critical).
* ``Lambda (... - Jdot qd) + mu`` is Khatib's task-space Coriolis/centrifugal
  force ``Lambda (J H^-1 c - Jdot qd)``: with the model exact the task obeys
  ``xdd_task = xdd + K e + D (xd - J qd)`` whatever ``tau_0`` (``J H^-1 (I - J^T Jbar^T) = 0``).
  ``compensate_coriolis=False`` drops ``mu``.
* ``tau_0 = K_n (q_n - q) - D_n qd`` the posture law (:class:`~selfmotion.controllers.base.PostureLaw`).
* Needs ``J`` of full row rank (``Lambda``): a singular ``J`` raises
  :class:`~selfmotion.errors.SingularConfigurationError`.
"""

from __future__ import annotations

import threading

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import SingularConfigurationError
from .law_kernels import operational_space_step
from .base import checked_step, Array, PostureLaw, TaskReference, TaskTrajectory, cholesky, cholesky_solve, gain_vector
from .nullspace_law import NullspaceLaw
from .terms import model_terms
from ..robots.base import Arm

#: Default task gains: stiffness 1/s^2 and damping 1/s (critically damped, 10 rad/s).
DEFAULT_GAINS = (100.0, 20.0)


class OperationalSpaceController:
    """Khatib's operational-space controller (see the module docstring).

    Args:
        arm: the arm model.
        task: ``t -> (x, xd, xdd)``; default: hold the tip at its value at the first step.
        target: a fixed task value to hold instead.
        stiffness: ``K``, 1/s^2 (scalar, per task row, or a pose pair); default 100.
        task_damping: ``D``, 1/s; default 20.
        nullspace_stiffness: ``K_n`` of the posture law ``tau_0``, N m/rad (default 0).
        nullspace_damping: ``D_n``, N m s/rad (default ``2 sqrt(K_n)``).
        posture: ``q_n`` (n,), rad; default the configuration at the first step.
        compensate_coriolis: include ``mu`` (default True).
        compensate_gravity: add ``g`` (default True).
    """

    name = "operational-space"

    def __init__(self, arm: Arm, *, task: TaskTrajectory | None = None, target: Any = None,
                 stiffness: ArrayLike | None = None, task_damping: ArrayLike | None = None,
                 nullspace_stiffness: float = 0.0, nullspace_damping: float | None = None,
                 posture: ArrayLike | None = None, compensate_coriolis: bool = True,
                 compensate_gravity: bool = True) -> None:
        m, pose = arm.m, arm.m == 6
        self.arm = arm
        self._step_lock = threading.Lock()
        self.reference = TaskReference(arm, task, target)
        self.stiffness = gain_vector(DEFAULT_GAINS[0] if stiffness is None else stiffness, m, "stiffness", pose=pose)
        self.task_damping = gain_vector(DEFAULT_GAINS[1] if task_damping is None else task_damping, m,
                                        "task_damping", pose=pose)
        self.posture_law = PostureLaw(arm.n, nullspace_stiffness, nullspace_damping, posture)
        self.compensate_coriolis = bool(compensate_coriolis)
        self.compensate_gravity = bool(compensate_gravity)
        self.last_qdd: Array = np.zeros(arm.n)
        self.last_tau: Array = np.zeros(arm.n)
        self._held = task is None and target is None  # the tip's first value, the reference's own array
        self._eye = np.eye(arm.n)
        self._terms = model_terms(arm)

    def reset(self) -> None:
        """Forget the held target (and posture): the next ``step`` takes them again."""
        self.reference.reset()
        self.posture_law.reset()

    @property
    def nullspace_law(self) -> NullspaceLaw:
        """The posture spring, projector and compensations as data (:mod:`~selfmotion.controllers.nullspace_law`).

        Khatib's Coriolis compensation is the task-space force ``J^T mu``, invisible to the self-motion mode.
        """
        n, law = self.arm.n, self.posture_law
        return NullspaceLaw(
            posture_kind="joint-spring", stiffness=np.full(n, law.stiffness), damping=np.full(n, law.damping),
            posture=None if law.posture is None else law.posture.copy(), projector="dynamically-consistent",
            projector_damping=0.0, compensates_gravity=self.compensate_gravity, compensates_coriolis=False)

    def command_torque(self) -> Array:
        """The torque of the last ``step`` (N m): a general law names no robot, so what it sends is what the joints feel."""
        return self.last_tau.copy()

    @checked_step
    def step(self, q: Array, qd: Array, t: float) -> Array:
        """Joint torque (n,), N m, for the measured ``q`` (rad), ``qd`` (rad/s) at ``t`` (s); sets ``last_qdd``."""
        terms = self._terms
        J, bias, H, nonlinear = terms.update(q, qd)
        x, xd, xdd = self.reference(q, t)
        error = terms.task_error(q, x, self._held)
        gravity = terms.gravity(q)  # g apart: c = (c + g) - g
        posture_torque = self.posture_law(q, qd)
        out = np.empty((2, q.shape[0]))
        # One compiled call; the NumPy path below decides (and raises) where H or J H^-1 J^T is not positive definite.
        if operational_space_step(J, bias, H, nonlinear, gravity, qd, error, xd, xdd, self.stiffness, self.task_damping,
                                  posture_torque, self.compensate_coriolis, self.compensate_gravity, out) == 0:
            self.last_tau, self.last_qdd = out[0], out[1]
            return out[0]
        factor = cholesky(H)
        weighted = cholesky_solve(factor, J.T)  # H^-1 J^T
        try:
            inverse_lambda = cholesky(J @ weighted)
        except np.linalg.LinAlgError:
            raise SingularConfigurationError(
                f"J H^-1 J^T is singular at q={np.round(q, 6).tolist()}: the task Jacobian has lost rank") from None
        commanded = xdd + self.stiffness * error + self.task_damping * (xd - J @ qd) - bias
        if self.compensate_coriolis:
            commanded = commanded + weighted.T @ (nonlinear - gravity)  # J H^-1 c (H symmetric)
        force = cholesky_solve(inverse_lambda, commanded)  # Lambda (...)
        jbar = cholesky_solve(inverse_lambda, weighted.T).T  # H^-1 J^T Lambda
        tau = J.T @ force + (self._eye - J.T @ jbar.T) @ posture_torque
        if self.compensate_gravity:
            tau = tau + gravity
        self.last_qdd = cholesky_solve(factor, tau - nonlinear)
        self.last_tau = tau
        return tau

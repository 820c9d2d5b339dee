"""Cartesian impedance control with a null-space posture spring: the textbook law, every term an option.

This is the general law (Hogan's impedance with a kinematic null-space projector, as in Ott's
*Cartesian Impedance Control of Redundant and Flexible-Joint Robots*, 2008), not a copy of any one
robot's code: the Franka example controllers, exactly as written, are the presets ``franka-ros``,
``franka-ros2`` and ``libfranka`` (:mod:`~selfmotion.controllers.franka`). The law:

    tau = J^T (K e - D (J qd - xd)) + (I - J^T (J^T)^#) (K_n (q_n - q) - D_n qd) + c(q, qd) [+ g(q)]

* ``e`` is *target minus current* (``= task_error(q, x_d)``): position ``p_d - p``; orientation
  (option ``orientation_error``) ``"log"`` (default), ``log3(R_d R^T) = theta a``, or ``"quaternion"``,
  the error quaternion's vector part ``sin(theta/2) a`` (what Franka's code uses; see
  :mod:`~selfmotion.controllers.orientation`). World axes, like ``J``.
* ``(J^T)^# = (J J^T + lambda^2 I)^-1 J`` with ``lambda = projector_damping`` (default 0: the exact
  kinematic projector ``I - J^T (J^+)^T``, docs/controllers.md; Franka's code damps with 0.2). The projector
  is not dynamically consistent: a posture torque far from ``q_n`` pushes the tip (the task spring then
  balances it). A null-space velocity ``qd = s u`` is projected exactly (``J u = 0``) either way.
* ``K``, ``D`` (N/m, N s/m for positions; N m/rad, N m s/rad for orientation), ``D`` default ``2 sqrt(K)``
  (damping ratio 1 with unit inertia); default stiffnesses 200 N/m and 10 N m/rad. ``K_n`` default 0
  (no posture spring), ``D_n`` default ``2 sqrt(K_n)``.
* ``c`` is compensated (option ``compensate_coriolis``), and ``g`` too (option ``compensate_gravity``,
  default True): ``step()`` is the torque the joints feel. On a Franka the robot adds ``g`` itself; use
  the Franka presets there, whose ``command_torque()`` is what the robot is sent.
* ``xd`` (zero when holding) is the commanded task velocity.
"""

from __future__ import annotations

import threading

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInputError
from .law_kernels import COMPENSATION_CODES, impedance_step
from ..kinematics.linalg import pseudoinverse
from .base import (Array, PostureLaw, TaskReference, TaskTrajectory, checked_step, cholesky, cholesky_solve, forward_acceleration,
                   gain_vector, non_negative)
from .nullspace_law import NullspaceLaw
from .orientation import quaternion_error, target_rotation
from .terms import compensation, model_terms
from ..robots.base import Arm

#: The orientation errors of option ``orientation_error`` (:mod:`~selfmotion.controllers.orientation`).
ORIENTATION_ERRORS = ("log", "quaternion")

#: Franka example defaults: translational (N/m) and rotational (N m/rad) stiffness.
FRANKA_STIFFNESS = (200.0, 10.0)


class CartesianImpedanceController:
    """Cartesian impedance with a null-space posture spring, the textbook law (see the module docstring).

    Args:
        arm: the arm model.
        task: ``t -> (x, xd, xdd)``; default: hold the tip at its value at the first step.
        target: a fixed task value to hold instead.
        stiffness: ``K``, a scalar, one value per task row, or (pose tasks) a
            (translational, rotational) pair; default Franka's (200 N/m, 10 N m/rad)
            (200 for position-only tasks).
        task_damping: ``D``, same shapes; default ``2 sqrt(K)``.
        nullspace_stiffness: ``K_n``, N m/rad (default 0: no posture spring).
        nullspace_damping: ``D_n``, N m s/rad (default ``2 sqrt(K_n)``).
        posture: ``q_n`` (n,), rad; default the configuration at the first step.
        compensate_coriolis: add ``c(q, qd)`` (default True, as Franka's example).
        compensate_gravity: add ``g(q)`` (default True: a Franka compensates gravity itself).
        projector_damping: ``lambda`` of the pseudoinverse in the projector (0: exact;
            Franka's code: 0.2).
        orientation_error: ``"log"`` (``theta a``, default) or ``"quaternion"`` (``sin(theta/2) a``), pose tasks.
    """

    name = "cartesian-impedance"

    def __init__(self, arm: Arm, *, task: TaskTrajectory | None = None, target: Any = None,
                 stiffness: ArrayLike | None = None, task_damping: ArrayLike | None = None,
                 nullspace_stiffness: float = 0.0, nullspace_damping: float | None = None,
                 posture: ArrayLike | None = None, compensate_coriolis: bool = True,
                 compensate_gravity: bool = True, projector_damping: float = 0.0,
                 orientation_error: str = "log") -> None:
        m, pose = arm.m, arm.m == 6
        self.arm = arm
        self._step_lock = threading.Lock()
        self.reference = TaskReference(arm, task, target)
        default = FRANKA_STIFFNESS if pose else FRANKA_STIFFNESS[0]
        self.stiffness = gain_vector(default if stiffness is None else stiffness, m, "stiffness", pose=pose)
        self.task_damping = (2.0 * np.sqrt(self.stiffness) if task_damping is None
                             else gain_vector(task_damping, m, "task_damping", pose=pose))
        self.posture_law = PostureLaw(arm.n, nullspace_stiffness, nullspace_damping, posture)
        self.compensate_coriolis = bool(compensate_coriolis)
        self.compensate_gravity = bool(compensate_gravity)
        self.projector_damping = non_negative(projector_damping, "projector_damping")
        if orientation_error not in ORIENTATION_ERRORS:
            raise InvalidInputError(f"orientation_error must be one of {', '.join(ORIENTATION_ERRORS)},"
                                    f" got {orientation_error!r}")
        if orientation_error == "quaternion" and not pose:
            raise InvalidInputError(f"orientation_error applies to pose tasks (m = 6); {arm.name} has m = {m}")
        self.orientation_error = orientation_error
        self.last_qdd: Array = np.zeros(arm.n)
        self.last_tau: Array = np.zeros(arm.n)
        self._held = task is None and target is None  # the tip's first value, the reference's own array
        self._eye = np.eye(arm.n)
        self._terms = model_terms(arm)
        self._compensation = COMPENSATION_CODES[self.compensate_coriolis, self.compensate_gravity]
        self._needs_gravity = self.compensate_coriolis != self.compensate_gravity  # g apart from c + g
        self._no_gravity = np.zeros(arm.n)
        self._damping_squared = self.projector_damping ** 2

    def reset(self) -> None:
        """Forget the held target (and posture): the next ``step`` takes them again."""
        self.reference.reset()
        self.posture_law.reset()

    @property
    def nullspace_law(self) -> NullspaceLaw:
        """The posture spring, projector and compensations as data (:mod:`~selfmotion.controllers.nullspace_law`)."""
        n, law = self.arm.n, self.posture_law
        return NullspaceLaw(
            posture_kind="joint-spring", stiffness=np.full(n, law.stiffness), damping=np.full(n, law.damping),
            posture=None if law.posture is None else law.posture.copy(),
            projector="damped" if self.projector_damping > 0 else "kinematic",
            projector_damping=self.projector_damping, compensates_gravity=self.compensate_gravity,
            compensates_coriolis=self.compensate_coriolis)

    def _project(self, J: Array, torque: Array) -> Array:
        """``(I - J^T (J^T)^#) torque``: ``(J^T)^# = (J J^T + lambda^2 I)^-1 J`` (``J+^T`` at lambda = 0)."""
        try:
            factor = cholesky(J @ J.T + self._damping_squared * np.eye(J.shape[0]))
        except np.linalg.LinAlgError:  # a singular J without damping: the SVD pseudoinverse
            return torque - J.T @ (pseudoinverse(J).T @ torque)
        return torque - J.T @ cholesky_solve(factor, J @ torque)

    def command_torque(self) -> Array:
        """The torque of the last ``step`` (N m): a general law names no robot, so what it sends is what the joints feel."""
        return self.last_tau.copy()

    @checked_step
    def step(self, q: Array, qd: Array, t: float) -> Array:
        """Joint torque (n,), N m, for the measured ``q`` (rad), ``qd`` (rad/s) at ``t`` (s); sets ``last_qdd``."""
        terms = self._terms
        J, _, H, nonlinear = terms.update(q, qd)
        x, xd, _ = self.reference(q, t)
        error = terms.task_error(q, x, self._held)  # target minus current: Franka's -e
        if self.orientation_error == "quaternion":
            error = error.copy()
            error[3:] = quaternion_error(target_rotation(x), self.arm.task(q)[:3, :3])
        posture_torque = self.posture_law(q, qd)
        gravity = terms.gravity(q) if self._needs_gravity else self._no_gravity
        out = np.empty((2, q.shape[0]))
        # One compiled call; the NumPy path below where J J^T + lambda^2 I or H is not positive definite.
        if impedance_step(J, H, nonlinear, gravity, qd, error, xd, self.stiffness, self.task_damping, posture_torque,
                          self._damping_squared, self._compensation, out) == 0:
            self.last_tau, self.last_qdd = out[0], out[1]
            return out[0]
        force = self.stiffness * error - self.task_damping * (J @ qd - xd)
        tau = (J.T @ force + self._project(J, posture_torque)
               + compensation(terms, q, nonlinear, self.compensate_coriolis, self.compensate_gravity))
        self.last_qdd = forward_acceleration(H, tau - nonlinear)
        self.last_tau = tau
        return tau

"""The arm protocol: what every analysis in selfmotion asks of a robot model.

An arm maps joint angles ``q`` (rad, or m for prismatic joints) to task
coordinates ``x(q)`` and supplies the terms of the joint-space dynamics

    tau = H(q) qdd + c(q, qd) + g(q)                                   (7)

Conventions, shared by every model:

* ``jacobian(q)`` is the m x n task Jacobian ``J`` with ``xd = J qd`` (1).
  For pose tasks the rows are ``[v; w]``: linear velocity of the tip frame
  origin then angular velocity, both expressed in the world frame.
* ``bias_acceleration(q, qd)`` is ``Jdot qd``, the *classical* task
  acceleration at zero joint acceleration, so that ``xdd = J qdd + Jdot qd`` (5).
* ``coriolis(q, qd)`` is the Coriolis/centrifugal torque vector ``c`` (8),
  quadratic in ``qd``.  ``gravity(q)`` is ``g``: the torque that holds the arm
  still against gravity has the sign of ``+g``.
* ``task_error(q, target)`` is the task-space correction ``e`` (``target``
  minus current, in the Jacobian's frame) for which ``J dq = e`` moves toward
  the target to first order.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError, TaskDimensions
from ..typing import Array


@dataclass(frozen=True, eq=False)
class JointLimits:
    """Joint limits; any field may be ``None`` (no such limit).

    Attributes:
        lower: lowest joint position, rad (n,).
        upper: highest joint position, rad (n,).
        velocity: largest joint speed ``|qd_i|``, rad/s (n,).
        effort: largest joint torque ``|tau_i|``, N m (n,).
    """

    lower: Array | None = None
    upper: Array | None = None
    velocity: Array | None = None
    effort: Array | None = None

    @classmethod
    def create(
        cls,
        n: int,
        lower: ArrayLike | None = None,
        upper: ArrayLike | None = None,
        velocity: ArrayLike | float | None = None,
        effort: ArrayLike | float | None = None,
    ) -> "JointLimits":
        """Validated limits for an ``n``-joint arm; scalars broadcast to every joint."""

        def vector(value: Any, name: str, positive: bool) -> Array | None:
            if value is None:
                return None
            array = np.asarray(value, dtype=float)
            if array.ndim == 0:
                array = np.full(n, float(array))
            if array.shape != (n,):
                raise InvalidInputError(f"{name} limits need {n} values (one per joint), got {array.size}")
            if np.any(np.isnan(array)):
                raise InvalidInputError(f"{name} limits contain NaN")
            if positive and np.any(array <= 0):
                raise InvalidInputError(f"{name} limits must be positive, got {array.tolist()}")
            return array

        limits = cls(
            lower=vector(lower, "lower position", False),
            upper=vector(upper, "upper position", False),
            velocity=vector(velocity, "velocity", True),
            effort=vector(effort, "effort (torque)", True),
        )
        if limits.lower is not None and limits.upper is not None and np.any(limits.lower > limits.upper):
            raise InvalidInputError("lower position limits must not exceed upper ones")
        return limits

    def updated(self, n: int, **changes: ArrayLike | float | None) -> "JointLimits":
        """These limits for an ``n``-joint arm with the given fields changed (the keywords and
        validation of :meth:`create`: ``lower``, ``upper``, ``velocity``, ``effort``).

        ``None`` keeps a field; scalars broadcast to every joint. This is the one
        way an arm's ``with_limits`` changes its limits.
        """
        unknown = sorted(set(changes) - {"lower", "upper", "velocity", "effort"})
        if unknown:
            raise TypeError(f"unknown joint limit(s) {', '.join(unknown)}: lower, upper, velocity, effort")
        merged = {name: getattr(self, name) if changes.get(name) is None else changes[name]
                  for name in ("lower", "upper", "velocity", "effort")}
        return JointLimits.create(n, **merged)

    def outside(self, q: ArrayLike, wrap: ArrayLike | None = None) -> NDArray[np.bool_]:
        """Which joints of each configuration (last axis = joints) are outside the position limits: the one
        joint-limit check (shape of ``q``).

        ``wrap`` (a mask of joints, e.g. an arm's ``revolute``): those joints are angles compared modulo
        2 pi, so that an unwrapped angle ``q_i + 2 pi k`` of a traced curve is inside ``[lower_i, upper_i]``
        if some shift by a multiple of 2 pi is (folded into ``[lower_i, lower_i + 2 pi)``, it is at most
        ``upper_i``). Without ``wrap`` the values are compared as they are.
        """
        q = np.asarray(q, dtype=float)
        if wrap is not None and self.lower is not None:
            q = np.where(np.asarray(wrap, dtype=bool), self.lower + np.mod(q - self.lower, 2.0 * np.pi), q)
        out = np.zeros(q.shape, dtype=bool)
        if self.lower is not None:
            out |= q < self.lower
        if self.upper is not None:
            out |= q > self.upper
        return out

    def within_position(self, q: ArrayLike, wrap: ArrayLike | None = None) -> NDArray[np.bool_]:
        """Whether each configuration (last axis = joints) is inside the position limits (``wrap``: as
        :meth:`outside`)."""
        if self.lower is None and self.upper is None:
            return np.ones(np.shape(q)[:-1], dtype=bool)
        return np.asarray(~self.outside(q, wrap).any(axis=-1))


@runtime_checkable
class Arm(TaskDimensions, Protocol):
    """A robot arm with a task: kinematics and joint-space dynamics.

    Attributes:
        name: short human-readable name.
        n: number of joints.
        m: task dimension (2 for a planar tip position, 3 for a position, 6 for a pose).
        limits: the arm's joint limits (fields may be ``None``).
        revolute: boolean mask (n,) of joints whose coordinate is an angle
            (self-motion curves close modulo 2 pi in these).
        joint_names: one name per joint.
    """

    # Read-only properties (name, n, m from TaskDimensions): a model may store them as fields or compute them.
    @property
    def limits(self) -> JointLimits: ...

    @property
    def revolute(self) -> NDArray[np.bool_]: ...

    @property
    def joint_names(self) -> tuple[str, ...]: ...

    def task(self, q: ArrayLike) -> Any:
        """Task coordinates ``x(q)``."""

    def task_error(self, q: ArrayLike, target: Any) -> Array:
        """Correction ``e`` (m,) from the current task value toward ``target``."""

    def jacobian(self, q: ArrayLike) -> Array:
        """Task Jacobian ``J(q)``, shape (m, n)."""

    def bias_acceleration(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """Classical bias acceleration ``Jdot(q, qd) qd``, shape (m,)."""

    def inertia(self, q: ArrayLike) -> Array:
        """Joint-space inertia matrix ``H(q)``, full and symmetric, shape (n, n), kg m^2."""

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """Coriolis/centrifugal torques ``c(q, qd)`` (8), shape (n,), N m."""

    def gravity(self, q: ArrayLike) -> Array:
        """Gravity torques ``g(q)``, shape (n,), N m."""

    def with_limits(self, **limits: ArrayLike | float | None) -> Arm:
        """A copy with new joint limits: the keywords of :meth:`JointLimits.updated` (``lower``, ``upper`` in rad
        or m, ``velocity`` in rad/s, ``effort`` in N m; ``None`` keeps a field). The one way to change limits."""

    def with_gravity(self, gravity: Any) -> Arm:
        """A copy with another gravity, m/s^2 (a number is a magnitude along the arm's own down axis: -y for a
        planar arm, -z for a URDF arm; a URDF arm also takes a world 3-vector)."""


def inverse_dynamics(arm: Arm, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> Array:
    """Joint torques ``tau = H qdd + c + g`` (7), N m (batched where the arm is)."""
    q = np.asarray(q, dtype=float)
    qdd = np.asarray(qdd, dtype=float)
    inertial = np.einsum("...ij,...j->...i", arm.inertia(q), qdd)
    return inertial + arm.coriolis(q, qd) + arm.gravity(q)


def wrap_angles(dq: ArrayLike, revolute: NDArray[np.bool_]) -> Array:
    """Differences of joint coordinates with revolute entries wrapped to (-pi, pi]."""
    dq = np.array(dq, dtype=float, copy=True)
    wrapped = np.pi - np.mod(np.pi - dq, 2.0 * np.pi)
    return np.where(revolute, wrapped, dq)

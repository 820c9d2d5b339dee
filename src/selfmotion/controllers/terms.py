"""The model terms a control step needs, ``J``, ``Jdot qd``, ``H`` and ``c + g``, in as few calls as possible.

:func:`model_terms` picks, once per controller:

* for a :class:`~selfmotion.robots.urdf.UrdfArm`, :class:`PinocchioTerms`: one
  ``pinocchio.computeAllTerms(q, qd)`` per step on the controller's own ``pinocchio.Data``
  gives ``H`` (CRBA), the nonlinear effects ``c(q, qd) + g(q)``, the joint Jacobians
  (the tip's ``J``, ``LOCAL_WORLD_ALIGNED``, rows ``[v; w]``), the joint placements
  (the tip's pose, for the task error) and the joint velocities and accelerations at
  ``qdd = 0``, from which the tip's classical acceleration is the bias ``Jdot qd`` (5);
* for any other arm, :class:`ArmTerms`: the arm's own methods.

Both give the same numbers (the arm's methods call the same Pinocchio algorithms;
tested to 1e-12). ``update(q, qd)`` returns ``(J, Jdot qd, H, c + g)``; the arrays
may be views into the workspace, valid until the next ``update``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
import pinocchio as pin

from .base import Array

if TYPE_CHECKING:
    from ..robots.urdf import UrdfArm
from ..robots.base import Arm

_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class ArmTerms:
    """The terms from the arm's methods (any arm of the :class:`~selfmotion.robots.base.Arm` protocol)."""

    def __init__(self, arm: Arm) -> None:
        self.arm = arm

    def update(self, q: Array, qd: Array) -> tuple[Array, Array, Array, Array]:
        """``(J, Jdot qd, H, c + g)`` at ``(q, qd)``: (m, n), (m,), (n, n), (n,)."""
        arm = self.arm
        return arm.jacobian(q), arm.bias_acceleration(q, qd), arm.inertia(q), arm.coriolis(q, qd) + arm.gravity(q)

    def task_error(self, q: Array, target: Any, held: bool = False) -> Array:
        """The arm's ``task_error(q, target)`` (target minus current), at the ``q`` of the last ``update``.

        ``held``: the target is the controller's own copy of the tip's first value (never changed in place).
        """
        result: Array = self.arm.task_error(q, target)
        return result

    def gravity(self, q: Array) -> Array:
        """``g(q)``, (n,)."""
        result: Array = self.arm.gravity(q)
        return result

    def tip_pose(self, q: Array) -> Array:
        """The arm's ``task(q)`` at the ``q`` of the last ``update``: the tip's 4x4 placement (pose task)."""
        result: Array = self.arm.task(q)
        return result


class PinocchioTerms(ArmTerms):
    """The terms of a URDF arm from one ``computeAllTerms(q, qd)`` (see the module docstring)."""

    def __init__(self, arm: UrdfArm) -> None:
        super().__init__(arm)
        self._model = arm.model
        self._data = self._model.createData()
        self._gravity_data = self._model.createData()  # g(q) apart, without disturbing the step's terms
        self._tip = arm.tip_frame_id
        self._pose = arm.m == 6
        self._symmetric = bool(arm._symmetric_terms)
        self._configuration = arm._configuration
        self._identity = bool(arm._identity_map)
        self._target: Any = None
        self._snapshot: Array | None = None  # a copy of a user's float64 array target's values, as last checked
        self._target_rotation = np.eye(3)
        self._target_position = np.zeros(3)
        self._updated_q: Any = None
        self._gravity_in_all_terms = bool(arm._gravity_in_all_terms)

    def update(self, q: Array, qd: Array) -> tuple[Array, Array, Array, Array]:
        model, data, tip = self._model, self._data, self._tip
        configuration = q if self._identity else self._configuration(q)
        pin.computeAllTerms(model, data, configuration, qd)
        self._updated_q = q
        J = pin.getFrameJacobian(model, data, tip, _WORLD)
        acceleration = pin.getFrameClassicalAcceleration(model, data, tip, _WORLD)
        H = data.M if self._symmetric else np.triu(data.M) + np.triu(data.M, 1).T
        if self._pose:
            return J, acceleration.vector, H, data.nle
        return J[:3], acceleration.linear, H, data.nle

    def task_error(self, q: Array, target: Any, held: bool = False) -> Array:
        """``p* - p`` or ``[p* - p; log3(R* R^T)]`` (the arm's ``task_error``).

        A ``held`` target (the controller's own, never changed in place) is checked by the arm's
        ``task_error`` once, then its rotation and position are reused with the last ``update``'s
        placements. Any other target (a user's, which may change in place) goes through the arm's
        ``task_error`` (its checks and its own forward kinematics) unless it is a float64 array whose
        values equal the copy taken when it last went through (the same checks would pass again) and
        ``q`` is the last ``update``'s: then the copy's parts are reused the same way.
        """
        if not held:
            if not (target is self._target and q is self._updated_q and self._snapshot is not None
                    and target.shape == self._snapshot.shape and (target == self._snapshot).all()):
                result: Array = self.arm.task_error(q, target)  # the arm's checks (raises for a bad target)
                self._remember(target)
                return result
        elif target is not self._target:
            self.arm.task_error(q, target)  # the arm's checks (raises for a bad target)
            self._remember(target)
        placement = pin.updateFramePlacement(self._model, self._data, self._tip)
        if not self._pose:
            position_error: Array = self._target_position - placement.translation
            return position_error
        error = np.empty(6)
        error[:3] = self._target_position - placement.translation
        error[3:] = pin.log3(self._target_rotation @ placement.rotation.T)
        return error

    def _remember(self, target: Any) -> None:
        """Keep a checked target's rotation and position (copies), and a copy of a float64 array target's values."""
        plain = type(target) is np.ndarray and target.dtype == np.float64
        self._snapshot = target.copy() if plain else None
        if self._pose:
            if isinstance(target, pin.SE3):
                self._target_rotation, self._target_position = target.rotation.copy(), target.translation.copy()
            else:
                matrix = np.asarray(target, dtype=float)
                self._target_rotation, self._target_position = matrix[:3, :3].copy(), matrix[:3, 3].copy()
        else:
            self._target_position = np.asarray(target, dtype=float).copy()
        self._target = target

    def tip_pose(self, q: Array) -> Array:
        """The tip's 4x4 placement at ``q``: from the joint placements of the last ``update`` where that was at
        this very ``q`` (one frame update, no second forward kinematics), else the arm's ``task(q)``."""
        if q is not self._updated_q or not self._pose:
            return super().tip_pose(q)
        result: Array = pin.updateFramePlacement(self._model, self._data, self._tip).homogeneous
        return result

    def gravity(self, q: Array) -> Array:
        """``g(q)``: from the last ``update`` where that was at this very ``q`` and the Pinocchio build fills
        ``data.g`` in ``computeAllTerms``; else one ``computeGeneralizedGravity``."""
        if q is self._updated_q and self._gravity_in_all_terms:
            copy: Array = self._data.g.copy()
            return copy
        configuration = q if self._identity else self._configuration(q)
        result: Array = pin.computeGeneralizedGravity(self._model, self._gravity_data, configuration)
        return result


def compensation(terms: ArmTerms, q: Array, nonlinear: Array, coriolis: bool, gravity: bool) -> Array | float:
    """The compensating torque ``c`` and/or ``g`` (N m) from ``nonlinear = c + g`` (``g`` apart when one is off)."""
    if coriolis and gravity:
        return nonlinear
    if not (coriolis or gravity):
        return 0.0
    g = terms.gravity(q)
    return g if gravity else nonlinear - g


def model_terms(arm: Arm) -> ArmTerms:
    """:class:`PinocchioTerms` for a URDF arm, :class:`ArmTerms` for any other."""
    from ..robots.urdf import UrdfArm

    return PinocchioTerms(arm) if isinstance(arm, UrdfArm) else ArmTerms(arm)

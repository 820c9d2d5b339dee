"""The continuation's step: unchecked task kernels, the oriented null vector, one predictor-corrector step.

:func:`selfmotion.curves.continuation.follow_curve` validates its inputs once; inside
its loop every call goes to the kernels of this module, which do not check
their arguments again (the step's configurations are computed, finite by
construction: a NaN makes the null vector or Newton fail, and the step is
rejected). :func:`stepper` picks, per arm:

* the planar 3-link arm: the whole step in one compiled call
  (:func:`selfmotion.kinematics.planar_kernels.planar3_step`), falling back to the NumPy
  step where the Gram matrix is ill-conditioned (next to a singular point);
* a URDF arm: its Pinocchio model called directly (``computeFrameJacobian``,
  ``forwardKinematics`` and the tip placement), the target's rotation checked
  once, and the compiled QR of :func:`selfmotion.kinematics.linalg_kernels.factor_jacobian` for the
  null vector;
* any other :class:`~selfmotion.robots.base.Arm`: its public ``jacobian`` and ``task_error``.

The step is the one :mod:`selfmotion.curves.continuation` documents: classical
Runge-Kutta along the unit null vector ``u`` oriented by continuity (the
predictor), then Newton steps ``dq = J+ e`` onto the task (the corrector,
:func:`selfmotion.kinematics.newton.newton_project`).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

from ..kinematics.newton import STEP_RANK_TOLERANCE, newton_project
from ..kinematics.linalg import GRAM_CONDITION_LIMIT, generalized_cross_product, minimum_norm_solve, singularity_measure
from ..robots.base import Arm
from ..typing import Array
from ..robots.planar import PlanarArm

if TYPE_CHECKING:
    from ..robots.urdf import UrdfArm


@dataclass(frozen=True)
class Step:
    """One accepted-or-not step's result: the corrected configuration, its tangent, the sign of the
    convention's u along it (+1 or -1), and the largest turn of a stage's tangent from the start's (rad)."""

    q: Array
    tangent: Array
    orientation: float
    turn: float


class Stepper:
    """Predictor-corrector steps on unchecked ``jacobian(q)`` and ``task_error(q)`` (the target bound in)."""

    def __init__(self, arm: Arm, jacobian: Callable[[Array], Array], task_error: Callable[[Array], Array],
                 tolerance: float) -> None:
        self.arm = arm
        self.jacobian = jacobian
        self.task_error = task_error
        self.tolerance = tolerance
        self._m, self._n = arm.m, arm.n
        self._factors = np.empty((self._n + 2, self._m))
        self._solve: Callable[[Array, Array], Array] | None = None
        if self._m > 2:
            from . import step_kernels  # numba loads on first use, not with selfmotion

            self._kernels = step_kernels
            self._solve = self._compiled_solve

    def _compiled_solve(self, J: Array, error: Array) -> Array:
        """``J+ e`` by the compiled QR; LAPACK's rank-tolerant path where ``J`` is ill-conditioned."""
        out = np.empty(self._n)
        if self._kernels.minimum_norm_step(J, error, self._factors, out):
            return out
        return minimum_norm_solve(J, error, STEP_RANK_TOLERANCE)

    def oriented_direction(self, q: Array, reference: Array) -> tuple[Array, float] | None:
        """The unit null vector at ``q`` oriented along ``reference``, and the sign of the convention's u
        against it (+1 or -1); None where ``J`` has no one-dimensional null space (or is not finite)."""
        J = self.jacobian(q)
        if self._m > 2:  # one compiled call (selfmotion.curves.step_kernels) instead of n determinants
            w = np.empty(self._n)
            sign = self._kernels.oriented_null_direction(J, reference, self._factors, w)
            return None if sign == 0.0 else (w, sign)
        w = generalized_cross_product(J)  # 2 x 3: the closed-form cross product
        norm = math.sqrt(float(w @ w))
        if norm == 0.0 or not math.isfinite(norm):
            return None
        w = w / norm
        return (w, 1.0) if w @ reference >= 0 else (-w, -1.0)

    def direction(self, q: Array, reference: Array) -> Array | None:
        """As :meth:`oriented_direction`, the vector only."""
        oriented = self.oriented_direction(q, reference)
        return None if oriented is None else oriented[0]

    def curvature(self, q: Array, tangent: Array) -> float:
        """``|du/dsigma|`` at ``q`` (1/rad) by a central difference of ``u`` along ``tangent``."""
        delta = 1e-6
        ahead, behind = self.direction(q + delta * tangent, tangent), self.direction(q - delta * tangent, tangent)
        if ahead is None or behind is None:
            return math.inf
        return float(np.linalg.norm(ahead - behind)) / (2 * delta)

    def measure(self, q: Array) -> float:
        """The singularity measure ``s_min / s_max`` of ``J(q)``."""
        return float(singularity_measure(self.jacobian(q)))

    def project(self, q: Array, max_iterations: int = 8) -> tuple[Array, float, int]:
        """Newton-project ``q`` onto the task: the configuration, the remaining error norm and the iterations."""
        return newton_project(self.jacobian, self.task_error, q, self.tolerance, max_iterations, solve=self._solve)

    def task_errors(self, points: Array) -> Array:
        """``|task_error|`` at each configuration (S, n)."""
        return np.array([math.sqrt(float(e @ e)) for e in map(self.task_error, points)])

    def step(self, q: Array, tangent: Array, h: float) -> Step | None:
        """One predictor (classical Runge-Kutta along u) and corrector (Newton onto the task) step; None if it failed."""
        k1 = tangent
        k2 = self.direction(q + 0.5 * h * k1, k1)
        if k2 is None:
            return None
        k3 = self.direction(q + 0.5 * h * k2, k2)
        if k3 is None:
            return None
        k4 = self.direction(q + h * k3, k3)
        if k4 is None:
            return None
        corrected, error, _ = self.project(q + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4))
        if error > max(1e3 * self.tolerance, 1e-10):
            return None  # Newton did not reach the task: the step left the curve's neighbourhood
        oriented = self.oriented_direction(corrected, k4)
        if oriented is None:
            return None
        turn = max(_angle(k1, k) for k in (k2, k3, k4, oriented[0]))
        return Step(corrected, oriented[0], oriented[1], turn)


class Planar3Stepper(Stepper):
    """:class:`Stepper` whose step is one compiled call (:func:`selfmotion.kinematics.planar_kernels.planar3_step`)."""

    def __init__(self, arm: Arm, target: Array, tolerance: float) -> None:
        super().__init__(arm, arm.jacobian, lambda q: arm.task_error(q, target), tolerance)
        arm.task_error(np.zeros(3), target)  # validates the target once (a clear error if it is not one)
        from ..kinematics.planar_kernels import planar3_step  # numba loads on first use

        self._kernel = planar3_step
        self._lengths = np.ascontiguousarray(getattr(arm, "lengths"), dtype=float)
        self._target = np.ascontiguousarray(target, dtype=float)
        self._work = np.empty((6, 3))

    def project(self, q: Array, max_iterations: int = 8) -> tuple[Array, float, int]:
        """As :meth:`Stepper.project`, compiled; NumPy's rank-tolerant Newton where a Gram matrix is ill-conditioned."""
        from ..kinematics.planar_kernels import planar3_project

        solution = np.array(q, dtype=float)
        error, ill_conditioned, iterations = planar3_project(solution, self._target, self._lengths, self.tolerance,
                                                             max_iterations, 0.5, GRAM_CONDITION_LIMIT, self._work[:2])
        return super().project(q, max_iterations) if ill_conditioned else (solution, error, iterations)

    def task_errors(self, points: Array) -> Array:
        return np.asarray(np.linalg.norm(self._target - self.arm.task(points), axis=-1))

    def step(self, q: Array, tangent: Array, h: float) -> Step | None:
        from ..kinematics.planar_kernels import STEP_FALLBACK, STEP_OK

        out_q, out_tangent = np.empty(3), np.empty(3)
        status, orientation, turn = self._kernel(q, tangent, h, self._lengths, self._target, self.tolerance,
                                                 GRAM_CONDITION_LIMIT, self._work, out_q, out_tangent)
        if status == STEP_OK:
            return Step(out_q, out_tangent, orientation, turn)
        if status == STEP_FALLBACK:  # next to a singular point: NumPy's rank-tolerant Newton step
            return super().step(q, tangent, h)
        return None


def _urdf_kernels(arm: UrdfArm, target: Any) -> tuple[Callable[[Array], Array], Callable[[Array], Array]]:
    """Unchecked Jacobian and task error of a :class:`~selfmotion.robots.urdf.UrdfArm` (the target checked once)."""
    import pinocchio as pin

    model, data, tip, configuration = arm._model, arm._data, arm._tip_id, arm._configuration
    world, pose = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED, arm._pose
    arm.task_error(np.zeros(arm.n), target)  # validates the target once (a clear error if it is not one)
    if pose:
        goal = target if isinstance(target, pin.SE3) else pin.SE3(np.asarray(target, dtype=float))
        goal, position = pin.SE3(goal), np.array(goal.translation)
    else:
        position = np.asarray(target, dtype=float).copy()

    def jacobian(q: Array) -> Array:
        J = pin.computeFrameJacobian(model, data, configuration(q), tip, world)
        return J if pose else J[:3]

    def task_error(q: Array) -> Array:
        pin.forwardKinematics(model, data, configuration(q))
        placement = pin.updateFramePlacement(model, data, tip)
        if not pose:
            return position - placement.translation
        # [p* - p; log3(R* R^T)]: log6's angular part is log3 of the rotation of goal * placement^-1.
        error = pin.log6(goal * placement.inverse()).vector
        error[:3] = position - placement.translation
        return error

    return jacobian, task_error


def stepper(arm: Arm, target: Any, tolerance: float) -> Stepper:
    """The fastest :class:`Stepper` for ``arm`` and ``target`` (see the module doc)."""
    if isinstance(arm, PlanarArm) and arm.n == 3:
        return Planar3Stepper(arm, target, tolerance)
    urdf = sys.modules.get("selfmotion.robots.urdf")  # not loaded: the arm is not a URDF arm (no Pinocchio import)
    if urdf is not None and isinstance(arm, urdf.UrdfArm):
        jacobian, task_error = _urdf_kernels(arm, target)
        return Stepper(arm, jacobian, task_error, tolerance)
    return Stepper(arm, arm.jacobian, lambda q: arm.task_error(q, target), tolerance)


def _angle(a: Array, b: Array) -> float:
    """Angle between unit vectors, rad."""
    return math.acos(max(-1.0, min(1.0, float(a @ b))))

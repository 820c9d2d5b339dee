"""robosuite 1.5's operational-space controller, exactly as written: ``robosuite-osc``.

robosuite 1.5.2 (``robosuite/controllers/parts/arm/osc.py``, ``OperationalSpaceController.run_controller``,
with ``robosuite/utils/control_utils.py`` and ``robosuite/controllers/parts/controller.py``), fixed base,
``input_ref_frame="base"`` at the world origin, no interpolator, every control step:

    e_p = p_goal - p,   e_o = orientation_error(R_goal, R) = 1/2 sum_i r_i x r_goal,i   (= sin(theta) a)
    F   = kp_p e_p - kd_p v,   M = kp_o e_o - kd_o w,   kd = 2 sqrt(kp) damping_ratio,   [v; w] = J qd
    Minv = inv(H);   Lambda = pinv(J Minv J^T);   Lambda_p = pinv(J_p Minv J_p^T);   Lambda_o = pinv(J_o Minv J_o^T)
    wrench = [Lambda_p F; Lambda_o M]  (uncouple_pos_ori=True, the default)  or  Lambda [F; M]  (False)
    Jbar = Minv J^T Lambda,   N = I - Jbar J
    tau = J^T wrench + (c + g) + N^T H (kp_ns (q_0 - q) - 2 sqrt(kp_ns) qd)

* ``c + g`` is MuJoCo's ``qfrc_bias`` (``torque_compensation``): the joint-space Coriolis and gravity,
  compensated whole; there is no ``Jdot qd`` term and no task-space Coriolis force.
* ``pinv`` is NumPy's (``np.linalg.pinv``, default ``rcond``), as robosuite calls it (numba-compiled there:
  the same LAPACK SVD); ``inv`` is ``np.linalg.inv``.
* The posture law is ``nullspace_torques``: mass-weighted, ``kp_ns = 10`` (1/s^2), ``kv = 2 sqrt(kp_ns)``,
  ``q_0`` the initial joints; the projector ``N^T = I - J^T Jbar^T`` is dynamically consistent.
* Defaults: ``kp = 150`` (all six axes), ``damping_ratio = 1``, ``uncouple_pos_ori = True`` (the
  constructor's and ``controllers/config/default/parts/osc_pose.json``'s).
* The goal is the reference's pose, held between steps: robosuite's ``input_type="absolute"``, or
  ``"delta"`` with ``goal_update_mode="desired"``. With robosuite's default ``"delta"`` input and
  ``"achieved"`` update mode, a zero action re-anchors the goal at the tip's current pose at every policy
  step (20 Hz); that re-anchoring is the policy's, not the law's, and is not modelled here.
* Gravity is the controller's (in the command): ``step()`` and ``command_torque()`` are the same torque.
* Rate: robosuite runs the controller every simulation step, ``SIMULATION_TIMESTEP = 0.002`` s (500 Hz);
  the policy sets the goal at ``control_freq = 20`` Hz. A task trajectory's pose is the goal (``xd``,
  ``xdd`` unused: the law has no feed-forward).
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from scipy.linalg.lapack import dgesdd as _dgesdd

from ..errors import InvalidInputError
from ..robots.base import Arm
from .base import (Array, TaskReference, TaskTrajectory, checked_step, forward_acceleration, gain_vector, non_negative,
                   posture_vector)
from .nullspace_law import NullspaceLaw
from .orientation import cross_product_error, target_position, target_rotation
from .robosuite_kernels import robosuite_step
from .sources import ControllerSource
from .terms import model_terms

SOURCE = ControllerSource(
    repository="ARISE-Initiative/robosuite", path="robosuite/controllers/parts/arm/osc.py",
    commit="v1.5.2 (PyPI wheel; osc.py sha256 5AbAYgsDkVbkZD-uaJg6bKGSNGMol7ioe9YGK5iGl5Y)",
    delegates_to=("robosuite/utils/control_utils.py", "robosuite/controllers/parts/controller.py",
                  "robosuite/controllers/config/default/parts/osc_pose.json", "robosuite/macros.py"),
    gravity_by="controller", control_rate=500.0,
    orientation_error="1/2 sum r_i x r_goal,i = sin(theta) a",
    projector="N^T = I - J^T Jbar^T, dynamically consistent (pinv of J H^-1 J^T)",
    posture_law="mass-weighted N^T H (kp (q0 - q) - 2 sqrt(kp) qd), kp = 10",
    compensates="qfrc_bias = c(q, qd) + g(q), joint space")


def pinv(matrix: Array) -> Array:
    """``numpy.linalg.pinv(matrix)`` (default ``rcond = 1e-15``) for one real matrix, without NumPy's batch wrapper:
    LAPACK's ``dgesdd`` SVD, singular values at or below ``1e-15 s_max`` dropped, ``V diag(1/s) U^T``."""
    u, singular, vt, info = _dgesdd(matrix, full_matrices=0)
    if info != 0:  # LAPACK did not converge: NumPy's pinv raises its clear LinAlgError
        return np.asarray(np.linalg.pinv(matrix), dtype=float)
    large = singular > 1e-15 * singular.max(initial=0.0)
    inverse = np.divide(1.0, singular, out=np.zeros_like(singular), where=large)
    return np.asarray(vt.T @ (inverse[:, None] * u.T), dtype=float)


class RobosuiteOscController:
    """``robosuite-osc``: robosuite 1.5's OSC (see the module docstring).

    Args:
        arm: a pose-task arm (m = 6).
        task: ``t -> (x, xd, xdd)``, the goal pose over time (``xd``, ``xdd`` unused, as in robosuite).
        target: a fixed goal pose (4x4 or ``pinocchio.SE3``); default the tip at the first step.
        kp: 1/s^2, a scalar or 6 values (default 150).
        damping_ratio: a scalar or 6 values (default 1): ``kd = 2 sqrt(kp) damping_ratio``.
        uncouple_pos_ori: block-diagonal ``Lambda`` (default True) or the full one.
        nullspace_kp: ``joint_kp`` of ``nullspace_torques``, 1/s^2 (robosuite: 10, not an OSC argument).
        posture: ``initial_joint`` (n,), rad; default the configuration at the first step.
    """

    name = "robosuite-osc"
    source = SOURCE
    control_rate = SOURCE.control_rate
    sampled_options: dict[str, float] = {}

    def __init__(self, arm: Arm, *, task: TaskTrajectory | None = None, target: Any = None,
                 kp: ArrayLike = 150.0, damping_ratio: ArrayLike = 1.0, uncouple_pos_ori: bool = True,
                 nullspace_kp: float = 10.0, posture: ArrayLike | None = None) -> None:
        if arm.m != 6:
            raise InvalidInputError(f"{self.name} controls the tip pose (m = 6); {arm.name} has m = {arm.m}:"
                                    f" load it with a pose task")
        self.arm = arm
        self._step_lock = threading.Lock()
        self.reference = TaskReference(arm, task, target)
        self.kp = gain_vector(kp, 6, "kp")
        self.damping_ratio = gain_vector(damping_ratio, 6, "damping_ratio")
        self.kd = 2.0 * np.sqrt(self.kp) * self.damping_ratio
        self.uncouple_pos_ori = bool(uncouple_pos_ori)
        self.nullspace_kp = non_negative(nullspace_kp, "nullspace_kp")
        given = posture_vector(posture, arm.n)  # the shared check: length and finiteness
        self._posture_given = None if given is None else given.copy()
        self.posture = self._posture_given
        self._terms = model_terms(arm)
        self.last_qdd: Array = np.zeros(arm.n)
        self.last_tau: Array = np.zeros(arm.n)

    def reset(self) -> None:
        """Forget the held goal and posture: the next ``step`` takes them again."""
        self.reference.reset()
        self.posture = self._posture_given

    def command_torque(self) -> Array:
        """The torque last sent to the actuators (N m): robosuite's command includes ``c + g``, so ``last_tau``."""
        return self.last_tau.copy()

    @property
    def nullspace_law(self) -> NullspaceLaw:
        """The mass-weighted posture law, the dynamically consistent projector, ``c + g`` compensated."""
        n = self.arm.n
        return NullspaceLaw(
            posture_kind="mass-weighted", stiffness=np.full(n, self.nullspace_kp),
            damping=np.full(n, 2.0 * np.sqrt(self.nullspace_kp)),
            posture=None if self.posture is None else self.posture.copy(), projector="dynamically-consistent",
            projector_damping=0.0, compensates_gravity=True, compensates_coriolis=True)

    #: False: every step takes the NumPy path (the reference the compiled step is tested against).
    compiled = True

    @checked_step
    def step(self, q: Array, qd: Array, t: float) -> Array:
        """Joint torque (n,), N m, for the measured ``q`` (rad), ``qd`` (rad/s) at ``t`` (s); sets ``last_qdd``."""
        J, _, H, nonlinear = self._terms.update(q, qd)
        pose = self._terms.tip_pose(q)  # the arm's task(q), from this update's placements
        x, _, _ = self.reference(q, t)
        if self.posture is None:
            self.posture = q.copy()
        if self.compiled:
            out = np.empty((2, q.shape[0]))  # fresh each cycle: the returned torque is a view of it
            # One compiled call; the NumPy path (pinv) where J H^-1 J^T is near singular or H not positive definite.
            if robosuite_step(J, H, nonlinear, pose, target_position(x), target_rotation(x), q, qd, self.posture,
                              self.kp, self.kd, self.nullspace_kp, self.uncouple_pos_ori, out) == 0:
                self.last_tau, self.last_qdd = out[0], out[1]
                return out[0]
        return self._numpy_step(J, H, nonlinear, pose, x, q, qd)

    def _numpy_step(self, J: Array, H: Array, nonlinear: Array, pose: Array, x: Any, q: Array, qd: Array) -> Array:
        """The step after the Pinocchio calls in NumPy (robosuite's ``pinv``): the compiled step's reference."""
        assert self.posture is not None  # step() has set it
        velocity = J @ qd
        error = np.concatenate([target_position(x) - pose[:3, 3],
                                cross_product_error(target_rotation(x), pose[:3, :3])])
        acceleration = self.kp * error - self.kd * velocity  # [F_r; Tau_r] before Lambda
        inverse = np.linalg.inv(H)
        weighted = inverse @ J.T
        lambda_full = pinv(J @ weighted)
        if self.uncouple_pos_ori:
            wrench = np.concatenate([pinv(J[:3] @ weighted[:, :3]) @ acceleration[:3],
                                     pinv(J[3:] @ weighted[:, 3:]) @ acceleration[3:]])
        else:
            wrench = lambda_full @ acceleration
        nullspace = np.eye(self.arm.n) - weighted @ lambda_full @ J
        kv = 2.0 * np.sqrt(self.nullspace_kp)
        posture_torque = H @ (self.nullspace_kp * (self.posture - q) - kv * qd)
        tau = J.T @ wrench + nonlinear + nullspace.T @ posture_torque
        self.last_qdd = forward_acceleration(H, tau - nonlinear)
        self.last_tau = tau
        return tau

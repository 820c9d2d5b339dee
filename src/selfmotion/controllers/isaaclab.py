"""IsaacLab's operational-space controller, exactly as written: ``isaaclab-osc``.

IsaacLab 3.0.0 (``isaaclab/controllers/operational_space.py``, ``OperationalSpaceController.compute``, with
``_compute_task_space_forces`` of that file, ``compute_pose_error`` / ``axis_angle_from_quat`` of
``isaaclab/utils/math.py`` and the defaults of ``operational_space_cfg.py``), ``target_types=["pose_abs"]``,
the task frame the root frame, all six motion axes, no contact wrench:

    e   = [p_d - p; axis_angle(q_d q^-1)] = [p_d - p; log3(R_d R^T)],    a = K e - D J qd,  D = 2 sqrt(K) zeta
    a_n = k_ns (q_n - q) - d_ns qd,   d_ns = 2 sqrt(k_ns) zeta_ns                       (nullspace_control="position")

* ``inertial_dynamics_decoupling=False`` (the cfg class default): ``tau = J^T a`` (``K`` acts as a force gain);
* ``True`` with ``partial_inertial_dynamics_decoupling=False`` (IsaacLab's Franka reach-OSC task, the preset default):
  ``Lambda^-1 = J H^-1 J^T`` (symmetrized), ``[F, F_n] = solve(Lambda^-1, [a, J a_n])``,
  ``tau = J^T F + H a_n - J^T F_n`` (the null term ``(I - J^T Jbar^T) H a_n``, dynamically consistent);
* ``True`` with partial decoupling: the translational and rotational 3x3 blocks of ``Lambda^-1`` solved apart;
* without full decoupling the posture term is ``(I - J^T (J^+)^T) H a_n`` (``torch.pinverse``; the action term
  passes ``H`` whenever ``nullspace_control != "none"``), a mass-weighted posture with a kinematic projector.
* ``_compute_task_space_forces`` solves directly where ``Lambda^-1 - upper ||Lambda^-1||_F I`` is positive
  definite, else through the eigenvalues with a smooth damping below ``upper`` (thresholds ``(1e-5, 1e-4)``).
* No Coriolis compensation at all. Gravity: ``gravity_compensation=False`` (the cfg default) and IsaacLab's
  Franka OSC task disables gravity on the arm's links, so the simulator removes ``g``: ``step()`` is
  ``command_torque() + g`` (the joints feel ``g`` cancelled); with ``gravity_compensation=True`` the
  command includes ``g`` and the two are the same.
* Defaults: the one Franka configuration IsaacLab ships, ``franka_reach_osc_env_cfg.py``:
  ``inertial_dynamics_decoupling=True``, ``partial_inertial_dynamics_decoupling=False``,
  ``gravity_compensation=False``, ``nullspace_control="position"``, ``K = 100`` (six axes), ``zeta = 1``, and the
  cfg's ``k_ns = 10``, ``zeta_ns = 1``. (The cfg class alone defaults to no decoupling and no null-space control,
  ``inertial_dynamics_decoupling=False, nullspace_control="none"``: ``tau = J^T (K e - D J qd)`` with ``K`` in
  N/m, which at ``K = 100``, ``D = 20`` on the Panda's light wrist is unstable under sampled control.) IsaacLab computes in float32 (float64 inside the decoupling solve); here float64 throughout.
* Rate: the reach-OSC task runs the controller every physics step, ``sim.dt = 1/120`` s (120 Hz,
  ``decimation = 4``: a 30 Hz policy). ``xd``, ``xdd`` of a task trajectory are unused (zero target velocity).
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInputError
from ..robots.base import Arm
from .base import (Array, TaskReference, TaskTrajectory, checked_step, forward_acceleration, gain_vector, non_negative,
                   posture_vector)
from .isaaclab_kernels import isaaclab_step
from .nullspace_law import NullspaceLaw
from .orientation import log_error, target_position, target_rotation
from .sources import ControllerSource
from .terms import model_terms

SOURCE = ControllerSource(
    repository="isaac-sim/IsaacLab", path="source/isaaclab/isaaclab/controllers/operational_space.py",
    commit="v3.0.0 (PyPI wheel isaaclab-3.0.0; operational_space.py sha256 "
           "1zvyoQOcu7yCXeQSMAAgGszW1OPC1I-iOK-ynmCHEI8)",
    delegates_to=("source/isaaclab/isaaclab/controllers/operational_space_cfg.py",
                  "source/isaaclab/isaaclab/utils/math.py",
                  "source/isaaclab/isaaclab/envs/mdp/actions/task_space_actions.py",
                  "source/isaaclab_tasks/isaaclab_tasks/core/reach/config/franka/franka_reach_osc_env_cfg.py"),
    gravity_by="simulator", control_rate=120.0, orientation_error="log3(R_d R^T) = theta a (axis_angle_from_quat)",
    projector="I - J^T Jbar^T (full decoupling, default) or I - J^T (J^+)^T (partial or none)",
    posture_law="mass-weighted H (k_ns (q_n - q) - 2 sqrt(k_ns) qd), k_ns = 10 (nullspace_control='position')",
    compensates="nothing (no Coriolis); g removed by the simulator (gravity_compensation=False)")

NULLSPACE_CONTROLS = ("none", "position")


def task_space_forces(inverse_mass: Array, accelerations: Array, thresholds: tuple[float, float]) -> Array:
    """``_compute_task_space_forces``: ``Lambda`` times ``accelerations`` (columns), damped where ill-conditioned."""
    inverse_mass = 0.5 * (inverse_mass + inverse_mass.T)
    lower, upper = thresholds
    shifted = inverse_mass - upper * np.linalg.norm(inverse_mass) * np.eye(inverse_mass.shape[0])
    try:
        np.linalg.cholesky(shifted)  # certifies lambda_min / lambda_max > upper: solve directly
        return np.asarray(np.linalg.solve(inverse_mass, accelerations))
    except np.linalg.LinAlgError:
        pass
    eigenvalues, eigenvectors = np.linalg.eigh(inverse_mass)
    tiny = np.finfo(float).tiny
    eigenvalues = np.maximum(eigenvalues, 0.0)
    scale = max(eigenvalues[-1], tiny)
    weights = np.clip((eigenvalues / scale - lower) / (upper - lower), 0.0, 1.0)
    weights = weights ** 2 * (3.0 - 2.0 * weights)
    inverse = 1.0 / np.maximum(eigenvalues + lower * scale * (1.0 - weights), tiny)
    if not eigenvalues[-1] > 0.0:
        inverse = np.zeros_like(inverse)
    return np.asarray(eigenvectors @ (inverse[:, None] * (eigenvectors.T @ accelerations)))


class IsaacLabOscController:
    """``isaaclab-osc``: IsaacLab 3.0's operational-space controller (see the module docstring).

    Args:
        arm: a pose-task arm (m = 6) with more than 6 joints for ``nullspace_control="position"``.
        task: ``t -> (x, xd, xdd)``, the target pose over time (``xd``, ``xdd`` unused, as in IsaacLab).
        target: a fixed target pose (4x4 or ``pinocchio.SE3``); default the tip at the first step.
        motion_stiffness: ``motion_stiffness_task``, scalar or 6 values (default 100).
        motion_damping_ratio: ``motion_damping_ratio_task``, scalar or 6 values (default 1).
        inertial_dynamics_decoupling: default True (the reach-OSC task; the cfg class: False).
        partial_inertial_dynamics_decoupling: default False.
        inertia_conditioning_thresholds: ``(lower, upper)``, ``0 < lower < upper <= 1`` (default (1e-5, 1e-4)).
        gravity_compensation: add ``g`` to the command (default False: the simulator disables gravity).
        nullspace_control: ``"position"`` (default, the reach-OSC task) or ``"none"`` (the cfg class default).
        nullspace_stiffness: ``k_ns`` (default 10); nullspace_damping_ratio: ``zeta_ns`` (default 1).
        posture: ``nullspace_joint_pos_target`` (n,), rad; default the configuration at the first step
            (IsaacLab's action term picks zeros, the joint-range centre or the default joints).
    """

    name = "isaaclab-osc"
    source = SOURCE
    control_rate = SOURCE.control_rate
    sampled_options: dict[str, float] = {}

    def __init__(self, arm: Arm, *, task: TaskTrajectory | None = None, target: Any = None,
                 motion_stiffness: ArrayLike = 100.0, motion_damping_ratio: ArrayLike = 1.0,
                 inertial_dynamics_decoupling: bool = True, partial_inertial_dynamics_decoupling: bool = False,
                 inertia_conditioning_thresholds: tuple[float, float] = (1.0e-5, 1.0e-4),
                 gravity_compensation: bool = False, nullspace_control: str = "position",
                 nullspace_stiffness: float = 10.0, nullspace_damping_ratio: float = 1.0,
                 posture: ArrayLike | None = None) -> None:
        if arm.m != 6:
            raise InvalidInputError(f"{self.name} controls the tip pose (m = 6); {arm.name} has m = {arm.m}:"
                                    f" load it with a pose task")
        if nullspace_control not in NULLSPACE_CONTROLS:
            raise InvalidInputError(f"nullspace_control must be one of {', '.join(NULLSPACE_CONTROLS)},"
                                    f" got {nullspace_control!r}")
        if nullspace_control == "position" and arm.n <= 6:
            raise InvalidInputError(f"nullspace_control='position' needs a redundant arm (n > 6); {arm.name} has"
                                    f" n = {arm.n}")
        lower, upper = (float(value) for value in inertia_conditioning_thresholds)
        if not 0.0 < lower < upper <= 1.0:
            raise InvalidInputError(f"inertia_conditioning_thresholds must satisfy 0 < lower < upper <= 1,"
                                    f" got {inertia_conditioning_thresholds!r}")
        self.arm = arm
        self._step_lock = threading.Lock()
        self.reference = TaskReference(arm, task, target)
        self.stiffness = gain_vector(motion_stiffness, 6, "motion_stiffness")
        self.damping = 2.0 * np.sqrt(self.stiffness) * gain_vector(motion_damping_ratio, 6, "motion_damping_ratio")
        self.decoupling = bool(inertial_dynamics_decoupling)
        self.partial = bool(partial_inertial_dynamics_decoupling)
        self.thresholds = (lower, upper)
        self.gravity_compensation = bool(gravity_compensation)
        self.nullspace_control = nullspace_control
        self.nullspace_stiffness = non_negative(nullspace_stiffness, "nullspace_stiffness")
        self.nullspace_damping = 2.0 * self.nullspace_stiffness ** 0.5 * non_negative(
            nullspace_damping_ratio, "nullspace_damping_ratio")
        given = posture_vector(posture, arm.n)  # the shared check: length and finiteness
        self._posture_given = None if given is None else given.copy()
        self.posture = self._posture_given
        self._terms = model_terms(arm)
        self.last_qdd: Array = np.zeros(arm.n)
        self.last_tau: Array = np.zeros(arm.n)
        self.last_command: Array = np.zeros(arm.n)

    def reset(self) -> None:
        """Forget the held target and posture: the next ``step`` takes them again."""
        self.reference.reset()
        self.posture = self._posture_given

    def command_torque(self) -> Array:
        """``joint_efforts`` of the last step (N m): without ``g`` unless ``gravity_compensation``."""
        return self.last_command.copy()

    @property
    def nullspace_law(self) -> NullspaceLaw:
        """Mass-weighted posture (``nullspace_control="position"``) or none; no Coriolis compensation."""
        n = self.arm.n
        if self.nullspace_control == "none":
            return NullspaceLaw(posture_kind="none", stiffness=np.zeros(n), damping=np.zeros(n), posture=None,
                                projector="none", projector_damping=0.0, compensates_gravity=True,
                                compensates_coriolis=False)
        consistent = self.decoupling and not self.partial
        return NullspaceLaw(
            posture_kind="mass-weighted", stiffness=np.full(n, self.nullspace_stiffness),
            damping=np.full(n, self.nullspace_damping),
            posture=None if self.posture is None else self.posture.copy(),
            projector="dynamically-consistent" if consistent else "kinematic", projector_damping=0.0,
            compensates_gravity=True, compensates_coriolis=False)

    #: False: every step takes the NumPy path (the reference the compiled step is tested against).
    compiled = True

    @checked_step
    def step(self, q: Array, qd: Array, t: float) -> Array:
        """Joint torque the arm feels (n,), N m; ``command_torque()`` is IsaacLab's ``joint_efforts``."""
        J, _, H, nonlinear = self._terms.update(q, qd)
        gravity = self._terms.gravity(q)
        pose = self._terms.tip_pose(q)  # the arm's task(q), from this update's placements
        x, _, _ = self.reference(q, t)
        if self.posture is None:
            self.posture = q.copy()
        error = np.concatenate([target_position(x) - pose[:3, 3], log_error(target_rotation(x), pose[:3, :3])])
        if self.compiled and self.decoupling and not self.partial:
            out = np.empty((3, q.shape[0]))  # fresh each cycle: the returned torque is a view of it
            # One compiled call; the NumPy step where IsaacLab's direct-solve test is not certain or H fails.
            if isaaclab_step(J, H, nonlinear, gravity, error, q, qd, self.posture, self.stiffness, self.damping,
                             self.nullspace_stiffness, self.nullspace_damping, self.nullspace_control == "position",
                             self.thresholds[1], self.gravity_compensation, out) == 0:
                self.last_tau, self.last_qdd, self.last_command = out[0], out[1], out[2]
                return out[0]
        return self._numpy_step(J, H, nonlinear, gravity, error, q, qd)

    def _numpy_step(self, J: Array, H: Array, nonlinear: Array, gravity: Array, error: Array, q: Array,
                    qd: Array) -> Array:
        """The step after the Pinocchio calls and the task error in NumPy: the compiled step's reference."""
        assert self.posture is not None  # step() has set it
        acceleration = self.stiffness * error - self.damping * (J @ qd)
        position_null = self.nullspace_control == "position"
        null_acceleration = (self.nullspace_stiffness * (self.posture - q) - self.nullspace_damping * qd
                             if position_null else None)
        null_force = None
        if not self.decoupling:
            force = acceleration
        else:
            inverse_mass = J @ np.linalg.solve(H, J.T)
            if self.partial:
                force = np.concatenate([task_space_forces(inverse_mass[:3, :3], acceleration[:3, None],
                                                          self.thresholds)[:, 0],
                                        task_space_forces(inverse_mass[3:, 3:], acceleration[3:, None],
                                                          self.thresholds)[:, 0]])
            else:
                columns = [acceleration] + ([J @ null_acceleration] if null_acceleration is not None else [])
                forces = task_space_forces(inverse_mass, np.stack(columns, axis=1), self.thresholds)
                force = forces[:, 0]
                null_force = forces[:, 1] if null_acceleration is not None else None
        command = J.T @ force
        if self.gravity_compensation:
            command = command + gravity
        if null_acceleration is not None:
            posture_torque = H @ null_acceleration
            if null_force is not None:
                command = command + posture_torque - J.T @ null_force
            else:
                command = command + posture_torque - J.T @ (np.linalg.pinv(J).T @ posture_torque)
        self.last_command = command
        tau = command if self.gravity_compensation else command + gravity
        self.last_qdd = forward_acceleration(H, tau - nonlinear)
        self.last_tau = tau
        return tau

"""Franka's Cartesian impedance example controllers, exactly as written: ``franka-ros``, ``franka-ros2``, ``libfranka``.

All three run, every 1 ms cycle, with ``e = x - x_d`` (Franka's sign: *current minus desired*):

    e_p   = p - p_d
    e_o   = -R vec(q^-1 q_d)   (q aligned with q_d first: q . q_d >= 0),  i.e. -sin(theta/2) a  (rad)
    tau_d = J^T (-K e - D J qd) + (I - J^T (J^T)^#) (k_ns (q_n - q) - 2 sqrt(k_ns) qd) + c(q, qd)

* ``J`` is ``zeroJacobian(kEndEffector)`` (base axes, rows ``[v; w]``); ``R`` the tip's rotation; ``a``,
  ``theta`` the axis and angle of ``R_d R^T`` (:func:`~selfmotion.controllers.orientation.quaternion_error`).
* ``K = diag(k_t I3, k_r I3)``, ``D = diag(2 sqrt(k_t) I3, 2 sqrt(k_r) I3)`` (damping ratio 1, unit inertia).
* ``(J^T)^#`` is ``pseudoInverse(J^T)`` of ``pseudo_inversion.h``: an SVD with each singular value
  ``s`` replaced by ``s / (s^2 + lambda^2)``, ``lambda = 0.2`` (always damped in these files), i.e.
  ``(J J^T + lambda^2 I)^-1 J``.
* ``c`` is libfranka's ``coriolis`` (``C(q, qd) qd``); gravity is **not** commanded: the robot adds
  ``g(q)`` itself. So ``command_torque()`` is ``tau_d`` (what the Franka is sent) and ``step()`` returns
  ``tau_d + g(q)``, the torque the joints feel (what a simulator must apply).
* ``xd``, ``xdd`` of a task trajectory are not used: the files have no feed-forward (``D J qd`` damps the
  whole tip velocity); the trajectory's pose is the equilibrium ``x_d``.

The presets differ in (each file at the commit in its :data:`SOURCES` entry):

* ``franka-ros`` (franka_ros, ``cartesian_impedance_example_controller.cpp``): ``k_t = 200`` N/m,
  ``k_r = 10`` N m/rad, ``k_ns = 0.5`` N m/rad (``compliance_param.cfg``). Two per-cycle options, off by
  default (they make ``step`` a function of the previous calls, which the speed law cannot probe):
  ``delta_tau_max`` (the file's ``saturateTorqueRate``: ``tau_d`` kept within ``delta_tau_max`` = 1.0 N m of
  ``tau_J_d``, the robot's last commanded ``tau_d``, taken here as this controller's last command, zero before
  the first call and after ``reset()``) and ``filter_params`` (the file's first-order filter, 0.005 per cycle, of
  ``K``, ``D``, ``k_ns`` toward their targets, ``p_d`` toward the target position and ``q_d`` by ``slerp``
  toward the target orientation, applied after each command; the file starts ``K = D = 0`` and ``k_ns = 20``).
* ``franka-ros2`` (franka_ros2, FR3 ``cartesian_impedance_example_controller.cpp``): ``k_t = 150``,
  ``k_r = 10``, ``k_ns = 20`` (its ``auto_declare`` defaults), the same damped pseudoinverse written out,
  no torque-rate saturation; option ``filter_params`` as above, but its gains start at their targets. The
  file's demo motion (``updateMotionTarget``, a 0.1 m arc) is a target trajectory: give it as ``task``.
* ``libfranka`` (``examples/cartesian_impedance_control.cpp``): ``k_t = 150``, ``k_r = 10``, **no null-space
  term at all** (``tau_d = J^T (-K e - D J qd) + c``): the self-motion is free but for joint friction.
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from scipy.linalg.lapack import dgesv as _dgesv

from ..errors import InvalidInputError
from ..robots.base import Arm
from .base import (Array, TaskReference, TaskTrajectory, checked_step, forward_acceleration, gain_vector, non_negative,
                   posture_vector)
from .franka_kernels import STATE_SIZE, franka_step
from .nullspace_law import NullspaceLaw
from .orientation import quaternion_error, slerp, target_position, target_rotation
from .sources import ControllerSource
from .terms import model_terms

#: The damping of Franka's ``pseudoInverse`` (``pseudo_inversion.h``; franka_ros2 writes it out).
FRANKA_LAMBDA = 0.2
#: ``saturateTorqueRate``'s ``delta_tau_max_`` (N m per cycle) and the filter's ``filter_params_`` (per cycle).
FRANKA_DELTA_TAU_MAX, FRANKA_FILTER = 1.0, 0.005

#: ``lambda^2 I`` of the damped pseudoinverse's ``(J J^T + lambda^2 I)^-1`` (built once, added every cycle).
_GRAM_DAMPING = FRANKA_LAMBDA ** 2 * np.eye(6)
_LAMBDA_SQUARED = FRANKA_LAMBDA ** 2


def _solve(matrix: Array, rhs: Array) -> Array:
    """``matrix^-1 rhs`` by LAPACK's ``dgesv`` (what ``numpy.linalg.solve`` calls, without its wrapper's cost);
    a singular matrix raises ``numpy.linalg.LinAlgError`` as NumPy's does."""
    _, _, solution, info = _dgesv(matrix, rhs)
    if info != 0:
        raise np.linalg.LinAlgError("Singular matrix")
    return np.asarray(solution, dtype=float)


_COMMON = dict(gravity_by="robot", control_rate=1000.0,
               orientation_error="quaternion vector part, -R vec(q^-1 q_d) = -sin(theta/2) a",
               compensates="c(q, qd) (libfranka coriolis); g(q) added by the robot")
#: Each Franka preset's source: repository, file, commit, rate, projector and compensations.
SOURCES = {
    "franka-ros": ControllerSource(
        repository="frankaemika/franka_ros",
        path="franka_example_controllers/src/cartesian_impedance_example_controller.cpp",
        commit="c11f000c2737acc22ed8dfeff40555b2644a4294",
        delegates_to=("franka_example_controllers/include/franka_example_controllers/pseudo_inversion.h",
                      "franka_example_controllers/cfg/compliance_param.cfg",
                      "franka_example_controllers/include/franka_example_controllers/"
                      "cartesian_impedance_example_controller.h"),
        projector="I - J^T (J^T)^#, damped SVD pseudoinverse, lambda = 0.2",
        posture_law="k_ns (q_n - q) - 2 sqrt(k_ns) qd, k_ns = 0.5", **_COMMON),  # type: ignore[arg-type]
    "franka-ros2": ControllerSource(
        repository="frankarobotics/franka_ros2",
        path="franka_example_controllers/src/fr3/cartesian_impedance_example_controller.cpp",
        commit="29cb85a677b8f08888a0eb6f553ba89666ef64f7",
        delegates_to=("franka_example_controllers/include/franka_example_controllers/fr3/"
                      "cartesian_impedance_example_controller.hpp",),
        projector="I - J^T (J^T)^#, damped SVD pseudoinverse, lambda = 0.2",
        posture_law="k_ns (q_n - q) - 2 sqrt(k_ns) qd, k_ns = 20", **_COMMON),  # type: ignore[arg-type]
    "libfranka": ControllerSource(
        repository="frankaemika/libfranka", path="examples/cartesian_impedance_control.cpp",
        commit="155ddac80565975b58f53eb2feeb85b07a6b9e13", delegates_to=(),
        projector="none (no null-space term)", posture_law="none", **_COMMON),  # type: ignore[arg-type]
}


class _FrankaImpedance:
    """The shared update of the three Franka presets (module docstring); a subclass fixes the variant."""

    name = ""
    source: ControllerSource
    #: The rate the Franka runs the update at, Hz.
    control_rate = 1000.0
    #: (k_t N/m, k_r N m/rad), k_ns N m/rad (None: no null-space term), k_ns before the filter starts.
    defaults: tuple[tuple[float, float], float | None, float | None] = ((0.0, 0.0), None, None)
    gains_start_at_zero = False  # franka_ros initialises K = D = 0 and lets the filter raise them

    def _setup(self, arm: Arm, task: TaskTrajectory | None, target: Any, stiffness: ArrayLike | None,
               nullspace_stiffness: float | None, posture: ArrayLike | None, delta_tau_max: float | None,
               filter_params: float | None) -> None:
        if arm.m != 6:
            raise InvalidInputError(f"{self.name} controls the tip pose (m = 6); {arm.name} has m = {arm.m}:"
                                    f" load it with a pose task")
        self.arm = arm
        self._step_lock = threading.Lock()
        self.reference = TaskReference(arm, task, target)
        gains, k_ns, k_ns_start = self.defaults
        self.stiffness = gain_vector(gains if stiffness is None else stiffness, 6, "stiffness", pose=True)
        self.nullspace_stiffness = (None if k_ns is None else non_negative(
            k_ns if nullspace_stiffness is None else nullspace_stiffness, "nullspace_stiffness"))
        given = posture_vector(posture, arm.n)  # the shared check: length and finiteness
        self._posture_given = None if given is None else given.copy()
        self.delta_tau_max = None if delta_tau_max is None else non_negative(delta_tau_max, "delta_tau_max")
        self.filter_params = None if filter_params is None else non_negative(filter_params, "filter_params")
        if self.filter_params is not None and self.filter_params > 1.0:
            raise InvalidInputError(f"filter_params is a fraction per cycle in [0, 1], got {filter_params!r}")
        self._k_ns_start = k_ns_start
        self._terms = model_terms(arm)
        self.last_qdd: Array = np.zeros(arm.n)
        self.last_tau: Array = np.zeros(arm.n)
        self.reset()

    def reset(self) -> None:
        """Forget the held target, posture, filter state and last command (the next ``step`` starts again)."""
        self.reference.reset()
        self.posture = self._posture_given
        self.last_command: Array = np.zeros(self.arm.n)  # tau_J_d of the torque-rate saturation
        target_damping = 2.0 * np.sqrt(self.stiffness)
        start_at_zero = self.filter_params is not None and self.gains_start_at_zero
        self._K = np.zeros(6) if start_at_zero else self.stiffness.copy()
        self._D = np.zeros(6) if start_at_zero else target_damping
        k_ns = self.nullspace_stiffness
        self._k_ns = (k_ns if self.filter_params is None or self._k_ns_start is None or k_ns is None
                      else self._k_ns_start)
        self._pose_d: tuple[Array, Array] | None = None  # (p_d, R_d), the filtered equilibrium

    def command_torque(self) -> Array:
        """The torque last sent to the robot's interface, ``tau_d`` (N m): without ``g``, which the Franka adds."""
        return self.last_command.copy()

    @property
    def nullspace_law(self) -> NullspaceLaw:
        """The posture spring (``k_ns``, ``2 sqrt(k_ns)``; the filtered value where ``filter_params`` is on),
        the damped projector and the compensations, as data."""
        n = self.arm.n
        if self._k_ns is None:
            return NullspaceLaw(posture_kind="none", stiffness=np.zeros(n), damping=np.zeros(n), posture=None,
                                projector="none", projector_damping=0.0, compensates_gravity=True,
                                compensates_coriolis=True)
        return NullspaceLaw(
            posture_kind="joint-spring", stiffness=np.full(n, self._k_ns),
            damping=np.full(n, 2.0 * np.sqrt(self._k_ns)),
            posture=None if self.posture is None else self.posture.copy(), projector="damped",
            projector_damping=FRANKA_LAMBDA, compensates_gravity=True, compensates_coriolis=True)

    #: False: every step takes the NumPy path (the reference the compiled step is tested against).
    compiled = True

    @checked_step
    def step(self, q: Array, qd: Array, t: float) -> Array:
        """Joint torque the arm feels (n,), N m, ``tau_d + g``; ``command_torque()`` is ``tau_d``; sets ``last_qdd``."""
        J, _, H, nonlinear = self._terms.update(q, qd)
        gravity = self._terms.gravity(q)
        pose = self._terms.tip_pose(q)  # the arm's task(q), from this update's placements
        rotation, position = pose[:3, :3], pose[:3, 3]
        goal = self._goal(q, t, position, rotation)
        if self._pose_d is None:  # starting(): the equilibrium is the tip where the controller starts
            self._pose_d = (position.copy(), rotation.copy()) if self.filter_params is not None else goal
        if self.filter_params is None:
            self._pose_d = goal
        if self._k_ns is not None and self.posture is None:
            self.posture = q.copy()
        if self.compiled and self._compiled_step(J, H, nonlinear, gravity, pose, q, qd, goal):
            return self.last_tau
        return self._numpy_step(J, H, nonlinear, gravity, position, rotation, q, qd, goal)

    def _compiled_step(self, J: Array, H: Array, nonlinear: Array, gravity: Array, pose: Array, q: Array,
                       qd: Array, goal: tuple[Array, Array]) -> bool:
        """:func:`~selfmotion.controllers.franka_kernels.franka_step`: the step after the Pinocchio calls in one
        compiled call; False (nothing changed) where it cannot factor a matrix (the NumPy path decides)."""
        n = q.shape[0]
        out = np.empty(3 * n + STATE_SIZE)  # fresh each cycle: the returned torque and the state are views of it
        p_d, R_d = self._pose_d  # type: ignore[misc]
        k_ns = -1.0 if self._k_ns is None else self._k_ns
        k_ns_target = -1.0 if self.nullspace_stiffness is None else self.nullspace_stiffness
        status = franka_step(J, H, nonlinear, gravity, pose, q, qd, q if self.posture is None else self.posture,
                             goal[0], goal[1], p_d, R_d, self._K, self._D, k_ns, self.last_command, self.stiffness,
                             k_ns_target, _LAMBDA_SQUARED,
                             -1.0 if self.delta_tau_max is None else self.delta_tau_max,
                             -1.0 if self.filter_params is None else self.filter_params, out)
        if status != 0:
            return False
        state = 3 * n
        self.last_command = out[2 * n:state]
        if self.filter_params is not None:
            self._K, self._D = out[state:state + 6], out[state + 6:state + 12]
            if self._k_ns is not None:
                self._k_ns = float(out[state + 12])
            self._pose_d = (out[state + 13:state + 16], out[state + 16:state + 25].reshape(3, 3))
        self.last_qdd = out[n:2 * n]
        self.last_tau = out[:n]
        return True

    def _numpy_step(self, J: Array, H: Array, nonlinear: Array, gravity: Array, position: Array, rotation: Array,
                    q: Array, qd: Array, goal: tuple[Array, Array]) -> Array:
        """The step after the Pinocchio calls in NumPy: the reference of the compiled one, and its fallback."""
        p_d, R_d = self._pose_d  # type: ignore[misc]
        error = np.concatenate([p_d - position, quaternion_error(R_d, rotation)])  # -e, Franka's e = x - x_d
        command = J.T @ (self._K * error - self._D * (J @ qd)) + (nonlinear - gravity)
        if self._k_ns is not None:
            posture = q if self.posture is None else self.posture  # step() has set it
            posture_torque = self._k_ns * (posture - q) - 2.0 * np.sqrt(self._k_ns) * qd
            gram = J @ J.T + _GRAM_DAMPING
            command = command + posture_torque - J.T @ _solve(gram, J @ posture_torque)
        if self.delta_tau_max is not None:
            last = self.last_command
            command = last + np.clip(command - last, -self.delta_tau_max, self.delta_tau_max)
        self.last_command = command
        if self.filter_params is not None:
            self._filter(goal)
        tau = command + gravity
        self.last_qdd = forward_acceleration(H, tau - nonlinear)
        self.last_tau = tau
        return tau

    def _goal(self, q: Array, t: float, position: Array, rotation: Array) -> tuple[Array, Array]:
        """The target pose ``(p, R)`` at ``t``: the reference's (a subclass may run the file's own motion)."""
        x, _, _ = self.reference(q, t)
        return target_position(x), target_rotation(x)

    def _filter(self, goal: tuple[Array, Array]) -> None:
        """The files' first-order filter, one cycle: gains and equilibrium a fraction ``f`` toward their targets."""
        f = float(self.filter_params)  # type: ignore[arg-type]
        self._K = f * self.stiffness + (1.0 - f) * self._K
        self._D = f * (2.0 * np.sqrt(self.stiffness)) + (1.0 - f) * self._D
        if self._k_ns is not None and self.nullspace_stiffness is not None:
            self._k_ns = f * self.nullspace_stiffness + (1.0 - f) * self._k_ns
        p_d, R_d = self._pose_d  # type: ignore[misc]
        self._pose_d = (f * goal[0] + (1.0 - f) * p_d, slerp(R_d, goal[1], f))


class FrankaRosController(_FrankaImpedance):
    """``franka-ros``: franka_ros's ``cartesian_impedance_example_controller.cpp`` (module docstring).

    Args:
        arm: a pose-task arm (m = 6), e.g. ``selfmotion.load("panda")``.
        task: ``t -> (x, xd, xdd)``, the equilibrium pose over time (``xd``, ``xdd`` unused, as in the file).
        target: a fixed equilibrium pose (4x4 or ``pinocchio.SE3``); default the tip at the first step.
        stiffness: ``(k_t, k_r)`` or 6 values; default (200 N/m, 10 N m/rad). ``D = 2 sqrt(K)`` always.
        nullspace_stiffness: ``k_ns``, N m/rad (default 0.5); its damping is ``2 sqrt(k_ns)`` always.
        posture: ``q_d_nullspace_`` (n,), rad; default the configuration at the first step.
        delta_tau_max: ``saturateTorqueRate``'s bound, N m per call (the file: 1.0); ``None``: off.
        filter_params: the gain/equilibrium filter per call (the file: 0.005); ``None``: off (gains at target).
    """

    name = "franka-ros"
    source = SOURCES["franka-ros"]
    defaults = ((200.0, 10.0), 0.5, 20.0)
    gains_start_at_zero = True
    #: The per-cycle options as the robot runs them (1 kHz): what a sampled engine should pass.
    sampled_options = {"delta_tau_max": FRANKA_DELTA_TAU_MAX, "filter_params": FRANKA_FILTER}

    def __init__(self, arm: Arm, *, task: TaskTrajectory | None = None, target: Any = None,
                 stiffness: ArrayLike | None = None, nullspace_stiffness: float | None = None,
                 posture: ArrayLike | None = None, delta_tau_max: float | None = None,
                 filter_params: float | None = None) -> None:
        self._setup(arm, task, target, stiffness, nullspace_stiffness, posture, delta_tau_max, filter_params)


class FrankaRos2Controller(_FrankaImpedance):
    """``franka-ros2``: franka_ros2's FR3 ``cartesian_impedance_example_controller.cpp`` (module docstring).

    Args: as :class:`FrankaRosController`, with defaults ``(150 N/m, 10 N m/rad)``, ``k_ns = 20`` N m/rad,
    no ``delta_tau_max`` (the file does not saturate the torque rate); ``filter_params`` (the file: 0.005)
    filters the equilibrium only, the gains start at their targets; and ``demo_motion``: the file's
    ``updateMotionTarget``, which overwrites the target every cycle with the pose at activation moved by
    ``(0.1 sin(phi), 0, 0.1 (cos(phi) - 1))`` m, ``phi = pi/4 (1 - cos(pi t / 5))`` (orientation kept), ``t``
    the controller's time (the file sums the periods from activation, so its clock leads by one period).
    Default False: the target is the reference's (hold the tip); ``demo_motion`` excludes ``task`` and ``target``.
    """

    name = "franka-ros2"
    source = SOURCES["franka-ros2"]
    defaults = ((150.0, 10.0), 20.0, None)
    sampled_options = {"filter_params": FRANKA_FILTER}

    def __init__(self, arm: Arm, *, task: TaskTrajectory | None = None, target: Any = None,
                 stiffness: ArrayLike | None = None, nullspace_stiffness: float | None = None,
                 posture: ArrayLike | None = None, filter_params: float | None = None,
                 demo_motion: bool = False) -> None:
        if demo_motion and (task is not None or target is not None):
            raise InvalidInputError("demo_motion is the file's own target motion: give no task or target with it")
        self.demo_motion = bool(demo_motion)
        self._demo_origin: tuple[Array, Array] | None = None
        self._setup(arm, task, target, stiffness, nullspace_stiffness, posture, None, filter_params)

    def reset(self) -> None:
        """Forget the held target, posture, filter state, last command and the demo motion's start pose."""
        super().reset()
        self._demo_origin = None

    def _goal(self, q: Array, t: float, position: Array, rotation: Array) -> tuple[Array, Array]:
        if not self.demo_motion:
            return super()._goal(q, t, position, rotation)
        if self._demo_origin is None:  # on_activate(): initial_position_ and the target orientation
            self._demo_origin = (position.copy(), rotation.copy())
        angle = np.pi / 4.0 * (1.0 - np.cos(np.pi / 5.0 * t))
        offset = np.array([0.1 * np.sin(angle), 0.0, 0.1 * (np.cos(angle) - 1.0)])
        return self._demo_origin[0] + offset, self._demo_origin[1]


class LibfrankaController(_FrankaImpedance):
    """``libfranka``: ``examples/cartesian_impedance_control.cpp``, no null-space term (module docstring).

    Args:
        arm: a pose-task arm (m = 6).
        task: the equilibrium pose over time, as :class:`FrankaRosController`.
        target: a fixed equilibrium pose; default the tip at the first step.
        stiffness: ``(k_t, k_r)`` or 6 values; default (150 N/m, 10 N m/rad).
        posture: accepted for a uniform interface (the speed law passes one) and recorded in nothing:
            this law has no posture term.
    """

    name = "libfranka"
    source = SOURCES["libfranka"]
    defaults = ((150.0, 10.0), None, None)
    sampled_options: dict[str, float] = {}

    def __init__(self, arm: Arm, *, task: TaskTrajectory | None = None, target: Any = None,
                 stiffness: ArrayLike | None = None, posture: ArrayLike | None = None) -> None:
        self._setup(arm, task, target, stiffness, None, None, None, None)


FRANKA_PRESETS: dict[str, type] = {cls.name: cls for cls in (FrankaRosController, FrankaRos2Controller,
                                                             LibfrankaController)}

"""The record of one simulated run: :class:`SimulationResult` and its :class:`TorqueLimitViolation` entries.

Both engines return it: :func:`selfmotion.simulation.run.simulate` (selfmotion's own
integration) and :mod:`selfmotion.engines.mujoco`. Importable from
:mod:`selfmotion.simulation` as well.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

import numpy as np

from ..typing import Array
from ..controllers import TORQUE_CONTROLLERS
from ..result_table import Table, series_columns
from ..robots.base import Arm

__all__ = ["SimulationResult", "TorqueLimitViolation", "DEFAULT_TASK_TOLERANCE", "task_error_parts"]

#: Largest task error of a run that still counts as "tip held" (or on its trajectory): (position m, orientation rad).
#: A run past either is flagged (:attr:`SimulationResult.task_warning`).
DEFAULT_TASK_TOLERANCE = (1e-3, 1e-2)


def task_error_parts(arm: Arm, errors: Array) -> tuple[Array, Array | None]:
    """Position (m) and orientation (rad) norms of the task-error rows ``errors`` (T, m).

    A pose task (``arm.task_kind == "pose"``) has rows ``[p* - p; log3(R* R^T)]``: the
    first three are metres, the last three radians. Every other task is a position (m).
    """
    errors = np.asarray(errors, dtype=float).reshape(-1, arm.m)
    if getattr(arm, "task_kind", None) == "pose":
        return np.linalg.norm(errors[:, :3], axis=1), np.linalg.norm(errors[:, 3:], axis=1)
    return np.linalg.norm(errors, axis=1), None


class TorqueLimitViolation(NamedTuple):
    """The first time ``|tau_joint|`` exceeded ``arm.limits.effort[joint]`` (s; joint index from 0)."""

    time: float
    joint: int


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """Time series of one simulated run, on a regular time grid.

    Attributes:
        scheme: name of the acceleration scheme.
        status: ``"completed"`` (reached ``duration``), ``"diverged"`` (a cap,
            a singularity or an integrator failure stopped it) or
            ``"interrupted"`` (Ctrl-C: the series computed until then).
        reason: ``None``, or a sentence saying why and when the run stopped.
        t: sample times (s), shape (T,): the regular grid; a run that stops
            early also keeps the integrator's own steps since the last grid
            time, and ends at its stop time.
        q: joint positions (T, n), rad.
        qd: joint velocities (T, n), rad/s.
        qdd: joint accelerations chosen by the scheme (T, n), rad/s^2.
        torque: ``tau = H qdd + c + g`` of that acceleration (T, n), N m.
        speed: joint-velocity norm ``|qd|`` (T,), rad/s.
        torque_norm: ``|tau|`` (T,), N m.
        task_error: ``|task_error(q, x(t))|`` (T,), the norm of the whole error
            vector: m for position tasks, metres and radians *combined* for pose
            tasks (kept for compatibility; read ``position_error`` and
            ``orientation_error`` instead).
        arc_length: ``sigma`` (T,), rad: for r = 1 the signed arc length along
            the oriented null vector, ``dsigma/dt = u(q) . qd``; otherwise the
            joint-space path length, ``dsigma/dt = |qd|``.
        torque_limit_violations: first exceedance of each joint's effort limit
            (reported, not clipped); empty without effort limits.
        steps: accepted integrator steps.
        evaluations: scheme evaluations by the integrator (MuJoCo engine: control updates).
        engine: ``"builtin"`` or ``"mujoco"``.
        position_error: the tip's position error ``|p* - p|`` (T,), m.
        orientation_error: the tip's orientation error ``|log3(R* R^T)|`` (T,),
            rad, for pose tasks; ``None`` for position tasks.
        feedback_gains: the task feedback ``(Kp, Kd)`` the paper's schemes ran
            with (each (m,), 1/s^2 and 1/s), ``None`` for pure feedforward or a
            torque controller (which has its own task gains).
        task_tolerance: ``(m, rad)``: the largest errors of a held tip; a run
            past either has a :attr:`task_warning`.
        engine_settings: the engine object the run used, with its options
            (:class:`~selfmotion.engines.choice.BuiltinEngine` or ``MujocoEngine``), as :func:`simulate` records it.
        controller: the controller object the run stepped (its options are its attributes), as
            :func:`simulate` records it; ``None`` for a result built by hand.
        nullspace_velocity_damping: the gain of the ``null-space-damping`` scheme the run had, 1/s.
        arm: the arm model the run simulated, as :func:`simulate` records it (``None`` for a result built
            by hand).
        q0, qd0: the start (n,), rad and rad/s, as given to :func:`simulate`.
        duration: the simulated time asked for, s (``final_time`` is where the run stopped).
        speed_cap, torque_cap: the divergence caps of the run, rad/s and N m.
        control_rate: the MuJoCo engine's control updates per second, Hz (``None`` for the built-in engine).
        controller_options: the keywords the controller was built with from ``scheme`` (beyond the scheme's
            feedback gains and damping, recorded above); ``None`` when ``simulate`` was given a controller object
            (its options are its attributes).
        task: the commanded task trajectory ``t -> (x, xd, xdd)`` given to :func:`simulate`, ``None`` for the
            tip held still at ``x(q0)``.
    """

    scheme: str
    status: str
    reason: str | None
    t: Array
    q: Array
    qd: Array
    qdd: Array
    torque: Array
    speed: Array
    torque_norm: Array
    task_error: Array
    position_error: Array
    orientation_error: Array | None
    arc_length: Array
    torque_limit_violations: tuple[TorqueLimitViolation, ...]
    steps: int
    evaluations: int
    engine: str = "builtin"
    feedback_gains: tuple[Array, Array] | None = None
    task_tolerance: tuple[float, float] = DEFAULT_TASK_TOLERANCE
    engine_settings: Any = field(default=None, repr=False, compare=False)
    controller: Any = field(default=None, repr=False, compare=False)
    nullspace_velocity_damping: float | None = None
    arm: Arm | None = field(default=None, repr=False, compare=False)
    q0: Array | None = field(default=None, repr=False, compare=False)
    qd0: Array | None = field(default=None, repr=False, compare=False)
    duration: float | None = None
    speed_cap: float | None = None
    torque_cap: float | None = None
    control_rate: float | None = None
    controller_options: Mapping[str, Any] | None = field(default=None, repr=False, compare=False)
    task: Any = field(default=None, repr=False, compare=False)

    @property
    def diverged(self) -> bool:
        """Whether the run stopped early (a cap passed, or the integrator failed)."""
        return self.status == "diverged"

    @property
    def final_time(self) -> float:
        """Time of the last sample, s."""
        return float(self.t[-1])

    @property
    def max_task_error(self) -> float:
        """Largest combined task error over the run (m; m and rad combined for poses: see ``task_error``)."""
        return float(np.max(self.task_error))

    @property
    def max_position_error(self) -> float:
        """Largest tip position error over the run, m."""
        return float(np.max(self.position_error))

    @property
    def max_orientation_error(self) -> float | None:
        """Largest tip orientation error over the run, rad (``None`` for position tasks)."""
        return None if self.orientation_error is None else float(np.max(self.orientation_error))

    @property
    def tip_held(self) -> bool:
        """Whether the tip stayed within ``task_tolerance`` of its command over the whole run."""
        return self.task_warning is None

    @property
    def task_warning(self) -> str | None:
        """A sentence if the task error passed ``task_tolerance`` (the tip drifted), else ``None``."""
        position, orientation = self.task_tolerance
        parts = []
        if not self.max_position_error <= position:
            parts.append(f"position error {self.max_position_error:.3g} m > {position:g} m")
        worst = self.max_orientation_error
        if worst is not None and not worst <= orientation:
            parts.append(f"orientation error {worst:.3g} rad > {orientation:g} rad")
        if not parts:
            return None

        remedy = ("a stiffer task spring (stiffness, --stiffness)" if self.scheme in TORQUE_CONTROLLERS
                  else "stiffer task feedback (feedback_gains, --feedback)")
        if self.engine == "mujoco":
            remedy += " or a higher control rate"
        return f"the tip drifted from its command: max {' and '.join(parts)}; try {remedy}"

    def table(self) -> Table:
        """The series as rows (the CSV of ``selfmotion simulate --csv``): ``t`` (s), ``q1..qn`` (rad),
        ``qd1..qdn`` (rad/s), ``tau1..taun`` (N m), ``speed`` (rad/s), ``torque_norm`` (N m), ``task_error``
        (m; m and rad combined for poses); pose tasks also ``position_error`` (m) and ``orientation_error`` (rad)."""
        parts: list[tuple[str, str, Any]] = [
            ("t", "s", self.t), ("q", "rad", self.q), ("qd", "rad/s", self.qd), ("tau", "N m", self.torque),
            ("speed", "rad/s", self.speed), ("torque_norm", "N m", self.torque_norm),
            ("task_error", "m" if self.orientation_error is None else "m and rad", self.task_error)]
        if self.orientation_error is not None:  # a pose task: task_error mixes m and rad, so also each alone
            parts += [("position_error", "m", self.position_error), ("orientation_error", "rad", self.orientation_error)]
        return series_columns(parts)

    def summary(self, arm: Arm | None = None) -> dict[str, Any]:
        """The JSON summary of the run (the per-run object of ``selfmotion simulate --json``).

        Units: ``t``, ``final.t`` s; ``speed``, ``max_speed``, ``final.speed`` rad/s; ``torque_norm``,
        ``max_torque_norm`` N m; ``*position_error`` m, ``*orientation_error`` rad, ``task_error`` m (m and rad
        combined for poses); ``feedback_gains`` kp 1/s^2, kd 1/s; ``final.q`` rad, ``final.qd`` rad/s;
        ``torque_limit_violations[].time`` s, ``.limit`` N m. ``arm`` (default the recorded one) names the
        joints of the torque-limit violations.
        """
        arm = self.arm if arm is None else arm
        effort = None if arm is None else arm.limits.effort
        violations = [  # violations exist only under effort limits
            {"time": time, "joint": joint, "name": arm.joint_names[joint], "limit": float(effort[joint])}
            if arm is not None and effort is not None else {"time": time, "joint": joint}
            for time, joint in self.torque_limit_violations]
        return {
            "scheme": self.scheme,
            "engine": self.engine,
            "status": self.status,
            "reason": self.reason,
            "t": self.t,
            "speed": self.speed,
            "torque_norm": self.torque_norm,
            "task_error": self.task_error,
            "max_task_error": self.max_task_error,
            "position_error": self.position_error,
            "orientation_error": self.orientation_error,
            "max_position_error": self.max_position_error,
            "max_orientation_error": self.max_orientation_error,
            "task_tolerance": {"position": self.task_tolerance[0], "orientation": self.task_tolerance[1]},
            "tip_held": self.tip_held,
            "warnings": [] if self.task_warning is None else [self.task_warning],
            "feedback_gains": None if self.feedback_gains is None else {
                "kp": self.feedback_gains[0], "kd": self.feedback_gains[1]},
            "max_speed": float(self.speed.max()),
            "max_torque_norm": float(self.torque_norm.max()),
            "final": {"t": self.final_time, "q": self.q[-1], "qd": self.qd[-1],
                      "speed": float(self.speed[-1]), "torque_norm": float(self.torque_norm[-1])},
            "torque_limit_violations": violations,
            "steps": self.steps,
            "evaluations": self.evaluations,
        }

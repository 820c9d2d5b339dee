"""The record of one simulated run: :class:`SimulationResult` and its :class:`TorqueLimitViolation` entries.

Both engines return it: :func:`selfmotion.simulation.simulate` (selfmotion's own
integration) and :mod:`selfmotion.engines.mujoco`. Importable from
:mod:`selfmotion.simulation` as well.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .typing import Array

__all__ = ["SimulationResult", "TorqueLimitViolation"]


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
        task_error: ``|task_error(q, x(t))|`` (T,), task units (m for positions):
            the tip's drift from its commanded value.
        arc_length: ``sigma`` (T,), rad: for r = 1 the signed arc length along
            the oriented null vector, ``dsigma/dt = u(q) . qd``; otherwise the
            joint-space path length, ``dsigma/dt = |qd|``.
        torque_limit_violations: first exceedance of each joint's effort limit
            (reported, not clipped); empty without effort limits.
        steps: accepted integrator steps.
        evaluations: scheme evaluations by the integrator (MuJoCo engine: control updates).
        engine: ``"builtin"`` or ``"mujoco"``.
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
    arc_length: Array
    torque_limit_violations: tuple[TorqueLimitViolation, ...]
    steps: int
    evaluations: int
    engine: str = "builtin"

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
        """Largest task error over the run (m; m and rad for poses)."""
        return float(np.max(self.task_error))

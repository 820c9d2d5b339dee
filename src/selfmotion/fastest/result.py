"""The result of a time-optimal self-motion: the profile, its limits, and the comparisons."""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .._deprecation import renamed_field
from ..errors import InfeasibleMotionError  # noqa: F401 - re-exported: the error of this result
from ..result_table import Table, fields_summary, series_columns
from .path import SelfMotionPath
from ..typing import Array


#: A limit counts as active at a sample where the ratio |value| / limit is at least 1 minus this.
ACTIVE_TOLERANCE = 1e-3


@dataclass(frozen=True)
class Baselines:
    """The travel of :class:`FastestSelfMotion` by slower plans, for comparison (docs/fastest.md).

    Attributes:
        constant_speed: the largest speed ``v`` that can be *held* along the whole path
            (``s_ddot = 0`` and every speed up to ``v`` meet the limits at every point):
            the smallest :class:`~selfmotion.pointwise.speed_limits.MaxSpeed` ``overall`` along the path
            (with the acceleration limit ``|kappa_j| v^2 <= qdd_max_j`` too), rad/s.
        cruise_duration: ``distance / constant_speed``, s: the travel at that constant speed if the
            arm could be at it from the first instant (it cannot from rest).
        constant_speed_duration: the duration of the best constant-speed motion with the same ramps:
            time-optimal acceleration from ``start_speed`` up to ``constant_speed`` under the same
            limits, cruising at ``constant_speed``, and time-optimal deceleration to ``end_speed``
            (the same toppra problem with the cap ``s_dot <= constant_speed``), s. ``None`` when a
            start or end speed is above ``constant_speed``.
        pseudoinverse_speed: the constant speed of the pseudoinverse self-motion (12) (it keeps
            ``|qd|`` constant) at the joint velocity limits alone: ``min over the path of
            min_j qd_max_j / |u_j|``, rad/s; ``None`` without velocity limits.
        pseudoinverse_duration: ``distance / pseudoinverse_speed``, s: a planner's time that ignores
            torque (and ramps); ``None`` without velocity limits.
        pseudoinverse_torque_ratio: ``max |v^2 t_j + g_j| / tau_max_j`` along the path at that speed:
            above 1 where the velocity-only plan asks for more torque than the arm has.
    """

    constant_speed: float
    cruise_duration: float
    constant_speed_duration: float | None
    pseudoinverse_speed: float | None
    pseudoinverse_duration: float | None
    pseudoinverse_torque_ratio: float | None

    # Old names (a total time is a ``duration``, docs/conventions.md).
    cruise_time = renamed_field("cruise_duration", "cruise_time")
    constant_speed_time = renamed_field("constant_speed_duration", "constant_speed_time")
    pseudoinverse_time = renamed_field("pseudoinverse_duration", "pseudoinverse_time")

    def summary(self) -> dict[str, Any]:
        """The JSON record (the same keys as in :meth:`FastestSelfMotion.summary`; the old ``*_time`` keys too)."""
        out = fields_summary(self)
        for old, new in _OLD_BASELINE_KEYS.items():
            out[old] = out[new]
        return out

    def table(self) -> Table:
        """One row: the speeds (rad/s), durations (s) and the torque ratio (1); NaN where a baseline is ``None``."""
        units = {"constant_speed": "rad/s", "cruise_duration": "s", "constant_speed_duration": "s",
                 "pseudoinverse_speed": "rad/s", "pseudoinverse_duration": "s", "pseudoinverse_torque_ratio": "1"}
        return series_columns([(name, unit, np.nan if getattr(self, name) is None else getattr(self, name))
                               for name, unit in units.items()], rows=1)


#: The JSON keys the baselines had before the ``*_duration`` names (kept beside them).
_OLD_BASELINE_KEYS = {"cruise_time": "cruise_duration", "constant_speed_time": "constant_speed_duration",
                      "pseudoinverse_time": "pseudoinverse_duration"}


@dataclass(frozen=True, eq=False)
class FastestSelfMotion:
    """The time-optimal travel along a self-motion curve (tip still) under joint limits.

    The profile is sampled at the ``N + 1`` grid points of the path; between two
    of them the path acceleration ``s_ddot`` is constant (toppra's discretization),
    so ``acceleration[i]`` is the one on ``[travelled[i], travelled[i+1]]`` (the last sample repeats
    the last interval's). At every sample ``qd = u speed`` and
    ``qdd = u acceleration + kappa speed^2``, and the torque is
    ``tau = a acceleration + t speed^2 + g`` (7), ``a = H u``, ``t = H kappa + c(q, u)`` (15).

    Attributes:
        arm_name: the arm's name.
        target: the task value held (the tip's position or pose).
        direction: "+" or "-": the travel along or against the oriented null vector ``u`` at the start.
        closed_curve: whether the curve is a closed loop.
        start_arc_length: the curve's arc-length coordinate of the start (its ``arc_length`` axis), rad
            (``start_arc``: its deprecated name).
        end_arc_length: the same for the end (modulo the curve's length when closed), rad (``end_arc``).
        distance: arc length travelled, rad (joint space).
        start_speed: path speed at the start, rad/s (``|qd|``).
        end_speed: path speed at the end, rad/s.
        torque_limit: ``tau_max`` (n,), N m, or ``None``.
        velocity_limit: ``qd_max`` (n,), rad/s, or ``None``.
        acceleration_limit: ``qdd_max`` (n,), rad/s^2, or ``None``.
        duration: the minimum travel time, s (``time``: its deprecated name).
        t: time at each sample (N+1,), s.
        travelled: arc length travelled from the start at each sample (N+1,), rad (``arc``: its deprecated name).
        speed: path speed ``s_dot = |qd|`` (N+1,), rad/s.
        acceleration: path acceleration ``s_ddot`` (N+1,), rad/s^2.
        q: configurations (N+1, n), rad.
        qd: joint velocities (N+1, n), rad/s.
        qdd: joint accelerations (N+1, n), rad/s^2.
        torque: joint torques (N+1, n), N m (gravity included).
        max_speed_curve: the maximum-velocity curve: the largest path speed at which some path
            acceleration meets every limit, at each sample (N+1,), rad/s; ``inf`` where it is
            beyond what toppra's feasible sets hold (100 x the reference speed of
            :mod:`~selfmotion.fastest.solve`).
        torque_active: where ``|tau_j| >= (1 - ACTIVE_TOLERANCE) tau_max_j`` (N+1, n), with the path
            acceleration before or after the sample; all False without torque limits.
        velocity_active: the same for ``|qd_j|`` against ``qd_max_j`` (N+1, n).
        acceleration_active: the same for ``|qdd_j|`` against ``qdd_max_j`` (N+1, n).
        max_torque_ratio: ``max |tau_j| / tau_max_j`` over the samples (both one-sided
            accelerations) and joints; ``None`` without torque limits.
        max_velocity_ratio: ``max |qd_j| / qd_max_j``; ``None`` without velocity limits.
        max_acceleration_ratio: ``max |qdd_j| / qdd_max_j``; ``None`` without acceleration limits.
        max_task_error: the path's largest task error, at the samples and midway between them (m).
        baselines: what slower plans take for the same travel (:class:`Baselines`; the old attribute names,
            ``constant_speed``, ``cruise_time``, ... read it; the ``*_time`` ones are deprecated).
        path: the geometric path ``q(s)`` (for :func:`execute_computed_torque`).
    """

    arm_name: str
    target: Any
    direction: str
    closed_curve: bool
    start_arc_length: float
    end_arc_length: float
    distance: float
    start_speed: float
    end_speed: float
    torque_limit: Array | None
    velocity_limit: Array | None
    acceleration_limit: Array | None
    duration: float
    t: Array
    travelled: Array
    speed: Array
    acceleration: Array
    q: Array
    qd: Array
    qdd: Array
    torque: Array
    max_speed_curve: Array
    torque_active: NDArray[np.bool_]
    velocity_active: NDArray[np.bool_]
    acceleration_active: NDArray[np.bool_]
    max_torque_ratio: float | None
    max_velocity_ratio: float | None
    max_acceleration_ratio: float | None
    max_task_error: float
    baselines: Baselines
    path: SelfMotionPath

    # Renamed fields (docs/conventions.md: a point of the curve is an ``arc_length``, a total time a ``duration``).
    start_arc = renamed_field("start_arc_length", "start_arc")
    end_arc = renamed_field("end_arc_length", "end_arc")
    time = renamed_field("duration", "time")
    arc = renamed_field("travelled", "arc")

    # The baselines under their old names (FastestSelfMotion had them as fields).
    constant_speed = property(lambda self: self.baselines.constant_speed, doc="``baselines.constant_speed``, rad/s.")
    cruise_duration = property(lambda self: self.baselines.cruise_duration, doc="``baselines.cruise_duration``, s.")
    constant_speed_duration = property(lambda self: self.baselines.constant_speed_duration,
                                       doc="``baselines.constant_speed_duration``, s.")
    pseudoinverse_speed = property(lambda self: self.baselines.pseudoinverse_speed,
                                   doc="``baselines.pseudoinverse_speed``, rad/s.")
    pseudoinverse_duration = property(lambda self: self.baselines.pseudoinverse_duration,
                                      doc="``baselines.pseudoinverse_duration``, s.")
    cruise_time = renamed_field("cruise_duration", "cruise_time")
    constant_speed_time = renamed_field("constant_speed_duration", "constant_speed_time")
    pseudoinverse_time = renamed_field("pseudoinverse_duration", "pseudoinverse_time")
    pseudoinverse_torque_ratio = property(lambda self: self.baselines.pseudoinverse_torque_ratio,
                                          doc="``baselines.pseudoinverse_torque_ratio``.")

    @property
    def samples(self) -> int:
        """Number of samples N + 1."""
        return int(self.t.size)

    def active_constraints(self) -> list[dict[str, Any]]:
        """Where each limit is active: ``{"limit", "joint" (from 1), "travelled": [[from, to], ...] (rad), "time": [[from, to], ...] (s)}``

        (``"arc"``: the old key of ``"travelled"``, kept beside it)."""
        out: list[dict[str, Any]] = []
        for name, active in (("torque", self.torque_active), ("velocity", self.velocity_active),
                             ("acceleration", self.acceleration_active)):
            for joint in range(active.shape[1]):
                runs = _runs(active[:, joint])
                if runs:
                    out.append({
                        "limit": name, "joint": joint + 1,
                        "travelled": [[float(self.travelled[i]), float(self.travelled[j])] for i, j in runs],
                        "arc": [[float(self.travelled[i]), float(self.travelled[j])] for i, j in runs],  # old key
                        "time": [[float(self.t[i]), float(self.t[j])] for i, j in runs],
                    })
        return out

    def summary(self, profile: bool = True) -> dict[str, Any]:
        """The JSON record (field names are part of the public interface)."""
        out: dict[str, Any] = {
            "arm": self.arm_name,
            "target": self.target,
            "direction": self.direction,
            "closed_curve": self.closed_curve,
            "start_arc": self.start_arc_length,  # the old keys, beside the new names
            "end_arc": self.end_arc_length,
            "start_arc_length": self.start_arc_length,
            "end_arc_length": self.end_arc_length,
            "distance": self.distance,
            "start": self.q[0],
            "end": self.q[-1],
            "start_speed": self.start_speed,
            "end_speed": self.end_speed,
            "torque_limit": self.torque_limit,
            "velocity_limit": self.velocity_limit,
            "acceleration_limit": self.acceleration_limit,
            "time": self.duration,
            "duration": self.duration,
            **self.baselines.summary(),  # flat, as the JSON always had them
            "baselines": self.baselines.summary(),
            "max_torque_ratio": self.max_torque_ratio,
            "max_velocity_ratio": self.max_velocity_ratio,
            "max_acceleration_ratio": self.max_acceleration_ratio,
            "max_task_error": self.max_task_error,
            "peak_speed": float(np.max(self.speed)),
            "samples": self.samples,
            "active_constraints": self.active_constraints(),
        }
        if profile:
            out["profile"] = {"t": self.t, "arc": self.travelled, "travelled": self.travelled, "speed": self.speed, "acceleration": self.acceleration,
                              "max_speed": self.max_speed_curve, "torque": self.torque}
        return out

    def table(self) -> Table:
        """Per-sample columns for CSV: ``t`` (s), ``arc`` (the distance travelled, rad), ``speed`` (rad/s),
        ``acceleration`` (rad/s^2), ``max_speed`` (the maximum-velocity curve, rad/s), ``q1..`` (rad), ``qd1..``
        (rad/s), ``qdd1..`` (rad/s^2), ``torque1..`` (N m): a :class:`~selfmotion.result_table.Table` (unpacks as
        ``header, values``; the CSV header keeps ``arc``)."""
        return series_columns([("t", "s", self.t), ("arc", "rad", self.travelled), ("speed", "rad/s", self.speed),
                               ("acceleration", "rad/s^2", self.acceleration),
                               ("max_speed", "rad/s", self.max_speed_curve), ("q", "rad", self.q),
                               ("qd", "rad/s", self.qd), ("qdd", "rad/s^2", self.qdd), ("torque", "N m", self.torque)])


def _runs(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """``(first, last)`` index of every run of True in ``mask``."""
    padded = np.concatenate([[False], mask, [False]]).astype(int)
    edges = np.diff(padded)
    starts, ends = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return list(zip(starts.tolist(), ends.tolist()))

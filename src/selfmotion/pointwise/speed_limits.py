"""The largest sustainable self-motion speed under the joint limits (the paper's kinetic limitation).

At a configuration with oriented null vector ``u``, sustaining torque ``t`` (per unit
speed squared, eqs. 15-17) and gravity torque ``g``, a constant self-motion speed ``s``
needs ``tau = s^2 t + g`` and ``qd = s u``. Torque limits ``|tau_i| <= tau_max_i`` (N m)
and velocity limits ``|qd_i| <= qd_max_i`` (rad/s) then bound ``|s|`` (docs/theory.md,
"Kinetic limitation"). Speeds in rad/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..result_table import Table, fields_summary, series_columns
from ..robots.base import JointLimits
from ..typing import Array


@dataclass(frozen=True)
class MaxSpeed:
    """Largest sustainable self-motion speed |s| (rad/s) under the arm's limits, at one configuration.

    ``None`` where the arm has no such limit.

    Attributes:
        torque: largest |s| with ``|s^2 t_i + g_i| <= tau_max_i`` for all i and
            for every smaller speed (gravity included); NaN where even holding
            still exceeds a limit (gravity alone is too much).
        torque_without_gravity: the same with ``g = 0``: ``min_i sqrt(tau_max_i / |t_i|)``.
        velocity: largest |s| with ``|s u_i| <= qd_max_i``: ``min_i qd_max_i / |u_i|``.
        overall: the smaller of ``torque`` and ``velocity`` (those present).
    """

    torque: float | None
    torque_without_gravity: float | None
    velocity: float | None
    overall: float | None

    def summary(self) -> dict[str, Any]:
        """The four speeds by name, rad/s (``None``: no such limit)."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row of the four speeds, rad/s (NaN: no such limit)."""
        return _speeds_table(self, 1)


@dataclass(frozen=True)
class MaxSpeedBatch:
    """The fields of :class:`MaxSpeed` for a batch: each an array (batch,), or ``None`` (no such limit)."""

    torque: Array | None
    torque_without_gravity: Array | None
    velocity: Array | None
    overall: Array | None

    def summary(self) -> dict[str, Any]:
        """The four speed arrays by name, rad/s (``None``: no such limit)."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row per configuration of the four speeds, rad/s (NaN: no such limit)."""
        present = next((value for value in (self.torque, self.torque_without_gravity, self.velocity, self.overall)
                        if value is not None), None)
        return _speeds_table(self, 0 if present is None else len(present))


def _speeds_table(speeds: MaxSpeed | MaxSpeedBatch, rows: int) -> Table:
    names = ("torque", "torque_without_gravity", "velocity", "overall")
    return series_columns([(name, "rad/s", np.full(rows, np.nan) if getattr(speeds, name) is None
                            else np.atleast_1d(np.asarray(getattr(speeds, name), dtype=float))) for name in names],
                          rows=rows)


def max_speed_batch(
    limits: JointLimits, null_vector: Array, sustaining_torque: Array, gravity_torque: Array
) -> MaxSpeedBatch:
    """:func:`max_speed` batched over the leading axes of ``null_vector`` (batch, n) and the torques."""
    velocity = squared_no_gravity = squared = holdable = None
    with np.errstate(divide="ignore", invalid="ignore"):
        if limits.velocity is not None:
            velocity = (limits.velocity / np.abs(null_vector)).min(axis=-1)
        if limits.effort is not None:
            t, g, tau_max = sustaining_torque, gravity_torque, limits.effort
            squared_no_gravity = (tau_max / np.abs(t)).min(axis=-1)
            # Joint i allows w = s^2 up to (sign(t_i) tau_max_i - g_i) / t_i (inf where t_i = 0); holding still
            # (w = 0) must be allowed too, else no speed is sustainable from rest.
            upper = (np.copysign(tau_max, t) - g) / t
            upper[t == 0] = np.inf
            squared = upper.min(axis=-1)
            holdable = (np.abs(g) <= tau_max).all(axis=-1)
    return speeds_from_bounds_batch(velocity, squared_no_gravity, squared, holdable)


def speeds_from_bounds_batch(velocity: Array | None, squared_no_gravity: Array | None, squared: Array | None,
                             holdable: NDArray[np.bool_] | np.bool_ | None) -> MaxSpeedBatch:
    """:func:`speeds_from_bounds` for a batch: each bound an array (batch,), or ``None`` (no such limit)."""
    torque = torque_no_gravity = None
    if squared_no_gravity is not None and squared is not None and holdable is not None:
        with np.errstate(invalid="ignore"):
            torque_no_gravity = np.sqrt(squared_no_gravity)
            torque = np.where(holdable, np.sqrt(np.where(holdable, squared, 0.0)), np.nan)
    overall: Array | None
    if torque is not None and velocity is not None:
        overall = np.minimum(torque, velocity)
    else:
        overall = torque if torque is not None else velocity
    return MaxSpeedBatch(torque=torque, torque_without_gravity=torque_no_gravity, velocity=velocity, overall=overall)


def max_speed(limits: JointLimits, u: Array, t: Array, g: Array) -> MaxSpeed:
    """Largest sustainable speeds at one configuration (docs/theory.md, "Kinetic limitation"), plain floats.

    ``u`` the oriented null vector, ``t`` the sustaining torque, ``g`` the gravity torque (n,).
    Plain Python floats (no NumPy call per joint): this is on the single-configuration hot path.
    """
    inf = math.inf
    velocity: float | None = None
    squared_no_gravity: float | None = None
    squared: float | None = None
    holdable = True
    if limits.velocity is not None:
        velocity = inf
        for v, x in zip(limits.velocity.tolist(), u.tolist()):
            if x:
                bound = v / (x if x > 0 else -x)
                if bound < velocity:
                    velocity = bound
    if limits.effort is not None:
        squared_no_gravity = squared = inf
        for tau, ti, gi in zip(limits.effort.tolist(), t.tolist(), g.tolist()):
            if ti:
                magnitude = ti if ti > 0 else -ti
                if tau / magnitude < squared_no_gravity:
                    squared_no_gravity = tau / magnitude
                bound = ((tau if ti > 0 else -tau) - gi) / ti
                if bound < squared:
                    squared = bound
            if gi > tau or -gi > tau:
                holdable = False
    return speeds_from_bounds(velocity, squared_no_gravity, squared, holdable)


def speeds_from_bounds(velocity: float | None, squared_no_gravity: float | None, squared: float | None,
                       holdable: bool) -> MaxSpeed:
    """:class:`MaxSpeed` from the bounds of :func:`max_speed` (also those of a compiled fast path).

    ``velocity``: ``min_i qd_max_i / |u_i|``; ``squared_no_gravity``: ``min_i tau_max_i / |t_i|``;
    ``squared``: ``min_i (sign(t_i) tau_max_i - g_i) / t_i``; ``holdable``: every ``|g_i| <= tau_max_i``
    (``None`` for the bounds of a limit the arm does not have; inf where no joint binds).
    """
    torque = torque_no_gravity = None
    if squared_no_gravity is not None and squared is not None:
        torque_no_gravity = math.sqrt(squared_no_gravity)
        torque = math.sqrt(squared) if holdable else math.nan
    overall: float | None
    if torque is not None and velocity is not None:
        overall = (torque if torque < velocity else velocity) if not math.isnan(torque) else math.nan
    else:
        overall = torque if torque is not None else velocity
    result = object.__new__(MaxSpeed)
    result.__dict__.update(torque=torque, torque_without_gravity=torque_no_gravity, velocity=velocity, overall=overall)
    return result

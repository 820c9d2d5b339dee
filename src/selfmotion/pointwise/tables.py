"""The table columns of the kinetics quantities, with their units (for :class:`Kinetics`, batches and curves).

Quantities "at 1 rad/s" are per unit speed squared: at speed ``s`` the torque is ``s^2 t + g`` (14),
so ``N m s^2/rad^2`` (written "N m at 1 rad/s"); the joint-space curvature is 1/rad. Vector quantities
give one column per joint, ``<name>_1 .. <name>_n`` (the CSV names of ``selfmotion trace --csv``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..result_table import Table, series_columns

#: The per-joint vector fields, in table order, and their units.
VECTOR_UNITS = {
    "null_vector": "1",  # a unit vector in joint space
    "curvature": "1/rad",
    "torque_inertial": "N m at 1 rad/s",
    "torque_coriolis": "N m at 1 rad/s",
    "torque_gravity": "N m",
    "sustaining_torque": "N m at 1 rad/s",
    "homogeneous_acceleration": "1/rad",
}
#: The scalar fields, in table order, and their units (``indicator`` is ``u^T H t``, eq 24).
SCALAR_UNITS = {
    "radius_of_curvature": "rad",
    "indicator": "kg m^2 N m at 1 rad/s",
    "speed_decay_rate": "1/rad",
    "gravity_coefficient": "rad/s^2",
    "singularity": "1",
}
#: The largest sustainable speeds (:class:`~selfmotion.pointwise.speed_limits.MaxSpeed`), rad/s.
MAX_SPEED_FIELDS = ("torque", "torque_without_gravity", "velocity", "overall")


def kinetics_parts(kinetics: Any) -> list[tuple[str, str, Any]]:
    """``(name, unit, values)`` of every vector then scalar kinetics field (rows: the leading axis)."""
    parts: list[tuple[str, str, Any]] = [(f"{name}_", unit, np.atleast_2d(getattr(kinetics, name)))
                                         for name, unit in VECTOR_UNITS.items()]
    parts += [(name, unit, np.atleast_1d(np.asarray(getattr(kinetics, name), dtype=float)))
              for name, unit in SCALAR_UNITS.items()]
    return parts


def direction_signs(slowed: Any) -> Any:
    """``slowed_direction`` as numbers: +1 ("+"), -1 ("-"), NaN ("" of a singular row)."""
    codes = {"+": 1.0, "-": -1.0}
    return np.array([codes.get(str(item), np.nan) for item in np.atleast_1d(slowed)])


def max_speed_parts(speeds: Any, rows: int) -> list[tuple[str, str, Any]]:
    """The max-speed columns ``max_speed_<limit>`` (rad/s), NaN where the arm has no such limit."""
    return [(f"max_speed_{name}", "rad/s", np.full(rows, np.nan) if getattr(speeds, name) is None
             else np.atleast_1d(np.asarray(getattr(speeds, name), dtype=float))) for name in MAX_SPEED_FIELDS]


def kinetics_table(kinetics: Any) -> Table:
    """One row per configuration: ``q1..qn`` (rad), the kinetics fields, the slowed direction (+1/-1) and the
    max speeds."""
    q = np.atleast_2d(kinetics.q)
    parts: list[tuple[str, str, Any]] = [("q", "rad", q), *kinetics_parts(kinetics),
                                         ("slowed_direction", "1", direction_signs(kinetics.slowed_direction))]
    return series_columns(parts + max_speed_parts(kinetics.max_speed, q.shape[0]))

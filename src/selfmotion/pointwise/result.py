"""The results of :func:`~selfmotion.pointwise.evaluate.kinetics`: :class:`Kinetics` at one configuration,
:class:`KineticsBatch` at a stack of them (the same fields with a leading batch axis), per unit speed squared.

The quantities, equations and signs are those of :mod:`selfmotion.pointwise.evaluate` (Section II, r = 1).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import Any, Callable, Literal

import numpy as np
from numpy.typing import NDArray

from ..result_table import Table
from .speed_limits import MaxSpeed, MaxSpeedBatch
from .tables import kinetics_table

Array = NDArray[np.float64]


def _as_dict(result: Kinetics | KineticsBatch) -> dict[str, Any]:
    """Plain dict with the JSON field names (arrays kept as arrays), ``max_speed`` a nested dict."""
    out = {f.name: getattr(result, f.name) for f in fields(result)}
    out["max_speed"] = {f.name: getattr(result.max_speed, f.name) for f in fields(result.max_speed)}
    return out


@dataclass(frozen=True)
class Kinetics:
    """Self-motion kinetics at one configuration, per unit speed squared (see module doc).

    Attributes:
        q: configuration (rad).
        null_vector: oriented unit null vector ``u``.
        curvature: ``kappa = -J+ Jdot(q, u) u`` (1/rad), eq (12)/(13).
        radius_of_curvature: ``rho = 1/|kappa|`` (rad; inf on a straight stretch).
        torque_inertial: ``H kappa`` (N m s^2/rad^2), eq (17).
        torque_coriolis: ``c(q, u)`` (N m s^2/rad^2), eq (16)/(17).
        torque_gravity: ``g(q)`` (N m), not scaled by speed.
        sustaining_torque: ``t = H kappa + c(q, u)``; torque at speed s is ``s^2 t + g``.
        indicator: ``u^T H t`` (eq 24); its sign decides stability.
        speed_decay_rate: ``k = u^T H t / |H u|^2`` (1/rad): ``d ln|s| / d sigma = -k``
            when travelling along ``+u`` under torque minimization (docs/conventions.md).
        gravity_coefficient: ``k_g = u^T H g / |H u|^2`` (rad/s^2): gravity adds
            ``-k_g u`` to the torque-minimizing acceleration (0 without gravity).
        homogeneous_acceleration: ``-k u`` (1/rad), the torque-minimizing
            homogeneous acceleration (18) at unit speed.
        slowed_direction: "+" (travel along u) or "-": the direction of travel that torque
            minimization slows down (``k >= 0`` gives "+"); the other one is unstable (20).
            ``""`` in the NaN result of a singular configuration (``on_singular="nan"``).
        singularity: singularity measure of J in [0, 1] (0 at a singularity).
        max_speed: largest sustainable speeds under the arm's limits.
    """

    q: Array
    null_vector: Array
    curvature: Array
    radius_of_curvature: float
    torque_inertial: Array
    torque_coriolis: Array
    torque_gravity: Array
    sustaining_torque: Array
    indicator: float
    speed_decay_rate: float
    gravity_coefficient: float
    homogeneous_acceleration: Array
    slowed_direction: Literal["+", "-"]
    singularity: float
    max_speed: MaxSpeed

    def torque_at(self, speed: float) -> Array:
        """Torque that sustains a self-motion of speed ``speed`` rad/s: ``s^2 t + g`` (14), N m."""
        return speed**2 * self.sustaining_torque + self.torque_gravity

    def to_dict(self) -> dict[str, Any]:
        """Plain dict with the JSON field names (arrays kept as arrays)."""
        return _as_dict(self)

    def summary(self) -> dict[str, Any]:
        """The fields by name (``to_dict``, units in the Attributes), for JSON."""
        return _as_dict(self)

    def table(self) -> Table:
        """One row per configuration (:func:`~selfmotion.pointwise.tables.kinetics_table`, with units)."""
        return kinetics_table(self)


@dataclass(frozen=True)
class KineticsBatch:
    """:class:`Kinetics` of a batch of configurations: the same fields, meanings and units,
    each with a leading batch axis (vectors (batch, n), scalars (batch,), ``slowed_direction``
    an array of "+"/"-" strings). ``batch.at(i)`` is the single result of configuration ``i``.

    ``singular`` (batch,) is True for a row whose Jacobian is singular (only returned with
    ``on_singular="nan"``): every field of that row is NaN (``slowed_direction`` ``""``),
    except ``q`` and ``singularity`` (its measure, at or below the tolerance). Left out
    when constructing a batch, it is all False.
    """

    q: Array
    null_vector: Array
    curvature: Array
    radius_of_curvature: Array
    torque_inertial: Array
    torque_coriolis: Array
    torque_gravity: Array
    sustaining_torque: Array
    indicator: Array
    speed_decay_rate: Array
    gravity_coefficient: Array
    homogeneous_acceleration: Array
    slowed_direction: NDArray[np.str_]
    singularity: Array
    max_speed: MaxSpeedBatch
    singular: NDArray[np.bool_] = None  # type: ignore[assignment]  # None: no row singular (set in __post_init__)

    def __post_init__(self) -> None:
        if self.singular is None:
            object.__setattr__(self, "singular", np.zeros(len(self.q), dtype=bool))

    def torque_at(self, speed: float) -> Array:
        """Torque that sustains a self-motion of speed ``speed`` rad/s: ``s^2 t + g`` (14), N m."""
        return speed**2 * self.sustaining_torque + self.torque_gravity

    def to_dict(self) -> dict[str, Any]:
        """Plain dict with the JSON field names (arrays kept as arrays)."""
        return _as_dict(self)

    def summary(self) -> dict[str, Any]:
        """The fields by name (``to_dict``, units in the Attributes), for JSON."""
        return _as_dict(self)

    def table(self) -> Table:
        """One row per configuration (:func:`~selfmotion.pointwise.tables.kinetics_table`, with units)."""
        return kinetics_table(self)

    def __len__(self) -> int:
        return int(self.q.shape[0])

    def at(self, index: int) -> Kinetics:
        """The single :class:`Kinetics` of configuration ``index`` (floats for the scalar fields)."""

        def one(value: Any) -> Any:
            if value is None:
                return None
            item = value[index]
            if isinstance(item, np.ndarray):
                return item.copy()
            return str(item) if isinstance(item, np.str_) else float(item)

        plain = {f.name: one(getattr(self, f.name)) for f in fields(Kinetics) if f.name != "max_speed"}
        speeds = MaxSpeed(**{f.name: one(getattr(self.max_speed, f.name)) for f in fields(MaxSpeed)})
        return Kinetics(**plain, max_speed=speeds)


def with_singular_rows(batch: KineticsBatch, singular: NDArray[np.bool_]) -> KineticsBatch:
    """``batch`` with the rows where ``singular`` is True set to NaN (``slowed_direction`` ``""``),
    ``q`` and ``singularity`` kept, and ``singular`` recorded; for a registered batch path."""
    if not singular.any():
        return replace(batch, singular=singular)

    def blank(value: Any) -> Any:
        if value is None:
            return None
        value = np.array(value, copy=True)
        value[singular] = "" if value.dtype.kind == "U" else np.nan
        return value

    keep = {"q", "singularity", "max_speed", "singular"}
    changed = {f.name: blank(getattr(batch, f.name)) for f in fields(batch) if f.name not in keep}
    speeds = MaxSpeedBatch(**{f.name: blank(getattr(batch.max_speed, f.name)) for f in fields(MaxSpeedBatch)})
    return replace(batch, **changed, max_speed=speeds, singular=singular)


def unchecked_kinetics(**values: Any) -> Kinetics:
    """A :class:`Kinetics` from every field by name, without the dataclass ``__init__`` (a fast path's
    result, whose fields are already of the documented types): about 0.5 us instead of 3-4 us."""
    result = object.__new__(Kinetics)
    result.__dict__.update(values)
    return result


def stack_kinetics(items: list[Kinetics], singular: NDArray[np.bool_] | None = None) -> KineticsBatch:
    """Stack per-configuration results into one :class:`KineticsBatch` (``singular``: which items are
    NaN stand-ins for singular configurations; default none)."""
    if not items:
        raise ValueError("nothing to stack")
    mask = np.zeros(len(items), dtype=bool) if singular is None else np.asarray(singular, dtype=bool)
    return _join(items, lambda values: np.stack([np.asarray(v) for v in values]), mask)


def concatenate_batches(blocks: list[KineticsBatch]) -> KineticsBatch:
    """Join batched results along the batch axis."""
    return _join(blocks, np.concatenate, np.concatenate([block.singular for block in blocks]))


def _join(
    results: list[Kinetics] | list[KineticsBatch], combine: Callable[[list[Any]], Any], singular: NDArray[np.bool_]
) -> KineticsBatch:
    """Combine every field (and every max-speed field) of ``results`` with ``combine``; ``None`` stays ``None``."""

    def join(values: list[Any]) -> Any:
        return None if values[0] is None else combine(values)

    plain = {f.name: join([getattr(k, f.name) for k in results]) for f in fields(Kinetics) if f.name != "max_speed"}
    speeds = MaxSpeedBatch(**{f.name: join([getattr(k.max_speed, f.name) for k in results])
                              for f in fields(MaxSpeedBatch)})
    return KineticsBatch(**plain, max_speed=speeds, singular=singular)

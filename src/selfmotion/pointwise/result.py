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


# The rows of the (rows, n) array of :func:`fast_kinetics` that hold a result's vector fields (the compiled
# kernel of the URDF path writes them there: :func:`selfmotion.pointwise.kinetic_kernels.one_configuration_terms`).
#: Row of the unit null vector ``u``.
NULL_VECTOR = 0
#: Row of the curvature ``kappa = -J+ Jdot(q, u) u`` (eq 12/13), 1/rad.
CURVATURE = 1
#: Row of the inertial part ``H kappa`` of the sustaining torque, N m at 1 rad/s.
TORQUE_INERTIAL = 2
#: Row of the sustaining torque ``t = H kappa + c(q, u)`` (eq 15-17), N m at 1 rad/s.
SUSTAINING_TORQUE = 3
#: Row of the Coriolis/centrifugal part ``c(q, u)``, N m at 1 rad/s.
TORQUE_CORIOLIS = 4
#: Row of the torque-minimizing homogeneous acceleration ``-k u``, 1/rad.
HOMOGENEOUS = 5
#: Row of the gravity torque ``g(q)``, N m.
TORQUE_GRAVITY = 6
_ROW_OF = {"curvature": CURVATURE, "torque_inertial": TORQUE_INERTIAL, "sustaining_torque": SUSTAINING_TORQUE,
           "torque_coriolis": TORQUE_CORIOLIS, "homogeneous_acceleration": HOMOGENEOUS,
           "torque_gravity": TORQUE_GRAVITY}


class _RowField:
    """The field of a :func:`fast_kinetics` result that is row ``row`` of its ``_rows``: the view is made on the
    first read and stored in the instance, whose dict Python reads first from then on (a non-data descriptor,
    set on :class:`Kinetics` after the dataclass is made: results made by ``Kinetics(...)`` store every field)."""

    def __init__(self, row: int) -> None:
        self.row = row

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    def __get__(self, result: Kinetics | None, owner: type | None = None) -> Any:
        if result is None:
            return self
        state = result.__dict__
        if "_rows" not in state:  # not a fast_kinetics result, nor a complete one
            raise AttributeError(f"'Kinetics' object has no attribute {self.name!r}")
        value = state[self.name] = state["_rows"][self.row]
        return value


class _SpeedsField:
    """``max_speed`` of a :func:`fast_kinetics` result: its :class:`MaxSpeed` made on first read from ``_speeds``."""

    def __get__(self, result: Kinetics | None, owner: type | None = None) -> Any:
        if result is None:
            return self
        state = result.__dict__
        if "_speeds" not in state:
            raise AttributeError("'Kinetics' object has no attribute 'max_speed'")
        value = state["max_speed"] = _speeds(*state["_speeds"])
        return value


for _name, _row in _ROW_OF.items():
    _field = _RowField(_row)
    _field.__set_name__(Kinetics, _name)
    setattr(Kinetics, _name, _field)
setattr(Kinetics, "max_speed", _SpeedsField())


def _speeds(torque: float | None, torque_without_gravity: float | None, velocity: float | None,
            overall: float | None) -> MaxSpeed:
    result = object.__new__(MaxSpeed)
    result.__dict__.update(torque=torque, torque_without_gravity=torque_without_gravity, velocity=velocity,
                           overall=overall)
    return result


def fast_kinetics(q: Array, rows: Array, radius_of_curvature: float, indicator: float, speed_decay_rate: float,
                  gravity_coefficient: float, singularity: float,
                  speeds: tuple[float | None, float | None, float | None, float | None]) -> Kinetics:
    """A :class:`Kinetics` whose vector fields are the rows of ``rows`` (:data:`NULL_VECTOR` ...
    :data:`TORQUE_GRAVITY`, every value already computed) and whose ``max_speed`` is ``speeds``
    (``torque``, ``torque_without_gravity``, ``velocity``, ``overall``): for a compiled fast path.

    The view of a row (and the :class:`MaxSpeed`) is made on the first read of its field, then kept in
    the instance (:class:`_RowField`, :class:`_SpeedsField`): about 0.15 us per field that a caller never
    reads, of a result that costs a few microseconds in all. Nothing is computed then, so the result is a value as any
    other: equal, printed, copied, pickled and converted (:meth:`~Kinetics.to_dict`) the same, its
    fields the same objects on every read. ``rows`` belongs to the result (no other result or arm
    writes it); ``vars(result)`` shows ``_rows`` and the fields read so far.
    """
    result = object.__new__(Kinetics)
    object.__setattr__(result, "__dict__", {  # a dict display: faster than keyword arguments to update
        "q": q, "null_vector": rows[NULL_VECTOR], "radius_of_curvature": radius_of_curvature, "indicator": indicator,
        "speed_decay_rate": speed_decay_rate, "gravity_coefficient": gravity_coefficient,
        "slowed_direction": "+" if speed_decay_rate >= 0 else "-", "singularity": singularity, "_rows": rows,
        "_speeds": speeds})
    return result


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

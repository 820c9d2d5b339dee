"""Kinetics of a pure self-motion at one configuration (Section II, r = 1).

The tip is held still (``xd = xdd = 0``) while the arm self-moves with
``qd = s u``: ``u`` the oriented unit null vector (THEORY.md, "Orientation
convention"), ``s`` the signed speed in rad/s. Everything here is *per unit
speed squared* unless said otherwise, because every velocity-dependent term
scales with ``s^2``:

* curvature vector (12)/(13): ``kappa = -J+ Jdot(q, u) u`` (rad^-1), the joint
  acceleration that keeps the tip still at unit speed; ``rho = 1 / |kappa|``
  is the radius of curvature of the self-motion curve in joint space (rad);
* sustaining torque (15)-(17): ``t = H kappa + c(q, u)`` (N m per (rad/s)^2),
  its inertial part ``H kappa`` and Coriolis/centrifugal part ``c(q, u)``;
  with gravity the torque at speed ``s`` is ``s^2 t + g`` (14);
* stability indicator (24): ``u^T H t``; torque minimization adds the
  homogeneous acceleration (18) ``-k s^2 u`` with
  ``k = u^T H t / |H u|^2`` (1/rad), so the speed obeys ``ds/dt = -k s^2``:
  travel along ``+u`` slows down where ``k > 0`` and speeds up (unstable,
  (19)/(20)) where ``k < 0``. ``t``, ``k`` and ``-k u`` do not depend on the
  sign of ``s`` (nor on the orientation of ``u``: flipping ``u`` flips ``k``).

Batched: a ``q`` of shape ``(batch, n)`` gives a :class:`KineticsBatch`, every
field with a leading batch axis. An arm type with a registered fast path
(:mod:`selfmotion.pointwise.fast_paths`: a :class:`~selfmotion.robots.PlanarArm` through
:mod:`selfmotion.pointwise.planar`, a :class:`~selfmotion.robots.urdf.UrdfArm` through
:mod:`selfmotion.pointwise.urdf`) computes a batch, or one configuration, that way.
Every other case takes the general path, built from the arm's J, Jdot, H, c and g,
which is the check.

Singular rows of a batch (singularity measure at or below
:data:`~selfmotion.linalg.SINGULARITY_TOLERANCE`) raise one
:class:`~selfmotion.errors.SingularConfigurationError` naming the global row index
and its ``q`` (``on_singular="raise"``, the default), or come back as NaN rows flagged
in ``KineticsBatch.singular`` (``on_singular="nan"``), the other rows unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from typing import Any, Callable, Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError, SingularConfigurationError, require_redundancy, singular_configuration_error
from ..joint_space import warn_outside_limits
from ..linalg import (
    SINGULARITY_TOLERANCE,
    minimum_norm_solve,
    numerical_rank,
    oriented_null_vector_and_measure,
    singularity_measure,
)
from ..robots.base import Arm
from .speed_limits import MaxSpeed, MaxSpeedBatch, max_speed  # noqa: F401 (MaxSpeed, MaxSpeedBatch: re-exported)
from ..validation import as_arm, as_configuration
from .fast_paths import BLOCK, fast_path  # noqa: F401 - BLOCK: documented with kinetics_batch

Array = NDArray[np.float64]
_FLOAT = np.dtype(np.float64)


#: Whether :func:`kinetics` warns (:class:`~selfmotion.errors.JointLimitWarning`) for ``q`` outside the limits.
JointLimitCheck = Literal["warn", "ignore"]

#: What a batch does with a singular row: raise one error naming it, or return it as NaN (``singular`` True).
OnSingular = Literal["raise", "nan"]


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


def kinetics(
    arm: Arm, q: ArrayLike, *, on_singular: OnSingular = "raise", joint_limits: JointLimitCheck = "warn"
) -> Kinetics | KineticsBatch:
    """Self-motion kinetics of ``arm`` at ``q`` (r = 1): a :class:`Kinetics` for ``q`` of shape (n,),
    a :class:`KineticsBatch` (as :func:`kinetics_batch`) for ``q`` of shape (batch, n).

    ``on_singular="nan"`` returns a singular configuration as NaN values (a batch flags it
    in ``singular``) instead of raising. ``joint_limits="ignore"`` skips the limit check
    (for configurations selfmotion generated itself, e.g. along a traced loop, which
    records ``within_limits`` instead).

    Warns:
        JointLimitWarning: ``q`` (a row of it) is outside the arm's position limits.

    Raises:
        RedundancyError: the task does not leave exactly one degree of redundancy.
        SingularConfigurationError: ``J(q)`` has lost rank (no unique self-motion); a batch
            names the first such row (its index in ``q`` and its configuration).
        InvalidInputError: wrong length or non-finite ``q``, or an unknown ``on_singular``.
    """
    if isinstance(arm, (str, bytes)) or not hasattr(arm, "jacobian"):
        as_arm(arm, "kinetics()")  # e.g. a catalog name: say to pass sm.load(name)
    n = arm.n
    if n - arm.m != 1:
        require_redundancy(arm, 1, "kinetics()", hint=_redundancy_hint(arm))
    if not (q.__class__ is np.ndarray and q.dtype == _FLOAT and q.shape == (n,) and math.isfinite(q.dot(q))):
        q = as_configuration(q, n, "q", batch=True)
        if q.ndim == 2:
            return kinetics_batch(arm, q, on_singular=on_singular, joint_limits=joint_limits)
    assert isinstance(q, np.ndarray)
    fast = fast_path(arm).one
    if on_singular == "raise" and joint_limits == "warn":
        if fast is not None:
            return fast(arm, q, True)  # the fast path checks the limits in its own compiled work
        warn_outside_limits(arm, q, "kinetics()")
        return _kinetics_one(arm, q)
    _check_on_singular(on_singular, joint_limits)
    if joint_limits == "warn":
        warn_outside_limits(arm, q, "kinetics()")
    try:
        return fast(arm, q, False) if fast is not None else _kinetics_one(arm, q)
    except SingularConfigurationError:
        if on_singular == "raise":
            raise
        return _singular_kinetics(arm, q)


def kinetics_batch(
    arm: Arm, q: ArrayLike, *, on_singular: OnSingular = "raise", joint_limits: JointLimitCheck = "warn"
) -> KineticsBatch:
    """:class:`KineticsBatch` of ``arm`` at every row of ``q`` (batch, n); raises as :func:`kinetics`.

    An arm type with a registered batch path (:func:`~selfmotion.pointwise.fast_paths.register_fast_path`,
    e.g. :class:`~selfmotion.robots.PlanarArm` or :class:`~selfmotion.robots.urdf.UrdfArm`) is evaluated
    that way, in blocks of :data:`~selfmotion.pointwise.fast_paths.BLOCK` rows (or the registered block; ``None``: one call, for a compiled
    closed form that makes no temporaries); any other arm is evaluated row by row. A singular row raises one
    :class:`~selfmotion.errors.SingularConfigurationError` with its index in ``q`` and its
    configuration (``on_singular="raise"``) or comes back as a NaN row flagged in
    ``KineticsBatch.singular`` (``on_singular="nan"``).
    """
    _check_on_singular(on_singular, joint_limits)
    as_arm(arm, "kinetics_batch()")
    require_redundancy(arm, 1, "kinetics()", hint=_redundancy_hint(arm))
    q = as_configuration(q, arm.n, "q", batch=True)
    if q.ndim != 2:
        q = q[None, :]
    if joint_limits == "warn":
        warn_outside_limits(arm, q, "kinetics()")
    path = fast_path(arm)
    closed_form, block = path.batch, path.block
    if closed_form is None:
        result = _row_by_row(arm, q)
    elif block is not None and len(q) > block:
        # Blocks that stay in cache: one pass over 1e6 configurations is ~3x slower per configuration.
        result = _concatenate([closed_form(arm, q[i:i + block]) for i in range(0, len(q), block)])
    else:
        result = closed_form(arm, q)
    if on_singular == "raise" and result.singular.any():
        raise _batch_singular_error(arm, result)
    return result


def _redundancy_hint(arm: Arm) -> str:
    """What to do instead: the direction analysis for r > 1; more joints (or a smaller task) for r < 1."""
    if arm.n - arm.m > 1:
        return "use selfmotion.directional_kinetics / most_unstable_direction for r > 1"
    return "the arm has no self-motion for this task; use an arm with more joints than task dimensions"


def _check_on_singular(on_singular: str, joint_limits: str = "warn") -> None:
    if on_singular not in ("raise", "nan"):
        raise InvalidInputError(f"on_singular must be 'raise' or 'nan', got {on_singular!r}")
    if joint_limits not in ("warn", "ignore"):
        raise InvalidInputError(f"joint_limits must be 'warn' or 'ignore', got {joint_limits!r}")


def _batch_singular_error(arm: Arm, result: KineticsBatch) -> SingularConfigurationError:
    """The error for the first singular row of ``result``, by its index in the whole batch."""
    rows = np.flatnonzero(result.singular)
    index = int(rows[0])
    q = result.q[index]
    rank = numerical_rank(np.linalg.svd(arm.jacobian(q), compute_uv=False), SINGULARITY_TOLERANCE)
    others = f"{len(rows)} of {len(result)} rows are singular" if len(rows) > 1 else f"1 of {len(result)} rows"
    return singular_configuration_error(
        arm.name, q.tolist(), float(result.singularity[index]), SINGULARITY_TOLERANCE, rank=rank,
        task_dimension=arm.m, batch_index=index,
        remedy=f"move the arm away from the singular configuration, or pass on_singular='nan' to get the"
               f" other rows back as they are, the singular ones as NaN ({others})",
    )


def _row_by_row(arm: Arm, q: Array) -> KineticsBatch:
    """The general path over the rows of ``q``; singular rows become NaN rows flagged ``singular``."""
    items: list[Kinetics] = []
    singular = np.zeros(len(q), dtype=bool)
    for index, row in enumerate(q):
        try:
            items.append(_kinetics_one(arm, row))
        except SingularConfigurationError:
            items.append(_singular_kinetics(arm, row))
            singular[index] = True
    return stack_kinetics(items, singular)


def _singular_kinetics(arm: Arm, q: Array) -> Kinetics:
    """A :class:`Kinetics` of NaN at a singular ``q``: only ``q`` and the singularity measure are real."""
    nan_vector = np.full(arm.n, np.nan)
    limits = arm.limits
    speeds = MaxSpeed(
        torque=None if limits.effort is None else math.nan,
        torque_without_gravity=None if limits.effort is None else math.nan,
        velocity=None if limits.velocity is None else math.nan,
        overall=None if limits.effort is None and limits.velocity is None else math.nan,
    )
    return Kinetics(
        q=q, null_vector=nan_vector, curvature=nan_vector.copy(), radius_of_curvature=math.nan,
        torque_inertial=nan_vector.copy(), torque_coriolis=nan_vector.copy(), torque_gravity=nan_vector.copy(),
        sustaining_torque=nan_vector.copy(), indicator=math.nan, speed_decay_rate=math.nan,
        gravity_coefficient=math.nan, homogeneous_acceleration=nan_vector.copy(),
        slowed_direction="",  # type: ignore[arg-type]
        singularity=float(singularity_measure(arm.jacobian(q))), max_speed=speeds,
    )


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


def _kinetics_one(arm: Arm, q: Array) -> Kinetics:
    """The general path, one validated configuration: only the arm's own J, Jdot, H, c, g."""
    J = arm.jacobian(q)
    u, measure = oriented_null_vector_and_measure(J, SINGULARITY_TOLERANCE, arm_name=arm.name, q=q)
    H = arm.inertia(q)
    # kappa = -J+ (Jdot u) u with J+ = J^T (J J^T)^-1 (J has full row rank here).
    kappa = -minimum_norm_solve(J, arm.bias_acceleration(q, u))
    torque_inertial = H @ kappa
    torque_coriolis = arm.coriolis(q, u)
    torque_gravity = arm.gravity(q)
    sustaining = torque_inertial + torque_coriolis
    Hu = H @ u
    Hu_squared = float(Hu @ Hu)
    indicator = float(Hu @ sustaining)  # u^T H t, H symmetric
    decay = indicator / Hu_squared
    curvature_norm = float(np.sqrt(kappa @ kappa))
    return Kinetics(
        q=q,
        null_vector=u,
        curvature=kappa,
        radius_of_curvature=1.0 / curvature_norm if curvature_norm > 0 else np.inf,
        torque_inertial=torque_inertial,
        torque_coriolis=torque_coriolis,
        torque_gravity=torque_gravity,
        sustaining_torque=sustaining,
        indicator=indicator,
        speed_decay_rate=decay,
        gravity_coefficient=float(Hu @ torque_gravity) / Hu_squared,
        homogeneous_acceleration=-decay * u,
        slowed_direction="+" if decay >= 0 else "-",
        singularity=float(measure),
        max_speed=max_speed(arm.limits, u, sustaining, torque_gravity),
    )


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


def _concatenate(blocks: list[KineticsBatch]) -> KineticsBatch:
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

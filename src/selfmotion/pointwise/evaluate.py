"""Kinetics of a pure self-motion at one configuration (Section II, r = 1).

The tip is held still (``xd = xdd = 0``) while the arm self-moves with
``qd = s u``: ``u`` the oriented unit null vector (docs/conventions.md,
"Orientation of the null vector"), ``s`` the signed speed in rad/s. Everything here is *per unit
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
:data:`~selfmotion.kinematics.linalg.SINGULARITY_TOLERANCE`) raise one
:class:`~selfmotion.errors.SingularConfigurationError` naming the global row index
and its ``q`` (``on_singular="raise"``, the default), or come back as NaN rows flagged
in ``KineticsBatch.singular`` (``on_singular="nan"``), the other rows unchanged.
"""

from __future__ import annotations

import math
import warnings
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError, SingularConfigurationError, require_redundancy, singular_configuration_error
from ..kinematics.joint_coordinates import warn_outside_limits
from ..kinematics.linalg import (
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
from .result import (Kinetics, KineticsBatch, concatenate_batches, stack_kinetics,  # noqa: F401 - re-exported
                     unchecked_kinetics, with_singular_rows)

Array = NDArray[np.float64]
_FLOAT = np.dtype(np.float64)


#: Whether :func:`kinetics` warns (:class:`~selfmotion.errors.JointLimitWarning`) for ``q`` outside the limits.
JointLimitCheck = Literal["warn", "ignore"]

#: What a batch does with a singular row: raise one error naming it, or return it as NaN (``singular`` True).
OnSingular = Literal["raise", "nan"]


def kinetics(
    arm: Arm, q: ArrayLike, *, on_singular: OnSingular = "raise", joint_limits: JointLimitCheck = "warn"
) -> Kinetics:
    """Self-motion kinetics of ``arm`` at one configuration ``q`` (n,) (r = 1): a :class:`Kinetics`.

    A stack of configurations (batch, n) is :func:`kinetics_batch`'s (a :class:`KineticsBatch`); given
    one here, it is still evaluated that way, with a ``DeprecationWarning``.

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
    fast = fast_path(arm).one
    # The hot path: a float64 array goes to a registered fast path as it is; it checks its shape and the arm's
    # redundancy (or returns None: then checked below, as for any arm), refuses a non-finite or too large
    # entry (as as_configuration) and checks the limits in its compiled work.
    if (fast is not None and q.__class__ is np.ndarray and q.dtype is _FLOAT and on_singular == "raise"
            and joint_limits == "warn"):
        result = fast(arm, q, True)
        if result is not None:
            return result
    if isinstance(arm, (str, bytes)) or not hasattr(arm, "jacobian"):
        as_arm(arm, "kinetics()")  # e.g. a catalog name: say to pass sm.load(name)
    n = arm.n
    if n - arm.m != 1:
        require_redundancy(arm, 1, "kinetics()", hint=_redundancy_hint(arm))
    q = as_configuration(q, n, "q", batch=True)
    if q.ndim == 2:
        warnings.warn("kinetics() of a stack of configurations (batch, n) is kinetics_batch(); kinetics() takes"
                      " one configuration", DeprecationWarning, stacklevel=2)
        return kinetics_batch(arm, q, on_singular=on_singular,  # type: ignore[return-value]
                              joint_limits=joint_limits)
    if on_singular == "raise" and joint_limits == "warn":
        if fast is not None:
            return fast(arm, q, True)  # a checked q: never None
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
        result = concatenate_batches([closed_form(arm, q[i:i + block]) for i in range(0, len(q), block)])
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



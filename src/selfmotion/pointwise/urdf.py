"""Self-motion kinetics of a URDF arm: Pinocchio terms per configuration, compiled arithmetic in between.

The quantities and equations are those of :mod:`selfmotion.kinetics` (Section II,
r = 1); this module only computes them faster than its general path, which is
the check. Per configuration:

1. ``computeFrameJacobian(q)``: the tip's ``J`` (``LOCAL_WORLD_ALIGNED``, rows ``[v; w]``);
2. one compiled call (:func:`selfmotion.kinematics.linalg_kernels.factor_jacobian`): the
   oriented unit null vector ``u``, the singularity measure ``s_min / s_max`` and the QR
   factors of ``J^T`` (for ``J+``);
3. ``computeAllTerms(q, u)``: ``H`` (CRBA), the nonlinear effects ``c(q, u) + g(q)``, the
   generalized gravity ``g(q)`` (``computeGeneralizedGravity`` where a Pinocchio build does
   not fill ``data.g`` there), and the joint velocities and accelerations at ``qd = u``,
   ``qdd = 0``, from which the tip's classical acceleration is ``Jdot(q, u) u`` (5);
4. one compiled call (:func:`~selfmotion.pointwise.kinetic_kernels.kinetic_terms`): ``c(q, u)``
   (8), ``kappa = -J+ Jdot u`` (12)/(13), the torques (15)-(17), the dot products of the
   indicator (24) and of ``k``, the max-speed bounds and the position-limit check.

:func:`batch_kinetics` does the same with two Pinocchio loops (1; 3) and each compiled
call once over the whole batch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..errors import singular_configuration_error
from ..kinematics.joint_coordinates import warn_outside_limits
from .evaluate import Kinetics, KineticsBatch, with_singular_rows
from ..kinematics.linalg import SINGULARITY_TOLERANCE, numerical_rank
from .fast_paths import register_fast_path
from .speed_limits import speeds_from_bounds_batch
from ..robots.base import Array, JointLimits
from ..robots.urdf import UrdfArm
from ..kinematics.linalg_kernels import factor_jacobians
from ..validation import as_configuration
from .kinetic_kernels import (REFUSED_Q, factor_configuration, kinetic_terms_batch, one_configuration_terms,
                              values_rows)
from .result import NULL_VECTOR, fast_kinetics

_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def limit_rows(arm: UrdfArm) -> Array:
    """The arm's effort (N m), velocity (rad/s), lower and upper position limits as one (4, n) array for
    the kernels, a NaN row for a limit the arm does not have (cached on the arm for its current
    :class:`JointLimits`)."""
    limits: JointLimits = arm.limits
    cached, rows = arm._kernel_limits
    if cached is limits:
        return rows
    rows = np.full((4, arm.n), np.nan)
    for row, values in enumerate((limits.effort, limits.velocity, limits.lower, limits.upper)):
        if values is not None:
            rows[row] = values
    arm._kernel_limits = (limits, rows)
    return rows


def _measure_by_lapack(J: Array) -> float:
    """``s_min / s_max`` of ``J`` by LAPACK's SVD: where the kernel's Jacobi rotations did not converge."""
    values = np.linalg.svd(J, compute_uv=False)
    return float(values[-1] / values[0]) if values[0] > 0 else 0.0


@dataclass(frozen=True)
class _Workspace:
    """What :func:`one_kinetics` reads on every call, looked up once per ``pin.Data`` and limits.

    ``inertia``, ``nonlinear``, ``gravity`` are NumPy views of the Pinocchio data's ``M``, ``nle`` and
    ``g``: they map its Eigen storage, which Pinocchio's algorithms overwrite in place and never
    reallocate (one wrapper call each instead of one per configuration; the workspace holds ``data``, so
    the memory lives as long as the views). ``limit_rows`` as :func:`limit_rows`; ``effort`` and
    ``velocity``: whether the arm has such limits.
    """

    data: object
    limits: JointLimits
    shape: tuple[int]
    inertia: Array
    nonlinear: Array
    gravity: Array
    factors: Array
    limit_rows: Array
    values_shape: tuple[int, int]
    effort: bool
    velocity: bool
    redundant: bool


def _workspace(arm: UrdfArm) -> _Workspace:
    """The arm's :class:`_Workspace`, made again when the arm's ``pin.Data`` or limits are new ones (a copy,
    :meth:`~selfmotion.robots.urdf.UrdfArm.with_limits`)."""
    work: _Workspace | None = arm.__dict__.get("_one_kinetics_workspace")
    if work is None or work.data is not arm._data or work.limits is not arm._limits:
        data, limits = arm._data, arm._limits
        work = _Workspace(data, limits, (arm.n,), data.M, data.nle, data.g, arm._kernel_work[0], limit_rows(arm),
                          (values_rows(arm.n), arm.n), limits.effort is not None, limits.velocity is not None,
                          arm.n - arm.m == 1)
        arm._one_kinetics_workspace = work  # type: ignore[attr-defined]
    return work


def one_kinetics(arm: UrdfArm, q: Array, check_limits: bool = False) -> Kinetics | None:
    """:class:`~selfmotion.pointwise.result.Kinetics` of ``arm`` at one ``q`` (n,) float64 array; None for
    another shape or an arm without one degree of redundancy (the caller's checks then raise).

    Three Pinocchio calls (the Jacobian; the terms at ``qd = u``; the tip's acceleration) and two compiled
    ones (:func:`~.kinetic_kernels.factor_configuration`; :func:`~.kinetic_kernels.one_configuration_terms`,
    which writes every vector of the result into one array: the fields are its rows, no copies; see
    :func:`~selfmotion.pointwise.result.fast_kinetics`).

    ``check_limits``: warn :class:`~selfmotion.errors.JointLimitWarning` (as
    :func:`selfmotion.kinetics` does) where ``q`` is outside the position limits.
    Raises :class:`~selfmotion.errors.InvalidInputError` for a ``q`` that
    :func:`~selfmotion.validation.as_configuration` refuses (NaN, infinite, too large), and
    :class:`~selfmotion.errors.SingularConfigurationError` where the singularity measure
    of ``J`` is at or below :data:`~selfmotion.kinematics.linalg.SINGULARITY_TOLERANCE`.
    """
    model, data, tip = arm._model, arm._data, arm._tip_id
    work = arm.__dict__.get("_one_kinetics_workspace")
    if work is None or work.data is not data or work.limits is not arm._limits:
        work = _workspace(arm)
    if q.shape != work.shape or not work.redundant:
        return None
    # Pinocchio copies a strided q itself; only a configuration map (cos, sin of continuous joints) is built.
    configuration = q if arm._identity_map else arm._configuration(q)
    J = pin.computeFrameJacobian(model, data, configuration, tip, _WORLD)
    if not arm._pose:
        J = J[:3]
    values = np.empty(work.values_shape)
    u = values[NULL_VECTOR]
    measure = factor_configuration(J, q, work.factors, u)
    if not measure > SINGULARITY_TOLERANCE:
        if measure == REFUSED_Q:
            as_configuration(q, arm.n, "q")  # raises its InvalidInputError
        if measure != measure:  # the Jacobi rotations did not converge
            measure = _measure_by_lapack(J)
        if not measure > SINGULARITY_TOLERANCE:
            if check_limits:
                warn_outside_limits(arm, q, "kinetics()", stacklevel=5)
            raise singular_configuration_error(
                arm.name, q.tolist(), measure, SINGULARITY_TOLERANCE, task_dimension=J.shape[0],
                rank=numerical_rank(np.linalg.svd(J, compute_uv=False), SINGULARITY_TOLERANCE),
            )
    # At qd = u, qdd = 0: H, the nonlinear effects c(q, u) + g(q), g(q) and the tip's Jdot u.
    pin.computeAllTerms(model, data, configuration, u)
    acceleration = pin.getFrameClassicalAcceleration(model, data, tip, _WORLD)
    gravity = work.gravity if arm._gravity_in_all_terms else pin.computeGeneralizedGravity(model, data, configuration)
    (indicator, decay, gravity_coefficient, radius, torque, torque_without_gravity, velocity, overall,
     outside) = one_configuration_terms(work.inertia, work.nonlinear, gravity,
                                        acceleration.vector if arm._pose else acceleration.linear, work.factors, q,
                                        work.limit_rows, values)
    if check_limits and outside:
        warn_outside_limits(arm, q, "kinetics()", stacklevel=5)
    effort, has_velocity = work.effort, work.velocity
    return fast_kinetics(q, values, radius, indicator, decay, gravity_coefficient, measure, (
        torque if effort else None, torque_without_gravity if effort else None, velocity if has_velocity else None,
        overall if effort or has_velocity else None))


def batch_kinetics(arm: UrdfArm, q: Array) -> KineticsBatch:
    """:class:`~selfmotion.pointwise.result.KineticsBatch` of ``arm`` at validated ``q`` (B, n).

    Rows whose singularity measure is at or below :data:`~selfmotion.kinematics.linalg.SINGULARITY_TOLERANCE`
    come back as NaN rows flagged in ``singular`` (:func:`selfmotion.pointwise.evaluate.kinetics_batch` decides
    whether to raise for them).
    """
    model, data, tip = arm._model, arm._data, arm._tip_id
    size, n, m, pose = len(q), arm.n, arm.m, arm._pose
    configurations = arm._configurations(q)
    J = np.empty((size, m, n))
    frame_jacobian = pin.computeFrameJacobian
    for i in range(size):
        J[i] = frame_jacobian(model, data, configurations[i], tip, _WORLD)[:m]
    factors, u, measure = factor_jacobians(J)
    for i in np.flatnonzero(np.isnan(measure)).tolist():
        measure[i] = _measure_by_lapack(J[i])
    singular = ~(measure > SINGULARITY_TOLERANCE)
    u[singular] = np.nan
    regular = np.flatnonzero(~singular)

    H = np.full((size, n, n), np.nan)
    bias = np.full((size, m), np.nan)
    nonlinear = np.full((size, n), np.nan)
    gravity = np.full((size, n), np.nan)
    all_terms, classical, generalized_gravity = pin.computeAllTerms, pin.getFrameClassicalAcceleration, \
        pin.computeGeneralizedGravity
    for i in regular.tolist():
        all_terms(model, data, configurations[i], u[i])
        H[i] = data.M
        nonlinear[i] = data.nle
        gravity[i] = data.g if arm._gravity_in_all_terms else generalized_gravity(model, data, configurations[i])
        acceleration = classical(model, data, tip, _WORLD)
        bias[i] = acceleration.vector if pose else acceleration.linear
    out, scalars = kinetic_terms_batch(H, factors, bias, nonlinear, gravity, u, q, limit_rows(arm), regular)
    kappa, torque_inertial, sustaining, coriolis, homogeneous = (out[:, row] for row in range(5))
    decay = scalars[:, 9]
    limits, effort = arm.limits, arm.limits.effort is not None
    speeds = speeds_from_bounds_batch(scalars[:, 4] if limits.velocity is not None else None,
                                      scalars[:, 5] if effort else None, scalars[:, 6] if effort else None,
                                      scalars[:, 7] == 1.0 if effort else None)
    with np.errstate(divide="ignore", invalid="ignore"):
        radius = 1.0 / np.sqrt(scalars[:, 3])
        gravity_coefficient = scalars[:, 2] / scalars[:, 1]
    batch = KineticsBatch(
        q=q, null_vector=u, curvature=kappa, radius_of_curvature=radius, torque_inertial=torque_inertial,
        torque_coriolis=coriolis, torque_gravity=gravity, sustaining_torque=sustaining, indicator=scalars[:, 0],
        speed_decay_rate=decay, gravity_coefficient=gravity_coefficient,
        homogeneous_acceleration=homogeneous, slowed_direction=np.where(decay >= 0, "+", "-"),
        singularity=measure, max_speed=speeds, singular=singular,
    )
    return with_singular_rows(batch, singular) if singular.any() else batch


register_fast_path(UrdfArm, one=one_kinetics, batch=batch_kinetics)

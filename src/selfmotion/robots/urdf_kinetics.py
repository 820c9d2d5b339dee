"""Self-motion kinetics of a URDF arm: Pinocchio terms per configuration, the rest as array arithmetic.

The quantities and equations are those of :mod:`selfmotion.kinetics` (Section II,
r = 1); this module only computes them faster than its general path, which is
the check. Per configuration, Pinocchio is called three times:

1. ``computeAllTerms(q, 0)``: ``H`` (CRBA), the nonlinear effects at rest, which are
   the gravity torques ``g``, and the joint Jacobians, from which the tip's ``J``
   (``LOCAL_WORLD_ALIGNED``, rows ``[v; w]``) is read;
2. ``forwardKinematics(q, u, 0)`` and the tip's classical acceleration: ``Jdot(q, u) u``
   (the bias acceleration at ``qd = u``, eq (5));
3. ``nonLinearEffects(q, u)`` of the gravity-free model: ``c(q, u)`` (8).

In between, the oriented unit null vector ``u`` of ``J`` and the singularity measure
``s_min / s_max`` are computed; afterwards ``kappa = -J+ Jdot u`` (12)/(13), the
torques (15)-(17), the indicator (24) and ``k``. :func:`batch_kinetics` does steps 1
and 2-3 in two loops and everything else on the whole batch at once (stacked QR and
singular values, ``einsum``); :func:`one_kinetics` does the linear algebra of one configuration with
direct LAPACK calls (a QR of ``J^T`` for ``u`` and ``J+``, a singular-value-only SVD
for the measure), since for one 6 x 7 matrix NumPy's wrappers cost more than the
factorizations.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from scipy.linalg import lapack

from ..errors import singular_configuration_error
from ..kinetics import KineticsBatch, unchecked_kinetics, with_singular_rows
from ..speed_limits import max_speed, max_speed_batch
from ..linalg import SINGULARITY_TOLERANCE, numerical_rank
from .base import Array

if TYPE_CHECKING:
    from ..kinetics import Kinetics
    from .urdf import UrdfArm

_WORLD = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_dgesvd, _dgeqrf, _dorgqr, _dtrtrs = lapack.dgesvd, lapack.dgeqrf, lapack.dorgqr, lapack.dtrtrs


def one_kinetics(arm: UrdfArm, q: Array) -> Kinetics:
    """:class:`~selfmotion.kinetics.Kinetics` of ``arm`` at one validated ``q`` (n,).

    Raises :class:`~selfmotion.errors.SingularConfigurationError` where the singularity measure
    of ``J`` is at or below :data:`~selfmotion.linalg.SINGULARITY_TOLERANCE`.
    """
    model, data, tip, zero = arm._model, arm._data, arm._tip_id, arm._zero_v
    configuration = arm._configuration(q)
    pin.computeAllTerms(model, data, configuration, zero)
    J = pin.getFrameJacobian(model, data, tip, _WORLD)
    if not arm._pose:
        J = J[:3]
    m, n = J.shape
    singular_values = _dgesvd(J, compute_uv=0)[1]
    measure = float(singular_values[-1] / singular_values[0])
    if not measure > SINGULARITY_TOLERANCE:
        raise singular_configuration_error(
            arm.name, q.tolist(), measure, SINGULARITY_TOLERANCE,
            rank=numerical_rank(singular_values, SINGULARITY_TOLERANCE), task_dimension=m,
        )
    # QR of [J^T 0] (n x n): Q's first m columns span the row space (J+ = Q1 R^-T), its last column
    # the null space. det([u^T; J]) = (-1)^(n-1) det(R) det(Q) with det(Q) = (-1)^(nonzero tau): the
    # orientation of the generalized cross product (linalg.oriented_null_vector_and_measure).
    padded = np.zeros((n, n), order="F")
    padded[:, :m] = J.T
    qr, tau = _dgeqrf(padded, overwrite_a=1)[:2]
    flips = n - 1 + sum(1 for x in tau.tolist() if x) + sum(1 for x in qr.diagonal()[:m].tolist() if x < 0)
    Q = _dorgqr(qr, tau)[0]
    u = -Q[:, -1] if flips % 2 else Q[:, -1].copy()
    H = data.M if arm._symmetric_terms else np.triu(data.M) + np.triu(data.M, 1).T
    gravity = data.nle.copy()
    pin.forwardKinematics(model, data, configuration, u, zero)
    acceleration = pin.getFrameClassicalAcceleration(model, data, tip, _WORLD)
    bias = acceleration.vector if arm._pose else acceleration.linear
    coriolis = pin.nonLinearEffects(arm._inertial_model, arm._inertial_data, configuration, u)
    y = _dtrtrs(qr[:m, :m], bias, lower=0, trans=1)[0]  # R^T y = Jdot u (reads the upper triangle only)
    kappa = Q[:, :m] @ -y
    torque_inertial = H @ kappa
    sustaining = torque_inertial + coriolis
    Hu = H @ u
    Hu_squared = float(Hu @ Hu)
    indicator = float(Hu @ sustaining)
    decay = indicator / Hu_squared
    curvature_norm = math.sqrt(float(kappa @ kappa))
    return unchecked_kinetics(
        q=q, null_vector=u, curvature=kappa,
        radius_of_curvature=1.0 / curvature_norm if curvature_norm > 0 else math.inf,
        torque_inertial=torque_inertial, torque_coriolis=coriolis, torque_gravity=gravity,
        sustaining_torque=sustaining, indicator=indicator, speed_decay_rate=decay,
        gravity_coefficient=float(Hu @ gravity) / Hu_squared, homogeneous_acceleration=-decay * u,
        slowed_direction="+" if decay >= 0 else "-", singularity=measure,
        max_speed=max_speed(arm.limits, u, sustaining, gravity),
    )


def batch_kinetics(arm: UrdfArm, q: Array) -> KineticsBatch:
    """:class:`~selfmotion.kinetics.KineticsBatch` of ``arm`` at validated ``q`` (B, n).

    Rows whose singularity measure is at or below :data:`~selfmotion.linalg.SINGULARITY_TOLERANCE`
    come back as NaN rows flagged in ``singular`` (:func:`selfmotion.kinetics.kinetics_batch` decides
    whether to raise for them).
    """
    model, data, tip = arm._model, arm._data, arm._tip_id
    inertial_model, inertial_data, zero = arm._inertial_model, arm._inertial_data, arm._zero_v
    size, n, m, pose = len(q), arm.n, arm.m, arm._pose
    configurations = arm._configurations(q)
    H = np.empty((size, n, n))
    gravity = np.empty((size, n))
    J = np.empty((size, m, n))
    all_terms, frame_jacobian = pin.computeAllTerms, pin.getFrameJacobian
    for i in range(size):
        all_terms(model, data, configurations[i], zero)
        H[i] = data.M
        gravity[i] = data.nle
        J[i] = frame_jacobian(model, data, tip, _WORLD)[:m]
    if not arm._symmetric_terms:
        H = np.triu(H) + np.swapaxes(np.triu(H, 1), 1, 2)

    # Stacked: singular values for the measure; QR of J^T (complete) for u (Q's last column) and J+ = Q1 R1^-T.
    singular_values = np.linalg.svd(J, compute_uv=False)
    measure = singular_values[:, -1] / singular_values[:, 0]
    singular = ~(measure > SINGULARITY_TOLERANCE)
    orthogonal, triangular = np.linalg.qr(np.swapaxes(J, 1, 2), mode="complete")
    u = orthogonal[:, :, -1]
    u = u * np.sign(np.linalg.det(np.concatenate([u[:, None, :], J], axis=1)))[:, None]
    u[singular] = np.nan
    R1 = triangular[:, :m, :]
    if singular.any():  # keep the stacked solve below regular; these rows are NaN anyway
        R1 = R1.copy()
        R1[singular] = np.eye(m)

    bias = np.full((size, m), np.nan)
    coriolis = np.full((size, n), np.nan)
    classical, effects, kinematics = pin.getFrameClassicalAcceleration, pin.nonLinearEffects, pin.forwardKinematics
    for i in np.flatnonzero(~singular).tolist():
        kinematics(model, data, configurations[i], u[i], zero)
        acceleration = classical(model, data, tip, _WORLD)
        bias[i] = acceleration.vector if pose else acceleration.linear
        coriolis[i] = effects(inertial_model, inertial_data, configurations[i], u[i])

    # kappa = -J+ (Jdot u) = -Q1 R1^-T (Jdot u).
    with np.errstate(divide="ignore", invalid="ignore"):
        projected = np.linalg.solve(np.swapaxes(R1, 1, 2), bias[:, :, None])[:, :, 0]
        kappa = -np.einsum("bnk,bk->bn", orthogonal[:, :, :m], projected)
        torque_inertial = np.einsum("bij,bj->bi", H, kappa)
        sustaining = torque_inertial + coriolis
        Hu = np.einsum("bij,bj->bi", H, u)
        Hu_squared = np.einsum("bi,bi->b", Hu, Hu)
        indicator = np.einsum("bi,bi->b", Hu, sustaining)
        decay = indicator / Hu_squared
        radius = 1.0 / np.sqrt(np.einsum("bi,bi->b", kappa, kappa))
        gravity_coefficient = np.einsum("bi,bi->b", Hu, gravity) / Hu_squared
    batch = KineticsBatch(
        q=q, null_vector=u, curvature=kappa, radius_of_curvature=radius, torque_inertial=torque_inertial,
        torque_coriolis=coriolis, torque_gravity=gravity, sustaining_torque=sustaining, indicator=indicator,
        speed_decay_rate=decay, gravity_coefficient=gravity_coefficient,
        homogeneous_acceleration=-decay[:, None] * u, slowed_direction=np.where(decay >= 0, "+", "-"),
        singularity=measure, max_speed=max_speed_batch(arm.limits, u, sustaining, gravity), singular=singular,
    )
    return with_singular_rows(batch, singular) if singular.any() else batch


def symmetric_after_all_terms(arm: UrdfArm) -> bool:
    """Whether this Pinocchio build's ``computeAllTerms`` fills both triangles of ``H`` (probed once)."""
    model = arm._model
    data = model.createData()
    q = pin.neutral(model)
    pin.computeAllTerms(model, data, q, np.zeros(model.nv))
    M: NDArray[np.float64] = np.asarray(data.M)
    return model.nv < 2 or bool(np.any(np.tril(M, -1) != 0.0))

"""Closed-form self-motion kinetics of a planar 3-link arm, batched (the fast path).

A planar arm with a tip-position task (m = 2) has one degree of redundancy
exactly when it has three joints, so this covers every planar arm that
:func:`selfmotion.kinetics` accepts. It is reached through the arm's
capability, the batch path registered for :class:`~selfmotion.robots.planar.PlanarArm`
(:mod:`selfmotion.pointwise.fast_paths`), and reads only the arm's
public constants (``lengths``, ``inertias``, ``mass_matrix``,
``gravity_moment``, ``gravity_acceleration``, ``limits``). Every quantity of
:class:`~selfmotion.pointwise.result.KineticsBatch` is written out entry by entry on
arrays of shape ``(batch,)``: no ``(batch, n, n)`` temporaries, no linear
solvers, no Python loop per configuration. The formulas are those of
:mod:`selfmotion.robots.planar` (Lagrange in absolute angles) and
:mod:`selfmotion.kinetics`; the per-configuration path of
:func:`selfmotion.kinetics` is the independent check.
"""

from __future__ import annotations

import numpy as np

from ..errors import require_redundancy
from .evaluate import KineticsBatch, with_singular_rows
from .fast_paths import register_fast_path
from .speed_limits import max_speed_batch, speeds_from_bounds_batch
from ..kinematics.linalg import SINGULARITY_TOLERANCE
from ..robots.planar import PlanarArm
from ..typing import Array



def planar3_kinetics(arm: PlanarArm, q: Array) -> KineticsBatch:
    """:class:`~selfmotion.pointwise.result.KineticsBatch` of a planar 3-link ``arm`` at validated ``q`` (B, 3), compiled.

    One fused loop over the configurations (:func:`selfmotion.kinematics.planar_kernels.planar3_kinetics_kernel`),
    the formulas of :func:`planar3_kinetics_reference` (the NumPy path it is tested against); singular
    rows as there.
    """
    require_redundancy(arm, 1, "the closed-form planar kinetics")
    from ..kinematics.planar_kernels import planar3_kinetics_kernel  # numba loads on first use

    size = q.shape[0]
    limits = np.full((2, 3), np.nan)
    velocity_limits, effort_limits = arm.limits.velocity, arm.limits.effort
    if velocity_limits is not None:
        limits[0] = velocity_limits
    if effort_limits is not None:
        limits[1] = effort_limits
    vectors, scalars = np.empty((7, size, 3)), np.empty((9, size))
    planar3_kinetics_kernel(np.ascontiguousarray(q, dtype=float), arm.lengths, arm.mass_matrix, arm.inertias,
                            arm.gravity_acceleration, arm.gravity_moment, limits, SINGULARITY_TOLERANCE, vectors,
                            scalars)
    u, kappa, inertial, coriolis, gravity, sustaining, homogeneous = vectors
    radius, indicator, decay, gravity_coefficient, measure, velocity, squared_no_gravity, squared, holdable = scalars
    singular = ~(measure > SINGULARITY_TOLERANCE)
    effort = effort_limits is not None
    batch = KineticsBatch(
        q=q, null_vector=u, curvature=kappa, radius_of_curvature=radius, torque_inertial=inertial,
        torque_coriolis=coriolis, torque_gravity=gravity, sustaining_torque=sustaining, indicator=indicator,
        speed_decay_rate=decay, gravity_coefficient=gravity_coefficient, homogeneous_acceleration=homogeneous,
        slowed_direction=np.where(decay >= 0, "+", "-"), singularity=measure,
        max_speed=speeds_from_bounds_batch(velocity if velocity_limits is not None else None,
                                           squared_no_gravity if effort else None, squared if effort else None,
                                           holdable > 0.5 if effort else None),
        singular=singular,
    )
    return with_singular_rows(batch, singular) if singular.any() else batch


def planar3_kinetics_reference(arm: PlanarArm, q: Array) -> KineticsBatch:
    """:class:`~selfmotion.pointwise.result.KineticsBatch` of a planar 3-link ``arm`` at validated ``q`` (B, 3), in NumPy.

    The reference of :func:`planar3_kinetics` (each formula written once more, on arrays of shape (B,)).

    A configuration whose singularity measure is at or below
    :data:`selfmotion.kinematics.linalg.SINGULARITY_TOLERANCE` comes back as a NaN row flagged in ``singular``
    (:func:`selfmotion.pointwise.evaluate.kinetics_batch` raises for it, or not, as its ``on_singular`` says).
    """
    require_redundancy(arm, 1, "the closed-form planar kinetics")
    singular_tolerance = SINGULARITY_TOLERANCE
    l1, l2, l3 = arm.lengths
    M = arm.mass_matrix
    I1, I2, I3 = np.asarray(arm.inertias, dtype=float)
    t1 = q[:, 0]
    t2 = t1 + q[:, 1]
    t3 = t2 + q[:, 2]
    c1, s1, c2, s2, c3, s3 = np.cos(t1), np.sin(t1), np.cos(t2), np.sin(t2), np.cos(t3), np.sin(t3)

    # Jacobian rows (x, y), columns 1..3: suffix sums of l_i (-sin, cos).
    jx3, jy3 = -l3 * s3, l3 * c3
    jx2, jy2 = jx3 - l2 * s2, jy3 + l2 * c2
    jx1, jy1 = jx2 - l1 * s1, jy2 + l1 * c1

    # Oriented null vector: cross product of the rows.
    w1 = jx2 * jy3 - jx3 * jy2
    w2 = jx3 * jy1 - jx1 * jy3
    w3 = jx1 * jy2 - jx2 * jy1
    gram_xx = jx1 * jx1 + jx2 * jx2 + jx3 * jx3
    gram_xy = jx1 * jy1 + jx2 * jy2 + jx3 * jy3
    gram_yy = jy1 * jy1 + jy2 * jy2 + jy3 * jy3
    det = w1 * w1 + w2 * w2 + w3 * w3  # = det(J J^T)
    half_trace = 0.5 * (gram_xx + gram_yy)
    spread = np.sqrt(0.25 * (gram_xx - gram_yy) ** 2 + gram_xy * gram_xy)
    largest = half_trace + spread
    measure = np.sqrt(np.clip(det / (largest * largest), 0.0, None))  # s_min / s_max = sqrt(l_min / l_max)
    singular = ~(measure > singular_tolerance)
    if singular.any():  # NaN rows: the arithmetic below must not warn about them
        det = np.where(singular, np.nan, det)
    norm = np.sqrt(det)
    u1, u2, u3 = w1 / norm, w2 / norm, w3 / norm

    # Bias acceleration at qd = u, then kappa = -J^T (J J^T)^-1 (Jdot u) u.
    o1 = u1
    o2 = o1 + u2
    o3 = o2 + u3
    e1, e2, e3 = l1 * o1 * o1, l2 * o2 * o2, l3 * o3 * o3
    bx = -(e1 * c1 + e2 * c2 + e3 * c3)
    by = -(e1 * s1 + e2 * s2 + e3 * s3)
    yx = (gram_yy * bx - gram_xy * by) / det
    yy = (gram_xx * by - gram_xy * bx) / det
    k1 = -(jx1 * yx + jy1 * yy)
    k2 = -(jx2 * yx + jy2 * yy)
    k3 = -(jx3 * yx + jy3 * yy)

    # Inertia H = L^T (M cos(theta_j - theta_b) + diag(I)) L, entry by entry.
    cos12, cos13, cos23 = c1 * c2 + s1 * s2, c1 * c3 + s1 * s3, c2 * c3 + s2 * s3
    sin12, sin13, sin23 = s1 * c2 - c1 * s2, s1 * c3 - c1 * s3, s2 * c3 - c2 * s3
    a11, a22, a33 = M[0, 0] + I1, M[1, 1] + I2, M[2, 2] + I3
    a12, a13, a23 = M[0, 1] * cos12, M[0, 2] * cos13, M[1, 2] * cos23
    h33 = np.full_like(t1, a33)
    h23 = a23 + a33
    h22 = a22 + 2.0 * a23 + a33
    h13 = a13 + h23
    h12 = a12 + a13 + h22
    h11 = a11 + 2.0 * (a12 + a13) + h22

    # Coriolis/centrifugal torque c(q, u) = L^T (M sin(theta_j - theta_b)) w^2.
    o1s, o2s, o3s = o1 * o1, o2 * o2, o3 * o3
    m12, m13, m23 = M[0, 1] * sin12, M[0, 2] * sin13, M[1, 2] * sin23
    ct1 = m12 * o2s + m13 * o3s
    ct2 = -m12 * o1s + m23 * o3s
    ct3 = -m13 * o1s - m23 * o2s
    cc3 = ct3
    cc2 = ct2 + ct3
    cc1 = ct1 + cc2

    g0 = arm.gravity_acceleration
    mu = arm.gravity_moment
    gt3 = g0 * mu[2] * c3
    g3 = gt3
    g2 = g0 * mu[1] * c2 + g3
    g1 = g0 * mu[0] * c1 + g2

    hk1 = h11 * k1 + h12 * k2 + h13 * k3
    hk2 = h12 * k1 + h22 * k2 + h23 * k3
    hk3 = h13 * k1 + h23 * k2 + h33 * k3
    t1_, t2_, t3_ = hk1 + cc1, hk2 + cc2, hk3 + cc3
    hu1 = h11 * u1 + h12 * u2 + h13 * u3
    hu2 = h12 * u1 + h22 * u2 + h23 * u3
    hu3 = h13 * u1 + h23 * u2 + h33 * u3
    hu_squared = hu1 * hu1 + hu2 * hu2 + hu3 * hu3
    indicator = hu1 * t1_ + hu2 * t2_ + hu3 * t3_
    decay = indicator / hu_squared
    curvature_norm = np.sqrt(k1 * k1 + k2 * k2 + k3 * k3)
    with np.errstate(divide="ignore"):
        radius = 1.0 / curvature_norm

    def column(a: Array, b: Array, c: Array) -> Array:
        return np.stack([a, b, c], axis=-1)

    u = column(u1, u2, u3)
    torque_gravity = column(g1, g2, g3) if g0 != 0.0 else np.zeros_like(u)
    sustaining = column(t1_, t2_, t3_)
    batch = KineticsBatch(
        q=q,
        null_vector=u,
        curvature=column(k1, k2, k3),
        radius_of_curvature=radius,
        torque_inertial=column(hk1, hk2, hk3),
        torque_coriolis=column(cc1, cc2, cc3),
        torque_gravity=torque_gravity,
        sustaining_torque=sustaining,
        indicator=indicator,
        speed_decay_rate=decay,
        gravity_coefficient=(hu1 * g1 + hu2 * g2 + hu3 * g3) / hu_squared if g0 != 0.0 else np.zeros_like(decay),
        homogeneous_acceleration=-decay[:, None] * u,
        slowed_direction=np.where(decay >= 0, "+", "-"),
        singularity=measure,
        max_speed=max_speed_batch(arm.limits, u, sustaining, torque_gravity),
        singular=singular,
    )
    return with_singular_rows(batch, singular) if singular.any() else batch


# The compiled closed form makes no temporaries: the whole stack in one call (blocks would only concatenate).
register_fast_path(PlanarArm, batch=planar3_kinetics, block=None)

"""Compiled self-motion kinetics at one factored configuration (numba; the URDF arm's fast path).

* :func:`kinetic_terms`: ``c(q, u)`` (8), ``kappa = -J+ Jdot u`` (12)/(13), ``t_i = H kappa``
  (15), ``t = t_i + c`` (17), the dot products of the indicator (24) and of ``k``, the
  max-speed bounds of :func:`selfmotion.pointwise.speed_limits.max_speed` and the position-limit check;
* :func:`kinetic_terms_batch`: the same over the rows of a batch, in one compiled loop.

``J`` is factored first by :func:`selfmotion.kinematics.linalg_kernels.factor_jacobian`; tested against NumPy/LAPACK
(tests/kinematics/test_linalg_kernels.py).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ..kinematics.linalg_kernels import factor_jacobian, jit, minimum_norm
from ..typing import Array
from ..validation import MAX_JOINT_VALUE
from .result import (CURVATURE, HOMOGENEOUS, NULL_VECTOR, SUSTAINING_TORQUE, TORQUE_CORIOLIS,  # noqa: F401
                     TORQUE_GRAVITY, TORQUE_INERTIAL)  # the rows of values: the result's fields (re-exported)


@jit
def kinetic_terms(H: Array, factors: Array, bias: Array, nonlinear: Array, gravity: Array, u: Array, q: Array,
                  limits: Array, out: Array, scalars: Array) -> None:
    """At one configuration ``q`` factored by :func:`factor_jacobian`, fill ``out`` (5, n) with
    ``kappa = -J+ Jdot u`` (rad per unit speed squared, (12)/(13)), ``H kappa`` (15),
    ``t = H kappa + c`` (17), ``c = nonlinear - gravity`` (N m; ``nonlinear`` = ``c(q, u) + g(q)``,
    Pinocchio's nonlinear effects at ``qd = u``) and the homogeneous acceleration ``-k u``
    (rad/s^2 per unit speed squared), and ``scalars`` (10,).

    ``H`` is read from its upper triangle only. ``limits`` (4, n): effort (N m), velocity
    (rad/s), lower and upper position (rad or m) limits, a NaN row where the arm has no such
    limit. ``scalars``: the dot products ``[Hu.t, Hu.Hu, Hu.g, kappa.kappa]``, the max-speed
    bounds of :func:`selfmotion.pointwise.speed_limits.max_speed`, ``[min qd_max/|u|, min tau_max/|t|,
    min (sign(t) tau_max - g)/t, holdable]`` (inf where no joint binds; NaN without limits),
    1.0 where ``q`` is outside the position limits (else 0.0), and ``k = Hu.t / Hu.Hu`` (24).
    """
    n = u.shape[0]
    if out.shape[0] < 5 or out.shape[1] < n or scalars.shape[0] < 10 or limits.shape[0] < 4 or limits.shape[1] < n:
        raise ValueError("kinetic_terms: work arrays too small (out (5, n), scalars (10,), limits (4, n))")
    if (H.shape[0] < n or H.shape[1] < n or factors.shape[0] != n + 2 or bias.shape[0] < factors.shape[1]
            or nonlinear.shape[0] < n or gravity.shape[0] < n or q.shape[0] < n):
        raise ValueError("kinetic_terms: inputs of the wrong sizes for u (n,)")
    kappa = out[0]
    inertial = out[1]
    sustaining = out[2]
    coriolis = out[3]
    for i in range(n):
        coriolis[i] = nonlinear[i] - gravity[i]
    minimum_norm(factors, bias, kappa)
    for i in range(n):
        kappa[i] = -kappa[i]
    hu_t = 0.0
    hu_hu = 0.0
    hu_g = 0.0
    kk = 0.0
    for i in range(n):
        a = 0.0
        b = 0.0
        for j in range(n):
            h = H[i, j] if i <= j else H[j, i]
            a += h * kappa[j]
            b += h * u[j]
        inertial[i] = a
        sustaining[i] = a + coriolis[i]
        hu_t += b * sustaining[i]
        hu_hu += b * b
        hu_g += b * gravity[i]
        kk += kappa[i] * kappa[i]
    scalars[0] = hu_t
    scalars[1] = hu_hu
    scalars[2] = hu_g
    scalars[3] = kk
    decay = hu_t / hu_hu
    scalars[9] = decay
    homogeneous = out[4]
    for i in range(n):
        homogeneous[i] = -decay * u[i]
    velocity = math.inf
    without_gravity = math.inf
    squared = math.inf
    holdable = 1.0
    for i in range(n):
        if u[i] != 0.0:
            velocity = min(velocity, limits[1, i] / abs(u[i]))
        ti = sustaining[i]
        effort = limits[0, i]
        if ti != 0.0:
            without_gravity = min(without_gravity, effort / abs(ti))
            squared = min(squared, (math.copysign(effort, ti) - gravity[i]) / ti)
        if gravity[i] > effort or -gravity[i] > effort:
            holdable = 0.0
    scalars[4] = velocity if limits[1, 0] == limits[1, 0] else math.nan
    no_effort = limits[0, 0] != limits[0, 0]
    scalars[5] = math.nan if no_effort else without_gravity
    scalars[6] = math.nan if no_effort else squared
    scalars[7] = math.nan if no_effort else holdable
    outside = 0.0
    for i in range(n):
        if q[i] < limits[2, i] or q[i] > limits[3, i]:
            outside = 1.0
    scalars[8] = outside


#: What :func:`factor_configuration` returns for a ``q`` that :func:`~selfmotion.validation.as_configuration`
#: refuses (an entry NaN, infinite or beyond :data:`~selfmotion.validation.MAX_JOINT_VALUE` in magnitude).
REFUSED_Q = -1.0


@jit
def factor_configuration(J: Array, q: Array, factors: Array, u: Array) -> float:
    """:func:`~selfmotion.kinematics.linalg_kernels.factor_jacobian` of ``J`` (m x n) at ``q`` (n,), and the singularity measure.

    Returns ``s_min / s_max`` of ``J`` (in [0, 1]; 0 for ``J = 0``); NaN where the Jacobi rotations did not
    converge (the caller takes LAPACK's SVD; ``factors`` and ``u`` are still right); :data:`REFUSED_Q`,
    without factoring, where ``q`` has an entry that :func:`~selfmotion.validation.as_configuration` refuses
    (the one value check of :func:`selfmotion.kinetics`' fast path: the caller raises its
    :class:`~selfmotion.errors.InvalidInputError`).
    """
    for i in range(q.shape[0]):
        if not (-MAX_JOINT_VALUE <= q[i] <= MAX_JOINT_VALUE):  # NaN fails both
            return REFUSED_Q
    smallest, largest, sweeps = factor_jacobian(J, factors, u)
    if sweeps < 0:
        return math.nan
    return smallest / largest if largest > 0.0 else 0.0


def values_rows(n: int) -> int:
    """Rows (of n) of the ``values`` of :func:`one_configuration_terms`: the seven vectors (rows
    :data:`~selfmotion.pointwise.result.NULL_VECTOR` ... :data:`~selfmotion.pointwise.result.TORQUE_GRAVITY`),
    then scratch for :func:`kinetic_terms`' ten scalars."""
    return 7 + -(-10 // n)


@jit
def one_configuration_terms(H: Array, nonlinear: Array, gravity: Array, bias: Array, factors: Array, q: Array,
                            limits: Array, values: Array) -> tuple[float, float, float, float, float, float, float,
                                                                   float, float]:
    """:func:`kinetic_terms` at one configuration, into one array, and its scalars finished.

    ``values`` (:func:`values_rows` (n), n): row :data:`NULL_VECTOR` holds ``u`` (from
    :func:`~selfmotion.kinematics.linalg_kernels.factor_jacobian`); the kernel fills the rows :data:`CURVATURE` ``kappa``,
    :data:`TORQUE_INERTIAL` ``H kappa``, :data:`SUSTAINING_TORQUE` ``t``, :data:`TORQUE_CORIOLIS` ``c``,
    :data:`HOMOGENEOUS` ``-k u`` and :data:`TORQUE_GRAVITY` (``gravity`` copied: the caller's array is
    Pinocchio's, overwritten by its next call), the rest is scratch. ``H``, ``nonlinear``, ``gravity``,
    ``bias``, ``factors``, ``q``, ``limits`` as for :func:`kinetic_terms`.

    Returns ``(u^T H t, k, k_g, rho, torque, torque_without_gravity, velocity, overall, outside)``: the
    indicator (24), ``k = u^T H t / |H u|^2`` (24), ``k_g = u^T H g / |H u|^2``, ``rho = 1 / |kappa|``
    (inf for ``kappa = 0``), the speeds of :func:`~selfmotion.pointwise.speed_limits.speeds_from_bounds`
    (rad/s; NaN for a limit the arm does not have, as the NaN rows of ``limits`` say; ``torque`` NaN where
    gravity alone exceeds an effort limit) and 1.0 where ``q`` is outside the position limits (else 0.0).
    The same IEEE operations as :func:`~selfmotion.pointwise.speed_limits.speeds_from_bounds`: bit-identical.
    """
    n = q.shape[0]
    if values.shape[0] < 7 or values.shape[1] != n or values.shape[0] * n < 7 * n + 10:
        raise ValueError("one_configuration_terms: values must be (values_rows(n), n)")
    for i in range(n):
        values[TORQUE_GRAVITY, i] = gravity[i]
    scalars = values[7:].reshape(-1)
    kinetic_terms(H, factors, bias, nonlinear, values[TORQUE_GRAVITY], values[NULL_VECTOR], q, limits,
                  values[1:6], scalars)
    hu_t, hu_hu, hu_g, kk, velocity, squared_no_gravity, squared, holdable, outside, decay = (
        scalars[0], scalars[1], scalars[2], scalars[3], scalars[4], scalars[5], scalars[6], scalars[7], scalars[8],
        scalars[9])
    radius = 1.0 / math.sqrt(kk) if kk > 0 else math.inf
    torque = math.nan
    torque_no_gravity = math.nan
    if squared_no_gravity == squared_no_gravity:  # the arm has effort limits
        torque_no_gravity = math.sqrt(squared_no_gravity)
        torque = math.sqrt(squared) if holdable == 1.0 else math.nan
    has_torque = limits[0, 0] == limits[0, 0]
    has_velocity = limits[1, 0] == limits[1, 0]
    if has_torque and has_velocity:
        overall = (torque if torque < velocity else velocity) if torque == torque else math.nan
    else:
        overall = torque if has_torque else velocity
    return hu_t, decay, hu_g / hu_hu, radius, torque, torque_no_gravity, velocity, overall, outside


@jit
def _terms_batch(H: Array, factors: Array, bias: Array, nonlinear: Array, gravity: Array, u: Array, q: Array,
                 limits: Array, out: Array, scalars: Array, rows: NDArray[np.intp]) -> None:
    for b in rows:
        kinetic_terms(H[b], factors[b], bias[b], nonlinear[b], gravity[b], u[b], q[b], limits, out[b], scalars[b])


def kinetic_terms_batch(H: Array, factors: Array, bias: Array, nonlinear: Array, gravity: Array,
                        u: Array, q: Array, limits: Array, rows: NDArray[np.intp]) -> tuple[Array, Array]:
    """:func:`kinetic_terms` for the ``rows`` (indices) of a batch: ``out`` (B, 5, n) and ``scalars`` (B, 10),
    NaN in the other rows."""
    size, n = u.shape
    out, scalars = np.full((size, 5, n), np.nan), np.full((size, 10), np.nan)
    _terms_batch(H, factors, bias, nonlinear, gravity, u, q, limits, out, scalars, rows)
    return out, scalars

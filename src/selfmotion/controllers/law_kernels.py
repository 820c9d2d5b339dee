"""Compiled control laws (numba): one control step of the r = 1 schemes, Cartesian impedance, operational space.

* :func:`redundancy_one_step`: one step of the r = 1 acceleration-level schemes of
  :mod:`selfmotion.controllers.paper_schemes` (task feedback, minimum-norm particular
  solution, the homogeneous part of each law, the computed torque);
* :func:`impedance_step` and :func:`operational_space_step`: the torque laws of
  :mod:`selfmotion.controllers.impedance` and :mod:`selfmotion.controllers.operational_space`
  (Cholesky factorizations of ``H``, ``J H^-1 J^T`` or ``J J^T + lambda^2 I``).

A kernel that cannot factor a matrix returns a status, and the caller takes its NumPy/LAPACK path
(see :mod:`selfmotion.kinematics.linalg_kernels`); tested against NumPy/LAPACK (tests/kinematics/test_linalg_kernels.py).
"""

from __future__ import annotations

import numpy as np

from ..kinematics.linalg_kernels import cholesky, cholesky_solve, factor_jacobian, jit, minimum_norm, symmetric_product, upper_product
from ..typing import Array


#: Laws of :func:`redundancy_one_step` (the r = 1 schemes of selfmotion.controllers.paper_schemes).
LAW_CODES = {"pseudoinverse": 0, "torque-min": 1, "stabilized": 2, "null-space-damping": 3,
             "inertia-weighted": 4}


@jit
def redundancy_one_step(J: Array, bias: Array, H: Array, nonlinear: Array, qd: Array, error: Array, xd: Array,
                        xdd: Array, gains: Array, law: int, damping: float, factors: Array, u: Array,
                        out: Array) -> tuple[float, float, int]:
    """One step of an r = 1 acceleration-level scheme, into ``out`` (3, n): ``out[0] = qdd`` (rad/s^2),
    ``out[1] = tau`` (N m); ``out[2]`` is scratch.

    The commanded task acceleration is ``xdd_cmd = xdd + Kd (xd - J qd) + Kp e`` (``gains``
    (2, m) = ``[Kp, Kd]``, ``error`` = ``e``, target minus current), and with
    ``required = xdd_cmd - Jdot qd`` (``bias``): ``qdd = J+ required + a u``,
    ``tau = H qdd + nonlinear`` (7), where ``a = 0`` (pseudoinverse, (6) with psi = 0),
    ``a = -(Hu . tau_bar) / (Hu . Hu)`` (torque-min, (22)), that ``a`` unless
    ``(u . qd) a > 0`` (stabilized, (19)/(20)), or that ``a`` minus ``damping (u . qd)``
    (null-space damping); ``tau_bar = H J+ required + nonlinear``. The inertia-weighted
    scheme takes ``qdd = J+ required + u u^T (H^-1 J^T (J H^-1 J^T)^-1 required - J+ required)``
    (its null-space part; two Cholesky factorizations). ``H`` is read from its upper
    triangle; ``factors`` (n + 2, m) and ``u`` (n,) are work arrays. Returns
    ``(s_min, s_max, sweeps)`` of ``J``: the caller checks the rank and ``sweeps`` (-1: the
    rotations did not converge or a Cholesky factorization failed) before using ``out``.
    """
    m, n = J.shape
    if out.shape[0] < 3 or out.shape[1] < n or gains.shape[0] < 2:
        raise ValueError("redundancy_one_step: work arrays too small (out (3, n), gains (2, m))")
    if (H.shape[0] < n or H.shape[1] < n or bias.shape[0] < m or nonlinear.shape[0] < n or qd.shape[0] < n
            or error.shape[0] < m or xd.shape[0] < m or xdd.shape[0] < m or gains.shape[1] < m):
        raise ValueError("redundancy_one_step: inputs of the wrong sizes for J (m, n)")
    smallest, largest, sweeps = factor_jacobian(J, factors, u)
    required = out[2, :m]
    for i in range(m):
        velocity = 0.0
        for j in range(n):
            velocity += J[i, j] * qd[j]
        required[i] = xdd[i] + gains[1, i] * (xd[i] - velocity) + gains[0, i] * error[i] - bias[i]
    qdd = out[0]
    tau = out[1]
    minimum_norm(factors, required, qdd)
    if law == 4 and not _inertia_weighted(J, H, required, u, qdd):
        return smallest, largest, -1
    symmetric_product(H, qdd, tau)
    for i in range(n):
        tau[i] += nonlinear[i]
    if law == 0 or law == 4:
        return smallest, largest, sweeps
    hu = out[2]
    symmetric_product(H, u, hu)
    hu_t = 0.0
    hu_hu = 0.0
    u_qd = 0.0
    for i in range(n):
        hu_t += hu[i] * tau[i]
        hu_hu += hu[i] * hu[i]
        u_qd += u[i] * qd[i]
    coefficient = -hu_t / hu_hu
    if law == 2 and u_qd * coefficient > 0.0:
        return smallest, largest, sweeps
    if law == 3:
        coefficient -= damping * u_qd
    for i in range(n):
        qdd[i] += coefficient * u[i]
        tau[i] += coefficient * hu[i]
    return smallest, largest, sweeps


# -- Cholesky-based laws: the inertia-weighted scheme, Cartesian impedance, operational space ------------------
@jit
def _task_space_inertia(J: Array, L: Array, W: Array, M: Array) -> bool:
    """From ``L``, the Cholesky factor of ``H``: ``W <- H^-1 J^T`` (n x m) and ``M`` <- the Cholesky factor
    of ``J H^-1 J^T`` (the inverse of the task-space inertia ``Lambda``); False where that is not positive
    definite (``J`` lost rank)."""
    m, n = J.shape
    column = np.empty(n)
    for c in range(m):
        for r in range(n):
            column[r] = J[c, r]
        cholesky_solve(L, column, column)
        for r in range(n):
            W[r, c] = column[r]
    G = np.empty((m, m))
    upper_product(J, W, 0.0, G)
    return cholesky(G, M)


@jit
def _inertia_weighted(J: Array, H: Array, required: Array, u: Array, qdd: Array) -> bool:
    """``qdd <- qdd + u u^T (H^-1 J^T (J H^-1 J^T)^-1 required - qdd)`` (the inertia-weighted solution's
    null-space part added to the particular ``qdd``); False where a Cholesky factorization fails."""
    m, n = J.shape
    L, W, M = np.empty((n, n)), np.empty((n, m)), np.empty((m, m))
    if not (cholesky(H, L) and _task_space_inertia(J, L, W, M)):
        return False
    y = np.empty(m)
    cholesky_solve(M, required, y)
    along = 0.0
    for r in range(n):
        total = 0.0
        for c in range(m):
            total += W[r, c] * y[c]
        along += u[r] * (total - qdd[r])
    for r in range(n):
        qdd[r] += along * u[r]
    return True


#: ``compensation`` codes of :func:`impedance_step`: which of ``c`` and ``g`` the torque adds.
COMPENSATION_CODES = {(False, False): 0, (False, True): 1, (True, False): 2, (True, True): 3}


@jit
def _forward_acceleration(H: Array, tau: Array, nonlinear: Array, qdd: Array) -> bool:
    """``qdd <- H^-1 (tau - nonlinear)`` by Cholesky; False where ``H`` is not positive definite."""
    n = tau.shape[0]
    L = np.empty((n, n))
    if not cholesky(H, L):
        return False
    for i in range(n):
        qdd[i] = tau[i] - nonlinear[i]
    cholesky_solve(L, qdd, qdd)
    return True


@jit
def impedance_step(J: Array, H: Array, nonlinear: Array, gravity: Array, qd: Array, error: Array, xd: Array,
                   stiffness: Array, damping: Array, posture_torque: Array, lambda_squared: float,
                   compensation: int, out: Array) -> int:
    """Cartesian impedance with a null-space posture torque, into ``out`` (2, n): ``out[0] = tau`` (N m),
    ``out[1] = qdd = H^-1 (tau - c - g)`` (rad/s^2).

    ``tau = J^T (K e - D (J qd - xd)) + tau_0 - J^T (J J^T + lambda^2 I)^-1 J tau_0 + comp``
    (:mod:`selfmotion.controllers.impedance`; ``e`` = ``error`` is target minus current, so
    ``K e`` is Franka's ``-K e_F``),
    ``comp`` = 0, ``g``, ``c = nonlinear - g`` or ``nonlinear`` for ``compensation`` 0-3
    (:data:`COMPENSATION_CODES`). Returns 0, 1 where ``J J^T + lambda^2 I`` is not positive
    definite (a singular ``J`` without damping: the caller takes the SVD pseudoinverse), or
    2 where ``H`` is not.
    """
    m, n = J.shape
    if out.shape[0] < 2 or out.shape[1] < n:
        raise ValueError("impedance_step: work array too small (out (2, n))")
    if (H.shape[0] < n or H.shape[1] < n or nonlinear.shape[0] < n or gravity.shape[0] < n or qd.shape[0] < n
            or error.shape[0] < m or xd.shape[0] < m or stiffness.shape[0] < m or damping.shape[0] < m
            or posture_torque.shape[0] < n):
        raise ValueError("impedance_step: inputs of the wrong sizes for J (m, n)")
    tau = out[0]
    force = np.empty(m)
    projected = np.empty(m)
    for i in range(m):
        velocity = 0.0
        moment = 0.0
        for j in range(n):
            velocity += J[i, j] * qd[j]
            moment += J[i, j] * posture_torque[j]
        force[i] = stiffness[i] * error[i] - damping[i] * (velocity - xd[i])
        projected[i] = moment
    G = np.empty((m, m))
    upper_product(J, J.T, lambda_squared, G)
    L = np.empty((m, m))
    if not cholesky(G, L):
        return 1
    cholesky_solve(L, projected, projected)
    for j in range(n):
        total = posture_torque[j]
        for i in range(m):
            total += J[i, j] * (force[i] - projected[i])
        if compensation == 3:
            total += nonlinear[j]
        elif compensation == 2:
            total += nonlinear[j] - gravity[j]
        elif compensation == 1:
            total += gravity[j]
        tau[j] = total
    return 0 if _forward_acceleration(H, tau, nonlinear, out[1]) else 2


@jit
def operational_space_step(J: Array, bias: Array, H: Array, nonlinear: Array, gravity: Array, qd: Array,
                           error: Array, xd: Array, xdd: Array, stiffness: Array, damping: Array,
                           posture_torque: Array, coriolis: bool, add_gravity: bool, out: Array) -> int:
    """Khatib's operational-space control, into ``out`` (2, n): ``out[0] = tau`` (N m), ``out[1] = qdd``.

    With ``W = H^-1 J^T`` and ``Lambda = (J W)^-1``: ``tau = J^T Lambda (xdd_cmd - Jdot qd
    [+ W^T c] - W^T tau_0) + tau_0 [+ g]``, ``xdd_cmd = xdd + K e + D (xd - J qd)`` (``e``
    target minus current), which is ``J^T F + (I - J^T Jbar^T) tau_0`` of
    :mod:`selfmotion.controllers.operational_space` (``Jbar^T tau_0 = Lambda W^T tau_0``).
    Returns 0, 1 where ``J H^-1 J^T`` is not positive definite (``J`` lost rank), 2 where ``H`` is not.
    """
    m, n = J.shape
    if out.shape[0] < 2 or out.shape[1] < n:
        raise ValueError("operational_space_step: work array too small (out (2, n))")
    if (H.shape[0] < n or H.shape[1] < n or bias.shape[0] < m or nonlinear.shape[0] < n or gravity.shape[0] < n
            or qd.shape[0] < n or error.shape[0] < m or xd.shape[0] < m or xdd.shape[0] < m
            or stiffness.shape[0] < m or damping.shape[0] < m or posture_torque.shape[0] < n):
        raise ValueError("operational_space_step: inputs of the wrong sizes for J (m, n)")
    L, W, M = np.empty((n, n)), np.empty((n, m)), np.empty((m, m))
    if not cholesky(H, L):
        return 2
    if not _task_space_inertia(J, L, W, M):
        return 1
    commanded = np.empty(m)
    for i in range(m):
        velocity = 0.0
        through = 0.0  # W^T (c - tau_0) or W^T (-tau_0)
        for k in range(n):
            velocity += J[i, k] * qd[k]
            through += W[k, i] * ((nonlinear[k] - gravity[k] if coriolis else 0.0) - posture_torque[k])
        commanded[i] = xdd[i] + stiffness[i] * error[i] + damping[i] * (xd[i] - velocity) - bias[i] + through
    cholesky_solve(M, commanded, commanded)
    tau = out[0]
    for j in range(n):
        total = posture_torque[j] + (gravity[j] if add_gravity else 0.0)
        for i in range(m):
            total += J[i, j] * commanded[i]
        tau[j] = total
    qdd = out[1]
    for i in range(n):
        qdd[i] = tau[i] - nonlinear[i]
    cholesky_solve(L, qdd, qdd)
    return 0

"""Compiled linear algebra of the fast paths (numba): one call where NumPy needs about fifteen.

For a 6 x 7 Jacobian the factorizations cost a few hundred floating-point operations,
while each NumPy or LAPACK wrapper call costs about a microsecond: the kinetics of one
Panda configuration took about 40 us in NumPy, of which Pinocchio's terms are 6 us.
These kernels do the arithmetic between the Pinocchio calls in one compiled call each
(measured side by side in ``benchmarks/urdf_kinetics.py`` and ``benchmarks/control_step.py``).

* :func:`factor_jacobian`: a column-pivoted Householder QR of ``J^T`` (m x n Jacobian,
  n >= m), which gives ``J+ = Q1 R^-T P^T`` and, for n = m + 1, the oriented unit null vector
  ``u`` (the last column of ``Q``, signed so that ``det([u^T; J]) > 0``: the orientation of
  the generalized cross product, docs/theory.md), and the singular values of ``J`` (those of
  ``R``) by one-sided Jacobi rotations of the rows of ``R``, for the singularity measure
  ``s_min / s_max``;
* :func:`kinetic_terms`: ``c(q, u)`` (8), ``kappa = -J+ Jdot u`` (12)/(13), ``t_i = H kappa``
  (15), ``t = t_i + c`` (17), the dot products of the indicator (24) and of ``k``, the
  max-speed bounds of :func:`selfmotion.pointwise.speed_limits.max_speed` and the position-limit check;
* :func:`redundancy_one_step`: one step of the r = 1 acceleration-level schemes of
  :mod:`selfmotion.controllers.paper_schemes` (task feedback, minimum-norm particular
  solution, the homogeneous part of each law, the computed torque);
* :func:`impedance_step` and :func:`operational_space_step`: the torque laws of
  :mod:`selfmotion.controllers.impedance` and :mod:`selfmotion.controllers.operational_space`
  (Cholesky factorizations of ``H``, ``J H^-1 J^T`` or ``J J^T + lambda^2 I``).

The kernels check the sizes of the work arrays they write (numba does not check
indices), and a kernel never returns a wrong number for a matrix it cannot factor: it returns a
status (a failed Cholesky factorization, Jacobi rotations that did not converge, the
singular values for the caller's rank test), and the caller takes its NumPy/LAPACK
path, which decides and raises the documented errors.

Batched variants loop over the leading axis inside the compiled code. Each is tested
against NumPy/LAPACK (tests/test_kernels.py). The kernels are compiled once per machine
and cached next to this file (numba ``cache=True``; a read-only install caches in numba's
user cache folder); the first call on a fresh install compiles them, a few seconds.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from .typing import Array

#: Jacobi rotations stop when every pair of columns is orthogonal to this relative tolerance.
_ORTHOGONALITY = 1e-15
_ORTHOGONALITY_SQUARED = _ORTHOGONALITY * _ORTHOGONALITY
#: More sweeps than this means no convergence (quadratic convergence takes about 5-8 for 7 columns).
MAX_SWEEPS = 60

_jit = njit(cache=True, error_model="numpy", nogil=True)


@_jit
def _jacobi_rows(X: Array, s: Array) -> int:
    """One-sided (Hestenes) Jacobi: rotate pairs of rows of ``X`` (m x cols) in place until they are
    orthogonal to :data:`_ORTHOGONALITY` (relative); ``s`` (m,) <- their norms, the singular values of ``X``.

    Rows rather than columns: contiguous in memory. The squared norms are kept up to date
    by the rotation formulas within a sweep and recomputed at the start of each.
    Returns the number of sweeps, or -1 without convergence.
    """
    m, cols = X.shape
    norms = np.empty(m)
    for sweep in range(MAX_SWEEPS):
        for i in range(m):
            total = 0.0
            for k in range(cols):
                total += X[i, k] * X[i, k]
            norms[i] = total
        rotated = False
        for i in range(m - 1):
            xi = X[i]
            for j in range(i + 1, m):
                xj = X[j]
                gamma = 0.0
                for k in range(cols):
                    gamma += xi[k] * xj[k]
                alpha = norms[i]
                beta = norms[j]
                if gamma * gamma <= _ORTHOGONALITY_SQUARED * (alpha * beta):
                    continue
                rotated = True
                zeta = (beta - alpha) / (2.0 * gamma)
                t = math.copysign(1.0, zeta) / (abs(zeta) + math.sqrt(1.0 + zeta * zeta))
                c = 1.0 / math.sqrt(1.0 + t * t)
                sn = c * t
                for k in range(cols):
                    x = xi[k]
                    y = xj[k]
                    xi[k] = c * x - sn * y
                    xj[k] = sn * x + c * y
                norms[i] = alpha - t * gamma
                norms[j] = beta + t * gamma
        if not rotated:
            for i in range(m):
                s[i] = math.sqrt(norms[i])
            return sweep + 1
    return -1


@_jit
def _determinant_sign(M: Array) -> float:
    """Sign of ``det M`` (square; overwritten) by Gaussian elimination with partial pivoting: +1, -1 or 0."""
    n = M.shape[0]
    sign = 1.0
    for col in range(n):
        pivot = col
        best = abs(M[col, col])
        for row in range(col + 1, n):
            if abs(M[row, col]) > best:
                best = abs(M[row, col])
                pivot = row
        if best == 0.0:
            return 0.0
        if pivot != col:
            sign = -sign
            for k in range(n):
                x = M[col, k]
                M[col, k] = M[pivot, k]
                M[pivot, k] = x
        if M[col, col] < 0.0:
            sign = -sign
        for row in range(col + 1, n):
            factor = M[row, col] / M[col, col]
            if factor != 0.0:
                for k in range(col, n):
                    M[row, k] -= factor * M[col, k]
    return sign


@_jit
def _householder_qr(A: Array, tau: Array, order: NDArray[np.int64]) -> None:
    """Column-pivoted Householder QR in place, LAPACK's ``dgeqp3`` layout: ``A P = H_0 ... H_{m-1} [R; 0]``.

    ``A`` (n x m, n >= m) <- R on and above the diagonal, the reflectors' vectors below it
    (unit first entry implied), ``H_k = I - tau_k v_k v_k^T``; ``order`` (m,) <- the columns
    of the original ``A`` in pivot order (``A[:, order]`` = ``Q R``). Pivoting by the largest
    remaining column norm makes ``R^T`` nearly column-orthogonal, so Jacobi needs few sweeps.
    """
    n, m = A.shape
    for k in range(m):
        order[k] = k
    for k in range(m):
        best = -1.0
        pivot = k
        for c in range(k, m):
            total = 0.0
            for r in range(k, n):
                total += A[r, c] * A[r, c]
            if total > best:
                best = total
                pivot = c
        if pivot != k:
            for r in range(n):
                x = A[r, k]
                A[r, k] = A[r, pivot]
                A[r, pivot] = x
            swap = order[k]
            order[k] = order[pivot]
            order[pivot] = swap
        alpha = A[k, k]
        sigma = 0.0
        for r in range(k + 1, n):
            sigma += A[r, k] * A[r, k]
        if sigma == 0.0:
            tau[k] = 0.0
            continue
        beta = -math.copysign(math.sqrt(alpha * alpha + sigma), alpha)
        tau[k] = (beta - alpha) / beta
        scale = 1.0 / (alpha - beta)
        for r in range(k + 1, n):
            A[r, k] *= scale
        A[k, k] = beta
        for c in range(k + 1, m):
            dot = A[k, c]
            for r in range(k + 1, n):
                dot += A[r, k] * A[r, c]
            dot *= tau[k]
            A[k, c] -= dot
            for r in range(k + 1, n):
                A[r, c] -= dot * A[r, k]


@_jit
def _apply_q(A: Array, tau: Array, w: Array) -> None:
    """``w <- H_0 ... H_{m-1} w`` (n,) with the reflectors stored in ``A`` by :func:`_householder_qr`."""
    n, m = A.shape
    for k in range(m - 1, -1, -1):
        if tau[k] == 0.0:
            continue
        dot = w[k]
        for r in range(k + 1, n):
            dot += A[r, k] * w[r]
        dot *= tau[k]
        w[k] -= dot
        for r in range(k + 1, n):
            w[r] -= dot * A[r, k]


@_jit
def _minimum_norm(F: Array, b: Array, out: Array) -> None:
    """``out <- J+ b`` (n,) from the factors ``F`` of :func:`factor_jacobian`.

    ``J^T P = Q1 R`` gives ``J+ = Q1 R^-T P^T``: permute ``b``, forward substitution with
    ``R^T``, then ``Q``.
    """
    n = F.shape[0] - 2
    m = F.shape[1]
    A = F[:n]
    order = F[n + 1]
    for i in range(m):
        total = b[int(order[i])]
        for k in range(i):
            total -= A[k, i] * out[k]
        out[i] = total / A[i, i]
    for i in range(m, n):
        out[i] = 0.0
    _apply_q(A, F[n], out)


@_jit
def _symmetric_product(H: Array, x: Array, out: Array) -> None:
    """``out <- H x`` with ``H`` read from its upper triangle."""
    n = x.shape[0]
    for i in range(n):
        total = 0.0
        for j in range(n):
            total += (H[i, j] if i <= j else H[j, i]) * x[j]
        out[i] = total


@_jit
def factor_jacobian(J: Array, F: Array, u: Array) -> tuple[float, float, int]:
    """Factor the Jacobian ``J`` (m x n, n >= m) in one compiled call.

    ``F`` (n + 2, m) <- the pivoted QR of ``J^T`` (rows :n, the layout of :func:`_householder_qr`;
    row n its ``tau``; row n + 1 its column order), for ``J+`` (:func:`_minimum_norm`); ``u``
    (n,) <- the oriented unit null vector (n = m + 1): the last column of the full ``Q``
    (orthogonal to the range of ``J^T``), signed so that ``det([u^T; J]) > 0``. Returns
    ``(s_min, s_max, sweeps)``: the singular values of ``J`` are those of ``R^T``, from
    :func:`_jacobi_rows`; ``sweeps`` is -1 where the rotations did not converge (then
    ``s_min``, ``s_max`` are not to be used; ``F`` and ``u``, from the QR, still are).
    """
    m, n = J.shape
    if F.shape[0] < n + 2 or F.shape[1] < m or u.shape[0] < n or n < m:
        raise ValueError("factor_jacobian: work arrays too small (factors (n + 2, m), u (n,)) or J is tall")
    A = F[:n]
    for i in range(m):
        for k in range(n):
            A[k, i] = J[i, k]
    order = np.empty(m, dtype=np.int64)
    _householder_qr(A, F[n], order)
    for i in range(m):
        F[n + 1, i] = order[i]
    X = np.zeros((m, m))  # rows of R: the columns of R^T
    for i in range(m):
        for j in range(i, m):
            X[i, j] = A[i, j]
    s = np.zeros(m)
    sweeps = _jacobi_rows(X, s)
    largest = 0.0
    smallest = math.inf
    for i in range(m):
        largest = max(largest, s[i])
        smallest = min(smallest, s[i])
    if n != m + 1:
        return smallest, largest, sweeps
    for r in range(n):
        u[r] = 0.0
    u[n - 1] = 1.0
    _apply_q(A, F[n], u)
    augmented = np.empty((n, n))
    for r in range(n):
        augmented[0, r] = u[r]
        for i in range(m):
            augmented[i + 1, r] = J[i, r]
    if _determinant_sign(augmented) < 0.0:
        for r in range(n):
            u[r] = -u[r]
    return smallest, largest, sweeps


@_jit
def _factor_batch(J: Array, factors: Array, u: Array, measure: Array) -> None:
    for b in range(J.shape[0]):
        smallest, largest, sweeps = factor_jacobian(J[b], factors[b], u[b])
        if sweeps < 0:
            measure[b] = math.nan
        else:
            measure[b] = smallest / largest if largest > 0.0 else 0.0


def factor_jacobians(J: Array) -> tuple[Array, Array, Array]:
    """:func:`factor_jacobian` over a batch ``J`` (B, m, n): ``(factors (B, n + 2, m), u (B, n), measure (B,))``,
    ``measure = s_min / s_max`` (0 where ``s_max = 0``; NaN where the rotations did not converge: the
    factors and ``u``, from the QR, are still valid, and the caller takes the measure from LAPACK)."""
    size, m, n = J.shape
    factors, u, measure = np.empty((size, n + 2, m)), np.empty((size, n)), np.empty(size)
    _factor_batch(J, factors, u, measure)
    return factors, u, measure


@_jit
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
    _minimum_norm(factors, bias, kappa)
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


@_jit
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


#: Laws of :func:`redundancy_one_step` (the r = 1 schemes of selfmotion.controllers.paper_schemes).
LAW_CODES = {"pseudoinverse": 0, "torque-min": 1, "stabilized": 2, "null-space-damping": 3,
             "inertia-weighted": 4}


@_jit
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
    _minimum_norm(factors, required, qdd)
    if law == 4 and not _inertia_weighted(J, H, required, u, qdd):
        return smallest, largest, -1
    _symmetric_product(H, qdd, tau)
    for i in range(n):
        tau[i] += nonlinear[i]
    if law == 0 or law == 4:
        return smallest, largest, sweeps
    hu = out[2]
    _symmetric_product(H, u, hu)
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
@_jit
def _cholesky(A: Array, L: Array) -> bool:
    """Lower Cholesky factor ``L`` of the symmetric ``A`` (read from its upper triangle); False where ``A``
    is not numerically positive definite (a pivot at or below 0, or not finite)."""
    n = A.shape[0]
    for j in range(n):
        total = A[j, j]
        for k in range(j):
            total -= L[j, k] * L[j, k]
        if not total > 0.0:
            return False
        pivot = math.sqrt(total)
        L[j, j] = pivot
        for i in range(j + 1, n):
            total = A[j, i]
            for k in range(j):
                total -= L[i, k] * L[j, k]
            L[i, j] = total / pivot
        for i in range(j):
            L[i, j] = 0.0
    return True


@_jit
def _cholesky_solve(L: Array, b: Array, out: Array) -> None:
    """``out <- A^-1 b`` from the factor of :func:`_cholesky` (``out`` may be ``b``)."""
    n = L.shape[0]
    for i in range(n):
        total = b[i]
        for k in range(i):
            total -= L[i, k] * out[k]
        out[i] = total / L[i, i]
    for i in range(n - 1, -1, -1):
        total = out[i]
        for k in range(i + 1, n):
            total -= L[k, i] * out[k]
        out[i] = total / L[i, i]


@_jit
def _upper_product(A: Array, B: Array, shift: float, G: Array) -> None:
    """The upper triangle of ``G <- A B + shift I`` (m x m, for a symmetric product such as ``J H^-1 J^T``)."""
    m, inner = A.shape
    for i in range(m):
        for j in range(i, m):
            total = 0.0
            for k in range(inner):
                total += A[i, k] * B[k, j]
            G[i, j] = total + (shift if i == j else 0.0)


@_jit
def _task_space_inertia(J: Array, L: Array, W: Array, M: Array) -> bool:
    """From ``L``, the Cholesky factor of ``H``: ``W <- H^-1 J^T`` (n x m) and ``M`` <- the Cholesky factor
    of ``J H^-1 J^T`` (the inverse of the task-space inertia ``Lambda``); False where that is not positive
    definite (``J`` lost rank)."""
    m, n = J.shape
    column = np.empty(n)
    for c in range(m):
        for r in range(n):
            column[r] = J[c, r]
        _cholesky_solve(L, column, column)
        for r in range(n):
            W[r, c] = column[r]
    G = np.empty((m, m))
    _upper_product(J, W, 0.0, G)
    return _cholesky(G, M)


@_jit
def _inertia_weighted(J: Array, H: Array, required: Array, u: Array, qdd: Array) -> bool:
    """``qdd <- qdd + u u^T (H^-1 J^T (J H^-1 J^T)^-1 required - qdd)`` (the inertia-weighted solution's
    null-space part added to the particular ``qdd``); False where a Cholesky factorization fails."""
    m, n = J.shape
    L, W, M = np.empty((n, n)), np.empty((n, m)), np.empty((m, m))
    if not (_cholesky(H, L) and _task_space_inertia(J, L, W, M)):
        return False
    y = np.empty(m)
    _cholesky_solve(M, required, y)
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


@_jit
def _forward_acceleration(H: Array, tau: Array, nonlinear: Array, qdd: Array) -> bool:
    """``qdd <- H^-1 (tau - nonlinear)`` by Cholesky; False where ``H`` is not positive definite."""
    n = tau.shape[0]
    L = np.empty((n, n))
    if not _cholesky(H, L):
        return False
    for i in range(n):
        qdd[i] = tau[i] - nonlinear[i]
    _cholesky_solve(L, qdd, qdd)
    return True


@_jit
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
    _upper_product(J, J.T, lambda_squared, G)
    L = np.empty((m, m))
    if not _cholesky(G, L):
        return 1
    _cholesky_solve(L, projected, projected)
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


@_jit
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
    if not _cholesky(H, L):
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
    _cholesky_solve(M, commanded, commanded)
    tau = out[0]
    for j in range(n):
        total = posture_torque[j] + (gravity[j] if add_gravity else 0.0)
        for i in range(m):
            total += J[i, j] * commanded[i]
        tau[j] = total
    qdd = out[1]
    for i in range(n):
        qdd[i] = tau[i] - nonlinear[i]
    _cholesky_solve(L, qdd, qdd)
    return 0


#: The QR building blocks, public for the continuation's kernels (:mod:`selfmotion.step_kernels`):
#: the pivoted Householder QR, applying its ``Q``, the sign of a determinant and ``J+ b`` from the factors.
householder_qr = _householder_qr
apply_q = _apply_q
determinant_sign = _determinant_sign
minimum_norm = _minimum_norm

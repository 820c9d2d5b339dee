"""Compiled linear algebra of the fast paths (numba): one call where NumPy needs about fifteen.

For a 6 x 7 Jacobian the factorizations cost a few hundred floating-point operations,
while each NumPy or LAPACK wrapper call costs about a microsecond: the kinetics of one
Panda configuration took about 40 us in NumPy, of which Pinocchio's terms are 6 us.
These kernels do the arithmetic between the Pinocchio calls in one compiled call each
(measured side by side in ``benchmarks/urdf_kinetics.py`` and ``benchmarks/control_step.py``).

This module is the linear-algebra layer; the kernels built on it live with their layer:
:mod:`selfmotion.pointwise.kinetic_kernels` (the self-motion kinetics at one configuration)
and :mod:`selfmotion.controllers.law_kernels` (one control step of the compiled laws).

* :func:`factor_jacobian`: a column-pivoted Householder QR of ``J^T`` (m x n Jacobian,
  n >= m), which gives ``J+ = Q1 R^-T P^T`` and, for n = m + 1, the oriented unit null vector
  ``u`` (the last column of ``Q``, signed so that ``det([u^T; J]) > 0``: the orientation of
  the generalized cross product, docs/theory.md), and the singular values of ``J`` (those of
  ``R``) by one-sided Jacobi rotations of the rows of ``R``, for the singularity measure
  ``s_min / s_max``;
* ``cholesky``, ``cholesky_solve``, ``upper_product``: the Cholesky building blocks
  of the laws that factor ``H``, ``J H^-1 J^T`` or ``J J^T + lambda^2 I``.

The kernels check the sizes of the work arrays they write (numba does not check
indices), and a kernel never returns a wrong number for a matrix it cannot factor: it returns a
status (a failed Cholesky factorization, Jacobi rotations that did not converge, the
singular values for the caller's rank test), and the caller takes its NumPy/LAPACK
path, which decides and raises the documented errors.

Batched variants loop over the leading axis inside the compiled code. Each is tested
against NumPy/LAPACK (tests/kinematics/test_linalg_kernels.py). The kernels are compiled once per machine
and cached next to their file (numba ``cache=True``; a read-only install caches in numba's
user cache folder); the first call on a fresh install compiles them, a few seconds.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from ..typing import Array

#: Jacobi rotations stop when every pair of columns is orthogonal to this relative tolerance.
_ORTHOGONALITY = 1e-15
_ORTHOGONALITY_SQUARED = _ORTHOGONALITY * _ORTHOGONALITY
#: More sweeps than this means no convergence (quadratic convergence takes about 5-8 for 7 columns).
MAX_SWEEPS = 60

#: The decorator of every compiled kernel: cached per machine, NumPy's float semantics, no GIL held.
jit = njit(cache=True, error_model="numpy", nogil=True)


@jit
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


@jit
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


@jit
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


@jit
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


@jit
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


@jit
def _symmetric_product(H: Array, x: Array, out: Array) -> None:
    """``out <- H x`` with ``H`` read from its upper triangle."""
    n = x.shape[0]
    for i in range(n):
        total = 0.0
        for j in range(n):
            total += (H[i, j] if i <= j else H[j, i]) * x[j]
        out[i] = total


@jit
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


@jit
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


@jit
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


@jit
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


@jit
def _upper_product(A: Array, B: Array, shift: float, G: Array) -> None:
    """The upper triangle of ``G <- A B + shift I`` (m x m, for a symmetric product such as ``J H^-1 J^T``)."""
    m, inner = A.shape
    for i in range(m):
        for j in range(i, m):
            total = 0.0
            for k in range(inner):
                total += A[i, k] * B[k, j]
            G[i, j] = total + (shift if i == j else 0.0)


@jit
def _task_inertia_inverse(L: Array, J: Array, W: Array, G: Array) -> None:
    """``W <- H^-1 J^T`` (n x m) from the Cholesky factor ``L`` of ``H``, and ``G <- J W`` (m x m, both
    triangles as computed): the inverse task-space inertia ``J H^-1 J^T`` of the operational-space laws."""
    m, n = J.shape
    column = np.empty(n)
    for c in range(m):
        for r in range(n):
            column[r] = J[c, r]
        _cholesky_solve(L, column, column)
        for r in range(n):
            W[r, c] = column[r]
    for i in range(m):
        for j in range(m):
            total = 0.0
            for k in range(n):
                total += J[i, k] * W[k, j]
            G[i, j] = total


#: The building blocks, public for the kernels of the other layers (:mod:`selfmotion.curves.step_kernels`,
#: :mod:`selfmotion.pointwise.kinetic_kernels`, :mod:`selfmotion.controllers.law_kernels`): the pivoted
#: Householder QR, applying its ``Q``, the sign of a determinant, ``J+ b`` from the factors, ``H x`` from the
#: upper triangle, the Cholesky factorization, its solve, ``A B^T + shift I`` and ``H^-1 J^T``, ``J H^-1 J^T``.
householder_qr = _householder_qr
apply_q = _apply_q
determinant_sign = _determinant_sign
minimum_norm = _minimum_norm
symmetric_product = _symmetric_product
cholesky = _cholesky
cholesky_solve = _cholesky_solve
upper_product = _upper_product
task_inertia_inverse = _task_inertia_inverse

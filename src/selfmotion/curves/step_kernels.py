"""Compiled kernels of the continuation's step for any m x (m + 1) Jacobian (numba).

The predictor-corrector step of :mod:`selfmotion.curves.step` needs, at
every Runge-Kutta stage, the unit null vector of ``J`` oriented along the
previous stage's, and at every Newton step ``J+ e``. Both come from the
column-pivoted Householder QR of ``J^T`` that :func:`selfmotion.kinematics.linalg_kernels.factor_jacobian`
computes (the same arithmetic, so the same vectors to the last bit), without its
Jacobi rotations for the singular values, which the step does not need:

* :func:`oriented_null_direction`: ``u``, the last column of ``Q``, signed so that
  ``det([u^T; J]) > 0`` (the convention, docs/theory.md), then flipped to lie
  along ``reference``; returns the sign of the convention's ``u`` against it;
* :func:`minimum_norm_step`: ``J+ e = Q1 R^-T P^T e``, where ``R`` is well-conditioned
  (``|R_mm| / |R_11|`` at least :data:`QR_CONDITION_FLOOR`); elsewhere the caller
  takes :func:`selfmotion.kinematics.linalg.minimum_norm_solve`, which passes through
  singularities with a rank tolerance.

Tested against :func:`~selfmotion.kinematics.linalg_kernels.factor_jacobian` and NumPy in tests/curves/test_step_kernels.py.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..kinematics.linalg_kernels import apply_q, determinant_sign, householder_qr, minimum_norm
from ..kinematics.linalg import GRAM_CONDITION_LIMIT
from ..typing import Array

_jit = njit(cache=True, error_model="numpy", nogil=True)

#: ``J+ e`` by QR where ``|R_mm| / |R_11|`` is at least this: cond(J) below about 1e4, i.e. ``J J^T``
#: within :data:`selfmotion.kinematics.linalg.GRAM_CONDITION_LIMIT`, the range where :func:`minimum_norm_solve` takes its
#: Cholesky path too.
QR_CONDITION_FLOOR = 1.0 / math.sqrt(GRAM_CONDITION_LIMIT)


@_jit
def _factor(J: Array, F: Array) -> float:
    """``F`` (n + 2, m) <- the pivoted QR of ``J^T`` (the layout of ``factor_jacobian``); returns
    ``min |R_ii| / max |R_ii|`` (0 for a zero ``J``, NaN if ``J`` is not finite)."""
    m, n = J.shape
    if F.shape[0] < n + 2 or F.shape[1] < m or n < m:
        raise ValueError("step kernels: factors must be (n + 2, m) and J wide")
    A = F[:n]
    total = 0.0
    for i in range(m):
        for k in range(n):
            A[k, i] = J[i, k]
            total += J[i, k] * J[i, k]
    if not math.isfinite(total):
        return math.nan
    order = np.empty(m, dtype=np.int64)
    householder_qr(A, F[n], order)
    largest, smallest = 0.0, math.inf
    for i in range(m):
        F[n + 1, i] = order[i]
        largest = max(largest, abs(A[i, i]))
        smallest = min(smallest, abs(A[i, i]))
    return smallest / largest if largest > 0.0 else 0.0


@_jit
def oriented_null_direction(J: Array, reference: Array, F: Array, u: Array) -> float:
    """``u`` (n,) <- the unit null vector of ``J`` (m x (m + 1)) along ``reference``.

    Returns the sign of the convention's ``u`` (``det([u^T; J]) > 0``) against ``reference``,
    +1 or -1, or 0 where ``J`` is rank-deficient or not finite (no direction). ``F`` is scratch.
    """
    m, n = J.shape
    if n != m + 1 or u.shape[0] < n or reference.shape[0] < n:
        raise ValueError("oriented_null_direction: J must be m x (m + 1), u and reference (m + 1,)")
    if not _factor(J, F) > 0.0:
        return 0.0
    A = F[:n]
    for r in range(n):
        u[r] = 0.0
    u[n - 1] = 1.0
    apply_q(A, F[n], u)
    augmented = np.empty((n, n))
    for r in range(n):
        augmented[0, r] = u[r]
        for i in range(m):
            augmented[i + 1, r] = J[i, r]
    convention = determinant_sign(augmented)
    if convention == 0.0:
        return 0.0
    along = 0.0
    for r in range(n):
        along += convention * u[r] * reference[r]
    sign = convention if along >= 0.0 else -convention
    for r in range(n):
        u[r] = sign * u[r]
    return 1.0 if along >= 0.0 else -1.0


@_jit
def minimum_norm_step(J: Array, error: Array, F: Array, out: Array) -> bool:
    """``out`` (n,) <- ``J+ error`` where ``J`` (m x n) is well-conditioned (returns True); False elsewhere
    (``out`` not written: the caller's rank-tolerant path decides). ``F`` is scratch."""
    m, n = J.shape
    if error.shape[0] < m or out.shape[0] < n:
        raise ValueError("minimum_norm_step: error must be (m,), out (n,)")
    if not _factor(J, F) >= QR_CONDITION_FLOOR:
        return False
    minimum_norm(F, error, out)
    return True

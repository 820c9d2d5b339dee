"""Linear algebra of redundancy: pseudoinverse, null space, oriented null vector.

All functions accept a single matrix ``(m, n)`` or a stack ``(..., m, n)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import SingularConfigurationError, redundancy_error, singular_configuration_error
from ..typing import Array


#: Default relative tolerance on singular values: ``s_i <= RANK_TOLERANCE * s_max`` counts as zero
#: when forming ``J+`` and the null basis.
RANK_TOLERANCE = 1e-10

#: Every analysis refuses a configuration whose singularity measure ``s_min / s_max`` of ``J``
#: (:func:`singularity_measure`) is at or below this: the null space changes dimension there.
SINGULARITY_TOLERANCE = 1e-9

#: Above this condition number of ``J J^T`` :func:`minimum_norm_solve` leaves Cholesky for the SVD.
GRAM_CONDITION_LIMIT = 1e8


@dataclass(frozen=True)
class JacobianDecomposition:
    """SVD-based facts about a task Jacobian ``J`` (m x n).

    Attributes:
        pseudoinverse: Moore-Penrose pseudoinverse ``J+`` (n x m), singular
            values below the tolerance treated as zero.
        null_basis: orthonormal basis ``N`` (n x (n - rank)) of the null space of ``J``.
        rank: numerical rank of ``J``.
        singular_values: singular values of ``J``, descending.
    """

    pseudoinverse: Array
    null_basis: Array
    rank: int
    singular_values: Array

    @property
    def projector(self) -> Array:
        """Null-space projector ``I - J+ J = N N^T`` (n x n)."""
        return self.null_basis @ self.null_basis.T


def decompose(jacobian: ArrayLike, tolerance: float = RANK_TOLERANCE) -> JacobianDecomposition:
    """Pseudoinverse, null-space basis and rank of one Jacobian, from one SVD.

    ``tolerance`` is relative to the largest singular value.
    """
    J = np.asarray(jacobian, dtype=float)
    m, n = J.shape
    U, s, Vt = np.linalg.svd(J, full_matrices=True)
    cutoff = tolerance * (s[0] if s.size else 0.0)
    rank = int(np.sum(s > cutoff))
    inverse_s = np.zeros_like(s)
    inverse_s[:rank] = 1.0 / s[:rank]
    pinv = (Vt[: s.size].T * inverse_s) @ U.T
    return JacobianDecomposition(pseudoinverse=pinv, null_basis=Vt[rank:].T.copy(), rank=rank, singular_values=s)


def require_nonsingular(
    decomposition: JacobianDecomposition,
    *,
    arm_name: str | None = None,
    q: ArrayLike | None = None,
    what: str = "there is no unique self-motion direction",
    remedy: str = "move the arm away from the singular configuration",
) -> float:
    """The singularity measure ``s_m / s_1`` of a decomposed m x n ``J`` (m <= n), refused at or below
    :data:`SINGULARITY_TOLERANCE` with :func:`~selfmotion.errors.singular_configuration_error`.

    ``arm_name``, ``q``, ``what`` and ``remedy`` only word the error message.
    """
    s = decomposition.singular_values
    m = decomposition.pseudoinverse.shape[1]
    measure = float(s[m - 1] / s[0]) if s.size >= m and s[0] > 0 else 0.0
    if not measure > SINGULARITY_TOLERANCE:
        raise singular_configuration_error(
            arm_name, None if q is None else np.asarray(q, dtype=float).tolist(), measure, SINGULARITY_TOLERANCE,
            what=what, rank=numerical_rank(s, SINGULARITY_TOLERANCE), task_dimension=m, remedy=remedy,
        )
    return measure


def numerical_rank(singular_values: ArrayLike, tolerance: float = RANK_TOLERANCE) -> int:
    """How many singular values exceed ``tolerance * s_max`` (the same relative test as :func:`decompose`)."""
    s = np.asarray(singular_values, dtype=float)
    return int(np.sum(s > tolerance * s[0])) if s.size else 0


def minimum_norm_solve(jacobian: ArrayLike, rhs: ArrayLike, rank_tolerance: float = RANK_TOLERANCE) -> Array:
    """``J+ b``: the smallest-norm ``x`` with ``J x = b`` (least squares if ``b`` is off the range), one ``J``.

    By Cholesky of the m x m Gram matrix, ``x = J^T (J J^T)^-1 b``, when
    ``J J^T`` is well conditioned (below :data:`GRAM_CONDITION_LIMIT`, judged
    from the Cholesky diagonal); otherwise by the pseudoinverse of
    :func:`decompose` with singular values below ``rank_tolerance * s_max``
    treated as zero (so it also passes through singularities). LAPACK is called
    directly (``dposv``, which also returns the factor): for one small matrix NumPy's wrappers
    cost more than the factorization.
    """
    from scipy.linalg import lapack  # imported on first use: ``import selfmotion`` stays SciPy-free

    J = np.asarray(jacobian, dtype=float)
    b = np.asarray(rhs, dtype=float)
    factor, solution, info = lapack.dposv(J @ J.T, b)
    if info == 0:
        diagonal = factor.diagonal().tolist()  # plain floats: cheaper than NumPy reductions on m values
        # cond(J J^T) ~ (max/min of the Cholesky diagonal)^2.
        if min(diagonal) ** 2 * GRAM_CONDITION_LIMIT > max(diagonal) ** 2:
            return J.T @ solution
    return decompose(J, rank_tolerance).pseudoinverse @ b


def pseudoinverse(matrix: ArrayLike, tolerance: float = RANK_TOLERANCE) -> Array:
    """Moore-Penrose pseudoinverse with an explicit relative rank tolerance (batched)."""
    return np.linalg.pinv(np.asarray(matrix, dtype=float), rcond=tolerance)


def null_space(jacobian: ArrayLike, tolerance: float = RANK_TOLERANCE) -> Array:
    """Orthonormal basis ``N`` (n x r) of the null space of ``J``."""
    return decompose(jacobian, tolerance).null_basis


def null_projector(jacobian: ArrayLike, tolerance: float = RANK_TOLERANCE) -> Array:
    """``I - J+ J`` (n x n), Hermitian and idempotent."""
    return decompose(jacobian, tolerance).projector


def generalized_cross_product(jacobian: ArrayLike) -> Array:
    """``w_i = (-1)^(i+1) det(J with column i deleted)`` (i from 1), batched.

    For an m x (m + 1) Jacobian ``J w = 0`` and ``|w| = sqrt(det(J J^T))``: ``w``
    is smooth in ``q`` and vanishes exactly where ``J`` loses rank. For a 2 x 3
    Jacobian it is the cross product of the two rows.
    """
    J = np.asarray(jacobian, dtype=float)
    m, n = J.shape[-2:]
    if n != m + 1:
        raise redundancy_error("this task", n, m, 1, "the oriented null vector")
    if m == 2:  # closed form of the 2 x 3 case (the paper's arm), no determinant calls
        a0, a1, a2 = J[..., 0, 0], J[..., 0, 1], J[..., 0, 2]
        b0, b1, b2 = J[..., 1, 0], J[..., 1, 1], J[..., 1, 2]
        return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)
    keep, signs = _minor_columns(n)
    # All n minors in one stacked determinant call: (..., m, n) -> (..., n, m, m), column i deleted in slice i.
    return np.linalg.det(J[..., keep].swapaxes(-3, -2)) * signs


@lru_cache(maxsize=None)
def _minor_columns(n: int) -> tuple[NDArray[np.intp], Array]:
    """For each i, the columns left when column i is deleted (n, n - 1), and the signs ``(-1)^i`` (i from 0)."""
    keep = np.array([[j for j in range(n) if j != i] for i in range(n)], dtype=np.intp)
    signs = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    keep.setflags(write=False)  # shared by every call: read-only
    signs.setflags(write=False)
    return keep, signs


def singularity_measure(jacobian: ArrayLike) -> Array:
    """Inverse condition number ``s_min / s_max`` of ``J`` in [0, 1]: 0 exactly at a singularity.

    Dimensionless and scale-free, so one tolerance serves every arm. From the singular values of
    ``J`` itself (batched), accurate to round-off relative to ``s_max``: the eigenvalues of the Gram
    matrix ``J J^T`` would put a floor of ``sqrt(eps) ~ 1.5e-8`` under it. For a 2 x 3 ``J`` (the
    paper's arm) the closed form ``s_1 s_2 / s_1^2 = |row_1 x row_2| / lambda_max(J J^T)``: both
    factors are accurate to round-off, and it costs no SVD.
    """
    J = np.asarray(jacobian, dtype=float)
    m, n = J.shape[-2:]
    if m == 2 and n == 3:
        product = np.linalg.norm(generalized_cross_product(J), axis=-1)  # s_1 s_2 = sqrt(det J J^T)
        a = np.einsum("...k,...k->...", J[..., 0, :], J[..., 0, :])
        c = np.einsum("...k,...k->...", J[..., 1, :], J[..., 1, :])
        b = np.einsum("...k,...k->...", J[..., 0, :], J[..., 1, :])
        largest = 0.5 * (a + c) + np.hypot(0.5 * (a - c), b)  # s_1^2, no cancellation
        numerator = product  # s_min s_max, over s_max^2
    else:
        singular_values = np.linalg.svd(J, compute_uv=False)  # min(m, n) values, descending
        largest = singular_values[..., 0]
        numerator = singular_values[..., -1]
    ratio = np.divide(numerator, largest, out=np.zeros_like(np.asarray(largest, dtype=float)),
                      where=largest > 0)
    return np.asarray(np.clip(ratio, 0.0, 1.0))


def oriented_null_vector_and_measure(
    jacobian: ArrayLike, tolerance: float = SINGULARITY_TOLERANCE, *, arm_name: str | None = None,
    q: ArrayLike | None = None,
) -> tuple[Array, Array | float]:
    """The oriented unit null vector ``u`` (r = 1) and the singularity measure of ``J``, batched
    (the measure is a float for one ``J``, an array for a stack).

    ``u`` is the unit vector along :func:`generalized_cross_product`. For a
    2 x 3 Jacobian it is computed as that cross product; otherwise from one
    SVD (the last right singular vector), its sign fixed by
    ``det([u^T; J]) > 0``, which holds for the generalized cross product
    since ``det([w^T; J]) = |w|^2`` (Laplace expansion along the first row).
    The SVD also gives the measure.

    Raises :class:`SingularConfigurationError` where the measure is at or below ``tolerance``
    (``arm_name`` and ``q`` only name the configuration in its message).
    """
    J = np.asarray(jacobian, dtype=float)
    m, n = J.shape[-2:]
    if n != m + 1:
        raise redundancy_error("this task", n, m, 1, "the oriented null vector")
    if J.ndim == 2 and m != 2:
        return _oriented_null_vector_one(J, tolerance, arm_name, q)
    if m == 2:
        w = generalized_cross_product(J)
        measure = singularity_measure(J)
    else:
        _, singular_values, vt = np.linalg.svd(J, full_matrices=True)
        measure = singular_values[..., -1] / singular_values[..., 0]
        w = vt[..., -1, :]
        augmented = np.concatenate([w[..., None, :], J], axis=-2)
        w = w * np.sign(np.linalg.det(augmented))[..., None]
    singular = ~(measure > tolerance)
    if np.any(singular):
        raise _first_singular(J, measure, singular, tolerance, arm_name, q)
    return w / np.linalg.norm(w, axis=-1, keepdims=True), measure


def _first_singular(
    J: Array, measure: Array, singular: NDArray[np.bool_], tolerance: float, arm_name: str | None,
    q: ArrayLike | None,
) -> SingularConfigurationError:
    """The error for the first refused Jacobian of a (possibly batched) ``J``."""
    index = tuple(int(i) for i in np.argwhere(np.atleast_1d(singular))[0]) if J.ndim > 2 else ()
    q_one = None if q is None else np.asarray(q, dtype=float)[index].tolist()
    return singular_configuration_error(
        arm_name, q_one, float(np.asarray(measure)[index]), tolerance,
        rank=numerical_rank(np.linalg.svd(J[index], compute_uv=False), tolerance), task_dimension=J.shape[-2],
        batch_index=None if not index else (index[0] if len(index) == 1 else index),
    )


def _oriented_null_vector_one(
    J: Array, tolerance: float, arm_name: str | None, q: ArrayLike | None
) -> tuple[Array, float]:
    """One m x (m + 1) Jacobian: the SVD's last right singular vector (already unit), signed by det([u^T; J]).

    LAPACK is called directly (``dgesdd``, ``dgetrf``): for one small matrix
    NumPy's wrappers cost more than the factorizations.
    """
    from scipy.linalg import lapack

    m, n = J.shape
    _, singular_values, vt, info = lapack.dgesdd(J)
    if info != 0:  # LAPACK did not converge: NumPy's SVD raises a clear LinAlgError instead
        _, singular_values, vt = np.linalg.svd(J)
    measure = float(singular_values[-1] / singular_values[0])
    if not measure > tolerance:
        raise singular_configuration_error(
            arm_name, None if q is None else np.asarray(q, dtype=float).tolist(), measure, tolerance,
            rank=numerical_rank(singular_values, tolerance), task_dimension=m,
        )
    u = vt[-1]
    augmented = np.empty((n, n))
    augmented[0] = u
    augmented[1:] = J
    lu, pivots, _ = lapack.dgetrf(augmented)
    swaps = int(np.count_nonzero(pivots != np.arange(n)))
    negative = int(np.count_nonzero(np.diagonal(lu) < 0))
    return (u if (swaps + negative) % 2 == 0 else -u), measure


def oriented_null_vector(jacobian: ArrayLike, tolerance: float = SINGULARITY_TOLERANCE) -> Array:
    """The unit null vector ``u`` for r = 1, oriented by :func:`generalized_cross_product`.

    "+" along a self-motion curve always means along this ``u``.
    Raises :class:`SingularConfigurationError` where ``J`` has lost rank
    (singularity measure at or below ``tolerance``); batched input reports the first such index.
    """
    return oriented_null_vector_and_measure(jacobian, tolerance)[0]


def torque_minimizing_inverse(inertia: ArrayLike, null_basis: ArrayLike) -> Array:
    """Exact ``[H (I - J+ J)]+ = N (N^T H^2 N)^-1 N^T H`` (beyond the paper; (22) for r = 1).

    From the full-rank factorization ``H N N^T = (H N)(N^T)``. A plain ``pinv``
    of the rank-r matrix ``H N N^T`` would invert its round-off singular values.
    Batched over leading axes of ``inertia`` and ``null_basis``.
    """
    H = np.asarray(inertia, dtype=float)
    N = np.asarray(null_basis, dtype=float)
    HN = H @ N
    gram = np.swapaxes(HN, -1, -2) @ HN  # N^T H^2 N, r x r, SPD
    return N @ np.linalg.solve(gram, np.swapaxes(HN, -1, -2))

"""Redundancy resolution: joint velocities and accelerations that perform a task.

Velocity level (kinematics, docs/theory.md (1)-(4)):

* :func:`pseudoinverse_velocity`: ``qd = J+ xd + (I - J+ J) phi`` (2).
* :func:`task_priority_velocity`: ``qd = J+ xd + [J2 (I - J+ J)]+ (xd2 - J2 J+ xd)`` (3)/(4).

Acceleration level (dynamics, (5)-(11)); every solution satisfies the task
acceleration ``J qdd + Jdot qd = xdd`` (5) and differs only in its
homogeneous (null-space) part:

* :func:`pseudoinverse_acceleration` / :func:`minimum_norm_acceleration`:
  ``qdd = J+ (xdd - Jdot qd) + (I - J+ J) psi`` (6); ``psi = 0`` minimizes
  ``|qdd|`` and needs the torque ``tau_bar`` (9).
* :func:`torque_minimizing_acceleration`: Hollerbach & Suh (10)/(11),
  minimizes ``|tau|``.
* :func:`inertia_weighted_acceleration`: dynamically consistent inverse,
  minimizes ``qdd^T H qdd``.
* :func:`stabilized_torque_minimizing_acceleration`: the paper's remedy, torque
  minimization only where (19)/(20) say it does not speed the self-motion up.
* :func:`null_space_damping_acceleration`: torque minimization plus a
  damping of the homogeneous velocity.

:func:`acceleration_scheme` returns these by name for the simulator.

Units: ``q`` rad (m for prismatic joints), ``qd`` rad/s, ``qdd`` rad/s^2,
``xd`` / ``xdd`` the task's units per s / per s^2 (m/s, m/s^2 for positions;
rad/s, rad/s^2 for orientation rows), torques N m.

The pseudoinverse of the rank-deficient ``H (I - J+ J)`` is never formed by a
generic ``pinv`` (it would invert round-off); it comes from the exact closed
form :func:`selfmotion.kinematics.linalg.torque_minimizing_inverse`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInputError
from .linalg import RANK_TOLERANCE, JacobianDecomposition, decompose, require_nonsingular, torque_minimizing_inverse
from ..validation import as_vector
from ..typing import Array
from ..robots.base import Arm


__all__ = [
    "AccelerationSolution", "PrioritizedVelocity", "AccelerationScheme", "SCHEMES",
    "pseudoinverse_velocity", "task_priority_velocity",
    "pseudoinverse_acceleration", "minimum_norm_acceleration", "torque_minimizing_acceleration",
    "inertia_weighted_pseudoinverse", "inertia_weighted_acceleration",
    "stabilized_torque_minimizing_acceleration", "null_space_damping_acceleration",
    "acceleration_scheme",
]


# -- results -------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class PrioritizedVelocity:
    """Result of :func:`task_priority_velocity`.

    Attributes:
        velocity: joint velocity ``qd`` (n,), rad/s; ``J qd = xd`` exactly.
        secondary_error: ``J2 qd - xd2``, zero when the secondary task is
            compatible with the primary one (secondary units per s).
        secondary_rank: rank of ``J2 (I - J+ J)``: how many secondary
            coordinates the redundancy can still control.
        rank: rank of the primary Jacobian ``J`` (= m).
    """

    velocity: Array
    secondary_error: Array
    secondary_rank: int
    rank: int


@dataclass(frozen=True, eq=False)
class AccelerationSolution:
    """A joint acceleration that performs the task, and the torque it needs.

    Attributes:
        scheme: name of the scheme that produced it.
        acceleration: joint acceleration ``qdd`` (n,), rad/s^2, with
            ``J qdd + Jdot qd = xdd`` (5).
        torque: ``tau = H qdd + c + g`` (7) of that acceleration, N m.
        homogeneous_acceleration: its null-space part ``(I - J+ J) qdd``,
            rad/s^2 (zero for the minimum-norm solution).
        minimum_norm_acceleration: ``J+ (xdd - Jdot qd)``, rad/s^2 ((6), psi = 0).
        minimum_norm_torque: ``tau_bar = H J+ (xdd - Jdot qd) + c + g`` (9), N m.
        rank: rank of the task Jacobian (always m: a lower rank raises).
    """

    scheme: str
    acceleration: Array
    torque: Array
    homogeneous_acceleration: Array
    minimum_norm_acceleration: Array
    minimum_norm_torque: Array
    rank: int


class AccelerationScheme(Protocol):
    """``scheme(arm, q, qd, xdd) -> AccelerationSolution``."""

    def __call__(self, arm: Arm, q: ArrayLike, qd: ArrayLike, xdd: ArrayLike) -> AccelerationSolution: ...


# -- shared terms --------------------------------------------------------------
def _full_rank_decomposition(arm: Arm, q: Array) -> tuple[Array, JacobianDecomposition]:
    """``J(q)`` and its SVD facts; raises where ``J`` has lost rank (``J+`` would be meaningless)."""
    J = np.asarray(arm.jacobian(q), dtype=float)
    decomposition = decompose(J)
    require_nonsingular(decomposition, arm_name=getattr(arm, "name", None), q=q,
                        what="the task cannot be performed in every direction here",
                        remedy="start from (or steer to) a configuration away from the singularity")
    return J, decomposition


@dataclass(frozen=True, eq=False)
class _Terms:
    """Everything the acceleration schemes share at one state, computed once."""

    q: Array
    qd: Array
    jacobian: Array
    required: Array  # xdd - Jdot qd, task units / s^2
    decomposition: JacobianDecomposition
    inertia: Array
    nonlinear: Array  # c + g, N m
    particular: Array  # J+ (xdd - Jdot qd), rad/s^2
    minimum_norm_torque: Array  # tau_bar (9), N m

    def solution(self, scheme: str, homogeneous: Array) -> AccelerationSolution:
        acceleration = self.particular + homogeneous
        return AccelerationSolution(
            scheme=scheme,
            acceleration=acceleration,
            torque=self.inertia @ acceleration + self.nonlinear,
            homogeneous_acceleration=homogeneous,
            minimum_norm_acceleration=self.particular,
            minimum_norm_torque=self.minimum_norm_torque,
            rank=self.decomposition.rank,
        )

    def torque_minimizing_homogeneous(self) -> Array:
        """``-[H (I - J+ J)]+ tau_bar`` ((10), (18)), by the exact closed form."""
        N = self.decomposition.null_basis
        if N.shape[1] == 0:  # no redundancy: nothing to choose
            return np.zeros_like(self.particular)
        return -torque_minimizing_inverse(self.inertia, N) @ self.minimum_norm_torque


def _terms(arm: Arm, q: ArrayLike, qd: ArrayLike, xdd: ArrayLike) -> _Terms:
    q = as_vector(q, arm.n, "q")
    qd = as_vector(qd, arm.n, "qd")
    xdd = as_vector(xdd, arm.m, "xdd")
    J, decomposition = _full_rank_decomposition(arm, q)
    H = np.asarray(arm.inertia(q), dtype=float)
    nonlinear = np.asarray(arm.coriolis(q, qd), dtype=float) + np.asarray(arm.gravity(q), dtype=float)
    required = xdd - np.asarray(arm.bias_acceleration(q, qd), dtype=float)
    particular = decomposition.pseudoinverse @ required
    return _Terms(q, qd, J, required, decomposition, H, nonlinear, particular, H @ particular + nonlinear)


def _optional_vector(value: ArrayLike | None, size: int, name: str) -> Array:
    return np.zeros(size) if value is None else as_vector(value, size, name)


# -- velocity level --------------------------------------------------------------
def pseudoinverse_velocity(arm: Arm, q: ArrayLike, xd: ArrayLike, phi: ArrayLike | None = None) -> Array:
    """``qd = J+ xd + (I - J+ J) phi`` (2), rad/s.

    The first term is the minimum-norm joint velocity that produces the task
    velocity ``xd``; the second, the homogeneous velocity, moves no task
    coordinate. ``phi`` (n,), rad/s, is any joint velocity (default 0: the
    minimum-norm solution, which minimizes ``|qd|``).
    """
    q = as_vector(q, arm.n, "q")
    xd = as_vector(xd, arm.m, "xd")
    phi = _optional_vector(phi, arm.n, "phi")
    _, decomposition = _full_rank_decomposition(arm, q)
    return decomposition.pseudoinverse @ xd + decomposition.projector @ phi


def task_priority_velocity(
    arm: Arm,
    q: ArrayLike,
    xd: ArrayLike,
    secondary_jacobian: ArrayLike,
    secondary_velocity: ArrayLike,
    tolerance: float = RANK_TOLERANCE,
) -> PrioritizedVelocity:
    """Task-priority redundancy resolution (3)/(4), rad/s:

        qd = J+ xd + [J2 (I - J+ J)]+ (xd2 - J2 J+ xd)

    The primary task ``J qd = xd`` holds exactly; the secondary task
    ``J2 qd = xd2`` (``J2`` k x n, ``xd2`` (k,)) is met in the least-squares
    sense with the smallest homogeneous velocity. With ``N`` an orthonormal
    null basis, ``J2 (I - J+ J) = (J2 N) N^T`` and since ``N^T`` has
    orthonormal rows ``[J2 N N^T]+ = N (J2 N)+``: only the small ``k x r``
    matrix ``J2 N`` is inverted, with singular values below ``tolerance * |J2|``
    treated as zero (an algorithmic singularity is reported as
    ``secondary_rank`` rather than inverted).
    """
    q = as_vector(q, arm.n, "q")
    xd = as_vector(xd, arm.m, "xd")
    J2 = np.asarray(secondary_jacobian, dtype=float)
    if J2.ndim == 1:
        J2 = J2[None, :]
    if J2.ndim != 2 or J2.shape[1] != arm.n:
        raise InvalidInputError(
            f"the secondary Jacobian must have {arm.n} columns (one per joint), got shape {np.shape(secondary_jacobian)}"
        )
    if not np.all(np.isfinite(J2)):
        raise InvalidInputError("the secondary Jacobian contains NaN or infinite values")
    xd2 = as_vector(secondary_velocity, J2.shape[0], "secondary velocity")
    _, decomposition = _full_rank_decomposition(arm, q)
    primary = decomposition.pseudoinverse @ xd
    restricted = J2 @ decomposition.null_basis  # J2 N, k x r
    if restricted.size:
        U, s, Vt = np.linalg.svd(restricted, full_matrices=False)
        # Relative to J2 itself: J2 N is exactly zero when J2 only sees task directions.
        scale = max(float(np.linalg.norm(J2, 2)), np.finfo(float).tiny)
        secondary_rank = int(np.sum(s > tolerance * scale))
        coefficients = Vt[:secondary_rank].T @ ((U[:, :secondary_rank].T @ (xd2 - J2 @ primary)) / s[:secondary_rank])
        homogeneous = decomposition.null_basis @ coefficients
    else:
        secondary_rank = 0
        homogeneous = np.zeros(arm.n)
    velocity = primary + homogeneous
    return PrioritizedVelocity(velocity, J2 @ velocity - xd2, secondary_rank, decomposition.rank)


# -- acceleration level ------------------------------------------------------------
def pseudoinverse_acceleration(
    arm: Arm, q: ArrayLike, qd: ArrayLike, xdd: ArrayLike, psi: ArrayLike | None = None
) -> Array:
    """``qdd = J+ (xdd - Jdot qd) + (I - J+ J) psi`` (6), rad/s^2.

    ``psi`` (n,), rad/s^2, is any joint acceleration (default 0: the
    minimum-norm acceleration, which minimizes ``|qdd|``; with ``xd = xdd = 0``
    this is (12), which keeps the self-motion speed constant).
    """
    terms = _terms(arm, q, qd, xdd)
    psi = _optional_vector(psi, arm.n, "psi")
    return terms.particular + terms.decomposition.projector @ psi


def minimum_norm_acceleration(arm: Arm, q: ArrayLike, qd: ArrayLike, xdd: ArrayLike) -> AccelerationSolution:
    """The minimum-norm acceleration ``J+ (xdd - Jdot qd)`` ((6) with ``psi = 0``, minimizes ``|qdd|``)
    and its torque ``tau_bar = H J+ (xdd - Jdot qd) + c + g`` (9), N m.

    With the tip still this is the pseudoinverse scheme (12), torque (14).
    """
    terms = _terms(arm, q, qd, xdd)
    return terms.solution("pseudoinverse", np.zeros(arm.n))


def torque_minimizing_acceleration(arm: Arm, q: ArrayLike, qd: ArrayLike, xdd: ArrayLike) -> AccelerationSolution:
    """Hollerbach & Suh local torque minimization (10), rad/s^2:

        qdd = J+ (xdd - Jdot qd) - [H N N^T]+ tau_bar,
        [H N N^T]+ = N (N^T H^2 N)^-1 N^T H     (exact; (22) for r = 1)

    minimizes the torque norm ``|tau|`` over all accelerations that perform the
    task; the minimized torque is (11) ``tau_min = tau_bar - H [H N N^T]+ tau_bar``.
    Only locally optimal: the homogeneous part can speed up a self-motion ((19)/(20)).
    """
    terms = _terms(arm, q, qd, xdd)
    return terms.solution("torque-min", terms.torque_minimizing_homogeneous())


def inertia_weighted_pseudoinverse(inertia: ArrayLike, jacobian: ArrayLike) -> Array:
    """The dynamically consistent inverse ``H^-1 J^T (J H^-1 J^T)^-1`` (n x m).

    The ``H``-weighted pseudoinverse: ``J J_H = I`` and ``J_H y`` is the
    solution of ``J z = y`` with the least ``z^T H z``. Needs ``J`` of full row
    rank (raises :class:`SingularConfigurationError` otherwise).
    """
    H = np.asarray(inertia, dtype=float)
    J = np.asarray(jacobian, dtype=float)
    if H.ndim != 2 or H.shape[0] != H.shape[1] or J.ndim != 2 or J.shape[1] != H.shape[0]:
        raise InvalidInputError(f"need an n x n inertia and an m x n Jacobian, got shapes {H.shape} and {J.shape}")
    if not (np.all(np.isfinite(H)) and np.all(np.isfinite(J))):
        raise InvalidInputError("the inertia matrix or the Jacobian contains NaN or infinite values")
    require_nonsingular(decompose(J), what="the inertia-weighted inverse needs full row rank",
                        remedy="move away from the singular configuration")
    try:
        factor = np.linalg.cholesky(H)
    except np.linalg.LinAlgError as exc:
        raise InvalidInputError("the inertia matrix is not symmetric positive definite") from exc
    # H^-1 J^T via the Cholesky factor, then the m x m solve.
    weighted = np.linalg.solve(factor.T, np.linalg.solve(factor, J.T))
    return weighted @ np.linalg.inv(J @ weighted)


def inertia_weighted_acceleration(arm: Arm, q: ArrayLike, qd: ArrayLike, xdd: ArrayLike) -> AccelerationSolution:
    """``qdd = H^-1 J^T (J H^-1 J^T)^-1 (xdd - Jdot qd)``, rad/s^2.

    Minimizes ``qdd^T H qdd`` (twice the "acceleration energy") among the
    solutions of (5); the homogeneous part is ``(I - J+ J) qdd``.
    """
    terms = _terms(arm, q, qd, xdd)
    acceleration = inertia_weighted_pseudoinverse(terms.inertia, terms.jacobian) @ terms.required
    # Both solve (5), so they differ by a null-space vector; project to drop round-off.
    homogeneous = terms.decomposition.projector @ (acceleration - terms.particular)
    return terms.solution("inertia-weighted", homogeneous)


def stabilized_torque_minimizing_acceleration(
    arm: Arm, q: ArrayLike, qd: ArrayLike, xdd: ArrayLike
) -> AccelerationSolution:
    """Torque minimization (10) where it is stable, the minimum-norm acceleration elsewhere.

    The paper's remedy (Section IV): the torque-minimizing homogeneous
    acceleration ``qdd_H`` (18) is applied only when it does not speed up the
    homogeneous velocity ``qd_H = (I - J+ J) qd``, i.e. when
    ``qd_H^T qdd_H <= 0`` ((19)/(20): stable); otherwise ``qdd_H = 0`` (the
    pseudoinverse scheme, which keeps the self-motion speed constant). So the
    self-motion speed never grows (with the tip still), at the price of a
    torque that is minimal only where that is stable.
    """
    terms = _terms(arm, q, qd, xdd)
    homogeneous = terms.torque_minimizing_homogeneous()
    homogeneous_velocity = terms.decomposition.projector @ terms.qd
    if float(homogeneous_velocity @ homogeneous) > 0.0:
        homogeneous = np.zeros(arm.n)
    return terms.solution("stabilized", homogeneous)


def null_space_damping_acceleration(
    arm: Arm, q: ArrayLike, qd: ArrayLike, xdd: ArrayLike, damping: float = 1.0
) -> AccelerationSolution:
    """Torque minimization (10) plus null-space damping ``-K (I - J+ J) qd``, rad/s^2.

    ``damping`` ``K`` >= 0, 1/s, bleeds off the homogeneous velocity at the
    rate ``K`` (on top of what torque minimization does); a large enough ``K``
    overcomes the positive feedback of unstable configurations.
    """
    gain = float(damping)
    if not np.isfinite(gain) or gain < 0.0:
        raise InvalidInputError(f"damping must be a finite non-negative gain (1/s), got {damping!r}")
    terms = _terms(arm, q, qd, xdd)
    homogeneous = terms.torque_minimizing_homogeneous() - gain * (terms.decomposition.projector @ terms.qd)
    return terms.solution("null-space-damping", homogeneous)


# -- registry ----------------------------------------------------------------------
_REGISTRY: dict[str, Callable[..., AccelerationSolution]] = {
    "pseudoinverse": minimum_norm_acceleration,
    "torque-min": torque_minimizing_acceleration,
    "stabilized": stabilized_torque_minimizing_acceleration,
    "inertia-weighted": inertia_weighted_acceleration,
    "null-space-damping": null_space_damping_acceleration,
}

#: Names accepted by :func:`acceleration_scheme` (and the simulator).
SCHEMES: tuple[str, ...] = tuple(_REGISTRY)


def acceleration_scheme(name: str, *, damping: float = 1.0) -> AccelerationScheme:
    """The acceleration scheme called ``name`` (one of :data:`SCHEMES`) as ``f(arm, q, qd, xdd)``.

    ``damping`` (1/s) is the gain of "null-space-damping" and ignored by the others.
    """
    if name not in _REGISTRY:
        raise InvalidInputError(f"unknown scheme {name!r}; choose one of: {', '.join(SCHEMES)}")
    if name == "null-space-damping":
        gain = float(damping)
        if not np.isfinite(gain) or gain < 0.0:
            raise InvalidInputError(f"damping must be a finite non-negative gain (1/s), got {damping!r}")

        def damped(arm: Arm, q: ArrayLike, qd: ArrayLike, xdd: ArrayLike) -> AccelerationSolution:
            return null_space_damping_acceleration(arm, q, qd, xdd, damping=gain)

        return damped
    return _REGISTRY[name]

"""Self-motion along a null-space direction, for any degree of redundancy r >= 1.

Beyond the paper (docs/theory.md, "Redundancy greater than one"). With the tip
still (``xd = xdd = 0``) and ``N`` an orthonormal n x r basis of the null
space of ``J``, a unit direction ``a`` (r,) gives the homogeneous velocity
``qd_H = N a`` at unit speed. Per unit speed squared:

* acceleration that keeps the tip still with no null-space acceleration (12):
  ``qdd = -J+ Jdot(q, N a) (N a)``; for r = 1 this is the curvature vector
  ``kappa`` of the self-motion curve (13);
* sustaining torque (15)-(17): ``t(a) = H qdd + c(q, N a)``, inertial part
  ``H qdd`` plus Coriolis/centrifugal part ``c``; quadratic in ``a``. Gravity
  ``g(q)`` is reported apart: at speed ``s`` the torque is ``s^2 t + g``;
* torque-minimizing homogeneous acceleration (18), with the exact inverse
  ``[H N N^T]+ = N (N^T H^2 N)^-1 N^T H``: ``qdd_H(a) = -N (N^T H^2 N)^-1 N^T H t(a)``;
* speed decay rate (19)/(20): ``k(a) = -(N a)^T qdd_H(a)``, 1/rad. At speed ``s``
  along ``a`` torque minimization changes the speed as ``ds/dt = -k(a) s^2``:
  it is unstable (speeds the self-motion up) where ``k(a) < 0``. This is the
  project's one sign convention (docs/conventions.md): for r = 1, with ``N = u``
  the oriented null vector, ``k(+1)`` is ``speed_decay_rate`` of :class:`~selfmotion.pointwise.result.Kinetics`,
  ``k = u^T H t / |H u|^2`` (21)-(24).
* growth rate ``rate(a) = -k(a) = (N a)^T qdd_H(a)``: the same quantity with the
  sign that makes the *most unstable* direction a maximum; :func:`growth_rate_form`
  and :func:`most_unstable_direction` work with it.

``rate`` is a cubic form in ``a`` and odd, ``rate(-a) = -rate(a)``, so the
unstable directions are exactly the mirror images of the stable ones.

The most unstable direction is the maximizer of the cubic form on the unit
sphere. Its rate, and its velocity ``N a*``, do not depend on the choice of
orthonormal basis: another basis is ``N Q`` with ``Q`` orthogonal r x r, the
form becomes ``a -> rate(Q a)``, the sphere maps onto itself, so the maximum
is the same and is reached at ``Q^T a*``, with the same velocity
``N Q Q^T a* = N a*``.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import permutations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..result_table import Table, fields_summary, record_table
from ..errors import InvalidInputError, require_redundancy
from ..kinematics.linalg import decompose, oriented_null_vector, require_nonsingular, torque_minimizing_inverse
from ..robots.base import Arm
from .sphere import maximize_cubic_on_sphere
from ..validation import as_arm, as_configuration, as_vector, check_memory
from ..typing import Array


#: Tolerance of the checks on a user-supplied null basis (orthonormal, annihilated by ``J``).
BASIS_TOLERANCE = 1e-8


@dataclass(frozen=True)
class DirectionalKinetics:
    """Kinetics of a unit-speed self-motion along one null-space direction (tip still).

    Attributes:
        direction: unit direction ``a`` in null-basis coordinates (r,).
        velocity: homogeneous joint velocity ``qd_H = N a`` (n,), unit norm.
        null_basis: the orthonormal null basis ``N`` used (n, r).
        acceleration: ``-J+ Jdot(q, N a) (N a)`` (12), per unit speed squared (n,).
        torque_inertial: ``H @ acceleration``, N m per (rad/s)^2 (n,).
        torque_coriolis: ``c(q, N a)``, N m per (rad/s)^2 (n,).
        torque_gravity: ``g(q)``, N m, independent of speed (n,).
        sustaining_torque: ``t = torque_inertial + torque_coriolis`` (15)-(17), no gravity (n,).
        homogeneous_acceleration: ``qdd_H = -N (N^T H^2 N)^-1 N^T H t`` (18), per unit speed squared (n,).
        speed_decay_rate: ``k(a) = -(N a)^T qdd_H`` (19)/(20), 1/rad: ``ds/dt = -k s^2`` along ``a``;
            ``< 0`` means torque minimization is unstable (speeds the self-motion up). For r = 1 and
            ``a = +1`` it equals ``speed_decay_rate`` of :class:`~selfmotion.pointwise.result.Kinetics`.
    """

    direction: Array
    velocity: Array
    null_basis: Array
    acceleration: Array
    torque_inertial: Array
    torque_coriolis: Array
    torque_gravity: Array
    sustaining_torque: Array
    homogeneous_acceleration: Array
    speed_decay_rate: float

    @property
    def growth_rate(self) -> float:
        """``rate(a) = -speed_decay_rate`` (1/rad), the value of :func:`growth_rate_form` at ``a``."""
        return -self.speed_decay_rate

    def summary(self) -> dict[str, Any]:
        """The fields by name (units in the Attributes) and ``growth_rate`` (1/rad)."""
        return {**fields_summary(self), "growth_rate": self.growth_rate}

    def table(self) -> Table:
        """One row: the direction (1), the joint vectors (``velocity_i`` 1, ``acceleration_i`` 1/rad, torques N m
        per (rad/s)^2, gravity N m, ``homogeneous_acceleration_i`` 1/rad) and ``speed_decay_rate`` (1/rad)."""
        return record_table(self, {"direction": "1", "velocity": "1", "acceleration": "1/rad",
                                   "torque_inertial": "N m at 1 rad/s", "torque_coriolis": "N m at 1 rad/s",
                                   "torque_gravity": "N m", "sustaining_torque": "N m at 1 rad/s",
                                   "homogeneous_acceleration": "1/rad", "speed_decay_rate": "1/rad"})


@dataclass(frozen=True)
class CubicForm:
    """The growth rate as an exact cubic form ``rate(a) = sum_ijk F_ijk a_i a_j a_k``.

    Attributes:
        coefficients: the fully symmetric tensor ``F`` (r, r, r), 1/rad.
        torque_tensor: symmetric ``T`` (r, r, n) with ``t(a) = sum_ij T_ij a_i a_j``, N m per (rad/s)^2.
        null_basis: the orthonormal null basis ``N`` (n, r) the coordinates ``a`` refer to.
    """

    coefficients: Array
    torque_tensor: Array
    null_basis: Array

    @property
    def redundancy(self) -> int:
        """Degree of redundancy ``r``."""
        return int(self.coefficients.shape[0])

    def summary(self) -> dict[str, Any]:
        """``redundancy``, ``coefficients`` (r, r, r; 1/rad), ``torque_tensor`` (r, r, n; N m per (rad/s)^2) and
        ``null_basis`` (n, r)."""
        return {"redundancy": self.redundancy, **fields_summary(self)}

    def table(self) -> Table:
        """One row per coefficient ``F_ijk`` (i <= j <= k, the distinct ones of the symmetric tensor): the indices
        ``i``, ``j``, ``k`` (from 1) and ``coefficient`` (1/rad)."""
        r = self.redundancy
        rows = [(i + 1, j + 1, k + 1, self.coefficients[i, j, k])
                for i in range(r) for j in range(i, r) for k in range(j, r)]
        return Table(("i", "j", "k", "coefficient"), ("1", "1", "1", "1/rad"), np.array(rows, dtype=float))

    def __call__(self, direction: ArrayLike) -> Array | float:
        """``rate(a)`` for ``a`` of shape (r,) (a float) or (k, r) (an array (k,)); ``a`` is not normalized."""
        a = as_vector(direction, self.redundancy, "direction", batch=True)
        values = np.einsum("ijk,...i,...j,...k->...", self.coefficients, a, a, a)
        return float(values) if a.ndim == 1 else values

    def gradient(self, direction: ArrayLike) -> Array:
        """``grad rate(a) = 3 F(a, a, .)`` (r,)."""
        a = as_vector(direction, self.redundancy, "direction")
        return 3.0 * np.einsum("ijk,j,k->i", self.coefficients, a, a)

    def hessian(self, direction: ArrayLike) -> Array:
        """``hess rate(a) = 6 F(a, ., .)`` (r, r)."""
        a = as_vector(direction, self.redundancy, "direction")
        return 6.0 * np.einsum("ijk,k->ij", self.coefficients, a)


@dataclass(frozen=True)
class UnstableDirection:
    """The most unstable (and, mirrored, the most stable) self-motion direction at ``q``.

    Attributes:
        direction: unit ``a*`` (r,) maximizing the growth rate on the unit sphere.
        velocity: ``N a*`` (n,), unit norm; independent of the choice of ``N``.
        rate: ``max rate`` on the sphere, 1/rad, ``>= 0`` since the form is odd.
        stable_direction: ``-a*``, the most stable direction.
        stable_velocity: ``-N a*``.
        stable_rate: ``-rate``, the fastest decay of the self-motion speed.
        null_basis: the orthonormal null basis ``N`` used (n, r).
        kkt_residual: ``|grad f(a*) - 3 f(a*) a*|`` at the returned point (0 at a stationary point).

    In the project's sign convention (docs/conventions.md) the speed decay rate along ``a*``
    is :attr:`speed_decay_rate` ``= -rate`` and along ``-a*`` :attr:`stable_speed_decay_rate` ``= rate``.
    """

    direction: Array
    velocity: Array
    rate: float
    stable_direction: Array
    stable_velocity: Array
    stable_rate: float
    null_basis: Array
    kkt_residual: float

    @property
    def speed_decay_rate(self) -> float:
        """``k(a*) = -rate <= 0`` (1/rad): ``ds/dt = -k s^2`` along the most unstable direction."""
        return -self.rate

    @property
    def stable_speed_decay_rate(self) -> float:
        """``k(-a*) = rate >= 0`` (1/rad), along the most stable direction."""
        return self.rate

    def summary(self) -> dict[str, Any]:
        """The fields by name (units in the Attributes)."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row: ``direction_i``, ``velocity_i`` (1), ``rate`` (1/rad), the stable ones, ``kkt_residual`` (1/rad)."""
        return record_table(self, {"direction": "1", "velocity": "1", "rate": "1/rad", "stable_direction": "1",
                                   "stable_velocity": "1", "stable_rate": "1/rad", "kkt_residual": "1/rad"})


# -- configuration and null basis ----------------------------------------------------------------


@dataclass(frozen=True)
class _Configuration:
    q: Array
    inertia: Array
    pseudoinverse: Array
    null_basis: Array


def _configuration(arm: Arm, q: ArrayLike, null_basis: ArrayLike | None) -> _Configuration:
    """Validated ``q``, ``H``, ``J+`` and an orthonormal null basis; refuses singular configurations."""
    as_arm(arm, "the direction analysis")
    q = as_configuration(q, arm.n, "q")
    J = np.asarray(arm.jacobian(q), dtype=float)
    r = require_redundancy(arm, 1, "self-motion", at_least=True, hint="use a task of lower dimension")
    decomposition = decompose(J)
    require_nonsingular(decomposition, arm_name=arm.name, q=q, what="the null space has no fixed dimension there")
    if null_basis is None:
        # For r = 1 use the oriented null vector so that direction +1 is "+" (along u) everywhere in the project.
        N = oriented_null_vector(J)[:, None] if r == 1 else decomposition.null_basis
    else:
        N = _checked_null_basis(null_basis, J, r)
    return _Configuration(q=q, inertia=np.asarray(arm.inertia(q), dtype=float),
                          pseudoinverse=decomposition.pseudoinverse, null_basis=N)


def _checked_null_basis(null_basis: ArrayLike, J: Array, r: int) -> Array:
    m, n = J.shape
    try:
        N = np.asarray(null_basis, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InvalidInputError(f"null_basis must be a numeric ({n}, {r}) array") from exc
    if N.ndim == 1 and r == 1:
        N = N[:, None]
    if N.shape != (n, r):
        raise InvalidInputError(
            f"null_basis must have shape ({n}, {r}) (joints x degree of redundancy), got {N.shape}"
        )
    if not np.all(np.isfinite(N)):
        raise InvalidInputError("null_basis contains NaN or infinite values")
    if np.max(np.abs(N.T @ N - np.eye(r))) > BASIS_TOLERANCE:
        raise InvalidInputError("null_basis must have orthonormal columns (N^T N = I); orthonormalize it (e.g. QR)")
    if np.max(np.abs(J @ N)) > BASIS_TOLERANCE * max(1.0, float(np.max(np.abs(J)))):
        raise InvalidInputError("null_basis columns must lie in the null space of the task Jacobian (J N = 0)")
    return N.copy()


def _unit_direction(direction: ArrayLike, r: int) -> Array:
    bare = r == 1 and np.ndim(direction) == 0  # a bare sign or scalar for r = 1
    a = as_vector(np.reshape(direction, 1) if bare else direction, r, "direction")
    norm = float(np.linalg.norm(a))
    if norm == 0.0:
        raise InvalidInputError(f"direction must be a non-zero vector of {r} null-basis coordinates, got zeros")
    return a / norm


def _sustaining_parts(arm: Arm, config: _Configuration, velocity: Array) -> tuple[Array, Array, Array]:
    """``(-J+ Jdot v v, H (-J+ Jdot v v), c(q, v))`` for a homogeneous velocity ``v``."""
    acceleration = -config.pseudoinverse @ np.asarray(arm.bias_acceleration(config.q, velocity), dtype=float)
    inertial = config.inertia @ acceleration
    coriolis = np.asarray(arm.coriolis(config.q, velocity), dtype=float)
    return acceleration, inertial, coriolis


# -- public API ---------------------------------------------------------------------------------


def directional_kinetics(
    arm: Arm, q: ArrayLike, direction: ArrayLike, null_basis: ArrayLike | None = None
) -> DirectionalKinetics:
    """Kinetics of the unit-speed self-motion ``qd_H = N a`` at ``q`` (tip still, see module docstring).

    Args:
        arm: the arm (any :class:`~selfmotion.robots.base.Arm`).
        q: configuration (n,).
        direction: ``a`` (r,) in coordinates of ``N``; normalized to unit length (must be non-zero).
        null_basis: orthonormal ``N`` (n, r); default: the oriented null vector for r = 1,
            the SVD basis of :func:`selfmotion.kinematics.linalg.decompose` otherwise.

    Raises:
        InvalidInputError: wrong length, zero or non-finite ``direction``/``q``, bad ``null_basis``.
        SingularConfigurationError: ``J(q)`` has lost rank.
        RedundancyError: the arm is not redundant.
    """
    config = _configuration(arm, q, null_basis)
    N = config.null_basis
    a = _unit_direction(direction, N.shape[1])
    velocity = N @ a
    acceleration, inertial, coriolis = _sustaining_parts(arm, config, velocity)
    sustaining = inertial + coriolis
    homogeneous = -torque_minimizing_inverse(config.inertia, N) @ sustaining
    return DirectionalKinetics(
        direction=a,
        velocity=velocity,
        null_basis=N,
        acceleration=acceleration,
        torque_inertial=inertial,
        torque_coriolis=coriolis,
        torque_gravity=np.asarray(arm.gravity(config.q), dtype=float),
        sustaining_torque=sustaining,
        homogeneous_acceleration=homogeneous,
        speed_decay_rate=-float(velocity @ homogeneous),
    )


def growth_rate_form(arm: Arm, q: ArrayLike, null_basis: ArrayLike | None = None) -> CubicForm:
    """The growth rate as an exact symmetric cubic form in the null-basis coordinates.

    ``Q(v) = -H J+ Jdot(q, v) v + c(q, v)`` is a quadratic form in ``v``; its symmetric
    bilinear tensor follows exactly by polarization,
    ``T_ij = (Q(N_i + N_j) - Q(N_i - N_j)) / 4`` (``T_ii = Q(N_i)``). With
    ``M = (N^T H^2 N)^-1 N^T H`` (r x n), ``rate(a) = -a^T M sum_jk T_jk a_j a_k``,
    i.e. ``F_ijk = -M_i . T_jk``, symmetrized over the three indices.
    """
    config = _configuration(arm, q, null_basis)
    N = config.null_basis
    r = N.shape[1]

    def quadratic(v: Array) -> Array:
        _, inertial, coriolis = _sustaining_parts(arm, config, v)
        return inertial + coriolis

    T = np.empty((r, r, N.shape[0]))
    for i in range(r):
        T[i, i] = quadratic(N[:, i])
        for j in range(i + 1, r):
            T[i, j] = T[j, i] = (quadratic(N[:, i] + N[:, j]) - quadratic(N[:, i] - N[:, j])) / 4.0
    # N^T [H N N^T]+ = (N^T H^2 N)^-1 N^T H because N^T N = I.
    M = N.T @ torque_minimizing_inverse(config.inertia, N)
    F = -np.einsum("in,jkn->ijk", M, T)
    F = np.sum([np.transpose(F, axes) for axes in permutations(range(3))], axis=0) / 6.0
    # Round-off leaves the sum slightly asymmetric; copy each entry from its sorted index.
    canonical = np.sort(np.indices((r, r, r)), axis=0)
    F = F[canonical[0], canonical[1], canonical[2]]
    return CubicForm(coefficients=F, torque_tensor=T, null_basis=N)


def most_unstable_direction(arm: Arm, q: ArrayLike, null_basis: ArrayLike | None = None, *,
                            max_seconds: float | None = None, progress: bool | None = False) -> UnstableDirection:
    """The unit direction of fastest growth of the self-motion speed under torque minimization.

    Maximizes the cubic form of :func:`growth_rate_form` on the unit sphere:
    r = 1 by the sign of the one coefficient; r = 2 exactly, from all real
    roots of the cubic in ``tan(theta)`` whose roots are the stationary points
    (plus ``theta = pi/2``); r >= 3 by monotone projected-Newton ascent from a
    deterministic, well-spread set of starts (axes ``+-e_i``, ``(+-e_i +- e_j)/sqrt 2``,
    and a Fibonacci (r = 3) or Halton (r > 3) set with its mirror), each
    polished to the KKT condition ``grad f = 3 f a``, keeping the best.
    The result does not depend on the choice of orthonormal ``N`` (see module docstring).

    The search costs about ``2 r^2`` ascents (r >= 3), each up to 200 iterations:
    seconds at r = 10, minutes beyond r = 25. ``max_seconds`` is a budget: the
    time of the first starts is extrapolated to all of them, and a search
    projected to exceed it raises :class:`~selfmotion.errors.WorkEstimateError`
    before it has run long (``None``: no budget). ``progress``: a tqdm bar over
    the starts (``None``: only on a terminal), shown after 2 s.
    """
    as_arm(arm, "most_unstable_direction")
    r = arm.n - arm.m
    if r >= 1:  # the cubic form and its six symmetrizing copies
        check_memory(8.0 * 8.0 * float(r) ** 3, f"the growth-rate form of {arm.name} (r = {r}: {r}^3 coefficients)",
                     "choose an arm with fewer joints")
    form = growth_rate_form(arm, q, null_basis)
    a, value, residual = maximize_cubic_on_sphere(form.coefficients, max_seconds=max_seconds, progress=progress)
    N = form.null_basis
    return UnstableDirection(
        direction=a,
        velocity=N @ a,
        rate=value,
        stable_direction=-a,
        stable_velocity=-(N @ a),
        stable_rate=-value,
        null_basis=N,
        kkt_residual=residual,
    )

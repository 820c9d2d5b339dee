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
* growth rate (19)/(20): ``rate(a) = (N a)^T qdd_H(a)``, 1/rad. At speed ``s``
  along ``a`` torque minimization changes the speed as ``ds/dt = rate(a) s^2``:
  it is unstable (speeds the self-motion up) where ``rate(a) > 0``.

``rate`` is a cubic form in ``a`` and odd, ``rate(-a) = -rate(a)``, so the
unstable directions are exactly the mirror images of the stable ones. For
r = 1, with ``N = u`` the oriented null vector, ``rate(+1) = -k``,
``k = u^T H t / |H u|^2`` (21)-(24).

The most unstable direction is the maximizer of the cubic form on the unit
sphere. Its rate, and its velocity ``N a*``, do not depend on the choice of
orthonormal basis: another basis is ``N Q`` with ``Q`` orthogonal r x r, the
form becomes ``a -> rate(Q a)``, the sphere maps onto itself, so the maximum
is the same and is reached at ``Q^T a*``, with the same velocity
``N Q Q^T a* = N a*``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from itertools import permutations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .errors import InvalidInputError, RedundancyError, SingularConfigurationError, WorkEstimateError
from .linalg import decompose, oriented_null_vector, singularity_measure, torque_minimizing_inverse
from ._progress import progress_bar
from .robots.base import Arm
from .validation import as_arm, as_configuration, as_vector, check_memory

Array = NDArray[np.float64]

#: Configurations whose singularity measure (see :func:`selfmotion.linalg.singularity_measure`)
#: is at or below this value are refused: the null space changes dimension there.
SINGULARITY_TOLERANCE = 1e-9

#: Tolerance of the checks on a user-supplied null basis (orthonormal, annihilated by ``J``).
BASIS_TOLERANCE = 1e-8

#: Target of the maximization on the sphere: KKT residual ``|grad f - 3 f a|``
#: relative to ``max(1, max |F_ijk|)``.
KKT_TOLERANCE = 1e-12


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
        growth_rate: ``(N a)^T qdd_H`` (19)/(20), 1/rad; ``> 0`` means torque minimization is unstable.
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
    growth_rate: float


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
    """

    direction: Array
    velocity: Array
    rate: float
    stable_direction: Array
    stable_velocity: Array
    stable_rate: float
    null_basis: Array
    kkt_residual: float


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
    m, n = J.shape
    r = n - m
    if r < 1:
        raise RedundancyError(
            f"self-motion needs a redundant arm (n > m); this task has m={m}, n={n}: use a task of lower dimension"
        )
    measure = float(singularity_measure(J))
    decomposition = decompose(J)
    if measure <= SINGULARITY_TOLERANCE or decomposition.rank < m:
        raise SingularConfigurationError(
            f"the task Jacobian is singular at q={q.tolist()} (rank {min(decomposition.rank, m - 1)} < {m},"
            f" singularity measure {measure:.3g}): the null space has no fixed dimension there;"
            " move the arm away from the singular configuration",
            rank=min(decomposition.rank, m - 1),
        )
    if null_basis is None:
        # For r = 1 use the oriented null vector so that direction +1 is "+u" everywhere in the project.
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
    if r == 1 and np.ndim(direction) == 0:  # a bare sign or scalar for r = 1
        direction = [direction]
    a = as_vector(direction, r, "direction")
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
            the SVD basis of :func:`selfmotion.linalg.decompose` otherwise.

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
        growth_rate=float(velocity @ homogeneous),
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
    F = sum(np.transpose(F, axes) for axes in permutations(range(3))) / 6.0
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
    a, value, residual = _maximize_on_sphere(form.coefficients, max_seconds=max_seconds, progress=progress)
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


# -- maximization of a cubic form on the unit sphere ---------------------------------------------


def _value(F: Array, a: Array) -> float:
    return float(np.einsum("ijk,i,j,k->", F, a, a, a))


#: Starts timed (or seconds spent) before a search's total time is extrapolated against its budget.
BUDGET_PROBE_STARTS, BUDGET_PROBE_SECONDS = 3, 0.5


def _maximize_on_sphere(F: Array, *, max_seconds: float | None = None,
                        progress: bool | None = False) -> tuple[Array, float, float]:
    """``(a*, f(a*), KKT residual)`` maximizing the cubic form ``F`` on ``|a| = 1``."""
    r = F.shape[0]
    if r == 1:
        coefficient = float(F[0, 0, 0])
        return np.array([1.0 if coefficient >= 0 else -1.0]), abs(coefficient), 0.0
    starts = _circle_stationary_points(F) if r == 2 else _spread_starts(r)
    best: tuple[Array, float, float] | None = None
    bar = progress_bar(len(starts), progress, desc="direction search", unit="start")
    began = time.perf_counter()
    try:
        for done, start in enumerate(starts, 1):
            candidate = _ascend(F, start)
            if best is None or candidate[1] > best[1]:
                best = candidate
            bar.update(1)
            elapsed = time.perf_counter() - began
            if max_seconds is not None and (done >= BUDGET_PROBE_STARTS or elapsed >= BUDGET_PROBE_SECONDS):
                projected = elapsed / done * len(starts)
                if projected > max_seconds:
                    raise WorkEstimateError(
                        f"the search for the most unstable direction (r = {r}, {len(starts)} starts) would take about "
                        f"{projected:.3g} s, beyond the budget of {max_seconds:g} s; allow it with max_seconds=None "
                        "(selfmotion kinetics --allow-long) or choose an arm with less redundancy")
    finally:
        bar.close()
    assert best is not None
    return best


def _circle_stationary_points(F: Array) -> list[Array]:
    """Every stationary point of ``f(cos th, sin th)``, plus the axes, both signs.

    With ``a = (c, s)`` the stationarity ``g_1 s - g_2 c = 0`` (``g = grad f``) is a
    homogeneous cubic in ``(c, s)``; divided by ``3 c^3`` it reads
    ``F122 t^3 + (2 F112 - F222) t^2 + (F111 - 2 F122) t - F112 = 0``, ``t = tan th``.
    ``c = 0`` (``th = pi/2``) is covered by the axes.
    """
    polynomial = [F[0, 1, 1], 2.0 * F[0, 0, 1] - F[1, 1, 1], F[0, 0, 0] - 2.0 * F[0, 1, 1], -F[0, 0, 1]]
    points = [np.array([1.0, 0.0]), np.array([0.0, 1.0])]
    if np.any(np.asarray(polynomial) != 0.0):
        for root in np.roots(polynomial):
            # Real parts of all roots: a nearly-double real root may come out slightly complex;
            # an extra candidate costs nothing, since every candidate is a point of the circle.
            points.append(np.array([1.0, float(root.real)]) / np.hypot(1.0, root.real))
    return points + [-p for p in points]


def _spread_starts(r: int, count: int = 48) -> list[Array]:
    """Deterministic starts on the sphere: ``+-e_i``, ``(+-e_i +- e_j)/sqrt 2``, a quasi-random set and its mirror."""
    eye = np.eye(r)
    starts = [sign * eye[i] for i in range(r) for sign in (1.0, -1.0)]
    for i in range(r):
        for j in range(i + 1, r):
            for si in (1.0, -1.0):
                for sj in (1.0, -1.0):
                    starts.append((si * eye[i] + sj * eye[j]) / np.sqrt(2.0))
    if r == 3:  # spherical Fibonacci lattice
        k = np.arange(count) + 0.5
        z = 1.0 - 2.0 * k / count
        phi = np.pi * (3.0 - np.sqrt(5.0)) * k
        rho = np.sqrt(1.0 - z**2)
        points = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1)
    else:  # Halton points mapped through the normal quantile: uniform directions
        from scipy.special import ndtri
        from scipy.stats import qmc

        uniform = qmc.Halton(d=r, scramble=False).random(count + 1)[1:]  # the first point is 0
        gaussian = ndtri(uniform)
        points = gaussian / np.linalg.norm(gaussian, axis=-1, keepdims=True)
    starts.extend(points)
    starts.extend(-points)
    return starts


def _ascend(F: Array, start: Array, max_iterations: int = 200) -> tuple[Array, float, float]:
    """Monotone Riemannian ascent on the sphere: Newton where the tangent Hessian is
    negative definite, a gradient step otherwise, backtracking until ``f`` does not
    decrease (up to round-off)."""
    r = F.shape[0]
    magnitude = max(1.0, float(np.max(np.abs(F))))
    tolerance = KKT_TOLERANCE * magnitude
    # Round-off of one evaluation of f: near the maximum a Newton step gains less than this,
    # so "does not decrease" must be judged up to it or the last quadratic steps are refused.
    noise = 64.0 * np.finfo(float).eps * magnitude
    a = start / np.linalg.norm(start)
    value = _value(F, a)
    residual = np.inf
    for _ in range(max_iterations):
        gradient = 3.0 * np.einsum("ijk,j,k->i", F, a, a)
        hessian = 6.0 * np.einsum("ijk,k->ij", F, a)
        basis = np.linalg.svd(a[None, :])[2][1:].T  # r x (r - 1), orthonormal tangent basis at a
        tangent_gradient = basis.T @ gradient
        residual = float(np.linalg.norm(tangent_gradient))  # = |grad f - (a . grad f) a| = |grad f - 3 f a|
        if residual <= tolerance:
            break
        # Riemannian Hessian of f on the sphere: P hess P - (a . grad f) P.
        tangent_hessian = basis.T @ hessian @ basis - (a @ gradient) * np.eye(r - 1)
        eigenvalues, eigenvectors = np.linalg.eigh(tangent_hessian)
        if eigenvalues.max() < 0.0:
            step = -eigenvectors @ ((eigenvectors.T @ tangent_gradient) / eigenvalues)
        else:
            step = tangent_gradient * (0.5 / residual)  # steepest ascent, 0.5 rad, then backtracking
        length = float(np.linalg.norm(step))
        if length > 0.5:  # an angle of about 0.5 rad at most per iteration
            step *= 0.5 / length
        improved = False
        scale = 1.0
        while scale > 1e-12:
            trial = a + scale * (basis @ step)
            trial /= np.linalg.norm(trial)
            trial_value = _value(F, trial)
            if trial_value >= value - noise:
                a, value, improved = trial, trial_value, True
                break
            scale *= 0.5
        if not improved:  # stationary to round-off: no step increases f any more
            break
    gradient = 3.0 * np.einsum("ijk,j,k->i", F, a, a)
    residual = float(np.linalg.norm(gradient - 3.0 * value * a))
    return a, value, residual

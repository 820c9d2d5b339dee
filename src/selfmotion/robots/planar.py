"""Planar n-link arm with revolute joints, in closed form and batched.

Links are rigid bodies moving in the x-y plane; joint ``i`` rotates link ``i``
relative to link ``i-1`` about the z axis, so the absolute link angles are
``theta = cumsum(q)``. The task is the tip position ``(x, y)`` (m = 2).

Every method accepts ``q`` of shape ``(n,)`` or ``(batch, n)`` and returns
results with the same leading batch axis. No Pinocchio: this is the
independent second implementation that the URDF path is tested against.

Derivation (Lagrange in absolute angles). With ``d[i, j]`` the distance along
link ``j`` that contributes to the centre of mass of link ``i`` (the full
length ``l_j`` for ``j < i``, the centre-of-mass offset ``a_i`` for ``j = i``),
define the constant symmetric matrix ``M[j, b] = sum_{i >= max(j, b)} m_i d[i, j] d[i, b]``.
Then, with ``w = cumsum(qd)`` the absolute angular velocities,

    H_theta = M * cos(theta_j - theta_b) + diag(I)
    c_theta = (M * sin(theta_j - theta_b)) @ w**2
    g_theta = g0 * mu * cos(theta),   mu_j = sum_{i >= j} m_i d[i, j]

and joint-space terms follow from ``theta = L q`` (L lower-triangular ones):
``H = L^T H_theta L``, ``c = L^T c_theta``, ``g = L^T g_theta``.
Gravity ``g0`` (m/s^2) acts along -y; the default 0 is the paper's
horizontal plane.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError
from ..validation import as_vector
from ..typing import Array
from .base import JointLimits


def _suffix_sum(values: Array, axis: int = -1) -> Array:
    """``out[k] = sum_{j >= k} values[j]`` along ``axis``: multiplication by L^T."""
    reverse = (slice(None),) * (values.ndim + axis if axis < 0 else axis) + (slice(None, None, -1),)
    return np.cumsum(values[reverse], axis=axis)[reverse]


def _congruence(matrix: Array) -> Array:
    """``L^T X L`` for (..., n, n) ``X``: suffix sums along both axes."""
    return _suffix_sum(_suffix_sum(matrix, axis=-1), axis=-2)


@dataclass(frozen=True, eq=False, init=False)
class PlanarArm:
    """Planar arm with ``n`` revolute joints and a tip-position task.

    Args:
        lengths: link lengths, m (n,).
        masses: link masses, kg (n,).
        com: distance of each link's centre of mass from its proximal joint,
            m; default mid-link (uniform rod).
        inertias: each link's moment of inertia about its centre of mass,
            about z, kg m^2; default ``m l^2 / 12`` (thin uniform rod).
        gravity: gravitational acceleration along -y, m/s^2; default 0
            (the arm moves in a horizontal plane, as in the paper).
        limits: joint limits (position, velocity, effort), each optional.
        name: a short name used in reports.
        gravity_acceleration: the same as ``gravity`` (the attribute's name), so
            that :func:`dataclasses.replace` works; give one or the other.

    ``dataclasses.replace(arm, masses=...)`` changes only the named fields: the
    others (``com`` and ``inertias`` too) keep their values.
    """

    lengths: Array
    masses: Array
    com: Array
    inertias: Array
    gravity_acceleration: float = 0.0
    limits: JointLimits = field(default_factory=JointLimits)
    name: str = "planar"
    # Constant matrices of the closed form, derived in __init__ (not arguments).
    _mass_matrix: Array = field(init=False, repr=False)
    _gravity_moment: Array = field(init=False, repr=False)

    def __init__(
        self,
        lengths: ArrayLike,
        masses: ArrayLike,
        com: ArrayLike | None = None,
        inertias: ArrayLike | None = None,
        gravity: float = 0.0,
        limits: JointLimits | None = None,
        name: str | None = None,
        *,
        gravity_acceleration: float | None = None,
    ) -> None:
        if gravity_acceleration is not None:
            if gravity not in (0.0, gravity_acceleration):
                raise InvalidInputError("give gravity or gravity_acceleration (the same quantity), not both")
            gravity = gravity_acceleration
        lengths = np.atleast_1d(np.asarray(lengths, dtype=float))
        n = lengths.size
        if lengths.ndim != 1 or n < 1:
            raise InvalidInputError("lengths must be a non-empty list of link lengths (m)")
        masses = np.asarray(masses, dtype=float)
        if masses.ndim == 0:
            masses = np.full(n, float(masses))
        com = lengths / 2.0 if com is None else np.asarray(com, dtype=float)
        inertias = masses * lengths**2 / 12.0 if inertias is None else np.asarray(inertias, dtype=float)
        for label, values in (("masses", masses), ("com", com), ("inertias", inertias)):
            if values.shape != (n,):
                raise InvalidInputError(f"{label} needs {n} values (one per link), got {values.size}")
        for label, values in (("lengths", lengths), ("masses", masses), ("com", com), ("inertias", inertias)):
            if not np.all(np.isfinite(values)):
                raise InvalidInputError(f"{label} contains NaN or infinite values")
        if np.any(lengths <= 0):
            raise InvalidInputError(f"link lengths must be positive, got {lengths.tolist()}")
        if np.any(masses < 0) or np.any(inertias < 0):
            raise InvalidInputError("link masses and inertias must be non-negative")
        if not np.isfinite(gravity):
            raise InvalidInputError("gravity must be finite")
        object.__setattr__(self, "lengths", lengths)
        object.__setattr__(self, "masses", masses)
        object.__setattr__(self, "com", com)
        object.__setattr__(self, "inertias", inertias)
        object.__setattr__(self, "gravity_acceleration", float(gravity))
        object.__setattr__(self, "limits", limits if limits is not None else JointLimits())
        object.__setattr__(self, "name", name or f"planar{n}")
        # Constant matrices of the closed form (see module docstring).
        distance = np.tril(np.broadcast_to(lengths, (n, n)), k=-1) + np.diag(com)  # d[i, j]
        weighted = masses[:, None] * distance  # m_i d[i, j]
        object.__setattr__(self, "_mass_matrix", distance.T @ weighted)  # M[j, b]
        object.__setattr__(self, "_gravity_moment", weighted.sum(axis=0))  # mu_j

    # -- description ---------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of joints (= links)."""
        return int(self.lengths.size)

    @property
    def m(self) -> int:
        """Task dimension: the tip position (x, y)."""
        return 2

    @property
    def revolute(self) -> NDArray[np.bool_]:
        """Every joint is revolute."""
        return np.ones(self.n, dtype=bool)

    @property
    def joint_names(self) -> tuple[str, ...]:
        """``joint1`` ... ``jointN``, base to tip."""
        return tuple(f"joint{i + 1}" for i in range(self.n))

    @property
    def mass_matrix(self) -> Array:
        """The constant ``M[j, b] = sum_{i >= max(j, b)} m_i d[i, j] d[i, b]`` of the closed form, kg m^2."""
        return self._mass_matrix

    @property
    def gravity_moment(self) -> Array:
        """The constant ``mu_j = sum_{i >= j} m_i d[i, j]`` of the gravity torque, kg m."""
        return self._gravity_moment

    @property
    def reach(self) -> float:
        """Largest distance of the tip from the base, m."""
        return float(self.lengths.sum())

    def with_limits(self, **limits: ArrayLike | float | None) -> "PlanarArm":
        """A copy with new limits (keywords of :meth:`JointLimits.updated`; ``None`` keeps a field)."""
        return replace(self, limits=self.limits.updated(self.n, **limits))

    def with_gravity(self, gravity: float) -> "PlanarArm":
        """A copy with gravity ``gravity`` m/s^2 along -y."""
        return replace(self, gravity_acceleration=gravity)

    # -- kinematics ----------------------------------------------------------
    def _angles(self, q: ArrayLike) -> tuple[Array, Array, Array]:
        q = as_vector(q, self.n, "q", batch=True)
        theta = np.cumsum(q, axis=-1)
        return theta, np.cos(theta), np.sin(theta)

    def task(self, q: ArrayLike) -> Array:
        """Tip position ``(x, y)``, m."""
        _, cos, sin = self._angles(q)
        return np.stack([cos @ self.lengths, sin @ self.lengths], axis=-1)

    def task_error(self, q: ArrayLike, target: ArrayLike) -> Array:
        """``target - x(q)``, m."""
        return as_vector(target, 2, "target") - self.task(q)

    def link_positions(self, q: ArrayLike) -> Array:
        """Positions of the base, every joint and the tip, shape (..., n + 1, 2), m."""
        _, cos, sin = self._angles(q)
        ends = np.cumsum(np.stack([cos, sin], axis=-1) * self.lengths[:, None], axis=-2)
        base = np.zeros(ends.shape[:-2] + (1, 2))
        return np.concatenate([base, ends], axis=-2)

    def jacobian(self, q: ArrayLike) -> Array:
        """``J[:, k] = sum_{i >= k} l_i (-sin theta_i, cos theta_i)``, shape (..., 2, n)."""
        _, cos, sin = self._angles(q)
        return np.stack([-_suffix_sum(sin * self.lengths), _suffix_sum(cos * self.lengths)], axis=-2)

    def bias_acceleration(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """``Jdot qd = -sum_i l_i w_i^2 (cos theta_i, sin theta_i)``, ``w = cumsum(qd)``, m/s^2."""
        _, cos, sin = self._angles(q)
        omega = np.cumsum(as_vector(qd, self.n, "qd", batch=True), axis=-1)
        weight = self.lengths * omega**2
        return -np.stack([np.sum(weight * cos, axis=-1), np.sum(weight * sin, axis=-1)], axis=-1)

    # -- dynamics ------------------------------------------------------------
    def _relative(self, cos: Array, sin: Array) -> tuple[Array, Array]:
        """``cos(theta_j - theta_b)`` and ``sin(theta_j - theta_b)``, shape (..., n, n)."""
        cos_diff = cos[..., :, None] * cos[..., None, :] + sin[..., :, None] * sin[..., None, :]
        sin_diff = sin[..., :, None] * cos[..., None, :] - cos[..., :, None] * sin[..., None, :]
        return cos_diff, sin_diff

    def inertia(self, q: ArrayLike) -> Array:
        """``H = L^T (M cos(theta_j - theta_b) + diag(I)) L``, kg m^2, shape (..., n, n)."""
        _, cos, sin = self._angles(q)
        cos_diff, _ = self._relative(cos, sin)
        inertia_theta = self._mass_matrix * cos_diff + np.diag(self.inertias)
        return _congruence(inertia_theta)

    def coriolis(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """``c = L^T (M sin(theta_j - theta_b)) w^2``, N m."""
        _, cos, sin = self._angles(q)
        omega = np.cumsum(as_vector(qd, self.n, "qd", batch=True), axis=-1)
        _, sin_diff = self._relative(cos, sin)
        coriolis_theta = np.einsum("...jb,...b->...j", self._mass_matrix * sin_diff, omega**2)
        return _suffix_sum(coriolis_theta)

    def coriolis_matrix(self, q: ArrayLike, qd: ArrayLike) -> Array:
        """A Coriolis matrix ``C`` with ``c = C qd`` and ``Hdot - 2C`` skew-symmetric."""
        _, cos, sin = self._angles(q)
        omega = np.cumsum(as_vector(qd, self.n, "qd", batch=True), axis=-1)
        _, sin_diff = self._relative(cos, sin)
        coriolis_theta = self._mass_matrix * sin_diff * omega[..., None, :]
        return _congruence(coriolis_theta)

    def gravity(self, q: ArrayLike) -> Array:
        """``g = L^T (g0 mu cos theta)``, N m; zero in the default horizontal plane."""
        _, cos, _ = self._angles(q)
        return _suffix_sum(self.gravity_acceleration * self._gravity_moment * cos)


def paper_arm() -> PlanarArm:
    """The paper's arm (Section III, Fig. 1): three 1 m, 10 kg thin uniform rods, no gravity."""
    return PlanarArm(lengths=[1.0, 1.0, 1.0], masses=[10.0, 10.0, 10.0], name="planar3")


def uniform_planar_arm(n: int, length: float = 1.0, mass: float = 10.0, gravity: float = 0.0) -> PlanarArm:
    """An ``n``-link planar arm of identical thin rods (the paper's links by default)."""
    if n < 1:
        raise InvalidInputError(f"a planar arm needs at least one link, got {n}")
    return PlanarArm([length] * n, [mass] * n, gravity=gravity, name=f"planar{n}")

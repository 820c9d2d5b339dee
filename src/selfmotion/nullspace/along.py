"""The self-motion mode's 1-D equation along a traced curve: generalized force, potential, mass, damping.

THEORY.md, "The self-motion mode of a controller": with the tip held, ``q = q(sigma)``,
``qd = u sigma_dot``, multiplying (7) by ``u^T`` leaves

    m(sigma) sigma_ddot + (...) sigma_dot^2 = f(sigma) - d(sigma) sigma_dot,   m = u^T H u

with the generalized force ``f = u^T (tau(q, 0) - g(q))`` (N m per rad of arc; ``u^T J^T F = 0`` removes
every task force) and the potential ``V(sigma) = -integral f dsigma`` (J). Two ways to get ``f`` and ``d``:

* **analytic**, from the controller's :class:`~selfmotion.controllers.nullspace_law.NullspaceLaw`:
  joint spring ``f = -u^T K_n e``, ``d = u^T D_n u``; mass-weighted ``f = -u^T H kp e``,
  ``d = u^T H kv u``; ``- u^T g`` where gravity is not compensated; ``e = q - q_n``;
* **probe**, from the controller's torque itself: ``f = u^T (tau(q, 0) - g)``,
  ``d = -u^T (tau(q, h u) - tau(q, -h u)) / (2 h)`` (exact: Coriolis is quadratic in ``qd``).

The arm's joint damping and armature (:mod:`~selfmotion.nullspace.joint_dynamics`) add ``u^T diag(b) u``
to ``d`` and ``u^T diag(a) u`` to ``m``.

Angles: the traced curve's joints are continuous (a closed loop drifts by 2 pi in some). The posture
error is taken at the *physical* angle: a joint whose limits span less than 2 pi at the representative
modulo 2 pi inside (or nearest) its limits; any other revolute joint (continuous) modulo 2 pi nearest
to ``q_n``. Where that representative jumps (outside the limits) ``f`` jumps too: those intervals are
marked (``AlongCurve.jumps``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from scipy.integrate import cumulative_trapezoid

from ..controllers.nullspace_law import NullspaceLaw
from ..curves.curve import SelfMotionCurve
from ..kinematics.linalg import oriented_null_vector
from ..robots.base import Arm
from ..result_table import Table, fields_summary, series_columns
from ..typing import Array
from .joint_dynamics import JointDynamics
from .law import ResolvedLaw

#: Velocity step of the damping probe, rad/s (central differences are exact for a quadratic law).
PROBE_SPEED = 1e-3
TWO_PI = 2.0 * np.pi


def physical_angles(arm: Arm, q: Array, posture: Array) -> Array:
    """``q`` (..., n) with each revolute joint moved by a multiple of 2 pi to its physical angle (see module)."""
    q = np.array(q, dtype=float, copy=True)
    limits = arm.limits
    lower = np.full(arm.n, -np.inf) if limits.lower is None else limits.lower
    upper = np.full(arm.n, np.inf) if limits.upper is None else limits.upper
    for j in np.flatnonzero(arm.revolute):
        if upper[j] - lower[j] < TWO_PI:
            middle = 0.5 * (lower[j] + upper[j])
            q[..., j] -= TWO_PI * np.round((q[..., j] - middle) / TWO_PI)
        else:
            q[..., j] -= TWO_PI * np.round((q[..., j] - posture[j]) / TWO_PI)
    return q


def analytic_force(law: NullspaceLaw, u: Array, error: Array, H: Array | None) -> Array:
    """``f`` of the posture law alone (no gravity), (...,): ``-u^T K_n e`` or ``-u^T H kp e``."""
    spring = law.stiffness * error
    if law.posture_kind == "none":
        return np.zeros(u.shape[:-1])
    if law.posture_kind == "mass-weighted":
        assert H is not None
        spring = np.einsum("...ij,...j->...i", H, spring)
    return np.asarray(-np.einsum("...i,...i->...", u, spring))


def analytic_damping(law: NullspaceLaw, u: Array, H: Array) -> Array:
    """``d`` of the posture law, (...,): ``u^T D_n u`` or ``u^T H kv u`` (N m s/rad)."""
    if law.posture_kind == "none":
        return np.zeros(u.shape[:-1])
    if law.posture_kind == "mass-weighted":
        return np.asarray(np.einsum("...i,...ij,...j->...", u, H, law.damping * u))
    return np.asarray(np.einsum("...i,...i->...", u, law.damping * u))


def probe_force(resolved: ResolvedLaw, q: Array, u: Array, gravity: Array) -> float:
    """``u^T (tau(q, 0) - g)`` of the controller, N m."""
    tau = np.asarray(resolved.controller.step(q, np.zeros_like(q), 0.0), dtype=float)
    return float(u @ (tau - gravity))


def probe_damping(resolved: ResolvedLaw, q: Array, u: Array) -> float:
    """``-u^T d tau/d qd u`` of the controller by central differences at ``qd = 0``, N m s/rad."""
    step = resolved.controller.step
    plus = np.asarray(step(q, PROBE_SPEED * u, 0.0), dtype=float)
    minus = np.asarray(step(q, -PROBE_SPEED * u, 0.0), dtype=float)
    return float(-u @ (plus - minus) / (2.0 * PROBE_SPEED))


@dataclass(frozen=True, eq=False)
class AlongCurve:
    """The mode's terms at the curve's samples (S,), ``u`` along the direction of travel.

    Attributes:
        arc_length: sigma, rad.  q: physical configurations (S, n), rad.  u: unit tangents (S, n).
        force: ``f`` (N m).  potential: ``V = -int f`` (J), 0 at the first sample.
        gravity_potential: ``int u^T g`` (J) where gravity is not compensated, else ``None``.
        mass: ``m`` with armature (kg m^2).  damping: controller ``d`` (N m s/rad).
        arm_damping: the joints' own ``u^T diag(b) u``.  jumps: (S-1,) intervals where the physical angle jumps.
        inertia: ``H`` at the samples (S, n, n).  gravity: ``g`` (S, n).
    """

    arc_length: Array
    q: Array
    u: Array
    force: Array
    potential: Array
    gravity_potential: Array | None
    mass: Array
    damping: Array
    arm_damping: Array
    jumps: Array
    inertia: Array
    gravity: Array

    def summary(self) -> dict[str, Any]:
        """The fields by name (units in the Attributes; arrays as lists in JSON)."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row per sample: ``arc_length`` (rad), ``q1..`` (rad), ``u1..`` (1), ``force`` (N m),
        ``potential`` (J), ``gravity_potential`` (J, NaN where gravity is compensated), ``mass`` (kg m^2),
        ``damping`` and ``arm_damping`` (N m s/rad), ``gravity1..`` (N m); the inertia matrices and jumps
        are in :meth:`summary`."""
        gravity_potential = np.full(self.arc_length.shape, np.nan) if self.gravity_potential is None \
            else self.gravity_potential
        return series_columns([("arc_length", "rad", self.arc_length), ("q", "rad", self.q), ("u", "1", self.u),
                               ("force", "N m", self.force), ("potential", "J", self.potential),
                               ("gravity_potential", "J", gravity_potential), ("mass", "kg m^2", self.mass),
                               ("damping", "N m s/rad", self.damping),
                               ("arm_damping", "N m s/rad", self.arm_damping), ("gravity", "N m", self.gravity)])


def along_curve(curve: SelfMotionCurve, resolved: ResolvedLaw, dynamics: JointDynamics, method: str) -> AlongCurve:
    """:class:`AlongCurve` of ``curve`` under ``resolved`` (``method`` "analytic" or "probe")."""
    arm, kinetics = curve.arm, curve._require_splines()
    posture = resolved.posture if resolved.posture is not None else curve.q[0]
    q = physical_angles(arm, curve.q, posture)
    u, gravity = kinetics.null_vector, kinetics.torque_gravity
    H = np.array([arm.inertia(row) for row in q])
    if method == "analytic":
        law = resolved.law
        assert law is not None and law.posture is not None
        force = analytic_force(law, u, q - law.posture, H)
        if not law.compensates_gravity:
            force = force - np.einsum("ij,ij->i", u, gravity)
        damping = analytic_damping(law, u, H)
    else:
        force = np.array([probe_force(resolved, qi, ui, gi) for qi, ui, gi in zip(q, u, gravity)])
        damping = np.array([probe_damping(resolved, qi, ui) for qi, ui in zip(q, u)])
    sigma = curve.arc_length
    mass = np.einsum("si,sij,sj->s", u, H, u) + np.einsum("si,si->s", u, dynamics.armature * u)
    gravity_potential = None
    if not resolved.compensates_gravity:
        gravity_potential = cumulative_trapezoid(np.einsum("ij,ij->i", u, gravity), sigma, initial=0.0)
    shifts = np.round((q - curve.q) / TWO_PI)
    jumps = np.any(np.diff(shifts, axis=0) != 0, axis=1)
    potential = -cumulative_trapezoid(force, sigma, initial=0.0)
    law = resolved.law
    if method == "analytic" and law is not None and law.posture is not None and law.posture_kind == "joint-spring":
        spring = 0.5 * np.einsum("si,si->s", q - law.posture, law.stiffness * (q - law.posture))
        potential = spring - spring[0] + (0.0 if gravity_potential is None else gravity_potential)
    return AlongCurve(arc_length=sigma, q=q, u=u, force=force,
                      potential=potential, gravity_potential=gravity_potential,
                      mass=mass, damping=damping, arm_damping=np.einsum("si,si->s", u, dynamics.damping * u),
                      jumps=jumps, inertia=H, gravity=gravity)


def exact_point(curve: SelfMotionCurve, arc_length: float, posture: Array) -> tuple[Array, Array]:
    """The physical configuration at ``arc_length`` (Newton-projected) and its unit tangent along the travel."""
    arm = curve.arm
    q = curve.configuration_at(arc_length)
    u = oriented_null_vector(arm.jacobian(q))
    drift = (curve.q[-1] - curve.q[0]) / curve.length if curve.closed else 0.0
    tangent = curve.position_spline(float(curve.wrap_arc_length(arc_length)), 1) + drift
    if float(u @ tangent) < 0:
        u = -u
    return physical_angles(arm, q, posture), u


def force_function(curve: SelfMotionCurve, resolved: ResolvedLaw, method: str) -> Callable[[float], float]:
    """``sigma -> f(sigma)`` evaluated exactly at the projected configuration (N m)."""
    arm = curve.arm
    posture = resolved.posture if resolved.posture is not None else curve.q[0]

    def force(sigma: float) -> float:
        q, u = exact_point(curve, sigma, posture)
        g = arm.gravity(q)
        if method == "probe":
            return probe_force(resolved, q, u, g)
        law = resolved.law
        assert law is not None and law.posture is not None
        H = arm.inertia(q) if law.posture_kind == "mass-weighted" else None
        value = float(analytic_force(law, u, q - law.posture, H))
        return value if law.compensates_gravity else value - float(u @ g)

    return force

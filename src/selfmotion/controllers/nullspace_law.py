"""What a torque controller does in the null space, as data: its posture law, its projector, what it compensates.

Every torque controller of the form ``tau = J^T F + P tau_0 + tau_comp`` (docs/nullspace-gains.md,
"Choosing null-space gains") is described, for the analysis of its self-motion mode, by:

* the posture law ``tau_0``:

  - ``"joint-spring"``: ``tau_0 = K_n (q_n - q) - D_n qd`` with ``K_n`` (N m/rad) and ``D_n``
    (N m s/rad) diagonal, one value per joint (Franka's scalar ``k_ns`` is ``K_n = k_ns I``);
  - ``"mass-weighted"``: ``tau_0 = H (kp (q_n - q) - kv qd)`` with ``kp`` (1/s^2) and ``kv`` (1/s)
    one value per joint (robosuite's ``nullspace_torques``);
  - ``"none"``: no posture term (libfranka's example);

* the projector ``P = I - J^T X``: ``"kinematic"`` (``X = (J^+)^T``), ``"damped"`` (``X`` from the
  damped pseudoinverse ``(J J^T + lambda^2 I)^-1 J``, ``projector_damping = lambda``),
  ``"dynamically-consistent"`` (``X = Jbar^T``), or ``"none"`` (no posture term to project);
* what the torque the arm's joints feel compensates: gravity ``g`` and Coriolis ``c(q, qd)``.

``u^T P = u^T`` for every such projector (``u^T J^T = 0``), so the projector never changes the
self-motion mode; it is recorded for the sampled-control check and the docs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from ..typing import Array

PostureKind = Literal["joint-spring", "mass-weighted", "none"]
ProjectorKind = Literal["kinematic", "damped", "dynamically-consistent", "none"]


@dataclass(frozen=True)
class NullspaceLaw:
    """A controller's null-space behaviour (see the module docstring).

    Attributes:
        posture_kind: ``"joint-spring"``, ``"mass-weighted"`` or ``"none"``.
        stiffness: (n,) ``K_n`` in N m/rad (joint spring) or ``kp`` in 1/s^2 (mass-weighted); zeros for none.
        damping: (n,) ``D_n`` in N m s/rad (joint spring) or ``kv`` in 1/s (mass-weighted); zeros for none.
        posture: (n,) ``q_n`` in rad, or ``None`` where the controller takes it at its first step.
        projector: ``"kinematic"``, ``"damped"``, ``"dynamically-consistent"`` or ``"none"``.
        projector_damping: ``lambda`` of a damped projector (0 otherwise), in the Jacobian's units.
        compensates_gravity: the torque the joints feel includes ``+g(q)`` (from the controller or the robot).
        compensates_coriolis: it includes the joint-space ``+c(q, qd)`` whole (what the self-motion mode sees,
            ``u^T tau_comp``); a task-space Coriolis force ``J^T mu`` (Khatib's) does not count: ``u^T J^T = 0``.
    """

    posture_kind: PostureKind
    stiffness: Array
    damping: Array
    posture: Array | None
    projector: ProjectorKind
    projector_damping: float
    compensates_gravity: bool
    compensates_coriolis: bool

    def posture_torque(self, q: Array, qd: Array, inertia: Array | None = None) -> Array:
        """``tau_0`` (n,), N m, at ``(q, qd)``; the mass-weighted law needs ``inertia`` ``H(q)``."""
        if self.posture_kind == "none":
            return np.zeros_like(np.asarray(q, dtype=float))
        posture = np.asarray(q, dtype=float) if self.posture is None else self.posture
        acceleration = self.stiffness * (posture - q) - self.damping * qd
        if self.posture_kind == "joint-spring":
            return np.asarray(acceleration)
        if inertia is None:
            raise ValueError("the mass-weighted posture law needs the inertia H(q)")
        return np.asarray(inertia @ acceleration)

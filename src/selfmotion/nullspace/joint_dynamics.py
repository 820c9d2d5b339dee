"""The arm's own joint dynamics that the self-motion mode feels: viscous damping, rotor armature, dry friction.

THEORY.md, "The self-motion mode of a controller": along the curve the mode's mass is ``m = u^T H u``
and its damping ``d = u^T D_n u``. A joint's own viscous damping ``b_i`` (N m s/rad) and rotor armature
``a_i`` (kg m^2, reflected rotor inertia, added to ``H_ii``) add ``u^T diag(b) u`` to ``d`` and
``u^T diag(a) u`` to ``m``; a dry (Coulomb) friction ``f_i`` (N m) holds the elbow anywhere within
``sum_i |u_i| f_i`` N m of generalized force of the equilibrium (a dead band, not a damping).

Read from the arm's description:

* URDF (:class:`~selfmotion.robots.urdf.UrdfArm`): ``<dynamics damping="b" friction="f">`` of each
  joint (URDF has no armature);
* MJCF (:class:`~selfmotion.robots.mjcf.MjcfArm`): MuJoCo's compiled ``dof_damping``, ``dof_armature``,
  ``dof_frictionloss`` (defaults and classes applied by MuJoCo's compiler);
* any other arm: none.

Note that the MuJoCo engine keeps the damping but zeroes armature and disables friction (a constraint).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

from typing import Any

import numpy as np

from ..result_table import Table, fields_summary, series_columns
from ..robots.base import Arm
from ..typing import Array


@dataclass(frozen=True, eq=False)
class JointDynamics:
    """Per-joint damping ``b`` (N m s/rad), armature ``a`` (kg m^2) and dry friction ``f`` (N m), each (n,)."""

    damping: Array
    armature: Array
    friction: Array
    source: str

    def summary(self) -> dict[str, Any]:
        """``damping`` (N m s/rad), ``armature`` (kg m^2), ``friction`` (N m), each (n,), and ``source``."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row per joint: ``joint`` (from 1), ``damping`` (N m s/rad), ``armature`` (kg m^2), ``friction`` (N m)."""
        joints = np.arange(1, len(self.damping) + 1)
        return series_columns([("joint", "1", joints), ("damping", "N m s/rad", self.damping),
                               ("armature", "kg m^2", self.armature), ("friction", "N m", self.friction)])

    @classmethod
    def none(cls, n: int) -> "JointDynamics":
        """No joint dynamics (the controller's rigid-body model alone)."""
        zero = np.zeros(n)
        return cls(zero, zero.copy(), zero.copy(), "none")


def _number(text: str | None) -> float:
    try:
        value = float(text) if text is not None else 0.0
    except ValueError:
        return 0.0
    return value if np.isfinite(value) and value > 0 else 0.0


def declared_joint_dynamics(arm: Arm) -> JointDynamics:
    """The damping, armature and friction the arm's URDF or MJCF declares (zeros where it declares none)."""
    # Lazy for start-up time (LAZY_FOR_START_UP in tests/test_import_graph.py): the URDF and MJCF arms pull in
    # Pinocchio (and MuJoCo), which a planar arm's analysis never needs.
    from ..robots.mjcf import MjcfArm
    from ..robots.urdf import UrdfArm

    n, names = arm.n, list(arm.joint_names)
    if isinstance(arm, MjcfArm):
        from ..engines.mujoco_model import compile_mjcf  # MuJoCo: only an MJCF arm gets here

        model = compile_mjcf(arm.__getstate__()["origin"])
        found = {model.joint(i).name: int(model.jnt_dofadr[i]) for i in range(model.njnt)}
        dofs = [found[name] for name in names]
        return JointDynamics(np.array(model.dof_damping[dofs], dtype=float),
                             np.array(model.dof_armature[dofs], dtype=float),
                             np.array(model.dof_frictionloss[dofs], dtype=float), "MJCF")
    if isinstance(arm, UrdfArm):
        root = ET.fromstring(arm.__getstate__()["text"])
        damping, friction = np.zeros(n), np.zeros(n)
        for joint in root.iter("joint"):
            name = joint.get("name")
            dynamics = joint.find("dynamics")
            if name in names and dynamics is not None:
                index = names.index(name)
                damping[index] = _number(dynamics.get("damping"))
                friction[index] = _number(dynamics.get("friction"))
        return JointDynamics(damping, np.zeros(n), friction, "URDF <dynamics>")
    return JointDynamics.none(n)

"""An arm described by an MJCF file (MuJoCo's format), read as MuJoCo compiles it.

:class:`MjcfArm` is a :class:`~selfmotion.robots.urdf.UrdfArm` whose full model
comes from ``pinocchio.buildModelFromMJCF``; everything else (the chain to the
tip, locked joints, the task) is the same, so the MuJoCo engine and the
controller use one description. What MuJoCo compiled (``mujoco.MjModel``, so
defaults classes, ``angle="degree"`` and ``autolimits`` mean what they mean to
MuJoCo) replaces Pinocchio's reading where the two could differ:

* joints: the chain from the world to the tip frame (default: the deepest body of
  the unbranched chain, like URDF arms); every other joint is locked at 0
  clipped into its range (the MuJoCo engine removes locked joints from the MJCF
  and needs that value to be 0);
* tip frame: a body of the MJCF (Pinocchio names body frames after the bodies);
* position limits: the ``range`` of the joints MuJoCo compiled as limited (rad or m);
  MJCF has no velocity limits;
* effort limits (:func:`joint_effort`): what the actuators on the joint can
  deliver, ``gear`` times the actuator force bound (its ``forcerange``, or for a
  motor ``gainprm[0]`` times its ``ctrlrange``), summed over the joint's actuators,
  then clipped by the joint's ``actuatorfrcrange``, as MuJoCo clamps
  ``qfrc_actuator``; an asymmetric range gives its smaller magnitude.
  :attr:`MjcfArm.effort_sources` says which element gave each limit;
* armature: MuJoCo's ``dof_armature`` as Pinocchio's ``model.armature`` (added to the
  diagonal of ``H`` by CRBA, and ``armature * qdd`` to RNEA's torque);
* ``gravcomp``: one value ``c`` for every body the arm's joints carry, modelled as
  gravity scaled by ``1 - c`` in Pinocchio's model (MuJoCo applies ``-c m g`` at each
  body's centre of mass, a passive force), so ``g(q)`` is the uncompensated part;
  :attr:`~selfmotion.robots.urdf.UrdfArm.gravity_vector` stays the world's gravity;
* gravity: the MJCF's ``<option gravity>``, unless ``gravity`` is given.

What neither engine models is refused at load with one line naming the element
(:func:`selfmotion.robots.mjcf_dynamics.dynamics_refusals`); actuators that push
the joints by themselves (servos) only when simulated
(:meth:`MjcfArm.check_simulable`).
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from ..errors import UrdfError
from .mjcf_dynamics import (actuation_refusals, compile_mjcf, dynamics_refusals, gravcomp_fraction, joint_effort,
                            joint_id, moving_bodies)
from .urdf import UrdfArm
from .urdf_model import lock_configuration, native_stderr, read_source


def is_mjcf(text: str) -> bool:
    """Whether XML text is an MJCF model (root element ``<mujoco>``)."""
    try:
        return ET.fromstring(text).tag == "mujoco"
    except ET.ParseError:
        return False


class MjcfArm(UrdfArm):
    """A serial arm from an MJCF file (same keywords as :class:`~selfmotion.robots.urdf.UrdfArm`).

    Args:
        mjcf: path to an MJCF ``.xml`` file (a path, so that its includes and assets resolve).
        **options: ``tip``, ``task``, ``locked_joints``, ``gravity``, ``name``.

    Raises:
        UrdfError: what :class:`~selfmotion.robots.urdf.UrdfArm` refuses, a file MuJoCo cannot
            compile, and an element whose dynamics neither engine models (one line naming it).
    """

    _FORMAT = "MJCF"

    def __init__(self, mjcf: str | os.PathLike[str], **options: Any) -> None:
        text, origin = read_source(mjcf, "MJCF")
        if not is_mjcf(text):
            raise UrdfError(f"{origin} is not an MJCF file: its root element is not <mujoco>")
        if not Path(origin).is_file():
            raise UrdfError("an MJCF arm needs its file path (includes and assets are relative to it)")
        if options.get("gravity") is None:
            options["gravity"] = np.array(self._compiled(origin).opt.gravity, dtype=float)
        self._build(text, origin, **options)
        self._check_same_reading()

    def _compiled(self, origin: str) -> Any:
        """MuJoCo's model of the file (compiled once per arm; never modified)."""
        compiled = self.__dict__.get("_mujoco_model")
        if compiled is None:
            compiled = self.__dict__["_mujoco_model"] = compile_mjcf(origin)
        return compiled

    def _read_model(self, text: str, origin: str) -> tuple[ET.Element, pin.Model]:
        root = ET.fromstring(text)
        if not Path(origin).is_file():
            raise UrdfError("an MJCF arm needs its file path (includes and assets are relative to it)")
        with native_stderr() as log:
            try:
                model = pin.buildModelFromMJCF(str(origin))
            except Exception as exc:  # C++ errors
                failure: Exception | None = exc
            else:
                failure = None
        if failure is not None:
            raise UrdfError(f"Pinocchio cannot build a model from {origin}: {'; '.join(log) or failure}") from None
        root.set("name", root.get("model", Path(origin).stem))
        self._read_origin = origin
        self._full_model = model
        self._all_effort_sources = _take_mujoco_reading(self._compiled(origin), model, origin)
        return root, model

    def _felt_gravity_fraction(self, model: pin.Model) -> float:
        """1 - the bodies' ``gravcomp``, after refusing what neither engine models (called by the build,
        after :meth:`_read_model`)."""
        origin = self._read_origin
        compiled = self._compiled(origin)
        joints = [joint_id(compiled, name) for name in model.names[1:]]
        refusals = dynamics_refusals(compiled, joints)
        if refusals:
            raise UrdfError(f"{origin}: {refusals[0]}"
                            + (f" (and {len(refusals) - 1} more such elements)" if len(refusals) > 1 else ""))
        self._gravcomp = gravcomp_fraction(compiled, moving_bodies(compiled, joints))
        return 1.0 - self._gravcomp

    def _check_same_reading(self) -> None:
        """Pinocchio's model must be MuJoCo's at a probe configuration: the mass matrix (with armature),
        the gravity torque less gravcomp and the tip body's placement; else one line saying what differs."""
        import mujoco

        compiled = self._compiled(self._origin)
        data = mujoco.MjData(compiled)
        full = self._full_model
        q_lock = lock_configuration(full, {full.getJointId(name): value
                                           for name, value in dict(self._options["locked_joints"]).items()})
        for name in self.locked_joint_names:  # the locked joints where Pinocchio locked them
            joint, index = full.joints[full.getJointId(name)], joint_id(compiled, name)
            if joint.nv == 1 and int(compiled.jnt_type[index]) in (int(mujoco.mjtJoint.mjJNT_HINGE),
                                                                   int(mujoco.mjtJoint.mjJNT_SLIDE)):
                start = joint.idx_q
                value = q_lock[start] if joint.nq == 1 else np.arctan2(q_lock[start + 1], q_lock[start])
                data.qpos[compiled.jnt_qposadr[index]] = value
        joints = [joint_id(compiled, name) for name in self.joint_names]
        dofs = np.array([compiled.jnt_dofadr[index] for index in joints])
        q = 0.3 + 0.1 * np.arange(self.n)
        data.qpos[[compiled.jnt_qposadr[index] for index in joints]] = q
        mujoco.mj_forward(compiled, data)
        mass = np.zeros((compiled.nv, compiled.nv))
        mujoco.mj_fullM(compiled, data, mass)
        # at qd = 0: qfrc_bias is g(q) and qfrc_passive the gravcomp force (damping is zero)
        differences = {
            "mass matrices": (mass[np.ix_(dofs, dofs)], self.inertia(q),
                              "check the moving bodies' <inertial> (or the geoms MuJoCo infers them from)"),
            "gravity torques": (data.qfrc_bias[dofs] - data.qfrc_passive[dofs], self.gravity(q),
                                "an element Pinocchio does not read"),
        }
        tip = int(mujoco.mj_name2id(compiled, mujoco.mjtObj.mjOBJ_BODY, self.tip_frame))
        if tip >= 0:
            placement = self._placement(q)
            differences["tip placements"] = (np.concatenate([data.xpos[tip], data.xmat[tip]]),
                                             np.concatenate([placement.translation, placement.rotation.ravel()]),
                                             "check the joints' ref and the bodies' frames")
        for what, (theirs, mine, hint) in differences.items():
            worst = float(np.abs(theirs - mine).max(initial=0.0))
            if worst > 1e-8 * max(1.0, float(np.abs(mine).max(initial=0.0))):
                raise UrdfError(f"Pinocchio and MuJoCo read {self._origin} differently: their {what} differ by"
                                f" {worst:.3g} at q = 0.3 + 0.1 k rad; {hint}")

    @property
    def effort_sources(self) -> tuple[str, ...]:
        """Where each joint's effort limit came from, one line per joint (``"joint1: 87 N m = ..."``)."""
        return tuple(self._all_effort_sources[name] for name in self.joint_names)

    @property
    def gravcomp(self) -> float:
        """The MJCF's ``gravcomp`` of the bodies the arm moves (0: none); the model feels ``1 - gravcomp``."""
        return self._gravcomp

    def unmodelled_actuation(self) -> tuple[str, ...]:
        """One line per actuator that pushes the arm's joints by itself at zero control (a servo's
        ``kp (ctrl - q) - kv qd``, a bias force): MuJoCo would apply it, the controller's model and the
        built-in engine do not."""
        compiled = self._compiled(self._origin)
        return tuple(actuation_refusals(compiled, [joint_id(compiled, name) for name in self.joint_names]))

    def check_simulable(self) -> None:
        """Raise :class:`~selfmotion.errors.UrdfError` (one line, naming the actuator) if a simulation would
        run two different arms (:meth:`unmodelled_actuation`)."""
        refusals = self.unmodelled_actuation()
        if refusals:
            raise UrdfError(f"{self._origin}: {refusals[0]}"
                            + (f" (and {len(refusals) - 1} more such actuators)" if len(refusals) > 1 else ""))


def _take_mujoco_reading(compiled: Any, model: pin.Model, origin: str) -> dict[str, str]:
    """Put MuJoCo's armature, position ranges and effort limits into Pinocchio's full ``model``
    (in place); returns where each joint's effort limit came from."""
    sources: dict[str, str] = {}
    for index in range(1, model.njoints):
        name = model.names[index]
        joint = model.joints[index]
        mujoco_id = joint_id(compiled, name)
        if mujoco_id < 0:
            raise UrdfError(f"{origin}: Pinocchio reads a joint {name!r} that MuJoCo's model of the file does not have")
        if joint.nv != 1:
            continue  # a free or ball joint: refused later, on the chain, or locked
        dof = int(compiled.jnt_dofadr[mujoco_id])
        model.armature[joint.idx_v] = float(compiled.dof_armature[dof])
        if joint.nq == 1:
            limited = bool(compiled.jnt_limited[mujoco_id])
            low, high = compiled.jnt_range[mujoco_id] if limited else (-np.inf, np.inf)
            model.lowerPositionLimit[joint.idx_q], model.upperPositionLimit[joint.idx_q] = low, high
        effort, source = joint_effort(compiled, mujoco_id)
        model.effortLimit[joint.idx_v] = effort
        sources[name] = source
    return sources

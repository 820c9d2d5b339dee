"""What MuJoCo's compiled model of an MJCF adds to the dynamics of an arm: effort limits, ``gravcomp``, refusals.

Every function reads a compiled ``mujoco.MjModel`` (never modifies it for good) and
the MuJoCo ids of the arm's moving joints; :class:`~selfmotion.robots.mjcf.MjcfArm`
uses them. The arm is driven by joint torques (``qfrc_applied`` in the MuJoCo
engine), so its effort limit is what its actuators could deliver:

* actuator force ``f = gain * ctrl + bias``, clamped to ``forcerange`` (``forcelimited``);
  for a motor (``gaintype="fixed"``, no bias, no activation dynamics)
  ``f = gainprm[0] * ctrl`` with ``ctrl`` clamped to ``ctrlrange`` (``ctrllimited``);
* joint torque (N m, or N for a slide) ``gear * f``, summed over the joint's actuators
  (joint transmission), then clamped to the joint's ``actuatorfrcrange`` (MuJoCo clamps
  ``qfrc_actuator`` so);
* the effort limit is the smaller magnitude of that range's ends (a symmetric bound).

Refused (:func:`dynamics_refusals`), one line naming the element, because neither
Pinocchio's model nor the built-in engine has it while MuJoCo would apply it: joint
springs (``stiffness``), ``actuatorgravcomp``, a ``gravcomp`` that differs between the
bodies the arm moves, tendons with stiffness, damping or armature on them, active
equality constraints on them, actuator armature or damping, fluid forces, and any
other passive force MuJoCo computes beyond the joints' linear ``damping`` (probed).
Joint ``damping`` is kept in MuJoCo (like a URDF's) and not in the controller's model;
``frictionloss``, limits and contacts are constraints, off in the MuJoCo engine.
:func:`actuation_refusals` lists the actuators that push the arm at zero control.
"""

from __future__ import annotations

import tempfile

import math
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..errors import MissingDependencyError, UrdfError


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError:  # pragma: no cover - mujoco is a dependency
        raise MissingDependencyError("reading an MJCF file needs the mujoco package: pip install 'mujoco>=3.14'") from None
    return mujoco


def _name(model: Any, kind: Any, index: int) -> str:
    name = _mujoco().mj_id2name(model, kind, int(index))
    return repr(name) if name else f"#{index}"


def joint_id(model: Any, name: str) -> int:
    """MuJoCo's id of the joint called ``name`` (-1 if none)."""
    mujoco = _mujoco()
    return int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name))


def moving_bodies(model: Any, joints: Sequence[int]) -> set[int]:
    """Ids of the bodies the joints ``joints`` carry: their own bodies and everything below them."""
    roots = {int(model.jnt_bodyid[joint]) for joint in joints}
    moving: set[int] = set()
    for body in range(1, model.nbody):  # MuJoCo numbers a parent before its children
        if body in roots or int(model.body_parentid[body]) in moving:
            moving.add(body)
    return moving


def _is_motor(model: Any, actuator: int) -> bool:
    mujoco = _mujoco()
    return (int(model.actuator_gaintype[actuator]) == int(mujoco.mjtGain.mjGAIN_FIXED)
            and int(model.actuator_biastype[actuator]) == int(mujoco.mjtBias.mjBIAS_NONE)
            and int(model.actuator_dyntype[actuator]) == int(mujoco.mjtDyn.mjDYN_NONE))


def _force_range(model: Any, actuator: int) -> tuple[float, float, str]:
    """The range of actuator ``actuator``'s force as MuJoCo clamps it, and what bounds it."""
    low, high, what = -math.inf, math.inf, "unbounded (no forcerange, no ctrlrange)"
    if _is_motor(model, actuator) and model.actuator_ctrllimited[actuator]:
        gain = float(model.actuator_gainprm[actuator, 0])
        low, high = sorted(gain * float(value) for value in model.actuator_ctrlrange[actuator])
        lo, hi = model.actuator_ctrlrange[actuator]
        what = f"ctrlrange [{lo:g}, {hi:g}]" + ("" if gain == 1.0 else f" x gain {gain:g}")
    if model.actuator_forcelimited[actuator]:
        force_low, force_high = (float(value) for value in model.actuator_forcerange[actuator])
        if force_low > low or force_high < high:
            what = f"forcerange [{force_low:g}, {force_high:g}]"
        low, high = max(low, force_low), min(high, force_high)
    return low, high, what


def _joint_actuators(model: Any, joint: int) -> list[int]:
    mujoco = _mujoco()
    through_joint = {int(mujoco.mjtTrn.mjTRN_JOINT), int(mujoco.mjtTrn.mjTRN_JOINTINPARENT)}
    return [actuator for actuator in range(model.nu)
            if int(model.actuator_trntype[actuator]) in through_joint and int(model.actuator_trnid[actuator, 0]) == joint]


def joint_effort(model: Any, joint: int) -> tuple[float, str]:
    """The effort limit of joint ``joint`` (N m or N; ``inf``: none) and one line saying where it came from."""
    mujoco = _mujoco()
    name = _name(model, mujoco.mjtObj.mjOBJ_JOINT, joint)
    unit = "N" if int(model.jnt_type[joint]) == int(mujoco.mjtJoint.mjJNT_SLIDE) else "N m"
    low, high, parts = 0.0, 0.0, []
    actuators = _joint_actuators(model, joint)
    for actuator in actuators:
        force_low, force_high, what = _force_range(model, actuator)
        gear = float(model.actuator_gear[actuator, 0])
        kind = "motor" if _is_motor(model, actuator) else "actuator"
        label = f"{kind} {_name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, actuator)}"
        if gear == 0.0:
            parts.append(f"{label} (gear 0, no torque)")
            continue
        torque_low, torque_high = sorted((gear * force_low, gear * force_high))
        low, high = low + torque_low, high + torque_high
        parts.append(f"{label}: {what} x gear {gear:g}" if math.isfinite(torque_high - torque_low)
                     else f"{label}: {what}")
    if not actuators:
        low, high = -math.inf, math.inf
    if model.jnt_actfrclimited[joint]:
        range_low, range_high = (float(value) for value in model.jnt_actfrcrange[joint])
        binding = range_low > low or range_high < high
        low, high = max(low, range_low), min(high, range_high)
        parts.append(f"{'clipped by ' if binding and actuators else ''}the joint's actuatorfrcrange"
                     f" [{range_low:g}, {range_high:g}]" + ("" if binding else " (not binding)"))
    effort = min(-low, high)
    uncounted = [f"actuator {_name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, actuator)} drives it through a tendon"
                 " (not counted)" for actuator in range(model.nu)
                 if int(model.actuator_trntype[actuator]) == int(mujoco.mjtTrn.mjTRN_TENDON)
                 and joint in _tendon_bodies_and_joints(model, int(model.actuator_trnid[actuator, 0]))[1]]
    if not parts:
        return math.inf, f"{name}: no effort limit ({'; '.join(uncounted) or 'no actuator on it, no actuatorfrcrange'})"
    parts.extend(uncounted)
    if not effort > 0.0:
        return math.inf, f"{name}: no usable effort limit (torque range [{low:g}, {high:g}] {unit} from {'; '.join(parts)})"
    if not math.isfinite(effort):
        return math.inf, f"{name}: no effort limit ({'; '.join(parts)})"
    asymmetric = "" if -low == high else f", the smaller end of [{low:g}, {high:g}]"
    return effort, f"{name}: {effort:g} {unit} from {'; '.join(parts)}{asymmetric}"


def gravcomp_fraction(model: Any, bodies: set[int]) -> float:
    """The ``gravcomp`` common to the massive bodies ``bodies`` (0 if none; see :func:`dynamics_refusals`)."""
    values = {float(model.body_gravcomp[body]) for body in bodies if model.body_mass[body] > 0.0}
    return values.pop() if len(values) == 1 else 0.0


def _tendon_bodies_and_joints(model: Any, tendon: int) -> tuple[set[int], set[int]]:
    mujoco = _mujoco()
    bodies, joints = set(), set()
    start = int(model.tendon_adr[tendon])
    for wrap in range(start, start + int(model.tendon_num[tendon])):
        kind, index = int(model.wrap_type[wrap]), int(model.wrap_objid[wrap])
        if kind == int(mujoco.mjtWrap.mjWRAP_JOINT):
            joints.add(index)
        elif kind == int(mujoco.mjtWrap.mjWRAP_SITE):
            bodies.add(int(model.site_bodyid[index]))
        elif kind in (int(mujoco.mjtWrap.mjWRAP_SPHERE), int(mujoco.mjtWrap.mjWRAP_CYLINDER)):
            bodies.add(int(model.geom_bodyid[index]))
    return bodies, joints


def _tendon_moves(model: Any, tendon: int, joints: set[int], bodies: set[int]) -> bool:
    on_bodies, on_joints = _tendon_bodies_and_joints(model, tendon)
    return bool(on_joints & joints) or bool(on_bodies & bodies)


def _equality_moves(model: Any, equality: int, joints: set[int], bodies: set[int]) -> bool:
    mujoco = _mujoco()
    kind = int(model.eq_type[equality])
    objects = [int(model.eq_obj1id[equality]), int(model.eq_obj2id[equality])]
    if kind == int(mujoco.mjtEq.mjEQ_JOINT):
        return any(index in joints for index in objects)
    if kind in (int(mujoco.mjtEq.mjEQ_CONNECT), int(mujoco.mjtEq.mjEQ_WELD)):
        if int(getattr(model, "eq_objtype", [int(mujoco.mjtObj.mjOBJ_BODY)] * model.neq)[equality]) == int(
                mujoco.mjtObj.mjOBJ_SITE):
            objects = [int(model.site_bodyid[index]) if index >= 0 else 0 for index in objects]
        return any(index in bodies for index in objects)
    if kind == int(mujoco.mjtEq.mjEQ_TENDON):
        return any(index >= 0 and _tendon_moves(model, index, joints, bodies) for index in objects)
    return True


def _nonzero(model: Any, field: str, index: int) -> bool:
    values = getattr(model, field, None)  # fields that older MuJoCo versions do not have
    return values is not None and bool(np.any(np.asarray(values[index]) != 0.0))


def _actuator_moves(model: Any, actuator: int, joints: set[int], bodies: set[int]) -> bool:
    mujoco = _mujoco()
    kind, target = int(model.actuator_trntype[actuator]), int(model.actuator_trnid[actuator, 0])
    if kind in (int(mujoco.mjtTrn.mjTRN_JOINT), int(mujoco.mjtTrn.mjTRN_JOINTINPARENT)):
        return target in joints
    if kind == int(mujoco.mjtTrn.mjTRN_TENDON):
        return _tendon_moves(model, target, joints, bodies)
    if kind in (int(mujoco.mjtTrn.mjTRN_SITE), int(mujoco.mjtTrn.mjTRN_SLIDERCRANK)):
        return int(model.site_bodyid[target]) in bodies
    if kind == int(mujoco.mjtTrn.mjTRN_BODY):
        return target in bodies
    return True


def dynamics_refusals(model: Any, joint_ids: Sequence[int]) -> list[str]:
    """One line per MJCF element on the arm (moving joints ``joint_ids``) that MuJoCo applies and
    neither engine models (see the module docstring); empty if none."""
    mujoco = _mujoco()
    joints, bodies = set(joint_ids), moving_bodies(model, joint_ids)
    obj = mujoco.mjtObj
    lines = []
    for joint in joint_ids:
        name = _name(model, obj.mjOBJ_JOINT, joint)
        if _nonzero(model, "jnt_stiffness", joint) or _nonzero(model, "jnt_stiffnesspoly", joint):
            lines.append(f"joint {name} has stiffness {float(model.jnt_stiffness[joint]):g} (a spring toward"
                         " springref), which neither engine models: remove it, or lock the joint")
        if _nonzero(model, "jnt_actgravcomp", joint):
            lines.append(f"joint {name} has actuatorgravcomp=\"true\" (gravity compensation through its actuators),"
                         " which neither engine models: remove it (a body's plain gravcomp is modelled)")
    values = {body: float(model.body_gravcomp[body]) for body in sorted(bodies) if model.body_mass[body] > 0.0}
    if len(set(values.values())) > 1:
        shown = ", ".join(f"{_name(model, obj.mjOBJ_BODY, body)} {value:g}" for body, value in values.items())
        lines.append(f"gravcomp differs between the bodies the arm moves ({shown}); selfmotion models one"
                     " gravcomp for all of them (gravity scaled by 1 - gravcomp): give them the same value")
    for tendon in range(model.ntendon):
        passive = [field for field in ("stiffness", "damping", "armature") if _nonzero(model, f"tendon_{field}", tendon)]
        if passive and _tendon_moves(model, tendon, joints, bodies):
            lines.append(f"tendon {_name(model, obj.mjOBJ_TENDON, tendon)} has {' and '.join(passive)} on the arm's"
                         " joints, which neither engine models: remove it, or lock the joints it spans")
    active = getattr(model, "eq_active0", getattr(model, "eq_active", None))
    for equality in range(model.neq):
        if (active is None or active[equality]) and _equality_moves(model, equality, joints, bodies):
            kind = mujoco.mjtEq(int(model.eq_type[equality])).name[len("mjEQ_"):].lower()
            lines.append(f"equality constraint <{kind}> {_name(model, obj.mjOBJ_EQUALITY, equality)} couples the"
                         " arm's joints or bodies, and neither engine models it (Pinocchio's chain is serial,"
                         " MuJoCo's constraints are off): remove it, or lock the joints it couples")
    for actuator in range(model.nu):
        passive = [field for field in ("armature", "damping") if _nonzero(model, f"actuator_{field}", actuator)]
        if passive and _actuator_moves(model, actuator, joints, bodies):
            lines.append(f"actuator {_name(model, obj.mjOBJ_ACTUATOR, actuator)} has {' and '.join(passive)},"
                         " which neither engine models: remove it")
    if model.opt.density > 0.0 or model.opt.viscosity > 0.0 or np.any(model.opt.wind != 0.0):
        lines.append("<option density/viscosity/wind> applies fluid forces, which neither engine models:"
                     " set them to 0")
    if not lines:
        lines.extend(_unexplained_passive_force(model, joint_ids))
    return lines


def _probe(model: Any, joint_ids: Sequence[int]) -> tuple[Any, np.ndarray]:
    """MjData at a probe state of the arm (joints at 0.3, speeds 0.5, zero control), and the arm's dofs."""
    mujoco = _mujoco()
    data = mujoco.MjData(model)
    dofs = np.array([int(model.jnt_dofadr[joint]) for joint in joint_ids], dtype=int)
    data.qpos[[int(model.jnt_qposadr[joint]) for joint in joint_ids]] = 0.3
    data.qvel[dofs] = 0.5
    return data, dofs


def _unexplained_passive_force(model: Any, joint_ids: Sequence[int]) -> list[str]:
    """Passive force on the arm's joints beyond linear damping (gravcomp off: gravity zeroed while probing)."""
    mujoco = _mujoco()
    gravity = np.array(model.opt.gravity)
    model.opt.gravity[:] = 0.0
    try:
        data, dofs = _probe(model, joint_ids)
        mujoco.mj_forward(model, data)
        residual = data.qfrc_passive[dofs] + model.dof_damping[dofs] * data.qvel[dofs]
    finally:
        model.opt.gravity[:] = gravity
    if np.abs(residual).max(initial=0.0) <= 1e-9 * max(1.0, float(np.abs(data.qfrc_passive).max(initial=0.0))):
        return []
    worst = int(np.argmax(np.abs(residual)))
    return [f"MuJoCo applies a passive force of {residual[worst]:.3g} on joint"
            f" {_name(model, mujoco.mjtObj.mjOBJ_JOINT, joint_ids[worst])} beyond its linear damping (at q = 0.3,"
            " qd = 0.5), which neither engine models: remove the MJCF element that makes it"]


def actuation_refusals(model: Any, joint_ids: Sequence[int]) -> list[str]:
    """One line per actuator on the arm that pushes it at zero control (a bias: a servo's
    ``kp (ctrl - q) - kv qd``), probed at a state of the arm; empty if none."""
    mujoco = _mujoco()
    joints, bodies = set(joint_ids), moving_bodies(model, joint_ids)
    moving = [actuator for actuator in range(model.nu) if _actuator_moves(model, actuator, joints, bodies)]
    if not moving:
        return []
    data, _ = _probe(model, joint_ids)
    mujoco.mj_forward(model, data)
    lines = []
    for actuator in moving:
        biased = int(model.actuator_biastype[actuator]) != int(mujoco.mjtBias.mjBIAS_NONE) and bool(
            np.any(model.actuator_biasprm[actuator] != 0.0))
        if not (biased or data.actuator_force[actuator] != 0.0):
            continue
        kp, kv = -float(model.actuator_biasprm[actuator, 1]), -float(model.actuator_biasprm[actuator, 2])
        kind = ("a position servo (<position kp>)" if kp else "a velocity servo (<velocity kv>)" if kv
                else "a force at zero control")
        lines.append(f"actuator {_name(model, mujoco.mjtObj.mjOBJ_ACTUATOR, actuator)} is {kind}: MuJoCo would"
                     " apply its force at zero control, the controller's model and the built-in engine would not;"
                     " selfmotion drives the joints with torques: make it a <motor> (same joint, gear and"
                     " forcerange) to simulate this MJCF")
    return lines


def compile_mjcf(path: str, text: str | None = None) -> Any:
    """MuJoCo's model of the MJCF file ``path`` (or of ``text``, its edited version, compiled next to it)."""
    mujoco = _mujoco()
    try:
        if text is None:
            return mujoco.MjModel.from_xml_path(str(path))
        directory = Path(path).parent
        try:
            with tempfile.NamedTemporaryFile("w", suffix=".xml", dir=directory, delete=True) as handle:
                handle.write(text)
                handle.flush()
                return mujoco.MjModel.from_xml_path(handle.name)
        except OSError:  # a read-only folder: compile the text (relative assets may then be missing)
            return mujoco.MjModel.from_xml_string(text)
    except ValueError as exc:
        raise UrdfError(f"MuJoCo cannot compile {path}: {' '.join(str(exc).split())}") from None

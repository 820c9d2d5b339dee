"""A MuJoCo model of an arm, built from the URDF that Pinocchio loads (dynamics only).

* :class:`~selfmotion.robots.urdf.UrdfArm`: the arm's own URDF text, with every
  ``<visual>`` and ``<collision>`` removed (mesh-free), and the joints the arm
  locks (fingers, a torso, joints beyond the tip) made ``fixed`` at their lock
  values, so MuJoCo's URDF importer fuses their bodies into the parent exactly as
  ``pinocchio.buildReducedModel`` merges their inertias.
* :class:`~selfmotion.robots.mjcf.MjcfArm`: its own MJCF file, as MuJoCo compiles it, with
  the locked joints removed (welded at 0) and with them the fixed tendons, equality
  constraints and actuators that name them, and the ``<sensor>`` and ``<keyframe>``
  sections; an arm with a servo on its joints is refused (:meth:`~selfmotion.robots.mjcf.MjcfArm.check_simulable`).
* :class:`~selfmotion.robots.planar.PlanarArm`: the URDF of
  :func:`~selfmotion.robots.planar_urdf.planar_urdf`, with the out-of-plane moments
  ``ixx = iyy`` set to ``izz / 2`` (a thin plate: MuJoCo rejects inertias that
  violate the triangle inequality, and ``balanceinertia`` would replace ``izz``
  by the mean of the three; rotations stay about z, so these moments never act).

MuJoCo's compiler options: ``discardvisual``, ``fusestatic`` (fixed links merged),
``inertiafromgeom="false"`` (inertia only from ``<inertial>``, never from geoms),
``angle="radian"``. After compilation: gravity set to the arm's, every constraint
disabled (no contacts, no joint limits: limits are the analysis's business, not the
plant's), the controller's armature (0 for URDF and planar arms), joint stiffness zero;
the joint damping (a URDF's ``<dynamics damping>``, an MJCF's ``damping``) is kept
(``keep_damping=False`` drops it; the controller's model never has it), and
``frictionloss`` (a constraint) is off with the constraints. Integrator: RK4.
"""

from __future__ import annotations

import math
import warnings
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypeGuard

import numpy as np

from ..errors import InvalidInputError, MissingDependencyError, UrdfError
from ..robots.base import Arm, Array
from ..robots.mjcf_dynamics import compile_mjcf
from ..robots.planar import PlanarArm
from ..robots.planar_urdf import planar_urdf

if TYPE_CHECKING:
    from ..robots.urdf import UrdfArm

_COMPILER = {"discardvisual": "true", "fusestatic": "true", "inertiafromgeom": "false", "angle": "radian"}


@dataclass(frozen=True, eq=False)
class MujocoArm:
    """A compiled MuJoCo model of an arm and the map from the arm's joints to MuJoCo's.

    Attributes:
        model: the ``mujoco.MjModel`` (timestep still to be set by the engine).
        qpos_index: MuJoCo ``qpos`` address of each arm joint (n,).
        dof_index: MuJoCo ``qvel`` / ``qfrc_applied`` address of each arm joint (n,).
        description: one paragraph saying what was built from what (joints, fused bodies, gravity, damping).
    """

    model: Any
    qpos_index: np.ndarray
    dof_index: np.ndarray
    description: str


def _mujoco() -> Any:
    try:
        import mujoco
    except ImportError:  # pragma: no cover - mujoco is a dependency
        raise MissingDependencyError("the MuJoCo engine needs the mujoco package: pip install 'mujoco>=3.14'") from None
    return mujoco


def _origin(element: ET.Element | None) -> tuple[Array, Array]:
    from scipy.spatial.transform import Rotation

    xyz = np.zeros(3) if element is None else np.array([float(v) for v in element.get("xyz", "0 0 0").split()])
    rpy = np.zeros(3) if element is None else np.array([float(v) for v in element.get("rpy", "0 0 0").split()])
    return xyz, Rotation.from_euler("xyz", rpy).as_matrix()  # URDF rpy: fixed-axis x, y, z


def _fix_joint(joint: ET.Element, value: float) -> None:
    """Turn a movable URDF joint into a fixed one at coordinate ``value`` (rad or m)."""
    from scipy.spatial.transform import Rotation

    kind = joint.get("type")
    origin = joint.find("origin")
    xyz, rotation = _origin(origin)
    axis_element = joint.find("axis")
    axis = np.array([1.0, 0.0, 0.0]) if axis_element is None else np.array(
        [float(v) for v in axis_element.get("xyz", "1 0 0").split()])
    axis = axis / np.linalg.norm(axis)
    if kind in ("revolute", "continuous"):
        rotation = rotation @ Rotation.from_rotvec(axis * value).as_matrix()
    elif kind == "prismatic":
        xyz = xyz + rotation @ (axis * value)
    else:
        raise UrdfError(f"cannot lock joint {joint.get('name')!r} of type {kind!r} for MuJoCo")
    for child in list(joint):
        if child.tag in ("axis", "limit", "dynamics", "mimic", "calibration", "safety_controller", "origin"):
            joint.remove(child)
    joint.set("type", "fixed")
    with warnings.catch_warnings():  # gimbal lock only makes the angles non-unique, not wrong
        warnings.simplefilter("ignore", UserWarning)
        rpy = Rotation.from_matrix(rotation).as_euler("xyz")
    ET.SubElement(joint, "origin", xyz=" ".join(repr(float(v)) for v in xyz),
                  rpy=" ".join(repr(float(v)) for v in rpy))


def _locked_values(arm: UrdfArm) -> dict[str, float]:
    """The value (rad or m) at which the arm locks each of its locked joints."""
    import pinocchio as pin

    from ..robots.urdf_model import CONTINUOUS_JOINTS, lock_configuration

    state = arm.__getstate__()
    _, full = arm._read_model(state["text"], state["origin"])  # the arm's own reader: URDF or MJCF
    requested = {full.getJointId(name): value for name, value in dict(state["options"]["locked_joints"]).items()}
    q_lock = lock_configuration(full, requested)
    values = {}
    for name in arm.locked_joint_names:
        joint = full.joints[full.getJointId(name)]
        start = joint.idx_q
        if joint.shortname() in CONTINUOUS_JOINTS:
            values[name] = math.atan2(q_lock[start + 1], q_lock[start])
        elif joint.nq == 1:
            values[name] = float(q_lock[start])
        else:
            raise UrdfError(f"cannot lock the {joint.shortname()} joint {name!r} for MuJoCo")
    del pin
    return values


def _strip(root: ET.Element) -> None:
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag in ("visual", "collision", "transmission", "gazebo", "mujoco"):
                parent.remove(child)


def _link_of(joint: ET.Element, tag: str) -> str:
    """The ``link`` attribute of a joint's ``<child>`` or ``<parent>`` ("" if absent)."""
    element = joint.find(tag)
    return "" if element is None else str(element.get("link", ""))


def _prune(root: ET.Element, first_joint: str) -> int:
    """Keep only the bodies the arm moves and the (static) path from the root to them; returns links removed.

    Static bodies never enter the arm's dynamics; dropping them spares MuJoCo's
    inertia checks on parts the arm never moves (a base antenna, the other arm).
    The static ancestors keep their joints (the arm's placement) but lose their inertia.
    """
    child_of: dict[str, str] = {}
    parent_of_link: dict[str, str] = {}
    for joint in root.findall("joint"):
        child, parent = _link_of(joint, "child"), _link_of(joint, "parent")
        if child:
            child_of[str(joint.get("name"))] = child
            if parent:
                parent_of_link[child] = parent
    children: dict[str, list[str]] = {}
    for link, parent in parent_of_link.items():
        children.setdefault(parent, []).append(link)
    start = child_of.get(first_joint)
    if start is None:
        return 0
    moving, stack = set(), [start]
    while stack:
        link = stack.pop()
        moving.add(link)
        stack.extend(children.get(link, []))
    ancestors: set[str] = set()
    above = parent_of_link.get(start)
    while above is not None:
        ancestors.add(above)
        above = parent_of_link.get(above)
    removed = 0
    for element in list(root):
        if element.tag == "link" and element.get("name") not in moving | ancestors:
            root.remove(element)
            removed += 1
        elif element.tag == "link" and element.get("name") in ancestors:
            for inertial in element.findall("inertial"):
                element.remove(inertial)
        elif element.tag == "joint" and _link_of(element, "child") not in moving | ancestors:
            root.remove(element)
    return removed


def _add_compiler(root: ET.Element) -> None:
    extension = ET.Element("mujoco")
    ET.SubElement(extension, "compiler", attrib=dict(_COMPILER))
    root.insert(0, extension)


def _remove_locked(root: ET.Element, locked: set[str]) -> list[str]:
    """Remove the locked joints from MJCF ``root``, and what names them or a tendon over them (actuators,
    fixed tendons, equality constraints); sensors and keyframes go too (their sizes change). Returns
    what was removed besides the joints, for the description."""
    removed: list[str] = []
    tendons = set()
    for tendon in root.iter("fixed"):
        if any(joint.get("joint") in locked for joint in tendon.iter("joint")):
            tendons.add(str(tendon.get("name")))
    references = {"joint": locked, "joint1": locked, "joint2": locked, "tendon": tendons, "tendon1": tendons,
                  "tendon2": tendons}
    for parent in list(root.iter()):
        for child in list(parent):
            if child.tag == "joint" and child.get("name") in locked and parent.tag == "body":
                parent.remove(child)
            elif child.tag in ("sensor", "keyframe") and parent is root:
                parent.remove(child)
                removed.append(f"<{child.tag}>")
            elif child.tag == "fixed" and child.get("name") in tendons:
                parent.remove(child)
                removed.append(f"tendon {child.get('name')}")
            elif parent.tag in ("actuator", "equality") and any(
                    child.get(key) in names for key, names in references.items()):
                parent.remove(child)
                removed.append(f"{parent.tag} {child.get('name') or '<' + child.tag + '>'}")
    return removed


def _mjcf_model(arm: UrdfArm) -> tuple[Any, str]:
    """MuJoCo's model of an :class:`~selfmotion.robots.mjcf.MjcfArm`: its file, locked joints removed (welded at 0)."""
    state = arm.__getstate__()
    origin = state["origin"]
    locked = set(arm.locked_joint_names)
    if not locked:
        return compile_mjcf(origin), f"{origin} (as written)"
    values = _locked_values(arm)
    moved = {name: value for name, value in values.items() if value != 0.0}
    if moved:
        raise UrdfError(f"the MuJoCo engine welds the locked MJCF joints at 0; {', '.join(sorted(moved))} are locked"
                        " elsewhere: lock them at 0 or edit the MJCF")
    root = ET.fromstring(state["text"])
    removed = _remove_locked(root, locked)
    return (compile_mjcf(origin, ET.tostring(root, encoding="unicode")),
            f"{origin} (locked joints {', '.join(sorted(locked))} welded at 0"
            + (f"; removed with them: {', '.join(removed)}" if removed else "") + ")")


def _is_urdf_arm(arm: Arm) -> TypeGuard[UrdfArm]:
    """A URDF (or MJCF) arm: it can say which joints it locks and give its own description back."""
    return hasattr(arm, "locked_joint_names") and hasattr(arm, "__getstate__")


def _urdf_text(arm: Arm) -> tuple[str, str]:
    if isinstance(arm, PlanarArm):
        root = ET.fromstring(planar_urdf(arm))
        for inertia in root.iter("inertia"):
            half = repr(float(inertia.get("izz", "0")) / 2.0)
            inertia.set("ixx", half)
            inertia.set("iyy", half)
        _add_compiler(root)
        return ET.tostring(root, encoding="unicode"), "the planar URDF of selfmotion.robots.planar_urdf"
    if not _is_urdf_arm(arm):
        raise InvalidInputError(f"the MuJoCo engine needs a PlanarArm or a UrdfArm, got {type(arm).__name__}")
    state = arm.__getstate__()
    if "text" not in state:
        raise InvalidInputError(f"the MuJoCo engine needs a PlanarArm or a UrdfArm, got {type(arm).__name__}")
    root = ET.fromstring(state["text"])
    _strip(root)
    removed = _prune(root, arm.joint_names[0])
    values = _locked_values(arm)
    for joint in root.findall("joint"):
        name = str(joint.get("name"))
        if name in values:
            _fix_joint(joint, values[name])
    _add_compiler(root)
    return ET.tostring(root, encoding="unicode"), (f"{state['origin']} (visuals and collisions removed,"
                                                    f" {removed} links the arm does not move left out)")


def _gravity(arm: Arm) -> Array:
    if hasattr(arm, "gravity_vector"):
        return np.asarray(arm.gravity_vector, dtype=float)
    return np.array([0.0, -float(getattr(arm, "gravity_acceleration", 0.0)), 0.0])


def _check_same_dynamics(mujoco: Any, model: Any, arm: Arm, qpos: np.ndarray, dofs: np.ndarray, source: str) -> None:
    """MuJoCo's mass matrix and net gravity torque (gravity less ``gravcomp``) must be the controller's at a
    probe configuration (else the engines model two arms)."""
    data = mujoco.MjData(model)
    q = np.full(arm.n, 0.3)
    data.qpos[qpos] = q
    mujoco.mj_forward(model, data)
    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)
    mine, theirs = full[np.ix_(dofs, dofs)], np.asarray(arm.inertia(q), dtype=float)
    difference = np.abs(mine - theirs)
    if difference.max() > 1e-8 * max(1.0, float(np.abs(theirs).max())):
        row, column = np.unravel_index(int(np.argmax(difference)), difference.shape)
        names = arm.joint_names
        where = names[row] if row == column else f"{names[row]} and {names[column]}"
        raise UrdfError(f"MuJoCo and Pinocchio read different inertias from {source}"
                        f" (mass matrices differ by {difference.max():.3g} at q = 0.3, most at {where});"
                        " give every moving body an explicit <inertial>")
    # at qd = 0: qfrc_bias is g(q), qfrc_passive the gravcomp force (damping is zero)
    gravity = data.qfrc_bias[dofs] - data.qfrc_passive[dofs]
    expected = np.asarray(arm.gravity(q), dtype=float)
    if np.abs(gravity - expected).max() > 1e-8 * max(1.0, float(np.abs(expected).max())):
        raise UrdfError(f"MuJoCo and Pinocchio compute different gravity torques from {source}"
                        f" (differ by {np.abs(gravity - expected).max():.3g} N m at q = 0.3 rad)")


def _controller_side(arm: Arm) -> str:
    """What the controller's model took: tip frame and joint limits (reported, never enforced by the plant)."""
    tip = getattr(arm, "tip_frame", None)
    limits = arm.limits
    ranges = ("no position limits" if limits.lower is None and limits.upper is None else
              "position limits " + ", ".join(f"[{lo:.4g}, {hi:.4g}]" for lo, hi in zip(
                  limits.lower if limits.lower is not None else np.full(arm.n, -np.inf),
                  limits.upper if limits.upper is not None else np.full(arm.n, np.inf))) + " rad")
    effort = "no effort limits" if limits.effort is None else "effort limits " + ", ".join(
        f"{value:.4g}" for value in limits.effort) + " N m"
    sources = getattr(arm, "effort_sources", ())
    if sources and limits.effort is not None:
        effort += " (" + "; ".join(sources) + ")"
    where = f"tip frame {tip}" if tip else "tip at the end of the last link"
    return f"; the controller's model: {where}, {ranges}, {effort} (reported, not enforced)"


def build_mujoco_arm(arm: Arm, *, keep_damping: bool = True) -> MujocoArm:
    """Compile the MuJoCo model of ``arm`` (see the module docstring); a model MuJoCo rejects raises UrdfError."""
    from ..robots.mjcf import MjcfArm

    mujoco = _mujoco()
    if isinstance(arm, MjcfArm):
        arm.check_simulable()
        model, source = _mjcf_model(arm)
    else:
        text, source = _urdf_text(arm)
        try:
            model = mujoco.MjModel.from_xml_string(text)
        except ValueError as exc:
            raise UrdfError(f"MuJoCo cannot compile the model of {arm.name} from {source}: "
                            f"{' '.join(str(exc).split())}") from None
    model.opt.gravity[:] = _gravity(arm)
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)  # a blow-up is reported, not reset
    model.jnt_stiffness[:] = 0.0  # a URDF has none; an MjcfArm refuses joint springs
    if not keep_damping:
        model.dof_damping[:] = 0.0
    names = list(arm.joint_names)
    mujoco_names = [model.joint(i).name for i in range(model.njnt)]
    extra = sorted(set(mujoco_names) - set(names))
    missing = [name for name in names if name not in mujoco_names]
    if extra or missing:
        raise UrdfError(f"MuJoCo's model of {arm.name} has joints {mujoco_names}, the arm {names}:"
                        f" extra {extra}, missing {missing}")
    ids = [mujoco_names.index(name) for name in names]
    dofs = np.array([model.jnt_dofadr[i] for i in ids])
    armature = np.asarray(getattr(getattr(arm, "model", None), "armature", np.zeros(arm.n)), dtype=float)
    model.dof_armature[:] = 0.0
    model.dof_armature[dofs] = armature  # the controller's: 0 for URDF and planar arms, MuJoCo's own for MJCF
    allowed = {int(mujoco.mjtJoint.mjJNT_HINGE), int(mujoco.mjtJoint.mjJNT_SLIDE)}
    if any(int(model.jnt_type[i]) not in allowed for i in ids):
        raise UrdfError(f"MuJoCo's model of {arm.name} has a joint that is neither a hinge nor a slide")
    _check_same_dynamics(mujoco, model, arm, np.array([model.jnt_qposadr[i] for i in ids]),
                        np.array([model.jnt_dofadr[i] for i in ids]), source)
    damped = [names[k] for k, i in enumerate(ids) if model.dof_damping[model.jnt_dofadr[i]] > 0]
    fmt = "MJCF" if isinstance(arm, MjcfArm) else "URDF"
    gravcomp = float(getattr(arm, "gravcomp", 0.0))
    description = (
        f"MuJoCo model of {arm.name} from {source}: joints {', '.join(names)} (hinges/slides, no limits, no contacts),"
        f" {model.nbody - 1} bodies after fusing fixed links, gravity {np.round(model.opt.gravity, 6).tolist()} m/s^2,"
        + (f" {fmt} joint damping kept on {', '.join(damped)} (not in the controller's model)" if damped
           else " no joint damping")
        + (", armature " + ", ".join(f"{value:.4g}" for value in armature) + " (in both models)"
           if np.any(armature != 0.0) else ", no armature")
        + (f", gravcomp {gravcomp:g} (both models: gravity scaled by {1.0 - gravcomp:g})" if gravcomp else "")
        + ", RK4"
        + _controller_side(arm)
    )
    return MujocoArm(model=model, qpos_index=np.array([model.jnt_qposadr[i] for i in ids]),
                     dof_index=np.array([model.jnt_dofadr[i] for i in ids]), description=description)

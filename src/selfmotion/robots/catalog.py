"""Robots by name: the paper's planar arm, planar N-link arms and 7-joint URDF arms.

``load("planar3")`` is the paper's arm (Section III); ``load("planarN")`` an
N-link arm of the same links. The URDF arms come from the
``example-robot-data`` package (Pinocchio's robot collection): each is one
7-joint arm of the robot, so that the 6D pose task leaves r = 1 degree of
redundancy, with every other joint locked (grippers, hands, head, the other
arm) and, where the arm sits on a torso, the torso joints locked at 0 as well.
Humanoids and dual-arm robots give their left arm; pass ``tip=`` the right
arm's end link (named in the description) for the other one.

``example-robot-data`` arms tried and left out: ``kinova`` (a 6-joint Jaco
arm: no redundancy for a pose), ``z1`` and ``b1-z1`` (6 arm joints plus a
gripper), ``ur*`` and ``so100/so101`` (6 joints), ``talos_left_arm.urdf``
(lacks the first shoulder joint: 6 arm joints plus a gripper; ``talos`` uses
the full model instead), ``icub`` (placeholder velocity limits of 100 rad/s on
every joint), ``human`` (8 joints, a biomechanical model) and
``simple_humanoid`` (a box-link demonstration model).
"""

from __future__ import annotations

import copy
import difflib
import functools
import importlib.metadata
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Union

from ..errors import InvalidInputError, MissingDependencyError, UnknownRobotError, UrdfError
from ..validation import check_memory
from .planar import PlanarArm, paper_arm, uniform_planar_arm

if TYPE_CHECKING:
    from .urdf import UrdfArm

#: What the catalog loads: a closed-form planar arm or a URDF arm (both have ``with_limits`` and ``with_gravity``).
LoadedArm = Union[PlanarArm, "UrdfArm"]

_ROBOT_DATA = "example-robot-data"
_ROBOTS_DIR = "share/example-robot-data/robots/"
_URDF_OPTIONS = ("tip", "task", "locked_joints", "gravity", "name")
_PLANAR_OPTIONS = ("gravity", "task", "tip", "name")
_PLANAR_NAME = re.compile(r"planar(\d+)")
#: N x N float matrices a planar arm needs at once (its constants and one kinetics call): the memory estimate.
PLANAR_MATRICES = 12


@dataclass(frozen=True)
class CatalogArm:
    """A catalog entry for an arm taken from ``example-robot-data``.

    Attributes:
        name: catalog name.
        description: one line for listings.
        urdf: path of the URDF inside ``example-robot-data``'s ``robots`` directory.
        tip: the tip frame (end of the arm).
        locked_joints: joints on the chain to the tip that are not part of the
            arm (a torso), locked at these values (rad or m).
    """

    name: str
    description: str
    urdf: str
    tip: str
    locked_joints: Mapping[str, float] = field(default_factory=dict)


URDF_ARMS: dict[str, CatalogArm] = {
    arm.name: arm
    for arm in (
        CatalogArm("panda", "Franka Emika Panda, 7 joints, tip at the tool centre point (fingers locked)",
                   "panda_description/urdf/panda.urdf", "panda_hand_tcp"),
        CatalogArm("xarm7", "UFACTORY xArm 7, 7 joints, tip at the end-effector flange",
                   "xarm_description/urdf/xarm7.urdf", "link_eef"),
        CatalogArm("baxter", "Rethink Baxter left arm, 7 joints, tip left_gripper (right arm: tip='right_gripper')",
                   "baxter_description/urdf/baxter.urdf", "left_gripper"),
        CatalogArm("pr2", "Willow Garage PR2 left arm, 7 joints (2 continuous), torso locked at its lowest,"
                   " tip l_gripper_tool_frame (right arm: tip='r_gripper_tool_frame')",
                   "pr2_description/urdf/pr2.urdf", "l_gripper_tool_frame", {"torso_lift_joint": 0.0}),
        CatalogArm("tiago", "PAL TIAGo arm, 7 joints, torso locked at its lowest, hand locked, tip arm_tool_link",
                   "tiago_description/robots/tiago.urdf", "arm_tool_link", {"torso_lift_joint": 0.0}),
        CatalogArm("tiago_pro", "PAL TIAGo Pro left arm, 7 joints, torso locked at its lowest,"
                   " tip arm_left_tool_link (right arm: tip='arm_right_tool_link')",
                   "tiago_pro_description/robots/tiago_pro.urdf", "arm_left_tool_link", {"torso_lift_joint": 0.0}),
        CatalogArm("talos", "PAL TALOS humanoid left arm, 7 joints, torso locked at 0, gripper locked,"
                   " tip gripper_left_base_link (right arm: tip='gripper_right_base_link')",
                   "talos_data/robots/talos_full_v2.urdf", "gripper_left_base_link",
                   {"torso_1_joint": 0.0, "torso_2_joint": 0.0}),
        CatalogArm("g1", "Unitree G1 humanoid left arm, 7 joints, waist locked at 0,"
                   " tip left_rubber_hand (right arm: tip='right_rubber_hand')",
                   "g1_description/urdf/g1_29dof_rev_1_0.urdf", "left_rubber_hand",
                   {"waist_yaw_joint": 0.0, "waist_roll_joint": 0.0, "waist_pitch_joint": 0.0}),
        CatalogArm("romeo", "Aldebaran Romeo humanoid left arm, 7 joints, trunk locked at 0,"
                   " tip l_wrist (right arm: tip='r_wrist')",
                   "romeo_description/urdf/romeo_small.urdf", "l_wrist", {"TrunkYaw": 0.0}),
        CatalogArm("alex", "Boardwalk Robotics Alex humanoid left arm, 7 joints, spine locked at 0,"
                   " tip leftNub (right arm: tip='rightNub')",
                   "alex_description/urdf/alex_nub_hands.urdf", "leftNub",
                   {"SpineYaw": 0.0, "SpineRoll": 0.0, "SpinePitch": 0.0}),
    )
}

PLANAR_ARMS = {
    "planar3": "the paper's arm: 3 links of 1 m and 10 kg (thin uniform rods), horizontal plane, tip position task",
    "planarN": "N >= 2 links like the paper's (planar2, planar4, ...), horizontal plane, tip position task",
}


def available_robots() -> dict[str, str]:
    """Catalog names and a one-line description of each."""
    return {**PLANAR_ARMS, **{name: arm.description for name, arm in URDF_ARMS.items()}}


@functools.cache
def _robots_directory() -> Path:
    """``example-robot-data``'s ``robots`` directory, found through the installed distribution's file list."""
    try:
        distribution = importlib.metadata.distribution(_ROBOT_DATA)
    except importlib.metadata.PackageNotFoundError:
        raise MissingDependencyError(
            "the URDF robots of the catalog come from example-robot-data, which is not installed:"
            " pip install example-robot-data"
        ) from None
    for file in distribution.files or ():
        text = str(file).replace("\\", "/")
        if _ROBOTS_DIR in text:
            prefix = text[: text.index(_ROBOTS_DIR) + len(_ROBOTS_DIR)]
            return Path(str(distribution.locate_file(prefix)))
    raise MissingDependencyError(
        "example-robot-data is installed but ships no robots directory; reinstall it:"
        " pip install --force-reinstall example-robot-data"
    )


def urdf_path(name: str) -> Path:
    """Path of the URDF file behind the catalog arm ``name`` (inside ``example-robot-data``)."""
    if name not in URDF_ARMS:
        raise UnknownRobotError(_unknown_message(name))
    path = _robots_directory() / URDF_ARMS[name].urdf
    if not path.is_file():
        raise MissingDependencyError(
            f"example-robot-data has no {URDF_ARMS[name].urdf} (needed for {name!r}); upgrade it:"
            " pip install -U example-robot-data"
        )
    return path


def _unknown_message(name: str) -> str:
    known = list(available_robots())
    candidates = [known_name for known_name in known if known_name != "planarN"] + [f"planar{k}" for k in range(2, 10)]
    close = difflib.get_close_matches(name, list(dict.fromkeys(candidates)), n=3)  # each name once
    hint = f" Did you mean {', '.join(close)}?" if close else ""
    return (
        f"unknown robot {name!r}.{hint} Known robots: {', '.join(known)};"
        " or give the path to a .urdf file"
    )


def _check_options(name: str, options: Mapping[str, Any], allowed: tuple[str, ...]) -> None:
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise InvalidInputError(f"{name} takes the options {', '.join(allowed)}; unknown: {', '.join(unknown)}")


def _load_planar(name: str, links: int, options: dict[str, Any]) -> PlanarArm:
    _check_options(name, options, _PLANAR_OPTIONS)
    task = options.get("task")
    if task not in (None, "position"):
        raise InvalidInputError(
            f"{name} is a planar arm: its only task is the 2D tip position (task='position'), not {task!r}"
        )
    if options.get("tip") is not None:
        raise InvalidInputError(f"{name} is a planar arm: its tip is the end of the last link; do not pass tip")
    if links < 2:
        raise InvalidInputError(f"a planar arm needs N >= 2 links to be redundant for its 2D task, got {name!r}")
    # The closed form keeps several constant N x N matrices and builds N x N ones at each call.
    check_memory(PLANAR_MATRICES * 8.0 * links**2, f"{name}'s {links} x {links} matrices", "choose fewer links")
    arm = paper_arm() if links == 3 else uniform_planar_arm(links)
    if options.get("gravity") is not None:
        try:
            gravity = float(options["gravity"])
        except (TypeError, ValueError):
            raise InvalidInputError(
                f"gravity of a planar arm is one number (m/s^2 along -y), got {options['gravity']!r}"
            ) from None
        arm = arm.with_gravity(gravity)
    if options.get("name") is not None:
        arm = type(arm)(arm.lengths, arm.masses, arm.com, arm.inertias, arm.gravity_acceleration,
                        arm.limits, str(options["name"]))
    return arm


@functools.cache
def _default_urdf_arm(name: str, path: Path) -> UrdfArm:
    """The catalog arm with its default options, parsed once per process."""
    from .urdf import UrdfArm  # Pinocchio is imported only when a URDF arm is asked for

    entry = URDF_ARMS[name]
    return UrdfArm(path, tip=entry.tip, locked_joints=dict(entry.locked_joints), name=entry.name)


def _load_urdf_arm(entry: CatalogArm, options: dict[str, Any]) -> UrdfArm:
    from .urdf import UrdfArm

    _check_options(entry.name, options, _URDF_OPTIONS)
    path = urdf_path(entry.name)
    given = {key: value for key, value in options.items() if value is not None}
    if not given:  # a cheap copy: shares the never-modified model, has its own workspaces
        return copy.copy(_default_urdf_arm(entry.name, path))
    settings: dict[str, Any] = {"tip": entry.tip, "locked_joints": dict(entry.locked_joints), "name": entry.name}
    settings.update(given)
    return UrdfArm(path, **settings)


def _looks_like_path(name: str) -> bool:
    return name.lower().endswith((".urdf", ".xml")) or os.sep in name or "/" in name or Path(name).is_file()


def load(name_or_path: str, **options: Any) -> LoadedArm:
    """The arm called ``name_or_path`` in the catalog, or the URDF arm in that file.

    Args:
        name_or_path: a name from :func:`available_robots` (``planarN`` for any
            N >= 2), or a path to a ``.urdf`` file.
        **options: for URDF arms, the keywords of
            :class:`~selfmotion.robots.urdf.UrdfArm` (``tip``, ``task``,
            ``locked_joints``, ``gravity``, ``name``); a catalog arm's own tip
            and locked joints are defaults that these replace. For planar arms:
            ``gravity`` (m/s^2 along -y), ``name``, and ``task='position'``.

    Raises:
        UnknownRobotError: not a catalog name and not a path (the message lists the names).
        MissingDependencyError: a catalog URDF arm without ``example-robot-data``.
        InvalidInputError: an option the arm does not take.
        UrdfError: the URDF file cannot be used (see :class:`UrdfArm`).
    """
    if not isinstance(name_or_path, (str, os.PathLike)):
        raise InvalidInputError(f"a robot is a catalog name or a URDF path, got {type(name_or_path).__name__}")
    name = os.fspath(name_or_path)
    planar = _PLANAR_NAME.fullmatch(name)
    if planar:
        return _load_planar(name, int(planar.group(1)), dict(options))
    if name in URDF_ARMS:
        return _load_urdf_arm(URDF_ARMS[name], dict(options))
    if _looks_like_path(name):
        from .urdf import UrdfArm

        _check_options(name, options, _URDF_OPTIONS)
        if Path(name).is_dir():
            raise UrdfError(f"{name} is a folder, not a URDF file; give the path of the .urdf file inside it")
        if not Path(name).is_file():
            raise UrdfError(
                f"URDF file not found: {name}; check the path (or use a catalog name: {', '.join(available_robots())})"
            )
        if name.lower().endswith(".xml"):
            from .mjcf import MjcfArm, is_mjcf

            if is_mjcf(Path(name).read_text(encoding="utf-8", errors="replace")):
                return MjcfArm(name, **options)
        return UrdfArm(name, **options)
    raise UnknownRobotError(_unknown_message(name))

"""Reading a URDF into a Pinocchio model and choosing the arm's chain (tip frame, locked joints).

Errors become :class:`~selfmotion.errors.UrdfError` with the parser's own
messages; see :class:`~selfmotion.robots.urdf.UrdfArm` for the conventions.
"""

from __future__ import annotations

import contextlib
import difflib
import os
import tempfile
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, Iterator, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray
import pinocchio as pin

from ..errors import InvalidInputError, UnknownFrameError, UrdfError, UrdfWarning
from .base import Array

#: Pinocchio joint models of continuous (unbounded revolute) joints, stored as (cos q, sin q).
CONTINUOUS_JOINTS = {"JointModelRUBX", "JointModelRUBY", "JointModelRUBZ", "JointModelRevoluteUnboundedUnaligned"}


# -- reading -------------------------------------------------------------------
#: The words messages use for a description format's bodies: (one, several).
BODY_WORDS = {"URDF": ("link", "links"), "MJCF": ("body", "bodies")}


def read_source(urdf: str | os.PathLike[str], fmt: str = "URDF") -> tuple[str, str]:
    """The text and a label for messages; a ``str`` starting with ``<`` is the text itself.

    ``fmt``: ``"URDF"`` or ``"MJCF"``, the format named in the messages.
    """
    if isinstance(urdf, str) and urdf.lstrip().startswith("<"):
        return urdf, f"the {fmt} text"
    if not isinstance(urdf, (str, os.PathLike)):
        raise UrdfError(f"a{'n' if fmt == 'MJCF' else ''} {fmt} is given as a file path or as XML text,"
                        f" got {type(urdf).__name__}")
    path = Path(urdf)
    try:
        return path.read_text(encoding="utf-8"), str(path)
    except FileNotFoundError:
        raise UrdfError(f"{fmt} file not found: {path}; check the path") from None
    except IsADirectoryError:
        raise UrdfError(f"{path} is a directory, not a{'n' if fmt == 'MJCF' else ''} {fmt} file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UrdfError(f"cannot read {fmt} file {path}: {exc}") from None


def parse_xml(text: str, origin: str) -> ET.Element:
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise UrdfError(f"{origin} is not well-formed XML ({exc}); fix the XML syntax") from None
    if root.tag != "robot":
        raise UrdfError(f"{origin} is not a URDF: the root element is <{root.tag}>, expected <robot>")
    return root


@contextlib.contextmanager
def native_stderr() -> Iterator[list[str]]:
    """Collect what C++ code (urdfdom) prints on file descriptor 2, to put it in our messages."""
    captured: list[str] = []
    try:
        saved = os.dup(2)
    except OSError:  # no stderr at all: nothing to capture
        yield captured
        return
    with tempfile.TemporaryFile() as sink:
        os.dup2(sink.fileno(), 2)
        try:
            yield captured
        finally:
            os.dup2(saved, 2)
            os.close(saved)
            sink.seek(0)
            captured.extend(line.strip() for line in sink.read().decode(errors="replace").splitlines() if line.strip())


def build_model(text: str, origin: str) -> pin.Model:
    failure: Exception | None
    with native_stderr() as log:
        try:
            model = pin.buildModelFromXML(text)
        except Exception as exc:  # Pinocchio raises bare RuntimeError/ValueError from C++
            failure = exc
        else:
            failure = None
    messages = "; ".join(line for line in log if not line.startswith("at line"))
    if failure is not None:
        raise UrdfError(f"Pinocchio cannot build a model from {origin}: {messages or failure}") from None
    if messages:  # the parser accepted the file but had something to say
        warnings.warn(f"URDF parser on {origin}: {messages}", UrdfWarning, stacklevel=4)
    return model


def link_inertias(root: ET.Element) -> dict[str, tuple[float, Array]]:
    """``link name -> (mass, 3x3 rotational inertia)`` for links with an ``<inertial>``."""
    result: dict[str, tuple[float, Array]] = {}
    for link in root.iter("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        try:
            mass_element = inertial.find("mass")
            mass = float(mass_element.get("value", "0")) if mass_element is not None else 0.0
            tensor = inertial.find("inertia")
            get = (lambda key: float(tensor.get(key, "0"))) if tensor is not None else (lambda key: 0.0)
            inertia = np.array([
                [get("ixx"), get("ixy"), get("ixz")],
                [get("ixy"), get("iyy"), get("iyz")],
                [get("ixz"), get("iyz"), get("izz")],
            ])
        except ValueError as exc:
            raise UrdfError(f"link {link.get('name')!r} has a non-numeric inertial value: {exc}") from None
        result[str(link.get("name"))] = (mass, inertia)
    return result


def mimic_couplings(root: ET.Element) -> dict[str, tuple[str, float, float]]:
    """``follower joint -> (leader joint, multiplier, offset)`` of every ``<mimic>`` in the URDF:
    ``q_follower = multiplier * q_leader + offset`` (URDF defaults 1 and 0)."""
    couplings: dict[str, tuple[str, float, float]] = {}
    for joint in root.iter("joint"):
        mimic = joint.find("mimic")
        if mimic is None:
            continue
        try:
            multiplier = float(mimic.get("multiplier", "1"))
            offset = float(mimic.get("offset", "0"))
        except ValueError as exc:
            raise UrdfError(f"the <mimic> of joint {joint.get('name')!r} has a non-numeric value: {exc}") from None
        couplings[str(joint.get("name"))] = (str(mimic.get("joint")), multiplier, offset)
    return couplings


def check_mimic_joints(
    couplings: Mapping[str, tuple[str, float, float]], moving: set[str], origin: str
) -> None:
    """Refuse an arm whose moving joints include a mimic joint or the joint it mimics.

    Pinocchio 4 reads ``<mimic>`` (``mimic=True``) but its dynamics algorithms
    (``computeAllTerms``, CRBA, RNEA) do not support mimic joints, and treating the two
    joints as independent would break the coupling silently. Both locked (off the
    chain, like the Panda's fingers) is fine: :func:`couple_locked_mimics` keeps the coupling.
    """
    for follower, (leader, multiplier, offset) in couplings.items():
        if follower in moving or leader in moving:
            relation = f"{follower} = {multiplier:g} * {leader}" + (f" + {offset:g}" if offset else "")
            raise UrdfError(
                f"{origin}: joint {follower!r} mimics {leader!r} ({relation}); selfmotion cannot model a"
                " mimic coupling on the arm (Pinocchio's dynamics do not support mimic joints) and will not"
                f" treat the two as independent joints: lock both with locked_joints={{{leader!r}: value,"
                f" {follower!r}: value}}, choose a tip that moves neither, or remove the <mimic> element"
            )


def couple_locked_mimics(
    model: pin.Model, q: Array, couplings: Mapping[str, tuple[str, float, float]], given: set[str]
) -> Array:
    """``q`` with every locked mimic joint not given by the user at ``multiplier * leader + offset``."""
    q = q.copy()
    for follower, (leader, multiplier, offset) in couplings.items():
        if follower in given or not (model.existJointName(follower) and model.existJointName(leader)):
            continue
        follower_joint, leader_joint = model.joints[model.getJointId(follower)], model.joints[model.getJointId(leader)]
        if follower_joint.nv != 1 or leader_joint.nv != 1:
            raise UrdfError(f"joint {follower!r} mimics {leader!r}, but only one-degree-of-freedom joints can mimic")
        start = leader_joint.idx_q
        # A continuous joint is stored as (cos, sin): read and write it as an angle.
        leader_value = q[start] if leader_joint.nq == 1 else np.arctan2(q[start + 1], q[start])
        value = multiplier * leader_value + offset
        if follower_joint.nq == 1:
            q[follower_joint.idx_q] = value
        else:
            q[follower_joint.idx_q:follower_joint.idx_q + 2] = np.cos(value), np.sin(value)
    return q


# -- choosing the chain ----------------------------------------------------------
def few_names(names: Sequence[str], limit: int = 15) -> str:
    shown = ", ".join(names[:limit])
    return shown + (f", ... ({len(names)} in all)" if len(names) > limit else "")


def find_frame(model: pin.Model, name: str, fmt: str = "URDF") -> int:
    """Index of the frame called ``name``, links (BODY frames) first; ``fmt`` names the format in messages."""
    matches = [index for index, frame in enumerate(model.frames) if frame.name == name]
    if not matches:
        links = [frame.name for frame in model.frames if frame.type == pin.FrameType.BODY]
        close = difflib.get_close_matches(name, links, n=3)
        hint = f" Did you mean {', '.join(close)}?" if close else ""
        raise UnknownFrameError(f"no frame named {name!r} in the {fmt}.{hint}"
                                f" {BODY_WORDS[fmt][1].capitalize()}: {few_names(links)}")
    bodies = [index for index in matches if model.frames[index].type == pin.FrameType.BODY]
    return (bodies or matches)[0]


def _frame_depth(model: pin.Model, index: int) -> int:
    """Number of frames between frame ``index`` and the joint frame that carries it."""
    depth = 0
    while model.frames[index].type != pin.FrameType.JOINT and depth < len(model.frames):
        parent = model.frames[index].parentFrame
        if parent == index:
            break
        index, depth = parent, depth + 1
    return depth


def default_tip(model: pin.Model, fmt: str = "URDF") -> int:
    """The deepest link rigidly attached to the last joint before the kinematic tree first branches."""
    link, links = BODY_WORDS[fmt]
    children: list[list[int]] = [[] for _ in range(model.njoints)]
    for joint in range(1, model.njoints):
        children[model.parents[joint]].append(joint)
    joint = 0
    while len(children[joint]) == 1:
        joint = children[joint][0]
    if joint == 0:
        if not children[0]:
            raise UrdfError(f"the {fmt} has no movable joints: nothing to analyse")
        leaves = [
            frame.name for frame in model.frames
            if frame.type == pin.FrameType.BODY and frame.parentJoint > 0 and not children[frame.parentJoint]
        ]
        branches = ", ".join(model.names[child] for child in children[0])
        raise UrdfError(
            f"cannot choose a default tip: the kinematic tree branches at the base (into {branches});"
            f" pass tip=<{link} name>, for example one of: {few_names(leaves, 10)}"
        )
    carried = [
        index for index, frame in enumerate(model.frames)
        if frame.parentJoint == joint and frame.type == pin.FrameType.BODY
    ]
    chosen = max(carried, key=lambda index: _frame_depth(model, index))
    if len(carried) > 1:
        others = [model.frames[index].name for index in carried if index != chosen]
        warnings.warn(
            f"no tip given: chose {model.frames[chosen].name!r}, the deepest of the {len(carried)} {links} fixed to"
            f" the last joint before the tree branches ({model.names[joint]}; the others: {few_names(others, 6)});"
            f" pass tip=<{link} name> to choose another",
            UrdfWarning, stacklevel=4,
        )
    return chosen


def lock_configuration(model: pin.Model, locked: Mapping[int, Any]) -> Array:
    """Neutral configuration clipped into the position limits, with the user's values for ``locked``."""
    q = np.array(pin.neutral(model), dtype=float)
    lower, upper = model.lowerPositionLimit, model.upperPositionLimit
    for joint in range(1, model.njoints):
        jm = model.joints[joint]
        start, nq = jm.idx_q, jm.nq
        if nq == 1 and np.isfinite(lower[start]) and np.isfinite(upper[start]) and lower[start] <= upper[start]:
            q[start] = np.clip(q[start], lower[start], upper[start])
        if joint not in locked:
            continue
        name = model.names[joint]
        try:
            value = np.atleast_1d(np.asarray(locked[joint], dtype=float)).ravel()
        except (TypeError, ValueError):
            raise InvalidInputError(f"locked_joints[{name!r}] must be a number, got {locked[joint]!r}") from None
        if not np.all(np.isfinite(value)):
            raise InvalidInputError(f"locked_joints[{name!r}] must be finite, got {value.tolist()}")
        if jm.shortname() in CONTINUOUS_JOINTS and value.size == 1:
            value = np.array([np.cos(value[0]), np.sin(value[0])])
        if value.size != nq:
            raise InvalidInputError(
                f"locked_joints[{name!r}] needs {1 if jm.nv == 1 else nq} value(s), got {value.size}"
            )
        q[start:start + nq] = value
    return q


def gravity_after_all_terms(model: Any) -> bool:
    """Whether this Pinocchio build's ``computeAllTerms`` fills ``data.g`` with the generalized gravity
    (probed once, against ``computeGeneralizedGravity`` at a configuration off the neutral one)."""
    data, reference = model.createData(), model.createData()
    q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq)) if model.nq else pin.neutral(model)
    pin.computeAllTerms(model, data, q, np.ones(model.nv))
    g = np.asarray(pin.computeGeneralizedGravity(model, reference, q))
    return bool(np.allclose(np.asarray(data.g), g, rtol=1e-12, atol=1e-12 * max(1.0, float(np.abs(g).max(initial=0.0)))))


def symmetric_after_all_terms(model: Any) -> bool:
    """Whether this Pinocchio build's ``computeAllTerms`` fills both triangles of ``H`` (probed once)."""
    data = model.createData()
    q = pin.neutral(model)
    pin.computeAllTerms(model, data, q, np.zeros(model.nv))
    M: NDArray[np.float64] = np.asarray(data.M)
    return model.nv < 2 or bool(np.any(np.tril(M, -1) != 0.0))

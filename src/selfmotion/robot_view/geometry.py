"""What the robot view draws for each body of the arm, in that body's own frame.

Bodies are those of :mod:`~selfmotion.robot_view.frames` (0 = base, ``i`` = frame of joint ``i``);
every part is rigid in its body's frame, so a page sends each part once and
moves it by the body's placement at each frame.

* Planar arms: link ``i`` is the segment from joint ``i`` (the origin of body
  ``i``) to ``(l_i, 0, 0)``, drawn as a thick line with discs at the joints.
* URDF arms: the URDF's ``<visual>`` geometry, read by Pinocchio
  (``buildGeomFromUrdfString`` on the full model; for an MJCF arm its geoms,
  ``buildGeomFromMJCF`` on the file; coal reads the mesh files
  through assimp; boxes, spheres and cylinders are triangulated here) and
  decimated (:mod:`~selfmotion.robot_view.decimation`) to share ``face_budget`` triangles. A part
  attached to a link that the arm locks (fingers, a head, another arm) is
  carried by the body that link is merged into, at the locked configuration:
  its placement is re-expressed through the frame of the same name in the
  arm's reduced model. Meshes that are missing or unreadable are left out,
  and every moving body left with nothing to draw becomes a capsule between
  its joint and the next joint (or the tip); ``RobotGeometry.messages``
  says which and why, for the page to show.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from ..errors import InvalidInputError
from ..robots.base import Arm, Array
from ..robots.planar import PlanarArm
from .decimation import Faces, decimate
from .frames import is_urdf_arm
from .shapes import box, capsule, capsule_between, cylinder, sphere

if TYPE_CHECKING:
    from ..robots.urdf import UrdfArm

PartKind = Literal["segment", "mesh", "capsule"]

#: Triangles shared by all the meshes of a URDF arm (a Panda: about 1.8k per link).
FACE_BUDGET = 20_000
#: Fewest triangles any one mesh is decimated to.
MIN_FACES = 120
#: Colour of parts whose URDF gives none, and of planar links.
DEFAULT_COLOR = "#8a9bb0"
#: Capsule radius as a fraction of the arm's length (sum of its joint-to-joint distances).
CAPSULE_RADIUS_FRACTION = 0.035


@dataclass(frozen=True, eq=False)
class GeometryPart:
    """One rigid piece of the drawing.

    Attributes:
        name: the URDF geometry's name, or ``link<i>`` / ``capsule:<joint>``.
        body: index of the body carrying it (0 = base, ``i`` = joint ``i``'s frame).
        vertices: points in the body's frame, m, (V, 3).
        faces: triangles as vertex indices, (F, 3); empty for a ``"segment"``.
        color: CSS colour, ``#rrggbb``.
        kind: ``"segment"`` (planar link: a polyline), ``"mesh"`` (URDF visual)
            or ``"capsule"`` (fallback for a body without a readable mesh).
    """

    name: str
    body: int
    vertices: Array
    faces: Faces
    color: str
    kind: PartKind


@dataclass(frozen=True, eq=False)
class RobotGeometry:
    """Everything drawn for an arm, and what could not be drawn as the URDF says.

    Attributes:
        parts: the rigid pieces, each in its body's frame.
        messages: one sentence per fallback (a missing or unreadable mesh, a
            body drawn as a capsule), for the page to show; empty if none.
        planar: True for a planar arm (segments in the plane z = 0).
    """

    parts: tuple[GeometryPart, ...]
    messages: tuple[str, ...]
    planar: bool

    @property
    def face_count(self) -> int:
        """Triangles in all parts."""
        return int(sum(len(part.faces) for part in self.parts))


def planar_geometry(arm: PlanarArm) -> RobotGeometry:
    """Link ``i`` as the segment from its joint to its distal end, in body ``i``'s frame."""
    parts = tuple(
        GeometryPart(f"link{i + 1}", i + 1, np.array([[0.0, 0.0, 0.0], [float(length), 0.0, 0.0]]),
                     np.zeros((0, 3), dtype=np.int64), DEFAULT_COLOR, "segment")
        for i, length in enumerate(arm.lengths)
    )
    return RobotGeometry(parts, (), planar=True)


# -- reading the URDF's visual geometry ------------------------------------------
def _hex_color(rgba: Any) -> str:
    rgb = np.clip(np.asarray(rgba, dtype=float)[:3], 0.0, 1.0)
    if np.allclose(rgb, 0.0) or np.allclose(rgb, 1.0):  # unset, or white that would vanish on the page
        return DEFAULT_COLOR
    return "#" + "".join(f"{round(255 * value):02x}" for value in rgb)


def _triangles(geometry: Any) -> tuple[Array, Faces] | None:
    """Vertices and faces of a coal geometry in its own frame, or None for a type we cannot draw."""
    kind = type(geometry).__name__
    if kind.startswith("BVHModel"):
        count = int(geometry.num_tris)
        faces = np.empty((count, 3), dtype=np.int64)
        for index in range(count):
            triangle = geometry.tri_indices(index)
            faces[index] = (triangle[0], triangle[1], triangle[2])
        return np.array(geometry.vertices(), dtype=float), faces
    if kind == "Box":
        return box(geometry.halfSide)
    if kind == "Sphere":
        return sphere(float(geometry.radius))
    if kind == "Cylinder":
        return cylinder(float(geometry.radius), float(geometry.halfLength))
    if kind == "Capsule":
        return capsule(float(geometry.radius), float(geometry.halfLength))
    return None


def _package_dirs(source: str) -> list[str]:
    """Where ``package://`` and relative mesh paths are looked for: every folder above the URDF file."""
    if source == "the URDF text":
        return [str(Path.cwd())]
    return [str(folder) for folder in Path(source).resolve().parents]


def _drop_visuals(text: str, failing: str) -> tuple[str, list[str]]:
    """The URDF without the ``<visual>`` elements whose mesh file is named in the error ``failing``."""
    root = ET.fromstring(text)
    dropped: list[str] = []
    for link in root.iter("link"):
        for visual in list(link.findall("visual")):
            mesh = visual.find("geometry/mesh")
            filename = mesh.get("filename", "") if mesh is not None else ""
            if filename and filename in failing:
                link.remove(visual)
                dropped.append(f"{link.get('name')} ({filename})")
    return ET.tostring(root, encoding="unicode"), dropped


def _reason(failure: str) -> str:
    """The one useful line of a C++ error: coal's ``message: ...`` (and its detail), else the first line."""
    lines = [line.strip() for line in failure.splitlines() if line.strip()]
    for index, line in enumerate(lines):
        if line.startswith("message:"):
            detail = [rest for rest in lines[index + 1:index + 2] if not rest.startswith("Hint")]
            return " ".join([line[len("message:"):].strip(), *detail])
    return lines[0] if lines else "unknown error"


def _visual_model(text: str, source: str) -> tuple[Any, Any, list[str]]:
    """Pinocchio's full model and VISUAL geometry model, leaving out meshes it cannot find or read."""
    import pinocchio as pin

    from ..robots.urdf_model import native_stderr

    messages: list[str] = []
    while True:
        with native_stderr():
            model = pin.buildModelFromXML(text)
            try:
                return model, pin.buildGeomFromUrdfString(
                    model, text, pin.GeometryType.VISUAL, package_dirs=_package_dirs(source)), messages
            except Exception as exc:  # coal and Pinocchio raise ValueError/RuntimeError from C++
                failure = str(exc)
        text, dropped = _drop_visuals(text, failure)
        if not dropped:
            messages.append(f"the URDF's visual geometry cannot be read ({_reason(failure)})")
            return model, None, messages
        messages.append(f"mesh of {', '.join(dropped)} not drawn: {_reason(failure)}")


def _mjcf_visual_model(path: str) -> tuple[Any, Any, list[str]]:
    """Pinocchio's full model and VISUAL geometry model of an MJCF file (``buildGeomFromMJCF``)."""
    import pinocchio as pin

    from ..robots.urdf_model import native_stderr

    with native_stderr():
        model = pin.buildModelFromMJCF(path)
        try:
            return model, pin.buildGeomFromMJCF(model, path, pin.GeometryType.VISUAL), []
        except Exception as exc:  # coal and Pinocchio raise ValueError/RuntimeError from C++
            return model, None, [f"the MJCF's visual geometry cannot be read ({_reason(str(exc))})"]


def _mesh_parts(arm: UrdfArm, face_budget: int) -> tuple[list[GeometryPart], list[str]]:
    import pinocchio as pin

    from ..robots.mjcf import MjcfArm

    if isinstance(arm, MjcfArm):
        full, visuals, messages = _mjcf_visual_model(arm.urdf_source)
    else:
        full, visuals, messages = _visual_model(arm.urdf_text, arm.urdf_source)
    if visuals is None:
        return [], messages
    reduced = arm.model
    loaded: list[tuple[str, int, pin.SE3, Array, Faces, str]] = []
    for item in visuals.geometryObjects:
        frame = full.frames[item.parentFrame]
        mesh = _triangles(item.geometry)
        if mesh is None:
            messages.append(f"{item.name}: a {type(item.geometry).__name__} geometry is not drawn")
            continue
        frame_id = reduced.getFrameId(frame.name, frame.type)
        if frame_id >= reduced.nframes:
            messages.append(f"{item.name}: its link {frame.name!r} is not in the arm's model; not drawn")
            continue
        # placement in the reduced model's joint frame: joint <- frame (reduced) <- frame (full) <- geometry
        in_frame = frame.placement.inverse() * item.placement
        placement = reduced.frames[frame_id].placement * in_frame
        loaded.append((item.name, int(reduced.frames[frame_id].parentJoint), placement, *mesh, _hex_color(item.meshColor)))
    total = sum(len(faces) for *_, faces, _ in loaded) or 1
    parts = []
    for name, body, placement, vertices, faces, color in loaded:
        target = max(MIN_FACES, int(face_budget * len(faces) / total))
        vertices, faces = decimate(vertices, faces, target) if len(faces) > target else (vertices, faces)
        moved = vertices @ placement.rotation.T + placement.translation
        parts.append(GeometryPart(name, body, moved, faces, color, "mesh"))
    return parts, messages


def _next_origin(arm: UrdfArm, body: int) -> Array:
    """Origin of the next joint (or of the tip frame, for the last body) in body ``body``'s frame."""
    model = arm.model
    children = [joint for joint in range(body + 1, model.njoints) if model.parents[joint] == body]
    if children:
        return np.array(model.jointPlacements[children[0]].translation)
    tip = model.frames[arm.tip_frame_id]
    if tip.parentJoint == body:
        return np.array(tip.placement.translation)
    return np.zeros(3)


def urdf_geometry(arm: UrdfArm, face_budget: int = FACE_BUDGET) -> RobotGeometry:
    """The arm's visual meshes, decimated to about ``face_budget`` triangles; capsules where there are none."""
    if int(face_budget) < MIN_FACES:
        raise InvalidInputError(f"face_budget must be at least {MIN_FACES}, got {face_budget}")
    parts, messages = _mesh_parts(arm, int(face_budget))
    drawn = {part.body for part in parts}
    bare = [body for body in range(1, arm.model.njoints) if body not in drawn]
    if bare:
        ends = {body: _next_origin(arm, body) for body in range(1, arm.model.njoints)}
        radius = CAPSULE_RADIUS_FRACTION * max(sum(float(np.linalg.norm(end)) for end in ends.values()), 0.3)
        for body in bare:
            vertices, faces = capsule_between(np.zeros(3), ends[body], radius)
            parts.append(GeometryPart(f"capsule:{arm.model.names[body]}", body, vertices, faces, DEFAULT_COLOR, "capsule"))
        names = ", ".join(arm.model.names[body] for body in bare)
        messages.append(f"no visual mesh moves with joint(s) {names}: drawn as capsules between the joints")
    return RobotGeometry(tuple(parts), tuple(messages), planar=False)


def robot_geometry(arm: Arm, face_budget: int = FACE_BUDGET) -> RobotGeometry:
    """What the robot view draws for ``arm``: planar segments, or URDF meshes (capsules as fallback).

    Args:
        arm: a :class:`~selfmotion.robots.planar.PlanarArm` or a
            :class:`~selfmotion.robots.urdf.UrdfArm`.
        face_budget: triangles shared by a URDF arm's meshes (each keeps at
            least ``MIN_FACES``); ignored for planar arms.
    """
    if isinstance(arm, PlanarArm):
        return planar_geometry(arm)
    if is_urdf_arm(arm):
        return urdf_geometry(arm, face_budget)
    raise InvalidInputError(
        f"the robot view draws planar arms (PlanarArm) and URDF arms (UrdfArm), got {type(arm).__name__}"
    )

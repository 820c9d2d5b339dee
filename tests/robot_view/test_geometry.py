"""What is drawn for each body: planar segments, URDF meshes placed as Pinocchio places them, capsules otherwise."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import selfmotion as sm
from selfmotion.errors import InvalidInputError
from selfmotion.robot_view.frames import motion_frames
from selfmotion.robot_view.geometry import robot_geometry
from selfmotion.robots.catalog import urdf_path
from selfmotion.robots.planar_urdf import planar_urdf
from selfmotion.robots.urdf import UrdfArm


def world(frames, part, k=0):
    pose = frames.body_poses[k, part.body]
    return part.vertices @ pose[:3, :3].T + pose[:3, 3]


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


def test_planar_links_are_segments_from_joint_to_joint(arm):
    geometry = robot_geometry(arm)
    assert geometry.planar and not geometry.messages
    assert [part.body for part in geometry.parts] == [1, 2, 3]
    q = np.array([[0.3, -1.1, 0.7]])
    frames = motion_frames(arm, q)
    ends = np.array([world(frames, part)[1, :2] for part in geometry.parts])
    np.testing.assert_allclose(ends, arm.link_positions(q)[0, 1:], atol=1e-12)


@pytest.mark.slow
def test_panda_meshes_within_the_budget(panda):
    geometry = robot_geometry(panda, face_budget=8000)
    assert not geometry.messages
    assert {part.kind for part in geometry.parts} == {"mesh"}
    assert {part.body for part in geometry.parts} == set(range(panda.n + 1))  # base and every joint carry a mesh
    assert 4000 < geometry.face_count <= 8000 * 1.1


@pytest.mark.slow
def test_panda_meshes_sit_where_pinocchio_puts_them_on_the_full_model(panda):
    """The finger meshes hang from locked joints: re-expressed through the reduced model, they must not move."""
    geometry = robot_geometry(panda, face_budget=10**7)  # no decimation: the meshes' own vertices
    path = str(urdf_path("panda"))
    full = pin.buildModelFromUrdf(path)
    visuals = pin.buildGeomFromUrdf(full, path, pin.GeometryType.VISUAL, package_dirs=[str(d) for d in urdf_path("panda").parents])
    q = np.array([0.4, -0.3, 0.2, -1.9, 0.5, 1.6, -0.7])
    q_full = pin.neutral(full)
    for name, value in zip(panda.joint_names, q):
        q_full[full.joints[full.getJointId(name)].idx_q] = value
    data, geometry_data = full.createData(), visuals.createData()
    pin.forwardKinematics(full, data, q_full)
    pin.updateGeometryPlacements(full, data, visuals, geometry_data)
    frames = motion_frames(panda, q[None])
    assert len(geometry.parts) == visuals.ngeoms
    for part in geometry.parts:
        index = visuals.getGeometryId(part.name)
        placement = geometry_data.oMg[index]
        expected = np.array(visuals.geometryObjects[index].geometry.vertices()) @ placement.rotation.T + placement.translation
        np.testing.assert_allclose(world(frames, part), expected, atol=1e-12, err_msg=part.name)


@pytest.mark.slow
def test_missing_and_unreadable_meshes_become_capsules_with_a_message(tmp_path):
    path = urdf_path("panda")
    text = path.read_text().replace("package://example-robot-data/robots/", f"{path.parents[2]}/")
    garbage = tmp_path / "broken.dae"
    garbage.write_text("not a mesh")
    text = text.replace(f"{path.parents[1]}/meshes/visual/link3.dae", str(tmp_path / "absent.dae"))
    text = text.replace(f"{path.parents[1]}/meshes/visual/link5.dae", str(garbage))
    (tmp_path / "panda.urdf").write_text(text)
    arm = UrdfArm(tmp_path / "panda.urdf", tip="panda_hand_tcp")
    geometry = robot_geometry(arm)
    capsules = [part for part in geometry.parts if part.kind == "capsule"]
    assert [part.body for part in capsules] == [3, 5]
    text_of_messages = " ".join(geometry.messages)
    assert "absent.dae" in text_of_messages and "broken.dae" in text_of_messages
    assert "panda_joint3, panda_joint5" in text_of_messages and "capsules" in text_of_messages
    assert sum(part.kind == "mesh" for part in geometry.parts) == 9


def test_a_urdf_without_visuals_is_drawn_as_capsules_from_joint_to_joint(arm):
    twin = UrdfArm.from_xml(planar_urdf(arm), tip="tip", task="position")
    geometry = robot_geometry(twin)
    assert [part.kind for part in geometry.parts] == ["capsule"] * 3
    assert geometry.messages and "capsules" in geometry.messages[0]
    q = np.array([[0.3, -1.1, 0.7]])
    frames = motion_frames(twin, q)
    skeleton = arm.link_positions(q)[0]
    for i, part in enumerate(geometry.parts):
        points = world(frames, part)[:, :2]
        start, end = skeleton[i], skeleton[i + 1]
        axis = end - start
        t = (points - start) @ axis / (axis @ axis)
        assert t.min() < 0 < 1 < t.max()  # the capsule spans the link, caps beyond both joints


def test_a_budget_too_small(panda):
    with pytest.raises(InvalidInputError, match="face_budget"):
        robot_geometry(panda, face_budget=10)

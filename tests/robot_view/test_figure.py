"""The robot-view figure and its payload: what the page draws is the arm's own kinematics."""

from __future__ import annotations

import base64
import json

import numpy as np
import plotly.graph_objects as go
import pytest

import selfmotion as sm
from selfmotion.errors import InvalidInputError
from selfmotion.robot_view.figure import K_COLORS, TIP_COLOR, frame_samples, robot_view, torque_color
from selfmotion.robots.planar_urdf import planar_urdf
from selfmotion.robots.urdf import UrdfArm


def decode(text):
    return np.frombuffer(base64.b64decode(text), dtype="<f8")


def drawn(payload):
    """Body placements (F, B, 4, 4) and tip poses (F, 4, 4) as the runtime composes them."""
    flat = decode(payload["poses"]).reshape(payload["frames"], payload["bodies"], 12)
    poses = np.tile(np.eye(4), (payload["frames"], payload["bodies"], 1, 1))
    poses[..., :3, :3] = flat[..., :9].reshape(*flat.shape[:2], 3, 3)
    poses[..., :3, 3] = flat[..., 9:]
    offset = np.array(payload["tip"]["offset"]).reshape(4, 4)
    return poses, poses[:, payload["tip"]["body"]] @ offset


@pytest.fixture(scope="module")
def curve(arm):
    found = sm.trace(arm, target=[2.0, 0.0])
    return found[0] if isinstance(found, list) else found


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


def test_planar_payload_tip_is_the_arms_task(arm, curve):
    view = robot_view(arm, curve.q, max_frames=50)
    payload = json.loads(json.dumps(view.payload))  # what survives the trip to the page
    assert payload["frames"] == len(view.samples) == 50 and payload["dims"] == 2
    assert view.samples[0] == 0 and view.samples[-1] == len(curve.q) - 1
    bodies, tips = drawn(payload)
    np.testing.assert_array_equal(bodies, view.frames.body_poses)
    np.testing.assert_allclose(tips[:, :2, 3], arm.task(curve.q[view.samples]), atol=1e-9, rtol=0)
    for index, part in enumerate(payload["parts"]):  # link ends, moved as the runtime moves them
        local = decode(part["vertices"]).reshape(-1, 3)
        ends = local @ bodies[:, part["body"], :3, :3].transpose(0, 2, 1) + bodies[:, part["body"], None, :3, 3]
        np.testing.assert_allclose(ends[:, 1, :2], arm.link_positions(curve.q[view.samples])[:, index + 1], atol=1e-12)


def test_planar_figure_traces(arm, curve):
    figure = robot_view(arm, curve.q).figure
    assert isinstance(figure, go.Figure)
    assert [trace.name for trace in figure.data] == ["link1", "link2", "link3", "tip's trace", "tip", "base"]
    assert figure.data[4].marker.color == TIP_COLOR
    assert len(figure.layout.sliders[0].steps) == len(robot_view(arm, curve.q).samples)
    assert [button.label for button in figure.layout.updatemenus[0].buttons] == ["\u25b6 Play", "\u275a\u275a Pause"]
    assert figure.layout.yaxis.scaleanchor == "x"


@pytest.mark.slow
def test_panda_payload_tip_pose_is_the_arms_pose(panda):
    Q = panda.limits.lower + (panda.limits.upper - panda.limits.lower) * np.random.default_rng(1).random((12, panda.n))
    view = robot_view(panda, Q, face_budget=3000)
    _, tips = drawn(json.loads(json.dumps(view.payload)))
    np.testing.assert_allclose(tips, np.array([panda.task(q) for q in Q]), atol=1e-9, rtol=0)
    kinds = {type(trace).__name__ for trace in view.figure.data}
    assert kinds == {"Mesh3d", "Scatter3d"} and view.figure.data[-1].name == "tip"
    assert view.payload["tip"]["trace"] is None  # in 3D the tip is a ball among the parts


def test_frames_are_sampled_evenly_with_both_ends():
    np.testing.assert_array_equal(frame_samples(5, 300), np.arange(5))
    samples = frame_samples(1001, 300)
    assert len(samples) == 300 and samples[0] == 0 and samples[-1] == 1000 and np.all(np.diff(samples) > 0)
    with pytest.raises(InvalidInputError, match="max_frames"):
        frame_samples(10, 1)


def test_torque_colours(arm, curve):
    assert torque_color(0.0) == "#2ea043" and torque_color(1.0) == torque_color(7.0) == "#d62728"
    assert torque_color(0.5) == "#f0c828"
    ratios = np.linspace(0.0, 1.2, len(curve.q))
    torque = np.outer(ratios, [100.0, -50.0, 10.0])
    view = robot_view(arm, curve.q, torque=torque, torque_limit=[100.0, 50.0, 10.0], max_frames=len(curve.q))
    levels = np.array(view.payload["colors"])
    palette = view.payload["palette"]
    assert palette[levels[0, 0]] == "#2ea043" and palette[levels[-1, 2]] == "#d62728"
    np.testing.assert_array_equal(levels[:, 0], levels[:, 1])  # same ratio, same colour
    assert np.all(np.diff(levels[:, 0]) >= 0)


def test_colour_by_sign_of_k(arm, curve):
    k = np.where(np.arange(len(curve.q)) % 2 == 0, 1.0, -1.0)
    k[0] = 0.0
    view = robot_view(arm, curve.q, k=k, max_frames=len(curve.q))
    colours = [[view.payload["palette"][i] for i in row] for row in view.payload["colors"]]
    assert colours[0] == [K_COLORS[2]] * 3 and colours[1] == [K_COLORS[1]] * 3 and colours[2] == [K_COLORS[0]] * 3


@pytest.mark.parametrize("options, message", [
    ({"torque": np.zeros((3, 3))}, "torque must be finite with shape"),
    ({"torque": "full"}, "torque must be finite with shape"),
    ({"k": np.zeros(3)}, "k must be finite with one value per configuration"),
    ({"frame_labels": ["a"]}, "frame_labels"),
    ({"fps": 0.0}, "fps"),
])
def test_bad_options(arm, curve, options, message):
    if isinstance(options.get("torque"), str):
        options = {"torque": np.zeros((len(curve.q), 3))}  # right shape, but the planar arm has no torque limits
        message = "torque limit"
    with pytest.raises(InvalidInputError, match=message):
        robot_view(arm, curve.q, **options)


def test_torque_and_k_together(arm, curve):
    with pytest.raises(InvalidInputError, match="not both"):
        robot_view(arm, curve.q, torque=np.zeros((len(curve.q), 3)), torque_limit=1.0, k=np.ones(len(curve.q)))


def test_capsule_fallback_is_written_on_the_figure(arm, curve):
    twin = UrdfArm.from_xml(planar_urdf(arm), tip="tip", task="position")
    view = robot_view(twin, curve.q[:5])
    assert view.messages and "capsules" in view.messages[0]
    assert "capsules" in view.figure.layout.annotations[0].text


def test_mount_script_carries_the_payload(arm, curve):
    view = robot_view(arm, curve.q[:3])
    script = view.mount_script("robot-view")
    prefix = 'selfmotionRobotView.mount("robot-view", '
    assert script.startswith(prefix) and script.endswith(");")
    assert json.loads(script[len(prefix):-2]) == json.loads(json.dumps(view.payload))
    assert "</" not in script


def _lowest_corner(eye):
    """Vertical position of the lowest corner of the scene's cube in the view (-1 is the bottom edge).

    Plotly's 3D camera: perspective with a 45 degree vertical field of view, looking at the centre
    from ``eye``, z up; with aspectmode "cube" the cube's corners are at +-0.5 in these units
    (calibrated on headless-Chromium screenshots: from (1.25, 1.25, 0.75) the x and y titles were cut off)."""
    import itertools

    eye = np.array([eye["x"], eye["y"], eye["z"]], dtype=float)
    forward = -eye / np.linalg.norm(eye)
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    heights = []
    for corner in itertools.product((-0.5, 0.5), repeat=3):
        ray = np.array(corner) - eye
        heights.append((ray @ up) / (ray @ forward) / np.tan(np.pi / 8))
    return min(heights)


@pytest.mark.slow
def test_the_3d_axis_titles_stay_inside_the_view(panda):
    view = robot_view(panda, np.zeros((2, panda.n)), face_budget=500)
    eye = view.figure.layout.scene.camera.eye
    eye = {"x": eye.x, "y": eye.y, "z": eye.z}
    assert _lowest_corner({"x": 1.25, "y": 1.25, "z": 0.75}) < -1.0  # the old camera: the corner below the view
    assert _lowest_corner(eye) > -0.85  # room below the corner for the ticks and the axis titles

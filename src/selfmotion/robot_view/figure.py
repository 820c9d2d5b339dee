"""The robot view as a Plotly figure: the arm along a motion, with play/pause, a slider and the tip's trace.

Each part of :mod:`~selfmotion.robot_view.geometry` is sent once, in its body's frame; at each frame
the browser runtime (:mod:`~selfmotion.robot_view.runtime`) moves it by the body's placement from
:mod:`~selfmotion.robot_view.frames`. That keeps a page small: per frame only ``12 (n + 1)``
numbers travel, against ``3 V`` for Plotly frames carrying moved vertices (a
Panda at 20k triangles: 10k vertices, 2500 times more). Arrays go to the page
as base64 float64, so the drawn kinematics are the computed ones bit for bit.

Planar arms are drawn in their plane (a 2D plot with equal axes): links as
thick segments, joints as discs, the base as a square. URDF arms are drawn in
3D from their meshes. In both, the tip's trace (its positions over every
frame) stays drawn, so that a self-motion shows as a tip that never leaves a
point, and the current tip is a magenta dot.

Link colours (optional): by ``|tau_i| / tau_max_i``, the torque of link ``i``'s
joint relative to its limit (green at 0, yellow at 1/2, red at 1 and beyond),
or by the sign of ``k`` (blue for k > 0, orange for k < 0, grey at 0).
"""

from __future__ import annotations

import base64
import json
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError
from ..robots.base import Arm, Array
from .frames import MotionFrames, configurations, motion_frames
from .geometry import FACE_BUDGET, RobotGeometry, robot_geometry
from .shapes import sphere

#: Most frames a view carries; longer motions are sampled evenly (first and last kept).
MAX_FRAMES = 300
TIP_COLOR = "#ff00ff"
TIP_TRACE_COLOR = "#9b30b0"
#: Radius of the 3D tip ball as a fraction of the view's extent.
TIP_BALL_FRACTION = 0.012
JOINT_COLOR = "#2b2b2b"
#: Ratio |tau| / tau_max -> colour, linear between the stops.
TORQUE_STOPS = ((0.0, (46, 160, 67)), (0.5, (240, 200, 40)), (1.0, (214, 39, 40)))
TORQUE_LEVELS = 64
K_COLORS = ("#1f77b4", "#ff7f0e", "#9a9a9a")  # k > 0, k < 0, k = 0
PLAY, PAUSE = "\u25b6 Play", "\u275a\u275a Pause"


@dataclass(frozen=True, eq=False)
class RobotView:
    """A robot-view figure and what its page needs.

    Attributes:
        figure: the Plotly figure (``plotly.graph_objects.Figure``), drawn at frame 0.
        payload: JSON-ready data for ``selfmotionRobotView.mount`` (poses, parts, colours).
        frames: body and tip placements at the drawn frames.
        samples: row of the caller's ``Q`` drawn at each frame (F,).
        messages: fallbacks the page should show (meshes not drawn, capsules).
    """

    figure: Any
    payload: dict[str, Any]
    frames: MotionFrames
    samples: NDArray[np.int64]
    messages: tuple[str, ...]

    def mount_script(self, div_id: str = "{plot_id}") -> str:
        """JS that mounts the runtime on the plotted div (``{plot_id}`` suits ``plotly.io.to_html(post_script=...)``)."""
        data = json.dumps(self.payload, separators=(",", ":")).replace("</", "<\\/")
        return f"selfmotionRobotView.mount({json.dumps(div_id)}, {data});"


#: Where the 3D camera looks from (Plotly's scene units). Far enough that the cube's lowest corner, with the
#: x and y ticks and axis titles beside it, stays inside the scene: from (1.25, 1.25, 0.75) it projected below
#: the bottom of the view and the titles were cut off (seen in headless Chromium); the arm is drawn a little
#: smaller (scroll to zoom).
CAMERA_EYE = dict(x=1.7, y=1.7, z=1.0)


def _base64(values: Array) -> str:
    return base64.b64encode(np.ascontiguousarray(values, dtype="<f8").tobytes()).decode("ascii")


def frame_samples(count: int, max_frames: int) -> NDArray[np.int64]:
    """At most ``max_frames`` evenly spaced rows of ``count``, the first and last included."""
    if int(max_frames) < 2:
        raise InvalidInputError(f"max_frames must be at least 2, got {max_frames}")
    if count <= max_frames:
        return np.arange(count, dtype=np.int64)
    return np.unique(np.round(np.linspace(0, count - 1, int(max_frames))).astype(np.int64))


def torque_color(ratio: float) -> str:
    """Colour of ``|tau| / tau_max`` (stops in ``TORQUE_STOPS``; saturates at 1)."""
    ratio = float(np.clip(ratio, 0.0, 1.0))
    for (low, low_rgb), (high, high_rgb) in zip(TORQUE_STOPS, TORQUE_STOPS[1:]):
        if ratio <= high:
            w = (ratio - low) / (high - low)
            rgb = [round((1 - w) * a + w * b) for a, b in zip(low_rgb, high_rgb)]
            return "#" + "".join(f"{value:02x}" for value in rgb)
    raise AssertionError("unreachable: the last stop is 1")


def _link_colors(
    arm: Arm, samples: NDArray[np.int64], count: int, torque: ArrayLike | None,
    torque_limit: ArrayLike | None, k: ArrayLike | None,
) -> tuple[NDArray[np.int64] | None, list[str], str]:
    """Per frame and joint, an index into the palette (or None), the palette and a legend line."""
    if torque is not None and k is not None:
        raise InvalidInputError("colour the links by torque or by the sign of k, not both")
    n = int(arm.n)
    if torque is not None:
        tau = np.asarray(torque, dtype=float)
        if tau.shape != (count, n) or not np.all(np.isfinite(tau)):
            raise InvalidInputError(f"torque must be finite with shape ({count}, {n}) (one row per configuration)")
        limit = arm.limits.effort if torque_limit is None else np.broadcast_to(np.asarray(torque_limit, float), (n,))
        if limit is None or not np.all(np.isfinite(limit) & (np.asarray(limit) > 0)):
            raise InvalidInputError("colouring by torque needs a finite positive torque limit per joint: pass torque_limit")
        ratio = np.abs(tau[samples]) / limit
        levels = np.round(np.clip(ratio, 0.0, 1.0) * (TORQUE_LEVELS - 1)).astype(np.int64)
        palette = [torque_color(level / (TORQUE_LEVELS - 1)) for level in range(TORQUE_LEVELS)]
        return levels, palette, "links coloured by |\u03c4| / \u03c4<sub>max</sub> of their joint (green 0, red \u2265 1)"
    if k is not None:
        values = np.asarray(k, dtype=float).reshape(-1)
        if values.shape != (count,) or not np.all(np.isfinite(values)):
            raise InvalidInputError(f"k must be finite with one value per configuration ({count})")
        sign = np.where(values[samples] > 0, 0, np.where(values[samples] < 0, 1, 2))
        return np.repeat(sign[:, None], n, axis=1), list(K_COLORS), "links coloured by the sign of k (blue +, orange \u2212)"
    return None, [], ""


def _tip_offset(frames: MotionFrames) -> Array:
    """The tip frame in the last body's frame (constant along the motion)."""
    return np.linalg.solve(frames.body_poses[0, -1], frames.tip_poses[0])


def view_bounds(frames: MotionFrames, geometry: RobotGeometry, checked_frames: int = 40) -> tuple[Array, Array]:
    """A cube holding every part at (up to ``checked_frames`` evenly spread) frames, with a margin
    (5 %; 12 % in the plane, where the joint discs stand out of the segments)."""
    chosen = frame_samples(frames.count, checked_frames) if frames.count > 1 else np.arange(1)
    low, high = frames.tip_positions.min(axis=0), frames.tip_positions.max(axis=0)
    for part in geometry.parts:
        poses = frames.body_poses[chosen, part.body]
        world = np.einsum("fij,vj->fvi", poses[:, :3, :3], part.vertices) + poses[:, None, :3, 3]
        low, high = np.minimum(low, world.min(axis=(0, 1))), np.maximum(high, world.max(axis=(0, 1)))
    margin = 1.12 if geometry.planar else 1.05
    centre, half = (low + high) / 2.0, max(float((high - low).max()) / 2.0, 1e-3) * margin
    return centre - half, centre + half


def robot_view(
    arm: Arm,
    Q: ArrayLike,
    *,
    frame_labels: Sequence[str] | None = None,
    torque: ArrayLike | None = None,
    torque_limit: ArrayLike | None = None,
    k: ArrayLike | None = None,
    max_frames: int = MAX_FRAMES,
    face_budget: int = FACE_BUDGET,
    fps: float = 20.0,
    title: str | None = None,
    height: int = 560,
) -> RobotView:
    """The robot-view figure of ``arm`` along the configurations ``Q`` (T, n).

    Args:
        arm: a planar or URDF arm.
        Q: configurations, one row per frame (rad); sampled down to ``max_frames``.
        frame_labels: slider label of each row of ``Q`` (default ``"#i"``).
        torque: joint torques (T, n), N m, to colour each link by ``|tau_i| / tau_max_i``.
        torque_limit: ``tau_max`` (n,) or a scalar, N m; default ``arm.limits.effort``.
        k: one value per row (T,) to colour the links by its sign (instead of torque).
        max_frames: most frames drawn.
        face_budget: triangles for a URDF arm's meshes.
        fps: frames per second when playing.
        title: figure title; default the arm's name.
        height: figure height, px.
    """
    import plotly.graph_objects as go

    Q = configurations(arm, Q)
    count = len(Q)
    if frame_labels is not None and len(frame_labels) != count:
        raise InvalidInputError(f"frame_labels needs one label per configuration ({count}), got {len(frame_labels)}")
    if not np.isfinite(fps) or fps <= 0:
        raise InvalidInputError(f"fps must be a positive number, got {fps}")
    samples = frame_samples(count, max_frames)
    frames = motion_frames(arm, Q[samples])
    geometry = robot_geometry(arm, face_budget)
    levels, palette, legend = _link_colors(arm, samples, count, torque, torque_limit, k)
    three = not geometry.planar
    figure = go.Figure()
    first = frames.body_poses[0]

    parts_payload, colors = [], []
    for index, part in enumerate(geometry.parts):
        world = part.vertices @ first[part.body, :3, :3].T + first[part.body, :3, 3]
        colored = levels is not None and part.body >= 1
        colors.append(levels[:, part.body - 1] if colored else np.full(len(samples), -1))  # type: ignore[index]
        color = palette[int(levels[0, part.body - 1])] if colored else part.color  # type: ignore[index]
        if three:
            figure.add_trace(go.Mesh3d(
                x=world[:, 0], y=world[:, 1], z=world[:, 2],
                i=part.faces[:, 0], j=part.faces[:, 1], k=part.faces[:, 2],
                color=color, flatshading=True, name=part.name, hoverinfo="skip", showlegend=False,
            ))
        else:
            figure.add_trace(go.Scatter(
                x=world[:, 0], y=world[:, 1], mode="lines+markers", name=part.name, hoverinfo="skip",
                line=dict(color=color, width=14), showlegend=False,
                marker=dict(size=18, color=JOINT_COLOR, line=dict(color="white", width=2)),
            ))
        parts_payload.append({"trace": index, "body": int(part.body), "color": part.color,
                              "vertices": _base64(part.vertices)})

    tips = frames.tip_positions
    trace_style = dict(mode="lines+markers", name="tip's trace", hoverinfo="skip",
                       line=dict(color=TIP_TRACE_COLOR, width=3), marker=dict(size=3, color=TIP_TRACE_COLOR))
    low, high = view_bounds(frames, geometry)
    offset = _tip_offset(frames)
    if three:
        figure.add_trace(go.Scatter3d(x=tips[:, 0], y=tips[:, 1], z=tips[:, 2], **trace_style))
        # the tip as a ball carried by the last body, among the parts
        ball, ball_faces = sphere(TIP_BALL_FRACTION * float(np.max(high - low)))
        ball = ball + offset[:3, 3]
        world = ball @ first[-1, :3, :3].T + first[-1, :3, 3]
        parts_payload.append({"trace": len(figure.data), "body": int(len(first) - 1), "color": TIP_COLOR,
                              "vertices": _base64(ball)})
        colors.append(np.full(len(samples), -1))
        figure.add_trace(go.Mesh3d(x=world[:, 0], y=world[:, 1], z=world[:, 2], i=ball_faces[:, 0],
                                   j=ball_faces[:, 1], k=ball_faces[:, 2], color=TIP_COLOR, name="tip",
                                   hoverinfo="skip", flatshading=True))
        tip_trace = None
    else:
        figure.add_trace(go.Scatter(x=tips[:, 0], y=tips[:, 1], **trace_style))
        tip_trace = len(figure.data)
        figure.add_trace(go.Scatter(x=tips[:1, 0], y=tips[:1, 1], mode="markers", name="tip", hoverinfo="skip",
                                    marker=dict(size=11, color=TIP_COLOR)))
        figure.add_trace(go.Scatter(x=[0.0], y=[0.0], mode="markers", name="base", hoverinfo="skip",
                                    marker=dict(symbol="square", size=22, color=JOINT_COLOR)))

    labels = [frame_labels[int(i)] if frame_labels is not None else f"#{int(i)}" for i in samples]
    layout: dict[str, Any] = dict(
        title=dict(text=title or f"{arm.name}: the arm along the motion"), height=height,
        margin=dict(l=40, r=20, t=60, b=40), showlegend=False, paper_bgcolor="white",
        updatemenus=[dict(type="buttons", direction="left", showactive=False, x=0.0, y=0.0, xanchor="left",
                          yanchor="top", pad=dict(t=40, r=10),
                          buttons=[dict(label=PLAY, method="skip", args=[None]),
                                   dict(label=PAUSE, method="skip", args=[None])])],
        sliders=[dict(active=0, x=0.22, len=0.78, y=0.0, yanchor="top", pad=dict(t=30),
                      currentvalue=dict(prefix="frame ", visible=True),
                      steps=[dict(label=label, method="skip", args=[None]) for label in labels])],
    )
    notes = [legend] if legend else []
    notes += list(geometry.messages)
    if notes:
        layout["annotations"] = [dict(text="<br>".join(notes), showarrow=False, xref="paper", yref="paper",
                                      x=0.0, y=1.0, xanchor="left", yanchor="bottom", align="left",
                                      font=dict(size=11))]
    if three:
        layout["scene"] = dict(aspectmode="cube", domain=dict(x=[0.0, 1.0], y=[0.1, 1.0]), camera=dict(eye=CAMERA_EYE),
                               **{f"{axis}axis": dict(range=[float(low[i]), float(high[i])], title=f"{axis} (m)")
                                  for i, axis in enumerate("xyz")})
    else:
        layout["xaxis"] = dict(range=[float(low[0]), float(high[0])], title="x (m)", zeroline=False)
        layout["yaxis"] = dict(range=[float(low[1]), float(high[1])], title="y (m)", zeroline=False,
                               scaleanchor="x", scaleratio=1)
    figure.update_layout(**layout)

    payload = {
        "dims": 3 if three else 2, "frames": int(len(samples)), "bodies": int(frames.body_poses.shape[1]),
        "fps": float(fps), "samples": samples.tolist(), "buttons": {"play": PLAY, "pause": PAUSE},
        "poses": _base64(np.concatenate([frames.body_poses[:, :, :3, :3].reshape(len(samples), -1, 9),
                                         frames.body_poses[:, :, :3, 3]], axis=2)),
        "parts": parts_payload,
        "tip": {"trace": tip_trace, "body": int(frames.body_poses.shape[1] - 1), "color": TIP_COLOR,
                "offset": offset.reshape(-1).tolist()},
        "colors": np.stack(colors, axis=1).tolist() if levels is not None else None,
        "palette": palette,
    }
    return RobotView(figure, payload, frames, samples, tuple(geometry.messages))

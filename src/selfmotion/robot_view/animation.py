"""The arm's motion as a GIF or MP4 for slides and papers, rendered with Matplotlib.

Frames are spread evenly over the motion: over the time span of ``times`` (s)
when given (a simulation: the clip plays its real timing, scaled to
``duration``), else over the rows of ``Q`` (a traced curve: even in sample
index). Between rows, configurations are interpolated linearly, revolute
joints along the short way round (so a curve stored wrapped to (-pi, pi] does
not spin through a full turn).

Planar arms are drawn in their plane (links as thick segments, joints as
discs); URDF arms in 3D, as their visual meshes decimated to
``face_budget`` triangles (:mod:`~selfmotion.robot_view.geometry`, capsules where a mesh is
missing) over the skeleton of joint origins. The tip's trace is drawn, and
the current tip in magenta.

GIF frame delays are whole centiseconds (the format's unit), so the clip's
duration is exact when ``100 / fps`` is an integer (fps = 10, 20, 25, 50);
otherwise each frame lasts ``100 // fps`` hundredths of a second, rounded
by Pillow. Each frame is drawn once; in a planar GIF only the moving arm and
the title are redrawn, over a background drawn once (blitting). MP4 goes
through ffmpeg, which must be on the PATH.
"""

from __future__ import annotations

import io
import os
import shutil
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInputError, MissingDependencyError, WorkEstimateError
from ..io import write_bytes
from ..robots.base import Arm, Array, wrap_angles
from .figure import JOINT_COLOR, TIP_COLOR, TIP_TRACE_COLOR, view_bounds
from .frames import MotionFrames, configurations, motion_frames
from .geometry import DEFAULT_COLOR, RobotGeometry, robot_geometry
from ..validation import check_memory
from ..robots.planar import PlanarArm

#: Clip length when neither ``duration`` nor ``times`` says otherwise, s.
DEFAULT_DURATION = 5.0
#: Triangles for a URDF arm's meshes in an animation (Matplotlib sorts every one, every frame).
ANIMATION_FACE_BUDGET = 2500
#: Render time of one frame, s: the planar arm's blitted frame and a URDF arm's sorted meshes (measured on one
#: core, Matplotlib Agg and Pillow's encoder included; about).
SECONDS_PER_FRAME = {"planar": 0.05, "spatial": 0.25}
#: Render time allowed without ``allow_long``, s.
RENDER_BUDGET_S = 60.0
#: Bytes a GIF frame holds until the file is written, per pixel: its RGB copy and its palette image.
GIF_BYTES_PER_PIXEL = 4
#: Bytes of the poses of one frame, per body (a 4 x 4 transform, and the joint and tip points).
POSE_BYTES_PER_BODY = 160
#: Unit direction the light comes from (world axes), and the brightness of a face turned away from it.
LIGHT = np.array([0.4, -0.5, 0.77]) / np.linalg.norm([0.4, -0.5, 0.77])
AMBIENT = 0.35


def resample(arm: Arm, Q: ArrayLike, count: int, times: ArrayLike | None = None) -> Array:
    """``count`` configurations spread evenly over the motion ``Q`` (in time if ``times`` is given)."""
    Q = configurations(arm, Q)
    if count < 1:
        raise InvalidInputError(f"an animation needs at least one frame, got {count}")
    if times is None:
        position = np.linspace(0.0, len(Q) - 1, count)
    else:
        t = np.asarray(times, dtype=float).reshape(-1)
        if t.shape != (len(Q),) or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
            raise InvalidInputError(f"times must be {len(Q)} finite, increasing values (one per configuration)")
        position = np.interp(np.linspace(t[0], t[-1], count), t, np.arange(len(Q), dtype=float))
    below = np.clip(np.floor(position).astype(int), 0, len(Q) - 1)
    above = np.minimum(below + 1, len(Q) - 1)
    fraction = (position - below)[:, None]
    return Q[below] + fraction * wrap_angles(Q[above] - Q[below], arm.revolute)


def check_animation_output(path: str | os.PathLike[str], fps: float = 20.0, duration: float | None = None) -> Path:
    """``path`` as a ``Path`` once it, ``fps`` and ``duration`` can make an animation: for a
    caller to fail before any computation (what :func:`save_animation` checks first).

    Raises:
        InvalidInputError: a suffix other than ``.gif``/``.mp4``, ``fps`` or ``duration`` (s) not positive.
        MissingDependencyError: ``.mp4`` without ``ffmpeg`` on the PATH.
    """
    target = Path(path)
    suffix = target.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise InvalidInputError(f"an animation is written as .gif (or .mp4 with ffmpeg), got {target.name!r}")
    if suffix == ".mp4" and shutil.which("ffmpeg") is None:
        raise MissingDependencyError(
            f"writing {target.name} needs ffmpeg, which is not on the PATH: install it (apt-get install ffmpeg)"
            " or write a .gif instead"
        )
    if not (np.isfinite(fps) and fps > 0):
        raise InvalidInputError(f"fps must be a positive number, got {fps}")
    if duration is not None and not (np.isfinite(duration) and duration > 0):
        raise InvalidInputError(f"duration must be a positive number of seconds, got {duration}")
    return target


def frame_count(fps: float, duration: float) -> int:
    """Frames of a clip of ``duration`` s at ``fps``: ``round(duration * fps)``, at least one."""
    return max(1, int(round(duration * fps)))


def check_animation_work(count: int, planar: bool, bodies: int, gif: bool, pixels: float, allow_long: bool,
                         frames: str, fix: str, allow: str) -> None:
    """Refuse, before a frame is drawn, a clip that cannot fit in memory or would render for long.

    Memory: every frame's poses (``POSE_BYTES_PER_BODY`` per body), and a GIF's images
    (``GIF_BYTES_PER_PIXEL`` per pixel: they are all held until the file is encoded). Time:
    ``SECONDS_PER_FRAME`` each, more than ``RENDER_BUDGET_S`` refused unless ``allow_long``.
    ``frames`` says where the count comes from (``"fps 100 x duration 60 s"``), ``fix`` what to
    change, ``allow`` how to allow a long render (``"allow_long=True"``).

    Raises:
        InvalidInputError: more memory than is available.
        WorkEstimateError: a render longer than ``RENDER_BUDGET_S`` without ``allow_long``.
    """
    per_frame = POSE_BYTES_PER_BODY * bodies + (GIF_BYTES_PER_PIXEL * pixels if gif else 0.0)
    check_memory(per_frame * float(count), f"{frames} = {count:.4g} frames", fix)
    seconds = SECONDS_PER_FRAME["planar" if planar else "spatial"] * count
    if seconds > RENDER_BUDGET_S and not allow_long:
        budget = int(RENDER_BUDGET_S / SECONDS_PER_FRAME["planar" if planar else "spatial"])
        raise WorkEstimateError(
            f"{frames} = {count:.4g} frames would take about {_minutes(seconds)} to render "
            f"(at most {budget} frames of this arm without {allow}): {fix}, or {allow} to render it anyway")


def _minutes(seconds: float) -> str:
    if seconds >= 86400:
        return f"{seconds / 86400:.3g} days"
    return f"{seconds / 3600:.2g} h" if seconds >= 3600 else f"{seconds / 60:.2g} min"


def _writer(path: Path, fps: float) -> Any:
    from matplotlib import animation

    check_animation_output(path, fps)
    if path.suffix.lower() == ".gif":
        return animation.PillowWriter(fps=fps)  # type: ignore[arg-type]  # frame delay 1000 / fps ms
    return animation.FFMpegWriter(fps=fps)  # type: ignore[arg-type]  # ffmpeg takes fractional rates


def _planar_artists(axes: Any, frames: MotionFrames) -> Any:
    skeleton = np.concatenate([np.zeros((frames.count, 1, 3)), frames.joint_positions], axis=1)
    axes.plot(*frames.tip_positions[:, :2].T, color=TIP_TRACE_COLOR, lw=2, zorder=3)
    axes.plot([0.0], [0.0], "s", color=JOINT_COLOR, ms=14, zorder=4)
    (links,) = axes.plot([], [], "-", color=DEFAULT_COLOR, lw=9, solid_capstyle="round", zorder=5)
    (joints,) = axes.plot([], [], "o", color=JOINT_COLOR, ms=10, mec="white", mew=1.5, zorder=6)
    (tip,) = axes.plot([], [], "o", color=TIP_COLOR, ms=8, zorder=7)

    def draw(k: int) -> None:
        links.set_data(skeleton[k, 1:, 0], skeleton[k, 1:, 1])
        joints.set_data(skeleton[k, 1:-1, 0], skeleton[k, 1:-1, 1])
        tip.set_data([frames.tip_positions[k, 0]], [frames.tip_positions[k, 1]])

    draw.moving = (links, joints, tip)  # type: ignore[attr-defined]  # what changes between frames
    return draw


def shading(triangles: Array) -> Array:
    """Brightness of each triangle (F, 3, 3) lit from ``LIGHT``: ``AMBIENT + (1 - AMBIENT) |n . l|``.

    The absolute value, because mesh files do not agree on which way their triangles face.
    """
    normals = np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0])
    lengths = np.linalg.norm(normals, axis=1)
    cosine = np.abs(normals @ LIGHT) / np.where(lengths > 0, lengths, 1.0)
    return AMBIENT + (1.0 - AMBIENT) * cosine


def _spatial_artists(axes: Any, frames: MotionFrames, geometry: RobotGeometry) -> Any:
    from matplotlib.colors import to_rgb
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    skeleton = np.concatenate([np.zeros((frames.count, 1, 3)), frames.joint_positions], axis=1)
    axes.plot(*frames.tip_positions.T, color=TIP_TRACE_COLOR, lw=2)
    meshes = [part for part in geometry.parts if len(part.faces)]
    base = np.concatenate([np.tile(to_rgb(part.color), (len(part.faces), 1)) for part in meshes]) if meshes else None
    surface = Poly3DCollection([], edgecolors="none")
    axes.add_collection3d(surface)
    (bones,) = axes.plot([], [], [], "-", color=JOINT_COLOR, lw=1.5)
    (tip,) = axes.plot([], [], [], "o", color=TIP_COLOR, ms=6)

    def draw(k: int) -> None:
        triangles = []
        for part in meshes:
            pose = frames.body_poses[k, part.body]
            world = part.vertices @ pose[:3, :3].T + pose[:3, 3]
            triangles.append(world[part.faces])
        if triangles and base is not None:
            corners = np.concatenate(triangles)
            surface.set_verts(corners)
            surface.set_facecolor(np.clip(base * shading(corners)[:, None], 0.0, 1.0))
        bones.set_data_3d(*skeleton[k].T)
        tip.set_data_3d(*frames.tip_positions[k:k + 1].T)

    return draw


def save_animation(
    path: str | os.PathLike[str],
    arm: Arm,
    Q: ArrayLike,
    *,
    times: ArrayLike | None = None,
    fps: float = 20.0,
    duration: float | None = None,
    title: str | None = None,
    face_budget: int = ANIMATION_FACE_BUDGET,
    size: tuple[float, float] = (6.0, 5.0),
    dpi: int = 100,
    allow_long: bool = False,
) -> Path:
    """Write the animation of ``arm`` along ``Q`` (T, n) to ``path`` (``.gif``, or ``.mp4`` with ffmpeg).

    Args:
        path: output file; its suffix picks the format.
        arm: a planar or URDF arm.
        Q: configurations (rad), one row per sample of the motion.
        times: the time of each row, s (a simulation); frames are then even in time.
        fps: frames per second of the clip.
        duration: clip length, s; default the span of ``times``, else ``DEFAULT_DURATION``.
            The clip has ``round(duration * fps)`` frames (at least one).
        title: title above the arm; default its name.
        face_budget: triangles for a URDF arm's meshes.
        size: figure size, inches; ``dpi``: its resolution.
        allow_long: render even when estimated to take more than ``RENDER_BUDGET_S``.

    Raises:
        InvalidInputError: a bad suffix, ``fps``/``duration`` not positive, ``times`` not increasing,
            more frames than fit in memory (:func:`check_animation_work`).
        MissingDependencyError: ``.mp4`` without ``ffmpeg`` on the PATH.
        WorkEstimateError: a render estimated longer than ``RENDER_BUDGET_S`` without ``allow_long``.
    """
    target = check_animation_output(path, fps, duration)
    writer = _writer(target, float(fps))
    if duration is None:
        span = float(np.ptp(np.asarray(times, dtype=float))) if times is not None else 0.0
        duration = span if span > 0 else DEFAULT_DURATION
    if not (np.isfinite(duration) and duration > 0):
        raise InvalidInputError(f"duration must be a positive number of seconds, got {duration}")
    count = frame_count(fps, duration)
    planar = arm_is_planar(arm)
    check_animation_work(count, planar, _bodies(arm), target.suffix.lower() == ".gif", size[0] * size[1] * dpi**2,
                         allow_long, f"fps {fps:g} x duration {duration:g} s", "give a lower fps or a shorter duration",
                         "allow_long=True")
    frames = motion_frames(arm, resample(arm, Q, count, times))
    geometry = robot_geometry(arm, face_budget)

    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=size, dpi=dpi)
    FigureCanvasAgg(figure)
    low, high = view_bounds(frames, geometry)
    if frames.planar:
        axes = figure.add_subplot()
        axes.set_aspect("equal")
        axes.set_xlim(low[0], high[0])
        axes.set_ylim(low[1], high[1])
        axes.set_xlabel("x (m)")
        axes.set_ylabel("y (m)")
        axes.grid(alpha=0.3)
        draw = _planar_artists(axes, frames)
    else:
        axes = figure.add_subplot(projection="3d")
        for name, lo, hi in zip("xyz", low, high):
            getattr(axes, f"set_{name}lim")(lo, hi)
            getattr(axes, f"set_{name}label")(f"{name} (m)")
        axes.set_box_aspect((1.0, 1.0, 1.0))
        draw = _spatial_artists(axes, frames, geometry)
    heading = title or arm.name
    label = figure.suptitle(heading)
    clock = np.linspace(float(np.min(times)), float(np.max(times)), count) if times is not None else None
    if frames.planar:
        figure.tight_layout()  # axis labels inside small clips

    def update(k: int) -> None:
        draw(k)
        label.set_text(f"{heading}   t = {clock[k]:.2f} s" if clock is not None else heading)

    target.parent.mkdir(parents=True, exist_ok=True)
    if target.suffix.lower() == ".gif":
        moving = [*getattr(draw, "moving", ()), label] if frames.planar else None
        _write_gif(target, figure, update, count, fps, moving)
    else:
        with writer.saving(figure, str(target), dpi):
            for k in range(count):
                update(k)
                writer.grab_frame()
    return target


def arm_is_planar(arm: Arm) -> bool:
    """Whether ``arm`` is drawn in its plane (a closed-form planar arm) rather than in 3D."""
    return isinstance(arm, PlanarArm)


def _bodies(arm: Arm) -> int:
    model = getattr(arm, "model", None)
    return int(getattr(model, "nbodies", arm.n + 2))


def _write_gif(target: Path, figure: Any, update: Any, count: int, fps: float, moving: list[Any] | None) -> None:
    """Render ``count`` frames (each drawn once; with ``moving`` artists, only those, over a background drawn
    once) and save them with Pillow, ``int(1000 / fps)`` ms each (as Matplotlib's PillowWriter), atomically."""
    from PIL import Image

    canvas = figure.canvas
    background = None
    if moving:
        for artist in moving:
            artist.set_animated(True)
        canvas.draw()
        background = canvas.copy_from_bbox(figure.bbox)
    images = []
    for k in range(count):
        update(k)
        if background is not None:
            canvas.restore_region(background)
            for artist in moving or ():
                figure.draw_artist(artist)
        else:
            canvas.draw()
        images.append(Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy()))
    buffer = io.BytesIO()
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
    write_bytes(target, buffer.getvalue())

"""``--animation FILE``, ``--fps`` and ``--animation-duration``, shared by ``trace`` and ``simulate``.

(A private module: the command line takes every public module of this package for a sub-command.)
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from numpy.typing import ArrayLike

from ..robots.base import Arm

#: Pixels of the command's clips (save_animation's default 6 x 5 in at 100 dpi).
CLIP_PIXELS = 600 * 500
#: Bodies assumed for an arm not yet loaded (more than any arm of the catalog).
MANY_BODIES = 16


def add_animation_arguments(parser: argparse.ArgumentParser, default_duration: str) -> None:
    """The animation options, in their own group; ``default_duration`` says what the duration defaults to."""
    group = parser.add_argument_group("animation")
    group.add_argument("--animation", metavar="FILE",
                       help="write the arm's motion as an animation: .gif, or .mp4 (needs ffmpeg on the PATH)")
    group.add_argument("--fps", type=float, default=20.0, help="frames per second of the animation")
    group.add_argument("--animation-duration", type=float, default=None, metavar="S",
                       help=f"length of the animation, s (default: {default_duration})")


def check_animation(args: argparse.Namespace, arm: Arm | None = None) -> None:
    """Fail now (a bad suffix, no ffmpeg for .mp4, a bad --fps or --animation-duration, a clip too large to
    render: frames x image and mesh size), before any computation.

    The clip's length is ``--animation-duration``, else the command's ``--duration`` (a simulation
    plays its simulated time), else the 5 s default; without ``arm`` the robot is judged by its
    name (``planarN`` or a URDF arm).
    """
    from ..errors import InvalidInputError, MissingDependencyError
    from ..robot_view.animation import (DEFAULT_DURATION, arm_is_planar, check_animation_output, check_animation_work,
                                        frame_count)

    if args.animation is None:
        if args.animation_duration is not None:
            raise InvalidInputError("--animation-duration needs --animation FILE")
        return
    try:
        check_animation_output(args.animation, args.fps, args.animation_duration)
    except (InvalidInputError, MissingDependencyError) as exc:
        raise type(exc)(f"--animation: {exc}") from exc
    given = args.animation_duration is not None
    duration = args.animation_duration if given else (getattr(args, "duration", None) or DEFAULT_DURATION)
    planar = arm_is_planar(arm) if arm is not None else bool(re.fullmatch(r"planar\d+", str(args.robot)))
    bodies = int(getattr(getattr(arm, "model", None), "nbodies", 0)) or MANY_BODIES
    length = f"--animation-duration {duration:g} s" if given else f"a {duration:g} s clip"
    check_animation_work(frame_count(args.fps, duration), planar, bodies, Path(args.animation).suffix.lower() == ".gif",
                         CLIP_PIXELS, getattr(args, "allow_long", False), f"--fps {args.fps:g} x {length}",
                         "give a lower --fps or a shorter --animation-duration", "--allow-long")


def write_animation(args: argparse.Namespace, path: str | Path, arm: Arm, Q: ArrayLike,
                    times: ArrayLike | None = None) -> Path:
    """The animation of ``arm`` along ``Q`` (with ``times``: a simulated run, played in its timing)."""
    from ..robot_view import save_animation

    return save_animation(path, arm, Q, times=times, fps=args.fps, duration=args.animation_duration,
                          allow_long=getattr(args, "allow_long", False))

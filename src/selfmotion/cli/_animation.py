"""``--animation FILE``, ``--fps`` and ``--animation-duration``, shared by ``trace`` and ``simulate``.

(A private module: the command line takes every public module of this package for a sub-command.)
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from numpy.typing import ArrayLike


def add_animation_arguments(parser: argparse.ArgumentParser, default_duration: str) -> None:
    """The animation options, in their own group; ``default_duration`` says what the duration defaults to."""
    group = parser.add_argument_group("animation")
    group.add_argument("--animation", metavar="FILE",
                       help="write the arm's motion as an animation: .gif, or .mp4 (needs ffmpeg on the PATH)")
    group.add_argument("--fps", type=float, default=20.0, help="frames per second of the animation")
    group.add_argument("--animation-duration", type=float, default=None, metavar="S",
                       help=f"length of the animation, s (default: {default_duration})")


def check_animation(args: argparse.Namespace) -> None:
    """Fail now (a bad suffix, no ffmpeg for .mp4, a bad --fps or --animation-duration), before any computation."""
    from ..errors import InvalidInputError, MissingDependencyError
    from ..robot_view.animation import check_animation_output

    if args.animation is None:
        if args.animation_duration is not None:
            raise InvalidInputError("--animation-duration needs --animation FILE")
        return
    try:
        check_animation_output(args.animation, args.fps, args.animation_duration)
    except (InvalidInputError, MissingDependencyError) as exc:
        raise type(exc)(f"--animation: {exc}") from exc


def write_animation(args: argparse.Namespace, path: str | Path, arm: Any, Q: ArrayLike,
                    times: ArrayLike | None = None) -> Path:
    """The animation of ``arm`` along ``Q`` (with ``times``: a simulated run, played in its timing)."""
    from ..robot_view import save_animation

    return save_animation(path, arm, Q, times=times, fps=args.fps, duration=args.animation_duration)

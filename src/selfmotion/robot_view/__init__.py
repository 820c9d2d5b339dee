"""The robot view: the arm drawn and animated along a motion (self-motion curve or simulation).

* :mod:`~selfmotion.robot_view.frames`: world placements of the arm's bodies and tip along ``Q`` (T, n).
* :mod:`~selfmotion.robot_view.geometry`: what is drawn for each body (planar segments, URDF visual
  meshes decimated by :mod:`~selfmotion.robot_view.decimation`, or capsules where a mesh is missing).
* :mod:`~selfmotion.robot_view.figure`: the Plotly figure with play/pause and a slider, and its
  payload for the browser runtime of :mod:`~selfmotion.robot_view.runtime` (poses the meshes per frame
  and links the slider to other plots by the ``selfmotion:frame`` event).
* :mod:`~selfmotion.robot_view.page`: a standalone HTML page of the robot view.
* :mod:`~selfmotion.robot_view.animation`: GIF/MP4 export with Matplotlib, for slides.

Names are imported on first use, so that Plotly, Matplotlib and Pinocchio load
only when needed.
"""

from __future__ import annotations

import importlib
from typing import Any

_PUBLIC = {
    "MotionFrames": ".frames",
    "motion_frames": ".frames",
    "GeometryPart": ".geometry",
    "RobotGeometry": ".geometry",
    "robot_geometry": ".geometry",
    "decimate": ".decimation",
    "RobotView": ".figure",
    "robot_view": ".figure",
    "FRAME_EVENT": ".runtime",
    "RUNTIME_JS": ".runtime",
    "robot_view_html": ".page",
    "write_robot_view_html": ".page",
    "save_animation": ".animation",
    "check_animation_output": ".animation",
}

__all__ = sorted(_PUBLIC)


def __getattr__(name: str) -> Any:
    if name in _PUBLIC:
        return getattr(importlib.import_module(_PUBLIC[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return __all__

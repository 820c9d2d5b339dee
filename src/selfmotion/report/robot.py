"""The robot view on the report page: the arm animated along a curve or a simulated run, linked to the panels.

Each :class:`RobotMotion` becomes one robot view (:func:`selfmotion.robot_view.figure.robot_view`):

* along a self-motion curve: one frame per (evenly spread) sample, slider
  labels ``sigma``; the links coloured by the sustaining torque ``t`` (15) at
  1 rad/s relative to the joint's effort limit when the arm has effort
  limits, else by the sign of ``k`` (24);
* along a simulated run: one frame per (evenly spread) time step, slider
  labels ``t`` (s), played in real time; the links coloured by the joint
  torque ``tau`` relative to its limit when the arm has effort limits.

The page's links (``assets/robot_links.js``, data from :func:`place_robots`):
moving a view's slider (or playing it) moves the cursor of the 3D joint-space
plot to that configuration and the cursor line of the Fig. 4 panels (arc
length) or of the run's Figs. 6/7 panel (time); hovering the curve in 3D, the
Fig. 4 panels or the run's panel poses the arm there (a ``selfmotion:frame``
event addressed to the view by ``detail.target``).
"""

from __future__ import annotations

import html
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from ..curves.curve import SelfMotionCurve
from ..errors import InvalidInputError
from ..simulation.run import SimulationResult
from ..styles import wrap_degrees
from .page import PLOTTED_HOOK, PageFigure
from ..robots.base import Arm

#: Fastest and slowest playback of a simulated run, frames per second (else real time).
SIMULATION_FPS = (2.0, 60.0)
#: Frames a view carries at most.
ROBOT_MAX_FRAMES = 300


@dataclass(frozen=True)
class RobotMotion:
    """What one robot view of the report follows: a curve of the report, or one run of a simulation panel.

    Attributes:
        curve: one of the report's curves (or its ``fig4_curve``); the arm is ``curve.arm``.
        simulation: ``(panel name, run index)``: a key of the report's ``simulations`` and the
            position of the run in its list.
        arm: the arm of a simulated run (required with ``simulation``; default ``curve.arm``).
        title: the view's title (default: what it follows).
    """

    curve: SelfMotionCurve | None = None
    simulation: tuple[str, int] | None = None
    arm: Arm | None = None
    title: str | None = None


@dataclass(frozen=True)
class PlacedRobot:
    """A robot view ready for the page: its figure and the data its links need."""

    figure: PageFigure
    link: dict[str, Any]
    messages: tuple[str, ...]


def has_effort_limits(arm: Arm) -> bool:
    """Whether every joint of ``arm`` has a finite positive effort limit (N m)."""
    effort = getattr(getattr(arm, "limits", None), "effort", None)
    return effort is not None and bool(np.all(np.isfinite(effort) & (np.asarray(effort) > 0)))


def _curve_view(motion: RobotMotion, curve: SelfMotionCurve, div_id: str) -> tuple[Any, Any, str]:
    from ..robot_view import robot_view

    arm = motion.arm if motion.arm is not None else curve.arm
    colour: dict[str, Any] = {}
    if curve.kinetics is not None:
        if has_effort_limits(arm):
            colour["torque"] = np.asarray(curve.kinetics.torque_at(1.0), dtype=float)
        else:
            colour["k"] = np.asarray(curve.kinetics.speed_decay_rate, dtype=float)
    view = robot_view(arm, curve.q, frame_labels=[f"σ = {s:.3f} rad" for s in curve.arc_length], **colour,
                      max_frames=ROBOT_MAX_FRAMES, title=motion.title or f"{arm.name} along the self-motion curve")
    return view, curve.arc_length, "arc"


def _simulation_view(motion: RobotMotion, result: SimulationResult, name: str) -> tuple[Any, Any, str]:
    from ..robot_view import robot_view
    from ..robot_view.figure import frame_samples

    arm = motion.arm
    if arm is None:
        raise InvalidInputError("a robot view of a simulated run needs its arm: RobotMotion(simulation=..., arm=arm)")
    t = np.asarray(result.t, dtype=float)
    frames = len(frame_samples(len(t), ROBOT_MAX_FRAMES))
    span = float(t[-1] - t[0])
    fps = float(np.clip((frames - 1) / span, *SIMULATION_FPS)) if span > 0 else 20.0
    colour = {"torque": np.asarray(result.torque, dtype=float)} if has_effort_limits(arm) else {}
    view = robot_view(arm, result.q, frame_labels=[f"t = {v:.2f} s" for v in t], **colour, fps=fps,
                      max_frames=ROBOT_MAX_FRAMES, title=motion.title or f"{arm.name}: {name}, {result.scheme}")
    return view, t, "time"


def place_robots(motions: Sequence[RobotMotion], curves: Sequence[SelfMotionCurve], fig4_index: int | None,
                 panels: dict[str, tuple[str, list[SimulationResult]]], joints: tuple[int, int, int]) -> list[PlacedRobot]:
    """One robot view per motion, with its link data (``curves``: the report's; ``panels``: name ->
    (panel div id, runs))."""
    placed = []
    for number, motion in enumerate(motions):
        if not isinstance(motion, RobotMotion) or (motion.curve is None) == (motion.simulation is None):
            raise InvalidInputError("each robot view is a RobotMotion with either curve=... or simulation=(panel, run)")
        div_id = f"robot-{number + 1}"
        link: dict[str, Any] = {"id": div_id, "curve": None, "fig4": False, "panel": None, "run": None}
        if motion.curve is not None:
            index = next((i for i, c in enumerate(curves) if c is motion.curve), None)
            if index is None:
                raise InvalidInputError("a RobotMotion's curve must be one of the report's curves (or its fig4_curve)")
            if motion.curve.samples < 2:
                raise InvalidInputError("a RobotMotion's curve is a single point: there is no motion to show")
            view, values, axis = _curve_view(motion, motion.curve, div_id)
            q = motion.curve.q
            link.update(curve=index, fig4=index == fig4_index)
        else:
            name, run = motion.simulation  # type: ignore[misc]
            if name not in panels or not 0 <= int(run) < len(panels[name][1]):
                raise InvalidInputError(f"a RobotMotion's simulation ({name!r}, {run}) names no run of the report's simulations")
            result = panels[name][1][int(run)]
            view, values, axis = _simulation_view(motion, result, name)
            q = np.asarray(result.q)
            link.update(panel=panels[name][0], run=int(run))
        rows = np.asarray(view.samples, dtype=np.int64)
        link.update(axis=axis, rows=rows, values=np.asarray(values, dtype=float)[rows],
                    points=wrap_degrees(np.asarray(q)[rows][:, list(joints)]))
        figure = PageFigure(div_id, view.figure, post_script=view.mount_script() + PLOTTED_HOOK)
        placed.append(PlacedRobot(figure, link, view.messages))
    return placed


def robot_help(placed: Sequence[PlacedRobot]) -> str:
    """The section's help text, with every fallback message of the drawings (meshes not drawn, capsules)."""
    text = ("<p class='help'>Press play or move the slider: the yellow cursor follows in the 3D joint-space plot, "
            "the cursor line in the panels. Hover the curve in 3D or a panel: the arm takes that configuration. "
            "The magenta dot is the tip, the purple line its trace. Link colours, where the arm has torque limits: "
            "the joint's torque relative to its limit (along a curve the torque t + g of a 1 rad/s self-motion); "
            "else, along a curve, the sign of k.</p>")
    messages = list(dict.fromkeys(m for item in placed for m in item.messages))
    if messages:
        text += "<ul class='robot-view-notes'>" + "".join(f"<li>{html.escape(m)}</li>" for m in messages) + "</ul>"
    return text

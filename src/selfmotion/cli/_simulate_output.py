"""The text outputs of ``selfmotion simulate``: a run's lines (the JSON summary and the CSV table are
:meth:`SimulationResult.summary` and :meth:`SimulationResult.table`)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

import numpy as np

from ..typing import Array

if TYPE_CHECKING:
    from ..simulation.run import SimulationResult


def feedback_line(args: argparse.Namespace, names: list[str], results: list[SimulationResult]) -> str:
    """What task feedback the paper's schemes ran with (and where it came from)."""
    from ..controllers import PAPER_SCHEMES

    gains = next((result.feedback_gains for result in results if result.scheme in PAPER_SCHEMES), None)
    if not any(name in PAPER_SCHEMES for name in names):
        return "task gains: the torque controllers' own (--stiffness, --task-damping)"
    if gains is None or not (np.any(gains[0]) or np.any(gains[1])):
        return "task feedback: none (pure feedforward; --feedback KP KD adds it)"
    origin = "given" if args.feedback is not None else "the mujoco engine's default; --feedback 0 0 for none"
    return f"task feedback: Kp {gain_text(gains[0])} 1/s^2, Kd {gain_text(gains[1])} 1/s ({origin})"


def gain_text(values: Array) -> str:
    values = np.asarray(values, dtype=float)
    return f"{values[0]:g}" if np.all(values == values[0]) else str([float(f"{v:g}") for v in values])


def print_run(summary: dict[str, Any]) -> None:
    final = summary["final"]
    state = "completed" if summary["status"] == "completed" else f"{summary['status'].upper()}: {summary['reason']}"
    print(f"  {summary['scheme']}: {state}")
    print(f"    speed |qd|      {summary['speed'][0]:.4g} -> {final['speed']:.4g} rad/s (max {summary['max_speed']:.4g}) at t = {final['t']:.4g} s")
    print(f"    torque |tau|    {summary['torque_norm'][0]:.4g} -> {final['torque_norm']:.4g} N m (max {summary['max_torque_norm']:.4g})")
    errors = f"position {summary['max_position_error']:.2g} m"
    if summary["max_orientation_error"] is not None:
        errors += f", orientation {summary['max_orientation_error']:.2g} rad"
    print(f"    max task error  {errors}" + ("" if summary["tip_held"] else " (tip NOT held)"))
    for warning in summary["warnings"]:
        print(f"    WARNING: {warning}")
    for item in summary["torque_limit_violations"]:
        print(f"    torque limit    {item['name']} passed {item['limit']:g} N m at t = {item['time']:.4g} s")

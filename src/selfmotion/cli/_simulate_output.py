"""The outputs of ``selfmotion simulate``: the JSON summary of a run, its text lines and its CSV table."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

import numpy as np

from ..robots.base import Arm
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


def table(arm: Arm, result: SimulationResult) -> tuple[list[str], list[list[float]]]:
    n = arm.n
    header = (["t"] + [f"q{i + 1}" for i in range(n)] + [f"qd{i + 1}" for i in range(n)]
              + [f"tau{i + 1}" for i in range(n)] + ["speed", "torque_norm", "task_error"])
    parts = [result.t, result.q, result.qd, result.torque, result.speed, result.torque_norm, result.task_error]
    if result.orientation_error is not None:  # a pose task: task_error mixes m and rad, so also each alone
        header += ["position_error", "orientation_error"]
        parts += [result.position_error, result.orientation_error]
    columns = np.column_stack(parts)
    return header, columns.tolist()


def run_summary(arm: Arm, result: SimulationResult) -> dict[str, Any]:
    effort = arm.limits.effort
    violations = [  # violations exist only under effort limits
        {"time": time, "joint": joint, "name": arm.joint_names[joint], "limit": float(effort[joint])}
        for time, joint in result.torque_limit_violations
    ] if effort is not None else []
    return {
        "scheme": result.scheme,
        "engine": result.engine,
        "status": result.status,
        "reason": result.reason,
        "t": result.t,
        "speed": result.speed,
        "torque_norm": result.torque_norm,
        "task_error": result.task_error,
        "max_task_error": result.max_task_error,
        "position_error": result.position_error,
        "orientation_error": result.orientation_error,
        "max_position_error": result.max_position_error,
        "max_orientation_error": result.max_orientation_error,
        "task_tolerance": {"position": result.task_tolerance[0], "orientation": result.task_tolerance[1]},
        "tip_held": result.tip_held,
        "warnings": [] if result.task_warning is None else [result.task_warning],
        "feedback_gains": None if result.feedback_gains is None else {
            "kp": result.feedback_gains[0], "kd": result.feedback_gains[1]},
        "max_speed": float(result.speed.max()),
        "max_torque_norm": float(result.torque_norm.max()),
        "final": {"t": result.final_time, "q": result.q[-1], "qd": result.qd[-1],
                  "speed": float(result.speed[-1]), "torque_norm": float(result.torque_norm[-1])},
        "torque_limit_violations": violations,
        "steps": result.steps,
        "evaluations": result.evaluations,
    }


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

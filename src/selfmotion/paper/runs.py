"""The simulations of Figs. 6 and 7."""


from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ..robots.planar import paper_arm
from ..simulation.run import SimulationResult, initial_self_motion, simulate
from ..speedlaws.torque_minimization import speed_along
from ..curves.curve import SelfMotionCurve
from ..typing import Array
from .results import ChosenPoint, SimulationOutcome


@dataclass(frozen=True)
class SimulationJob:
    """One simulation of Figs. 6/7: from ``q0`` (rad) at ``speed`` rad/s along ``direction`` ("+"/"-") u.

    ``point`` is "E" or "F"; ``duration`` s, ``rtol`` the integrator tolerance,
    ``samples`` output samples, ``speed_cap`` the divergence threshold, rad/s.
    """

    point: str
    direction: str
    scheme: str
    q0: Array
    speed: float
    duration: float
    rtol: float
    samples: int
    speed_cap: float


def _simulate_job(job: SimulationJob) -> SimulationResult:
    arm = paper_arm()
    qd0 = initial_self_motion(arm, job.q0, job.speed, job.direction)
    return simulate(arm, job.q0, qd0, scheme=job.scheme, duration=job.duration, rtol=job.rtol, atol=job.rtol,
                    samples=job.samples, speed_cap=job.speed_cap)


def run_simulations(jobs: Sequence[SimulationJob], advance: Callable[[str], None] | None = None
                    ) -> dict[tuple[str, str, str], SimulationResult]:
    """Run the jobs in order; results keyed by (point, direction, scheme)."""
    results: dict[tuple[str, str, str], SimulationResult] = {}
    for job in jobs:
        key = (job.point, job.direction, job.scheme)
        results[key] = _simulate_job(job)
        if advance:
            advance(f"simulated {key[0]} {key[1]}u {key[2]}")
    return results


def outcome(point: str, chosen: ChosenPoint, direction: str, scheme: str, result: SimulationResult,
            curve: SelfMotionCurve) -> SimulationOutcome:
    """The numbers of one run; for torque minimization, also the speed law's prediction at its final arc."""
    predicted = None
    if scheme == "torque-min" and curve.closed:
        end_arc = chosen.arc_length + float(result.arc_length[-1])
        predicted = float(speed_along(curve, chosen.arc_length, float(result.speed[0]), end_arc))
    peak_speed_at = int(np.argmax(result.speed))
    peak_torque_at = int(np.argmax(result.torque_norm))
    return SimulationOutcome(
        point=point, label=chosen.label, direction=direction, scheme=scheme, status=result.status,
        reason=result.reason, duration=chosen.duration, final_time=result.final_time,
        initial_speed=float(result.speed[0]), final_speed=float(result.speed[-1]),
        peak_speed=float(result.speed[peak_speed_at]), peak_speed_time=float(result.t[peak_speed_at]),
        initial_torque=float(result.torque_norm[0]), final_torque=float(result.torque_norm[-1]),
        peak_torque=float(result.torque_norm[peak_torque_at]), peak_torque_time=float(result.t[peak_torque_at]),
        min_torque=float(np.min(result.torque_norm)),
        divergence_time=result.final_time if result.diverged else None,
        max_task_error=result.max_task_error, speed_law_final_speed=predicted,
    )


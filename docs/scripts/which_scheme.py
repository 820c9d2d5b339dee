"""Simulations behind docs/which-scheme.md: every scheme from the paper's E and F points.

The paper's arm (three 1 m, 10 kg rods, no gravity) holds its tip at
(2, 0) m. It starts at the first stable point E and the first unstable point
F of that self-motion curve, found by ``selfmotion.trace``, with a self-motion
of 1 rad/s along ``+u`` and along ``-u`` (the paper's Section IV, Figs. 6
and 7), and runs for ``DURATION`` s under each scheme. A run whose joint speed
passes ``SPEED_CAP`` (five times the initial speed) stops as "diverged".

For torque minimization the last column is the speed that the speed law
(docs/theory.md) predicts from where the run ended on the curve, with no
time integration: ``|s| = |s0| exp(-(Phi(sigma) - Phi(sigma0)))``.

Run: python docs/scripts/which_scheme.py   (prints the Markdown table of the page)
"""

from __future__ import annotations

import time
from dataclasses import dataclass


import selfmotion as sm
from selfmotion.simulation.run import initial_self_motion
from selfmotion.speedlaws.torque_minimization import speed_along

TARGET = (2.0, 0.0)
SCHEMES = ("pseudoinverse", "torque-min", "stabilized", "null-space-damping", "inertia-weighted")
DIRECTIONS = ("+", "-")
SPEED = 1.0  # rad/s, the paper's initial self-motion speed
DURATION = 20.0  # s
SPEED_CAP = 5.0  # rad/s: five times the initial speed counts as diverged
DAMPING = 1.0  # 1/s, gain of null-space-damping (the simulator's default)


@dataclass(frozen=True)
class Row:
    """One simulated run, summarized.

    Attributes:
        start: "E" or "F" (with the curve's label, e.g. "E1").
        direction: "+" (along u) or "-".
        scheme: scheme name.
        status: "completed" or "diverged".
        end_time: time the run ended, s.
        final_speed: joint-velocity norm at the end, rad/s.
        peak_speed: largest joint-velocity norm, rad/s.
        initial_torque: torque norm at t = 0, N m.
        peak_torque: largest torque norm, N m.
        max_tip_error: largest tip drift, m.
        speed_law: speed predicted by the speed law at the end position (torque-min only), rad/s.
    """

    start: str
    direction: str
    scheme: str
    status: str
    end_time: float
    final_speed: float
    peak_speed: float
    initial_torque: float
    peak_torque: float
    max_tip_error: float
    speed_law: float | None


def run() -> list[Row]:
    """Trace the curve, pick E and F, simulate every scheme in both directions."""
    arm = sm.paper_arm()
    curve = sm.trace(arm, target=list(TARGET))
    starts = (curve.stable_points[0], curve.unstable_points[0])
    rows = []
    for point in starts:
        for direction in DIRECTIONS:
            qd0 = initial_self_motion(arm, point.q, SPEED, direction)
            for scheme in SCHEMES:
                result = sm.simulate(arm, point.q, qd0, scheme=scheme, duration=DURATION,
                                     speed_cap=SPEED_CAP, damping=DAMPING)
                predicted = None
                if scheme == "torque-min":
                    # result.arc_length is the signed arc along u travelled since the start.
                    end = point.arc_length + float(result.arc_length[-1])
                    predicted = float(speed_along(curve, point.arc_length, SPEED, end))
                rows.append(Row(
                    start=point.label, direction=direction, scheme=scheme, status=result.status,
                    end_time=result.final_time, final_speed=float(result.speed[-1]),
                    peak_speed=float(result.speed.max()), initial_torque=float(result.torque_norm[0]),
                    peak_torque=float(result.torque_norm.max()), max_tip_error=result.max_task_error,
                    speed_law=predicted,
                ))
    return rows


def number(value: float) -> str:
    """Four significant digits; two below 1e-6, where the integrator's tolerance (1e-10) leaves no more."""
    return f"{value:.2g}" if abs(value) < 1e-6 else f"{value:.4g}"


def outcome(row: Row) -> str:
    return "completed" if row.status == "completed" else f"diverged at {row.end_time:.2f} s"


def markdown(rows: list[Row]) -> str:
    """The page's table: one line per run."""
    lines = [
        "| start | direction | scheme | outcome | final speed (rad/s) | peak speed (rad/s) "
        "| torque at t = 0 (N m) | peak torque (N m) | speed law (rad/s) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for row in rows:
        law = "" if row.speed_law is None else number(row.speed_law)
        lines.append(
            f"| {row.start} | {row.direction} | {row.scheme} | {outcome(row)} | {number(row.final_speed)} "
            f"| {number(row.peak_speed)} | {number(row.initial_torque)} | {number(row.peak_torque)} | {law} |"
        )
    return "\n".join(lines)


def main() -> None:
    began = time.perf_counter()
    rows = run()
    print(f"paper's arm, tip held at {TARGET} m, |qd0| = {SPEED:g} rad/s, {DURATION:g} s, "
          f"speed cap {SPEED_CAP:g} rad/s, damping {DAMPING:g} 1/s")
    print(markdown(rows))
    worst = max(row.max_tip_error for row in rows)
    print(f"largest tip drift of all runs: {worst:.1e} m; {time.perf_counter() - began:.1f} s")


if __name__ == "__main__":
    main()

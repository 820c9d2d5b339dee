"""Hermus et al.'s question from the bench's table (docs/nullspace-laws.md): does the projector's weighting matter?

franka-ros2 and operational-space run the same posture gains in the bench (K_n = 20, D_n = 2 sqrt(K_n)) and
differ in the task law and the projector: franka_ros2's kinematic damped-pseudoinverse projector
``I - J^T (J^T)^#`` against Khatib's dynamically consistent ``I - J^T Jbar^T``. robosuite's and IsaacLab's OSC
use the dynamically consistent projector with a mass-weighted posture law ``H (kp (q_n - q) - kv qd)``.
For each pair of laws, per arm and pose where both runs completed, the ratio of the simulated values (effort
per second of run, ``integral |tau|^2 dt / T``); printed
as the median and the range over the cases, as a Markdown table.

Run: python docs/scripts/nullspace_laws.py benchmarks/results/nullspace-bench-3/table.csv
     python docs/scripts/nullspace_laws.py --franka-filter   (franka-ros's drift with and without its per-cycle
     options, Panda pose 0 of seed 0, and the bench's prediction of it with the filter: the linearized sampled
     loop with the filter's gains)
"""

from __future__ import annotations

import csv
import sys
from collections import defaultdict

import numpy as np

PAIRS = (("franka-ros2", "operational-space"), ("robosuite-osc", "operational-space"),
         ("isaaclab-osc", "robosuite-osc"))
TESTS = ("drift", "settle", "coupling-position", "coupling-orientation", "effort", "peak-torque")


def main(path: str) -> None:
    values: dict[tuple[str, str], dict[tuple[str, str], float]] = defaultdict(dict)
    with open(path, newline="") as stream:
        for row in csv.DictReader(stream):
            value = float(row["simulated"])
            if row["test"] == "effort":  # per second: the settle runs of two laws last differently long
                value /= float(row["note"].rsplit(", ", 1)[1].split()[0])
            values[(row["law"], row["test"])][(row["arm"], row["pose"])] = value
    print("| law A / law B | " + " | ".join(TESTS) + " |")
    print("|---|" + "---|" * len(TESTS))
    for a, b in PAIRS:
        cells = []
        for test in TESTS:
            first, second = values[(a, test)], values[(b, test)]
            ratios = [first[k] / second[k] for k in first if k in second and np.isfinite(first[k])
                      and np.isfinite(second[k]) and second[k] != 0]
            cells.append("-" if not ratios else
                         f"{np.median(ratios):.3g} ({min(ratios):.2g}-{max(ratios):.2g}, {len(ratios)})")
        print(f"| {a} / {b} | " + " | ".join(cells) + " |")


def franka_filter() -> None:
    """|qd| each second of franka-ros's drift run (spring off), with none, one or both of its per-cycle options."""
    import selfmotion as sm
    from selfmotion.bench.poses import sample_poses
    from selfmotion.controllers import sampled_options
    from selfmotion.engines.mujoco import simulate_mujoco
    from selfmotion.simulation.run import build_controller

    arm = sm.load("panda")
    q = sample_poses(arm, 1, 0, 0)[0]
    u = sm.trace(arm, q).kinetics.null_vector[0]
    per_cycle = sampled_options("franka-ros")
    for names in ((), ("delta_tau_max",), ("filter_params",), tuple(per_cycle)):
        options = {"nullspace_stiffness": 0.0, **{name: per_cycle[name] for name in names}}
        ctl = build_controller(arm, q, "franka-ros", None, None, 1.0, options)
        run = simulate_mujoco(arm, q, 0.1 * u, ctl, 5.0, control_rate=1000.0, keep_damping=False, samples=6)
        print(f"{', '.join(names) or 'no per-cycle option'}: {run.status}, |qd| = {np.round(run.speed, 4).tolist()}")
    from selfmotion.bench.filtered_loop import filter_schedule, filtered_drift

    schedule = filter_schedule("franka-ros", {"nullspace_stiffness": 0.0})
    model = filtered_drift(arm, "franka-ros", q, 0.1 * u, 5.0, 1000.0, schedule)
    print(f"the linearized sampled loop with the filter's gains: |qd| = {np.round(model.speed[::1000], 4).tolist()}")


if __name__ == "__main__":
    if sys.argv[1:] == ["--franka-filter"]:
        franka_filter()
    else:
        main(sys.argv[1])

"""Simulations behind docs/elbow-drift.md: the Panda's drifting elbow, and Figs. 6/7 in MuJoCo.

Table 1: the Franka Panda at its ready pose, tip held by ``cartesian-impedance``
(the textbook law with Franka's example gains, 200 N/m and 10 N m/rad, no posture
spring), a self-motion of 0.1 rad/s along ``+u``, 5 s, three null-space dampings;
simulated in MuJoCo (1 kHz, torque held) and by the built-in engine, with the
final speed the speed law predicts (``selfmotion.speedlaws.controller_law``), for
continuous control and with the first-order term of the 1 kHz hold.

Table P: every published preset (``selfmotion.controllers.PRESETS``) and the two general laws at the
same start, 0.1 rad/s along ``+u``, 5 s: MuJoCo at the preset's own control rate (and with its per-cycle
options, franka-ros's torque-rate saturation and filter, as its robot runs them), the speed law's
prediction for continuous control and with the first-order term of that rate's hold.

Table 2: the paper's arm under torque minimization from the E and F points of
the x = 2 m curve that Figs. 6 and 7 use (``selfmotion.paper``), 1 rad/s either
way, in both engines (MuJoCo with task feedback Kp = 100 1/s^2, Kd = 20 1/s).

Run: python docs/scripts/elbow_drift.py [--only panda,sources,paper,presets]   (prints the page's Markdown tables)
"""

from __future__ import annotations

import numpy as np

import selfmotion as sm
from selfmotion.speedlaws.controller_law import predict_speed, speed_law_coefficients
from selfmotion.paper.points import choose_stable_point, choose_unstable_point
from selfmotion.paper.settings import PaperSettings
from selfmotion.simulation.run import initial_self_motion

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
PANDA_SPEED, PANDA_DURATION = 0.1, 5.0
DAMPINGS = (("none", 0.0), ("too little", 0.02), ("enough", 0.5))
GAINS = (100.0, 20.0)


def panda_table() -> list[str]:
    panda = sm.load("panda")
    curve = sm.trace(panda, READY)
    qd0 = initial_self_motion(panda, READY, PANDA_SPEED, "+")
    rows = ["| null-space damping D_n (N m s/rad) | MuJoCo (URDF joint damping) | MuJoCo (no joint damping) |"
            " built-in | speed law | speed law, 1 kHz hold | MuJoCo max tip error (m) |", "|---|---|---|---|---|---|---|"]
    for label, damping in DAMPINGS:
        options = {"nullspace_damping": damping}
        law = speed_law_coefficients(panda, curve, "cartesian-impedance", **options)
        predicted = predict_speed(law, 0.0, PANDA_SPEED, PANDA_DURATION, samples=2).final_speed
        held = speed_law_coefficients(panda, curve, "cartesian-impedance", control_period=1e-3, **options)
        sampled = predict_speed(held, 0.0, PANDA_SPEED, PANDA_DURATION, samples=2).final_speed
        runs = [sm.simulate(panda, READY, qd0, "cartesian-impedance", PANDA_DURATION, engine=engine, samples=11,
                            keep_joint_damping=kept, **options)
                for engine, kept in (("mujoco", True), ("mujoco", False), ("builtin", True))]
        rows.append(f"| {label}: {damping:g} | {runs[0].speed[-1]:.4g} | {runs[1].speed[-1]:.4g} |"
                    f" {runs[2].speed[-1]:.4g} | {predicted:.4g} | {sampled:.4g} | {runs[0].max_task_error:.2g} |")
    return rows


#: (label, scheme, options): the presets with their defaults, and the settings worth a row of their own.
PRESET_ROWS = (
    ("franka-ros, as the robot runs it (delta_tau_max 1.0, filter 0.005)", "franka-ros", {}),
    ("franka-ros, per-cycle options off", "franka-ros", {"delta_tau_max": None, "filter_params": None}),
    ("franka-ros2", "franka-ros2", {}),
    ("libfranka", "libfranka", {}),
    ("robosuite-osc (uncouple_pos_ori=True)", "robosuite-osc", {}),
    ("robosuite-osc (uncouple_pos_ori=False)", "robosuite-osc", {"uncouple_pos_ori": False}),
    ("isaaclab-osc (reach task: full decoupling, position null space)", "isaaclab-osc", {}),
    ("isaaclab-osc (partial decoupling)", "isaaclab-osc", {"partial_inertial_dynamics_decoupling": True}),
    ("operational-space (Khatib, no posture spring)", "operational-space", {}),
    ("cartesian-impedance (textbook, log3, no posture spring)", "cartesian-impedance", {}),
)


def presets_table() -> list[str]:
    """Each preset at the ready pose: MuJoCo at its own rate, the speed law beside it."""
    from selfmotion.controllers import controller_class, default_control_rate

    panda = sm.load("panda")
    curve = sm.trace(panda, READY)
    qd0 = initial_self_motion(panda, READY, PANDA_SPEED, "+")
    rows = ["| controller | rate (Hz) | MuJoCo elbow speed at 5 s (rad/s) | speed law | speed law, with the hold |"
            " MuJoCo max tip error (m) |", "|---|---|---|---|---|---|"]
    for label, scheme, options in PRESET_ROWS:
        rate = default_control_rate(controller_class(scheme))
        # MuJoCo adds the preset's per-cycle options (an explicit None turns one off); the law has none.
        run = sm.simulate(panda, READY, qd0, scheme, PANDA_DURATION, engine="mujoco", samples=11, **options)
        law_options = {key: value for key, value in options.items() if value is not None}
        law = speed_law_coefficients(panda, curve, scheme, **law_options)
        predicted = predict_speed(law, 0.0, PANDA_SPEED, PANDA_DURATION, samples=2).final_speed
        held = speed_law_coefficients(panda, curve, scheme, control_period=1.0 / rate, **law_options)
        sampled = predict_speed(held, 0.0, PANDA_SPEED, PANDA_DURATION, samples=2).final_speed
        status = "" if run.status == "completed" else f" ({run.status})"
        rows.append(f"| {label} | {rate:g} | {run.speed[-1]:.4g}{status} | {predicted:.4g} | {sampled:.4g} |"
                    f" {run.max_task_error:.2g} |")
    return rows


def sources_table() -> list[str]:
    """What moves the MuJoCo run off the built-in one: D_n = 0.02, 2 s."""
    panda = sm.load("panda")
    options = {"nullspace_damping": 0.02}
    rows = ["| run (D_n = 0.02, 2 s) | final speed (rad/s) | vs built-in |", "|---|---|---|"]
    for arm, gravity in ((panda, "with gravity"), (panda.with_gravity(0.0), "without gravity")):
        qd0 = initial_self_motion(arm, READY, PANDA_SPEED, "+")
        reference = sm.simulate(arm, READY, qd0, "cartesian-impedance", 2.0, samples=3, **options).speed[-1]
        rows.append(f"| built-in, {gravity} | {reference:.5g} | |")
        for rate, kept in ((1000.0, True), (1000.0, False), (3000.0, False)):
            run = sm.simulate(arm, READY, qd0, "cartesian-impedance", 2.0, samples=3, engine="mujoco",
                              control_rate=rate, keep_joint_damping=kept, **options)
            damping = "URDF joint damping" if kept else "no joint damping"
            rows.append(f"| MuJoCo {rate / 1000:g} kHz, {damping}, {gravity} | {run.speed[-1]:.5g} |"
                        f" {100 * (run.speed[-1] / reference - 1):+.2f} % |")
    return rows


def paper_table() -> list[str]:
    arm = sm.paper_arm()
    settings = PaperSettings()
    curve = sm.trace(arm, target=[2.0, 0.0])
    curve = curve[0] if isinstance(curve, list) else curve
    points = {"E": choose_stable_point(curve, 1.0, settings.stable_duration, settings.speed_cap),
              "F": choose_unstable_point(curve, 1.0, settings)}
    rows = ["| start | direction | built-in | MuJoCo (1 kHz) | difference |", "|---|---|---|---|---|"]
    for role, point in points.items():
        duration = 5.0 if role == "E" else point.duration
        for direction in ("+", "-"):
            qd0 = initial_self_motion(arm, point.q, 1.0, direction)
            runs = [sm.simulate(arm, point.q, qd0, "torque-min", duration, engine=engine, feedback_gains=GAINS,
                                speed_cap=settings.speed_cap, samples=int(duration * 10) + 1)
                    for engine in ("builtin", "mujoco")]
            cells = []
            for run in runs:
                if run.diverged:
                    cells.append(f"diverged at {run.final_time:.4g} s")
                else:
                    cells.append(f"{run.speed[-1]:.4g} rad/s at {run.final_time:g} s")
            if all(run.diverged for run in runs):
                difference = f"{100 * (runs[1].final_time / runs[0].final_time - 1):+.2f} % in time"
            elif not any(run.diverged for run in runs):
                difference = f"{100 * (runs[1].speed[-1] / runs[0].speed[-1] - 1):+.3f} % in speed"
            else:
                difference = "one diverged"
            rows.append(f"| {point.label} ({role}) | {direction}u | {cells[0]} | {cells[1]} | {difference} |")
    return rows


#: The page's tables by name (the names of its ``<!-- elbow-drift-NAME:start -->`` markers), in print order.
TABLES = {"panda": panda_table, "sources": sources_table, "paper": paper_table, "presets": presets_table}


def main(argv: list[str] | None = None) -> None:
    import argparse

    parser = argparse.ArgumentParser(description="Print the Markdown tables of docs/elbow-drift.md.")
    parser.add_argument("--only", default=",".join(TABLES),
                        help=f"comma-separated tables to print, in this order (default all: {','.join(TABLES)})")
    names = parser.parse_args(argv).only.split(",")
    unknown = [name for name in names if name not in TABLES]
    if unknown:
        parser.error(f"unknown table(s) {', '.join(unknown)}; choose from {', '.join(TABLES)}")
    print("\n\n".join("\n".join(TABLES[name]()) for name in names))


if __name__ == "__main__":
    main()

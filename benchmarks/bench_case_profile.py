#!/usr/bin/env python
"""Where a null-space bench case spends its time (issue 22 item 3): one case per law on one arm, by phase.

    python benchmarks/bench_case_profile.py                    # every default law, Panda, pose 0
    python benchmarks/bench_case_profile.py --arm baxter --laws franka-ros robosuite-osc

Phases, each timed in CPU seconds of this process (``time.process_time``: a shared machine's load does not
inflate them the way it inflates wall time): the case's trace; the drift prediction's speed-law fit
(controller probes) and its 1-D integration; the null-space mode; the drift and settle simulations, split
into controller steps, MuJoCo steps and the rest of the engine (checks, recording, the output grid).
The split times the controller's ``step`` and ``mujoco.mj_step`` by wrapping them (a small overhead).
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import numpy as np


def _timed(function: Any, clock: dict[str, float], key: str) -> Any:
    def wrapper(*args: Any, **kwargs: Any) -> Any:
        start = time.process_time()
        try:
            return function(*args, **kwargs)
        finally:
            clock[key] += time.process_time() - start

    return wrapper


def profile_case(arm: Any, law: str, q: Any, settings: Any) -> dict[str, float]:
    """CPU seconds per phase of one case (module docstring)."""
    import mujoco

    from selfmotion.bench import metrics
    from selfmotion.bench.laws import control_rate, drift_options, settle_options
    from selfmotion.speedlaws.controller_law import predict_speed, speed_law_coefficients
    from selfmotion.nullspace import nullspace_mode
    from selfmotion.curves.tracing import trace

    rate = control_rate(law)
    out: dict[str, float] = {}
    start = time.process_time()
    curve = trace(arm, q)
    out["trace"] = time.process_time() - start
    clock = {"fit": 0.0, "integrate": 0.0}
    fit, integrate = metrics.speed_law_coefficients, metrics.predict_speed
    metrics.speed_law_coefficients = _timed(speed_law_coefficients, clock, "fit")  # type: ignore[assignment]
    metrics.predict_speed = _timed(predict_speed, clock, "integrate")  # type: ignore[assignment]
    try:
        metrics._predict_drift(arm, q, curve, law, rate, settings)
    finally:
        metrics.speed_law_coefficients, metrics.predict_speed = fit, integrate
    out["drift fit"], out["drift integrate"] = clock["fit"], clock["integrate"]
    gains = settle_options(law)
    start = time.process_time()
    try:
        mode = nullspace_mode(arm, curve, law, control_rate=rate, **(gains or {}))
    except Exception:  # noqa: BLE001 - a law without a mode: nothing to time
        mode = None
    out["mode"] = time.process_time() - start
    u = np.array(curve.kinetics.null_vector[0], dtype=float)
    runs = [("drift", q, settings.drift_speed * u, settings.drift_time, drift_options(law), False)]
    if gains is not None and mode is not None:
        stable = mode.mode_at(settings.push)
        settle = settings.settle_cap if stable is None else min(settings.settle_cap, max(
            2.0, 1.5 * metrics.linear_settle_time(stable.omega, stable.damping_ratio, settings.settle_band) + 0.5))
        runs.append(("settle", curve.configuration_at(settings.push), np.zeros(arm.n), settle,
                     {"posture": q, **gains}, True))
    step = mujoco.mj_step
    for name, q0, qd0, duration, options, damping in runs:
        clock = {"controller": 0.0, "mujoco": 0.0}
        build = metrics.build_controller

        def built(*args: Any, **kwargs: Any) -> Any:
            ctl = build(*args, **kwargs)
            ctl.step = _timed(ctl.step, clock, "controller")
            return ctl

        metrics.build_controller = built  # type: ignore[assignment]
        mujoco.mj_step = _timed(step, clock, "mujoco")
        start = time.process_time()
        try:
            run = metrics._simulate(arm, q0, qd0, law, duration, rate, options, settings, joint_damping=damping)
        finally:
            metrics.build_controller, mujoco.mj_step = build, step
        total = time.process_time() - start
        out[f"{name} sim"] = total
        out[f"{name} controller"] = clock["controller"]
        out[f"{name} mujoco"] = clock["mujoco"]
        out[f"{name} engine rest"] = total - clock["controller"] - clock["mujoco"]
        out[f"{name} cycles"] = float(run.evaluations)
    return out


def main() -> None:
    from selfmotion.bench.laws import DEFAULT_LAWS
    from selfmotion.bench.options import BenchOptions
    from selfmotion.bench.poses import sample_poses
    from selfmotion.robots.catalog import load

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arm", default="panda")
    parser.add_argument("--arm-index", type=int, default=0, help="the arm's index in the bench (pose stream)")
    parser.add_argument("--pose", type=int, default=0)
    parser.add_argument("--laws", nargs="+", default=list(DEFAULT_LAWS))
    args = parser.parse_args()
    arm = load(args.arm)
    q = sample_poses(arm, args.pose + 1, 0, args.arm_index)[args.pose]
    settings = BenchOptions()
    profile_case(arm, args.laws[0], q, settings)  # warm: numba compilation, MuJoCo model cache
    keys = ["trace", "drift fit", "drift integrate", "mode", "drift sim", "drift controller", "drift mujoco",
            "drift engine rest", "settle sim", "settle controller", "settle mujoco", "settle engine rest"]
    print("CPU seconds per phase (" + args.arm + f", pose {args.pose}); cycles per run in brackets")
    print(f"{'law':18s} " + " ".join(f"{key:>11s}" for key in keys))
    for law in args.laws:
        out = profile_case(arm, law, q, settings)
        cells = [f"{out.get(key, float('nan')):11.3f}" for key in keys]
        print(f"{law:18s} " + " ".join(cells) + f"  [{out.get('drift cycles', 0):.0f}, "
              f"{out.get('settle cycles', 0):.0f}]", flush=True)


if __name__ == "__main__":
    main()

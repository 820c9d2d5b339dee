#!/usr/bin/env python
"""The bench's predictions on a fixed set of cases, written to JSON and compared with an earlier file (issue 22
item 3: a faster prediction must predict the same).

    python benchmarks/prediction_values.py --out /tmp/before.json
    python benchmarks/prediction_values.py --out /tmp/after.json --compare /tmp/before.json

For each law of the bench and each (arm, pose): the drift prediction (rad/s), the settle-time prediction (s), the
equilibrium ``sigma*`` (rad), the sampled-control verdict and slowest stable rate, and each stable mode's
``task_warning``; ``--compare`` prints the largest relative change of every number and any changed warning.
"""

from __future__ import annotations

import argparse
import json
import math
from typing import Any


def case_values(arm: Any, law: str, q: Any, settings: Any) -> dict[str, Any]:
    """The predictions of one case (module docstring)."""
    from selfmotion.bench import metrics
    from selfmotion.bench.laws import control_rate, settle_options
    from selfmotion.curves.tracing import trace
    from selfmotion.errors import SelfMotionError
    from selfmotion.nullspace import nullspace_mode

    rate = control_rate(law)
    curve = trace(arm, q)
    drift, note, path, _ = metrics.predict_drift(arm, q, curve, law, rate, settings)
    out: dict[str, Any] = {"drift": drift, "drift_note": note, "drift_end": float(path[-1])}
    gains = settle_options(law)
    try:
        mode = nullspace_mode(arm, curve, law, control_rate=rate, **(gains or {}))
    except SelfMotionError as exc:
        out["mode"] = str(exc)
        return out
    out["min_rate"] = mode.start_sampled.min_rate
    out["stable_at_rate"] = float(mode.start_sampled.stable)
    if gains is not None:
        stable = mode.mode_at(settings.push)
        if stable is not None:
            out["settle"] = metrics.linear_settle_time(stable.omega, stable.damping_ratio, settings.settle_band)
            out["sigma_star"] = float(stable.equilibrium.arc_length)
        out["warnings"] = [m.task_warning for m in mode.modes]
        out["rest_tip_offsets"] = [m.rest_tip_offset for m in mode.modes]
    return out


def main() -> None:
    from selfmotion.bench.laws import DEFAULT_LAWS
    from selfmotion.bench.options import BenchOptions
    from selfmotion.bench.poses import sample_poses
    from selfmotion.robots.catalog import load

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arms", nargs="+", default=["panda"])
    parser.add_argument("--poses", type=int, default=2)
    parser.add_argument("--laws", nargs="+", default=list(DEFAULT_LAWS))
    parser.add_argument("--out", required=True)
    parser.add_argument("--compare")
    args = parser.parse_args()
    settings = BenchOptions()
    values: dict[str, Any] = {}
    for index, name in enumerate(args.arms):
        arm = load(name)
        for pose, q in enumerate(sample_poses(arm, args.poses, 0, index)):
            for law in args.laws:
                values[f"{law}/{name}/{pose}"] = case_values(arm, law, q, settings)
                print(law, name, pose, values[f"{law}/{name}/{pose}"], flush=True)
    with open(args.out, "w") as handle:
        json.dump(values, handle, indent=1, default=float)
    if args.compare:
        with open(args.compare) as handle:
            before = json.load(handle)
        for key, now in values.items():
            old = before.get(key, {})
            for field, value in now.items():
                was = old.get(field)
                if isinstance(value, float) and isinstance(was, float):
                    same = (math.isnan(value) and math.isnan(was)) or value == was
                    change = 0.0 if same else abs(value - was) / max(abs(was), 1e-300)
                    print(f"{key:40s} {field:16s} {was!r:>24} -> {value!r:<24} rel {change:.2g}")
                elif isinstance(value, list) and isinstance(was, list) and len(value) == len(was) and all(
                        isinstance(v, float) and isinstance(w, float) for v, w in zip(value, was)):
                    change = max((abs(v - w) / max(abs(w), 1e-300) for v, w in zip(value, was)
                                  if not (math.isnan(v) and math.isnan(w)) and v != w), default=0.0)
                    print(f"{key:40s} {field:16s} {'(list)':>24} {'':24} rel {change:.2g}")
                elif value != was:
                    print(f"{key:40s} {field:16s} CHANGED {was!r} -> {value!r}")


if __name__ == "__main__":
    main()

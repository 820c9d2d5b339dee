#!/usr/bin/env python
"""One control step of each controller for the Franka Panda against ``computeAllTerms`` (issue 12, item 2).

    python benchmarks/control_step.py                    # 500 states, 15 interleaved rounds
    python benchmarks/control_step.py --states 1000 --rounds 25

Over the same states (random ``q`` inside the joint limits, ``qd`` uniform in
+-0.5 rad/s), timed in one run, interleaved round by round (medians of the rounds):

* ``computeAllTerms``: a bare loop of ``pinocchio.computeAllTerms(q, qd)`` (H, the
  nonlinear effects and the Jacobians: the least a model-based step needs);
* one case per controller: ``ctl.step(q, qd, t)`` of ``selfmotion.controller(panda, name)``
  with task feedback (``Kp = 100``, ``Kd = 20``) for the paper's schemes; the tip is
  held at its pose of the first state.

Target: the stabilized torque-minimization step at most 6x ``computeAllTerms``. A Franka
leaves the user about 0.2-0.3 ms per 1 kHz cycle; the step's share of that is printed.
Timed on this process's CPU time and on the wall clock. One thread per library.
"""

from __future__ import annotations

import os

if __name__ == "__main__":
    for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[_name] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from typing import Any, Callable  # noqa: E402

import numpy as np  # noqa: E402

import selfmotion as sm  # noqa: E402
from harness import rounds  # noqa: E402  (benchmarks/ is on the path when run as a script)
from selfmotion.controllers import PAPER_SCHEMES  # noqa: E402

SCHEMES = ("pseudoinverse", "torque-min", "stabilized", "inertia-weighted", "null-space-damping",
           "cartesian-impedance", "operational-space")
CYCLE_BUDGET_US = 200.0  # the low end of a Franka's user budget per 1 kHz cycle


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=500)
    parser.add_argument("--rounds", type=int, default=15)
    args = parser.parse_args()

    import pinocchio as pin

    panda = sm.load("panda")
    rng = np.random.default_rng(12)
    positions = rng.uniform(panda.limits.lower, panda.limits.upper, (args.states, panda.n))
    velocities = rng.uniform(-0.5, 0.5, (args.states, panda.n))
    states = list(zip(positions, velocities))
    model, data = panda.model, panda.model.createData()

    def all_terms() -> None:
        for q, qd in states:
            pin.computeAllTerms(model, data, q, qd)

    def stepping(name: str) -> Callable[[], None]:
        options: dict[str, Any] = {"feedback_gains": (100.0, 20.0)} if name in PAPER_SCHEMES else {}
        ctl = sm.controller(panda, name, **options)
        ctl.step(positions[0], np.zeros(panda.n), 0.0)  # hold the tip at the first state's pose

        def run() -> None:
            step = ctl.step
            for i, (q, qd) in enumerate(states):
                step(q, qd, 1e-3 * i)
        return run

    cases: dict[str, Callable[[], None]] = {"computeAllTerms": all_terms}
    cases.update({name: stepping(name) for name in SCHEMES})
    for clock_name, clock in (("CPU time of this process", time.process_time), ("wall time", time.perf_counter)):
        times = rounds(cases, args.rounds, clock)
        per_step = {name: [t / args.states * 1e6 for t in values] for name, values in times.items()}
        medians = {name: statistics.median(values) for name, values in per_step.items()}
        print(f"Panda (pose task), {args.states} states, {args.rounds} interleaved rounds, {clock_name}:"
              " medians per step, us (min - max over rounds); ratio = median of per-round ratios to computeAllTerms")
        for name, values in per_step.items():
            ratio = statistics.median(v / c for v, c in zip(values, per_step["computeAllTerms"]))
            share = medians[name] / CYCLE_BUDGET_US * 100
            print(f"  {name:20s} {medians[name]:8.2f}   ({min(values):.2f} - {max(values):.2f})  {ratio:5.2f}x"
                  f"  {share:4.1f}% of a 0.2 ms cycle")
        print("  target: stabilized <= 6x computeAllTerms")


if __name__ == "__main__":
    main()

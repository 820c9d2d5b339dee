#!/usr/bin/env python
"""Self-motion kinetics of the Franka Panda against the bare Pinocchio calls it needs (issue 12, item 1).

    python benchmarks/urdf_kinetics.py                   # 1000 configurations, 15 interleaved rounds
    python benchmarks/urdf_kinetics.py --configurations 2000 --rounds 25 [--task position]

Four cases over the same configurations (random, inside the joint limits), timed in
one run, interleaved round by round (the machine is shared: medians of the rounds):

* ``computeAllTerms``: a bare loop of ``pinocchio.computeAllTerms(q, 0)``;
* ``pinocchio peer``: a bare loop of the Pinocchio calls the kinetics needs at least:
  ``computeAllTerms(q, 0)`` plus the tip's classical acceleration at ``qd = u``
  (``forwardKinematics(q, u, 0)``, ``getFrameClassicalAcceleration``), with the
  configurations' own null vectors ``u``;
* ``kinetics batch``: ``selfmotion.kinetics_batch(panda, Q)`` on the whole (B, 7) batch;
* ``kinetics single``: ``selfmotion.kinetics(panda, q)`` in a loop over the rows.

Targets: batch per configuration <= 3x the peer loop, single call <= 6x ``computeAllTerms``.
Timed twice: on this process's CPU time (what the code costs; robust on a shared machine)
and on the wall clock.
Also prints the largest deviation of the batch from the single-configuration results.
One thread per library (set before NumPy loads).
"""

from __future__ import annotations

import os

if __name__ == "__main__":
    for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[_name] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402


import numpy as np  # noqa: E402

import selfmotion as sm  # noqa: E402
from harness import rounds  # noqa: E402  (benchmarks/ is on the path when run as a script)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--configurations", type=int, default=1000)
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--task", choices=["pose", "position"], default="pose")
    args = parser.parse_args()

    import pinocchio as pin

    panda = sm.load("panda") if args.task == "pose" else sm.load("panda", task="position")
    if panda.n - panda.m != 1:
        raise SystemExit(f"the Panda with the {args.task} task has redundancy {panda.n - panda.m}, not 1")
    rng = np.random.default_rng(12)
    configurations = rng.uniform(panda.limits.lower, panda.limits.upper, (args.configurations, panda.n))
    model, data, tip = panda.model, panda.model.createData(), panda.tip_frame_id
    world, zero = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED, np.zeros(panda.n)
    null_vectors = sm.kinetics_batch(panda, configurations).null_vector

    def all_terms() -> None:
        for q in configurations:
            pin.computeAllTerms(model, data, q, zero)

    def peer() -> None:
        for q, u in zip(configurations, null_vectors):
            pin.computeAllTerms(model, data, q, zero)
            pin.forwardKinematics(model, data, q, u, zero)
            pin.getFrameClassicalAcceleration(model, data, tip, world)

    def batch() -> None:
        sm.kinetics_batch(panda, configurations)

    def single() -> None:
        for q in configurations:
            sm.kinetics(panda, q)

    cases = {"computeAllTerms": all_terms, "pinocchio peer": peer, "kinetics batch": batch, "kinetics single": single}
    for clock_name, clock in (("CPU time of this process", time.process_time), ("wall time", time.perf_counter)):
        times = rounds(cases, args.rounds, clock)
        per_item = {name: [t / args.configurations * 1e6 for t in values] for name, values in times.items()}
        medians = {name: statistics.median(values) for name, values in per_item.items()}
        batch_ratio = statistics.median(b / p for b, p in zip(per_item["kinetics batch"], per_item["pinocchio peer"]))
        single_ratio = statistics.median(
            s / c for s, c in zip(per_item["kinetics single"], per_item["computeAllTerms"]))
        print(f"Panda ({args.task} task), {args.configurations} configurations, {args.rounds} interleaved rounds,"
              f" {clock_name}: medians per configuration, us (min - max over rounds)")
        for name, values in per_item.items():
            print(f"  {name:18s} {medians[name]:8.2f}   ({min(values):.2f} - {max(values):.2f})")
        print(f"  batch / peer loop          {batch_ratio:5.2f}x  (target <= 3; median of the per-round ratios)")
        print(f"  single / computeAllTerms   {single_ratio:5.2f}x  (target <= 6)")

    result = sm.kinetics_batch(panda, configurations)
    deviation = 0.0
    for i, q in enumerate(configurations):
        one = sm.kinetics(panda, q)
        for name in ("null_vector", "curvature", "sustaining_torque", "torque_gravity", "speed_decay_rate",
                     "indicator", "singularity"):
            reference = np.asarray(getattr(one, name))
            error = np.abs(np.asarray(getattr(result, name)[i]) - reference) / (1.0 + np.abs(reference))
            deviation = max(deviation, float(np.max(error)))

    print(f"  largest relative deviation batch vs single: {deviation:.2g}")


if __name__ == "__main__":
    main()

#!/usr/bin/env python
"""``nullspace_mode`` on a traced Panda curve against one batched kinetics of the same samples (issue 21).

    python benchmarks/nullspace_mode.py              # 15 interleaved rounds
    python benchmarks/nullspace_mode.py --rounds 25

Timed in one run, interleaved round by round (medians; the process's CPU time and the wall clock):

* ``kinetics_batch``: ``selfmotion.kinetics_batch(panda, curve.q)``, the peer: the kinetics of every sample;
* ``nullspace_mode``: the mode of Franka's law (``cartesian-impedance``, ``K_n = 10``) on the traced curve
  (analytic, from its ``NullspaceLaw``; equilibria refined, the start's mode and sampled-control check);
* ``nullspace_mode (probe)``: the same from the controller's torque (``method="probe"``);
* ``trace + nullspace_mode``: tracing the curve included.

Targets: one ``nullspace_mode`` under 50 ms, with the trace under 0.2 s.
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

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15)
    args = parser.parse_args()
    panda = sm.load("panda")
    curve = sm.trace(panda, READY)
    cases = {
        "kinetics_batch": lambda: sm.kinetics_batch(panda, curve.q, joint_limits="ignore"),
        "nullspace_mode": lambda: sm.nullspace_mode(panda, curve, "cartesian-impedance", nullspace_stiffness=10.0),
        "nullspace_mode (probe)": lambda: sm.nullspace_mode(panda, curve, "cartesian-impedance",
                                                            nullspace_stiffness=10.0, method="probe"),
        "trace + nullspace_mode": lambda: sm.nullspace_mode(panda, READY, "cartesian-impedance",
                                                            nullspace_stiffness=10.0),
    }
    print(f"Panda curve from {READY.tolist()}: {curve.samples} samples, {curve.length:.4g} rad, "
          f"{'closed' if curve.closed else 'open'}; {args.rounds} rounds")
    for clock_name, clock in (("CPU", time.process_time), ("wall", time.perf_counter)):
        times = rounds(cases, args.rounds, clock)
        peer = statistics.median(times["kinetics_batch"])
        print(f"\n{clock_name} time, median of {args.rounds}:")
        for name, values in times.items():
            median = statistics.median(values)
            print(f"  {name:24s} {1e3 * median:9.2f} ms   x{median / peer:6.1f} kinetics_batch")
    print("\ntargets: nullspace_mode < 50 ms, trace + nullspace_mode < 200 ms")


if __name__ == "__main__":
    main()

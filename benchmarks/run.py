#!/usr/bin/env python
"""Speed of selfmotion against bare Pinocchio and the Robotics Toolbox for Python, measured side by side.

    python benchmarks/run.py            # full run (a few minutes on 2 cores)
    python benchmarks/run.py --quick    # smaller sizes, one atlas repeat (about a minute)
    python benchmarks/run.py --only planar panda tracing --compare      # and the change from the previous run
    python benchmarks/run.py --no-run --compare 3f2a1b0 --markdown       # the last run against a named one
    python benchmarks/run.py --readme   # full run, its table into README.md (tests/test_benchmarks_history.py checks the rows)

Every run appends one line (date, commit, machine, every row and ratio, issue 23's
headline numbers) to benchmarks/results/history.jsonl, which git ignores (history.py).

Every implementation computes the *same* quantities of the self-motion
kinetics at a configuration (eqs 12-24 of the paper; docs/theory.md): the Jacobian J, the
oriented unit null vector u, the bias acceleration Jdot u, the inertia H, the
Coriolis torque c(q, u), the curvature kappa = -J+ Jdot u, the sustaining
torque t = H kappa + c and k = u^T H t / |H u|^2; their results are checked
against selfmotion before they are timed. Times are medians of repeats, the
implementations interleaved repeat by repeat, so that a noisy machine slows
all of them alike: the ratios are what counts.

The harness (timing, rows, the machine) is in harness.py, the peers (bare
Pinocchio, rtb) in peers.py and the measured cases in cases.py.

The process runs on one thread per library (OMP/OpenBLAS/MKL thread counts set
to 1 before NumPy loads, also inherited by the atlas's worker processes).
OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE, set on some machines for old OpenBLAS
builds, slow a current NumPy down: they are removed from this process only
(``--keep-openblas-env`` keeps them); the BLAS kernel in use is printed.
"""

from __future__ import annotations

import os
import sys

_THREAD_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMEXPR_NUM_THREADS",
                     "VECLIB_MAXIMUM_THREADS", "BLIS_NUM_THREADS")
_OPENBLAS_OVERRIDES = ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE")


def _prepare_environment(argv: list[str]) -> dict[str, str]:
    """Single-threaded libraries; the OpenBLAS overrides removed (before NumPy is imported)."""
    for name in _THREAD_VARIABLES:
        os.environ[name] = "1"
    if "--keep-openblas-env" in argv:
        return {}
    return {name: os.environ.pop(name) for name in _OPENBLAS_OVERRIDES if name in os.environ}


_REMOVED_ENVIRONMENT = _prepare_environment(sys.argv) if __name__ == "__main__" else {}

import argparse  # noqa: E402
import json  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402
from dataclasses import asdict  # noqa: E402

from cases import bench_atlas, bench_panda, bench_paper, bench_planar, bench_tracing  # noqa: E402
from harness import FULL, QUICK, Row, format_table, machine  # noqa: E402
import harness  # noqa: E402
import history  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="smaller sizes and fewer repeats (about a minute)")
    parser.add_argument("--only", nargs="+", choices=("planar", "panda", "tracing", "paper", "atlas"),
                        help="run only these sections")
    parser.add_argument("--json", metavar="FILE", help="also write the machine and every row as JSON")
    parser.add_argument("--keep-openblas-env", action="store_true",
                        help="keep OPENBLAS_CORETYPE/OPENBLAS_L2_SIZE (removed from this process by default)")
    parser.add_argument("--compare", nargs="?", const="", metavar="RUN",
                        help="print the change of every ratio from the previous run (or RUN: an index into the "
                             "history, a commit or a date prefix)")
    parser.add_argument("--no-run", action="store_true", help="measure nothing: use the last recorded run")
    parser.add_argument("--markdown", action="store_true",
                        help="print the README's table of the run and issue 23's table, in Markdown")
    parser.add_argument("--readme", action="store_true",
                        help="put the README's table of this full run (or, with --no-run, of the last one) into "
                             "README.md, between its markers")
    parser.add_argument("--wall", action="store_true",
                        help="time on the wall clock (default: this process's CPU time, robust on a shared machine)")
    parser.add_argument("--label", default="", help="a name for this run in the history (--compare LABEL finds it)")
    parser.add_argument("--no-record", action="store_true", help="do not append this run to the history")
    args = parser.parse_args(argv)
    if args.no_run:
        runs = history.load()
        if not runs:
            raise SystemExit(f"no recorded run in {history.RESULTS}")
        _report(runs, runs[-1], args)
        return 0
    sizes = QUICK if args.quick else FULL
    if args.wall:
        harness.CLOCK = time.perf_counter
    info = machine(_REMOVED_ENVIRONMENT, _THREAD_VARIABLES)
    info["load_average_before"] = _load_average()
    info["clock"] = "wall" if args.wall else "CPU time of this process (atlas and paper: wall)"
    print("# selfmotion benchmarks" + (" (--quick)" if args.quick else ""))
    for key, value in info.items():
        print(f"{key:22s} {value}")
    print("x time: time per item relative to the first row of its section; check: largest relative deviation "
          "of kappa, t and k from selfmotion.kinetics")
    notes: list[str] = []
    sections = {"planar": lambda: bench_planar(sizes, notes), "panda": lambda: bench_panda(sizes, notes),
                "tracing": lambda: bench_tracing(sizes, notes), "paper": lambda: bench_paper(notes),
                "atlas": lambda: bench_atlas(sizes, notes)}
    rows: list[Row] = []
    started = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # rtb and spatialmath deprecation chatter
        for name, run in sections.items():
            if args.only and name not in args.only:
                continue
            section_rows = run()
            rows += section_rows
            print(format_table(section_rows), flush=True)
    print(f"\ntotal benchmark time {time.perf_counter() - started:.0f} s")
    info["load_average_after"] = _load_average()
    print(f"load average (1 min) before / after the run: {info['load_average_before']} / {info['load_average_after']}")
    for note in notes:
        print(f"note: {note}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as stream:
            json.dump({"machine": info, "quick": args.quick, "notes": notes,
                       "rows": [asdict(row) | {"per_item_us": row.per_item_us, "rate": row.rate} for row in rows]},
                      stream, indent=2, default=str)
    entry = history.new_entry(info, rows, args.quick, args.label, " ".join(args.only) if args.only else "all")
    if args.no_record:
        runs = history.load() + [entry]
    else:
        history.record(entry)
        runs = history.load()
        print(f"recorded in {history.RESULTS} (run {len(runs) - 1})")
    _report(runs, runs[-1], args)
    return 0


def _load_average() -> float | None:
    """The machine's 1-minute load average (other engineers' jobs on the shared cores show here)."""
    try:
        return round(os.getloadavg()[0], 1)
    except OSError:
        return None


def _report(runs: list[dict], entry: dict, args: argparse.Namespace) -> None:
    """Issue 23's headline numbers of ``entry``, and the comparison and Markdown table if asked."""
    print("\n## issue 23 headline (ratios against computeAllTerms measured in the same run)")
    for key, value in entry["headline"].items():
        print(f"{key:50s} {value:.4g}")
    if args.compare is not None:
        print()
        print(history.compare(entry, history.select(runs, args.compare or None, before=runs.index(entry))))
    if args.markdown:
        print("\n## the README's table (run.py --readme puts it there)\n")
        print(history.markdown(entry))
        print("\n## issue 23's table, in computeAllTerms calls\n")
        print(history.issue_table(entry))
    if args.readme:
        if entry.get("quick") or entry.get("sections", "all") != "all":
            raise SystemExit("--readme takes a full run (no --quick, no --only): the README's table is of one full run")
        history.write_readme(entry)
        print(f"\nwrote the table of run {entry['date']} ({entry['commit']}) into {history.README}")


if __name__ == "__main__":
    sys.exit(main())

"""``selfmotion bench``: the null-space benchmark (every law, several arms, many poses, predicted and simulated)."""

from __future__ import annotations

import argparse
import sys
from typing import Any

from .common import HelpFormatter, print_json

#: Exit status when a worker process died: the cases saved so far let a rerun into the same folder resume.
WORKER_LOST_STATUS = 3

EXAMPLE = "selfmotion bench --out benchmarks/results --workers 2   (or --smoke for 2 laws x 2 arms x 2 poses)"


def register(subparsers: argparse._SubParsersAction) -> None:
    from ..bench import DEFAULT_ARMS, DEFAULT_LAWS

    parser = subparsers.add_parser(
        "bench", help="compare null-space laws on several arms and poses, MuJoCo against the prediction",
        description=(
            "For each law (a controller preset) on each arm at seeded poses: the drift after a self-motion nudge "
            "(posture spring off) against the speed law; the settle time and end of a 0.2 rad push against the "
            "null-space mode; the tip coupling, effort, joint-limit margin and control-rate stability. Writes "
            "table.csv (and --parquet table.parquet), summary.md, figures and index.html into --out; a killed "
            f"run resumes from the cases saved there. Example: {EXAMPLE}"),
        formatter_class=HelpFormatter)
    parser.add_argument("--laws", nargs="+", default=list(DEFAULT_LAWS), metavar="LAW",
                        help="controller presets (selfmotion controllers)")
    parser.add_argument("--arms", nargs="+", default=list(DEFAULT_ARMS), metavar="ROBOT", help="7-DOF catalog arms")
    parser.add_argument("--poses", type=int, default=25, help="poses per arm")
    parser.add_argument("--seed", type=int, default=0, help="the pose seed (written in every row)")
    parser.add_argument("--smoke", action="store_true", help="the smoke bench: 2 laws x 2 arms x 2 poses, short runs")
    parser.add_argument("--out", required=True, metavar="DIR", help="output folder (resumable)")
    parser.add_argument("--workers", type=int, default=None, help="processes of the local pool (default: all cores)")
    parser.add_argument("--executor", default=None, metavar="KIND",
                        help="'process' (default), 'serial', or a Dask scheduler address tcp://host:port")
    parser.add_argument("--parquet", action="store_true", help="also write table.parquet (needs pyarrow)")
    parser.add_argument("--no-figures", action="store_true", help="skip the figures")
    parser.add_argument("--json", action="store_true", help="print the targets as JSON")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..atlases.engines import WorkerLostError
    from ..bench import nullspace_bench, write_report
    from ..bench.report import targets

    if args.parquet:  # refuse before computing, not after
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            from ..errors import MissingDependencyError

            raise MissingDependencyError("--parquet needs pyarrow: pip install pyarrow (or leave --parquet out)")
    try:
        result = nullspace_bench(args.laws, args.arms, args.poses, seed=args.seed, out=args.out,
                                 executor=args.executor, workers=args.workers, progress=None, smoke=args.smoke)
    except WorkerLostError as exc:
        print(f"selfmotion bench: error: {exc}", file=sys.stderr)
        return WORKER_LOST_STATUS
    folder = write_report(result, args.out, parquet=args.parquet, figures=not args.no_figures)
    rows: list[dict[str, Any]] = [{"target": t, "measured": m, "met": ok, "why": why}
                                  for t, m, ok, why in targets(result)]
    if args.json:
        print_json({"out": str(folder), "cases_resumed": result.resumed, "rows": len(result.rows), "targets": rows})
    else:
        print(f"{len(result.rows)} rows, {result.resumed} cases resumed, {result.wall_seconds:.0f} s; "
              f"wrote {folder}/table.csv, summary.md, index.html")
        for row in rows:
            print(f"  {'met   ' if row['met'] else 'missed'} {row['target']}: {row['measured']}")
    return 0

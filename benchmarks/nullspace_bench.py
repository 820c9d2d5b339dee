#!/usr/bin/env python
"""The null-space benchmark (issue 22): every law, four arms, seeded poses, MuJoCo against the prediction.

    python benchmarks/nullspace_bench.py                       # the default: 8 laws x 4 arms x 25 poses
    python benchmarks/nullspace_bench.py --poses 3             # a medium bench (docs/nullspace-laws.md)
    python benchmarks/nullspace_bench.py --smoke               # 2 laws x 2 arms x 2 poses, short runs
    python benchmarks/nullspace_bench.py --poses 3 --docs docs # also the figures for the docs page

Writes ``benchmarks/results/nullspace-bench[-smoke|-N]/`` (git ignores benchmarks/results/): ``table.csv``,
``table.parquet`` (with pyarrow), ``summary.md``, the figures and ``index.html``. A killed run resumes from
the cases saved there: run the same command again. Wall times of each simulation and of its prediction are
measured in the same run and compared in the summary's targets.
"""

from __future__ import annotations

import os

if __name__ == "__main__":
    for _name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[_name] = "1"  # one thread per worker: the pool owns the cores

import argparse  # noqa: E402
import shutil  # noqa: E402
from pathlib import Path  # noqa: E402

from selfmotion.bench import DEFAULT_ARMS, DEFAULT_LAWS, nullspace_bench, write_report  # noqa: E402

RESULTS = Path(__file__).resolve().parent / "results"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--laws", nargs="+", default=list(DEFAULT_LAWS))
    parser.add_argument("--arms", nargs="+", default=list(DEFAULT_ARMS))
    parser.add_argument("--poses", type=int, default=25)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--smoke", action="store_true")
    parser.add_argument("--out", type=Path, default=None, help="default benchmarks/results/nullspace-bench...")
    parser.add_argument("--docs", type=Path, default=None, help="copy the figures into this folder (docs/)")
    args = parser.parse_args()
    name = "nullspace-bench" + ("-smoke" if args.smoke else "" if args.poses == 25 else f"-{args.poses}")
    out = args.out or RESULTS / name
    result = nullspace_bench(args.laws, args.arms, args.poses, seed=args.seed, out=out, workers=args.workers,
                             progress=True, smoke=args.smoke)
    try:
        import pyarrow  # noqa: F401

        parquet = True
    except ImportError:
        parquet = False
    write_report(result, out, parquet=parquet)
    summary = (out / "summary.md").read_text(encoding="utf-8")
    print(summary)
    if args.docs is not None:
        args.docs.mkdir(parents=True, exist_ok=True)
        for figure in ("bench_scatter.png", "bench_boxes.png"):
            shutil.copy(out / figure, args.docs / figure)


if __name__ == "__main__":
    main()

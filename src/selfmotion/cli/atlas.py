"""``selfmotion atlas``: self-motion kinetics over a grid of tip targets, in parallel."""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..continuation import TraceOptions
from ..errors import InvalidInputError
from ..robots.base import Arm
from ..typing import Array
from ..validation import check_memory
from .common import HelpFormatter, add_robot_arguments, load_robot, print_json

#: Memory per grid target (its task value, result row and bookkeeping), bytes: the up-front estimate.
ATLAS_BYTES_PER_TARGET = 1024

EXAMPLE = "selfmotion atlas --robot planar3 --grid 21 --out atlas-planar3 --workers 2 --torque-limit 300 200 100"


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "atlas",
        help="map self-motion kinetics over a grid of tip targets (parallel, resumable)",
        description=(
            "For every tip target of an N x N grid, trace every self-motion curve (tip held still) and record: "
            "number of curves, total length (rad), curvature |kappa| min/max (1/rad), largest sustaining torque "
            "|t| (N m at 1 rad/s), counts of stable (E) and unstable (F) points of torque minimization, the "
            "fraction of arc length where travel along +u / -u is unstable, the largest per-lap speed factors, "
            "and, with --torque-limit/--velocity-limit, the largest self-motion speed sustainable along the whole "
            "curve (rad/s). Unreachable, boundary ('point'), singular and failing targets are recorded with a "
            "reason. Writes OUT/atlas.csv, OUT/atlas.parquet (atlas.npz without pyarrow), OUT/atlas.png (maps) "
            "and OUT/manifest.json; chunk files in OUT/chunks let an interrupted run resume where it stopped. "
            "Planar arms: the grid covers the reachable disc (plus --margin). URDF arms: the grid covers --bounds "
            f"in the plane z = --z, with the tip orientation --rpy for pose tasks. Example: {EXAMPLE}"
        ),
        formatter_class=HelpFormatter,
    )
    add_robot_arguments(parser)
    targets = parser.add_argument_group("targets")
    targets.add_argument("--grid", type=int, required=True, metavar="N", help="grid points per side")
    targets.add_argument("--margin", type=float, default=0.1,
                         help="planar arms: the grid extends this fraction beyond the reach")
    targets.add_argument("--bounds", nargs=4, type=float, metavar=("XMIN", "XMAX", "YMIN", "YMAX"), default=None,
                         help="URDF arms: x and y range of the grid, m")
    targets.add_argument("--z", type=float, default=0.5, help="URDF arms: height of the grid plane, m")
    targets.add_argument("--rpy", nargs=3, type=float, metavar=("ROLL", "PITCH", "YAW"), default=[math.pi, 0.0, 0.0],
                         help="URDF pose tasks: tip orientation at every target, rad "
                              "(xyz Euler; default: tool pointing down)")
    run_group = parser.add_argument_group("execution")
    run_group.add_argument("--out", required=True, metavar="DIR", help="output folder (created)")
    run_group.add_argument("--workers", type=int, default=None, metavar="W",
                           help="local worker processes (default: every core)")
    run_group.add_argument("--serial", action="store_true", help="compute in this process (no worker processes)")
    run_group.add_argument("--scheduler", metavar="ADDRESS", default=None,
                           help="run on a Dask cluster, e.g. tcp://127.0.0.1:8786 (needs dask[distributed])")
    run_group.add_argument("--chunk-size", type=int, default=4, metavar="K",
                           help="targets per job and per chunk file")
    run_group.add_argument("--no-resume", action="store_true", help="recompute chunks already in OUT/chunks")
    run_group.add_argument("--no-progress", action="store_true", help="no progress bar")
    run_group.add_argument("--no-plot", action="store_true", help="do not draw OUT/atlas.png")
    run_group.add_argument("--table-format", choices=("auto", "parquet", "npz"), default="auto",
                           help="second table file: Parquet (needs pyarrow) or NPZ; "
                                "auto = Parquet if pyarrow is installed")
    tracing = parser.add_argument_group("tracing")
    tracing.add_argument("--seeds", type=int, default=TraceOptions.seeds, help="inverse-kinematics starts per target")
    tracing.add_argument("--max-step", type=float, default=TraceOptions.max_step, help="largest arc-length step, rad")
    tracing.add_argument("--max-turn", type=float, default=TraceOptions.max_turn, help="largest turn of the tangent per step, rad")
    parser.add_argument("--json", action="store_true", help="print one JSON object (counts, files, wall time)")
    parser.set_defaults(func=run)


def _targets(args: argparse.Namespace, arm: Arm) -> Array:
    from ..atlas import grid, position_grid, poses_at, task_kind

    if args.grid < 2:
        raise InvalidInputError(f"--grid needs at least 2 points per side, got {args.grid}")
    check_memory(ATLAS_BYTES_PER_TARGET * float(args.grid) ** 2, f"--grid {args.grid} ({args.grid ** 2} targets)",
                 "choose a smaller --grid")
    kind = task_kind(arm)
    if kind == "planar":
        if args.bounds is not None:
            raise InvalidInputError(
                "--bounds is for URDF arms; a planar arm's grid covers its reachable disc (see --margin)"
            )
        return grid(arm, args.grid, margin=args.margin)
    if args.bounds is None:
        raise InvalidInputError(
            f"{arm.name} is a URDF arm: give the grid's x and y range with --bounds XMIN XMAX YMIN YMAX (m)"
        )
    x_min, x_max, y_min, y_max = args.bounds
    if not (x_min < x_max and y_min < y_max):
        raise InvalidInputError("--bounds needs XMIN < XMAX and YMIN < YMAX")
    positions = position_grid(np.linspace(x_min, x_max, args.grid), np.linspace(y_min, y_max, args.grid), args.z)
    return positions if kind == "position" else poses_at(positions, np.asarray(args.rpy, dtype=float))


def _executor(args: argparse.Namespace) -> tuple[Any, str]:
    if args.scheduler is not None:
        if args.serial:
            raise InvalidInputError("give either --serial or --scheduler, not both")
        return None, f"dask {args.scheduler}"
    if args.serial:
        return "serial", "serial"
    if args.workers is not None and args.workers < 1:
        raise InvalidInputError(f"--workers must be at least 1, got {args.workers} (use --serial to run in this process)")
    return "process", f"process pool ({args.workers or 'every core'})"


def run(args: argparse.Namespace) -> int:
    from ..atlas import atlas
    from ..io import save_figure

    arm = load_robot(args)
    targets = _targets(args, arm)
    executor, description = _executor(args)
    start = time.perf_counter()
    result = atlas(
        arm, targets, executor=executor, scheduler=args.scheduler, workers=args.workers, chunk_size=args.chunk_size,
        seeds=args.seeds, max_step=args.max_step, max_turn=args.max_turn, out_dir=args.out,
        resume=not args.no_resume, progress=not args.no_progress, table_format=args.table_format,
    )
    wall_time = time.perf_counter() - start
    written = result.files
    assert written is not None  # an atlas with out_dir writes its files
    files = {"csv": str(written.csv), "table": str(written.table), "manifest": str(written.manifest)}
    if not args.no_plot:
        import matplotlib.pyplot as plt

        from ..plotting.atlas import plot_atlas

        figure = plot_atlas(result, arm)
        files["map"] = str(save_figure(figure, Path(args.out) / "atlas.png", dpi=110))
        plt.close(figure)
    counts = result.status_counts()
    if args.json:
        print_json({"robot": arm.name, "targets": len(result), "status_counts": counts,
                    "resumed_targets": result.resumed, "executor": description, "wall_time_s": wall_time,
                    "table_format": written.table_format, "files": files, "fingerprint": result.fingerprint})
        return 0
    listed = ", ".join(f"{name} {count}" for name, count in counts.items())
    print(f"atlas of {arm.name}: {len(result)} targets ({listed}) in {wall_time:.1f} s on {description}"
          + (f"; {result.resumed} read back from earlier chunks" if result.resumed else ""))
    for name, path in files.items():
        print(f"  {name:8s} {path}")
    return 0

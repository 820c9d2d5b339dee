"""``selfmotion atlas``: self-motion kinetics over a grid of tip targets, in parallel."""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..curves.continuation import TraceOptions
from ..errors import InvalidInputError
from ..robots.base import Arm
from ..typing import Array
from ..validation import check_memory
from .common import HelpFormatter, add_robot_arguments, load_robot, print_json

#: Exit status of ``selfmotion atlas`` when a worker process died: the chunks saved so far let a rerun resume.
WORKER_LOST_STATUS = 3

#: Memory per grid target (its task value, result row and bookkeeping), bytes: the up-front estimate.
ATLAS_BYTES_PER_TARGET = 1024

EXAMPLE = "selfmotion atlas --robot planar3 --grid 21 --out atlas-planar3 --workers 2 --torque-limit 300 200 100"
EXAMPLE_PANDA = "selfmotion atlas --robot panda --grid 6 --orientations sphere:8 --out atlas-panda --workers 2"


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
            "OUT belongs to one run at a time; the tables carry every setting (Parquet/NPZ metadata, "
            f"manifest.json for the CSV). If a worker process dies, the exit status is {WORKER_LOST_STATUS} and a "
            "rerun resumes from the saved chunks. "
            "Planar arms: the grid covers the reachable disc (plus --margin). URDF arms: the grid covers --bounds "
            "(4 values: in the plane z = --z; 6 values: a 3D box) or, without --bounds, a 3D grid over the "
            "reachable workspace (estimated from the tips of random configurations inside the joint limits); "
            "pose tasks hold the tip orientation --rpy, or every orientation of --orientations at each position. "
            f"Example: {EXAMPLE}; {EXAMPLE_PANDA}"
        ),
        formatter_class=HelpFormatter,
    )
    add_robot_arguments(parser)
    targets = parser.add_argument_group("targets")
    targets.add_argument("--grid", type=int, required=True, metavar="N", help="grid points per side")
    targets.add_argument("--margin", type=float, default=0.1,
                         help="planar arms: the grid extends this fraction beyond the reach")
    targets.add_argument("--bounds", nargs="+", type=float, metavar="B", default=None,
                         help="URDF arms: XMIN XMAX YMIN YMAX (a grid in the plane z = --z) or XMIN XMAX YMIN YMAX "
                              "ZMIN ZMAX (a 3D grid), m; default: a 3D grid over the reachable workspace")
    targets.add_argument("--z", type=float, default=0.5, help="URDF arms: height of the grid plane of 4 --bounds, m")
    targets.add_argument("--orientations", metavar="SET", default=None,
                         help="URDF pose tasks: every tool orientation of SET at each position: 'down', "
                              "'sphere:N' (N tool axes on a Fibonacci sphere) or a file of roll pitch yaw rows "
                              "(rad, xyz Euler); replaces --rpy")
    targets.add_argument("--rpy", nargs=3, type=float, metavar=("ROLL", "PITCH", "YAW"), default=[math.pi, 0.0, 0.0],
                         help="URDF pose tasks: tip orientation at every target, rad "
                              "(xyz Euler; default: tool pointing down)")
    run_group = parser.add_argument_group("execution")
    run_group.add_argument("--out", required=True, metavar="DIR", help="output folder (created; its parent must exist); one run at a time")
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
    from ..atlases import grid, orientation_set, pose_grid, position_grid, poses_at, task_kind, workspace_grid
    from ..atlases.poses import orientation_count

    if args.grid < 2:
        raise InvalidInputError(f"--grid needs at least 2 points per side, got {args.grid}")
    check_memory(ATLAS_BYTES_PER_TARGET * float(args.grid) ** 2, f"--grid {args.grid} ({args.grid ** 2} targets)",
                 "choose a smaller --grid")
    kind = task_kind(arm)
    if args.orientations is not None and kind != "pose":
        raise InvalidInputError(f"--orientations is for pose tasks; {arm.name} holds only its tip position"
                                + (" (a planar arm)" if kind == "planar" else ""))
    if kind == "planar":
        if args.bounds is not None:
            raise InvalidInputError(
                "--bounds is for URDF arms; a planar arm's grid covers its reachable disc (see --margin)"
            )
        return grid(arm, args.grid, margin=args.margin)
    if args.bounds is None:
        positions = workspace_grid(arm, args.grid)
    elif len(args.bounds) == 4:
        x_min, x_max, y_min, y_max = args.bounds
        if not (x_min < x_max and y_min < y_max):
            raise InvalidInputError("--bounds needs XMIN < XMAX and YMIN < YMAX")
        positions = position_grid(np.linspace(x_min, x_max, args.grid), np.linspace(y_min, y_max, args.grid), args.z)
    elif len(args.bounds) == 6:
        box = np.reshape(args.bounds, (3, 2))
        if not np.all(box[:, 0] < box[:, 1]):
            raise InvalidInputError("--bounds needs XMIN < XMAX, YMIN < YMAX and ZMIN < ZMAX")
        positions = workspace_grid(arm, args.grid, box)
    else:
        raise InvalidInputError(f"--bounds takes 4 values (XMIN XMAX YMIN YMAX) or 6 (and ZMIN ZMAX), got {len(args.bounds)}")
    if len(positions) == 0:
        raise InvalidInputError("the grid has no point in the reachable workspace; use a finer --grid")
    if kind == "position":
        return positions
    if args.orientations is not None:
        count = orientation_count(args.orientations)
        if count is not None:  # before the orientations themselves are made: sphere:N costs N rotations
            check_memory(ATLAS_BYTES_PER_TARGET * float(count) * len(positions),
                         f"--orientations {args.orientations} x {len(positions)} positions "
                         f"({float(count) * len(positions):.4g} targets)", "choose fewer orientations or a smaller --grid")
        return pose_grid(positions, orientation_set(args.orientations))
    return poses_at(positions, np.asarray(args.rpy, dtype=float))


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


def _provenance(args: argparse.Namespace) -> dict[str, Any]:
    """The command's arguments that shape the results, recorded with the tables."""
    names = ("robot", "tip", "task", "gravity", "torque_limit", "velocity_limit", "grid", "margin", "bounds", "z",
             "rpy", "seeds", "max_step", "max_turn", "chunk_size")
    return {"command": "selfmotion atlas", **{name: getattr(args, name) for name in names}}


def run(args: argparse.Namespace) -> int:
    from ..atlases import WorkerLostError, atlas
    from ..atlases.lock import locked_folder
    from ..io import OutputError, check_output_paths, save_figure

    check_output_paths([("--out", args.out, None)])
    arm = load_robot(args)
    targets = _targets(args, arm)
    executor, description = _executor(args)
    start = time.perf_counter()
    out = Path(args.out)
    try:
        out.mkdir(exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the output folder {out}: {exc.strerror or exc}") from exc
    with locked_folder(out):  # the map too belongs to this run
        try:
            result = atlas(
                arm, targets, executor=executor, scheduler=args.scheduler, workers=args.workers,
                chunk_size=args.chunk_size, seeds=args.seeds, max_step=args.max_step, max_turn=args.max_turn,
                out_dir=out, resume=not args.no_resume, progress=not args.no_progress,
                table_format=args.table_format, provenance=_provenance(args),
            )
        except WorkerLostError as exc:
            print(f"selfmotion atlas: error: {exc}", file=sys.stderr)
            return WORKER_LOST_STATUS
        wall_time = time.perf_counter() - start
        written = result.files
        assert written is not None  # an atlas with out_dir writes its files
        files = {"csv": str(written.csv), "table": str(written.table), "manifest": str(written.manifest)}
        if not args.no_plot:
            import matplotlib.pyplot as plt

            from ..plotting.atlas import plot_atlas

            figure = plot_atlas(result, arm)
            files["map"] = str(save_figure(figure, out / "atlas.png", dpi=110))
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

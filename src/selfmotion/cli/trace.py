"""``selfmotion trace``: trace a self-motion curve and summarize its kinetics."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ..curves.continuation import TraceOptions
from ..errors import InvalidInputError
from ..robots.base import Arm
from ..kinematics.rotations import pose_from_position_rpy
from ._animation import add_animation_arguments, check_animation, write_animation
from .common import (HelpFormatter, add_allow_long_argument, add_configuration_argument, add_robot_arguments,
                     configuration, load_robot, print_json)

EXAMPLE = "selfmotion trace --robot planar3 --target 2 0 --json --plot fig4.png"
#: Curves drawn with a robot view in --html (the first ones; a URDF arm's meshes weigh ~1.5 MB per view).
ROBOT_VIEWS = 4


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "trace",
        help="trace a self-motion curve (tip held still) and the kinetics along it",
        description=(
            "Follow the self-motion curve through a configuration (--q) or every curve reaching a tip target "
            "(--target), by arc length in joint space (rad). Reports length, curvature extremes (A..D), the "
            "stable (E) and unstable (F) points of torque minimization, the loop integral of k and the "
            "per-lap speed factors, and the range of the sustaining torque (N m at 1 rad/s). "
            f"Example: {EXAMPLE}"
        ),
        formatter_class=HelpFormatter,
    )
    add_robot_arguments(parser)
    add_configuration_argument(parser, required=False)
    parser.add_argument("--target", nargs="+", type=float, metavar="X", default=None,
                        help="tip target: x y (m) for planar arms, x y z (m) for position tasks, "
                             "x y z roll pitch yaw (m, rad) for pose tasks")
    parser.add_argument("--max-step", type=float, default=TraceOptions.max_step, help="largest arc-length step, rad")
    parser.add_argument("--max-steps", type=int, default=TraceOptions.max_steps,
                        help="step budget per curve: a curve expected to need more steps is refused before tracing")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--scheme", default=None, metavar="SCHEME",
                        help="also the speed law ds/dt = a0 + a1 s + a2 s^2 of this controller along the curve "
                             "(a per-sample table and a summary in the JSON 'speed_law'); a name of "
                             "`selfmotion simulate --scheme`, with its default options")
    parser.add_argument("--csv", metavar="FILE", help="write every sample (arc length, q, kinetics) as CSV")
    parser.add_argument("--plot", metavar="FILE", help="draw the paper's Fig. 4 panels (PNG, SVG or PDF by suffix)")
    parser.add_argument("--html", metavar="FILE",
                        help="write an interactive, self-contained HTML report (3D joint space, Fig. 4 panels, "
                             f"the arm animated along each curve, the first {ROBOT_VIEWS})")
    add_animation_arguments(parser, "5 s")
    add_allow_long_argument(parser)
    parser.set_defaults(func=run)


def _target(args: argparse.Namespace, arm: Arm) -> Any:
    values = np.asarray(args.target, dtype=float)
    if not np.all(np.isfinite(values)):
        raise InvalidInputError("--target contains NaN or infinite values")
    if arm.m in (2, 3):
        if values.size != arm.m:
            raise InvalidInputError(f"--target needs {arm.m} values for {arm.name}'s task, got {values.size}")
        return values
    if values.size != 6:
        raise InvalidInputError("--target for a pose task needs 6 values: x y z roll pitch yaw (m, rad)")
    return pose_from_position_rpy(values)


def run(args: argparse.Namespace) -> int:
    from ..io import FIGURE_SUFFIXES, check_output_paths, save_figure, write_csv

    check_output_paths([("--csv", args.csv, (".csv",)), ("--plot", args.plot, FIGURE_SUFFIXES),
                        ("--html", args.html, (".html", ".htm"))])
    arm = load_robot(args)
    if (args.q is None) == (args.target is None):
        raise InvalidInputError("give either --q (a start configuration) or --target (a tip target)")
    check_animation(args, arm)
    from ..curves.tracing import trace, trace_all

    options = TraceOptions(max_step=args.max_step, max_steps=args.max_steps)
    if args.q is not None:
        curves = [trace(arm, configuration(args, arm), options=options, progress=True)]
    else:
        curves = trace_all(arm, _target(args, arm), options=options, progress=True)
    summaries = [curve.summary() for curve in curves]
    if args.scheme is not None:
        _add_speed_law(arm, curves, summaries, args.scheme)
    if args.csv:
        for index, curve in enumerate(curves):
            header, table = curve.table()
            write_csv(_numbered(args.csv, index, len(curves)), header, table.tolist())
    if args.plot:
        from ..plotting.curve import plot_curve_kinetics
        import matplotlib.pyplot as plt

        for index, curve in enumerate(curves):
            if curve.kinetics is None:
                continue
            figure = plot_curve_kinetics(curve)
            save_figure(figure, _numbered(args.plot, index, len(curves)), dpi=150, bbox_inches="tight")
            plt.close(figure)
    if args.html:
        from ..report import write_html_report

        from ..report import RobotMotion

        fig4 = next((curve for curve in curves if curve.kinetics is not None and curve.samples > 1), None)
        robots = [RobotMotion(curve=curve) for curve in curves if curve.samples > 1][:ROBOT_VIEWS]
        write_html_report(args.html, curves, fig4_curve=fig4, title=f"selfmotion trace: {arm.name}", robots=robots)
    if args.animation:
        moving = [curve for curve in curves if curve.samples > 1]
        for index, curve in enumerate(moving):
            write_animation(args, _numbered(args.animation, index, len(moving)), arm, curve.q)
    if args.json:
        print_json(summaries[0] if len(summaries) == 1 else {"curves": summaries})
        return 0
    for index, summary in enumerate(summaries):
        _print_summary(summary, index, len(summaries))
        if summary.get("speed_law"):
            law = summary["speed_law"]["summary"]
            ranges = ", ".join(f"{name} {law[name + '_plus']['min']:.4g} .. {law[name + '_plus']['max']:.4g}"
                               for name in ("a0", "a1", "a2"))
            print(f"  speed law ({law['scheme']}) ds/dt = a0 + a1 s + a2 s^2 along +u: {ranges}"
                  + ("" if law["quadratic"] else " (differs along -u)"))
    return 0


def _add_speed_law(arm: Arm, curves: list, summaries: list[dict], scheme: str) -> None:
    """``summary["speed_law"]``: the controller's coefficients a0, a1, a2 along each traced curve."""
    from ..speedlaws.controller_law import speed_law_coefficients
    from ..controllers import CONTROLLERS

    if scheme not in CONTROLLERS:
        raise InvalidInputError(f"unknown --scheme {scheme!r}; choose one of: {', '.join(CONTROLLERS)}")
    for curve, summary in zip(curves, summaries):
        if curve.kinetics is None or curve.samples < 4:
            summary["speed_law"] = None
            continue
        law = speed_law_coefficients(arm, curve, scheme)
        header, table = law.table()
        summary["speed_law"] = {"summary": law.summary(), "columns": header, "table": table}


def _numbered(path: str, index: int, count: int) -> str:
    if count == 1:
        return path
    from pathlib import Path

    p = Path(path)
    return str(p.with_name(f"{p.stem}-{index + 1}{p.suffix}"))


def _print_summary(summary: dict, index: int, count: int) -> None:
    head = f"curve {index + 1} of {count}" if count > 1 else "self-motion curve"
    if summary["single_point"]:
        print(f"{head}: a single point (the target is on the workspace boundary), q = {np.round(summary['start'], 6).tolist()}")
        return
    print(f"{head}: {'closed' if summary['closed'] else 'open (' + summary['stop_reason'] + ')'}, "
          f"length {summary['length']:.6g} rad, {summary['samples']} samples, max task error {summary['max_task_error']:.2g}")
    print(f"  curvature |kappa|        {summary['curvature_min']:.4g} .. {summary['curvature_max']:.4g} 1/rad")
    print(f"  sustaining torque |t|    {summary['sustaining_torque_norm_min']:.4g} .. {summary['sustaining_torque_norm_max']:.4g} N m at 1 rad/s")
    print(f"  inertial torque |H kappa| {summary['inertial_torque_norm_min']:.4g} .. {summary['inertial_torque_norm_max']:.4g} N m at 1 rad/s")
    if summary["loop_integral"] is not None:
        factors = summary["lap_speed_factors"]
        print(f"  loop integral of k       {summary['loop_integral']:.6g}  (speed x{factors['+']:.4g} per lap along +u, x{factors['-']:.4g} along -u)")
    for key, name in (("curvature_extrema", "curvature extremes"), ("stable_points", "stable points E"),
                      ("unstable_points", "unstable points F"), ("singular_points", "singular points")):
        items = summary[key]
        if items:
            listed = ", ".join(f"{item.get('label', 'S')}@{item['arc_length']:.3f}" for item in items)
            print(f"  {name:24s} {listed}")

"""``selfmotion fastest``: the time-optimal self-motion between two points of a curve."""

from __future__ import annotations

import argparse

from ..errors import InvalidInputError, RedundancyError
from .common import (HelpFormatter, add_allow_long_argument, add_configuration_argument, add_robot_arguments,
                     configuration, load_robot, per_joint_limit, print_json)

EXAMPLE = ("selfmotion fastest --robot planar3 --q 0.297493017 0.426569247 -1.995607451 "
           "--to -1.171081599 1.308271672 0.764557327 "
           "--direction + --torque-limit 30 20 10 --json")

#: The library's parameter names as this command's options, for its messages (selfmotion.fastest.names).
OPTION_NAMES = {
    "end": "--to", "distance": "--to-arc", "loop=True": "--loop", "start_speed": "--start-speed",
    "end_speed": "--end-speed", "grid_points": "--grid-points", "allow_long=True": "--allow-long",
    "torque_limit": "--torque-limit", "velocity_limit": "--velocity-limit", "acceleration_limit": "--acceleration-limit",
}


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "fastest",
        help="the time-optimal self-motion (tip still) between two points of a curve, under joint limits",
        description=(
            "The fastest travel along the self-motion curve through --q (tip held still) to another configuration "
            "on it (--to), an arc length along the chosen direction (--to-arc, rad in joint space) or once round "
            "(--loop), from rest to rest unless --start-speed/--end-speed say otherwise, under joint torque limits "
            "(gravity included; N m), joint velocity limits (rad/s) and optional joint acceleration limits (rad/s^2): "
            "the arm's own limits unless given. Solved by toppra (TOPP-RA) with the torque "
            "tau = (H u) s_ddot + (H kappa + c(q, u)) s_dot^2 + g, the sustaining torque t = H kappa + c(q, u) as the "
            "velocity coefficient. Reports the minimum time (s), the limits active along the way, the time at the best "
            "constant speed with the same ramps, and the time of the pseudoinverse at the velocity limits alone. "
            "Arms with redundancy r = 1 only. "
            f"Example: {EXAMPLE}"
        ),
        formatter_class=HelpFormatter,
    )
    add_robot_arguments(parser)
    add_configuration_argument(parser, required=True)
    where = parser.add_argument_group("where to go (one of)")
    where.add_argument("--to", nargs="+", type=float, metavar="RAD", default=None,
                       help="end configuration, on the same self-motion curve (rad; deg with --degrees)")
    where.add_argument("--to-arc", type=float, metavar="RAD", default=None,
                       help="travel this arc length along the chosen direction, rad (joint space)")
    where.add_argument("--loop", action="store_true", help="once round the (closed) curve, back to --q")
    parser.add_argument("--direction", choices=("+", "-", "shorter"), default="+",
                        help="along (+) or against (-) the oriented null vector u at --q, or the shorter way to --to")
    parser.add_argument("--acceleration-limit", nargs="+", type=float, metavar="RAD_S2", default=None,
                        help="joint acceleration limits |qdd_i| <= RAD_S2, rad/s^2 (one value, or one per joint)")
    parser.add_argument("--start-speed", type=float, default=0.0, metavar="RAD_S",
                        help="path speed |qd| at the start, rad/s")
    parser.add_argument("--end-speed", type=float, default=0.0, metavar="RAD_S", help="path speed |qd| at the end, rad/s")
    parser.add_argument("--grid-points", type=int, default=None, metavar="N",
                        help="intervals of the path's grid (the profile has N + 1 samples); default 1000, or more for "
                             "a long travel (at most 0.02 rad per interval); at most 0.1 rad per interval")
    add_allow_long_argument(parser)
    parser.add_argument("--max-step", type=float, default=0.04, help="largest arc-length step of the tracing, rad")
    parser.add_argument("--json", action="store_true", help="print one JSON object (with the profile)")
    parser.add_argument("--csv", metavar="FILE", help="write the profile (t, arc, speed, q, qd, qdd, torque) as CSV")
    parser.add_argument("--plot", metavar="FILE",
                        help="draw speed against arc length with the maximum-velocity curve, and torques against time "
                             "with the limits (PNG, SVG or PDF by suffix)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..curves.tracing import trace
    from ..fastest import fastest_self_motion
    from ..fastest.names import worded_as
    from ..io import FIGURE_SUFFIXES, check_output_paths, save_figure, write_csv

    check_output_paths([("--csv", args.csv, (".csv",)), ("--plot", args.plot, FIGURE_SUFFIXES)])
    arm = load_robot(args)
    if sum([args.to is not None, args.to_arc is not None, args.loop]) != 1:
        raise InvalidInputError("give exactly one of --to (a configuration), --to-arc (an arc length) or --loop")
    if arm.n - arm.m != 1:
        raise RedundancyError(
            f"{arm.name} has redundancy r = {arm.n - arm.m}; selfmotion fastest needs r = 1 (a self-motion curve)")
    q = configuration(args, arm)
    end = configuration(args, arm, "to") if args.to is not None else None
    curve = trace(arm, q, max_step=args.max_step)
    with worded_as(OPTION_NAMES):
        motion = fastest_self_motion(
            arm, curve, q, end, args.direction, distance=args.to_arc, loop=args.loop,
            acceleration_limit=per_joint_limit(args.acceleration_limit, arm, "--acceleration-limit"),
            start_speed=args.start_speed, end_speed=args.end_speed, grid_points=args.grid_points,
            allow_long=args.allow_long,
        )
    if args.csv:
        header, table = motion.table()
        write_csv(args.csv, header, table.tolist())
    if args.plot:
        import matplotlib.pyplot as plt

        from ..plotting.fastest import plot_fastest

        figure = plot_fastest(motion)
        save_figure(figure, args.plot, dpi=150, bbox_inches="tight")
        plt.close(figure)
    summary = motion.summary()
    if args.json:
        print_json(summary)
        return 0
    _print_summary(summary)
    return 0


def _print_summary(summary: dict) -> None:
    def seconds(value: float | None) -> str:
        return "n/a (no velocity limits)" if value is None else f"{value:.6g} s"

    print(f"fastest self-motion of {summary['arm']}: {summary['distance']:.6g} rad along the curve "
          f"(direction {summary['direction']}), from {summary['start_speed']:g} to {summary['end_speed']:g} rad/s")
    print(f"  minimum time                     {summary['duration']:.6g} s (peak speed {summary['peak_speed']:.4g} rad/s)")
    constant = summary["constant_speed_duration"]
    print(f"  best constant speed              {summary['constant_speed']:.6g} rad/s: {summary['cruise_duration']:.6g} s "
          "without ramps, " + ("n/a" if constant is None else f"{constant:.6g} s") + " with the same ramps")
    line = f"  pseudoinverse at velocity limits {seconds(summary['pseudoinverse_duration'])}"
    if summary["pseudoinverse_torque_ratio"] is not None:
        line += f" (needs {summary['pseudoinverse_torque_ratio']:.3g} x the torque limit)"
    print(line)
    for key, label in (("max_torque_ratio", "largest |tau_i| / tau_max_i"), ("max_velocity_ratio", "largest |qd_i| / qd_max_i"),
                       ("max_acceleration_ratio", "largest |qdd_i| / qdd_max_i")):
        if summary[key] is not None:
            print(f"  {label:32s} {summary[key]:.9f}")
    print(f"  largest tip error                {summary['max_task_error']:.2g}")
    for item in summary["active_constraints"]:
        spans = ", ".join(f"{a:.3f}..{b:.3f}" for a, b in item["travelled"])
        print(f"  {item['limit']} limit of joint {item['joint']} active at arc {spans} rad")

"""``selfmotion nullspace``: where the elbow settles under a controller, how stiff and damped, which gains to choose."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from .common import HelpFormatter, add_configuration_argument, add_robot_arguments, configuration, load_robot, print_json

EXAMPLE = ("selfmotion nullspace --robot panda --q 0 -0.785 0 -2.356 0 1.571 0.785 --controller cartesian-impedance "
           "--nullspace-stiffness 10 --settle-time 1 --plot mode.png")


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "nullspace", help="the self-motion mode of a controller: equilibria, stiffness, damping, margins, gains",
        description=(
            "Along the self-motion curve through --q, the controller's null-space law is a 1-D system "
            "m sigma'' + d sigma' = -dV/dsigma (THEORY.md, 'The self-motion mode of a controller'): its "
            "equilibria (where the elbow settles), the stiffness k (u^T K_n u + the curvature term), damping "
            "ratio, 2 % settle time, joint-limit margins, and the sampled-control limits at --control-rate. "
            f"Example: {EXAMPLE}"),
        formatter_class=HelpFormatter)
    add_robot_arguments(parser)
    add_configuration_argument(parser)
    parser.add_argument("--controller", default="cartesian-impedance", metavar="PRESET",
                        help="a torque controller of `selfmotion simulate --scheme` (cartesian-impedance, ...)")
    parser.add_argument("--nullspace-stiffness", type=float, default=None, metavar="K",
                        help="the posture stiffness under the preset's own name: K_n, N m/rad (nullspace_stiffness; "
                             "franka-ros k_ns), robosuite-osc's nullspace_kp, isaaclab-osc's nullspace_stiffness "
                             "(1/s^2); default the preset's own (10 for cartesian-impedance / operational-space)")
    parser.add_argument("--nullspace-damping", type=float, default=None, metavar="D",
                        help="D_n, N m s/rad (isaaclab-osc: 1/s, given to it as nullspace_damping_ratio "
                             "D / (2 sqrt(K))); refused where the preset ties it (franka-ros, robosuite-osc)")
    parser.add_argument("--posture", nargs="+", type=float, default=None, metavar="Q",
                        help="posture q_n (n values, rad); default --q")
    parser.add_argument("--control-rate", type=float, default=None,
                        help="control loop rate, Hz (default the preset's own: Franka 1000, robosuite-osc 500, "
                             "isaaclab-osc 120; else 1000)")
    parser.add_argument("--no-joint-dynamics", action="store_true",
                        help="leave out the joint damping/armature the robot's URDF/MJCF declares")
    parser.add_argument("--disturbance", type=float, default=None, metavar="NM",
                        help="a constant unmodelled torque budget, N m, on the joint that moves the elbow most")
    parser.add_argument("--settle-time", type=float, default=None, metavar="S", help="recommend gains: 2 %% settle time, s")
    parser.add_argument("--damping-ratio", type=float, default=None, metavar="Z", help="recommend gains: zeta")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--plot", metavar="FILE", help="V(sigma) with equilibria, basins, limits, the arm at each")
    parser.add_argument("--html", metavar="FILE", help="interactive report: the curve and the arm at each equilibrium")
    parser.set_defaults(func=run)


def _gains(args: argparse.Namespace) -> dict[str, Any]:
    """The --nullspace-* values under the controller's own option names (nullspace.parameterization)."""
    from ..nullspace.parameterization import parameterization

    names = parameterization(args.controller)
    stiffness, damping = args.nullspace_stiffness, args.nullspace_damping
    if names.stiffness is None:
        if stiffness is not None or damping is not None:
            raise InvalidInputError(f"{args.controller} has no null-space term: drop --nullspace-stiffness/"
                                    "--nullspace-damping (its elbow is free)")
        return {}
    if damping is not None and names.damping_form == "tied":
        raise InvalidInputError(f"{args.controller} ties its null-space damping to its stiffness "
                                f"({names.tied_name}): drop --nullspace-damping")
    if stiffness is None:
        if damping is not None and names.damping_form == "ratio":
            raise InvalidInputError(f"{args.controller} takes its damping as a ratio of 2 sqrt(K): give "
                                    "--nullspace-stiffness with --nullspace-damping")
        if damping is not None:
            return {names.damping: damping}  # type: ignore[dict-item]
        return {}
    return names.options(stiffness, damping)


def _default_gains(controller: str) -> dict[str, Any]:
    """The general laws' K_n = 10 N m/rad default here (theirs is 0, a free elbow); a preset keeps its own."""
    from ..controllers import TORQUE_CONTROLLERS

    return {"nullspace_stiffness": 10.0} if controller in TORQUE_CONTROLLERS else {}


def _disturbance(mode: Any, size: float | None) -> np.ndarray | None:
    if size is None:
        return None
    if not np.isfinite(size):
        raise InvalidInputError(f"--disturbance must be a finite torque in N m, got {size!r}")
    start = mode.start_mode
    if start is None:
        raise InvalidInputError("--disturbance: the start lies in no stable equilibrium's basin")
    u = start.equilibrium.tangent
    torque = np.zeros(u.size)
    j = int(np.argmax(np.abs(u)))
    torque[j] = abs(size) * np.sign(u[j])
    return torque


def run(args: argparse.Namespace) -> int:
    from ..io import FIGURE_SUFFIXES, check_output_paths, save_figure
    from ..nullspace import nullspace_mode
    from ..nullspace.gains import gain_flags, nullspace_gains

    check_output_paths([("--plot", args.plot, FIGURE_SUFFIXES), ("--html", args.html, (".html", ".htm"))])
    arm = load_robot(args)
    q = configuration(args, arm)
    posture = None if args.posture is None else np.asarray(args.posture, dtype=float)
    from ..curves.tracing import trace

    curve = trace(arm, q, progress=True)
    options: dict[str, Any] = dict(posture=posture, control_rate=args.control_rate,
                                   joint_dynamics=not args.no_joint_dynamics)
    from ..nullspace.parameterization import parameterization

    stiffness_name = parameterization(args.controller).stiffness
    given = _gains(args)
    gains = {**_default_gains(args.controller), **given}
    mode = nullspace_mode(arm, curve, args.controller, **options, **gains)
    torque = None if mode.free is not None else _disturbance(mode, args.disturbance)
    advice = None
    if args.settle_time is not None or args.damping_ratio is not None:
        fixed = {} if args.settle_time is not None else {k: v for k, v in given.items() if k == stiffness_name}
        advice = nullspace_gains(arm, curve, args.controller, settle_time=args.settle_time,
                                 damping_ratio=args.damping_ratio, disturbance=torque, **options, **fixed)
    if stiffness_name not in given and advice is not None and advice.mode.free is None:
        mode = advice.mode
    flags = gain_flags(mode)
    summary = mode.to_dict()
    summary["flags"] = list(flags)
    if torque is not None:
        summary["disturbance"] = _plain(mode.disturbed(torque))
    if advice is not None:
        summary["recommended"] = {"gains": advice.gains, "damping_ratio": advice.damping_ratio,
                                  "settle_time": advice.settle_time, "omega": advice.omega,
                                  "stiffness": advice.stiffness, "unmet": list(advice.unmet),
                                  "flags": list(advice.flags), "tied": advice.tied}
    if args.plot:
        import matplotlib.pyplot as plt

        from ..plotting.nullspace import plot_nullspace_mode

        figure = plot_nullspace_mode(mode)
        save_figure(figure, args.plot, dpi=150, bbox_inches="tight")
        plt.close(figure)
    if args.html:
        from ..report import RobotMotion, write_html_report

        write_html_report(args.html, [curve], fig4_curve=curve, title=f"selfmotion nullspace: {arm.name}",
                          robots=[RobotMotion(curve=curve)])
    if args.json:
        print_json(summary)
        return 0
    _print(mode, summary)
    return 0


def _plain(value: Any) -> Any:
    return {name: (v.tolist() if isinstance(v, np.ndarray) else v)
            for name, v in ((n, getattr(value, n)) for n in value.__dataclass_fields__)}


def _print(mode: Any, summary: dict[str, Any]) -> None:
    curve = mode.curve
    print(f"{curve.arm_name}, {mode.controller} ({mode.method}): self-motion curve "
          f"{'closed' if curve.closed else 'open'}, {curve.length:.4g} rad")
    law = mode.law
    if law is not None and law.posture_kind != "none":
        units = ("1/s^2", "1/s") if law.posture_kind == "mass-weighted" else ("N m/rad", "N m s/rad")
        print(f"  posture law: {law.posture_kind}, stiffness {np.max(law.stiffness):.4g} {units[0]}, damping "
              f"{np.max(law.damping):.4g} {units[1]}, projector {law.projector}")
    print(f"  {'arc (rad)':>10} {'kind':>8} {'k (N m/rad)':>12} {'u^T K u':>9} {'curvature':>10} {'in limits':>9}")
    for e in mode.equilibria:
        spring = "" if e.stiffness_spring is None else f"{e.stiffness_spring:.4g}"
        bend = "" if e.stiffness_curvature is None else f"{e.stiffness_curvature:.4g}"
        print(f"  {e.arc_length:10.4f} {e.kind:>8} {e.stiffness:12.4g} {spring:>9} {bend:>10} {str(e.within_limits):>9}")
    start = mode.start_mode
    if mode.free is not None:
        free = mode.free
        print(f"  {free.reason}: m {free.mass:.4g} kg m^2, joints' own damping {free.arm_damping:.3g} N m s/rad,"
              f" a push coasts with time constant m/d {free.decay_time:.3g} s")
    elif start is None:
        print("  the start lies in no stable basin")
    else:
        e = start.equilibrium
        print(f"  the start settles at arc {e.arc_length:.4f} rad: m {start.mass:.4g} kg m^2, d {start.damping:.4g}"
              f" N m s/rad (joints' own {start.arm_damping:.3g}), omega {start.omega:.4g} rad/s, zeta"
              f" {start.damping_ratio:.3g}, settle {start.settle_time:.3g} s")
        print(f"  margins to the joint limits: {start.margin_minus.distance:.4g} rad (joint {start.margin_minus.joint}) /"
              f" {start.margin_plus.distance:.4g} rad (joint {start.margin_plus.joint}); absorbs"
              f" {start.margin_minus.capacity:.4g} / {start.margin_plus.capacity:.4g} N m")
        if start.task_warning:
            print(f"  warning: {start.task_warning}")
    s = mode.start_sampled
    print(f"  sampled at {s.control_rate:g} Hz: controller {'stable' if s.controller_stable else 'UNSTABLE'} "
          f"(stable above {s.controller_min_rate:.4g} Hz), null space {'stable' if s.nullspace_stable else 'UNSTABLE'}")
    if "disturbance" in summary:
        d = summary["disturbance"]
        where = "reaches the limit of joint " + str(d["limit_joint"]) if d["reaches_limit"] else f"moves {d['shift']:.4g} rad"
        print(f"  disturbance {max(np.abs(d['torque'])):.4g} N m: the elbow {where} (linear {d['linear_shift']:.4g} rad)")
    if "recommended" in summary:
        r = summary["recommended"]
        gains = ", ".join(f"{k} {v:.4g}" for k, v in {**r["gains"], **r["tied"]}.items()) or "none"
        print(f"  recommended: {gains} (zeta {r['damping_ratio']:.3g}, settle {r['settle_time']:.3g} s)")
        for text in r["unmet"]:
            print(f"    not met: {text}")
    for flag in summary["flags"]:
        print(f"  WARNING: {flag}")

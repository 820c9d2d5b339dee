"""``selfmotion simulate``: run a redundancy resolution scheme in closed loop (the paper's Figs. 6/7)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import InvalidInputError
from ..robots.base import Arm
from ..typing import Array
from ._animation import add_animation_arguments, check_animation, write_animation
from ._simulate_output import feedback_line, print_run
from .common import (HelpFormatter, add_allow_long_argument, add_configuration_argument, add_quiet_argument,
                     add_robot_arguments, configuration, load_robot, print_json, progress_enabled)

EXAMPLE = "selfmotion simulate --robot planar3 --q -1.047 2.094 -1.047 --speed 1 --direction + --scheme torque-min --duration 5 --json"
#: Output samples (over all compared schemes) allowed without --allow-long: each costs one scheme
#: evaluation and a row of every series (about 0.5 ms for planar3 on one core; 100000 take a minute).
SAMPLES_BUDGET = 100_000
#: Measured cost of one output sample of planar3, s (for the estimate in the refusal).
SECONDS_PER_SAMPLE = 5e-4
#: Control updates (over all compared schemes) of the MuJoCo engine allowed without --allow-long: each is a
#: controller step and the physics substeps (0.4-1.1 ms measured for planar3 and the Panda on one shared core).
CONTROL_UPDATES_BUDGET = 100_000
#: Typical cost of one MuJoCo control update, s (for the estimate in the refusal).
SECONDS_PER_CONTROL_UPDATE = 6e-4
#: Schemes overlaid by a bare ``--compare``.
DEFAULT_COMPARISON = ("pseudoinverse", "torque-min", "stabilized")

if TYPE_CHECKING:
    from ..simulation.run import SimulationResult


def register(subparsers: argparse._SubParsersAction) -> None:
    from ..controllers import CONTROLLERS as SCHEMES
    from ..simulation.run import DEFAULT_SPEED_CAP, DEFAULT_TORQUE_CAP, ENGINES

    parser = subparsers.add_parser(
        "simulate",
        help="simulate a redundancy resolution scheme in closed loop (joint speed and torque over time)",
        description=(
            "Start the arm at --q (rad) with a self-motion of joint-velocity norm --speed (rad/s) along the "
            "oriented null vector (--direction +) or against it (-), hold the tip still, and integrate the joint "
            "motion chosen by --scheme (DOP853, rtol = atol = 1e-10). Reports the joint-velocity norm |qd| "
            "(rad/s), the torque norm |tau| (N m) of tau = H qdd + c + g, the tip drift (m) and any joint "
            "torque-limit exceedances (reported, not clipped). A run that passes --speed-cap or --torque-cap "
            "stops with status 'diverged' (a result: exit status 0). "
            f"Example: {EXAMPLE}"
        ),
        formatter_class=HelpFormatter,
    )
    add_robot_arguments(parser)
    add_configuration_argument(parser, required=True)
    motion = parser.add_argument_group("initial motion")
    motion.add_argument("--speed", type=float, default=1.0, metavar="RAD_S",
                        help="initial self-motion speed |qd0|, rad/s (r = 1 arms)")
    motion.add_argument("--direction", choices=("+", "-"), default="+",
                        help="along (+) or against (-) the oriented null vector u")
    motion.add_argument("--null-direction", nargs="+", type=float, metavar="D", default=None,
                        help="any r: a joint-space direction whose null-space projection, scaled to --speed, "
                             "is the initial self-motion (instead of --direction)")
    motion.add_argument("--qd", nargs="+", type=float, metavar="RAD_S", default=None,
                        help="initial joint velocities as given, instead of --speed/--direction, rad/s (deg/s with "
                             "--degrees); a part outside the null space moves the tip, which then drifts")
    run_group = parser.add_argument_group("simulation")
    run_group.add_argument("--scheme", choices=SCHEMES, default="torque-min",
                           help="the paper's acceleration-level schemes (computed torque) or a torque controller "
                                "(cartesian-impedance, operational-space)")
    run_group.add_argument("--compare", nargs="*", choices=SCHEMES, default=None, metavar="SCHEME",
                           help=f"run several schemes from the same start and overlay them "
                                f"(bare --compare: {' '.join(DEFAULT_COMPARISON)}; choices: {', '.join(SCHEMES)})")
    run_group.add_argument("--duration", type=float, default=5.0, metavar="S", help="simulated time, s")
    run_group.add_argument("--samples", type=int, default=501, help="points of the regular output time grid")
    run_group.add_argument("--speed-cap", type=float, default=DEFAULT_SPEED_CAP, metavar="RAD_S",
                           help="stop as diverged when |qd| passes this, rad/s")
    run_group.add_argument("--torque-cap", type=float, default=DEFAULT_TORQUE_CAP, metavar="NM",
                           help="stop as diverged when |tau| passes this, N m")
    run_group.add_argument("--damping", type=float, default=1.0, metavar="PER_S",
                           help="null-space-damping gain K, 1/s")
    run_group.add_argument("--progress", action="store_true",
                           help="show a progress bar over simulated time (default: on a terminal, after 2 s)")
    add_quiet_argument(run_group)
    add_allow_long_argument(run_group)
    run_group.add_argument("--engine", choices=ENGINES, default="builtin",
                           help="builtin: the controller's qdd integrated as an ODE; mujoco: MuJoCo integrates the "
                                "arm under the controller's torque, held between control updates")
    run_group.add_argument("--control-rate", type=float, default=None, metavar="HZ",
                           help="control updates per second of the MuJoCo engine (default: the preset's own rate, "
                                "see `selfmotion controllers`; else 1000)")
    run_group.add_argument("--no-joint-damping", action="store_true",
                           help="MuJoCo engine: drop the URDF's joint damping (the controller's model has none)")
    run_group.add_argument("--feedback", nargs=2, type=float, metavar=("KP", "KD"), default=None,
                           help="paper schemes: task-space feedback gains Kp (1/s^2) and Kd (1/s); default none in "
                                "the builtin engine; mujoco engine: critically damped at min(10 rad/s, control rate/10),"
                                " 100 20 at 1 kHz (--feedback 0 0: none)")
    run_group.add_argument("--task-tolerance", nargs=2, type=float, metavar=("M", "RAD"), default=None,
                           help="largest position (m) and orientation (rad) error of a held tip; a run past either "
                                "is flagged (WARNING, JSON warnings/tip_held) and gets no speed-law prediction; "
                                "default 1e-3 1e-2")
    control = parser.add_argument_group("torque controllers (cartesian-impedance, operational-space)")
    control.add_argument("--stiffness", nargs="+", type=float, metavar="K", default=None,
                         help="task stiffness K: one value, (translation rotation) for pose tasks, or one per task row "
                              "(impedance: N/m and N m/rad, default Franka's 200 10; operational-space: 1/s^2, default 100)")
    control.add_argument("--task-damping", nargs="+", type=float, metavar="D", default=None,
                         help="task damping D, same shapes (default: impedance 2 sqrt(K), operational-space 20 1/s)")
    control.add_argument("--nullspace-stiffness", type=float, default=0.0, metavar="KN",
                         help="posture spring K_n toward --posture, N m/rad")
    control.add_argument("--nullspace-damping", type=float, default=None, metavar="DN",
                         help="null-space damping D_n, N m s/rad (default 2 sqrt(K_n))")
    control.add_argument("--posture", nargs="+", type=float, metavar="RAD", default=None,
                         help="posture q_n, rad (deg with --degrees); default the start --q")
    control.add_argument("--no-coriolis-compensation", action="store_true", help="do not add c(q, qd)")
    control.add_argument("--no-gravity-compensation", action="store_true", help="do not add g(q)")
    output = parser.add_argument_group("output")
    output.add_argument("--json", action="store_true", help="print one JSON object")
    output.add_argument("--csv", metavar="FILE",
                        help="write the series (t, q_i, qd_i, tau_i, speed, torque_norm, task_error; pose tasks also "
                             "position_error in m and orientation_error in rad) as CSV; "
                             "with --compare one file per scheme, FILE-<scheme>.csv")
    output.add_argument("--plot", metavar="FILE",
                        help="draw joint-velocity norm and torque norm against time (PNG, SVG or PDF by suffix)")
    output.add_argument("--html", metavar="FILE",
                        help="write an interactive, self-contained HTML page: the arm animated along the run (one "
                             "view per scheme with --compare), linked to the joint-space path and the time plots")
    add_animation_arguments(parser, "the simulated time")
    parser.set_defaults(func=run)


def _initial_velocity(args: argparse.Namespace, arm: Arm, q0: Array) -> Array:
    from ..simulation.run import initial_self_motion

    if args.qd is not None:
        qd = np.asarray(args.qd, dtype=float)
        if qd.size != arm.n:
            raise InvalidInputError(f"--qd has {qd.size} value(s) but {arm.name} has {arm.n} joints; give {arm.n} values")
        if not np.all(np.isfinite(qd)):
            raise InvalidInputError("--qd contains NaN or infinite values")
        return np.radians(qd) if args.degrees else qd
    if not np.isfinite(args.speed) or args.speed < 0:
        raise InvalidInputError(f"--speed must be a finite non-negative joint-velocity norm (rad/s), got {args.speed}")
    if args.null_direction is not None:
        if len(args.null_direction) != arm.n:
            raise InvalidInputError(f"--null-direction needs {arm.n} values (one per joint), got {len(args.null_direction)}")
        return initial_self_motion(arm, q0, args.speed, np.asarray(args.null_direction, dtype=float))
    if arm.n - arm.m != 1:
        raise InvalidInputError(
            f"{arm.name} has r={arm.n - arm.m} degrees of redundancy, so '+'/'-' do not name a self-motion; "
            "give --null-direction D1 .. Dn (projected onto the null space) or --qd"
        )
    return initial_self_motion(arm, q0, args.speed, args.direction)


def run(args: argparse.Namespace) -> int:
    from ..io import FIGURE_SUFFIXES, check_output_paths, save_figure
    from ..simulation.run import simulate

    check_output_paths([("--csv", args.csv, (".csv",)), ("--plot", args.plot, FIGURE_SUFFIXES)])
    arm = load_robot(args)
    check_animation(args)
    q0 = configuration(args, arm)
    qd0 = _initial_velocity(args, arm, q0)
    names = [args.scheme] if args.compare is None else list(dict.fromkeys(args.compare or DEFAULT_COMPARISON))
    _check_flags(args, names)
    _check_budget(args, names, arm.n)
    results: list[SimulationResult] = []
    for name in names:
        results.append(simulate(arm, q0, qd0, name, args.duration, nullspace_velocity_damping=args.damping, speed_cap=args.speed_cap,
                                torque_cap=args.torque_cap, samples=args.samples, progress=progress_enabled(args),
                                **_tolerance_option(args), **_engine_options(args, arm, name)))
        if results[-1].status == "interrupted":  # Ctrl-C: keep what was computed, run no further scheme
            break
    import sys

    for result in results:  # a drifting tip is said on stderr too, whatever the output format
        if result.task_warning is not None:
            print(f"selfmotion simulate: warning: {result.scheme}: {result.task_warning}", file=sys.stderr)
    if args.csv:
        for result in results:
            path = args.csv if args.compare is None else _suffixed(args.csv, result.scheme)
            result.table().to_csv(path)
    if args.plot:
        import matplotlib.pyplot as plt

        start = args.direction if args.qd is None and args.null_direction is None else "from the given initial velocity"
        figure = _figure(arm, q0, qd0, start, results)
        save_figure(figure, args.plot, dpi=150, bbox_inches="tight")
        plt.close(figure)
    if args.html:
        _write_html(args, arm, q0, qd0, results)
    if args.animation:
        for result in results:
            path = args.animation if args.compare is None else _suffixed(args.animation, result.scheme)
            write_animation(args, path, arm, result.q, times=result.t)
    runs = [result.summary() for result in results]
    if args.json:
        from ..simulation.speed_law import run_speed_law_prediction

        for summary, result in zip(runs, results):
            law = run_speed_law_prediction(result)
            summary["speed_law_final_speed"], summary["speed_law_reason"] = law.final_speed, law.reason
    start = {"robot": arm.name, "q0": q0, "qd0": qd0, "initial_speed": float(np.linalg.norm(qd0)),
             "duration": args.duration}
    if args.json:
        print_json({**start, **runs[0]} if args.compare is None else {**start, "runs": runs})
        return _interrupted(results, names)
    print(f"{arm.name}: start q = {np.round(q0, 6).tolist()} rad, |qd0| = {np.linalg.norm(qd0):.6g} rad/s, "
          f"tip to be held still, {args.duration:g} s, {args.engine} engine")
    print(f"  {feedback_line(args, names, results)}")
    if args.engine == "mujoco":
        from ..engines.mujoco_model import build_mujoco_arm

        print(f"  {build_mujoco_arm(arm, keep_damping=not args.no_joint_damping).description}")
    for summary in runs:
        print_run(summary)
    return _interrupted(results, names)


def _interrupted(results: list[SimulationResult], names: list[str]) -> int:
    """130 (and one line on stderr) if Ctrl-C stopped a run: its outputs hold the series computed until then."""
    if results[-1].status != "interrupted":
        return 0
    import sys

    skipped = names[len(results):]
    print(f"selfmotion simulate: interrupted: the outputs hold the series until t = {results[-1].final_time:.6g} s"
          + (f"; not run: {', '.join(skipped)}" if skipped else ""), file=sys.stderr)
    return 130


def _check_budget(args: argparse.Namespace, names: list[str], joints: int) -> None:
    """Refuse up front more output samples than :data:`SAMPLES_BUDGET` (MuJoCo: more control updates than
    :data:`CONTROL_UPDATES_BUDGET`, each scheme at its own rate) unless ``--allow-long``, and a MuJoCo record
    that cannot fit in memory."""
    from ..errors import WorkEstimateError

    schemes = len(names)
    rates = [_control_rate(args, name) for name in names] if args.engine == "mujoco" else []
    if rates and np.isfinite(args.duration) and args.duration > 0 and all(np.isfinite(r) and r > 0 for r in rates):
        from ..engines.mujoco import check_memory_of_run, control_updates

        updates = sum(control_updates(args.duration, rate) for rate in rates)
        check_memory_of_run(joints, args.duration, max(rates))
        if updates > CONTROL_UPDATES_BUDGET and not args.allow_long:
            shown = f"{rates[0]:g} Hz" if len(set(rates)) == 1 else "/".join(f"{r:g}" for r in rates) + " Hz"
            raise WorkEstimateError(
                f"--duration {args.duration:g} s at a control rate of {shown} x {schemes} scheme(s) = "
                f"{updates:.3g} MuJoCo control updates would take about "
                f"{updates * SECONDS_PER_CONTROL_UPDATE / 60:.2g} min or more; give a shorter --duration "
                f"or a lower --control-rate (at most {CONTROL_UPDATES_BUDGET} updates in all), or --allow-long to "
                "run it anyway")
    total = int(args.samples) * schemes
    if total > SAMPLES_BUDGET and not args.allow_long:
        raise WorkEstimateError(
            f"--samples {args.samples} x {schemes} scheme(s) = {total} output samples would take about "
            f"{total * SECONDS_PER_SAMPLE / 60:.2g} min or more (one scheme evaluation each); give fewer --samples "
            f"(at most {SAMPLES_BUDGET} in all), or --allow-long to run it anyway")


def _write_html(args: argparse.Namespace, arm: Arm, q0: Array, qd0: Array, results: list[SimulationResult]) -> None:
    """The simulation page: joint-space paths, the Figs. 6/7 panels and one robot view per run."""
    from ..report import RobotMotion, write_html_report

    panel = f"{arm.name} from q0 = {np.round(q0, 3).tolist()} rad, |qd0| = {np.linalg.norm(qd0):.3g} rad/s"
    robots = [RobotMotion(simulation=(panel, index), arm=arm, title=f"{arm.name}: {result.scheme}")
              for index, result in enumerate(results)]
    joints = tuple(range(3)) if arm.n >= 3 else None
    if joints is None:
        raise InvalidInputError(f"--html draws joint space in 3D and needs an arm of 3 or more joints ({arm.name} has {arm.n})")
    write_html_report(args.html, [], simulations={panel: results}, robots=robots, joints=joints,
                      title=f"selfmotion simulate: {arm.name}")


def _check_flags(args: argparse.Namespace, names: list[str]) -> None:
    """Controller flags that no chosen scheme takes are an error, not silently ignored."""
    from ..controllers import TORQUE_CONTROLLERS

    torque = [flag for flag, given in (
        ("--stiffness", args.stiffness is not None), ("--task-damping", args.task_damping is not None),
        ("--nullspace-stiffness", args.nullspace_stiffness != 0.0),
        ("--nullspace-damping", args.nullspace_damping is not None), ("--posture", args.posture is not None),
        ("--no-coriolis-compensation", args.no_coriolis_compensation),
        ("--no-gravity-compensation", args.no_gravity_compensation)) if given]
    if torque and not any(name in TORQUE_CONTROLLERS for name in names):
        raise InvalidInputError(f"{', '.join(torque)} set the torque controllers ({', '.join(TORQUE_CONTROLLERS)});"
                                f" --scheme {names[0]} does not take them")
    if args.feedback is not None and all(name in TORQUE_CONTROLLERS for name in names):
        raise InvalidInputError("--feedback sets the task feedback of the paper's schemes; the torque controllers"
                                " have --stiffness and --task-damping")
    if args.engine != "mujoco" and (args.control_rate is not None or args.no_joint_damping):
        raise InvalidInputError("--control-rate and --no-joint-damping apply to --engine mujoco only")


def _engine_options(args: argparse.Namespace, arm: Arm, scheme: str) -> dict[str, Any]:
    """Keywords of ``simulate`` for the engine and for ``scheme``'s controller, from the flags."""
    from ..controllers import TORQUE_CONTROLLERS

    options: dict[str, Any] = {"engine": args.engine, "control_rate": args.control_rate,
                               "keep_joint_damping": not args.no_joint_damping}
    if scheme not in TORQUE_CONTROLLERS:
        if args.feedback is not None:
            options["feedback_gains"] = tuple(args.feedback)
        return options
    if args.stiffness is not None:
        options["stiffness"] = args.stiffness[0] if len(args.stiffness) == 1 else np.asarray(args.stiffness)
    if args.task_damping is not None:
        options["task_damping"] = args.task_damping[0] if len(args.task_damping) == 1 else np.asarray(args.task_damping)
    options["nullspace_stiffness"] = args.nullspace_stiffness
    if args.nullspace_damping is not None:
        options["nullspace_damping"] = args.nullspace_damping
    if args.posture is not None:
        if len(args.posture) != arm.n:
            raise InvalidInputError(f"--posture needs {arm.n} values (one per joint), got {len(args.posture)}")
        posture = np.asarray(args.posture, dtype=float)
        options["posture"] = np.radians(posture) if args.degrees else posture
    options["compensate_coriolis"] = not args.no_coriolis_compensation
    options["compensate_gravity"] = not args.no_gravity_compensation
    return options


def _control_rate(args: argparse.Namespace, scheme: str) -> float:
    """``--control-rate``, or the preset's own rate (``control_rate`` of its class), else 1000 Hz."""
    from ..controllers import controller_class, default_control_rate

    if args.control_rate is not None:
        return float(args.control_rate)
    return default_control_rate(controller_class(scheme))


def _tolerance_option(args: argparse.Namespace) -> dict[str, Any]:
    if args.task_tolerance is None:
        return {}
    position, orientation = args.task_tolerance
    if not (position > 0 and orientation > 0):  # NaN fails too
        raise InvalidInputError(f"--task-tolerance takes two positive values (m, rad), got {position:g} {orientation:g}")
    return {"task_tolerance": (position, orientation)}


def _suffixed(path: str, scheme: str) -> str:
    p = Path(path)
    return str(p.with_name(f"{p.stem}-{scheme}{p.suffix}"))


def _figure(arm: Arm, q0: Array, qd0: Array, start: str, results: list[SimulationResult]) -> Any:
    """The paper's Figs. 6/7 panels (:func:`~selfmotion.plotting.simulation.plot_simulation_comparison`), one column: ``start``."""
    from ..plotting import plot_simulation_comparison

    title = f"{arm.name}: q0 = {np.round(q0, 3).tolist()} rad, |qd0| = {np.linalg.norm(qd0):.3g} rad/s, tip still"
    return plot_simulation_comparison({start: {result.scheme: result for result in results}}, title=title,
                                      figsize=(7.0, 6.0))

"""``selfmotion kinetics``: self-motion kinetics at one configuration."""

from __future__ import annotations

import argparse

import numpy as np

from ..io import to_jsonable
from ..kinematics.joint_coordinates import effort_unit, position_unit
from ..robots.base import Arm
from .common import (HelpFormatter, add_allow_long_argument, add_configuration_argument, add_quiet_argument,
                     add_robot_arguments, configuration, load_robot, print_json, progress_enabled)

#: Budget of the r > 1 direction search without --allow-long, s.
SEARCH_BUDGET_S = 60.0

EXAMPLE = "selfmotion kinetics --robot planar3 --q 0.3 -1.2 1.5 --torque-limit 300 200 100 --json"


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "kinetics",
        help="curvature, sustaining torque and stability of torque minimization at one configuration",
        description=(
            "Kinetics of a pure self-motion (tip held still, joints moving along the oriented null vector u) "
            "at one configuration, per unit speed squared: curvature kappa (1/rad), radius of curvature (rad), "
            "sustaining torque t = H kappa + c(q, u) and its parts (N m per (rad/s)^2), gravity torque (N m), "
            "the stability indicator u^T H t (eq. 24), the torque-minimizing homogeneous acceleration -k u, "
            "which direction torque minimization slows down, and the largest sustainable speed (rad/s) "
            "under the given limits. For arms with redundancy r > 1 (e.g. planar4) it reports the most "
            "unstable null-space direction of torque minimization and the torque along it. "
            f"Example: {EXAMPLE}"
        ),
        formatter_class=HelpFormatter,
    )
    add_robot_arguments(parser)
    add_configuration_argument(parser, required=False)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--list-robots", action="store_true", help="list the catalog's robots and exit")
    add_allow_long_argument(parser)
    add_quiet_argument(parser)
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..pointwise import kinetics
    from ..errors import InvalidInputError, RedundancyError

    if args.list_robots:
        from ..robots.catalog import available_robots

        for name, description in available_robots().items():
            print(f"{name:20s} {description}")
        return 0
    arm = load_robot(args)
    if args.q is None:
        raise InvalidInputError(f"give the configuration with --q (one value per joint, {arm.n} for {arm.name})")
    q = configuration(args, arm)
    if arm.n - arm.m < 1:
        raise RedundancyError(
            f"{arm.name} has n = {arm.n} joints for a task of dimension m = {arm.m} (redundancy r = {arm.n - arm.m}): "
            "it has no self-motion; use an arm with more joints than task dimensions")
    if arm.n - arm.m > 1:
        return _run_redundant(arm, q, args.json, None if args.allow_long else SEARCH_BUDGET_S, progress_enabled(args))
    data = {"robot": arm.name, **kinetics(arm, q).to_dict()}
    if args.json:
        print_json(data)
        return 0
    _print_table(data, position_unit(arm), effort_unit(arm))
    return 0


def _run_redundant(arm: Arm, q: np.ndarray, as_json: bool, budget: float | None, progress: bool | None) -> int:
    """r > 1: the most unstable null-space direction of torque minimization and the kinetics along it."""
    from ..pointwise.directions import directional_kinetics, most_unstable_direction

    worst = most_unstable_direction(arm, q, max_seconds=budget, progress=progress)
    along = directional_kinetics(arm, q, worst.direction, worst.null_basis)
    data = {
        "robot": arm.name,
        "q": q,
        "redundancy": arm.n - arm.m,
        "null_basis": worst.null_basis,
        # "growth_rate" (= -k) is the older key, kept; "speed_decay_rate" is k, as in the r = 1 output.
        "most_unstable": {"direction": worst.direction, "velocity": worst.velocity, "growth_rate": worst.rate,
                          "speed_decay_rate": worst.speed_decay_rate},
        "most_stable": {"direction": worst.stable_direction, "velocity": worst.stable_velocity,
                        "growth_rate": worst.stable_rate, "speed_decay_rate": worst.stable_speed_decay_rate},
        "sustaining_torque": along.sustaining_torque,
        "torque_inertial": along.torque_inertial,
        "torque_coriolis": along.torque_coriolis,
        "torque_gravity": along.torque_gravity,
    }
    if as_json:
        print_json(data)
        return 0
    print(f"{arm.name} at q = {np.round(q, 6).tolist()} {position_unit(arm)}: redundancy r = {data['redundancy']}")
    print(f"  most unstable self-motion (joint velocity per unit speed) {np.round(worst.velocity, 6).tolist()}")
    print(f"  its speed decay rate k under torque minimization {worst.speed_decay_rate:.6g} 1/rad "
          "(ds/dt = -k s^2: negative speeds up); the mirror direction decays as fast")
    print(f"  sustaining torque along it {np.round(along.sustaining_torque, 6).tolist()} N m per (rad/s)^2")
    return 0


def _print_table(data: dict, q_unit: str = "rad", torque_unit: str = "N m") -> None:
    def fmt(value: object) -> str:
        if isinstance(value, (float, np.floating)) and np.isinf(value):  # to_jsonable would make it None
            return "inf (unbounded)" if value > 0 else "-inf"
        value = to_jsonable(value)
        if isinstance(value, list):
            return "[" + ", ".join("null" if v is None else f"{v: .6g}" for v in value) + "]"
        if isinstance(value, float):
            return f"{value:.6g}"
        return "none" if value is None else str(value)

    print(f"self-motion kinetics of {data['robot']} at q = {fmt(data['q'])} {q_unit} (per unit speed squared)")
    rows = [
        ("null vector u", "null_vector", ""),
        ("curvature kappa", "curvature", "1/rad"),
        ("radius of curvature", "radius_of_curvature", "rad"),
        ("inertial torque H kappa", "torque_inertial", "N m s^2/rad^2"),
        ("Coriolis torque c(q,u)", "torque_coriolis", "N m s^2/rad^2"),
        ("sustaining torque t", "sustaining_torque", "N m s^2/rad^2"),
        ("gravity torque g", "torque_gravity", torque_unit),
        ("indicator u^T H t", "indicator", ""),
        ("speed decay rate k", "speed_decay_rate", "1/rad"),
        ("homogeneous accel. -k u", "homogeneous_acceleration", "1/rad"),
        ("slowed direction", "slowed_direction", ""),
    ]
    for label, key, unit in rows:
        print(f"  {label:26s} {fmt(data[key])} {unit}")
    speeds = data["max_speed"]
    print("  largest sustainable speed (rad/s):")
    for key in ("torque", "torque_without_gravity", "velocity", "overall"):
        value = speeds[key]
        print(f"    {key:24s} {'no limits given' if value is None else fmt(value)}")

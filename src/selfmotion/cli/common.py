"""Arguments and helpers shared by the sub-commands."""

from __future__ import annotations

import argparse
import sys
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from ..typing import Array
from ..io import dumps_json
from ..robots.base import Arm
from ..robots.catalog import LoadedArm


class HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Shows defaults, except the uninformative ``None`` and ``False``."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default in (None, False) or action.default is argparse.SUPPRESS:
            return action.help
        return super()._get_help_string(action)


def add_robot_arguments(parser: argparse.ArgumentParser) -> None:
    """``--robot``, ``--tip``, ``--task``, limits and gravity options."""
    group = parser.add_argument_group("robot")
    group.add_argument("--robot", default="planar3",
                       help="catalog name (planar3 = the paper's arm, planarN, panda, ...; see `selfmotion kinetics --list-robots`) "
                            "or a path to a URDF file, or to an MJCF .xml file (read by Pinocchio and by MuJoCo)")
    group.add_argument("--tip", default=None, help="URDF arms: name of the tip frame (default: last link of the chain)")
    group.add_argument("--task", choices=("pose", "position"), default=None,
                       help="URDF arms: hold the full 6D pose (default) or the 3D position of the tip")
    group.add_argument("--torque-limit", nargs="+", type=float, metavar="NM", default=None,
                       help="joint torque limits |tau_i| <= NM, N m (one value for all joints, or one per joint)")
    group.add_argument("--velocity-limit", nargs="+", type=float, metavar="RAD_S", default=None,
                       help="joint velocity limits |qd_i| <= RAD_S, rad/s (one value, or one per joint)")
    group.add_argument("--gravity", type=float, default=None, metavar="M_S2",
                       help="gravity, m/s^2: along -y for planar arms (default 0: a horizontal plane, as in the paper), "
                            "along -z for URDF arms (default: the model's, 9.81; 0 turns it off)")


def add_configuration_argument(parser: argparse.ArgumentParser, required: bool = True, flag: str = "--q") -> None:
    parser.add_argument(flag, nargs="+", type=float, metavar="RAD", required=required, default=None,
                        help="joint configuration, one value per joint, rad (deg with --degrees)")
    parser.add_argument("--degrees", action="store_true", help="joint values given in degrees")


def configuration(args: argparse.Namespace, arm: Arm, flag: str = "q") -> Array:
    """The joint configuration from ``--q``, checked against the arm's joint count."""
    values = getattr(args, flag)
    q = np.asarray(values, dtype=float)
    if q.size != arm.n:
        raise InvalidInputError(
            f"--{flag} has {q.size} value(s) but {arm.name} has {arm.n} joints; give {arm.n} joint values"
        )
    if not np.all(np.isfinite(q)):
        raise InvalidInputError(f"--{flag} contains NaN or infinite values")
    return np.radians(q) if getattr(args, "degrees", False) else q


def _limit(values: list[float] | None, arm: Arm, name: str) -> float | Array | None:
    if values is None:
        return None
    if len(values) not in (1, arm.n):
        raise InvalidInputError(f"{name} needs 1 value or {arm.n} (one per joint), got {len(values)}")
    return values[0] if len(values) == 1 else np.asarray(values)


def load_robot(args: argparse.Namespace) -> LoadedArm:
    """Load ``--robot`` and apply ``--tip``, ``--task``, limits and gravity."""
    from ..robots import catalog

    options: dict[str, Any] = {}
    if args.tip is not None:
        options["tip"] = args.tip
    if args.task is not None:
        options["task"] = args.task
    arm = catalog.load(args.robot, **options)
    if args.gravity is not None:
        arm = arm.with_gravity(args.gravity)
    torque = _limit(args.torque_limit, arm, "--torque-limit")
    velocity = _limit(args.velocity_limit, arm, "--velocity-limit")
    if torque is not None or velocity is not None:
        arm = arm.with_limits(effort=torque, velocity=velocity)
    return arm


def print_json(value: Any) -> None:
    sys.stdout.write(dumps_json(value) + "\n")

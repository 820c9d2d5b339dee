"""Arguments and helpers shared by the sub-commands."""

from __future__ import annotations

import argparse
import sys
from typing import Any, Mapping, Sequence

import numpy as np

from ..errors import InvalidInputError
from ..typing import Array
from ..validation import as_configuration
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
    q = np.radians(q) if getattr(args, "degrees", False) else q
    return as_configuration(q, arm.n, f"--{flag}")


def per_joint_limit(values: list[float] | None, arm: Arm, name: str) -> float | Array | None:
    """A limit option's values: ``None`` (not given), one value for every joint, or one per joint."""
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
    torque = per_joint_limit(args.torque_limit, arm, "--torque-limit")
    velocity = per_joint_limit(args.velocity_limit, arm, "--velocity-limit")
    if torque is not None or velocity is not None:
        arm = arm.with_limits(effort=torque, velocity=velocity)
    return arm


def print_json(value: Any) -> None:
    sys.stdout.write(dumps_json(value) + "\n")


#: Suffixes each output-file option accepts (the suffix chooses the format), checked before any computation.
OUTPUT_SUFFIXES: dict[str, tuple[str, ...]] = {
    "plot": (".png", ".svg", ".pdf"),
    "csv": (".csv",),
    "html": (".html", ".htm"),
}
#: Options that name an output folder.
OUTPUT_FOLDERS = ("out",)


def check_outputs(args: argparse.Namespace, suffixes: Mapping[str, Sequence[str]] | None = None,
                  folders: Sequence[str] = OUTPUT_FOLDERS) -> None:
    """Refuse, before anything is computed, every output a command could not write.

    ``suffixes`` maps an option's ``dest`` (``"plot"``) to the suffixes it accepts
    (default :data:`OUTPUT_SUFFIXES`); ``folders`` are options naming a folder.
    Options absent from ``args`` or not given are skipped; the checks are those of
    :func:`selfmotion.io.check_output_paths` (one implementation for every command).
    Called by :func:`selfmotion.cli.main` for every command, so that no computation
    runs (and no file is written) for an output that would fail at the end.

    Raises:
        OutputError: one line naming the option, the path and the fix.
    """
    from ..io import check_output_paths

    specs: list[tuple[str, Any, Sequence[str] | None]] = [
        ("--" + dest.replace("_", "-"), getattr(args, dest, None), allowed)
        for dest, allowed in (OUTPUT_SUFFIXES if suffixes is None else suffixes).items()]
    specs += [("--" + dest.replace("_", "-"), getattr(args, dest, None), None) for dest in folders]
    check_output_paths(specs)


def check_scheduler(address: str | None) -> None:
    """A Dask scheduler address must parse (``tcp://HOST:PORT``) before anything starts."""
    if address is None:
        return
    hint = "give one like tcp://127.0.0.1:8786"
    if not address.strip():
        raise InvalidInputError(f"--scheduler needs an address; {hint}")
    try:
        from distributed.comm import parse_address
        from distributed.comm.addressing import parse_host_port
        from distributed.comm.registry import backends
    except ImportError:  # the atlas says that dask[distributed] is missing
        return
    try:
        scheme, location = parse_address(address)
        if scheme not in backends:
            raise ValueError(f"unknown protocol {scheme!r} (known: {', '.join(backends)})")
        if scheme in ("tcp", "tls", "ws", "wss"):
            parse_host_port(location)
    except ValueError as exc:
        raise InvalidInputError(f"--scheduler {address!r} is not a scheduler address ({exc}); {hint}") from None


def check_arguments(args: argparse.Namespace) -> None:
    """The checks every command gets before it computes: outputs (:func:`check_outputs`) and ``--scheduler``."""
    check_outputs(args)
    check_scheduler(getattr(args, "scheduler", None))


def add_quiet_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def add_allow_long_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--allow-long", action="store_true",
                        help="start a computation even when it is estimated to take more than a minute "
                             "or to need much memory")


def progress_enabled(args: argparse.Namespace) -> bool | None:
    """``False`` with ``--quiet``, ``True`` with ``--progress``, else ``None``: a bar only when stderr is a terminal."""
    if getattr(args, "quiet", False):
        return False
    if getattr(args, "progress", False):
        return True
    return None if sys.stderr.isatty() else False

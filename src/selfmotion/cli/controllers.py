"""``selfmotion controllers``: every controller with its source, defaults, projector and compensations."""

from __future__ import annotations

import argparse
from typing import Any

from .common import HelpFormatter, print_json

EXAMPLE = "selfmotion controllers franka-ros --json"


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "controllers",
        help="list the controllers: each preset's source file, defaults, projector and compensations",
        description=(
            "The controllers `selfmotion simulate --scheme` and `trace --scheme` run: the published presets "
            "(franka-ros, franka-ros2, libfranka, robosuite-osc, isaaclab-osc), each exactly as the file it "
            "names (repository, path, commit), the general laws (cartesian-impedance, operational-space) and "
            "the paper's schemes. For each: who compensates gravity (robot: the torque sent omits g, the robot "
            "adds it; controller: the torque sent includes g; simulator: the source's simulation disables "
            f"gravity), its control rate (the MuJoCo engine's default), its options and defaults. Example: {EXAMPLE}"
        ),
        formatter_class=HelpFormatter,
    )
    parser.add_argument("names", nargs="*", metavar="NAME", help="only these controllers (default: all)")
    parser.add_argument("--json", action="store_true", help="print one JSON list")
    parser.set_defaults(func=run)


def _text(entry: dict[str, Any]) -> list[str]:
    lines = [f"{entry['name']} ({entry['kind']}, {entry['control_rate']:g} Hz, gravity by the {entry['gravity_by']})"]
    if "source" in entry:
        lines.append(f"  {'source':17s} {entry['source']}")
        for path in entry["delegates_to"]:
            lines.append(f"  {'':17s} + {path}")
    else:
        lines.append(f"  {'reference':17s} {entry['reference']}")
    for key in ("orientation_error", "projector", "posture_law", "compensates"):
        lines.append(f"  {key.replace('_', ' '):17s} {entry[key]}")
    options = ", ".join(f"{name}={value!r}" for name, value in entry["options"].items())
    lines.append(f"  {'options':17s} {options}")
    if entry["mujoco_engine_adds"]:
        added = ", ".join(f"{name}={value!r}" for name, value in entry["mujoco_engine_adds"].items())
        lines.append(f"  mujoco engine runs it with {added} (as its robot does)")
    return lines


def run(args: argparse.Namespace) -> int:
    from ..controllers import CONTROLLERS
    from ..controllers.listing import describe
    from ..errors import InvalidInputError

    unknown = [name for name in args.names if name not in CONTROLLERS]
    if unknown:
        raise InvalidInputError(f"unknown controller {', '.join(unknown)}; choose from: {', '.join(CONTROLLERS)}")
    entries = [describe(name) for name in (args.names or CONTROLLERS)]
    if args.json:
        print_json(entries)
        return 0
    print("\n".join(line for entry in entries for line in _text(entry)))
    return 0

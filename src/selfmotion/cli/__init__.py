"""The ``selfmotion`` command line.

Each sub-command lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser with ``func=run``. Errors a
user can cause print one line on stderr and exit with status 2.
"""

from __future__ import annotations

import argparse
import importlib
import os
import pkgutil
import sys
from typing import Sequence

from ..errors import SelfMotionError

#: Order of sub-commands in ``--help``; modules not named here come after.
ORDER = ("paper", "kinetics", "trace", "fastest", "simulate", "atlas")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="selfmotion",
        description=(
            "Kinetic analysis of redundant robot arms (Maciejewski 1991): the torque needed to "
            "sustain a self-motion, its curvature and Coriolis parts, and where local torque "
            "minimization is stable."
        ),
    )
    from .. import __version__

    parser.add_argument("--version", action="version", version=f"selfmotion {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    names = [info.name for info in pkgutil.iter_modules(__path__) if not info.name.startswith("_") and info.name != "common"]
    names.sort(key=lambda name: (ORDER.index(name) if name in ORDER else len(ORDER), name))
    for name in names:
        module = importlib.import_module(f"{__name__}.{name}")
        if hasattr(module, "register"):
            module.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status.

    The commands only write figures to files, never open a window: unless
    ``MPLBACKEND`` says otherwise, Matplotlib's Agg backend is selected (through
    the environment, so a command that draws nothing does not import Matplotlib).
    """
    os.environ.setdefault("MPLBACKEND", "Agg")
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except SelfMotionError as exc:
        print(f"selfmotion {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"selfmotion {args.command}: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug, not a user error: one line unless debugging
        if os.environ.get("SELFMOTION_DEBUG"):
            raise
        print(f"selfmotion {args.command}: internal error: {type(exc).__name__}: {exc} "
              "(set SELFMOTION_DEBUG=1 for the traceback, and please report it)", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""The ``selfmotion`` command line.

Each sub-command lives in its own module of this package and exposes
``register(subparsers)``, which adds its parser with ``func=run``.

Errors and exit codes (docs/guarantees.md, "Errors and exit codes"):

* 0: success (a diverged or interrupted simulation is a result, reported as such);
* 2: a mistake the user can fix (a bad option value, an unknown robot, an
  unwritable output, a computation too large to start): one line on stderr,
  ``selfmotion COMMAND: error: ...``, no traceback, nothing written;
* 1: a bug (``internal error``), one line unless ``SELFMOTION_DEBUG=1``;
* 130: interrupted (Ctrl-C);
* 143: terminated (SIGTERM): handled as Ctrl-C is (partial outputs kept where the command
  promises them, worker processes shut down), then ``selfmotion COMMAND: terminated``.

Warnings (NumPy's, :class:`~selfmotion.robots.urdf_model.UrdfWarning`, ...)
are printed as one line each, ``selfmotion COMMAND: warning: ...``, never as
Python's two-line warning with a source line.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import pkgutil
import re
import signal
import sys
import threading
import warnings
from typing import Any, NoReturn, Sequence, TextIO

from ..errors import SelfMotionError

#: Order of sub-commands in ``--help``; modules not named here come after.
ORDER = ("paper", "kinetics", "trace", "fastest", "simulate", "controllers", "atlas", "nullspace", "bench")


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread: every ``except KeyboardInterrupt`` cleans up after it as after Ctrl-C."""


#: Set when SIGTERM arrived during this command: a command that handles the interrupt itself (simulate and
#: paper keep their partial outputs and return 130) still ends with 143.
_SIGTERM_RECEIVED = threading.Event()


def _terminate(signum: int, frame: Any) -> None:
    _SIGTERM_RECEIVED.set()
    raise Terminated()


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line: ``PROG: error: MESSAGE (see PROG --help)``.

    argparse's own messages already name the valid choices of a ``choices=``
    option (``invalid choice: 'foo' (choose from ...)``); the usage block that
    argparse prints before them is left out.

    Every negative number is a value, not an option, as the tool prints them:
    ``-1e-3``, ``-2.5E+02``, ``-.5``, ``-inf`` too (argparse takes only ``-1`` and ``-0.5``
    for numbers, and ``--q -1e-3 0.5`` failed with "expected at least one argument").
    """

    #: A negative number in any notation ``float()`` reads (no option of the tool looks like one).
    NEGATIVE_NUMBER = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = self.NEGATIVE_NUMBER

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="selfmotion",
        description=(
            "Kinetic analysis of redundant robot arms (Maciejewski 1991): the torque needed to "
            "sustain a self-motion, its curvature and Coriolis parts, and where local torque "
            "minimization is stable."
        ),
    )
    from .._version import __version__

    parser.add_argument("--version", action="version", version=f"selfmotion {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=OneLineParser)
    names = [info.name for info in pkgutil.iter_modules(__path__) if not info.name.startswith("_") and info.name != "common"]
    names.sort(key=lambda name: (ORDER.index(name) if name in ORDER else len(ORDER), name))
    for name in names:
        module = importlib.import_module(f"{__name__}.{name}")
        if hasattr(module, "register"):
            module.register(subparsers)
    return parser


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


class _WarningPrinter:
    """``warnings.showwarning`` replacement: ``selfmotion COMMAND: warning: MESSAGE``, each message once."""

    def __init__(self, command: str) -> None:
        self.command = command
        self.seen: set[str] = set()

    def __call__(self, message: Warning | str, category: type[Warning], filename: str, lineno: int,
                 file: TextIO | None = None, line: str | None = None) -> None:
        text = _one_line(str(message))
        if category.__name__ == "RuntimeWarning":  # NumPy's floating-point warnings say little alone
            text = f"numerical problem: {text}"
        if text in self.seen:
            return
        self.seen.add(text)
        try:
            print(f"selfmotion {self.command}: warning: {text}", file=sys.stderr)
        except OSError:
            pass


def _silence_stdout() -> None:
    """After stdout failed, point it at /dev/null so that the interpreter's final flush fails no more."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


def _flush_stdout() -> OSError | None:
    try:
        sys.stdout.flush()
    except OSError as exc:
        return exc
    return None


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point; returns the exit status (0 done, 2 user error, 1 internal error, 130 interrupted).

    The commands only write figures to files, never open a window: unless
    ``MPLBACKEND`` says otherwise, Matplotlib's Agg backend is selected (through
    the environment, so a command that draws nothing does not import Matplotlib).
    """
    os.environ.setdefault("MPLBACKEND", "Agg")
    try:
        parser = build_parser()
        args = parser.parse_args(argv)
    except KeyboardInterrupt:  # Ctrl-C while starting up
        print("selfmotion: interrupted", file=sys.stderr)
        return 130
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    with warnings.catch_warnings(), _terminate_as_interrupt():
        warnings.showwarning = _WarningPrinter(args.command)
        return _run(args)


class _terminate_as_interrupt:
    """SIGTERM raises :class:`Terminated` while a command runs (main thread only); the old handler comes back after.

    Without it SIGTERM ended the process on the spot: an atlas's pool left its semaphores to
    ``multiprocessing``'s resource tracker (a two-line ``UserWarning`` after the progress bar) and no
    partial output was written."""

    def __enter__(self) -> None:
        self.previous: Any = None
        _SIGTERM_RECEIVED.clear()
        if threading.current_thread() is threading.main_thread():
            self.previous = signal.signal(signal.SIGTERM, _terminate)

    def __exit__(self, *exc: Any) -> None:
        if self.previous is not None:
            signal.signal(signal.SIGTERM, self.previous)


def _close_progress_bars() -> None:
    """End every progress bar still on stderr (an exception left it open), so that the next line starts a line.

    A bar redraws its line with ``\\r`` and no newline: an error printed after it continued the bar's line."""
    tqdm_module = sys.modules.get("tqdm")
    if tqdm_module is None:  # no bar was ever made
        return
    for bar in list(getattr(tqdm_module.tqdm, "_instances", ())):
        try:
            bar.close()
        except Exception:  # a bar on a closed stream: nothing to end
            pass


def _run(args: Any) -> int:
    from .common import check_arguments

    command = args.command
    try:
        try:
            check_arguments(args)
            status = int(args.func(args) or 0)
            if status == 130 and _SIGTERM_RECEIVED.is_set():
                status = 143
        except BaseException:
            _close_progress_bars()  # before the message below, which must start a line of its own
            raise
        failure = _flush_stdout()
        if failure is not None:
            raise failure
        return status
    except SelfMotionError as exc:
        print(f"selfmotion {command}: error: {_one_line(str(exc))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as exc:
        terminated = isinstance(exc, Terminated)
        print(f"selfmotion {command}: {'terminated' if terminated else 'interrupted'}", file=sys.stderr)
        return 143 if terminated else 130
    except MemoryError as exc:
        print(f"selfmotion {command}: error: out of memory ({_one_line(str(exc)) or 'MemoryError'}); "
              "choose a smaller problem", file=sys.stderr)
        return 2
    except OSError as exc:  # the environment, not a bug: a full disk, a closed pipe, a missing device
        stdout_failed = _flush_stdout() is not None or exc.errno in (errno.EPIPE, errno.ENOSPC)
        if stdout_failed:
            _silence_stdout()
        if isinstance(exc, BrokenPipeError):  # `selfmotion ... | head`: the reader has all it wanted
            return 0
        if stdout_failed and not exc.filename:
            text = f"cannot write standard output: {exc.strerror or exc}"
        elif exc.filename:
            text = f"{exc.strerror or exc}: {exc.filename}"
        else:
            text = f"{type(exc).__name__}: {_one_line(str(exc))}"
        print(f"selfmotion {command}: error: {text}", file=sys.stderr)
        return 2
    except Exception as exc:  # a bug, not a user error: one line unless debugging
        if os.environ.get("SELFMOTION_DEBUG"):
            raise
        print(f"selfmotion {command}: internal error: {type(exc).__name__}: {_one_line(str(exc))} "
              "(set SELFMOTION_DEBUG=1 for the traceback, and please report it)", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())

"""Exceptions raised by selfmotion.

Every error a user can cause is a subclass of :class:`SelfMotionError`, so a
caller (and the CLI) can catch one class and print one line. The message says
what is wrong and how to fix it.
"""

from __future__ import annotations


class SelfMotionError(Exception):
    """Base class of every error selfmotion raises on purpose."""


class InvalidInputError(SelfMotionError, ValueError):
    """An argument has the wrong shape, a non-finite value, or an impossible value."""


class UnknownRobotError(SelfMotionError, KeyError):
    """A robot name is neither in the catalog nor a path to a URDF file."""

    def __str__(self) -> str:  # KeyError quotes its message; we want it plain
        return str(self.args[0]) if self.args else ""


class MissingDependencyError(SelfMotionError, ImportError):
    """An optional package is needed for this feature and is not installed."""


class UrdfError(SelfMotionError):
    """A URDF file cannot be read, is malformed, or describes an unusable arm."""


class UnknownFrameError(SelfMotionError, KeyError):
    """A frame (tip link) name is not in the model."""

    def __str__(self) -> str:
        return str(self.args[0]) if self.args else ""


class SingularConfigurationError(SelfMotionError):
    """The task Jacobian has lost rank where a full-rank Jacobian is required."""

    def __init__(self, message: str, rank: int | None = None) -> None:
        super().__init__(message)
        self.rank = rank


class UnreachableTargetError(SelfMotionError):
    """No configuration of the arm reaches the requested task target."""


class RedundancyError(SelfMotionError):
    """The analysis needs a different degree of redundancy than the arm/task has."""


class WorkEstimateError(SelfMotionError):
    """A computation is estimated to take far longer (or more memory) than allowed; the message names the option that allows it."""

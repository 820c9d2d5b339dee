"""Exceptions raised by selfmotion.

Every error a user can cause is a subclass of :class:`SelfMotionError`, so a
caller (and the CLI) can catch one class and print one line. The message says
what is wrong and how to fix it.
"""

from __future__ import annotations

from typing import Iterable, Protocol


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


class OutputError(SelfMotionError):
    """An output file or folder cannot be written."""


class SeveralCurvesError(InvalidInputError):
    """``selfmotion.trace(arm, target=...)`` was asked for one curve of a target that has several (use ``trace_all``)."""


class StepBudgetError(InvalidInputError):
    """Tracing a curve needs more steps than ``TraceOptions.max_steps`` allows (raise it, or the step)."""


class TracingCheckError(SelfMotionError):
    """The tracer's self-check failed: the curve's length changes with the step (see ``TracingCheck``)."""


class UrdfWarning(UserWarning):
    """The URDF loads, but something in it will make results doubtful (missing limits, bad inertias)."""


class JointLimitWarning(UserWarning):
    """A configuration given to an analysis is outside the arm's joint position limits.

    The analysis runs (the model is defined there); make it an error with
    ``warnings.simplefilter("error", JointLimitWarning)`` to refuse such configurations.
    """


# -- the two messages every analysis shares -------------------------------------------------------


class TaskDimensions(Protocol):
    """An arm's name, joint count ``n`` and task dimension ``m``: what :func:`require_redundancy`
    reads of an arm, and the first members of the :class:`~selfmotion.robots.base.Arm` protocol."""

    # Read-only properties: a model may store them as fields or compute them.
    @property
    def name(self) -> str: ...

    @property
    def n(self) -> int: ...

    @property
    def m(self) -> int: ...


def redundancy_error(
    subject: str, n: int, m: int, expected: int, purpose: str, *, at_least: bool = False, hint: str = ""
) -> RedundancyError:
    """The one-line :class:`RedundancyError` for a task whose redundancy ``r = n - m`` is not ``expected``.

    ``subject`` names the arm (or "this task"), ``purpose`` what needs the redundancy
    ("kinetics()", "tracing", ...), ``hint`` what to do instead.
    """
    relation = ">=" if at_least else "="
    message = (
        f"{subject} has n={n} joints and a task of dimension m={m} (redundancy r = n - m = {n - m}); "
        f"{purpose} needs r {relation} {expected}"
    )
    return RedundancyError(message + (f": {hint}" if hint else ""))


def require_redundancy(
    arm: TaskDimensions, expected: int, purpose: str, *, at_least: bool = False, hint: str = ""
) -> int:
    """Check that ``arm`` leaves ``expected`` (or, with ``at_least``, at least that many) redundant joints.

    Returns ``r = arm.n - arm.m``; raises the :func:`redundancy_error` otherwise.
    """
    r = arm.n - arm.m
    if r == expected or (at_least and r > expected):
        return r
    raise redundancy_error(arm.name, arm.n, arm.m, expected, purpose, at_least=at_least, hint=hint)


def singular_configuration_error(
    arm_name: str | None,
    q: Iterable[float] | None,
    measure: float,
    tolerance: float,
    *,
    what: str = "there is no unique self-motion direction",
    rank: int | None = None,
    task_dimension: int | None = None,
    batch_index: int | tuple[int, ...] | None = None,
    remedy: str = "move the arm away from the singular configuration",
) -> SingularConfigurationError:
    """The one-line :class:`SingularConfigurationError` for a configuration refused as singular.

    ``measure`` is the singularity measure ``s_min / s_max`` of the task Jacobian
    (:func:`selfmotion.kinematics.linalg.singularity_measure`), refused because it is at or
    below ``tolerance``; ``what`` says what that prevents. ``rank`` (of ``task_dimension``
    rows) is the numerical rank at the same relative tolerance, so it is always
    reported below ``task_dimension``: the measure, not a second rank test, decides.
    """
    if rank is not None and task_dimension is not None:
        rank = min(int(rank), task_dimension - 1)
    place = "" if arm_name is None else f" of {arm_name}"
    if batch_index is not None:
        place += f" at batch index {batch_index}"
    if q is not None:
        place += f" at q = {[round(float(x), 6) for x in q]}"
    rank_text = f", rank {rank} < {task_dimension}" if rank is not None and task_dimension is not None else ""
    return SingularConfigurationError(
        f"the task Jacobian{place} is singular (singularity measure {measure:.3g} <= {tolerance:.3g}{rank_text}): "
        f"{what}; {remedy}",
        rank=rank,
    )


class WorkEstimateError(SelfMotionError):
    """A computation is estimated to take far longer (or more memory) than allowed; the message names the option that allows it."""


class FolderInUseError(OutputError):
    """Another run is writing into this atlas folder."""


class WorkerLostError(SelfMotionError):
    """A worker process died while the atlas ran (killed, or out of memory); saved chunks let a rerun resume.

    ``selfmotion atlas`` exits with status ``exit_status`` (3) on it.
    """

    exit_status = 3


class InfeasibleMotionError(SelfMotionError):
    """No motion along the path meets the limits (the message says where along the curve)."""


class SolverRangeError(SelfMotionError):
    """The limits span more orders of magnitude along the path than toppra's internal speed bound can hold."""

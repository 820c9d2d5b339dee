"""What a run of :func:`~selfmotion.simulation.run.simulate` steps: its controller, built from a scheme name or given.

``simulate(arm, q0, qd0, "torque-min")`` builds the controller here (:func:`build_controller`: the tip held
at ``x(q0)``, a torque controller's posture ``q0``); ``simulate(arm, q0, qd0, controller(arm, "torque-min"))``
steps the given object instead (:func:`given_controller`), which then carries every option of its law.
Both give the same run: a controller built without a target holds the tip where its first step finds it,
``x(q0)``, and a posture left unset is ``q0`` the same way.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike

from ..controllers import CONTROLLERS, PAPER_SCHEMES, Controller, controller
from ..errors import InvalidInputError
from ..robots.base import Arm
from ..typing import Array
from ..validation import as_vector

__all__ = ["TaskTrajectory", "build_controller", "given_controller", "feedback_gain_pair", "commanded_task"]

TaskTrajectory = Callable[[float], tuple[Any, ArrayLike, ArrayLike]]


def feedback_gain_pair(gains: Sequence[ArrayLike] | None, m: int) -> tuple[Array, Array] | None:
    """``(Kp, Kd)`` as two (m,) arrays (1/s^2, 1/s), non-negative and finite; ``None`` stays ``None``."""
    if gains is None:
        return None
    if len(gains) != 2:
        raise InvalidInputError("feedback_gains must be a pair (Kp in 1/s^2, Kd in 1/s), scalars or one per task row")
    result = []
    for value, name in zip(gains, ("Kp", "Kd")):
        array = np.asarray(value, dtype=float)
        array = np.full(m, float(array)) if array.ndim == 0 else array
        if array.shape != (m,) or not np.all(np.isfinite(array)) or np.any(array < 0):
            raise InvalidInputError(f"feedback gain {name} must be a non-negative scalar or {m} values")
        result.append(array)
    return result[0], result[1]


def build_controller(arm: Arm, q0: Array, scheme: str, task: TaskTrajectory | None,
                     feedback_gains: Sequence[ArrayLike] | None, damping: float,
                     options: dict[str, Any]) -> Controller:
    """The step object of ``scheme`` for a run from ``q0`` (tip held at ``x(q0)``, posture ``q0``, unless given)."""
    if scheme not in CONTROLLERS:
        raise InvalidInputError(f"unknown scheme {scheme!r}; choose one of: {', '.join(CONTROLLERS)}")
    reference: dict[str, Any] = {"task": task} if task is not None else {"target": arm.task(q0)}
    if scheme in PAPER_SCHEMES:
        feedback_gain_pair(feedback_gains, arm.m)  # same messages as before
        return controller(arm, scheme, feedback_gains=feedback_gains, damping=damping, **reference, **options)
    if feedback_gains is not None:
        raise InvalidInputError(f"{scheme} has its own task gains (stiffness, task_damping), not feedback_gains")
    options = {"posture": q0, **options}
    return controller(arm, scheme, **reference, **options)


def given_controller(arm: Arm, ctl: Any, task: TaskTrajectory | None, feedback_gains: Any,
                     options: dict[str, Any]) -> Controller:
    """``ctl`` checked as the controller of a run of ``arm``, and reset (a reused object starts afresh).

    A controller object carries its own task, gains and options: giving them to ``simulate`` as well is
    an error (which would win?), not silently ignored.
    """
    if not (callable(getattr(ctl, "step", None)) and callable(getattr(ctl, "reset", None))
            and isinstance(getattr(ctl, "name", None), str)):
        raise InvalidInputError(f"scheme must be a name of selfmotion.controllers.CONTROLLERS or a controller object "
                                f"(selfmotion.controller(arm, name, ...)), got {type(ctl).__name__}")
    if getattr(ctl, "arm", None) is not arm:
        raise InvalidInputError(f"the controller {ctl.name!r} was built for another arm model; build it for this one: "
                                "selfmotion.controller(arm, ...)")
    given = [name for name, value in (("task", task), ("feedback_gains", feedback_gains)) if value is not None]
    given += sorted(options)
    if given:
        raise InvalidInputError(f"{', '.join(given)} given with a controller object: give them to "
                                f"selfmotion.controller(arm, {ctl.name!r}, ...) instead")
    ctl.reset()
    return ctl


def commanded_task(arm: Arm, q0: Array, task: TaskTrajectory | None,
                   ctl: Any = None) -> Callable[[float], tuple[Any, Array, Array]]:
    """``t -> (x, xd, xdd)``: the user's trajectory (checked), a given controller's own reference, or the tip
    held at ``x(q0)``."""
    m = arm.m
    reference = getattr(ctl, "reference", None)
    if task is None and reference is not None:  # a given controller: what it commands is what it is measured on
        return lambda t: reference(q0, t)
    if task is None:
        hold, still = arm.task(q0), np.zeros(m)
        return lambda t: (hold, still, still)

    def commanded(t: float) -> tuple[Any, Array, Array]:
        x, xd, xdd = task(t)
        return x, as_vector(xd, m, "task velocity xd"), as_vector(xdd, m, "task acceleration xdd")

    return commanded

"""The speed law's prediction for a simulated run, from the run alone (:func:`run_speed_law_prediction`).

A :class:`~selfmotion.simulation.result.SimulationResult` made by :func:`~selfmotion.simulation.run.simulate`
records its arm, start ``(q0, qd0)``, scheme, controller options, task feedback, caps and (MuJoCo) control
rate: that is everything :func:`~selfmotion.speedlaws.controller_law.final_speed_prediction` needs, so the
prediction of ``selfmotion simulate --json`` (``speed_law_final_speed``) is this function of the result.
"""

from __future__ import annotations

from typing import Any

from ..speedlaws.controller_law import FinalSpeedPrediction, final_speed_prediction
from ..errors import InvalidInputError
from ..robots.base import Arm
from .result import SimulationResult

__all__ = ["run_speed_law_prediction"]


def run_speed_law_prediction(result: SimulationResult, arm: Arm | None = None) -> FinalSpeedPrediction:
    """The law's ``|s|`` (rad/s) at ``result.final_time`` for the run ``result``, or why it has none.

    The controller is rebuilt along the self-motion curve through ``q0`` with the options the run had (its
    ``controller_options``, its ``feedback_gains`` and, for ``null-space-damping``, its
    ``nullspace_velocity_damping``); a MuJoCo run adds the hold of its sampled torque (control period
    ``1 / control_rate``, :func:`~selfmotion.speedlaws.controller_law.speed_law_coefficients`). ``arm`` defaults to
    the recorded one. A run that stepped a controller object given to ``simulate`` has no recorded options:
    its prediction is ``None`` with the reason.

    Raises:
        InvalidInputError: a result that does not record its run (built by hand, not by ``simulate``).
    """
    arm = result.arm if arm is None else arm
    if arm is None or result.q0 is None or result.qd0 is None or result.speed_cap is None:
        raise InvalidInputError("this SimulationResult does not record its run (arm, q0, qd0, caps): predict from a "
                                "result of selfmotion.simulate, or call final_speed_prediction with the run's inputs")
    if result.controller_options is None:
        return FinalSpeedPrediction(None, "the run stepped a controller object, whose options the law cannot rebuild;"
                                          " simulate the scheme by name (with its options) for a prediction")
    options: dict[str, Any] = dict(result.controller_options)
    if result.task is not None:
        options["task"] = result.task
    if result.feedback_gains is not None:
        options["feedback_gains"] = result.feedback_gains
    if result.scheme == "null-space-damping":
        options["damping"] = result.nullspace_velocity_damping
    period = 1.0 / result.control_rate if result.engine == "mujoco" and result.control_rate else None
    return final_speed_prediction(arm, result.q0, result.qd0, result.scheme, result.final_time,
                                  speed_cap=result.speed_cap, control_period=period, run=result, **options)

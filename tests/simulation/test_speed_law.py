"""The speed law's prediction of a run from the SimulationResult alone, against the simulated speed."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from selfmotion.speedlaws.controller_law import final_speed_prediction
from selfmotion.controllers import controller
from selfmotion.errors import InvalidInputError
from selfmotion.robots.planar import paper_arm
from selfmotion.simulation.run import initial_self_motion, simulate
from selfmotion.simulation.speed_law import run_speed_law_prediction

ARM = paper_arm()
START = np.array([-1.047, 2.094, -1.047])


@pytest.mark.parametrize(("scheme", "damping"), [("torque-min", 1.0),
                                                 pytest.param("null-space-damping", 0.4, marks=pytest.mark.slow)])
@pytest.mark.slow
def test_the_prediction_from_the_result_is_the_simulated_speed(scheme, damping):
    qd0 = initial_self_motion(ARM, START, 1.0, "-")
    run = simulate(ARM, START, qd0, scheme, 0.5, samples=6, nullspace_velocity_damping=damping)
    law = run_speed_law_prediction(run)
    assert law.reason is None
    # the law is exact for the continuous loop with the tip held: it is the integrated speed
    assert law.final_speed == pytest.approx(run.speed[-1], rel=1e-5)
    by_hand = final_speed_prediction(ARM, START, qd0, scheme, 0.5, run=run,
                                     **({"damping": damping} if scheme == "null-space-damping" else {}))
    assert law.final_speed == by_hand.final_speed


@pytest.mark.slow
def test_the_recorded_damping_is_the_one_predicted_with():
    qd0 = initial_self_motion(ARM, START, 1.0)
    weak = run_speed_law_prediction(simulate(ARM, START, qd0, "null-space-damping", 0.5, samples=3,
                                             nullspace_velocity_damping=0.1))
    strong = run_speed_law_prediction(simulate(ARM, START, qd0, "null-space-damping", 0.5, samples=3,
                                               nullspace_velocity_damping=2.0))
    assert strong.final_speed < 0.6 * weak.final_speed


def test_a_run_of_a_controller_object_or_a_task_has_no_prediction_and_says_why():
    qd0 = initial_self_motion(ARM, START, 1.0)
    run = simulate(ARM, START, qd0, controller(ARM, "torque-min"), 0.2, samples=5)
    law = run_speed_law_prediction(run)
    assert law.final_speed is None and "controller object" in law.reason
    x0 = ARM.task(START)
    moving = simulate(ARM, START, qd0, "torque-min", 0.2, samples=5,
                      task=lambda t: (x0, np.zeros(2), np.zeros(2)))
    assert "task trajectory" in run_speed_law_prediction(moving).reason


def test_a_result_built_by_hand_is_refused():
    qd0 = initial_self_motion(ARM, START, 1.0)
    run = dataclasses.replace(simulate(ARM, START, qd0, "torque-min", 0.2, samples=5), arm=None, q0=None)
    with pytest.raises(InvalidInputError, match="does not record its run"):
        run_speed_law_prediction(run)

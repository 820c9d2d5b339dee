"""simulate() with a scheme name and with a controller object built with the same options: identical runs."""

from __future__ import annotations

import numpy as np
import pytest

from selfmotion.controllers import controller
from selfmotion.errors import InvalidInputError
from selfmotion.robots.planar import paper_arm
from selfmotion.simulation.run import default_sampled_feedback, initial_self_motion, simulate

ARM = paper_arm()
START = np.array([-1.047, 2.094, -1.047])
SERIES = ("t", "q", "qd", "qdd", "torque", "speed", "torque_norm", "task_error", "position_error", "arc_length")


def _same_run(a, b) -> None:
    assert (a.scheme, a.status, a.steps, a.evaluations) == (b.scheme, b.status, b.steps, b.evaluations)
    for name in SERIES:
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


@pytest.mark.parametrize(("scheme", "options"), [
    ("torque-min", {}),
    ("null-space-damping", {"damping": 0.6}),
    ("torque-min", {"feedback_gains": (25.0, 10.0)}),
    ("cartesian-impedance", {"stiffness": 2000.0, "nullspace_stiffness": 3.0}),
])
def test_a_controller_object_runs_as_its_name(scheme, options):
    qd0 = initial_self_motion(ARM, START, 1.0)
    keywords = dict(options)
    damping = keywords.pop("damping", 1.0)
    by_name = simulate(ARM, START, qd0, scheme, 0.4, samples=9, nullspace_velocity_damping=damping, **keywords)
    built = controller(ARM, scheme, **({"damping": damping} if scheme == "null-space-damping" else {}), **keywords)
    by_object = simulate(ARM, START, qd0, built, 0.4, samples=9)
    _same_run(by_name, by_object)
    assert by_object.controller is built
    assert by_object.nullspace_velocity_damping == by_name.nullspace_velocity_damping
    if by_name.feedback_gains is None:
        assert by_object.feedback_gains is None
    else:
        np.testing.assert_array_equal(np.stack(by_name.feedback_gains), np.stack(by_object.feedback_gains))
    again = simulate(ARM, START, qd0, built, 0.4, samples=9)  # reused: reset, so the same run again
    _same_run(by_object, again)


def test_the_mujoco_engine_runs_a_controller_object_as_its_name():
    pytest.importorskip("mujoco")
    qd0 = initial_self_motion(ARM, START, 1.0)
    by_name = simulate(ARM, START, qd0, "torque-min", 0.02, samples=5, engine="mujoco")
    built = controller(ARM, "torque-min", feedback_gains=default_sampled_feedback(1000.0))  # the name's default
    by_object = simulate(ARM, START, qd0, built, 0.02, samples=5, engine="mujoco")
    _same_run(by_name, by_object)
    assert by_object.control_rate == by_name.control_rate == 1000.0


def test_a_controller_object_refuses_options_given_beside_it():
    qd0 = initial_self_motion(ARM, START, 1.0)
    built = controller(ARM, "cartesian-impedance")
    with pytest.raises(InvalidInputError, match="nullspace_stiffness given with a controller object"):
        simulate(ARM, START, qd0, built, 0.1, nullspace_stiffness=1.0)
    with pytest.raises(InvalidInputError, match="feedback_gains given with a controller object"):
        simulate(ARM, START, qd0, controller(ARM, "torque-min"), 0.1, feedback_gains=(1.0, 1.0))
    with pytest.raises(InvalidInputError, match="nullspace_velocity_damping given with a controller object"):
        simulate(ARM, START, qd0, controller(ARM, "null-space-damping"), 0.1, nullspace_velocity_damping=0.3)
    with pytest.raises(InvalidInputError, match="built for another arm"):
        simulate(ARM, START, qd0, controller(paper_arm(), "torque-min"), 0.1)
    with pytest.raises(InvalidInputError, match="a controller object"):
        simulate(ARM, START, qd0, 3.0, 0.1)  # type: ignore[arg-type]

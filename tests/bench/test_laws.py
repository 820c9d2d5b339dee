"""Bench laws: names checked, rates from the presets, the drift test's spring off, the settle test's gains."""

from __future__ import annotations

import pytest

from selfmotion.bench.laws import DEFAULT_LAWS, check_laws, control_rate, drift_options, settle_options
from selfmotion.controllers import controller_class, default_control_rate
from selfmotion.errors import InvalidInputError


def test_default_laws_cover_the_issue():
    assert set(DEFAULT_LAWS) >= {"franka-ros", "franka-ros2", "libfranka", "robosuite-osc", "isaaclab-osc",
                                 "operational-space", "torque-min", "stabilized"}


@pytest.mark.parametrize("law", DEFAULT_LAWS)
def test_rate_is_the_presets_own(law):
    assert control_rate(law) == default_control_rate(controller_class(law))


def test_rates_differ_where_the_presets_do():
    assert (control_rate("franka-ros"), control_rate("robosuite-osc"), control_rate("isaaclab-osc")) == (
        1000.0, 500.0, 120.0)


@pytest.mark.parametrize("law", ["franka-ros", "franka-ros2", "robosuite-osc", "isaaclab-osc", "operational-space"])
def test_drift_turns_the_posture_spring_off(law):
    from selfmotion.controllers import controller
    import selfmotion as sm
    import numpy as np

    arm = sm.load("panda")
    q = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    ctl = controller(arm, law, target=arm.task(q), posture=q + 0.3, **drift_options(law))
    law_terms = ctl.nullspace_law
    assert np.all(law_terms.stiffness == 0)  # no spring: a posture away from q pulls nothing


def test_settle_gains():
    assert settle_options("libfranka") is None and settle_options("torque-min") is None
    assert settle_options("franka-ros") == {}
    assert settle_options("operational-space") == {"nullspace_stiffness": 20.0}


@pytest.mark.parametrize("laws, message", [([], "at least one"), (["nope"], "unknown law"),
                                           (["franka-ros", "franka-ros"], "twice")])
def test_bad_laws_are_refused(laws, message):
    with pytest.raises(InvalidInputError, match=message):
        check_laws(laws)


def test_substeps_keep_the_xarm7_timestep_at_0_1_ms_at_every_rate():
    from selfmotion.bench.options import BenchOptions

    options = BenchOptions()
    assert options.substeps("xarm7", 1000.0) == 10 and options.substeps("xarm7", 120.0) == 84
    assert options.substeps("panda", 120.0) == 2  # the default elsewhere
    assert 1.0 / (120.0 * options.substeps("xarm7", 120.0)) <= 1e-4

"""``selfmotion controllers`` (every controller with its source, defaults, projector, compensations), the
presets through ``simulate --engine mujoco`` at their own control rate, and the speed law for every preset."""

from __future__ import annotations

import json

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.cli import main
from selfmotion.controllers import CONTROLLERS, PRESETS

READY = ["--robot", "panda", "--q", "0", "-0.785", "0", "-2.356", "0", "1.571", "0.785"]


def test_the_listing_names_every_controller_and_each_presets_source(capsys):
    assert main(["controllers", "--json"]) == 0
    entries = json.loads(capsys.readouterr().out)
    assert [entry["name"] for entry in entries] == list(CONTROLLERS)
    by_name = {entry["name"]: entry for entry in entries}
    for name in PRESETS:
        entry = by_name[name]
        assert entry["kind"] == "preset" and entry["source"].startswith("https://github.com/")
        assert entry["gravity_by"] in ("robot", "controller", "simulator")
        for key in ("orientation_error", "projector", "posture_law", "compensates", "options", "control_rate"):
            assert entry[key], (name, key)
    franka = by_name["franka-ros"]
    assert franka["commit"] == "c11f000c2737acc22ed8dfeff40555b2644a4294" and franka["gravity_by"] == "robot"
    assert franka["options"]["stiffness"] == [200.0, 10.0] and franka["options"]["nullspace_stiffness"] == 0.5
    assert franka["mujoco_engine_adds"] == {"delta_tau_max": 1.0, "filter_params": 0.005}
    assert by_name["robosuite-osc"]["control_rate"] == 500.0 and by_name["libfranka"]["posture_law"] == "none"


def test_the_text_listing_and_an_unknown_name(capsys):
    assert main(["controllers", "libfranka"]) == 0
    out = capsys.readouterr().out
    assert "examples/cartesian_impedance_control.cpp" in out and "gravity by the robot" in out
    assert main(["controllers", "franka"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "franka-ros, franka-ros2, libfranka" in err


def test_an_unknown_option_lists_that_presets_options():
    with pytest.raises(sm.InvalidInputError, match="robosuite-osc takes the options task, target, kp, damping_ratio,"
                                                   " uncouple_pos_ori, nullspace_kp, posture; unknown: stiffness"):
        sm.controller(sm.load("panda"), "robosuite-osc", stiffness=100.0)


@pytest.mark.slow
@pytest.mark.parametrize("scheme,rate", [("robosuite-osc", 500.0), ("isaaclab-osc", 120.0)])
def test_simulate_runs_a_preset_at_its_own_control_rate(capsys, scheme, rate):
    assert main(["simulate", *READY, "--speed", "0.1", "--scheme", scheme, "--engine", "mujoco",
                 "--duration", "0.1", "--samples", "3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["status"] == "completed" and data["speed_law_final_speed"] is not None
    panda = sm.load("panda")
    q0 = np.array([float(value) for value in READY[3:]])
    qd0 = sm.initial_self_motion(panda, q0, 0.1, "+")
    runs = [sm.simulate(panda, q0, qd0, scheme, 0.1, engine="mujoco", samples=3, **extra)
            for extra in ({}, {"control_rate": rate}, {"control_rate": 1000.0})]
    assert data["steps"] == runs[0].steps == runs[1].steps < runs[2].steps  # MuJoCo's steps follow the rate
    assert data["final"]["speed"] == pytest.approx(runs[1].speed[-1], rel=1e-12)


def test_the_mujoco_engine_runs_franka_ros_with_its_per_cycle_options():
    """In MuJoCo the gains start at zero and the filter raises them (the file's init): the first cycles are soft,
    so the held tip sags more than with the options turned off (an explicit None)."""
    panda = sm.load("panda")
    q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    qd0 = np.zeros(7)
    runs = [sm.simulate(panda, q0, qd0, "franka-ros", 0.05, engine="mujoco", samples=3, **options)
            for options in ({}, {"delta_tau_max": None, "filter_params": None})]
    assert runs[0].max_task_error > 2 * runs[1].max_task_error


@pytest.mark.slow
def test_the_speed_law_of_every_preset_along_the_panda_curve():
    panda = sm.load("panda")
    curve = sm.trace(panda, np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]))
    for scheme in PRESETS:
        law = sm.speed_law_coefficients(panda, curve, scheme)
        a0, a1, a2 = law.plus
        assert np.all(np.isfinite(a0)) and np.all(np.isfinite(a1)) and np.all(np.isfinite(a2)), scheme
        if scheme == "libfranka":  # no posture term, no null-space damping: nothing linear in the speed
            assert np.abs(a1).max() < 1e-6 and np.abs(a0).max() < 1e-6
        else:
            assert a1.max() < 0.0, f"{scheme}'s posture damping slows the elbow"

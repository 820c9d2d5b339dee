"""``selfmotion nullspace``: the table, the JSON, the figure, and one-line refusals."""

from __future__ import annotations

import json

import pytest

from selfmotion.cli import main

READY = ["0", "-0.785", "0", "-2.356", "0", "1.571", "0.785"]


def test_json_has_the_equilibria_the_start_mode_and_the_recommended_gains(capsys, tmp_path):
    figure = tmp_path / "mode.png"
    status = main(["nullspace", "--robot", "panda", "--q", *READY, "--nullspace-stiffness", "10",
                   "--settle-time", "1", "--disturbance", "2", "--json", "--plot", str(figure)])
    assert status == 0
    out = json.loads(capsys.readouterr().out)
    assert out["controller"] == "cartesian-impedance" and out["method"] == "analytic"
    kinds = [e["kind"] for e in out["equilibria"]]
    assert "minimum" in kinds
    start = out["modes"][out["start_mode"]]
    assert start["damping_ratio"] == pytest.approx(1 / start["mass"] ** 0.5, rel=1e-3)  # Franka: 2 sqrt(K)
    assert out["recommended"]["settle_time"] == pytest.approx(1.0)
    assert set(out["recommended"]["gains"]) == {"nullspace_stiffness", "nullspace_damping"}
    assert out["disturbance"]["shift"] == pytest.approx(out["disturbance"]["linear_shift"], rel=0.02)
    assert out["start_sampled"]["controller_stable"] is True
    assert figure.stat().st_size > 10_000


def test_table_warns_of_a_rate_that_diverges(capsys):
    status = main(["nullspace", "--robot", "tiago_pro", "--q", "0", "0.3", "0", "1.2", "0", "0.6", "0"])
    assert status == 0
    out = capsys.readouterr().out
    assert "UNSTABLE" in out and "WARNING" in out and "past its limit" in out


@pytest.mark.parametrize("arguments, message", [
    (["--controller", "torque-min"], "acceleration-level"),
    (["--nullspace-stiffness", "-1"], "nullspace_stiffness"),
    (["--control-rate", "0"], "control_rate"),
    (["--posture", "1", "2"], "posture"),
    (["--plot", "mode.txt"], "--plot"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, arguments, message):
    status = main(["nullspace", "--robot", "panda", "--q", *READY, *arguments])
    err = capsys.readouterr().err
    assert status == 2
    assert len(err.strip().splitlines()) == 1 and message in err


PRESET_GAINS = {"franka-ros": {"nullspace_stiffness"}, "franka-ros2": {"nullspace_stiffness"}, "libfranka": set(),
                "robosuite-osc": {"nullspace_kp"}, "isaaclab-osc": {"nullspace_stiffness", "nullspace_damping_ratio"}}


@pytest.mark.parametrize("preset", sorted(PRESET_GAINS))
def test_every_preset_runs_with_its_own_gain_names(capsys, tmp_path, preset):
    figure = tmp_path / "mode.png"
    status = main(["nullspace", "--robot", "panda", "--q", *READY, "--controller", preset, "--settle-time", "1",
                   "--json", "--plot", str(figure)])
    assert status == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out["recommended"]["gains"]) == PRESET_GAINS[preset]
    assert out["start_sampled"]["control_rate"] == {"robosuite-osc": 500.0, "isaaclab-osc": 120.0}.get(preset, 1000.0)
    if preset == "libfranka":
        assert out["free"]["reason"].startswith("libfranka has no null-space term")
        assert out["equilibria"] == [] and any("free" in f for f in out["flags"])
    else:
        assert out["free"] is None and out["recommended"]["settle_time"] == pytest.approx(1.0)
    assert figure.stat().st_size > 10_000


def test_preset_defaults_are_kept_and_named_in_the_table(capsys):
    assert main(["nullspace", "--robot", "panda", "--q", *READY, "--controller", "franka-ros"]) == 0
    out = capsys.readouterr().out
    # franka_ros's k_ns = 0.5 (compliance_param.cfg) with 2 sqrt(k_ns), not the CLI's 10 for the general laws
    assert "posture law: joint-spring, stiffness 0.5 N m/rad, damping 1.414 N m s/rad, projector damped" in out
    assert main(["nullspace", "--robot", "panda", "--q", *READY, "--controller", "libfranka"]) == 0
    assert "the elbow is free" in capsys.readouterr().out


@pytest.mark.parametrize("arguments, message", [
    (["--controller", "libfranka", "--nullspace-stiffness", "1"], "no null-space term"),
    (["--controller", "franka-ros", "--nullspace-damping", "1"], "ties its null-space damping"),
    (["--controller", "robosuite-osc", "--nullspace-damping", "1"], "ties its null-space damping"),
    (["--controller", "isaaclab-osc", "--nullspace-damping", "1"], "as a ratio"),
])
def test_preset_gain_refusals_are_one_line(capsys, arguments, message):
    status = main(["nullspace", "--robot", "panda", "--q", *READY, *arguments])
    err = capsys.readouterr().err
    assert status == 2 and len(err.strip().splitlines()) == 1 and message in err

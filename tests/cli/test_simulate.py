"""``selfmotion simulate``: JSON, CSV and PNG outputs, comparison runs, exit codes."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from selfmotion.cli import main
from selfmotion.robots.planar import paper_arm

START = ["--q", "-1.047", "2.094", "-1.047"]  # tip at (2, 0) m
UNSTABLE = ["--q", "0.3", "1.2", "-0.9"]  # torque minimization speeds this self-motion up


def run_json(capsys, *argv: str) -> dict:
    assert main(["simulate", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.slow
def test_json_run(capsys):
    data = run_json(capsys, *START, "--speed", "1", "--direction", "+", "--scheme", "pseudoinverse",
                    "--duration", "1", "--samples", "51")
    assert data["scheme"] == "pseudoinverse" and data["status"] == "completed" and data["reason"] is None
    assert data["robot"] == "planar3"
    assert len(data["t"]) == len(data["speed"]) == len(data["torque_norm"]) == 51
    np.testing.assert_allclose(data["t"], np.linspace(0.0, 1.0, 51))
    np.testing.assert_allclose(data["speed"], 1.0, rtol=1e-8)  # (12) keeps the speed
    assert data["max_task_error"] < 1e-8
    final = data["final"]
    assert set(final) >= {"t", "q", "qd", "speed", "torque_norm"} and final["t"] == pytest.approx(1.0)
    arm = paper_arm()
    np.testing.assert_allclose(arm.task(final["q"]), arm.task([-1.047, 2.094, -1.047]), atol=1e-8)
    assert data["torque_limit_violations"] == []
    # "+" is along the oriented null vector u = row1 x row2 of J.
    J = arm.jacobian([-1.047, 2.094, -1.047])
    u = np.cross(J[0], J[1])
    assert np.dot(data["qd0"], u) > 0


@pytest.mark.slow
def test_direction_minus_reverses_the_start(capsys):
    plus = run_json(capsys, *START, "--direction", "+", "--duration", "0.1", "--samples", "3")
    minus = run_json(capsys, *START, "--direction", "-", "--duration", "0.1", "--samples", "3")
    np.testing.assert_allclose(plus["qd0"], -np.asarray(minus["qd0"]), atol=1e-15)
    assert plus["scheme"] == "torque-min"  # the default scheme


@pytest.mark.slow
def test_diverged_run_writes_partial_outputs_and_exits_0(capsys, tmp_path):
    table, figure = tmp_path / "run.csv", tmp_path / "run.png"
    data = run_json(capsys, *UNSTABLE, "--scheme", "torque-min", "--duration", "5", "--speed-cap", "3",
                    "--torque-limit", "20", "--csv", str(table), "--plot", str(figure))
    assert data["status"] == "diverged"
    assert "speed cap 3 rad/s passed at t=" in data["reason"]
    assert data["final"]["t"] < 5.0 and data["final"]["speed"] == pytest.approx(3.0, rel=1e-6)
    violations = data["torque_limit_violations"]
    assert violations and {"time", "joint", "name", "limit"} <= set(violations[0])
    assert all(item["limit"] == 20.0 and item["time"] <= data["final"]["t"] for item in violations)
    with table.open() as stream:
        rows = list(csv.reader(stream))
    assert rows[0] == ["t", "q1", "q2", "q3", "qd1", "qd2", "qd3", "tau1", "tau2", "tau3",
                       "speed", "torque_norm", "task_error"]
    body = np.array(rows[1:], dtype=float)
    assert body.shape == (len(data["t"]), 13)
    np.testing.assert_allclose(body[:, 0], data["t"])
    np.testing.assert_allclose(body[:, 10], np.linalg.norm(body[:, 4:7], axis=1), rtol=1e-12)
    np.testing.assert_allclose(body[:, 11], np.linalg.norm(body[:, 7:10], axis=1), rtol=1e-12)
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.slow
def test_compare_overlays_the_default_schemes(capsys, tmp_path):
    figure = tmp_path / "compare.png"
    data = run_json(capsys, *START, "--duration", "1", "--samples", "21", "--compare", "--plot", str(figure),
                    "--csv", str(tmp_path / "series.csv"))
    schemes = [run["scheme"] for run in data["runs"]]
    assert schemes == ["pseudoinverse", "torque-min", "stabilized"]
    assert all(run["status"] == "completed" for run in data["runs"])
    # Same start for all; torque minimization needs less torque there than the pseudoinverse.
    first = {run["scheme"]: run["torque_norm"][0] for run in data["runs"]}
    assert first["torque-min"] < first["pseudoinverse"]
    assert figure.stat().st_size > 1000
    for name in schemes:
        assert (tmp_path / f"series-{name}.csv").exists()


@pytest.mark.slow
def test_compare_chosen_schemes_with_damping(capsys):
    data = run_json(capsys, *START, "--duration", "1", "--samples", "11", "--compare", "pseudoinverse",
                    "null-space-damping", "--damping", "4")
    pseudo, damped = data["runs"]
    assert damped["scheme"] == "null-space-damping"
    assert damped["final"]["speed"] < 0.2 * pseudo["final"]["speed"]


def test_readable_summary(capsys):
    assert main(["simulate", *START, "--duration", "0.5", "--samples", "11", "--scheme", "stabilized"]) == 0
    out = capsys.readouterr().out
    assert "stabilized: completed" in out and "rad/s" in out and "N m" in out


def test_redundancy_two_needs_a_null_direction(capsys):
    argv = ["simulate", "--robot", "planar4", "--q", "0.3", "0.9", "-0.6", "0.8", "--duration", "0.5", "--samples", "6"]
    assert main(argv) == 2
    assert "--null-direction" in capsys.readouterr().err
    data = run_json(capsys, *argv[1:], "--null-direction", "1", "-1", "0.5", "0", "--speed", "0.5")
    assert data["initial_speed"] == pytest.approx(0.5) and data["max_task_error"] < 1e-8


@pytest.mark.parametrize("argv, message", [
    (["--q", "0.1", "0.2"], "3 joint values"),
    (["--q", "0", "0", "0"], "singular"),
    ([*START, "--qd", "1", "2"], "--qd"),
    ([*START, "--speed", "-1"], "--speed"),
    ([*START, "--duration", "0"], "duration"),
    ([*START, "--speed", "5", "--speed-cap", "3"], "speed_cap"),
])
def test_bad_input_exits_2_with_one_line(capsys, argv, message):
    assert main(["simulate", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and err.startswith("selfmotion simulate: error:")


def test_help_says_what_units_and_example(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["simulate", "--help"])
    assert exit_info.value.code == 0
    text = " ".join(capsys.readouterr().out.split())  # argparse wraps lines
    assert "rad/s" in text and "N m" in text and "Example: selfmotion simulate" in text


@pytest.mark.slow
def test_plot_is_the_plotting_modules_comparison_figure(capsys, tmp_path, monkeypatch):
    import selfmotion.plotting.simulation as plotting

    drawn = []
    original = plotting.plot_simulation_comparison

    def recording(runs, **options):
        drawn.append({direction: list(by_scheme) for direction, by_scheme in runs.items()})
        return original(runs, **options)

    monkeypatch.setattr(plotting, "plot_simulation_comparison", recording)
    figure = tmp_path / "compare.png"
    data = run_json(capsys, *START, "--duration", "0.5", "--samples", "11", "--direction", "-",
                    "--compare", "pseudoinverse", "torque-min", "--plot", str(figure))
    assert drawn == [{"-": ["pseudoinverse", "torque-min"]}]
    assert [run["scheme"] for run in data["runs"]] == ["pseudoinverse", "torque-min"]
    assert figure.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


# -- engines, torque controllers and the speed law (issue 10) ------------------------
@pytest.mark.slow
def test_mujoco_engine_json_has_the_same_keys_plus_engine(capsys):
    builtin = run_json(capsys, *START, "--scheme", "torque-min", "--duration", "0.5", "--samples", "11",
                       "--feedback", "100", "20")
    sampled = run_json(capsys, *START, "--scheme", "torque-min", "--duration", "0.5", "--samples", "11",
                       "--feedback", "100", "20", "--engine", "mujoco", "--control-rate", "500")
    assert set(sampled) == set(builtin) and builtin["engine"] == "builtin" and sampled["engine"] == "mujoco"
    np.testing.assert_allclose(sampled["speed"], builtin["speed"], rtol=2e-3)
    assert sampled["evaluations"] == 251  # 500 Hz for 0.5 s, both ends
    # the speed law predicts the final speed of both
    for data in (builtin, sampled):
        assert data["speed_law_final_speed"] == pytest.approx(data["final"]["speed"], rel=2e-3)


@pytest.mark.slow
def test_torque_controller_flags(capsys):
    data = run_json(capsys, *START, "--scheme", "cartesian-impedance", "--stiffness", "20000", "--nullspace-damping",
                    "2", "--duration", "0.5", "--samples", "11")
    assert data["scheme"] == "cartesian-impedance" and data["status"] == "completed"
    assert data["final"]["speed"] < 0.9  # the null-space damping bleeds the self-motion off
    assert data["speed_law_final_speed"] == pytest.approx(data["final"]["speed"], rel=1e-3)
    soft = run_json(capsys, *START, "--scheme", "cartesian-impedance", "--stiffness", "400", "--nullspace-damping",
                    "2", "--duration", "0.5", "--samples", "11")
    # a soft spring lets the tip sag (2 cm here): the law, which assumes the tip still (its number does not
    # depend on the stiffness: e = 0 on the curve), would be 9 % off, so the run is flagged and gets no number
    assert soft["max_task_error"] > 0.01 and soft["max_position_error"] == soft["max_task_error"]
    assert not soft["tip_held"] and "tip drifted" in soft["warnings"][0]
    assert abs(soft["final"]["speed"] / data["speed_law_final_speed"] - 1) > 0.05
    assert soft["speed_law_final_speed"] is None and "tip on its target" in soft["speed_law_reason"]
    assert data["tip_held"] and data["speed_law_reason"] is None
    posture = run_json(capsys, *START, "--scheme", "operational-space", "--nullspace-stiffness", "5",
                       "--posture", "-1", "2", "-1", "--duration", "0.3", "--samples", "4", "--speed", "0")
    assert posture["max_task_error"] < 1e-6 and posture["final"]["speed"] > 0  # pulled toward the posture


def test_speed_law_is_null_where_it_does_not_apply(capsys):
    data = run_json(capsys, *START, "--qd", "0.1", "0", "0", "--scheme", "pseudoinverse", "--duration", "0.2",
                    "--samples", "3")
    assert data["speed_law_final_speed"] is None  # the start moves the tip: not a self-motion


@pytest.mark.parametrize("argv, message", [
    (["--scheme", "torque-min", "--stiffness", "3"], "--stiffness set the torque controllers"),
    (["--scheme", "cartesian-impedance", "--feedback", "1", "2"], "--feedback sets the task feedback"),
    (["--control-rate", "200"], "apply to --engine mujoco only"),
    (["--scheme", "cartesian-impedance", "--posture", "1", "2"], "--posture needs 3 values"),
    (["--engine", "mujoco", "--control-rate", "-5"], "control_rate"),
])
def test_bad_controller_flags_exit_2(capsys, argv, message):
    assert main(["simulate", *START, "--duration", "0.1", *argv]) == 2
    assert message in capsys.readouterr().err


@pytest.mark.slow
def test_ctrl_c_writes_what_was_computed_says_so_and_exits_130(capsys, tmp_path, monkeypatch):
    from selfmotion.simulation import run as simulation

    original, calls = simulation.ClosedLoop.check_step, []

    def interrupted_after_twenty_steps(self, *args):
        calls.append(1)
        if len(calls) > 20:
            raise KeyboardInterrupt
        return original(self, *args)

    monkeypatch.setattr(simulation.ClosedLoop, "check_step", interrupted_after_twenty_steps)
    table = tmp_path / "run.csv"
    code = main(["simulate", *START, "--duration", "100", "--samples", "11", "--compare", "pseudoinverse", "torque-min",
                 "--csv", str(table), "--json"])
    captured = capsys.readouterr()
    assert code == 130
    data = json.loads(captured.out)
    assert [run["scheme"] for run in data["runs"]] == ["pseudoinverse"]  # torque-min was not started
    assert data["runs"][0]["status"] == "interrupted"
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "interrupted" in lines[0] and "not run: torque-min" in lines[0]
    rows = list(csv.reader((tmp_path / "run-pseudoinverse.csv").open()))
    assert len(rows) - 1 == len(data["runs"][0]["t"]) > 2
    assert not (tmp_path / "run-torque-min.csv").exists()


@pytest.mark.slow
def test_the_samples_budget_names_the_option_that_lifts_it(capsys, monkeypatch):
    import selfmotion.cli.simulate as command

    monkeypatch.setattr(command, "SAMPLES_BUDGET", 20)
    assert main(["simulate", *START, "--duration", "0.5", "--samples", "21", "--json"]) == 2
    assert "--allow-long" in capsys.readouterr().err
    data = run_json(capsys, *START, "--duration", "0.5", "--samples", "21", "--allow-long", "--quiet")
    assert len(data["t"]) == 21


@pytest.mark.slow  # a CLI subprocess, 2.5 s
def test_sigint_during_a_long_simulation_writes_the_partial_csv(tmp_path):
    """A real Ctrl-C (SIGINT) to the process, not a monkeypatched one."""
    import os
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    import selfmotion

    table = tmp_path / "long.csv"
    env = {**os.environ, "PYTHONPATH": str(Path(selfmotion.__file__).parents[1])}
    # Ctrl-C's default disposition in the child: a pytest started in the background of a non-interactive shell
    # (`pytest &`) ignores SIGINT, and a child inherits that, so it would never see the signal (a 120 s hang)
    process = subprocess.Popen([sys.executable, "-m", "selfmotion", "simulate", *START, "--scheme", "pseudoinverse",
                                "--duration", "100000", "--csv", str(table), "--progress"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env,
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    assert process.stderr is not None
    seen = ""
    while "simulating" not in seen:  # the progress bar appears once the integration runs
        character = process.stderr.read(1)
        assert character, "the simulation ended before it was interrupted"
        seen += character
    time.sleep(1.0)
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=120)
    assert process.returncode == 130, err
    assert "INTERRUPTED" in out and "interrupted" in err.strip().splitlines()[-1]
    rows = list(csv.reader(table.open()))
    assert len(rows) > 2 and float(rows[-1][0]) > 0.0
    assert "Traceback" not in err


# -- issue 18 item 2: runs that say what happened ------------------------------------
@pytest.mark.slow
def test_the_feedback_is_shown_and_a_drifting_tip_is_flagged_in_text_json_and_stderr(capsys):
    assert main(["simulate", *START, "--scheme", "pseudoinverse", "--duration", "0.1", "--samples", "3",
                 "--engine", "mujoco"]) == 0
    text = capsys.readouterr().out
    assert "task feedback: Kp 100 1/s^2, Kd 20 1/s (the mujoco engine's default; --feedback 0 0 for none)" in text
    assert "max task error  position" in text and "WARNING" not in text
    assert main(["simulate", *START, "--scheme", "pseudoinverse", "--duration", "0.01", "--samples", "3",
                 "--engine", "mujoco", "--feedback", "0", "0"]) == 0
    assert "task feedback: none (pure feedforward" in capsys.readouterr().out
    sampled = run_json(capsys, *START, "--scheme", "pseudoinverse", "--duration", "0.1", "--samples", "3",
                       "--engine", "mujoco")
    assert sampled["feedback_gains"] == {"kp": [100.0, 100.0], "kd": [20.0, 20.0]} and sampled["tip_held"]
    assert sampled["orientation_error"] is None and sampled["max_orientation_error"] is None  # a position task
    assert sampled["task_tolerance"] == {"position": 1e-3, "orientation": 1e-2} and sampled["warnings"] == []
    # a start that moves the tip (no feedback in the built-in engine): flagged everywhere
    assert main(["simulate", *START, "--qd", "0.1", "0", "0", "--scheme", "pseudoinverse", "--duration", "0.2",
                 "--samples", "3"]) == 0
    captured = capsys.readouterr()
    assert "task feedback: none (pure feedforward" in captured.out
    assert "(tip NOT held)" in captured.out and "WARNING: the tip drifted from its command" in captured.out
    assert captured.err.count("warning: pseudoinverse: the tip drifted") == 1
    moved = run_json(capsys, *START, "--qd", "0.1", "0", "0", "--scheme", "pseudoinverse", "--duration", "0.2",
                     "--samples", "3")
    assert moved["feedback_gains"] is None and not moved["tip_held"]
    assert moved["max_position_error"] == pytest.approx(moved["max_task_error"]) and moved["max_task_error"] > 1e-3
    assert "position error" in moved["warnings"][0]
    lenient = run_json(capsys, *START, "--qd", "0.1", "0", "0", "--scheme", "pseudoinverse", "--duration", "0.2",
                       "--samples", "3", "--task-tolerance", "0.1", "0.1")
    assert lenient["tip_held"] and lenient["task_tolerance"] == {"position": 0.1, "orientation": 0.1}
    assert main(["simulate", *START, "--task-tolerance", "0", "1"]) == 2
    assert "--task-tolerance takes two positive values" in capsys.readouterr().err


def test_a_panda_csv_has_position_and_orientation_errors_apart(capsys, tmp_path):
    table = tmp_path / "panda.csv"
    data = run_json(capsys, "--robot", "panda", "--q", "0", "-0.785", "0", "-2.356", "0", "1.571", "0.785",
                    "--scheme", "pseudoinverse", "--duration", "0.05", "--samples", "3", "--engine", "mujoco",
                    "--csv", str(table))
    rows = list(csv.reader(table.open()))
    assert rows[0][-3:] == ["task_error", "position_error", "orientation_error"]
    position, orientation = (np.array([float(row[i]) for row in rows[1:]]) for i in (-2, -1))
    np.testing.assert_allclose(position, data["position_error"], rtol=1e-12)
    np.testing.assert_allclose(orientation, data["orientation_error"], rtol=1e-12)
    np.testing.assert_allclose(np.hypot(position, orientation), data["task_error"], rtol=1e-12)


@pytest.mark.parametrize("argv, message", [
    (["--duration", "1e5"], "more than the"),  # 1e8 control updates: refused whatever --allow-long says
    (["--control-rate", "1e6", "--duration", "10"], "--allow-long"),
    (["--duration", "200", "--compare"], "3 scheme(s) = 6e+05 MuJoCo control updates"),
])
def test_long_mujoco_runs_are_refused_before_anything_runs(capsys, monkeypatch, argv, message):
    import selfmotion.simulation.run as simulation
    import selfmotion.validation as validation

    def never(*args, **kwargs):
        raise AssertionError("the run started")

    monkeypatch.setattr(simulation, "simulate", never)
    monkeypatch.setattr(validation, "available_memory", lambda: 8 * 10**9)
    assert main(["simulate", *START, "--engine", "mujoco", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_the_mujoco_budget_is_lifted_by_allow_long(capsys, monkeypatch):
    import selfmotion.cli.simulate as command

    monkeypatch.setattr(command, "CONTROL_UPDATES_BUDGET", 50)
    argv = [*START, "--engine", "mujoco", "--duration", "0.1", "--samples", "3"]
    assert main(["simulate", *argv, "--json"]) == 2
    assert "101 MuJoCo control updates" in capsys.readouterr().err
    assert run_json(capsys, *argv, "--allow-long")["evaluations"] == 101


@pytest.mark.slow
def test_ctrl_c_in_the_mujoco_engine_writes_the_partial_series_and_exits_130(capsys, tmp_path, monkeypatch):
    import mujoco

    original, calls = mujoco.mj_step, []

    def interrupted(*args):
        calls.append(1)
        if len(calls) > 100:
            raise KeyboardInterrupt
        return original(*args)

    monkeypatch.setattr(mujoco, "mj_step", interrupted)
    table = tmp_path / "run.csv"
    code = main(["simulate", *START, "--engine", "mujoco", "--duration", "50", "--samples", "11",
                 "--csv", str(table), "--json"])
    captured = capsys.readouterr()
    assert code == 130
    data = json.loads(captured.out)
    assert data["status"] == "interrupted" and data["reason"] == "interrupted (Ctrl-C) at t=0.05 s"
    assert data["final"]["t"] == pytest.approx(0.05) and "interrupted" in captured.err.strip().splitlines()[-1]
    rows = list(csv.reader(table.open()))
    assert len(rows) - 1 == len(data["t"]) == 2 and float(rows[-1][0]) == pytest.approx(0.05)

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

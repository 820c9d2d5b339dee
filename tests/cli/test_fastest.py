"""The command-line contract of ``selfmotion fastest`` (JSON fields, files, errors)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.cli import main

LIMITS = ["--torque-limit", "30", "20", "10"]


@pytest.fixture(scope="module")
def e_points():
    curve = sm.trace(sm.load("planar3"), target=[2.0, 0.0])
    return [np.array2string(p.q, precision=12, separator=" ")[1:-1].split() for p in curve.stable_points]


def run(capsys, *argv):
    code = main(["fastest", *argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


@pytest.mark.slow
def test_json_contract_from_one_e_point_to_the_next(capsys, e_points, tmp_path):
    csv_file, png = tmp_path / "profile.csv", tmp_path / "fastest.png"
    code, out, err = run(capsys, "--q", *e_points[0], "--to", *e_points[1], "--direction", "+", *LIMITS,
                         "--grid-points", "300", "--json", "--csv", str(csv_file), "--plot", str(png))
    assert code == 0, err
    data = json.loads(out)
    for key in ("time", "constant_speed_time", "max_torque_ratio", "max_velocity_ratio", "max_task_error",
                "active_constraints", "profile", "pseudoinverse_time", "cruise_time", "constant_speed"):
        assert key in data
    assert set(data["profile"]) >= {"t", "arc", "speed", "torque"}
    assert len(data["profile"]["t"]) == 301 and data["profile"]["t"][-1] == data["time"]
    assert data["max_torque_ratio"] <= 1 + 1e-6 and data["max_velocity_ratio"] is None
    assert data["max_task_error"] < 1e-9
    assert data["time"] < data["constant_speed_time"]
    api = sm.fastest_self_motion(sm.load("planar3"), np.array(e_points[0], dtype=float),
                                 end=np.array(e_points[1], dtype=float), torque_limit=[30, 20, 10], grid_points=300)
    assert data["time"] == pytest.approx(api.duration, rel=1e-9)
    rows = csv_file.read_text().splitlines()
    assert len(rows) == 302 and rows[0].startswith("t,arc,speed,acceleration,max_speed,q1,q2,q3")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_to_arc_loop_directions_and_speeds(capsys, e_points):
    common = ["--q", *e_points[0], *LIMITS, "--grid-points", "200", "--json"]
    _, out, _ = run(capsys, *common, "--to-arc", "1.5", "--direction", "-", "--start-speed", "0.5")
    data = json.loads(out)
    assert data["distance"] == pytest.approx(1.5, rel=1e-6) and data["direction"] == "-"
    assert data["profile"]["speed"][0] == pytest.approx(0.5)
    _, out, _ = run(capsys, *common, "--loop")
    loop = json.loads(out)
    assert loop["closed_curve"] and loop["distance"] > 14.0
    _, out, _ = run(capsys, *common, "--to", *e_points[1], "--direction", "shorter")
    assert json.loads(out)["distance"] < 7.0


def test_velocity_and_acceleration_limits_and_the_readable_summary(capsys, e_points):
    code, out, err = run(capsys, "--q", *e_points[0], "--to-arc", "2", *LIMITS, "--velocity-limit", "2",
                         "--acceleration-limit", "3", "--grid-points", "200")
    assert code == 0, err
    assert "minimum time" in out and "pseudoinverse at velocity limits" in out and "active at arc" in out


def test_panda_half_loop_with_the_urdf_limits(capsys):
    ready = ["0", "-0.785398163", "0", "-2.35619449", "0", "1.570796327", "0.785398163"]
    curve = sm.trace(sm.load("panda"), np.array(ready, dtype=float))
    code, out, err = run(capsys, "--robot", "panda", "--q", *ready, "--to-arc", str(curve.length / 2),
                         "--grid-points", "200", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["max_torque_ratio"] <= 1 + 1e-6 and data["max_velocity_ratio"] <= 1 + 1e-6
    assert data["pseudoinverse_time"] is not None


@pytest.mark.parametrize("argv, message", [
    (["--robot", "planar4", "--q", "0.3", "0.4", "0.5", "0.6", "--loop", "--torque-limit", "10"], "r = 2"),
    (["--q", "0.3", "0.4", "-1.9", "--to", "0.1", "0.2", "0.3", *LIMITS], "not on one self-motion curve"),
    (["--q", "0.3", "0.4", "-1.9", "--loop", "--torque-limit", "30", "20"], "--torque-limit needs 1 value or 3"),
    (["--q", "0.3", "0.4", "-1.9", "--loop", "--torque-limit", "30", "-20", "10"], "positive"),
    (["--q", "0.3", "0.4", "-1.9", "--loop", *LIMITS, "--acceleration-limit", "1", "2"], "--acceleration-limit"),
    (["--q", "0.3", "0.4", "-1.9", "--loop"], "no torque or velocity limits"),
    (["--q", "0.3", "0.4", "-1.9", *LIMITS], "exactly one of --to"),
    (["--q", "0.3", "0.4", "-1.9", "--loop", *LIMITS, "--gravity", "9.81"], "even at rest"),
    (["--q", "0.3", "0.4", "-1.9", "--loop", "--direction", "shorter", *LIMITS], "shorter"),
    # the library's messages in the command's words (issue 18, item 6)
    (["--q", "0.3", "0.4", "-1.9", "--loop", *LIMITS, "--end-speed", "-1"], "--end-speed must be"),
    (["--q", "0.3", "0.4", "-1.9", "--loop", *LIMITS, "--start-speed", "nan"], "--start-speed must be"),
    (["--q", "0.3", "0.4", "-1.9", "--to-arc", "-2", *LIMITS], "--to-arc must be a finite positive"),
    (["--q", "0.3", "0.4", "-1.9", "--to", "0.3", "0.4", "-1.9", *LIMITS], "use --loop to go once round"),
    (["--q", "0.3", "0.4", "-1.9", "--loop"], "give --torque-limit, --velocity-limit or --acceleration-limit"),
    (["--q", "0.3", "0.4", "-1.9", "--loop", *LIMITS, "--grid-points", "5"], "--grid-points must be"),
    # many laps: a grid sized to the distance, refused before it starts (issue 18, item 4)
    (["--q", "0.3", "0.4", "-1.9", "--to-arc", "13000", *LIMITS], "grid intervals"),
    (["--q", "0.3", "0.4", "-1.9", "--to-arc", "13000", *LIMITS, "--grid-points", "1000"], "coarser than 0.1 rad"),
])
def test_bad_input_exits_2_with_one_line(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert message in err and err.count("\n") == 1 and err.startswith("selfmotion fastest: error:")
    assert "_speed" not in err and "loop=True" not in err and "grid_points" not in err and "allow_long" not in err


def test_huge_velocity_limits_are_no_slower_than_the_pseudoinverse(capsys, e_points):
    code, out, err = run(capsys, "--q", *e_points[0], "--to-arc", "2", "--velocity-limit", "1e9", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["time"] <= data["pseudoinverse_time"] and data["max_velocity_ratio"] == pytest.approx(1.0, abs=1e-6)


def test_help_says_what_units_and_example(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["fastest", "--help"])
    assert exit_info.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "rad/s" in text and "N m" in text and "Example: selfmotion fastest" in text

"""The command-line contract of ``kinetics`` and ``trace`` (JSON fields, files, errors)."""

import json

import numpy as np
import pytest

from selfmotion import kinetics
from selfmotion.cli import main
from selfmotion.robots.planar import paper_arm


def run(capsys, *argv):
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_kinetics_json_contract(capsys):
    code, out, err = run(capsys, "kinetics", "--robot", "planar3", "--q", "0.3", "-1.2", "1.5",
                         "--torque-limit", "300", "200", "100", "--json")
    assert code == 0, err
    data = json.loads(out)
    for key in ("null_vector", "curvature", "radius_of_curvature", "torque_inertial", "torque_coriolis",
                "torque_gravity", "sustaining_torque", "indicator", "homogeneous_acceleration", "slowed_direction",
                "max_speed"):
        assert key in data
    assert set(data["max_speed"]) >= {"torque", "torque_without_gravity", "velocity", "overall"}
    assert data["max_speed"]["velocity"] is None
    expected = kinetics(paper_arm(), [0.3, -1.2, 1.5])
    np.testing.assert_allclose(data["sustaining_torque"], expected.sustaining_torque, rtol=1e-12)
    assert data["slowed_direction"] == expected.slowed_direction


def test_kinetics_table_and_degrees(capsys):
    code, out, _ = run(capsys, "kinetics", "--q", "30", "-60", "90", "--degrees")
    assert code == 0 and "sustaining torque" in out and "no limits given" in out
    # --degrees converts: the same table as the angles given in rad, and not the table of 30, -60, 90 rad.
    radians = [repr(float(v)) for v in np.radians([30.0, -60.0, 90.0])]
    assert run(capsys, "kinetics", "--q", *radians)[1] == out
    assert run(capsys, "kinetics", "--q", "30", "-60", "90")[1] != out
    code, out, _ = run(capsys, "kinetics", "--q", "30", "-60", "90", "--degrees", "--json")
    data = json.loads(out)
    np.testing.assert_allclose(data["q"], np.radians([30.0, -60.0, 90.0]), rtol=0, atol=1e-15)
    expected = kinetics(paper_arm(), np.radians([30.0, -60.0, 90.0]))
    np.testing.assert_allclose(data["sustaining_torque"], expected.sustaining_torque, rtol=1e-12)


def test_trace_json_csv_and_plot(capsys, tmp_path):
    csv_file, png = tmp_path / "curve.csv", tmp_path / "fig4.png"
    code, out, err = run(capsys, "trace", "--target", "2", "0", "--json", "--csv", str(csv_file), "--plot", str(png))
    assert code == 0, err
    data = json.loads(out)
    for key in ("closed", "length", "samples", "max_task_error", "curvature_min", "curvature_max",
                "sustaining_torque_norm_min", "sustaining_torque_norm_max", "inertial_torque_norm_min",
                "inertial_torque_norm_max", "loop_integral", "stable_points", "unstable_points", "curvature_extrema"):
        assert key in data
    assert data["closed"] and data["max_task_error"] < 1e-9
    assert all({"arc_length", "q"} <= set(p) for p in data["stable_points"] + data["unstable_points"])
    rows = csv_file.read_text().splitlines()
    assert len(rows) == data["samples"] + 1 and rows[0].startswith("arc_length,q1,q2,q3")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_trace_with_several_curves_lists_them(capsys):
    code, out, _ = run(capsys, "trace", "--target", "0.5", "0", "--json")
    assert code == 0
    assert len(json.loads(out)["curves"]) == 2


@pytest.mark.parametrize("argv, message", [
    (["kinetics", "--robot", "planar3", "--q", "1", "2"], "3 joints"),
    (["kinetics", "--robot", "no-such-robot", "--q", "1", "2", "3"], "unknown robot"),
    (["kinetics", "--robot", "planar3", "--q", "0", "0", "0"], "singular"),
    (["kinetics", "--robot", "planar3", "--q", "nan", "0", "0"], "NaN"),
    (["trace", "--robot", "planar3", "--target", "3.5", "0"], "reaches the target"),
    (["trace", "--robot", "planar3", "--q", "0", "0", "0"], "singular"),
    (["trace", "--robot", "planar3", "--target", "1", "2", "3"], "needs 2 values"),
    (["kinetics", "--robot", "/no/such/file.urdf", "--q", "1"], "urdf"),
    (["trace", "--target", "2", "0", "--csv", "/proc/forbidden/x.csv"], "cannot write"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv, message):
    code, out, err = run(capsys, *argv)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and message.lower() in lines[0].lower(), err
    assert "Traceback" not in err


def test_help_has_units_and_an_example(capsys):
    for command in ("kinetics", "trace"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        out = capsys.readouterr().out
        assert "Example: selfmotion" in out and "rad" in out


def test_kinetics_for_redundancy_two_reports_the_most_unstable_direction(capsys):
    from selfmotion.pointwise.directions import most_unstable_direction
    from selfmotion.robots.planar import uniform_planar_arm

    code, out, err = run(capsys, "kinetics", "--robot", "planar4", "--q", "0.4", "-0.9", "1.1", "0.7", "--json")
    assert code == 0, err
    data = json.loads(out)
    assert data["redundancy"] == 2
    expected = most_unstable_direction(uniform_planar_arm(4), [0.4, -0.9, 1.1, 0.7])
    assert np.isclose(data["most_unstable"]["growth_rate"], expected.rate, rtol=1e-10)
    assert np.isclose(data["most_stable"]["growth_rate"], -expected.rate, rtol=1e-10)
    # The same quantity as k of the r = 1 output: speed_decay_rate = -growth_rate.
    assert np.isclose(data["most_unstable"]["speed_decay_rate"], -expected.rate, rtol=1e-10)
    assert np.isclose(data["most_stable"]["speed_decay_rate"], expected.rate, rtol=1e-10)


NO_INERTIA_URDF = """<robot name="r"><link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" effort="10" velocity="1"/></joint>
<joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" effort="10" velocity="1"/></joint></robot>"""


@pytest.mark.parametrize("argv, message", [
    (["kinetics", "--robot", "pandaa", "--q", "0", "0", "0", "0", "0", "0", "0"], "did you mean panda"),
    (["kinetics", "--robot", "panda", "--q", "0", "-0.5", "0", "-2", "0", "1.5"], "panda has 7 joints"),
    (["trace", "--robot", "panda", "--target", "3", "0", "0", "0", "0", "0"], "reaches the target"),
    (["simulate", "--robot", "planar3", "--q", "0", "0", "0", "--speed", "1"], "singular"),
    (["paper", "--out", "/proc/selfmotion-no/out"], "choose a writable path"),
])
def test_a_new_users_mistakes_get_one_clear_line(capsys, argv, message):
    code, _, err = run(capsys, *argv)
    assert code == 2 and len(err.strip().splitlines()) == 1
    assert message in err.lower(), err


def test_a_urdf_without_inertias_is_refused_clearly(capsys, tmp_path):
    path = tmp_path / "no_inertia.urdf"
    path.write_text(NO_INERTIA_URDF)
    code, _, err = run(capsys, "kinetics", "--robot", str(path), "--task", "position", "--q", "0.1", "0.2", "0.3")
    assert code == 2 and "inertial" in err and len(err.strip().splitlines()) == 1


@pytest.mark.slow
def test_trace_scheme_gives_the_speed_law_table_and_summary(capsys):
    """``trace --scheme``: torque minimization's a2 is -k of the curve (the paper's law)."""
    assert main(["trace", "--target", "2", "0", "--scheme", "torque-min", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    law = data["speed_law"]
    table = np.asarray(law["table"])
    assert law["columns"][:4] == ["arc_length", "a0_plus", "a1_plus", "a2_plus"] and table.shape == (data["samples"], 7)
    assert law["summary"]["quadratic"] is True
    from selfmotion import trace

    curve = trace(paper_arm(), target=[2.0, 0.0])
    curve = curve[0] if isinstance(curve, list) else curve
    np.testing.assert_allclose(table[:, 3], -curve.kinetics.speed_decay_rate, atol=1e-9)
    assert main(["trace", "--target", "2", "0", "--scheme", "pd"]) == 2


@pytest.mark.parametrize("values", [["-1e-3", "0.5", "0.2"], ["-1E-3", "-.5", "-2.0e+0"], ["1e-3", "-5e-1", "-2"]])
def test_negative_numbers_in_any_notation_are_values(capsys, values):
    """``--q -1e-3 ...`` was "expected at least one argument" (issue 18, item 6): every number the tool prints parses."""
    code, out, err = run(capsys, "kinetics", "--robot", "planar3", "--q", *values, "--json")
    assert code == 0, err
    assert json.loads(out)["q"] == pytest.approx([float(v) for v in values], rel=1e-15)


def test_negative_numbers_after_other_options_and_limits(capsys):
    code, _, err = run(capsys, "fastest", "--q", "-1e-1", "0.5", "-2.0", "--to-arc", "1e-1", "--torque-limit", "3e1",
                       "--start-speed", "0", "--json")
    assert code == 0, err
    code, _, err = run(capsys, "kinetics", "--q", "-inf", "0", "0")
    assert code == 2 and "NaN or infinite" in err

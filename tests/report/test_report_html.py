"""The interactive HTML report: self-contained page, marker labels and values, linked panels.

Values in the page are checked against direct, independent evaluations
(``selfmotion.kinetics`` at the marker's configuration, the curve's own
samples), not against the report's own helpers.
"""

from __future__ import annotations

import base64
import json
import re
import subprocess
import sys
from html.parser import HTMLParser

import numpy as np
import pytest
from hypothesis import given, strategies as st

pytest.importorskip("plotly", reason="the HTML report needs Plotly: pip install plotly")

from selfmotion import kinetics, simulate, trace, trace_all  # noqa: E402
from selfmotion.cli import main  # noqa: E402
from selfmotion.errors import InvalidInputError  # noqa: E402
from selfmotion.kinematics.linalg import singularity_measure  # noqa: E402
from selfmotion.report import (  # noqa: E402
    LEGEND_TOWARD_MINUS, LEGEND_TOWARD_PLUS, build_html_report, report_markers, series_at, write_html_report,
)
from selfmotion.styles import DIRECTION_COLORS  # noqa: E402
from selfmotion.simulation.run import initial_self_motion  # noqa: E402


@pytest.fixture(scope="module")
def far(arm):
    """The paper's Fig. 4 curve (tip at x = 2 m): A..D', E1..E4, F1..F4, no singular point."""
    return trace(arm, target=[2.0, 0.0])


@pytest.fixture(scope="module")
def through_singular(arm):
    """The x = 1 m curves: they meet at the three internal singular configurations S1..S3."""
    return trace_all(arm, [1.0, 0.0])


@pytest.fixture(scope="module")
def runs(arm, far):
    q0 = far.stable_points[0].q
    return {f"Fig. 6: from E1 ({d}u)": [simulate(arm, q0, initial_self_motion(arm, q0, 1.0, d), scheme,
                                                  duration=1.0, samples=41)
                                         for scheme in ("pseudoinverse", "torque-min")] for d in "+-"}


@pytest.fixture(scope="module")
def page(tmp_path_factory, far, through_singular, runs):
    path = tmp_path_factory.mktemp("report") / "report.html"
    written = write_html_report(path, [far, *through_singular], fig4_curve=far, simulations=runs, title="test report")
    assert written == path
    return path.read_text(encoding="utf-8")


def payload(text: str) -> dict:
    match = re.search(r'<script type="application/json" id="selfmotion-data">(.*?)</script>', text, re.S)
    assert match, "the page has no data block"
    return json.loads(match.group(1))


def decoded(value):
    """Plotly's JSON with its base64 typed arrays ({"dtype", "bdata"[, "shape"]}) turned back into lists."""
    if isinstance(value, dict) and set(value) >= {"dtype", "bdata"}:
        array = np.frombuffer(base64.b64decode(value["bdata"]), dtype=np.dtype(value["dtype"]))
        if "shape" in value:
            array = array.reshape([int(v) for v in str(value["shape"]).split(",")])
        return array.tolist()
    if isinstance(value, dict):
        return {key: decoded(item) for key, item in value.items()}
    if isinstance(value, list):
        return [decoded(item) for item in value]
    return value


def figures(text: str) -> dict[str, dict]:
    """Every figure the page draws: the data and layout of each ``Plotly.newPlot("id", data, layout, ...)`` call."""
    found, decoder = {}, json.JSONDecoder()
    for match in re.finditer(r'Plotly\.newPlot\(\s*"([-\w]+)",\s*', text):
        data, end = decoder.raw_decode(text, match.end())
        layout, _ = decoder.raw_decode(text, end + re.match(r"\s*,\s*", text[end:]).end())
        found[match.group(1)] = {"data": decoded(data), "layout": decoded(layout)}
    return found


def traces(text: str, figure: str = "joint-space") -> list[dict]:
    return figures(text)[figure]["data"]


def marker_hover(text: str, label: str, curve_name: str | None = None) -> str:
    for trace_ in traces(text):
        meta = trace_.get("meta") or {}
        if meta.get("role") != "markers":
            continue
        for name, hover in zip(meta["labels"], trace_["hovertext"]):
            if name == label and (curve_name is None or curve_name in hover):
                return hover
    raise AssertionError(f"no marker {label!r} in the page")


def number_after(hover: str, key: str) -> float:
    match = re.search(re.escape(key) + r"\s*=\s*([-+0-9.eE]+)", hover)
    assert match, f"{key!r} not in hover text {hover!r}"
    return float(match.group(1))


def wrapped_degrees(q) -> np.ndarray:
    """Independent of the report: angles to (-180, 180] deg."""
    d = np.degrees(np.asarray(q, dtype=float))
    return 180.0 - np.mod(180.0 - d, 360.0)


class _Tags(HTMLParser):
    def __init__(self):
        super().__init__()
        self.references: list[tuple[str, str, str]] = []
        self.scripts = 0

    def handle_starttag(self, tag, attrs):
        self.scripts += tag == "script"
        for name, value in attrs:
            if name in ("src", "href", "srcset", "data") and value:
                self.references.append((tag, name, value))


def test_page_is_one_self_contained_file(page, tmp_path):
    tags = _Tags()
    tags.feed(page)
    assert tags.references == [], f"the page loads other files: {tags.references}"
    assert "plotly.js v" in page and len(page) > 3_000_000  # the bundle itself, not a link to it
    assert re.search(r"<script[^>]*\bsrc\s*=", page) is None
    assert "Plotly.newPlot" in page
    assert len(re.findall(r"plotly\.js v\d", page)) == 1  # one copy of the bundle, however many figures
    assert set(figures(page)) == {"joint-space", "fig4", "simulation-1", "simulation-2"}
    assert payload(page)["figures"] == ["joint-space", "fig4", "simulation-1", "simulation-2"]
    assert [p.name for p in tmp_path.iterdir()] == []  # nothing else written (atomic write cleans up)


def test_every_landmark_has_a_labelled_marker(page, far, through_singular):
    data = traces(page)
    labels = {label for t in data if (t.get("meta") or {}).get("role") == "markers" for label in t["meta"]["labels"]}
    expected = {m.label for m in far.curvature_extrema + far.stable_points + far.unstable_points}
    assert expected <= labels
    assert {"A", "B", "C", "D", "A'", "D'", "E1", "E4", "F1", "F4"} <= expected
    assert {"S1", "S2", "S3"} <= labels and "S4" not in labels
    names = {t["name"] for t in data}
    assert LEGEND_TOWARD_PLUS in names and LEGEND_TOWARD_MINUS in names


def test_marker_hover_shows_q_arc_length_and_the_kinetics_there(page, arm, far):
    for mark in far.curvature_extrema + far.stable_points + far.unstable_points:
        hover = marker_hover(page, mark.label, "(2, 0) m")
        assert f"<b>{mark.label}</b>" in hover
        degrees = ", ".join(f"{v:.2f}°" for v in wrapped_degrees(mark.q) + 0.0)
        assert f"q = ({degrees})" in hover.replace("-0.00°", "0.00°")
        radians = [float(v) for v in re.search(r"q = \(([^)]*)\) rad", hover).group(1).split(",")]
        np.testing.assert_allclose(radians, np.radians(wrapped_degrees(mark.q)), atol=6e-5)
        assert number_after(hover, "σ") == pytest.approx(mark.arc_length, abs=6e-5)
        direct = kinetics(arm, mark.q)  # no singular point on this curve: u along travel = the convention's u
        kappa = float(np.linalg.norm(direct.curvature))
        assert number_after(hover, "|κ|") == pytest.approx(kappa, rel=1e-3)
        assert number_after(hover, "ρ") == pytest.approx(1.0 / kappa, rel=1e-3)
        assert number_after(hover, "|t|") == pytest.approx(float(np.linalg.norm(direct.sustaining_torque)), rel=1e-3)
        assert number_after(hover, "k") == pytest.approx(float(direct.speed_decay_rate), rel=1e-3, abs=1e-5)
        if abs(direct.speed_decay_rate) > 1e-3:
            assert f"slowed direction: {direct.slowed_direction}u" in hover


def test_singular_points_are_three_distinct_singular_configurations(page, arm):
    configurations = []
    for label in ("S1", "S2", "S3"):
        hover = marker_hover(page, label)
        q = np.array([float(v) for v in re.search(r"q = \(([^)]*)\) rad", hover).group(1).split(",")])
        assert singularity_measure(arm.jacobian(q)) < 1e-3
        np.testing.assert_allclose(arm.task(q), [1.0, 0.0], atol=5e-4)  # q shown to 1e-4 rad
        assert "ρ → 0" in hover
        configurations.append(q)
    for i in range(3):
        for j in range(i):
            gap = np.angle(np.exp(1j * (configurations[i] - configurations[j])))
            assert np.max(np.abs(gap)) > 0.5


def test_lines_never_jump_across_the_cube_and_are_coloured_by_the_sign_of_k(arm, tmp_path):
    curves = trace_all(arm, [0.5, 0.0])
    text = build_html_report(curves)
    drawn = 0
    for line in (t for t in traces(text) if (t.get("meta") or {}).get("role") == "curve"):
        curve = curves[line["meta"]["curve"]]
        points = np.array([[np.nan if v is None else v for v in axis] for axis in (line["x"], line["y"], line["z"])]).T
        for a, b, ca, cb in zip(points[:-1], points[1:], line["customdata"][:-1], line["customdata"][1:]):
            if np.isnan(a).any() or np.isnan(b).any():
                continue
            assert np.max(np.abs(b - a)) < 30.0  # neighbouring samples: never a chord across the cube
            i, j = (int(np.searchsorted(curve.arc_length, c[1])) for c in (ca, cb))
            assert j == i + 1 and np.isclose(curve.arc_length[i], ca[1])
            k = curve.kinetics.speed_decay_rate
            assert line["line"]["color"] == DIRECTION_COLORS[bool(0.5 * (k[i] + k[j]) < 0.0)]
            np.testing.assert_allclose(a, wrapped_degrees(curve.q[i]), atol=1e-9)
            drawn += 1
    jumps = sum(int(np.sum(np.any(np.abs(np.diff(wrapped_degrees(c.q), axis=0)) > 180.0, axis=1))) for c in curves)
    assert jumps >= 2  # the x = 0.5 m curves do wrap round
    assert drawn == sum(c.samples - 1 for c in curves) - jumps  # every other segment is drawn, once


def test_fig4_panels_hold_the_curve_kinetics_and_the_link_data(page, far):
    data = payload(page)
    fig4 = figures(page)["fig4"]
    lines = [t for t in fig4["data"] if t["mode"] == "lines"]
    kin = far.kinetics
    expected = [np.linalg.norm(kin.curvature, axis=1), np.linalg.norm(kin.torque_inertial, axis=1),
                np.linalg.norm(kin.torque_at(1.0), axis=1)]
    assert len(lines) == 3
    for line, values in zip(lines, expected):
        np.testing.assert_allclose(line["x"], far.arc_length, rtol=1e-15)
        np.testing.assert_allclose(line["y"], values, rtol=1e-12)
    shapes = fig4["layout"]["shapes"]
    np.testing.assert_allclose([s["x0"] for s in shapes[:-1]], [m.arc_length for m in far.curvature_extrema])
    link = data["links"]["fig4"]
    np.testing.assert_allclose(link["points"], wrapped_degrees(far.q), atol=1e-9)
    np.testing.assert_allclose(link["arc_length"], far.arc_length)


def test_simulation_panels_one_line_per_scheme_with_the_run_series(page, runs):
    data, drawn = payload(page), figures(page)
    for number, (name, results) in enumerate(runs.items()):
        figure = drawn[f"simulation-{number + 1}"]
        assert figure["layout"]["title"]["text"] == name
        lines = [t for t in figure["data"] if (t.get("meta") or {}).get("role") == "simulation"]
        assert len(lines) == 2 * len(results)
        for line in lines:
            result = results[line["meta"]["run"]]
            series = result.speed if line["yaxis"] == "y" else result.torque_norm
            np.testing.assert_allclose(line["x"], result.t)
            np.testing.assert_allclose(line["y"], series)
        link = data["links"]["simulations"][number]
        np.testing.assert_allclose(link["runs"][1]["points"], wrapped_degrees(results[1].q), atol=1e-9)


def test_bad_input_is_refused_with_a_clear_error(far, tmp_path, arm):
    with pytest.raises(InvalidInputError, match="at least one"):
        write_html_report(tmp_path / "r.html", [])
    with pytest.raises(InvalidInputError, match="SelfMotionCurve"):
        write_html_report(tmp_path / "r.html", [np.zeros((3, 3))])
    with pytest.raises(InvalidInputError, match="joints"):
        write_html_report(tmp_path / "r.html", far, joints=(0, 1, 1))
    with pytest.raises(InvalidInputError, match="one per curve"):
        write_html_report(tmp_path / "r.html", far, curve_names=["a", "b"])
    with pytest.raises(InvalidInputError, match="SimulationResult"):
        write_html_report(tmp_path / "r.html", far, simulations={"x": []})
    boundary = trace(arm, target=[3.0, 0.0])  # full reach: a single point
    with pytest.raises(InvalidInputError, match="single point"):
        write_html_report(tmp_path / "r.html", far, fig4_curve=boundary)
    assert list(tmp_path.iterdir()) == []


def test_trace_command_writes_the_report(tmp_path, capsys):
    path = tmp_path / "trace.html"
    assert main(["trace", "--target", "2", "0", "--html", str(path)]) == 0
    text = path.read_text(encoding="utf-8")
    assert "selfmotion trace" in text and "E1" in text
    assert "fig4" in figures(text) and "fig4" in payload(text)["figures"]
    assert "curvature extremes" in capsys.readouterr().out  # the usual summary still printed


def test_marker_values_come_from_the_curve_spline(far, arm):
    markers = {m.label: m for m in report_markers(far)}
    for mark in far.curvature_extrema:
        shown = markers[mark.label]
        assert shown.curvature_norm == mark.value  # the tracer's refined extreme, not a resampled one
        kappa = series_at(far, np.linalg.norm(far.kinetics.curvature, axis=1), mark.arc_length)
        assert float(kappa) == pytest.approx(mark.value, rel=1e-10)  # the same spline the landmark is a root of
    for mark in far.stable_points + far.unstable_points:
        shown = markers[mark.label]
        assert shown.speed_decay_rate == 0.0 and shown.slowed_direction == ""  # E/F are the roots of k
        assert abs(float(series_at(far, far.kinetics.speed_decay_rate, mark.arc_length))) < 1e-9
        assert shown.value == mark.value  # dk/dsigma there
        direct = kinetics(arm, mark.q)
        assert shown.curvature_norm == pytest.approx(float(np.linalg.norm(direct.curvature)), rel=1e-4)
        assert shown.sustaining_torque_norm == pytest.approx(float(np.linalg.norm(direct.sustaining_torque)), rel=1e-4)


@given(st.floats(0.0, 1.0), st.integers(1, 3))
def test_series_spline_is_periodic_and_exact_for_a_periodic_series(far, where, harmonic):
    # A closed curve: the spline of a smooth periodic series is periodic, and close to it in between samples.
    assert far.closed
    phase = 2 * np.pi * harmonic * far.arc_length / far.length
    sigma = where * far.length
    np.testing.assert_allclose(series_at(far, np.cos(phase), far.arc_length), np.cos(phase), atol=1e-12)
    assert float(series_at(far, np.cos(phase), sigma)) == pytest.approx(
        np.cos(2 * np.pi * harmonic * sigma / far.length), abs=1e-5)
    assert float(series_at(far, np.sin(phase), 0.0)) == pytest.approx(float(series_at(far, np.sin(phase), far.length)),
                                                                      abs=1e-12)


@pytest.mark.slow
def test_importing_the_report_does_not_import_matplotlib():
    code = ("import sys, selfmotion.report, selfmotion.styles; "
            "assert 'matplotlib' not in sys.modules, sorted(m for m in sys.modules if m.startswith('matplotlib'))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_page_assets_are_package_data():
    from importlib import resources

    folder = resources.files("selfmotion.report").joinpath("assets")
    for name in ("page.html", "report.css", "report.js", "links.js", "robot_links.js"):
        assert folder.joinpath(name).read_text(encoding="utf-8").strip()


def test_page_assembly_takes_more_figures_and_scripts():
    import plotly.graph_objects as go

    from selfmotion.report import PageFigure, Section, render_page

    first = PageFigure("first", go.Figure(go.Scatter(x=[0.0, 1.0], y=[2.0, 3.0])))
    second = PageFigure("second", go.Figure(go.Bar(x=["a"], y=[1.0])))
    text = render_page("a <page>", [Section("one & two", "<p>intro</p>", (first,)), Section(figures=(second,))],
                       {"extra": [1, 2]}, scripts=("window.extraScript = 1;",))
    assert "<title>a &lt;page&gt;</title>" in text and "<h2>one &amp; two</h2>" in text
    assert payload(text) == {"extra": [1, 2], "figures": ["first", "second"]}
    drawn = figures(text)
    assert drawn["first"]["data"][0]["y"] == [2.0, 3.0] and drawn["second"]["data"][0]["type"] == "bar"
    assert len(re.findall(r"plotly\.js v\d", text)) == 1
    assert text.index("window.selfmotionReport = report") < text.index("window.extraScript = 1;") < text.index("Plotly.newPlot")
    with pytest.raises(ValueError, match="unique"):
        render_page("t", [Section(figures=(first, first))], {})


# -- robot views -------------------------------------------------------------------------------


def mount_payload(text: str, div_id: str) -> dict:
    """The payload the page mounts the robot view ``div_id`` with (``selfmotionRobotView.mount(id, {...})``)."""
    match = re.search(r"selfmotionRobotView\.mount\(" + re.escape(json.dumps(div_id)) + r",\s*", text)
    assert match, f"the page does not mount {div_id}"
    return json.JSONDecoder().raw_decode(text, match.end())[0]


def poses(view: dict) -> np.ndarray:
    flat = np.frombuffer(base64.b64decode(view["poses"]), dtype="<f8")
    return flat.reshape(view["frames"], view["bodies"], 12)


@pytest.fixture(scope="module")
def robot_page(far, runs, arm):
    from selfmotion.report import RobotMotion

    name = next(iter(runs))
    return build_html_report([far], fig4_curve=far, simulations=runs,
                             robots=[RobotMotion(curve=far), RobotMotion(simulation=(name, 1), arm=arm)])


def test_robot_views_follow_the_curve_and_the_run_with_their_link_data(robot_page, far, runs, arm):
    links = payload(robot_page)["links"]["robots"]
    assert [link["id"] for link in links] == ["robot-1", "robot-2"]
    assert payload(robot_page)["figures"][:3] == ["joint-space", "robot-1", "robot-2"]
    curve_link, run_link = links
    assert curve_link["curve"] == 0 and curve_link["fig4"] is True and curve_link["axis"] == "arc"
    rows = np.array(curve_link["rows"])
    assert rows[0] == 0 and rows[-1] == far.samples - 1 and np.all(np.diff(rows) > 0)
    np.testing.assert_array_equal(curve_link["values"], far.arc_length[rows])
    np.testing.assert_allclose(curve_link["points"], wrapped_degrees(far.q[rows]), atol=1e-9)
    result = next(iter(runs.values()))[1]
    assert run_link["panel"] == "simulation-1" and run_link["run"] == 1 and run_link["axis"] == "time"
    np.testing.assert_array_equal(run_link["values"], result.t[run_link["rows"]])
    np.testing.assert_allclose(run_link["points"], wrapped_degrees(result.q[run_link["rows"]]), atol=1e-9)
    # the drawn arm: every frame's joint origins and tip from the page equal the arm's own kinematics
    for link, q in ((curve_link, far.q), (run_link, result.q)):
        view = mount_payload(robot_page, link["id"])
        assert view["samples"] == link["rows"]
        placed = poses(view)
        expected = arm.link_positions(q[link["rows"]])  # base, joints, tip (F, n + 1, 2)
        np.testing.assert_allclose(placed[:, 1:, 9:11], expected[:, :-1], atol=1e-12)
        offset = np.array(view["tip"]["offset"]).reshape(4, 4)
        rotation, origin = placed[:, -1, :9].reshape(-1, 3, 3), placed[:, -1, 9:]
        np.testing.assert_allclose((rotation @ offset[:3, 3] + origin)[:, :2], arm.task(q[link["rows"]]), atol=1e-12)


def test_robot_views_are_coloured_by_the_sign_of_k_or_by_torque_against_the_limits(far, runs, arm, tmp_path):
    from selfmotion.report import RobotMotion
    from selfmotion.robot_view.figure import K_COLORS

    view = mount_payload(build_html_report(far, robots=[RobotMotion(curve=far)]), "robot-1")
    k = far.kinetics.speed_decay_rate[view["samples"]]
    assert view["palette"] == list(K_COLORS)
    np.testing.assert_array_equal(np.array(view["colors"])[:, 0], np.where(k > 0, 0, np.where(k < 0, 1, 2)))
    limited = arm.with_limits(effort=5.0)
    curve = trace(limited, target=[2.0, 0.0])
    view = mount_payload(build_html_report(curve, robots=[RobotMotion(curve=curve)]), "robot-1")
    torque = np.abs(curve.kinetics.torque_at(1.0)[view["samples"]]) / 5.0
    levels = np.array(view["colors"])[:, :3]
    np.testing.assert_array_equal(levels, np.round(np.clip(torque, 0, 1) * (len(view["palette"]) - 1)))
    assert len(set(levels.ravel().tolist())) > 5  # the torque varies along the curve


def test_simulation_panels_have_a_hidden_cursor_line(page):
    for name in ("simulation-1", "simulation-2"):
        shape = figures(page)[name]["layout"]["shapes"][-1]
        assert shape["visible"] is False and shape["xref"] == "x" and shape["yref"] == "paper"


def test_a_page_of_simulations_only_draws_their_joint_space_paths(runs, arm):
    from selfmotion.report import RobotMotion

    name = next(iter(runs))
    text = build_html_report([], simulations={name: runs[name]},
                             robots=[RobotMotion(simulation=(name, i), arm=arm) for i in range(2)])
    paths = [t for t in traces(text) if (t.get("meta") or {}).get("role") == "path"]
    assert len(paths) == 2
    for path, result in zip(paths, runs[name]):
        points = np.array([p for p in zip(path["x"], path["y"], path["z"]) if p[0] is not None], dtype=float)
        np.testing.assert_allclose(points, wrapped_degrees(result.q), atol=1e-9)
    assert "Simulated paths in joint space" in text and "Marked points" not in text
    assert [link["id"] for link in payload(text)["links"]["robots"]] == ["robot-1", "robot-2"]


def test_robot_views_refuse_what_they_cannot_follow(far, runs, arm, through_singular):
    from selfmotion.report import RobotMotion

    name = next(iter(runs))
    cases = [(RobotMotion(), "either curve"), (RobotMotion(curve=far, simulation=(name, 0)), "either curve"),
             (RobotMotion(curve=through_singular[0]), "one of the report's curves"),
             (RobotMotion(simulation=("nope", 0), arm=arm), "names no run"),
             (RobotMotion(simulation=(name, 5), arm=arm), "names no run"),
             (RobotMotion(simulation=(name, 0)), "needs its arm")]
    for motion, message in cases:
        with pytest.raises(InvalidInputError, match=message):
            build_html_report(far, simulations=runs, robots=[motion])


def test_trace_command_page_has_a_robot_view_per_moving_curve(tmp_path):
    path = tmp_path / "trace.html"
    assert main(["trace", "--target", "1.5", "0", "--html", str(path)]) == 0
    text = path.read_text(encoding="utf-8")
    ids = [link["id"] for link in payload(text)["links"]["robots"]]
    assert len(ids) >= 1 and all(figures(text)[i]["data"] for i in ids)
    assert text.count("selfmotionRobotView.mount(") == len(ids)


def test_a_urdf_arm_without_meshes_says_so_on_the_report_page(arm, far):
    """The capsule fallback is said in the robot section's notes (not only inside the figure); the arm drawn is
    the URDF twin of the paper's arm (no visuals), along the planar curve, placed by Pinocchio."""
    from selfmotion.report import RobotMotion
    from selfmotion.robots.planar_urdf import planar_urdf
    from selfmotion.robots.urdf import UrdfArm

    twin = UrdfArm.from_xml(planar_urdf(arm), tip="tip", task="position")
    text = build_html_report(far, robots=[RobotMotion(curve=far, arm=twin)])
    notes = re.search(r"<ul class='robot-view-notes'>(.*?)</ul>", text, re.S)
    assert notes and "no visual mesh moves with joint(s) joint1, joint2, joint3" in notes.group(1)
    view = mount_payload(text, "robot-1")
    placed = poses(view)
    offset = np.array(view["tip"]["offset"]).reshape(4, 4)
    tips = placed[:, -1, :9].reshape(-1, 3, 3) @ offset[:3, 3] + placed[:, -1, 9:]
    assert view["dims"] == 3
    np.testing.assert_allclose(tips[:, :2], arm.task(far.q[view["samples"]]), atol=1e-9)

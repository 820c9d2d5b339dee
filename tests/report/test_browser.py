"""The HTML report in a real headless browser: Debian's Chromium, driven by Playwright.

The page is opened from a file:// URL with every other request blocked (it
must work offline), then: no console errors; the WebGL 3D plot is drawn in
both direction colours; moving the mouse onto a marker (its screen position
projected with Plotly's own camera matrices) shows its label, q and kinetics;
hovering a 2D panel moves the 3D cursor to the configuration of that point,
and hovering the curve in 3D moves the Fig. 4 cursor line.

Without Chromium or Playwright the tests are skipped, saying how to install
them; with ``SELFMOTION_REQUIRE_BROWSER=1`` (CI) they fail instead.
``SELFMOTION_CHROMIUM`` overrides the browser path; ``SELFMOTION_SCREENSHOT_DIR``
keeps the screenshots.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from helpers import OfflinePage, open_offline
from selfmotion import simulate, trace, trace_all
from selfmotion.styles import DIRECTION_COLORS
from selfmotion.simulation.run import initial_self_motion

# A real browser per page (3-35 s each, some fixtures chosen at run time, so the conftest's marking by the
# chromium fixture does not see them all): the whole module is slow.
pytestmark = pytest.mark.slow

# Screen position (viewport px) of a joint-space point (deg), from Plotly's gl3d camera: the same
# projection Plotly uses to place its hover labels (model, view, projection matrices; data scaled by dataScale).
PROJECT = """(point) => {
  const gd = document.getElementById('joint-space');
  const scene = gd._fullLayout.scene._scene, camera = scene.glplot.cameraParams, scale = scene.dataScale;
  const apply = (m, v) => { const r = [0, 0, 0, 0]; for (let i = 0; i < 4; i++) for (let k = 0; k < 4; k++) r[k] += m[4 * i + k] * v[i]; return r; };
  const p = apply(camera.projection, apply(camera.view, apply(camera.model,
      [point[0] * scale[0], point[1] * scale[1], point[2] * scale[2], 1])));
  const box = scene.container.getBoundingClientRect();
  return [box.left + (0.5 + 0.5 * p[0] / p[3]) * box.width, box.top + (0.5 - 0.5 * p[1] / p[3]) * box.height];
}"""

HOVER_TEXT = "() => Array.from(document.querySelectorAll('#joint-space .hovertext')).map(e => e.textContent).join(' | ')"


def wrapped_degrees(q) -> np.ndarray:
    # The report's own wrap: an angle within round-off of -180 degrees is drawn at +180.
    from selfmotion.styles import wrap_degrees

    return wrap_degrees(q)


def degrees_text(q) -> str:
    return "q = (" + ", ".join(f"{round(v, 2) + 0.0:.2f}°" for v in wrapped_degrees(q)) + ")"




@pytest.fixture(scope="module")
def curves(arm):
    far = trace(arm, target=[2.0, 0.0])
    return far, trace_all(arm, [1.0, 0.0])


@pytest.fixture(scope="module")
def report(tmp_path_factory, arm, curves):
    from selfmotion.report import write_html_report

    far, through_singular = curves
    q0 = far.stable_points[0].q
    runs = {"Fig. 6: from E1 (+u)": [simulate(arm, q0, initial_self_motion(arm, q0, 1.0, "+"), scheme,
                                              duration=1.0, samples=41) for scheme in ("pseudoinverse", "torque-min")]}
    path = tmp_path_factory.mktemp("browser") / "report.html"
    write_html_report(path, [far, *through_singular], fig4_curve=far, simulations=runs)
    return path, runs


@pytest.fixture(scope="module")
def loaded(chromium, report):
    path, _ = report
    page = open_page(chromium, path, timeout=30_000)
    yield page
    page.page.context.close()


def hover_3d(page, point_deg, predicate: str, arg, timeout: float = 4000) -> None:
    """Move the mouse onto a joint-space point and wait until ``predicate(arg)`` holds in the page."""
    page.locator("#joint-space").scroll_into_view_if_needed()
    x, y = page.evaluate(PROJECT, [float(v) for v in point_deg])
    page.mouse.move(5, 5)
    page.mouse.move(x, y, steps=3)
    page.wait_for_function(predicate, arg=arg, timeout=timeout)


def test_page_loads_offline_without_console_errors(loaded):
    assert loaded.errors == []
    assert [text for kind, text in loaded.console if kind == "error"] == []
    assert loaded.blocked == [], "the page asked the network for something"
    assert loaded.page.evaluate("window.selfmotionReport.errors") == []
    assert loaded.page.evaluate("typeof Plotly") == "object"


def test_3d_plot_renders_both_direction_colours(loaded, tmp_path):
    from PIL import Image

    page = loaded.page
    page.locator("#joint-space").scroll_into_view_if_needed()
    assert page.evaluate("!!document.getElementById('joint-space')._fullLayout.scene._scene.glplot")  # WebGL up
    folder = Path(os.environ.get("SELFMOTION_SCREENSHOT_DIR", tmp_path))
    folder.mkdir(parents=True, exist_ok=True)
    shot = folder / "joint-space.png"
    page.locator("#joint-space").screenshot(path=str(shot))
    pixels = np.asarray(Image.open(shot).convert("RGB"), dtype=int)
    height, width, _ = pixels.shape
    plot_area = pixels[height // 5: -height // 8, width // 4: -width // 4]  # the scene, not the legend
    colours = {tuple(p) for p in plot_area.reshape(-1, 3)[::3]}
    assert len(colours) > 200, "the 3D plot area is (nearly) blank"
    for flag, colour in DIRECTION_COLORS.items():
        rgb = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)])
        close = np.sum(np.max(np.abs(plot_area - rgb), axis=-1) < 24)
        assert close > 300, f"too few pixels of the {'toward +u' if flag else 'toward -u'} colour {colour}: {close}"


@pytest.mark.parametrize("kind, label", [("stable", "E1"), ("curvature-max", "A"), ("unstable", "F2"),
                                         ("curvature-min", "D")])
def test_hovering_a_marker_shows_its_label_q_and_kinetics(loaded, curves, kind, label):
    far, _ = curves
    mark = next(m for m in far.curvature_extrema + far.stable_points + far.unstable_points if m.label == label)
    predicate = "label => Array.from(document.querySelectorAll('#joint-space .hovertext')).some(e => e.textContent.startsWith(label + ':'))"
    hover_3d(loaded.page, wrapped_degrees(mark.q), predicate, label)
    text = loaded.page.evaluate(HOVER_TEXT)
    assert degrees_text(mark.q) in text
    assert f"arc length σ = {mark.arc_length:.4f} rad" in text
    for key in ("|κ| = ", "ρ = ", "|t| = ", "k = ", "slowed direction"):
        assert key in text


def test_hovering_a_singular_point(loaded, curves):
    _, through_singular = curves
    point = through_singular[0].singular_points[0].q
    predicate = "() => Array.from(document.querySelectorAll('#joint-space .hovertext')).some(e => /^S[123]:/.test(e.textContent))"
    hover_3d(loaded.page, wrapped_degrees(point), predicate, None)
    text = loaded.page.evaluate(HOVER_TEXT)
    assert "singular configuration" in text and degrees_text(point) in text


def test_hovering_fig4_moves_the_3d_cursor(loaded, curves):
    far, _ = curves
    page = loaded.page
    page.locator("#fig4").scroll_into_view_if_needed()
    sigma = far.curvature_extrema[2].arc_length  # C
    x, y = page.evaluate("""(sigma) => {
        const gd = document.getElementById('fig4'), box = gd.getBoundingClientRect();
        const xa = gd._fullLayout.xaxis, ya = gd._fullLayout.yaxis;
        return [box.left + xa._offset + xa.l2p(sigma), box.top + ya._offset + 0.5 * ya._length];
    }""", sigma)
    page.mouse.move(x, y)
    page.wait_for_function("() => !!window.selfmotionReport.cursor", timeout=4000)
    cursor = np.array(page.evaluate("window.selfmotionReport.cursor"))
    hovered = page.evaluate("() => document.querySelector('#fig4 .hoverlayer').textContent")
    assert "σ = " in hovered
    shown_sigma = float(hovered.split("σ = ")[1].split(" rad")[0])
    nearest = int(np.argmin(np.abs(far.arc_length - shown_sigma)))
    assert abs(shown_sigma - sigma) < 0.1  # the mouse was at C
    np.testing.assert_allclose(cursor, wrapped_degrees(far.q[nearest]), atol=1e-6)
    drawn = page.evaluate("() => { const d = document.getElementById('joint-space').data; const c = d[d.length - 1]; return [c.x[0], c.y[0], c.z[0]]; }")
    np.testing.assert_allclose(drawn, cursor)


def test_hovering_the_curve_in_3d_moves_the_fig4_cursor(loaded, curves):
    far, _ = curves
    marks = np.array([m.arc_length for m in far.curvature_extrema + far.stable_points + far.unstable_points])
    # A sample far (in arc length) from every marker, so the curve itself is what is picked.
    gaps = np.abs(far.arc_length[:, None] - marks[None, :])
    distance = np.min(np.minimum(gaps, far.length - gaps), axis=1)  # a closed curve: sigma is periodic
    index = int(np.argmax(distance))
    hover_3d(loaded.page, wrapped_degrees(far.q[index]), "() => window.selfmotionReport.fig4Cursor !== undefined", None)
    sigma = loaded.page.evaluate("window.selfmotionReport.fig4Cursor")
    assert abs(sigma - far.arc_length[index]) < 0.15  # the picked vertex is a neighbour on screen
    shape = loaded.page.evaluate("() => { const s = document.getElementById('fig4').layout.shapes; return s[s.length - 1]; }")
    assert shape["visible"] is True and shape["x0"] == pytest.approx(sigma)
    assert "(2, 0) m" in loaded.page.evaluate(HOVER_TEXT)


def test_hovering_a_simulation_moves_the_3d_cursor(loaded, report):
    _, runs = report
    results = next(iter(runs.values()))
    page = loaded.page
    page.evaluate("() => { window.selfmotionReport.cursor = null; }")
    page.locator("#simulation-1").scroll_into_view_if_needed()
    x, y = page.evaluate("""() => {
        const gd = document.getElementById('simulation-1'), box = gd.getBoundingClientRect();
        const xa = gd._fullLayout.xaxis, ya = gd._fullLayout.yaxis;
        return [box.left + xa._offset + xa.l2p(0.5), box.top + ya._offset + 0.5 * ya._length];
    }""")
    page.mouse.move(x, y)
    page.wait_for_function("() => !!window.selfmotionReport.cursor", timeout=4000)
    cursor = np.array(page.evaluate("window.selfmotionReport.cursor"))
    candidates = [wrapped_degrees(r.q[np.argmin(np.abs(r.t - t))]) for r in results for t in r.t]
    assert min(np.max(np.abs(c - cursor)) for c in candidates) < 1e-6
    assert np.min([np.max(np.abs(wrapped_degrees(r.q[i]) - cursor)) for r in results
                   for i in np.nonzero(np.abs(r.t - 0.5) < 0.06)[0]]) < 1e-6  # at t = 0.5 s


def test_a_page_with_another_figure_and_script_runs_it_once_everything_is_drawn(chromium, tmp_path):
    """The page assembly is open to more figures and scripts (as a robot view will need)."""
    import plotly.graph_objects as go

    from selfmotion.report import PageFigure, Section, render_page

    extra = ("window.selfmotionReport.onReady(function (spec) { window.seen = spec.figures.map(function (id) {"
             " return document.getElementById(id).data.length; }); });")
    figures = (PageFigure("one", go.Figure(go.Scatter(x=[0, 1], y=[0, 1]))),
               PageFigure("two", go.Figure([go.Scatter3d(x=[0], y=[0], z=[0]), go.Scatter3d(x=[1], y=[1], z=[1])])))
    path = tmp_path / "page.html"
    path.write_text(render_page("extension", [Section("figures", "", figures)], {}, scripts=(extra,)), encoding="utf-8")
    context = chromium.new_context()
    page = context.new_page()
    errors: list[str] = []
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(path.resolve().as_uri())
    page.wait_for_function("window.selfmotionReport && window.selfmotionReport.ready", timeout=30_000)
    assert page.evaluate("window.seen") == [1, 2]
    assert errors == [] and page.evaluate("window.selfmotionReport.errors") == []
    context.close()


# -- robot views: the trace page, the paper's report.html, a Panda page ---------------------------------

TIP_RGB = np.array([255, 0, 255])  # selfmotion.robot_view.figure.TIP_COLOR


def open_page(chromium, path: Path, timeout: float = 60_000) -> OfflinePage:
    """``path`` opened offline (every non-file request blocked and recorded), once its report is ready."""
    return open_offline(chromium, path, "window.selfmotionReport && window.selfmotionReport.ready", timeout=timeout)


@pytest.fixture(scope="module")
def trace_page(chromium, tmp_path_factory, arm):
    """``selfmotion trace --target 2 0 --html``: the Fig. 4 curve, its robot view robot-1."""
    from selfmotion.cli import main

    path = tmp_path_factory.mktemp("trace-page") / "trace.html"
    assert main(["trace", "--target", "2", "0", "--html", str(path)]) == 0
    (curve,) = trace_all(arm, [2.0, 0.0])
    opened = open_page(chromium, path)
    yield opened, {"robot-1": curve.q}, curve
    opened.page.context.close()


@pytest.fixture(scope="module")
def paper_page(chromium, tmp_path_factory):
    """``selfmotion paper``'s report.html: robot-1 along the x = 2.00 m (Fig. 4) curve, robot-2 the Fig. 7 run;
    their configurations read back from the paper's own CSV files (fig4.csv, fig7.csv)."""
    import csv

    from selfmotion.cli import main

    out = tmp_path_factory.mktemp("paper-page")
    assert main(["paper", "--out", str(out), "--no-progress"]) == 0
    opened = open_page(chromium, out / "report.html")
    link = opened.page.evaluate("window.selfmotionReport.links.robots[1]")
    panel_name = opened.page.evaluate(f"document.getElementById('{link['panel']}').layout.title.text")
    direction = "+u" if "(+u)" in panel_name else "-u"
    with open(out / "fig4.csv", newline="") as stream:
        fig4 = list(csv.DictReader(stream))
    with open(out / "fig7.csv", newline="") as stream:
        fig7 = [r for r in csv.DictReader(stream) if r["direction"] == direction and r["scheme"] == "torque-min"]
    rows = {name: np.array([[float(r[f"q{i}"]) for i in (1, 2, 3)] for r in table])
            for name, table in (("robot-1", fig4), ("robot-2", fig7))}
    yield opened, rows, None
    opened.page.context.close()


PAGES = ["trace_page", pytest.param("paper_page", marks=pytest.mark.slow)]


def view_of(page, div_id: str) -> str:
    return f"selfmotionRobotView.views['{div_id}']"


def robot_shot(page, div_id: str, path: Path) -> np.ndarray:
    from PIL import Image

    page.locator(f"#{div_id}").screenshot(path=str(path))
    return np.asarray(Image.open(path).convert("RGB"), dtype=int)


def tip_pixel(pixels: np.ndarray) -> np.ndarray:
    near = np.max(np.abs(pixels - TIP_RGB), axis=-1) < 40
    assert near.sum() > 20, "the magenta tip is not drawn"
    ys, xs = np.nonzero(near)
    return np.array([xs.mean(), ys.mean()])


@pytest.mark.parametrize("which", PAGES)
def test_robot_pages_load_offline_without_console_errors(request, which):
    opened, rows, _ = request.getfixturevalue(which)
    assert opened.errors == [] and opened.blocked == []
    assert [text for kind, text in opened.console if kind == "error"] == []
    assert opened.page.evaluate("window.selfmotionReport.errors") == []
    assert sorted(opened.page.evaluate("Object.keys(selfmotionRobotView.views)")) == sorted(rows)


@pytest.mark.parametrize("which", PAGES)
def test_robot_view_kinematics_in_the_page_are_the_arms_at_every_frame(request, which, arm):
    opened, rows, _ = request.getfixturevalue(which)
    for div_id, q in rows.items():
        drawn = opened.page.evaluate("""(id) => { const v = selfmotionRobotView.views[id], out = [];
            for (let f = 0; f < v.count; f++) {
              const joints = [];
              for (let b = 1; b < v.bodies; b++) { const m = v.placement(f, b); joints.push([m[9], m[10], m[11]]); }
              out.push({tip: v.drawnTip(f), joints: joints});
            }
            return {samples: v.samples, frames: out}; }""", div_id)
        samples = np.array(drawn["samples"])
        assert len(samples) == len(drawn["frames"]) >= 2 and samples[-1] < len(q)
        tips = np.array([f["tip"] for f in drawn["frames"]])
        np.testing.assert_allclose(tips[:, :2], arm.task(q[samples]), atol=1e-9)
        np.testing.assert_allclose(tips[:, 2], 0.0, atol=1e-12)
        joints = np.array([f["joints"] for f in drawn["frames"]])
        np.testing.assert_allclose(joints[:, :, :2], arm.link_positions(q[samples])[:, :-1], atol=1e-9)


@pytest.mark.parametrize("which", PAGES)
def test_pressing_play_moves_the_arm_while_the_tip_stays_on_its_pixel(request, which, tmp_path):
    opened, rows, _ = request.getfixturevalue(which)
    page = opened.page
    folder = Path(os.environ.get("SELFMOTION_SCREENSHOT_DIR", tmp_path))
    folder.mkdir(parents=True, exist_ok=True)
    for div_id in rows:
        view = view_of(page, div_id)
        page.evaluate(f"{view}.pause(); {view}.pose(0)")
        page.locator(f"#{div_id}").scroll_into_view_if_needed()
        before = robot_shot(page, div_id, folder / f"{which}-{div_id}-0.png")
        assert len({tuple(p) for p in before.reshape(-1, 3)[::7]}) > 20, "the robot view is (nearly) blank"
        page.locator(f"#{div_id} .updatemenu-button", has_text="Play").click()
        page.wait_for_function(f"() => {view}.frame >= Math.min(25, {view}.count - 1)", timeout=20_000)
        page.evaluate(f"{view}.pause()")
        after = robot_shot(page, div_id, folder / f"{which}-{div_id}-1.png")
        assert np.sum(np.any(before != after, axis=-1)) > 300, "playing did not change the drawn pose"
        shift = np.linalg.norm(tip_pixel(before) - tip_pixel(after))
        assert shift < 2.0, f"the drawn tip moved {shift:.2f} px during a motion that holds it still"


@pytest.mark.parametrize("which", PAGES)
def test_moving_the_robot_slider_moves_the_joint_space_cursor(request, which):
    opened, rows, _ = request.getfixturevalue(which)
    page = opened.page
    for div_id, q in rows.items():
        view = view_of(page, div_id)
        page.evaluate(f"{view}.pose(0)")
        page.locator(f"#{div_id}").scroll_into_view_if_needed()
        rail = page.locator(f"#{div_id} .slider-rail-rect").bounding_box()
        page.mouse.click(rail["x"] + 0.7 * rail["width"], rail["y"] + rail["height"] / 2)
        page.wait_for_function(f"() => {view}.frame > 0", timeout=4000)
        frame, row = page.evaluate(f"[{view}.frame, {view}.samples[{view}.frame]]")
        assert 0.55 < frame / page.evaluate(f"{view}.count") < 0.85
        cursor = page.evaluate("() => { const d = document.getElementById('joint-space').data, c = d[d.length - 1];"
                               " return [c.x[0], c.y[0], c.z[0]]; }")
        np.testing.assert_allclose(cursor, wrapped_degrees(q[row]), atol=1e-9)
        link = page.evaluate(f"window.selfmotionReport.links.robots.find(l => l.id === '{div_id}')")
        panel = "fig4" if link["fig4"] else link["panel"]
        shape = page.evaluate(f"() => {{ const s = document.getElementById('{panel}').layout.shapes; return s[s.length - 1]; }}")
        assert shape["visible"] is True and shape["x0"] == pytest.approx(link["values"][link["rows"].index(row)])


def test_hovering_a_curve_point_or_a_panel_poses_the_arm(trace_page):
    opened, _, curve = trace_page
    page, view = opened.page, view_of(opened.page, "robot-1")
    marks = np.array([m.arc_length for m in curve.curvature_extrema + curve.stable_points + curve.unstable_points])
    gaps = np.abs(curve.arc_length[:, None] - marks[None, :])
    index = int(np.argmax(np.min(np.minimum(gaps, curve.length - gaps), axis=1)))  # the curve itself is picked
    page.evaluate(f"{view}.pose(0)")
    hover_3d(page, wrapped_degrees(curve.q[index]), f"() => {view}.frame > 0", None)
    row = page.evaluate(f"{view}.samples[{view}.frame]")
    assert abs(curve.arc_length[row] - curve.arc_length[index]) < 0.15  # a neighbour vertex on screen at most
    # a 2D panel: hovering Fig. 4 at sigma poses the arm at the frame nearest sigma
    sigma = curve.curvature_extrema[1].arc_length
    page.evaluate(f"{view}.pose(0)")
    page.locator("#fig4").scroll_into_view_if_needed()
    x, y = page.evaluate("""(sigma) => {
        const gd = document.getElementById('fig4'), box = gd.getBoundingClientRect();
        const xa = gd._fullLayout.xaxis, ya = gd._fullLayout.yaxis;
        return [box.left + xa._offset + xa.l2p(sigma), box.top + ya._offset + 0.5 * ya._length];
    }""", sigma)
    page.mouse.move(x, y)
    page.wait_for_function(f"() => {view}.frame > 0", timeout=4000)
    row = page.evaluate(f"{view}.samples[{view}.frame]")
    assert abs(curve.arc_length[row] - sigma) < 0.1
    # a dispatched event addressed to the view poses it exactly at the nearest frame
    page.evaluate(f"document.dispatchEvent(new CustomEvent('selfmotion:frame', {{detail: {{index: {index}, source: 'test', target: 'robot-1'}}}}))")
    samples = np.array(page.evaluate(f"{view}.samples"))
    assert page.evaluate(f"{view}.frame") == int(np.argmin(np.abs(samples - index)))


@pytest.mark.slow
def test_hovering_the_fig7_panel_poses_the_divergence_view(paper_page):
    opened, rows, _ = paper_page
    page, view = opened.page, view_of(opened.page, "robot-2")
    link = page.evaluate("window.selfmotionReport.links.robots[1]")
    page.evaluate(f"{view}.pose(0); {view}.pause()")
    page.locator(f"#{link['panel']}").scroll_into_view_if_needed()
    t_hover = 0.5 * link["values"][-1]
    x, y = page.evaluate("""([id, t]) => {
        const gd = document.getElementById(id), box = gd.getBoundingClientRect();
        const xa = gd._fullLayout.xaxis, ya = gd._fullLayout.yaxis;
        return [box.left + xa._offset + xa.l2p(t), box.top + ya._offset + 0.5 * ya._length];
    }""", [link["panel"], t_hover])
    page.mouse.move(x, y)
    page.wait_for_function(f"() => {view}.frame > 0", timeout=4000)
    value = link["values"][link["rows"].index(page.evaluate(f"{view}.samples[{view}.frame]"))]
    assert abs(value - t_hover) < 0.05 * link["values"][-1]


@pytest.mark.slow
def test_panda_trace_page_draws_meshes_with_the_arms_kinematics(chromium, tmp_path):
    from selfmotion import load
    from selfmotion.cli import main

    path = tmp_path / "panda.html"
    q0 = [0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.8]
    assert main(["trace", "--robot", "panda", "--q", *map(str, q0), "--html", str(path)]) == 0
    assert path.stat().st_size < 15_000_000
    panda = load("panda")
    curve = trace(panda, np.array(q0))
    opened = open_page(chromium, path)
    try:
        assert opened.errors == [] and opened.blocked == []
        assert [text for kind, text in opened.console if kind == "error"] == []
        drawn = opened.page.evaluate("""() => { const v = selfmotionRobotView.views['robot-1'], tips = [];
            for (let f = 0; f < v.count; f++) tips.push(v.drawnTip(f));
            return {samples: v.samples, tips: tips, meshes: v.parts.length}; }""")
        samples = np.array(drawn["samples"])
        expected = np.array([panda.task(q)[:3, 3] for q in curve.q[samples]])
        np.testing.assert_allclose(drawn["tips"], expected, atol=1e-9)
        assert drawn["meshes"] > 8  # the URDF's visual meshes, not capsules
        pixels = robot_shot(opened.page, "robot-1", tmp_path / "panda.png")
        assert len({tuple(p) for p in pixels.reshape(-1, 3)[::7]}) > 50, "the Panda view is (nearly) blank"
    finally:
        opened.page.context.close()

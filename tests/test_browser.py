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
import shutil
from pathlib import Path

import numpy as np
import pytest

from selfmotion import simulate, trace, trace_all
from selfmotion.styles import DIRECTION_COLORS
from selfmotion.simulation import initial_self_motion

REQUIRED = os.environ.get("SELFMOTION_REQUIRE_BROWSER") == "1"
HOW_TO_INSTALL = ("the browser tests need Chromium, Playwright and Plotly: `apt-get install chromium` (Debian's "
                  "Chromium), `pip install playwright plotly` (do not run `playwright install`: the system Chromium "
                  "is used; SELFMOTION_CHROMIUM=/path/to/chromium picks another one)")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]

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


def unavailable(reason: str) -> None:
    message = f"{reason}; {HOW_TO_INSTALL}"
    if REQUIRED:
        pytest.fail(f"{message} (SELFMOTION_REQUIRE_BROWSER=1 requires the browser tests)", pytrace=False)
    pytest.skip(message)


def chromium_path() -> str | None:
    override = os.environ.get("SELFMOTION_CHROMIUM")
    if override:
        return override if Path(override).exists() else None
    for candidate in (shutil.which("chromium"), shutil.which("chromium-browser"), "/usr/bin/chromium"):
        if candidate and Path(candidate).exists():
            return candidate
    return None


def wrapped_degrees(q) -> np.ndarray:
    # The report's own wrap: an angle within round-off of -180 degrees is drawn at +180.
    from selfmotion.styles import wrap_degrees

    return wrap_degrees(q)


def degrees_text(q) -> str:
    return "q = (" + ", ".join(f"{round(v, 2) + 0.0:.2f}°" for v in wrapped_degrees(q)) + ")"


@pytest.fixture(scope="module")
def chromium():
    try:
        import plotly  # noqa: F401  (the report bundles plotly.js)
    except ImportError:
        unavailable("Plotly is not installed")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        unavailable("Playwright is not installed")
    path = chromium_path()
    if path is None:
        where = os.environ.get("SELFMOTION_CHROMIUM") or "no `chromium` on PATH, no /usr/bin/chromium"
        unavailable(f"Chromium is not installed ({where})")
    try:
        manager = sync_playwright().start()
    except Exception as exc:  # Playwright's driver cannot start
        unavailable(f"Playwright cannot start its driver ({exc})")
    try:
        browser = manager.chromium.launch(executable_path=path, args=CHROMIUM_ARGS)
    except Exception as exc:
        manager.stop()
        unavailable(f"Chromium at {path} does not start under Playwright ({str(exc).splitlines()[0]})")
    yield browser
    browser.close()
    manager.stop()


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


class LoadedPage:
    def __init__(self, page, console, errors, blocked):
        self.page, self.console, self.errors, self.blocked = page, console, errors, blocked


@pytest.fixture(scope="module")
def loaded(chromium, report):
    path, _ = report
    context = chromium.new_context(viewport={"width": 1280, "height": 900})
    blocked: list[str] = []

    def offline(route):
        if route.request.url.startswith(("file:", "data:", "blob:")):
            route.continue_()
        else:
            blocked.append(route.request.url)
            route.abort()

    context.route("**/*", offline)
    page = context.new_page()
    console, errors = [], []
    page.on("console", lambda message: console.append((message.type, message.text)))
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(path.resolve().as_uri())
    page.wait_for_function("window.selfmotionReport && window.selfmotionReport.ready", timeout=30_000)
    yield LoadedPage(page, console, errors, blocked)
    context.close()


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

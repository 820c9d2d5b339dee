"""The standalone robot-view page, in a real headless browser (Debian's Chromium through Playwright), offline.

As in test_browser.py: without Chromium or Playwright the browser tests are
skipped (``SELFMOTION_REQUIRE_BROWSER=1`` fails them instead);
``SELFMOTION_SCREENSHOT_DIR`` keeps the screenshots.
"""

from __future__ import annotations

import base64
import os
from pathlib import Path

import numpy as np
import pytest

import selfmotion as sm
from helpers import OfflinePage, open_offline
from selfmotion.errors import InvalidInputError
from selfmotion.robot_view.figure import TIP_COLOR
from selfmotion.robot_view.geometry import DEFAULT_COLOR
from selfmotion.robot_view.page import DIV_ID, robot_view_html, write_robot_view_html
from selfmotion.robots.planar_urdf import planar_urdf
from selfmotion.robots.urdf import UrdfArm

VIEW = f"selfmotionRobotView.views['{DIV_ID}']"
MAX_PAGE_BYTES = 15_000_000


def open_page(chromium, path: Path) -> OfflinePage:
    return open_offline(chromium, path, f"window.selfmotionRobotView && {VIEW} && {VIEW}.ready", viewport=(1100, 800))


def screenshot(page, tmp_path: Path, name: str) -> np.ndarray:
    from PIL import Image

    folder = Path(os.environ.get("SELFMOTION_SCREENSHOT_DIR", tmp_path))
    folder.mkdir(parents=True, exist_ok=True)
    shot = folder / f"{name}.png"
    page.locator(f"#{DIV_ID}").screenshot(path=str(shot))
    return np.asarray(Image.open(shot).convert("RGB"), dtype=int)


def pixels_of(image: np.ndarray, colour: str, tolerance: int = 12) -> np.ndarray:
    rgb = np.array([int(colour[i:i + 2], 16) for i in (1, 3, 5)])
    return np.argwhere(np.max(np.abs(image - rgb), axis=-1) <= tolerance)


def decode(text: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(text), dtype="<f8")


@pytest.fixture(scope="module")
def curve(arm):
    found = sm.trace(arm, target=[2.0, 0.0])
    return found[0] if isinstance(found, list) else found


@pytest.fixture(scope="module")
def planar_page(chromium, arm, curve, tmp_path_factory):
    path = write_robot_view_html(tmp_path_factory.mktemp("robot-view") / "planar.html", arm, curve.q, fps=40)
    opened = open_page(chromium, path)
    yield opened
    opened.context.close()


def test_planar_page_loads_offline_without_errors(planar_page):
    assert planar_page.problems == []
    assert planar_page.blocked == [], "the page asked the network for something"


def test_play_moves_the_arm_and_the_tip_stays_on_its_pixel(planar_page, tmp_path):
    page = planar_page.page
    before = screenshot(page, tmp_path, "planar-before")
    assert len(pixels_of(before, DEFAULT_COLOR)) > 2000, "no links drawn: the robot view is blank"
    tip_before = pixels_of(before, TIP_COLOR)
    assert len(tip_before) > 30, "no tip marker drawn"
    page.locator(f"#{DIV_ID} .updatemenu-button").filter(has_text="Play").click()
    page.wait_for_function(f"{VIEW}.frame >= 60", timeout=30_000)
    page.evaluate(f"{VIEW}.pause()")
    page.wait_for_timeout(300)
    after = screenshot(page, tmp_path, "planar-after")
    changed = np.mean(np.any(before != after, axis=-1))
    assert changed > 0.005, f"pressing play did not change the drawn pose ({changed:.2%} of pixels changed)"
    tip_after = pixels_of(after, TIP_COLOR)
    assert len(tip_after) > 30
    np.testing.assert_allclose(tip_after.mean(axis=0), tip_before.mean(axis=0), atol=2.0)  # px, a self-motion
    slider = page.evaluate(f"document.getElementById('{DIV_ID}').layout.sliders[0].active")
    assert slider == page.evaluate(f"{VIEW}.frame") >= 60


def test_drawn_kinematics_are_the_arms_own(planar_page, arm, curve):
    page = planar_page.page
    samples = np.array(page.evaluate(f"{VIEW}.samples"))
    count = len(samples)
    tips = np.array(page.evaluate(f"Array.from({{length: {count}}}, (_, f) => {VIEW}.drawnTip(f))"))
    np.testing.assert_allclose(tips[:, :2], arm.task(curve.q[samples]), atol=1e-9, rtol=0)
    np.testing.assert_allclose(tips[:, 2], 0.0, atol=0)
    for part in range(arm.n):  # the far end of each drawn link, as the runtime moved it
        ends = np.array(page.evaluate(
            f"Array.from({{length: {count}}}, (_, f) => {{ const p = {VIEW}.partPoints(f, {part}); return [p[0][1], p[1][1]]; }})"))
        np.testing.assert_allclose(ends, arm.link_positions(curve.q[samples])[:, part + 1], atol=1e-9, rtol=0)
    plotted = page.evaluate(f"(() => {{ const d = document.getElementById('{DIV_ID}').data; return [d[4].x[0], d[4].y[0]]; }})()")
    frame = page.evaluate(f"{VIEW}.frame")
    np.testing.assert_allclose(plotted, arm.task(curve.q[samples[frame]]), atol=1e-9)  # the marker Plotly draws


def test_frame_events_link_the_view_both_ways(planar_page):
    page = planar_page.page
    page.evaluate("""() => { window.heard = [];
        document.addEventListener('selfmotion:frame', e => window.heard.push(e.detail)); }""")
    # another panel announces a sample: the view poses the frame nearest it, moves its slider, stays quiet
    page.evaluate("document.dispatchEvent(new CustomEvent('selfmotion:frame', {detail: {index: 200, source: 'fig4'}}))")
    frame = page.evaluate(f"{VIEW}.frame")
    samples = page.evaluate(f"{VIEW}.samples")
    assert abs(samples[frame] - 200) <= 1
    assert page.evaluate(f"document.getElementById('{DIV_ID}').layout.sliders[0].active") == frame
    assert page.evaluate("window.heard.length") == 1  # only the test's own event
    # the user moves the slider: the view announces its sample
    box = page.locator(f"#{DIV_ID} .slider-rail-rect").bounding_box()
    page.mouse.click(box["x"] + 0.25 * box["width"], box["y"] + box["height"] / 2)
    page.wait_for_function("window.heard.length >= 2", timeout=10_000)
    detail = page.evaluate("window.heard[window.heard.length - 1]")
    assert detail["source"] == DIV_ID and detail["frame"] == page.evaluate(f"{VIEW}.frame")
    assert detail["index"] == samples[detail["frame"]] and 0.15 < detail["frame"] / len(samples) < 0.35


@pytest.fixture(scope="module")
def panda_curve():
    panda = sm.load("panda")
    return panda, sm.trace(panda, np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8]))


def test_panda_page_is_small_drawn_and_exact(chromium, panda_curve, tmp_path):
    panda, curve = panda_curve
    tau = np.array([panda.gravity(q) for q in curve.q])
    path = write_robot_view_html(tmp_path / "panda.html", panda, curve.q, torque=tau)
    assert path.stat().st_size < MAX_PAGE_BYTES
    opened = open_page(chromium, path)
    try:
        page = opened.page
        assert opened.problems == [] and opened.blocked == []
        assert page.evaluate(f"{VIEW}.payload.parts.length") == 12  # 11 meshes and the tip ball
        image = screenshot(page, tmp_path, "panda")
        scene = image[image.shape[0] // 6: -image.shape[0] // 5]
        assert len({tuple(p) for p in scene.reshape(-1, 3)[::2]}) > 300, "the 3D robot view is (nearly) blank"
        payload = page.evaluate(f"{VIEW}.payload")
        flat = decode(payload["poses"]).reshape(payload["frames"], payload["bodies"], 12)
        last = np.tile(np.eye(4), (payload["frames"], 1, 1))
        last[:, :3, :3], last[:, :3, 3] = flat[:, -1, :9].reshape(-1, 3, 3), flat[:, -1, 9:]
        tips = last @ np.array(payload["tip"]["offset"]).reshape(4, 4)
        samples = np.array(payload["samples"])
        np.testing.assert_allclose(tips, np.array([panda.task(q) for q in curve.q[samples]]), atol=1e-9, rtol=0)
        drawn = np.array(page.evaluate(f"Array.from({{length: {len(samples)}}}, (_, f) => {VIEW}.drawnTip(f))"))
        np.testing.assert_allclose(drawn, tips[:, :3, 3], atol=1e-12)
    finally:
        opened.context.close()


def test_capsule_fallback_is_said_on_the_page(arm, curve):
    twin = UrdfArm.from_xml(planar_urdf(arm), tip="tip", task="position")
    text = robot_view_html(twin, curve.q[:4])
    assert '<ul class="robot-view-notes"><li>no visual mesh moves with joint(s) joint1, joint2, joint3' in text


def test_page_name_must_be_html(arm, curve, tmp_path):
    with pytest.raises(InvalidInputError, match=r"\.html"):
        write_robot_view_html(tmp_path / "view.png", arm, curve.q)

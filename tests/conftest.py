"""Shared fixtures: the paper's arm and configurations away from singularities."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest
from hypothesis import settings

from selfmotion.robots.planar import paper_arm

# Figures are only written to files: no window, whatever the machine has. Set before anything imports
# Matplotlib (the library itself never picks a backend).
os.environ.setdefault("MPLBACKEND", "Agg")

settings.register_profile("selfmotion", max_examples=40, deadline=None)
# CI (.ci/run): the same examples every run, so that a landing is never decided by the draw of one run; a
# property search with fresh random examples is the default everywhere else.
settings.register_profile("ci", parent=settings.get_profile("selfmotion"), derandomize=True)
settings.load_profile(os.environ.get("SELFMOTION_HYPOTHESIS_PROFILE", "selfmotion"))


@pytest.hookimpl(tryfirst=True)  # before -m "not slow" deselects
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Every browser test is slow: a headless Chromium page takes 3-35 s (measured: about a third of the quick
    check's time before they were marked), so ``-m "not slow"`` leaves them out."""
    for item in items:
        if "chromium" in getattr(item, "fixturenames", ()):
            item.add_marker(pytest.mark.slow)


@pytest.fixture(scope="session")
def arm():
    return paper_arm()


# -- headless Chromium (Debian's), shared by the browser tests ---------------------------------------

REQUIRED = os.environ.get("SELFMOTION_REQUIRE_BROWSER") == "1"
HOW_TO_INSTALL = ("the browser tests need Chromium, Playwright and Plotly: `apt-get install chromium` (Debian's "
                  "Chromium), `pip install playwright plotly` (do not run `playwright install`: the system Chromium "
                  "is used; SELFMOTION_CHROMIUM=/path/to/chromium picks another one)")
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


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

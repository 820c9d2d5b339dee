"""Helpers shared by test modules."""

from __future__ import annotations

import numpy as np

from selfmotion.kinematics.linalg import singularity_measure


def regular_configurations(arm, count: int, seed: int = 0, threshold: float = 1e-2) -> np.ndarray:
    """``count`` random configurations with singularity measure above ``threshold``."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        q = rng.uniform(-np.pi, np.pi, arm.n)
        if singularity_measure(arm.jacobian(q)) > threshold:
            out.append(q)
    return np.array(out)


def numerical_jacobian(function, q: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """Central differences of ``function`` (array-valued) with respect to ``q``: last axis = dq_k."""
    columns = []
    for k in range(q.size):
        dq = np.zeros_like(q)
        dq[k] = step
        columns.append((np.asarray(function(q + dq)) - np.asarray(function(q - dq))) / (2 * step))
    return np.stack(columns, axis=-1)


class OfflinePage:
    """A page opened by :func:`open_offline`: its console messages ``(type, text)``, page errors and the
    network requests it was refused."""

    def __init__(self, page, console: list, errors: list[str], blocked: list[str]) -> None:
        self.page, self.console, self.errors, self.blocked = page, console, errors, blocked
        self.context = page.context

    @property
    def problems(self) -> list[str]:
        """Console errors and page errors, in one list."""
        return [text for kind, text in self.console if kind == "error"] + self.errors


def open_offline(chromium, path, ready: str, *, viewport: tuple[int, int] = (1280, 900),
                 timeout: float = 60_000) -> OfflinePage:
    """``path`` opened offline (every non-file request blocked and recorded), once the JS condition ``ready``
    holds."""
    context = chromium.new_context(viewport={"width": viewport[0], "height": viewport[1]})
    blocked: list[str] = []

    def offline(route):
        if route.request.url.startswith(("file:", "data:", "blob:")):
            route.continue_()
        else:
            blocked.append(route.request.url)
            route.abort()

    context.route("**/*", offline)
    page = context.new_page()
    console: list = []
    errors: list[str] = []
    page.on("console", lambda message: console.append((message.type, message.text)))
    page.on("pageerror", lambda error: errors.append(str(error)))
    page.goto(path.resolve().as_uri())
    page.wait_for_function(ready, timeout=timeout)
    return OfflinePage(page, console, errors, blocked)

"""A standalone HTML page of the robot view: one file, plotly.js inside, nothing fetched from the network.

The page is what any page embedding the view needs, in this order: plotly.js,
the runtime (:data:`~selfmotion.robot_view.runtime.RUNTIME_JS`), then the
figure's div plotted by ``plotly.io.to_html`` with the view's mount script
as its ``post_script``.
"""

from __future__ import annotations

import html
import os
import tempfile
from pathlib import Path
from typing import Any

from numpy.typing import ArrayLike

from ..errors import InvalidInputError
from .figure import RobotView, robot_view
from .runtime import RUNTIME_JS
from ..robots.base import Arm

#: The id of the view's div on the standalone page.
DIV_ID = "robot-view"


def figure_fragment(view: RobotView, div_id: str = DIV_ID) -> str:
    """The view's ``<div>`` and the script that plots and mounts it (plotly.js and the runtime not included)."""
    import plotly.io as pio

    return pio.to_html(view.figure, include_plotlyjs=False, full_html=False, div_id=div_id,
                       post_script=view.mount_script(), config={"displaylogo": False, "responsive": True})


def robot_view_html(arm: Arm, Q: ArrayLike, *, title: str | None = None, **options: Any) -> str:
    """The whole page of the robot view of ``arm`` along ``Q`` (keywords of :func:`robot_view`)."""
    from plotly.offline import get_plotlyjs

    view = robot_view(arm, Q, title=title, **options)
    heading = html.escape(title or f"{arm.name}: the arm along the motion")
    notes = "".join(f"<li>{html.escape(message)}</li>" for message in view.messages)
    notes_html = f'<ul class="robot-view-notes">{notes}</ul>' if notes else ""
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{heading}</title>
<style>body {{ font-family: sans-serif; margin: 1em 2em; }} .robot-view-notes {{ color: #8a4b00; }}</style>
<script type="text/javascript">{get_plotlyjs()}</script>
<script type="text/javascript">{RUNTIME_JS}</script>
</head>
<body>
<h1>{heading}</h1>
<p>{len(view.samples)} frames. Press play, or move the slider; the magenta dot is the tip, the purple line its trace.</p>
{notes_html}
{figure_fragment(view)}
</body>
</html>
"""


def write_robot_view_html(path: str | os.PathLike[str], arm: Arm, Q: ArrayLike, **options: Any) -> Path:
    """Write :func:`robot_view_html` to ``path`` atomically; returns the path."""
    target = Path(path)
    if target.suffix.lower() not in (".html", ".htm"):
        raise InvalidInputError(f"the robot view page is an .html file, got {target.name!r}")
    text = robot_view_html(arm, Q, **options)
    target.parent.mkdir(parents=True, exist_ok=True)
    handle, temporary = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(text)
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return target

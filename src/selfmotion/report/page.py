"""Assembling a self-contained report page from Plotly figures, a template and package data.

A page is a title, a list of :class:`Section` (a heading, some HTML, then
figures, then more HTML), a JSON data block for the page's scripts and the
scripts themselves. Each figure is rendered by :func:`plotly.io.to_html`
(``full_html=False``); plotly.js is bundled with the first figure only, so the
page holds one copy and needs no network. The page's CSS and JavaScript are
package data (``selfmotion/report/assets``), filled into ``page.html`` with
:class:`string.Template`.

The scripts can rely on ``window.selfmotionReport`` (from ``report.js``, loaded
first, in the head): ``figurePlotted(id)`` is called by each figure once
Plotly has drawn it, and a function passed to ``onReady(fn)`` runs with the
data block once the document is parsed and every figure listed in the data
block's ``figures`` is drawn. More figures and scripts are added by passing
more sections and more ``scripts`` (asset names or inline code).
"""

from __future__ import annotations

import html
import json
from dataclasses import dataclass, field
from functools import cache
from importlib import resources
from string import Template
from typing import Any, Mapping, Sequence

import plotly.io as pio

from ..io import to_jsonable

#: Plotly's figure config for every figure of the page.
PLOT_CONFIG = {"displaylogo": False, "responsive": True, "scrollZoom": True}
#: The script each figure runs once drawn ("{plot_id}": Plotly fills in the figure's id).
PLOTTED_HOOK = "window.selfmotionReport.figurePlotted('{plot_id}');"


@dataclass(frozen=True)
class PageFigure:
    """A Plotly figure placed on the page in a ``<div id=...>``.

    Attributes:
        id: the HTML id of the figure's div (what the scripts find it by).
        figure: a ``plotly.graph_objects.Figure``.
        post_script: JavaScript run once Plotly has drawn the figure (``{plot_id}`` is its id);
            default :data:`PLOTTED_HOOK`. A replacement must call the hook itself (end with it).
    """

    id: str
    figure: Any
    post_script: str = PLOTTED_HOOK


@dataclass(frozen=True)
class Section:
    """A part of the page, in order: heading, ``intro`` HTML, figures, ``outro`` HTML.

    Attributes:
        heading: plain text (escaped), or "" for none.
        intro: trusted HTML before the figures (callers escape what they insert).
        figures: the figures of the section.
        outro: trusted HTML after the figures.
    """

    heading: str = ""
    intro: str = ""
    figures: tuple[PageFigure, ...] = field(default_factory=tuple)
    outro: str = ""


@cache
def asset(name: str) -> str:
    """The text of a package data file of :mod:`selfmotion.report` (``assets/<name>``)."""
    return resources.files("selfmotion.report").joinpath("assets", name).read_text(encoding="utf-8")


def script_json(value: Any) -> str:
    """JSON safe inside a <script> element (no "</" and no "<!--" sequences)."""
    text = json.dumps(to_jsonable(value), separators=(",", ":"), allow_nan=False)
    return text.replace("</", "<\\/").replace("<!--", "<\\!--")


def _inline_script(code: str) -> str:
    return code.replace("</script", "<\\/script")


def figure_html(item: PageFigure, *, include_plotlyjs: bool) -> str:
    """One figure as an HTML fragment (plotly.js inside only if ``include_plotlyjs``)."""
    fragment = pio.to_html(item.figure, full_html=False, include_plotlyjs=include_plotlyjs, div_id=item.id,
                           config=PLOT_CONFIG, post_script=item.post_script, validate=False)
    return f"<div class='plot'>{fragment}</div>"


def render_page(title: str, sections: Sequence[Section], data: Mapping[str, Any],
                scripts: Sequence[str] = ("report.js",)) -> str:
    """The whole page.

    Args:
        title: the page title (plain text).
        sections: the page's parts, in order.
        data: JSON-able data for the scripts (``<script id="selfmotion-data">``);
            its "figures" entry is set to the ids of every figure of the page.
        scripts: asset names (ending in ".js") or inline JavaScript, run after
            ``report.js`` (which always comes first), before any figure is drawn.
    """
    figures = [item for section in sections for item in section.figures]
    ids = [item.id for item in figures]
    if len(set(ids)) != len(ids):
        raise ValueError(f"figure ids must be unique on a page, got {ids}")
    parts = []
    first = True
    for section in sections:
        if section.heading:
            parts.append(f"<h2>{html.escape(section.heading)}</h2>")
        parts.append(section.intro)
        for item in section.figures:
            parts.append(figure_html(item, include_plotlyjs=first))
            first = False
        parts.append(section.outro)
    code = [asset("report.js")] + [asset(s) if s.endswith(".js") else s for s in scripts if s != "report.js"]
    return Template(asset("page.html")).substitute(
        title=html.escape(title), style=asset("report.css"),
        scripts="\n".join(f"<script type=\"text/javascript\">{_inline_script(c)}</script>" for c in code),
        body="\n".join(part for part in parts if part),
        data=script_json({**data, "figures": ids}))

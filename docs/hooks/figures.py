"""MkDocs hook: the pages' figures are drawn at build time, never committed (``.gitignore`` keeps them out).

* ``franka_zeta_atlas.png`` (docs/nullspace-gains.md): drawn by ``docs/scripts/nullspace_gains.py``'s
  :func:`franka_atlas` (2000 seeded Panda poses, a few seconds) at every build; the quantile rows it prints
  must be the page's (a page that no longer states what its figure shows is a warning: the strict build fails).
* ``bench_scatter.png`` and ``bench_boxes.png`` (docs/nullspace-laws.md): drawn by
  :func:`selfmotion.bench.report.draw_figures` from the default bench's table, ``table.csv`` in
  ``$SELFMOTION_BENCH_DIR`` or ``benchmarks/results/nullspace-bench`` (``python
  benchmarks/nullspace_bench.py`` writes it; 11 minutes of MuJoCo runs, so not at build time). Without
  the table (a clean clone) each is a labelled stand-in saying how to draw it, never a figure of other data.

A figure already in ``docs/`` (written there by a script's ``--out docs`` / ``--docs docs``) is kept as it is.
"""

from __future__ import annotations

import csv
import importlib.util
import io
import logging
import math
import os
import tempfile
from pathlib import Path
from typing import Any

from mkdocs.structure.files import File, Files

log = logging.getLogger("mkdocs.plugins.selfmotion_figures")

DOCS = Path(__file__).resolve().parent.parent
ROOT = DOCS.parent
BENCH_DIR = ROOT / "benchmarks" / "results" / "nullspace-bench"
BENCH_FIGURES = ("bench_scatter.png", "bench_boxes.png")
ATLAS_FIGURE = "franka_zeta_atlas.png"
ATLAS_PAGE = "nullspace-gains.md"

_atlas_rows: list[str] = []


def _script(name: str) -> Any:
    spec = importlib.util.spec_from_file_location(f"docs_script_{name}", DOCS / "scripts" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def atlas_figure() -> tuple[bytes, list[str]]:
    """The zeta atlas PNG and the table rows the script computes with it."""
    with tempfile.TemporaryDirectory() as folder:
        rows = _script("nullspace_gains").franka_atlas(Path(folder))
        return (Path(folder) / ATLAS_FIGURE).read_bytes(), rows


def _number(text: str) -> Any:
    if text in ("", "None"):
        return None
    if text in ("True", "False"):
        return text == "True"
    try:
        return float(text)
    except ValueError:
        return text


def read_bench_table(path: Path) -> Any:
    """A :class:`~selfmotion.bench.results.BenchResult` of the rows of a bench's ``table.csv``."""
    from selfmotion.bench.results import COLUMNS, BenchResult

    with open(path, newline="", encoding="utf-8") as handle:
        rows = [{name: (value if name in ("law", "arm", "test", "note", "q") or name.endswith("_version")
                        else _number(value)) for name, value in row.items()} for row in csv.DictReader(handle)]
    for row in rows:
        row["pose"] = int(row["pose"])
        row["predicted"] = math.nan if row["predicted"] is None else row["predicted"]
        row["simulated"] = math.nan if row["simulated"] is None else row["simulated"]
    laws = tuple(dict.fromkeys(row["law"] for row in rows))
    arms = tuple(dict.fromkeys(row["arm"] for row in rows))
    return BenchResult(rows=tuple({name: row.get(name) for name in COLUMNS} for row in rows), laws=laws, arms=arms,
                       poses=1 + max((row["pose"] for row in rows), default=-1), seed=0, options={}, versions={},
                       resumed=0, wall_seconds=0.0, engine="table")


def bench_figures(folder: Path) -> dict[str, bytes]:
    """The two bench figures from the table in ``folder``, or labelled stand-ins without it."""
    table = folder / "table.csv"
    if table.is_file():
        from selfmotion.bench.report import draw_figures

        with tempfile.TemporaryDirectory() as out:
            draw_figures(read_bench_table(table), Path(out))
            return {name: (Path(out) / name).read_bytes() for name in BENCH_FIGURES}
    log.info("selfmotion figures: no bench table at %s; the bench figures are stand-ins", table)
    return {name: stand_in(f"{name}: drawn from the default bench's table.\n"
                           "Run  python benchmarks/nullspace_bench.py  (it writes\n"
                           f"{table.relative_to(ROOT) if table.is_relative_to(ROOT) else table}),\n"
                           "then build the docs again.") for name in BENCH_FIGURES}


def stand_in(text: str) -> bytes:
    """A small PNG that says which figure belongs here and how to draw it."""
    from matplotlib.figure import Figure  # no pyplot: no backend is chosen

    figure = Figure(figsize=(7.0, 1.6))
    figure.text(0.5, 0.5, text, ha="center", va="center", fontsize=10, family="monospace")
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=80)
    return buffer.getvalue()


def on_files(files: Files, config: Any) -> Files:
    figures: dict[str, bytes] = {}
    if files.get_file_from_path(ATLAS_FIGURE) is None:
        figures[ATLAS_FIGURE], rows = atlas_figure()
        _atlas_rows[:] = rows
    missing = [name for name in BENCH_FIGURES if files.get_file_from_path(name) is None]
    if missing:
        drawn = bench_figures(Path(os.environ.get("SELFMOTION_BENCH_DIR", BENCH_DIR)))
        figures.update({name: drawn[name] for name in missing})
    for name, content in figures.items():
        files.append(File.generated(config, name, content=content))
    return files


def on_page_markdown(markdown: str, page: Any, **_: Any) -> str:
    if page.file.src_uri == ATLAS_PAGE:
        for row in _atlas_rows[:4]:  # the header, the rule and the m and zeta rows
            if row not in markdown:
                log.warning("%s no longer states what its figure %s shows: the row %r is not on the page",
                            ATLAS_PAGE, ATLAS_FIGURE, row)
    return markdown

"""The documentation site: a strict offline build that documents every public name and module,
command-line help taken from the parser, code that runs, and a "which scheme" page that states
what its simulation script prints."""

from __future__ import annotations

import argparse
import html as html_text
import importlib.util
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import selfmotion

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
SCRIPT = DOCS / "scripts" / "which_scheme.py"
TABLE = re.compile(r"<!-- which-scheme-table:start -->\n(.*?)\n<!-- which-scheme-table:end -->", re.DOTALL)


@pytest.fixture(scope="module")
def site(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The site, built with ``mkdocs build --strict`` (any warning fails it) into a temporary folder."""
    pytest.importorskip("mkdocs", reason="building the docs needs mkdocs: pip install -e '.[test]'")
    pytest.importorskip("mkdocstrings_handlers.python",
                        reason="building the docs needs the mkdocstrings Python handler: pip install 'mkdocstrings[python]'")
    out = tmp_path_factory.mktemp("site")
    build = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=600,
    )
    assert build.returncode == 0, f"strict docs build failed:\n{build.stdout}\n{build.stderr}"
    assert "WARNING" not in build.stderr, build.stderr
    return out


def _api_html(site: Path) -> str:
    return "\n".join(path.read_text(encoding="utf-8") for path in sorted((site / "api").rglob("*.html")))


@pytest.mark.slow
def test_every_public_name_is_in_the_api_reference(site: Path) -> None:
    html = _api_html(site)
    overview = (site / "api" / "index.html").read_text(encoding="utf-8")
    missing, unlinked = [], []
    for name in selfmotion.__all__:
        if name == "__version__":
            if "__version__" not in overview:
                missing.append(name)
            continue
        obj = getattr(selfmotion, name)
        path = f"{obj.__module__}.{obj.__qualname__}"
        if f'id="{path}"' not in html:
            missing.append(f"{name} ({path})")
        if f'#{path}"' not in overview:
            unlinked.append(name)
    assert not missing, f"public names without an entry in the API pages: {missing}"
    assert not unlinked, f"public names not linked from the API overview: {unlinked}"


@pytest.mark.slow
def test_every_module_has_an_api_section(site: Path) -> None:
    html = _api_html(site)
    modules = [
        info.name for info in pkgutil.walk_packages(selfmotion.__path__, "selfmotion.")
        if not info.name.startswith("selfmotion.cli") and info.name != "selfmotion.__main__"
        and not any(part.startswith("_") for part in info.name.split("."))
    ]
    assert "selfmotion.pointwise.evaluate" in modules and "selfmotion.robots.urdf" in modules
    undocumented = [name for name in modules if f'id="{name}"' not in html]
    assert not undocumented, f"modules without a section in docs/api/: {undocumented}"


@pytest.mark.slow
def test_sphinx_roles_became_links(site: Path) -> None:
    html = _api_html(site)
    # The Griffe extension of docs/hooks rewrites :func:`x` and friends; none may reach the page.
    leftovers = re.findall(r":(?:func|class|meth|mod|data|attr|exc):<code>[^<]*</code>", html)
    assert not leftovers, leftovers[:10]
    kinetics_page = (site / "api" / "kinetics" / "index.html").read_text(encoding="utf-8")
    # trace's docstring names :func:`trace_all`: a link to its section, on the same page.
    assert 'href="#selfmotion.curves.tracing.trace_all"' in kinetics_page
    # A "#:" comment became the constant's documentation.
    linalg_page = (site / "api" / "linalg" / "index.html").read_text(encoding="utf-8")
    assert "Every analysis refuses a configuration whose singularity measure" in linalg_page


@pytest.mark.slow
def test_pages_load_nothing_from_the_network(site: Path) -> None:
    external = re.compile(r"<(?:script|link|img|iframe|source)\b[^>]*\b(?:src|href)=[\"'](?:https?:)?//", re.IGNORECASE)
    offenders = [
        str(path.relative_to(site)) for path in site.rglob("*.html")
        if external.search(path.read_text(encoding="utf-8"))
    ]
    assert not offenders, f"pages that fetch scripts, styles or images from the network: {offenders}"


@pytest.mark.slow
def test_command_line_page_has_the_parser_help_of_every_command(site: Path) -> None:
    from selfmotion.cli import build_parser

    page = (site / "cli" / "index.html").read_text(encoding="utf-8")
    text = html_text.unescape(re.sub(r"<[^>]+>", "", page))
    parser = build_parser()
    commands = next(action.choices for action in parser._actions if isinstance(action, argparse._SubParsersAction))
    assert {"kinetics", "trace", "simulate"} <= set(commands)
    for name, subparser in commands.items():
        assert f'id="selfmotion-{name}"' in page, f"no section for `selfmotion {name}`"
        assert f"usage: selfmotion {name} " in text, f"no help text of `selfmotion {name}`"
        for action in subparser._actions:
            for flag in action.option_strings:
                assert flag in text, f"selfmotion {name}: {flag} is missing from the command-line page"
    # The example outputs were produced by the commands themselves at build time.
    assert "self-motion kinetics of planar3 at q" in text


def _python_blocks(page: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", page.read_text(), re.DOTALL)


@pytest.mark.slow
def test_python_examples_of_the_pages_run() -> None:
    # Their asserts check what the pages say; index.md has its own test below.
    blocks = [(page.name, code) for page in sorted(DOCS.rglob("*.md")) if page.name != "index.md"
              for code in _python_blocks(page)]
    assert len(blocks) >= 4, "theory.md and conventions.md show checked Python examples"
    for name, code in blocks:
        exec(compile(code, f"<{name}>", "exec"), {"__name__": "__docs__"})


def test_quickstart_states_what_the_code_returns() -> None:
    (code,) = _python_blocks(DOCS / "index.md")
    names: dict = {"__name__": "__docs__"}
    exec(compile(code, "<index.md>", "exec"), names)
    k, curve, run = names["k"], names["curve"], names["run"]
    # The values written in the quickstart's comments, to the digits shown there.
    stated = {
        "null vector u": (k.null_vector, [0.5691, -0.7377, -0.3632], 1e-4),
        "sustaining torque t": (k.sustaining_torque, [6.4959, 2.4736, 0.4213], 1e-4),
        "torque at 2 rad/s": (k.torque_at(2.0), [25.98, 9.895, 1.685], 1e-2),
        "radius of curvature": (k.radius_of_curvature, 1.049, 1e-3),
        "k": (k.speed_decay_rate, 0.5895, 1e-4),
        "curve length": (curve.length, 14.17, 1e-2),
        "E1 arc length": (names["E"].arc_length, 0.918, 1e-3),
        "F1 arc length": (names["F"].arc_length, 2.724, 1e-3),
        "loop integral": (curve.loop_integral, 0.2796, 1e-4),
        "final speed from E": (run.speed[-1], 0.4497, 1e-4),
    }
    for label, (value, expected, tolerance) in stated.items():
        assert abs(np.asarray(value) - np.asarray(expected)).max() <= tolerance, f"{label}: {value} vs {expected}"
    assert k.slowed_direction == "+" and curve.closed and run.status == "completed"
    assert [p.label for p in curve.curvature_extrema][:4] == ["A", "B", "C", "D"]


def _cells(line: str) -> list[str]:
    return [cell.strip() for cell in line.strip().strip("|").split("|")]


def _same(stated: str, printed: str) -> bool:
    """Equal text, or numbers equal to the printed precision (4 significant digits; 1e-8 absolute near 0)."""
    if stated == printed:
        return True
    numbers = [re.findall(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", text) for text in (stated, printed)]
    words = [re.sub(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", "#", text) for text in (stated, printed)]
    if words[0] != words[1] or len(numbers[0]) != len(numbers[1]) or not numbers[0]:
        return False
    return all(abs(float(a) - float(b)) <= max(2e-3 * abs(float(b)), 1e-8)
               for a, b in zip(numbers[0], numbers[1]))


@pytest.mark.slow
def test_which_scheme_page_states_what_its_script_prints() -> None:
    run = subprocess.run([sys.executable, str(SCRIPT)], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    printed = [line for line in run.stdout.splitlines() if line.startswith("|")]
    match = TABLE.search((DOCS / "which-scheme.md").read_text())
    assert match, "docs/which-scheme.md has no table between the which-scheme-table markers"
    stated = match.group(1).splitlines()
    assert len(stated) == len(printed) == 2 + 2 * 2 * 5, "a row per start (E, F), direction and scheme"
    for page_line, script_line in zip(stated, printed):
        page_cells, script_cells = _cells(page_line), _cells(script_line)
        assert len(page_cells) == len(script_cells), page_line
        for page_cell, script_cell in zip(page_cells, script_cells):
            assert _same(page_cell, script_cell), f"page says {page_line!r}\nscript prints {script_line!r}"
    # What the page's prose relies on: torque minimization diverges from F along -u, and the
    # speed law predicts every torque-minimization run.
    rows = [_cells(line) for line in printed[2:]]
    assert any(row[0].startswith("F") and row[1] == "-" and row[2] == "torque-min" and row[3].startswith("diverged")
               for row in rows)
    for row in rows:
        if row[2] == "torque-min":
            assert abs(float(row[4]) - float(row[8])) <= 2e-3 * float(row[8]), row


def test_the_griffe_extension_resolves_roles_like_a_reader() -> None:
    """Relative names resolve in the documented object's scope first, then as full paths."""
    griffe = pytest.importorskip("griffe", reason="the docs' Griffe extension needs griffe (from mkdocstrings[python])")

    spec = importlib.util.spec_from_file_location("griffe_sphinx", DOCS / "hooks" / "griffe_sphinx.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    extension = module.SphinxConventions()
    package = griffe.load("selfmotion", search_paths=[str(ROOT / "src")], extensions=griffe.load_extensions(extension),
                          resolve_aliases=False)
    assert "[`trace_all`][selfmotion.curves.tracing.trace_all]" in package["curves.tracing.trace"].docstring.value
    # :func:`selfmotion.kinetics` names the function, not the module of the same name.
    assert "[`selfmotion.kinetics`][selfmotion.pointwise.evaluate.kinetics]" in package["pointwise.planar"].docstring.value
    # "~" shows the last component only.
    assert "[`UrdfArm`][selfmotion.robots.urdf.UrdfArm]" in package["robots.catalog.load"].docstring.value
    assert package["kinematics.linalg.SINGULARITY_TOLERANCE"].docstring.value.startswith("Every analysis refuses")


def test_the_mkdocs_hook_fills_in_help_and_flags_unknown_commands(caplog: pytest.LogCaptureFixture) -> None:
    spec = importlib.util.spec_from_file_location("cli_help", DOCS / "hooks" / "cli_help.py")
    hook = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(hook)

    class Page:
        class file:  # noqa: N801 - the shape of mkdocs' Page.file
            src_path = "cli.md"

    markdown = "<!-- selfmotion-help: kinetics -->\n\n<!-- selfmotion-help: no-such-command -->\n"
    with caplog.at_level("WARNING"):
        out = hook.on_page_markdown(markdown, page=Page, config=None, files=None)
    assert "$ selfmotion kinetics --help\nusage: selfmotion kinetics" in out
    assert "<!-- selfmotion-help: no-such-command -->" in out
    assert any("no-such-command" in record.getMessage() for record in caplog.records)
    with caplog.at_level("WARNING"):
        ran = hook.on_page_markdown("<!-- selfmotion-run: kinetics --robot planar3 --q 0.3 -1.2 1.5 -->\n",
                                    page=Page, config=None, files=None)
    assert ran.startswith("```console\n$ selfmotion kinetics --robot planar3 --q 0.3 -1.2 1.5\nself-motion kinetics")


ELBOW_SCRIPT = DOCS / "scripts" / "elbow_drift.py"


@pytest.mark.slow
def test_elbow_drift_page_states_what_its_script_prints() -> None:
    """docs/elbow-drift.md: its panda, sources and paper tables are what docs/scripts/elbow_drift.py prints (MuJoCo
    and built-in). The presets table (ten 5 s Panda runs in MuJoCo, the most of the script's time) is not run here."""
    run = subprocess.run([sys.executable, str(ELBOW_SCRIPT), "--only", "panda,sources,paper"], cwd=ROOT,
                         capture_output=True, text=True, timeout=1200)
    assert run.returncode == 0, run.stderr
    printed_tables = [[line for line in block.splitlines() if line.startswith("|")]
                      for block in run.stdout.strip().split("\n\n")]
    page = (DOCS / "elbow-drift.md").read_text()
    for name, printed in zip(("panda", "sources", "paper"), printed_tables):
        match = re.search(rf"<!-- elbow-drift-{name}:start -->\n(.*?)\n<!-- elbow-drift-{name}:end -->", page, re.DOTALL)
        assert match, f"docs/elbow-drift.md has no {name} table"
        stated = match.group(1).splitlines()
        assert len(stated) == len(printed), name
        for page_line, script_line in zip(stated, printed):
            for page_cell, script_cell in zip(_cells(page_line), _cells(script_line)):
                assert _same(page_cell, script_cell), f"page says {page_line!r}\nscript prints {script_line!r}"
    # What the prose relies on: the law matches the built-in engine for the first two dampings,
    # and torque minimization diverges from F along -u in both engines.
    for row in ([_cells(line) for line in printed_tables[0][2:4]]):
        assert abs(float(row[3]) / float(row[4]) - 1) < 2e-3, row  # continuous law vs built-in
        assert abs(float(row[2]) / float(row[5]) - 1) < 2e-3, row  # law with the hold vs MuJoCo
    f_minus = _cells(printed_tables[2][-1])
    assert f_minus[2].startswith("diverged") and f_minus[3].startswith("diverged")

"""Every script in examples/ runs and says what it promises."""

import runpy
import sys
from pathlib import Path

import pytest

EXAMPLES = sorted((Path(__file__).resolve().parent.parent / "examples").glob("*.py"))


@pytest.mark.slow
@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs(script, tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(sys, "argv", [str(script), str(tmp_path)])
    runpy.run_path(str(script), run_name="__main__")
    out = capsys.readouterr().out
    assert out.strip(), "an example prints what it found"
    assert "nan" not in out.lower().split()


@pytest.mark.slow
def test_fig4_example_writes_its_figure(tmp_path, monkeypatch, capsys):
    script = next(p for p in EXAMPLES if p.stem == "reproduce_fig4")
    monkeypatch.setattr(sys, "argv", [str(script), str(tmp_path)])
    runpy.run_path(str(script), run_name="__main__")
    assert (tmp_path / "fig4.png").read_bytes()[:4] == b"\x89PNG"

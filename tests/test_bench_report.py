"""Bench report: targets marked met / missed with the runs that miss, summary, figures, HTML page."""

from __future__ import annotations

import numpy as np
import pytest

from selfmotion.bench.report import html_page, summary_markdown, targets, write_report
from selfmotion.bench.results import BenchResult, versions


def _result(drift_error: float, settle_error: float, ends_met: int, ends: int = 10) -> BenchResult:
    rows, cases = [], []
    rng = np.random.default_rng(0)
    for i in range(ends):
        s = 0.05 + 0.01 * i + 0.001 * rng.random()
        rows += [dict(law="a" if i % 2 else "b", arm="panda", pose=i, test="drift", predicted=s * (1 + drift_error),
                      simulated=s, met=None, note="MuJoCo run diverged" if drift_error else "", control_rate=1e3,
                      sim_seconds=2.0, predict_seconds=0.01),
                 dict(law="a" if i % 2 else "b", arm="panda", pose=i, test="settle", predicted=1 + settle_error,
                      simulated=1.0, met=None, note="", control_rate=1e3, sim_seconds=2.0, predict_seconds=0.03),
                 dict(law="a" if i % 2 else "b", arm="panda", pose=i, test="end", predicted=0.0, simulated=0.0,
                      met=i < ends_met, note="", control_rate=1e3, sim_seconds=2.0, predict_seconds=0.03)]
        cases.append(("panda", "a" if i % 2 else "b", i, [0.0] * 7))
    spec = {"laws": ["a", "b"], "arms": ["panda"], "seed": 0, "options": {}, "versions": versions()}
    return BenchResult.from_rows(rows, cases, spec, resumed=0, wall_seconds=1.0, engine="serial")


def _met(result):
    return {target.split(":")[0]: ok for target, _, ok, _ in targets(result)}


def test_targets_met():
    met = _met(_result(0.01, 0.05, 10))
    assert met["drift"] and met["settle time"] and met["final equilibrium predicted in >= 98 % of runs"]
    assert met["drift prediction >= 100 x faster than its simulation"]  # 2 s against 0.01 s: 200 x
    assert not met["settle prediction >= 100 x faster than its simulation"]  # 2 s against 0.03 s: 67 x


def test_targets_missed_say_which_runs():
    result = _result(0.05, 0.2, 9)
    met = _met(result)
    assert not met["drift"] and not met["settle time"] and not met["final equilibrium predicted in >= 98 % of runs"]
    reasons = {target.split(":")[0]: why for target, _, _, why in targets(result)}
    assert "10 runs outside" in reasons["drift"] and "MuJoCo run diverged" in reasons["drift"]
    assert "1 runs outside" in reasons["final equilibrium predicted in >= 98 % of runs"]


@pytest.mark.slow
def test_summary_figures_and_page(tmp_path):
    result = _result(0.05, 0.2, 9)
    write_report(result, tmp_path, parquet=False)
    text = (tmp_path / "summary.md").read_text()
    assert "| missed |" in text and "bench_scatter.png" in text and "| a | drift |" in text
    assert (tmp_path / "bench_scatter.png").stat().st_size > 1000 and (tmp_path / "bench_boxes.png").exists()
    page = (tmp_path / "index.html").read_text()
    assert page.startswith("<!DOCTYPE html>") and "<table>" in page and 'src="bench_boxes.png"' in page
    assert html_page(summary_markdown(result)).count("<table>") == 4  # targets, per law and arm, per law, per arm

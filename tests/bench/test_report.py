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


def test_diverged_as_predicted_and_censored_runs_are_counted_apart():
    result = _result(0.01, 0.05, 10)
    rows = [dict(r) for r in result.rows]
    end0 = next(r for r in rows if r["test"] == "end" and r["pose"] == 0)
    end0.update(met=False, simulated=float("nan"), note="MuJoCo run diverged: |qd| reached the cap")
    end1 = next(r for r in rows if r["test"] == "end" and r["pose"] == 1)
    end1.update(met=None, note="not judged: the predicted settle time 40 s is longer than the 30 s run")
    rows += [dict(law=r["law"], arm="panda", pose=r["pose"], test="rate", predicted=0.0 if r["pose"] == 0 else 1.0,
                  simulated=0.0 if r["pose"] == 0 else 1.0, met=True, note="", control_rate=1e3, sim_seconds=2.0,
                  predict_seconds=0.01) for r in rows if r["test"] == "end"]
    cases = [("panda", "a" if i % 2 else "b", i, [0.0] * 7) for i in range(10)]
    spec = {"laws": ["a", "b"], "arms": ["panda"], "seed": 0, "options": {}, "versions": versions()}
    result = BenchResult.from_rows(rows, cases, spec, resumed=0, wall_seconds=1.0, engine="serial")
    measured = {target.split(":")[0]: (text, ok) for target, text, ok, _ in targets(result)}
    text, ok = measured["final equilibrium predicted in >= 98 % of runs"]
    assert ok and "9 of 9" in text and "1 diverged, as predicted" in text and "1 not judged" in text
    # the same divergence with the check saying "stable" is a miss
    for r in rows:
        if r["test"] == "rate" and r["pose"] == 0:
            r["predicted"] = 1.0
    result = BenchResult.from_rows(rows, cases, spec, resumed=0, wall_seconds=1.0, engine="serial")
    text, ok = {t.split(":")[0]: (m, k) for t, m, k, _ in targets(result)}["final equilibrium predicted in >= 98 % of runs"]
    assert not ok and "8 of 9" in text and "0 diverged, as predicted" in text


def test_drift_exclusions_are_counted_by_reason():
    result = _result(0.01, 0.05, 10)
    rows = [dict(r) for r in result.rows]
    drift = [r for r in rows if r["test"] == "drift"]
    drift[0].update(predicted=float("nan"), note="a's acceleration is not quadratic in the speed (check 0.1)")
    drift[1].update(simulated=float("nan"), note="MuJoCo run diverged: cap")
    cases = [("panda", "a" if i % 2 else "b", i, [0.0] * 7) for i in range(10)]
    spec = {"laws": ["a", "b"], "arms": ["panda"], "seed": 0, "options": {}, "versions": versions()}
    result = BenchResult.from_rows(rows, cases, spec, resumed=0, wall_seconds=1.0, engine="serial")
    text = {t.split(":")[0]: m for t, m, _, _ in targets(result)}["drift"]
    assert "8 runs with both" in text and "2 excluded" in text
    assert "1 b, no prediction: a's acceleration is not quadratic in the speed" in text
    assert "1 a, no simulated value: MuJoCo run diverged" in text


def test_the_speed_target_counts_the_trace():
    """Judged with the trace in full (2 s against 0.01 s + 0.01 s: 100 x, met; + 0.02 s: 67 x, missed); the
    law's own share is quoted beside it (200 x)."""
    for trace, met in ((0.01, True), (0.02, False)):
        result = _result(0.01, 0.05, 10)
        rows = tuple({**r, "trace_seconds": trace} for r in result.rows)
        result = BenchResult(rows=rows, laws=result.laws, arms=result.arms, poses=result.poses, seed=0,
                             options={}, versions=result.versions, resumed=0, wall_seconds=1.0, engine="serial")
        row = next(t for t in targets(result) if t[0] == "drift prediction >= 100 x faster than its simulation")
        assert row[2] is met
        assert f"median {2.0 / (0.01 + trace):.3g} x with its trace" in row[1]
        assert "the law's own prediction alone (the trace shared by a pose's laws): median 200 x" in row[1]

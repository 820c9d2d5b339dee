"""Bench results: relative error and R^2 identities, statistics, CSV and Parquet round trips."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from selfmotion.bench.results import COLUMNS, BenchResult, r_squared, relative_error, versions


def _result(pairs):
    rows = [dict(law=law, arm="panda", pose=i, test=test, predicted=p, simulated=s, met=met, note="",
                 control_rate=1000.0, sim_seconds=1.0, predict_seconds=0.01)
            for i, (law, test, p, s, met) in enumerate(pairs)]
    cases = [("panda", law, i, [0.1 * i] * 7) for i, (law, *_rest) in enumerate(pairs)]
    spec = {"laws": sorted({p[0] for p in pairs}), "arms": ["panda"], "seed": 5, "options": {},
            "versions": versions()}
    return BenchResult.from_rows(rows, cases, spec, resumed=0, wall_seconds=1.0, engine="serial")


def test_r_squared_identities():
    s = np.array([1.0, 2.0, 3.0, 4.0])
    assert r_squared(s, s) == 1.0
    assert r_squared(np.full(4, s.mean()), s) == pytest.approx(0.0)
    assert r_squared(-s, s) < 0
    assert np.isnan(r_squared([1.0], [1.0]))


def test_relative_error():
    assert relative_error(1.1, 1.0) == pytest.approx(0.1)
    assert np.isnan(relative_error(1.0, 0.0)) and np.isnan(relative_error(float("nan"), 1.0))


def test_statistic_per_law():
    result = _result([("a", "drift", 1.0, 1.0, None), ("a", "drift", 2.2, 2.0, None), ("a", "drift", 3.0, 4.0, None),
                      ("b", "drift", 1.0, 1.0, None), ("a", "end", 0.0, 0.001, True), ("a", "end", 0.0, 0.3, False)])
    s = result.statistic("a", "all", "drift")
    assert (s.runs, s.pairs) == (3, 3)
    assert s.median == 2.0 and s.p90 == pytest.approx(3.6)
    assert s.median_relative_error == pytest.approx(0.1)  # errors 0, 0.1, 0.25
    assert s.r_squared == pytest.approx(1 - (0 + 0.04 + 1.0) / (42 / 9))  # spread of 1, 2, 4 about 7/3
    assert (result.statistic("a", "all", "end").met, result.statistic("a", "all", "end").judged) == (1, 2)


def test_every_row_has_the_seed_pose_and_versions():
    result = _result([("a", "drift", 1.0, 1.0, None)])
    row = result.rows[0]
    assert tuple(row) == COLUMNS
    assert row["seed"] == 5 and row["q"].startswith("[0.0")
    assert row["mujoco_version"] and row["pinocchio_version"] and row["selfmotion_version"]


def test_csv_round_trip(tmp_path):
    result = _result([("a", "drift", 1.0, 1.0, None), ("a", "settle", float("nan"), 2.0, None)])
    result.write_csv(tmp_path / "t.csv")
    with open(tmp_path / "t.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert [r["test"] for r in rows] == ["drift", "settle"]
    assert float(rows[0]["predicted"]) == 1.0 and np.isnan(float(rows[1]["predicted"]))


def test_parquet_round_trip(tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    result = _result([("a", "drift", 1.0, 1.5, None), ("a", "end", 0.0, 0.1, True)])
    result.write_parquet(tmp_path / "t.parquet")
    table = pq.read_table(tmp_path / "t.parquet").to_pydict()
    assert table["simulated"] == [1.5, 0.1] and table["met"] == [None, True] and table["seed"] == [5, 5]

"""``selfmotion bench``: the smoke bench from the command line, its outputs, one-line refusals."""

from __future__ import annotations

import csv
import json

import pytest

from selfmotion.bench.metrics import TESTS
from selfmotion.cli import main


@pytest.mark.slow
def test_bench_smoke_from_the_command_line(tmp_path, capsys):
    assert main(["bench", "--smoke", "--out", str(tmp_path), "--workers", "2", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["rows"] == 8 * len(TESTS) and report["cases_resumed"] == 0
    assert {t["target"].split(":")[0] for t in report["targets"]} >= {
        "drift", "settle time", "final equilibrium predicted in >= 98 % of runs"}
    with open(tmp_path / "table.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == report["rows"] and {r["law"] for r in rows} == {"isaaclab-osc", "robosuite-osc"}
    for name in ("summary.md", "index.html", "bench_scatter.png", "bench_boxes.png"):
        assert (tmp_path / name).stat().st_size > 0
    assert main(["bench", "--smoke", "--out", str(tmp_path), "--no-figures"]) == 0  # resumed: nothing recomputed
    assert "8 cases resumed" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [(["--laws", "nope"], "unknown law"), (["--poses", "0"], "poses"),
                                           (["--arms", "planar4"], "one degree of redundancy")])
def test_bad_input_exits_2_with_one_line(tmp_path, capsys, argv, message):
    assert main(["bench", "--out", str(tmp_path / "out"), *argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("selfmotion bench: error:") and message in err and "\n" not in err

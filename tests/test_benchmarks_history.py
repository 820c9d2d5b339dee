"""benchmarks/history.py: the README's benchmark table is the one ``run.py --markdown`` prints (row names), and
``run.py --readme`` writes it whole between the README's markers."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

import history  # noqa: E402
from harness import Row  # noqa: E402


def full_run_rows() -> list[Row]:
    """Rows of every section of a full run (names as cases.py makes them; made-up numbers)."""
    return [
        Row("planar3 kinetics (paper's arm)", "selfmotion batched (1e+05 configurations)", 100_000, 0.02),
        Row("planar3 kinetics (paper's arm)", "bare Pinocchio, loop over configurations", 20_000, 0.2),
        Row("panda kinetics (per configuration)", "selfmotion.kinetics(panda, q), loop", 2000, 0.032),
        Row("panda kinetics (per configuration)", "selfmotion.kinetics(panda, q), every field read", 2000, 0.036),
        Row("panda kinetics (per configuration)", history.ALL_TERMS, 2000, 0.0085),
        Row("panda kinetics (per configuration)", "bare Pinocchio calls + NumPy glue, loop", 2000, 0.064),
        Row("panda kinetics (per configuration)", "rtb fastest: URDF Panda jacob0/jacob0_dot + DH inertia/rne", 500,
            0.08),
        Row("tracing (one curve)", history.ALL_TERMS, 1000, 0.0042),
        Row("tracing (one curve)", "selfmotion.trace(planar3, target=[2, 0])", 1, 0.019),
        Row("tracing (one curve)", "selfmotion.trace(panda, q0)", 1, 0.07),
        Row("tracing (one curve)", "selfmotion.trace(panda, ready pose)", 1, 0.038),
        Row("selfmotion paper (all figures)", "python -m selfmotion paper --out DIR", 1, 18.0),
        Row("planar3 atlas (200 targets)", "process pool, 1 worker", 200, 29.0),
        Row("planar3 atlas (200 targets)", "process pool, 2 workers", 200, 18.0),
    ]


def test_the_readme_table_has_exactly_the_rows_markdown_prints_for_a_full_run():
    entry = history.new_entry({}, full_run_rows(), quick=False)
    printed = history.table_rows(history.BEGIN + "\n" + history.markdown(entry) + "\n" + history.END)
    assert printed == list(history.README_ROWS)  # every row of a full run is printed
    assert history.table_rows((ROOT / "README.md").read_text(encoding="utf-8")) == printed


def test_a_row_the_run_did_not_measure_says_so():
    rows = [row for row in full_run_rows() if not row.implementation.startswith("rtb")]
    table = history.markdown(history.new_entry({}, rows, quick=False))
    assert history.table_rows(history.BEGIN + "\n" + table + "\n" + history.END) == list(history.README_ROWS)
    rtb = next(line for line in table.splitlines() if "rtb fastest" in line)
    assert "not measured in this run" in rtb


def test_the_table_names_its_run_and_checks_the_targets():
    entry = history.new_entry({}, full_run_rows(), quick=False)
    table = history.markdown(entry)
    assert entry["date"][:10] in table and entry["commit"] in table and "full run" in table
    loaded = history.new_entry({"load_average_before": 7.5, "load_average_after": 9.0}, full_run_rows(), quick=False)
    assert "load average 7.5 before and 9.0 after" in history.markdown(loaded)
    single = next(line for line in table.splitlines() if line.startswith("| single Panda kinetics / `computeAll"))
    assert single.split("|")[4].strip() == "3.76x" and single.split("|")[6].strip() == "yes"  # 16 us / 4.25 us
    planar = next(line for line in table.splitlines() if line.startswith("| paper's arm"))
    assert "5 M/s" in planar and planar.split("|")[6].strip() == "yes"  # 0.2 us each: 5 M/s


def test_readme_is_written_whole_between_its_markers(tmp_path):
    entry = history.new_entry({}, full_run_rows(), quick=False)
    readme = tmp_path / "README.md"
    readme.write_text(f"intro\n{history.BEGIN}\nold table\n{history.END}\nafter\n", encoding="utf-8")
    history.write_readme(entry, readme)
    text = readme.read_text(encoding="utf-8")
    assert text.startswith("intro\n") and text.endswith("\nafter\n") and "old table" not in text
    assert history.table_rows(text) == list(history.README_ROWS)
    assert not list(tmp_path.glob("*.tmp"))
    readme.write_text("no markers\n", encoding="utf-8")
    with pytest.raises(SystemExit, match="markers|needs exactly one"):
        history.write_readme(entry, readme)
    assert readme.read_text(encoding="utf-8") == "no markers\n"  # untouched

"""The history of benchmark runs: one JSON line per run in ``benchmarks/results/history.jsonl`` (git ignores it).

Each line holds the date, the commit (``-dirty`` with uncommitted changes), the
machine, every row (median seconds, time per item, ``x time`` ratio) and the
headline numbers of issue 23 (:data:`TARGETS`), each also as a ratio to bare
Pinocchio's ``computeAllTerms`` measured in the same run: on a shared machine
the ratios are what compare between runs. :func:`compare` prints the change of
every ratio and headline between two runs; :func:`markdown` the README's table.
"""

from __future__ import annotations

import datetime
import json
import os
import subprocess
from pathlib import Path
from typing import Any

from harness import Row

RESULTS = Path(__file__).resolve().parent / "results" / "history.jsonl"
README = Path(__file__).resolve().parent.parent / "README.md"

#: Issue 23's table: key, what is measured, unit, target, and whether the target is a floor or a ceiling;
#: then the key of the same number against computeAllTerms and its target there (at the issue's 4.6 us).
TARGETS = (
    ("planar_batched_rate", "paper's arm, batched kinetics (10^5 configurations)", "M/s", 5.0, "at least",
     "planar_batched_per_configuration_over_all_terms", 1.0 / 5.0 / 4.6),
    ("trace_planar_seconds", "trace the x = 2.00 m curve, self-check included", "s", 0.08, "at most",
     "trace_planar_over_all_terms", 0.08e6 / 4.6),
    ("trace_ready_seconds", "trace the Panda ready-pose loop", "s", 0.05, "at most",
     "trace_ready_over_all_terms", 0.05e6 / 4.6),
    ("panda_single_over_all_terms", "single Panda kinetics / `computeAllTerms`", "x", 4.0, "at most",
     "panda_single_over_all_terms", 4.0),
)
#: computeAllTerms on the Panda when issue 23 set its targets, us.
ISSUE_ALL_TERMS_US = 4.6
ALL_TERMS = "bare Pinocchio computeAllTerms(q, u), loop"


def _row(rows: list[Row], section: str, implementation: str) -> Row | None:
    return next((r for r in rows if r.section.startswith(section) and r.implementation.startswith(implementation)),
                None)


def headline(rows: list[Row]) -> dict[str, float]:
    """Issue 23's numbers from the rows of a run (those whose sections ran), and each against computeAllTerms."""
    out: dict[str, float] = {}
    all_terms = _row(rows, "panda kinetics", ALL_TERMS) or _row(rows, "tracing", ALL_TERMS)
    planar = _row(rows, "planar3 kinetics", "selfmotion batched (1e+05")
    if planar is not None:
        out["planar_batched_rate"] = planar.rate / 1e6
    for key, name in (("trace_planar_seconds", "selfmotion.trace(planar3"),
                      ("trace_ready_seconds", "selfmotion.trace(panda, ready")):
        row = _row(rows, "tracing", name)
        if row is not None:
            out[key] = row.seconds
    single = _row(rows, "panda kinetics", "selfmotion.kinetics(panda, q), loop")
    peer = _row(rows, "panda kinetics", ALL_TERMS)
    if single is not None and peer is not None:
        out["panda_single_over_all_terms"] = single.per_item_us / peer.per_item_us
    if all_terms is not None:
        out["computeAllTerms_us"] = all_terms.per_item_us
        if planar is not None:
            out["planar_batched_per_configuration_over_all_terms"] = planar.per_item_us / all_terms.per_item_us
        for key in ("trace_planar_seconds", "trace_ready_seconds"):
            if key in out:
                out[key.replace("_seconds", "_over_all_terms")] = out[key] * 1e6 / all_terms.per_item_us
    return out


def _commit() -> str:
    def git(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run(["git", *args], capture_output=True, text=True, cwd=Path(__file__).resolve().parent)

    head = git("rev-parse", "--short", "HEAD")
    if head.returncode != 0:
        return "unknown"
    dirty = git("status", "--porcelain", "--untracked-files=no").stdout.strip()
    return head.stdout.strip() + ("-dirty" if dirty else "")


def new_entry(info: dict[str, Any], rows: list[Row], quick: bool, label: str = "", sections: str = "all") -> dict[str, Any]:
    """One run as a history line: date, commit, machine, every row and the headline numbers."""
    return {
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "commit": _commit(), "label": label, "sections": sections, "selfmotion_path": _selfmotion_path(),
        "quick": quick, "machine": info, "headline": headline(rows),
        "rows": {f"{r.section} | {r.implementation}": {"seconds": r.seconds, "per_item_us": r.per_item_us,
                                                          "ratio": r.ratio} for r in rows},
    }


def record(entry: dict[str, Any], path: Path = RESULTS) -> None:
    """Append ``entry`` (:func:`new_entry`) to the history: one JSON line, written whole."""
    path.parent.mkdir(parents=True, exist_ok=True)
    line = json.dumps(entry, default=str) + "\n"
    with open(path, "a", encoding="utf-8") as stream:
        stream.write(line)


def _selfmotion_path() -> str:
    """Where the measured selfmotion was imported from (a checkout other than this one's shows here)."""
    import selfmotion

    return str(Path(selfmotion.__file__).resolve().parent)


def load(path: Path = RESULTS) -> list[dict[str, Any]]:
    if not path.exists():
        return []
    with open(path, encoding="utf-8") as stream:
        return [json.loads(line) for line in stream if line.strip()]


def select(history: list[dict[str, Any]], reference: str | None, before: int | None = None) -> dict[str, Any]:
    """A run of the history: ``None`` the one before ``before`` (default: before the last); an integer its index
    (negative from the end); otherwise the last run whose commit or date starts with ``reference``, or whose
    label is ``reference``."""
    last = len(history) - 1 if before is None else before
    if reference is None:
        if last < 1:
            raise SystemExit("no earlier run to compare with: run the benchmarks once more first")
        return history[last - 1]
    try:
        return history[int(reference)]
    except ValueError:
        pass
    except IndexError:
        raise SystemExit(f"no run {reference} in the history ({len(history)} runs)") from None
    matches = [entry for entry in history[:last + 1] if entry["commit"].startswith(reference)
               or entry["date"].startswith(reference) or entry.get("label") == reference]
    if not matches:
        raise SystemExit(f"no run with commit or date {reference!r} in {RESULTS}")
    return matches[-1]


def _change(old: float | None, new: float | None) -> str:
    if old is None or new is None or old == 0:
        return "-"
    return f"{(new / old - 1) * 100:+.1f} %"


def compare(new: dict[str, Any], old: dict[str, Any]) -> str:
    """The change of every headline number and every row's ratio from ``old`` to ``new``."""
    def name(entry: dict[str, Any]) -> str:
        return f"{entry['commit']}{' ' + entry['label'] if entry.get('label') else ''} ({entry['date']})"

    lines = [f"# change from {name(old)} to {name(new)}",
             f"{'quantity':78s} {'before':>11s} {'after':>11s} {'change':>9s}"]
    for key in sorted(set(old["headline"]) | set(new["headline"])):
        a, b = old["headline"].get(key), new["headline"].get(key)
        lines.append(f"{key:78s} {_fmt(a):>11s} {_fmt(b):>11s} {_change(a, b):>9s}")
    for name in new["rows"]:
        a = old["rows"].get(name, {}).get("ratio")
        b = new["rows"][name].get("ratio")
        if a is not None or b is not None:
            lines.append(f"{('x time: ' + name)[:78]:78s} {_fmt(a):>11s} {_fmt(b):>11s} {_change(a, b):>9s}")
    return "\n".join(lines)


def _fmt(value: float | None) -> str:
    return "-" if value is None else f"{value:.4g}"


#: The row names of the README's table (:func:`markdown`), in order (each printed, measured in the run or not).
README_ROWS = (
    "paper's arm, batched kinetics (10^5 configurations)",
    "trace the x = 2.00 m curve, self-check included",
    "trace the Panda ready-pose loop",
    "single Panda kinetics / `computeAllTerms`",
    "single Panda kinetics, every field read / `computeAllTerms`",
    "single Panda kinetics / the same Pinocchio calls with NumPy glue",
    "single Panda kinetics / rtb fastest (its own Panda model)",
    "trace a Panda loop from `q0`",
    "`selfmotion paper` (all figures, in a subprocess)",
    "atlas of 200 planar targets, 1 vs 2 workers",
)
#: Where :func:`markdown` puts its table in README.md: between these lines, replaced whole by ``run.py --readme``.
BEGIN, END = "<!-- benchmarks/run.py --readme: begin -->", "<!-- benchmarks/run.py --readme: end -->"


def _find(rows: dict[str, dict[str, Any]], section: str, implementation: str) -> dict[str, Any] | None:
    return next((value for name, value in rows.items()
                 if name.split(" | ")[0].startswith(section) and name.split(" | ", 1)[1].startswith(implementation)),
                None)


def _lines(entry: dict[str, Any]) -> list[tuple[str, str, str, str, str, str]]:
    """(measurement, selfmotion, peer in the same run, ratio, target, met) of every README row the run measured."""
    numbers, rows = entry["headline"], entry["rows"]
    lines = []
    targets = {label: (target, kind, unit) for _, label, unit, target, kind, _, _ in TARGETS}

    def met(label: str, value: float) -> tuple[str, str]:
        target, kind, unit = targets[label]
        ok = value >= target if kind == "at least" else value <= target
        return f"{'>=' if kind == 'at least' else '<='} {target:g} {unit}".replace(" x", "x"), "yes" if ok else "no"

    all_terms = numbers.get("computeAllTerms_us")
    planar, pinocchio = (_find(rows, "planar3 kinetics", "selfmotion batched (1e+05"),
                         _find(rows, "planar3 kinetics", "bare Pinocchio"))
    if planar is not None:
        label = README_ROWS[0]
        peer = f"bare Pinocchio loop {pinocchio['per_item_us']:.3g} us" if pinocchio else ""
        ratio = f"{pinocchio['per_item_us'] / planar['per_item_us']:.0f}x faster" if pinocchio else ""
        lines.append((label, f"{1 / planar['per_item_us']:.3g} M/s ({planar['per_item_us']:.3g} us each)", peer, ratio,
                      *met(label, 1 / planar["per_item_us"])))
    for label, key in ((README_ROWS[1], "trace_planar_seconds"), (README_ROWS[2], "trace_ready_seconds")):
        if key in numbers:
            calls = numbers.get(key.replace("_seconds", "_over_all_terms"))
            lines.append((label, f"{numbers[key]:.3g} s", f"`computeAllTerms` {all_terms:.3g} us" if all_terms else "",
                          f"{calls:,.0f} `computeAllTerms` calls" if calls else "", *met(label, numbers[key])))
    single = _find(rows, "panda kinetics", "selfmotion.kinetics(panda, q), loop")
    read = _find(rows, "panda kinetics", "selfmotion.kinetics(panda, q), every field read")
    if single is not None:
        peers = ((README_ROWS[3], single, ALL_TERMS, "`computeAllTerms`"),
                 (README_ROWS[4], read, ALL_TERMS, "`computeAllTerms`"),
                 (README_ROWS[5], single, "bare Pinocchio calls + NumPy glue", "the same Pinocchio calls + NumPy glue"),
                 (README_ROWS[6], single, "rtb fastest", "rtb fastest"))
        for label, mine, name, shown in peers:
            peer = _find(rows, "panda kinetics", name)
            if peer is None or mine is None:
                continue
            ratio = mine["per_item_us"] / peer["per_item_us"]
            target, ok = met(label, ratio) if label in targets else ("", "")
            lines.append((label, f"{mine['per_item_us']:.3g} us", f"{shown} {peer['per_item_us']:.3g} us",
                          f"{ratio:.3g}x" if ratio >= 1 else f"{1 / ratio:.3g}x faster", target, ok))
    loop = _find(rows, "tracing", "selfmotion.trace(panda, q0)")
    if loop is not None:
        lines.append((README_ROWS[7], f"{loop['seconds']:.3g} s", "", "", "", ""))
    paper = _find(rows, "selfmotion paper", "python -m selfmotion paper")
    if paper is not None:
        lines.append((README_ROWS[8], f"{paper['seconds']:.3g} s", "", "", "", ""))
    one, two = _find(rows, "planar3 atlas", "process pool, 1 worker"), _find(rows, "planar3 atlas", "process pool, 2")
    if one is not None and two is not None:
        lines.append((README_ROWS[9], f"{one['seconds']:.3g} s / {two['seconds']:.3g} s", "",
                      f"{one['seconds'] / two['seconds']:.2f}x", "", ""))
    return lines


def markdown(entry: dict[str, Any]) -> str:
    """The README's benchmark table of one run, in Markdown: issue 23's rows with their targets, then the other
    rows of ``run.py``; the run's date, commit and kind above it (``run.py --readme`` puts it in README.md)."""
    kind = "quick run" if entry.get("quick") else "full run" if entry.get("sections") in (None, "all") else \
        f"run of {entry['sections']}"
    info = entry.get("machine", {})
    load = (f"; load average {info['load_average_before']} before and {info['load_average_after']} after it "
            "(other jobs on the shared cores)") if info.get("load_average_before") is not None else ""
    lines = [f"`python benchmarks/run.py` ({kind}) of {entry['date'][:16].replace('T', ' ')} UTC, commit "
             f"{entry['commit']}, on this project's 2-core machine{load} (CPU time; medians of the repeats; every "
             "ratio against its peer measured in the same run):", "",
             "| measurement | selfmotion | peer in the same run | ratio | target | met |",
             "|---|---|---|---|---|---|"]
    measured = {cells[0]: cells for cells in _lines(entry)}
    # Every row, in order: one the run did not measure (a section left out, rtb not installed) says so.
    lines += ["| " + " | ".join(measured.get(name, (name, "not measured in this run", "", "", "", ""))) + " |"
              for name in README_ROWS]
    return "\n".join(lines)


def issue_table(entry: dict[str, Any]) -> str:
    """Issue 23's table for one run, in Markdown, each number also in ``computeAllTerms`` calls of the same run."""
    numbers = entry["headline"]
    lines = [f"Run of {entry['date'][:10]}, commit {entry['commit']}"
             + (f"; `computeAllTerms` {numbers['computeAllTerms_us']:.2f} us in the same run" if
                "computeAllTerms_us" in numbers else "") + ":", "",
             "| measurement | this run | target | met | in `computeAllTerms` calls | target there | met |",
             "|---|---|---|---|---|---|---|"]
    for key, label, unit, target, kind, ratio_key, ratio_target in TARGETS:
        if key not in numbers:
            continue
        value = numbers[key]
        met = value >= target if kind == "at least" else value <= target
        ratio = numbers.get(ratio_key)
        ratio_met = "-" if ratio is None else ("yes" if ratio <= ratio_target else "no")
        ratio_text = "-" if ratio is None else f"{ratio:.3g}"
        lines.append(f"| {label} | {value:.3g} {unit} | {kind} {target:g} {unit} | {'yes' if met else 'no'} "
                     f"| {ratio_text} | at most {ratio_target:.3g} | {ratio_met} |")
    lines += ["", f"(`computeAllTerms` calls: the time over one `computeAllTerms` of the same run; the targets there "
              f"are issue 23's at its {ISSUE_ALL_TERMS_US} us.)"]
    return "\n".join(lines)


def replace_block(text: str, table: str) -> str:
    """``text`` with the lines between :data:`BEGIN` and :data:`END` replaced by ``table``."""
    if text.count(BEGIN) != 1 or text.count(END) != 1 or text.index(BEGIN) > text.index(END):
        raise SystemExit(f"README.md needs exactly one {BEGIN!r} line and, after it, one {END!r} line")
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    return f"{head}{BEGIN}\n{table}\n{END}{tail}"


def table_rows(text: str) -> list[str]:
    """The measurement names (first column) of the table between :data:`BEGIN` and :data:`END` of ``text``."""
    block = text.split(BEGIN, 1)[1].split(END, 1)[0]
    return [line.split("|")[1].strip() for line in block.splitlines()
            if line.startswith("|") and not line.startswith("|---") and "| measurement |" not in line]


def write_readme(entry: dict[str, Any], path: Path = README) -> None:
    """Put :func:`markdown` of ``entry`` between the markers of README.md (written whole: a temporary file, renamed)."""
    text = replace_block(path.read_text(encoding="utf-8"), markdown(entry))
    temporary = path.with_name(path.name + ".tmp")
    temporary.write_text(text, encoding="utf-8")
    os.replace(temporary, path)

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
import subprocess
from pathlib import Path
from typing import Any

from harness import Row

RESULTS = Path(__file__).resolve().parent / "results" / "history.jsonl"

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
    single, peer = _row(rows, "panda kinetics", "selfmotion.kinetics(panda, q)"), _row(rows, "panda kinetics", ALL_TERMS)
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


def record(info: dict[str, Any], rows: list[Row], quick: bool, label: str = "", path: Path = RESULTS) -> dict[str, Any]:
    """Append this run to the history (one JSON line, written whole) and return it."""
    entry = {
        "date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        "commit": _commit(), "label": label, "selfmotion_path": _selfmotion_path(), "quick": quick, "machine": info, "headline": headline(rows),
        "rows": {f"{r.section} | {r.implementation}": {"seconds": r.seconds, "per_item_us": r.per_item_us,
                                                          "ratio": r.ratio} for r in rows},
    }
    path.parent.mkdir(parents=True, exist_ok=True)
    line = json.dumps(entry, default=str) + "\n"
    with open(path, "a", encoding="utf-8") as stream:
        stream.write(line)
    return entry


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


def markdown(entry: dict[str, Any]) -> str:
    """Issue 23's table for one run, in Markdown (for benchmarks/README.md)."""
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

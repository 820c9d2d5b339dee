"""The bench's summary (Markdown), figures and HTML page, and the targets of issue 22 item 4.

Targets: drift prediction median relative error <= 2 % and R^2 >= 0.99; settle-time prediction median
relative error <= 10 %; the final equilibrium predicted (the run ends within the settle band of ``sigma*``) in
>= 98 % of runs; each prediction >= 100 x faster than the simulation it predicts (median wall times of the
same run). A target missed is said so, per law, with the runs that show why (their notes: a diverged run
is a sampled-control effect, a task warning a task error too large for the 1-D law, a crossed limit).
"""

from __future__ import annotations

import html
from pathlib import Path
from typing import Any

import numpy as np

from .metrics import TESTS
from .results import BenchResult, Statistic
from .results import r_squared
from ..io import save_figure
from ..io import write_text

SUMMARY_TESTS = TESTS
UNITS = {"drift": "rad/s", "settle": "s", "settle-envelope": "s", "settle-full": "s", "end": "rad", "end-static": "rad", "end-tip": "m",
         "coupling-position": "m/rad",
         "coupling-orientation": "rad/rad", "effort": "N^2 m^2 s", "peak-torque": "of limit", "margin": "rad",
         "rate": "1 = stable", "min-rate": "Hz"}


def _g(value: float, digits: int = 3) -> str:
    return "-" if not np.isfinite(value) else f"{value:.{digits}g}"


def _pct(value: float) -> str:
    return "-" if not np.isfinite(value) else f"{100 * value:.2f} %"


def targets(result: BenchResult) -> list[tuple[str, str, bool, str]]:
    """``(target, measured, met, reason)`` of item 4, over every law and arm of the run."""
    out = []
    laws = result.laws
    drift = _pooled(result, "drift")
    worst = _misses(result, "drift", 0.02)
    out.append(("drift: median relative error <= 2 % and R^2 >= 0.99",
                f"{_pct(drift.median_relative_error)}, R^2 {_g(drift.r_squared, 4)} ({drift.pairs} runs with both; "
                f"{excluded_runs(result, 'drift')})",
                bool(drift.median_relative_error <= 0.02 and drift.r_squared >= 0.99), worst))
    for test, model in (("settle", ""), ("settle-full", " (the full linear loop)")):
        if test != "settle" and not any(r["test"] == test for r in result.rows):
            continue  # a table from before the full loop
        settle = _pooled(result, test)
        out.append((f"settle time: median relative error <= 10 %{model}",
                    f"{_pct(settle.median_relative_error)} ({settle.pairs} of {settle.runs} runs with both)",
                    bool(settle.median_relative_error <= 0.10), _misses(result, test, 0.10)))
    for test, model in (("end", ""), ("end-static", " (the full static model)")):
        ends = end_accounting(result, test)
        judged = ends["predicted"] + ends["diverged, as predicted"] + len(ends["missed"])
        share = (ends["predicted"] + ends["diverged, as predicted"]) / judged if judged else float("nan")
        if test != "end" and not any(r["test"] == test for r in result.rows):
            continue  # a table from before the static model
        out.append((f"final equilibrium predicted in >= 98 % of runs{model}",
                    f"{ends['predicted'] + ends['diverged, as predicted']} of {judged} ({_pct(share)}): "
                    f"{ends['predicted']} ended where predicted, {ends['diverged, as predicted']} diverged, as "
                    f"predicted; {ends['not judged']} not judged (predicted settle longer than the run); "
                    f"{ends['no prediction']} with no prediction",
                    bool(share >= 0.98), _examples(ends["missed"])))
    rate = [r for r in result.rows if r["test"] == "rate" and r["met"] is not None]
    agree = sum(bool(r["met"]) for r in rate)
    out.append(("rate: the sampled-control check agrees with MuJoCo", f"{agree} of {len(rate)}",
                bool(rate) and agree == len(rate), _examples([r for r in rate if not r["met"]])))
    for test in ("drift", "settle"):
        # timed against runs that completed: a diverged run stops early, and its wall time says nothing
        rows = [r for r in result.rows if r["test"] == test and np.isfinite(r["sim_seconds"])
                and np.isfinite(r["predict_seconds"]) and np.isfinite(r["simulated"]) and r["law"] in laws]
        if rows:
            out.append(_speed_row(test, rows))
    return out


def _speed_row(test: str, rows: list[dict[str, Any]]) -> tuple[str, str, bool, str]:
    """The speed target's row: judged with the prediction's trace counted in full (a question about one law at
    one pose traces its curve), beside the law's own share (the bench traces a pose once for all its laws)."""

    def trace(r: dict[str, Any]) -> float:
        value = r.get("trace_seconds")
        return 0.0 if value is None or not np.isfinite(value) else float(value)

    whole = [r["sim_seconds"] / (r["predict_seconds"] + trace(r)) for r in rows]
    own = [r["sim_seconds"] / r["predict_seconds"] for r in rows]
    ratio = float(np.median(whole))
    slowest = rows[int(np.argmin(whole))]
    traced = [trace(r) for r in rows]
    return (f"{test} prediction >= 100 x faster than its simulation",
            f"median {ratio:.3g} x with its trace (simulation {np.median([r['sim_seconds'] for r in rows]):.3g} s, "
            f"prediction {np.median([r['predict_seconds'] for r in rows]):.3g} s + trace "
            f"{np.median(traced):.3g} s); the law's own prediction alone (the trace shared by a pose's laws): "
            f"median {float(np.median(own)):.3g} x", bool(ratio >= 100),
            f"slowest ratio {min(whole):.2g} x ({slowest['law']} on {slowest['arm']}): the prediction traces the "
            "curve (Pinocchio calls from Python at every step) and probes the controller (a Python step) at every "
            "traced sample of its window, while the simulation runs compiled steps")


def excluded_runs(result: BenchResult, test: str) -> str:
    """Every run of ``test`` left out of its error statistics, counted by why (the first clause of its note)."""
    why: dict[str, int] = {}
    for r in result.rows:
        if r["test"] != test or (np.isfinite(r["predicted"]) and np.isfinite(r["simulated"])):
            continue
        side = "no prediction" if not np.isfinite(r["predicted"]) else "no simulated value"
        reason = f"{r['law']}, {side}: " + _reason(r["note"], _PREDICTION_WORDS if side == "no prediction"
                                                   else _SIMULATION_WORDS)
        why[reason] = why.get(reason, 0) + 1
    if not why:
        return "none excluded"
    return f"{sum(why.values())} excluded: " + "; ".join(f"{n} {reason}" for reason, n in sorted(why.items()))


#: Words of the note's clause that says why a value is missing, by side (the first clause otherwise).
_PREDICTION_WORDS = ("no prediction", "diverges", "not quadratic", "no speed law", "blow-up", "left the curve")
_SIMULATION_WORDS = ("MuJoCo run ",)


def _reason(note: str, words: tuple[str, ...]) -> str:
    """The clause of ``note`` (``;``-separated) that names one of ``words``, cut before its details."""
    clauses = [c.strip() for c in note.split(";") if c.strip()]
    chosen = next((c for c in clauses if any(w in c for w in words)), clauses[0] if clauses else "no reason given")
    chosen = chosen.removeprefix("no prediction: ")
    return chosen.split(" (")[0].split(": speed cap")[0]


def end_accounting(result: BenchResult, test: str = "end") -> dict[str, Any]:
    """The ``end`` (or ``end-static``) runs by outcome: ended where predicted; diverged where the sampled-control
    check said the loop is unstable at its rate (a correct prediction of no equilibrium); not judged (the run
    shorter than its predicted settle time); no prediction; and the rows of the runs that missed."""
    unstable = {(r["law"], r["arm"], r["pose"]) for r in result.rows if r["test"] == "rate" and r["predicted"] == 0.0}
    out: dict[str, Any] = {"predicted": 0, "diverged, as predicted": 0, "not judged": 0, "no prediction": 0,
                           "missed": []}
    for r in result.rows:
        if r["test"] != test:
            continue
        diverged = "MuJoCo run diverged" in r["note"]
        if diverged and (r["law"], r["arm"], r["pose"]) in unstable:
            out["diverged, as predicted"] += 1
        elif r["met"] is None:
            out["not judged" if np.isfinite(r["predicted"]) else "no prediction"] += 1
        elif r["met"]:
            out["predicted"] += 1
        else:
            out["missed"].append(r)
    return out


def _pooled(result: BenchResult, test: str) -> Statistic:
    rows = [r for r in result.rows if r["test"] == test]

    p = np.array([r["predicted"] for r in rows], dtype=float)
    s = np.array([r["simulated"] for r in rows], dtype=float)
    both = np.isfinite(p) & np.isfinite(s)
    errors = np.array([r["relative_error"] for r in rows], dtype=float)
    errors = errors[np.isfinite(errors)]
    return Statistic("all", "all", test, len(rows), int(both.sum()), float(np.median(s[both])) if both.any()
                     else float("nan"), float("nan"), float(np.median(errors)) if errors.size else float("nan"),
                     r_squared(p[both], s[both]), 0, 0)


def _misses(result: BenchResult, test: str, tolerance: float) -> str:
    rows = [r for r in result.rows if r["test"] == test]
    bad = [r for r in rows if not (r["relative_error"] <= tolerance)]
    return _examples(bad)


def _examples(rows: list[dict[str, Any]], count: int = 4) -> str:
    if not rows:
        return ""
    by_law: dict[str, int] = {}
    for r in rows:
        by_law[r["law"]] = by_law.get(r["law"], 0) + 1
    listed = ", ".join(f"{law} {n}" for law, n in sorted(by_law.items(), key=lambda kv: -kv[1]))
    shown = "; ".join(f"{r['law']}/{r['arm']}/pose {r['pose']}: predicted {_g(r['predicted'])}, simulated "
                      f"{_g(r['simulated'])}" + (f" ({r['note']})" if r["note"] else "") for r in rows[:count])
    return f"{len(rows)} runs outside (by law: {listed}); e.g. {shown}"


def summary_markdown(result: BenchResult, figures: dict[str, str] | None = None) -> str:
    """The Markdown summary: the run, the targets of item 4, and per law and arm each test's statistics."""
    lines = [f"Bench: {len(result.laws)} laws x {len(result.arms)} arms x {result.poses} poses (seed {result.seed}),"
             f" {len(result.rows)} rows; selfmotion {result.versions['selfmotion']}, MuJoCo "
             f"{result.versions['mujoco']}, Pinocchio {result.versions['pinocchio']}; {result.wall_seconds:.0f} s on "
             f"{result.engine}" + (f" ({result.resumed} cases resumed)" if result.resumed else "") + ".", "",
             "### Targets (issue 22 item 4)", "", "| target | measured | | why missed (runs) |", "|---|---|---|---|"]
    for target, measured, met, reason in targets(result):
        lines.append(f"| {target} | {measured} | {'met' if met else 'missed'} | {'' if met else reason} |")
    lines += ["", "### Targets per law and per arm", "",
              "| law / arm | drift median rel. error | drift R^2 | settle median rel. error | ends predicted | "
              "rate check agrees | verdict |", "|---|---|---|---|---|---|---|"]
    for key, value in [("law", law) for law in result.laws] + [("arm", arm) for arm in result.arms]:
        lines.append(_target_row(result, key, value))
    lines += ["", "### Per law (all arms)", "",
              "| law | test | unit | runs | median | 90 % | median rel. error | R^2 | met |",
              "|---|---|---|---|---|---|---|---|---|"]
    for law in result.laws:
        for test in SUMMARY_TESTS:
            lines.append(_stat_row(result.statistic(law, "all", test), law, test))
    lines += ["", "### Per law and arm: drift and settle", "",
              "| law | arm | test | runs | median | 90 % | median rel. error | R^2 | met |",
              "|---|---|---|---|---|---|---|---|---|"]
    for law in result.laws:
        for arm in result.arms:
            for test in ("drift", "settle", "settle-full", "end", "end-static", "end-tip"):
                s = result.statistic(law, arm, test)
                lines.append(f"| {law} | {arm} | {test} | {s.runs} | {_g(s.median)} | {_g(s.p90)} | "
                             f"{_pct(s.median_relative_error)} | {_g(s.r_squared, 4)} | "
                             f"{f'{s.met}/{s.judged}' if s.judged else ''} |")
    for name, path in (figures or {}).items():
        lines += ["", f"![{name}]({path})"]
    return "\n".join(lines) + "\n"


def _target_row(result: BenchResult, key: str, value: str) -> str:
    """The item-4 targets over the rows with ``key == value`` (a law or an arm)."""

    def rows(test: str) -> list[dict[str, Any]]:
        return [r for r in result.rows if r["test"] == test and r[key] == value]

    def errors(test: str) -> np.ndarray:
        e = np.array([r["relative_error"] for r in rows(test)], dtype=float)
        return e[np.isfinite(e)]

    drift = rows("drift")
    p = np.array([r["predicted"] for r in drift], dtype=float)
    s = np.array([r["simulated"] for r in drift], dtype=float)
    both = np.isfinite(p) & np.isfinite(s)
    drift_error = float(np.median(errors("drift"))) if errors("drift").size else float("nan")
    drift_r2 = r_squared(p[both], s[both])
    settle_error = float(np.median(errors("settle"))) if errors("settle").size else float("nan")
    ends = [r for r in rows("end") if np.isfinite(r["predicted"]) and r["met"] is not None]
    unstable = {(r["law"], r["arm"], r["pose"]) for r in rows("rate") if r["predicted"] == 0.0}
    met = sum(bool(r["met"]) or ("MuJoCo run diverged" in r["note"] and (r["law"], r["arm"], r["pose"]) in unstable)
              for r in ends)
    rate = [r for r in rows("rate") if r["met"] is not None]
    agreed = sum(bool(r["met"]) for r in rate)
    verdict = []
    if np.isfinite(drift_error):
        verdict.append("drift " + ("met" if drift_error <= 0.02 and drift_r2 >= 0.99 else "missed"))
    if np.isfinite(settle_error):
        verdict.append("settle " + ("met" if settle_error <= 0.10 else "missed"))
    if ends:
        verdict.append("ends " + ("met" if met >= 0.98 * len(ends) else "missed"))
    return (f"| {value} | {_pct(drift_error)} | {_g(drift_r2, 4)} | {_pct(settle_error)} | "
            f"{f'{met}/{len(ends)}' if ends else '-'} | {f'{agreed}/{len(rate)}' if rate else '-'} | "
            f"{', '.join(verdict) or 'no prediction'} |")


def _stat_row(s: Statistic, law: str, test: str) -> str:
    return (f"| {law} | {test} | {UNITS[test]} | {s.runs} | {_g(s.median)} | {_g(s.p90)} | "
            f"{_pct(s.median_relative_error)} | {_g(s.r_squared, 4)} | {f'{s.met}/{s.judged}' if s.judged else ''} |")


def draw_figures(result: BenchResult, folder: Path) -> dict[str, str]:
    """Predicted vs simulated per test (coloured by law) and per-law box plots of drift and settle time."""
    from matplotlib.figure import Figure  # no pyplot: the library never picks a backend
    from matplotlib.ticker import NullFormatter


    tests = ("drift", "settle", "end", "end-static", "effort", "peak-torque", "margin", "end-tip")
    figure = Figure(figsize=(17, 8))
    axes = figure.subplots(2, 4)
    for axis, test in zip(axes.flat, tests):
        for index, law in enumerate(result.laws):
            p, s = result.column("predicted", law=law, test=test), result.column("simulated", law=law, test=test)
            keep = np.isfinite(p) & np.isfinite(s)
            axis.scatter(p[keep], s[keep], s=12, color=f"C{index % 10}", label=law, alpha=0.7)
        log = test in ("drift", "settle", "effort")  # positive, over decades
        finite = [v for r in result.rows if r["test"] == test and np.isfinite(r["predicted"])
                  and np.isfinite(r["simulated"]) for v in (r["predicted"], r["simulated"]) if not log or v > 0]
        if finite:
            lo, hi = min(finite), max(finite)
            axis.plot([lo, hi], [lo, hi], color="0.5", lw=0.8)
        if log and finite:
            axis.set_xscale("log")
            axis.set_yscale("log")
            axis.xaxis.set_minor_formatter(NullFormatter())  # a span under a decade labels every minor tick: overlap
            axis.yaxis.set_minor_formatter(NullFormatter())
        axis.set_title(f"{test} ({UNITS[test]})")
        axis.set_xlabel("predicted")
        axis.set_ylabel("MuJoCo")
    axes.flat[0].legend(fontsize=7)
    figure.tight_layout()
    paths = {"predicted vs simulated": "bench_scatter.png"}
    save_figure(figure, folder / paths["predicted vs simulated"])
    figure = Figure(figsize=(12, 4))
    axes = figure.subplots(1, 2)
    for axis, test in zip(axes, ("drift", "settle")):
        data = [result.column("simulated", law=law, test=test) for law in result.laws]
        data = [d[np.isfinite(d)] for d in data]
        axis.boxplot([d if d.size else np.array([np.nan]) for d in data], tick_labels=list(result.laws))
        axis.set_title(f"{test} ({UNITS[test]}), MuJoCo")
        if any(d.size and np.all(d > 0) for d in data):
            axis.set_yscale("log")  # drift spans 1e-5 to 50 rad/s across the laws
        axis.tick_params(axis="x", rotation=30)
    figure.tight_layout()
    paths["drift and settle by law"] = "bench_boxes.png"
    save_figure(figure, folder / paths["drift and settle by law"])
    return paths


def html_page(markdown: str) -> str:
    """A self-contained HTML page of the summary (tables as HTML, images by relative path)."""
    body: list[str] = []
    table: list[list[str]] = []

    def flush() -> None:
        if table:
            head, rows = table[0], table[2:]
            body.append("<table><tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in head) + "</tr>"
                        + "".join("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in r) + "</tr>" for r in rows)
                        + "</table>")
            table.clear()

    for line in markdown.splitlines():
        if line.startswith("|"):
            table.append([cell.strip() for cell in line.strip("|").split("|")])
            continue
        flush()
        if line.startswith("### "):
            body.append(f"<h3>{html.escape(line[4:])}</h3>")
        elif line.startswith("!["):
            alt, src = line[2:].split("](")
            body.append(f'<img src="{html.escape(src.rstrip(")"))}" alt="{html.escape(alt)}" style="max-width:100%">')
        elif line.strip():
            body.append(f"<p>{html.escape(line)}</p>")
    flush()
    style = ("body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
             "td,th{border:1px solid #ccc;padding:2px 6px}")
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>Null-space laws compared</title><style>{style}"
            f"</style></head><body><h1>Null-space laws compared</h1>{''.join(body)}</body></html>\n")


def write_report(result: BenchResult, folder: str | Path, *, parquet: bool = False, figures: bool = True) -> Path:
    """Write ``table.csv`` (and ``table.parquet``), the figures, ``summary.md`` and ``index.html`` into ``folder``."""

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    result.write_csv(out / "table.csv")
    if parquet:
        result.write_parquet(out / "table.parquet")
    drawn = draw_figures(result, out) if figures else {}
    markdown = summary_markdown(result, drawn)
    write_text(out / "summary.md", markdown)
    write_text(out / "index.html", html_page(markdown))
    return out

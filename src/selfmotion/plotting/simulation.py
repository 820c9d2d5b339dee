"""Simulated self-motions compared across schemes (the paper's Figs. 6 and 7).

A 2 x 2 grid: one column per initial direction of the self-motion (``+u`` and
``-u``, the paper's clockwise / counterclockwise), the joint-velocity norm
``|qd|`` (rad/s) on top and the joint-torque norm ``|tau|`` (N m) below,
against time (s), one line per scheme. A run that diverged ends with a cross
at its stop time, and a dotted vertical line marks that time.
"""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..errors import InvalidInputError
from ..simulation.run import SimulationResult
from ..styles import SCHEME_STYLES as SHARED_SCHEME_STYLES

#: Line styles by scheme name (Matplotlib keywords, from :data:`selfmotion.styles.SCHEME_STYLES`);
#: other schemes get Matplotlib's cycle.
SCHEME_STYLES: dict[str, dict[str, Any]] = {
    name: dict(color=style.color, linestyle=style.matplotlib_linestyle, linewidth=style.width, label=style.label)
    for name, style in SHARED_SCHEME_STYLES.items()
}

DIRECTION_TITLES = {"+": "initial self-motion along $+u$", "-": "initial self-motion along $-u$"}


def _needs_log(values: list[np.ndarray], threshold: float) -> bool:
    positive = np.concatenate([v[np.isfinite(v) & (v > 0)] for v in values]) if values else np.array([])
    return positive.size > 0 and float(positive.max() / positive.min()) > threshold


def _tick_label(value: float, _: Any = None) -> str:
    """Plain numbers from 0.01 to 1000, powers of ten beyond."""
    if value <= 0:
        return ""
    exponent = np.log10(value)
    if 1e-2 <= value < 1e4:
        return f"{value:g}"
    if abs(exponent - round(exponent)) < 1e-9:
        return f"$10^{{{int(round(exponent))}}}$"
    return f"{value:.0e}"


def _plain_log_ticks(axis: Any) -> None:
    """Readable log ticks: 1-2-5 steps over a narrow range, decades over a wide one."""
    from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter

    low, high = axis.get_ylim()
    decades = np.log10(high / low) if low > 0 else np.inf
    subs = (1.0, 2.0, 5.0) if decades < 2.5 else (1.0,)
    step = max(1, int(np.ceil(decades / 7))) if np.isfinite(decades) else 1
    axis.yaxis.set_major_locator(LogLocator(base=10.0 ** step if subs == (1.0,) else 10.0, subs=subs))
    axis.yaxis.set_major_formatter(FuncFormatter(_tick_label))
    axis.yaxis.set_minor_formatter(NullFormatter())


def _add_early_inset(axis: Any, runs: Mapping[str, SimulationResult], field: str, until: float,
                     logarithmic: bool) -> Any:
    """A zoom on ``[0, until]`` s in the upper part of ``axis`` (headroom is added above the data)."""
    low, high = axis.get_ylim()
    if logarithmic:
        axis.set_ylim(low, low * (high / low) ** (1.0 / 0.52))
    else:
        axis.set_ylim(low, low + (high - low) / 0.52)
    inset = axis.inset_axes([0.30, 0.56, 0.44, 0.40])
    top = 0.0
    for scheme, result in runs.items():
        keep = result.t <= until
        series = getattr(result, field)[keep]
        inset.plot(result.t[keep], series, **{k: v for k, v in SCHEME_STYLES.get(scheme, {}).items() if k != "label"})
        top = max(top, float(np.max(series)) if series.size else 0.0)
    inset.set_xlim(0.0, until)
    inset.set_ylim(0.0, 1.1 * top)
    inset.tick_params(labelsize=7)
    inset.set_title(f"first {until:g} s", fontsize=7, pad=2)
    inset.grid(True, alpha=0.3)
    return inset


def plot_simulation_comparison(runs: Mapping[str, Mapping[str, SimulationResult]], *, title: str | None = None,
                               log_scale: bool | str = "auto", log_threshold: float = 30.0,
                               reference: Mapping[str, float] | None = None, inset_until: float | None = None,
                               figsize: tuple[float, float] = (10.0, 6.6)) -> Any:
    """Joint-velocity and torque norms against time, per direction (columns) and scheme (lines).

    Args:
        runs: ``{direction: {scheme: result}}``, directions "+" and/or "-".
        title: figure title.
        log_scale: ``True``/``False``, or "auto": a logarithmic y axis for a row
            whose values span more than ``log_threshold`` (a diverging run).
        reference: optional ``{"speed": value, "torque": value}`` drawn as thin
            horizontal lines (e.g. the initial speed).
        inset_until: if given (s), each torque panel gets a linear-scale zoom
            on its first ``inset_until`` seconds (for long runs whose start
            would be unreadable).

    Returns:
        the Matplotlib figure; ``figure.axes`` are ordered row by row
        (speed "+", speed "-", torque "+", torque "-").
    """
    import matplotlib.pyplot as plt

    directions = [d for d in ("+", "-") if d in runs] + [d for d in runs if d not in ("+", "-")]
    if not directions or not all(runs[d] for d in directions):
        raise InvalidInputError("runs must map each direction to at least one {scheme: SimulationResult}")
    figure, grid = plt.subplots(2, len(directions), figsize=figsize, sharex="col", squeeze=False,
                                constrained_layout=True)
    rows = (("speed", "joint velocity norm $|\\dot q|$ (rad/s)"), ("torque_norm", "torque norm $|\\tau|$ (N m)"))
    for row, (field, ylabel) in enumerate(rows):
        values = [getattr(result, field) for d in directions for result in runs[d].values()]
        logarithmic = _needs_log(values, log_threshold) if log_scale == "auto" else bool(log_scale)
        for column, direction in enumerate(directions):
            axis = grid[row, column]
            for scheme, result in runs[direction].items():
                style = dict(SCHEME_STYLES.get(scheme, dict(label=scheme)))
                series = getattr(result, field)
                axis.plot(result.t, series, **style)
                if result.diverged:
                    axis.plot(result.t[-1], series[-1], marker="X", markersize=9, color=style.get("color", "k"),
                              markeredgecolor="black", linestyle="none", zorder=5)
                    axis.axvline(result.t[-1], color=style.get("color", "k"), linestyle=":", linewidth=1.0)
                    if row == 0:
                        axis.annotate(f"{scheme} diverged\nat t = {result.t[-1]:.2f} s", (result.t[-1], series[-1]),
                                      xytext=(-14, 0), textcoords="offset points", ha="right", va="center",
                                      fontsize=8, color=style.get("color", "k"),
                                      bbox=dict(boxstyle="round,pad=0.2", facecolor="white", edgecolor="none", alpha=0.85))
            if reference and field.split("_")[0] in reference:
                axis.axhline(reference[field.split("_")[0]], color="0.6", linewidth=0.7, zorder=0)
            if logarithmic:
                axis.set_yscale("log")
            else:
                axis.set_ylim(bottom=0.0)
            axis.grid(True, which="major", alpha=0.3)
            axis.set_xlim(0.0, max(float(r.t[-1]) for r in runs[direction].values()))
            if inset_until is not None and row == 1:
                _add_early_inset(axis, runs[direction], field, inset_until, logarithmic)
            if logarithmic:
                _plain_log_ticks(axis)
            if column == 0:
                axis.set_ylabel(ylabel)
            if row == 0:
                axis.set_title(DIRECTION_TITLES.get(direction, direction), fontsize=10)
            else:
                axis.set_xlabel("time (s)")
    handles, labels = grid[0, 0].get_legend_handles_labels()
    figure.legend(handles, labels, loc="outside lower center", ncol=len(labels), frameon=False, fontsize=9)
    if title:
        figure.suptitle(title, fontsize=11)
    return figure

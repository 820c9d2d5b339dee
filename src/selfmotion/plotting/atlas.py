"""Maps of a workspace atlas: summary quantities of the self-motion over the tip targets (x, y)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from ..atlases import Atlas, reachable_radii
from ..errors import InvalidInputError
from ..robots.base import Arm
from ..robots.planar import PlanarArm

#: Colours of the status map (and of the cells without a value in the other maps).
STATUS_COLOURS = {"ok": "#4c9a5b", "point": "#f2b134", "unreachable": "#d9d9d9", "singular": "#7b3294", "error": "#c0392b"}


@dataclass(frozen=True)
class _Panel:
    title: str
    values: Callable[[dict[str, np.ndarray]], np.ndarray]
    cmap: str
    scale: str = "linear"  # "linear", "log" or "count"
    limits: tuple[float, float] | None = None


def _largest_lap_factor(table: dict[str, np.ndarray]) -> np.ndarray:
    return np.fmax(table["lap_factor_plus"], table["lap_factor_minus"])


PANELS = (
    _Panel("self-motion length (rad)\nsum over the curves", lambda t: t["length"], "viridis"),
    _Panel("largest sustaining torque |t|\n(N m at 1 rad/s)", lambda t: t["sustaining_torque_max"], "magma", "log"),
    _Panel("stable points E\n(count)", lambda t: t["stable_points"].astype(float), "Blues", "count"),
    _Panel("unstable points F\n(count)", lambda t: t["unstable_points"].astype(float), "Reds", "count"),
    _Panel("unstable fraction of arc length\ntravelling along +u", lambda t: t["unstable_fraction_plus"],
           "RdYlBu_r", limits=(0.0, 1.0)),
    _Panel("largest speed gain per lap\nunder torque minimization (x)", _largest_lap_factor, "cividis"),
)
_SPEED_PANEL = _Panel("largest sustainable speed\nalong the whole curve (rad/s)", lambda t: t["max_speed"], "viridis")
_CURVATURE_PANEL = _Panel("largest curvature |kappa|\n(1/rad)", lambda t: t["curvature_max"], "plasma", "log")


def _status_group(status: str) -> str:
    return "error" if status.startswith("error") else status


def _lattice(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None:
    """Cell edges and the (row, column) of every target if the targets lie on one rectangular lattice."""
    xs, column = np.unique(x, return_inverse=True)
    ys, row = np.unique(y, return_inverse=True)
    if xs.size < 2 or ys.size < 2 or xs.size * ys.size > 4 * x.size:
        return None
    if np.unique(row * xs.size + column).size != x.size:  # two targets in one cell (e.g. several heights)
        return None

    def edges(centres: np.ndarray) -> np.ndarray:
        middle = 0.5 * (centres[1:] + centres[:-1])
        return np.concatenate([[2 * centres[0] - middle[0]], middle, [2 * centres[-1] - middle[-1]]])

    return edges(xs), edges(ys), row, column


def _image(values: np.ndarray, shape: tuple[int, int], row: np.ndarray, column: np.ndarray) -> np.ma.MaskedArray:
    image = np.full(shape, np.nan)
    image[row, column] = values
    return np.ma.masked_invalid(image)


def plot_atlas(atlas: Atlas, arm: Arm | None = None, title: str | None = None) -> Any:
    """A 2 x 4 grid of maps over the targets' (x, y), m; returns the Matplotlib figure.

    Maps: total self-motion length (rad), largest sustaining torque |t| (N m at
    1 rad/s, log scale), E and F counts, fraction of arc length unstable along
    +u, largest per-lap speed factor, the largest sustainable speed (rad/s; the
    largest curvature |kappa| instead when the arm has no limits) and the
    status of each target. Targets without a value (unreachable, boundary
    points, failures) show the status colour. For a planar ``arm`` the reachable
    annulus is outlined.
    """
    import matplotlib.pyplot as plt
    from matplotlib import colors
    from matplotlib.patches import Circle, Patch

    table = atlas.table
    if len(atlas) == 0:
        raise InvalidInputError("the atlas is empty: nothing to plot")
    x, y = table["x"], table["y"]
    status = np.array([_status_group(str(value)) for value in table["status"]])
    lattice = _lattice(x, y)
    speeds = table["max_speed"]
    panels = list(PANELS) + [_SPEED_PANEL if np.any(np.isfinite(speeds)) else _CURVATURE_PANEL]

    figure, axes = plt.subplots(2, 4, figsize=(19.0, 9.0), constrained_layout=True)
    status_codes = np.array([list(STATUS_COLOURS).index(value) for value in status], dtype=float)
    status_map = colors.ListedColormap(list(STATUS_COLOURS.values()))
    status_norm = colors.BoundaryNorm(np.arange(len(STATUS_COLOURS) + 1) - 0.5, len(STATUS_COLOURS))

    def draw(axis: Any, values: np.ndarray, cmap: Any, norm: Any) -> Any:
        if lattice is not None:
            x_edges, y_edges, row, column = lattice
            shape = (y_edges.size - 1, x_edges.size - 1)
            return axis.pcolormesh(x_edges, y_edges, _image(values, shape, row, column), cmap=cmap, norm=norm,
                                   shading="flat")
        finite = np.isfinite(values)
        return axis.scatter(x[finite], y[finite], c=values[finite], cmap=cmap, norm=norm, s=36, marker="s")

    for axis, panel in zip(axes.flat, panels):
        values = np.asarray(panel.values(table), dtype=float)
        values = np.where(status == "ok", values, np.nan)
        draw(axis, np.where(status == "ok", np.nan, status_codes), status_map, status_norm)  # the background
        finite = values[np.isfinite(values)]
        cmap = plt.get_cmap(panel.cmap)
        extend = "neither"
        if panel.scale == "count":
            top = int(finite.max()) if finite.size else 1
            # From a light tint, not white: a zero count must not look like an empty cell.
            cmap = colors.ListedColormap(plt.get_cmap(panel.cmap)(np.linspace(0.15, 1.0, top + 1)))
            norm: colors.Normalize = colors.BoundaryNorm(np.arange(-0.5, top + 1.0), cmap.N)
        elif panel.scale == "log" and finite.size and finite.max() > 20 * max(finite.min(), 0.0):
            # Three decades at most: a rigid rotation (kappa ~ 1e-12) must not flatten the rest of the map.
            floor = max(float(finite.min()), 1e-3 * float(finite.max()))
            extend = "min" if floor > finite.min() else "neither"
            norm = colors.LogNorm(floor, float(finite.max()), clip=False)
        else:
            low, high = panel.limits or ((finite.min(), finite.max()) if finite.size else (0.0, 1.0))
            norm = colors.Normalize(low, high if high > low else low + 1.0)
        mesh = draw(axis, values, cmap, norm)
        bar = figure.colorbar(mesh, ax=axis, shrink=0.85, pad=0.02, extend=extend)
        if panel.scale == "count":
            bar.set_ticks(list(range(0, top + 1, max(1, (top + 1) // 6))))
        axis.set_title(panel.title, fontsize=11)

    status_axis = axes.flat[-1]
    draw(status_axis, status_codes, status_map, status_norm)
    counts = atlas.status_counts()
    grouped: dict[str, int] = {}
    for name, count in counts.items():
        grouped[_status_group(name)] = grouped.get(_status_group(name), 0) + count
    status_axis.legend(handles=[Patch(color=STATUS_COLOURS[name], label=f"{name} ({count})")
                                for name, count in grouped.items()],
                       loc="upper right", fontsize=9, framealpha=0.9)
    status_axis.set_title("status of each target", fontsize=11)

    radii = reachable_radii(arm) if isinstance(arm, PlanarArm) else None
    span = max(float(np.max(np.abs(x))), float(np.max(np.abs(y))))
    for axis in axes.flat:
        axis.set_aspect("equal")
        axis.set_xlabel("x (m)")
        axis.set_ylabel("y (m)")
        if radii is not None:
            for radius in radii:
                if radius > 0:
                    axis.add_patch(Circle((0.0, 0.0), radius, fill=False, linestyle="--", linewidth=0.9, color="0.25"))
        if lattice is not None and atlas.task_kind == "planar":
            limit = span + 0.5 * float(lattice[0][1] - lattice[0][0])
            axis.set_xlim(-limit, limit)
            axis.set_ylim(-limit, limit)
    where = ""
    if atlas.task_kind != "planar":
        heights = np.unique(table["z"])
        where = f" at z = {heights[0]:.3g} m" if heights.size == 1 else ""
    figure.suptitle(title or f"Self-motion atlas of {atlas.arm_name}: {len(atlas)} tip targets{where}"
                    " (kinetics per unit self-motion speed squared)", fontsize=14)
    return figure

"""How many grid intervals a travel gets: enough to resolve it, or a refusal before any work.

The time of toppra's discretized problem converges to first order in the grid
step ``ds`` (measured on the paper's x = 2.00 m curve, one lap under 30/20/10 N m,
against 20000 intervals: +0.026 % at ds = 0.0035 rad, +0.12 % at 0.014, +0.31 % at
0.035, +0.63 % at 0.071; ``benchmarks/fastest_grid.py``). A fixed number of
intervals therefore cannot serve every distance: at 50 laps 1000 intervals are
0.7 rad each (6 % off); at 988 laps each spans about a lap, and the arc length
re-measured from the chords collapses (173.7 rad reported for 14000).

* without an explicit count the grid has ``max(DEFAULT_GRID_POINTS, ceil(distance / GRID_STEP))``
  intervals (at most :data:`GRID_STEP` rad each);
* an explicit count coarser than :data:`MAX_GRID_STEP` rad per interval is refused;
* more than :data:`GRID_BUDGET` intervals (about :data:`SECONDS_PER_INTERVAL` s each) are
  refused before anything is computed unless ``allow_long``.
"""

from __future__ import annotations

import math

from ..errors import InvalidInputError, WorkEstimateError
from .names import option

#: Grid intervals when the travel is short enough: the profile has this many + 1 samples.
DEFAULT_GRID_POINTS = 1000
#: Arc per interval of an automatically sized grid, rad (about 0.2 % on the time; see the module docstring).
GRID_STEP = 0.02
#: Coarsest explicit grid accepted, rad per interval (about 1 % on the time on the paper's curve).
MAX_GRID_STEP = 0.1
#: Intervals allowed without ``allow_long``.
GRID_BUDGET = 100_000
#: Cost of one grid interval (projection, kinetics and toppra's two passes), s: planar3, measured.
SECONDS_PER_INTERVAL = 4e-4


def grid_intervals(distance: float, grid_points: int | None, allow_long: bool, laps: float | None = None) -> int:
    """The number of grid intervals for a travel of ``distance`` rad (``grid_points`` if given), checked.

    Args:
        distance: arc length to travel, rad (joint space).
        grid_points: the caller's number of intervals, or ``None`` to size the grid to the distance.
        allow_long: accept more than :data:`GRID_BUDGET` intervals.
        laps: the distance in laps of a closed curve, for the messages.

    Raises:
        InvalidInputError: an explicit ``grid_points`` that is not an integer of at least 10, or
            coarser than :data:`MAX_GRID_STEP`.
        WorkEstimateError: more than :data:`GRID_BUDGET` intervals without ``allow_long``.
    """
    name = option("grid_points")
    check_grid_points(grid_points)
    if grid_points is None:
        intervals = max(DEFAULT_GRID_POINTS, math.ceil(distance / GRID_STEP))
    else:
        intervals = int(grid_points)
        if distance / intervals > MAX_GRID_STEP:
            needed = math.ceil(distance / MAX_GRID_STEP)
            raise InvalidInputError(
                f"{name} {intervals} over {distance:.6g} rad{_laps(laps)} is {distance / intervals:.3g} rad per "
                f"interval, coarser than {MAX_GRID_STEP} rad (the time would be off by more than about 1 %): give at "
                f"least {needed}, or leave {name} out to size the grid to the distance")
    if intervals > GRID_BUDGET and not allow_long:
        raise WorkEstimateError(
            f"the travel of {distance:.6g} rad{_laps(laps)} needs {intervals} grid intervals "
            f"({'at most ' + str(GRID_STEP) + ' rad each' if grid_points is None else name}), about "
            f"{_duration(intervals * SECONDS_PER_INTERVAL)} (at most {GRID_BUDGET} without {option('allow_long=True')}): "
            f"travel a shorter distance, or give {option('allow_long=True')} to run it anyway")
    return intervals


def check_grid_points(grid_points: int | None) -> None:
    """``None`` or an integer of at least 10 (checked before any work)."""
    if grid_points is not None and (isinstance(grid_points, bool) or int(grid_points) != grid_points
                                    or grid_points < 10):
        raise InvalidInputError(f"{option('grid_points')} must be an integer of at least 10, got {grid_points!r}")


def _laps(laps: float | None) -> str:
    return "" if laps is None else f" ({laps:.4g} laps)"


def _duration(seconds: float) -> str:
    return f"{seconds / 60:.2g} min" if seconds >= 60 else f"{seconds:.2g} s"

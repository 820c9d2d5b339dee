"""A window of a traced self-motion curve: the samples whose arc length lies in ``[low, high]`` (rad).

Used where a computation needs the curve only near a pose (the bench's drift prediction probes the
controller on a window around its pose, :func:`selfmotion.speedlaws.controller_law.speed_law_coefficients`'s
``arc_window``). On a closed curve of length ``L`` each sample is taken at the copy ``sigma + k L`` of its arc
length nearest the window's centre, so a window may cross ``sigma_0`` (its arc lengths then run below
``sigma_0``); the window is an open piece of the curve.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidInputError
from .curve import SelfMotionCurve
from ..typing import Array


def curve_window(curve: SelfMotionCurve, arc_window: tuple[float, float]) -> tuple[NDArray[np.intp], Array] | None:
    """The samples of ``curve`` in ``arc_window`` (and one beyond each end) and their arc lengths, increasing;
    on a closed curve each sample at the copy of its arc length nearest the window (the window may cross
    ``sigma_0``). ``None``: the window holds the whole curve."""
    low, high = (float(value) for value in arc_window)
    if not (np.isfinite(low) and np.isfinite(high) and low < high):
        raise InvalidInputError(f"arc_window must be two finite arc lengths, low < high; got {arc_window!r}")
    arcs = np.asarray(curve.arc_length, dtype=float)
    if curve.closed:
        if high - low >= curve.length:
            return None
        unique = np.arange(curve.samples - 1)  # the last sample repeats the first
        centre, span = 0.5 * (low + high), float(curve.length)
        shifted = centre + (arcs[unique] - centre + 0.5 * span) % span - 0.5 * span
        order = np.argsort(shifted)
        indices, arcs = unique[order], shifted[order]
    else:
        indices = np.arange(curve.samples)
    inside = np.flatnonzero((arcs >= low) & (arcs <= high))
    if inside.size == 0:
        inside = np.array([int(np.argmin(np.abs(arcs - 0.5 * (low + high))))])
    first, last = max(0, int(inside[0]) - 1), min(arcs.size - 1, int(inside[-1]) + 1)
    if first == 0 and last == arcs.size - 1 and not curve.closed:
        return None
    if last - first < 3:
        raise InvalidInputError(f"arc_window {arc_window!r} holds fewer than 4 samples of the curve: widen it")
    return indices[first:last + 1], arcs[first:last + 1]

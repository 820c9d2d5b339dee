"""Placing short text labels next to marked points without overlaps (greedy, screen coordinates).

Used by the joint-space figures, where dozens of E/F labels sit between
closely spaced curves. Everything here is 2D and unit-agnostic: positions,
sizes and distances share one unit (the callers use screen degrees).
"""

from __future__ import annotations

import numpy as np
from ..typing import Array



def text_size(text: str, fontsize: float) -> Array:
    """Approximate width and height of a short bold label, points."""
    return np.array([0.68 * fontsize * max(len(text), 1) + 2.0, 1.25 * fontsize])


def place_labels(anchors: Array, sizes: Array, distance: float, center: Array | None = None,
                 marker_size: float = 0.0) -> Array:
    """Greedy positions for labels of the screen points ``anchors`` (k, 2) with sizes (k, 2) (width, height).

    Each label starts ``distance`` away from its point, outward from
    ``center`` (default the origin); it is turned about its point, then
    pushed further out, until it overlaps no label placed before it and no
    marker (of size ``marker_size``) of another point. All in one unit (e.g.
    screen degrees). If no position is free, the one with the most room wins.
    """
    anchors = np.asarray(anchors, dtype=float).reshape(-1, 2)
    sizes = np.asarray(sizes, dtype=float).reshape(-1, 2)
    middle = np.zeros(2) if center is None else np.asarray(center, dtype=float)
    turns = np.radians([0, 25, -25, 50, -50, 80, -80, 115, -115, 150, -150, 180])
    placed = np.empty((0, 2))
    placed_sizes = np.empty((0, 2))
    for index, (here, size) in enumerate(zip(anchors, sizes)):
        outward = here - middle
        base = np.arctan2(outward[1], outward[0]) if np.linalg.norm(outward) > 1e-9 else np.pi / 2
        others = np.delete(anchors, index, axis=0)
        best, best_room = here, -np.inf
        for scale in (1.0, 1.5, 2.1, 2.8):
            directions = np.stack([np.cos(base + turns), np.sin(base + turns)], axis=1)
            # Push each label's centre out so that its box, not its centre, sits ``distance`` away.
            reach = scale * distance + 0.5 * np.abs(directions) @ size
            candidates = here + reach[:, None] * directions
            # Room: separation over the separation needed, along the tighter axis (>= 1: no overlap).
            room = np.full(len(candidates), np.inf)
            if len(placed):
                gap = np.abs(candidates[:, None, :] - placed[None, :, :]) / (0.5 * (size + placed_sizes))[None]
                room = np.minimum(room, gap.max(axis=2).min(axis=1))
            if len(others):
                gap = np.abs(candidates[:, None, :] - others[None, :, :]) / (0.5 * size + marker_size)
                room = np.minimum(room, gap.max(axis=2).min(axis=1))
            free = np.nonzero(room >= 1.0)[0]
            choice = int(free[0]) if free.size else int(np.argmax(room))
            if room[choice] > best_room:
                best, best_room = candidates[choice], float(room[choice])
            if best_room >= 1.0:
                break
        placed = np.vstack([placed, best])
        placed_sizes = np.vstack([placed_sizes, size])
    return placed

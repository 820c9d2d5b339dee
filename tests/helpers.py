"""Helpers shared by test modules."""

from __future__ import annotations

import numpy as np

from selfmotion.linalg import singularity_measure


def regular_configurations(arm, count: int, seed: int = 0, threshold: float = 1e-2) -> np.ndarray:
    """``count`` random configurations with singularity measure above ``threshold``."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        q = rng.uniform(-np.pi, np.pi, arm.n)
        if singularity_measure(arm.jacobian(q)) > threshold:
            out.append(q)
    return np.array(out)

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


def numerical_jacobian(function, q: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """Central differences of ``function`` (array-valued) with respect to ``q``: last axis = dq_k."""
    columns = []
    for k in range(q.size):
        dq = np.zeros_like(q)
        dq[k] = step
        columns.append((np.asarray(function(q + dq)) - np.asarray(function(q - dq))) / (2 * step))
    return np.stack(columns, axis=-1)

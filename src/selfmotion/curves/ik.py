"""Inverse kinematics: configurations that reach a task target.

Newton iterations ``q <- q + J+ e`` on the task error ``e`` (with a rank
tolerance, so they pass near singularities), from deterministic seeds. Used
to start self-motion curves from a target instead of a configuration.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .step import stepper
from ..errors import UnreachableTargetError
from ..kinematics.newton import STEP_RANK_TOLERANCE, newton_project  # noqa: F401 - STEP_RANK_TOLERANCE: documented here
from ..robots.base import Arm
from ..typing import Array


@dataclass(frozen=True)
class IkSolution:
    """One inverse-kinematics result.

    Attributes:
        q: configuration (rad).
        error: norm of the remaining task error (m, or m and rad for poses).
        converged: whether ``error <= tolerance``.
        iterations: Newton iterations used.
    """

    q: Array
    error: float
    converged: bool
    iterations: int


def project_to_task(
    arm: Arm, q: ArrayLike, target: Any, tolerance: float = 1e-12, max_iterations: int = 50, step_limit: float = 0.5
) -> IkSolution:
    """Newton-project ``q`` onto ``{q : x(q) = target}`` (minimum-norm corrections).

    Each correction is ``dq = J+ e``, its norm capped at ``step_limit`` rad so
    that far seeds converge instead of jumping between branches (:func:`newton_project`
    on the arm's public, checked ``jacobian`` and ``task_error``); :func:`solve` steps with the unchecked
    kernels of :func:`~selfmotion.curves.step.stepper` (the target checked once).
    """
    start = np.array(q, dtype=float, copy=True)
    solution, norm, iterations = newton_project(arm.jacobian, lambda x: arm.task_error(x, target), start, tolerance,
                                                max_iterations, step_limit)
    return IkSolution(solution, norm, norm <= tolerance, iterations)


def seeds(arm: Arm, count: int, rng_seed: int = 0) -> Array:
    """Deterministic, well-spread start configurations inside the position limits (or [-pi, pi])."""
    rng = np.random.default_rng(rng_seed)
    lower = np.full(arm.n, -np.pi) if arm.limits.lower is None else np.maximum(arm.limits.lower, -np.pi)
    upper = np.full(arm.n, np.pi) if arm.limits.upper is None else np.minimum(arm.limits.upper, np.pi)
    return lower + (upper - lower) * rng.random((count, arm.n))


def solve(arm: Arm, target: Any, count: int = 24, tolerance: float = 1e-12, rng_seed: int = 0) -> list[IkSolution]:
    """Every converged solution from ``count`` seeds (duplicates included).

    Raises :class:`UnreachableTargetError` when no seed converges.
    """
    kernels = stepper(arm, target, tolerance)
    results = []
    for seed in seeds(arm, count, rng_seed):
        q, error, iterations = kernels.project(seed, max_iterations=50)
        results.append(IkSolution(q, error, error <= tolerance, iterations))
    converged = [r for r in results if r.converged]
    if not converged:
        best = min(results, key=lambda r: r.error)
        raise UnreachableTargetError(
            f"no configuration of {arm.name} reaches the target (closest task error {best.error:.3g} "
            f"from {count} starts); choose a target inside the workspace"
        )
    return converged

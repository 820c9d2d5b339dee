"""Inverse kinematics: configurations that reach a task target.

Newton iterations ``q <- q + J+ e`` on the task error ``e`` (with a rank
tolerance, so they pass near singularities), from deterministic seeds. Used
to start self-motion curves from a target instead of a configuration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from .errors import UnreachableTargetError
from .linalg import minimum_norm_solve
from .robots.base import Arm
from .typing import Array


#: Newton steps treat singular values below this fraction of the largest as zero, so that they pass
#: near singularities instead of jumping far (a regularization, not the singularity test).
STEP_RANK_TOLERANCE = 1e-8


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
    on the arm's public, checked ``jacobian`` and ``task_error``).
    """
    start = np.array(q, dtype=float, copy=True)
    solution, norm, iterations = _newton(arm.jacobian, lambda x: arm.task_error(x, target), start, tolerance,
                                         max_iterations, step_limit)
    return IkSolution(solution, norm, norm <= tolerance, iterations)


def newton_project(jacobian: Callable[[Array], Array], task_error: Callable[[Array], Array], q: Array,
                   tolerance: float, max_iterations: int = 50, step_limit: float = 0.5,
                   solve: Callable[[Array, Array], Array] | None = None) -> tuple[Array, float, int]:
    """:func:`project_to_task` on unchecked kernels: ``(configuration, remaining error norm, iterations)``.

    ``jacobian(q)`` and ``task_error(q)`` (the target bound in) are called on
    the iterates without further checks: the continuation's inner loop.
    ``solve(J, e)`` gives ``J+ e`` (default: :func:`~selfmotion.linalg.minimum_norm_solve`
    with :data:`STEP_RANK_TOLERANCE`).
    """
    return _newton(jacobian, task_error, q, tolerance, max_iterations, step_limit, solve)


def _rank_tolerant_solve(J: Array, error: Array) -> Array:
    return minimum_norm_solve(J, error, STEP_RANK_TOLERANCE)


def _newton(jacobian: Callable[[Array], Array], task_error: Callable[[Array], Array], q: Array, tolerance: float,
            max_iterations: int, step_limit: float,
            solve: Callable[[Array, Array], Array] | None = None) -> tuple[Array, float, int]:
    solve = _rank_tolerant_solve if solve is None else solve
    error = task_error(q)
    norm = math.sqrt(float(error @ error))
    for iteration in range(1, max_iterations + 1):
        if norm <= tolerance:
            return q, norm, iteration - 1
        dq = solve(jacobian(q), error)
        size = math.sqrt(float(dq @ dq))
        if size > step_limit:
            dq *= step_limit / size
        q = q + dq
        error = task_error(q)
        new_norm = math.sqrt(float(error @ error))
        if new_norm >= norm and size < 1e-15:
            break
        norm = new_norm
    return q, norm, max_iterations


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
    from .continuation_step import stepper  # the unchecked kernels (the target checked once)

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

"""Newton projection onto a task target: ``q <- q + J+ e`` with a capped step (the inner loop of IK and tracing).

``J+ e`` is the minimum-norm correction (:func:`~selfmotion.kinematics.linalg.minimum_norm_solve`) with a rank
tolerance, so iterates pass near singularities instead of jumping far; each step's norm is capped (rad)
so that far seeds converge instead of jumping between branches.
"""

from __future__ import annotations

import math
from typing import Callable

from .linalg import minimum_norm_solve
from ..typing import Array

#: Newton steps treat singular values below this fraction of the largest as zero, so that they pass
#: near singularities instead of jumping far (a regularization, not the singularity test).
STEP_RANK_TOLERANCE = 1e-8


def newton_project(jacobian: Callable[[Array], Array], task_error: Callable[[Array], Array], q: Array,
                   tolerance: float, max_iterations: int = 50, step_limit: float = 0.5,
                   solve: Callable[[Array, Array], Array] | None = None) -> tuple[Array, float, int]:
    """:func:`selfmotion.curves.ik.project_to_task` on unchecked kernels: ``(configuration, remaining error norm, iterations)``.

    ``jacobian(q)`` and ``task_error(q)`` (the target bound in) are called on
    the iterates without further checks: the continuation's inner loop.
    ``solve(J, e)`` gives ``J+ e`` (default: :func:`~selfmotion.kinematics.linalg.minimum_norm_solve`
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

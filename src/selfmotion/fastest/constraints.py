"""The limits of a self-motion as toppra constraints on ``(s_ddot, s_dot^2)``.

Along the path (:mod:`selfmotion.fastest.path`) ``qd = u s_dot`` and
``qdd = u s_ddot + kappa s_dot^2``, so by (7)

    tau = (H u) s_ddot + (H kappa + c(q, u)) s_dot^2 + g = a(s) s_ddot + t(s) s_dot^2 + g(s)

with ``t`` the sustaining torque of (15)-(17). toppra's canonical linear
constraint ``a_i u + b_i x + c_i = v, F v <= g`` (``u = s_ddot``, ``x = s_dot^2``)
takes these coefficients directly (no inverse dynamics through toppra):

* joint torques ``|tau_j| <= tau_max_j``: ``a = H u``, ``b = t``, ``c = g``;
* joint accelerations ``|qdd_j| <= qdd_max_j``: ``a = u``, ``b = kappa``, ``c = 0``;
* joint velocities ``|u_j| s_dot <= qd_max_j``: the bound ``x <= min_j (qd_max_j / |u_j|)^2``.

The torque and acceleration constraints use toppra's *interpolation*
discretization: each stage's constant ``s_ddot`` must be feasible at both ends
of its interval, so the limits hold at every grid point with the path
acceleration before and after it.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from toppra.constraint import DiscretizationType, LinearConstraint
from toppra.constraint.linear_constraint import canlinear_colloc_to_interpolate

from ..errors import InvalidInputError
from ..typing import Array



def joint_limit(value: ArrayLike | float | None, n: int, name: str, unit: str) -> Array | None:
    """A validated limit vector (n,): one positive value for every joint, or one per joint; ``None`` stays ``None``."""
    if value is None:
        return None
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InvalidInputError(f"the {name} limit must be numeric ({unit}), got {value!r}") from None
    if array.ndim == 0:
        array = np.full(n, float(array))
    if array.shape != (n,):
        raise InvalidInputError(f"the {name} limit needs 1 value or {n} (one per joint, {unit}), got {array.size}")
    if not np.all(np.isfinite(array)) or np.any(array <= 0.0):
        raise InvalidInputError(f"the {name} limits must be finite and positive ({unit}), got {array.tolist()}")
    return array


class PathLinearConstraint(LinearConstraint):
    """``|a(s) s_ddot + b(s) s_dot^2 + c(s)| <= limit`` (joint-wise), the coefficients given on the grid.

    Args:
        gridpoints: arc lengths of the grid (N+1,), rad.
        a: coefficient of ``s_ddot`` at every grid point (N+1, n).
        b: coefficient of ``s_dot^2`` (N+1, n).
        c: constant term (N+1, n).
        limit: the bound of every component (n,), positive.
        name: what is limited ("torque", "acceleration"), for messages.
    """

    def __init__(self, gridpoints: Array, a: Array, b: Array, c: Array, limit: Array, name: str) -> None:
        super().__init__()
        self.set_discretization_type(DiscretizationType.Interpolation)
        self.gridpoints, self.a, self.b, self.c, self.limit, self.name = gridpoints, a, b, c, limit, name
        self.dof = a.shape[1]
        self._format_string = f"    Kind: self-motion {name} limit |a s_ddot + b s_dot^2 + c| <= {limit.tolist()}\n"

    def compute_constraint_params(self, path: Any, gridpoints: Any, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        _check_grid(self.gridpoints, gridpoints)
        points, n = self.a.shape
        F = np.broadcast_to(np.vstack([np.eye(n), -np.eye(n)]), (points, 2 * n, n)).copy()
        g = np.broadcast_to(np.concatenate([self.limit, self.limit]), (points, 2 * n)).copy()
        return canlinear_colloc_to_interpolate(self.a, self.b, self.c, F, g, None, None, np.asarray(gridpoints))


class SquaredSpeedBound(LinearConstraint):
    """``s_dot^2 <= bound(s)`` at every grid point (joint velocity limits, or a speed cap)."""

    def __init__(self, gridpoints: Array, bound: Array, dof: int) -> None:
        super().__init__()
        self.gridpoints, self.bound = gridpoints, bound
        self.dof = dof
        self._format_string = "    Kind: bound on the squared path speed\n"

    def compute_constraint_params(self, path: Any, gridpoints: Any, *args: Any, **kwargs: Any) -> tuple[Any, ...]:
        _check_grid(self.gridpoints, gridpoints)
        xbound = np.zeros((self.bound.size, 2))
        xbound[:, 1] = self.bound
        return None, None, None, None, None, None, xbound


def _check_grid(expected: Array, given: Any) -> None:
    if np.shape(given) != expected.shape or not np.allclose(given, expected, rtol=0.0, atol=1e-12):
        raise ValueError("the constraint's coefficients were computed on another grid")


def velocity_bound(tangent: Array, velocity_limit: Array) -> Array:
    """``min_j (qd_max_j / |u_j|)^2`` at every grid point: the joint velocity limits on ``s_dot^2``."""
    with np.errstate(divide="ignore"):
        return np.min((velocity_limit / np.abs(tangent)) ** 2, axis=1)


def constant_speed_bound(points: int, linear_terms: list[tuple[Array, Array, Array]],
                         squared_speed_bound: Array | None) -> Array:
    """Largest ``x = s_dot^2`` per grid point with every ``x' in [0, x]`` feasible at ``s_ddot = 0``.

    ``linear_terms`` holds ``(b, c, limit)`` of each linear constraint, ``|b x' + c| <= limit``
    (``|c| <= limit`` is checked before: holding still is feasible), which bounds ``x`` by
    ``(sign(b) limit - c) / b`` where ``b != 0``; ``squared_speed_bound`` caps it as well.
    """
    bound = np.full(points, np.inf)
    for b, c, limit in linear_terms:
        with np.errstate(divide="ignore", invalid="ignore"):
            joint_bounds = np.where(b != 0.0, (np.copysign(limit, b) - c) / b, np.inf)
        bound = np.minimum(bound, np.min(joint_bounds, axis=1))
    if squared_speed_bound is not None:
        bound = np.minimum(bound, squared_speed_bound)
    return bound

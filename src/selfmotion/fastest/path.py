"""The self-motion curve as a geometric path for time-optimal parameterization.

A stretch of a traced self-motion curve, from a start to an end in one
direction, becomes a path ``q(s)`` parameterized by the arc length ``s``
travelled from the start (rad, joint space). Construction:

1. a cubic spline through the traced samples (periodic, after removing the 2 pi
   drift of the unwrapped joints, for a closed curve) is evaluated at the
   ``N + 1`` grid points, and every point is Newton-projected back onto the task
   (tip error ~1e-12 m instead of the spline's ~1e-8 m);
2. the kinetics at the grid points (:func:`selfmotion.kinetics`) give the unit
   tangent ``u = dq/ds`` (oriented along the travel) and the curvature vector
   ``kappa = du/ds`` (13) exactly there;
3. the arc length between neighbouring points is re-measured from the chord
   ``c`` and the curvature: ``ds = c (1 + |kappa|^2 c^2 / 24)`` (exact to
   O(c^5)), so that ``s`` is the true arc length and ``|dq/ds| = 1``;
4. the path is the piecewise quintic Hermite interpolant of ``(q, u, kappa)`` at
   the grid: C2, through every projected point with exactly the curve's tangent
   and curvature there.

So along the path ``qd = u s_dot`` and ``qdd = u s_ddot + kappa s_dot^2`` at every
grid point, which is what makes the torque coefficients of
:mod:`selfmotion.fastest.constraints` exact.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.interpolate import BPoly, CubicSpline
from toppra.interpolator import AbstractGeometricPath

from ..curves.curve import SelfMotionCurve
from ..errors import SingularConfigurationError
from ..curves.ik import project_to_task
from ..pointwise import kinetics_batch
from ..robots.planar import PlanarArm
from .._deprecation import renamed_field
from ..typing import Array
from ..robots.base import Arm



class CurveSpline:
    """``q(arc_length)`` of a traced curve for any arc-length coordinate of it (rad).

    For a closed curve of length ``P`` with unwrapped joints drifting by ``D``
    per lap, ``q(sigma) = q~(sigma mod P) + D sigma / P`` with ``q~`` periodic
    (``sigma`` the arc length), so it may run past either end (more laps, or backwards).
    """

    def __init__(self, curve: SelfMotionCurve) -> None:
        arcs, q = np.asarray(curve.arc_length, dtype=float), np.asarray(curve.q, dtype=float)
        self.closed = bool(curve.closed)
        self.length = float(curve.length)
        self.drift = q[-1] - q[0] if self.closed else np.zeros(q.shape[1])
        if self.closed:
            periodic = q - self.drift * (arcs / self.length)[:, None]
            periodic[-1] = periodic[0]
            self._spline = CubicSpline(arcs, periodic, bc_type="periodic")
        else:
            self._spline = CubicSpline(arcs, q)

    def __call__(self, arc_length: Any, order: int = 0) -> Array:
        sigma = np.asarray(arc_length, dtype=float)
        if not self.closed:
            return self._spline(sigma, order)
        value = self._spline(np.mod(sigma, self.length), order)
        if order == 0:
            return value + self.drift * (sigma / self.length)[..., None]
        if order == 1:
            return value + self.drift / self.length
        return value


@dataclass(frozen=True, eq=False)
class PathGrid:
    """The grid of a path: arc length, configurations and kinetics at every point.

    Attributes:
        travelled: arc length travelled from the start, rad (N+1,), ``travelled[0] = 0`` (``arc``: deprecated).
        arc_length: the curve's own arc-length coordinate at each point (N+1,), rad (``sigma``: deprecated).
        q: configurations on the curve (N+1, n), rad.
        task_error: ``|task_error(q, target)|`` at each point (N+1,), m (m and rad for poses).
        tangent: ``u = dq/ds`` along the travel (N+1, n).
        curvature: ``kappa = du/ds`` (N+1, n), 1/rad.
        inertia: ``H(q)`` (N+1, n, n), kg m^2.
        sustaining_torque: ``t = H kappa + c(q, u)`` (N+1, n), N m per (rad/s)^2.
        gravity_torque: ``g(q)`` (N+1, n), N m.
    """

    travelled: Array
    arc_length: Array
    q: Array
    task_error: Array
    tangent: Array
    curvature: Array
    inertia: Array
    sustaining_torque: Array
    gravity_torque: Array

    arc = renamed_field("travelled", "arc")
    sigma = renamed_field("arc_length", "sigma")

    @property
    def inertial_coefficient(self) -> Array:
        """``a = H u`` (N+1, n): the torque per unit path acceleration, N m per rad/s^2."""
        return np.einsum("kij,kj->ki", self.inertia, self.tangent)


def build_grid(arm: Arm, curve: SelfMotionCurve, spline: CurveSpline, start_arc_length: float, sign: float, distance: float,
               points: int, start_q: Array | None, end_q: Array | None) -> PathGrid:
    """Project ``points + 1`` equally spaced curve points onto the task and take the kinetics there."""
    sigma = start_arc_length + sign * distance * np.linspace(0.0, 1.0, points + 1)
    target = curve.target
    projected = [project_to_task(arm, row, target, max_iterations=8) for row in spline(sigma)]
    q = np.array([solution.q for solution in projected])
    task_error = np.array([solution.error for solution in projected])
    for index, given in ((0, start_q), (-1, end_q)):
        if given is not None:
            q[index] = given
            task_error[index] = np.linalg.norm(arm.task_error(given, target))
    try:
        kin = kinetics_batch(arm, q, joint_limits="ignore")
    except SingularConfigurationError as exc:
        raise SingularConfigurationError(
            f"the path passes through or next to a singular configuration ({exc}); "
            "end the motion before the singular point") from None
    travel = sign * spline(sigma, 1)
    orientation = np.where(np.einsum("ij,ij->i", kin.null_vector, travel) >= 0.0, 1.0, -1.0)
    tangent = kin.null_vector * orientation[:, None]
    curvature = np.asarray(kin.curvature, dtype=float)
    chord = np.linalg.norm(np.diff(q, axis=0), axis=1)
    curvature_squared = 0.5 * (np.sum(curvature[1:] ** 2, axis=1) + np.sum(curvature[:-1] ** 2, axis=1))
    arc = np.concatenate([[0.0], np.cumsum(chord * (1.0 + curvature_squared * chord**2 / 24.0))])
    inertia = np.asarray(arm.inertia(q)) if _batched(arm) else np.array([arm.inertia(row) for row in q])
    return PathGrid(travelled=arc, arc_length=sigma, q=q, task_error=task_error, tangent=tangent, curvature=curvature,
                    inertia=inertia,
                    sustaining_torque=np.asarray(kin.sustaining_torque, dtype=float),
                    gravity_torque=np.asarray(kin.torque_gravity, dtype=float))


def _batched(arm: Arm) -> bool:
    return isinstance(arm, PlanarArm)


class SelfMotionPath(AbstractGeometricPath):
    """toppra's geometric path: the C2 quintic Hermite interpolant of ``(q, u, kappa)`` on the grid.

    ``path(s, order)`` gives ``q``, ``dq/ds`` or ``d2q/ds2`` at arc lengths ``s``
    (rad from the start); at the grid points these are exactly the projected
    configuration, the unit tangent and the curvature vector.
    """

    def __init__(self, grid: PathGrid) -> None:
        s, q, u, k = grid.travelled, grid.q, grid.tangent, grid.curvature
        h = np.diff(s)[:, None]
        # Bernstein coefficients of the quintic on each interval with the given value, slope and curvature at both ends.
        coefficients = np.stack([
            q[:-1],
            q[:-1] + h * u[:-1] / 5.0,
            q[:-1] + 2.0 * h * u[:-1] / 5.0 + h**2 * k[:-1] / 20.0,
            q[1:] - 2.0 * h * u[1:] / 5.0 + h**2 * k[1:] / 20.0,
            q[1:] - h * u[1:] / 5.0,
            q[1:],
        ])
        self._polynomials = [BPoly(coefficients, s, extrapolate=False)]
        self._polynomials += [self._polynomials[0].derivative(1), self._polynomials[0].derivative(2)]
        self._interval = np.array([s[0], s[-1]])
        self._dof = q.shape[1]

    def __call__(self, path_positions: Any, order: int = 0) -> Array:
        if order not in (0, 1, 2):
            raise ValueError(f"the self-motion path has derivatives of order 0, 1, 2, not {order}")
        positions = np.clip(np.asarray(path_positions, dtype=float), *self._interval)
        return np.asarray(self._polynomials[order](positions))

    @property
    def dof(self) -> int:
        """Number of joints."""
        return self._dof

    @property
    def path_interval(self) -> Array:
        """``[0, length]``, rad."""
        return self._interval.copy()

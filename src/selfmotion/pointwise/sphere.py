"""Maximum of a cubic form ``f(a) = sum_ijk F_ijk a_i a_j a_k`` on the unit sphere ``|a| = 1``.

Used by :func:`selfmotion.pointwise.directions.most_unstable_direction`, where ``F`` is the
growth rate of torque minimization in null-basis coordinates. r = 1 by the sign
of the one coefficient; r = 2 exactly, from all real roots of the cubic in
``tan(theta)`` whose roots are the stationary points (plus ``theta = pi/2``);
r >= 3 by monotone projected-Newton ascent from a deterministic, well-spread set
of starts, each polished to the KKT condition ``grad f = 3 f a``
(``grad f = 3 F(a, a, .)``, Euler's identity ``a . grad f = 3 f``), keeping the best.
"""

from __future__ import annotations

import time

import numpy as np
from ..typing import Array
from .._progress import progress_bar
from ..errors import WorkEstimateError


#: Target of the maximization on the sphere: KKT residual ``|grad f - 3 f a|``
#: relative to ``max(1, max |F_ijk|)``.
KKT_TOLERANCE = 1e-12


def _value(F: Array, a: Array) -> float:
    return float(np.einsum("ijk,i,j,k->", F, a, a, a))


#: Starts timed (or seconds spent) before a search's total time is extrapolated against its budget.
BUDGET_PROBE_STARTS, BUDGET_PROBE_SECONDS = 3, 0.5


def maximize_cubic_on_sphere(F: Array, *, max_seconds: float | None = None,
                             progress: bool | None = False) -> tuple[Array, float, float]:
    """``(a*, f(a*), KKT residual)`` maximizing the cubic form ``F`` on ``|a| = 1``.

    ``max_seconds``: a budget; the time of the first starts is extrapolated to all of
    them and a search projected past it raises :class:`~selfmotion.errors.WorkEstimateError`
    early (``None``: no budget). ``progress``: a tqdm bar over the starts (``None``: on a terminal).
    """
    r = F.shape[0]
    if r == 1:
        coefficient = float(F[0, 0, 0])
        return np.array([1.0 if coefficient >= 0 else -1.0]), abs(coefficient), 0.0
    starts = _circle_stationary_points(F) if r == 2 else _spread_starts(r)
    best: tuple[Array, float, float] | None = None
    bar = progress_bar(len(starts), progress, desc="direction search", unit="start")
    began = time.perf_counter()
    try:
        for done, start in enumerate(starts, 1):
            candidate = _ascend(F, start)
            if best is None or candidate[1] > best[1]:
                best = candidate
            bar.update(1)
            elapsed = time.perf_counter() - began
            if max_seconds is not None and (done >= BUDGET_PROBE_STARTS or elapsed >= BUDGET_PROBE_SECONDS):
                projected = elapsed / done * len(starts)
                if projected > max_seconds:
                    raise WorkEstimateError(
                        f"the search for the most unstable direction (r = {r}, {len(starts)} starts) would take about "
                        f"{projected:.3g} s, beyond the budget of {max_seconds:g} s; allow it with max_seconds=None "
                        "(selfmotion kinetics --allow-long) or choose an arm with less redundancy")
    finally:
        bar.close()
    assert best is not None
    return best


def _circle_stationary_points(F: Array) -> list[Array]:
    """Every stationary point of ``f(cos th, sin th)``, plus the axes, both signs.

    With ``a = (c, s)`` the stationarity ``g_1 s - g_2 c = 0`` (``g = grad f``) is a
    homogeneous cubic in ``(c, s)``; divided by ``3 c^3`` it reads
    ``F122 t^3 + (2 F112 - F222) t^2 + (F111 - 2 F122) t - F112 = 0``, ``t = tan th``.
    ``c = 0`` (``th = pi/2``) is covered by the axes.
    """
    polynomial = np.array([F[0, 1, 1], 2.0 * F[0, 0, 1] - F[1, 1, 1], F[0, 0, 0] - 2.0 * F[0, 1, 1], -F[0, 0, 1]])
    points = [np.array([1.0, 0.0]), np.array([0.0, 1.0])]
    scale = float(np.abs(polynomial).max())
    if scale > 0.0:
        # Relative to its largest coefficient, a leading coefficient below round-off is a root at
        # t = inf (the axis th = pi/2, a candidate already); np.roots would overflow dividing by it.
        polynomial = polynomial / scale
        leading = int(np.argmax(np.abs(polynomial) > 1e-14))
        for root in np.roots(polynomial[leading:]):
            # Real parts of all roots: a nearly-double real root may come out slightly complex;
            # an extra candidate costs nothing, since every candidate is a point of the circle.
            points.append(np.array([1.0, float(root.real)]) / np.hypot(1.0, root.real))
    return points + [-p for p in points]


def _spread_starts(r: int, count: int = 48) -> list[Array]:
    """Deterministic starts on the sphere: ``+-e_i``, ``(+-e_i +- e_j)/sqrt 2``, a quasi-random set and its mirror."""
    eye = np.eye(r)
    starts = [sign * eye[i] for i in range(r) for sign in (1.0, -1.0)]
    for i in range(r):
        for j in range(i + 1, r):
            for si in (1.0, -1.0):
                for sj in (1.0, -1.0):
                    starts.append((si * eye[i] + sj * eye[j]) / np.sqrt(2.0))
    if r == 3:  # spherical Fibonacci lattice
        k = np.arange(count) + 0.5
        z = 1.0 - 2.0 * k / count
        phi = np.pi * (3.0 - np.sqrt(5.0)) * k
        rho = np.sqrt(1.0 - z**2)
        points = np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1)
    else:  # Halton points mapped through the normal quantile: uniform directions
        from scipy.special import ndtri
        from scipy.stats import qmc

        uniform = qmc.Halton(d=r, scramble=False).random(count + 1)[1:]  # the first point is 0
        gaussian = ndtri(uniform)
        points = gaussian / np.linalg.norm(gaussian, axis=-1, keepdims=True)
    starts.extend(points)
    starts.extend(-points)
    return starts


def _ascend(F: Array, start: Array, max_iterations: int = 200) -> tuple[Array, float, float]:
    """Monotone Riemannian ascent on the sphere: Newton where the tangent Hessian is
    negative definite, a gradient step otherwise, backtracking until ``f`` does not
    decrease (up to round-off)."""
    r = F.shape[0]
    magnitude = max(1.0, float(np.max(np.abs(F))))
    tolerance = KKT_TOLERANCE * magnitude
    # Round-off of one evaluation of f: near the maximum a Newton step gains less than this,
    # so "does not decrease" must be judged up to it or the last quadratic steps are refused.
    noise = 64.0 * np.finfo(float).eps * magnitude
    a = start / np.linalg.norm(start)
    value = _value(F, a)
    residual = np.inf
    for _ in range(max_iterations):
        gradient = 3.0 * np.einsum("ijk,j,k->i", F, a, a)
        hessian = 6.0 * np.einsum("ijk,k->ij", F, a)
        basis = np.linalg.svd(a[None, :])[2][1:].T  # r x (r - 1), orthonormal tangent basis at a
        tangent_gradient = basis.T @ gradient
        residual = float(np.linalg.norm(tangent_gradient))  # = |grad f - (a . grad f) a| = |grad f - 3 f a|
        if residual <= tolerance:
            break
        # Riemannian Hessian of f on the sphere: P hess P - (a . grad f) P.
        tangent_hessian = basis.T @ hessian @ basis - (a @ gradient) * np.eye(r - 1)
        eigenvalues, eigenvectors = np.linalg.eigh(tangent_hessian)
        if eigenvalues.max() < 0.0:
            step = -eigenvectors @ ((eigenvectors.T @ tangent_gradient) / eigenvalues)
        else:
            step = tangent_gradient * (0.5 / residual)  # steepest ascent, 0.5 rad, then backtracking
        length = float(np.linalg.norm(step))
        if length > 0.5:  # an angle of about 0.5 rad at most per iteration
            step *= 0.5 / length
        improved = False
        scale = 1.0
        while scale > 1e-12:
            trial = a + scale * (basis @ step)
            trial /= np.linalg.norm(trial)
            trial_value = _value(F, trial)
            if trial_value >= value - noise:
                a, value, improved = trial, trial_value, True
                break
            scale *= 0.5
        if not improved:  # stationary to round-off: no step increases f any more
            break
    gradient = 3.0 * np.einsum("ijk,j,k->i", F, a, a)
    residual = float(np.linalg.norm(gradient - 3.0 * value * a))
    return a, value, residual

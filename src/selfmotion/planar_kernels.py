"""Compiled kernels of the planar 3-link arm (numba): one continuation step, the closed-form kinetics.

Both are the closed forms of :mod:`selfmotion.robots.planar` written out for
three links (absolute angles ``theta = cumsum(q)``, tip task ``(x, y)``):

* :func:`planar3_step`: one predictor-corrector step of
  :mod:`selfmotion.continuation` (classical Runge-Kutta along the oriented unit
  null vector ``u = (row_x x row_y) / |.|``, the generalized cross product of
  the 2 x 3 Jacobian, then at most 8 Newton steps ``dq = J^T (J J^T)^-1 e``
  capped at 0.5 rad, as :func:`selfmotion.ik.project_to_task`). Where the
  Gram matrix ``J J^T`` is ill-conditioned (beyond
  :data:`selfmotion.linalg.GRAM_CONDITION_LIMIT`, judged from its Cholesky
  diagonal as :func:`selfmotion.linalg.minimum_norm_solve` does) it returns
  :data:`STEP_FALLBACK` and the caller takes the NumPy path, which passes
  through the singularity with a rank tolerance.
* :func:`planar3_kinetics_kernel`: every quantity of
  :func:`selfmotion.planar_kinetics.planar3_kinetics` (eqs 8-24 of the paper) in one fused loop
  over the configurations, no temporaries; the NumPy function is the reference it is tested
  against (tests/test_planar.py).

Compiled once per machine and cached (numba ``cache=True``), as :mod:`selfmotion.kernels`.
"""

from __future__ import annotations

import math

from numba import njit

from .typing import Array

_jit = njit(cache=True, error_model="numpy", nogil=True)

#: :func:`planar3_step` statuses: the step was computed; it failed (no null vector, or Newton did not
#: reach the task: the caller shrinks the step); the Gram matrix is ill-conditioned (take the NumPy path).
STEP_OK, STEP_FAILED, STEP_FALLBACK = 0, 1, 2


@_jit
def _tip_and_jacobian(q: Array, lengths: Array, J: Array) -> tuple[float, float]:
    """Tip ``(x, y)`` (m) of the 3-link arm at ``q``; ``J`` (2, 3) <- its Jacobian (suffix sums of l_i (-sin, cos))."""
    t1 = q[0]
    t2 = t1 + q[1]
    t3 = t2 + q[2]
    c1, s1, c2, s2, c3, s3 = math.cos(t1), math.sin(t1), math.cos(t2), math.sin(t2), math.cos(t3), math.sin(t3)
    l1, l2, l3 = lengths[0], lengths[1], lengths[2]
    J[0, 2], J[1, 2] = -l3 * s3, l3 * c3
    J[0, 1], J[1, 1] = J[0, 2] - l2 * s2, J[1, 2] + l2 * c2
    J[0, 0], J[1, 0] = J[0, 1] - l1 * s1, J[1, 1] + l1 * c1
    return l1 * c1 + l2 * c2 + l3 * c3, l1 * s1 + l2 * s2 + l3 * s3


@_jit
def _direction(q: Array, reference: Array, lengths: Array, J: Array, out: Array) -> float:
    """``out`` <- the unit null vector at ``q`` oriented along ``reference``; returns the sign of the
    convention's u against it (+1 or -1), or 0 where there is none (J of rank < 2 or not finite)."""
    _tip_and_jacobian(q, lengths, J)
    w0 = J[0, 1] * J[1, 2] - J[0, 2] * J[1, 1]
    w1 = J[0, 2] * J[1, 0] - J[0, 0] * J[1, 2]
    w2 = J[0, 0] * J[1, 1] - J[0, 1] * J[1, 0]
    norm = math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    if norm == 0.0 or not math.isfinite(norm):
        return 0.0
    sign = 1.0 if (w0 * reference[0] + w1 * reference[1] + w2 * reference[2]) / norm >= 0.0 else -1.0
    out[0], out[1], out[2] = sign * w0 / norm, sign * w1 / norm, sign * w2 / norm
    return sign


@_jit
def _angle(a: Array, b: Array) -> float:
    dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    return math.acos(max(-1.0, min(1.0, dot)))


@_jit
def planar3_project(q: Array, target: Array, lengths: Array, tolerance: float, max_iterations: int,
                    step_limit: float, condition_limit: float, J: Array) -> tuple[float, bool, int]:
    """Newton-project ``q`` (in place) onto the target: :func:`selfmotion.ik.project_to_task`'s iteration.

    ``J`` (2, 3) is scratch. Returns ``(error norm, ill-conditioned, iterations)``; ``ill-conditioned``
    means a Gram matrix failed the condition test and ``q`` is not to be used."""
    x, y = _tip_and_jacobian(q, lengths, J)
    ex, ey = target[0] - x, target[1] - y
    norm = math.sqrt(ex * ex + ey * ey)
    for iteration in range(max_iterations):
        if norm <= tolerance:
            return norm, False, iteration
        gxx = J[0, 0] * J[0, 0] + J[0, 1] * J[0, 1] + J[0, 2] * J[0, 2]
        gxy = J[0, 0] * J[1, 0] + J[0, 1] * J[1, 1] + J[0, 2] * J[1, 2]
        gyy = J[1, 0] * J[1, 0] + J[1, 1] * J[1, 1] + J[1, 2] * J[1, 2]
        if not gxx > 0.0:
            return norm, True, iteration
        d1 = math.sqrt(gxx)
        rest = gyy - gxy * gxy / gxx
        if not rest > 0.0:
            return norm, True, iteration
        d2 = math.sqrt(rest)
        if not min(d1, d2) ** 2 * condition_limit > max(d1, d2) ** 2:
            return norm, True, iteration
        det = gxx * gyy - gxy * gxy
        yx = (gyy * ex - gxy * ey) / det
        yy = (gxx * ey - gxy * ex) / det
        dq0 = J[0, 0] * yx + J[1, 0] * yy
        dq1 = J[0, 1] * yx + J[1, 1] * yy
        dq2 = J[0, 2] * yx + J[1, 2] * yy
        size = math.sqrt(dq0 * dq0 + dq1 * dq1 + dq2 * dq2)
        scale = step_limit / size if size > step_limit else 1.0
        q[0] += scale * dq0
        q[1] += scale * dq1
        q[2] += scale * dq2
        x, y = _tip_and_jacobian(q, lengths, J)
        ex, ey = target[0] - x, target[1] - y
        new_norm = math.sqrt(ex * ex + ey * ey)
        if new_norm >= norm and size < 1e-15:
            return new_norm, False, max_iterations
        norm = new_norm
    return norm, False, max_iterations


@_jit
def planar3_step(q: Array, tangent: Array, h: float, lengths: Array, target: Array, tolerance: float,
                 condition_limit: float, work: Array, out_q: Array, out_tangent: Array) -> tuple[int, float, float]:
    """One Runge-Kutta predictor and Newton corrector step of length ``h`` (rad) from ``q`` along ``tangent``.

    ``work`` (6, 3) is scratch. Writes the corrected configuration to ``out_q`` and its unit tangent
    (oriented along the last stage's) to ``out_tangent``. Returns ``(status, orientation, turn)``:
    :data:`STEP_OK`, :data:`STEP_FAILED` or :data:`STEP_FALLBACK`; the sign of the convention's u
    against the new tangent; the largest angle of a stage's tangent (and the new one) from ``tangent``, rad.
    """
    J = work[0:2]
    k2, k3, k4, point = work[2], work[3], work[4], work[5]
    for i in range(3):
        point[i] = q[i] + 0.5 * h * tangent[i]
    if _direction(point, tangent, lengths, J, k2) == 0.0:
        return STEP_FAILED, 0.0, 0.0
    for i in range(3):
        point[i] = q[i] + 0.5 * h * k2[i]
    if _direction(point, k2, lengths, J, k3) == 0.0:
        return STEP_FAILED, 0.0, 0.0
    for i in range(3):
        point[i] = q[i] + h * k3[i]
    if _direction(point, k3, lengths, J, k4) == 0.0:
        return STEP_FAILED, 0.0, 0.0
    for i in range(3):
        out_q[i] = q[i] + h / 6.0 * (tangent[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    error, ill_conditioned, _ = planar3_project(out_q, target, lengths, tolerance, 8, 0.5, condition_limit, J)
    if ill_conditioned:
        return STEP_FALLBACK, 0.0, 0.0
    if error > max(1e3 * tolerance, 1e-10):
        return STEP_FAILED, 0.0, 0.0
    orientation = _direction(out_q, k4, lengths, J, out_tangent)
    if orientation == 0.0:
        return STEP_FAILED, 0.0, 0.0
    turn = max(max(_angle(tangent, k2), _angle(tangent, k3)), max(_angle(tangent, k4), _angle(tangent, out_tangent)))
    return STEP_OK, orientation, turn

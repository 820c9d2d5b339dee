"""Compiled kernels of the planar 3-link arm (numba): one continuation step, the closed-form kinetics.

Both are the closed forms of :mod:`selfmotion.robots.planar` written out for
three links (absolute angles ``theta = cumsum(q)``, tip task ``(x, y)``):

* :func:`planar3_step`: one predictor-corrector step of
  :mod:`selfmotion.curves.continuation` (classical Runge-Kutta along the oriented unit
  null vector ``u = (row_x x row_y) / |.|``, the generalized cross product of
  the 2 x 3 Jacobian, then at most 8 Newton steps ``dq = J^T (J J^T)^-1 e``
  capped at 0.5 rad, as :func:`selfmotion.curves.ik.project_to_task`). Where the
  Gram matrix ``J J^T`` is ill-conditioned (beyond
  :data:`selfmotion.kinematics.linalg.GRAM_CONDITION_LIMIT`, judged from its Cholesky
  diagonal as :func:`selfmotion.kinematics.linalg.minimum_norm_solve` does) it returns
  :data:`STEP_FALLBACK` and the caller takes the NumPy path, which passes
  through the singularity with a rank tolerance.
* :func:`planar3_kinetics_kernel`: every quantity of
  :func:`selfmotion.pointwise.planar.planar3_kinetics` (eqs 8-24 of the paper) in one fused loop
  over the configurations, no temporaries; the NumPy function is the reference it is tested
  against (tests/robots/test_planar.py).

Compiled once per machine and cached (numba ``cache=True``), as :mod:`selfmotion.kinematics.linalg_kernels`.
"""

from __future__ import annotations

import math

from numba import njit

from ..typing import Array

_jit = njit(cache=True, error_model="numpy", nogil=True)

#: :func:`planar3_step` status: the step was computed.
STEP_OK = 0
#: :func:`planar3_step` status: no null vector, or Newton did not reach the task (the caller shrinks the step).
STEP_FAILED = 1
#: :func:`planar3_step` status: a Gram matrix is ill-conditioned (the caller takes the NumPy path).
STEP_FALLBACK = 2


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
    """Newton-project ``q`` (in place) onto the target: :func:`selfmotion.curves.ik.project_to_task`'s iteration.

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


@_jit
def _least(a: float, b: float) -> float:
    """``min(a, b)`` propagating NaN (NumPy's ``minimum`` and ``.min()``)."""
    if a != a or b != b:
        return math.nan
    return a if a < b else b


@_jit
def planar3_kinetics_kernel(q: Array, lengths: Array, M: Array, inertias: Array, gravity: float, mu: Array,
                            limits: Array, singular_tolerance: float, vectors: Array, scalars: Array) -> None:
    """The closed-form kinetics of :func:`selfmotion.pointwise.planar.planar3_kinetics_reference`, one fused loop.

    ``q`` (B, 3); ``M`` the arm's ``mass_matrix``, ``mu`` its ``gravity_moment``, ``gravity`` its
    ``gravity_acceleration``; ``limits`` (2, 3): velocity (rad/s) and effort (N m) rows, NaN rows for
    a limit the arm does not have. Writes ``vectors`` (7, B, 3): u, kappa, H kappa, c(q, u), g, t and
    the homogeneous acceleration ``-k u``; ``scalars`` (9, B): the radius of
    curvature, the indicator ``u^T H t``, ``k``, the gravity coefficient, the singularity measure,
    then the speed bounds of :func:`selfmotion.pointwise.speed_limits.max_speed_batch` (velocity, torque
    without gravity squared, torque squared) and whether gravity alone is holdable (1.0 or 0.0).
    A singular row (measure at or below ``singular_tolerance``) is NaN but for its measure and ``g``.
    """
    nan = math.nan
    l1, l2, l3 = lengths[0], lengths[1], lengths[2]
    a11, a22, a33 = M[0, 0] + inertias[0], M[1, 1] + inertias[1], M[2, 2] + inertias[2]
    if q.shape[1] != 3 or vectors.shape[0] != 7 or vectors.shape[1] < q.shape[0] or scalars.shape[0] != 9 \
            or scalars.shape[1] < q.shape[0] or limits.shape != (2, 3):
        raise ValueError("planar3_kinetics_kernel: q (B, 3), vectors (7, B, 3), scalars (9, B), limits (2, 3)")
    has_velocity = limits[0, 0] == limits[0, 0]
    has_effort = limits[1, 0] == limits[1, 0]
    for b in range(q.shape[0]):
        t1 = q[b, 0]
        t2 = t1 + q[b, 1]
        t3 = t2 + q[b, 2]
        c1, s1, c2, s2, c3, s3 = math.cos(t1), math.sin(t1), math.cos(t2), math.sin(t2), math.cos(t3), math.sin(t3)
        jx3, jy3 = -l3 * s3, l3 * c3
        jx2, jy2 = jx3 - l2 * s2, jy3 + l2 * c2
        jx1, jy1 = jx2 - l1 * s1, jy2 + l1 * c1
        w1 = jx2 * jy3 - jx3 * jy2
        w2 = jx3 * jy1 - jx1 * jy3
        w3 = jx1 * jy2 - jx2 * jy1
        gram_xx = jx1 * jx1 + jx2 * jx2 + jx3 * jx3
        gram_xy = jx1 * jy1 + jx2 * jy2 + jx3 * jy3
        gram_yy = jy1 * jy1 + jy2 * jy2 + jy3 * jy3
        det = w1 * w1 + w2 * w2 + w3 * w3
        spread = math.sqrt(0.25 * (gram_xx - gram_yy) ** 2 + gram_xy * gram_xy)
        largest = 0.5 * (gram_xx + gram_yy) + spread
        measure = math.sqrt(max(det / (largest * largest), 0.0))
        scalars[4, b] = measure
        g3 = gravity * mu[2] * c3 if gravity != 0.0 else 0.0
        g2 = (gravity * mu[1] * c2 + g3) if gravity != 0.0 else 0.0
        g1 = (gravity * mu[0] * c1 + g2) if gravity != 0.0 else 0.0
        vectors[4, b, 0], vectors[4, b, 1], vectors[4, b, 2] = g1, g2, g3
        if not measure > singular_tolerance:
            for k in range(7):
                if k != 4:
                    vectors[k, b, 0] = vectors[k, b, 1] = vectors[k, b, 2] = nan
            for k in range(9):
                if k != 4:
                    scalars[k, b] = nan
            continue
        norm = math.sqrt(det)
        u1, u2, u3 = w1 / norm, w2 / norm, w3 / norm
        o1 = u1
        o2 = o1 + u2
        o3 = o2 + u3
        e1, e2, e3 = l1 * o1 * o1, l2 * o2 * o2, l3 * o3 * o3
        bx = -(e1 * c1 + e2 * c2 + e3 * c3)
        by = -(e1 * s1 + e2 * s2 + e3 * s3)
        yx = (gram_yy * bx - gram_xy * by) / det
        yy = (gram_xx * by - gram_xy * bx) / det
        k1 = -(jx1 * yx + jy1 * yy)
        k2 = -(jx2 * yx + jy2 * yy)
        k3 = -(jx3 * yx + jy3 * yy)
        cos12, cos13, cos23 = c1 * c2 + s1 * s2, c1 * c3 + s1 * s3, c2 * c3 + s2 * s3
        sin12, sin13, sin23 = s1 * c2 - c1 * s2, s1 * c3 - c1 * s3, s2 * c3 - c2 * s3
        a12, a13, a23 = M[0, 1] * cos12, M[0, 2] * cos13, M[1, 2] * cos23
        h33 = a33
        h23 = a23 + a33
        h22 = a22 + 2.0 * a23 + a33
        h13 = a13 + h23
        h12 = a12 + a13 + h22
        h11 = a11 + 2.0 * (a12 + a13) + h22
        o1s, o2s, o3s = o1 * o1, o2 * o2, o3 * o3
        m12, m13, m23 = M[0, 1] * sin12, M[0, 2] * sin13, M[1, 2] * sin23
        cc3 = -m13 * o1s - m23 * o2s
        cc2 = (-m12 * o1s + m23 * o3s) + cc3
        cc1 = (m12 * o2s + m13 * o3s) + cc2
        hk1 = h11 * k1 + h12 * k2 + h13 * k3
        hk2 = h12 * k1 + h22 * k2 + h23 * k3
        hk3 = h13 * k1 + h23 * k2 + h33 * k3
        tt1, tt2, tt3 = hk1 + cc1, hk2 + cc2, hk3 + cc3
        hu1 = h11 * u1 + h12 * u2 + h13 * u3
        hu2 = h12 * u1 + h22 * u2 + h23 * u3
        hu3 = h13 * u1 + h23 * u2 + h33 * u3
        hu_squared = hu1 * hu1 + hu2 * hu2 + hu3 * hu3
        indicator = hu1 * tt1 + hu2 * tt2 + hu3 * tt3
        decay = indicator / hu_squared
        vectors[0, b, 0], vectors[0, b, 1], vectors[0, b, 2] = u1, u2, u3
        vectors[1, b, 0], vectors[1, b, 1], vectors[1, b, 2] = k1, k2, k3
        vectors[2, b, 0], vectors[2, b, 1], vectors[2, b, 2] = hk1, hk2, hk3
        vectors[3, b, 0], vectors[3, b, 1], vectors[3, b, 2] = cc1, cc2, cc3
        vectors[5, b, 0], vectors[5, b, 1], vectors[5, b, 2] = tt1, tt2, tt3
        vectors[6, b, 0], vectors[6, b, 1], vectors[6, b, 2] = -decay * u1, -decay * u2, -decay * u3
        scalars[0, b] = 1.0 / math.sqrt(k1 * k1 + k2 * k2 + k3 * k3)
        scalars[1, b] = indicator
        scalars[2, b] = decay
        scalars[3, b] = (hu1 * g1 + hu2 * g2 + hu3 * g3) / hu_squared if gravity != 0.0 else 0.0
        velocity = squared_no_gravity = squared = nan
        holdable = 1.0
        if has_velocity:
            velocity = math.inf
            for i in range(3):
                velocity = _least(velocity, limits[0, i] / abs(vectors[0, b, i]))
        if has_effort:
            squared_no_gravity = squared = math.inf
            for i in range(3):
                tau, ti, gi = limits[1, i], vectors[5, b, i], vectors[4, b, i]
                squared_no_gravity = _least(squared_no_gravity, tau / abs(ti))
                squared = _least(squared, (math.copysign(tau, ti) - gi) / ti if ti != 0.0 else math.inf)
                if not abs(gi) <= tau:
                    holdable = 0.0
        scalars[5, b], scalars[6, b], scalars[7, b], scalars[8, b] = velocity, squared_no_gravity, squared, holdable

"""Compiled control step of the Franka presets (numba): ``franka-ros``, ``franka-ros2``, ``libfranka``.

:func:`franka_step` does, in one compiled call, the arithmetic of
:meth:`selfmotion.controllers.franka._FrankaImpedance.step` after its Pinocchio calls (the
module docstring of :mod:`selfmotion.controllers.franka` states the law):

    e       = [p_d - p; vec(quat(R_d R^T))]                       (target minus current, w >= 0)
    tau_d   = J^T (K e - D J qd) + (c + g - g)
              [+ t_0 - J^T (J J^T + lambda^2 I)^-1 J t_0,   t_0 = k_ns (q_n - q) - 2 sqrt(k_ns) qd]
    tau_d   <- tau_J_d + clip(tau_d - tau_J_d, -delta_tau_max, delta_tau_max)   (franka-ros's saturateTorqueRate)
    tau     = tau_d + g,   qdd = H^-1 (tau - c - g)

and, where the per-cycle filter is on, the filter of the files (fraction ``f`` per cycle):
``K, D, k_ns`` and ``p_d`` a fraction ``f`` toward their targets, ``R_d`` by ``slerp`` (Eigen's, with its
linear blend where ``|q_0 . q_1| >= 1 - 1e-12``). Quaternions are Eigen's (Shepperd's method, as
``pinocchio.Quaternion(R)``), rotation matrices from them Eigen's ``toRotationMatrix``.
The NumPy step is the reference (tests/controllers/test_franka_kernels.py, 1e-12 relative).
"""

from __future__ import annotations

import math

import numpy as np

from ..kinematics.linalg_kernels import cholesky, cholesky_solve, jit, upper_product
from ..typing import Array

#: The layout of :func:`franka_step`'s ``out`` after its three n-vectors (tau, qdd, tau_d): K, D, k_ns, p_d, R_d.
STATE_SIZE = 6 + 6 + 1 + 3 + 9


@jit
def quaternion_of(R: Array, out: Array) -> None:
    """``out`` (4,) <- the unit quaternion ``(x, y, z, w)`` of ``R`` by Eigen's method, not yet sign-aligned."""
    trace = R[0, 0] + R[1, 1] + R[2, 2]
    if trace > 0.0:
        t = math.sqrt(trace + 1.0)
        out[3] = 0.5 * t
        t = 0.5 / t
        out[0] = (R[2, 1] - R[1, 2]) * t
        out[1] = (R[0, 2] - R[2, 0]) * t
        out[2] = (R[1, 0] - R[0, 1]) * t
        return
    i = 0
    if R[1, 1] > R[0, 0]:
        i = 1
    if R[2, 2] > R[i, i]:
        i = 2
    j = (i + 1) % 3
    k = (j + 1) % 3
    t = math.sqrt(R[i, i] - R[j, j] - R[k, k] + 1.0)
    out[i] = 0.5 * t
    t = 0.5 / t
    out[3] = (R[k, j] - R[j, k]) * t
    out[j] = (R[j, i] + R[i, j]) * t
    out[k] = (R[k, i] + R[i, k]) * t


@jit
def _aligned_quaternion(R: Array, out: Array) -> None:
    """:func:`quaternion_of` on the ``w >= 0`` hemisphere (:func:`selfmotion.controllers.orientation.quaternion_of`)."""
    quaternion_of(R, out)
    if out[3] < 0.0:
        for i in range(4):
            out[i] = -out[i]


@jit
def rotation_of(quaternion: Array, R: Array) -> None:
    """``R`` (3, 3) <- Eigen's ``toRotationMatrix`` of the unit quaternion ``(x, y, z, w)``."""
    x, y, z, w = quaternion[0], quaternion[1], quaternion[2], quaternion[3]
    tx, ty, tz = 2.0 * x, 2.0 * y, 2.0 * z
    twx, twy, twz = tx * w, ty * w, tz * w
    txx, txy, txz = tx * x, ty * x, tz * x
    tyy, tyz, tzz = ty * y, tz * y, tz * z
    R[0, 0] = 1.0 - (tyy + tzz)
    R[0, 1] = txy - twz
    R[0, 2] = txz + twy
    R[1, 0] = txy + twz
    R[1, 1] = 1.0 - (txx + tzz)
    R[1, 2] = tyz - twx
    R[2, 0] = txz - twy
    R[2, 1] = tyz + twx
    R[2, 2] = 1.0 - (txx + tyy)


@jit
def slerp(start: Array, end: Array, fraction: float, R: Array) -> None:
    """``R`` <- the rotation a ``fraction`` of the way from ``start`` to ``end`` (the shorter arc, Eigen's slerp)."""
    q0 = np.empty(4)
    q1 = np.empty(4)
    _aligned_quaternion(start, q0)
    _aligned_quaternion(end, q1)
    dot = q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3]
    magnitude = abs(dot)
    if magnitude >= 1.0 - 1e-12:
        scale0, scale1 = 1.0 - fraction, fraction
    else:
        theta = math.acos(magnitude)
        sine = math.sin(theta)
        scale0, scale1 = math.sin((1.0 - fraction) * theta) / sine, math.sin(fraction * theta) / sine
    if dot < 0.0:
        scale1 = -scale1
    norm = 0.0
    for i in range(4):
        q0[i] = scale0 * q0[i] + scale1 * q1[i]
        norm += q0[i] * q0[i]
    norm = math.sqrt(norm)
    for i in range(4):
        q0[i] /= norm
    rotation_of(q0, R)


@jit
def franka_step(J: Array, H: Array, nonlinear: Array, gravity: Array, tip: Array, q: Array, qd: Array,
                posture: Array, goal_position: Array, goal_rotation: Array, position_d: Array, rotation_d: Array,
                K: Array, D: Array, k_ns: float, last_command: Array, stiffness: Array, k_ns_target: float,
                lambda_squared: float, delta_tau_max: float, fraction: float, out: Array) -> int:
    """One Franka impedance step (module docstring), into ``out`` (3 n + :data:`STATE_SIZE`,).

    ``out[:n] = tau`` (N m, what the joints feel), ``out[n:2n] = qdd`` (rad/s^2), ``out[2n:3n] = tau_d``
    (the command), then the state after the cycle: ``K`` (6), ``D`` (6), ``k_ns``, ``p_d`` (3), ``R_d`` (3x3,
    row-major). ``tip`` is the 4x4 tip placement; ``k_ns < 0``: no null-space term (libfranka);
    ``delta_tau_max < 0``: no saturation; ``fraction < 0``: no filter (the state is copied through).
    Returns 0, or 1 where ``J J^T + lambda^2 I`` is not positive definite, 2 where ``H`` is not (the caller
    takes the NumPy path, which raises the documented error).
    """
    m, n = J.shape
    if m != 6 or out.shape[0] < 3 * n + STATE_SIZE or H.shape[0] < n or H.shape[1] < n or tip.shape[0] < 4:
        raise ValueError("franka_step: inputs of the wrong sizes (J (6, n), H (n, n), out (3 n + 25,))")
    if (nonlinear.shape[0] < n or gravity.shape[0] < n or q.shape[0] < n or qd.shape[0] < n
            or posture.shape[0] < n or last_command.shape[0] < n):
        raise ValueError("franka_step: joint vectors shorter than n")
    # error = [p_d - p; vec(quat(R_d R^T))], the rotation still to go in world axes
    error = np.empty(6)
    remaining = np.empty((3, 3))
    for i in range(3):
        error[i] = position_d[i] - tip[i, 3]
        for j in range(3):
            total = 0.0
            for k in range(3):
                total += rotation_d[i, k] * tip[j, k]
            remaining[i, j] = total
    quaternion = np.empty(4)
    _aligned_quaternion(remaining, quaternion)
    for i in range(3):
        error[3 + i] = quaternion[i]
    force = np.empty(6)
    for i in range(6):
        velocity = 0.0
        for j in range(n):
            velocity += J[i, j] * qd[j]
        force[i] = K[i] * error[i] - D[i] * velocity
    command = out[2 * n:3 * n]
    for j in range(n):
        total = 0.0
        for i in range(6):
            total += J[i, j] * force[i]
        command[j] = total + (nonlinear[j] - gravity[j])
    if k_ns >= 0.0:
        posture_torque = np.empty(n)
        root = 2.0 * math.sqrt(k_ns)
        for j in range(n):
            posture_torque[j] = k_ns * (posture[j] - q[j]) - root * qd[j]
        moment = np.empty(6)
        for i in range(6):
            total = 0.0
            for j in range(n):
                total += J[i, j] * posture_torque[j]
            moment[i] = total
        G = np.empty((6, 6))
        upper_product(J, J.T, lambda_squared, G)
        L = np.empty((6, 6))
        if not cholesky(G, L):
            return 1
        cholesky_solve(L, moment, moment)
        for j in range(n):
            total = 0.0
            for i in range(6):
                total += J[i, j] * moment[i]
            command[j] = command[j] + posture_torque[j] - total
    if delta_tau_max >= 0.0:
        for j in range(n):
            change = min(max(command[j] - last_command[j], -delta_tau_max), delta_tau_max)
            command[j] = last_command[j] + change
    tau = out[:n]
    qdd = out[n:2 * n]
    for j in range(n):
        tau[j] = command[j] + gravity[j]
        qdd[j] = tau[j] - nonlinear[j]
    factor = np.empty((n, n))
    if not cholesky(H, factor):
        return 2
    cholesky_solve(factor, qdd, qdd)
    _filtered_state(goal_position, goal_rotation, position_d, rotation_d, K, D, k_ns, stiffness, k_ns_target,
                    fraction, out[3 * n:])
    return 0


@jit
def _filtered_state(goal_position: Array, goal_rotation: Array, position_d: Array, rotation_d: Array, K: Array,
                    D: Array, k_ns: float, stiffness: Array, k_ns_target: float, fraction: float,
                    state: Array) -> None:
    """``state`` <- ``K, D, k_ns, p_d, R_d`` one filter cycle on (``fraction < 0``: unchanged)."""
    f = fraction
    filtered = f >= 0.0
    for i in range(6):
        state[i] = f * stiffness[i] + (1.0 - f) * K[i] if filtered else K[i]
        state[6 + i] = f * (2.0 * math.sqrt(stiffness[i])) + (1.0 - f) * D[i] if filtered else D[i]
    state[12] = f * k_ns_target + (1.0 - f) * k_ns if filtered and k_ns >= 0.0 else k_ns
    for i in range(3):
        state[13 + i] = f * goal_position[i] + (1.0 - f) * position_d[i] if filtered else position_d[i]
    rotation = np.empty((3, 3))
    if filtered:
        slerp(rotation_d, goal_rotation, f, rotation)
    for i in range(3):
        for j in range(3):
            state[16 + 3 * i + j] = rotation[i, j] if filtered else rotation_d[i, j]

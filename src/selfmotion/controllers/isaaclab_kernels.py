"""Compiled control step of ``isaaclab-osc`` with full inertial decoupling (numba), after the Pinocchio calls.

:func:`isaaclab_step` does, in one compiled call, the arithmetic of
:meth:`selfmotion.controllers.isaaclab.IsaacLabOscController.step` for its default configuration
(``inertial_dynamics_decoupling=True``, ``partial_inertial_dynamics_decoupling=False``; the law in the
docstring of :mod:`selfmotion.controllers.isaaclab`), given the task error ``e`` (``log3`` stays Pinocchio's):

    a        = K e - D J qd,        a_n = k_ns (q_n - q) - d_ns qd   (``nullspace_control="position"``)
    Lambda^-1 = sym(J H^-1 J^T),    [F, F_n] = (Lambda^-1)^-1 [a, J a_n]
    tau_cmd  = J^T F [+ g] [+ H a_n - J^T F_n],    tau = tau_cmd [+ g, gravity_compensation off]
    qdd      = H^-1 (tau - c - g)

IsaacLab's ``_compute_task_space_forces`` solves directly where ``Lambda^-1 - upper ||Lambda^-1||_F I`` is
positive definite. The kernel solves (by Cholesky) only where that holds with a margin of
:data:`MARGIN` on ``upper``; elsewhere (the eigenvalue branch, or a case too close to call) it returns a
status and the NumPy step decides. Tested against the NumPy step to 1e-12 relative
(tests/controllers/test_isaaclab_kernels.py).
"""

from __future__ import annotations

import math

import numpy as np

from ..kinematics.linalg_kernels import cholesky, cholesky_solve, jit, task_inertia_inverse, symmetric_product
from ..typing import Array

#: The kernel takes the direct solve where the shift ``upper (1 + MARGIN) ||Lambda^-1||_F`` still leaves
#: ``Lambda^-1`` positive definite: rounding cannot then put NumPy's test on the other side.
MARGIN = 1e-6


@jit
def isaaclab_step(J: Array, H: Array, nonlinear: Array, gravity: Array, error: Array, q: Array, qd: Array,
                  posture: Array, stiffness: Array, damping: Array, nullspace_stiffness: float,
                  nullspace_damping: float, position_null: bool, upper: float, gravity_compensation: bool,
                  out: Array) -> int:
    """One IsaacLab OSC step (module docstring), into ``out`` (3, n): ``out[0] = tau`` (N m, what the joints
    feel), ``out[1] = qdd`` (rad/s^2), ``out[2]`` the command (``joint_efforts``).

    Returns 0, 1 where the direct solve is not certain (the NumPy step decides), 2 where ``H`` is not
    positive definite.
    """
    m, n = J.shape
    if m != 6 or out.shape[0] < 3 or out.shape[1] < n or H.shape[0] < n or H.shape[1] < n or error.shape[0] < 6:
        raise ValueError("isaaclab_step: inputs of the wrong sizes (J (6, n), H (n, n), out (3, n), error (6,))")
    if (nonlinear.shape[0] < n or gravity.shape[0] < n or q.shape[0] < n or qd.shape[0] < n
            or posture.shape[0] < n or stiffness.shape[0] < 6 or damping.shape[0] < 6):
        raise ValueError("isaaclab_step: vectors shorter than n (joints) or 6 (gains)")
    L = np.empty((n, n))
    if not cholesky(H, L):
        return 2
    W = np.empty((n, 6))  # H^-1 J^T
    G = np.empty((6, 6))  # J W, the inverse task-space inertia (full, both triangles)
    task_inertia_inverse(L, J, W, G)
    frobenius = 0.0
    for i in range(6):
        for j in range(i, 6):
            value = 0.5 * (G[i, j] + G[j, i])
            G[i, j] = value
            G[j, i] = value
    for i in range(6):
        for j in range(6):
            frobenius += G[i, j] * G[i, j]
    shift = upper * (1.0 + MARGIN) * math.sqrt(frobenius)
    shifted = G.copy()
    for i in range(6):
        shifted[i, i] -= shift
    factor = np.empty((6, 6))
    if not cholesky(shifted, factor):
        return 1
    if not cholesky(G, factor):
        return 1
    force = np.empty(6)
    for i in range(6):
        velocity = 0.0
        for j in range(n):
            velocity += J[i, j] * qd[j]
        force[i] = stiffness[i] * error[i] - damping[i] * velocity
    cholesky_solve(factor, force, force)
    command = out[2]
    for j in range(n):
        total = 0.0
        for i in range(6):
            total += J[i, j] * force[i]
        command[j] = total + (gravity[j] if gravity_compensation else 0.0)
    if position_null:
        null_acceleration = np.empty(n)
        for j in range(n):
            null_acceleration[j] = nullspace_stiffness * (posture[j] - q[j]) - nullspace_damping * qd[j]
        null_force = np.empty(6)
        for i in range(6):
            total = 0.0
            for j in range(n):
                total += J[i, j] * null_acceleration[j]
            null_force[i] = total
        cholesky_solve(factor, null_force, null_force)
        posture_torque = np.empty(n)
        symmetric_product(H, null_acceleration, posture_torque)
        for j in range(n):
            total = 0.0
            for i in range(6):
                total += J[i, j] * null_force[i]
            command[j] = command[j] + posture_torque[j] - total
    tau = out[0]
    qdd = out[1]
    for j in range(n):
        tau[j] = command[j] if gravity_compensation else command[j] + gravity[j]
        qdd[j] = tau[j] - nonlinear[j]
    cholesky_solve(L, qdd, qdd)
    return 0

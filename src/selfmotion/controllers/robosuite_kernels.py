"""Compiled control step of ``robosuite-osc`` (numba): robosuite 1.5's OSC after the Pinocchio calls.

:func:`robosuite_step` does, in one compiled call, the arithmetic of
:meth:`selfmotion.controllers.robosuite.RobosuiteOscController.step` (the law in the docstring of
:mod:`selfmotion.controllers.robosuite`):

    e      = [p_goal - p; 1/2 sum_i r_i x r_goal,i],   a = kp e - kd J qd,   W = H^-1 J^T
    wrench = [(J_p W_p)^-1 a_p; (J_o W_o)^-1 a_o]   (uncoupled)   or   (J W)^-1 a
    tau    = J^T wrench + (c + g) + t_0 - J^T (J W)^-1 W^T t_0,   t_0 = H (kp_ns (q_0 - q) - 2 sqrt(kp_ns) qd)
    qdd    = H^-1 (tau - c - g)

(``N^T t_0 = t_0 - J^T Lambda W^T t_0``, ``N = I - Jbar J``, ``Jbar = W Lambda``). robosuite takes
``Lambda = pinv(J W)``; where ``J W`` and its blocks are well conditioned that is their inverse, computed
here by Cholesky. Where a Cholesky factorization fails or a factor's pivots spread by more than
:data:`PIVOT_SPREAD` (a near-singular ``J W``, where ``pinv``'s cut-off and rounding decide), the kernel
returns a status and the caller takes the NumPy path with ``pinv``. Tested against that NumPy step to
1e-12 relative (tests/controllers/test_robosuite_kernels.py).
"""

from __future__ import annotations

import math

import numpy as np

from ..kinematics.linalg_kernels import cholesky, cholesky_solve, jit, task_inertia_inverse, symmetric_product
from ..typing import Array

#: The largest ratio of a Cholesky factor's largest to smallest pivot (``L_ii^2``) the kernel accepts: beyond
#: it ``J W`` is near singular and ``pinv`` (the NumPy path) decides.
PIVOT_SPREAD = 1e6


@jit
def _well_conditioned(L: Array) -> bool:
    """The pivots ``L_ii^2`` of a Cholesky factor spread by at most :data:`PIVOT_SPREAD`."""
    smallest = math.inf
    largest = 0.0
    for i in range(L.shape[0]):
        pivot = L[i, i] * L[i, i]
        smallest = min(smallest, pivot)
        largest = max(largest, pivot)
    return largest <= PIVOT_SPREAD * smallest


@jit
def _block_solve(G: Array, start: int, size: int, rhs: Array, out: Array) -> bool:
    """``out[start:start+size] <- G[block]^-1 rhs[start:start+size]`` (the diagonal block of ``G``); False
    where the block is not positive definite or near singular."""
    block = np.empty((size, size))
    for i in range(size):
        for j in range(size):
            block[i, j] = G[start + i, start + j]
    L = np.empty((size, size))
    if not (cholesky(block, L) and _well_conditioned(L)):
        return False
    part = np.empty(size)
    for i in range(size):
        part[i] = rhs[start + i]
    cholesky_solve(L, part, part)
    for i in range(size):
        out[start + i] = part[i]
    return True


@jit
def robosuite_step(J: Array, H: Array, nonlinear: Array, tip: Array, goal_position: Array, goal_rotation: Array,
                   q: Array, qd: Array, posture: Array, kp: Array, kd: Array, nullspace_kp: float, uncouple: bool,
                   out: Array) -> int:
    """One robosuite OSC step (module docstring), into ``out`` (2, n): ``out[0] = tau`` (N m), ``out[1] = qdd``.

    ``tip`` is the 4x4 tip placement. Returns 0, 1 where ``J W`` or a block of it is not (well enough)
    positive definite, 2 where ``H`` is not: the caller then takes the NumPy path.
    """
    m, n = J.shape
    if m != 6 or out.shape[0] < 2 or out.shape[1] < n or H.shape[0] < n or H.shape[1] < n or tip.shape[0] < 4:
        raise ValueError("robosuite_step: inputs of the wrong sizes (J (6, n), H (n, n), out (2, n))")
    if nonlinear.shape[0] < n or q.shape[0] < n or qd.shape[0] < n or posture.shape[0] < n:
        raise ValueError("robosuite_step: joint vectors shorter than n")
    L = np.empty((n, n))
    if not cholesky(H, L):
        return 2
    W = np.empty((n, 6))  # H^-1 J^T
    G = np.empty((6, 6))  # J W, the inverse task-space inertia (full, both triangles)
    task_inertia_inverse(L, J, W, G)
    acceleration = np.empty(6)
    for i in range(3):
        acceleration[i] = goal_position[i] - tip[i, 3]
    # 1/2 sum_i r_i x d_i over the columns of R (tip) and R_goal
    x = y = z = 0.0
    for c in range(3):
        x += tip[1, c] * goal_rotation[2, c] - tip[2, c] * goal_rotation[1, c]
        y += tip[2, c] * goal_rotation[0, c] - tip[0, c] * goal_rotation[2, c]
        z += tip[0, c] * goal_rotation[1, c] - tip[1, c] * goal_rotation[0, c]
    acceleration[3], acceleration[4], acceleration[5] = 0.5 * x, 0.5 * y, 0.5 * z
    for i in range(6):
        velocity = 0.0
        for j in range(n):
            velocity += J[i, j] * qd[j]
        acceleration[i] = kp[i] * acceleration[i] - kd[i] * velocity
    wrench = np.empty(6)
    full = np.empty((6, 6))
    if not (cholesky(G, full) and _well_conditioned(full)):
        return 1
    if uncouple:
        if not (_block_solve(G, 0, 3, acceleration, wrench) and _block_solve(G, 3, 3, acceleration, wrench)):
            return 1
    else:
        cholesky_solve(full, acceleration, wrench)
    kv = 2.0 * math.sqrt(nullspace_kp)
    spring = np.empty(n)
    for j in range(n):
        spring[j] = nullspace_kp * (posture[j] - q[j]) - kv * qd[j]
    posture_torque = np.empty(n)
    symmetric_product(H, spring, posture_torque)
    through = np.empty(6)  # Lambda W^T t_0
    for i in range(6):
        total = 0.0
        for k in range(n):
            total += W[k, i] * posture_torque[k]
        through[i] = total
    cholesky_solve(full, through, through)
    tau = out[0]
    qdd = out[1]
    for j in range(n):
        total = 0.0
        for i in range(6):
            total += J[i, j] * (wrench[i] - through[i])
        tau[j] = total + nonlinear[j] + posture_torque[j]
        qdd[j] = tau[j] - nonlinear[j]
    cholesky_solve(L, qdd, qdd)
    return 0

"""Compiled per-cycle bookkeeping of the MuJoCo loop (numba): the checks and the record of one control update.

Each NumPy call on a 7-vector costs about a microsecond of wrapper, and the loop of
:func:`selfmotion.engines.mujoco.simulate_mujoco` made about fifteen per control update around the
controller and MuJoCo; these two kernels do that arithmetic in two compiled calls:

* :func:`finite_state`: every joint position and velocity finite (the measured state, before the controller);
* :func:`record_update`: the torque finite, then the update ``(t, q, qd, tau, qdd)`` written into row ``index``
  of the preallocated record, and whether any ``|tau_j|`` exceeds the joint's effort limit (N m).

Tested against the NumPy statements they replace (tests/engines/test_loop_kernels.py).
"""

from __future__ import annotations

import math

from ..kinematics.linalg_kernels import jit
from ..typing import Array

#: :func:`record_update`'s results: the torque not finite (nothing recorded), recorded, recorded with a joint
#: above its effort limit.
NOT_FINITE, RECORDED, ABOVE_EFFORT = 0, 1, 2


@jit
def finite_state(q: Array, qd: Array) -> bool:
    """Every entry of ``q`` and ``qd`` finite."""
    for i in range(q.shape[0]):
        if not math.isfinite(q[i]):
            return False
    for i in range(qd.shape[0]):
        if not math.isfinite(qd[i]):
            return False
    return True


@jit
def record_update(index: int, t: float, q: Array, qd: Array, tau: Array, qdd: Array, times: Array, Q: Array,
                  QD: Array, TAU: Array, QDD: Array, effort: Array) -> int:
    """Row ``index`` of the record <- ``(t, q, qd, tau, qdd)`` where ``tau`` is finite (else
    ``NOT_FINITE``, nothing written); ``ABOVE_EFFORT`` where some ``|tau_j| > effort_j``."""
    n = tau.shape[0]
    if (index >= times.shape[0] or q.shape[0] != n or qd.shape[0] != n or qdd.shape[0] != n or Q.shape[1] != n
            or QD.shape[1] != n or TAU.shape[1] != n or QDD.shape[1] != n or effort.shape[0] != n
            or Q.shape[0] <= index or QD.shape[0] <= index or TAU.shape[0] <= index or QDD.shape[0] <= index):
        raise ValueError("record_update: a row or vector of the wrong size")
    for j in range(n):
        if not math.isfinite(tau[j]):
            return NOT_FINITE
    above = False
    times[index] = t
    for j in range(n):
        Q[index, j] = q[j]
        QD[index, j] = qd[j]
        TAU[index, j] = tau[j]
        QDD[index, j] = qdd[j]
        above = above or abs(tau[j]) > effort[j]
    return ABOVE_EFFORT if above else RECORDED

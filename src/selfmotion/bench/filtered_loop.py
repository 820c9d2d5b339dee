"""The drift of a Franka preset whose per-cycle filter moves its gains: the linearized sampled closed loop.

franka_ros's ``cartesian_impedance_example_controller.cpp`` filters, after every 1 ms command, its task
stiffness ``K``, task damping ``D``, null-space stiffness ``k_ns`` (and equilibrium pose) toward their targets,

    x_{j+1} = f x_target + (1 - f) x_j,      f = filter_params = 0.005,

from ``K = D = 0`` and ``k_ns = 20`` N m/rad (:mod:`selfmotion.controllers.franka`). So at cycle ``j``

    K_j = r_j K*,  D_j = r_j D*,  k_j = k* + (k_0 - k*) (1 - f)^j,  r_j = 1 - (1 - f)^j

(``r_j = 1`` where the gains start at their targets, franka_ros2). The filtered equilibrium pose starts at the
tip where the run starts and is filtered toward the target, which the bench sets to that same tip: it stays,
and is not modelled (a moving target would need it). The 1-D speed law
(:mod:`selfmotion.speedlaws.controller_law`) cannot carry this: its coefficients are affine in ``k_ns`` and
``sqrt(k_ns)`` (checked in the tests), but its premise, the tip held on the curve, fails while ``K`` is still
near zero, and the first 0.2 s (``1 / f`` cycles) decide the drift: the null-space damping ``2 sqrt(k_ns)``
brakes the elbow while the tip is free, and the momentum it leaves off the curve returns along it once ``K``
holds the tip. This module predicts the drift from the full n-D loop instead, linearized at the pose
``q0`` (the arm moves milliradians in the drift test) and sampled exactly as MuJoCo runs it (zero-order hold):

    H(q0) dq'' = u_j - G dq,         u_j = (G + S_j) dq_j + B_j dq'_j       (t in [j T, (j + 1) T))

with ``G = dg/dq`` (the arm's gravity gradient: the held compensation lags it), ``S_j = r_j S_K + k_j S_k`` and
``B_j = r_j B_D + sqrt(k_j) B_k`` the controller's net torque (``tau - g``) derivatives in ``q`` and ``qd`` at
``(q0, 0)``, taken by central differences of the controller itself at unit gains (exactly affine: the torque
is linear in ``K``, ``D``, ``k_ns`` and ``2 sqrt(k_ns)``). One step is ``x_{j+1} = (Phi + Gamma F_j) x_j``,
``x = (dq, dq')``, ``Phi``, ``Gamma`` the exact zero-order-hold discretization of the plant. The drift is
``|dq'|`` after ``duration`` s, rad/s.

Left out (and said so): the quadratic terms (Coriolis, which the controller compensates exactly; the change of
``H`` and ``J`` along the path: the result says how far the arm moved, and :data:`LINEAR_REACH` bounds it) and the
torque-rate saturation ``delta_tau_max`` (the result says whether the linear command ever changes faster).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg import expm

from ..controllers import controller, controller_class, sampled_options
from ..errors import InvalidInputError
from ..robots.base import Arm
from ..typing import Array

#: Largest joint displacement (rad, any joint) over which the linearized loop is trusted.
LINEAR_REACH = 0.05
_STEP = 1e-6  # central-difference step, rad and rad/s: the net torque is linear in both to O(step^2)


@dataclass(frozen=True)
class FilteredSchedule:
    """The per-cycle filter of a preset: ``f`` per cycle, whether ``K, D`` start at 0, ``k_ns`` start and target."""

    fraction: float
    gains_start_at_zero: bool
    nullspace_start: float
    nullspace_target: float

    def at(self, cycle: Any) -> tuple[Array, Array]:
        """``(r_j, k_j)`` at the cycles ``j`` (module docstring)."""
        decay = (1.0 - self.fraction) ** np.asarray(cycle, dtype=float)
        ramp = 1.0 - decay if self.gains_start_at_zero else np.ones_like(decay)
        return ramp, self.nullspace_target + (self.nullspace_start - self.nullspace_target) * decay


def filter_schedule(law: str, options: dict[str, Any]) -> FilteredSchedule | None:
    """The filter that ``law`` runs with on its robot (``sampled_options``) and ``options``, or ``None`` if the
    filter moves no gain (no filter, or every gain starting at its target: the 1-D law applies as it is)."""
    per_cycle = {**sampled_options(law), **options}
    fraction = per_cycle.get("filter_params")
    if fraction is None:
        return None
    cls = controller_class(law)
    _, default_k, k_start = getattr(cls, "defaults", (None, None, None))
    target = options.get("nullspace_stiffness", default_k)
    start_at_zero = bool(getattr(cls, "gains_start_at_zero", False))
    k0 = target if k_start is None or target is None else k_start
    if not start_at_zero and k0 == target:
        return None
    return FilteredSchedule(float(fraction), start_at_zero, float(k0 or 0.0), float(target or 0.0))


@dataclass(frozen=True)
class FilteredRun:
    """The linearized sampled loop's run, one sample per control cycle.

    Attributes:
        t: times, s.  speed: ``|dq'|``, rad/s.  arc: ``u^T dq`` along the given direction ``u``, rad.
        final_speed: the last speed, rad/s.  reach: the largest joint displacement from the pose, rad.
        displacement: ``dq`` at the end (n,), rad.
        command_step: the largest change of the (linear) command between two cycles, N m.
        diverged: the loop grew without bound (unstable at this rate): the run stops there.
    """

    t: Array
    speed: Array
    arc: Array
    final_speed: float
    reach: float
    displacement: Array
    command_step: float
    diverged: bool


#: The loop counts as diverged past this joint displacement, rad (far outside the linear model's reach).
DIVERGED = 1e3


def net_torque_derivatives(arm: Arm, ctl: Any, q: Array) -> tuple[Array, Array]:
    """``dtau/dq`` and ``dtau/dqd`` (n, n) of the controller ``ctl`` at ``(q, 0)``, by central differences."""
    n = arm.n
    stiffness, damping = np.empty((n, n)), np.empty((n, n))
    zero = np.zeros(n)
    for i in range(n):
        e = np.zeros(n)
        e[i] = _STEP
        stiffness[:, i] = (np.asarray(ctl.step(q + e, zero, 0.0)) - np.asarray(ctl.step(q - e, zero, 0.0))) / (2 * _STEP)
        damping[:, i] = (np.asarray(ctl.step(q, e, 0.0)) - np.asarray(ctl.step(q, -e, 0.0))) / (2 * _STEP)
    return stiffness, damping


def _derivatives(arm: Arm, law: str, q0: Array, stiffness: Any, k_ns: float) -> tuple[Array, Array]:
    """``d(tau - g)/dq`` and ``d(tau - g)/dqd`` at ``(q0, 0)`` of ``law`` with fixed gains (filter off)."""
    base = {key: value for key, value in sampled_options(law).items() if key not in ("filter_params", "delta_tau_max")}
    ctl = controller(arm, law, target=arm.task(q0), posture=q0, stiffness=stiffness, nullspace_stiffness=k_ns, **base)
    dq, dqd = net_torque_derivatives(arm, ctl, q0)
    return dq - gravity_gradient(arm, q0), dqd


def gravity_gradient(arm: Arm, q0: Array) -> Array:
    """``G = dg/dq`` (n, n) at ``q0`` by central differences, N m/rad."""
    n = arm.n
    out = np.empty((n, n))
    for i in range(n):
        e = np.zeros(n)
        e[i] = _STEP
        out[:, i] = (arm.gravity(q0 + e) - arm.gravity(q0 - e)) / (2 * _STEP)
    return out


def hold_discretization(inertia: Array, gravity: Array, damping: Array, period: float) -> tuple[Array, Array]:
    """``Phi``, ``Gamma`` of the plant ``H dq'' = u - G dq - B dq'`` (``x = (dq, dq')``) under a zero-order hold
    of ``u`` over ``period`` s: ``x_{j+1} = Phi x_j + Gamma u_j`` exactly (one augmented matrix exponential)."""
    n = inertia.shape[0]
    inverse = np.linalg.inv(inertia)
    plant = np.zeros((3 * n, 3 * n))
    plant[:n, n:2 * n] = np.eye(n)
    plant[n:2 * n, :n] = -inverse @ gravity
    plant[n:2 * n, n:2 * n] = -inverse @ damping
    plant[n:2 * n, 2 * n:] = inverse
    held = expm(plant * float(period))
    return held[:2 * n, :2 * n], held[:2 * n, 2 * n:]


def filtered_loop(arm: Arm, law: str, q0: Array, dq0: Array, qd0: Array, duration: float, control_rate: float,
                  schedule: FilteredSchedule, direction: Array | None = None) -> FilteredRun:
    """``law`` linearized at ``q0`` (its posture and tip target there) from ``(q0 + dq0, qd0)`` over ``duration`` s at
    ``control_rate`` Hz with the filter's gains (module docstring); ``arc`` is ``direction^T dq`` (default 0)."""
    if not (duration > 0 and control_rate > 0):
        raise InvalidInputError(f"duration and control_rate must be positive, got {duration!r}, {control_rate!r}")
    n = arm.n
    stiffness = np.asarray(getattr(controller_class(law), "defaults")[0], dtype=float)
    zero_task = np.zeros_like(stiffness)
    rest_q, rest_qd = _derivatives(arm, law, q0, zero_task, 0.0)  # no gain: the compensations alone (0 for Franka)
    task_q, task_qd = (a - b for a, b in zip(_derivatives(arm, law, q0, stiffness, 0.0), (rest_q, rest_qd)))
    null_q, null_qd = (a - b for a, b in zip(_derivatives(arm, law, q0, zero_task, 1.0), (rest_q, rest_qd)))
    gravity = gravity_gradient(arm, q0)
    period = 1.0 / float(control_rate)
    phi, gamma = hold_discretization(arm.inertia(q0), gravity, np.zeros((n, n)), period)
    cycles = int(round(duration * control_rate))
    ramp, k_ns = schedule.at(np.arange(cycles, dtype=float))
    along = np.zeros(n) if direction is None else np.asarray(direction, dtype=float)
    x = np.concatenate([np.asarray(dq0, dtype=float), np.asarray(qd0, dtype=float)])
    speed, arc = np.full(cycles + 1, np.nan), np.full(cycles + 1, np.nan)
    speed[0], arc[0] = float(np.linalg.norm(x[n:])), float(along @ x[:n])
    reach, step, last, diverged = float(np.max(np.abs(x[:n]))), 0.0, np.zeros(n), False
    end = cycles
    for j in range(cycles):
        stiff = gravity + rest_q + ramp[j] * task_q + k_ns[j] * null_q
        damp = rest_qd + ramp[j] * task_qd + np.sqrt(k_ns[j]) * null_qd
        u = stiff @ x[:n] + damp @ x[n:]
        command = u - gravity @ x[:n]  # tau_d - tau_d(q0): what the torque-rate saturation sees
        step = max(step, float(np.max(np.abs(command - last))))
        last = command
        x = phi @ x + gamma @ u
        reach = max(reach, float(np.max(np.abs(x[:n]))))
        speed[j + 1], arc[j + 1] = float(np.linalg.norm(x[n:])), float(along @ x[:n])
        if not reach < DIVERGED:
            diverged, end = True, j + 1
            break
    return FilteredRun(t=np.arange(end + 1, dtype=float) * period, speed=speed[:end + 1], arc=arc[:end + 1],
                       final_speed=float(speed[end]) if not diverged else float("nan"), reach=reach,
                       displacement=x[:n].copy(), command_step=step, diverged=diverged)


def filtered_drift(arm: Arm, law: str, q0: Array, qd0: Array, duration: float, control_rate: float,
                   schedule: FilteredSchedule) -> FilteredRun:
    """The drift run: from ``q0`` at rest in position with ``qd0`` (the posture and target at ``q0``)."""
    return filtered_loop(arm, law, q0, np.zeros(arm.n), qd0, duration, control_rate, schedule)

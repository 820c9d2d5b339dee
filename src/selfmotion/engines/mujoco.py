"""The MuJoCo engine of :func:`selfmotion.simulation.simulate` (``engine="mujoco"``): a sampled-data control loop.

MuJoCo integrates the arm (:mod:`~selfmotion.engines.mujoco_model`: the same URDF
Pinocchio reads, RK4); the controller (:func:`selfmotion.controllers.controller`, computed on
the arm's own model) reads the measured ``(q, qd)`` every control period
``1 / control_rate`` and its torque is applied as the generalized force
``qfrc_applied``, held constant until the next update (zero-order hold). The
physics step is the control period divided by ``physics_substeps``.

The result is a :class:`~selfmotion.simulation.SimulationResult` like the
built-in engine's: series on the regular output grid (``q``, ``qd`` interpolated
linearly between control samples, exact where the grid falls on them; ``torque``
and ``qdd`` the held values), ``engine="mujoco"``, ``steps`` the physics steps and
``evaluations`` the control updates. A run stops as ``diverged``, keeping its
series, when ``|qd|`` or ``|tau|`` passes its cap (crossing time interpolated
between control samples), when the controller fails (a singular Jacobian), or
when MuJoCo reports a bad state (non-finite or huge accelerations).
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInputError, SelfMotionError
from ..linalg import oriented_null_vector
from ..validation import as_positive, as_vector
from .mujoco_model import Array, build_mujoco_arm

#: Default number of physics steps per control period.
DEFAULT_SUBSTEPS = 2


class _Series:
    """The control-rate record: times, states, held torques and the controller's qdd."""

    def __init__(self) -> None:
        self.t: list[float] = []
        self.q: list[Array] = []
        self.qd: list[Array] = []
        self.tau: list[Array] = []
        self.qdd: list[Array] = []

    def add(self, t: float, q: Array, qd: Array, tau: Array, qdd: Array) -> None:
        self.t.append(t)
        self.q.append(q)
        self.qd.append(qd)
        self.tau.append(tau)
        self.qdd.append(qdd)


def simulate_mujoco(arm: Any, q0: ArrayLike, qd0: ArrayLike, ctl: Any, duration: float, *,
                    control_rate: float = 1000.0, physics_substeps: int = DEFAULT_SUBSTEPS,
                    speed_cap: float = 100.0, torque_cap: float = 1e6, samples: int = 501,
                    progress: bool | None = False, commanded: Callable[[float], tuple[Any, Array, Array]] | None = None,
                    keep_damping: bool = True) -> Any:
    """Run ``ctl`` on MuJoCo's model of ``arm`` from ``(q0, qd0)`` for ``duration`` s (see the module docstring).

    Args:
        arm: the arm (a PlanarArm or a UrdfArm); ``ctl.arm`` is the controller's model of it.
        q0: initial joints (n,), rad.
        qd0: initial joint velocities (n,), rad/s.
        ctl: a controller step object (:func:`selfmotion.controllers.controller`).
        duration: simulated time, s.
        control_rate: control updates per second, Hz.
        physics_substeps: MuJoCo steps per control period (timestep = 1 / (rate * substeps)).
        speed_cap: divergence cap on ``|qd|``, rad/s.
        torque_cap: divergence cap on ``|tau|``, N m.
        samples: points of the regular output grid.
        progress: tqdm bar over simulated time.
        commanded: ``t -> (x, xd, xdd)`` for the reported task error (default: hold ``x(q0)``).
        keep_damping: keep the URDF's joint damping in MuJoCo's model.
    """
    import mujoco

    from ..simulation import SimulationResult, TorqueLimitViolation, time_progress_bar

    q0, qd0 = as_vector(q0, arm.n, "q0"), as_vector(qd0, arm.n, "qd0")
    rate = as_positive(control_rate, "control_rate")
    if int(physics_substeps) < 1:
        raise InvalidInputError(f"physics_substeps must be a positive integer, got {physics_substeps!r}")
    substeps = int(physics_substeps)
    built = build_mujoco_arm(arm, keep_damping=keep_damping)
    model, qpos_index, dof_index = built.model, built.qpos_index, built.dof_index
    period = 1.0 / rate
    model.opt.timestep = period / substeps
    data = mujoco.MjData(model)
    data.qpos[qpos_index], data.qvel[dof_index] = q0, qd0
    mujoco.mj_forward(model, data)
    if commanded is None:
        hold, still = arm.task(q0), np.zeros(arm.m)
        commanded = lambda t: (hold, still, still)  # noqa: E731
    effort = arm.limits.effort
    violations: dict[int, float] = {}
    series = _Series()
    total = int(math.ceil(duration * rate - 1e-9))
    status, reason, steps, evaluations = "completed", None, 0, 0
    bar = time_progress_bar(float(duration), progress)
    stop_time: float | None = None
    try:
        for k in range(total + 1):
            t = min(k * period, duration)
            q, qd = data.qpos[qpos_index].copy(), data.qvel[dof_index].copy()
            if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd))):
                reason = f"non-finite state at t={t:.6g} s"
                break
            try:
                tau = np.array(ctl.step(q, qd, t), dtype=float)
            except (SelfMotionError, np.linalg.LinAlgError) as exc:
                if k == 0:
                    raise
                reason = f"the controller failed near t={t:.6g} s: {exc}"
                break
            evaluations += 1
            if k == 0:
                _check_start(qd, tau, speed_cap, torque_cap)
            if not np.all(np.isfinite(tau)):
                reason = f"non-finite torque at t={t:.6g} s"
                break
            series.add(t, q, qd, tau, np.array(ctl.last_qdd, dtype=float))
            if effort is not None:
                for joint in map(int, np.flatnonzero(np.abs(tau) > effort)):
                    violations.setdefault(joint, t)
            crossing = _cap_crossing(series, speed_cap, torque_cap)
            if crossing is not None:
                stop_time, reason = crossing
                break
            if k == total:
                break
            data.qfrc_applied[:] = 0.0
            data.qfrc_applied[dof_index] = tau
            for _ in range(substeps):
                mujoco.mj_step(model, data)
            steps += substeps
            bad = _warning(mujoco, data)
            if bad is not None:
                reason = f"MuJoCo reported {bad} near t={t + period:.6g} s"
                break
            bar.update(period)
    finally:
        bar.close()
    if reason is not None:
        status = "diverged"
    if status == "diverged" and violations and stop_time is not None:
        violations = {joint: when for joint, when in violations.items() if when <= stop_time}
    t_all = np.asarray(series.t)
    grid = np.linspace(0.0, duration, int(samples))
    end = stop_time if stop_time is not None else float(t_all[-1])
    grid = grid[grid <= end + 1e-12]
    if stop_time is not None and (grid.size == 0 or grid[-1] < stop_time):
        grid = np.append(grid, stop_time)
    q_all, qd_all = np.asarray(series.q), np.asarray(series.qd)
    q_grid, qd_grid = _interpolate(grid, t_all, q_all), _interpolate(grid, t_all, qd_all)
    held = np.clip(np.floor(grid * rate + 1e-6).astype(int), 0, t_all.size - 1)
    torque = np.asarray(series.tau)[held]
    qdd = np.asarray(series.qdd)[held]
    if stop_time is not None:  # the stopping sample: torque interpolated like the state, so caps read exactly
        torque[-1] = _interpolate(np.array([stop_time]), t_all, np.asarray(series.tau))[0]
    arc = _interpolate(grid, t_all, _arc_length(arm, t_all, q_all, qd_all)[:, None])[:, 0]
    error = np.array([np.linalg.norm(arm.task_error(qi, commanded(ti)[0])) for ti, qi in zip(grid, q_grid)])
    return SimulationResult(
        scheme=ctl.name, status=status, reason=reason, t=grid, q=q_grid, qd=qd_grid, qdd=qdd, torque=torque,
        speed=np.linalg.norm(qd_grid, axis=1), torque_norm=np.linalg.norm(torque, axis=1), task_error=error,
        arc_length=arc,
        torque_limit_violations=tuple(TorqueLimitViolation(float(when), joint) for joint, when in
                                      sorted(violations.items(), key=lambda item: (item[1], item[0]))),
        steps=steps, evaluations=evaluations, engine="mujoco",
    )


def _check_start(qd: Array, tau: Array, speed_cap: float, torque_cap: float) -> None:
    if np.linalg.norm(qd) > speed_cap:
        raise InvalidInputError(
            f"the initial joint speed {np.linalg.norm(qd):.6g} rad/s is above speed_cap={speed_cap:g}; raise the cap")
    if np.linalg.norm(tau) > torque_cap:
        raise InvalidInputError(
            f"the initial torque norm {np.linalg.norm(tau):.6g} N m is above torque_cap={torque_cap:g}; raise the cap")


def _cap_crossing(series: _Series, speed_cap: float, torque_cap: float) -> tuple[float, str] | None:
    """The earliest cap crossing between the last two control samples (linear interpolation), if any."""
    if len(series.t) < 2:
        return None
    t0, t1 = series.t[-2], series.t[-1]
    found = []
    for values, cap, what, unit in ((series.qd, speed_cap, "speed", "rad/s"), (series.tau, torque_cap, "torque", "N m")):
        before, after = float(np.linalg.norm(values[-2])), float(np.linalg.norm(values[-1]))
        if after > cap:
            when = t0 + (t1 - t0) * (cap - before) / (after - before) if after > before else t1
            found.append((when, f"{what} cap {cap:g} {unit} passed at t={when:.6g} s"))
    return min(found) if found else None


def _warning(mujoco: Any, data: Any) -> str | None:
    for kind, text in ((mujoco.mjtWarning.mjWARN_BADQACC, "a bad acceleration"),
                       (mujoco.mjtWarning.mjWARN_BADQVEL, "a bad velocity"),
                       (mujoco.mjtWarning.mjWARN_BADQPOS, "a bad position")):
        if data.warning[int(kind)].number > 0:
            return text
    return None


def _interpolate(grid: Array, t: Array, values: Array) -> Array:
    if t.size == 1:
        return np.repeat(values[:1], grid.size, axis=0)
    return np.column_stack([np.interp(grid, t, values[:, j]) for j in range(values.shape[1])])


def _arc_length(arm: Any, t: Array, q: Array, qd: Array) -> Array:
    """``sigma(t)``: trapezoid of ``u(q) . qd`` (r = 1) or of ``|qd|``, over the control samples, rad."""
    if arm.n - arm.m == 1:
        try:
            rate = np.array([oriented_null_vector(arm.jacobian(qi)) @ vi for qi, vi in zip(q, qd)])
        except SelfMotionError:  # a singular sample: fall back to the path length
            rate = np.linalg.norm(qd, axis=1)
    else:
        rate = np.linalg.norm(qd, axis=1)
    if t.size == 1:
        return np.zeros(1)
    from scipy.integrate import cumulative_trapezoid

    return np.asarray(cumulative_trapezoid(rate, t, initial=0.0), dtype=float)

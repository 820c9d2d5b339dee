"""The MuJoCo engine of :func:`selfmotion.simulation.run.simulate` (``engine="mujoco"``): a sampled-data control loop.

MuJoCo integrates the arm (:mod:`~selfmotion.engines.mujoco_model`: the same URDF
Pinocchio reads, RK4); the controller (:func:`selfmotion.controllers.controller`, computed on
the arm's own model) reads the measured ``(q, qd)`` every control period
``1 / control_rate`` and its torque is applied as the generalized force
``qfrc_applied``, held constant until the next update (zero-order hold). The
physics step is the control period divided by ``physics_substeps``.

The result is a :class:`~selfmotion.simulation.result.SimulationResult` like the
built-in engine's: series on the regular output grid (``q``, ``qd`` interpolated
linearly between control samples, exact where the grid falls on them; ``torque``
and ``qdd`` the held values), ``engine="mujoco"``, ``steps`` the physics steps and
``evaluations`` the control updates. A run stops as ``diverged``, keeping its
series, when ``|qd|`` or ``|tau|`` passes its cap (crossing time interpolated
between control samples), when the controller fails (a singular Jacobian), or
when MuJoCo reports a bad state (non-finite or huge accelerations). Ctrl-C
(KeyboardInterrupt) ends it as ``interrupted`` with the series reached so far.

Every sample is labelled with the time MuJoCo reached: a ``duration`` that is not a
whole number of control periods ends on a shortened last period (timestep scaled
down for it), never on an extra whole period labelled ``duration``. The record
is preallocated (:data:`BYTES_PER_UPDATE_AND_JOINT`); a run that cannot fit in
memory is refused before it starts.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np
from numpy.typing import ArrayLike

from ..errors import InvalidInputError, SelfMotionError
from ..kinematics.linalg import SINGULARITY_TOLERANCE, oriented_null_vector
from ..kinematics.linalg_kernels import factor_jacobians
from .._progress import time_progress_bar
from ..simulation.result import DEFAULT_TASK_TOLERANCE, SimulationResult, TorqueLimitViolation, task_error_parts
from ..validation import as_positive, as_vector, check_memory
from .choice import DEFAULT_SUBSTEPS  # noqa: F401 - default physics steps per control period, re-exported
from .loop_kernels import ABOVE_EFFORT, NOT_FINITE, RECORDED, finite_state, record_update
from .mujoco_model import Array, build_mujoco_arm
from ..robots.base import Arm


#: Bytes kept per control update and joint (t, q, qd, tau, qdd and the arc-length rate: about 4 n + 3 floats,
#: with a copy of each while the output grid is formed).
BYTES_PER_UPDATE_AND_JOINT = 2 * 8 * 4


def control_updates(duration: float, control_rate: float) -> int:
    """Control updates of a run: one per period started, plus the one at the end (the last period may be partial)."""
    return max(1, int(math.ceil(duration * control_rate - 1e-9))) + 1


def check_memory_of_run(n: int, duration: float, control_rate: float) -> None:
    """Refuse up front a run whose control-rate record would not fit in memory (any ``--allow-long``)."""
    updates = control_updates(duration, control_rate)
    check_memory(float(updates) * BYTES_PER_UPDATE_AND_JOINT * (n + 1),
                 f"a MuJoCo run of {duration:g} s at {control_rate:g} Hz ({updates:.3g} control updates)",
                 "give a shorter --duration or a lower --control-rate")


class _Series:
    """The control-rate record (preallocated): times, states, held torques and the controller's qdd."""

    def __init__(self, size: int, n: int) -> None:
        self.size = 0
        self._t = np.empty(size)
        self._rows = {name: np.empty((size, n)) for name in ("q", "qd", "tau", "qdd")}
        self.times = self._t
        self.rows = tuple(self._rows[name] for name in ("q", "qd", "tau", "qdd"))  # record_update's order

    def add(self, t: float, q: Array, qd: Array, tau: Array, qdd: Array) -> None:
        index = self.size
        self._t[index] = t
        for name, value in (("q", q), ("qd", qd), ("tau", tau), ("qdd", qdd)):
            self._rows[name][index] = value
        self.size = index + 1  # last: an interrupted add leaves the record whole

    @property
    def t(self) -> Array:
        return self._t[:self.size]

    def _kept(self, name: str) -> Array:
        return self._rows[name][:self.size]

    q = property(lambda self: self._kept("q"))
    qd = property(lambda self: self._kept("qd"))
    tau = property(lambda self: self._kept("tau"))
    qdd = property(lambda self: self._kept("qdd"))


#: RK4's stability limit on the negative real axis: ``|1 + z + z^2/2 + z^3/6 + z^4/24| <= 1`` for ``z`` in
#: ``[-2.785, 0]``. A joint's own viscous damping decays at a rate up to ``max eig(H^-1 diag(b))`` (1/s): a
#: light link with a URDF's damping (TIAGo's wrist: 1 N m s/rad on 0.04 kg m^2) needs ``timestep <= 2.785 / rate``.
RK4_REAL_LIMIT = 2.785


def damping_rate(inertia: Array, damping: Array) -> float:
    """The fastest decay rate of the joints' own damping ``b`` (n,) with inertia ``H`` (n, n): ``max eig(H^-1 diag(b))``,
    1/s (0 without damping)."""
    b = np.asarray(damping, dtype=float)
    if not np.any(b > 0):
        return 0.0
    return float(np.max(np.linalg.eigvals(np.linalg.solve(np.asarray(inertia, dtype=float), np.diag(b))).real))


def damping_substeps(rate_of_damping: float, control_rate: float, margin: float = 1.0) -> int:
    """The fewest physics steps per control period at which RK4 integrates a damping decaying at
    ``rate_of_damping`` (1/s) stably, with ``rate * timestep <= RK4_REAL_LIMIT / margin``."""
    return max(1, math.ceil(rate_of_damping * margin / (RK4_REAL_LIMIT * float(control_rate)) - 1e-12))


def _check_damping_step(name: str, model: Any, data: Any, dofs: Any, substeps: int, control_rate: float) -> None:
    """Refuse a timestep at which MuJoCo's RK4 cannot integrate the plant's own joint damping at the start: the
    run would 'diverge' in a few steps from the integrator alone, which would read as an unstable controller."""
    import mujoco

    full = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, full)  # MuJoCo 4: (model, data, dst)
    rate = damping_rate(full[np.ix_(dofs, dofs)], model.dof_damping[dofs])
    needed = damping_substeps(rate, control_rate)
    if substeps < needed:
        raise InvalidInputError(
            f"physics_substeps {substeps} (timestep {1.0 / (control_rate * substeps):.3g} s) is too coarse for MuJoCo's "
            f"RK4 to integrate {name}'s own joint damping at q0 (decay rate {rate:.4g} 1/s: stable below "
            f"{RK4_REAL_LIMIT / rate:.3g} s); use physics_substeps >= {needed} (or keep_damping=False)")


def simulate_mujoco(arm: Arm, q0: ArrayLike, qd0: ArrayLike, ctl: Any, duration: float, *,
                    control_rate: float = 1000.0, physics_substeps: int = DEFAULT_SUBSTEPS,
                    speed_cap: float = 100.0, torque_cap: float = 1e6, samples: int = 501,
                    progress: bool | None = False, commanded: Callable[[float], tuple[Any, Array, Array]] | None = None,
                    keep_damping: bool = True, feedback_gains: tuple[Array, Array] | None = None,
                    task_tolerance: tuple[float, float] = DEFAULT_TASK_TOLERANCE) -> Any:
    """Run ``ctl`` on MuJoCo's model of ``arm`` from ``(q0, qd0)`` for ``duration`` s (see the module docstring).

    Args:
        arm: the arm (a PlanarArm or a UrdfArm); ``ctl.arm`` is the controller's model of it.
        q0: initial joints (n,), rad.
        qd0: initial joint velocities (n,), rad/s.
        ctl: a controller step object (:func:`selfmotion.controllers.controller`).
        duration: simulated time, s. When it is not a whole number of control
            periods the last period is shortened so that the run ends at ``duration``.
        control_rate: control updates per second, Hz.
        physics_substeps: MuJoCo steps per control period (timestep = 1 / (rate * substeps)).
        speed_cap: divergence cap on ``|qd|``, rad/s.
        torque_cap: divergence cap on ``|tau|``, N m.
        samples: points of the regular output grid.
        progress: tqdm bar over simulated time.
        commanded: ``t -> (x, xd, xdd)`` for the reported task error (default: hold ``x(q0)``).
        keep_damping: keep the URDF's joint damping in MuJoCo's model.
        feedback_gains: the controller's task feedback, recorded in the result.
        task_tolerance: ``(m, rad)`` past which the result flags a drifting tip.
    """
    import mujoco

    q0, qd0 = as_vector(q0, arm.n, "q0"), as_vector(qd0, arm.n, "qd0")
    duration = as_positive(duration, "duration")
    rate = as_positive(control_rate, "control_rate")
    if int(physics_substeps) < 1:
        raise InvalidInputError(f"physics_substeps must be a positive integer, got {physics_substeps!r}")
    substeps = int(physics_substeps)
    check_memory_of_run(arm.n, duration, rate)
    built = build_mujoco_arm(arm, keep_damping=keep_damping)
    model, qpos_index, dof_index = built.model, built.qpos_index, built.dof_index
    period = 1.0 / rate
    model.opt.timestep = period / substeps
    data = mujoco.MjData(model)
    data.qpos[qpos_index], data.qvel[dof_index] = q0, qd0
    mujoco.mj_forward(model, data)
    _check_damping_step(arm.name, model, data, dof_index, substeps, rate)
    if commanded is None:
        hold, still = arm.task(q0), np.zeros(arm.m)
        commanded = lambda t: (hold, still, still)  # noqa: E731
    effort = arm.limits.effort
    violations: dict[int, float] = {}
    total = control_updates(duration, rate) - 1  # periods; the last one ends at duration, shortened if need be
    last_period = duration - (total - 1) * period
    series = _Series(total + 1, arm.n)
    status, reason, steps, evaluations = "completed", None, 0, 0
    bar = time_progress_bar(float(duration), progress)
    stop_time: float | None = None
    warnings = _warning_stats(mujoco, data)  # live views: read every cycle without a lookup
    qpos_read, dof_read = _slice_if_contiguous(qpos_index), _slice_if_contiguous(dof_index)  # a slice is cheaper
    caps = _Caps(speed_cap, torque_cap)
    # MuJoCo's arrays are fixed views into data: looked up once. qfrc_applied is only written here, so zeroed once.
    qpos, qvel, applied, step = data.qpos, data.qvel, data.qfrc_applied, mujoco.mj_step
    applied[:] = 0.0
    limits = np.full(arm.n, np.inf) if effort is None else np.asarray(effort, dtype=float)
    Q, QD, TAU, QDD = series.rows
    try:
        for k in range(total + 1):
            t = k * period if k < total else duration  # the time MuJoCo has reached
            q, qd = qpos[qpos_read].copy(), qvel[dof_read].copy()
            if not finite_state(q, qd):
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
            qdd = ctl.last_qdd
            if tau.shape == (arm.n,) and type(qdd) is np.ndarray and qdd.dtype == np.float64 and qdd.shape == tau.shape:
                recorded = record_update(series.size, t, q, qd, tau, qdd, series.times, Q, QD, TAU, QDD, limits)
                if recorded == NOT_FINITE:
                    reason = f"non-finite torque at t={t:.6g} s"
                    break
                series.size += 1
            else:  # a controller's torque or qdd of another type or shape: NumPy broadcasting decides, as ever
                if not math.isfinite(tau.sum()):
                    reason = f"non-finite torque at t={t:.6g} s"
                    break
                series.add(t, q, qd, tau, qdd)
                recorded = ABOVE_EFFORT if (np.abs(tau) > limits).any() else RECORDED
            if recorded == ABOVE_EFFORT:
                for joint in map(int, np.flatnonzero(np.abs(tau) > limits)):
                    violations.setdefault(joint, t)
            crossing = caps.crossing(t, qd, tau)
            if crossing is not None:
                stop_time, reason = crossing
                break
            if k == total:
                break
            span = period if k < total - 1 else last_period
            if span != period:  # only the shortened last period changes the timestep set above
                model.opt.timestep = span / substeps
            applied[dof_read] = tau
            for _ in range(substeps):
                step(model, data)
            steps += substeps
            bad = _warning(warnings)
            if bad is not None:
                reason = f"MuJoCo reported {bad} near t={t + span:.6g} s"
                break
            bar.update(span)
    except KeyboardInterrupt:
        if series.size == 0:
            raise
        status, reason = "interrupted", f"interrupted (Ctrl-C) at t={series.t[-1]:.6g} s"
    finally:
        bar.close()
    if reason is not None and status == "completed":
        status = "diverged"
    if status == "diverged" and violations and stop_time is not None:
        violations = {joint: when for joint, when in violations.items() if when <= stop_time}
    t_all = series.t
    end = stop_time if stop_time is not None else float(t_all[-1])
    grid = np.linspace(0.0, duration, int(samples))
    grid = grid[grid <= end + 1e-12]
    if status != "completed" and (grid.size == 0 or grid[-1] < end - 1e-12):  # a partial run ends where it stopped
        grid = np.append(grid, end)
    q_all, qd_all, tau_all = series.q, series.qd, series.tau
    q_grid, qd_grid = _interpolate(grid, t_all, q_all), _interpolate(grid, t_all, qd_all)
    # The update in force at each grid time (a grid time on a control sample reads that sample's own update).
    held = np.clip(np.searchsorted(t_all, grid + 1e-9 * period, side="right") - 1, 0, t_all.size - 1)
    torque, qdd = tau_all[held], series.qdd[held]
    if stop_time is not None:  # the stopping sample: torque interpolated like the state, so caps read exactly
        torque[-1] = _interpolate(np.array([stop_time]), t_all, tau_all)[0]
    arc = _interpolate(grid, t_all, _arc_length(arm, t_all, q_all, qd_all)[:, None])[:, 0]
    errors = np.array([arm.task_error(qi, commanded(ti)[0]) for ti, qi in zip(grid, q_grid)], dtype=float)
    errors = errors.reshape(grid.size, arm.m)
    position_error, orientation_error = task_error_parts(arm, errors)
    return SimulationResult(
        scheme=ctl.name, status=status, reason=reason, t=grid, q=q_grid, qd=qd_grid, qdd=qdd, torque=torque,
        speed=np.linalg.norm(qd_grid, axis=1), torque_norm=np.linalg.norm(torque, axis=1),
        task_error=np.linalg.norm(errors, axis=1), arc_length=arc,
        torque_limit_violations=tuple(TorqueLimitViolation(float(when), joint) for joint, when in
                                      sorted(violations.items(), key=lambda item: (item[1], item[0]))),
        steps=steps, evaluations=evaluations, engine="mujoco", position_error=position_error,
        orientation_error=orientation_error, feedback_gains=feedback_gains, task_tolerance=task_tolerance,
        controller=ctl,
    )


def _check_start(qd: Array, tau: Array, speed_cap: float, torque_cap: float) -> None:
    if np.linalg.norm(qd) > speed_cap:
        raise InvalidInputError(
            f"the initial joint speed {np.linalg.norm(qd):.6g} rad/s is above speed_cap={speed_cap:g}; raise the cap")
    if np.linalg.norm(tau) > torque_cap:
        raise InvalidInputError(
            f"the initial torque norm {np.linalg.norm(tau):.6g} N m is above torque_cap={torque_cap:g}; raise the cap")


def _slice_if_contiguous(index: Array) -> slice | Array:
    """``index`` as the equal slice where it is a run of consecutive addresses (reads a view, not a gather)."""
    if index.size and np.array_equal(index, np.arange(index[0], index[0] + index.size)):
        return slice(int(index[0]), int(index[0]) + index.size)
    return index


class _Caps:
    """The earliest cap crossing between the last two control samples (linear interpolation), if any.

    Keeps the norms of the previous sample, so each cycle computes two norms (``sqrt(v . v)``, as
    ``numpy.linalg.norm`` of a vector does).
    """

    def __init__(self, speed_cap: float, torque_cap: float) -> None:
        self.caps = ((speed_cap, "speed", "rad/s"), (torque_cap, "torque", "N m"))
        self.previous: tuple[float, float, float] | None = None

    def crossing(self, t: float, qd: Array, tau: Array) -> tuple[float, str] | None:
        now = (t, math.sqrt(float(qd.dot(qd))), math.sqrt(float(tau.dot(tau))))
        previous, self.previous = self.previous, now
        if previous is None:
            return None
        t0, t1 = previous[0], t
        found = []
        for (cap, what, unit), before, after in zip(self.caps, previous[1:], now[1:]):
            if after > cap:
                when = t0 + (t1 - t0) * (cap - before) / (after - before) if after > before else t1
                found.append((when, f"{what} cap {cap:g} {unit} passed at t={when:.6g} s"))
        return min(found) if found else None


_WARNINGS = (("mjWARN_BADQACC", "a bad acceleration"), ("mjWARN_BADQVEL", "a bad velocity"),
             ("mjWARN_BADQPOS", "a bad position"))


def _warning_stats(mujoco: Any, data: Any) -> list[tuple[Any, str]]:
    """MuJoCo's warning counters of a bad state, as live views into ``data`` with their description."""
    return [(data.warning[int(getattr(mujoco.mjtWarning, kind))], text) for kind, text in _WARNINGS]


def _warning(stats: list[tuple[Any, str]]) -> str | None:
    for stat, text in stats:
        if stat.number > 0:
            return text
    return None


def _interpolate(grid: Array, t: Array, values: Array) -> Array:
    if t.size == 1:
        return np.repeat(values[:1], grid.size, axis=0)
    return np.column_stack([np.interp(grid, t, values[:, j]) for j in range(values.shape[1])])


#: The compiled factorization's singularity measure above which the arc length takes its null vector (a margin
#: over the SVD's tolerance: the two measures agree to rounding, so the SVD decides every sample near it).
_CLEARLY_REGULAR = SINGULARITY_TOLERANCE * (1.0 + 1e-6)


def _arc_length(arm: Arm, t: Array, q: Array, qd: Array) -> Array:
    """``sigma(t)``: trapezoid of ``u(q) . qd`` (r = 1) or of ``|qd|``, over the control samples, rad."""
    if arm.n - arm.m == 1:
        jacobians = np.array([arm.jacobian(qi) for qi in q]).reshape(len(q), arm.m, arm.n)
        # The compiled QR's u (oriented as the SVD's, det([u^T; J]) > 0) where every sample is clearly regular;
        # near the tolerance, or where the rotations did not converge (NaN), the SVD decides as before.
        _, null_vectors, measure = factor_jacobians(np.ascontiguousarray(jacobians))
        if bool(np.all(measure > _CLEARLY_REGULAR)):
            rate = np.einsum("kn,kn->k", null_vectors, qd)
        else:
            try:  # one batched SVD over the samples' Jacobians
                rate = np.einsum("kn,kn->k", oriented_null_vector(jacobians), qd)
            except SelfMotionError:  # a singular sample: fall back to the path length
                rate = np.linalg.norm(qd, axis=1)
    else:
        rate = np.linalg.norm(qd, axis=1)
    if t.size == 1:
        return np.zeros(1)
    from scipy.integrate import cumulative_trapezoid

    return np.asarray(cumulative_trapezoid(rate, t, initial=0.0), dtype=float)

"""The built-in engine of :func:`selfmotion.simulation.run.simulate`: the closed loop stepped as an ODE.

The state is ``y = (q, qd, sigma)``; its rate is ``(qd, qdd, dsigma/dt)`` with ``qdd``
the controller's (``tau = H qdd + c + g``, (7)) and ``dsigma/dt = u(q) . qd`` (r = 1)
or ``|qd|``. A SciPy integrator is stepped here (not through ``solve_ivp``) so that
caps act as terminal events located on each step's dense output, torque-limit
exceedances are timed the same way, and a run that stops early (a cap, a failure,
Ctrl-C) keeps its partial series.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, NamedTuple

import numpy as np
from scipy import optimize

from .._progress import time_progress_bar
from ..controllers import Controller
from ..errors import SelfMotionError
from ..kinematics.linalg import oriented_null_vector
from ..robots.base import Arm
from ..typing import Array


class _Stop(Exception):
    """Raised inside the loop to end a run as diverged (carries the reason)."""


class Sample(NamedTuple):
    """What the controller chose at one state: ``qdd`` (rad/s^2) and ``tau`` (N m)."""

    acceleration: Array
    torque: Array


@dataclass(eq=False)
class ClosedLoop:
    """The closed-loop model: state ``y = (q, qd, sigma)``, its rate, and the per-step checks."""

    arm: Arm
    controller: Controller
    commanded: Callable[[float], tuple[Any, Array, Array]]
    speed_cap: float
    torque_cap: float
    violations: dict[int, float] = field(default_factory=dict)  # joint -> first exceedance time, s

    @property
    def signed_arc(self) -> bool:
        return self.arm.n - self.arm.m == 1

    @property
    def effort(self) -> Array | None:
        return self.arm.limits.effort

    def solve(self, t: float, y: Array) -> "Sample":
        n = self.arm.n
        torque = self.controller.step(y[:n], y[n:2 * n], t)
        return Sample(self.controller.last_qdd, torque)

    def rate(self, t: float, y: Array) -> Array:
        n = self.arm.n
        q, qd = y[:n], y[n:2 * n]
        arc = oriented_null_vector(self.arm.jacobian(q)) @ qd if self.signed_arc else np.linalg.norm(qd)
        return np.concatenate([qd, self.solve(t, y).acceleration, [arc]])

    def check_step(self, dense: Any, t_old: float, t_new: float, y_new: Array) -> tuple[float, str | None]:
        """Caps (terminal events) and first torque-limit exceedances in one accepted step.

        Returns the time the series continues to (``t_new``, the earliest cap
        crossing, or ``t_old`` if the new state has no finite torque) and the
        stop reason (``None``: go on). Crossings are located on the step's dense output.
        """
        n = self.arm.n

        def torque(s: float) -> Array:
            return self.solve(s, dense(s)).torque

        tau_new = self.solve(t_new, y_new).torque
        if not np.all(np.isfinite(tau_new)):
            return t_old, f"non-finite torque at t={t_new:.6g} s"
        crossings = []
        if np.linalg.norm(y_new[n:2 * n]) > self.speed_cap:
            when = _crossing(lambda s: float(np.linalg.norm(dense(s)[n:2 * n])) - self.speed_cap, t_old, t_new)
            crossings.append((when, f"speed cap {self.speed_cap:g} rad/s passed at t={when:.6g} s"))
        if np.linalg.norm(tau_new) > self.torque_cap:
            when = _crossing(lambda s: float(np.linalg.norm(torque(s))) - self.torque_cap, t_old, t_new)
            crossings.append((when, f"torque cap {self.torque_cap:g} N m passed at t={when:.6g} s"))
        stop_time, stop_reason = min(crossings) if crossings else (t_new, None)
        effort = self.effort
        if effort is not None:
            for joint in map(int, np.flatnonzero(np.abs(tau_new) > effort)):
                if joint not in self.violations:
                    when = _crossing(lambda s: abs(torque(s)[joint]) - effort[joint], t_old, t_new)
                    if when <= stop_time:
                        self.violations[joint] = when
        return stop_time, stop_reason


def integrate_loop(loop: ClosedLoop, solver: Any, grid: Array, progress: bool | None) -> tuple[Array, Array, str, str | None, int]:
    """Step ``solver`` to the end (or a stop); returns the samples ``t``, ``y``, status, reason, steps.

    The samples are the ``grid`` times reached; a run that stops early (diverged,
    failed or interrupted) also keeps every step of the solver up to the stop,
    so that a stop between two grid times (a long ``duration`` with few
    samples) still shows how it came about.
    """
    kept_t: list[float] = [float(solver.t)]
    kept_y: list[Array] = [solver.y.copy()]
    solver_steps: list[tuple[float, Array]] = []  # every accepted step, merged in if the run stops early
    status, reason, steps = "completed", None, 0
    bar = time_progress_bar(float(grid[-1]), progress)

    try:
        while solver.status == "running":
            t_old = solver.t
            try:
                message = solver.step()
            except (SelfMotionError, np.linalg.LinAlgError, ValueError, FloatingPointError) as exc:
                raise _Stop(f"the scheme failed near t={t_old:.6g} s: {exc}") from exc
            if solver.status == "failed":
                raise _Stop(f"integrator failed at t={solver.t:.6g} s: {message}")
            steps += 1
            t_new, y_new = solver.t, solver.y
            if not np.all(np.isfinite(y_new)):
                raise _Stop(f"non-finite state at t={t_new:.6g} s")
            dense = solver.dense_output()
            try:
                stop_time, stop_reason = loop.check_step(dense, t_old, t_new, y_new)
            except (SelfMotionError, np.linalg.LinAlgError, ValueError, FloatingPointError) as exc:
                raise _Stop(f"the scheme failed near t={t_new:.6g} s: {exc}") from exc
            for time in grid[(grid > kept_t[-1]) & (grid <= stop_time)]:
                kept_t.append(float(time))
                kept_y.append(dense(time))
            if stop_reason is not None and stop_time > kept_t[-1]:  # a diverged series ends at its stop time
                kept_t.append(float(stop_time))
                kept_y.append(dense(stop_time))
            if stop_reason is None:
                solver_steps.append((float(t_new), y_new.copy()))
            bar.update(t_new - t_old)
            if stop_reason is not None:
                raise _Stop(stop_reason)
    except _Stop as stop:
        status, reason = "diverged", str(stop)
    except KeyboardInterrupt:
        last = max(kept_t[-1], solver_steps[-1][0] if solver_steps else 0.0)
        status, reason = "interrupted", f"interrupted (Ctrl-C) at t={last:.6g} s"
    finally:
        bar.close()
    if status != "completed":
        on_grid = set(kept_t)
        # Every recorded step is before the stop (the step that crosses a cap is not recorded).
        extra = [(time, state) for time, state in solver_steps if time not in on_grid]
        if extra:
            merged = sorted(list(zip(kept_t, kept_y)) + extra, key=lambda item: item[0])
            kept_t, kept_y = [time for time, _ in merged], [state for _, state in merged]
    return np.asarray(kept_t), np.asarray(kept_y), status, reason, steps


def _crossing(function: Callable[[float], float], lower: float, upper: float) -> float:
    """The first root of ``function`` in ``[lower, upper]`` (negative at ``lower``, positive at ``upper``)."""
    if function(lower) >= 0.0:
        return float(lower)
    return float(optimize.brentq(function, lower, upper, xtol=1e-12, rtol=4 * np.finfo(float).eps))

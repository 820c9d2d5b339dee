"""Running a time-optimal profile on the arm's dynamics with feed-forward (computed) torque.

The check of a :class:`~selfmotion.fastest.FastestSelfMotion` that needs no
trust in the TOPP: the torque computed by inverse dynamics (7) along the
profile's reference motion, ``tau_ff(t) = H(q_r) qdd_r + c(q_r, qd_r) + g(q_r)``
with ``q_r = q(s(t))``, ``qd_r = q'(s) s_dot``, ``qdd_r = q'(s) s_ddot + q''(s) s_dot^2``
(``s(t)`` quadratic on each grid interval, the path of
:mod:`selfmotion.fastest.path`), is applied open loop to the forward dynamics
``qdd = H(q)^-1 (tau_ff(t) + tau_fb - c(q, qd) - g(q))``, integrated by the same
DOP853 integrator as :func:`simulate` one grid interval at a time
(the path acceleration jumps between intervals). At the grid points
``tau_ff`` equals the profile's torque. An optional computed-torque feedback
``tau_fb = H(q) (Kp (q_r - q) + Kd (qd_r - qd))`` corrects drift; by default it
is off, so the run shows whether the torques alone keep the tip still.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from ..errors import InvalidInputError
from ..robots.base import Arm, wrap_angles
from .result import FastestSelfMotion
from ..typing import Array



@dataclass(frozen=True, eq=False)
class ComputedTorqueRun:
    """An executed profile, sampled at the profile's grid times.

    Attributes:
        t: times (N+1,), s (the profile's).
        q: simulated configurations (N+1, n), rad.
        qd: simulated joint velocities (N+1, n), rad/s.
        torque: torque applied at each sample (N+1, n), N m: at the start of the interval that
            begins there (the last sample: at the end of the last interval), as in the profile.
        task_error: ``|task_error(q, target)|`` (N+1,): how far the tip has moved (m).
        tracking_error: ``|q - q_profile|`` (N+1,), rad.
        arrival_error: distance of the final configuration from the profile's end
            (revolute joints modulo 2 pi), rad.
        arrival_time: the time of the final sample, s (the profile's predicted time).
    """

    t: Array
    q: Array
    qd: Array
    torque: Array
    task_error: Array
    tracking_error: Array
    arrival_error: float
    arrival_time: float

    @property
    def max_task_error(self) -> float:
        """Largest tip displacement over the run."""
        return float(np.max(self.task_error))


def execute_computed_torque(arm: Arm, motion: FastestSelfMotion, feedback_gains: tuple[float, float] | None = None,
                            rtol: float = 1e-10, atol: float = 1e-10) -> ComputedTorqueRun:
    """Integrate the arm's forward dynamics under the profile's feed-forward torque (see the module doc).

    Args:
        arm: the arm the motion was computed for.
        motion: the result of :func:`~selfmotion.fastest.fastest_self_motion`.
        feedback_gains: ``(Kp, Kd)`` (1/s^2, 1/s) of the computed-torque feedback; default none.
        rtol: relative tolerance of the integrator.
        atol: absolute tolerance of the integrator.
    """
    gains = (0.0, 0.0) if feedback_gains is None else tuple(float(k) for k in feedback_gains)
    if len(gains) != 2 or not all(np.isfinite(k) and k >= 0.0 for k in gains):
        raise InvalidInputError(f"feedback_gains must be two non-negative numbers (Kp 1/s^2, Kd 1/s), got {feedback_gains!r}")
    kp, kd = gains
    n, path = arm.n, motion.path

    def reference(i: int, tau: float) -> tuple[Array, Array, Array]:
        speed = motion.speed[i] + motion.acceleration[i] * tau
        s = motion.travelled[i] + motion.speed[i] * tau + 0.5 * motion.acceleration[i] * tau**2
        tangent, curvature = path(s, 1), path(s, 2)
        return path(s), tangent * speed, tangent * motion.acceleration[i] + curvature * speed**2

    def feed_forward(q: Array, qd: Array, qdd: Array) -> Array:
        return arm.inertia(q) @ qdd + arm.coriolis(q, qd) + arm.gravity(q)

    def applied(i: int, tau: float, y: Array) -> Array:
        q_r, qd_r, qdd_r = reference(i, tau)
        torque = feed_forward(q_r, qd_r, qdd_r)
        if kp or kd:
            torque = torque + arm.inertia(y[:n]) @ (kp * (q_r - y[:n]) + kd * (qd_r - y[n:]))
        return torque

    y = np.concatenate([motion.q[0], motion.qd[0]])
    states, torques = [y], []
    for i in range(motion.samples - 1):
        torques.append(applied(i, 0.0, y))  # the torque at a sample is the one of the interval it starts
        t0 = motion.t[i]

        def rate(time: float, state: Array, i: int = i, t0: float = t0) -> Array:
            q, qd = state[:n], state[n:]
            torque = applied(i, time - t0, state)
            qdd = np.linalg.solve(arm.inertia(q), torque - arm.coriolis(q, qd) - arm.gravity(q))
            return np.concatenate([qd, qdd])

        span = motion.t[i + 1] - t0
        solution = solve_ivp(rate, (t0, t0 + span), y, method="DOP853", rtol=rtol, atol=atol)
        if not solution.success:
            raise RuntimeError(f"the integrator failed on interval {i}: {solution.message}")
        y = solution.y[:, -1]
        states.append(y)
    torques.append(applied(motion.samples - 2, motion.t[-1] - motion.t[-2], y))
    trajectory = np.array(states)
    q, qd = trajectory[:, :n], trajectory[:, n:]
    tip = np.array([np.linalg.norm(arm.task_error(row, motion.target)) for row in q])
    arrival = float(np.linalg.norm(wrap_angles(q[-1] - motion.q[-1], arm.revolute)))
    return ComputedTorqueRun(t=motion.t.copy(), q=q, qd=qd, torque=np.array(torques), task_error=tip,
                             tracking_error=np.linalg.norm(q - motion.q, axis=1), arrival_error=arrival,
                             arrival_time=float(motion.t[-1]))

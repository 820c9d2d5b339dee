"""The paper's acceleration-level schemes as torque controllers (computed torque with task feedback).

At every step the commanded task acceleration is

    xdd_cmd = xdd + Kd (xd - J qd) + Kp e,      e = task_error(q, x)   (target minus current)

(``Kp``, ``Kd`` in 1/s^2 and 1/s; none by default: pure feedforward, the
paper's Section IV), the scheme picks ``qdd`` with ``J qdd + Jdot qd = xdd_cmd``
(5), and the torque is the computed torque ``tau = H qdd + c + g`` (7):

* ``pseudoinverse``: ``qdd = J+ (xdd_cmd - Jdot qd)`` ((6), psi = 0; (12) with the tip still);
* ``torque-min``: Hollerbach & Suh (10), ``qdd_H = -[H N N^T]+ tau_bar``;
* ``stabilized``: (10) only where ``qd_H^T qdd_H <= 0`` ((19)/(20)), else ``qdd_H = 0``;
* ``inertia-weighted``: ``qdd = H^-1 J^T (J H^-1 J^T)^-1 (xdd_cmd - Jdot qd)``;
* ``null-space-damping``: (10) plus ``-K (I - J+ J) qd``, ``K = damping`` (1/s).

The numbers are those of :mod:`selfmotion.kinematics.schemes` called with ``xdd_cmd``
(tested to 1e-12); this module computes them without building result objects.
A Jacobian that has lost rank raises :class:`~selfmotion.errors.SingularConfigurationError`.
"""

from __future__ import annotations

import threading

from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike
from scipy.linalg import lapack

from ..errors import InvalidInputError, SingularConfigurationError
from ..kinematics.linalg import RANK_TOLERANCE, torque_minimizing_inverse
from .base import checked_step, Array, TaskReference, cholesky, cholesky_solve, TaskTrajectory, feedback_pair, non_negative
from .law_kernels import LAW_CODES, redundancy_one_step
from .terms import model_terms
from ..robots.base import Arm

_dgeqrf, _dorgqr, _dtrtrs = lapack.dgeqrf, lapack.dorgqr, lapack.dtrtrs
#: Where min |r_ii| / max |r_ii| of the QR of J^T is at or below this, the SVD decides the rank.
_SCREEN = 1e-3

#: The paper's schemes (and the two variants of selfmotion.kinematics.schemes), as torque controllers.
PAPER_SCHEMES: tuple[str, ...] = ("pseudoinverse", "torque-min", "stabilized", "inertia-weighted", "null-space-damping")


class SchemeController:
    """Computed-torque control of one acceleration-level scheme (see the module docstring).

    Args:
        arm: the arm model (its dynamics are the controller's model).
        scheme: one of :data:`PAPER_SCHEMES`.
        task: ``t -> (x, xd, xdd)``; default: hold the tip at its value at the first ``step``.
        target: a fixed task value to hold instead (e.g. a traced curve's target).
        feedback_gains: ``(Kp, Kd)``, 1/s^2 and 1/s, scalars or one per task row; ``None``: none.
        damping: the gain ``K`` of ``null-space-damping``, 1/s.
    """

    def __init__(self, arm: Arm, scheme: str, *, task: TaskTrajectory | None = None, target: Any = None,
                 feedback_gains: Sequence[ArrayLike] | None = None, damping: float = 1.0) -> None:
        if scheme not in PAPER_SCHEMES:
            raise InvalidInputError(f"unknown scheme {scheme!r}; choose one of: {', '.join(PAPER_SCHEMES)}")
        self.name = scheme
        self.arm = arm
        self._step_lock = threading.Lock()
        self.reference = TaskReference(arm, task, target)
        self.gains = feedback_pair(feedback_gains, arm.m)
        self.damping = non_negative(damping, "damping")
        self._homogeneous = {
            "pseudoinverse": self._none, "torque-min": self._torque_min, "stabilized": self._stabilized,
            "inertia-weighted": self._inertia_weighted, "null-space-damping": self._damped,
        }[scheme]
        n = arm.n
        self.last_qdd: Array = np.zeros(n)
        self.last_tau: Array = np.zeros(n)
        self._held = task is None and target is None  # the tip's first value, the reference's own array
        self._eye = np.eye(n)
        self._m = arm.m
        self._padded = np.zeros((n, n), order="F")
        self._moving = task is not None
        self._closed_form = scheme != "inertia-weighted"
        self._terms = model_terms(arm)
        # r = 1 and a closed-form law: the whole step after the model terms is one compiled call.
        self._law = LAW_CODES.get(scheme, -1) if n - arm.m == 1 else -1
        if self._law >= 0:
            self._factors, self._u = np.empty((n + 2, arm.m)), np.empty(n)
            self._kernel_gains = np.zeros((2, arm.m)) if self.gains is None else np.stack(self.gains)
            self._still = np.zeros(arm.m)

    def reset(self) -> None:
        """Forget the held target (and posture): the next ``step`` takes them again."""
        self.reference.reset()

    def command_torque(self) -> Array:
        """The torque of the last ``step`` (N m): a general law names no robot, so what it sends is what the joints feel."""
        return self.last_tau.copy()

    @checked_step
    def step(self, q: Array, qd: Array, t: float) -> Array:
        """Joint torque (n,), N m, for the measured ``q`` (rad), ``qd`` (rad/s) at ``t`` (s); sets ``last_qdd``."""
        J, bias, H, nonlinear = self._terms.update(q, qd)
        x, xd, xdd = self.reference(q, t)
        if self._law >= 0:
            tau = self._compiled_step(q, qd, J, bias, H, nonlinear, x, xd, xdd)
            if tau is not None:
                return tau
        return self._numpy_step(q, qd, J, bias, H, nonlinear, x, xd, xdd)

    def _numpy_step(self, q: Array, qd: Array, J: Array, bias: Array, H: Array, nonlinear: Array, x: Any,
                    xd: Array, xdd: Array) -> Array:
        """Any law and redundancy, in NumPy/LAPACK (also where the compiled step declines)."""
        if self.gains is None:
            required = xdd - bias
        elif self._moving:
            kp, kd = self.gains
            required = xdd + kd * (xd - J @ qd) + kp * self._terms.task_error(q, x, self._held) - bias
        else:  # held still: xd = xdd = 0
            kp, kd = self.gains
            required = kp * self._terms.task_error(q, x, self._held) - kd * (J @ qd) - bias
        particular, N = self._solve(J, required, q)
        if self._closed_form and N.shape[1] == 1:
            qdd, tau = self._redundancy_one(N[:, 0], H, nonlinear, particular, qd)
        else:
            qdd = particular + self._homogeneous(J, N, H, nonlinear, particular, required, qd)
            tau = H @ qdd + nonlinear
        self.last_qdd, self.last_tau = qdd, tau
        return tau

    def _compiled_step(self, q: Array, qd: Array, J: Array, bias: Array, H: Array, nonlinear: Array, x: Any,
                       xd: Array, xdd: Array) -> Array | None:
        """The r = 1 closed-form laws in one call (:func:`selfmotion.controllers.law_kernels.redundancy_one_step`); ``None``
        where ``J`` is near rank loss (``s_min <= 1e-10 s_max``) or the rotations did not converge: the
        NumPy path then decides (and raises for a rank below m)."""
        error = self._still if self.gains is None else self._terms.task_error(q, x, self._held)
        out = np.empty((3, q.shape[0]))
        smallest, largest, sweeps = redundancy_one_step(J, bias, H, nonlinear, qd, error, xd, xdd,
                                                        self._kernel_gains, self._law, self.damping,
                                                        self._factors, self._u, out)
        if not smallest > RANK_TOLERANCE * largest or sweeps < 0:
            return None
        self.last_qdd, self.last_tau = out[0], out[1]
        return out[1]

    def _redundancy_one(self, u: Array, H: Array, nonlinear: Array, particular: Array,
                        qd: Array) -> tuple[Array, Array]:
        """``(qdd, tau)`` for r = 1, ``N = u``: ``qdd = J+ xddbar + a u``, ``tau = tau_bar + a H u``.

        ``tau_bar = H J+ xddbar + c + g``; torque-min (22): ``a = -(Hu . tau_bar) / (Hu . Hu)``;
        stabilized: ``a = 0`` where ``(u . qd) a > 0`` ((19)/(20)); null-space damping: ``a - K (u . qd)``.
        """
        tau_bar = H @ particular + nonlinear
        if self.name == "pseudoinverse":
            return particular, tau_bar
        Hu = H @ u
        a = -float(Hu.dot(tau_bar)) / float(Hu.dot(Hu))
        if self.name == "stabilized":
            if float(u.dot(qd)) * a > 0.0:
                return particular, tau_bar
        elif self.name == "null-space-damping":
            a -= self.damping * float(u.dot(qd))
        return particular + a * u, tau_bar + a * Hu

    def _solve(self, J: Array, required: Array, q: Array) -> tuple[Array, Array]:
        """``(J+ required, N)``: the minimum-norm solution and an orthonormal null-space basis (n, n - m).

        From a QR of ``[J^T 0]`` (n x n, LAPACK): ``J^T = Q1 R``, ``J+ = Q1 R^-T``, ``N = Q2``.
        Where the diagonal of ``R`` is not clearly regular (``min |r_ii| <= 1e-3 max |r_ii|``) the
        SVD decides the rank with the tolerance of :mod:`selfmotion.kinematics.schemes` (a rank below ``m`` raises).
        """
        m = self._m
        padded = self._padded
        padded[:, :m] = J.T
        qr, tau = _dgeqrf(padded)[:2]
        diagonal = [abs(value) for value in qr.diagonal()[:m].tolist()]
        if not min(diagonal) > _SCREEN * max(diagonal):
            return self._solve_by_svd(J, required, q)
        Q = _dorgqr(qr, tau)[0]
        projected = _dtrtrs(qr[:m, :m], required, lower=0, trans=1)[0]  # R^T y = required
        return Q[:, :m] @ projected, Q[:, m:]

    @staticmethod
    def _solve_by_svd(J: Array, required: Array, q: Array) -> tuple[Array, Array]:
        U, s, Vt = np.linalg.svd(J, full_matrices=True)
        m = J.shape[0]
        rank = int(np.sum(s > RANK_TOLERANCE * (s[0] if s.size else 0.0)))
        if rank < m:
            raise SingularConfigurationError(
                f"the task Jacobian is singular at q={np.round(q, 6).tolist()}: rank {rank} < {m}", rank=rank)
        return ((Vt[:m].T / s) @ U.T) @ required, Vt[m:].T

    # -- homogeneous parts (all (n,), rad/s^2) -------------------------------------
    @staticmethod
    def _none(J: Array, N: Array, H: Array, nonlinear: Array, particular: Array, required: Array,
              qd: Array) -> Array:
        return np.zeros_like(particular)

    @staticmethod
    def _torque_min(J: Array, N: Array, H: Array, nonlinear: Array, particular: Array, required: Array,
                    qd: Array) -> Array:
        r = N.shape[1]
        if r == 0:
            return np.zeros_like(particular)
        if r == 1:  # (22): N (N^T H^2 N)^-1 N^T H tau_bar with N = u
            u = N[:, 0]
            Hu = H @ u
            return u * (-(Hu @ (H @ particular + nonlinear)) / (Hu @ Hu))
        return -torque_minimizing_inverse(H, N) @ (H @ particular + nonlinear)

    def _stabilized(self, J: Array, N: Array, H: Array, nonlinear: Array, particular: Array, required: Array,
                    qd: Array) -> Array:
        homogeneous = self._torque_min(J, N, H, nonlinear, particular, required, qd)
        if N.shape[1] == 1:  # N N^T qd . qdd_H = (u . qd)(u . qdd_H)
            u = N[:, 0]
            if float(u @ qd) * float(u @ homogeneous) > 0.0:
                return np.zeros_like(particular)
            return homogeneous
        if float((N @ (N.T @ qd)) @ homogeneous) > 0.0:
            return np.zeros_like(particular)
        return homogeneous

    def _damped(self, J: Array, N: Array, H: Array, nonlinear: Array, particular: Array, required: Array,
                qd: Array) -> Array:
        return (self._torque_min(J, N, H, nonlinear, particular, required, qd)
                - self.damping * (N @ (N.T @ qd)))

    @staticmethod
    def _inertia_weighted(J: Array, N: Array, H: Array, nonlinear: Array, particular: Array, required: Array,
                          qd: Array) -> Array:
        weighted = cholesky_solve(cholesky(H), J.T)  # H^-1 J^T
        acceleration = weighted @ cholesky_solve(cholesky(J @ weighted), required)
        return N @ (N.T @ (acceleration - particular))

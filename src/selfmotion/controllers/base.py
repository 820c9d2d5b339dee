"""What every controller step object shares: the protocol, the task reference, gain parsing.

A controller is built once for an arm (:func:`selfmotion.controllers.controller`) and then
called every control cycle, ``tau = ctl.step(q, qd, t)``:

* ``q`` (n,) rad, ``qd`` (n,) rad/s are the measured joint state, ``t`` the time, s;
* ``tau`` (n,) N m is the joint torque to apply, in the convention of (7),
  ``tau = H qdd + c + g`` (so a controller that compensates gravity includes ``+g``);
* ``ctl.last_qdd`` (n,) rad/s^2 is the joint acceleration this torque gives on the
  controller's own model, ``qdd = H^-1 (tau - c - g)``: for the paper's
  acceleration-level schemes it is the scheme's ``qdd`` itself.

The task reference is a trajectory ``t -> (x, xd, xdd)`` in the arm's task
representation, or (the default) the tip held still at its value at the first
call to ``step`` (:meth:`TaskReference.reset` forgets it).

The arrays returned by ``step`` and ``last_qdd`` are fresh each call (safe to keep).

``step`` checks what is cheap (:func:`checked_step`): ``q`` and ``qd`` are one state each, ``(n,)``
(lists and other sequences are converted and must be finite; a batch ``(k, n)`` is refused, a
controller carries state between calls), ``t`` a number. The values of a float64 ``(n,)`` array
are trusted, as on a 1 kHz loop (a NaN there gives a NaN torque). One controller object may be shared between threads: its ``step``
calls run one at a time (a lock per controller: the model workspace, the held target and the
filters are per controller), so each returns the torque of its own state; ``last_qdd``/``last_tau``
are those of whichever call finished last, so threads should use the returned torque (or one
controller each, which also runs in parallel where the model code releases the GIL).
"""

from __future__ import annotations

import functools
from typing import Any, Callable, Protocol, Sequence, TypeVar, runtime_checkable

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.linalg import lapack

from ..errors import InvalidInputError
from ..validation import as_vector
from ..robots.base import Arm

Array = NDArray[np.float64]

TaskTrajectory = Callable[[float], tuple[Any, ArrayLike, ArrayLike]]


@runtime_checkable
class Controller(Protocol):
    """A joint-torque controller: ``tau = step(q, qd, t)``; ``last_qdd`` the acceleration it chose."""

    name: str
    arm: Arm
    last_qdd: Array
    last_tau: Array

    def step(self, q: Array, qd: Array, t: float) -> Array:
        """Joint torque (n,), N m, for the measured state at time ``t``."""

    def reset(self) -> None:
        """Forget the held target and posture (the next ``step`` takes them again)."""


class TaskReference:
    """``t -> (x, xd, xdd)``: a user trajectory, a fixed target, or the tip held at the first call."""

    def __init__(self, arm: Arm, task: TaskTrajectory | None = None, target: Any = None) -> None:
        if task is not None and target is not None:
            raise InvalidInputError("give either a task trajectory or a fixed target, not both")
        if task is not None and not callable(task):
            raise InvalidInputError("task must be a callable t -> (x, xd, xdd)")
        self._arm = arm
        self._task = task
        self._fixed = target
        self._hold: Any = target
        self._still = np.zeros(arm.m)

    def reset(self) -> None:
        """Forget the held value: the next call holds the task value of its configuration again."""
        self._hold = self._fixed

    def __call__(self, q: Array, t: float) -> tuple[Any, Array, Array]:
        if self._task is not None:
            x, xd, xdd = self._task(t)
            m = self._arm.m
            return x, as_vector(xd, m, "task velocity xd"), as_vector(xdd, m, "task acceleration xdd")
        if self._hold is None:
            self._hold = self._arm.task(q)
        return self._hold, self._still, self._still


_FLOAT = np.dtype(np.float64)


def joint_state(value: Any, n: int, name: str) -> Array:
    """``value`` as one finite joint vector (n,); a list is converted, anything else is a one-line error."""
    if not (type(value) is np.ndarray and value.dtype is _FLOAT and value.shape == (n,)):
        try:
            value = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise InvalidInputError(f"{name} must be {n} numbers (rad, rad/s), got {value!r}") from None
        if value.ndim == 2 and value.shape[1] == n:
            raise InvalidInputError(f"step takes one state: {name} of shape ({n},), got a batch {value.shape};"
                                    f" call step once per state (a controller keeps its target and filters)")
        if value.shape != (n,):
            raise InvalidInputError(f"{name} must have shape ({n},), got shape {value.shape}")
    if not np.isfinite(value).all():
        raise InvalidInputError(f"{name} contains NaN or infinite values: {value.tolist()}")
    return value


StepMethod = TypeVar("StepMethod", bound=Callable[..., Array])


def checked_step(method: StepMethod) -> StepMethod:
    """``step(q, qd, t)`` with its inputs checked (:func:`joint_state`) and run under the controller's lock.

    The controller sets ``self._step_lock = threading.Lock()`` in ``__init__``.
    """

    @functools.wraps(method)
    def step(self: Any, q: Any, qd: Any, t: Any = 0.0) -> Array:
        n = self.last_tau.shape[0]  # the arm's n (arm.n may be a property: this runs every cycle)
        # The 1 kHz path inline: float64 (n,) arrays pass on their type and shape alone (their values are
        # trusted: a NaN gives a NaN torque); anything else is converted and checked, finiteness included.
        if not (type(q) is np.ndarray and q.dtype is _FLOAT and q.shape == (n,)):
            q = joint_state(q, n, "q")
        if not (type(qd) is np.ndarray and qd.dtype is _FLOAT and qd.shape == (n,)):
            qd = joint_state(qd, n, "qd")
        if type(t) is not float:
            try:
                t = float(t)
            except (TypeError, ValueError):
                raise InvalidInputError(f"t must be a number (s), got {t!r}") from None
        with self._step_lock:
            result: Array = method(self, q, qd, t)
        return result

    return step  # type: ignore[return-value]


def gain_vector(value: ArrayLike | None, size: int, name: str, *, pose: bool = False) -> Array:
    """A non-negative gain per task row: a scalar, ``size`` values, or (pose tasks) a (translation, rotation) pair."""
    if value is None:
        return np.zeros(size)
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = np.full(size, float(array))
    elif pose and array.shape == (2,) and size == 6:
        array = np.repeat(array, 3)
    if array.shape != (size,) or not np.all(np.isfinite(array)) or np.any(array < 0):
        pair = " or a (translation, rotation) pair" if pose and size == 6 else ""
        raise InvalidInputError(f"{name} must be a non-negative scalar{pair} or {size} values, got {value!r}")
    return array


def feedback_pair(gains: Sequence[ArrayLike] | None, m: int) -> tuple[Array, Array] | None:
    """``(Kp, Kd)`` of task-space feedback (1/s^2, 1/s), scalars or one per task row; ``None`` = none."""
    if gains is None:
        return None
    if len(gains) != 2:
        raise InvalidInputError("feedback_gains must be a pair (Kp in 1/s^2, Kd in 1/s), scalars or one per task row")
    kp = gain_vector(gains[0], m, "feedback gain Kp")
    kd = gain_vector(gains[1], m, "feedback gain Kd")
    return kp, kd


def non_negative(value: float, name: str) -> float:
    number = float(value)
    if not np.isfinite(number) or number < 0.0:
        raise InvalidInputError(f"{name} must be a finite non-negative number, got {value!r}")
    return number


def posture_vector(value: ArrayLike | None, n: int) -> Array | None:
    return None if value is None else as_vector(value, n, "posture q_n")


class PostureLaw:
    """The null-space posture torque ``tau_0 = K_n (q_n - q) - D_n qd`` (N m), shared by the torque controllers.

    ``K_n`` (N m/rad) and ``D_n`` (N m s/rad) are scalars; ``D_n`` defaults to
    ``2 sqrt(K_n)`` (Franka's example controller, "damping ratio 1" with unit
    inertia). ``q_n`` defaults to the configuration at the first call.
    """

    def __init__(self, n: int, stiffness: float = 0.0, damping: float | None = None,
                 posture: ArrayLike | None = None) -> None:
        self.stiffness = non_negative(stiffness, "nullspace_stiffness")
        self.damping = 2.0 * np.sqrt(self.stiffness) if damping is None else non_negative(damping, "nullspace_damping")
        self._fixed = posture_vector(posture, n)
        self.posture: Array | None = self._fixed

    def reset(self) -> None:
        """Forget the posture taken at the first call (a given ``posture`` is kept)."""
        self.posture = self._fixed

    def __call__(self, q: Array, qd: Array) -> Array:
        if self.posture is None:
            self.posture = np.array(q, dtype=float, copy=True)
        return self.stiffness * (self.posture - q) - self.damping * qd


def cholesky(matrix: Array) -> Array:
    """The lower Cholesky factor of a symmetric positive definite matrix (LAPACK ``dpotrf``, no checks).

    Raises ``numpy.linalg.LinAlgError`` if the matrix is not positive definite.
    """
    factor, info = lapack.dpotrf(matrix, lower=1, clean=0)
    if info != 0:
        raise np.linalg.LinAlgError(f"matrix not positive definite (dpotrf info {info})")
    return factor


def cholesky_solve(factor: Array, rhs: Array) -> Array:
    """``A^-1 rhs`` from the factor of :func:`cholesky` (LAPACK ``dpotrs``)."""
    solution, _ = lapack.dpotrs(factor, rhs, lower=1)
    return np.asarray(solution, dtype=float)


def forward_acceleration(H: Array, tau_minus_bias: Array) -> Array:
    """``qdd = H^-1 (tau - c - g)`` by Cholesky (H symmetric positive definite)."""
    return cholesky_solve(cholesky(H), tau_minus_bias)

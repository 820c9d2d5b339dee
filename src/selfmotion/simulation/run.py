"""Closed-loop simulation of a redundant arm under an acceleration-level scheme or a torque controller.

The state is ``(q, qd)`` plus the arc length ``sigma``; at every instant the
controller step object (:func:`selfmotion.controllers.controller`: the
schemes of :mod:`selfmotion.kinematics.schemes` as computed torque, or
``cartesian-impedance`` / ``operational-space``) gives the torque and the joint
acceleration ``qdd`` it produces on the arm's model, ``tau = H qdd + c + g``
(7), and this engine integrates that ``qdd``. The torque is recorded, never
clipped: torque limits and caps are *reported*. ``engine="mujoco"`` runs the
same controller as a sampled loop on MuJoCo instead (:mod:`selfmotion.engines.mujoco`).

Task: by default the end effector is held still at its initial position
(``xd = xdd = 0``, the paper's Section IV); or a trajectory ``t -> (x, xd, xdd)``.
Optional task-space feedback ``xdd_cmd = xdd + Kd (xd - J qd) + Kp e``, with
``e = task_error(q, x)``, corrects drift; without it the drift is only reported.
The MuJoCo engine runs the paper's schemes with :func:`default_sampled_feedback`
unless told otherwise (a sampled feedforward drifts: the torque is held between
updates). Every run reports its position (m) and orientation (rad) errors, and a
run whose error passes ``task_tolerance`` says so (``SimulationResult.task_warning``).

Integration is adaptive and high order (SciPy's DOP853 by default, with
``rtol = atol = 1e-10``), stepped here rather than through ``solve_ivp`` so
that a run that blows up, reaches a singularity or makes the integrator fail
still returns its partial series, with a sentence saying why it stopped.
Divergence caps on the joint speed and torque norms stop a run with status
``"diverged"`` at the interpolated crossing time (like terminal events).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Callable, Sequence

import numpy as np
from numpy.typing import ArrayLike
from scipy import integrate

from ..controllers import PAPER_SCHEMES, Controller, controller_class, default_control_rate, sampled_options
from ..engines._builtin import ClosedLoop, integrate_loop, Sample
from ..engines.choice import ENGINES as ENGINE_TYPES
from ..engines.choice import MAX_TOLERANCE, BuiltinEngine, Engine, MujocoEngine, as_engine  # noqa: F401 - re-exported
from ..errors import InvalidInputError, require_redundancy
from ..kinematics.joint_coordinates import warn_outside_limits
from ..kinematics.linalg import decompose, oriented_null_vector_and_measure, require_nonsingular
from ..robots.base import Arm
from .result import DEFAULT_TASK_TOLERANCE, SimulationResult, TorqueLimitViolation, task_error_parts
from .setup import TaskTrajectory, build_controller, commanded_task, feedback_gain_pair, given_controller
from ..curves.travel import direction_sign
from ..typing import Array
from ..validation import as_arm, as_configuration, as_positive, as_vector, renamed_keyword


__all__ = ["SimulationResult", "TorqueLimitViolation", "simulate", "initial_self_motion",
           "DEFAULT_SPEED_CAP", "DEFAULT_TORQUE_CAP", "METHODS", "ENGINES", "build_controller",
           "default_sampled_feedback", "DEFAULT_TASK_TOLERANCE"]

#: Default divergence cap on the joint-velocity norm ``|qd|``, rad/s (generous: 100x the paper's 1 rad/s).
DEFAULT_SPEED_CAP = 100.0
#: Default divergence cap on the torque norm ``|tau|``, N m (far beyond any real actuator of the paper's arm).
DEFAULT_TORQUE_CAP = 1e6

#: Bandwidth of the MuJoCo engine's default task feedback, rad/s (at control rates of 100 Hz and up).
SAMPLED_FEEDBACK_BANDWIDTH = 10.0


def default_sampled_feedback(control_rate: float) -> tuple[float, float]:
    """The MuJoCo engine's task feedback ``(Kp, Kd)`` (1/s^2, 1/s) for the paper's schemes when none is given.

    Critically damped (``Kd = 2 w``, ``Kp = w^2``) at ``w = min(10 rad/s, control_rate / 10)``: at 1 kHz
    ``(100, 20)``; slower loops get a bandwidth a tenth of their rate, so that the held feedback stays
    stable (``w T <= 0.1``). Without feedback the held torque lets the tip drift (the Panda pseudoinverse
    self-motion, 1 rad/s, 3 s: 0.6, m and rad combined). ``feedback_gains=(0, 0)`` runs the pure feedforward.
    """
    bandwidth = min(SAMPLED_FEEDBACK_BANDWIDTH, float(control_rate) / 10.0)
    return bandwidth ** 2, 2.0 * bandwidth



#: SciPy integrators accepted by ``method``.
METHODS = {
    "DOP853": integrate.DOP853, "RK45": integrate.RK45, "RK23": integrate.RK23,
    "Radau": integrate.Radau, "BDF": integrate.BDF, "LSODA": integrate.LSODA,
}

#: Simulation engines: selfmotion's own ODE integration, or MuJoCo with a sampled torque controller.
ENGINES = tuple(ENGINE_TYPES)  # the engine names (shorthands of BuiltinEngine(), MujocoEngine())


def initial_self_motion(arm: Arm, q0: ArrayLike, speed: float, direction: str | ArrayLike = "+") -> Array:
    """A pure self-motion velocity ``qd0`` of norm ``speed`` (rad/s) at ``q0``.

    ``direction`` "+" or "-" gives ``qd0 = +-speed * u``, ``u`` the oriented unit
    null vector (r = 1 only: see docs/theory.md, orientation convention). For any
    r, ``direction`` may instead be a joint-space vector (n,): its null-space
    projection ``(I - J+ J) d`` is scaled to norm ``speed``.
    """
    as_arm(arm, "initial_self_motion")
    q0 = as_configuration(q0, arm.n, "q0")
    speed = float(speed)
    if not np.isfinite(speed) or speed < 0.0:
        raise InvalidInputError(f"speed must be a finite non-negative joint-velocity norm (rad/s), got {speed!r}")
    J = arm.jacobian(q0)
    if isinstance(direction, str):
        sign = direction_sign(direction)
        require_redundancy(arm, 1, "a '+'/'-' direction", hint="give the direction as a joint-space vector instead")
        return sign * speed * oriented_null_vector_and_measure(J, arm_name=arm.name, q=q0)[0]
    vector = as_vector(direction, arm.n, "direction")
    decomposition = decompose(J)
    require_nonsingular(decomposition, arm_name=arm.name, q=q0, what="there is no well-defined null space",
                        remedy="start away from the singular configuration")
    homogeneous = decomposition.projector @ vector
    norm = float(np.linalg.norm(homogeneous))
    if norm <= 1e-12 * max(float(np.linalg.norm(vector)), 1e-300):
        raise InvalidInputError("the direction has no null-space component: it would move the task, not self-move")
    return speed * homogeneous / norm


def simulate(
    arm: Arm,
    q0: ArrayLike,
    qd0: ArrayLike,
    scheme: str | Controller = "torque-min",
    duration: float = 5.0,
    *,
    task: TaskTrajectory | None = None,
    feedback_gains: Sequence[ArrayLike] | None = None,
    nullspace_velocity_damping: float = 1.0,
    speed_cap: float = DEFAULT_SPEED_CAP,
    torque_cap: float = DEFAULT_TORQUE_CAP,
    samples: int = 501,
    rtol: float = 1e-10,
    atol: float = 1e-10,
    max_time_step: float = np.inf,
    method: str = "DOP853",
    progress: bool | None = False,
    engine: str | Engine = "builtin",
    control_rate: float | None = None,
    keep_joint_damping: bool = True,
    task_tolerance: tuple[float, float] = DEFAULT_TASK_TOLERANCE,
    **controller_options: Any,
) -> SimulationResult:
    """Simulate the arm from ``(q0, qd0)`` for ``duration`` s under ``scheme``.

    Args:
        arm: the arm model.
        q0: initial joints (n,), rad.
        qd0: initial joint velocities (n,), rad/s (see :func:`initial_self_motion`).
        scheme: one of :data:`selfmotion.controllers.CONTROLLERS`: the paper's
            schemes (computed torque, task feedback ``feedback_gains``) or the torque
            controllers ``cartesian-impedance`` and ``operational-space``; or a controller object
            (``selfmotion.controller(arm, name, **options)``) built for ``arm``, stepped as given (it carries
            its own task, gains and options, so ``task``, ``feedback_gains`` and ``**controller_options`` must
            not be given too; it is ``reset()`` first). The name and the object built with the same options
            give identical runs; the MuJoCo engine adds a preset's per-cycle options only to a name.
        duration: simulated time, s.
        task: ``t -> (x, xd, xdd)``, the commanded task trajectory (``x`` in the
            arm's task representation, for ``task_error``); default: the tip
            held still at ``arm.task(q0)``.
        feedback_gains: ``(Kp, Kd)`` (1/s^2, 1/s; scalars or one per task row)
            of the task-space feedback of the paper's schemes; default ``None`` = pure
            feedforward in the built-in engine, :func:`default_sampled_feedback` in
            the MuJoCo engine (``(100, 20)`` at 1 kHz; ``(0, 0)`` for none).
        nullspace_velocity_damping: gain ``c`` of the "null-space-damping" scheme's ``-c P qd``, 1/s (the
            old keyword ``damping`` still works, with a DeprecationWarning).
        speed_cap: the run stops as diverged when ``|qd|`` passes it, rad/s.
        torque_cap: ... when ``|tau|`` passes it, N m.
        samples: number of points of the regular output grid on ``[0, duration]``.
        rtol: relative tolerance of the integrator (on ``q``, ``qd`` and ``sigma``).
        atol: absolute tolerance of the integrator (on ``q``, ``qd`` and ``sigma``).
        max_time_step: largest integrator step of the built-in engine, s (old keyword ``max_step``, deprecated:
            ``max_step`` is an arc length in rad in :class:`~selfmotion.curves.continuation.TraceOptions`).
        method: a SciPy integrator name (:data:`METHODS`), default "DOP853".
        progress: show a tqdm bar over simulated time (``None``: only on a terminal, after 2 s).
        engine: an engine object with its own options, :class:`~selfmotion.engines.choice.BuiltinEngine`
            (the controller's ``qdd`` integrated exactly as an ODE) or
            :class:`~selfmotion.engines.choice.MujocoEngine` (MuJoCo integrates the arm under the
            controller's torque, sampled at ``control_rate`` and held between updates), or a name of the
            registry :data:`~selfmotion.engines.choice.ENGINES` (``"builtin"``, ``"mujoco"``) as a shorthand
            built from the keywords below (``rtol``/``atol``/``method``/``max_time_step`` apply to the
            built-in engine only, ``control_rate``/``keep_joint_damping`` to MuJoCo only).
        control_rate: control updates per second of the MuJoCo engine, Hz; default the preset's own rate
            (``ctl.control_rate``: Franka 1000, robosuite 500, IsaacLab 120), else 1000. The MuJoCo engine
            also runs a preset with its per-cycle options (:func:`~selfmotion.controllers.sampled_options`).
        keep_joint_damping: MuJoCo engine: keep the URDF's ``<dynamics damping>`` in the simulated plant
            (the controller's model never has it); ``False`` simulates the
            same plant as the built-in engine (old keyword ``joint_damping``, deprecated).
        task_tolerance: ``(m, rad)``: a run whose position or orientation error
            passes it is flagged (``result.task_warning``, ``result.tip_held``).
        **controller_options: further keywords of :func:`selfmotion.controllers.controller`
            (e.g. ``nullspace_stiffness`` of ``cartesian-impedance``).

    Returns:
        a :class:`SimulationResult`. A run that passes a cap, reaches a
        singular configuration, produces non-finite values or makes the
        integrator fail is returned with ``status="diverged"`` and its partial
        series; one stopped by Ctrl-C (KeyboardInterrupt) with
        ``status="interrupted"`` and the series computed so far; invalid input
        (including a singular start, or ``rtol``/``atol`` above
        :data:`MAX_TOLERANCE`) raises.
    """
    as_arm(arm, "simulate")
    nullspace_velocity_damping = renamed_keyword(controller_options, "damping", "nullspace_velocity_damping",
                                                 nullspace_velocity_damping, 1.0)
    max_time_step = renamed_keyword(controller_options, "max_step", "max_time_step", max_time_step, np.inf)
    keep_joint_damping = renamed_keyword(controller_options, "joint_damping", "keep_joint_damping",
                                         keep_joint_damping, True)
    q0 = as_configuration(q0, arm.n, "q0")
    warn_outside_limits(arm, q0, "simulate() start q0")
    qd0 = as_vector(qd0, arm.n, "qd0")
    duration = as_positive(duration, "duration")
    speed_cap = as_positive(speed_cap, "speed_cap")
    torque_cap = as_positive(torque_cap, "torque_cap")
    chosen = as_engine(engine, rtol=rtol, atol=atol, method=method, max_time_step=max_time_step,
                       control_rate=control_rate, keep_joint_damping=keep_joint_damping)
    if int(samples) < 2:
        raise InvalidInputError(f"samples must be at least 2, got {samples!r}")
    samples = int(samples)
    tolerance = _task_tolerance(task_tolerance)
    check_simulable = getattr(arm, "check_simulable", None)  # an MJCF servo: neither engine may run it as a torque arm
    if check_simulable is not None:
        check_simulable()
    given = None if isinstance(scheme, str) else given_controller(arm, scheme, task, feedback_gains, controller_options)
    name = scheme if isinstance(scheme, str) else scheme.name
    if given is not None:  # its damping is its own (a value given here too would be ignored: refused instead)
        if nullspace_velocity_damping != 1.0:
            raise InvalidInputError("nullspace_velocity_damping given with a controller object: give it as "
                                    f"selfmotion.controller(arm, {name!r}, damping=...) instead")
        if name in PAPER_SCHEMES:  # the scheme's gain c of -c P qd (a torque controller's damping is another one)
            nullspace_velocity_damping = float(getattr(given, "damping", nullspace_velocity_damping))
    run = Run(arm, q0, qd0, name, duration, task, feedback_gains, nullspace_velocity_damping, speed_cap,
              torque_cap, samples, progress, tolerance, controller_options, given)
    result = _RUNNERS[type(chosen)](run, chosen)
    # What the run was, recorded with it: its speed-law prediction (and summary) need nothing else.
    return replace(result, engine_settings=chosen, nullspace_velocity_damping=nullspace_velocity_damping, arm=arm,
                   q0=q0, qd0=qd0, duration=duration, task=task, speed_cap=speed_cap, torque_cap=torque_cap,
                   controller_options=None if given is not None else dict(controller_options))


@dataclass(frozen=True)
class Run:
    """What every engine runs: the arm, the start, the scheme and its options, the caps and the output grid."""

    arm: Arm
    q0: Array
    qd0: Array
    scheme: str
    duration: float
    task: TaskTrajectory | None
    feedback_gains: Sequence[ArrayLike] | None
    nullspace_velocity_damping: float
    speed_cap: float
    torque_cap: float
    samples: int
    progress: bool | None
    task_tolerance: tuple[float, float]
    controller_options: dict[str, Any]
    given: Controller | None = None  # a controller object given to simulate(), stepped as it is


def _run_mujoco(run: Run, engine: MujocoEngine) -> SimulationResult:
    """The MuJoCo engine (:mod:`selfmotion.engines.mujoco`), with a preset's per-cycle options as its robot
    runs them (:func:`~selfmotion.controllers.sampled_options`) and its own control rate unless given."""
    from ..engines.mujoco import simulate_mujoco  # MuJoCo: imported when a run asks for it (start-up time)

    arm, scheme, feedback_gains = run.arm, run.scheme, run.feedback_gains
    default_rate = default_control_rate(controller_class(scheme) if run.given is None else run.given)
    rate = as_positive(default_rate if engine.control_rate is None else engine.control_rate, "control_rate")
    if run.given is not None:  # stepped as given: no preset per-cycle options, no default feedback added
        ctl = run.given
        gains = _given_gains(ctl)
    else:
        options = {**sampled_options(scheme), **run.controller_options}
        if scheme in PAPER_SCHEMES and feedback_gains is None:
            feedback_gains = default_sampled_feedback(rate)
        ctl = build_controller(arm, run.q0, scheme, run.task, feedback_gains, run.nullspace_velocity_damping, options)
        gains = feedback_gain_pair(feedback_gains, arm.m) if scheme in PAPER_SCHEMES else None
    result = simulate_mujoco(arm, run.q0, run.qd0, ctl, run.duration, control_rate=rate, speed_cap=run.speed_cap,
                             torque_cap=run.torque_cap, samples=run.samples, progress=run.progress,
                             commanded=commanded_task(arm, run.q0, run.task, run.given),
                             keep_damping=engine.keep_joint_damping, physics_substeps=engine.physics_substeps,
                             feedback_gains=gains, task_tolerance=run.task_tolerance)
    return replace(result, control_rate=rate)


def _run_builtin(run: Run, engine: BuiltinEngine) -> SimulationResult:
    """The built-in engine: the controller's ``qdd`` integrated as an ODE (:mod:`selfmotion.engines._builtin`)."""
    arm, q0, qd0, scheme, task = run.arm, run.q0, run.qd0, run.scheme, run.task
    duration, speed_cap, torque_cap, samples, progress = (run.duration, run.speed_cap, run.torque_cap, run.samples,
                                                           run.progress)
    tolerance = run.task_tolerance
    if run.given is not None:
        ctl, gains = run.given, _given_gains(run.given)
    else:
        ctl = build_controller(arm, q0, scheme, task, run.feedback_gains, run.nullspace_velocity_damping,
                               run.controller_options)
        gains = feedback_gain_pair(run.feedback_gains, arm.m) if scheme in PAPER_SCHEMES else None
    loop = ClosedLoop(arm, ctl, commanded_task(arm, q0, task, run.given), speed_cap, torque_cap)
    # The start is the user's input: a singular start or an over-cap start raises.
    y0 = np.concatenate([q0, qd0, [0.0]])
    with np.errstate(over="ignore", invalid="ignore"):
        speed0 = float(np.linalg.norm(qd0))
    if not np.isfinite(speed0) or speed0 > speed_cap:
        if not np.isfinite(speed0):
            raise InvalidInputError("the initial joint velocity qd0 is so large that its norm |qd0| overflows;"
                                    " start slower")
        raise InvalidInputError(f"the initial joint speed |qd0| = {speed0:.6g} rad/s is above speed_cap={speed_cap:g}"
                                " rad/s; raise speed_cap (--speed-cap) above it or start slower")
    with np.errstate(over="ignore", invalid="ignore"):
        start = loop.solve(0.0, y0)
        torque0 = float(np.linalg.norm(start.torque))
    if loop.signed_arc:
        oriented_null_vector_and_measure(arm.jacobian(q0), arm_name=arm.name, q=q0)
    if not np.isfinite(torque0):
        raise InvalidInputError(f"the initial torque is not finite (|qd0| = {speed0:.6g} rad/s): the dynamics overflow;"
                                " start slower (or with smaller gains)")
    if torque0 > torque_cap:
        raise InvalidInputError(
            f"the initial torque norm {torque0:.6g} N m is above torque_cap={torque_cap:g} N m;"
            " raise torque_cap (--torque-cap) above it"
        )
    if loop.effort is not None:
        loop.violations.update({int(joint): 0.0 for joint in np.flatnonzero(np.abs(start.torque) > loop.effort)})
    solver = METHODS[engine.method](loop.rate, 0.0, y0, duration, rtol=engine.rtol, atol=engine.atol,
                                    max_step=engine.max_time_step)
    t, y, status, reason, steps = integrate_loop(loop, solver, np.linspace(0.0, duration, samples), progress)

    n = arm.n
    solutions: list[Sample] = []
    errors: list[Array] = []
    try:  # a long series takes a while to evaluate: Ctrl-C here keeps the samples evaluated so far
        for time, state in zip(t, y):
            solution = loop.solve(time, state)
            error_vector = np.asarray(arm.task_error(state[:n], loop.commanded(time)[0]), dtype=float)
            solutions.append(solution)
            errors.append(error_vector)
    except KeyboardInterrupt:
        if len(solutions) < 1:
            raise
        t, y = t[:len(solutions)], y[:len(solutions)]
        status, reason = "interrupted", f"interrupted (Ctrl-C) while evaluating the samples, at t={t[-1]:.6g} s"
    q, qd = y[:, :n], y[:, n:2 * n]
    torque = np.array([solution.torque for solution in solutions])
    error = np.asarray(errors).reshape(len(errors), arm.m)
    position_error, orientation_error = task_error_parts(arm, error)
    violations = tuple(TorqueLimitViolation(float(when), joint)
                       for joint, when in sorted(loop.violations.items(), key=lambda item: (item[1], item[0])))
    return SimulationResult(
        scheme=scheme, status=status, reason=reason, t=t, q=q, qd=qd,
        qdd=np.array([solution.acceleration for solution in solutions]), torque=torque,
        speed=np.linalg.norm(qd, axis=1), torque_norm=np.linalg.norm(torque, axis=1),
        task_error=np.linalg.norm(error, axis=1), arc_length=y[:, 2 * n], torque_limit_violations=violations,
        steps=steps, evaluations=int(solver.nfev), position_error=position_error,
        orientation_error=orientation_error, feedback_gains=gains, task_tolerance=tolerance, controller=ctl,
    )


def _given_gains(ctl: Controller) -> tuple[Array, Array] | None:
    """The task feedback ``(Kp, Kd)`` a given paper-scheme controller runs with (``None``: none, or a torque law)."""
    if ctl.name not in PAPER_SCHEMES:
        return None
    return getattr(ctl, "gains", None)


#: The registry of engine runners: engine type -> the function that runs it.
_RUNNERS: dict[type, Callable[[Run, Any], SimulationResult]] = {BuiltinEngine: _run_builtin, MujocoEngine: _run_mujoco}


def _task_tolerance(value: Sequence[float]) -> tuple[float, float]:
    """``(m, rad)``, both positive (inf allowed: never flag)."""
    try:
        position, orientation = (float(item) for item in value)
    except (TypeError, ValueError):
        raise InvalidInputError(f"task_tolerance must be a pair (position m, orientation rad), got {value!r}") from None
    if not (position > 0.0 and orientation > 0.0):
        raise InvalidInputError(f"task_tolerance must be positive (m, rad), got {value!r}")
    return position, orientation

"""``nullspace_mode``: where the elbow settles under a controller, how stiff and damped, how much room it has.

THEORY.md, "The self-motion mode of a controller". Along the traced self-motion curve the controller's
null-space law is a 1-D system ``m sigma_ddot + d sigma_dot = f(sigma)`` (:mod:`.along`); its equilibria,
their stiffness ``k`` split into ``u^T K_n u`` and the curvature term (:mod:`.equilibria`), the margins to
the joint limits (:mod:`.margins`) and the sampled-control limits (:mod:`.sampled`) follow.
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..controllers import default_control_rate
from ..curves.curve import SelfMotionCurve
from ..curves.continuation import TraceOptions
from ..curves.tracing import traced_curve
from ..errors import InvalidInputError, RedundancyError
from ..robots.base import Arm
from ..validation import as_arm, as_positive, as_vector
from .along import along_curve, analytic_damping, force_function, probe_damping
from .equilibria import basins, find_equilibria, in_basin
from .joint_dynamics import JointDynamics, declared_joint_dynamics
from .law import PostureTorqueController, resolve_law
from .margins import limit_margins
from .results import FreeMode, NullspaceMode, StableMode
from .static_rest import static_rest
from ..simulation.result import DEFAULT_TASK_TOLERANCE
from .sampled import feedback_matrix, largest_rate, sampled_limits

METHODS = ("auto", "analytic", "probe")
#: Largest ``|f|`` along the whole curve (N m) read as no restoring force at all (a probe's round-off is ~1e-12).
FREE_FORCE = 1e-9


def settle_time(omega: float, zeta: float) -> float:
    """The 2 % settle time (THEORY.md): ``4 / (zeta omega)`` if ``zeta <= 1``, else ``4 / (omega (zeta - sqrt(zeta^2 - 1)))``."""
    if omega <= 0 or zeta <= 0:
        return float("inf")
    if zeta <= 1.0:
        return 4.0 / (zeta * omega)
    return 4.0 / (omega * (zeta - np.sqrt(zeta * zeta - 1.0)))


def nullspace_mode(arm: Arm, q_or_curve: ArrayLike | SelfMotionCurve, controller: Any = "cartesian-impedance", *,
                   posture: ArrayLike | None = None, control_rate: float | None = None, method: str = "auto",
                   joint_dynamics: bool | JointDynamics = True, compensate_gravity: bool | None = None,
                   options: TraceOptions | None = None, **gains: Any) -> NullspaceMode:
    """The self-motion mode of ``controller`` along the curve through ``q`` (or a traced ``curve``).

    Args:
        arm: an arm with one degree of redundancy.
        q_or_curve: a start configuration (n,), rad (traced here), or a :class:`SelfMotionCurve` of ``arm``.
        controller: a preset name (built with ``gains``, the curve's target and ``posture``), a controller step
            object (its ``nullspace_law`` if it has one, probed otherwise; it is stepped once at the curve's start,
            its first step, so that it takes its held tip and posture there), or a posture law ``tau_0(q, qd)``
            (compared with the curve modulo 2 pi where a joint is continuous: a cusp of ``V`` where ``|q - q_n|``
            passes pi, which a controller fed the raw angle does not have).
        posture: ``q_n`` (n,), rad, for a preset; default the curve's start.
        control_rate: the control loop's rate for the sampled-control check, Hz; default the controller's own
            (a preset's ``control_rate``: Franka 1 kHz, robosuite 500 Hz, IsaacLab 120 Hz; else 1 kHz).
        method: ``"analytic"`` (the controller's NullspaceLaw), ``"probe"`` (its torque), ``"auto"`` (analytic
            where there is a law).
        joint_dynamics: ``True``: the damping, armature, friction the arm's URDF/MJCF declares; ``False``: none;
            or a :class:`JointDynamics`.
        compensate_gravity: the torque includes ``+g``: a preset's option of that name; for a posture callable,
            default True (the usual robot-side compensation).
        options: how the curve is traced from a configuration
            (:class:`~selfmotion.curves.continuation.TraceOptions`; refused with a traced curve).
        **gains: the preset's keywords (``nullspace_stiffness=...``, ...).

    Raises:
        InvalidInputError: bad input, a single-point curve, or an unknown preset / option.
        RedundancyError: the arm is not of redundancy one.
    """
    as_arm(arm, "nullspace_mode")
    if arm.n - arm.m != 1:
        raise RedundancyError(f"nullspace_mode needs one degree of redundancy; {arm.name} has {arm.n - arm.m}")
    if method not in METHODS:
        raise InvalidInputError(f"unknown method {method!r}; choose one of: {', '.join(METHODS)}")
    if control_rate is not None:
        as_positive(control_rate, "control_rate")
    curve = traced_curve(arm, q_or_curve, options, "q")
    if curve.arm is not arm and curve.arm_name != arm.name:
        raise InvalidInputError(f"the curve is of {curve.arm_name}, not of {arm.name}")
    if not curve.has_splines:
        raise InvalidInputError("the self-motion curve is a single point (a target on the workspace boundary): "
                                "there is no self-motion mode; start from a configuration inside the workspace")
    start = curve.q[0]
    posture_vector = None if posture is None else as_vector(posture, arm.n, "posture q_n")
    if isinstance(controller, str) and compensate_gravity is not None:
        gains = {**gains, "compensate_gravity": compensate_gravity}
    resolved = resolve_law(arm, curve.target, start, controller, posture_vector, gains,
                           True if compensate_gravity is None else compensate_gravity)
    if method == "analytic" and resolved.law is None:
        raise InvalidInputError(f"{resolved.name} reports no nullspace_law: use method='probe' (or 'auto')")
    chosen = "analytic" if method != "probe" and resolved.law is not None else "probe"
    rate = default_control_rate(resolved.controller) if control_rate is None else float(control_rate)
    if isinstance(joint_dynamics, JointDynamics):
        dynamics = joint_dynamics
    else:
        dynamics = declared_joint_dynamics(arm) if joint_dynamics else JointDynamics.none(arm.n)
    along = along_curve(curve, resolved, dynamics, chosen)
    force = force_function(curve, resolved, chosen)
    free = _free_mode(resolved, along)
    equilibria = [] if free is not None else find_equilibria(curve, along, resolved, force, chosen)
    intervals = basins(curve, equilibria)
    modes = []
    for equilibrium, basin in zip(equilibria, intervals):
        if equilibrium.stable:
            modes.append(_stable_mode(curve, along, resolved, dynamics, equilibrium, basin, rate))
    start_sampled = _sampled_at(resolved, arm, start, along, 0, rate, equilibria_k=None)
    start_arc = float(curve.arc_length[0])
    start_mode = next((m for m in modes if in_basin(start_arc, m.basin, curve.closed)), None)
    # The work of f over a lap (0 for a conservative law); undefined where the physical angle wraps.
    loop_work = (float(np.trapezoid(along.force, along.arc_length))
                 if curve.closed and not np.any(along.jumps) else None)
    return NullspaceMode(curve=curve, controller=resolved.name, law=resolved.law, method=chosen,
                         posture=resolved.posture, arc_length=along.arc_length, q=along.q, force=along.force,
                         potential=along.potential, gravity_potential=along.gravity_potential, mass=along.mass,
                         damping=along.damping + along.arm_damping, equilibria=tuple(equilibria), modes=tuple(modes),
                         start_arc_length=start_arc, start_mode=start_mode, start_sampled=start_sampled,
                         loop_work=loop_work, joint_dynamics=dynamics, along=along, exact_force=force, free=free)


def _free_mode(resolved: Any, along: Any) -> FreeMode | None:
    """A :class:`FreeMode` where ``f`` vanishes along the whole curve (no posture spring, gravity compensated)."""
    if float(np.max(np.abs(along.force))) > FREE_FORCE:
        return None
    law = resolved.law
    if law is not None and law.posture_kind == "none":
        reason = f"{resolved.name} has no null-space term"
    elif law is not None:
        reason = f"{resolved.name}'s posture stiffness is zero"
    else:
        reason = f"{resolved.name}'s torque has no component along the curve"
    u = along.u[0]
    mass, damping = float(along.mass[0]), float(along.arm_damping[0])
    with np.errstate(divide="ignore"):
        decay = mass / damping if damping > 0 else float("inf")
        drift = u / damping if damping > 0 else np.full(u.shape, np.inf)
    return FreeMode(reason=f"{reason}: no posture spring, the elbow is free (it drifts)", mass=mass,
                    arm_damping=damping, decay_time=float(decay), drift_per_torque=np.asarray(drift))


def _mode_damping(resolved: Any, arm: Arm, q: np.ndarray, u: np.ndarray, method: str) -> float:
    if method == "analytic" and resolved.law is not None:
        return float(analytic_damping(resolved.law, u, arm.inertia(q)))
    return probe_damping(resolved, q, u)


def _stable_mode(curve: SelfMotionCurve, along: Any, resolved: Any, dynamics: JointDynamics, equilibrium: Any,
                 basin: tuple[float, float], rate: float) -> StableMode:
    arm, q, u, k = curve.arm, equilibrium.q, equilibrium.tangent, equilibrium.stiffness
    method = "analytic" if resolved.law is not None else "probe"
    H = arm.inertia(q)
    mass = float(u @ H @ u + u @ (dynamics.armature * u))
    controller_damping = _mode_damping(resolved, arm, q, u, method)
    arm_damping = float(u @ (dynamics.damping * u))
    damping = controller_damping + arm_damping
    omega = float(np.sqrt(k / mass))
    zeta = float(damping / (2.0 * np.sqrt(k * mass)))
    minus, plus = limit_margins(arm, along, curve.closed, equilibrium.arc_length, q, k)
    eigenvalue = largest_rate(H, feedback_matrix(resolved.controller, q))
    # the full static solve only where a caller reads the rest's offsets (StableMode.task_warning)
    rest: Any = ((float("nan"), float("nan"), None) if isinstance(resolved.controller, PostureTorqueController)
                 else partial(_rest_offsets, curve, resolved, q))
    return StableMode(equilibrium=equilibrium, mass=mass, damping=damping, controller_damping=controller_damping,
                      arm_damping=arm_damping, omega=omega, damping_ratio=zeta, settle_time=settle_time(omega, zeta),
                      deflection_per_torque=u / k, friction_band=float(np.abs(u) @ dynamics.friction / k),
                      margin_minus=minus, margin_plus=plus, basin=basin,
                      sampled=sampled_limits(rate, k, damping, controller_damping, mass, eigenvalue),
                      rest_offsets=rest)


def _rest_offsets(curve: SelfMotionCurve, resolved: Any, q: np.ndarray) -> tuple[float, float, str | None]:
    """The static model's tip offsets at the rest near ``q`` and the warning where they exceed the task
    tolerance (:class:`StableMode`); NaN and no warning for a posture callable (no task to sag)."""
    if isinstance(resolved.controller, PostureTorqueController):
        return float("nan"), float("nan"), None
    arm = curve.arm
    rest = static_rest(arm, resolved.controller, curve, q, arm.task(curve.q[0]), locate=False)
    if not rest.converged:
        return float("nan"), float("nan"), (f"the full static model found no rest near this equilibrium (residual "
                                            f"{rest.residual:.2g} N m): the tip may not be held")
    position_tol, orientation_tol = DEFAULT_TASK_TOLERANCE
    over = []
    if rest.tip_offset > position_tol:
        over.append(f"the tip sags {rest.tip_offset:.3g} m > {position_tol:g} m")
    if np.isfinite(rest.orientation_offset) and rest.orientation_offset > orientation_tol:
        over.append(f"it turns {rest.orientation_offset:.3g} rad > {orientation_tol:g} rad")
    warning = None if not over else (
        f"at rest the soft task lets the tip move ({', '.join(over)}, full static model): the rest lies "
        f"{rest.off_curve:.2g} rad (joint space) from sigma* on the curve, so sigma* and the settle time are "
        f"approximate")
    return rest.tip_offset, rest.orientation_offset, warning


def _sampled_at(resolved: Any, arm: Arm, q: np.ndarray, along: Any, index: int, rate: float,
                equilibria_k: float | None) -> Any:
    """The sampled-control check at sample ``index`` (the start): ``k`` from the force's slope there."""
    sigma, force = along.arc_length, along.force
    slope = float(np.gradient(force, sigma)[index]) if sigma.size > 2 else 0.0
    k = -slope if equilibria_k is None else equilibria_k
    H = along.inertia[index]
    eigenvalue = largest_rate(H, feedback_matrix(resolved.controller, along.q[index]))
    total = float(along.damping[index] + along.arm_damping[index])
    return sampled_limits(rate, k, total, float(along.damping[index]), float(along.mass[index]), eigenvalue)

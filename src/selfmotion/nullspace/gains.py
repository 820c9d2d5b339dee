"""``nullspace_gains``: the null-space gains that meet a settle time or damping ratio and a disturbance budget.

THEORY.md, "The self-motion mode of a controller". With gravity compensated the posture law's force along
the curve scales with its stiffness gain ``s`` (``K_n`` or ``kp``): the equilibria do not move, ``k = s k1``,
``d = D d1 + d_arm`` (``D`` the damping gain, ``d_arm`` the joints' own), ``m`` is fixed. So one analysis
at unit gains gives, at the start's equilibrium:

* a settle time ``S`` at damping ratio ``zeta`` (default 0.7, where the 2 % envelope formula is close to the
  response's own settle time; at ``zeta = 1`` it is ``4 / omega`` against the response's ``5.8 / omega``): ``omega`` from THEORY's 2 % formula,
  ``s = m omega^2 / k1``, ``D = (2 zeta sqrt(k m) - d_arm) / d1``;
* a damping ratio alone: ``D`` for the stiffness given (or the disturbance's);
* a disturbance ``tau_d``: ``s >= |u^T tau_d| / (k1 margin)`` (the margin the way it pushes);
* a preset whose damping is tied to its stiffness (franka_ros: ``D_n = 2 sqrt(k_ns)``; robosuite:
  ``kv = 2 sqrt(kp)``) has one gain: ``s`` is solved for the settle time, and a damping ratio is what it is
  (``zeta = 1 / sqrt(m)`` for Franka's, 1 for robosuite's, on the curve);
* a preset that takes a damping ratio (IsaacLab's ``nullspace_damping_ratio``) gets ``D / (2 sqrt(s))``;
* a preset with no posture term (libfranka) has no gain: the advice says the elbow is free.

Gains come back under each preset's own option names (:mod:`.parameterization`).

Then the recommended gains are analysed once more (:func:`gain_flags`): zero or negative damping,
``zeta < 0.3``, the sampled loop past its limit, ``k < 0`` are flagged.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import brentq

from ..result_table import Table, fields_summary, record_table
from ..controllers import controller as build
from ..curves.continuation import TraceOptions
from ..curves.curve import SelfMotionCurve
from ..curves.tracing import traced_curve
from ..errors import InvalidInputError
from ..robots.base import Arm
from .law import accepted_options
from .mode import nullspace_mode, settle_time as settle_formula
from .parameterization import GainParameterization, parameterization
from .results import NullspaceMode

#: Damping ratio of a settle-time request that names none.
DEFAULT_DAMPING_RATIO = 0.7
#: Lowest damping ratio that is not flagged.
LOW_DAMPING_RATIO = 0.3


@dataclass(frozen=True)
class GainAdvice:
    """What :func:`nullspace_gains` recommends.

    Attributes:
        gains: the preset's options to pass (e.g. ``{"nullspace_stiffness": 12.0, "nullspace_damping": 3.1}``).
        stiffness: the mode's ``k`` at the equilibrium with these gains, N m/rad.  damping: its ``d``.
        damping_ratio, settle_time, omega: the mode's with these gains.
        unmet: the requests that cannot be met there, each with why (empty if all are met).
        flags: dangerous properties of the recommended gains (see :func:`gain_flags`).
        mode: the :class:`NullspaceMode` with the recommended gains.
        tied: the damping the preset derives from the stiffness (franka-ros ``2 sqrt(k_ns)``, robosuite ``kv``),
            under the source's name: not an option to pass.
    """

    gains: dict[str, float]
    stiffness: float
    damping: float
    damping_ratio: float
    settle_time: float
    omega: float
    unmet: tuple[str, ...]
    flags: tuple[str, ...]
    mode: NullspaceMode = field(repr=False)
    tied: dict[str, float] = field(default_factory=dict)

    def summary(self) -> dict[str, Any]:
        """The fields by name (units in the Attributes), ``mode`` as its own summary."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row: ``stiffness`` (N m/rad), ``damping`` (N m s/rad), ``damping_ratio`` (1), ``settle_time`` (s),
        ``omega`` (rad/s), then each recommended gain ``gain_<option>`` (the preset's own unit, see ``gains``)."""
        table = record_table(self, {"stiffness": "N m/rad", "damping": "N m s/rad", "damping_ratio": "1",
                                    "settle_time": "s", "omega": "rad/s"})
        names = tuple(f"gain_{name}" for name in self.gains)
        values = np.array([[float(value) for value in self.gains.values()]])
        return Table(table.columns + names, table.units + tuple("option" for _ in names),
                     np.hstack([table.values, values.reshape(1, -1)]))


def gain_flags(mode: NullspaceMode) -> tuple[str, ...]:
    """Dangerous gains, before anything runs: ``d <= 0``, ``zeta < 0.3``, a sampled loop past its limit, ``k < 0``."""
    flags: list[str] = []
    start = mode.start_mode
    if mode.free is not None:
        return (f"{mode.free.reason}: nothing holds it (decay time of a push m/d_arm = {mode.free.decay_time:.3g}"
                " s; a constant torque drifts it without bound)",)
    if start is None:
        near = min(mode.equilibria, key=lambda e: abs(e.arc_length - mode.start_arc_length), default=None)
        if near is not None and near.kind == "maximum":
            flags.append(f"the start's nearest equilibrium (arc {near.arc_length:.4g} rad) has k = "
                         f"{near.stiffness:.4g} N m/rad < 0: unstable (the posture lies beyond the centre of curvature)")
        else:
            flags.append("the start lies in no stable equilibrium's basin")
        return tuple(flags)
    if start.damping <= 0:
        flags.append(f"the null-space damping is d = {start.damping:.4g} N m s/rad <= 0: the elbow never settles"
                     " (a negative damping gain pumps energy in)")
    elif start.damping_ratio < LOW_DAMPING_RATIO:
        flags.append(f"damping ratio zeta = {start.damping_ratio:.3g} < {LOW_DAMPING_RATIO}: the elbow oscillates")
    for name, sampled in (("the start", mode.start_sampled), ("the equilibrium", start.sampled)):
        if not sampled.controller_stable:
            flags.append(f"at {name} the sampled loop is past its limit at {sampled.control_rate:g} Hz: largest "
                         f"eigenvalue of H^-1 G is {sampled.controller_eigenvalue:.4g} 1/s > 2/T; stable above "
                         f"{sampled.controller_min_rate:.4g} Hz")
            break
        if not sampled.nullspace_stable:
            flags.append(f"at {name} the null-space mode is unstable at {sampled.control_rate:g} Hz (d <= (T/2) k or"
                         f" D T/m >= 2); stable above {sampled.nullspace_min_rate:.4g} Hz")
            break
    return tuple(flags)


def _checked_parameterization(arm: Arm, controller: str) -> GainParameterization:
    """The controller's :class:`GainParameterization`, its option names checked against the controller's own."""
    names = parameterization(controller)
    accepted = accepted_options(arm, controller)
    missing = [n for n in (names.stiffness, names.damping) if n is not None and n not in accepted]
    if missing:  # a controller renamed its options: fail loudly rather than pass a wrong keyword
        raise InvalidInputError(f"{controller} no longer takes {', '.join(missing)}; its options: "
                                f"{', '.join(sorted(accepted))}")
    return names


def _default_stiffness(arm: Arm, controller: str, fixed: dict[str, Any]) -> float:
    """The preset's own posture stiffness ``s`` (its default), from the law it reports."""
    options = {k: v for k, v in fixed.items() if k not in ("target", "task", "posture")}
    law = getattr(build(arm, controller, **options), "nullspace_law", None)
    return 0.0 if law is None else float(np.max(law.stiffness))


def _free_advice(mode: NullspaceMode, names: GainParameterization, requests: list[str]) -> GainAdvice:
    """No posture term (libfranka): nothing to tune; say so for every request."""
    free = mode.free
    assert free is not None
    unmet = tuple(f"{request}: {free.reason}; {names.controller} has no null-space gain to set"
                  for request in requests)
    return GainAdvice(gains={}, stiffness=0.0, damping=free.arm_damping, damping_ratio=float("nan"),
                      settle_time=float("inf"), omega=0.0, unmet=unmet, flags=gain_flags(mode), mode=mode)


def nullspace_gains(arm: Arm, q_or_curve: ArrayLike | SelfMotionCurve, controller: str = "cartesian-impedance", *,
                    settle_time: float | None = None, damping_ratio: float | None = None,
                    disturbance: ArrayLike | None = None, posture: ArrayLike | None = None,
                    control_rate: float | None = None, joint_dynamics: Any = True, options: TraceOptions | None = None,
                    **fixed: Any) -> GainAdvice:
    """The gains of ``controller``'s parameterization that meet the requests at the start's equilibrium.

    ``arm``, ``q_or_curve``, ``posture``, ``control_rate``, ``joint_dynamics``, ``options`` (the tracer's): as
    :func:`~selfmotion.nullspace.mode.nullspace_mode`.

    Args:
        controller: a torque controller or preset (:mod:`.parameterization`): the gains come back under its own
            option names (``nullspace_stiffness`` and ``nullspace_damping``; franka-ros's one
            ``nullspace_stiffness``; robosuite-osc's ``nullspace_kp``; isaaclab-osc's ``nullspace_stiffness`` and
            ``nullspace_damping_ratio``); libfranka has none: the advice says the elbow is free.
        settle_time: 2 % settle time, s.  damping_ratio: ``zeta``.
        disturbance: a constant joint torque budget ``tau_d`` (n,), N m, to keep inside the margin.
        **fixed: other options of the preset (task gains, the stiffness option to keep when only a damping
            ratio is asked).
    """
    if settle_time is None and damping_ratio is None and disturbance is None:
        raise InvalidInputError("give a settle_time, a damping_ratio or a disturbance to design the gains for")
    for value, name in ((settle_time, "settle_time"), (damping_ratio, "damping_ratio")):
        if value is not None and not (np.isfinite(value) and value > 0):
            raise InvalidInputError(f"{name} must be a positive number, got {value!r}")
    names = _checked_parameterization(arm, controller)
    q_or_curve = traced_curve(arm, q_or_curve, options, "q")  # traced once, for every trial below
    common: dict[str, Any] = dict(posture=posture, control_rate=control_rate, joint_dynamics=joint_dynamics)
    requests = [name for name, value in (("settle_time", settle_time), ("damping_ratio", damping_ratio),
                                         ("disturbance", disturbance)) if value is not None]
    if names.stiffness is None:
        return _free_advice(nullspace_mode(arm, q_or_curve, controller, **common, **fixed), names, requests)
    stiffness_name = names.stiffness
    kept = fixed.pop(stiffness_name, None)
    kept_damping = fixed.pop(names.damping or "", None)
    unit = names.options(1.0, 1.0)
    base = nullspace_mode(arm, q_or_curve, controller, **common, **unit, **fixed)
    if base.free is not None:  # a posture term switched off by another option (isaaclab nullspace_control="none")
        return _free_advice(base, names, requests)
    start = base.start_mode
    if start is None:
        raise InvalidInputError("the start lies in no stable equilibrium's basin for this posture: no gains make it "
                                "settle there (move the posture onto the curve or toward the centre of curvature)")
    curve, k1, m, d_arm = base.curve, start.equilibrium.stiffness, start.mass, start.arm_damping
    d1 = start.controller_damping / names.damping_gain(1.0, unit.get(names.damping or ""))  # d per unit D
    unmet: list[str] = []
    need = 0.0
    if disturbance is not None:
        torque = np.asarray(disturbance, dtype=float)
        push = float(start.equilibrium.tangent @ torque)
        margin = start.margin_plus if push > 0 else start.margin_minus
        need = abs(push) / (k1 * margin.distance) if np.isfinite(margin.distance) and margin.distance > 0 else 0.0
        if margin.distance == 0:
            unmet.append("disturbance: the equilibrium is at a joint limit already")
    zeta = DEFAULT_DAMPING_RATIO if damping_ratio is None else float(damping_ratio)
    if names.damping_form == "tied":  # one gain, damping tied to it
        def settle_of(log_s: float) -> float:
            trial = nullspace_mode(arm, curve, controller, **common, **names.options(float(np.exp(log_s))), **fixed)
            assert trial.start_mode is not None
            return trial.start_mode.settle_time
        scale = need
        if settle_time is not None:
            try:
                scale = max(float(np.exp(brentq(lambda x: settle_of(x) - settle_time, np.log(1e-4), np.log(1e5)))), 0)
            except ValueError:
                unmet.append(f"settle_time: no {stiffness_name} in [1e-4, 1e5] gives {settle_time:g} s")
        elif kept is not None:
            scale = float(kept)
        elif need == 0.0:
            scale = _default_stiffness(arm, controller, fixed)
        if scale < need:
            unmet.append(f"settle_time: the disturbance needs {stiffness_name} >= {need:.4g} (settles faster)")
            scale = need
        if damping_ratio is not None:
            unmet.append(f"damping_ratio: {controller} ties its damping to {stiffness_name}; zeta is what it is")
        gains: dict[str, Any] = names.options(scale)
    else:
        if settle_time is not None:
            omega = 4.0 / (zeta * settle_time) if zeta <= 1 else 4.0 / (settle_time * (zeta - np.sqrt(zeta ** 2 - 1)))
            scale = m * omega ** 2 / k1
        elif kept is not None:
            scale = float(kept)
        else:
            scale = max(need, _default_stiffness(arm, controller, fixed) if need == 0.0 else 0.0)
        if scale < need:
            unmet.append(f"settle_time: the disturbance needs {stiffness_name} >= {need:.4g}, which settles faster")
            scale = need
        if scale <= 0:
            raise InvalidInputError(f"give a settle_time or a {stiffness_name} with the damping ratio")
        damping_gain = (2.0 * zeta * np.sqrt(scale * k1 * m) - d_arm) / d1
        if damping_gain < 0:
            unmet.append(f"damping_ratio: the joints' own damping {d_arm:.4g} N m s/rad alone gives more than "
                         f"zeta = {zeta:g}")
            damping_gain = 0.0
        del kept_damping  # replaced by the designed damping
        gains = names.options(float(scale), float(damping_gain))
    final = nullspace_mode(arm, curve, controller, **common, **gains, **fixed)
    mode = final.start_mode
    if mode is None:
        raise InvalidInputError("the recommended gains leave the start in no stable basin")
    return GainAdvice(gains=gains, stiffness=mode.equilibrium.stiffness, damping=mode.damping,
                      damping_ratio=mode.damping_ratio, settle_time=mode.settle_time, omega=mode.omega,
                      unmet=tuple(unmet), flags=gain_flags(final), mode=final,
                      tied=names.tied(float(gains[stiffness_name])))


__all__ = ["GainAdvice", "gain_flags", "nullspace_gains", "settle_formula"]

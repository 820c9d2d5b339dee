"""Which null-space law the mode analysis sees: a preset name, a controller step object, or a posture callable.

:func:`resolve_law` turns what the user gave into a :class:`ResolvedLaw`: a controller step object
whose torque ``tau(q, qd)`` can be probed (THEORY.md, "The self-motion mode of a controller":
``f = u^T (tau(q, 0) - g)``, ``d = -u^T d tau / d qd u``), and, where the controller reports it,
its :class:`~selfmotion.controllers.nullspace_law.NullspaceLaw` (the analytic split). The controller
holds the curve's target and the posture ``q_n`` (default: the curve's start).

A posture callable ``tau_0(q, qd) -> (n,)`` N m is wrapped as the torque ``tau_0 + g`` (gravity
compensated, the default) or ``tau_0``; it has no :class:`NullspaceLaw`: only the probe applies.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass, replace
from typing import Any, Callable

import numpy as np

from ..controllers import CONTROLLERS, PAPER_SCHEMES, controller, sampled_options
from ..controllers.base import Controller
from ..controllers.nullspace_law import NullspaceLaw
from ..errors import InvalidInputError
from ..robots.base import Arm
from ..typing import Array

PostureCallable = Callable[[Array, Array], Any]


class PostureTorqueController:
    """A posture law ``tau_0(q, qd)`` as a controller step object: ``tau = tau_0 (+ g)`` (no task force).

    ``u^T J^T F = 0`` along the curve, so the task force it lacks never changes the self-motion mode.
    """

    name = "posture-callable"

    def __init__(self, arm: Arm, law: PostureCallable, compensate_gravity: bool = True) -> None:
        self.arm = arm
        self.law = law
        self.compensate_gravity = bool(compensate_gravity)
        self.last_qdd: Array = np.zeros(arm.n)
        self.last_tau: Array = np.zeros(arm.n)

    def reset(self) -> None:
        """Nothing is held."""

    def step(self, q: Array, qd: Array, t: float) -> Array:
        """``tau_0(q, qd) (+ g(q))``, N m."""
        tau = np.asarray(self.law(q, qd), dtype=float)
        if tau.shape != (self.arm.n,) or not np.all(np.isfinite(tau)):
            raise InvalidInputError(f"the posture law must return {self.arm.n} finite torques (N m), got {tau!r}")
        if self.compensate_gravity:
            tau = tau + self.arm.gravity(q)
        self.last_tau = tau
        return tau


@dataclass(frozen=True, eq=False)
class ResolvedLaw:
    """The controller to probe, its law (``None`` for a callable), its posture ``q_n`` and gravity handling."""

    controller: Any
    law: NullspaceLaw | None
    posture: Array | None
    compensates_gravity: bool
    name: str


def accepted_options(arm: Arm, scheme: str) -> set[str]:
    """The keyword options of the torque controller ``scheme`` (built once with its defaults to find its class)."""
    cls = type(controller(arm, scheme))
    return {name for name, p in inspect.signature(cls).parameters.items() if p.kind is inspect.Parameter.KEYWORD_ONLY}


def resolve_law(arm: Arm, target: Any, start: Array, given: Any, posture: Array | None,
                gains: dict[str, Any], compensate_gravity: bool = True) -> ResolvedLaw:
    """A :class:`ResolvedLaw` from a preset name (built with ``gains``), a controller object or a callable."""
    if isinstance(given, str):
        if given in PAPER_SCHEMES:
            raise InvalidInputError(f"{given} is an acceleration-level scheme with no null-space posture law; "
                                    "give a torque controller (e.g. cartesian-impedance)")
        if given not in CONTROLLERS:
            raise InvalidInputError(f"unknown controller {given!r}; choose one of: "
                                    f"{', '.join(c for c in CONTROLLERS if c not in PAPER_SCHEMES)}")
        options = dict(gains)
        _refuse_per_cycle(given, [name for name, value in options.items() if value is not None])
        accepted = accepted_options(arm, given)
        if "target" in accepted:
            options.setdefault("target", target)
        if "posture" in accepted:
            options.setdefault("posture", start if posture is None else posture)
        built = controller(arm, given, **options)
        return _from_controller(built, start, posture)
    if gains:
        raise InvalidInputError(f"gains ({', '.join(sorted(gains))}) go with a preset name; "
                                "a controller object or a posture callable carries its own")
    if isinstance(given, Controller) or hasattr(given, "step"):
        return _from_controller(given, start, posture)
    if callable(given):
        wrapped = PostureTorqueController(arm, given, compensate_gravity)
        return ResolvedLaw(wrapped, None, posture, wrapped.compensate_gravity, wrapped.name)
    raise InvalidInputError("controller must be a preset name, a controller step object, or a posture law "
                            "callable tau_0(q, qd)")


def _refuse_per_cycle(name: str, given: list[str]) -> None:
    """A preset's per-cycle options (franka-ros's ``delta_tau_max``, ``filter_params``) make ``step`` depend on
    the previous calls: the analysis is of the law they converge to, so they are refused, not probed."""
    stateful = sorted(set(sampled_options(name)) & set(given))
    if stateful:
        raise InvalidInputError(f"{name}'s {', '.join(stateful)} act per cycle on the last command: the mode "
                                "analysis is of the law itself (what they converge to); leave them out "
                                "(docs/nullspace-gains.md measures what they change in MuJoCo)")


def _from_controller(built: Any, start: Array, posture: Array | None) -> ResolvedLaw:
    _refuse_per_cycle(str(getattr(built, "name", "")),
                      [k for k in getattr(built, "sampled_options", {}) if getattr(built, k, None) is not None])
    law: NullspaceLaw | None = getattr(built, "nullspace_law", None)
    name = str(getattr(built, "name", type(built).__name__))
    if law is None:
        gravity = bool(getattr(built, "compensate_gravity", True))
        built.step(np.array(start, dtype=float), np.zeros(start.shape[0]), 0.0)  # its first step: hold the tip
        return ResolvedLaw(built, None, posture, gravity, name)
    if law.posture is None:  # the controller takes q_n (and the held tip) at its first step: the curve's start
        if posture is not None:
            raise InvalidInputError("this controller takes its posture q_n at its first step; build it with "
                                    "posture=... instead of passing posture here")
        built.step(np.array(start, dtype=float), np.zeros(start.shape[0]), 0.0)
        law = built.nullspace_law
        if law.posture is None:
            law = replace(law, posture=np.array(start, dtype=float))
    elif posture is not None and not np.allclose(law.posture, posture):
        raise InvalidInputError("posture given twice: the controller holds its own q_n; drop the posture argument")
    return ResolvedLaw(built, law, law.posture, law.compensates_gravity, name)

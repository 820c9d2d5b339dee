"""Controllers as step objects for a control loop: ``ctl = controller(arm, scheme, **options)``, ``tau = ctl.step(q, qd, t)``.

One implementation of each law, used by the built-in simulator (which
integrates ``ctl.last_qdd``) and by the MuJoCo engine (which applies the torque):

* the paper's schemes (:mod:`~selfmotion.controllers.paper_schemes`) as computed-torque controllers;
* ``cartesian-impedance`` (:mod:`~selfmotion.controllers.impedance`, the textbook Cartesian impedance law);
* ``operational-space`` (:mod:`~selfmotion.controllers.operational_space`, Khatib 1987);
* the presets, each a published controller exactly as written (:data:`PRESETS`): ``franka-ros``,
  ``franka-ros2``, ``libfranka`` (:mod:`~selfmotion.controllers.franka`), ``robosuite-osc``
  (:mod:`~selfmotion.controllers.robosuite`) and ``isaaclab-osc`` (:mod:`~selfmotion.controllers.isaaclab`); each names its source (``ctl.source``), its control
  rate (``ctl.control_rate``, Hz) and who compensates gravity.

``step()`` returns the torque the arm's joints feel (what a simulator applies); ``command_torque()``
what is sent to the robot's interface: a Franka adds ``g(q)`` itself, so a Franka preset's
``command_torque()`` is ``step() - g(q)``; elsewhere the two are the same torque.
"""

from __future__ import annotations

import inspect
from typing import Any

from ..errors import InvalidInputError
from ..robots.base import Arm
from .base import Controller, PostureLaw, TaskReference
from .franka import FRANKA_PRESETS
from .impedance import CartesianImpedanceController
from .operational_space import OperationalSpaceController
from .paper_schemes import PAPER_SCHEMES, SchemeController
from .isaaclab import IsaacLabOscController
from .robosuite import RobosuiteOscController

__all__ = ["CONTROLLERS", "PAPER_SCHEMES", "PRESETS", "TORQUE_CONTROLLERS", "controller_class", "Controller", "controller",
           "SchemeController", "CartesianImpedanceController", "OperationalSpaceController",
           "PostureLaw", "TaskReference", "controller_options", "default_control_rate", "sampled_options",
           "DEFAULT_CONTROL_RATE"]

_TORQUE_CLASSES = {"cartesian-impedance": CartesianImpedanceController,
                   "operational-space": OperationalSpaceController}
#: Controllers that compute a torque law directly (not an acceleration-level scheme).
TORQUE_CONTROLLERS: tuple[str, ...] = tuple(_TORQUE_CLASSES)
_PRESET_CLASSES: dict[str, type] = {**FRANKA_PRESETS, RobosuiteOscController.name: RobosuiteOscController,
                                    IsaacLabOscController.name: IsaacLabOscController}
#: Published controllers exactly as written, each with its own options and defaults (``ctl.source``).
PRESETS: tuple[str, ...] = tuple(_PRESET_CLASSES)
#: Every name :func:`controller` accepts.
CONTROLLERS: tuple[str, ...] = PAPER_SCHEMES + TORQUE_CONTROLLERS + PRESETS


def _options_of(cls: type) -> list[str]:
    return [name for name, p in inspect.signature(cls).parameters.items()
            if p.kind is inspect.Parameter.KEYWORD_ONLY]


def controller_class(scheme: str) -> type:
    """The class behind the controller called ``scheme``; an unknown name is an :class:`InvalidInputError`."""
    if scheme in PAPER_SCHEMES:
        return SchemeController
    if scheme in _TORQUE_CLASSES:
        return _TORQUE_CLASSES[scheme]
    if scheme in _PRESET_CLASSES:
        return _PRESET_CLASSES[scheme]
    raise InvalidInputError(f"unknown controller {scheme!r}; choose one of: {', '.join(CONTROLLERS)}")


def controller_options(scheme: str) -> list[str]:
    """The keyword options the controller ``scheme`` takes."""
    return _options_of(controller_class(scheme))


#: The MuJoCo engine's control rate where a controller names none (Hz).
DEFAULT_CONTROL_RATE = 1000.0


def default_control_rate(ctl: Any) -> float:
    """The rate ``ctl`` runs at on its robot (a preset's ``control_rate``, Hz), else :data:`DEFAULT_CONTROL_RATE`."""
    return float(getattr(ctl, "control_rate", DEFAULT_CONTROL_RATE))


def sampled_options(scheme: str) -> dict[str, Any]:
    """The per-cycle options a preset runs with on its robot (franka-ros: torque-rate saturation and filter),
    which a sampled engine passes by default; ``{}`` for every other controller."""
    return dict(getattr(_PRESET_CLASSES.get(scheme), "sampled_options", {}))


def controller(arm: Arm, scheme: str, **options: Any) -> Controller:
    """The controller called ``scheme`` for ``arm``, built once: call ``step(q, qd, t) -> tau`` every cycle.

    Args:
        arm: the arm model whose dynamics the controller uses.
        scheme: one of :data:`CONTROLLERS`.
        **options: keywords of the controller's class. Paper schemes
            (:class:`SchemeController`): ``task``, ``target``, ``feedback_gains``,
            ``damping``. ``cartesian-impedance`` / ``operational-space``: ``task``,
            ``target``, ``stiffness``, ``task_damping``, ``nullspace_stiffness``,
            ``nullspace_damping``, ``posture``, ``compensate_coriolis``, ``compensate_gravity``
            (``cartesian-impedance`` also ``projector_damping``, ``orientation_error``). A preset
            (:data:`PRESETS`): its own (``selfmotion controllers`` lists them).

    Raises:
        InvalidInputError: not an arm model, an unknown scheme, or an option it does not take.
    """
    if not isinstance(arm, Arm):
        hint = f" (load it first: sm.load({arm!r}))" if isinstance(arm, str) else ""
        raise InvalidInputError(f"controller needs an arm model, got {type(arm).__name__} {arm!r}{hint}")
    cls = controller_class(scheme)
    allowed = _options_of(cls)
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise InvalidInputError(f"{scheme} takes the options {', '.join(allowed)}; unknown: {', '.join(unknown)}")
    if cls is SchemeController:
        return SchemeController(arm, scheme, **options)
    built: Controller = cls(arm, **options)
    return built

"""Controllers as step objects for a control loop: ``ctl = controller(arm, scheme, **options)``, ``tau = ctl.step(q, qd, t)``.

One implementation of each law, used by the built-in simulator (which
integrates ``ctl.last_qdd``) and by the MuJoCo engine (which applies the torque):

* the paper's schemes (:mod:`~selfmotion.controllers.paper_schemes`) as computed-torque controllers;
* ``cartesian-impedance`` (:mod:`~selfmotion.controllers.impedance`, Franka's example controller);
* ``operational-space`` (:mod:`~selfmotion.controllers.operational_space`, Khatib 1987).
"""

from __future__ import annotations

import inspect
from typing import Any

from ..errors import InvalidInputError
from .base import Controller, PostureLaw, TaskReference
from .impedance import CartesianImpedanceController
from .operational_space import OperationalSpaceController
from .paper_schemes import PAPER_SCHEMES, SchemeController

__all__ = ["CONTROLLERS", "PAPER_SCHEMES", "TORQUE_CONTROLLERS", "Controller", "controller",
           "SchemeController", "CartesianImpedanceController", "OperationalSpaceController",
           "PostureLaw", "TaskReference"]

_TORQUE_CLASSES = {"cartesian-impedance": CartesianImpedanceController,
                   "operational-space": OperationalSpaceController}
#: Controllers that compute a torque law directly (not an acceleration-level scheme).
TORQUE_CONTROLLERS: tuple[str, ...] = tuple(_TORQUE_CLASSES)
#: Every name :func:`controller` accepts.
CONTROLLERS: tuple[str, ...] = PAPER_SCHEMES + TORQUE_CONTROLLERS


def _options_of(cls: type) -> list[str]:
    return [name for name, p in inspect.signature(cls).parameters.items()
            if p.kind is inspect.Parameter.KEYWORD_ONLY]


def controller(arm: Any, scheme: str, **options: Any) -> Controller:
    """The controller called ``scheme`` for ``arm``, built once: call ``step(q, qd, t) -> tau`` every cycle.

    Args:
        arm: the arm model whose dynamics the controller uses.
        scheme: one of :data:`CONTROLLERS`.
        **options: keywords of the controller's class. Paper schemes
            (:class:`SchemeController`): ``task``, ``target``, ``feedback_gains``,
            ``damping``. ``cartesian-impedance`` / ``operational-space``: ``task``,
            ``target``, ``stiffness``, ``task_damping``, ``nullspace_stiffness``,
            ``nullspace_damping``, ``posture``, ``compensate_coriolis``, ``compensate_gravity``.

    Raises:
        InvalidInputError: an unknown scheme or an option it does not take.
    """
    if scheme in PAPER_SCHEMES:
        cls: type = SchemeController
    elif scheme in _TORQUE_CLASSES:
        cls = _TORQUE_CLASSES[scheme]
    else:
        raise InvalidInputError(f"unknown controller {scheme!r}; choose one of: {', '.join(CONTROLLERS)}")
    allowed = _options_of(cls)
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise InvalidInputError(f"{scheme} takes the options {', '.join(allowed)}; unknown: {', '.join(unknown)}")
    if cls is SchemeController:
        return SchemeController(arm, scheme, **options)
    built: Controller = cls(arm, **options)
    return built

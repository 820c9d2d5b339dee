"""Every controller as data: its source, defaults, projector, posture law and compensations (``selfmotion controllers``).

:func:`describe` gives one JSON-able dictionary per controller name. Presets carry a
:class:`~selfmotion.controllers.sources.ControllerSource`; the general laws and the paper's schemes a
reference in words. Option defaults are the class signature's, with ``None`` replaced by what it means.
"""

from __future__ import annotations

import inspect
from typing import Any

from .sources import ControllerSource
from . import PAPER_SCHEMES, PRESETS, controller_class, default_control_rate, sampled_options, CONTROLLERS

#: The laws that are not a copy of one file: what they are, in the same terms as a preset's source.
GENERAL = {
    "cartesian-impedance": {
        "reference": "textbook Cartesian impedance (Hogan 1985; Ott 2008), selfmotion.controllers.impedance",
        "gravity_by": "controller", "orientation_error": "log3(R_d R^T) = theta a (option 'quaternion': sin(theta/2) a)",
        "projector": "I - J^T (J J^T + lambda^2 I)^-1 J, lambda = projector_damping (default 0: kinematic)",
        "posture_law": "K_n (q_n - q) - D_n qd, K_n = 0 by default", "compensates": "c(q, qd) and g(q), options"},
    "operational-space": {
        "reference": "Khatib 1987, the operational space formulation, selfmotion.controllers.operational_space",
        "gravity_by": "controller", "orientation_error": "log3(R_d R^T) = theta a",
        "projector": "I - J^T Jbar^T, dynamically consistent",
        "posture_law": "K_n (q_n - q) - D_n qd, K_n = 0 by default",
        "compensates": "task-space Coriolis Lambda (J H^-1 c - Jdot qd) and g(q), options"},
}
PAPER = {"reference": "Maciejewski 1991, the paper's scheme as computed torque (selfmotion.controllers.paper_schemes)",
         "gravity_by": "controller", "orientation_error": "log3 (pose tasks), as the arm's task_error",
         "projector": "the scheme's own null-space term", "posture_law": "none (the scheme's homogeneous term)",
         "compensates": "the whole model: tau = H qdd + c + g"}

_NONE_MEANS = {"task": "hold the tip", "target": "the tip at the first step",
               "posture": "the configuration at the first step", "delta_tau_max": "off", "filter_params": "off",
               "task_damping": "2 sqrt(K)", "nullspace_damping": "2 sqrt(K_n)", "feedback_gains": "none"}


#: What a ``None`` default of the general laws stands for.
_GENERAL_DEFAULTS: dict[str, dict[str, Any]] = {"cartesian-impedance": {"stiffness": [200.0, 10.0]},
                     "operational-space": {"stiffness": 100.0, "task_damping": 20.0}}


def _options(cls: type, name: str) -> dict[str, Any]:
    """``{option: default}`` of ``cls``'s keyword-only arguments, ``None`` spelled out."""
    defaults: dict[str, Any] = {}
    preset_defaults = getattr(cls, "defaults", None)
    general = _GENERAL_DEFAULTS.get(name, {})
    for option, parameter in inspect.signature(cls).parameters.items():
        if parameter.kind is not inspect.Parameter.KEYWORD_ONLY:
            continue
        value = parameter.default
        if value is None and preset_defaults is not None and option == "stiffness":
            value = list(preset_defaults[0])
        elif value is None and preset_defaults is not None and option == "nullspace_stiffness":
            value = preset_defaults[1]
        elif value is None:
            value = general.get(option, _NONE_MEANS.get(option))
        defaults[option] = list(value) if isinstance(value, tuple) else value
    return defaults


def describe(name: str) -> dict[str, Any]:
    """One controller as a JSON-able dictionary (see the module docstring)."""
    cls = controller_class(name)
    entry: dict[str, Any] = {"name": name, "kind": ("preset" if name in PRESETS else
                                                    "paper scheme" if name in PAPER_SCHEMES else "general law")}
    source: ControllerSource | None = getattr(cls, "source", None)
    if source is not None:
        entry.update(source=source.url, repository=source.repository, path=source.path, commit=source.commit,
                     delegates_to=list(source.delegates_to), gravity_by=source.gravity_by,
                     orientation_error=source.orientation_error, projector=source.projector,
                     posture_law=source.posture_law, compensates=source.compensates)
    else:
        entry.update(GENERAL.get(name, PAPER))
    entry["control_rate"] = default_control_rate(cls)
    entry["options"] = _options(cls, name)
    entry["mujoco_engine_adds"] = sampled_options(name)
    return entry


def describe_all() -> list[dict[str, Any]]:
    """:func:`describe` of every name in :data:`~selfmotion.controllers.CONTROLLERS`."""
    return [describe(name) for name in CONTROLLERS]

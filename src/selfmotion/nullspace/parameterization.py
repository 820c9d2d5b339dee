"""Each torque controller's null-space gains as its author names them, and how they map to ``K_n``/``kp`` and ``D``.

The mode analysis works with the posture law's stiffness gain ``s`` (``K_n`` N m/rad for a joint spring,
``kp`` 1/s^2 for a mass-weighted law) and its damping gain ``D`` (``D_n`` N m s/rad, or ``kv`` 1/s), the
fields of :class:`~selfmotion.controllers.nullspace_law.NullspaceLaw`. A controller takes them as:

* ``"gain"``: ``D`` is an option of its own (``cartesian-impedance``, ``operational-space``:
  ``nullspace_stiffness``, ``nullspace_damping``);
* ``"ratio"``: a damping ratio ``zeta_ns`` with ``D = 2 sqrt(s) zeta_ns`` (``isaaclab-osc``:
  ``nullspace_stiffness``, ``nullspace_damping_ratio``);
* ``"tied"``: ``D = 2 sqrt(s)`` fixed by the source, one gain (``franka-ros``, ``franka-ros2``:
  ``nullspace_stiffness`` = the files' ``nullspace_stiffness_`` with damping ``2 sqrt(k_ns)``;
  ``robosuite-osc``: ``nullspace_kp`` = ``nullspace_torques``'s ``joint_kp`` with ``joint_kv = 2 sqrt(joint_kp)``);
* ``"none"``: no posture term (``libfranka``): no gain, the self-motion is free.

Every gain of these controllers is one scalar for all joints (``K_n = s I``), as in their sources.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from ..controllers import CONTROLLERS, PAPER_SCHEMES
from ..errors import InvalidInputError

DampingForm = Literal["gain", "ratio", "tied", "none"]


@dataclass(frozen=True)
class GainParameterization:
    """How ``controller`` names its posture gains (see the module docstring).

    Attributes:
        controller: the controller's name.
        posture_kind: ``"joint-spring"``, ``"mass-weighted"`` or ``"none"``.
        stiffness: the option that sets ``s`` (``None``: no posture term).
        damping: the option that sets the damping (``None`` where it is tied or absent).
        damping_form: ``"gain"``, ``"ratio"``, ``"tied"`` or ``"none"``.
        tied_name: how the source names the damping it ties to ``s`` (``"kv"``), or ``None``.
    """

    controller: str
    posture_kind: str
    stiffness: str | None
    damping: str | None
    damping_form: DampingForm
    tied_name: str | None = None

    @property
    def units(self) -> tuple[str, str]:
        """Units of ``s`` and ``D``."""
        return ("1/s^2", "1/s") if self.posture_kind == "mass-weighted" else ("N m/rad", "N m s/rad")

    def damping_gain(self, stiffness: float, damping_option: float | None = None) -> float:
        """``D`` of the law with ``s = stiffness`` and the damping option's value (tied: ``2 sqrt(s)``)."""
        if self.damping_form == "gain":
            if damping_option is None:
                raise InvalidInputError(f"{self.controller}: give {self.damping}")
            return float(damping_option)
        if self.damping_form == "ratio":
            return 2.0 * float(np.sqrt(stiffness)) * (1.0 if damping_option is None else float(damping_option))
        if self.damping_form == "tied":
            return 2.0 * float(np.sqrt(stiffness))
        return 0.0

    def options(self, stiffness: float, damping: float | None = None) -> dict[str, Any]:
        """The controller's options for ``s`` and ``D`` (``damping`` ignored where tied; refused where impossible)."""
        if self.stiffness is None:
            raise InvalidInputError(f"{self.controller} has no null-space term: there are no gains to set")
        options = {self.stiffness: float(stiffness)}
        if self.damping_form == "gain" and damping is not None:
            options[self.damping] = float(damping)  # type: ignore[index]
        elif self.damping_form == "ratio" and damping is not None:
            if stiffness <= 0:
                if damping > 0:
                    raise InvalidInputError(f"{self.controller} sets its damping as a ratio of 2 sqrt("
                                            f"{self.stiffness}): with {self.stiffness} = 0 it has none")
                options[self.damping] = 0.0  # type: ignore[index]
            else:
                options[self.damping] = float(damping) / (2.0 * float(np.sqrt(stiffness)))  # type: ignore[index]
        return options

    def tied(self, stiffness: float) -> dict[str, float]:
        """The damping the source derives from ``s`` (tied form only), under the source's name."""
        if self.damping_form != "tied":
            return {}
        return {str(self.tied_name): 2.0 * float(np.sqrt(stiffness))}


_JOINT_SPRING: dict[str, Any] = dict(posture_kind="joint-spring", stiffness="nullspace_stiffness")
#: Every torque controller's parameterization, by name.
PARAMETERIZATIONS: dict[str, GainParameterization] = {
    "cartesian-impedance": GainParameterization("cartesian-impedance", damping="nullspace_damping",
                                                damping_form="gain", **_JOINT_SPRING),
    "operational-space": GainParameterization("operational-space", damping="nullspace_damping",
                                              damping_form="gain", **_JOINT_SPRING),
    "franka-ros": GainParameterization("franka-ros", damping=None, damping_form="tied",
                                       tied_name="nullspace_damping (2 sqrt(nullspace_stiffness))",
                                       **_JOINT_SPRING),
    "franka-ros2": GainParameterization("franka-ros2", damping=None, damping_form="tied",
                                        tied_name="nullspace_damping (2 sqrt(nullspace_stiffness))",
                                        **_JOINT_SPRING),
    "libfranka": GainParameterization("libfranka", posture_kind="none", stiffness=None, damping=None,
                                      damping_form="none"),
    "robosuite-osc": GainParameterization("robosuite-osc", posture_kind="mass-weighted", stiffness="nullspace_kp",
                                          damping=None, damping_form="tied",
                                          tied_name="kv (joint_kv = 2 sqrt(nullspace_kp))"),
    "isaaclab-osc": GainParameterization("isaaclab-osc", posture_kind="mass-weighted",
                                         stiffness="nullspace_stiffness", damping="nullspace_damping_ratio",
                                         damping_form="ratio"),
}


def parameterization(controller: str) -> GainParameterization:
    """The :class:`GainParameterization` of the torque controller ``controller``."""
    if controller in PARAMETERIZATIONS:
        return PARAMETERIZATIONS[controller]
    torque = ", ".join(c for c in CONTROLLERS if c not in PAPER_SCHEMES)
    if controller in PAPER_SCHEMES:
        raise InvalidInputError(f"{controller!r} is not a torque controller with a posture spring (an "
                                f"acceleration-level scheme); choose one of: {torque}")
    raise InvalidInputError(f"{controller!r} is not a torque controller with a posture spring; choose one of: "
                            f"{torque}")


__all__ = ["PARAMETERIZATIONS", "GainParameterization", "parameterization"]

"""selfmotion: kinetic analysis of redundant robot arms.

Implements A. A. Maciejewski, "Kinetic Limitations on the Use of Redundancy
in Robotic Manipulators", IEEE Trans. Robotics and Automation 7(2), 1991:
the torque needed to sustain a self-motion (null-space motion with the end
effector still), its inertial (curvature) and Coriolis/centrifugal parts, and
the configurations where Hollerbach-Suh local torque minimization is stable.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

# Public names, imported on first use so that ``import selfmotion`` stays fast.
_PUBLIC = {
    "load": "selfmotion.robots.catalog",
    "available_robots": "selfmotion.robots.catalog",
    "PlanarArm": "selfmotion.robots.planar",
    "paper_arm": "selfmotion.robots.planar",
    "UrdfArm": "selfmotion.robots.urdf",
    "JointLimits": "selfmotion.robots.base",
    "trace": "selfmotion.tracing",
    "SelfMotionCurve": "selfmotion.tracing",
    "simulate": "selfmotion.simulation",
    "controller": "selfmotion.controllers",
    "SimulationResult": "selfmotion.simulation",
    "reproduce": "selfmotion.paper",
    "directional_kinetics": "selfmotion.directions",
    "most_unstable_direction": "selfmotion.directions",
}

# ``kinetics`` is both a module and its main function: import it eagerly so the
# package attribute is the function, whatever is imported first.
from .kinetics import Kinetics, MaxSpeed, kinetics  # noqa: E402

__all__ = sorted([*_PUBLIC, "Kinetics", "MaxSpeed", "kinetics"]) + ["__version__"]


def __getattr__(name: str) -> Any:
    if name in _PUBLIC:
        return getattr(importlib.import_module(_PUBLIC[name]), name)
    raise AttributeError(f"module 'selfmotion' has no attribute {name!r}")


def __dir__() -> list[str]:
    return __all__

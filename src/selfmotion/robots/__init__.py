"""Arm models: the protocol, the closed-form planar arm, URDF arms and the catalog."""

from __future__ import annotations

from typing import Any

from .base import Arm, JointLimits, inverse_dynamics, wrap_angles
from .planar import PlanarArm, paper_arm, uniform_planar_arm

__all__ = [
    "Arm", "JointLimits", "PlanarArm", "UrdfArm", "inverse_dynamics", "wrap_angles",
    "paper_arm", "uniform_planar_arm", "load", "available_robots",
]


def __getattr__(name: str) -> Any:
    # Pinocchio is imported only when a URDF arm is asked for.
    if name == "UrdfArm":
        from .urdf import UrdfArm

        return UrdfArm
    if name in {"load", "available_robots"}:
        from . import catalog

        return getattr(catalog, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")

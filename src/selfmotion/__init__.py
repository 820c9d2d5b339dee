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

from ._version import __version__

# Public names, imported on first use so that ``import selfmotion`` stays fast.
_PUBLIC = {
    "load": "selfmotion.robots.catalog",
    "available_robots": "selfmotion.robots.catalog",
    "PlanarArm": "selfmotion.robots.planar",
    "paper_arm": "selfmotion.robots.planar",
    "UrdfArm": "selfmotion.robots.urdf",
    "JointLimits": "selfmotion.robots.base",
    "trace": "selfmotion.tracing",
    "trace_all": "selfmotion.tracing",
    "TraceOptions": "selfmotion.continuation",
    "SelfMotionCurve": "selfmotion.curve",
    "Arm": "selfmotion.robots.base",
    "simulate": "selfmotion.simulation",
    "controller": "selfmotion.controllers",
    "SimulationResult": "selfmotion.simulation",
    "initial_self_motion": "selfmotion.simulation",
    "lap_speed_factors": "selfmotion.speed_law",
    "reduce_or_wait": "selfmotion.speed_law",
    "reproduce": "selfmotion.paper",
    "PaperSettings": "selfmotion.paper.settings",
    "PaperReport": "selfmotion.paper.results",
    "directional_kinetics": "selfmotion.directions",
    "most_unstable_direction": "selfmotion.directions",
    "growth_rate_form": "selfmotion.directions",
    # errors: every one a SelfMotionError
    "SelfMotionError": "selfmotion.errors",
    "InvalidInputError": "selfmotion.errors",
    "UnknownRobotError": "selfmotion.errors",
    "UnknownFrameError": "selfmotion.errors",
    "MissingDependencyError": "selfmotion.errors",
    "UrdfError": "selfmotion.errors",
    "SingularConfigurationError": "selfmotion.errors",
    "UnreachableTargetError": "selfmotion.errors",
    "RedundancyError": "selfmotion.errors",
    "OutputError": "selfmotion.errors",
    "SeveralCurvesError": "selfmotion.errors",
    "StepBudgetError": "selfmotion.errors",
    "TracingCheckError": "selfmotion.errors",
    "fastest_self_motion": "selfmotion.fastest",
    "speed_law_coefficients": "selfmotion.controller_speed_law",
    "predict_speed": "selfmotion.controller_speed_law",
    "FastestSelfMotion": "selfmotion.fastest",
    "nullspace_mode": "selfmotion.nullspace",
    "nullspace_gains": "selfmotion.nullspace",
    "NullspaceMode": "selfmotion.nullspace",
    "StableMode": "selfmotion.nullspace",
    "Equilibrium": "selfmotion.nullspace",
    "LimitMargin": "selfmotion.nullspace",
    "SampledLimits": "selfmotion.nullspace",
    "GainAdvice": "selfmotion.nullspace",
    "JointDynamics": "selfmotion.nullspace",
}

# ``kinetics`` and ``atlas`` are both a module and its main function: import them
# eagerly so that the package attribute is the function, whatever is imported first
# (``from selfmotion.atlas import grid`` still reaches the module).
from .pointwise import Kinetics, KineticsBatch, kinetics, kinetics_batch  # noqa: E402
from .pointwise import MaxSpeed, MaxSpeedBatch  # noqa: E402
from .atlas import Atlas, atlas  # noqa: E402

__all__ = sorted([*_PUBLIC, "Atlas", "Kinetics", "KineticsBatch", "MaxSpeed", "MaxSpeedBatch", "atlas", "kinetics",
                  "kinetics_batch"]) + ["__version__"]


def __getattr__(name: str) -> Any:
    if name in _PUBLIC:
        return getattr(importlib.import_module(_PUBLIC[name]), name)
    raise AttributeError(f"module 'selfmotion' has no attribute {name!r}")


def __dir__() -> list[str]:
    return __all__

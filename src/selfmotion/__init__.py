"""selfmotion: kinetic analysis of redundant robot arms.

Implements A. A. Maciejewski, "Kinetic Limitations on the Use of Redundancy
in Robotic Manipulators", IEEE Trans. Robotics and Automation 7(2), 1991:
the torque needed to sustain a self-motion (null-space motion with the end
effector still), its inertial (curvature) and Coriolis/centrifugal parts, and
the configurations where Hollerbach-Suh local torque minimization is stable.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ._version import __version__

# Public names, imported on first use so that ``import selfmotion`` stays fast. No subpackage or module is
# named like a public function (``selfmotion.pointwise`` holds ``kinetics``, ``selfmotion.atlases`` ``atlas``), so
# importing a submodule never rebinds one of these names.
_PUBLIC = {
    "kinetics": "selfmotion.pointwise",
    "kinetics_batch": "selfmotion.pointwise",
    "Kinetics": "selfmotion.pointwise",
    "KineticsBatch": "selfmotion.pointwise",
    "MaxSpeed": "selfmotion.pointwise",
    "MaxSpeedBatch": "selfmotion.pointwise",
    "atlas": "selfmotion.atlases",
    "Atlas": "selfmotion.atlases",
    "load": "selfmotion.robots.catalog",
    "available_robots": "selfmotion.robots.catalog",
    "PlanarArm": "selfmotion.robots.planar",
    "paper_arm": "selfmotion.robots.planar",
    "UrdfArm": "selfmotion.robots.urdf",
    "JointLimits": "selfmotion.robots.base",
    "trace": "selfmotion.curves.tracing",
    "trace_all": "selfmotion.curves.tracing",
    "TraceOptions": "selfmotion.curves.continuation",
    "SelfMotionCurve": "selfmotion.curves.curve",
    "Arm": "selfmotion.robots.base",
    "simulate": "selfmotion.simulation.run",
    "BuiltinEngine": "selfmotion.engines.choice",
    "MujocoEngine": "selfmotion.engines.choice",
    "controller": "selfmotion.controllers",
    "SimulationResult": "selfmotion.simulation.result",
    "initial_self_motion": "selfmotion.simulation.run",
    "lap_speed_factors": "selfmotion.speedlaws.torque_minimization",
    "reduce_or_wait": "selfmotion.speedlaws.torque_minimization",
    "reproduce": "selfmotion.paper",
    "PaperSettings": "selfmotion.paper.settings",
    "PaperReport": "selfmotion.paper.results",
    "directional_kinetics": "selfmotion.pointwise.directions",
    "most_unstable_direction": "selfmotion.pointwise.directions",
    "growth_rate_form": "selfmotion.pointwise.directions",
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
    "WorkEstimateError": "selfmotion.errors",
    "FolderInUseError": "selfmotion.errors",
    "WorkerLostError": "selfmotion.errors",
    "InfeasibleMotionError": "selfmotion.errors",
    "SolverRangeError": "selfmotion.errors",
    # warnings
    "UrdfWarning": "selfmotion.errors",
    "JointLimitWarning": "selfmotion.errors",
    "fastest_self_motion": "selfmotion.fastest",
    "speed_law_coefficients": "selfmotion.speedlaws.controller_law",
    "predict_speed": "selfmotion.speedlaws.controller_law",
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
    "nullspace_bench": "selfmotion.bench",
}

if TYPE_CHECKING:  # the same names for type checkers and the API docs; at run time __getattr__ imports them
    from .atlases import Atlas, atlas
    from .curves.continuation import TraceOptions
    from .speedlaws.controller_law import predict_speed, speed_law_coefficients
    from .controllers import controller
    from .curves.curve import SelfMotionCurve
    from .engines.choice import BuiltinEngine, MujocoEngine
    from .pointwise.directions import directional_kinetics, growth_rate_form, most_unstable_direction
    from .errors import (FolderInUseError, InfeasibleMotionError, InvalidInputError, JointLimitWarning,
                         MissingDependencyError, OutputError, RedundancyError, SelfMotionError, SeveralCurvesError,
                         SingularConfigurationError, SolverRangeError, StepBudgetError, TracingCheckError,
                         UnknownFrameError, UnknownRobotError, UnreachableTargetError, UrdfError, UrdfWarning,
                         WorkEstimateError, WorkerLostError)
    from .fastest import FastestSelfMotion, fastest_self_motion
    from .nullspace import (Equilibrium, GainAdvice, JointDynamics, LimitMargin, NullspaceMode, SampledLimits,
                            StableMode, nullspace_gains, nullspace_mode)
    from .paper.reproduction import reproduce
    from .paper.results import PaperReport
    from .paper.settings import PaperSettings
    from .pointwise import Kinetics, KineticsBatch, MaxSpeed, MaxSpeedBatch, kinetics, kinetics_batch
    from .robots.base import Arm, JointLimits
    from .robots.catalog import available_robots, load
    from .robots.planar import PlanarArm, paper_arm
    from .robots.urdf import UrdfArm
    from .simulation.result import SimulationResult
    from .simulation.run import initial_self_motion, simulate
    from .speedlaws.torque_minimization import lap_speed_factors, reduce_or_wait
    from .curves.tracing import trace, trace_all

__all__ = sorted(_PUBLIC) + ["__version__"]


def __getattr__(name: str) -> Any:
    if name in _PUBLIC:
        value = getattr(importlib.import_module(_PUBLIC[name]), name)
        # Bound here once imported: Python then finds it without calling __getattr__ again (each call
        # costs an import_module, about 2 us: a tenth of one sm.kinetics(panda, q)).
        globals()[name] = value
        return value
    raise AttributeError(f"module 'selfmotion' has no attribute {name!r}")


def __dir__() -> list[str]:
    return __all__

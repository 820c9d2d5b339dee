"""The self-motion mode of a controller (THEORY.md, "The self-motion mode of a controller").

:func:`nullspace_mode` (:mod:`.mode`): the potential, equilibria, stiffness, damping, margins and
sampled-control limits of a controller's null-space law along a traced curve; :func:`nullspace_gains`
(:mod:`.gains`): the gains that meet a settle time or damping ratio and a disturbance budget.
"""

from __future__ import annotations

from .disturbance import DisturbedEquilibrium
from .equilibria import Equilibrium
from .gains import GainAdvice, gain_flags, nullspace_gains
from .joint_dynamics import JointDynamics, declared_joint_dynamics
from .margins import LimitMargin
from .mode import nullspace_mode
from .results import NullspaceMode, StableMode
from .sampled import SampledLimits

__all__ = ["DisturbedEquilibrium", "Equilibrium", "GainAdvice", "JointDynamics", "LimitMargin", "NullspaceMode",
           "SampledLimits", "StableMode", "declared_joint_dynamics", "gain_flags", "nullspace_gains", "nullspace_mode"]

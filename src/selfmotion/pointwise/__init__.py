"""Self-motion kinetics at one configuration, or at a stack of them (Section II, r = 1).

* :mod:`~selfmotion.pointwise.evaluate`: :func:`kinetics` (one configuration) / :func:`kinetics_batch` (a stack);
* :mod:`~selfmotion.pointwise.result`: their results, :class:`Kinetics` and :class:`KineticsBatch`;
* :mod:`~selfmotion.pointwise.kinetic_kernels`: the compiled kinetic terms of the URDF path;
* :mod:`~selfmotion.pointwise.speed_limits`: the speed limits set by the joint limits;
* :mod:`~selfmotion.pointwise.fast_paths`: fast paths registered per arm type;
* :mod:`~selfmotion.pointwise.planar`: the planar 3-link closed form (registered here);
* :mod:`~selfmotion.pointwise.urdf`: the URDF arm's Pinocchio path (registered on first use: Pinocchio).
* :mod:`~selfmotion.pointwise.directions`: the kinetics along a null-space direction, for any r >= 1
  (:mod:`~selfmotion.pointwise.sphere`: the maximum of a cubic form over those directions).

The package is not called ``kinetics`` so that ``selfmotion.kinetics`` is always the function.
"""

from __future__ import annotations

from . import planar  # noqa: F401 - registers the planar closed form
from .evaluate import (BLOCK, JointLimitCheck, Kinetics, KineticsBatch, OnSingular, kinetics, kinetics_batch,
                       stack_kinetics, unchecked_kinetics, with_singular_rows)
from .fast_paths import FastPath, fast_path, register_fast_path
from .speed_limits import MaxSpeed, MaxSpeedBatch, max_speed, max_speed_batch

__all__ = ["BLOCK", "FastPath", "JointLimitCheck", "Kinetics", "KineticsBatch", "MaxSpeed", "MaxSpeedBatch",
           "OnSingular", "fast_path", "kinetics", "kinetics_batch", "max_speed", "max_speed_batch",
           "register_fast_path", "stack_kinetics", "unchecked_kinetics", "with_singular_rows"]

"""Seeded start poses of the bench: inside the joint limits, away from singularities, on their own curve.

A pose is a configuration ``q`` drawn uniformly from the middle of each joint's range (a fraction
``inset`` of the range kept clear at each end, so that a 0.2 rad push along the curve starts inside the
limits; a continuous joint draws from ``[-pi, pi)``). It is reachable by construction (its tip is
``x(q)``) and kept only if its singularity measure ``s_min / s_max`` of ``J``
(:func:`selfmotion.kinematics.linalg.singularity_measure`) is at least ``singularity_factor`` times
:data:`selfmotion.kinematics.linalg.SINGULARITY_TOLERANCE`. Draws use ``numpy.random.default_rng([seed, arm index])``:
the same seed gives the same poses on every machine.
"""

from __future__ import annotations

import numpy as np

from ..errors import InvalidInputError
from ..kinematics.linalg import SINGULARITY_TOLERANCE, singularity_measure
from ..robots.base import Arm
from ..typing import Array

#: Fraction of each joint's range kept clear at both ends.
DEFAULT_INSET = 0.1
#: A pose's singularity measure must be at least this many times SINGULARITY_TOLERANCE (issue 22: 10).
DEFAULT_SINGULARITY_FACTOR = 10.0
#: Draws per pose before giving up (a region of the joint space that is all singular).
MAX_DRAWS_PER_POSE = 1000


def sample_poses(arm: Arm, count: int, seed: int, arm_index: int = 0, *, inset: float = DEFAULT_INSET,
                 singularity_factor: float = DEFAULT_SINGULARITY_FACTOR) -> Array:
    """``count`` poses (count, n) of ``arm`` (module docstring), in the order drawn."""
    if not isinstance(count, (int, np.integer)) or count < 1:
        raise InvalidInputError(f"poses must be a positive integer, got {count!r}")
    if not 0.0 <= inset < 0.5:
        raise InvalidInputError(f"inset must be in [0, 0.5), got {inset!r}")
    limits = arm.limits
    lower = np.full(arm.n, -np.pi) if limits.lower is None else np.where(np.isfinite(limits.lower), limits.lower,
                                                                          -np.pi)
    upper = np.full(arm.n, np.pi) if limits.upper is None else np.where(np.isfinite(limits.upper), limits.upper,
                                                                         np.pi)
    span = upper - lower
    low, high = lower + inset * span, upper - inset * span
    rng = np.random.default_rng([int(seed), int(arm_index)])
    threshold = singularity_factor * SINGULARITY_TOLERANCE
    poses: list[Array] = []
    for _ in range(MAX_DRAWS_PER_POSE * count):
        q = rng.uniform(low, high)
        if singularity_measure(arm.jacobian(q)) >= threshold:
            poses.append(q)
            if len(poses) == count:
                return np.array(poses)
    raise InvalidInputError(f"found only {len(poses)} of {count} poses of {arm.name} at least {singularity_factor:g} x "
                            f"the singularity tolerance from a singularity; lower singularity_factor")

"""What an arm's joint coordinates are: their units (rad or m) and whether a configuration is within limits.

Revolute and continuous joints are angles in rad (torques in N m); prismatic
joints are lengths in m (forces in N). An arm says which is which with its
``revolute`` mask (:class:`~selfmotion.robots.base.Arm`).
"""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import JointLimitWarning
from ..typing import Array
from ..robots.base import Arm


def _mixed_unit(arm: Arm, angular: str, linear: str) -> str:
    """``angular``, ``linear`` (every joint prismatic), or "``angular`` (``linear`` for prismatic j3, ...)"."""
    revolute = np.asarray(arm.revolute, dtype=bool)
    prismatic = [name for name, angle in zip(arm.joint_names, revolute.tolist()) if not angle]
    if not prismatic:
        return angular
    if len(prismatic) == arm.n:
        return linear
    return f"{angular} ({linear} for prismatic {', '.join(prismatic)})"


def position_unit(arm: Arm) -> str:
    """Unit of ``q``: "rad", "m" (every joint prismatic), or "rad (m for prismatic j3, ...)".

    The same wording serves the joint velocities with "/s" appended by the caller.
    """
    return _mixed_unit(arm, "rad", "m")


def effort_unit(arm: Arm) -> str:
    """Unit of joint torques: "N m", "N" (every joint prismatic), or "N m (N for prismatic j3, ...)"."""
    return _mixed_unit(arm, "N m", "N")


def warn_outside_limits(arm: Arm, q: Array, purpose: str, *, stacklevel: int = 3) -> bool:
    """Warn with :class:`~selfmotion.errors.JointLimitWarning` if ``q`` (n,) or (batch, n) leaves the arm's
    position limits; returns whether it does.

    The analysis still runs (the model is defined there), but the real arm cannot be
    there. ``warnings.simplefilter("error", JointLimitWarning)`` turns it into a refusal.
    Cheap when inside: two comparisons and two ``any``.
    """
    limits = arm.limits
    lower, upper = limits.lower, limits.upper
    below = lower is not None and bool((q < lower).any())
    above = upper is not None and bool((q > upper).any())
    if not (below or above):  # the common case in two comparisons; the details below by JointLimits.outside
        return False
    rows = np.atleast_2d(q)
    low = np.full(arm.n, -np.inf) if lower is None else lower
    high = np.full(arm.n, np.inf) if upper is None else upper
    outside = limits.outside(rows)
    bad_rows = np.flatnonzero(outside.any(axis=1))
    first = int(bad_rows[0])
    revolute = np.asarray(arm.revolute, dtype=bool)
    details = []
    for joint in np.flatnonzero(outside[first]).tolist():
        value, unit = float(rows[first, joint]), "rad" if revolute[joint] else "m"
        bound = f"< lower {low[joint]:.6g}" if value < low[joint] else f"> upper {high[joint]:.6g}"
        details.append(f"{arm.joint_names[joint]} = {value:.6g} {bound} {unit}")
    where = f"row {first} of {len(rows)} ({len(bad_rows)} rows outside)" if q.ndim == 2 else "q"
    warnings.warn(
        f"{purpose}: {where} is outside the joint limits of {arm.name}: {'; '.join(details)}; the results"
        " hold for the model but the real arm cannot get there (warnings.simplefilter('error',"
        " selfmotion.errors.JointLimitWarning) refuses such configurations)",
        JointLimitWarning, stacklevel=stacklevel,
    )
    return True

"""Time-optimal self-motion: the fastest travel along a self-motion curve under joint limits.

Along a self-motion curve ``q(s)`` (arc length ``s``, unit tangent ``u``,
curvature vector ``kappa``) the torque is
``tau = (H u) s_ddot + (H kappa + c(q, u)) s_dot^2 + g`` (docs/theory.md,
"Time-optimal self-motion"): the sustaining torque ``t`` of (15) is the
velocity coefficient of a time-optimal path parameterization problem, solved
here by toppra (TOPP-RA, Pham & Pham 2018).

* :mod:`~selfmotion.fastest.stretch`: which stretch of the curve to travel (start, end, direction);
* :mod:`~selfmotion.fastest.path`: the curve as a C2 path with exact tangent and curvature at the grid;
* :mod:`~selfmotion.fastest.constraints`: torque, velocity and acceleration limits as toppra constraints;
* :mod:`~selfmotion.fastest.solve`: :func:`fastest_self_motion`;
* :mod:`~selfmotion.fastest.result`: :class:`FastestSelfMotion`;
* :mod:`~selfmotion.fastest.execute`: running the profile with feed-forward torque in a simulation.
"""

from __future__ import annotations

from .result import ACTIVE_TOLERANCE, Baselines, FastestSelfMotion, InfeasibleMotionError
from .solve import fastest_self_motion

__all__ = ["ACTIVE_TOLERANCE", "Baselines", "FastestSelfMotion", "InfeasibleMotionError", "fastest_self_motion"]

"""Which stretch of a self-motion curve to travel: start, end, direction and distance.

Points of a traced curve are given as configurations (located on the curve by
their distance to it, revolute joints modulo 2 pi) or as arc-length
coordinates of the curve (its ``arc_length`` axis, rad). On a closed curve the
coordinate runs on past either end (laps); "+" is the direction of the
oriented null vector ``u`` at the start (docs/theory.md, "Orientation convention").
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar

from .names import option
from ..curves.curve import SelfMotionCurve
from ..errors import InvalidInputError, SingularConfigurationError
from ..curves.ik import project_to_task
from ..robots.base import Arm, wrap_angles
from ..validation import as_vector
from .path import CurveSpline
from ..typing import Array
from ..kinematics.linalg import generalized_cross_product


#: A configuration counts as on the curve within this distance (rad) of it.
ON_CURVE_TOLERANCE = 1e-5
#: ... and when its tip is within this of the curve's target (task units: m, and rad for poses).
ON_TARGET_TOLERANCE = 1e-6


def place(arm: Arm, curve: SelfMotionCurve, spline: CurveSpline, where: Any, name: str,
           default: tuple[float, Array | None] | None = None) -> tuple[float, Array | None]:
    """``(sigma, q or None)`` of a point given as a configuration or as an arc-length coordinate."""
    if where is None:
        if default is None:
            raise InvalidInputError(f"give the {name}")
        return default
    if np.ndim(where) == 0:
        sigma = float(where)
        if not np.isfinite(sigma):
            raise InvalidInputError(f"the {name} arc length must be finite, got {where!r}")
        if curve.closed:
            return float(np.mod(sigma, curve.length)), None
        if not 0.0 <= sigma <= curve.length:
            raise InvalidInputError(f"the {name} arc length {sigma:g} rad is outside the traced curve [0, {curve.length:g}]")
        return sigma, None
    q = as_vector(where, arm.n, f"the {name} configuration")
    error = float(np.linalg.norm(arm.task_error(q, curve.target)))
    if error > ON_TARGET_TOLERANCE:
        raise InvalidInputError(
            f"the {name} configuration puts the tip {error:.3g} (m) away from the curve's target: start and end are "
            "not on one self-motion curve (the tip would have to move)")
    nearest = int(np.argmin(np.linalg.norm(wrap_angles(curve.q - q, arm.revolute), axis=1)))
    arcs = curve.arc_length
    low, high = arcs[max(nearest - 1, 0)], arcs[min(nearest + 1, arcs.size - 1)]

    def gap(sigma: float) -> float:
        return float(np.linalg.norm(wrap_angles(spline(np.array([sigma]))[0] - q, arm.revolute)))

    best = minimize_scalar(gap, bounds=(low, high), method="bounded", options={"xatol": 1e-12})
    if best.fun > ON_CURVE_TOLERANCE:
        raise InvalidInputError(
            f"the {name} configuration reaches the curve's target but is {best.fun:.3g} rad from the traced self-motion "
            "curve: it lies on another curve of the same target; start and end must be on one self-motion curve")
    sigma = float(best.x)
    on_curve = spline(np.array([sigma]))[0]
    # Newton onto the task: a configuration given to a few digits is up to ~1e-8 off the curve.
    unwrapped = project_to_task(arm, on_curve + wrap_angles(q - on_curve, arm.revolute), curve.target).q
    if curve.closed:
        shift = np.floor(sigma / curve.length)
        sigma -= shift * curve.length
        unwrapped = unwrapped - shift * spline.drift
    return sigma, unwrapped


def sign_of_u_along_arc(arm: Arm, q: Array, tangent: Array) -> float:
    """+1 if the curve's increasing arc length runs along the oriented null vector u at ``q``, else -1."""
    return 1.0 if float(generalized_cross_product(arm.jacobian(q)) @ tangent) >= 0.0 else -1.0


#: Most laps of a closed curve that one travel may go round (its grid would resolve nothing beyond).
MAX_LAPS = 1000


def travel_to(arm: Arm, curve: SelfMotionCurve, spline: CurveSpline, start_sigma: float, sign_of_u: float, end: Any,
            direction: str, distance: float | None, loop: bool) -> tuple[float, float, Array | None]:
    """``(sign in the curve's arc length, distance travelled, end configuration or None)``."""
    given = sum([end is not None, distance is not None, bool(loop)])
    if given != 1:
        raise InvalidInputError(f"give exactly one of: {option('end')} (a configuration or arc length), "
                                f"{option('distance')} or {option('loop=True')}")
    if end is None:
        if direction == "shorter":
            raise InvalidInputError("direction 'shorter' needs an end to be shorter to; use '+' or '-'")
        sign = sign_of_u if direction == "+" else -sign_of_u
        if loop:
            if not curve.closed:
                raise InvalidInputError(f"the curve is not closed ({curve.stop_reason}): there is no loop to go round")
            return sign, curve.length, None
        travel = float(distance)  # type: ignore[arg-type]
        if not np.isfinite(travel) or travel <= 0.0:
            raise InvalidInputError(f"{option('distance')} must be a finite positive arc length (rad), got {distance!r}")
        if travel <= 1e-9:  # the tolerance of "the end is the start"
            raise InvalidInputError(f"{option('distance')} {travel:g} rad is too short to travel: give at least 1e-9 rad")
        if curve.closed and travel > MAX_LAPS * curve.length:
            raise InvalidInputError(
                f"{option('distance')} {travel:g} rad is {travel / curve.length:.3g} laps of this closed curve "
                f"(length {curve.length:.6g} rad); give at most {MAX_LAPS} laps")
        _check_open_range(curve, start_sigma, sign, travel)
        return sign, travel, None
    end_sigma, end_q = place(arm, curve, spline, end, "end")
    ahead = end_sigma - start_sigma
    if curve.closed:
        ahead = float(np.mod(ahead, curve.length))
        if min(ahead, curve.length - ahead) <= 1e-9:
            raise InvalidInputError(f"the end is the start: use {option('loop=True')} to go once round, or give another end")
        options = [(ahead, 1.0), (curve.length - ahead, -1.0)]
    elif abs(ahead) <= 1e-9:
        raise InvalidInputError("the end is the start: give another end")
    else:
        options = [(abs(ahead), 1.0 if ahead > 0 else -1.0)]
    if direction == "shorter":
        travel, sign = min(options)
    else:
        wanted = sign_of_u if direction == "+" else -sign_of_u
        matching = [option for option in options if option[1] == wanted]
        if not matching:
            raise InvalidInputError(f"the end cannot be reached in direction {direction!r} on this open curve "
                                    f"({curve.stop_reason}); use the other direction")
        travel, sign = matching[0]
    if end_q is not None:
        # The end's unwrapped joints as reached by this travel (laps of a closed curve add the drift).
        reached = start_sigma + sign * travel
        end_q = end_q + spline.drift * np.round((reached - end_sigma) / curve.length) if curve.closed else end_q
    return sign, travel, end_q


def _check_open_range(curve: SelfMotionCurve, start_sigma: float, sign: float, travel: float) -> None:
    if curve.closed:
        return
    reached = start_sigma + sign * travel
    if not 0.0 <= reached <= curve.length:
        raise InvalidInputError(f"the curve is open ({curve.stop_reason}) and ends {'before' if sign > 0 else 'behind'} "
                                f"the requested distance: at most {curve.length - start_sigma if sign > 0 else start_sigma:.6g} rad")


def refuse_singular_points(curve: SelfMotionCurve, start_sigma: float, sign: float, travel: float) -> None:
    for point in curve.singular_points:
        ahead = sign * (point.arc_length - start_sigma)
        if curve.closed:
            ahead = float(np.mod(ahead, curve.length))
        if -1e-9 <= ahead <= travel + 1e-9:
            raise SingularConfigurationError(
                f"the path passes through a singular configuration {ahead:.6g} rad from the start "
                f"(q = {np.round(point.q, 6).tolist()}): the self-motion must stop there (its direction flips); "
                "end the motion before it")

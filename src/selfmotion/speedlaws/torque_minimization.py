"""The speed law of torque minimization along a self-motion curve (beyond the paper).

With the tip still, r = 1 and no gravity, torque minimization keeps the
motion on the curve and ``ds/dt = -k(q) s^2`` (docs/theory.md, "The speed law"). With
``dsigma/dt = s`` this is ``ds/dsigma = -k s``, so

    |s|(sigma) = |s0| exp(-(Phi(sigma) - Phi(sigma0))),   Phi = integral of k dsigma,

a function of position on the curve, not of time. One lap multiplies the
speed by ``exp(-loop)`` travelling along ``+u`` and by ``exp(+loop)`` along
``-u``. With gravity ``w = s^2`` obeys ``dw/dsigma = -2 k w - 2 k_g``,
``k_g = u^T H g / |H u|^2``.

Every function here reads ``k`` and ``k_g`` from the curve's own splines
(:attr:`~selfmotion.curves.curve.SelfMotionCurve.decay_rate_spline`, periodic on a
closed curve) and points between samples from
:meth:`~selfmotion.curves.curve.SelfMotionCurve.configuration_at`.
"""

from __future__ import annotations

from dataclasses import dataclass

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..result_table import Table, fields_summary, record_table, series_columns
from .._deprecation import renamed_field, renamed_keywords
from ..errors import InvalidInputError
from ..curves.curve import SelfMotionCurve
from ..curves.summary import lap_speed_factors_or_none
from ..curves.travel import direction_sign
from ..typing import Array



def _sign(direction: str) -> float:
    return direction_sign(direction)


def _require_traced(curve: SelfMotionCurve, what: str = "the speed law") -> None:
    if curve.kinetics is None or curve.samples < 4:
        raise InvalidInputError(f"{what} needs a traced curve, not a single point")


@renamed_keywords(start_arc="start_arc_length", arc="arc_length")
def speed_along(curve: SelfMotionCurve, start_arc_length: float, speed: float, arc_length: ArrayLike) -> Array:
    """Speed |s| (rad/s) at the curve's ``arc_length`` positions (rad) under torque minimization (no gravity).

    ``arc_length`` may run beyond one lap on a closed curve (it grows along +u,
    decreases along -u); the direction of travel is implied by where it lies.
    """
    _require_traced(curve)
    phi = curve.potential_at
    return abs(float(speed)) * np.exp(-(phi(np.asarray(arc_length, dtype=float))
                                        - phi(np.asarray(start_arc_length, dtype=float))))


def lap_speed_factors(curve: SelfMotionCurve) -> tuple[float, float]:
    """Speed factor per lap travelling along ``+u`` and along ``-u``: ``(exp(-loop), exp(+loop))``.

    The one public accessor (``SelfMotionCurve.lap_speed_factors``, which returned ``None``, is deprecated).
    A curve without a lap (open, or a single point) is refused with an :class:`InvalidInputError` rather
    than answered with ``None``: there is no per-lap factor to give, and a ``None`` would surface later as
    an unrelated ``TypeError`` in the caller's arithmetic. Summaries write ``null`` for it instead.
    """
    factors = lap_speed_factors_or_none(curve)
    if factors is None:
        raise InvalidInputError("lap speed factors need a closed curve (this one is open or a single point); "
                                "use speed_along between two arc lengths instead")
    return factors


@dataclass(frozen=True)
class SpeedProfile:
    """Speed and time along a curve under torque minimization (no gravity).

    Attributes:
        arc_length: positions sigma visited, in order of travel, rad.
        speed: |s| at each, rad/s.
        t: time of arrival, s (inf where the speed has decayed to 0; ``time``: its deprecated name).
        direction: "+" or "-".
    """

    arc_length: Array
    speed: Array
    t: Array
    direction: str

    time = renamed_field("t", "time")

    def summary(self) -> dict[str, Any]:
        """``direction``, ``samples``, the end ``final_speed`` (rad/s) and ``final_time`` (s; inf if stopped)."""
        return {"direction": self.direction, "samples": int(self.arc_length.size),
                "final_speed": float(self.speed[-1]), "final_time": float(self.t[-1])}

    def table(self) -> Table:
        """``arc_length`` (rad), ``speed`` (rad/s), ``t`` (arrival time, s), in order of travel."""
        return series_columns([("arc_length", "rad", self.arc_length), ("speed", "rad/s", self.speed),
                               ("t", "s", self.t)])



@renamed_keywords(start_arc="start_arc_length")
def speed_profile(curve: SelfMotionCurve, start_arc_length: float, speed: float, direction: str, distance: float,
                  samples: int = 2001) -> SpeedProfile:
    """Speed and arrival time over ``distance`` rad of travel from ``start_arc_length`` (``dt = dsigma / |s|``)."""
    from scipy.integrate import cumulative_trapezoid

    sign = _sign(direction)
    travelled = np.linspace(0.0, float(distance), samples)
    arcs = start_arc_length + sign * travelled
    speeds = speed_along(curve, start_arc_length, speed, arcs)
    with np.errstate(divide="ignore"):
        times = cumulative_trapezoid(1.0 / speeds, travelled, initial=0.0)
    return SpeedProfile(arcs, speeds, times, direction)


@renamed_keywords(start_arc="start_arc_length")
def gravity_speed_squared(curve: SelfMotionCurve, start_arc_length: float, speed: float, direction: str,
                          distance: float, samples: int = 2001) -> tuple[Array, Array]:
    """``w = s^2`` along the curve with gravity: ``dw/dsigma = -2 k w - 2 k_g`` (linear ODE).

    Returns ``(arc_length positions, w)`` in order of travel from ``start_arc_length`` (rad); integration stops
    where ``w`` reaches 0 (the self-motion halts and gravity reverses it).
    """
    from scipy.integrate import solve_ivp

    sign = _sign(direction)
    _require_traced(curve)
    k, kg = curve.decay_rate_spline, curve.gravity_coefficient_spline

    def rhs(travelled: float, w: Array) -> Array:
        sigma = float(curve.wrap_arc_length(start_arc_length + sign * travelled))
        # travelled distance grows as sign * sigma does: dw/dtravelled = sign * dw/dsigma.
        return np.array([sign * (-2.0 * k(sigma) * w[0] - 2.0 * kg(sigma))])

    def stop(travelled: float, w: Array) -> float:
        return float(w[0])

    setattr(stop, "terminal", True)  # solve_ivp: end the integration where w reaches 0
    grid = np.linspace(0.0, float(distance), samples)
    solution = solve_ivp(rhs, (0.0, float(distance)), [float(speed) ** 2], t_eval=grid, events=stop,
                         rtol=1e-10, atol=1e-12, method="DOP853")
    return start_arc_length + sign * solution.t, np.clip(solution.y[0], 0.0, None)


@dataclass(frozen=True)
class ReduceAdvice:
    """The paper's "reduce now or wait", for a self-motion at a configuration.

    Attributes:
        reduce_now: torque minimization slows this motion here (so speed and
            torque fall together).
        distance_to_stable: arc length to travel (at constant speed, e.g. with
            the pseudoinverse scheme) before it does; 0 if ``reduce_now``;
            None if it never does on this curve.
        arc_length: where that is (sigma), rad, or None.
        q: that configuration, or None.
    """

    reduce_now: bool
    distance_to_stable: float | None
    arc_length: float | None
    q: Array | None

    def summary(self) -> dict[str, Any]:
        """The fields by name: ``distance_to_stable`` and ``arc_length`` rad, ``q`` rad (``None``: never)."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row: ``reduce_now`` (0/1), ``distance_to_stable`` (rad), ``arc_length`` (rad); NaN for never."""
        return record_table(self, {"reduce_now": "1", "distance_to_stable": "rad", "arc_length": "rad"})


@renamed_keywords(arc="arc_length")
def reduce_or_wait(curve: SelfMotionCurve, arc_length: float, direction: str) -> ReduceAdvice:
    """Whether torque minimization reduces a self-motion at ``arc_length`` (rad) moving ``direction``, or how far to wait.

    Moving along ``+u`` the motion slows where ``k > 0``; along ``-u`` where ``k < 0``.
    """
    sign = _sign(direction)
    _require_traced(curve, "advice")
    k = curve.decay_rate_spline
    span = curve.length
    here = float(curve.wrap_arc_length(arc_length))
    if sign * float(k(here)) > 0:
        return ReduceAdvice(True, 0.0, float(here), curve.configuration_at(here))
    # Next point ahead, in the direction of travel, where sign * k turns positive.
    roots = np.sort(k.roots(extrapolate=False))
    if curve.closed:
        roots = np.concatenate([roots - span, roots, roots + span])
    ahead = roots[roots > here + 1e-12] if sign > 0 else roots[roots < here - 1e-12][::-1]
    for root in ahead:
        probe = float(curve.wrap_arc_length(root + sign * 1e-6))
        if sign * float(k(probe)) > 0:
            at = float(curve.wrap_arc_length(root))
            return ReduceAdvice(False, float(abs(root - here)), float(at), curve.configuration_at(at))
    return ReduceAdvice(False, None, None, None)


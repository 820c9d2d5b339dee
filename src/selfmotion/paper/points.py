"""Choosing the E and F points that Figs. 6 and 7 start from."""


from __future__ import annotations

from typing import Any

import math

import numpy as np
from numpy.typing import NDArray

from ..errors import InvalidInputError
from ..speedlaws.torque_minimization import speed_profile
from ..curves.curve import SelfMotionCurve
from .results import ChosenPoint
from .settings import DIRECTIONS, PaperSettings


def _first_time(profile: Any, condition: NDArray[np.bool_]) -> float | None:
    hits = np.nonzero(condition)[0]
    return float(profile.t[hits[0]]) if hits.size else None


def _time_to_cap(curve: SelfMotionCurve, arc: float, direction: str, speed: float, cap: float) -> float | None:
    """Speed-law time (s) for torque minimization from ``arc`` to reach ``|s| = cap``; None if it never does."""
    if not curve.closed or curve.loop_integral is None:
        return None
    growth = -curve.loop_integral if direction == "+" else curve.loop_integral  # ln(speed factor per lap)
    if growth <= 0:
        distance = 2.0 * curve.length  # no lap-by-lap growth: look for a first-lap excursion only
    else:
        distance = (np.log(cap / speed) / growth + 2.0) * curve.length
    samples = int(min(max(200 * distance, 2001), 400_001))
    profile = speed_profile(curve, arc, speed, direction, distance, samples)
    return _first_time(profile, profile.speed >= cap)


def choose_stable_point(curve: SelfMotionCurve, speed: float, duration: float, cap: float) -> ChosenPoint:
    """The E whose torque-minimizing self-motion stays slower than ``speed`` longest, whichever the direction.

    Score of an E: the speed-law time at which ``|s|`` first climbs back above
    its initial value, the smaller over the two directions (infinite if never
    within three laps); the largest score wins.
    """
    if not curve.stable_points:
        raise InvalidInputError(f"the x = {curve.target[0]:.2f} m curve has no stable point E")
    scores: dict[str, float | None] = {}
    for mark in curve.stable_points:
        returns = []
        for direction in DIRECTIONS:
            profile = speed_profile(curve, mark.arc_length, speed, direction, 3.0 * curve.length, 6001)
            returns.append(_first_time(profile, profile.speed > speed * (1.0 + 1e-6)))
        score = min(np.inf if r is None else r for r in returns)
        scores[mark.label] = None if np.isinf(score) else float(score)
    best = max(curve.stable_points, key=lambda m: math.inf if (s := scores[m.label]) is None else s)
    return ChosenPoint(
        role="stable", label=best.label, target_x=float(curve.target[0]), arc_length=best.arc_length, q=best.q,
        criterion=("the E from which torque minimization keeps the self-motion slower than its initial speed the "
                   "longest, in both directions (speed law; score = first time |s| exceeds its initial value, "
                   "the smaller over +u and -u; None = never within three laps)"),
        scores=scores, duration=duration,
        predicted_divergence={d: _time_to_cap(curve, best.arc_length, d, speed, cap) for d in DIRECTIONS},
    )


def choose_unstable_point(curve: SelfMotionCurve, speed: float, settings: PaperSettings) -> ChosenPoint:
    """The F from which torque minimization diverges soonest (speed law), else the one that speeds up most.

    Score of an F: the earliest speed-law time, over the two directions, at
    which ``|s|`` reaches the speed cap. The run lasts until just past that
    time (at most ``settings.max_duration``).
    """
    if not curve.unstable_points:
        raise InvalidInputError(f"the x = {curve.target[0]:.2f} m curve has no unstable point F")
    cap = settings.speed_cap
    times: dict[str, dict[str, float | None]] = {
        m.label: {d: _time_to_cap(curve, m.arc_length, d, speed, cap) for d in DIRECTIONS}
        for m in curve.unstable_points}
    scores = {label: min((t for t in per.values() if t is not None), default=None) for label, per in times.items()}
    soonest = {label: t for label, t in scores.items() if t is not None}
    diverging = [m for m in curve.unstable_points if m.label in soonest]
    if diverging:
        best = min(diverging, key=lambda m: soonest[m.label])
        duration = float(min(np.ceil(soonest[best.label] + 2.0), settings.max_duration))
        criterion = (f"the F from which torque minimization reaches the {cap:g} rad/s speed cap soonest "
                     "(speed law; score = that time in s, the earlier of +u and -u); simulated until 2 s after it")
    else:
        peaks: dict[str, float] = {}
        for mark in curve.unstable_points:
            peak = []
            for direction in DIRECTIONS:
                profile = speed_profile(curve, mark.arc_length, speed, direction, curve.length, 4001)
                peak.append(float(np.max(profile.speed[profile.t <= settings.unstable_duration])))
            peaks[mark.label] = min(peak)
        best = max(curve.unstable_points, key=lambda m: peaks[m.label])
        scores = {label: peak for label, peak in peaks.items()}
        duration = settings.unstable_duration
        criterion = ("the F from which torque minimization speeds the self-motion up the most within the run "
                     "(speed law; score = peak |s| in rad/s, the smaller over +u and -u)")
    return ChosenPoint(role="unstable", label=best.label, target_x=float(curve.target[0]),
                       arc_length=best.arc_length, q=best.q, criterion=criterion, scores=scores,
                       duration=duration, predicted_divergence=times[best.label])


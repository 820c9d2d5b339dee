"""The settle test's predictions and its measurement: where a pushed elbow is along its curve, and when it settles.

Two predictions of the 2 % settle time after a push along the curve (:class:`SettlePrediction`): the 1-D
null-space mode's (the tip held rigidly: the exact time of its linear response, :func:`linear_settle_time`,
and the envelope ``4 / (zeta omega)`` of THEORY.md), and the whole loop's, linearized at the full static rest
(:mod:`selfmotion.bench.full_loop`: the modes that a soft task lets the joints' damping or a split task law
couple in). The settle run lasts long enough for the longer of the two.

The measurement (:func:`arc_positions`): each recorded configuration's nearest point on the curve (the
polyline through its samples), as an arc length. Not ``integral u(q) . qd dt``: that is the arc length only
while the arm stays on the curve, and near a singular pose the arm cuts across a hairpin of the curve off it
(Panda pose 17: 0.027 rad off the curve for 0.5 s, the integral missing the jump; the projection ends within
1e-4 rad of the predicted rest).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..curves.curve import SelfMotionCurve
from ..nullspace.mode import settle_time
from ..nullspace.static_rest import StaticRest, static_rest
from ..robots.base import Arm
from ..simulation.run import build_controller
from ..typing import Array
from .ends import arc_gap
from .full_loop import LinearLoop, linear_loop

NAN = float("nan")
_CHUNK = 256  # configurations per block of the nearest-sample search


def linear_settle_time(omega: float, zeta: float, band: float = 0.02) -> float:
    """The exact 2 % settle time of ``x'' + 2 zeta omega x' + omega^2 x = 0`` from ``x(0) = 1, x'(0) = 0``, s.

    The last time ``|x(t)| > band``, from the closed-form response on a fine grid (the envelope formula
    ``4 / (zeta omega)`` of :func:`selfmotion.nullspace.mode.settle_time` bounds it, and is 30 % short at
    ``zeta = 1``, where the response is ``(1 + omega t) e^(-omega t)``).
    """
    if not (omega > 0 and zeta > 0):
        return float("inf")

    horizon = 3.0 * settle_time(omega, zeta) + 10.0 / omega
    t = np.linspace(0.0, horizon, 200_001)
    if abs(zeta - 1.0) < 1e-9:
        x = (1.0 + omega * t) * np.exp(-omega * t)
    elif zeta < 1.0:
        wd = omega * np.sqrt(1.0 - zeta * zeta)
        x = np.exp(-zeta * omega * t) * (np.cos(wd * t) + zeta * omega / wd * np.sin(wd * t))
    else:
        root = omega * np.sqrt(zeta * zeta - 1.0)
        fast, slow = -zeta * omega - root, -zeta * omega + root
        x = (fast * np.exp(slow * t) - slow * np.exp(fast * t)) / (fast - slow)
    outside = np.flatnonzero(np.abs(x) > band)
    return float(t[outside[-1] + 1]) if outside.size else 0.0


def measured_settle(t: Array, x: Array, band: float) -> float:
    """The last time ``|x| > band`` (s); NaN if the run ends outside the band (not settled within the run)."""
    outside = np.flatnonzero(np.abs(x) > band)
    if not outside.size:
        return 0.0
    return float(t[outside[-1]]) if outside[-1] + 1 < t.size else NAN


def arc_positions(curve: SelfMotionCurve, q: Array) -> tuple[Array, Array]:
    """The arc length (rad) of each configuration's nearest point on the polyline through ``curve``'s samples,
    and its joint-space distance to it (rad); ``q`` (T, n). The nearest sample's two segments are searched."""
    points, arcs = np.asarray(curve.q, dtype=float), np.asarray(curve.arc_length, dtype=float)
    q = np.atleast_2d(np.asarray(q, dtype=float))
    nearest = np.empty(len(q), dtype=np.intp)
    for start in range(0, len(q), _CHUNK):
        block = q[start:start + _CHUNK]
        nearest[start:start + _CHUNK] = np.argmin(((block[:, None, :] - points[None, :, :]) ** 2).sum(axis=2), axis=1)
    best_arc, best_distance = arcs[nearest].copy(), np.linalg.norm(q - points[nearest], axis=1)
    for first in (nearest - 1, nearest):
        valid = (first >= 0) & (first + 1 < len(points))
        a = np.clip(first, 0, len(points) - 2)
        chord = points[a + 1] - points[a]
        length2 = np.maximum((chord ** 2).sum(axis=1), 1e-300)
        fraction = np.clip(((q - points[a]) * chord).sum(axis=1) / length2, 0.0, 1.0)
        distance = np.linalg.norm(q - points[a] - fraction[:, None] * chord, axis=1)
        better = valid & (distance < best_distance)
        best_arc = np.where(better, arcs[a] + fraction * (arcs[a + 1] - arcs[a]), best_arc)
        best_distance = np.where(better, distance, best_distance)
    return best_arc, best_distance


@dataclass(frozen=True)
class SettlePrediction:
    """The settle test's predictions (module docstring).

    Attributes:
        one_d: the 1-D mode's exact 2 % time, s (NaN: the push is in no stable mode's basin).
        envelope: the 1-D mode's ``4 / (zeta omega)``, s.
        full: the whole linearized loop's 2 % time from the push, s (``inf``: a mode grows; NaN: no static rest).
        rest: the full static rest the loop is linearized at (None without a stable 1-D mode to start it from).
        loop: that loop (None without a converged rest).
        seconds: wall time of the full model (the static rest and the loop), s.
    """

    one_d: float
    envelope: float
    full: float
    rest: StaticRest | None
    loop: LinearLoop | None
    seconds: float

    @property
    def longest(self) -> float:
        """The longer of the two settle times (NaN where neither model gives one), s."""
        known = [value for value in (self.one_d, self.full) if not np.isnan(value)]
        return max(known) if known else NAN

    def longest_source(self) -> str:
        """Which model gives :attr:`longest`."""
        return "the full linear loop" if not np.isnan(self.full) and self.full >= self.longest else "the 1-D mode"


def predict_settle(arm: Arm, curve: SelfMotionCurve, law: str, posture: Array, push: float, gains: dict[str, Any],
                   stable: Any, rate: float, band: float) -> SettlePrediction:
    """Both settle predictions of a push to arc length ``push`` for ``law`` with posture ``posture`` and ``gains``
    at ``rate`` Hz, ``stable`` the 1-D mode whose basin holds the push (None: none); ``band`` rad: the 1-D
    response from ``push - sigma*`` (folded on a closed curve) is in the band once it is within ``band`` of 0."""
    if stable is None:
        return SettlePrediction(NAN, NAN, NAN, None, None, 0.0)
    star = float(stable.equilibrium.arc_length)
    start = float(arc_gap(curve, np.array([float(push) - star]))[0])
    one_d = 0.0 if abs(start) <= band else linear_settle_time(stable.omega, stable.damping_ratio, band / abs(start))
    clock = time.perf_counter()
    q0 = curve.configuration_at(float(push))
    ctl = build_controller(arm, q0, law, None, None, 1.0, {"posture": posture, **gains})  # no per-cycle option
    rest = static_rest(arm, ctl, curve, curve.configuration_at(star), arm.task(q0))
    loop = linear_loop(arm, ctl, rest.q, rate) if rest.converged else None
    full = NAN if loop is None else loop.settle_time(q0, band)
    return SettlePrediction(one_d, stable.settle_time, full, rest, loop, time.perf_counter() - clock)

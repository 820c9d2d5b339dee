"""The 1-D speed law in time: ``dsigma/dt = s``, ``ds/dt = a0(sigma) + a1(sigma) s + a2(sigma) s^2`` (docs/theory.md,
:mod:`selfmotion.speedlaws.controller_law`), integrated from ``(sigma_0, s_0)``.

:func:`predict_speed` integrates by the compiled fixed-step RK4 of :mod:`.speed_kernels`, halving its step until
two runs agree (:data:`RK4_AGREEMENT`); :func:`predict_speed_scipy` by SciPy's adaptive DOP853 with Python
callbacks (its reference in the tests, and its fallback). Units: rad, rad/s, s.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from scipy.interpolate import CubicSpline

from .._deprecation import renamed_keywords
from ..result_table import Table, series_columns
from ..typing import Array
from .speed_kernels import rk4_speed_law

if TYPE_CHECKING:
    from .controller_law import SpeedLawCoefficients


@dataclass(frozen=True, eq=False)
class SpeedPrediction:
    """The 1-D law integrated in time.

    Attributes:
        t: times (s).
        arc_length: sigma(t), rad (may run over several laps of a closed curve).
        speed: signed s(t), rad/s (``|s|`` is the joint-speed norm while on the curve).
        status: ``"completed"``, ``"blow-up"`` (``|s|`` reached the cap), or
            ``"left the curve"`` (the end of an open curve).
    """

    t: Array
    arc_length: Array
    speed: Array
    status: str

    @property
    def final_speed(self) -> float:
        """``|s|`` at the last time, rad/s."""
        return float(abs(self.speed[-1]))

    def summary(self) -> dict[str, Any]:
        """``status``, ``final_speed`` (rad/s), ``final_arc_length`` (rad), ``final_time`` (s), ``samples``."""
        return {"status": self.status, "final_speed": self.final_speed, "final_arc_length": float(self.arc_length[-1]),
                "final_time": float(self.t[-1]), "samples": int(self.t.size)}

    def table(self) -> Table:
        """``t`` (s), ``arc_length`` (rad), signed ``speed`` (rad/s), one row per time."""
        return series_columns([("t", "s", self.t), ("arc_length", "rad", self.arc_length), ("speed", "rad/s", self.speed)])


def _splines(law: SpeedLawCoefficients) -> dict[float, list[CubicSpline]]:
    kind = "periodic" if law.closed else "not-a-knot"
    out = {}
    for sign, values in ((1.0, law.plus), (-1.0, law.minus)):
        splines = []
        for array in values:
            array = np.array(array, copy=True)
            if law.closed:
                array[-1] = array[0]
            splines.append(CubicSpline(law.arc_length, array, bc_type=kind))
        out[sign] = splines
    return out


#: The RK4 step of :func:`predict_speed` starts at most this long (s) and halves until two runs agree.
RK4_FIRST_STEP = 0.01
#: Largest change of the final ``(sigma, s)`` between a run and the one at half its step, relative to
#: ``max(1, |sigma|)`` and ``max(|s0|, |s|)``: the finer run is kept (its error ~1/15 of that change).
RK4_AGREEMENT = 1e-9
#: Halvings of the RK4 step tried before the adaptive SciPy solver is used instead.
RK4_HALVINGS = 8


@renamed_keywords(start_arc="start_arc_length")
def predict_speed(law: SpeedLawCoefficients, start_arc_length: float, speed: float, duration: float,
                  speed_cap: float = 100.0, samples: int = 501) -> SpeedPrediction:
    """Integrate ``ds/dt = a0 + a1 s + a2 s^2``, ``dsigma/dt = s`` from ``(start_arc_length, speed)`` for ``duration`` s.

    ``speed`` is signed (``+`` along ``+u``). Stops early at ``|s| = speed_cap``
    (a blow-up) or, on an open curve, at its ends. Integrated by the compiled fixed-step RK4 of
    :mod:`.speed_kernels`, its step halved until two runs agree to :data:`RK4_AGREEMENT` (SciPy's adaptive
    DOP853, :func:`predict_speed_scipy`, where :data:`RK4_HALVINGS` halvings do not suffice).
    """
    duration, samples = float(duration), int(samples)
    if not (np.isfinite(duration) and duration > 0 and samples >= 2):
        return predict_speed_scipy(law, start_arc_length, speed, duration, speed_cap, samples)
    x, c = _polynomials(law)
    span, y0 = float(law.length), (float(start_arc_length), float(speed))
    per_sample = max(1, int(np.ceil(duration / (samples - 1) / RK4_FIRST_STEP)))
    previous = None
    for _ in range(RK4_HALVINGS + 1):
        steps = per_sample * (samples - 1)
        run = rk4_speed_law(x, c, law.closed, span, y0[0], y0[1], duration / steps, steps, float(speed_cap))
        if previous is not None and run[3] == previous[3]:
            scale_s = max(abs(y0[1]), abs(float(run[2][-1])), 1e-12)
            if (abs(float(run[1][-1] - previous[1][-1])) <= RK4_AGREEMENT * max(1.0, abs(float(run[1][-1])))
                    and abs(float(run[2][-1] - previous[2][-1])) <= RK4_AGREEMENT * scale_s
                    and abs(float(run[0][-1] - previous[0][-1])) <= RK4_AGREEMENT * max(1.0, duration)):
                return _on_grid(run, per_sample, samples)
        previous, per_sample = run, 2 * per_sample
    return predict_speed_scipy(law, start_arc_length, speed, duration, speed_cap, samples)


def _polynomials(law: SpeedLawCoefficients) -> tuple[Array, Array]:
    """The knots and the (2, 3, 4, K - 1) piecewise coefficients of the law's splines (:mod:`.speed_kernels`)."""
    splines = _splines(law)
    x = np.ascontiguousarray(splines[1.0][0].x, dtype=float)
    c = np.ascontiguousarray([[spline.c for spline in splines[sign]] for sign in (1.0, -1.0)], dtype=float)
    return x, c


def _on_grid(run: tuple[Array, Array, Array, int], per_sample: int, samples: int) -> SpeedPrediction:
    """The RK4 run at every ``per_sample``-th step (the output grid), plus the event's state if one stopped it."""
    t, sigma, s, status = run
    keep = np.arange(0, t.size, per_sample)
    if status:
        keep = np.append(keep[keep < t.size - 1], t.size - 1)
    return SpeedPrediction(t=t[keep].copy(), arc_length=sigma[keep].copy(), speed=s[keep].copy(),
                           status=("completed", "blow-up", "left the curve")[status])


def predict_speed_scipy(law: SpeedLawCoefficients, start_arc_length: float, speed: float, duration: float,
                        speed_cap: float = 100.0, samples: int = 501) -> SpeedPrediction:
    """:func:`predict_speed` by SciPy's adaptive DOP853 with Python callbacks (rtol 1e-10, atol 1e-12): the
    reference of the compiled RK4 (tests) and its fallback."""
    from scipy.integrate import solve_ivp

    splines = _splines(law)
    first, span = float(law.arc_length[0]), law.length

    def rate(_: float, y: Array) -> Array:
        sigma, s = y
        if law.closed:
            sigma = first + np.mod(sigma - first, span)
        a0, a1, a2 = (float(f(sigma)) for f in splines[1.0 if s >= 0 else -1.0])
        return np.array([s, a0 + a1 * s + a2 * s * s])

    def cap(_: float, y: Array) -> float:
        return float(speed_cap - abs(y[1]))

    cap.terminal = True  # type: ignore[attr-defined]
    events = [cap]
    if not law.closed:
        def ends(_: float, y: Array) -> float:
            return float((y[0] - law.arc_length[0]) * (law.arc_length[-1] - y[0]))

        ends.terminal = True  # type: ignore[attr-defined]
        events.append(ends)
    grid = np.linspace(0.0, float(duration), int(samples))
    solution = solve_ivp(rate, (0.0, float(duration)), [float(start_arc_length), float(speed)], method="DOP853",
                         t_eval=grid, events=events, rtol=1e-10, atol=1e-12, dense_output=True)
    t, y = solution.t, solution.y
    status = "completed"
    for index, name in enumerate(("blow-up", "left the curve")[:len(events)]):
        if solution.t_events[index].size:
            status = name
            stop = float(solution.t_events[index][0])
            t = np.append(t[t < stop], stop)
            y = solution.sol(t)
    return SpeedPrediction(t=np.asarray(t), arc_length=np.asarray(y[0]), speed=np.asarray(y[1]), status=status)

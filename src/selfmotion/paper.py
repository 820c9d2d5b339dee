"""Reproduce every figure of the paper (Figs. 2-7) with its data, and check its claims.

:func:`reproduce` traces the self-motion curves of the paper's arm (three
1 m, 10 kg thin rods in a horizontal plane, :func:`~selfmotion.robots.planar.paper_arm`)
for tip targets ``(x, 0)``, x = 1.01 ... 3.00 m, plus x = 1.00 (the curves
through the three internal singular configurations S1..S3), and writes:

* Fig. 2: the curve family in 3D joint space (orthographic, joint angles in
  degrees wrapped to (-180, 180], axes 90 deg long), S1..S3 marked;
* Fig. 3: the same viewed along [3 2 1], the curvature extremes A..D of the
  x = 2.00 curve marked;
* Fig. 4: acceleration norm ``|kappa|`` (= 1/rho at 1 rad/s, (13)), inertial
  torque norm ``|H kappa|`` and total torque norm ``|t|`` ((15)-(17)) around
  the x = 2.00 curve, arc length measured from A;
* Fig. 5: the curves coloured by the direction ``-k u`` of the torque-reducing
  homogeneous acceleration ((18), (21)-(24)), every stable point E and
  unstable point F marked;
* Figs. 6 and 7: simulations from an E and from an F of the x = 2.00 curve
  (chosen from the computed points, see :func:`choose_stable_point`),
  1 rad/s of self-motion along +u and along -u, the tip held still, under
  the pseudoinverse scheme (12), torque minimization (10)/(18) and the
  paper's stabilized remedy;
* ``report.md`` / ``report.json``: lengths, closure, landmarks, loop integrals,
  lap speed factors, simulation outcomes, and every claim of the paper that
  the figures test, with the verdict computed from the data.

Each figure is written as PNG and SVG with its data as CSV (atomic writes).
Units: rad, rad/s, N m in the data; degrees on the joint-space plots.
"""

from __future__ import annotations

import os
import sys
import time
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np
from numpy.typing import NDArray

from .errors import InvalidInputError
from .io import OutputError, save_figure, write_csv, write_json, write_text
from .kinetics import Kinetics, MaxSpeed, kinetics
from .robots.base import wrap_angles
from .robots.planar import PlanarArm, paper_arm
from .simulation import DEFAULT_SPEED_CAP, SimulationResult, initial_self_motion, simulate
from .speed_law import lap_speed_factors, speed_along, speed_profile
from .tracing import Landmark, SelfMotionCurve, trace

Array = NDArray[np.float64]

PAPER = ('A. A. Maciejewski, "Kinetic Limitations on the Use of Redundancy in Robotic Manipulators", '
         "IEEE Trans. Robotics and Automation 7(2), 1991")

#: The paper's line of sight for Fig. 3 (and our Fig. 5).
VIEW_321 = np.array([3.0, 2.0, 1.0])

DIRECTIONS = ("+", "-")


# -- settings and results ---------------------------------------------------------


@dataclass(frozen=True)
class PaperSettings:
    """What to reproduce, and how long to simulate.

    Attributes:
        targets: tip x positions (m), y = 0, of the Fig. 2/3/5 family.
        singular_target: the x (m) whose curves pass through S1..S3.
        highlight_target: the x (m) of Figs. 3 (A..D), 4, 6 and 7.
        speed: initial self-motion speed, rad/s (Figs. 4, 6, 7).
        schemes: simulated schemes (names of :data:`selfmotion.schemes.SCHEMES`).
        stable_duration: simulated time from E, s.
        unstable_duration: simulated time from F when the speed law predicts no divergence, s.
        max_duration: longest simulation, s (F is simulated until just past the
            speed law's predicted divergence, at most this).
        speed_cap: joint-speed norm at which a run counts as diverged, rad/s.
        rtol: integrator tolerance (relative and absolute).
        samples_per_second: output samples per simulated second.
    """

    targets: tuple[float, ...] = (1.01, 1.25, 1.50, 1.75, 2.00, 2.25, 2.50, 2.75, 3.00)
    singular_target: float = 1.00
    highlight_target: float = 2.00
    speed: float = 1.0
    schemes: tuple[str, ...] = ("pseudoinverse", "torque-min", "stabilized")
    stable_duration: float = 8.0
    unstable_duration: float = 8.0
    max_duration: float = 40.0
    speed_cap: float = DEFAULT_SPEED_CAP
    rtol: float = 1e-8
    samples_per_second: float = 50.0


@dataclass(frozen=True)
class ChosenPoint:
    """The E or F point a simulation starts from, and why it was chosen.

    Attributes:
        role: "stable" (E, Fig. 6) or "unstable" (F, Fig. 7).
        label: the curve's label of the point ("E2", "F1", ...).
        target_x: the tip x of its curve, m.
        arc_length: its arc length on the traced curve, rad.
        q: its configuration, rad.
        criterion: the selection rule, in words.
        scores: the rule's value for every candidate, by label.
        duration: simulated time, s.
        predicted_divergence: speed-law time (s) at which torque minimization
            reaches the speed cap, per direction ("+"/"-"); None where it never does.
    """

    role: str
    label: str
    target_x: float
    arc_length: float
    q: Array
    criterion: str
    scores: dict[str, float | None]
    duration: float
    predicted_divergence: dict[str, float | None]


@dataclass(frozen=True)
class SimulationOutcome:
    """The numbers of one simulated run (see :class:`~selfmotion.simulation.SimulationResult`).

    Attributes:
        point: "E" or "F" (which figure: 6 or 7).
        label: the start point's label.
        direction: "+" or "-" (initial self-motion along +u or -u).
        scheme: the scheme's name.
        status: "completed" or "diverged".
        reason: why it stopped early, or None.
        duration: requested simulated time, s.
        final_time: last sample time, s.
        initial_speed, final_speed, peak_speed: joint-velocity norms, rad/s.
        peak_speed_time: when the peak speed occurs, s.
        initial_torque, final_torque, peak_torque, min_torque: torque norms, N m.
        peak_torque_time: when the peak torque occurs, s.
        divergence_time: stop time of a diverged run, s (None if completed).
        max_task_error: largest tip drift, m.
        speed_law_final_speed: the speed law's prediction of ``final_speed`` at
            the run's final arc length (torque minimization only), rad/s.
    """

    point: str
    label: str
    direction: str
    scheme: str
    status: str
    reason: str | None
    duration: float
    final_time: float
    initial_speed: float
    final_speed: float
    peak_speed: float
    peak_speed_time: float
    initial_torque: float
    final_torque: float
    peak_torque: float
    peak_torque_time: float
    min_torque: float
    divergence_time: float | None
    max_task_error: float
    speed_law_final_speed: float | None


@dataclass(frozen=True)
class Claim:
    """A statement of the paper tested against our numbers.

    Attributes:
        figure: "Fig. 2" ... "Fig. 7".
        statement: what the paper says (paraphrased).
        verdict: "supported", "partly supported" or "contradicted".
        evidence: the numbers behind the verdict.
    """

    figure: str
    statement: str
    verdict: str
    evidence: str


@dataclass(frozen=True)
class PaperReport:
    """Everything :func:`reproduce` computed and wrote.

    Attributes:
        out_dir: the output folder.
        files: every file written, in order.
        settings: the settings used.
        curves: traced curves by target x (m); x = 1.00 included.
        singular_points: the distinct singular configurations S1.. on the
            x = 1.00 curves, by label (rad).
        stable_point: the E of Fig. 6.
        unstable_point: the F of Fig. 7.
        runs: the simulations, keyed by (point "E"/"F", direction, scheme).
        simulations: their outcomes.
        claims: the paper's claims with verdicts.
        data: the content of report.json.
        elapsed: wall time, s.
    """

    out_dir: Path
    files: tuple[Path, ...]
    settings: PaperSettings
    curves: Mapping[float, tuple[SelfMotionCurve, ...]]
    singular_points: Mapping[str, Array]
    stable_point: ChosenPoint
    unstable_point: ChosenPoint
    runs: Mapping[tuple[str, str, str], SimulationResult]
    simulations: tuple[SimulationOutcome, ...]
    claims: tuple[Claim, ...]
    data: dict[str, Any] = field(repr=False)
    elapsed: float = 0.0


# -- curves ------------------------------------------------------------------------


def trace_family(arm: PlanarArm, targets: Iterable[float], advance: Callable[[str], None] | None = None
                 ) -> dict[float, tuple[SelfMotionCurve, ...]]:
    """Every self-motion curve of each tip target ``(x, 0)``, by x."""
    family: dict[float, tuple[SelfMotionCurve, ...]] = {}
    for x in targets:
        found = trace(arm, target=[float(x), 0.0])
        family[float(x)] = tuple(found if isinstance(found, list) else [found])
        if advance:
            advance(f"traced x = {x:.2f} m")
    return family


def distinct_singular_points(curves: Iterable[SelfMotionCurve], revolute: Array) -> dict[str, Array]:
    """The singular configurations the curves pass through, distinct modulo 2 pi, labelled S1, S2, ...

    Sorted by their wrapped coordinates, so the labels do not depend on where tracing started.
    """
    found: list[Array] = []
    for curve in curves:
        for point in curve.singular_points:
            q = wrap_angles(point.q, revolute)
            q = np.where(np.abs(q + np.pi) < 1e-9, np.pi, q)  # -pi and pi are one angle: keep +pi
            if not any(np.linalg.norm(wrap_angles(q - other, revolute)) < 1e-6 for other in found):
                found.append(q)
    found.sort(key=lambda q: tuple(np.round(q, 6)))
    return {f"S{i + 1}": q for i, q in enumerate(found)}


def _take(value: Any, order: Array, size: int) -> Any:
    if isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == size:
        return value[order]
    return value


def rolled_curve(curve: SelfMotionCurve, start_arc: float) -> SelfMotionCurve:
    """The closed ``curve`` restarted at its sample nearest ``start_arc``, arc length measured from ``start_arc``.

    Nothing is interpolated: the samples are reordered (the last one repeats
    the first, one lap on), arc lengths and landmark positions shifted by
    ``start_arc`` (so the first sample is within half a step of 0), and the
    speed-decay potential re-based to 0 at ``start_arc``.
    """
    if not curve.closed or curve.is_point or curve.kinetics is None:
        raise InvalidInputError("only a traced closed curve can be restarted elsewhere")
    size, length = curve.samples, curve.length
    start = int(np.argmin(np.abs(curve.arc_length[:-1] - start_arc)))
    order = np.r_[np.arange(start, size - 1), np.arange(0, start), start]
    lap = np.r_[np.zeros(size - 1 - start), np.ones(start), 1.0]
    q = curve.q[order] + lap[:, None] * (curve.q[-1] - curve.q[0])
    loop = curve.loop_integral or 0.0
    potential = curve.speed_decay_potential[order] + lap * loop
    potential = potential - np.interp(start_arc, curve.arc_length, curve.speed_decay_potential)
    kin = curve.kinetics
    moved = {f.name: _take(getattr(kin, f.name), order, size) for f in fields(Kinetics) if f.name != "max_speed"}
    speeds = MaxSpeed(**{f.name: _take(getattr(kin.max_speed, f.name), order, size) for f in fields(MaxSpeed)})
    moved["q"] = q

    def shift(marks: list[Landmark]) -> list[Landmark]:
        return sorted((replace(m, arc_length=float(np.mod(m.arc_length - start_arc, length))) for m in marks),
                      key=lambda m: m.arc_length)

    return replace(
        curve, q=q, arc_length=curve.arc_length[order] + lap * length - start_arc,
        task_error=curve.task_error[order], within_limits=curve.within_limits[order],
        kinetics=Kinetics(**moved, max_speed=speeds), speed_decay_potential=potential,
        curvature_extrema=shift(curve.curvature_extrema), stable_points=shift(curve.stable_points),
        unstable_points=shift(curve.unstable_points),
        singular_points=[replace(p, arc_length=float(np.mod(p.arc_length - start_arc, length)))
                         for p in curve.singular_points],
    )


def landmark_table(arm: PlanarArm, curve: SelfMotionCurve, origin: float, speed: float) -> list[dict[str, Any]]:
    """A..D (and their mirror images A'..D') with the kinetics there at ``speed`` rad/s."""
    rows = []
    for mark in curve.curvature_extrema:
        kin = kinetics(arm, mark.q)
        curvature = float(np.linalg.norm(kin.curvature))
        rows.append({
            "label": mark.label, "kind": mark.kind, "arc_length": mark.arc_length,
            "arc_from_A": float(np.mod(mark.arc_length - origin, curve.length)),
            "q": mark.q, "q_deg": np.degrees(wrap_angles(mark.q, arm.revolute)),
            "curvature": curvature, "radius_of_curvature": 1.0 / curvature if curvature > 0 else None,
            "acceleration_norm": speed**2 * curvature,
            "inertial_torque_norm": speed**2 * float(np.linalg.norm(kin.torque_inertial)),
            "coriolis_torque_norm": speed**2 * float(np.linalg.norm(kin.torque_coriolis)),
            "total_torque_norm": float(np.linalg.norm(kin.torque_at(speed))),
            "speed_decay_rate": float(kin.speed_decay_rate),
        })
    return rows


# -- choosing E and F ----------------------------------------------------------------


def _first_time(profile: Any, condition: Array) -> float | None:
    hits = np.nonzero(condition)[0]
    return float(profile.time[hits[0]]) if hits.size else None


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
    best = max(curve.stable_points, key=lambda m: np.inf if scores[m.label] is None else scores[m.label])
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
    times = {m.label: {d: _time_to_cap(curve, m.arc_length, d, speed, cap) for d in DIRECTIONS}
             for m in curve.unstable_points}
    scores = {label: min((t for t in per.values() if t is not None), default=None) for label, per in times.items()}
    diverging = [m for m in curve.unstable_points if scores[m.label] is not None]
    if diverging:
        best = min(diverging, key=lambda m: scores[m.label])
        duration = float(min(np.ceil(scores[best.label] + 2.0), settings.max_duration))
        criterion = (f"the F from which torque minimization reaches the {cap:g} rad/s speed cap soonest "
                     "(speed law; score = that time in s, the earlier of +u and -u); simulated until 2 s after it")
    else:
        peaks = {}
        for mark in curve.unstable_points:
            peak = []
            for direction in DIRECTIONS:
                profile = speed_profile(curve, mark.arc_length, speed, direction, curve.length, 4001)
                peak.append(float(np.max(profile.speed[profile.time <= settings.unstable_duration])))
            peaks[mark.label] = min(peak)
        best = max(curve.unstable_points, key=lambda m: peaks[m.label])
        scores, duration = peaks, settings.unstable_duration
        criterion = ("the F from which torque minimization speeds the self-motion up the most within the run "
                     "(speed law; score = peak |s| in rad/s, the smaller over +u and -u)")
    return ChosenPoint(role="unstable", label=best.label, target_x=float(curve.target[0]),
                       arc_length=best.arc_length, q=best.q, criterion=criterion, scores=scores,
                       duration=duration, predicted_divergence=times[best.label])


# -- simulations ---------------------------------------------------------------------


@dataclass(frozen=True)
class _Job:
    point: str
    direction: str
    scheme: str
    q0: Array
    speed: float
    duration: float
    rtol: float
    samples: int
    speed_cap: float


def _simulate_job(job: _Job) -> SimulationResult:
    arm = paper_arm()
    qd0 = initial_self_motion(arm, job.q0, job.speed, job.direction)
    return simulate(arm, job.q0, qd0, scheme=job.scheme, duration=job.duration, rtol=job.rtol, atol=job.rtol,
                    samples=job.samples, speed_cap=job.speed_cap)


def run_simulations(jobs: Sequence[_Job], advance: Callable[[str], None] | None = None
                    ) -> dict[tuple[str, str, str], SimulationResult]:
    """Run the jobs in order; results keyed by (point, direction, scheme)."""
    results: dict[tuple[str, str, str], SimulationResult] = {}
    for job in jobs:
        key = (job.point, job.direction, job.scheme)
        results[key] = _simulate_job(job)
        if advance:
            advance(f"simulated {key[0]} {key[1]}u {key[2]}")
    return results


def outcome(point: str, chosen: ChosenPoint, direction: str, scheme: str, result: SimulationResult,
            curve: SelfMotionCurve) -> SimulationOutcome:
    """The numbers of one run; for torque minimization, also the speed law's prediction at its final arc."""
    predicted = None
    if scheme == "torque-min" and curve.closed:
        end_arc = chosen.arc_length + float(result.arc_length[-1])
        predicted = float(speed_along(curve, chosen.arc_length, float(result.speed[0]), end_arc))
    peak_speed_at = int(np.argmax(result.speed))
    peak_torque_at = int(np.argmax(result.torque_norm))
    return SimulationOutcome(
        point=point, label=chosen.label, direction=direction, scheme=scheme, status=result.status,
        reason=result.reason, duration=chosen.duration, final_time=result.final_time,
        initial_speed=float(result.speed[0]), final_speed=float(result.speed[-1]),
        peak_speed=float(result.speed[peak_speed_at]), peak_speed_time=float(result.t[peak_speed_at]),
        initial_torque=float(result.torque_norm[0]), final_torque=float(result.torque_norm[-1]),
        peak_torque=float(result.torque_norm[peak_torque_at]), peak_torque_time=float(result.t[peak_torque_at]),
        min_torque=float(np.min(result.torque_norm)),
        divergence_time=result.final_time if result.diverged else None,
        max_task_error=result.max_task_error, speed_law_final_speed=predicted,
    )


# -- claims --------------------------------------------------------------------------


def _verdict(ok: bool, partly: bool = False) -> str:
    return "supported" if ok else ("partly supported" if partly else "contradicted")


def _fmt(value: float | None, digits: int = 3) -> str:
    return "none" if value is None else f"{value:.{digits}g}"


def _when(time_s: float | None) -> str:
    return "never" if time_s is None else f"{time_s:.4g} s"


def _curvature_norm(curve: SelfMotionCurve) -> Array:
    return np.linalg.norm(curve.kinetics.curvature, axis=-1)


def _geometric_curvature(curve: SelfMotionCurve) -> Array:
    """``|d^2 q / dsigma^2|`` of the traced samples (a periodic spline through them): independent of (12)."""
    from scipy.interpolate import CubicSpline

    drift = (curve.q[-1] - curve.q[0]) * (curve.arc_length / curve.arc_length[-1])[:, None]
    spline = CubicSpline(curve.arc_length, curve.q - drift, bc_type="periodic")
    return np.linalg.norm(spline(curve.arc_length, 2), axis=-1)


def _flatness(curve: SelfMotionCurve, normal: Array) -> float:
    """RMS distance of the samples from the plane through the origin with ``normal`` over their RMS spread in it."""
    n = normal / np.linalg.norm(normal)
    off = curve.q @ n
    inside = curve.q - off[:, None] * n
    return float(np.sqrt(np.mean(off**2)) / np.sqrt(np.mean(np.sum(inside**2, axis=1))))


def _weights(curve: SelfMotionCurve) -> Array:
    return np.gradient(curve.arc_length)


def claims_fig2(arm: PlanarArm, family: Mapping[float, Sequence[SelfMotionCurve]], settings: PaperSettings,
                singular: Mapping[str, Array]) -> list[Claim]:
    """Fig. 2: a point at full reach, S1..S3 on x = 1, rho -> 0 near them, straight x = 1 lines, wide rho range."""
    out = []
    far = family[max(settings.targets)]
    point = far[0]
    out.append(Claim(
        "Fig. 2", f"the x = {max(settings.targets):.2f} m curve (full reach) is a single point at the origin",
        _verdict(len(far) == 1 and point.is_point and float(np.max(np.abs(wrap_angles(point.q[0], arm.revolute)))) < 1e-3),
        f"{len(far)} curve(s); single point: {point.is_point}; q = {np.round(np.degrees(point.q[0]), 4).tolist()} deg",
    ))
    reach_ok = all(np.linalg.norm(arm.task(q) - [settings.singular_target, 0.0]) < 1e-6 for q in singular.values())
    ranks = [int(np.linalg.matrix_rank(arm.jacobian(q), tol=1e-6)) for q in singular.values()]
    described = "; ".join(f"{label} = {np.round(np.degrees(q), 3).tolist()} deg" for label, q in singular.items())
    out.append(Claim(
        "Fig. 2", f"the x = {settings.singular_target:.2f} m self-motion passes through three internal singular "
                  "configurations S1..S3 (reach of one link length)",
        _verdict(len(singular) == 3 and reach_ok and all(r < arm.m for r in ranks)),
        f"{len(family[settings.singular_target])} curves at x = {settings.singular_target:.2f} m meet at "
        f"{len(singular)} distinct singular configurations ({described}); Jacobian ranks {ranks}; "
        f"tip at ({settings.singular_target:.2f}, 0) m: {reach_ok}",
    ))
    outer = family[min(settings.targets)][0]
    kappa = _curvature_norm(outer)
    peaks = [m for m in outer.curvature_extrema if m.kind == "curvature-max"]
    distances = [min(float(np.degrees(np.linalg.norm(wrap_angles(m.q - s, arm.revolute)))) for s in singular.values())
                 for m in peaks]
    max_by_x = {x: float(np.max(_curvature_norm(c[0]))) for x, c in family.items()
                if x in settings.targets and c[0].kinetics is not None}
    xs = sorted(max_by_x)
    near_ok = bool(distances) and max(distances) < 15.0 and max_by_x[xs[0]] > 3 * max_by_x[settings.highlight_target]
    out.append(Claim(
        "Fig. 2", "near the singular configurations the radius of curvature approaches zero "
                  "(accelerations and torques grow without bound to keep the tip still)",
        _verdict(near_ok),
        f"the outermost curve (x = {xs[0]:.2f} m) has its {len(peaks)} curvature maxima "
        f"({', '.join(f'{m.value:.3g}' for m in peaks)} 1/rad, rho down to {1 / max(kappa):.3g} rad) within "
        f"{max(distances):.1f} deg of an S point; largest curvature by x: "
        + ", ".join(f"{x:.2f}: {max_by_x[x]:.3g}" for x in xs),
    ))
    lines = family[settings.singular_target]
    straight = [float(np.median(_curvature_norm(c))) for c in lines if c.kinetics is not None]
    out.append(Claim(
        "Fig. 2", "away from S1..S3 the x = 1 curve is nearly linear (needs virtually no acceleration)",
        _verdict(bool(straight) and max(straight) < 1e-6),
        f"median |kappa| on the {len(lines)} x = {settings.singular_target:.2f} m curves: "
        + ", ".join(f"{v:.2g}" for v in straight) + " 1/rad (straight lines in joint space)",
    ))
    ratios = {x: float(np.max(_curvature_norm(c[0])) / np.min(_curvature_norm(c[0])))
              for x, c in family.items() if x in settings.targets and c[0].kinetics is not None}
    out.append(Claim(
        "Fig. 2", "the radius of curvature varies widely along the curves",
        _verdict(min(ratios.values()) > 2.0),
        "max/min curvature ratio by x: " + ", ".join(f"{x:.2f}: {r:.3g}" for x, r in sorted(ratios.items())),
    ))
    return out


def claims_fig3(arm: PlanarArm, family: Mapping[float, Sequence[SelfMotionCurve]], settings: PaperSettings) -> list[Claim]:
    """Fig. 3: the curves nearly lie in planes normal to [3 2 1] (more so at longer reach); J(0) columns 3 : 2 : 1."""
    flat = {x: _flatness(c[0], VIEW_321) for x, c in sorted(family.items())
            if x in settings.targets and not c[0].is_point}
    xs = list(flat)
    decreasing = all(flat[a] > flat[b] for a, b in zip(xs, xs[1:]))
    column_ratio = arm.jacobian(np.zeros(arm.n))[1]
    return [
        Claim("Fig. 3", "the curves tend to lie in a plane with normal [3 2 1], particularly at reaches farther "
                        "from the base",
              _verdict(decreasing and flat[xs[-1]] < 0.05, partly=flat[xs[-1]] < 0.05),
              "RMS distance from the plane through the origin normal to [3 2 1], over the RMS spread in it: "
              + ", ".join(f"x = {x:.2f}: {v:.3f}" for x, v in flat.items())
              + (" (falls monotonically with reach)" if decreasing else " (not monotonic in reach)")),
        Claim("Fig. 3", "at full extension the columns of J are in the ratio 3 : 2 : 1",
              _verdict(np.allclose(column_ratio / column_ratio[-1], [3.0, 2.0, 1.0])),
              f"J(0) row 2 = {np.round(column_ratio, 12).tolist()} "
              f"(row 1 = {np.round(arm.jacobian(np.zeros(arm.n))[0], 12).tolist()})"),
    ]


def claims_fig4(curve: SelfMotionCurve, runs: Mapping[tuple[str, str, str], SimulationResult]) -> list[Claim]:
    """Fig. 4: |qdd| = 1/rho (vs. the samples' geometry), A..D, inertial vs. Coriolis torque, direction independence."""
    kin = curve.kinetics
    kappa = _curvature_norm(curve)
    geometric = _geometric_curvature(curve)
    error = float(np.max(np.abs(geometric - kappa)) / np.max(kappa))
    inertial = np.linalg.norm(kin.torque_inertial, axis=-1)
    coriolis = np.linalg.norm(kin.torque_coriolis, axis=-1)
    total = np.linalg.norm(kin.sustaining_torque, axis=-1)
    weights = _weights(curve)
    mediated = float(np.sum(weights * (total < inertial)) / np.sum(weights))
    share = float(np.median(coriolis / inertial))
    correlation = float(np.corrcoef(total, inertial)[0, 1])
    maxima = [m for m in curve.curvature_extrema if m.kind == "curvature-max"]
    minima = [m for m in curve.curvature_extrema if m.kind == "curvature-min"]
    out = [
        Claim("Fig. 4", "at 1 rad/s the joint acceleration norm equals the curvature 1/rho of the self-motion curve",
              _verdict(error < 1e-3),
              f"|kappa| from (12) vs. the second derivative of a spline through the traced samples: largest "
              f"difference {error:.2g} of max |kappa| over {curve.samples} samples"),
        Claim("Fig. 4", "A..D are the points of maximum and minimum curvature (acceleration) of the x = 2.00 m curve",
              _verdict(len(maxima) >= 2 and len(minima) >= 2),
              f"{len(maxima)} maxima ({', '.join(f'{m.label} {m.value:.3g}' for m in maxima)} 1/rad) and "
              f"{len(minima)} minima ({', '.join(f'{m.label} {m.value:.3g}' for m in minima)} 1/rad); "
              "the curve is symmetric under q -> -q (the mirrored arm), so A'..D' repeat A..D"),
        Claim("Fig. 4", "inertial torques (from the curvature) dominate the total torque, while Coriolis/centripetal "
                        "torques are significant and typically mediate (partly cancel) them",
              _verdict(mediated > 0.5 and share > 0.2 and correlation > 0.5, partly=mediated > 0.5 or correlation > 0.5),
              f"|t| < |H kappa| on {100 * mediated:.0f}% of the arc; median |c'|/|H kappa| = {share:.2f}; "
              f"correlation of |t| with |H kappa| = {correlation:.2f}; |t| ranges {total.min():.3g}..{total.max():.3g} "
              f"N m, |H kappa| {inertial.min():.3g}..{inertial.max():.3g} N m"),
    ]
    pairs = [(runs[(p, "+", "pseudoinverse")].torque_norm[0], runs[(p, "-", "pseudoinverse")].torque_norm[0])
             for p in ("E", "F") if (p, "+", "pseudoinverse") in runs and (p, "-", "pseudoinverse") in runs]
    if pairs:
        gap = max(abs(a - b) / max(a, b) for a, b in pairs)
        out.append(Claim("Fig. 4", "the torque that sustains a self-motion does not depend on its direction",
                         _verdict(gap < 1e-9),
                         "simulated |tau(0)| along +u vs -u (pseudoinverse) at E and F: "
                         + ", ".join(f"{a:.6g} vs {b:.6g}" for a, b in pairs) + f" (relative gap {gap:.1e})"))
    return out


def _signs_around(curve: SelfMotionCurve, mark: Landmark) -> tuple[float, float]:
    """``k`` at the samples just before and just after a landmark."""
    decay = curve.kinetics.speed_decay_rate
    i = int(np.searchsorted(curve.arc_length, mark.arc_length))
    return float(decay[max(i - 1, 0)]), float(decay[min(i, curve.samples - 1)])


def claims_fig5(family: Mapping[float, Sequence[SelfMotionCurve]], settings: PaperSettings) -> list[Claim]:
    """Fig. 5: the curves split into cw/ccw arcs bounded by alternating E and F; E are valleys, F ridges."""
    curves = [(x, c[0]) for x, c in sorted(family.items()) if x in settings.targets and not c[0].is_point]
    counts = {x: (len(c.stable_points), len(c.unstable_points)) for x, c in curves}
    alternate, valleys, ridges = True, 0, 0
    valley_ok, ridge_ok = True, True
    for _, curve in curves:
        marks = sorted(curve.stable_points + curve.unstable_points, key=lambda m: m.arc_length)
        kinds = [m.kind for m in marks]
        if any(a == b for a, b in zip(kinds, kinds[1:] + kinds[:1])):
            alternate = False
        for mark in curve.stable_points:
            before, after = _signs_around(curve, mark)
            valleys += 1
            valley_ok &= before < 0 < after  # -k u points toward E from both sides
        for mark in curve.unstable_points:
            before, after = _signs_around(curve, mark)
            ridges += 1
            ridge_ok &= before > 0 > after
    total_e = sum(e for e, _ in counts.values())
    total_f = sum(f for _, f in counts.values())
    return [
        Claim("Fig. 5", "each curve splits into arcs where the torque-reducing homogeneous acceleration points one "
                        "way (cw) or the other (ccw); the boundaries are stable points E and unstable points F",
              _verdict(total_e > 0 and all(e == f for e, f in counts.values()) and alternate),
              f"{total_e} E and {total_f} F points on the {len(curves)} traced curves ("
              + ", ".join(f"x = {x:.2f}: {e} E / {f} F" for x, (e, f) in counts.items())
              + "); E and F alternate along every curve" + ("" if alternate else " EXCEPT some")),
        Claim("Fig. 5", "at E the torque-reducing accelerations on both sides point toward it (a valley); at F they "
                        "point away (a ridge)",
              _verdict(valley_ok and ridge_ok),
              f"sign of k just before/after: {valleys} E points with k < 0 before and k > 0 after: {valley_ok}; "
              f"{ridges} F points with k > 0 before and k < 0 after: {ridge_ok}"),
    ]


def _humps(result: SimulationResult, threshold: float = 0.01) -> int:
    """Interior local maxima of the speed that rise more than ``threshold`` (relative) above the preceding minimum."""
    speed = result.speed
    count, low = 0, speed[0]
    for i in range(1, len(speed) - 1):
        low = min(low, speed[i])
        if speed[i] >= speed[i - 1] and speed[i] > speed[i + 1] and speed[i] > low * (1 + threshold):
            count += 1
            low = speed[i]
    return count


def claims_fig6(outcomes: Sequence[SimulationOutcome], runs: Mapping[tuple[str, str, str], SimulationResult],
                chosen: ChosenPoint) -> list[Claim]:
    """Fig. 6: from E both norms fall either way, one direction has a hump; and the speed law matches every run."""
    tm = {o.direction: o for o in outcomes if o.point == "E" and o.scheme == "torque-min"}
    pinv = {o.direction: o for o in outcomes if o.point == "E" and o.scheme == "pseudoinverse"}
    falls = {d: (o.final_speed < o.initial_speed and o.final_torque < pinv[d].initial_torque
                 and o.peak_speed <= o.initial_speed * (1 + 1e-6)) for d, o in tm.items()}
    humps = {d: _humps(runs[("E", d, "torque-min")]) for d in tm}
    evidence = "; ".join(
        f"{d}u: |qd| {o.initial_speed:.3g} -> {o.final_speed:.3g} rad/s (peak {o.peak_speed:.3g}), |tau| "
        f"{pinv[d].initial_torque:.3g} -> {o.final_torque:.3g} N m in {o.final_time:.3g} s "
        f"(pseudoinverse ends at {pinv[d].final_torque:.3g} N m)" for d, o in tm.items())
    out = [
        Claim("Fig. 6", f"from the stable point E ({chosen.label}) torque minimization reduces both the joint velocity "
                        "norm and the torque norm, whichever the direction of the self-motion",
              _verdict(all(falls.values()), partly=any(falls.values())), evidence),
        Claim("Fig. 6", "in one direction the velocity norm shows a small hump where the sign of (20) changes",
              _verdict(sum(1 for h in humps.values() if h) == 1, partly=any(humps.values())),
              "interior local maxima of |qd| under torque minimization: "
              + ", ".join(f"{d}u: {h}" for d, h in humps.items())),
    ]
    law = [o for o in outcomes if o.speed_law_final_speed is not None]
    if law:
        worst = max(abs(o.final_speed - o.speed_law_final_speed) / o.speed_law_final_speed for o in law)
        out.append(Claim("Fig. 6/7", "(beyond the paper) the speed law |s|(sigma) = |s0| exp(-(Phi(sigma) - Phi(sigma0))) "
                                     "predicts the torque-minimizing self-motion speed without integrating in time",
                         _verdict(worst < 1e-4),
                         "simulated vs speed-law final speed: " + ", ".join(
                             f"{o.point} {o.direction}u {o.final_speed:.6g} vs {o.speed_law_final_speed:.6g}" for o in law)
                         + f" (largest relative gap {worst:.1e})"))
    return out


def _early_torque_ratio(result: SimulationResult, reference: SimulationResult) -> tuple[float | None, float]:
    """When ``result``'s torque norm first exceeds ``reference``'s (s; None if never), and the lowest ratio
    of the two before that (the first sample, where both start alike, excluded)."""
    ratio = result.torque_norm[1:] / np.interp(result.t[1:], reference.t, reference.torque_norm)
    above = np.nonzero(ratio > 1.0)[0]
    before = ratio[:above[0]] if above.size else ratio
    return (float(result.t[1 + above[0]]) if above.size else None), (float(before.min()) if before.size else 1.0)


def claims_fig7(outcomes: Sequence[SimulationOutcome], runs: Mapping[tuple[str, str, str], SimulationResult],
                chosen: ChosenPoint) -> list[Claim]:
    """Fig. 7: from F torque minimization first lowers the torque, then speeds up and diverges; the stabilized remedy."""
    tm = {o.direction: o for o in outcomes if o.point == "F" and o.scheme == "torque-min"}
    pinv = {o.direction: o for o in outcomes if o.point == "F" and o.scheme == "pseudoinverse"}
    stab = {o.direction: o for o in outcomes if o.point == "F" and o.scheme == "stabilized"}
    early = {d: _early_torque_ratio(runs[("F", d, "torque-min")], runs[("F", d, "pseudoinverse")]) for d in tm}
    lowered = {d: lowest < 0.95 for d, (_, lowest) in early.items()}
    sped_up = {d: o.peak_speed > 1.05 * o.initial_speed for d, o in tm.items()}
    ratio = {d: o.peak_torque / pinv[d].peak_torque for d, o in tm.items()}
    diverged = {d: o.divergence_time for d, o in tm.items()}
    out = [
        Claim("Fig. 7", f"from the unstable point F ({chosen.label}) torque minimization first lowers the torque",
              _verdict(all(lowered.values()), partly=any(lowered.values())),
              f"k = 0 at F, so both schemes start with the same torque ({tm['+'].initial_torque:.3g} N m); then "
              + "; ".join(f"{d}u: torque minimization needs less torque than the pseudoinverse (down to "
                          f"{100 * lowest:.0f}% of it) until t = {_fmt(crossing)} s" for d, (crossing, lowest) in early.items())),
        Claim("Fig. 7", "... then the self-motion speeds up, whichever its direction",
              _verdict(all(sped_up.values()), partly=any(sped_up.values())),
              "; ".join(f"{d}u: peak |qd| {o.peak_speed:.3g} rad/s at t = {o.peak_speed_time:.3g} s, final "
                        f"{o.final_speed:.3g} rad/s at t = {o.final_time:.3g} s" for d, o in tm.items())),
        Claim("Fig. 7", "... and the torque eventually becomes physically unachievable",
              _verdict(all(v is not None for v in diverged.values()),
                       partly=any(v is not None for v in diverged.values()) or max(ratio.values()) > 3.0),
              "; ".join(f"{d}u: peak |tau| {o.peak_torque:.3g} N m at t = {o.peak_torque_time:.3g} s "
                        f"({ratio[d]:.3g}x the pseudoinverse's peak {pinv[d].peak_torque:.3g} N m), "
                        + (f"diverged at t = {diverged[d]:.4g} s (speed law: {_fmt(chosen.predicted_divergence[d], 4)} s)"
                           if diverged[d] is not None else
                           f"no divergence (speed law: {_when(chosen.predicted_divergence[d])})")
                        for d, o in tm.items())),
    ]
    if stab:
        capped = {d: o.peak_speed <= o.initial_speed * (1 + 1e-6) and o.status == "completed" for d, o in stab.items()}
        out.append(Claim("Fig. 7", "the remedy: applying the torque-minimizing acceleration only where (20) says it is "
                                   "stable keeps the self-motion from building up",
                         _verdict(all(capped.values())),
                         "; ".join(f"{d}u stabilized: peak |qd| {o.peak_speed:.3g} rad/s, final {o.final_speed:.3g} "
                                   f"rad/s, peak |tau| {o.peak_torque:.3g} N m (pseudoinverse {pinv[d].peak_torque:.3g})"
                                   for d, o in stab.items())))
    return out


# -- figures and their data ------------------------------------------------------------


def _q_columns(prefix: str = "q") -> list[str]:
    return [f"{prefix}{i + 1}" for i in range(3)]


def _curve_rows(family: Mapping[float, Sequence[SelfMotionCurve]], view: Any | None) -> tuple[list[str], list[list[Any]]]:
    from .plotting.joint_space import view_plane_coordinates, wrap_degrees

    header = ["target_x", "curve", "sample", "arc_length"] + _q_columns() + _q_columns("q_deg_wrapped_") + ["segment"]
    if view is not None:
        header += ["screen_right_deg", "screen_up_deg"]
    rows: list[list[Any]] = []
    for x, curves in sorted(family.items()):
        for index, curve in enumerate(curves):
            wrapped = wrap_degrees(curve.q)
            jumps = np.r_[0, np.cumsum(np.any(np.abs(np.diff(wrapped, axis=0)) > 180.0, axis=1))]
            screen = view_plane_coordinates(wrapped, view) if view is not None else None
            for i in range(curve.samples):
                row = [x, index + 1, i, float(curve.arc_length[i]), *map(float, curve.q[i]), *map(float, wrapped[i]),
                       int(jumps[i])]
                if screen is not None:
                    row += [float(screen[i, 0]), float(screen[i, 1])]
                rows.append(row)
    return header, rows


def _point_rows(points: Sequence[tuple[float, int, str, str, float, Array]]) -> tuple[list[str], list[list[Any]]]:
    from .plotting.joint_space import wrap_degrees

    header = ["target_x", "curve", "label", "kind", "arc_length"] + _q_columns() + _q_columns("q_deg_wrapped_")
    rows = [[x, index, label, kind, arc, *map(float, q), *map(float, wrap_degrees(q))]
            for x, index, label, kind, arc, q in points]
    return header, rows


class _Writer:
    """Writes files into the output folder and remembers them."""

    def __init__(self, out_dir: Path) -> None:
        self.out_dir = out_dir
        self.files: list[Path] = []

    def figure(self, figure: Any, stem: str) -> dict[str, str]:
        import matplotlib.pyplot as plt

        names = {}
        for suffix in ("png", "svg"):
            path = save_figure(figure, self.out_dir / f"{stem}.{suffix}", dpi=150, bbox_inches="tight")
            self.files.append(path)
            names[suffix] = path.name
        plt.close(figure)
        return names

    def csv(self, name: str, header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
        path = write_csv(self.out_dir / name, header, rows)
        self.files.append(path)
        return path.name


def _family_members(family: Mapping[float, Sequence[SelfMotionCurve]], settings: PaperSettings) -> list[Any]:
    import matplotlib.pyplot as plt

    from .plotting.joint_space import FamilyMember

    colors = plt.get_cmap("viridis")
    targets = sorted(settings.targets)
    members = []
    for i, x in enumerate(targets):
        bold = abs(x - settings.highlight_target) < 1e-9
        members.append(FamilyMember(f"x = {x:.2f} m", family[x], color=colors(0.9 * i / max(len(targets) - 1, 1)),
                                    linewidth=2.2 if bold else 1.1))
    members.append(FamilyMember(f"x = {settings.singular_target:.2f} m", family[settings.singular_target],
                                color="crimson", linewidth=0.9, linestyle="--"))
    return members


def figure_2_and_3(writer: _Writer, family: Mapping[float, Sequence[SelfMotionCurve]], settings: PaperSettings,
                   singular: Mapping[str, Array]) -> dict[str, dict[str, str]]:
    from .plotting.joint_space import VIEW_OBLIQUE, PointMark, plot_curve_family, view_angles

    members = _family_members(family, settings)
    s_marks = [PointMark(label, q, "singular") for label, q in singular.items()]
    highlight = family[settings.highlight_target][0]
    abcd = [PointMark(m.label, m.q, m.kind) for m in highlight.curvature_extrema]
    out = {}
    figure = plot_curve_family(
        members, direction=VIEW_OBLIQUE, marks=s_marks,
        title=f"Fig. 2  Self-motion curves in joint space (deg), tip at (x, 0), x = {min(settings.targets):.2f} .. "
              f"{max(settings.targets):.2f} m; S1..S3 on x = {settings.singular_target:.2f} m")
    out["fig2"] = writer.figure(figure, "fig2")
    header, rows = _curve_rows(family, view_angles(VIEW_OBLIQUE))
    out["fig2"]["csv"] = writer.csv("fig2.csv", header, rows)
    points = [(settings.singular_target, 0, label, "singular", float("nan"), q) for label, q in singular.items()]
    out["fig2"]["points_csv"] = writer.csv("fig2_points.csv", *_point_rows(points))

    figure = plot_curve_family(
        members, direction=VIEW_321, marks=abcd + s_marks,
        title=f"Fig. 3  The same curves viewed along [3 2 1]; A..D: curvature extremes of x = "
              f"{settings.highlight_target:.2f} m")
    out["fig3"] = writer.figure(figure, "fig3")
    header, rows = _curve_rows(family, view_angles(VIEW_321))
    out["fig3"]["csv"] = writer.csv("fig3.csv", header, rows)
    points = [(settings.highlight_target, 1, m.label, m.kind, m.arc_length, m.q) for m in highlight.curvature_extrema]
    points += [(settings.singular_target, 0, label, "singular", float("nan"), q) for label, q in singular.items()]
    out["fig3"]["points_csv"] = writer.csv("fig3_points.csv", *_point_rows(points))
    return out


def figure_4(writer: _Writer, curve: SelfMotionCurve, speed: float, settings: PaperSettings) -> dict[str, str]:
    from .plotting.curve import plot_curve_kinetics

    figure = plot_curve_kinetics(
        curve, speed, title=f"Fig. 4  Sustaining a {speed:g} rad/s self-motion around the x = "
                            f"{settings.highlight_target:.2f} m curve")
    figure.axes[-1].set_xlabel("arc length from A along the self-motion curve (rad)")
    names = writer.figure(figure, "fig4")
    kin = curve.kinetics
    s2 = speed**2
    header = (["arc_from_A"] + _q_columns() + ["acceleration_norm", "radius_of_curvature", "inertial_torque_norm",
                                               "coriolis_torque_norm", "total_torque_norm", "speed_decay_rate"])
    rows = np.column_stack([
        curve.arc_length, curve.q, s2 * np.linalg.norm(kin.curvature, axis=-1), kin.radius_of_curvature,
        s2 * np.linalg.norm(kin.torque_inertial, axis=-1), s2 * np.linalg.norm(kin.torque_coriolis, axis=-1),
        np.linalg.norm(kin.torque_at(speed), axis=-1), kin.speed_decay_rate,
    ])
    names["csv"] = writer.csv("fig4.csv", header, rows.tolist())
    return names


def figure_5(writer: _Writer, family: Mapping[float, Sequence[SelfMotionCurve]], settings: PaperSettings) -> dict[str, str]:
    from .plotting.joint_space import PointMark, plot_torque_reducing_direction, wrap_degrees

    curves = [(x, c) for x in sorted(settings.targets) for c in family[x]]
    marks = [PointMark(m.label, m.q, m.kind) for _, c in curves for m in c.stable_points + c.unstable_points]
    figure = plot_torque_reducing_direction(
        [c for _, c in curves], direction=VIEW_321, marks=marks,
        title="Fig. 5  Direction of the torque-reducing homogeneous acceleration $-k\\,u$, viewed along [3 2 1]")
    names = writer.figure(figure, "fig5")
    header = ["target_x", "curve", "sample", "arc_length"] + _q_columns() + _q_columns("q_deg_wrapped_") + [
        "speed_decay_rate", "toward"]
    rows = []
    for x, curve in curves:
        if curve.kinetics is None:
            continue
        wrapped = wrap_degrees(curve.q)
        for i in range(curve.samples):
            k = float(curve.kinetics.speed_decay_rate[i])
            rows.append([x, 1, i, float(curve.arc_length[i]), *map(float, curve.q[i]), *map(float, wrapped[i]), k,
                         "+u" if k < 0 else "-u"])
    names["csv"] = writer.csv("fig5.csv", header, rows)
    points = [(x, 1, m.label, m.kind, m.arc_length, m.q) for x, c in curves for m in c.stable_points + c.unstable_points]
    names["points_csv"] = writer.csv("fig5_points.csv", *_point_rows(points))
    return names


def figure_simulation(writer: _Writer, stem: str, point: str, chosen: ChosenPoint,
                      runs: Mapping[tuple[str, str, str], SimulationResult], settings: PaperSettings,
                      title: str) -> dict[str, str]:
    from .plotting.simulation import plot_simulation_comparison

    grouped = {d: {s: runs[(point, d, s)] for s in settings.schemes} for d in DIRECTIONS}
    long_run = chosen.duration > 12.0
    # A long run (to a divergence) spans decades: log axes, and a zoom on its first seconds.
    figure = plot_simulation_comparison(grouped, title=title, reference={"speed": settings.speed},
                                        log_scale="auto" if long_run else False,
                                        inset_until=3.0 if long_run else None)
    names = writer.figure(figure, stem)
    header = ["direction", "scheme", "t", "speed", "torque_norm", "task_error", "arc_length"] + _q_columns() + [
        f"tau{i + 1}" for i in range(3)]
    rows = []
    for d in DIRECTIONS:
        for s in settings.schemes:
            r = grouped[d][s]
            for i in range(len(r.t)):
                rows.append([f"{d}u", s, float(r.t[i]), float(r.speed[i]), float(r.torque_norm[i]), float(r.task_error[i]),
                             float(r.arc_length[i]), *map(float, r.q[i]), *map(float, r.torque[i])])
    names["csv"] = writer.csv(f"{stem}.csv", header, rows)
    return names


# -- the report ------------------------------------------------------------------------


def _curve_entry(arm: PlanarArm, x: float, index: int, curve: SelfMotionCurve, with_points: bool) -> dict[str, Any]:
    def marks(items: list[Landmark]) -> list[dict[str, Any]]:
        return [{"label": m.label, "arc_length": m.arc_length, "q": m.q,
                 "q_deg": np.degrees(wrap_angles(m.q, arm.revolute)), "slope": m.value} for m in items]

    entry: dict[str, Any] = {
        "target_x": x, "curve": index + 1, "single_point": curve.is_point, "closed": curve.closed,
        "stop_reason": curve.stop_reason, "length": curve.length, "samples": curve.samples,
        "max_task_error": curve.max_task_error, "loop_integral": curve.loop_integral, "lap_speed_factors": None,
        "singular_points": [{"arc_length": p.arc_length, "q": p.q, "q_deg": np.degrees(wrap_angles(p.q, arm.revolute))}
                            for p in curve.singular_points],
    }
    if curve.kinetics is not None:
        kappa = _curvature_norm(curve)
        torque = np.linalg.norm(curve.kinetics.sustaining_torque, axis=-1)
        entry.update(curvature_min=float(kappa.min()), curvature_max=float(kappa.max()),
                     torque_norm_min=float(torque.min()), torque_norm_max=float(torque.max()),
                     flatness_321=_flatness(curve, VIEW_321))
        if curve.closed and curve.loop_integral is not None:
            plus, minus = lap_speed_factors(curve)
            entry["lap_speed_factors"] = {"+": plus, "-": minus}
    if with_points:
        entry["stable_points"] = marks(curve.stable_points)
        entry["unstable_points"] = marks(curve.unstable_points)
    return entry


def _chosen_entry(arm: PlanarArm, chosen: ChosenPoint) -> dict[str, Any]:
    return {"role": chosen.role, "label": chosen.label, "target_x": chosen.target_x, "arc_length": chosen.arc_length,
            "q": chosen.q, "q_deg": np.degrees(wrap_angles(chosen.q, arm.revolute)), "criterion": chosen.criterion,
            "scores": chosen.scores, "duration": chosen.duration, "predicted_divergence": chosen.predicted_divergence}


def _outcome_entry(o: SimulationOutcome) -> dict[str, Any]:
    return {f.name: getattr(o, f.name) for f in fields(SimulationOutcome)}


def _cell(text: Any) -> str:
    """Table-cell text: pipes escaped (norms are written |x|), newlines flattened."""
    return str(text).replace("|", "\\|").replace("\n", " ")


def _row(*cells: Any) -> str:
    return "| " + " | ".join(_cell(c) for c in cells) + " |"


def _markdown(data: dict[str, Any]) -> str:
    def num(value: Any, digits: int = 4) -> str:
        if value is None:
            return "—"
        if isinstance(value, (bool, np.bool_)):
            return "yes" if value else "no"
        if isinstance(value, (int, np.integer)):
            return str(value)
        if isinstance(value, (float, np.floating)):
            return f"{value:.{digits}g}"
        return str(value)

    def vec(values: Any, digits: int = 1) -> str:
        return "(" + ", ".join(f"{v:.{digits}f}" for v in np.asarray(values, dtype=float)) + ")"

    lines = [f"# Reproduction of {data['paper']}", "",
             f"Arm: {data['arm']['name']}, links {data['arm']['lengths']} m, masses {data['arm']['masses']} kg, "
             "thin uniform rods, horizontal plane (no gravity). Tip targets (x, 0). Generated by `selfmotion paper` "
             f"in {data['elapsed_seconds']:.1f} s.", "",
             "Angles: rad in the data, deg (wrapped to (-180, 180]) in the tables marked deg. Torques in N m at the "
             "stated self-motion speed. `+u` / `-u` are the two directions along the oriented null vector (THEORY.md): "
             "the paper's clockwise / counterclockwise, in an order the paper does not give.", "",
             "## Claims of the paper, checked against these numbers", "",
             "| figure | claim | verdict | evidence |", "|---|---|---|---|"]
    for claim in data["claims"]:
        lines.append(_row(claim["figure"], claim["statement"], f"**{claim['verdict']}**", claim["evidence"]))
    lines += ["", "## Self-motion curves (Figs. 2, 3, 5)", "",
              "| x (m) | curve | closed | length (rad) | samples | loop integral of k | speed factor per lap +u / -u | "
              "E | F | singular points | off-plane ratio [3 2 1] |",
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in data["curves"]:
        factors = c["lap_speed_factors"]
        lines.append(
            f"| {c['target_x']:.2f} | {c['curve']} | {num(c['closed'])}{' (single point)' if c['single_point'] else ''} "
            f"| {num(c['length'])} | {c['samples']} | {num(c['loop_integral'])} | "
            f"{'—' if factors is None else num(factors['+']) + ' / ' + num(factors['-'])} | "
            f"{len(c.get('stable_points', [])) if 'stable_points' in c else '—'} | "
            f"{len(c.get('unstable_points', [])) if 'unstable_points' in c else '—'} | {len(c['singular_points'])} | "
            f"{num(c.get('flatness_321'), 3)} |")
    lines += ["", "Singular configurations on the x = 1.00 m curves (deg): "
              + "; ".join(f"{s['label']} = {vec(s['q_deg'])}" for s in data["singular_configurations"]), "",
              "The x = 1.00 m curves are straight lines in joint space that cross at S1..S3; their k is undefined at "
              "S and their E/F points are not listed (k only changes sign there because u flips).", "",
              "### Stable (E) and unstable (F) points", "",
              "| x (m) | point | arc length (rad) | q (deg) | dk/dsigma |", "|---|---|---|---|---|"]
    for c in data["curves"]:
        for m in c.get("stable_points", []) + c.get("unstable_points", []):
            lines.append(f"| {c['target_x']:.2f} | {m['label']} | {m['arc_length']:.4f} | {vec(m['q_deg'])} | {m['slope']:.4g} |")
    lines += ["", f"## Curvature extremes of the x = {data['settings']['highlight_target']:.2f} m curve (Figs. 3, 4)", "",
              f"At {data['settings']['speed']:g} rad/s; arc length from A (Fig. 4's axis) and from the tracing start.", "",
              _row("point", "kind", "arc from A (rad)", "arc (rad)", "q (deg)", "curvature (1/rad)", "radius (rad)",
                   "|H kappa| (N m)", "|c'| (N m)", "total |t| (N m)", "k (1/rad)"),
              "|---" * 11 + "|"]
    for m in data["landmarks"]:
        lines.append(f"| {m['label']} | {m['kind']} | {m['arc_from_A']:.4f} | {m['arc_length']:.4f} | {vec(m['q_deg'])} | "
                     f"{m['curvature']:.4g} | {num(m['radius_of_curvature'])} | {m['inertial_torque_norm']:.4g} | "
                     f"{m['coriolis_torque_norm']:.4g} | {m['total_torque_norm']:.4g} | {m['speed_decay_rate']:.4g} |")
    sims = data["simulations"]
    lines += ["", "## Simulations (Figs. 6, 7)", ""]
    for key, fig in (("stable_point", "Fig. 6"), ("unstable_point", "Fig. 7")):
        p = sims[key]
        divergence = ", ".join(f"{d}u: {num(t)} s" if t is not None else f"{d}u: never"
                               for d, t in p["predicted_divergence"].items())
        lines.append(f"- {fig} starts at **{p['label']}** on the x = {p['target_x']:.2f} m curve, arc length "
                     f"{p['arc_length']:.4f} rad, q = {vec(p['q_deg'], 2)} deg = {vec(p['q'], 5)} rad; simulated "
                     f"{p['duration']:g} s. Chosen as {p['criterion']}. Scores: "
                     + ", ".join(f"{k}: {num(v)}" for k, v in p["scores"].items())
                     + f". Speed-law divergence time of torque minimization: {divergence}.")
    lines += ["", f"Initial self-motion {data['settings']['speed']:g} rad/s, tip held still, integrator tolerance "
              f"{data['settings']['rtol']:g}, divergence = joint speed above {data['settings']['speed_cap']:g} rad/s.", "",
              _row("fig", "point", "dir", "scheme", "status", "final t (s)", "|qd| start → end (peak), rad/s",
                   "|tau| start → end (peak), N m", "diverged at (s)", "speed-law end speed (rad/s)", "max tip drift (m)"),
              "|---|---|---|---|---|---|---|---|---|---|---|"]
    for o in sims["runs"]:
        lines.append(
            f"| {'6' if o['point'] == 'E' else '7'} | {o['label']} | {o['direction']}u | {o['scheme']} | {o['status']} | "
            f"{o['final_time']:.4g} | {o['initial_speed']:.3g} → {o['final_speed']:.3g} ({o['peak_speed']:.3g}) | "
            f"{o['initial_torque']:.3g} → {o['final_torque']:.3g} ({o['peak_torque']:.3g}) | {num(o['divergence_time'])} | "
            f"{num(o['speed_law_final_speed'])} | {o['max_task_error']:.2g} |")
    lines += ["", "## Files", ""]
    for name, entry in data["figures"].items():
        lines.append(f"- {name}: " + ", ".join(f"`{v}`" for v in entry.values()))
    lines.append("")
    return "\n".join(lines)


# -- the whole reproduction --------------------------------------------------------------


class _Progress:
    def __init__(self, total: int, enabled: bool) -> None:
        self.bar = None
        if enabled:
            from tqdm.auto import tqdm

            self.bar = tqdm(total=total, desc="selfmotion paper", unit="step", file=sys.stderr, leave=True)

    def __call__(self, message: str) -> None:
        if self.bar is not None:
            self.bar.set_postfix_str(message, refresh=False)
            self.bar.update(1)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def reproduce(out_dir: str | os.PathLike[str], progress: bool = True, settings: PaperSettings | None = None
              ) -> PaperReport:
    """Reproduce Figs. 2-7 of the paper into ``out_dir`` (created if needed); see the module doc.

    Args:
        out_dir: output folder.
        progress: show a tqdm progress bar on stderr.
        settings: what to compute (default :class:`PaperSettings`).

    Returns:
        a :class:`PaperReport` (its ``data`` is what ``report.json`` holds).

    Raises:
        OutputError: ``out_dir`` cannot be created or written.
        InvalidInputError: inconsistent ``settings``.
    """
    settings = settings or PaperSettings()
    started = time.perf_counter()
    out = Path(out_dir)
    try:  # fail now, not after the computation, if the folder cannot be made
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the output folder {out}: {exc.strerror or exc}; choose a writable path") from exc
    arm = paper_arm()
    targets = tuple(sorted(set(settings.targets) | {settings.singular_target}))
    if settings.highlight_target not in settings.targets:
        raise InvalidInputError(f"highlight_target {settings.highlight_target} must be one of targets {settings.targets}")
    jobs_count = 2 * len(DIRECTIONS) * len(settings.schemes)
    bar = _Progress(len(targets) + jobs_count + 6, progress)
    try:
        family = trace_family(arm, targets, bar)
        singular = distinct_singular_points(family[settings.singular_target], arm.revolute)
        highlight = family[settings.highlight_target][0]
        if not highlight.closed or highlight.kinetics is None:
            raise InvalidInputError(f"the x = {settings.highlight_target:.2f} m curve did not close: {highlight.stop_reason}")
        stable = choose_stable_point(highlight, settings.speed, settings.stable_duration, settings.speed_cap)
        unstable = choose_unstable_point(highlight, settings.speed, settings)
        jobs = [
            _Job(point, d, s, chosen.q, settings.speed, chosen.duration, settings.rtol,
                 int(round(chosen.duration * settings.samples_per_second)) + 1, settings.speed_cap)
            for point, chosen in (("E", stable), ("F", unstable)) for d in DIRECTIONS for s in settings.schemes
        ]
        runs = run_simulations(jobs, bar)
        outcomes = tuple(outcome(point, chosen, d, s, runs[(point, d, s)], highlight)
                         for point, chosen in (("E", stable), ("F", unstable)) for d in DIRECTIONS
                         for s in settings.schemes)

        writer = _Writer(out)
        figures = figure_2_and_3(writer, family, settings, singular)
        bar("Figs. 2 and 3")
        origin = next(m.arc_length for m in highlight.curvature_extrema if m.label == "A")
        figures["fig4"] = figure_4(writer, rolled_curve(highlight, origin), settings.speed, settings)
        bar("Fig. 4")
        figures["fig5"] = figure_5(writer, family, settings)
        bar("Fig. 5")
        figures["fig6"] = figure_simulation(
            writer, "fig6", "E", stable, runs, settings,
            f"Fig. 6  From the stable point {stable.label} (x = {stable.target_x:.2f} m curve): "
            f"{settings.speed:g} rad/s of self-motion, tip held still")
        bar("Fig. 6")
        figures["fig7"] = figure_simulation(
            writer, "fig7", "F", unstable, runs, settings,
            f"Fig. 7  From the unstable point {unstable.label} (x = {unstable.target_x:.2f} m curve): "
            f"{settings.speed:g} rad/s of self-motion, tip held still")
        bar("Fig. 7")

        claims = (claims_fig2(arm, family, settings, singular) + claims_fig3(arm, family, settings)
                  + claims_fig4(highlight, runs) + claims_fig5(family, settings)
                  + claims_fig6(outcomes, runs, stable) + claims_fig7(outcomes, runs, unstable))
        figures["report"] = {"markdown": "report.md", "json": "report.json"}
        data: dict[str, Any] = {
            "paper": PAPER,
            "arm": {"name": arm.name, "lengths": arm.lengths, "masses": arm.masses, "gravity": arm.gravity_acceleration},
            "settings": {f.name: getattr(settings, f.name) for f in fields(PaperSettings)},
            "curves": [_curve_entry(arm, x, i, c, with_points=x in settings.targets)
                       for x, curves in sorted(family.items()) for i, c in enumerate(curves)],
            "singular_configurations": [{"label": label, "q": q, "q_deg": np.degrees(q), "tip": arm.task(q)}
                                        for label, q in singular.items()],
            "landmarks": landmark_table(arm, highlight, origin, settings.speed),
            "simulations": {"stable_point": _chosen_entry(arm, stable), "unstable_point": _chosen_entry(arm, unstable),
                            "runs": [_outcome_entry(o) for o in outcomes]},
            "claims": [{f.name: getattr(c, f.name) for f in fields(Claim)} for c in claims],
            "figures": figures,
        }
        data["elapsed_seconds"] = time.perf_counter() - started
        md = write_text(out / "report.md", _markdown(data))
        data["files"] = [p.name for p in writer.files] + ["report.md", "report.json"]
        js = write_json(out / "report.json", data)
        bar("report")
    finally:
        bar.close()
    return PaperReport(
        out_dir=out, files=tuple(writer.files + [md, js]), settings=settings, curves=family, singular_points=singular,
        stable_point=stable, unstable_point=unstable, runs=runs, simulations=outcomes, claims=tuple(claims),
        data=data, elapsed=time.perf_counter() - started,
    )

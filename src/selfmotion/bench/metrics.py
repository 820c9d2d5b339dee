"""The tests of one bench case (one law, one arm, one pose): each simulated in MuJoCo AND predicted.

Issue 22 item 1. Every test gives a :class:`BenchRow` with the predicted and the simulated value:

* ``drift``: ``|qd|`` after ``drift_time`` s from ``qd0 = s0 u`` with the posture spring off, against the
  controller speed law ``ds/dt = a0 + a1 s + a2 s^2`` integrated from ``s0`` (with the hold term of a
  sampled controller, ``control_period = 1 / rate``; :mod:`selfmotion.speedlaws.controller_law`), rad/s; a law
  whose per-cycle filter moves its gains (franka-ros, as on the robot) against the linearized sampled loop
  with the filter's gains (:mod:`selfmotion.bench.filtered_loop`);
* ``settle``: the 2 % settle time after a ``push`` along the curve with the preset's posture gains (the last
  time the run's arc position, its configurations projected on the curve, is more than ``settle_band * push``
  from ``sigma*``), against the 1-D mode whose basin holds the push, s (the exact time of its linear response,
  :func:`~selfmotion.bench.settle.linear_settle_time`; ``settle-envelope`` the same run against the envelope
  formula ``4 / (zeta omega)``; ``settle-full`` against the whole loop linearized at the static rest,
  :mod:`selfmotion.bench.full_loop`); the run lasts ``1.5`` times the longer prediction plus 0.5 s
  (at least 2 s, at most ``settle_cap``) (:mod:`selfmotion.bench.settle`);
* ``end``: the arc position where that run ends against the mode's equilibrium ``sigma*`` (met: within the
  settle band), rad; not judged where the longer prediction of the settle time exceeds the run; none
  simulated where the run ends farther from the curve than the push (it left the curve:
  :func:`selfmotion.bench.ends.final_on_curve`), and then neither ``settle`` nor ``end-static``;
* ``end-static``: MuJoCo's last configuration projected on the curve (arc length) against the rest of the full
  static model, ``tau(q, 0) = g(q)`` solved from ``sigma*`` with the tip free to sag
  (:mod:`selfmotion.bench.ends`, :mod:`selfmotion.nullspace.static_rest`), rad, met within the settle band; ``end-tip``: the tip's offset from
  its target there, m, MuJoCo against the static model (the 1-D law says 0);
* ``coupling-position`` / ``coupling-orientation``: the largest tip error per rad of self-motion travelled,
  m/rad and rad/rad, against 0 (the 1-D law holds the tip exactly);
* ``effort``: ``integral |tau|^2 dt``, N^2 m^2 s, against the controller's torque at rest at the predicted end
  held for the run; ``peak-torque``: ``max_i |tau_i| / effort_i``, against the same torque at rest;
* ``margin``: the smallest distance to a joint limit during the run, rad, against the smallest on the curve
  over the arc the prediction travels;
* ``rate``: stable (1) or not (0) at the preset's rate, predicted by the sampled-control check
  (the mode's ``start_sampled``) against the runs (none diverged);
  ``min-rate``: the slowest stable rate predicted, Hz (nothing to simulate).

The settle run provides coupling, effort and margin where the law has a posture law; the drift run otherwise.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import SelfMotionError
from ..curves.curve import SelfMotionCurve
from ..robots.base import Arm
from ..typing import Array
from .laws import control_rate, drift_options, settle_options
from .options import BenchOptions
from ..controllers import PAPER_SCHEMES, sampled_options
from ..simulation.run import build_controller, default_sampled_feedback
from .filtered_loop import LINEAR_REACH, FilteredSchedule, filter_schedule, filtered_drift
from .ends import arc_gap as _arc_gap, final_on_curve, static_end_rows
from .settle import (arc_positions, linear_settle_time, measured_settle,  # noqa: F401 (the last two re-exported)
                     predict_settle)
from ..speedlaws.controller_law import predict_speed, speed_law_coefficients
from ..curves.tracing import trace
from ..nullspace import nullspace_mode
from ..nullspace.joint_dynamics import declared_joint_dynamics

#: The tests of a case, in the order of its rows.
TESTS = ("drift", "settle", "settle-envelope", "settle-full", "end", "end-static", "end-tip", "coupling-position",
         "coupling-orientation", "effort", "peak-torque", "margin", "rate", "min-rate")
#: The tests of the settle run.
SETTLE_TESTS = ("settle", "settle-envelope", "settle-full", "end", "end-static", "end-tip")
NAN = float("nan")


@dataclass(frozen=True)
class BenchRow:
    """One test of one case: ``predicted`` and ``simulated`` in the test's unit (module docstring).

    ``met``: for ``end`` and ``rate``, whether the prediction held (None elsewhere: judged in the summary);
    ``note``: why a value is missing, or what the run showed; ``sim_seconds``/``predict_seconds``: wall time of
    the simulation and of the law's own prediction behind this test (NaN where the test has no own run);
    ``trace_seconds``: the trace of the pose's curve that the prediction needs (one per pose, shared by its laws).
    """

    law: str
    arm: str
    pose: int
    test: str
    predicted: float
    simulated: float
    met: bool | None
    note: str
    control_rate: float
    sim_seconds: float
    predict_seconds: float
    trace_seconds: float = NAN


def _simulate(arm: Arm, q0: Array, qd0: Array, law: str, duration: float, rate: float, options: dict[str, Any],
              settings: BenchOptions, joint_damping: bool = True) -> Any:
    """MuJoCo at the preset's rate with its per-cycle options, as ``simulate(engine="mujoco")`` runs it
    (``joint_damping``: keep the damping the arm's URDF declares)."""
    from ..engines.mujoco import damping_rate, simulate_mujoco

    feedback = default_sampled_feedback(rate) if law in PAPER_SCHEMES else None
    ctl = build_controller(arm, q0, law, None, feedback, 1.0, {**sampled_options(law), **options})
    own = damping_rate(arm.inertia(q0), declared_joint_dynamics(arm).damping) if joint_damping else 0.0
    return simulate_mujoco(arm, q0, qd0, ctl, duration, control_rate=rate,
                           physics_substeps=settings.substeps(arm.name, rate, own), keep_damping=joint_damping,
                           samples=max(2, int(duration * settings.output_rate) + 1))


def _rest_torque(arm: Arm, q: Array, law: str, start: Array, options: dict[str, Any]) -> Array:
    """The controller's torque at rest at ``q`` (no per-cycle filter), tip held at ``x(start)``."""
    opts = dict(options) if law in PAPER_SCHEMES else {"posture": start, **options}
    ctl = build_controller(arm, start, law, None, None, 1.0, opts)
    return np.asarray(ctl.step(q, np.zeros(arm.n), 0.0), dtype=float)


def _slack(arm: Arm, q: Array) -> float:
    """Smallest distance of ``q`` (.., n) to a finite joint limit, rad."""
    lower, upper = arm.limits.lower, arm.limits.upper
    lo = np.full(arm.n, -np.inf) if lower is None else lower
    hi = np.full(arm.n, np.inf) if upper is None else upper
    return float(np.min(np.minimum(q - lo, hi - q)))


def _curve_slack(arm: Arm, curve: SelfMotionCurve, a: float, b: float) -> float:
    """Smallest joint-limit distance on the curve between arc lengths ``a`` and ``b``."""
    grid = np.linspace(min(a, b), max(a, b), 16)
    return min(_slack(arm, curve.configuration_at(float(s))) for s in grid)


def _coupling(run: Any) -> tuple[float, float, float]:
    travelled = float(np.sum(np.abs(np.diff(run.arc_length))))
    if travelled <= 0:
        return NAN, NAN, travelled
    orientation = NAN if run.orientation_error is None else float(np.max(run.orientation_error)) / travelled
    return float(np.max(run.position_error)) / travelled, orientation, travelled


#: The drift prediction fits the law on the case's curve within these many times ``drift_speed * drift_time`` of
#: arc either side of the pose (fewer probes than the whole curve), the next where the path comes within
#: :data:`DRIFT_MARGIN` (same unit) of a window's ends, and the whole curve last.
DRIFT_WINDOWS = (1.5, 3.0)
#: How near a window's ends (times ``drift_speed * drift_time``) the predicted path may come before the next
#: window is fitted (the coefficient splines of a window's last samples are its own, not the whole curve's).
DRIFT_MARGIN = 0.5


def _predict_drift(arm: Arm, q: Array, curve: SelfMotionCurve, law: str, rate: float,
                   settings: BenchOptions) -> tuple[float, str, Array, bool]:
    """The speed law's ``|s|`` after ``drift_time``, the reason if none, the arc path it travels, and whether it
    needed the whole ``curve`` (the path left every window)."""

    start = float(curve.arc_length[0])
    reach = settings.drift_speed * settings.drift_time
    for width in (*DRIFT_WINDOWS, None):
        window = None if width is None else (start - width * reach, start + width * reach)
        coefficients = speed_law_coefficients(arm, curve, law, control_period=1.0 / rate, arc_window=window,
                                              **drift_options(law))
        if not coefficients.quadratic_in_speed:
            return NAN, (f"{law}'s acceleration along the curve is not quadratic in the speed (the 1-D law does not "
                         f"apply; check residual {coefficients.check_residual:.2g})"), np.array([start, start]), \
                window is None
        path = predict_speed(coefficients, start, settings.drift_speed, settings.drift_time, samples=51)
        if window is None or (path.status != "left the curve"
                              and window[0] + DRIFT_MARGIN * reach <= float(np.min(path.arc_length))
                              and float(np.max(path.arc_length)) <= window[1] - DRIFT_MARGIN * reach):
            break
    note = "" if path.status == "completed" else f"the law's path: {path.status}"
    return path.final_speed, note, path.arc_length, window is None


def predict_drift(arm: Arm, q: Array, curve: SelfMotionCurve, law: str, rate: float,
                  settings: BenchOptions) -> tuple[float, str, Array, bool]:
    """The drift test's prediction from ``q`` along ``+u`` of ``curve``: ``|qd|`` after ``drift_time`` (NaN with
    the reason in the note), the arc path, and whether it needed the whole curve. A law whose per-cycle filter
    moves its gains (franka-ros) is predicted by the linearized sampled loop with the filter's gains
    (:mod:`selfmotion.bench.filtered_loop`); every other law by the 1-D speed law."""
    schedule = filter_schedule(law, drift_options(law))
    if curve.kinetics is None:  # run_case stops before: a single-point curve has no self-motion to predict
        return NAN, "the self-motion curve through the pose is a single point", np.zeros(2), False
    if schedule is not None:
        u = np.asarray(curve.kinetics.null_vector[0], dtype=np.float64)
        pred, note, path = _predict_filtered_drift(arm, q, u, float(curve.arc_length[0]), law, rate, schedule,
                                                   settings)
        return pred, note, path, False
    try:
        return _predict_drift(arm, q, curve, law, rate, settings)
    except SelfMotionError as exc:
        return NAN, f"no speed law: {exc}", np.zeros(2), False


#: A drift path whose smallest singularity measure ``s_min / s_max`` is below this is said to pass near a
#: singularity (the J^T laws' drift errors grow there: Panda poses 17 and 21 of the default bench, 1e-3 and 9e-3).
NEAR_SINGULAR = 1e-2


def path_singularity(curve: SelfMotionCurve, path: Array) -> float:
    """The smallest singularity measure of ``curve``'s samples over the arc ``path`` covers (every sample where it
    covers a lap of a closed curve); NaN without kinetics."""
    if curve.kinetics is None or not np.all(np.isfinite(path)):
        return NAN
    measure, arcs = np.asarray(curve.kinetics.singularity), np.asarray(curve.arc_length)
    low, high = float(np.min(path)), float(np.max(path))
    if curve.closed and high - low < curve.length:
        inside = (arcs - low) % curve.length <= high - low
    else:
        inside = (arcs >= low) & (arcs <= high)
    return float(np.min(measure[inside])) if np.any(inside) else float(np.min(measure[[np.argmin(np.abs(arcs - low))]]))


def _predict_filtered_drift(arm: Arm, q: Array, u: Array, start: float, law: str, rate: float,
                            schedule: FilteredSchedule, settings: BenchOptions) -> tuple[float, str, Array]:
    """The drift of a law whose per-cycle filter moves its gains (:mod:`selfmotion.bench.filtered_loop`), the
    note saying so (and where the linear model stops applying), and the arc path (start and end)."""
    run = filtered_drift(arm, law, q, settings.drift_speed * u, settings.drift_time, rate, schedule)
    if run.diverged:
        return NAN, (f"the per-cycle filter in the prediction: the linearized sampled loop diverges at {rate:g} Hz "
                     f"(t = {run.t[-1]:.3g} s, filter_params {schedule.fraction:g})"), np.array([start, start])
    notes = [f"the per-cycle filter in the prediction (linearized sampled loop, filter_params {schedule.fraction:g}:"
             f" the arm moves {run.reach:.2g} rad)"]
    bound = sampled_options(law).get("delta_tau_max")
    if bound is not None and run.command_step > bound:
        notes.append(f"the linear command changes by {run.command_step:.3g} N m in a cycle, more than delta_tau_max "
                     f"{bound:g}: the saturation binds")
    if run.reach > LINEAR_REACH:
        notes.append(f"no prediction: the arm moves {run.reach:.2g} rad, beyond the linear model's reach "
                     f"({LINEAR_REACH:g} rad)")
        return NAN, "; ".join(notes), np.array([start, start])
    return run.final_speed, "; ".join(notes), np.array([start, start + float(u @ run.displacement)])


def timed_trace(arm: Arm, q: Array) -> tuple[SelfMotionCurve, float]:
    """The curve through ``q`` and the trace's wall time, s."""
    clock = time.perf_counter()
    return trace(arm, q), time.perf_counter() - clock


def run_case(arm: Arm, law: str, pose: int, q: Array, settings: BenchOptions,
             traced: tuple[SelfMotionCurve, float] | None = None) -> tuple[BenchRow, ...]:
    """Every test of ``TESTS`` for ``law`` on ``arm`` from the pose ``q`` (module docstring); ``traced``: the
    curve through ``q`` and its trace's wall time (s), if already traced for another law (None: traced here)."""

    rate = control_rate(law)
    rows: list[BenchRow] = []

    def add(test: str, predicted: float, simulated: float, met: bool | None = None, note: str = "",
            sim_s: float = NAN, pred_s: float = NAN) -> None:
        rows.append(BenchRow(law, arm.name, pose, test, float(predicted), float(simulated), met, note, rate,
                             float(sim_s), float(pred_s), trace_s if np.isfinite(pred_s) else NAN))

    curve, trace_s = traced if traced is not None else timed_trace(arm, q)
    if curve.kinetics is None or not curve.has_splines:
        for test in TESTS:
            add(test, NAN, NAN, None, "the self-motion curve through the pose is a single point: nothing to test")
        return tuple(rows)
    u: Array = np.array(curve.kinetics.null_vector[0], dtype=float)

    # drift: posture spring off, nudged along +u
    clock = time.perf_counter()
    drift_pred, drift_note, drift_path, whole = predict_drift(arm, q, curve, law, rate, settings)
    schedule = filter_schedule(law, drift_options(law))
    left_out = [name for name in sampled_options(law) if schedule is None or name != "filter_params"]
    drift_pred_s = time.perf_counter() - clock
    clock = time.perf_counter()
    # the controller's own null-space damping only: the URDF's joint damping off (the speed law has none)
    drift_run = _simulate(arm, q, settings.drift_speed * u, law, settings.drift_time, rate, drift_options(law),
                          settings, joint_damping=False)
    drift_sim_s = time.perf_counter() - clock
    drift_sim = float(drift_run.speed[-1]) if drift_run.status == "completed" else NAN
    if left_out:
        drift_note = "; ".join(filter(None, [drift_note, f"MuJoCo runs the preset's per-cycle options "
                                                         f"({', '.join(left_out)}), which the prediction leaves out"]))
    if np.isfinite(drift_pred) and drift_pred > 2.0 * settings.drift_speed:
        drift_note = "; ".join(filter(None, [drift_note, "the law speeds the elbow up (unstable self-motion): a "
                                                         "small model error grows with it"]))
    if drift_run.status != "completed":
        drift_note = "; ".join(filter(None, [drift_note, f"MuJoCo run {drift_run.status}: {drift_run.reason}"]))
    elif drift_run.task_warning:
        drift_note = "; ".join(filter(None, [drift_note, f"task error too large for the 1-D law: "
                                                         f"{drift_run.task_warning.split(';')[0]}"]))
    nearest = path_singularity(curve, drift_path)
    if nearest < NEAR_SINGULAR:
        drift_note = "; ".join(filter(None, [drift_note, f"the path passes near a singularity (measure {nearest:.2g}"
                                                         f" < {NEAR_SINGULAR:g}): holding the tip there takes task "
                                                         "forces a soft task spring does not give"]))
    add("drift", drift_pred, drift_sim, None, drift_note, drift_sim_s, drift_pred_s)

    # the mode at the preset's posture gains (also the rate check); the paper's schemes have none
    gains = settle_options(law)
    clock = time.perf_counter()
    try:
        mode = nullspace_mode(arm, curve, law, control_rate=rate, **(gains or {}))  # posture: the curve's start, q
        mode_note = ""
    except SelfMotionError as exc:
        mode, mode_note = None, f"no null-space mode: {exc}"
    mode_s = time.perf_counter() - clock

    runs = [drift_run]
    used, used_options, end_pred = drift_run, drift_options(law), float(drift_path[-1])
    arc_range = (float(np.min(drift_path)), float(np.max(drift_path)))
    if gains is None or mode is None:
        why = mode_note or f"{law} has no posture law: nothing pulls the elbow back"
        for test in SETTLE_TESTS:
            add(test, NAN, NAN, None, why, NAN, mode_s)
    else:
        stable = mode.mode_at(settings.push)
        q0 = curve.configuration_at(settings.push)
        band = settings.settle_band * settings.push
        prediction = predict_settle(arm, curve, law, q, settings.push, gains, stable, rate, band)
        full_s = mode_s + prediction.seconds
        longest = prediction.longest
        duration = settings.settle_cap if not np.isfinite(longest) else float(
            min(settings.settle_cap, max(2.0, 1.5 * longest + 0.5)))
        clock = time.perf_counter()
        settle_run = _simulate(arm, q0, np.zeros(arm.n), law, duration, rate, {"posture": q, **gains}, settings)
        settle_sim_s = time.perf_counter() - clock
        runs.append(settle_run)
        star = NAN if stable is None else float(stable.equilibrium.arc_length)
        note = "" if stable is not None else "the push lies in no stable equilibrium's basin"
        slowest = ("" if prediction.loop is None else
                   f"the whole loop linearized at the static rest: slowest mode {-prediction.loop.slowest_decay:.3g} 1/s")
        if settle_run.status != "completed":
            note = f"MuJoCo run {settle_run.status}: {settle_run.reason}"
            for test, predicted, met in (("settle", prediction.one_d, None), ("settle-envelope", prediction.envelope,
                                         None), ("settle-full", prediction.full, None), ("end", star, False),
                                         ("end-static", NAN, False), ("end-tip", NAN, None)):
                add(test, predicted, NAN, met, note, settle_sim_s, full_s if test == "settle-full" else mode_s)
        else:
            arcs = arc_positions(curve, settle_run.q)[0]
            x = _arc_gap(curve, arcs - (0.0 if stable is None else star))
            final, left = final_on_curve(arm, curve, settle_run, q0, settings.push)
            settled = NAN if left else measured_settle(settle_run.t, x, band)
            full_rest = prediction.rest  # the full model settles to its static rest, the 1-D one to sigma*
            settled_full = (NAN if left or full_rest is None or not full_rest.converged else
                            measured_settle(settle_run.t, _arc_gap(curve, arcs - full_rest.arc_length), band))
            settle_note = note or left or ("" if np.isfinite(settled) else
                                           f"not within {band:g} rad of sigma* after {duration:g} s (run length)")
            task = ("task error too large for the 1-D law: " + settle_run.task_warning.split(";")[0]
                    if settle_run.task_warning else "")
            settle_note = "; ".join(filter(None, [settle_note, task]))
            full_note = "; ".join(filter(None, [slowest, left or ("" if np.isfinite(settled_full) else (
                f"not within {band:g} rad of the static rest after {duration:g} s (run length)")), task]))
            add("settle", prediction.one_d, settled, None, settle_note, settle_sim_s, mode_s)
            add("settle-envelope", prediction.envelope, settled, None,
                "the envelope formula 4 / (zeta omega) (THEORY.md)", settle_sim_s, mode_s)
            add("settle-full", prediction.full, settled_full, None, full_note, settle_sim_s, full_s)
            ended: bool | None = bool(stable is not None and not left and abs(x[-1]) <= band)
            end_note = settle_note
            if not ended and longest > duration:  # the run is shorter than the predicted settle: censored
                ended = None
                end_note = (f"not judged: the predicted settle time {longest:.3g} s ({prediction.longest_source()}) "
                            f"is longer than the {duration:g} s run (settle_cap); " + settle_note)
            add("end", star, star + float(x[-1]) if stable is not None and not left else NAN, ended, end_note,
                settle_sim_s, mode_s)
            for test, predicted, simulated, met, why in static_end_rows(curve, prediction.rest, star, final, left,
                                                                        band, ended, end_note):
                add(test, predicted, simulated, met, why, settle_sim_s, full_s)
        used, used_options = settle_run, {"posture": q, **gains}
        end_pred = settings.push if stable is None else star
        arc_range = (min(settings.push, end_pred), max(settings.push, end_pred))

    completed = used.status == "completed"
    source = "settle run" if used is not drift_run else "drift run"
    position, orientation, travelled = _coupling(used) if completed else (NAN, NAN, 0.0)
    add("coupling-position", 0.0, position, None, f"{source}, {travelled:.3g} rad travelled")
    add("coupling-orientation", 0.0, orientation, None, f"{source}, {travelled:.3g} rad travelled")
    end_q = curve.configuration_at(end_pred) if np.isfinite(end_pred) else q
    rest = _rest_torque(arm, end_q, law, q, used_options)
    duration = float(used.t[-1])
    effort_sim = float(np.trapezoid(np.sum(used.torque ** 2, axis=1), used.t)) if completed else NAN
    add("effort", duration * float(rest @ rest), effort_sim, None, f"{source}, {duration:g} s")
    effort_limits = arm.limits.effort
    if effort_limits is None:
        add("peak-torque", NAN, NAN, None, f"{arm.name} declares no effort limits")
    else:
        peak = float(np.max(np.abs(used.torque) / effort_limits)) if completed else NAN
        add("peak-torque", float(np.max(np.abs(rest) / effort_limits)), peak, None, source)
    margin_sim = _slack(arm, used.q) if completed else NAN
    if np.isfinite(arc_range[0]) and np.isfinite(arc_range[1]):
        try:
            margin_pred = _curve_slack(arm, curve, *arc_range)
        except SelfMotionError:
            margin_pred = NAN
    else:
        margin_pred = NAN
    add("margin", margin_pred, margin_sim, None,
        source + ("; a joint limit was reached" if completed and margin_sim <= 0 else ""))

    diverged = [run for run in runs if run.status == "diverged"]
    simulated_stable = 0.0 if diverged else 1.0
    if mode is None:
        add("rate", NAN, simulated_stable, None, mode_note)
        add("min-rate", NAN, NAN, None, mode_note)
    else:
        sampled = mode.start_sampled
        said = 1.0 if sampled.stable else 0.0
        add("rate", said, simulated_stable, said == simulated_stable,
            f"largest H^-1 G eigenvalue {sampled.controller_eigenvalue:.4g} 1/s at {rate:g} Hz")
        add("min-rate", sampled.min_rate, NAN, None, "the slowest stable control rate predicted")
    return tuple(rows)

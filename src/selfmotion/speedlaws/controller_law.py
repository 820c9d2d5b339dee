"""A speed law for any controller along a self-motion curve (docs/theory.md, beyond the paper).

On a traced curve (tip at its target, r = 1) with ``qd = s u``, ``u`` the curve's
unit tangent (along ``+sigma``), a controller whose torque is at most quadratic in
``qd`` gives the closed-loop acceleration ``qdd(s) = alpha + beta s + gamma s^2``, and since
``u^T du/dt = 0``

    ds/dt = u^T qdd = a0(q) + a1(q) s + a2(q) s^2,      dsigma/dt = s.

*Closed-loop* ``qdd`` means the acceleration of the motion that stays on the curve:
the controller's own ``qdd_free = H^-1 (tau(q, s u) - c - g)`` corrected by the
least-kinetic-energy acceleration that keeps the tip still,

    qdd = qdd_free + Jbar (-Jdot(q, s u) - J qdd_free),   Jbar = H^-1 J^T (J H^-1 J^T)^-1,

which is what a stiff task spring or task feedback supplies (its force enters as
``J^T lambda``, its acceleration as ``H^-1 J^T lambda``). For the paper's schemes and
operational-space control the correction is zero (they enforce the task
acceleration). The coefficients are fitted exactly from ``qdd`` at ``s = 0, +-1/2, +-1``,
separately for travel along ``+u`` and ``-u`` (they coincide for controllers
quadratic in ``qd``; the stabilized scheme switches on the direction of travel),
and checked at a fourth probe ``s = +-1/4``: a controller that is not quadratic in
the speed on each side (the stabilized scheme with gravity switches between
(10) and ``qdd_H = 0`` at ``s = 0`` itself) has no such law
(``SpeedLawCoefficients.quadratic_in_speed`` is false and
:func:`final_speed_prediction` gives no number).

Known cases (tested): torque minimization ``a0 = -k_g, a1 = 0, a2 = -k``; null-space
damping adds ``a1 = -K``; a controller that compensates gravity only, with no
null-space term, conserves ``s^2 u^T H u`` (``a2 = -(u^T H u)' / (2 u^T H u)``).

A sampled controller (torque computed every ``T`` s and held, as on a real robot or in
the MuJoCo engine) applies on average the torque of half a period ago. To first order
in ``T`` the lag adds ``-(T/2) dtau/dt``; its part linear in the speed is
``-(T/2) s dtau_0/dsigma``, ``tau_0(sigma)`` the controller's torque at rest on the
curve (gravity compensation, a posture spring), so ``control_period=T`` adds

    a1 += -(T/2) u^T (I - Jbar J) H^-1 dtau_0/dsigma

(the held gravity compensation feeds or bleeds the self-motion; the terms of higher
order in ``s`` that the lag also changes are left out).

Where it stops applying: the law assumes the motion stays on the curve. It fails
where the task error is not small: a soft task spring, a posture spring far from
``q_n`` (its torque, projected by the *kinematic* projector of the impedance
controller, pushes the tip), high speeds against a finite stiffness (the
centrifugal load deflects the tip), or a sampled controller at speeds where the
hold lags (see the MuJoCo engine). The prediction is of the ideal, continuous loop.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import CubicSpline
from scipy.linalg import cho_factor, cho_solve

from .._deprecation import warn_renamed
from ..errors import InvalidInputError, RedundancyError, SelfMotionError
from ..result_table import Table, fields_summary, series_columns
from ..simulation.result import SimulationResult
from ..curves.tracing import SelfMotionCurve, trace
from ..typing import Array
from ..controllers import PAPER_SCHEMES, controller
from .integration import SpeedPrediction, predict_speed, predict_speed_scipy  # noqa: F401 - the law's public API
from ..validation import as_positive
from ..robots.base import Arm, wrap_angles
from ..kinematics.linalg import oriented_null_vector
from ..curves.window import curve_window


_PROBES = (0.0, 0.5, 1.0)
#: The check of the fit: a speed between the probes, where a switch at s = 0 or a cubic term shows.
_CHECK_PROBE = 0.25
#: Largest deviation of the check probe from the fitted quadratic, relative to the coefficients' scale.
QUADRATIC_TOLERANCE = 1e-6


@dataclass(frozen=True, eq=False)
class SpeedLawCoefficients:
    """``ds/dt = a0 + a1 s + a2 s^2`` at each sample of a curve, for one controller.

    Attributes:
        scheme: the controller's name.
        arc_length: sigma of each sample (S,), rad.
        plus: ``(a0, a1, a2)`` for travel along ``+u`` (``s > 0``), each (S,):
            rad/s^2, 1/s, 1/rad.
        minus: the same for travel along ``-u`` (``s < 0``).
        quadratic: whether one quadratic serves both directions (to 1e-9 relative).
        closed: whether the curve is closed (the coefficients are periodic in sigma).
        length: the curve's length, rad.
        check_residual: the largest deviation of ``u^T qdd`` at the check probe
            ``s = +-1/4`` from the fitted quadratic, relative to the coefficients'
            scale (0 for a controller quadratic in the speed, up to round-off).
    """

    scheme: str
    arc_length: Array
    plus: tuple[Array, Array, Array]
    minus: tuple[Array, Array, Array]
    quadratic: bool
    closed: bool
    length: float
    check_residual: float

    @property
    def quadratic_in_speed(self) -> bool:
        """Whether ``u^T qdd`` is a quadratic in ``s`` on each side (the law's premise; to :data:`QUADRATIC_TOLERANCE`)."""
        return self.check_residual <= QUADRATIC_TOLERANCE

    def table(self) -> Table:
        """Per-sample table (unpacks as ``header, values``): ``arc_length`` (rad), then ``a0`` (rad/s^2), ``a1``
        (1/s), ``a2`` (1/rad) along +u (``_plus``), then along -u (``_minus``)."""
        units = ("rad/s^2", "1/s", "1/rad")
        return series_columns([("arc_length", "rad", self.arc_length)]
                              + [(f"{name}_{side}", unit, values) for side, coefficients in
                                 (("plus", self.plus), ("minus", self.minus))
                                 for name, unit, values in zip(("a0", "a1", "a2"), units, coefficients)])

    def summary(self) -> dict[str, Any]:
        """Ranges of the coefficients (JSON-ready)."""
        out: dict[str, Any] = {"scheme": self.scheme, "quadratic": self.quadratic, "samples": int(self.arc_length.size),
                               "quadratic_in_speed": self.quadratic_in_speed, "check_residual": self.check_residual}
        for side, values in (("plus", self.plus), ("minus", self.minus)):
            for name, array in zip(("a0", "a1", "a2"), values):
                out[f"{name}_{side}"] = {"min": float(array.min()), "max": float(array.max()),
                                         "mean": float(array.mean())}
        return out


class _TipHold:
    """The correction that keeps the tip still at one ``q`` with ``qd = s u``: ``J``, the factor of ``H``,
    ``H^-1 J^T``, ``Jbar`` and ``Jdot(q, u) u`` formed once for every probe speed there (they depend on
    ``q`` and ``u`` alone; ``Jdot(q, s u) s u = s^2 Jdot(q, u) u``, a quadratic form in the velocity)."""

    def __init__(self, arm: Arm, q: Array, u: Array) -> None:
        self.arm, self.q, self.u = arm, q, u
        self.J = arm.jacobian(q)
        self.factor = cho_factor(arm.inertia(q))
        self.weighted = cho_solve(self.factor, self.J.T)  # H^-1 J^T
        # Jbar = H^-1 J^T (J H^-1 J^T)^-1, formed once: every probe applies it (J H^-1 J^T is SPD away from
        # singularities, where the bench's poses are)
        self.lift = cho_solve(cho_factor(self.J @ self.weighted), self.weighted.T).T
        self.bias = np.asarray(arm.bias_acceleration(q, u), dtype=float)
        self.rest_torque: Array | None = None

    def acceleration(self, ctl: Any, s: float) -> Array:
        """The controller's ``qdd`` at ``(q, s u)`` corrected to keep the tip still (module docstring)."""
        torque = ctl.step(self.q, s * self.u, 0.0)
        if s == 0.0:
            self.rest_torque = np.asarray(torque, dtype=float)  # tau_0 of the hold term (the same step)
        free = np.asarray(ctl.last_qdd, dtype=float)
        defect = -(s * s) * self.bias - self.J @ free
        return free + self.lift @ defect

    def held(self, joint_acceleration: Array) -> Array:
        """``(I - Jbar J) joint_acceleration``: its part that keeps the tip still."""
        return joint_acceleration - self.lift @ (self.J @ joint_acceleration)


def _hold_correction(arm: Arm, ctl: Any, holds: list[_TipHold], arcs: Array, closed: bool, tangents: Array,
                     period: float) -> Array:
    """``-(T/2) u^T (I - Jbar J) H^-1 dtau_0/dsigma`` at each sample (module docstring), 1/s."""
    rest = np.array([np.asarray(ctl.step(hold.q, np.zeros(arm.n), 0.0), dtype=float) if hold.rest_torque is None
                     else hold.rest_torque for hold in holds])
    if closed:
        rest[-1] = rest[0]
    slope = CubicSpline(arcs, rest, bc_type="periodic" if closed else "not-a-knot")(arcs, 1)
    out = np.empty(len(holds))
    for index, (hold, u) in enumerate(zip(holds, tangents)):
        out[index] = -0.5 * period * float(u @ hold.held(cho_solve(hold.factor, slope[index])))
    return out


def speed_law_coefficients(arm: Arm, curve: SelfMotionCurve, scheme: str, *, control_period: float | None = None,
                           arc_window: tuple[float, float] | None = None, probe_points: int | None = None,
                           **options: Any) -> SpeedLawCoefficients:
    """The coefficients ``a0, a1, a2`` along ``curve`` for the controller ``scheme`` (module docstring).

    Args:
        arm: the arm the curve was traced for.
        curve: a traced self-motion curve (r = 1), e.g. ``trace(arm, q0)``.
        scheme: a name of :data:`selfmotion.controllers.CONTROLLERS`.
        control_period: ``T`` (s) of a sampled controller with held torque: adds the
            hold's first-order term to ``a1`` (module docstring); ``None``: continuous control.
        arc_window: ``(low, high)`` rad: probe only the samples in it (and one beyond each end): the law of
            that open piece of the curve (a closed curve's window may cross ``sigma_0``: its arc lengths then
            run below ``sigma_0`` or past the length). ``None``: the whole curve.
        probe_points: probe only this many of those samples (at least 4), the nearest to evenly spaced arc
            lengths, both ends included: the coefficients' splines through fewer knots (their error against the
            every-sample fit is tested, :func:`probe_subset`). ``None``: every sample.
        **options: the controller's options (:func:`selfmotion.controllers.controller`); the
            target is the curve's; ``posture`` defaults to the curve's first sample.
    """
    if arm.n - arm.m != 1:
        raise RedundancyError(f"the speed law along a curve needs r = 1; {arm.name} has r = {arm.n - arm.m}")
    if curve.kinetics is None or curve.samples < 4:
        raise InvalidInputError("the speed law needs a traced curve, not a single point")
    if "target" in options or "task" in options:
        raise InvalidInputError("the speed law holds the curve's own target; do not pass target or task")
    if scheme not in PAPER_SCHEMES:
        options = {"posture": curve.q[0], **options}
    ctl = controller(arm, scheme, target=curve.target, **options)
    tangents = np.asarray(curve.kinetics.null_vector, dtype=float)
    configurations, arcs, closed = curve.q, np.asarray(curve.arc_length, dtype=float), curve.closed
    piece = None if arc_window is None else curve_window(curve, arc_window)
    if piece is not None:
        configurations, tangents, arcs, closed = curve.q[piece[0]], tangents[piece[0]], piece[1], False
    if probe_points is not None:
        keep = probe_subset(arcs, probe_points)
        configurations, tangents, arcs = configurations[keep], tangents[keep], arcs[keep]
        if closed and keep[-1] != len(curve.arc_length) - 1:  # pragma: no cover - probe_subset keeps both ends
            raise AssertionError("a closed curve's subset must keep its last sample")
    rows: dict[float, list[tuple[float, float, float]]] = {1.0: [], -1.0: []}
    misfit: list[float] = []
    holds = [_TipHold(arm, q, u) for q, u in zip(configurations, tangents)]
    for hold, u in zip(holds, tangents):
        at_rest = float(u @ hold.acceleration(ctl, 0.0))
        for sign in (1.0, -1.0):
            f = [at_rest] + [float(u @ hold.acceleration(ctl, sign * probe)) for probe in _PROBES[1:]]
            a2 = 2.0 * f[2] - 4.0 * f[1] + 2.0 * f[0]
            a1 = f[2] - f[0] - a2  # along sign * u, per unit of |s|
            rows[sign].append((f[0], sign * a1, a2))
            checked = float(u @ hold.acceleration(ctl, sign * _CHECK_PROBE))
            misfit.append(abs(checked - (f[0] + a1 * _CHECK_PROBE + a2 * _CHECK_PROBE ** 2)))
    sides: dict[float, tuple[Array, Array, Array]] = {}
    for sign, values in rows.items():
        table = np.array(values)
        sides[sign] = (table[:, 0], table[:, 1], table[:, 2])
    if control_period is not None:
        correction = _hold_correction(arm, ctl, holds, arcs, closed, tangents,
                                      as_positive(control_period, "control_period"))
        for sign in (1.0, -1.0):
            constant, linear, quadratic_term = sides[sign]
            sides[sign] = (constant, linear + correction, quadratic_term)
    plus, minus = sides[1.0], sides[-1.0]
    scale = max(1.0, *(float(np.abs(a).max()) for a in plus))
    coefficient_scale = max(scale, *(float(np.abs(a).max()) for a in minus))
    quadratic = all(np.allclose(p, m, rtol=0, atol=1e-9 * scale) for p, m in zip(plus, minus))
    return SpeedLawCoefficients(scheme=ctl.name, arc_length=arcs, plus=plus, minus=minus, quadratic=quadratic,
                                closed=closed, length=float(arcs[-1] - arcs[0]) if piece is not None else
                                float(curve.length), check_residual=max(misfit) / coefficient_scale)


def probe_subset(arcs: Array, points: int) -> NDArray[np.intp]:
    """Indices of ``points`` samples of the increasing arc lengths ``arcs``: the nearest to ``points`` evenly spaced
    arc lengths from the first to the last (both kept), without repeats; every index where ``points`` covers them."""
    if isinstance(points, bool) or not isinstance(points, (int, np.integer)) or points < 4:
        raise InvalidInputError(f"probe_points must be an integer >= 4 (the splines' knots); got {points!r}")
    if points >= arcs.size:
        return np.arange(arcs.size)
    grid = np.linspace(float(arcs[0]), float(arcs[-1]), int(points))
    right = np.clip(np.searchsorted(arcs, grid), 1, arcs.size - 1)
    left = right - 1
    return np.unique(np.where(grid - arcs[left] <= arcs[right] - grid, left, right)).astype(np.intp)


def nearest_arc_length(curve: SelfMotionCurve, q: Array) -> tuple[float, float]:
    """The arc length of the sample nearest to ``q`` and that distance (rad), for starting a prediction."""
    distances = np.linalg.norm(wrap_angles(curve.q - q, np.ones(q.size, dtype=bool)), axis=1)
    index = int(np.argmin(distances))
    return float(curve.arc_length[index]), float(distances[index])


def nearest_arc(curve: SelfMotionCurve, q: Array) -> tuple[float, float]:
    """Deprecated name of :func:`nearest_arc_length` (a DeprecationWarning)."""
    warn_renamed("nearest_arc", "nearest_arc_length")
    return nearest_arc_length(curve, q)


@dataclass(frozen=True)
class FinalSpeedPrediction:
    """The law's final ``|s|`` of a run, or why it has none.

    Attributes:
        final_speed: rad/s, or ``None`` where the law does not apply.
        reason: ``None`` with a number; otherwise a sentence saying which premise fails.
    """

    final_speed: float | None
    reason: str | None

    def summary(self) -> dict[str, Any]:
        """``final_speed`` (rad/s, ``None`` where the law does not apply) and ``reason``."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row: ``final_speed``, rad/s (NaN where the law does not apply)."""
        return series_columns([("final_speed", "rad/s", np.nan if self.final_speed is None else self.final_speed)],
                              rows=1)


def predicted_final_speed(arm: Arm, q0: Array, qd0: Array, scheme: str, time: float, *,
                          speed_cap: float = 100.0, control_period: float | None = None,
                          **options: Any) -> float | None:
    """``final_speed_prediction(...).final_speed``: the number alone, ``None`` where the law does not apply."""
    return final_speed_prediction(arm, q0, qd0, scheme, time, speed_cap=speed_cap, control_period=control_period,
                                  **options).final_speed


def final_speed_prediction(arm: Arm, q0: Array, qd0: Array, scheme: str, time: float, *,
                           speed_cap: float = 100.0, control_period: float | None = None,
                           run: SimulationResult | None = None, **options: Any) -> FinalSpeedPrediction:
    """The law's ``|s|`` after ``time`` s of a run from ``(q0, qd0)`` with the tip held, where its premises hold.

    They hold when r = 1, ``qd0`` is a pure self-motion (``qd0 = s0 u`` to 1e-9), the
    curve through ``q0`` can be traced, the controller's acceleration along it is
    quadratic in the speed on each side (:attr:`SpeedLawCoefficients.quadratic_in_speed`)
    and, given the simulated ``run``, its tip stayed on the curve (``run.tip_held``:
    the law assumes the task error zero). Otherwise ``final_speed`` is ``None`` and
    ``reason`` says which failed. ``control_period`` (s): a sampled controller with held
    torque (:func:`speed_law_coefficients`). ``options`` are the controller's (its ``posture``
    defaults to ``q0``, as in :func:`selfmotion.simulation.run.simulate`).
    """
    def none(reason: str) -> FinalSpeedPrediction:
        return FinalSpeedPrediction(None, reason)

    if arm.n - arm.m != 1:
        return none(f"the law is along a self-motion curve (r = 1); {arm.name} has r = {arm.n - arm.m}")
    if "task" in options:
        return none("the law holds the tip still; this run follows a task trajectory")
    if run is not None and run.task_warning is not None:
        return none(f"the law assumes the tip on its target, but {run.task_warning.split(';')[0]}")
    try:
        u = oriented_null_vector(arm.jacobian(q0))
        s0 = float(u @ qd0)
        if np.linalg.norm(qd0 - s0 * u) > 1e-9 * max(1.0, float(np.linalg.norm(qd0))):
            return none("the start velocity is not a pure self-motion (it moves the tip)")
        if s0 == 0.0:
            return FinalSpeedPrediction(0.0, None)
        curve = trace(arm, q0)
        if isinstance(curve, list):  # pragma: no cover - trace from a configuration gives one curve
            curve = curve[0]
        if curve.kinetics is None or curve.samples < 4:
            return none("the self-motion curve through the start could not be traced")

        if scheme not in PAPER_SCHEMES:
            options = {"posture": q0, **options}
        law = speed_law_coefficients(arm, curve, scheme, control_period=control_period, **options)
        if not law.quadratic_in_speed:
            return none(f"{scheme}'s acceleration along the curve is not quadratic in the speed (the check at "
                        f"s = +-{_CHECK_PROBE:g} rad/s is {law.check_residual:.2g} off, relative)")
        start, _ = nearest_arc_length(curve, q0)
        sign = 1.0 if float(curve.kinetics.null_vector[0] @ u) > 0 else -1.0
        return FinalSpeedPrediction(predict_speed(law, start, sign * s0, time, speed_cap=speed_cap,
                                                  samples=2).final_speed, None)
    except SelfMotionError as exc:
        return none(f"the law could not be formed: {exc}")

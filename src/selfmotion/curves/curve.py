"""A traced self-motion curve (r = 1): its samples, kinetics, landmarks and splines.

:class:`SelfMotionCurve` is what :func:`selfmotion.curves.tracing.trace` returns. It
owns one cubic spline per quantity it interpolates over ``arc_length`` (``sigma``)
(periodic on a closed curve): ``k(sigma)`` (the speed decay rate), ``k_g(sigma)``
and ``q(sigma)``, each built once on first use. Everything that integrates
``k`` (the potential ``Phi``, the loop integral, the lap speed factors and
:mod:`selfmotion.speedlaws.torque_minimization`) uses the same spline, and every point between
samples comes from :meth:`SelfMotionCurve.configuration_at`: the spline of
``q`` projected back onto the task by Newton steps.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import CubicSpline

from .._deprecation import renamed_keywords, renamed_method, warn_renamed
from .arc_splines import arc_spline, refined_extremum
from .continuation import TracingCheck
from ..errors import InvalidInputError, SingularConfigurationError
from .ik import project_to_task
from ..pointwise import KineticsBatch, kinetics
from ..result_table import Table
from ..robots.base import Arm
from ..typing import Array
from .points import KineticsRange, Landmark, SingularPoint  # noqa: F401 (re-exported: the curve's records)
from .summary import curve_summary, unstable_fraction, curve_table, limit_crossings, lap_speed_factors_or_none


#: Points closer than this (rad of arc) to a singular point are not refined or
#: reported as landmarks: the kinetics are undefined there and round-off near it.
SINGULAR_EXCLUSION = 0.05


@dataclass(frozen=True)
class SelfMotionCurve:
    """A traced self-motion curve with the kinetics along it (see :mod:`selfmotion.kinetics`).

    Samples are ordered by arc length ``sigma`` along ``+u`` of the start.
    Joint angles are continuous (not wrapped), so a curve that wraps around
    ends 2 pi away from where it started in some joints.

    Attributes:
        arm_name: the arm's name.
        target: the task value the curve holds.
        q: samples (S, n), rad.
        arc_length: sigma at each sample (S,), rad.
        length: total arc length, rad (0 for a single point).
        closed: whether the curve returned to its start.
        stop_reason: "closed", "single point", or why tracing stopped.
        task_error: task error at each sample (S,).
        closure_error: distance from the last predicted point to the start (rad), NaN if open.
        singular_points: singular configurations passed through.
        within_limits: whether each sample is inside the joint position limits (S,).
        kinetics: :class:`~selfmotion.pointwise.result.KineticsBatch` at the samples, ``u``
            along the direction of travel (``None`` for a single singular point).
        arm: the arm (for points between the samples; not compared, not shown).
        curvature_extrema: local maxima and minima of ``|kappa|`` (the paper's A..D).
        stable_points: E points (``k`` crosses zero upward along +u: a valley).
        unstable_points: F points (``k`` crosses zero downward: a ridge).
        self_check: the tracer's self-check (:class:`~selfmotion.curves.continuation.TracingCheck`; None for a
            single point or when tracing with ``self_check=False``).
    """

    arm_name: str
    target: Any
    q: Array
    arc_length: Array
    length: float
    closed: bool
    stop_reason: str
    task_error: Array
    closure_error: float
    singular_points: list[SingularPoint]
    within_limits: NDArray[np.bool_]
    kinetics: KineticsBatch | None
    arm: Arm = field(repr=False, compare=False)
    curvature_extrema: list[Landmark] = field(default_factory=list)
    stable_points: list[Landmark] = field(default_factory=list)
    unstable_points: list[Landmark] = field(default_factory=list)
    self_check: TracingCheck | None = None

    # -- sizes and flags ---------------------------------------------------------

    @property
    def samples(self) -> int:
        """Number of samples S."""
        return int(self.arc_length.size)

    @property
    def max_task_error(self) -> float:
        """Largest task error over the samples (m; m and rad for poses)."""
        return float(np.max(self.task_error)) if self.task_error.size else 0.0

    @property
    def is_point(self) -> bool:
        """Whether the "curve" is a single point (a target on the workspace boundary)."""
        return self.stop_reason == "single point"

    @property
    def has_splines(self) -> bool:
        """Whether the curve has kinetics and enough samples (4) for its splines."""
        return self.kinetics is not None and self.samples > 3

    @property
    def within_limits_fraction(self) -> float:
        """Fraction of the samples inside the joint position limits."""
        return float(np.mean(self.within_limits))

    # -- the splines ------------------------------------------------------------

    def _require_splines(self) -> KineticsBatch:
        if self.kinetics is None or self.samples <= 3:
            raise InvalidInputError("this needs a traced curve (4 samples or more), not a single point")
        return self.kinetics

    @cached_property
    def decay_rate_spline(self) -> CubicSpline:
        """``k(sigma)``, the speed decay rate (1/rad) along the direction of travel: periodic if closed."""
        return arc_spline(self.arc_length, self._require_splines().speed_decay_rate, self.closed)

    @cached_property
    def gravity_coefficient_spline(self) -> CubicSpline:
        """``k_g(sigma) = u^T H g / |H u|^2`` (1/s^2) along the direction of travel: periodic if closed."""
        return arc_spline(self.arc_length, self._require_splines().gravity_coefficient, self.closed)

    @cached_property
    def _potential_spline(self) -> CubicSpline:
        return self.decay_rate_spline.antiderivative()

    @cached_property
    def _drift(self) -> Array:
        """How far the last sample is from the first (a multiple of 2 pi per wrapped joint on a closed curve)."""
        return self.q[-1] - self.q[0] if self.closed else np.zeros(self.q.shape[1])

    @cached_property
    def position_spline(self) -> CubicSpline:
        """``q(sigma)`` minus the linear drift of a wrapping closed curve: periodic if closed."""
        self._require_splines()
        offset = (self.arc_length - self.arc_length[0]) / max(self.length, 1e-300)
        return arc_spline(self.arc_length, self.q - offset[:, None] * self._drift[None, :], self.closed)

    @renamed_keywords(sigma="arc_length")
    def wrap_arc_length(self, arc_length: ArrayLike) -> Array:
        """``arc_length`` (rad) moved into the traced lap ``[sigma_0, sigma_0 + length)`` of a closed curve (unchanged if open)."""
        sigma = np.asarray(arc_length, dtype=float)
        if not self.closed or self.length <= 0:
            return sigma
        start = float(self.arc_length[0])
        return start + np.mod(sigma - start, self.length)

    wrap_arc = renamed_method("wrap_arc_length", "wrap_arc")

    @renamed_keywords(sigma="arc_length")
    def configuration_at(self, arc_length: float) -> Array:
        """The configuration at ``arc_length`` (rad): the spline of ``q``, Newton-projected onto the task.

        On a closed curve ``arc_length`` may lie outside the traced lap; the angles
        then continue (one lap on adds the curve's 2 pi drift).

        Raises:
            InvalidInputError: ``arc_length`` is off the ends of an open curve.
            SingularConfigurationError: Newton did not reach the task (next to a singular point).
        """
        sigma = float(arc_length)
        start = float(self.arc_length[0])
        if not self.closed and not start - 1e-12 <= sigma <= float(self.arc_length[-1]) + 1e-12:
            raise InvalidInputError(f"arc length {sigma:g} is outside the traced (open) curve "
                                    f"[{start:g}, {float(self.arc_length[-1]):g}] rad")
        base = self.position_spline(float(self.wrap_arc_length(sigma))) + self._drift * ((sigma - start) / self.length)
        projected = project_to_task(self.arm, base, self.target)
        if projected.error > 1e-9:  # Newton cannot fail this close to a regular curve
            raise SingularConfigurationError(f"the point at arc length {sigma:g} rad did not project onto the task "
                                         f"(error {projected.error:.2g}): a singular configuration is near")
        return projected.q

    # -- the integral of k --------------------------------------------------------

    @renamed_keywords(sigma="arc_length")
    def potential_at(self, arc_length: ArrayLike) -> Array:
        """``Phi(sigma) = integral_0^sigma k`` at any arc length (laps add the loop integral on a closed curve).

        Under torque minimization ``|s|(sigma) = |s0| exp(-(Phi(sigma) - Phi(sigma0)))``.
        """
        sigma = np.asarray(arc_length, dtype=float)
        spline = self._potential_spline
        origin = self._potential_origin
        if not self.closed:
            arcs = self.arc_length
            if np.any((sigma < arcs[0] - 1e-12) | (sigma > arcs[-1] + 1e-12)):
                raise InvalidInputError("arc length outside the traced (open) curve")
            return spline(sigma) - origin
        start = float(self.arc_length[0])
        laps, within = np.divmod(sigma - start, self.length)
        return spline(start + within) - origin + laps * self._loop

    @cached_property
    def _potential_origin(self) -> float:
        """The antiderivative of ``k`` at ``sigma = 0``, continued by laps on a closed curve.

        ``0`` need not be inside the traced lap (a curve restarted elsewhere, see
        :func:`selfmotion.paper.rolled_curve`), where the periodic spline's antiderivative is undefined.
        """
        spline = self._potential_spline
        if not self.closed:
            return float(spline(0.0))
        start = float(self.arc_length[0])
        laps, within = divmod(-start, self.length)
        return float(spline(start + within)) + laps * self._loop

    @cached_property
    def _loop(self) -> float:
        spline = self._potential_spline
        return float(spline(self.arc_length[-1]) - spline(self.arc_length[0]))

    @cached_property
    def speed_decay_potential(self) -> Array:
        """``Phi`` at the samples (S,) (zeros for a single point or too few samples)."""
        if not self.has_splines:
            return np.zeros(self.samples)
        return self._potential_spline(self.arc_length) - self._potential_origin

    @cached_property
    def loop_integral(self) -> float | None:
        """Closed integral of ``k dsigma`` over one lap along the travel (None if open; 0 for a single point)."""
        if self.is_point:
            return 0.0
        if not self.closed or not self.has_splines:
            return None
        return self._loop

    @property
    def lap_speed_factors(self) -> tuple[float, float] | None:
        """Deprecated (a DeprecationWarning): :func:`selfmotion.lap_speed_factors`, which refuses an open curve."""
        warn_renamed("SelfMotionCurve.lap_speed_factors", "selfmotion.lap_speed_factors(curve)")
        return lap_speed_factors_or_none(self)

    # -- refined extremes of the kinetics -------------------------------------------

    @renamed_keywords(sigma="arc_length")
    def near_singular_point(self, arc_length: float) -> bool:
        """Whether ``arc_length`` (rad) is within :data:`SINGULAR_EXCLUSION` of a singular point (periodically if closed)."""
        if not self.singular_points:
            return False
        gap = np.abs(np.array([p.arc_length for p in self.singular_points]) - float(self.wrap_arc_length(arc_length)))
        if self.closed:
            gap = np.minimum(gap, self.length - gap)
        return bool(np.min(gap) < SINGULAR_EXCLUSION)

    def norm_values(self, field_name: str) -> Array:
        """Norm of a vector field of :class:`~selfmotion.pointwise.result.Kinetics` at the samples (S,)."""
        if self.kinetics is None:
            raise InvalidInputError("a single point has no kinetics along it")
        return np.linalg.norm(getattr(self.kinetics, field_name), axis=-1)

    def norm_spline(self, field_name: str) -> CubicSpline:
        """Spline of :meth:`norm_values` over arc length (built once per field)."""
        cache = self._norm_splines
        if field_name not in cache:
            self._require_splines()
            cache[field_name] = arc_spline(self.arc_length, self.norm_values(field_name), self.closed)
        return cache[field_name]

    @cached_property
    def _norm_splines(self) -> dict[str, CubicSpline]:
        return {}

    @renamed_keywords(sigma="arc_length")
    def norm_at(self, field_name: str, arc_length: float) -> float:
        """The norm of a kinetics field at ``arc_length`` (rad), evaluated exactly at :meth:`configuration_at`."""
        exact = kinetics(self.arm, self.configuration_at(arc_length), joint_limits="ignore")
        return float(np.linalg.norm(getattr(exact, field_name)))

    def norm_range(self, field_name: str) -> KineticsRange | None:
        """Refined min and max of a kinetics field's norm (None for a single point).

        Each is the spline's extremum, refined by a Brent search of :meth:`norm_at`
        (kinetics at the projected configuration) around it, and
        never worse than the best sample; not refined within
        :data:`SINGULAR_EXCLUSION` of a singular point.
        """
        return None if self.kinetics is None else self._norm_range(field_name)

    @cached_property
    def _norm_ranges(self) -> dict[str, KineticsRange]:
        return {}

    def _norm_range(self, field_name: str) -> KineticsRange:
        """:meth:`norm_range` of a curve with kinetics, computed once per field."""
        if field_name in self._norm_ranges:
            return self._norm_ranges[field_name]
        values = self.norm_values(field_name)
        if not self.has_splines:
            return KineticsRange(float(np.min(values)), float(np.max(values)))
        spline = self.norm_spline(field_name)

        def evaluate(sigma: float) -> float:
            return self.norm_at(field_name, sigma)

        def allowed(sigma: float) -> bool:
            return not self.near_singular_point(sigma)

        low = refined_extremum(spline, self.arc_length, values, self.closed, evaluate, largest=False, allowed=allowed)
        high = refined_extremum(spline, self.arc_length, values, self.closed, evaluate, largest=True, allowed=allowed)
        self._norm_ranges[field_name] = KineticsRange(low, high)
        return self._norm_ranges[field_name]

    @property
    def curvature_range(self) -> KineticsRange | None:
        """Refined range of the curvature norm ``|kappa|`` (1/rad); see :meth:`norm_range`."""
        return self.norm_range("curvature")

    @property
    def sustaining_torque_range(self) -> KineticsRange | None:
        """Refined range of the sustaining torque norm ``|t|`` (N m at 1 rad/s)."""
        return self.norm_range("sustaining_torque")

    @property
    def inertial_torque_range(self) -> KineticsRange | None:
        """Refined range of the inertial torque norm ``|H kappa|`` (N m at 1 rad/s)."""
        return self.norm_range("torque_inertial")

    @property
    def coriolis_torque_range(self) -> KineticsRange | None:
        """Refined range of the Coriolis/centrifugal torque norm (N m at 1 rad/s)."""
        return self.norm_range("torque_coriolis")

    # -- reports (in :mod:`selfmotion.curves.summary`) ---------------------------------

    def summary(self) -> dict[str, Any]:
        """The JSON summary (field names are part of the public interface); extremes are refined."""
        return curve_summary(self)

    def unstable_fraction(self) -> tuple[float, float]:
        """Fraction of arc length where travel along ``+u`` (resp. ``-u``) is unstable under torque minimization."""
        return unstable_fraction(self)

    def table(self) -> Table:
        """Per-sample columns with units: arc length, q, every kinetics quantity (unpacks as ``header, values``)."""
        return curve_table(self)

    def limit_crossings(self) -> list[float]:
        """Arc lengths where the curve leaves the joint position limits."""
        return limit_crossings(self)

"""The frozen results of :func:`~selfmotion.nullspace.mode.nullspace_mode` (THEORY.md, "The self-motion mode of a controller")."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from .._deprecation import renamed_field, renamed_keywords
from ..controllers.nullspace_law import NullspaceLaw
from ..curves.curve import SelfMotionCurve
from ..errors import InvalidInputError
from ..result_table import Table, fields_summary, record_table, series_columns
from ..typing import Array
from ..validation import as_vector
from .along import AlongCurve
from .disturbance import disturbed_equilibrium
from .equilibria import Equilibrium, in_basin
from .joint_dynamics import JointDynamics
from .margins import LimitMargin
from .sampled import SampledLimits


#: The static rest's tip offset (m), orientation offset (rad) and task warning (:class:`StableMode`).
RestOffsets = tuple[float, float, "str | None"]


@dataclass(frozen=True)
class StableMode:
    """The linear mode at a stable equilibrium: ``m sigma_ddot + d sigma_dot + k sigma = 0``.

    Attributes:
        equilibrium: the :class:`Equilibrium`.
        mass: ``m = u^T (H + diag(a)) u``, kg m^2 (armature ``a`` included).
        damping: ``d`` = controller + joints, N m s/rad.  controller_damping: the controller's ``d``.
        arm_damping: the joints' own ``u^T diag(b) u``.
        omega: ``sqrt(k / m)``, rad/s.  damping_ratio: ``zeta = d / (2 sqrt(k m))``.
        settle_time: 2 %: ``4 / (zeta omega)`` underdamped, ``4 / (omega (zeta - sqrt(zeta^2 - 1)))`` overdamped, s.
        deflection_per_torque: ``u / k`` (n,): arc moved per N m of constant torque on each joint, rad/(N m).
        friction_band: arc within which the joints' dry friction can hold the elbow, rad (``sum |u_i| f_i / k``).
        margin_minus, margin_plus: :class:`LimitMargin` against / along the travel.
        basin: ``(lo, hi)`` arc interval between the maxima around it (wrapping on a closed curve if ``hi < lo``).
        sampled: :class:`SampledLimits` at the control rate, here.
        rest_tip_offset, rest_orientation_offset: the tip's offset from its target (m; rad, NaN for a position
            task) at the rest of the full static model ``tau(q, 0) = g(q)`` solved from this equilibrium
            (:mod:`.static_rest`): what the 1-D mode, which holds the tip exactly, leaves out; NaN where there is
            no task to sag (a posture callable) or the solve did not converge.
        task_warning: a sentence where that offset exceeds the task tolerance
            (:data:`selfmotion.simulation.result.DEFAULT_TASK_TOLERANCE`) or the solve failed: the equilibrium
            is then not on the curve, and the mode's ``sigma*`` and settle time are approximate.
            These three are properties, solved on first use (``rest_offsets`` holds the solve until then).
    """

    equilibrium: Equilibrium
    mass: float
    damping: float
    controller_damping: float
    arm_damping: float
    omega: float
    damping_ratio: float
    settle_time: float
    deflection_per_torque: Array
    friction_band: float
    margin_minus: LimitMargin
    margin_plus: LimitMargin
    basin: tuple[float, float]
    sampled: SampledLimits
    #: The static rest's ``(tip offset, orientation offset, warning)``, or the callable that computes them: solved
    #: on first use of the three properties below (the full static solve costs more than the rest of the mode)
    #: and kept.
    rest_offsets: RestOffsets | Callable[[], RestOffsets] = field(
        default=(float("nan"), float("nan"), None), repr=False, compare=False)

    def _rest(self) -> RestOffsets:
        value = self.rest_offsets
        if callable(value):
            value = value()
            object.__setattr__(self, "rest_offsets", value)  # a cache of a pure function of the frozen fields
        return value

    @property
    def rest_tip_offset(self) -> float:
        """The static rest's tip offset from its target, m (Attributes; computed on first use)."""
        return self._rest()[0]

    @property
    def rest_orientation_offset(self) -> float:
        """The static rest's orientation offset, rad (NaN for a position task; computed on first use)."""
        return self._rest()[1]

    @property
    def task_warning(self) -> str | None:
        """The sentence where the static rest's offsets pass the task tolerance (Attributes; computed on first
        use)."""
        return self._rest()[2]

    def summary(self) -> dict[str, Any]:
        """The fields by name (units in the Attributes), each nested result as its own summary."""
        return {**fields_summary(self, skip=("rest_offsets",)), "rest_tip_offset": self.rest_tip_offset,
                "rest_orientation_offset": self.rest_orientation_offset, "task_warning": self.task_warning}

    def table(self) -> Table:
        """One row: the equilibrium's ``arc_length`` (rad), ``mass`` (kg m^2), the dampings (N m s/rad), ``omega``
        (rad/s), ``damping_ratio`` (1), ``settle_time`` (s), ``deflection_per_torque_i`` (rad/(N m)),
        ``friction_band`` (rad), ``basin_1``/``basin_2`` (rad)."""
        row = record_table(self, {"mass": "kg m^2", "damping": "N m s/rad", "controller_damping": "N m s/rad",
                                  "arm_damping": "N m s/rad", "omega": "rad/s", "damping_ratio": "1",
                                  "settle_time": "s", "deflection_per_torque": "rad/(N m)", "friction_band": "rad",
                                  "basin": "rad"})
        return Table(("arc_length",) + row.columns, ("rad",) + row.units,
                     np.hstack([[[self.equilibrium.arc_length]], row.values]))


#: The JSON keys of a stable mode (:meth:`NullspaceMode.to_dict`): its fields, the static rest's properties in
#: place of the field that holds their solve (the equilibrium given by its arc length).
_MODE_KEYS = tuple(name for name in StableMode.__dataclass_fields__ if name not in ("equilibrium", "rest_offsets")) \
    + ("rest_tip_offset", "rest_orientation_offset", "task_warning")


@dataclass(frozen=True)
class FreeMode:
    """A self-motion with no restoring force: no posture spring and gravity compensated (``f = 0`` on the curve).

    The elbow is free: it stays where it is put, drifts with any unmodelled torque and coasts after a push,
    slowed only by the joints' own damping: ``m sigma_ddot + d_arm sigma_dot = u^T tau_d``.

    Attributes:
        reason: why (e.g. ``"libfranka has no null-space term"``).
        mass: ``m`` at the start, kg m^2.  arm_damping: ``u^T diag(b) u`` at the start, N m s/rad.
        decay_time: ``m / d_arm``, s, the time constant of a push's coasting (inf without joint damping).
        drift_per_torque: ``u / d_arm`` (n,), the terminal elbow speed per N m of constant torque on each
            joint, rad/s per N m (inf without joint damping: the elbow accelerates).
    """

    reason: str
    mass: float
    arm_damping: float
    decay_time: float
    drift_per_torque: Array

    def summary(self) -> dict[str, Any]:
        """The fields by name (units in the Attributes)."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row: ``mass`` (kg m^2), ``arm_damping`` (N m s/rad), ``decay_time`` (s), ``drift_per_torque_i``
        (rad/s per N m)."""
        return record_table(self, {"mass": "kg m^2", "arm_damping": "N m s/rad", "decay_time": "s",
                                   "drift_per_torque": "rad/s per N m"})


@dataclass(frozen=True, eq=False)
class NullspaceMode:
    """The self-motion mode of a controller along a traced curve (see :func:`~selfmotion.nullspace.mode.nullspace_mode`).

    Attributes:
        curve: the traced :class:`~selfmotion.curves.curve.SelfMotionCurve`.
        controller: the controller's name.  law: its :class:`NullspaceLaw` (``None`` for a posture callable).
        method: ``"analytic"`` (from the law) or ``"probe"`` (from the controller's torque).
        posture: ``q_n`` (n,), rad, or ``None`` (a callable's own).
        arc_length, q, force, potential, gravity_potential, mass, damping: along the curve (S,), see
            :class:`~selfmotion.nullspace.along.AlongCurve`; ``q`` the physical angles.
        equilibria: every :class:`Equilibrium`, by arc length.  modes: a :class:`StableMode` per stable one.
        start_arc_length: the start's arc length, rad (``start_arc``: deprecated).  start_mode: the stable mode whose basin holds the start (or None).
        start_sampled: :class:`SampledLimits` at the start configuration.
        loop_work: ``closed integral of f`` over a lap, J (0 for a conservative law; None if open or the angle wraps).
        joint_dynamics: the joints' own damping, armature, friction used.
        free: a :class:`FreeMode` where nothing restores the elbow (no equilibria then), else ``None``.
    """

    curve: SelfMotionCurve = field(repr=False)
    controller: str
    law: NullspaceLaw | None
    method: str
    posture: Array | None
    arc_length: Array
    q: Array
    force: Array
    potential: Array
    gravity_potential: Array | None
    mass: Array
    damping: Array
    equilibria: tuple[Equilibrium, ...]
    modes: tuple[StableMode, ...]
    start_arc_length: float
    start_mode: StableMode | None
    start_sampled: SampledLimits
    loop_work: float | None
    joint_dynamics: JointDynamics
    along: AlongCurve | None = field(repr=False, default=None)
    exact_force: Callable[[float], float] | None = field(repr=False, default=None)
    free: FreeMode | None = None

    def disturbed(self, torque: Any, mode: StableMode | None = None) -> Any:
        """Where a constant joint torque ``tau_d`` (n,) N m moves ``mode`` (default the start's): a
        :class:`~selfmotion.nullspace.disturbance.DisturbedEquilibrium`."""

        chosen = self.start_mode if mode is None else mode
        if chosen is None and self.free is not None:
            raise InvalidInputError(f"the elbow is free ({self.free.reason}): a constant torque drifts it without"
                                    " bound; there is no equilibrium to move")
        if chosen is None:
            raise InvalidInputError("the start lies in no stable equilibrium's basin: give the mode to disturb")
        assert self.exact_force is not None and self.along is not None
        posture = self.posture if self.posture is not None else self.curve.q[0]
        return disturbed_equilibrium(self.curve, self.along, self.exact_force, posture, chosen,
                                     as_vector(torque, self.curve.arm.n, "disturbance torque"))

    start_arc = renamed_field("start_arc_length", "start_arc")

    @renamed_keywords(sigma="arc_length")
    def mode_at(self, arc_length: float) -> StableMode | None:
        """The stable mode whose basin holds ``arc_length`` (rad; a start at rest there ends at its minimum, with damping)."""
        sigma = float(self.curve.wrap_arc_length(arc_length))
        for mode in self.modes:
            if in_basin(sigma, mode.basin, self.curve.closed):
                return mode
        return None

    def summary(self) -> dict[str, Any]:
        """The JSON summary (:meth:`to_dict`, the ``selfmotion nullspace --json`` record)."""
        return self.to_dict()

    def table(self) -> Table:
        """Along the curve: ``arc_length`` (rad), ``q_i`` (rad), ``force`` (N m), ``potential`` (J),
        ``gravity_potential`` (J; NaN where gravity is compensated), ``mass`` (kg m^2), ``damping`` (N m s/rad)."""
        gravity = np.full(self.arc_length.shape, np.nan) if self.gravity_potential is None else self.gravity_potential
        return series_columns([("arc_length", "rad", self.arc_length), ("q", "rad", self.q), ("force", "N m", self.force),
                               ("potential", "J", self.potential), ("gravity_potential", "J", gravity),
                               ("mass", "kg m^2", self.mass), ("damping", "N m s/rad", self.damping)])

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready summary (arrays as lists)."""

        def plain(value: Any) -> Any:
            if isinstance(value, np.ndarray):
                return value.tolist()
            if isinstance(value, float) and not np.isfinite(value):
                return None if np.isnan(value) else ("inf" if value > 0 else "-inf")
            if isinstance(value, (np.floating, np.integer, np.bool_)):
                return plain(value.item())
            if isinstance(value, tuple):
                return [plain(v) for v in value]
            if hasattr(value, "__dataclass_fields__"):
                record = {name: plain(getattr(value, name)) for name in value.__dataclass_fields__}
                return record | {old: record[new] for old, new in getattr(value, "OLD_JSON_KEYS", {}).items()}
            return value

        start = None if self.start_mode is None else self.modes.index(self.start_mode)
        return {
            "robot": self.curve.arm_name, "controller": self.controller, "method": self.method,
            "posture": plain(self.posture), "closed": self.curve.closed, "length": self.curve.length,
            "start_arc": self.start_arc_length, "start_arc_length": self.start_arc_length, "start_mode": start, "loop_work": plain(self.loop_work),
            "equilibria": [plain(e) for e in self.equilibria],
            "modes": [{name: plain(getattr(m, name)) for name in _MODE_KEYS} | {"arc_length": m.equilibrium.arc_length}
                      for m in self.modes],
            "start_sampled": plain(self.start_sampled),
            "free": plain(self.free),
        }

"""The result records of the reproduction: chosen start points, simulation outcomes, claims, the report."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..result_table import Table, fields_summary, record_table
from ..simulation.run import SimulationResult
from ..curves.curve import SelfMotionCurve
from ..typing import Array
from .settings import PaperSettings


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

    def summary(self) -> dict[str, Any]:
        """The fields by name (units in the Attributes)."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row: ``target_x`` (m), ``arc_length`` (rad), ``q_i`` (rad), ``duration`` (s)."""
        return record_table(self, {"target_x": "m", "arc_length": "rad", "q": "rad", "duration": "s"})


#: The numeric fields of :class:`SimulationOutcome` and their units.
OUTCOME_UNITS = {"duration": "s", "final_time": "s", "initial_speed": "rad/s", "final_speed": "rad/s",
                 "peak_speed": "rad/s", "peak_speed_time": "s", "initial_torque": "N m", "final_torque": "N m",
                 "peak_torque": "N m", "peak_torque_time": "s", "min_torque": "N m", "divergence_time": "s",
                 "max_task_error": "m", "speed_law_final_speed": "rad/s"}


@dataclass(frozen=True)
class SimulationOutcome:
    """The numbers of one simulated run (see :class:`~selfmotion.simulation.result.SimulationResult`).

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

    def summary(self) -> dict[str, Any]:
        """The fields by name (units in the Attributes)."""
        return fields_summary(self)

    def table(self) -> Table:
        """One row of the numbers: times (s), speeds (rad/s), torques (N m), ``max_task_error`` (m); NaN for None."""
        return record_table(self, OUTCOME_UNITS)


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

    @property
    def schemes(self) -> tuple[str, ...]:
        """The simulated schemes, in order of first run (``scheme_index`` of :meth:`table`)."""
        return tuple(dict.fromkeys(outcome.scheme for outcome in self.simulations))

    def summary(self) -> dict[str, Any]:
        """The content of ``report.json`` (``data``; its units are those of the records), with ``schemes``."""
        return {**self.data, "schemes": list(self.schemes)}

    def table(self) -> Table:
        """One row per simulated run (``simulations``): ``figure`` (6: from E, 7: from F), ``direction``
        (+1/-1), ``scheme_index`` (into :attr:`schemes`), ``completed`` (0/1), the times (s), speeds (rad/s),
        torques (N m), ``max_task_error`` (m) and the speed law's ``speed_law_final_speed`` (rad/s; NaN if none)."""
        names, units = tuple(OUTCOME_UNITS), tuple(OUTCOME_UNITS.values())
        schemes = self.schemes
        rows = [[6.0 if outcome.point == "E" else 7.0, 1.0 if outcome.direction == "+" else -1.0,
                 float(schemes.index(outcome.scheme)), float(outcome.status == "completed"),
                 *(float("nan") if getattr(outcome, name) is None else float(getattr(outcome, name)) for name in names)]
                for outcome in self.simulations]
        columns = ("figure", "direction", "scheme_index", "completed") + names
        return Table(columns, ("1", "1", "1", "1") + units, np.array(rows, dtype=float).reshape(len(rows), len(columns)))

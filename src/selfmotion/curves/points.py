"""The records of a traced curve's points: singular points, landmarks (A..D, E, F) and refined ranges.

They are fields of :class:`~selfmotion.curves.curve.SelfMotionCurve` (``singular_points``, ``landmarks``,
``curvature_range`` ...); arc lengths in rad along the curve's ``arc_length`` axis, configurations in rad.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..result_table import FieldsSummary, Table, record_table
from ..typing import Array


@dataclass(frozen=True)
class SingularPoint(FieldsSummary):
    """A singular configuration the curve passes through (rank of J drops, rho -> 0).

    Attributes:
        arc_length: where along the curve, rad.
        q: the configuration (rad), Newton-projected onto the task.
        singularity: singularity measure of J there (0 = exactly singular).
    """

    arc_length: float
    q: Array
    singularity: float

    def table(self) -> Table:
        """One row: ``arc_length`` (rad), ``q_i`` (rad), ``singularity`` (1)."""
        return record_table(self, {"arc_length": "rad", "q": "rad", "singularity": "1"})


@dataclass(frozen=True)
class Landmark(FieldsSummary):
    """A marked point of a curve.

    Attributes:
        label: "A", "B", ... for curvature extremes; "E1", "F1", ... for the
            zero crossings of ``k``.
        kind: "curvature-max", "curvature-min", "stable" (E) or "unstable" (F).
        arc_length: position along the curve, rad.
        q: configuration, rad.
        value: curvature norm ``|kappa|`` (1/rad) for extremes; slope ``dk/dsigma``
            (1/rad^2) for E/F points.
    """

    label: str
    kind: str
    arc_length: float
    q: Array
    value: float

    def table(self) -> Table:
        """One row: ``arc_length`` (rad), ``q_i`` (rad), ``value`` (1/rad for extremes, 1/rad^2 for E/F points)."""
        return record_table(self, {"arc_length": "rad", "q": "rad",
                                   "value": "1/rad" if self.kind.startswith("curvature") else "1/rad^2"})


@dataclass(frozen=True)
class KineticsRange:
    """Smallest and largest value of a norm along a curve, refined between the samples.

    Attributes:
        minimum: the smallest value (units of the quantity at 1 rad/s).
        maximum: the largest value.
    """

    minimum: float
    maximum: float

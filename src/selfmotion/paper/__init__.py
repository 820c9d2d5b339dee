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

from .claims import (
    claims_fig2,
    claims_fig3,
    claims_fig4,
    claims_fig5,
    claims_fig6,
    claims_fig7,
)
from .curves import curvature_norm, curve_kinetics, distinct_singular_points, flatness, landmark_table, rolled_curve, trace_family
from .figures import figure_2_and_3, figure_4, figure_5, figure_simulation
from .points import choose_stable_point, choose_unstable_point
from .reproduction import reproduce
from .runs import outcome, run_simulations
from .results import ChosenPoint, Claim, PaperReport, SimulationOutcome
from .settings import DIRECTIONS, PAPER, VIEW_321, PaperSettings

__all__ = [
    "ChosenPoint",
    "Claim",
    "DIRECTIONS",
    "PAPER",
    "PaperReport",
    "PaperSettings",
    "SimulationOutcome",
    "VIEW_321",
    "choose_stable_point",
    "choose_unstable_point",
    "claims_fig2",
    "claims_fig3",
    "claims_fig4",
    "claims_fig5",
    "claims_fig6",
    "claims_fig7",
    "curvature_norm",
    "curve_kinetics",
    "distinct_singular_points",
    "figure_2_and_3",
    "figure_4",
    "figure_5",
    "figure_simulation",
    "flatness",
    "landmark_table",
    "outcome",
    "reproduce",
    "rolled_curve",
    "run_simulations",
    "trace_family",
]

"""The bench's ``end-static`` and ``end-tip`` rows: where a settle run ends, from the full static model.

``end-static``: MuJoCo's last configuration projected on the curve (arc length, rad) against the rest of the
full static model ``tau(q, 0) = g(q)`` solved from the 1-D mode's ``sigma*`` with the tip free to sag
(:mod:`selfmotion.nullspace.static_rest`; solved by :func:`selfmotion.bench.settle.predict_settle`, which
linearizes the loop there), met within the settle band; ``end-tip``: the tip's position offset
from its target at those two configurations, m (the 1-D law says 0).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..nullspace.static_rest import StaticRest, project
from ..curves.curve import SelfMotionCurve
from ..robots.base import Arm
from ..typing import Array

NAN = float("nan")
#: One row: (test, predicted, simulated, met, note).
Row = tuple[str, float, float, "bool | None", str]


def arc_gap(curve: SelfMotionCurve, x: Array) -> Array:
    """Arc differences ``x`` folded to ``[-L/2, L/2)`` on a closed curve of length ``L``."""
    if not curve.closed:
        return x
    return np.asarray((x + 0.5 * curve.length) % curve.length - 0.5 * curve.length)


def final_on_curve(arm: Arm, curve: SelfMotionCurve, run: Any, q0: Array, push: float) -> tuple[StaticRest, str]:
    """A settle run's last configuration projected on ``curve`` (its target the one at ``q0``), and why it has no
    arc position: empty, or a note where it ended farther from the curve than the ``push`` (rad) that started it.
    Such a run left the curve (another branch, or a tip far off its target): the arc length of its nearest
    sample, or ``integral u . qd dt``, is no place on the curve, so the ``end`` rows give no simulated value."""
    final = project(arm, curve, np.asarray(run.q[-1], dtype=float), arm.task(q0))
    if final.off_curve <= push:
        return final, ""
    return final, (f"MuJoCo's end is {final.off_curve:.2g} rad from the curve, farther than the {push:g} rad push: "
                   f"the run left the curve (no arc position on it)")


def static_end_rows(curve: SelfMotionCurve, rest: StaticRest | None, star: float, final: StaticRest, left: str,
                    band: float, ended: bool | None, end_note: str) -> tuple[Row, Row]:
    """The two rows of a completed settle run (module docstring): ``rest`` the full static model's (None without a
    1-D ``sigma*`` to start it from), ``final`` and ``left`` the run's end as :func:`final_on_curve` gives them;
    ``ended`` is the 1-D ``end`` row's verdict (None: censored by the settle cap, and so is a miss here)."""
    if rest is None or not np.isfinite(star):
        return ("end-static", NAN, NAN, None, end_note), ("end-tip", NAN, NAN, None, end_note)
    gap = float(arc_gap(curve, np.array([final.arc_length - rest.arc_length]))[0])
    notes = [f"the static rest {rest.off_curve:.2g} rad off the curve (MuJoCo's end {final.off_curve:.2g} rad)"]
    along = float(arc_gap(curve, np.array([rest.arc_length - star]))[0])
    if abs(along) > band:  # the 1-D minimum needs the tip held rigidly: the soft task's rest is elsewhere
        notes.append(f"the full static rest is {along:.3g} rad along the curve from the 1-D sigma*")
    if left:
        notes.append(left)
    if not rest.converged:
        notes.append(f"the static solve did not converge (residual {rest.residual:.2g} N m)")
    met: bool | None = bool(rest.converged and not left and abs(gap) <= band)
    if not met and ended is None:
        met = None
        notes.append("not judged: the predicted settle time is longer than the run (settle_cap)")
    return (("end-static", rest.arc_length if rest.converged else NAN, NAN if left else rest.arc_length + gap, met,
             "; ".join(notes)),
            ("end-tip", rest.tip_offset if rest.converged else NAN, final.tip_offset, None,
             "tip offset from the target, m: the static model's rest against MuJoCo's end"))

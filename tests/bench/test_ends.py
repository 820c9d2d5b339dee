"""The bench's end rows: a settle run's end on the curve, and no arc position for a run that left it."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.bench.ends import arc_gap, final_on_curve, static_end_rows

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
PUSH, BAND = 0.2, 0.004


@pytest.fixture(scope="module")
def panda_curve():
    arm = sm.load("panda")
    return arm, sm.trace(arm, READY)


@pytest.fixture(scope="module")
def rest(panda_curve):
    """isaaclab-osc's full static rest with the posture at the pose: the pose itself."""
    from selfmotion.nullspace.static_rest import static_rest
    from selfmotion.simulation.run import build_controller

    arm, curve = panda_curve
    ctl = build_controller(arm, READY, "isaaclab-osc", None, None, 1.0, {"posture": READY})
    return static_rest(arm, ctl, curve, READY, arm.task(READY))


def _run_ending_at(q):
    return SimpleNamespace(q=np.array([READY, q]))


def test_an_end_on_the_curve_has_its_arc_length(panda_curve):
    arm, curve = panda_curve
    on = curve.configuration_at(0.3)
    final, left = final_on_curve(arm, curve, _run_ending_at(on), READY, PUSH)
    assert left == "" and final.off_curve < 1e-6
    assert final.arc_length == pytest.approx(0.3, abs=1e-6) and final.tip_offset < 1e-6


def test_an_end_off_the_curve_has_no_arc_position(panda_curve, rest):
    """Off the curve by more than the push (0.5 rad in the elbow joint): the nearest sample's arc length is no
    place on the curve, so the static row gives no simulated value and is a miss (before: a number, -0.04 rad,
    for xArm 7 runs that ended 2.8 rad from their curve)."""
    arm, curve = panda_curve
    off = curve.configuration_at(0.3) + np.array([0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 0.0])
    final, left = final_on_curve(arm, curve, _run_ending_at(off), READY, PUSH)
    assert final.off_curve > PUSH and "left the curve" in left and f"{final.off_curve:.2g} rad" in left
    static, tip = static_end_rows(curve, rest, 0.0, final, left, BAND, False, "")
    assert static[0] == "end-static" and np.isnan(static[2]) and static[3] is False and left in static[4]
    assert static[1] == pytest.approx(0.0, abs=1e-8)  # the prediction stands: the posture is the pose
    assert tip[2] == pytest.approx(final.tip_offset) and tip[2] > 0.01  # the tip offset is still measured
    censored, _ = static_end_rows(curve, rest, 0.0, final, left, BAND, None, "")
    assert censored[3] is None and np.isnan(censored[2])


def test_the_static_row_of_an_end_near_the_rest_is_met(panda_curve, rest):
    arm, curve = panda_curve
    near = curve.configuration_at(0.001)
    final, left = final_on_curve(arm, curve, _run_ending_at(near), READY, PUSH)
    static, _ = static_end_rows(curve, rest, 0.0, final, left, BAND, True, "")
    assert static[3] is True and static[2] == pytest.approx(0.001, abs=1e-6)
    assert "from the 1-D sigma*" not in static[4]  # the rest is sigma* itself


def test_a_rest_away_from_sigma_star_is_said(panda_curve, rest):
    """Where the 1-D sigma* is a minimum only with a rigid tip (Panda pose 10: 0.257 rad from the full rest)."""
    arm, curve = panda_curve
    final, left = final_on_curve(arm, curve, _run_ending_at(READY), READY, PUSH)
    static, _ = static_end_rows(curve, rest, 0.1, final, left, BAND, True, "")
    assert "the full static rest is -0.1 rad along the curve from the 1-D sigma*" in static[4] and static[3]
    assert static_end_rows(curve, None, 0.1, final, left, BAND, True, "why")[0][1:] == (
        pytest.approx(float("nan"), nan_ok=True), pytest.approx(float("nan"), nan_ok=True), None, "why")


def test_arc_gap_folds_a_closed_curve(panda_curve):
    _, curve = panda_curve
    assert curve.closed
    gaps = arc_gap(curve, np.array([0.1, curve.length - 0.1, -curve.length + 0.2]))
    np.testing.assert_allclose(gaps, [0.1, -0.1, 0.2], atol=1e-12)

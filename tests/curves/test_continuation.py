"""The predictor-corrector continuation and the tracer's settings (selfmotion.curves.continuation)."""

import numpy as np
import pytest

from selfmotion import TraceOptions, trace
from selfmotion.curves.continuation import CLOSURE_GAP, STEP_CAP, expected_steps, follow_curve
from selfmotion.errors import InvalidInputError
from selfmotion.curves.ik import project_to_task, solve
from selfmotion.kinematics.linalg import oriented_null_vector, singularity_measure
from selfmotion.robots.base import wrap_angles
from selfmotion.robots.planar import paper_arm

ARM = paper_arm()
Q0 = np.array([0.67237451, -0.32742372, -1.63553137])  # near the x = 2 m curve
Q_START = project_to_task(ARM, Q0, np.array([2.0, 0.0])).q


@pytest.fixture(scope="module")
def start():
    from selfmotion.curves.ik import project_to_task

    return project_to_task(ARM, Q0, np.array([2.0, 0.0])).q


def test_it_closes_on_the_start_holding_the_task(start):
    samples = follow_curve(ARM, start, ARM.task(start))
    assert samples.closed and samples.reason == "closed" and samples.closure < 1e-6
    np.testing.assert_allclose(samples.points[-1], samples.points[0], atol=1e-12)  # the start, unwrapped
    assert np.max(np.linalg.norm(ARM.task(samples.points) - ARM.task(start), axis=1)) < 1e-9
    # Steps never exceed max_step, and the arc length is the sum of chord-like steps.
    steps = np.diff(samples.arcs)
    assert np.all(steps > 0) and np.max(steps) <= TraceOptions().max_step + 1e-15
    chords = np.linalg.norm(np.diff(samples.points, axis=0), axis=1)
    assert np.all(chords <= steps * (1 + 1e-9)) and np.all(chords >= steps * (1 - 1e-3))


def test_tangents_are_unit_null_vectors_along_the_travel(start):
    samples = follow_curve(ARM, start, ARM.task(start), TraceOptions(max_step=0.08))
    for q, t in zip(samples.points[::9], samples.tangents[::9]):
        u = oriented_null_vector(ARM.jacobian(q))
        assert abs(abs(float(u @ t)) - 1.0) < 1e-12 and np.linalg.norm(ARM.jacobian(q) @ t) < 1e-12
    # Along the travel: each tangent agrees with the step taken to the next sample.
    steps = np.diff(samples.points, axis=0)
    assert np.all(np.sum(steps * samples.tangents[:-1], axis=1) > 0)


def test_limits_stop_it_and_say_why(start):
    short = follow_curve(ARM, start, ARM.task(start), TraceOptions(max_length=1.0))
    assert not short.closed and short.reason == "length limit (1 rad) reached" and np.isnan(short.closure)
    assert 1.0 <= short.arcs[-1] < 1.0 + TraceOptions().max_step
    few = follow_curve(ARM, start, ARM.task(start), TraceOptions(max_steps=5))
    assert not few.closed and few.reason == "step limit (5 steps) reached" and few.arcs.size <= 6


def test_singular_points_are_located_on_the_task():
    from selfmotion.curves.ik import solve

    target = np.array([1.0, 0.0])
    q = max((s.q for s in solve(ARM, target)), key=lambda q: float(singularity_measure(ARM.jacobian(q))))
    samples = follow_curve(ARM, q, target)
    assert samples.singular
    for sigma, q_s in samples.singular:
        assert 0 < sigma < samples.arcs[-1]
        assert float(singularity_measure(ARM.jacobian(q_s))) < 1e-6
        assert np.linalg.norm(ARM.task_error(q_s, target)) < 1e-9
        # Between the two samples that bracket it.
        i = int(np.searchsorted(samples.arcs, sigma))
        gap = np.linalg.norm(wrap_angles(samples.points[i] - q_s, ARM.revolute))
        assert gap <= 1.5 * (samples.arcs[i] - samples.arcs[i - 1])


@pytest.mark.parametrize("field, value", [("max_step", 0.0), ("max_turn", -1.0), ("max_length", np.inf),
                                          ("max_step", np.nan), ("max_steps", 0), ("seeds", 2.5),
                                          ("tolerance", 0.0)])
def test_bad_options_are_refused_with_their_name(field, value):
    with pytest.raises(InvalidInputError, match=field):
        TraceOptions(**{field: value})


def test_keywords_and_options_trace_the_same_curve(start):
    by_keyword = trace(ARM, start, max_step=0.08, max_turn=0.08)
    by_options = trace(ARM, start, options=TraceOptions(max_step=0.08, max_turn=0.08))
    np.testing.assert_array_equal(by_keyword.q, by_options.q)
    default = trace(ARM, start)
    assert default.samples > by_keyword.samples  # the defaults (0.04) are finer
    with pytest.raises(TypeError, match="max_stp"):
        trace(ARM, start, max_stp=0.1)


# -- closure at the first return, steps that fit the curve (issue 14, item 1) -------------------------------


def small_loop_length_per_root_gap():
    """The exact small-loop limit of length / sqrt(3 - x) for the paper arm's target (x, 0) as x -> 3.

    With absolute link angles theta (q1 = theta1, q2 = theta2 - theta1, q3 = theta3 - theta2),
    x = 3 - |theta|^2 / 2 + O(theta^4) and y = sum(theta) + O(theta^3): the curve tends to the circle
    |theta| = sqrt(2 (3 - x)) in the plane sum(theta) = 0, mapped linearly to q.
    """
    from scipy.integrate import quad

    to_q = np.array([[1.0, 0.0, 0.0], [-1.0, 1.0, 0.0], [0.0, -1.0, 1.0]])
    e1, e2 = np.array([1.0, -1.0, 0.0]) / np.sqrt(2), np.array([1.0, 1.0, -2.0]) / np.sqrt(6)
    speed = lambda t: np.linalg.norm(to_q @ (np.cos(t) * e1 + np.sin(t) * e2))  # noqa: E731
    return np.sqrt(2.0) * quad(speed, 0.0, 2 * np.pi, epsabs=1e-13)[0]


def test_small_loops_near_full_reach_are_traced_once_with_the_exact_scaling():
    # Before: 3 - 1e-5 two laps (0.0851 rad, 4 E, 4 F), 3 - 1e-6 six (0.0807 rad, 12 E, 12 F), 3 - 3e-7 never closed.
    exact = small_loop_length_per_root_gap()
    assert exact == pytest.approx(13.4477, abs=1e-4)
    ratios = []
    for gap in (1e-4, 1e-5, 1e-6, 3e-7):
        curve = trace(ARM, target=[3.0 - gap, 0.0])
        assert curve.closed and curve.stop_reason == "closed"
        assert (len(curve.stable_points), len(curve.unstable_points)) == (2, 2)
        assert curve.self_check is not None and curve.self_check.passed
        ratios.append(curve.length / np.sqrt(gap))
    # The next term is O(3 - x): 1e-4 relative at most here, and the ratios converge to the limit.
    np.testing.assert_allclose(ratios, exact, rtol=2e-5)
    assert abs(ratios[-1] - exact) < abs(ratios[0] - exact)


def test_a_large_max_step_closes_after_one_lap():
    # Before: closure was accepted only after 2 max_step of arc, so max_step=10 went round twice (28.35 rad).
    one_lap = follow_curve(ARM, Q_START, ARM.task(Q_START))
    for max_step in (2.0, 10.0):
        samples = follow_curve(ARM, Q_START, ARM.task(Q_START), TraceOptions(max_step=max_step))
        assert samples.closed and samples.arcs[-1] == pytest.approx(one_lap.arcs[-1], rel=1e-6)
        assert np.max(np.diff(samples.arcs)) <= STEP_CAP + 1e-15


def test_the_first_return_ends_the_trace():
    samples = follow_curve(ARM, Q_START, ARM.task(Q_START))
    distances = np.linalg.norm(wrap_angles(samples.points - Q_START, ARM.revolute), axis=1)
    steps = np.diff(samples.arcs)
    # Away from the two ends, no sample comes back within a few steps of the start.
    inside = (samples.arcs > 0.5) & (samples.arcs < samples.arcs[-1] - 0.5)
    assert np.all(distances[inside] > 0.25)
    assert distances[-2] <= steps[-1] * (1 + 1e-9) and samples.closure < CLOSURE_GAP * steps[-1]


def test_steps_fit_a_loop_smaller_than_max_step():
    # Before, at 3 - 3e-7 (a 0.0074 rad loop), steps of max_step = 0.04 rad jumped round it and never closed.
    target = np.array([3.0 - 3e-7, 0.0])
    q = max((s.q for s in solve(ARM, target)), key=lambda q: float(singularity_measure(ARM.jacobian(q))))
    samples = follow_curve(ARM, q, target)
    assert samples.closed
    steps = np.diff(samples.arcs)
    chords = np.linalg.norm(np.diff(samples.points, axis=0), axis=1)
    assert np.max(steps) < samples.arcs[-1] / 50
    assert np.all(chords >= steps * (1 - 1e-3)) and np.all(chords <= steps * (1 + 1e-9))
    turns = np.arccos(np.clip(np.sum(samples.tangents[1:] * samples.tangents[:-1], axis=1), -1, 1))
    assert np.max(turns) <= TraceOptions().max_turn


# -- the work estimate --------------------------------------------------------


def test_the_work_estimate_predicts_the_steps_of_a_finer_trace():
    pilot = follow_curve(ARM, Q_START, ARM.task(Q_START), TraceOptions(max_step=0.08, max_turn=0.08))
    for options in (TraceOptions(max_step=0.01), TraceOptions(max_turn=0.01), TraceOptions(max_step=0.002)):
        actual = follow_curve(ARM, Q_START, ARM.task(Q_START), options)
        assert expected_steps(pilot, options) == pytest.approx(actual.arcs.size - 1, rel=0.1)
        assert actual.steps >= actual.arcs.size - 1  # tried = accepted + rejected


def test_self_check_option_must_be_a_boolean():
    with pytest.raises(InvalidInputError, match="self_check"):
        TraceOptions(self_check="yes")

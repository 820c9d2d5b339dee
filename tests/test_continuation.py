"""The predictor-corrector continuation and the tracer's settings (selfmotion.continuation)."""

import numpy as np
import pytest

from selfmotion import TraceOptions, trace
from selfmotion.continuation import follow_curve
from selfmotion.errors import InvalidInputError
from selfmotion.linalg import oriented_null_vector, singularity_measure
from selfmotion.robots.base import wrap_angles
from selfmotion.robots.planar import paper_arm

ARM = paper_arm()
Q0 = np.array([0.67237451, -0.32742372, -1.63553137])  # near the x = 2 m curve


@pytest.fixture(scope="module")
def start():
    from selfmotion.ik import project_to_task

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
    from selfmotion.ik import solve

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

"""The tracer's self-check (selfmotion.curves.check): halved-step re-checks, the first return, the closing step."""

from dataclasses import replace

import numpy as np
import pytest

from selfmotion import TraceOptions, trace
from selfmotion.curves.continuation import follow_curve
from selfmotion.curves.step import stepper
from selfmotion.errors import TracingCheckError
from selfmotion.curves.ik import project_to_task
from selfmotion.robots.planar import paper_arm
from selfmotion.curves.check import CHECK_SEGMENTS, check_samples

ARM = paper_arm()
TARGET = np.array([2.0, 0.0])
START = project_to_task(ARM, np.array([0.67237451, -0.32742372, -1.63553137]), TARGET).q


@pytest.fixture(scope="module")
def reference():
    """The x = 2 m curve at an eighth of the default step: its length is right to ~1e-10 rad."""
    return follow_curve(ARM, START, TARGET, TraceOptions(max_step=0.005, max_turn=0.005))


def _checked(options):
    samples = follow_curve(ARM, START, TARGET, options)
    return samples, check_samples(stepper(ARM, TARGET, options.tolerance), samples, options.max_turn)


@pytest.mark.parametrize("max_turn", [0.04, 0.16, 0.5])
def test_the_bound_holds_against_a_trace_at_an_eighth_of_the_step(reference, max_turn):
    samples, check = _checked(TraceOptions(max_step=0.5, max_turn=max_turn))
    actual = abs(samples.arcs[-1] - reference.arcs[-1])
    assert check.first_return and check.check_closed and check.segments >= CHECK_SEGMENTS
    assert actual <= check.difference <= 20 * actual + 1e-9  # a bound, and not a vacuous one
    # The Richardson-corrected length is closer to the truth than the traced one.
    assert abs(check.check_length - reference.arcs[-1]) < actual


def test_a_curve_traced_with_the_step_halved_agrees(reference):
    samples, check = _checked(TraceOptions())
    halved, _ = _checked(TraceOptions(max_step=0.02, max_turn=0.02))
    assert check.passed and halved.closed
    assert abs(samples.arcs[-1] - halved.arcs[-1]) <= check.difference < 1e-6
    assert abs(samples.arcs[-1] - reference.arcs[-1]) <= check.difference


def test_a_too_large_step_fails_the_check(monkeypatch):
    """At a tolerance of 1e-6 of the length, max_turn 0.5 is too coarse (its length is 1.8e-5 off), 0.02 is not."""
    import selfmotion.curves.check as tracing_check

    monkeypatch.setattr(tracing_check, "CHECK_TOLERANCE", 1e-6)
    _, check = _checked(TraceOptions(max_step=0.5, max_turn=0.5))
    assert not check.passed and check.difference > check.tolerance
    with pytest.raises(TracingCheckError, match=r"self-check failed.*max_turn 0\.5 .*uncertain by .* at the \d+ steps"):
        trace(ARM, START, max_step=0.5, max_turn=0.5)
    assert trace(ARM, START, max_step=0.02, max_turn=0.02).self_check.passed


def test_a_lap_counted_twice_fails_the_check():
    samples, check = _checked(TraceOptions())
    twice = replace(samples, arcs=np.concatenate([samples.arcs, samples.arcs[1:] + samples.arcs[-1]]),
                    points=np.concatenate([samples.points, samples.points[1:]]),
                    tangents=np.concatenate([samples.tangents, samples.tangents[1:]]))
    doubled = check_samples(stepper(ARM, TARGET, 1e-12), twice, 0.04)
    assert check.passed and not doubled.first_return and not doubled.passed and doubled.difference == np.inf


def test_a_closing_step_that_misses_the_start_fails_the_check():
    samples, _ = _checked(TraceOptions())
    points = samples.points.copy()
    points[-1] = points[-1] + 1e-3 * samples.tangents[-1]  # the "start" moved along the curve by 1e-3 rad
    check = check_samples(stepper(ARM, TARGET, 1e-12), replace(samples, points=points), 0.04)
    assert not check.check_closed and not check.passed


def test_an_open_curve_is_checked_too():
    samples, check = _checked(TraceOptions(max_length=3.0))
    assert not samples.closed and check.passed and not check.check_closed and check.difference < 1e-6

from dataclasses import replace

import numpy as np
import pytest

from selfmotion import kinetics, trace
from selfmotion.errors import InvalidInputError, RedundancyError, SingularConfigurationError, UnreachableTargetError
from selfmotion.robots.base import wrap_angles
from selfmotion.robots.planar import paper_arm, uniform_planar_arm
from selfmotion.curves.tracing import SeveralCurvesError, trace_all

ARM = paper_arm()
FIG2_TARGETS = [1.01, 1.25, 1.5, 1.75, 2.0, 2.25, 2.5, 2.75]


@pytest.fixture(scope="module")
def curve2():
    return trace(ARM, target=[2.0, 0.0])


def closed_form_branches(q_samples, target):
    """Closed-form family: given the last link's absolute angle phi, solve the 2-link wrist IK (both elbows)."""
    phi = np.sum(q_samples, axis=1)
    wrist = target[None, :] - np.stack([np.cos(phi), np.sin(phi)], axis=1)
    d2 = np.sum(wrist**2, axis=1)
    cos_elbow = (d2 - 2.0) / 2.0
    branches = []
    for sign in (1.0, -1.0):
        q2 = sign * np.arccos(np.clip(cos_elbow, -1, 1))
        q1 = np.arctan2(wrist[:, 1], wrist[:, 0]) - np.arctan2(np.sin(q2), 1 + np.cos(q2))
        branches.append(np.stack([q1, q2, phi - q1 - q2], axis=1))
    return branches


@pytest.mark.parametrize("x", FIG2_TARGETS)
def test_fig2_curves_close_hold_the_tip_and_match_the_closed_form_family(x):
    target = np.array([x, 0.0])
    curve = trace(ARM, target=target)
    assert not isinstance(curve, list)
    assert curve.closed and curve.max_task_error < 1e-9
    tips = ARM.task(curve.q)
    assert np.max(np.abs(tips - target)) < 1e-9
    distance = np.min([np.linalg.norm(wrap_angles(curve.q - b, ARM.revolute), axis=1)
                       for b in closed_form_branches(curve.q, target)], axis=0)
    assert np.max(distance) < 1e-8


def test_full_reach_is_a_single_point_and_beyond_is_unreachable():
    point = trace(ARM, target=[3.0, 0.0])
    assert point.is_point and point.length == 0.0 and point.samples == 1
    np.testing.assert_allclose(wrap_angles(point.q[0], ARM.revolute), 0.0, atol=1e-5)
    with pytest.raises(UnreachableTargetError):
        trace(ARM, target=[3.2, 0.0])


def test_reach_below_one_link_gives_two_disjoint_wrapping_curves():
    curves = trace_all(ARM, [0.5, 0.0])
    assert len(curves) == 2
    for c in curves:
        assert c.closed
        # Wraps: the end differs from the start by a multiple of 2 pi in some joint.
        turns = (c.q[-1] - c.q[0]) / (2 * np.pi)
        np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
        assert np.any(np.abs(np.round(turns)) >= 1)


def test_the_x1_curve_passes_through_the_three_singular_configurations():
    curves = trace_all(ARM, [1.0, 0.0])
    found = [wrap_angles(p.q, ARM.revolute) for c in curves for p in c.singular_points]
    expected = np.array([[0, 0, np.pi], [0, np.pi, np.pi], [np.pi, np.pi, 0]])
    for s in expected:
        d = [np.linalg.norm(wrap_angles(f - s, ARM.revolute)) for f in found]
        assert min(d) < 1e-4, (s, found)
    for c in curves:
        assert c.max_task_error < 1e-9


def test_curvature_is_the_second_derivative_of_the_curve(curve2):
    # Finite differences need closely spaced samples: trace the same curve finely.
    curve2 = trace(ARM, curve2.q[0], max_step=0.01, max_turn=0.01)
    s, q = curve2.arc_length, curve2.q
    # Non-uniform three-point second derivative at interior samples.
    h1, h2 = np.diff(s)[:-1], np.diff(s)[1:]
    second = 2 * ((q[2:] - q[1:-1]) / h2[:, None] - (q[1:-1] - q[:-2]) / h1[:, None]) / (h1 + h2)[:, None]
    kappa = curve2.kinetics.curvature[1:-1]
    scale = np.max(np.linalg.norm(kappa, axis=1))
    assert np.max(np.linalg.norm(second - kappa, axis=1)) < 2e-3 * scale
    # Tangent = u (along the direction of travel).
    tangent = (q[2:] - q[:-2]) / (s[2:] - s[:-2])[:, None]
    assert np.max(np.linalg.norm(tangent - curve2.kinetics.null_vector[1:-1], axis=1)) < 1e-3


def test_arc_length_converges_as_the_step_shrinks():
    q0 = trace(ARM, target=[2.0, 0.0]).q[0]
    lengths = [trace(ARM, q0, max_step=h, max_turn=h).length for h in (0.08, 0.04, 0.02, 0.01)]
    differences = np.abs(np.diff(lengths))
    assert differences[-1] < 1e-6 * lengths[-1]
    assert differences[-1] <= differences[0]


def test_stable_and_unstable_points_are_a_valley_and_a_ridge(curve2):
    assert curve2.stable_points and curve2.unstable_points
    for mark in curve2.stable_points + curve2.unstable_points:
        before = kinetics(ARM, curve2.configuration_at(mark.arc_length - 1e-3))
        after = kinetics(ARM, curve2.configuration_at(mark.arc_length + 1e-3))
        u = curve2.kinetics.null_vector[np.searchsorted(curve2.arc_length, mark.arc_length)]
        along_before = before.homogeneous_acceleration @ u
        along_after = after.homogeneous_acceleration @ u
        if mark.kind == "stable":  # accelerations point toward E from both sides
            assert along_before > 0 > along_after
        else:  # and away from F
            assert along_before < 0 < along_after
        assert abs(kinetics(ARM, mark.q).speed_decay_rate) < 1e-6


def test_curvature_extrema_are_labelled_in_order(curve2):
    labels = [m.label for m in curve2.curvature_extrema]
    assert labels[:4] == ["A", "B", "C", "D"]
    kinds = [m.kind for m in curve2.curvature_extrema]
    assert all(k1 != k2 for k1, k2 in zip(kinds, kinds[1:]))  # maxima and minima alternate


def test_summary_has_the_json_contract(curve2):
    summary = curve2.summary()
    for key in ("closed", "length", "samples", "max_task_error", "curvature_min", "curvature_max",
                "sustaining_torque_norm_min", "sustaining_torque_norm_max", "inertial_torque_norm_min",
                "inertial_torque_norm_max", "loop_integral", "stable_points", "unstable_points", "curvature_extrema"):
        assert key in summary
    assert np.isclose(summary["lap_speed_factors"]["+"] * summary["lap_speed_factors"]["-"], 1.0)
    header, table = curve2.table()
    assert table.shape == (curve2.samples, len(header))


def test_bad_input():
    with pytest.raises(SingularConfigurationError):
        trace(ARM, [0.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError):
        trace(ARM, [0.1, 0.2])
    with pytest.raises(InvalidInputError):
        trace(ARM)
    with pytest.raises(RedundancyError):
        trace(uniform_planar_arm(4), [0.1, 0.2, 0.3, 0.4])


def test_panda_self_motion_loop_holds_the_pose():
    from selfmotion.robots.catalog import load

    panda = load("panda")
    q0 = np.array([0.0, -0.5, 0.0, -2.0, 0.0, 1.5, 0.7])
    curve = trace(panda, q0)
    assert curve.closed and curve.max_task_error < 1e-9
    start = panda.task(q0)
    for q in curve.q[:: max(1, curve.samples // 40)]:
        pose = panda.task(q)
        np.testing.assert_allclose(pose[:3, 3], start[:3, 3], atol=1e-9)
        np.testing.assert_allclose(pose[:3, :3], start[:3, :3], atol=1e-9)
    assert curve.stable_points and curve.unstable_points


def test_a_target_with_several_curves_is_refused_by_trace_and_named_trace_all():
    with pytest.raises(SeveralCurvesError, match="trace_all") as caught:
        trace(ARM, target=[0.5, 0.0])
    assert isinstance(caught.value, InvalidInputError)  # the CLI's one-line error, exit 2
    curves = trace_all(ARM, [0.5, 0.0])
    assert len(curves) == 2
    # From a configuration: always that one curve.
    again = trace(ARM, curves[1].q[0])
    assert not isinstance(again, list) and again.length == pytest.approx(curves[1].length, rel=1e-9)


def test_trace_all_takes_the_same_options_as_trace():
    from selfmotion import TraceOptions

    coarse = TraceOptions(max_step=0.08, max_turn=0.08, seeds=6)
    (by_options,) = trace_all(ARM, [2.0, 0.0], options=coarse)
    (by_keywords,) = trace_all(ARM, [2.0, 0.0], seeds=6, max_step=0.08, max_turn=0.08)
    np.testing.assert_array_equal(by_options.q, by_keywords.q)
    assert by_options.samples < trace(ARM, target=[2.0, 0.0]).samples


# -- max_step never changes a result silently; the step budget; the self-check (issue 14, items 1 and 6) -----


@pytest.mark.parametrize("x", [0.5, 1.01, 2.0, 2.9999])
def test_a_large_max_step_gives_the_same_curves(x):
    # Before: max_step=10 gave 28.35 rad at x=2 (two laps), one curve of the two at x=0.5, E/F 4/4 at 2.99999.
    reference = trace_all(ARM, [x, 0.0])
    for max_step in (2.0, 10.0):
        curves = trace_all(ARM, [x, 0.0], max_step=max_step)
        assert len(curves) == len(reference)
        for curve, expected in zip(curves, reference):
            assert curve.closed and curve.length == pytest.approx(expected.length, rel=1e-5)
            assert len(curve.stable_points) == len(expected.stable_points)
            assert len(curve.unstable_points) == len(expected.unstable_points)
            assert curve.self_check.passed


def test_a_tiny_max_step_is_refused_up_front_naming_max_steps():
    import time

    from selfmotion.curves.tracing import StepBudgetError

    started = time.perf_counter()
    with pytest.raises(StepBudgetError, match=r"about 1,4\d\d,\d\d\d steps.*raise max_steps \(--max-steps\)") as caught:
        trace(ARM, target=[2.0, 0.0], max_step=1e-5)  # before: 8 minutes, then 12 open curves
    assert time.perf_counter() - started < 20  # one coarse trace, not the 1.4 million steps
    assert isinstance(caught.value, InvalidInputError)  # the CLI's one-line error, exit 2


def test_a_tiny_max_step_within_the_budget_gives_the_same_closed_curve():
    reference = trace(ARM, target=[3.0 - 1e-6, 0.0])
    fine = trace(ARM, target=[3.0 - 1e-6, 0.0], max_step=1e-5)
    assert fine.closed and fine.length == pytest.approx(reference.length, rel=1e-6)
    assert fine.samples > 1000 and (len(fine.stable_points), len(fine.unstable_points)) == (2, 2)


def test_running_out_of_steps_is_an_error_not_an_open_curve(monkeypatch):
    import selfmotion.curves.tracing as tracing

    monkeypatch.setattr(tracing, "expected_steps", lambda pilot, options: 1.0)  # an estimate far too low
    with pytest.raises(tracing.StepBudgetError, match="did not close within max_steps = 50 steps"):
        trace(ARM, target=[2.0, 0.0], max_steps=50)


def test_the_self_check_is_recorded_and_reported(curve2):
    check = curve2.self_check
    assert check.passed and check.check_closed and check.length == curve2.length
    assert abs(check.length - check.check_length) <= check.difference < 1e-5 < check.tolerance
    assert check.first_return and check.segments >= 8
    assert curve2.summary()["self_check"] == {"length": check.length, "check_length": check.check_length,
                                              "check_closed": True, "difference": check.difference,
                                              "tolerance": check.tolerance, "passed": True,
                                              "segments": check.segments, "first_return": True}
    assert trace(ARM, target=[3.0, 0.0]).summary()["self_check"] is None  # a single point
    assert trace(ARM, curve2.q[0], self_check=False).self_check is None


def test_a_step_dependent_trace_fails_its_self_check_and_its_atlas_row(monkeypatch):
    """A tracer that goes round twice (the old closure bug) is caught."""
    import selfmotion.curves.tracing as tracing
    from selfmotion.atlases.analysis import analyze_target

    real = tracing.follow_curve

    def going_round_twice(arm, q0, target, options, progress=None):
        samples = real(arm, q0, target, options, progress)
        return replace(samples, arcs=np.concatenate([samples.arcs, samples.arcs[1:] + samples.arcs[-1]]),
                       points=np.concatenate([samples.points, samples.points[1:]]),
                       tangents=np.concatenate([samples.tangents, samples.tangents[1:]]))

    monkeypatch.setattr(tracing, "follow_curve", going_round_twice)
    with pytest.raises(tracing.TracingCheckError, match=r"self-check failed.*length 28\.34.*a lap counted twice"):
        trace(ARM, target=[2.0, 0.0])
    row = analyze_target(ARM, np.array([2.0, 0.0]))
    assert row.status != "ok" and "self-check failed" in row.reason


def test_a_long_trace_shows_a_progress_bar(monkeypatch, capsys):
    import selfmotion.curves.tracing as tracing

    trace(ARM, target=[2.0, 0.0], progress=True)
    assert "tracing" not in capsys.readouterr().err  # a short trace: no bar
    monkeypatch.setattr(tracing, "PROGRESS_SECONDS", 0.0)
    trace(ARM, target=[2.0, 0.0], progress=True)
    assert "tracing" in capsys.readouterr().err
    trace(ARM, target=[2.0, 0.0])
    assert "tracing" not in capsys.readouterr().err  # not asked for


def test_the_trace_command_budget_and_large_steps(capsys):
    import json

    from selfmotion.cli import main

    assert main(["trace", "--target", "2", "0", "--max-step", "10", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["length"] == pytest.approx(14.1737, abs=1e-4) and data["self_check"]["passed"]  # before: 28.35
    assert main(["trace", "--target", "2", "0", "--max-step", "1e-5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--max-steps" in err and "steps" in err
    assert main(["trace", "--target", "2.999999", "0", "--max-step", "1e-5", "--max-steps", "300000", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["length"] == pytest.approx(0.0134477, rel=1e-4)

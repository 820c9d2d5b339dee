import numpy as np
import pytest

from selfmotion import kinetics, trace
from selfmotion.errors import InvalidInputError, RedundancyError, SingularConfigurationError, UnreachableTargetError
from selfmotion.robots.base import wrap_angles
from selfmotion.robots.planar import paper_arm, uniform_planar_arm
from selfmotion.tracing import SeveralCurvesError, trace_all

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

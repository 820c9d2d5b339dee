"""Curvature extremes A..D and the E and F points of a curve (selfmotion.curves.landmarks)."""

import numpy as np
import pytest

from selfmotion import kinetics, trace, trace_all
from selfmotion.curves.curve import SINGULAR_EXCLUSION
from selfmotion.curves.landmarks import CURVATURE_FLOOR, STRAIGHT_CURVATURE, extremum_label
from selfmotion.robots.planar import paper_arm

ARM = paper_arm()


@pytest.fixture(scope="module")
def curve():
    return trace(ARM, target=[2.0, 0.0])


def test_labels_run_a_to_d_then_primed():
    assert [extremum_label(i) for i in range(9)] == ["A", "B", "C", "D", "A'", "B'", "C'", "D'", "A''"]


def test_curvature_extremes_are_stationary_points_of_the_exact_curvature(curve):
    assert len(curve.curvature_extrema) == 8
    h = 1e-4
    for mark in curve.curvature_extrema:
        np.testing.assert_allclose(mark.q, curve.configuration_at(mark.arc_length), atol=1e-12)
        exact = curve.norm_at("curvature", mark.arc_length)
        assert mark.value == pytest.approx(exact, rel=1e-6)
        before, after = (curve.norm_at("curvature", mark.arc_length + d) for d in (-h, h))
        # Central difference of |kappa| (exact, on the task): zero to the step's truncation error.
        assert abs(after - before) / (2 * h) < 1e-4 * exact
        wide = [curve.norm_at("curvature", mark.arc_length + d) for d in (-0.05, 0.05)]
        if mark.kind == "curvature-max":
            assert exact > max(wide)
        else:
            assert exact < min(wide)


def test_e_and_f_points_are_zeros_of_k_with_the_named_slope(curve):
    assert [m.label for m in curve.stable_points] == ["E1", "E2", "E3", "E4"]
    assert [m.label for m in curve.unstable_points] == ["F1", "F2", "F3", "F4"]
    h = 1e-4
    for mark in curve.stable_points + curve.unstable_points:
        k = lambda sigma: float(kinetics(ARM, curve.configuration_at(sigma)).speed_decay_rate)  # noqa: E731
        assert abs(k(mark.arc_length)) < 1e-6  # the spline root, O(h^4) off the exact one
        slope = (k(mark.arc_length + h) - k(mark.arc_length - h)) / (2 * h)
        assert mark.value == pytest.approx(slope, rel=1e-4)  # the spline's derivative: O(h^3)
        assert (slope > 0) == (mark.kind == "stable")


def test_nothing_is_marked_next_to_a_singular_point_or_below_the_straightness_floor():
    curves = trace_all(ARM, [1.0, 0.0])
    assert all(np.max(c.norm_values("curvature")) < 1e-5 for c in curves)  # straight lines in joint space
    for c in curves:
        floor = max(CURVATURE_FLOOR * float(np.max(c.norm_values("curvature"))), STRAIGHT_CURVATURE)
        assert all(mark.value > floor for mark in c.curvature_extrema)
        for mark in c.stable_points + c.unstable_points + c.curvature_extrema:
            assert not c.near_singular_point(mark.arc_length)
            gaps = [abs(mark.arc_length - p.arc_length) for p in c.singular_points]
            assert min([min(g, c.length - g) for g in gaps], default=np.inf) >= SINGULAR_EXCLUSION

"""The traced curve's own splines, points between samples, and refined extremes (selfmotion.curves.curve)."""

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from selfmotion import kinetics, kinetics_batch, lap_speed_factors, trace
from selfmotion.curves.curve import KineticsRange, SelfMotionCurve
from selfmotion.errors import InvalidInputError
from selfmotion.robots.base import wrap_angles
from selfmotion.robots.planar import paper_arm

ARM = paper_arm()
TARGET = np.array([2.0, 0.0])

#: Kinetics fields whose norms the summary reports, by summary prefix and curve property.
NORMS = {
    "curvature": ("curvature", "curvature_range"),
    "sustaining_torque_norm": ("sustaining_torque", "sustaining_torque_range"),
    "inertial_torque_norm": ("torque_inertial", "inertial_torque_range"),
    "coriolis_torque_norm": ("torque_coriolis", "coriolis_torque_range"),
}


@pytest.fixture(scope="module")
def curve() -> SelfMotionCurve:
    return trace(ARM, target=TARGET)


def closed_form(phi: np.ndarray, elbow: float) -> tuple[np.ndarray, np.ndarray]:
    """The x = 2 m family in closed form: last link at absolute angle ``phi``, one elbow branch (+1 or -1).

    Returns the configurations (P, 3) and which of them exist (the wrist within reach).
    """
    phi = np.atleast_1d(phi)
    wrist = TARGET[None, :] - np.stack([np.cos(phi), np.sin(phi)], axis=1)
    cos_elbow = (np.sum(wrist**2, axis=1) - 2.0) / 2.0
    q2 = elbow * np.arccos(np.clip(cos_elbow, -1.0, 1.0))
    q1 = np.arctan2(wrist[:, 1], wrist[:, 0]) - np.arctan2(np.sin(q2), 1.0 + np.cos(q2))
    return np.stack([q1, q2, phi - q1 - q2], axis=1), np.abs(cos_elbow) < 1.0 - 1e-9


def dense_extremes(field_name: str) -> tuple[float, float]:
    """Min and max of a kinetics norm over the closed-form family: a dense grid, then Brent in phi."""
    found = []
    for elbow in (1.0, -1.0):
        phi = np.linspace(-np.pi, np.pi, 20001)
        q, valid = closed_form(phi, elbow)
        values = np.linalg.norm(getattr(kinetics_batch(ARM, q[valid]), field_name), axis=-1)
        phi = phi[valid]

        def norm(p: float) -> float:
            return float(np.linalg.norm(getattr(kinetics(ARM, closed_form(np.array([p]), elbow)[0][0]), field_name)))

        for sign, index in ((1.0, int(np.argmin(values))), (-1.0, int(np.argmax(values)))):
            low, high = phi[max(index - 1, 0)], phi[min(index + 1, phi.size - 1)]
            best = minimize_scalar(lambda p: sign * norm(p), bounds=(low, high), method="bounded",
                                   options={"xatol": 1e-12})
            found.append((sign, float(best.fun) * sign))
    return min(v for s, v in found if s > 0), max(v for s, v in found if s < 0)


@pytest.mark.parametrize("prefix", list(NORMS))
def test_summary_extremes_are_the_refined_ones_of_a_dense_closed_form_evaluation(curve, prefix):
    field_name, prop = NORMS[prefix]
    low, high = dense_extremes(field_name)
    summary = curve.summary()
    assert summary[f"{prefix}_min"] == pytest.approx(low, rel=1e-6)
    assert summary[f"{prefix}_max"] == pytest.approx(high, rel=1e-6)
    extent = getattr(curve, prop)
    assert isinstance(extent, KineticsRange)
    assert (extent.minimum, extent.maximum) == (summary[f"{prefix}_min"], summary[f"{prefix}_max"])
    # Never worse than the samples, which lie on the curve.
    samples = curve.norm_values(field_name)
    assert extent.minimum <= samples.min() and extent.maximum >= samples.max()


def test_the_largest_curvature_is_landmark_a(curve):
    a = curve.curvature_extrema[0]
    assert a.label == "A" and a.kind == "curvature-max"
    assert curve.summary()["curvature_max"] == pytest.approx(a.value, rel=1e-6)
    # The sample maximum is measurably below it (what the summary reported before refinement).
    assert np.max(curve.norm_values("curvature")) < a.value * (1 - 1e-5)


def test_configuration_at_lies_on_the_curve_between_samples(curve):
    middles = 0.5 * (curve.arc_length[1:] + curve.arc_length[:-1])
    for sigma in middles[::7]:
        q = curve.configuration_at(sigma)
        assert np.linalg.norm(ARM.task_error(q, TARGET)) < 1e-10
        # On the closed-form family (the chord between samples is off it by O(h^2) ~ 1e-4).
        distance = min(np.linalg.norm(wrap_angles(q - closed_form(np.array([np.sum(q)]), e)[0][0], ARM.revolute))
                       for e in (1.0, -1.0))
        assert distance < 1e-9
    np.testing.assert_allclose(curve.configuration_at(curve.arc_length[40]), curve.q[40], atol=1e-10)


def test_configuration_at_continues_past_one_lap(curve):
    sigma = 0.3
    one = curve.configuration_at(sigma)
    two = curve.configuration_at(sigma + curve.length)
    np.testing.assert_allclose(two - one, curve.q[-1] - curve.q[0], atol=1e-9)


def test_the_curve_builds_each_spline_once(curve):
    assert curve.decay_rate_spline is curve.decay_rate_spline
    assert curve.position_spline is curve.position_spline
    np.testing.assert_allclose(curve.decay_rate_spline(curve.arc_length[:-1]),
                               curve.kinetics.speed_decay_rate[:-1], atol=1e-12)


def test_potential_is_the_integral_of_k_and_laps_add_the_loop(curve):
    from scipy.integrate import quad

    knots = curve.arc_length[curve.arc_length < 1.7]
    reference = sum(quad(lambda s: float(curve.decay_rate_spline(s)), a, b, epsabs=1e-15)[0]
                    for a, b in zip(knots, [*knots[1:], 1.7]))
    assert float(curve.potential_at(1.7)) == pytest.approx(reference, abs=1e-12)
    # Against the samples alone (trapezoid), independent of the spline: agrees to O(h^2).
    trapezoid = np.concatenate([[0.0], np.cumsum(np.diff(curve.arc_length) * 0.5 * (
        curve.kinetics.speed_decay_rate[1:] + curve.kinetics.speed_decay_rate[:-1]))])
    np.testing.assert_allclose(curve.speed_decay_potential, trapezoid, atol=1e-3)
    assert curve.loop_integral == pytest.approx(float(curve.speed_decay_potential[-1]), abs=1e-14)
    assert float(curve.potential_at(0.4 + 2 * curve.length) - curve.potential_at(0.4)) == pytest.approx(
        2 * curve.loop_integral, abs=1e-12)
    plus, minus = lap_speed_factors(curve)
    assert plus == pytest.approx(np.exp(-curve.loop_integral)) and plus * minus == pytest.approx(1.0)


def test_a_single_point_has_no_splines_and_says_so():
    point = trace(ARM, target=[3.0, 0.0])
    assert point.is_point and point.curvature_range is None and point.loop_integral == 0.0
    with pytest.raises(InvalidInputError, match="lap speed factors need a closed curve"):
        lap_speed_factors(point)
    with pytest.raises(InvalidInputError):
        point.decay_rate_spline
    assert "curvature_max" not in point.summary()


def test_an_open_curve_refuses_points_off_its_ends(curve):
    open_curve = trace(ARM, curve.q[0], max_length=1.0)
    assert not open_curve.closed and open_curve.loop_integral is None
    with pytest.raises(InvalidInputError, match="lap speed factors need a closed curve"):
        lap_speed_factors(open_curve)
    with pytest.warns(DeprecationWarning, match="SelfMotionCurve.lap_speed_factors is deprecated"):
        assert open_curve.lap_speed_factors is None  # the deprecated property keeps its old answer
    assert open_curve.summary()["lap_speed_factors"] is None
    with pytest.raises(InvalidInputError):
        open_curve.configuration_at(open_curve.length + 0.1)
    extent = open_curve.curvature_range
    values = open_curve.norm_values("curvature")
    assert extent.minimum <= values.min() and extent.maximum >= values.max()


def test_the_potential_of_a_curve_whose_lap_starts_after_zero_is_continued_by_laps(curve):
    """Arc length 0 outside the traced lap (a curve restarted elsewhere): Phi continues periodically, no NaN."""
    from dataclasses import replace

    shift = 0.3
    shifted = replace(curve, arc_length=curve.arc_length + shift)  # the same samples, sigma from -0.3
    assert np.all(np.isfinite(shifted.speed_decay_potential))
    loop = curve.loop_integral
    # Phi_shifted(0.3) = integral of k over the lap's last 0.3 rad = loop - Phi(L - 0.3).
    expected = loop - float(curve.potential_at(curve.length - shift))
    assert float(shifted.potential_at(shift)) == pytest.approx(expected, rel=1e-9, abs=1e-12)
    np.testing.assert_allclose(shifted.speed_decay_potential - shifted.speed_decay_potential[0],
                               curve.speed_decay_potential, atol=1e-10)


def test_the_arc_length_methods_keep_their_old_names_with_a_warning(curve):
    at = 0.7 + curve.length  # one lap on: wraps back to 0.7
    assert curve.wrap_arc_length(arc_length=at) == pytest.approx(0.7, abs=1e-12)
    with pytest.warns(DeprecationWarning, match="SelfMotionCurve.wrap_arc is deprecated: use .wrap_arc_length"):
        assert curve.wrap_arc(at) == curve.wrap_arc_length(at)
    q = curve.configuration_at(arc_length=0.7)
    with pytest.warns(DeprecationWarning, match=r"configuration_at\(sigma=\) is deprecated: use arc_length="):
        assert np.array_equal(curve.configuration_at(sigma=0.7), q)
    with pytest.warns(DeprecationWarning, match=r"potential_at\(sigma=\)"):
        assert curve.potential_at(sigma=0.7) == curve.potential_at(arc_length=0.7)
    with pytest.warns(DeprecationWarning, match=r"near_singular_point\(sigma=\)"):
        assert curve.near_singular_point(sigma=0.7) == curve.near_singular_point(arc_length=0.7)
    with pytest.warns(DeprecationWarning, match=r"norm_at\(sigma=\)"):
        assert curve.norm_at("curvature", sigma=0.7) == curve.norm_at("curvature", arc_length=0.7)


def test_the_deprecated_lap_speed_factors_property_warns_and_agrees_with_the_function(curve):
    with pytest.warns(DeprecationWarning, match=r"use selfmotion.lap_speed_factors\(curve\)"):
        assert curve.lap_speed_factors == lap_speed_factors(curve)
    assert curve.summary()["lap_speed_factors"] == dict(zip("+-", lap_speed_factors(curve)))

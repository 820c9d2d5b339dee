"""nullspace_mode: the analytic law against the probed controller, the THEORY.md identities, refusals."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import selfmotion as sm
from selfmotion.errors import InvalidInputError, RedundancyError
from selfmotion.nullspace import JointDynamics, nullspace_mode
from selfmotion.nullspace.mode import settle_time

from nullspace_controllers import MassWeightedController

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


@pytest.fixture(scope="module")
def curve(panda):
    return sm.trace(panda, READY)


@pytest.fixture(scope="module")
def planar():
    return sm.load("planar3")


@pytest.fixture(scope="module")
def planar_curve(planar):
    return sm.trace(planar, np.array([0.3, 1.2, 1.0]))


def _pairs(a, b):
    assert [e.kind for e in a.equilibria] == [e.kind for e in b.equilibria]
    return zip(a.equilibria, b.equilibria)


@pytest.mark.parametrize("preset", ["cartesian-impedance", "operational-space"])
def test_analytic_law_agrees_with_the_probed_controller(planar, planar_curve, preset):
    posture = planar_curve.q[10] + np.array([0.5, -0.3, 0.2])  # off the curve: curvature term at work
    gains = dict(nullspace_stiffness=5.0, nullspace_damping=1.5, posture=posture)
    analytic = nullspace_mode(planar, planar_curve, preset, method="analytic", **gains)
    probed = nullspace_mode(planar, planar_curve, preset, method="probe", **gains)
    assert analytic.method == "analytic" and probed.method == "probe"
    np.testing.assert_allclose(probed.force, analytic.force, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(probed.damping, analytic.damping, rtol=1e-7)
    assert len(analytic.equilibria) >= 3
    for a, b in _pairs(analytic, probed):
        assert a.arc_length == pytest.approx(b.arc_length, abs=1e-8)
        if a.kind != "cusp":
            assert a.stiffness == pytest.approx(b.stiffness, rel=1e-5, abs=1e-6)


def test_stiffness_split_is_the_slope_of_the_force(planar, planar_curve):
    """k = u^T K_n u + kappa^T K_n (q - q_n) equals -df/dsigma by central differences of the exact force."""
    posture = planar_curve.q[10] + np.array([0.5, -0.3, 0.2])
    mode = nullspace_mode(planar, planar_curve, "cartesian-impedance", nullspace_stiffness=5.0, posture=posture)
    from selfmotion.nullspace.along import force_function
    from selfmotion.nullspace.law import resolve_law

    resolved = resolve_law(planar, planar_curve.target, planar_curve.q[0], "cartesian-impedance", posture,
                           {"nullspace_stiffness": 5.0}, True)
    force = force_function(planar_curve, resolved, "probe")
    curvature_seen = False
    for e in mode.equilibria:
        if e.kind == "cusp":
            continue
        h = 1e-4
        slope = -(force(e.arc_length + h) - force(e.arc_length - h)) / (2 * h)
        assert e.stiffness == pytest.approx(slope, rel=1e-5)
        assert e.stiffness_spring == pytest.approx(5.0 * e.tangent @ e.tangent)
        curvature_seen |= abs(e.stiffness_curvature) > 0.5
        assert abs(force(e.arc_length)) < 1e-8
    assert curvature_seen


def test_franka_law_damping_ratio_is_one_over_root_mass(panda, curve):
    """K_n = k I, D_n = 2 sqrt(k) I, posture on the curve: zeta = 1 / sqrt(m), k = K_n (no curvature term)."""
    mode = nullspace_mode(panda, curve, "cartesian-impedance", nullspace_stiffness=20.0, joint_dynamics=False)
    start = mode.start_mode
    assert start is not None and start.equilibrium.arc_length == pytest.approx(0.0, abs=1e-9)
    assert start.equilibrium.stiffness == pytest.approx(20.0, rel=1e-12)
    assert start.damping_ratio == pytest.approx(1.0 / np.sqrt(start.mass), rel=1e-9)
    assert start.omega == pytest.approx(np.sqrt(20.0 / start.mass))
    assert start.settle_time == pytest.approx(settle_time(start.omega, start.damping_ratio))


def test_mass_weighted_law_has_omega_root_kp_everywhere(panda, curve):
    """tau_0 = H (kp (q_n - q) - kv qd): omega = sqrt(kp), zeta = kv / (2 sqrt(kp)) at a posture on the curve."""
    ctl = MassWeightedController(panda, READY, kp=25.0, kv=7.0, target=curve.target)
    analytic = nullspace_mode(panda, curve, ctl, joint_dynamics=False)
    probed = nullspace_mode(panda, curve, ctl, method="probe", joint_dynamics=False)
    for result in (analytic, probed):
        start = result.start_mode
        assert start.omega == pytest.approx(5.0, rel=1e-6)
        assert start.damping_ratio == pytest.approx(7.0 / 10.0, rel=1e-6)
    np.testing.assert_allclose(probed.force, analytic.force, rtol=1e-8, atol=1e-8)
    for a, b in _pairs(analytic, probed):
        assert a.arc_length == pytest.approx(b.arc_length, abs=1e-7)
        if a.kind != "cusp":
            assert a.stiffness == pytest.approx(b.stiffness, rel=1e-5)


def test_posture_callable_is_probed(panda, curve):
    """An arm's own posture law as a callable: the same mode as the preset with the same spring."""
    def law(q, qd):
        return 20.0 * (READY - q) - 3.0 * qd

    probed = nullspace_mode(panda, curve, law, joint_dynamics=False)
    preset = nullspace_mode(panda, curve, "cartesian-impedance", nullspace_stiffness=20.0, nullspace_damping=3.0,
                            joint_dynamics=False)
    assert probed.law is None and probed.method == "probe"
    np.testing.assert_allclose(probed.force, preset.force, rtol=1e-9, atol=1e-9)
    assert probed.start_mode.damping_ratio == pytest.approx(preset.start_mode.damping_ratio, rel=1e-7)


def test_curvature_term_makes_k_negative_beyond_the_centre_of_curvature(panda, curve):
    """q_n = q* + beta kappa / |kappa|^2: q* stays an equilibrium, k = K_n (1 - beta)."""
    star = curve.configuration_at(1.0)
    kappa = sm.kinetics(panda, star, joint_limits="ignore").curvature
    for beta, stable in ((0.5, True), (1.5, False)):
        posture = star + beta * kappa / (kappa @ kappa)
        mode = nullspace_mode(panda, curve, "cartesian-impedance", nullspace_stiffness=10.0, posture=posture)
        near = min(mode.equilibria, key=lambda e: abs(e.arc_length - 1.0))
        assert near.arc_length == pytest.approx(1.0, abs=1e-6)
        assert near.stable is stable
        assert near.stiffness == pytest.approx(10.0 * (1.0 - beta), rel=1e-4)
        assert near.stiffness_curvature == pytest.approx(-10.0 * beta, rel=1e-4)


def test_gravity_not_compensated_enters_the_potential(panda, curve):
    on = nullspace_mode(panda, curve, "cartesian-impedance", nullspace_stiffness=20.0)
    off = nullspace_mode(panda, curve, "cartesian-impedance", nullspace_stiffness=20.0, compensate_gravity=False)
    assert on.gravity_potential is None and off.gravity_potential is not None
    np.testing.assert_allclose(off.potential - on.potential, off.gravity_potential, atol=1e-12)
    probed = nullspace_mode(panda, curve, "cartesian-impedance", nullspace_stiffness=20.0, compensate_gravity=False,
                            method="probe")
    np.testing.assert_allclose(probed.force, off.force, rtol=1e-8, atol=1e-8)
    # gravity moves the start's equilibrium off the posture
    assert abs(off.start_mode.equilibrium.arc_length) > 1e-3


def test_joint_damping_and_armature_enter_d_and_m(panda, curve):
    b, a = np.linspace(0.5, 2.0, 7), np.linspace(0.1, 0.3, 7)
    dynamics = JointDynamics(b, a, np.zeros(7), "test")
    bare = nullspace_mode(panda, curve, "cartesian-impedance", nullspace_stiffness=20.0, joint_dynamics=False)
    loaded = nullspace_mode(panda, curve, "cartesian-impedance", nullspace_stiffness=20.0, joint_dynamics=dynamics)
    u = bare.start_mode.equilibrium.tangent
    assert loaded.start_mode.mass - bare.start_mode.mass == pytest.approx(u @ (a * u), rel=1e-9)
    assert loaded.start_mode.arm_damping == pytest.approx(u @ (b * u), rel=1e-9)
    assert loaded.start_mode.damping == pytest.approx(bare.start_mode.damping + u @ (b * u), rel=1e-9)


def test_conservative_spring_does_no_work_over_a_lap(planar):
    """A joint spring is a potential (loop work 0 to the quadrature's error); the mass-weighted law is not."""
    curve = sm.trace(planar, np.array([0.3, 0.5, 0.4]))  # a loop whose angles stay within pi of the posture
    spring = nullspace_mode(planar, curve, "cartesian-impedance", nullspace_stiffness=5.0)
    weighted = nullspace_mode(planar, curve, MassWeightedController(planar, curve.q[0], 25.0, 7.0,
                                                                    target=curve.target))
    assert spring.loop_work is not None and weighted.loop_work is not None
    assert abs(spring.loop_work) < 1e-4 * np.ptp(spring.potential)
    assert abs(weighted.loop_work) > 100 * abs(spring.loop_work)


def test_basins_hold_the_minimum_between_two_maxima(planar, planar_curve):
    posture = planar_curve.q[10] + np.array([0.5, -0.3, 0.2])
    mode = nullspace_mode(planar, planar_curve, "cartesian-impedance", nullspace_stiffness=5.0, posture=posture)
    ridges = [e.arc_length for e in mode.equilibria if not e.stable]
    for m in mode.modes:
        lo, hi = m.basin
        assert lo in ridges and hi in ridges
        star = m.equilibrium.arc_length
        assert mode.mode_at(star) is m
        inside = [e for e in mode.equilibria if e.stable and (lo < e.arc_length < hi if lo < hi else
                                                              (e.arc_length > lo or e.arc_length < hi))]
        assert inside == [m.equilibrium]
        assert m.equilibrium.potential <= min(np.interp([lo, hi], mode.arc_length, mode.potential)) + 1e-9


def test_refusals(panda, curve, planar):
    with pytest.raises(InvalidInputError, match="acceleration-level"):
        nullspace_mode(panda, curve, "torque-min")
    with pytest.raises(InvalidInputError, match="unknown controller"):
        nullspace_mode(panda, curve, "no-such")
    with pytest.raises(InvalidInputError, match="unknown method"):
        nullspace_mode(panda, curve, method="guess")
    with pytest.raises(InvalidInputError, match="no nullspace_law"):
        nullspace_mode(panda, curve, lambda q, qd: -q, method="analytic")
    with pytest.raises(InvalidInputError, match="go with a preset"):
        nullspace_mode(panda, curve, lambda q, qd: -q, nullspace_stiffness=3.0)
    with pytest.raises(InvalidInputError, match="control_rate"):
        nullspace_mode(panda, curve, control_rate=0.0)
    with pytest.raises(InvalidInputError):
        nullspace_mode(panda, curve, nullspace_stiffness=-1.0)
    with pytest.raises(RedundancyError):
        nullspace_mode(sm.load("planar2"), np.array([0.3, 0.5]))


@settings(max_examples=12, deadline=None)
@given(offset=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3), stiffness=st.floats(0.5, 50.0),
       damping=st.floats(0.0, 10.0))
@pytest.mark.slow
def test_analytic_and_probed_modes_agree_for_any_posture(planar, planar_curve, offset, stiffness, damping):
    posture = planar_curve.q[0] + np.asarray(offset)
    gains = dict(nullspace_stiffness=stiffness, nullspace_damping=damping, posture=posture)
    analytic = nullspace_mode(planar, planar_curve, "operational-space", **gains)
    probed = nullspace_mode(planar, planar_curve, "operational-space", method="probe", **gains)
    scale = np.max(np.abs(analytic.force))
    np.testing.assert_allclose(probed.force, analytic.force, atol=1e-8 * max(scale, 1.0))
    np.testing.assert_allclose(probed.damping, analytic.damping, rtol=1e-6, atol=1e-9)
    assert [e.kind for e in probed.equilibria] == [e.kind for e in analytic.equilibria]
    for a, b in zip(analytic.equilibria, probed.equilibria):
        assert a.arc_length == pytest.approx(b.arc_length, abs=1e-7)
        if a.kind != "cusp":
            assert a.stiffness == pytest.approx(b.stiffness, rel=1e-4, abs=1e-4 * stiffness)
    # a stable equilibrium is a minimum of V = (q - q_n)^T K_n (q - q_n) / 2 against the samples around it
    reference = 0.5 * stiffness * np.sum((analytic.q[0] - posture) ** 2)
    for m in analytic.modes:
        e = m.equilibrium
        here = 0.5 * stiffness * np.sum((e.q - posture) ** 2) - reference
        j = int(np.searchsorted(analytic.arc_length, e.arc_length))
        if j < 2 or j + 2 >= analytic.arc_length.size or analytic.along.jumps[j - 2:j + 2].any():
            continue  # next to the curve's end or to a wrap of a posture angle (a cusp): V jumps there
        assert here <= min(analytic.potential[j - 2], analytic.potential[j + 2]) + 1e-9


def test_renamed_fields_keep_their_old_names_and_json_keys(planar, planar_curve):
    posture = planar_curve.q[40]
    mode = nullspace_mode(planar, planar_curve, "cartesian-impedance", nullspace_stiffness=5.0, posture=posture)
    assert mode.start_arc_length == planar_curve.arc_length[0]
    with pytest.warns(DeprecationWarning, match="NullspaceMode.start_arc is deprecated: use .start_arc_length"):
        assert mode.start_arc == mode.start_arc_length
    stable = mode.modes[0]
    star = stable.equilibrium.arc_length
    assert mode.mode_at(arc_length=star) is stable
    with pytest.warns(DeprecationWarning, match=r"mode_at\(sigma=\) is deprecated: use arc_length="):
        assert mode.mode_at(sigma=star) is stable
    margin = stable.margin_plus
    with pytest.warns(DeprecationWarning, match="LimitMargin.arc is deprecated: use .distance"):
        assert margin.arc == margin.distance
    record = mode.to_dict()
    assert record["start_arc"] == record["start_arc_length"] == mode.start_arc_length
    written = record["modes"][0]["margin_plus"]
    assert written["arc"] == written["distance"] == (margin.distance if np.isfinite(margin.distance) else "inf")


def test_tracing_options_reach_the_curve_traced_from_a_configuration(planar, planar_curve):
    options = sm.TraceOptions(max_step=0.02, max_turn=0.02)
    q = planar_curve.q[0]
    mode = nullspace_mode(planar, q, "cartesian-impedance", nullspace_stiffness=5.0, options=options)
    assert np.array_equal(mode.curve.arc_length, sm.trace(planar, q, options=options).arc_length)
    assert mode.curve.samples > sm.trace(planar, q).samples  # finer than the default tracer
    with pytest.raises(InvalidInputError, match="this curve is already traced"):
        nullspace_mode(planar, planar_curve, "cartesian-impedance", options=options)

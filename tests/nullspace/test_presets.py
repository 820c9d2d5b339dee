"""The mode analysis and the gain advice for every preset of the controllers (issue 20), on the Panda.

Each preset's :class:`NullspaceLaw` (the analytic split) is checked against its own torque (the probe), and
its gains come back under its own option names (``selfmotion.nullspace.parameterization``), checked by
building the preset with them and reading the law it reports.
"""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.controllers import PRESETS, TORQUE_CONTROLLERS, controller, sampled_options
from selfmotion.errors import InvalidInputError
from selfmotion.nullspace import nullspace_gains, nullspace_mode
from selfmotion.nullspace.parameterization import PARAMETERIZATIONS, parameterization

READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
SPRUNG = [p for p in PRESETS if parameterization(p).stiffness is not None]


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


@pytest.fixture(scope="module")
def curve(panda):
    return sm.trace(panda, READY)


def test_every_torque_controller_has_its_gain_names():
    assert set(PARAMETERIZATIONS) == set(TORQUE_CONTROLLERS) | set(PRESETS)
    assert parameterization("libfranka").stiffness is None
    assert parameterization("robosuite-osc").stiffness == "nullspace_kp"


@pytest.mark.parametrize("name", sorted(PARAMETERIZATIONS))
def test_gain_names_build_the_law_they_say(panda, name):
    """options(s, D) builds a controller whose NullspaceLaw has stiffness s and damping D (or the tied 2 sqrt(s))."""
    names = parameterization(name)
    if names.stiffness is None:
        law = controller(panda, name).nullspace_law
        assert law.posture_kind == "none"
        with pytest.raises(InvalidInputError, match="no null-space term"):
            names.options(1.0)
        return
    s, d = 7.3, 1.9
    law = controller(panda, name, posture=READY, **names.options(s, d)).nullspace_law
    assert law.posture_kind == names.posture_kind
    np.testing.assert_allclose(law.stiffness, s, rtol=1e-14)
    expected = 2.0 * np.sqrt(s) if names.damping_form == "tied" else d
    np.testing.assert_allclose(law.damping, expected, rtol=1e-14)
    assert names.damping_gain(s, names.options(s, d).get(names.damping or "")) == pytest.approx(expected, rel=1e-14)


@pytest.mark.parametrize("preset", PRESETS)
def test_analytic_and_probed_modes_agree(panda, curve, preset):
    """The law a preset reports (analytic) against its torque (probed) along the whole curve and at the start."""
    analytic = nullspace_mode(panda, curve, preset, method="analytic")
    probed = nullspace_mode(panda, curve, preset, method="probe")
    assert analytic.method == "analytic" and probed.method == "probe"
    scale = max(1.0, float(np.max(np.abs(analytic.force))))
    np.testing.assert_allclose(probed.force, analytic.force, atol=1e-6 * scale)
    np.testing.assert_allclose(probed.damping, analytic.damping, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(probed.mass, analytic.mass, rtol=1e-12)
    if parameterization(preset).stiffness is None:
        assert analytic.free is not None and probed.free is not None
        assert analytic.equilibria == () and probed.equilibria == () and analytic.start_mode is None
        assert np.max(np.abs(probed.force)) < 1e-9
        assert probed.free.decay_time == pytest.approx(analytic.free.decay_time, rel=1e-9)
        return
    assert analytic.free is None and probed.free is None
    assert [e.kind for e in probed.equilibria] == [e.kind for e in analytic.equilibria]
    a, p = analytic.start_mode, probed.start_mode
    assert a.equilibrium.arc_length == pytest.approx(0.0, abs=1e-9)
    assert p.equilibrium.arc_length == pytest.approx(a.equilibrium.arc_length, abs=1e-7)
    for field in ("mass", "damping", "omega", "damping_ratio", "settle_time"):
        assert getattr(p, field) == pytest.approx(getattr(a, field), rel=1e-6), field
    assert p.equilibrium.stiffness == pytest.approx(a.equilibrium.stiffness, rel=1e-6)


def test_each_presets_law_is_its_sources(panda, curve):
    """Franka: k = k_ns (posture on the curve), d = 2 sqrt(k_ns) + joints'; robosuite and IsaacLab mass-weighted:
    k = kp m_H, d = kv m_H + joints' (m_H = u^T H u). Defaults of each source."""
    for preset, (k_ns, mass_weighted) in {"franka-ros": (0.5, False), "franka-ros2": (20.0, False),
                                          "robosuite-osc": (10.0, True), "isaaclab-osc": (10.0, True)}.items():
        start = nullspace_mode(panda, curve, preset).start_mode
        u = start.equilibrium.tangent
        m_h = float(u @ panda.inertia(start.equilibrium.q) @ u)
        weight = m_h if mass_weighted else 1.0
        assert start.equilibrium.stiffness == pytest.approx(k_ns * weight, rel=1e-6), preset
        assert start.controller_damping == pytest.approx(2.0 * np.sqrt(k_ns) * weight, rel=1e-9), preset


def test_control_rate_defaults_to_the_presets(panda, curve):
    rates = {p: nullspace_mode(panda, curve, p).start_sampled.control_rate for p in PRESETS}
    assert rates == {"franka-ros": 1000.0, "franka-ros2": 1000.0, "libfranka": 1000.0, "robosuite-osc": 500.0,
                     "isaaclab-osc": 120.0}
    assert nullspace_mode(panda, curve, "robosuite-osc", control_rate=50.0).start_sampled.control_rate == 50.0


@pytest.mark.parametrize("preset", SPRUNG)
def test_gains_for_a_settle_time_in_the_presets_own_names(panda, curve, preset):
    names = parameterization(preset)
    advice = nullspace_gains(panda, curve, preset, settle_time=1.0)
    assert set(advice.gains) == {names.stiffness} | ({names.damping} if names.damping else set())
    assert advice.settle_time == pytest.approx(1.0, rel=1e-6) and not advice.unmet and not advice.flags
    again = nullspace_mode(panda, curve, preset, **advice.gains).start_mode  # the gains, built afresh
    assert again.settle_time == pytest.approx(1.0, rel=1e-6)
    if names.damping_form == "tied":
        s = advice.gains[names.stiffness]
        assert advice.tied == {names.tied_name: pytest.approx(2.0 * np.sqrt(s), rel=1e-14)}
    else:
        assert advice.damping_ratio == pytest.approx(0.7, rel=1e-6) and advice.tied == {}


def test_isaaclab_damping_ratio_request_sets_its_ratio_option(panda, curve):
    """Mass-weighted with the posture on the curve: zeta = zeta_ns (plus the joints' small damping)."""
    advice = nullspace_gains(panda, curve, "isaaclab-osc", damping_ratio=0.5, nullspace_stiffness=10.0,
                             joint_dynamics=False)
    assert advice.gains == {"nullspace_stiffness": 10.0, "nullspace_damping_ratio": pytest.approx(0.5, rel=1e-6)}
    assert advice.damping_ratio == pytest.approx(0.5, rel=1e-6)


def test_tied_damping_ratio_is_reported_unmet(panda, curve):
    advice = nullspace_gains(panda, curve, "robosuite-osc", damping_ratio=0.5)
    assert advice.gains == {"nullspace_kp": 10.0}  # the preset's own kp, kept
    assert any("ties its damping" in text for text in advice.unmet)
    assert advice.damping_ratio == pytest.approx(1.0, abs=0.01)  # robosuite's mass-weighted law: zeta = 1


def test_libfranka_elbow_is_free_not_an_error(panda, curve):
    mode = nullspace_mode(panda, curve, "libfranka")
    assert mode.free is not None and "free" in mode.free.reason and mode.equilibria == ()
    assert mode.free.decay_time == pytest.approx(mode.free.mass / mode.free.arm_damping, rel=1e-12)
    advice = nullspace_gains(panda, curve, "libfranka", settle_time=1.0, disturbance=np.ones(7))
    assert advice.gains == {} and len(advice.unmet) == 2 and all("free" in t for t in advice.unmet)
    assert advice.flags and "free" in advice.flags[0]
    with pytest.raises(InvalidInputError, match="free"):
        mode.disturbed(np.ones(7))
    assert mode.to_dict()["free"]["reason"] == mode.free.reason


def test_posture_term_switched_off_gives_free_advice(panda, curve):
    advice = nullspace_gains(panda, curve, "isaaclab-osc", settle_time=1.0, nullspace_control="none")
    assert advice.gains == {} and advice.mode.free is not None and "free" in advice.unmet[0]


def test_zero_posture_stiffness_is_free(panda, curve):
    mode = nullspace_mode(panda, curve, "franka-ros", nullspace_stiffness=0.0)
    assert mode.free is not None and "zero" in mode.free.reason


@pytest.mark.parametrize("preset", ["franka-ros", "franka-ros2"])
def test_per_cycle_options_are_refused(panda, curve, preset):
    options = sampled_options(preset)
    assert options
    with pytest.raises(InvalidInputError, match="per cycle"):
        nullspace_mode(panda, curve, preset, **options)
    with pytest.raises(InvalidInputError, match="per cycle"):
        nullspace_mode(panda, curve, controller(panda, preset, **options))

"""The styles shared by the Matplotlib and Plotly back ends (selfmotion.styles)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, strategies as st

from selfmotion.styles import (
    DIRECTION_COLORS, FALLBACK_COLORS, SCHEME_STYLES, VIEW_321, WRAP_JUMP_DEG, scheme_style, segment_toward_plus,
    wrap_degrees, wrap_jumps,
)


@given(st.lists(st.floats(-50.0, 50.0, allow_nan=False), min_size=1, max_size=8))
def test_wrap_degrees_lands_in_the_half_open_interval_and_keeps_the_angle(angles):
    q = np.array(angles)
    wrapped = wrap_degrees(q)
    assert np.all(wrapped > -180.0) and np.all(wrapped <= 180.0)
    # The same angle: cos and sin agree with the unwrapped radians.
    np.testing.assert_allclose(np.cos(np.radians(wrapped)), np.cos(q), atol=1e-9)
    np.testing.assert_allclose(np.sin(np.radians(wrapped)), np.sin(q), atol=1e-9)


def test_wrap_degrees_puts_minus_180_on_plus_180_and_keeps_small_angles():
    np.testing.assert_allclose(wrap_degrees(np.radians([-180.0, 180.0, -540.0, 0.0, 90.0, -90.0])),
                               [180.0, 180.0, 180.0, 0.0, 90.0, -90.0], atol=1e-9)
    assert wrap_degrees(np.radians(-180.0) + 1e-12) == pytest.approx(180.0)  # round-off cannot flip a face
    assert wrap_degrees(np.radians(-179.9)) == pytest.approx(-179.9)


def test_wrap_jumps_flag_exactly_the_segments_that_cross_the_cube():
    q = np.radians(np.column_stack([np.linspace(150.0, 210.0, 7), np.zeros(7)]))  # crosses 180 deg once
    jumps = wrap_jumps(wrap_degrees(q))
    assert jumps.tolist() == [False, False, False, True, False, False]  # 180 -> -170 deg
    straight = wrap_degrees(np.radians(np.column_stack([np.linspace(-170.0, 170.0, 35)])))
    assert not wrap_jumps(straight).any()  # 10 deg steps are never a jump
    assert WRAP_JUMP_DEG == 180.0


def test_segment_direction_is_the_sign_of_the_mean_k_of_its_ends():
    k = np.array([-1.0, 0.5, 2.0, -3.0, -0.1])
    # means: -0.25, 1.25, -0.5, -1.55
    assert segment_toward_plus(k).tolist() == [True, False, True, True]
    assert set(DIRECTION_COLORS) == {True, False} and DIRECTION_COLORS[True] != DIRECTION_COLORS[False]


def test_scheme_styles_and_their_translations():
    assert set(SCHEME_STYLES) == {"pseudoinverse", "torque-min", "stabilized"}
    assert scheme_style("torque-min") is SCHEME_STYLES["torque-min"]
    assert SCHEME_STYLES["pseudoinverse"].matplotlib_linestyle == "--"
    assert SCHEME_STYLES["stabilized"].matplotlib_linestyle == "-."
    assert SCHEME_STYLES["torque-min"].plotly_width > SCHEME_STYLES["torque-min"].width
    unknown = [scheme_style("mine", i) for i in range(len(FALLBACK_COLORS) + 1)]
    assert unknown[0].label == "mine" and unknown[0].dash == "solid"
    assert [s.color for s in unknown] == [*FALLBACK_COLORS, FALLBACK_COLORS[0]]
    assert len({s.color for s in SCHEME_STYLES.values()}) == len(SCHEME_STYLES)


def test_the_matplotlib_back_end_uses_the_shared_styles():
    pytest.importorskip("matplotlib")
    from selfmotion.plotting import joint_curves, joint_view, simulation

    for name, style in SCHEME_STYLES.items():
        assert simulation.SCHEME_STYLES[name] == dict(color=style.color, linestyle=style.matplotlib_linestyle,
                                                      linewidth=style.width, label=style.label)
    assert joint_curves.DIRECTION_COLORS is DIRECTION_COLORS and joint_curves.VIEW_321 == VIEW_321
    assert joint_view.wrap_degrees is wrap_degrees


def test_importing_the_styles_imports_no_plotting_library():
    code = ("import sys, selfmotion.styles; "
            "assert not {'matplotlib', 'plotly'} & set(sys.modules), sorted(sys.modules)")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr

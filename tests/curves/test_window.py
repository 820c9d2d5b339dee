"""curve_window: the samples of a traced curve within an arc-length window, across sigma_0 on a closed curve."""

import numpy as np
import pytest

from selfmotion import trace
from selfmotion.curves.window import curve_window
from selfmotion.errors import InvalidInputError
from selfmotion.robots.planar import paper_arm

START = np.array([-1.047, 2.094, -1.047])


@pytest.fixture(scope="module")
def curve():
    found = trace(paper_arm(), START)
    found = found[0] if isinstance(found, list) else found
    assert found.closed
    return found


def test_a_window_across_sigma_0_takes_the_last_samples_one_lap_back(curve):
    indices, arcs = curve_window(curve, (-0.3, 0.3))
    assert np.all(np.diff(arcs) > 0) and arcs[0] <= -0.3 and arcs[-1] >= 0.3
    assert arcs[1] > -0.3 and arcs[-2] < 0.3  # exactly one sample beyond each end
    np.testing.assert_allclose(arcs % curve.length, curve.arc_length[indices] % curve.length, atol=1e-12)
    assert curve.samples - 1 not in indices  # the closing sample repeats sample 0: never twice


def test_a_window_inside_the_lap_keeps_its_arc_lengths(curve):
    indices, arcs = curve_window(curve, (2.0, 3.0))
    np.testing.assert_allclose(arcs, curve.arc_length[indices], rtol=0, atol=1e-12)
    assert np.all(np.diff(indices) == 1)


def test_a_window_over_a_whole_lap_is_the_curve(curve):
    assert curve_window(curve, (-1.0, curve.length)) is None


@pytest.mark.parametrize("window", [(1.0, 1.0), (np.inf, 2.0), (0.0, 1e-9)])
def test_a_bad_window_is_a_clear_error(curve, window):
    with pytest.raises(InvalidInputError, match="arc_window"):
        curve_window(curve, window)

"""selfmotion.curves.travel: one Direction type and one parser for "+" / "-"."""

from __future__ import annotations

import numpy as np
import pytest

from selfmotion.errors import InvalidInputError
from selfmotion.robots.planar import paper_arm
from selfmotion.simulation.run import initial_self_motion
from selfmotion.curves.travel import DIRECTIONS, direction_sign


def test_plus_is_along_u_and_minus_against():
    assert DIRECTIONS == ("+", "-")
    assert direction_sign("+") == 1.0 and direction_sign("-") == -1.0
    arm, q = paper_arm(), np.array([0.3, -1.2, 1.5])
    np.testing.assert_allclose(initial_self_motion(arm, q, 0.5, "-"), -initial_self_motion(arm, q, 0.5, "+"))


@pytest.mark.parametrize("bad", ["up", "", "+-", None, 1])
def test_every_parser_says_the_same_for_anything_else(bad):
    from selfmotion.speedlaws.torque_minimization import lap_speed_factors  # noqa: F401 - imports the parser's other user

    with pytest.raises(InvalidInputError, match=r"must be '\+' \(along the oriented null vector u\) or '-'"):
        direction_sign(bad)
    if isinstance(bad, str):  # initial_self_motion takes a joint-space vector otherwise
        with pytest.raises(InvalidInputError, match=r"must be '\+' \(along the oriented null vector u\) or '-'"):
            initial_self_motion(paper_arm(), [0.3, -1.2, 1.5], 0.5, bad)

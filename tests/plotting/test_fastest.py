"""The figure of a time-optimal self-motion: what it draws."""

from __future__ import annotations

import numpy as np

import selfmotion as sm
from selfmotion.plotting.fastest import plot_fastest


def test_speed_panel_has_the_profile_and_the_maximum_velocity_curve_and_torque_panel_the_limits():
    import matplotlib.pyplot as plt

    arm = sm.load("planar3")
    curve = sm.trace(arm, target=[2.0, 0.0])
    motion = sm.fastest_self_motion(arm, curve, distance=2.0, torque_limit=[30.0, 20.0, 10.0], grid_points=100)
    figure = plot_fastest(motion)
    top, bottom = figure.axes
    lines = {line.get_label(): line for line in top.get_lines()}
    assert np.allclose(lines["maximum-velocity curve"].get_ydata(),
                       np.minimum(motion.max_speed_curve, top.get_ylim()[1]))
    profile = next(line for label, line in lines.items() if label.startswith("time-optimal"))
    assert np.array_equal(profile.get_xdata(), motion.travelled) and np.array_equal(profile.get_ydata(), motion.speed)
    levels = sorted({float(line.get_ydata()[0]) for line in bottom.get_lines() if line.get_linestyle() == "--"})
    assert levels == [-30.0, -20.0, -10.0, 10.0, 20.0, 30.0]
    torques = [line for line in bottom.get_lines() if line.get_label().startswith("joint")]
    assert len(torques) == 3 and np.array_equal(torques[0].get_xdata(), motion.t)
    plt.close(figure)

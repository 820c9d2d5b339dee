"""selfmotion.robots.urdf_joints: n joint coordinates <-> Pinocchio's configuration, against Pinocchio itself."""

from __future__ import annotations

import numpy as np
import pytest

pin = pytest.importorskip("pinocchio")

from selfmotion.robots.catalog import load  # noqa: E402
from selfmotion.robots.urdf_joints import JointMap  # noqa: E402


def test_continuous_joints_are_cos_sin_pairs_and_round_trip():
    arm = load("pr2")  # two continuous joints on the arm
    joints = JointMap.of(arm.model)
    assert joints.continuous.sum() == 2 and not joints.identity and joints.nq == arm.model.nq
    rng = np.random.default_rng(3)
    Q = rng.uniform(-3.0, 3.0, (5, arm.n))
    configurations = joints.configurations(Q)
    assert configurations.shape == (5, arm.model.nq)
    for q, configuration in zip(Q, configurations):
        # Pinocchio integrates the neutral configuration by v = q into the same point (continuous: angle q_i).
        np.testing.assert_allclose(configuration, pin.integrate(arm.model, pin.neutral(arm.model), q), atol=1e-12)
        np.testing.assert_allclose(joints.angles(configuration), q, atol=1e-12)
    np.testing.assert_array_equal(arm.from_pinocchio(arm.to_pinocchio(Q[0])), joints.angles(configurations[0]))


def test_an_arm_without_continuous_joints_maps_as_it_is():
    arm = load("panda")
    joints = JointMap.of(arm.model)
    q = np.linspace(-0.5, 0.5, arm.n)
    assert joints.identity and joints.revolute.all() and not joints.revolute.flags.writeable
    np.testing.assert_array_equal(joints.configurations(q), q)
    assert joints.angles(q) is not q

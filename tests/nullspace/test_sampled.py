"""Sampled-control limits: the probed feedback matrix against the impedance laws' G, and the thresholds."""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion as sm
from selfmotion.nullspace.sampled import feedback_matrix, largest_rate, sampled_limits

Q = np.array([0.3, -0.5, 0.2, -2.0, 0.1, 1.6, 0.5])


@pytest.fixture(scope="module")
def panda():
    return sm.load("panda")


def test_probed_feedback_is_jt_d_j_plus_p_dn_for_cartesian_impedance(panda):
    ctl = sm.controller(panda, "cartesian-impedance", nullspace_stiffness=9.0, nullspace_damping=1.7,
                        target=panda.task(Q), posture=Q)
    J = panda.jacobian(Q)
    D = np.diag(2.0 * np.sqrt(np.repeat([200.0, 10.0], 3)))
    P = np.eye(7) - J.T @ np.linalg.pinv(J).T
    np.testing.assert_allclose(feedback_matrix(ctl, Q), J.T @ D @ J + 1.7 * P, atol=1e-8)


def test_probed_feedback_of_operational_space_is_dynamically_consistent(panda):
    ctl = sm.controller(panda, "operational-space", nullspace_stiffness=9.0, nullspace_damping=1.7,
                        target=panda.task(Q), posture=Q)
    J, H = panda.jacobian(Q), panda.inertia(Q)
    Lam = np.linalg.inv(J @ np.linalg.solve(H, J.T))
    Jbar = np.linalg.solve(H, J.T) @ Lam
    G = J.T @ Lam @ (20.0 * J) + 1.7 * (np.eye(7) - J.T @ Jbar.T)
    np.testing.assert_allclose(feedback_matrix(ctl, Q), G, rtol=1e-6, atol=1e-6)
    # Lambda D is inertia-weighted: H^-1 G has the task eigenvalues D = 20 and the null one D_n / m
    assert largest_rate(H, G) == pytest.approx(20.0, rel=1e-6)


def test_thresholds():
    # d > (T/2) k and D T / m < 2
    fine = sampled_limits(1000.0, stiffness=100.0, damping=1.0, controller_damping=1.0, mass=0.1, eigenvalue=1999.0)
    assert fine.nullspace_stable and fine.controller_stable and fine.stable
    assert fine.delay_damping == pytest.approx(0.05)
    assert fine.nullspace_min_rate == pytest.approx(50.0) and fine.controller_min_rate == pytest.approx(999.5)
    lagging = sampled_limits(1000.0, stiffness=100.0, damping=0.04, controller_damping=0.04, mass=0.1, eigenvalue=10.0)
    assert not lagging.nullspace_stable and lagging.nullspace_min_rate == pytest.approx(1250.0)
    discrete = sampled_limits(1000.0, stiffness=1.0, damping=250.0, controller_damping=250.0, mass=0.1, eigenvalue=10.0)
    assert discrete.discrete_number == pytest.approx(2.5) and not discrete.nullspace_stable
    assert sampled_limits(1000.0, 1.0, 1.0, 1.0, 1.0, 2001.0).controller_stable is False
    undamped = sampled_limits(1000.0, 1.0, 0.0, 0.0, 1.0, 0.0)
    assert not undamped.nullspace_stable and undamped.nullspace_min_rate == float("inf")

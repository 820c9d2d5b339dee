"""Redundancy resolution schemes: task consistency, optimality, closed forms, errors.

References are independent of the code under test: null bases from
``scipy.linalg.null_space``, ``J+ = J^T (J J^T)^-1``, rank-aware ``pinv`` with
an explicit cutoff, and optimality (KKT) conditions.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from selfmotion.kinematics import schemes
from selfmotion.errors import InvalidInputError, SingularConfigurationError
from selfmotion.kinematics.linalg import oriented_null_vector, singularity_measure, torque_minimizing_inverse
from selfmotion.robots.base import inverse_dynamics
from selfmotion.robots.planar import PlanarArm, paper_arm, uniform_planar_arm

ARMS = {
    "paper": paper_arm(),  # r = 1, no gravity
    "paper-gravity": paper_arm().with_gravity(9.81),
    "uneven3-gravity": PlanarArm([1.0, 0.7, 0.4], [6.0, 3.0, 1.5], com=[0.4, 0.3, 0.25], gravity=9.81),
    "planar4": uniform_planar_arm(4),  # r = 2
    "planar4-gravity": uniform_planar_arm(4, gravity=9.81),
    "planar5-gravity": uniform_planar_arm(5, gravity=9.81),  # r = 3
}

SETTINGS = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])


@st.composite
def states(draw: st.DrawFn) -> tuple:
    """An arm, a configuration away from singularities, a joint velocity and a task acceleration."""
    name = draw(st.sampled_from(sorted(ARMS)))
    arm = ARMS[name]
    angle = st.floats(-np.pi, np.pi, allow_nan=False)
    q = np.array(draw(st.lists(angle, min_size=arm.n, max_size=arm.n)))
    J = arm.jacobian(q)
    # The Hadamard measure alone misses a Jacobian row that is itself ~0 (tip on the
    # x axis, fully stretched): also require a well-conditioned J.
    singular_values = np.linalg.svd(J, compute_uv=False)
    assume(singularity_measure(J) > 1e-3 and singular_values[-1] > 1e-3 * singular_values[0])
    rate = st.floats(-2.0, 2.0, allow_nan=False)
    qd = np.array(draw(st.lists(rate, min_size=arm.n, max_size=arm.n)))
    xdd = np.array(draw(st.lists(st.floats(-3.0, 3.0, allow_nan=False), min_size=arm.m, max_size=arm.m)))
    seed = draw(st.integers(0, 2**32 - 1))
    return name, arm, q, qd, xdd, np.random.default_rng(seed)


def reference(arm, q):
    """``J``, ``J+ = J^T (J J^T)^-1``, an orthonormal null basis (SciPy) and ``H``."""
    J = arm.jacobian(q)
    return J, J.T @ np.linalg.inv(J @ J.T), scipy.linalg.null_space(J), arm.inertia(q)


def task_residual(arm, q, qd, qdd, xdd):
    return arm.jacobian(q) @ qdd + arm.bias_acceleration(q, qd) - xdd


# -- acceleration level ---------------------------------------------------------------
@SETTINGS
@given(states())
def test_every_scheme_performs_the_task_acceleration(state):
    _, arm, q, qd, xdd, rng = state
    for name in schemes.SCHEMES:
        solution = schemes.acceleration_scheme(name, damping=2.0)(arm, q, qd, xdd)
        assert solution.scheme == name
        assert solution.rank == arm.m
        np.testing.assert_allclose(task_residual(arm, q, qd, solution.acceleration, xdd), 0.0, atol=1e-10)
        np.testing.assert_allclose(solution.torque, inverse_dynamics(arm, q, qd, solution.acceleration), atol=1e-9)
        np.testing.assert_allclose(solution.acceleration,
                                   solution.minimum_norm_acceleration + solution.homogeneous_acceleration, atol=1e-12)
    psi = rng.normal(size=arm.n) * 5.0
    qdd = schemes.pseudoinverse_acceleration(arm, q, qd, xdd, psi)
    np.testing.assert_allclose(task_residual(arm, q, qd, qdd, xdd), 0.0, atol=1e-10)


@SETTINGS
@given(states())
def test_minimum_norm_acceleration_and_its_torque_eq9(state):
    _, arm, q, qd, xdd, rng = state
    J, J_plus, N, H = reference(arm, q)
    expected = J_plus @ (xdd - arm.bias_acceleration(q, qd))
    solution = schemes.minimum_norm_acceleration(arm, q, qd, xdd)
    np.testing.assert_allclose(solution.acceleration, expected, rtol=1e-9, atol=1e-10)
    np.testing.assert_allclose(schemes.pseudoinverse_acceleration(arm, q, qd, xdd), expected, rtol=1e-9, atol=1e-10)
    tau_bar = H @ expected + arm.coriolis(q, qd) + arm.gravity(q)  # (9)
    np.testing.assert_allclose(solution.torque, tau_bar, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(solution.minimum_norm_torque, tau_bar, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(solution.homogeneous_acceleration, 0.0, atol=0.0)
    # (6) with psi: adds exactly the projection of psi; the minimum-norm one is the shortest.
    psi = rng.normal(size=arm.n)
    qdd = schemes.pseudoinverse_acceleration(arm, q, qd, xdd, psi)
    np.testing.assert_allclose(qdd, expected + N @ (N.T @ psi), rtol=1e-9, atol=1e-10)
    assert np.linalg.norm(expected) <= np.linalg.norm(qdd) + 1e-12


@SETTINGS
@given(states())
def test_torque_minimization_is_minimal_and_equals_eq11(state):
    _, arm, q, qd, xdd, rng = state
    J, J_plus, N, H = reference(arm, q)
    solution = schemes.torque_minimizing_acceleration(arm, q, qd, xdd)
    tau_bar = H @ J_plus @ (xdd - arm.bias_acceleration(q, qd)) + arm.coriolis(q, qd) + arm.gravity(q)
    closed_form = N @ np.linalg.solve(N.T @ H @ H @ N, N.T @ H)  # [H N N^T]+ from SciPy's basis
    tau_min = tau_bar - H @ closed_form @ tau_bar  # (11)
    scale = 1.0 + np.linalg.norm(tau_bar)
    np.testing.assert_allclose(solution.torque, tau_min, atol=1e-10 * scale)
    # First-order optimality of min |tau_bar + H N a|: the torque is orthogonal to H N.
    np.testing.assert_allclose(N.T @ H @ solution.torque, 0.0, atol=1e-10 * scale)
    # No other solution of (5) needs less torque.
    norm = np.linalg.norm(solution.torque)
    for size in (1e-3, 1e-1, 1.0, 10.0):
        psi = rng.normal(size=arm.n) * size
        other = solution.acceleration + N @ (N.T @ psi)
        assert norm <= np.linalg.norm(inverse_dynamics(arm, q, qd, other)) + 1e-12 * scale


@SETTINGS
@given(states())
def test_closed_form_equals_rank_aware_pseudoinverse(state):
    _, arm, q, _, _, _ = state
    _, _, N, H = reference(arm, q)
    r = N.shape[1]
    product = H @ N @ N.T  # rank r exactly; its other singular values are round-off
    closed_form = torque_minimizing_inverse(H, N)
    U, s, Vt = np.linalg.svd(product)
    assert s[r - 1] > 1e-3 * s[0] and s[r] < 1e-12 * s[0]  # the rank gap the cutoffs rely on
    truncated = (Vt[:r].T / s[:r]) @ U[:, :r].T
    cutoff = np.sqrt(s[r - 1] * max(s[r], 1e-300)) / s[0]  # geometric middle of the gap
    scale = np.linalg.norm(closed_form)
    np.testing.assert_allclose(closed_form, truncated, atol=1e-10 * scale)
    np.testing.assert_allclose(closed_form, np.linalg.pinv(product, rcond=cutoff), atol=1e-10 * scale)
    # And it is the one the scheme uses: its homogeneous acceleration is -[H N N^T]+ tau_bar.


@SETTINGS
@given(states())
def test_r1_reduces_to_eq22(state):
    _, arm, q, qd, xdd, _ = state
    assume(arm.n - arm.m == 1)
    H = arm.inertia(q)
    v = oriented_null_vector(arm.jacobian(q))
    eq22 = np.outer(v, v) @ H / (v @ H @ H @ v)
    np.testing.assert_allclose(torque_minimizing_inverse(H, v[:, None]), eq22, atol=1e-12 * np.linalg.norm(eq22))
    solution = schemes.torque_minimizing_acceleration(arm, q, qd, xdd)
    expected = -eq22 @ solution.minimum_norm_torque
    np.testing.assert_allclose(solution.homogeneous_acceleration, expected,
                               atol=1e-10 * (1 + np.linalg.norm(expected)))


@SETTINGS
@given(states())
def test_inertia_weighted_minimizes_acceleration_energy(state):
    _, arm, q, qd, xdd, rng = state
    J, J_plus, N, H = reference(arm, q)
    solution = schemes.inertia_weighted_acceleration(arm, q, qd, xdd)
    qdd = solution.acceleration
    np.testing.assert_allclose(N.T @ H @ qdd, 0.0, atol=1e-10 * (1 + np.linalg.norm(H @ qdd)))  # KKT
    energy = qdd @ H @ qdd
    for size in (1e-3, 1e-1, 1.0):
        other = qdd + N @ rng.normal(size=N.shape[1]) * size
        assert energy <= other @ H @ other + 1e-12 * (1 + energy)
    inverse = schemes.inertia_weighted_pseudoinverse(H, J)
    # J J_H = I to round-off, which grows with cond(J H^-1 J^T) (~1e6 where J's conditioning nears the
    # 1e3 that states() allows, q3 near pi): 10 eps cond, not a fixed 1e-12.
    conditioning = np.linalg.cond(J @ np.linalg.solve(H, J.T))
    np.testing.assert_allclose(J @ inverse, np.eye(arm.m), atol=max(1e-13, 10 * np.finfo(float).eps * conditioning))
    np.testing.assert_allclose(schemes.inertia_weighted_pseudoinverse(np.eye(arm.n), J), J_plus, atol=1e-10)


@SETTINGS
@given(states())
def test_stabilized_never_accelerates_the_self_motion(state):
    _, arm, q, qd, xdd, _ = state
    projector = np.eye(arm.n) - np.linalg.pinv(arm.jacobian(q)) @ arm.jacobian(q)
    stabilized = schemes.stabilized_torque_minimizing_acceleration(arm, q, qd, xdd)
    torque_min = schemes.torque_minimizing_acceleration(arm, q, qd, xdd)
    pseudo = schemes.minimum_norm_acceleration(arm, q, qd, xdd)
    power = (projector @ qd) @ torque_min.homogeneous_acceleration  # (19)/(20)
    tie = abs(power) <= 1e-12 * (1 + np.linalg.norm(qd) * np.linalg.norm(torque_min.homogeneous_acceleration))
    candidates = (torque_min, pseudo) if tie else ((torque_min,) if power <= 0.0 else (pseudo,))
    assert any(np.allclose(stabilized.acceleration, c.acceleration, rtol=1e-12, atol=1e-12) for c in candidates)
    assert (projector @ qd) @ stabilized.homogeneous_acceleration <= 1e-12 * (1 + abs(power))


@SETTINGS
@given(states(), st.floats(0.0, 10.0))
def test_null_space_damping_adds_minus_k_p_qd(state, gain):
    _, arm, q, qd, xdd, _ = state
    _, _, N, _ = reference(arm, q)
    damped = schemes.null_space_damping_acceleration(arm, q, qd, xdd, damping=gain)
    torque_min = schemes.torque_minimizing_acceleration(arm, q, qd, xdd)
    expected = torque_min.acceleration - gain * N @ (N.T @ qd)
    np.testing.assert_allclose(damped.acceleration, expected, atol=1e-10 * (1 + np.linalg.norm(expected)))


def test_paper_example_signs():
    """At pure self-motion the torque-min homogeneous acceleration is -k s^2 u (THEORY.md (21)-(24))."""
    arm = paper_arm()
    q = np.array([-np.pi / 3, 2 * np.pi / 3, -np.pi / 3])  # tip at (2, 0), k < 0 here
    J, J_plus, _, H = reference(arm, q)
    u = oriented_null_vector(J)
    kappa = -J_plus @ arm.bias_acceleration(q, u)
    t = H @ kappa + arm.coriolis(q, u)
    k = u @ H @ t / np.linalg.norm(H @ u) ** 2
    assert k < -0.1
    for s in (0.5, -2.0):
        solution = schemes.torque_minimizing_acceleration(arm, q, s * u, np.zeros(2))
        np.testing.assert_allclose(solution.minimum_norm_torque, s**2 * t, atol=1e-12)  # (15)-(17)
        np.testing.assert_allclose(solution.homogeneous_acceleration, -k * s**2 * u, atol=1e-12)


# -- velocity level ------------------------------------------------------------------
@SETTINGS
@given(states())
def test_pseudoinverse_velocity_eq2(state):
    _, arm, q, qd, xdd, rng = state
    J, J_plus, N, _ = reference(arm, q)
    xd = xdd  # any task velocity
    phi = rng.normal(size=arm.n)
    minimum = schemes.pseudoinverse_velocity(arm, q, xd)
    general = schemes.pseudoinverse_velocity(arm, q, xd, phi)
    np.testing.assert_allclose(J @ minimum, xd, atol=1e-10)
    np.testing.assert_allclose(J @ general, xd, atol=1e-10)
    np.testing.assert_allclose(minimum, J_plus @ xd, atol=1e-10)
    np.testing.assert_allclose(general - minimum, N @ (N.T @ phi), atol=1e-10)


@SETTINGS
@given(states())
def test_task_priority_velocity_eq3_eq4(state):
    _, arm, q, _, xdd, rng = state
    J, J_plus, N, _ = reference(arm, q)
    r = N.shape[1]
    xd = xdd
    k = int(rng.integers(1, r + 1))  # compatible: at most r secondary rows
    J2 = rng.normal(size=(k, arm.n))
    xd2 = rng.normal(size=k)
    result = schemes.task_priority_velocity(arm, q, xd, J2, xd2)
    np.testing.assert_allclose(J @ result.velocity, xd, atol=1e-10)
    assume(np.linalg.svd(J2 @ N, compute_uv=False)[-1] > 1e-3)  # well away from algorithmic singularities
    assert result.secondary_rank == k
    np.testing.assert_allclose(J2 @ result.velocity, xd2, atol=1e-8)
    np.testing.assert_allclose(result.secondary_error, 0.0, atol=1e-8)
    # Second implementation: the formula with a rank-aware pinv of J2 (I - J+ J).
    P = N @ N.T
    direct = J_plus @ xd + np.linalg.pinv(J2 @ P, rcond=1e-8) @ (xd2 - J2 @ J_plus @ xd)
    np.testing.assert_allclose(result.velocity, direct, atol=1e-8 * (1 + np.linalg.norm(direct)))


def test_task_priority_incompatible_secondary():
    """A secondary task that only sees task directions gets no null-space motion (rank 0)."""
    arm = paper_arm()
    q = np.array([0.3, 1.1, -0.7])
    J = arm.jacobian(q)
    xd = np.array([0.2, -0.1])
    J2 = np.vstack([J[0] + 2 * J[1]])  # J2 N = 0 exactly (up to round-off)
    result = schemes.task_priority_velocity(arm, q, xd, J2, [5.0])
    assert result.secondary_rank == 0
    np.testing.assert_allclose(result.velocity, np.linalg.pinv(J) @ xd, atol=1e-12)
    # Over-determined secondary (2 rows, r = 1): least squares, rank 1.
    result = schemes.task_priority_velocity(arm, q, xd, np.eye(3)[:2], [1.0, -1.0])
    assert result.secondary_rank == 1
    np.testing.assert_allclose(J @ result.velocity, xd, atol=1e-12)
    assert np.linalg.norm(result.secondary_error) > 1e-3


# -- singularities and bad input ---------------------------------------------------------
SINGULAR = np.array([0.0, 0.0, 0.0])  # fully stretched: rank 1


@pytest.mark.parametrize("call", [
    lambda arm, q: schemes.pseudoinverse_velocity(arm, q, [0.1, 0.0]),
    lambda arm, q: schemes.task_priority_velocity(arm, q, [0.1, 0.0], [[1.0, 0.0, 0.0]], [0.0]),
    lambda arm, q: schemes.pseudoinverse_acceleration(arm, q, [0.0, 0.1, 0.0], [0.0, 0.0]),
    lambda arm, q: schemes.inertia_weighted_pseudoinverse(arm.inertia(q), arm.jacobian(q)),
    *[(lambda name: lambda arm, q: schemes.acceleration_scheme(name)(arm, q, [0.0, 0.1, 0.0], [0.0, 0.0]))(name)
      for name in schemes.SCHEMES],
])
def test_singular_configurations_raise_with_the_rank(call):
    with pytest.raises(SingularConfigurationError, match="rank 1 < 2") as info:
        call(paper_arm(), SINGULAR)
    assert info.value.rank == 1


@pytest.mark.parametrize("call", [
    lambda arm: schemes.torque_minimizing_acceleration(arm, [0.1, 0.2], [0, 0, 0], [0, 0]),
    lambda arm: schemes.torque_minimizing_acceleration(arm, [0.1, 0.2, np.nan], [0, 0, 0], [0, 0]),
    lambda arm: schemes.torque_minimizing_acceleration(arm, [0.1, 0.2, 0.3], [0, 0], [0, 0]),
    lambda arm: schemes.torque_minimizing_acceleration(arm, [0.1, 0.2, 0.3], [0, 0, 0], [0, 0, 0]),
    lambda arm: schemes.torque_minimizing_acceleration(arm, [0.1, 0.2, 0.3], [0, np.inf, 0], [0, 0]),
    lambda arm: schemes.pseudoinverse_acceleration(arm, [0.1, 0.2, 0.3], [0, 0, 0], [0, 0], psi=[1.0]),
    lambda arm: schemes.pseudoinverse_velocity(arm, [0.1, 0.2, 0.3], [0.0, np.nan]),
    lambda arm: schemes.pseudoinverse_velocity(arm, [0.1, 0.2, 0.3], [0.0, 0.0], phi=[1, 2]),
    lambda arm: schemes.task_priority_velocity(arm, [0.1, 0.2, 0.3], [0, 0], [[1.0, 0.0]], [0.0]),
    lambda arm: schemes.task_priority_velocity(arm, [0.1, 0.2, 0.3], [0, 0], [[1.0, 0.0, np.nan]], [0.0]),
    lambda arm: schemes.task_priority_velocity(arm, [0.1, 0.2, 0.3], [0, 0], [[1.0, 0.0, 0.0]], [0.0, 1.0]),
    lambda arm: schemes.null_space_damping_acceleration(arm, [0.1, 0.2, 0.3], [0, 0, 0], [0, 0], damping=-1.0),
    lambda arm: schemes.acceleration_scheme("null-space-damping", damping=np.nan),
    lambda arm: schemes.acceleration_scheme("fastest"),
    lambda arm: schemes.inertia_weighted_pseudoinverse(np.eye(2), arm.jacobian([0.1, 0.2, 0.3])),
    lambda arm: schemes.inertia_weighted_pseudoinverse(-np.eye(3), arm.jacobian([0.1, 0.2, 0.3])),
])
def test_bad_input_raises_invalid_input(call):
    with pytest.raises(InvalidInputError):
        call(paper_arm())


def test_unknown_scheme_message_lists_the_choices():
    with pytest.raises(InvalidInputError, match="torque-min"):
        schemes.acceleration_scheme("fastest")

"""Tests of selfmotion.pointwise.directions: kinetics of self-motion along null-space directions (r >= 1).

Independent references: Jdot qd and c(q, qd) by central finite differences of
J(q) and H(q) (Lagrange: c = Hdot qd - 1/2 d/dq (qd^T H qd)); the
torque-minimizing acceleration (10) with [H N N^T]+ from a rank-r truncated SVD;
dense sampling of the unit sphere for the maximum.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from selfmotion.pointwise.directions import (
    CubicForm,
    DirectionalKinetics,
    UnstableDirection,
    directional_kinetics,
    growth_rate_form,
    most_unstable_direction,
)
from selfmotion.pointwise import kinetics
from selfmotion.errors import InvalidInputError, RedundancyError, SingularConfigurationError
from selfmotion.kinematics.linalg import null_space, singularity_measure
from selfmotion.robots.planar import paper_arm, uniform_planar_arm

STEP = 1e-5  # finite-difference step, rad


# -- independent references ---------------------------------------------------------------------


def fd_bias_acceleration(arm, q, qd):
    """``Jdot qd`` as the directional derivative of J along qd, times qd."""
    dJ = (arm.jacobian(q + STEP * qd) - arm.jacobian(q - STEP * qd)) / (2 * STEP)
    return dJ @ qd


def fd_coriolis(arm, q, qd):
    """``c = Hdot qd - 1/2 grad_q (qd^T H qd)`` from finite differences of H only."""
    H_dot = (arm.inertia(q + STEP * qd) - arm.inertia(q - STEP * qd)) / (2 * STEP)
    eye = np.eye(arm.n)
    kinetic_gradient = np.array([
        (qd @ arm.inertia(q + STEP * e) @ qd - qd @ arm.inertia(q - STEP * e) @ qd) / (2 * STEP) for e in eye
    ])
    return H_dot @ qd - 0.5 * kinetic_gradient


def rank_truncated_pinv(matrix, rank):
    """Moore-Penrose inverse keeping exactly ``rank`` singular values."""
    U, s, Vt = np.linalg.svd(matrix)
    return (Vt[:rank].T / s[:rank]) @ U[:, :rank].T


def torque_minimizing_qdd(arm, q, qd, null_basis, bias, coriolis):
    """Eq (10) with xdd = 0, no gravity: ``qdd = -J+ Jdot qd - [H N N^T]+ tau_bar``."""
    J = arm.jacobian(q)
    H = arm.inertia(q)
    J_pinv = np.linalg.pinv(J)
    minimum_norm = -J_pinv @ bias(arm, q, qd)
    tau_bar = H @ minimum_norm + coriolis(arm, q, qd)
    r = null_basis.shape[1]
    return minimum_norm - rank_truncated_pinv(H @ null_basis @ null_basis.T, r) @ tau_bar


def unit_rows(points):
    return points / np.linalg.norm(points, axis=-1, keepdims=True)


def fibonacci_sphere(count):
    k = np.arange(count) + 0.5
    z = 1 - 2 * k / count
    phi = np.pi * (3 - np.sqrt(5)) * k
    rho = np.sqrt(1 - z**2)
    return np.stack([rho * np.cos(phi), rho * np.sin(phi), z], axis=-1)


def random_orthogonal(rng, r):
    Q, R = np.linalg.qr(rng.normal(size=(r, r)))
    return Q * np.sign(np.diag(R))


def regular_configuration(rng, n):
    while True:
        q = rng.uniform(-np.pi, np.pi, n)
        if singularity_measure(uniform_planar_arm(n).jacobian(q)) > 0.05:
            return q


PAPER_Q = np.array([0.3, 1.2, -0.8])


# -- r = 1: the paper's arm ---------------------------------------------------------------------


def test_r1_sustaining_torque_and_rate_match_the_paper_formulas():
    arm = paper_arm()
    J = arm.jacobian(PAPER_Q)
    u = np.cross(J[0], J[1])
    u /= np.linalg.norm(u)  # oriented null vector, THEORY.md convention
    H = arm.inertia(PAPER_Q)
    kappa = -np.linalg.pinv(J) @ fd_bias_acceleration(arm, PAPER_Q, u)
    t = H @ kappa + fd_coriolis(arm, PAPER_Q, u)
    k = u @ H @ t / np.linalg.norm(H @ u) ** 2

    result = directional_kinetics(arm, PAPER_Q, [1.0])
    assert isinstance(result, DirectionalKinetics)
    np.testing.assert_allclose(result.velocity, u, atol=1e-14)
    np.testing.assert_allclose(result.acceleration, kappa, rtol=1e-7, atol=1e-8)
    np.testing.assert_allclose(result.sustaining_torque, t, rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(result.sustaining_torque, result.torque_inertial + result.torque_coriolis, atol=1e-12)
    np.testing.assert_allclose(result.homogeneous_acceleration, -k * u, rtol=1e-7, atol=1e-8)
    assert result.growth_rate == pytest.approx(-k, rel=1e-7)
    assert abs(k) > 1e-2  # the check above is not a comparison of zeros
    # One name, one sign: the speed decay rate along +u is Kinetics.speed_decay_rate (docs/conventions.md).
    assert result.speed_decay_rate == pytest.approx(k, rel=1e-7)
    assert result.speed_decay_rate == pytest.approx(kinetics(arm, PAPER_Q).speed_decay_rate, rel=1e-10)

    # Travelling along -u: same torque (quadratic), opposite growth rate (odd).
    backwards = directional_kinetics(arm, PAPER_Q, -1.0)
    np.testing.assert_allclose(backwards.sustaining_torque, result.sustaining_torque, atol=1e-12)
    assert backwards.growth_rate == pytest.approx(-result.growth_rate, rel=1e-12)

    best = most_unstable_direction(arm, PAPER_Q)
    assert best.rate == pytest.approx(abs(k), rel=1e-7)
    assert best.speed_decay_rate == pytest.approx(-abs(k), rel=1e-7) and best.stable_speed_decay_rate == best.rate
    np.testing.assert_array_equal(best.direction, [-np.sign(k)])
    np.testing.assert_allclose(best.velocity, -np.sign(k) * u, atol=1e-14)
    assert best.stable_rate == -best.rate
    np.testing.assert_array_equal(best.stable_velocity, -best.velocity)


def test_r1_choice_of_null_vector_sign_does_not_change_the_most_unstable_velocity():
    arm = paper_arm()
    default = most_unstable_direction(arm, PAPER_Q)
    flipped = most_unstable_direction(arm, PAPER_Q, null_basis=-default.null_basis)
    assert flipped.rate == pytest.approx(default.rate, rel=1e-13)
    np.testing.assert_array_equal(flipped.direction, -default.direction)
    np.testing.assert_allclose(flipped.velocity, default.velocity, atol=1e-14)


def test_gravity_is_reported_apart_and_leaves_the_growth_rate_unchanged():
    arm = paper_arm()
    heavy = arm.with_gravity(9.81)
    plain = directional_kinetics(arm, PAPER_Q, [1.0])
    loaded = directional_kinetics(heavy, PAPER_Q, [1.0])
    np.testing.assert_allclose(loaded.torque_gravity, heavy.gravity(PAPER_Q), atol=1e-12)
    assert np.linalg.norm(loaded.torque_gravity) > 1.0
    np.testing.assert_allclose(plain.torque_gravity, 0.0, atol=0)
    np.testing.assert_allclose(loaded.sustaining_torque, plain.sustaining_torque, atol=1e-12)
    assert loaded.growth_rate == pytest.approx(plain.growth_rate, rel=1e-12)


# -- the cubic form -----------------------------------------------------------------------------


@pytest.mark.parametrize("n", [3, 4, 5])
def test_cubic_form_reproduces_directional_kinetics_and_is_odd(n):
    rng = np.random.default_rng(10 + n)
    arm = uniform_planar_arm(n)
    q = regular_configuration(rng, n)
    form = growth_rate_form(arm, q)
    assert isinstance(form, CubicForm)
    r = n - 2
    assert form.coefficients.shape == (r, r, r) and form.redundancy == r
    for axes in [(0, 2, 1), (1, 0, 2), (2, 1, 0), (1, 2, 0)]:
        np.testing.assert_array_equal(form.coefficients, np.transpose(form.coefficients, axes))

    directions = unit_rows(rng.normal(size=(20, r)))
    batched = form(directions)
    assert batched.shape == (20,)
    for a, value in zip(directions, batched):
        kinetics = directional_kinetics(arm, q, a, null_basis=form.null_basis)
        assert value == pytest.approx(kinetics.growth_rate, abs=1e-10)
        assert form(a) == pytest.approx(value, abs=1e-14)
        assert form(-a) == pytest.approx(-value, abs=1e-14)
        torque = np.einsum("ijn,i,j->n", form.torque_tensor, a, a)
        np.testing.assert_allclose(torque, kinetics.sustaining_torque, atol=1e-10)
    assert np.max(np.abs(batched)) > 1e-2

    # gradient and hessian are the derivatives of the form
    a = directions[0]
    h = 1e-6
    numeric_gradient = np.array([(form(a + h * e) - form(a - h * e)) / (2 * h) for e in np.eye(r)])
    np.testing.assert_allclose(form.gradient(a), numeric_gradient, atol=1e-7)
    numeric_hessian = np.array([(form.gradient(a + h * e) - form.gradient(a - h * e)) / (2 * h) for e in np.eye(r)])
    np.testing.assert_allclose(form.hessian(a), numeric_hessian, atol=1e-7)


@pytest.mark.parametrize("n", [3, 4, 5])
def test_growth_rate_matches_torque_minimization_of_eq_10(n):
    """qd^T qdd / s^3 of the full scheme (10), computed independently (FD Jdot and c, SVD pinv)."""
    rng = np.random.default_rng(20 + n)
    arm = uniform_planar_arm(n)
    q = regular_configuration(rng, n)
    N = null_space(arm.jacobian(q))
    a = unit_rows(rng.normal(size=N.shape[1]))
    rate = directional_kinetics(arm, q, a, null_basis=N).growth_rate
    exact = lambda arm, q, qd: arm.bias_acceleration(q, qd)  # noqa: E731
    exact_c = lambda arm, q, qd: arm.coriolis(q, qd)  # noqa: E731
    for s in (0.5, -1.0, 2.0):
        qd = s * (N @ a)
        qdd = torque_minimizing_qdd(arm, q, qd, N, fd_bias_acceleration, fd_coriolis)
        assert qd @ qdd / s**3 == pytest.approx(rate, rel=1e-6, abs=1e-7)
        qdd = torque_minimizing_qdd(arm, q, qd, N, exact, exact_c)
        assert qd @ qdd / s**3 == pytest.approx(rate, rel=1e-10, abs=1e-11)
    assert abs(rate) > 1e-3


# -- the maximum on the sphere ------------------------------------------------------------------


@pytest.mark.parametrize("seed", range(4))
def test_r2_maximum_equals_the_dense_sampled_maximum(seed):
    rng = np.random.default_rng(100 + seed)
    arm = uniform_planar_arm(4)
    q = regular_configuration(rng, 4)
    best = most_unstable_direction(arm, q)
    assert isinstance(best, UnstableDirection)
    form = growth_rate_form(arm, q, null_basis=best.null_basis)
    theta = np.linspace(0, 2 * np.pi, 20000, endpoint=False)
    sampled = form(np.stack([np.cos(theta), np.sin(theta)], axis=-1))
    assert best.rate >= sampled.max() - 1e-9
    # sampling step 3e-4 rad: a smooth maximum is missed by at most |f''| dtheta^2 / 8
    curvature_bound = 9 * np.sum(np.abs(form.coefficients))
    assert best.rate - sampled.max() <= curvature_bound * (2 * np.pi / 20000) ** 2 / 8 + 1e-12
    assert best.rate == pytest.approx(form(best.direction), abs=1e-14)
    assert np.linalg.norm(best.direction) == pytest.approx(1.0, abs=1e-14)
    assert best.kkt_residual < 1e-10
    assert best.stable_rate == pytest.approx(sampled.min(), abs=1e-6)
    np.testing.assert_allclose(best.velocity, best.null_basis @ best.direction, atol=1e-15)


@pytest.mark.parametrize("seed", range(4))
def test_r3_maximum_dominates_a_dense_fibonacci_sampling(seed):
    rng = np.random.default_rng(200 + seed)
    arm = uniform_planar_arm(5)
    q = regular_configuration(rng, 5)
    best = most_unstable_direction(arm, q)
    form = growth_rate_form(arm, q, null_basis=best.null_basis)
    sampled = form(fibonacci_sphere(50000))
    assert best.rate >= sampled.max() - 1e-9
    assert best.rate - sampled.max() < 1e-2 * max(1.0, best.rate)  # the sampling is dense: close too
    gradient = form.gradient(best.direction)
    assert np.linalg.norm(gradient - 3 * best.rate * best.direction) < 1e-10
    assert best.kkt_residual < 1e-10
    assert best.rate > 0


def test_r4_maximum_dominates_random_sampling():
    rng = np.random.default_rng(300)
    arm = uniform_planar_arm(6)
    q = regular_configuration(rng, 6)
    best = most_unstable_direction(arm, q)
    form = growth_rate_form(arm, q, null_basis=best.null_basis)
    assert best.rate >= form(unit_rows(rng.normal(size=(100000, 4)))).max() - 1e-9
    assert best.kkt_residual < 1e-10


@pytest.mark.parametrize("n", [4, 5])
def test_maximum_does_not_depend_on_the_null_basis(n):
    rng = np.random.default_rng(400 + n)
    arm = uniform_planar_arm(n)
    q = regular_configuration(rng, n)
    N = null_space(arm.jacobian(q))
    Q = random_orthogonal(rng, n - 2)
    original = most_unstable_direction(arm, q, null_basis=N)
    rotated = most_unstable_direction(arm, q, null_basis=N @ Q)
    assert rotated.rate == pytest.approx(original.rate, abs=1e-10)
    np.testing.assert_allclose(rotated.velocity, original.velocity, atol=1e-8)
    np.testing.assert_allclose(rotated.direction, Q.T @ original.direction, atol=1e-8)
    # the form itself transforms as a -> rate(Q a)
    a = unit_rows(rng.normal(size=(10, n - 2)))
    np.testing.assert_allclose(growth_rate_form(arm, q, N @ Q)(a), growth_rate_form(arm, q, N)(a @ Q.T), atol=1e-10)


# -- invariants over configurations -------------------------------------------------------------

angles = st.floats(min_value=-np.pi, max_value=np.pi, allow_nan=False)


@settings(max_examples=25, deadline=None)
@given(q=st.lists(angles, min_size=4, max_size=4), a=st.tuples(angles, angles))
def test_invariants_over_configurations_r2(q, a):
    arm = uniform_planar_arm(4)
    q = np.array(q)
    assume(singularity_measure(arm.jacobian(q)) > 1e-3)
    direction = np.array(a)
    assume(np.linalg.norm(direction) > 1e-3)
    direction = direction / np.linalg.norm(direction)
    best = most_unstable_direction(arm, q)
    form = growth_rate_form(arm, q, null_basis=best.null_basis)
    forward = directional_kinetics(arm, q, direction, null_basis=best.null_basis)
    backward = directional_kinetics(arm, q, -direction, null_basis=best.null_basis)
    scale = max(1.0, float(np.max(np.abs(form.coefficients))))
    assert forward.growth_rate == pytest.approx(form(direction), abs=1e-10 * scale)
    assert backward.growth_rate == pytest.approx(-forward.growth_rate, abs=1e-10 * scale)
    np.testing.assert_allclose(backward.sustaining_torque, forward.sustaining_torque, atol=1e-9 * scale)
    assert best.rate >= 0
    assert best.rate >= abs(forward.growth_rate) - 1e-9 * scale
    assert best.kkt_residual < 1e-9 * scale
    # velocity is null (tip still) and of unit speed
    assert np.linalg.norm(arm.jacobian(q) @ best.velocity) < 1e-12
    assert np.linalg.norm(best.velocity) == pytest.approx(1.0, abs=1e-12)


@pytest.mark.slow
@settings(max_examples=15, deadline=None)
@given(q=st.lists(angles, min_size=5, max_size=5), seed=st.integers(0, 2**16))
def test_basis_independence_over_configurations_r3(q, seed):
    arm = uniform_planar_arm(5)
    q = np.array(q)
    assume(singularity_measure(arm.jacobian(q)) > 1e-3)
    rng = np.random.default_rng(seed)
    N = null_space(arm.jacobian(q))
    original = most_unstable_direction(arm, q, null_basis=N)
    rotated = most_unstable_direction(arm, q, null_basis=N @ random_orthogonal(rng, 3))
    scale = max(1.0, float(np.max(np.abs(growth_rate_form(arm, q, N).coefficients))))
    assert rotated.rate == pytest.approx(original.rate, abs=1e-10 * scale)
    samples = growth_rate_form(arm, q, N)(unit_rows(rng.normal(size=(2000, 3))))
    assert original.rate >= samples.max() - 1e-9 * scale


# -- bad input ----------------------------------------------------------------------------------


@pytest.mark.parametrize("direction", [[1.0], [1.0, 0.0, 0.0], [0.0, 0.0], [np.nan, 1.0], [np.inf, 0.0], "up"])
def test_bad_direction_is_rejected(direction):
    arm = uniform_planar_arm(4)
    q = np.array([0.3, 0.7, -0.5, 1.1])
    with pytest.raises(InvalidInputError):
        directional_kinetics(arm, q, direction)


def test_form_rejects_a_direction_of_wrong_length():
    form = growth_rate_form(uniform_planar_arm(4), np.array([0.3, 0.7, -0.5, 1.1]))
    with pytest.raises(InvalidInputError):
        form([1.0, 0.0, 0.0])


@pytest.mark.parametrize("n", [3, 4])
@pytest.mark.parametrize("function", [
    lambda arm, q: directional_kinetics(arm, q, np.ones(arm.n - 2)),
    growth_rate_form,
    most_unstable_direction,
])
def test_singular_configuration_is_rejected(n, function):
    arm = uniform_planar_arm(n)
    with pytest.raises(SingularConfigurationError, match="singular"):
        function(arm, np.zeros(n))  # fully stretched


def test_non_redundant_arm_is_rejected():
    with pytest.raises(RedundancyError):
        most_unstable_direction(uniform_planar_arm(2), np.array([0.3, 0.5]))


def test_bad_configuration_and_null_basis_are_rejected():
    arm = uniform_planar_arm(4)
    q = np.array([0.3, 0.7, -0.5, 1.1])
    N = null_space(arm.jacobian(q))
    with pytest.raises(InvalidInputError):
        most_unstable_direction(arm, [0.1, np.nan, 0.2, 0.3])
    with pytest.raises(InvalidInputError):
        most_unstable_direction(arm, q[:3])
    with pytest.raises(InvalidInputError, match="shape"):
        most_unstable_direction(arm, q, null_basis=N[:, :1])
    with pytest.raises(InvalidInputError, match="orthonormal"):
        most_unstable_direction(arm, q, null_basis=2 * N)
    not_null = np.linalg.qr(np.random.default_rng(0).normal(size=(4, 2)))[0]
    with pytest.raises(InvalidInputError, match="null space"):
        most_unstable_direction(arm, q, null_basis=not_null)


def test_a_search_over_its_time_budget_is_refused_early_and_a_generous_budget_changes_nothing():
    import time

    from selfmotion.errors import WorkEstimateError

    arm = uniform_planar_arm(40)  # r = 38: 2984 starts, minutes of work
    q = np.tile([0.3, -0.2], 20)
    began = time.perf_counter()
    with pytest.raises(WorkEstimateError, match=r"r = 38, 2984 starts\) would take about .* max_seconds=None"):
        most_unstable_direction(arm, q, max_seconds=5.0)
    assert time.perf_counter() - began < 30.0  # refused after the first starts, not after the search
    small = uniform_planar_arm(5)
    q5 = [0.4, -0.9, 1.1, 0.7, -0.3]
    free, budgeted = most_unstable_direction(small, q5), most_unstable_direction(small, q5, max_seconds=1e6)
    np.testing.assert_array_equal(free.direction, budgeted.direction)
    assert free.rate == budgeted.rate


def test_a_robot_name_instead_of_an_arm_is_refused_clearly():
    with pytest.raises(InvalidInputError, match=r"pass sm.load\('planar4'\)"):
        most_unstable_direction("planar4", [0.1, 0.2, 0.3, 0.4])

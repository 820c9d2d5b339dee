"""controllers.terms: one computeAllTerms gives the arm's own J, Jdot qd, H, c + g, task error and g."""

import numpy as np
import pinocchio as pin
import pytest

import selfmotion
from selfmotion.controllers.terms import ArmTerms, PinocchioTerms, compensation, model_terms
from selfmotion.controllers import controller
from selfmotion.errors import InvalidInputError, SingularConfigurationError


@pytest.fixture(scope="module")
def panda():
    return selfmotion.load("panda")


def _states(arm, count=6, seed=5):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(arm.limits.lower, arm.limits.upper), rng.uniform(-1.0, 1.0, arm.n)) for _ in range(count)]


@pytest.mark.parametrize("task", ["pose", "position"])
def test_pinocchio_terms_equal_the_arm_methods(panda, task):
    arm = panda if task == "pose" else selfmotion.load("panda", task="position")
    fast, slow = model_terms(arm), ArmTerms(arm)
    assert isinstance(fast, PinocchioTerms)
    target = arm.task(_states(arm)[0][0])
    for q, qd in _states(arm):
        for a, b in zip(fast.update(q, qd), slow.update(q, qd)):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * max(1.0, float(np.abs(b).max())))
        np.testing.assert_allclose(fast.task_error(q, target, True), arm.task_error(q, target), rtol=0, atol=1e-12)
        np.testing.assert_allclose(fast.gravity(q), arm.gravity(q), rtol=0, atol=1e-12)


def test_task_error_takes_a_new_target_and_checks_it(panda):
    terms = model_terms(panda)
    q, qd = _states(panda)[0]
    terms.update(q, qd)
    first = panda.task(q)
    moved = first.copy()
    moved[:3, 3] += [0.1, -0.2, 0.05]
    np.testing.assert_allclose(terms.task_error(q, first, True), 0.0, atol=1e-12)
    np.testing.assert_allclose(terms.task_error(q, moved, True)[:3], [0.1, -0.2, 0.05], atol=1e-12)
    se3 = pin.SE3(moved[:3, :3], moved[:3, 3])
    np.testing.assert_allclose(terms.task_error(q, se3, True), panda.task_error(q, moved), atol=1e-12)
    bad = moved.copy()
    bad[:3, :3] *= 2.0
    with pytest.raises(InvalidInputError):
        terms.task_error(q, bad, True)
    # a user's target changed in place is read afresh (not held)
    moved[:3, 3] += 0.3
    np.testing.assert_allclose(terms.task_error(q, moved), panda.task_error(q, moved), atol=1e-12)


@pytest.mark.parametrize("task", ["pose", "position"])
def test_an_unchanged_user_target_is_reused_and_a_changed_one_read_afresh(panda, task):
    """A user's (not held) target that keeps its values takes the cached parts; changed in place, it is read
    and checked again; a q other than the last update's goes through the arm."""
    arm = panda if task == "pose" else selfmotion.load("panda", task="position")
    terms = model_terms(arm)
    calls = []
    checked = arm.task_error
    terms.arm = type("Counting", (), {"task_error": lambda self, q, x: calls.append(1) or checked(q, x)})()
    states = _states(arm, count=8)
    target = arm.task(states[0][0])
    for q, qd in states:
        terms.update(q, qd)
        np.testing.assert_allclose(terms.task_error(q, target), checked(q, target), rtol=0, atol=1e-12)
    assert len(calls) == 1  # checked once, then the same values reused
    q, qd = states[1]
    terms.update(q, qd)
    if task == "pose":
        target[:3, 3] += [0.05, -0.02, 0.1]
        target[:3, :3] = target[:3, :3] @ pin.exp3(np.array([0.2, -0.1, 0.3]))
    else:
        target += [0.05, -0.02, 0.1]
    np.testing.assert_allclose(terms.task_error(q, target), checked(q, target), rtol=0, atol=1e-12)
    assert len(calls) == 2
    np.testing.assert_allclose(terms.task_error(q.copy(), target), checked(q, target), rtol=0, atol=1e-12)
    assert len(calls) == 3  # not the last update's q (by identity): the arm's own forward kinematics
    if task == "pose":
        target[:3, :3] *= 2.0  # no longer a rotation: the arm's check refuses it again
        with pytest.raises(InvalidInputError):
            terms.task_error(q, target)
    target[0] = np.nan
    with pytest.raises(InvalidInputError):
        terms.task_error(q, target)


def test_compensation_splits_c_and_g(panda):
    terms = model_terms(panda)
    q, qd = _states(panda)[1]
    nonlinear = terms.update(q, qd)[3].copy()
    c, g = panda.coriolis(q, qd), panda.gravity(q)
    np.testing.assert_allclose(compensation(terms, q, nonlinear, True, True), c + g, atol=1e-12)
    np.testing.assert_allclose(compensation(terms, q, nonlinear, True, False), c, atol=1e-12)
    np.testing.assert_allclose(compensation(terms, q, nonlinear, False, True), g, atol=1e-12)
    assert compensation(terms, q, nonlinear, False, False) == 0.0


def test_other_arms_use_their_own_methods():
    arm = selfmotion.load("planar3")
    terms = model_terms(arm)
    assert type(terms) is ArmTerms
    q, qd = np.array([0.3, 1.2, -0.7]), np.array([0.2, -0.1, 0.4])
    J, bias, H, nonlinear = terms.update(q, qd)
    np.testing.assert_allclose(J, arm.jacobian(q))
    np.testing.assert_allclose(nonlinear, arm.coriolis(q, qd) + arm.gravity(q))


@pytest.mark.parametrize("scheme", ["pseudoinverse", "stabilized", "inertia-weighted"])
def test_a_singular_panda_jacobian_raises_through_the_svd_rank_check(panda, scheme):
    # q = 0: joints 1 and 3 share their axis, rank J = 5 < 6; the QR screen hands it to the SVD.
    with pytest.raises(SingularConfigurationError, match="rank 5 < 6"):
        controller(panda, scheme).step(np.zeros(7), np.zeros(7), 0.0)


@pytest.mark.parametrize("task", ["pose", "position"])
def test_tip_pose_is_the_arm_task_from_the_last_update(panda, task):
    arm = panda if task == "pose" else selfmotion.load("panda", task="position")
    terms = model_terms(arm)
    states = _states(arm, count=3, seed=11)
    for q, qd in states:
        terms.update(q, qd)
        np.testing.assert_allclose(terms.tip_pose(q), arm.task(q), rtol=0, atol=1e-15)
    other = states[0][0].copy()  # not the array of the last update: the arm's own task, never a stale pose
    np.testing.assert_allclose(terms.tip_pose(other), arm.task(other), rtol=0, atol=1e-15)

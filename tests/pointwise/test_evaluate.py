import math

import numpy as np
import pytest
from hypothesis import given, strategies as st

from selfmotion import kinetics, kinetics_batch
from selfmotion.errors import InvalidInputError, JointLimitWarning, RedundancyError, SingularConfigurationError
from selfmotion.kinematics.linalg import null_space, torque_minimizing_inverse
from selfmotion.robots.planar import PlanarArm, paper_arm, uniform_planar_arm

from helpers import regular_configurations

ARM = paper_arm()
CONFIGS = regular_configurations(ARM, 60, seed=7)


class RowSwappedArm:
    """The same arm with the task rows swapped: the convention's u flips, the dynamics do not."""

    def __init__(self, arm):
        self._arm = arm
        self.name, self.n, self.m, self.limits = "swapped", arm.n, arm.m, arm.limits
        self.revolute, self.joint_names = arm.revolute, arm.joint_names

    def task(self, q):
        return self._arm.task(q)[..., ::-1]

    def task_error(self, q, target):
        return self._arm.task_error(q, np.asarray(target)[::-1])[..., ::-1]

    def jacobian(self, q):
        return self._arm.jacobian(q)[..., ::-1, :]

    def bias_acceleration(self, q, qd):
        return self._arm.bias_acceleration(q, qd)[..., ::-1]

    def inertia(self, q):
        return self._arm.inertia(q)

    def coriolis(self, q, qd):
        return self._arm.coriolis(q, qd)

    def gravity(self, q):
        return self._arm.gravity(q)


@given(st.integers(0, len(CONFIGS) - 1))
def test_curvature_keeps_the_tip_still_and_is_normal_to_the_curve(index):
    q = CONFIGS[index]
    k = kinetics(ARM, q)
    J = ARM.jacobian(q)
    # eq (5) with xdd = 0 at qd = u, qdd = kappa; minimum norm => kappa orthogonal to u.
    np.testing.assert_allclose(J @ k.curvature + ARM.bias_acceleration(q, k.null_vector), 0.0, atol=1e-12)
    assert abs(k.curvature @ k.null_vector) < 1e-12
    np.testing.assert_allclose(J @ k.null_vector, 0.0, atol=1e-12)
    assert np.isclose(k.radius_of_curvature, 1.0 / np.linalg.norm(k.curvature))


@given(st.integers(0, len(CONFIGS) - 1), st.floats(0.1, 5.0))
def test_sustaining_torque_is_inverse_dynamics_of_the_self_motion(index, speed):
    q = CONFIGS[index]
    k = kinetics(ARM, q)
    qd, qdd = speed * k.null_vector, speed**2 * k.curvature
    tau = ARM.inertia(q) @ qdd + ARM.coriolis(q, qd) + ARM.gravity(q)  # eq (14)
    np.testing.assert_allclose(k.torque_at(speed), tau, rtol=1e-12, atol=1e-10)
    np.testing.assert_allclose(k.sustaining_torque, k.torque_inertial + k.torque_coriolis, atol=1e-12)


@given(st.integers(0, len(CONFIGS) - 1), st.floats(0.2, 3.0), st.sampled_from([1.0, -1.0]))
def test_indicator_gives_the_sign_of_eq_20(index, speed, sign):
    q = CONFIGS[index]
    k = kinetics(ARM, q)
    s = sign * speed
    N = null_space(ARM.jacobian(q))
    tau = k.torque_at(s)  # no gravity
    qdd_h = -torque_minimizing_inverse(ARM.inertia(q), N) @ tau  # eq (18)
    power = (s * k.null_vector) @ qdd_h  # eq (19)/(20): unstable when > 0
    np.testing.assert_allclose(qdd_h, s**2 * k.homogeneous_acceleration, atol=1e-9)
    np.testing.assert_allclose(power, -k.speed_decay_rate * s**3, rtol=1e-9, atol=1e-12)
    stable = power <= 0
    assert stable == ((k.slowed_direction == "+") == (s > 0)) or abs(power) < 1e-12


@given(st.integers(0, len(CONFIGS) - 1))
def test_flipping_u_keeps_torque_and_acceleration_and_flips_the_slowed_direction(index):
    q = CONFIGS[index]
    a, b = kinetics(ARM, q), kinetics(RowSwappedArm(ARM), q)
    np.testing.assert_allclose(b.null_vector, -a.null_vector, atol=1e-14)
    np.testing.assert_allclose(b.sustaining_torque, a.sustaining_torque, atol=1e-10)
    np.testing.assert_allclose(b.homogeneous_acceleration, a.homogeneous_acceleration, atol=1e-12)
    np.testing.assert_allclose(b.speed_decay_rate, -a.speed_decay_rate, atol=1e-12)
    assert {a.slowed_direction, b.slowed_direction} == {"+", "-"}


def test_batched_equals_per_configuration():
    batch = kinetics_batch(ARM, CONFIGS)
    for i, q in enumerate(CONFIGS[:20]):
        single = kinetics(ARM, q)
        for name in ("null_vector", "curvature", "sustaining_torque", "torque_inertial", "torque_coriolis",
                     "speed_decay_rate", "indicator", "homogeneous_acceleration", "radius_of_curvature"):
            np.testing.assert_allclose(getattr(batch, name)[i], getattr(single, name), rtol=1e-12, atol=1e-12)
        assert batch.slowed_direction[i] == single.slowed_direction


def test_single_and_batched_results_have_honest_types():
    """One configuration: floats and a str; a batch: a KineticsBatch whose at(i) is the single result."""
    from selfmotion.pointwise import Kinetics, KineticsBatch, MaxSpeed, MaxSpeedBatch, kinetics_batch

    arm = paper_arm().with_limits(effort=[300, 200, 100], velocity=2.0)
    single = kinetics(arm, CONFIGS[3])
    assert type(single) is Kinetics and type(single.max_speed) is MaxSpeed
    for name in ("radius_of_curvature", "indicator", "speed_decay_rate", "gravity_coefficient", "singularity"):
        assert type(getattr(single, name)) is float, name
    assert type(single.slowed_direction) is str and single.slowed_direction in ("+", "-")
    assert all(type(getattr(single.max_speed, name)) is float for name in ("torque", "velocity", "overall"))
    batch = kinetics_batch(arm, CONFIGS)
    assert type(batch) is KineticsBatch and type(batch.max_speed) is MaxSpeedBatch and len(batch) == len(CONFIGS)
    assert batch.speed_decay_rate.shape == (len(CONFIGS),) and batch.slowed_direction.dtype.kind == "U"
    one = batch.at(3)
    assert type(one) is Kinetics and type(one.speed_decay_rate) is float and type(one.slowed_direction) is str
    for name in ("null_vector", "sustaining_torque", "speed_decay_rate", "radius_of_curvature", "singularity"):
        np.testing.assert_allclose(getattr(one, name), getattr(single, name), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(one.max_speed.overall, single.max_speed.overall, rtol=1e-12)
    assert one.slowed_direction == single.slowed_direction
    np.testing.assert_array_equal(kinetics_batch(arm, CONFIGS).speed_decay_rate, batch.speed_decay_rate)
    assert kinetics_batch(arm, CONFIGS[0]).q.shape == (1, 3)  # one row is a batch of one


def test_the_batched_path_is_the_one_registered_for_the_arm_type():
    """An arm type with no registered fast path is evaluated row by row; one with it is asked for the batch."""
    from selfmotion.pointwise import KineticsBatch, register_fast_path
    from selfmotion.pointwise.planar import planar3_kinetics

    class Wrapped:  # the paper arm's model, not a PlanarArm: no fast path registered
        def __init__(self, arm):
            self._arm = arm

        def __getattr__(self, name):
            return getattr(self._arm, name)

    arm = paper_arm()
    fast = kinetics_batch(arm, CONFIGS[:12])
    general = kinetics_batch(Wrapped(arm), CONFIGS[:12])
    assert type(general) is KineticsBatch
    for name in ("null_vector", "curvature", "sustaining_torque", "speed_decay_rate", "indicator"):
        np.testing.assert_allclose(getattr(general, name), getattr(fast, name), rtol=1e-10, atol=1e-10)
    np.testing.assert_array_equal(general.slowed_direction, fast.slowed_direction)
    calls = []

    class Asked(Wrapped):
        pass

    def batch(asked, q):
        calls.append(q.shape)
        return planar3_kinetics(arm, q)

    register_fast_path(Asked, batch=batch)
    kinetics_batch(Asked(arm), CONFIGS[:5])
    assert calls == [(5, 3)]


def test_max_speed_is_where_a_limit_binds():
    limits = np.array([300.0, 200.0, 100.0])
    arm = paper_arm().with_limits(effort=limits, velocity=[2.0, 3.0, 4.0])
    q = CONFIGS[0]
    k = kinetics(arm, q)
    s = k.max_speed.torque
    assert np.isclose(np.max(np.abs(k.torque_at(s)) / limits), 1.0)
    assert np.isclose(k.max_speed.torque_without_gravity, s)
    assert np.max(np.abs(k.torque_at(0.999 * s)) / limits) < 1.0
    assert np.isclose(np.max(np.abs(k.max_speed.velocity * k.null_vector) / [2.0, 3.0, 4.0]), 1.0)
    assert k.max_speed.overall == min(k.max_speed.torque, k.max_speed.velocity)
    assert kinetics(paper_arm(), q).max_speed.torque is None


def test_max_speed_with_gravity_matches_a_scan():
    limits = np.array([900.0, 500.0, 200.0])
    arm = PlanarArm([1, 1, 1], [10, 10, 10], gravity=9.81).with_limits(effort=limits)
    rng = np.random.default_rng(3)
    for q in rng.uniform(-np.pi, np.pi, (10, 3)):
        k = kinetics(arm, q)
        speeds = np.linspace(0, 60, 600001)
        ok = np.all(np.abs(speeds[:, None] ** 2 * k.sustaining_torque + k.torque_gravity) <= limits, axis=1)
        if not ok[0]:
            assert np.isnan(k.max_speed.torque)
            continue
        first_bad = np.argmin(ok) if not ok.all() else len(speeds) - 1
        assert abs(k.max_speed.torque - speeds[first_bad]) < 2e-4, (k.max_speed.torque, speeds[first_bad])


def test_gravity_coefficient():
    arm = PlanarArm([1, 1, 1], [10, 10, 10], gravity=9.81)
    q = CONFIGS[3]
    k = kinetics(arm, q)
    Hu = arm.inertia(q) @ k.null_vector
    assert np.isclose(k.gravity_coefficient, Hu @ arm.gravity(q) / (Hu @ Hu))
    assert kinetics(ARM, q).gravity_coefficient == 0.0


def test_bad_input():
    with pytest.raises(InvalidInputError):
        kinetics(ARM, [0.1, 0.2])
    with pytest.raises(InvalidInputError):
        kinetics(ARM, [0.1, np.nan, 0.2])
    with pytest.raises(SingularConfigurationError):
        kinetics(ARM, [0.0, 0.0, 0.0])
    with pytest.raises(RedundancyError):
        kinetics(uniform_planar_arm(4), [0.1, 0.2, 0.3, 0.4])


def test_panda_kinetics_against_direct_pinocchio_calls():
    import pinocchio as pin

    from selfmotion.robots.catalog import load

    panda = load("panda")
    model, data = panda.model, panda.model.createData()
    frame = panda.tip_frame_id
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = rng.uniform(panda.limits.lower, panda.limits.upper)
        k = kinetics(panda, q)
        J = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(J @ k.null_vector, 0.0, atol=1e-12)
        # The tip's classical acceleration vanishes at (q, u, kappa): the pose is held to second order.
        pin.forwardKinematics(model, data, q, k.null_vector, k.curvature)
        pin.updateFramePlacements(model, data)
        acceleration = pin.getFrameClassicalAcceleration(model, data, frame, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(acceleration.vector, 0.0, atol=1e-10)
        # t + g = rnea(q, u, kappa); g = rnea(q, 0, 0).
        gravity = pin.rnea(model, data, q, np.zeros(7), np.zeros(7))
        np.testing.assert_allclose(k.torque_gravity, gravity, atol=1e-10)
        np.testing.assert_allclose(k.sustaining_torque + gravity, pin.rnea(model, data, q, k.null_vector, k.curvature),
                                   atol=1e-9)
        H = pin.crba(model, data, q)
        H = np.triu(H) + np.triu(H, 1).T
        np.testing.assert_allclose(k.torque_inertial, H @ k.curvature, atol=1e-10)


def test_batched_and_single_speed_limits_agree_with_gravity():
    arm = PlanarArm([1, 1, 1], [10, 10, 10], gravity=9.81).with_limits(effort=[900, 500, 200], velocity=[2, 3, 4])
    batch = kinetics_batch(arm, CONFIGS)
    for i, q in enumerate(CONFIGS):
        single = kinetics(arm, q)
        for name in ("torque", "torque_without_gravity", "velocity", "overall"):
            np.testing.assert_allclose(getattr(batch.max_speed, name)[i], getattr(single.max_speed, name),
                                       rtol=1e-12, equal_nan=True)


def test_large_batches_are_evaluated_in_blocks_with_the_same_result(monkeypatch):
    import sys

    from dataclasses import replace

    from selfmotion.pointwise import fast_path
    from selfmotion.robots.planar import PlanarArm

    registry = sys.modules["selfmotion.pointwise.fast_paths"]._REGISTRY
    arm = paper_arm().with_limits(effort=[300, 200, 100])
    whole = kinetics_batch(arm, CONFIGS)
    assert fast_path(arm).block is None  # the compiled closed form takes the stack whole
    monkeypatch.setitem(registry, PlanarArm, replace(fast_path(arm), block=7))
    blocks = kinetics_batch(arm, CONFIGS)
    for name in ("null_vector", "sustaining_torque", "speed_decay_rate", "slowed_direction", "singularity"):
        np.testing.assert_array_equal(getattr(blocks, name), getattr(whole, name))
    np.testing.assert_array_equal(blocks.max_speed.torque, whole.max_speed.torque)


# -- URDF arms: the batched and the single fast path against the general path -------------------------
FIELDS = ("null_vector", "curvature", "radius_of_curvature", "torque_inertial", "torque_coriolis", "torque_gravity",
          "sustaining_torque", "indicator", "speed_decay_rate", "gravity_coefficient", "homogeneous_acceleration",
          "singularity")


class GeneralPathOnly:
    """An arm's model in a type with no registered fast path: selfmotion.kinetics takes the general path."""

    def __init__(self, arm):
        self._arm = arm

    def __getattr__(self, name):
        return getattr(self._arm, name)


def urdf_configurations(arm, count, seed):
    rng = np.random.default_rng(seed)
    lower = np.where(np.isfinite(arm.limits.lower), arm.limits.lower, -np.pi)
    upper = np.where(np.isfinite(arm.limits.upper), arm.limits.upper, np.pi)
    return rng.uniform(lower, upper, (count, arm.n))


def assert_same(a, b, rtol):
    for name in FIELDS:
        x, y = np.asarray(getattr(a, name), dtype=float), np.asarray(getattr(b, name), dtype=float)
        np.testing.assert_allclose(x, y, rtol=rtol, atol=rtol * max(1.0, float(np.max(np.abs(y)))), err_msg=name)
    assert a.slowed_direction == b.slowed_direction
    for name in ("torque", "torque_without_gravity", "velocity", "overall"):
        x, y = getattr(a.max_speed, name), getattr(b.max_speed, name)
        assert (x is None) == (y is None), name
        if x is not None:
            np.testing.assert_allclose(x, y, rtol=rtol, equal_nan=True, err_msg=name)


@pytest.mark.parametrize("robot", ["panda", "pr2"])  # pr2: two continuous joints, stored as (cos, sin)
def test_urdf_batch_equals_the_single_configuration_path(robot):
    from selfmotion.pointwise.evaluate import KineticsBatch, _kinetics_one
    from selfmotion.robots.catalog import load

    arm = load(robot)
    Q = urdf_configurations(arm, 40, seed=5)
    batch = kinetics_batch(arm, Q)
    assert type(batch) is KineticsBatch and len(batch) == 40 and not batch.singular.any()
    general = GeneralPathOnly(arm)
    for i, q in enumerate(Q):
        single = kinetics(arm, q)
        assert_same(batch.at(i), single, 1e-12)
        if single.singularity > 0.02:  # the general path's Cholesky solve loses digits as 1/measure^2
            assert_same(single, _kinetics_one(general, q), 1e-12)
    np.testing.assert_array_equal(batch.q, Q)


def test_urdf_batch_is_the_registered_path_in_blocks(monkeypatch):
    import sys

    from selfmotion.robots.catalog import load

    arm = load("panda")
    Q = urdf_configurations(arm, 9, seed=1)
    from dataclasses import replace

    from selfmotion.pointwise import fast_path
    from selfmotion.robots.urdf import UrdfArm

    whole = kinetics_batch(arm, Q)
    registry = sys.modules["selfmotion.pointwise.fast_paths"]._REGISTRY
    monkeypatch.setitem(registry, UrdfArm, replace(fast_path(arm), block=4))
    blocks = kinetics_batch(arm, Q)
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(blocks, name), getattr(whole, name))
    general = kinetics_batch(GeneralPathOnly(arm), Q)
    for name in FIELDS:
        np.testing.assert_allclose(getattr(general, name), getattr(whole, name), rtol=1e-8, atol=1e-8)


def test_urdf_fast_paths_take_the_measure_from_lapack_where_the_rotations_do_not_converge(monkeypatch):
    """Jacobi rotations that fail to converge (forced) never give a wrong measure: LAPACK's SVD gives it."""
    import sys

    from selfmotion.kinematics import linalg_kernels as kernels
    from selfmotion.pointwise import kinetic_kernels
    from selfmotion.robots.catalog import load

    arm = load("panda")
    Q = urdf_configurations(arm, 6, seed=2)
    normal_single, normal_batch = [kinetics(arm, q) for q in Q], kinetics_batch(arm, Q)
    module = sys.modules["selfmotion.pointwise.urdf"]

    def failing(J, q, factors, u):  # the single path's kernel: factors and u right, the measure not converged
        kinetic_kernels.factor_configuration(J, q, factors, u)
        return math.nan

    def failing_batch(J):
        factors, u, measure = kernels.factor_jacobians(J)
        return factors, u, np.full_like(measure, np.nan)

    monkeypatch.setattr(module, "factor_configuration", failing)
    monkeypatch.setattr(module, "factor_jacobians", failing_batch)
    batch = kinetics_batch(arm, Q)
    for i, q in enumerate(Q):
        single = kinetics(arm, q)
        assert_same(single, normal_single[i], 1e-12)
        assert_same(batch.at(i), normal_batch.at(i), 1e-12)
        assert single.singularity == pytest.approx(normal_single[i].singularity, rel=1e-12)


def test_urdf_single_path_refuses_an_array_q_as_a_list_q():
    """A float64 array goes to the fast path unchecked in Python: the compiled check refuses what
    as_configuration refuses (an array with a 1e12 entry was computed silently before)."""
    from selfmotion.robots.catalog import load
    from selfmotion.validation import MAX_JOINT_VALUE

    arm = load("panda")
    q = urdf_configurations(arm, 1, seed=4)[0]
    for bad, message in ((1e12, "beyond"), (-np.inf, "NaN or infinite"), (np.nan, "NaN or infinite")):
        wrong = q.copy()
        wrong[3] = bad
        for given in (wrong, wrong.tolist(), wrong[::-1][::-1]):
            with pytest.raises(InvalidInputError, match=message):
                kinetics(arm, given)
    edge = q.copy()
    edge[0] = MAX_JOINT_VALUE  # accepted (outside the limits: warned)
    with pytest.warns(JointLimitWarning):
        assert np.isfinite(kinetics(arm, edge).speed_decay_rate)


def test_urdf_single_path_leaves_other_shapes_and_redundancies_to_the_checks():
    """The fast path takes a float64 array unchecked in Python; shapes and redundancies it does not take
    get kinetics()' errors (or its batch), as for any arm."""
    from selfmotion.robots.catalog import load

    arm = load("panda")
    Q = urdf_configurations(arm, 2, seed=4)
    with pytest.raises(InvalidInputError, match=r"shape \(7,\)"):
        kinetics(arm, Q[0][:6].copy())
    with pytest.raises(InvalidInputError, match=r"shape \(7,\)"):
        kinetics(arm, np.zeros((2, 3, 7)))
    with pytest.warns(DeprecationWarning):
        assert len(kinetics(arm, Q)) == 2
    with pytest.raises(RedundancyError):
        kinetics(load("panda", task="position"), Q[0])


def test_urdf_single_results_own_their_values():
    """Each result's arrays are its own (views of one array per call, never of Pinocchio's data or the arm's
    scratch): a later call changes no earlier result."""
    from selfmotion.robots.catalog import load

    arm = load("panda")
    Q = urdf_configurations(arm, 3, seed=6)
    q0 = Q[0]
    first = kinetics(arm, q0)
    saved = {name: np.array(getattr(first, name), copy=True) for name in FIELDS}
    later = [kinetics(arm, q) for q in Q[1:]]
    for name in FIELDS:
        np.testing.assert_array_equal(getattr(first, name), saved[name], err_msg=name)
        for other in later:
            assert not np.shares_memory(np.asarray(getattr(first, name)), np.asarray(getattr(other, name))), name
    assert first.q is q0  # the given array, as before (validated, not copied)


def test_urdf_single_result_is_a_value_though_its_views_are_made_on_first_read():
    """fast_kinetics makes a vector field's view (and max_speed) when first read: the result still behaves as
    the dataclass value it is (equal, printed, copied, pickled, converted, replaced; the same object per read)."""
    import copy
    import dataclasses
    import pickle

    from selfmotion.pointwise.result import Kinetics, MaxSpeed
    from selfmotion.robots.catalog import load

    arm = load("panda")
    q = urdf_configurations(arm, 1, seed=7)[0]
    fresh = [kinetics(arm, q) for _ in range(3)]
    for result in fresh[:2]:
        assert "curvature" not in vars(result) and "max_speed" not in vars(result)  # not made yet
    copied, pickled = copy.copy(fresh[0]), pickle.loads(pickle.dumps(fresh[1]))
    eager = Kinetics(**{f.name: getattr(fresh[2], f.name) for f in dataclasses.fields(Kinetics)})
    for result in (copied, pickled, eager, copy.deepcopy(fresh[0])):
        assert_same(result, fresh[2], 0.0)
        assert repr(result) == repr(fresh[2])
    assert fresh[0].curvature is fresh[0].curvature and fresh[0].max_speed is fresh[0].max_speed
    assert type(fresh[0].max_speed) is MaxSpeed and fresh[0].curvature.base is vars(fresh[0])["_rows"]
    converted = fresh[0].to_dict()
    assert set(converted) == {f.name for f in dataclasses.fields(Kinetics)}
    np.testing.assert_array_equal(converted["torque_gravity"], eager.torque_gravity)
    assert converted["max_speed"]["overall"] == eager.max_speed.overall
    np.testing.assert_array_equal(fresh[0].torque_at(2.0), 4.0 * eager.sustaining_torque + eager.torque_gravity)
    changed = dataclasses.replace(fresh[1], indicator=0.0)
    assert changed.indicator == 0.0 and changed.curvature is fresh[1].curvature
    with pytest.raises(dataclasses.FrozenInstanceError):
        fresh[0].curvature = np.zeros(7)
    with pytest.raises(AttributeError, match="no attribute 'curvatur'"):
        fresh[0].curvatur  # noqa: B018
    incomplete = object.__new__(Kinetics)
    assert not hasattr(incomplete, "curvature") and not hasattr(incomplete, "max_speed")


def test_urdf_single_path_follows_copies_new_limits_and_gravity():
    """The fast path's cached views of Pinocchio's data and its limit rows follow the arm: a copy (new
    pin.Data), with_limits, with_gravity, a pickled arm, an arm without some or all limits."""
    import copy
    import pickle

    from selfmotion.pointwise.evaluate import _kinetics_one
    from selfmotion.robots.base import JointLimits
    from selfmotion.robots.catalog import load

    arm = load("panda")
    Q = urdf_configurations(arm, 4, seed=9)
    for q in Q:
        kinetics(arm, q)  # the workspace of arm exists
    bare = copy.copy(arm)
    bare._limits = JointLimits(lower=arm.limits.lower, upper=arm.limits.upper)
    only_velocity, only_effort = copy.copy(arm), copy.copy(arm)
    only_velocity._limits = JointLimits(lower=arm.limits.lower, upper=arm.limits.upper, velocity=arm.limits.velocity)
    only_effort._limits = JointLimits(lower=arm.limits.lower, upper=arm.limits.upper, effort=arm.limits.effort)
    variants = [arm.with_limits(effort=25.0, velocity=0.5), arm.with_gravity(3.0), pickle.loads(pickle.dumps(arm)),
                copy.copy(arm), bare, only_velocity, only_effort]
    for variant in variants:
        for q in Q:
            assert_same(kinetics(variant, q), _kinetics_one(GeneralPathOnly(variant), q), 1e-10)
    speeds = kinetics(bare, Q[0]).max_speed
    assert (speeds.torque, speeds.torque_without_gravity, speeds.velocity, speeds.overall) == (None,) * 4
    assert kinetics(only_velocity, Q[0]).max_speed.torque is None
    assert kinetics(only_effort, Q[0]).max_speed.velocity is None
    np.testing.assert_allclose(kinetics(arm.with_gravity(3.0), Q[0]).torque_gravity,
                               kinetics(arm, Q[0]).torque_gravity * 3.0 / 9.81, rtol=1e-12)


def test_urdf_single_path_keeps_the_tip_still_to_second_order():
    """Independent of every kinetics path: Pinocchio's own classical acceleration at (q, u, kappa) is 0."""
    import pinocchio as pin

    from selfmotion.robots.catalog import load

    arm = load("pr2")
    model, data = arm.model, arm.model.createData()
    for q in urdf_configurations(arm, 5, seed=3):
        k = kinetics(arm, q)
        configuration = arm.to_pinocchio(q)
        pin.forwardKinematics(model, data, configuration, k.null_vector, k.curvature)
        acceleration = pin.getFrameClassicalAcceleration(model, data, arm.tip_frame_id, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(acceleration.vector, 0.0, atol=1e-10)
        np.testing.assert_allclose(arm.jacobian(q) @ k.null_vector, 0.0, atol=1e-12)
        tau = pin.rnea(model, data, configuration, k.null_vector, k.curvature)
        np.testing.assert_allclose(k.sustaining_torque + k.torque_gravity, tau, atol=1e-9)


# -- one bad row must not sink, or misname, a batch -----------------------------------------------
def test_planar_singular_row_beyond_the_first_block_is_named_by_its_global_index():
    rng = np.random.default_rng(2)
    Q = rng.uniform(0.3, 2.5, (70_000, 3))  # q2, q3 in (0.3, 2.5): far from the straight-arm singularity
    bad = 65_536 + 1_234
    Q[bad] = [0.25, 0.0, 0.0]  # stretched out: singular
    with pytest.raises(SingularConfigurationError, match=rf"batch index {bad} at q = \[0.25, 0.0, 0.0\]"):
        kinetics_batch(ARM, Q)
    result = kinetics_batch(ARM, Q, on_singular="nan")
    assert len(result) == 70_000 and np.flatnonzero(result.singular).tolist() == [bad]
    assert np.all(np.isnan(result.null_vector[bad])) and np.isnan(result.speed_decay_rate[bad])
    assert result.slowed_direction[bad] == "" and result.singularity[bad] <= 1e-9
    np.testing.assert_array_equal(result.q[bad], Q[bad])
    good = np.delete(np.arange(70_000), bad)
    clean = kinetics_batch(ARM, Q[good])
    for name in ("null_vector", "sustaining_torque", "speed_decay_rate", "singularity"):
        np.testing.assert_array_equal(getattr(result, name)[good], getattr(clean, name))
    assert not np.isnan(result.speed_decay_rate[good]).any()


@pytest.mark.parametrize("path", ["capability", "general"])
def test_panda_singular_row_is_named_and_the_good_rows_come_back(path):
    from selfmotion.robots.catalog import load

    panda = load("panda").with_limits(effort=80.0)
    arm = panda if path == "capability" else GeneralPathOnly(panda)
    Q = urdf_configurations(panda, 6, seed=8)
    Q[4] = 0.0  # the zero configuration of the Panda is singular (rank 5), and outside joint 4's limits
    with pytest.warns(JointLimitWarning, match=r"row 4 of 6 .* panda_joint4 = 0 > upper -0.0698 rad"):
        with pytest.raises(SingularConfigurationError,
                           match=r"of panda at batch index 4 at q = \[0\.0, 0\.0, .*rank 5 < 6"):
            kinetics_batch(arm, Q)
    with pytest.warns(JointLimitWarning):
        result = kinetics_batch(arm, Q, on_singular="nan")
    assert result.singular.tolist() == [False, False, False, False, True, False]
    assert np.all(np.isnan(result.curvature[4])) and np.isnan(result.max_speed.overall[4])
    assert np.all(np.isfinite(result.curvature[[0, 1, 2, 3, 5]]))
    for i in (0, 1, 2, 3, 5):
        np.testing.assert_allclose(result.speed_decay_rate[i], kinetics(panda, Q[i]).speed_decay_rate, rtol=1e-8)
    with pytest.warns(JointLimitWarning):
        single = kinetics(arm, Q[4], on_singular="nan")
    assert np.isnan(single.speed_decay_rate) and single.singularity <= 1e-9 and single.slowed_direction == ""
    with pytest.warns(JointLimitWarning), pytest.raises(SingularConfigurationError):
        kinetics(arm, Q[4])


def test_on_singular_is_checked():
    with pytest.raises(InvalidInputError, match="on_singular"):
        kinetics_batch(ARM, CONFIGS, on_singular="skip")
    with pytest.raises(InvalidInputError, match="on_singular"):
        kinetics(ARM, CONFIGS[0], on_singular="skip")


def test_configurations_outside_the_joint_limits_warn_in_kinetics_and_simulate():
    import warnings

    from selfmotion import simulate
    from selfmotion.robots.catalog import load

    arm = paper_arm().with_limits(lower=[-3.0, -2.0, -2.0], upper=[3.0, 2.0, 2.0])
    inside, outside = np.array([0.3, 1.0, 1.2]), np.array([0.3, 2.5, 1.2])
    with warnings.catch_warnings():
        warnings.simplefilter("error", JointLimitWarning)
        kinetics(arm, inside)
        kinetics_batch(arm, np.stack([inside, inside]))
    with pytest.warns(JointLimitWarning, match=r"kinetics\(\): q is outside .* joint2 = 2.5 > upper 2 rad"):
        kinetics(arm, outside)
    with pytest.warns(JointLimitWarning, match=r"row 1 of 3 \(1 rows outside\)"):
        kinetics_batch(arm, np.stack([inside, outside, inside]))
    with pytest.warns(JointLimitWarning, match=r"simulate\(\) start q0"):
        simulate(arm, outside, np.zeros(3), duration=0.01, samples=3)
    with warnings.catch_warnings():  # the opt-in refusal
        warnings.simplefilter("error", JointLimitWarning)
        with pytest.raises(JointLimitWarning):
            kinetics(arm, outside)
    panda = load("panda")
    with pytest.warns(JointLimitWarning, match="panda_joint1 = 3 > upper 2.8973 rad"):
        kinetics(panda, np.array([3.0, 0.1, 0.1, -1.5, 0.1, 1.5, 0.3]))


def test_a_batch_built_without_a_singular_mask_has_none_singular():
    from dataclasses import fields

    from selfmotion.pointwise import KineticsBatch

    batch = kinetics_batch(ARM, CONFIGS[:4])
    rebuilt = KineticsBatch(**{f.name: getattr(batch, f.name) for f in fields(KineticsBatch) if f.name != "singular"})
    assert rebuilt.singular.dtype == bool and rebuilt.singular.tolist() == [False] * 4
    assert "singular" in batch.to_dict() and "singular" not in batch.at(0).to_dict()


def test_a_robot_name_or_a_huge_angle_is_a_clear_error_not_an_attribute_error():
    """Issue 14.5: ``kinetics("planar3", q)`` raised AttributeError; ``q = 1e308`` a LinAlgError."""
    import selfmotion as sm
    from selfmotion.errors import InvalidInputError, RedundancyError

    with pytest.raises(InvalidInputError, match=r"pass sm.load\('planar3'\)"):
        sm.kinetics("planar3", [0.3, -1.2, 1.5])
    with pytest.raises(InvalidInputError, match=r"pass sm.load\('planar3'\)"):
        sm.kinetics_batch("planar3", [[0.3, -1.2, 1.5]])
    with pytest.raises(InvalidInputError, match="modulo 2 pi"):
        sm.kinetics(sm.load("planar3"), [1e308, 0.0, 0.0])
    with pytest.raises(RedundancyError) as info:  # r = 0: no r > 1 hint
        sm.kinetics(sm.load("planar2"), [0.3, 1.0])
    assert "r > 1" not in str(info.value) and "no self-motion" in str(info.value)
    with pytest.raises(RedundancyError, match="directional_kinetics"):
        sm.kinetics(sm.load("planar4"), [0.3, -1.2, 1.5, 0.2])


def test_kinetics_takes_one_configuration_and_warns_for_a_stack():
    """One result type per function: kinetics() -> Kinetics, kinetics_batch() -> KineticsBatch."""
    from selfmotion.pointwise import Kinetics, KineticsBatch

    arm = paper_arm()
    assert type(kinetics(arm, CONFIGS[0])) is Kinetics
    with pytest.warns(DeprecationWarning, match=r"kinetics\(\) of a stack .* is kinetics_batch\(\)"):
        old = kinetics(arm, CONFIGS[:4])
    new = kinetics_batch(arm, CONFIGS[:4])
    assert type(old) is KineticsBatch and type(new) is KineticsBatch
    np.testing.assert_array_equal(old.sustaining_torque, new.sustaining_torque)

"""The closed-form PlanarArm against Pinocchio (same arm, from planar_urdf) and against finite differences."""

from __future__ import annotations

import numpy as np
import pytest
from helpers import numerical_jacobian
from hypothesis import given, settings
from hypothesis import strategies as st

from selfmotion.errors import InvalidInputError
from selfmotion.robots.planar import PlanarArm, paper_arm
from selfmotion.robots.planar_urdf import DEFAULT_EFFORT, planar_urdf
from selfmotion.robots.urdf import UrdfArm

TOL = 1e-10


@st.composite
def arms_and_states(draw: st.DrawFn, gravity: bool) -> tuple[PlanarArm, np.ndarray, np.ndarray, np.ndarray]:
    """A random planar arm (2 to 7 links, random geometry and mass) and a random state (q, qd, qdd)."""
    n = draw(st.integers(2, 7))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    lengths = rng.uniform(0.2, 1.5, n)
    arm = PlanarArm(
        lengths=lengths,
        masses=rng.uniform(0.5, 12.0, n),
        com=lengths * rng.uniform(0.1, 0.9, n),
        inertias=rng.uniform(0.01, 1.0, n),
        gravity=rng.uniform(1.0, 12.0) if gravity else 0.0,
    )
    return arm, rng.uniform(-4.0, 4.0, n), rng.normal(size=n) * 2.0, rng.normal(size=n) * 3.0


def pinocchio_twin(arm: PlanarArm, task: str = "position", joint_type: str = "revolute") -> UrdfArm:
    """The same arm through URDF + Pinocchio, gravity along -y like the closed form."""
    return UrdfArm.from_xml(planar_urdf(arm, joint_type), tip="tip", task=task,
                            gravity=(0.0, -arm.gravity_acceleration, 0.0))


@pytest.mark.parametrize("gravity", [False, True], ids=["no-gravity", "gravity"])
@settings(max_examples=30, deadline=None)
@given(data=st.data())
def test_planar_arm_equals_pinocchio_model(gravity: bool, data: st.DataObject) -> None:
    arm, q, qd, _ = data.draw(arms_and_states(gravity))
    twin = pinocchio_twin(arm)
    assert twin.n == arm.n and twin.tip_frame == "tip"
    position = twin.task(q)
    np.testing.assert_allclose(position[:2], arm.task(q), rtol=0, atol=TOL)
    assert abs(position[2]) <= TOL
    J = twin.jacobian(q)
    np.testing.assert_allclose(J[:2], arm.jacobian(q), rtol=0, atol=TOL)
    np.testing.assert_allclose(J[2], 0.0, atol=TOL)
    bias = twin.bias_acceleration(q, qd)
    np.testing.assert_allclose(bias[:2], arm.bias_acceleration(q, qd), rtol=0, atol=TOL)
    np.testing.assert_allclose(twin.inertia(q), arm.inertia(q), rtol=0, atol=TOL)
    np.testing.assert_allclose(twin.coriolis(q, qd), arm.coriolis(q, qd), rtol=0, atol=TOL)
    np.testing.assert_allclose(twin.gravity(q), arm.gravity(q), rtol=0, atol=TOL * max(1.0, arm.masses.sum()))
    if not gravity:
        np.testing.assert_array_equal(arm.gravity(q), 0.0)


@settings(max_examples=10, deadline=None)
@given(data=st.data())
def test_planar_pose_task_adds_the_z_rotation(data: st.DataObject) -> None:
    """For the 6D pose the angular rows are (0, 0, 1, ..., 1): every joint turns the tip about z."""
    arm, q, qd, _ = data.draw(arms_and_states(False))
    twin = pinocchio_twin(arm, task="pose")
    J = twin.jacobian(q)
    assert J.shape == (6, arm.n)
    np.testing.assert_allclose(J[:2], arm.jacobian(q), atol=TOL)
    np.testing.assert_allclose(J[2:5], 0.0, atol=TOL)
    np.testing.assert_allclose(J[5], 1.0, atol=TOL)
    placement = twin.task(q)
    angle = np.sum(q)
    np.testing.assert_allclose(placement[:2, :2], [[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]],
                               atol=TOL)
    bias = twin.bias_acceleration(q, qd)
    np.testing.assert_allclose(bias[:2], arm.bias_acceleration(q, qd), atol=TOL)
    np.testing.assert_allclose(bias[2:], 0.0, atol=TOL)  # the tip's angular velocity sum(qd) is along a fixed axis


@settings(max_examples=10, deadline=None)
@given(data=st.data())
def test_continuous_joints_match_revolute_ones(data: st.DataObject) -> None:
    """Continuous joints (cos/sin inside Pinocchio) look like plain angles, with the same results."""
    arm, q, qd, qdd = data.draw(arms_and_states(True))
    revolute = pinocchio_twin(arm)
    continuous = pinocchio_twin(arm, joint_type="continuous")
    assert continuous.n == arm.n and continuous.model.nq == 2 * arm.n and continuous.model.nv == arm.n
    assert continuous.continuous.all() and continuous.revolute.all() and not revolute.continuous.any()
    assert continuous.limits.lower is None and continuous.limits.upper is None
    for method, args in [("task", (q,)), ("jacobian", (q,)), ("bias_acceleration", (q, qd)), ("inertia", (q,)),
                         ("coriolis", (q, qd)), ("gravity", (q,)), ("coriolis_matrix", (q, qd)),
                         ("rnea", (q, qd, qdd))]:
        np.testing.assert_allclose(getattr(continuous, method)(*args), getattr(revolute, method)(*args),
                                   rtol=0, atol=1e-10, err_msg=method)
    configuration = continuous.to_pinocchio(q)
    np.testing.assert_allclose(configuration[0::2] ** 2 + configuration[1::2] ** 2, 1.0)
    np.testing.assert_allclose(np.cos(continuous.from_pinocchio(configuration) - q), 1.0, atol=1e-12)


# -- finite differences ---------------------------------------------------------------------


def christoffel_coriolis(inertia, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
    """``c_i = sum_jk (dH_ij/dq_k - 1/2 dH_jk/dq_i) qd_j qd_k`` from finite differences of ``H``."""
    dH = numerical_jacobian(inertia, q)  # dH[i, j, k] = dH_ij / dq_k
    return np.einsum("ijk,j,k->i", dH, qd, qd) - 0.5 * np.einsum("jki,j,k->i", dH, qd, qd)


@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_planar_derivatives_by_finite_differences(data: st.DataObject) -> None:
    arm, q, qd, qdd = data.draw(arms_and_states(True))
    np.testing.assert_allclose(arm.jacobian(q), numerical_jacobian(arm.task, q), atol=1e-8)
    # d/dt (J(q(t)) qd(t)) along q(t) = q + t qd + t^2 qdd / 2 is J qdd + Jdot qd.
    step = 1e-5

    def tip_velocity(t: float) -> np.ndarray:
        return arm.jacobian(q + t * qd + 0.5 * t**2 * qdd) @ (qd + t * qdd)

    derivative = (tip_velocity(step) - tip_velocity(-step)) / (2 * step)
    np.testing.assert_allclose(arm.jacobian(q) @ qdd + arm.bias_acceleration(q, qd), derivative, atol=1e-6)
    scale = np.abs(arm.inertia(q)).max() * max(1.0, qd @ qd)
    np.testing.assert_allclose(arm.coriolis(q, qd), christoffel_coriolis(arm.inertia, q, qd), atol=1e-7 * scale)
    C = arm.coriolis_matrix(q, qd)
    np.testing.assert_allclose(C @ qd, arm.coriolis(q, qd), atol=1e-10 * scale)
    H_dot = numerical_jacobian(arm.inertia, q) @ qd
    skew = H_dot - 2 * C
    np.testing.assert_allclose(skew, -skew.T, atol=1e-7 * scale)


def test_planar_gravity_is_the_gradient_of_potential_energy() -> None:
    """``g = dV/dq`` with ``V = g0 sum_i m_i y_i`` (y of each centre of mass)."""
    arm = PlanarArm([1.0, 0.7, 0.4], [3.0, 2.0, 1.0], com=[0.3, 0.4, 0.1], gravity=9.81)

    def potential(q: np.ndarray) -> float:
        theta = np.cumsum(q)
        joints_y = np.concatenate([[0.0], np.cumsum(arm.lengths * np.sin(theta))[:-1]])
        return float(9.81 * np.sum(arm.masses * (joints_y + arm.com * np.sin(theta))))

    q = np.array([0.3, -1.1, 2.0])
    np.testing.assert_allclose(arm.gravity(q), numerical_jacobian(potential, q), atol=1e-7)


# -- the URDF text -------------------------------------------------------------------------
def test_planar_urdf_carries_limits_through() -> None:
    arm = paper_arm().with_limits(lower=[-1.0, -2.0, -3.0], upper=[1.0, 2.0, 3.0], velocity=2.5, effort=[40, 30, 20])
    twin = pinocchio_twin(arm)
    np.testing.assert_array_equal(twin.limits.lower, [-1.0, -2.0, -3.0])
    np.testing.assert_array_equal(twin.limits.upper, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(twin.limits.velocity, [2.5, 2.5, 2.5])
    np.testing.assert_array_equal(twin.limits.effort, [40.0, 30.0, 20.0])
    assert twin.joint_names == arm.joint_names and twin.name == "planar3"
    unlimited = pinocchio_twin(paper_arm())
    np.testing.assert_array_equal(unlimited.limits.effort, DEFAULT_EFFORT)


def test_planar_urdf_rejects_bad_arguments() -> None:
    with pytest.raises(InvalidInputError, match="PlanarArm"):
        planar_urdf("planar3")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="joint_type"):
        planar_urdf(paper_arm(), joint_type="prismatic")  # type: ignore[arg-type]


def test_dataclasses_replace_rebuilds_the_closed_form() -> None:
    import dataclasses

    arm = PlanarArm([1.0, 0.8, 0.6], [10.0, 8.0, 6.0], gravity=9.81, name="three")
    q, qd = np.array([0.3, -0.7, 1.1]), np.array([0.4, -0.2, 0.9])
    heavier = dataclasses.replace(arm, masses=np.array([20.0, 8.0, 6.0]))
    # Built by the constructor: the derived matrices follow the new masses (an independent arm agrees).
    same = PlanarArm([1.0, 0.8, 0.6], [20.0, 8.0, 6.0], com=arm.com, inertias=arm.inertias, gravity=9.81)
    for method in ("inertia", "gravity"):
        np.testing.assert_allclose(getattr(heavier, method)(q), getattr(same, method)(q), rtol=0, atol=TOL)
    np.testing.assert_allclose(heavier.coriolis(q, qd), same.coriolis(q, qd), rtol=0, atol=TOL)
    assert not np.allclose(heavier.inertia(q), arm.inertia(q))
    np.testing.assert_array_equal(heavier.inertias, arm.inertias)  # only the named field changes
    assert heavier.name == "three" and heavier.gravity_acceleration == 9.81
    flat = dataclasses.replace(arm, gravity_acceleration=0.0)
    assert flat.gravity_acceleration == 0.0 and np.all(flat.gravity(q) == 0.0)
    with pytest.raises(InvalidInputError, match="link lengths must be positive"):
        dataclasses.replace(arm, lengths=np.array([1.0, -1.0, 1.0]))
    with pytest.raises(InvalidInputError, match="not both"):
        PlanarArm([1.0], [1.0], gravity=1.0, gravity_acceleration=2.0)


def test_with_limits_and_with_gravity_change_only_what_they_name() -> None:
    arm = paper_arm().with_limits(effort=[300.0, 200.0, 100.0], lower=-2.0)
    assert arm.limits.velocity is None and arm.limits.upper is None
    np.testing.assert_array_equal(arm.limits.lower, [-2.0] * 3)
    faster = arm.with_limits(velocity=3.0)
    np.testing.assert_array_equal(faster.limits.effort, [300.0, 200.0, 100.0])  # None keeps a field
    np.testing.assert_array_equal(faster.limits.velocity, [3.0] * 3)
    heavy = faster.with_gravity(9.81)
    assert heavy.gravity_acceleration == 9.81 and heavy.limits is faster.limits
    assert abs(heavy.gravity(np.zeros(3))[0]) > 0
    with pytest.raises(InvalidInputError, match="3 values"):
        arm.with_limits(effort=[1.0, 2.0])
    with pytest.raises(InvalidInputError, match="must not exceed"):
        arm.with_limits(upper=-3.0)


def test_the_closed_form_returns_singular_rows_as_nan_and_flags_them() -> None:
    """The capability never raises for a singular row: kinetics() decides (tests/pointwise/test_evaluate.py)."""
    from selfmotion.pointwise.planar import planar3_kinetics

    arm = paper_arm()
    q = np.array([[0.3, 0.5, 0.7], [1.0, 0.0, 0.0], [-0.4, 1.1, -0.6]])  # row 1: stretched out, singular
    batch = planar3_kinetics(arm, q)
    assert batch.singular.tolist() == [False, True, False]
    assert np.all(np.isnan(batch.curvature[1])) and np.isnan(batch.indicator[1]) and batch.slowed_direction[1] == ""
    assert batch.singularity[1] <= 1e-9 and np.array_equal(batch.q, q)
    alone = planar3_kinetics(arm, q[[0, 2]])
    for name in ("null_vector", "curvature", "sustaining_torque", "speed_decay_rate", "singularity"):
        np.testing.assert_array_equal(getattr(batch, name)[[0, 2]], getattr(alone, name))

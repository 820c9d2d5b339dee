"""UrdfArm: derivatives against finite differences, locking, conventions, pickling and bad input."""

from __future__ import annotations

import pickle
import re
import warnings

import numpy as np
import pinocchio as pin
import pytest
from helpers import numerical_jacobian
from hypothesis import given, settings
from hypothesis import strategies as st

from selfmotion.errors import InvalidInputError, UnknownFrameError, UrdfError
from selfmotion.kinematics.linalg import pseudoinverse
from selfmotion.robots.base import inverse_dynamics
from selfmotion.robots.catalog import load, urdf_path
from selfmotion.robots.planar import PlanarArm, paper_arm
from selfmotion.robots.planar_urdf import planar_urdf
from selfmotion.errors import JointLimitWarning, UrdfWarning
from selfmotion.robots.urdf import UrdfArm


@pytest.fixture(scope="module")
def panda() -> UrdfArm:
    return load("panda")


@pytest.fixture(scope="module")
def pr2() -> UrdfArm:
    return load("pr2")  # two continuous joints


def in_limits(arm: UrdfArm, rng: np.random.Generator, margin: float = 0.05) -> np.ndarray:
    """A random configuration inside the position limits (+-pi where a joint has none)."""
    lower = np.full(arm.n, -np.inf) if arm.limits.lower is None else arm.limits.lower
    upper = np.full(arm.n, np.inf) if arm.limits.upper is None else arm.limits.upper
    lower, upper = np.where(np.isfinite(lower), lower, -np.pi), np.where(np.isfinite(upper), upper, np.pi)
    span = upper - lower
    return rng.uniform(lower + margin * span, upper - margin * span)




def numerical_pose_jacobian(arm: UrdfArm, q: np.ndarray, step: float = 1e-6) -> np.ndarray:
    """World-frame [v; w] columns from placements: w from log3(R(q + h e_k) R(q - h e_k)^T) / 2h."""
    columns = []
    for k in range(q.size):
        dq = np.zeros_like(q)
        dq[k] = step
        ahead, behind = arm.task(q + dq), arm.task(q - dq)
        linear = (ahead[:3, 3] - behind[:3, 3]) / (2 * step)
        angular = pin.log3(ahead[:3, :3] @ behind[:3, :3].T) / (2 * step)
        columns.append(np.concatenate([linear, angular]))
    return np.stack(columns, axis=-1)


seeds = st.integers(0, 2**32 - 1)


# -- kinematics -----------------------------------------------------------------------------
@settings(max_examples=20, deadline=None)
@given(seed=seeds)
def test_jacobian_is_the_derivative_of_the_pose(panda: UrdfArm, seed: int) -> None:
    q = in_limits(panda, np.random.default_rng(seed))
    np.testing.assert_allclose(panda.jacobian(q), numerical_pose_jacobian(panda, q), atol=1e-8)
    position = load("panda", task="position")
    np.testing.assert_allclose(position.jacobian(q), numerical_jacobian(position.task, q), atol=1e-8)
    np.testing.assert_allclose(position.jacobian(q), panda.jacobian(q)[:3], atol=0)


@pytest.mark.parametrize("task", ["pose", "position"])
@settings(max_examples=20, deadline=None)
@given(seed=seeds)
def test_bias_acceleration_is_the_classical_jdot_qd(panda: UrdfArm, task: str, seed: int) -> None:
    """d/dt (J(q(t)) qd(t)) = J qdd + Jdot qd along q(t) = q + t qd + t^2 qdd / 2."""
    arm = panda if task == "pose" else load("panda", task="position")
    rng = np.random.default_rng(seed)
    q, qd, qdd = in_limits(arm, rng), rng.normal(size=7), rng.normal(size=7)
    step = 1e-5

    def task_velocity(t: float) -> np.ndarray:
        return arm.jacobian(q + t * qd + 0.5 * t**2 * qdd) @ (qd + t * qdd)

    derivative = (task_velocity(step) - task_velocity(-step)) / (2 * step)
    np.testing.assert_allclose(arm.jacobian(q) @ qdd + arm.bias_acceleration(q, qd), derivative, atol=1e-7)


def test_pose_jacobian_is_local_world_aligned(panda: UrdfArm) -> None:
    """Independent of Pinocchio's frame options: a joint's angular column is its axis in world axes."""
    q = in_limits(panda, np.random.default_rng(3))
    J = panda.jacobian(q)
    model, data = panda.model, panda.model.createData()
    pin.forwardKinematics(model, data, q)
    for k in range(panda.n):
        axis = data.oMi[k + 1].rotation[:, 2]  # Panda joints turn about their local z
        np.testing.assert_allclose(J[3:, k], axis, atol=1e-12)
        lever = pin.updateFramePlacement(model, data, panda.tip_frame_id).translation - data.oMi[k + 1].translation
        np.testing.assert_allclose(J[:3, k], np.cross(axis, lever), atol=1e-12)


@pytest.mark.parametrize("task", ["pose", "position"])
def test_newton_steps_on_the_task_error_converge(panda: UrdfArm, task: str) -> None:
    arm = panda if task == "pose" else load("panda", task="position")
    rng = np.random.default_rng(11)
    goal = in_limits(arm, rng, margin=0.2)
    target = arm.task(goal)
    np.testing.assert_allclose(arm.task_error(goal, target), 0.0, atol=1e-12)
    q = goal + rng.normal(scale=0.15, size=7)
    errors = []
    for _ in range(8):
        error = arm.task_error(q, target)
        errors.append(np.linalg.norm(error))
        q = q + pseudoinverse(arm.jacobian(q)) @ error
    assert errors[-1] < 1e-12 < errors[0]
    assert errors[3] < 1e-2 * errors[1]  # quadratic convergence: the error's frame matches the Jacobian's


def test_task_error_moves_like_the_jacobian(panda: UrdfArm) -> None:
    """At the target, ``e(q + dq) = -J dq + O(|dq|^2)``: the error is expressed in the Jacobian's axes.

    (Away from the target the rotation error's derivative is ``-J_l^-1(e) w``, not ``-w``: only the
    Newton fixed point needs the two to agree.) A LOCAL instead of world-aligned error would fail this.
    """
    rng = np.random.default_rng(5)
    q = in_limits(panda, rng)
    placement = panda.task(q)
    target = pin.SE3(placement[:3, :3], placement[:3, 3])  # pinocchio.SE3 targets are accepted too
    direction = rng.normal(size=7)
    residuals = []
    for size in (1e-3, 1e-4):
        dq = size * direction
        residuals.append(np.linalg.norm(panda.task_error(q + dq, target) + panda.jacobian(q) @ dq))
    assert residuals[1] < 0.02 * residuals[0]  # second order: shrinks 100x for a 10x smaller step
    assert residuals[0] < 1e-2 * np.linalg.norm(panda.jacobian(q) @ (1e-3 * direction))


# -- dynamics -------------------------------------------------------------------------------
@settings(max_examples=15, deadline=None)
@given(seed=seeds)
def test_dynamics_identities(panda: UrdfArm, seed: int) -> None:
    rng = np.random.default_rng(seed)
    q, qd, qdd = in_limits(panda, rng), rng.normal(size=7), rng.normal(size=7)
    H = panda.inertia(q)
    np.testing.assert_array_equal(H, H.T)
    assert np.linalg.eigvalsh(H).min() > 0
    tau = panda.rnea(q, qd, qdd)
    np.testing.assert_allclose(tau, H @ qdd + panda.coriolis(q, qd) + panda.gravity(q), atol=1e-10)
    np.testing.assert_allclose(inverse_dynamics(panda, q, qd, qdd), tau, atol=1e-10)
    # c from the Christoffel symbols of H (finite differences of H).
    dH = numerical_jacobian(panda.inertia, q)
    christoffel = np.einsum("ijk,j,k->i", dH, qd, qd) - 0.5 * np.einsum("jki,j,k->i", dH, qd, qd)
    np.testing.assert_allclose(panda.coriolis(q, qd), christoffel, atol=1e-7)
    np.testing.assert_allclose(panda.coriolis(q, 2.0 * qd), 4.0 * panda.coriolis(q, qd), atol=1e-10)  # quadratic (8)
    C = panda.coriolis_matrix(q, qd)
    np.testing.assert_allclose(C @ qd, panda.coriolis(q, qd), atol=1e-10)
    skew = dH @ qd - 2.0 * C
    np.testing.assert_allclose(skew, -skew.T, atol=1e-7)


def test_gravity_is_the_gradient_of_potential_energy(panda: UrdfArm) -> None:
    q = in_limits(panda, np.random.default_rng(2))
    model, data = panda.model, panda.model.createData()
    potential = numerical_jacobian(lambda x: pin.computePotentialEnergy(model, data, x), q)
    np.testing.assert_allclose(panda.gravity(q), potential, atol=1e-7)
    assert np.linalg.norm(panda.gravity(q)) > 1.0


def test_gravity_option_and_with_gravity(panda: UrdfArm) -> None:
    q = in_limits(panda, np.random.default_rng(4))
    np.testing.assert_array_equal(panda.gravity_vector, [0.0, 0.0, -9.81])
    weightless = load("panda", gravity=[0.0, 0.0, 0.0])
    np.testing.assert_allclose(weightless.gravity(q), 0.0, atol=1e-14)
    np.testing.assert_allclose(weightless.inertia(q), panda.inertia(q), atol=0)
    doubled = panda.with_gravity(2 * 9.81)
    np.testing.assert_allclose(doubled.gravity(q), 2.0 * panda.gravity(q), atol=1e-12)
    np.testing.assert_allclose(doubled.coriolis(q, np.ones(7)), panda.coriolis(q, np.ones(7)), atol=1e-12)
    np.testing.assert_array_equal(panda.gravity_vector, [0.0, 0.0, -9.81])  # the original is untouched


# -- locking and continuous joints -------------------------------------------------------
def test_locked_fingers_keep_their_mass(panda: UrdfArm) -> None:
    full = pin.buildModelFromUrdf(str(urdf_path("panda")))
    assert full.nv == 9 and panda.n == 7
    assert panda.locked_joint_names == ("panda_finger_joint1", "panda_finger_joint2")
    total = sum(body.mass for body in full.inertias)
    assert sum(body.mass for body in panda.model.inertias) == pytest.approx(total, rel=1e-12)
    # The locked fingers still load the arm: H equals the arm block of the full model's H (fingers at 0).
    q = in_limits(panda, np.random.default_rng(8))
    full_H = pin.crba(full, full.createData(), np.concatenate([q, [0.0, 0.0]]))
    np.testing.assert_allclose(panda.inertia(q), full_H[:7, :7], atol=1e-12)
    light = UrdfArm(urdf_path("panda"), tip="panda_link7")  # fingers and hand off the chain...
    assert light.n == 7 and sum(b.mass for b in light.model.inertias) == pytest.approx(total, rel=1e-12)


def test_default_tip_and_chain(panda: UrdfArm) -> None:
    with pytest.warns(UrdfWarning, match=r"no tip given: chose 'panda_hand_tcp', the deepest of the 4 links .*"
                                         r"panda_joint7; the others: panda_link7, panda_link8, panda_hand"):
        default = UrdfArm(urdf_path("panda"))
    assert default.tip_frame == "panda_hand_tcp" and default.joint_names == panda.joint_names
    assert default.name == "panda" and default.n == 7 and default.m == 6
    # The left finger's joint is mimicked by the right one's: moving one alone would break the coupling.
    with pytest.raises(UrdfError, match="'panda_finger_joint2' mimics 'panda_finger_joint1'"):
        UrdfArm(urdf_path("panda"), tip="panda_leftfinger")
    torso = load("pr2")
    assert "torso_lift_joint" in torso.locked_joint_names and "torso_lift_joint" not in torso.joint_names


def test_continuous_joints_are_plain_angles(pr2: UrdfArm) -> None:
    assert pr2.n == 7 and pr2.model.nq == 9 and int(pr2.continuous.sum()) == 2
    rng = np.random.default_rng(6)
    q = in_limits(pr2, rng)
    q_turned = q + 2 * np.pi * pr2.continuous  # a full turn of the continuous joints changes nothing
    np.testing.assert_allclose(pr2.inertia(q_turned), pr2.inertia(q), atol=1e-10)
    assert np.isinf(pr2.limits.lower[pr2.continuous]).all() and np.isfinite(pr2.limits.lower[~pr2.continuous]).all()
    np.testing.assert_allclose(pr2.jacobian(q), numerical_pose_jacobian(pr2, q), atol=1e-8)
    configuration = pr2.to_pinocchio(q)
    np.testing.assert_allclose(pin.crba(pr2.model, pr2.model.createData(), configuration), pr2.inertia(q), atol=0)
    np.testing.assert_allclose(np.cos(pr2.from_pinocchio(configuration) - q), 1.0, atol=1e-12)


def test_limits_come_from_the_urdf(panda: UrdfArm) -> None:
    np.testing.assert_array_equal(panda.limits.upper, [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973])
    np.testing.assert_array_equal(panda.limits.effort, [87, 87, 87, 87, 12, 12, 12])
    np.testing.assert_array_equal(panda.limits.velocity, [2.175] * 4 + [2.61] * 3)
    limited = panda.with_limits(effort=10.0)
    np.testing.assert_array_equal(limited.limits.effort, 10.0)
    np.testing.assert_array_equal(limited.limits.upper, panda.limits.upper)
    np.testing.assert_array_equal(panda.limits.effort[0], 87.0)
    with pytest.raises(InvalidInputError):
        panda.with_limits(effort=[1.0, 2.0])


def test_pickle_round_trip(panda: UrdfArm) -> None:
    arm = panda.with_limits(effort=5.0).with_gravity([0.0, 1.0, 0.0])
    clone = pickle.loads(pickle.dumps(arm))
    q, qd = in_limits(arm, np.random.default_rng(9)), np.ones(7)
    for method, args in [("task", (q,)), ("jacobian", (q,)), ("inertia", (q,)), ("coriolis", (q, qd)),
                         ("gravity", (q,)), ("bias_acceleration", (q, qd))]:
        np.testing.assert_array_equal(getattr(clone, method)(*args), getattr(arm, method)(*args))
    np.testing.assert_array_equal(clone.limits.effort, 5.0)
    assert (clone.name, clone.tip_frame, clone.joint_names) == (arm.name, arm.tip_frame, arm.joint_names)


# -- bad input --------------------------------------------------------------------------------
def test_bad_vectors_are_rejected(panda: UrdfArm) -> None:
    q = np.zeros(7)
    with pytest.raises(InvalidInputError, match="7"):
        panda.inertia(np.zeros(6))
    with pytest.raises(InvalidInputError, match="NaN"):
        panda.jacobian(np.full(7, np.nan))
    with pytest.raises(InvalidInputError, match="qd"):
        panda.coriolis(q, [0.0, 0.0, np.inf, 0.0, 0.0, 0.0, 0.0])
    with pytest.raises(InvalidInputError):
        panda.gravity(np.zeros((2, 7)))
    with pytest.raises(InvalidInputError, match="4x4"):
        panda.task_error(q, np.eye(3))
    with pytest.raises(InvalidInputError, match="rotation"):
        panda.task_error(q, np.diag([1.0, 1.0, -1.0, 1.0]))
    np.testing.assert_allclose(panda.inertia([0.0] * 7), panda.inertia(q))  # lists are fine


def test_unreadable_or_malformed_urdf(tmp_path) -> None:
    with pytest.raises(UrdfError, match="not found"):
        UrdfArm(tmp_path / "missing.urdf")
    with pytest.raises(UrdfError, match="directory"):
        UrdfArm(tmp_path)
    broken = tmp_path / "broken.urdf"
    broken.write_text('<robot name="x"><link name="a"></robot>')
    with pytest.raises(UrdfError, match="well-formed"):
        UrdfArm(broken)
    with pytest.raises(UrdfError, match="<robot>"):
        UrdfArm.from_xml("<sdf/>")
    rejected = planar_urdf(paper_arm()).replace('<limit lower="-6.283185307179586"', "<nolimit ", 1)
    with pytest.raises(UrdfError, match="does not specify limits"):  # urdfdom's own message, captured
        UrdfArm.from_xml(rejected)


def test_arms_without_dynamics_or_joints_are_refused() -> None:
    massless = PlanarArm([1.0, 1.0, 1.0], [0.0, 0.0, 0.0], inertias=[0.0, 0.0, 0.0])
    with pytest.raises(UrdfError, match="total mass"):
        UrdfArm.from_xml(planar_urdf(massless), tip="tip")
    with pytest.raises(UrdfError, match="no movable joints"):
        UrdfArm.from_xml('<robot name="rock"><link name="base"/></robot>')
    with pytest.raises(UrdfError, match="fixed to the base"):
        UrdfArm.from_xml(planar_urdf(paper_arm()), tip="base")
    with pytest.raises(UrdfError, match="locked"):
        UrdfArm.from_xml(planar_urdf(PlanarArm([1.0], [1.0])), tip="tip", locked_joints={"joint1": 0.0})


def test_unknown_tip_or_joint_or_task() -> None:
    with pytest.raises(UnknownFrameError, match="panda_hand") as caught:
        UrdfArm(urdf_path("panda"), tip="panda_hnd")
    assert "Did you mean" in str(caught.value) and "panda_link0" in str(caught.value)
    with pytest.raises(InvalidInputError, match="unknown joint 'elbow'"):
        UrdfArm(urdf_path("panda"), tip="panda_hand_tcp", locked_joints={"elbow": 0.0})
    with pytest.raises(InvalidInputError, match="task"):
        UrdfArm(urdf_path("panda"), task="orientation")  # type: ignore[arg-type]
    with pytest.raises(UrdfError, match="branches at the base"):
        UrdfArm(urdf_path("baxter"))  # head and two arms: no default tip


def test_quality_warnings_name_the_culprits() -> None:
    text = planar_urdf(paper_arm())
    no_effort = text.replace('effort="10000.0"', 'effort="0"', 2)
    with pytest.warns(UrdfWarning, match=r"joint\(s\) joint1, joint2 have no \(or zero\) effort limit"):
        arm = UrdfArm.from_xml(no_effort, tip="tip")
    assert np.isinf(arm.limits.effort[:2]).all() and arm.limits.effort[2] == 10000.0
    indefinite = re.sub(r'izz="[^"]*"', 'izz="-0.5"', text, count=1)
    with pytest.warns(UrdfWarning, match="link1 is not positive definite"):
        UrdfArm.from_xml(indefinite, tip="tip")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        UrdfArm.from_xml(text, tip="tip")  # a clean URDF loads silently


# -- mimic joints, default tips, prismatic units ----------------------------------------------------
AXES = {"z": "0 0 1", "y": "0 1 0", "x": "1 0 0"}


def chain_urdf(joints: list[tuple[str, str]], mimic: dict[str, tuple[str, float, float]] | None = None,
               fingers: bool = False, tool: bool = False) -> str:
    """A serial chain l0 - j1 - l1 - ... - jn - ln of (type, axis) joints; optionally two prismatic fingers
    on ln (f2 mimicking f1 if ``mimic`` says so) and a fixed "tool" link on ln."""
    mimic = mimic or {}

    def link(name: str, mass: float) -> str:
        return (f'<link name="{name}"><inertial><origin xyz="0.02 0 0.12"/><mass value="{mass}"/>'
                '<inertia ixx="0.03" iyy="0.025" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>')

    def joint(name: str, kind: str, axis: str, parent: str, child: str, xyz: str) -> str:
        coupling = mimic.get(name)
        extra = (f'<mimic joint="{coupling[0]}" multiplier="{coupling[1]}" offset="{coupling[2]}"/>'
                 if coupling else "")
        limit = '<limit lower="-0.5" upper="0.5" effort="80" velocity="1"/>' if kind == "prismatic" else \
            '<limit lower="-2.5" upper="2.5" effort="80" velocity="2"/>'
        return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
                f'<origin xyz="{xyz}"/><axis xyz="{AXES[axis]}"/>{limit}{extra}</joint>')

    parts = [link("l0", 2.0)]
    for i, (kind, axis) in enumerate(joints, start=1):
        parts += [link(f"l{i}", 1.0 + 0.2 * i), joint(f"j{i}", kind, axis, f"l{i - 1}", f"l{i}", "0.05 0 0.3")]
    last = f"l{len(joints)}"
    if fingers:
        parts += [link("left", 0.1), joint("f1", "prismatic", "y", last, "left", "0 0.02 0.1"),
                  link("right", 0.1), joint("f2", "prismatic", "y", last, "right", "0 -0.02 0.1")]
    if tool:
        parts += ['<link name="tool"/>', f'<joint name="tool_joint" type="fixed"><parent link="{last}"/>'
                  '<child link="tool"/><origin xyz="0 0 0.1"/></joint>']
    return f'<robot name="chain">{"".join(parts)}</robot>'


SPATIAL = [("revolute", "z"), ("revolute", "y"), ("revolute", "y"), ("revolute", "x")]


def test_a_mimic_joint_on_the_arm_is_refused_not_decoupled() -> None:
    text = chain_urdf(SPATIAL, mimic={"j3": ("j2", 0.5, 0.1)})
    with pytest.raises(UrdfError, match=r"joint 'j3' mimics 'j2' \(j3 = 0.5 \* j2 \+ 0.1\).* lock both"):
        UrdfArm.from_xml(text, tip="l4", task="position")
    with pytest.raises(UrdfError, match="mimics"):  # the leader locked, the follower moving: refused too
        UrdfArm.from_xml(text, tip="l4", task="position", locked_joints={"j2": 0.2})
    both = UrdfArm.from_xml(text, tip="l4", task="position", locked_joints={"j2": 0.2, "j3": 0.2})
    assert both.joint_names == ("j1", "j4")
    plain = UrdfArm.from_xml(chain_urdf(SPATIAL), tip="l4", task="position")  # no <mimic>: 4 joints
    assert plain.n == 4


def test_locked_mimic_joints_keep_their_coupling() -> None:
    """Fingers off the chain are locked; the mimicking one at multiplier * leader + offset."""
    text = chain_urdf(SPATIAL, mimic={"f2": ("f1", -2.0, 0.05)}, fingers=True)
    coupled = UrdfArm.from_xml(text, tip="l4", locked_joints={"f1": 0.1})
    explicit = UrdfArm.from_xml(text, tip="l4", locked_joints={"f1": 0.1, "f2": -2.0 * 0.1 + 0.05})
    decoupled = UrdfArm.from_xml(text, tip="l4", locked_joints={"f1": 0.1, "f2": 0.0})
    q = np.array([0.3, -0.4, 0.8, 0.2])
    np.testing.assert_allclose(coupled.inertia(q), explicit.inertia(q), rtol=1e-14, atol=1e-15)
    assert np.abs(coupled.inertia(q) - decoupled.inertia(q)).max() > 1e-4
    # Continuous fingers (stored as cos, sin): coupled as angles.
    turning = re.sub(r'(<joint name="f[12]") type="prismatic"', r'\1 type="continuous"', text)
    turning = turning.replace('<origin xyz="0 0.02 0.1"/>', '<origin xyz="0.1 0.02 0.1"/>')
    coupled = UrdfArm.from_xml(turning, tip="l4", locked_joints={"f1": 0.7})
    explicit = UrdfArm.from_xml(turning, tip="l4", locked_joints={"f1": 0.7, "f2": -2.0 * 0.7 + 0.05})
    decoupled = UrdfArm.from_xml(turning, tip="l4", locked_joints={"f1": 0.7, "f2": 0.0})
    np.testing.assert_allclose(coupled.inertia(q), explicit.inertia(q), rtol=1e-14, atol=1e-15)
    assert np.abs(coupled.inertia(q) - decoupled.inertia(q)).max() > 1e-6


def test_a_default_tip_among_several_links_is_named() -> None:
    with pytest.warns(UrdfWarning, match=r"chose 'tool', the deepest of the 2 links .*\(j4; the others: l4\)"):
        arm = UrdfArm.from_xml(chain_urdf(SPATIAL, tool=True), task="position")
    assert arm.tip_frame == "tool"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert UrdfArm.from_xml(chain_urdf(SPATIAL), task="position").tip_frame == "l4"  # one link: no warning
        UrdfArm.from_xml(chain_urdf(SPATIAL, tool=True), task="position", tip="tool")  # named: no warning


def test_prismatic_joints_are_reported_in_metres(capsys, tmp_path) -> None:
    from selfmotion.cli import main
    from selfmotion.kinematics.joint_coordinates import effort_unit, position_unit

    text = chain_urdf([("revolute", "z"), ("revolute", "y"), ("prismatic", "z"), ("revolute", "y")])
    arm = UrdfArm.from_xml(text, task="position")
    assert arm.revolute.tolist() == [True, True, False, True]
    assert position_unit(arm) == "rad (m for prismatic j3)" and effort_unit(arm) == "N m (N for prismatic j3)"
    assert position_unit(paper_arm()) == "rad" and effort_unit(paper_arm()) == "N m"
    path = tmp_path / "slider.urdf"
    path.write_text(text)
    q = ["0.3", "0.7", "0.1", "-0.9"]
    assert main(["kinetics", "--robot", str(path), "--task", "position", "--q", *q]) == 0
    out = capsys.readouterr().out
    assert "(m for prismatic j3) (per unit speed squared)" in out
    assert "gravity torque g" in out and "N m (N for prismatic j3)" in out
    with pytest.warns(JointLimitWarning, match=r"j3 = 0.7 > upper 0.5 m"):
        from selfmotion import kinetics

        kinetics(arm, np.array([0.3, 0.7, 0.7, -0.9]))

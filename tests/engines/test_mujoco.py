"""The MuJoCo engine: its model equals Pinocchio's/the closed form (H and c + g), and the engines agree.

Agreement (THEORY.md, Figs. 6/7 of the paper, on the paper's arm; the Panda self-motion):
* from the Fig. 7 F point along -u torque minimization diverges in both engines at times within 2 %;
* from the E point the speed after 5 s agrees within 0.5 % in both directions;
* a Panda pseudoinverse self-motion at 1 rad/s for 3 s keeps the tip within 1e-4 m in MuJoCo.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import selfmotion
from selfmotion import trace
from selfmotion.engines.mujoco_model import build_mujoco_arm
from selfmotion.errors import InvalidInputError, UrdfError
from selfmotion.paper.points import choose_stable_point, choose_unstable_point
from selfmotion.paper.settings import PaperSettings
from selfmotion.robots.planar import paper_arm, uniform_planar_arm
from selfmotion.robots.urdf import UrdfArm
from selfmotion.simulation.run import initial_self_motion, simulate

ARM = paper_arm()
GAINS = (100.0, 20.0)  # task feedback (1/s^2, 1/s): corrects the drift of a sampled feedforward
PANDA_READY = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.fixture(scope="module")
def fig7_points():
    curve = trace(ARM, target=[2.0, 0.0])
    curve = curve[0] if isinstance(curve, list) else curve
    settings = PaperSettings()
    return (choose_stable_point(curve, 1.0, settings.stable_duration, settings.speed_cap),
            choose_unstable_point(curve, 1.0, settings))


def _mujoco_terms(built, q, qd):
    data = mujoco.MjData(built.model)
    data.qpos[built.qpos_index], data.qvel[built.dof_index] = q, qd
    mujoco.mj_forward(built.model, data)
    full = np.zeros((built.model.nv, built.model.nv))
    mujoco.mj_fullM(built.model, data, full)
    return full[np.ix_(built.dof_index, built.dof_index)], data.qfrc_bias[built.dof_index].copy()


@pytest.mark.parametrize("robot", ["planar3", "planar5-gravity", "panda", "xarm7", "pr2"])
def test_mujoco_mass_matrix_and_bias_equal_the_controllers_model(robot):
    if robot == "planar5-gravity":
        arm = uniform_planar_arm(5).with_gravity(9.81)
    else:
        arm = selfmotion.load(robot)
    built = build_mujoco_arm(arm, keep_damping=False)
    rng = np.random.default_rng(3)
    for _ in range(6):
        q, qd = rng.uniform(-np.pi, np.pi, arm.n), rng.normal(size=arm.n)
        H, bias = _mujoco_terms(built, q, qd)
        reference = arm.coriolis(q, qd) + arm.gravity(q)
        np.testing.assert_allclose(H, arm.inertia(q), rtol=0, atol=1e-10 * np.abs(arm.inertia(q)).max())
        np.testing.assert_allclose(bias, reference, rtol=0, atol=1e-10 * max(1.0, np.abs(reference).max()))
    assert "no limits, no contacts" in built.description and ", ".join(arm.joint_names) in built.description


def test_locked_joints_are_fixed_at_their_values():
    """A torso locked away from 0 moves the arm's base: MuJoCo must see the same gravity torques."""
    arm = selfmotion.load("pr2", locked_joints={"torso_lift_joint": 0.2})
    built = build_mujoco_arm(arm, keep_damping=False)
    q = np.full(arm.n, 0.3)
    H, bias = _mujoco_terms(built, q, np.zeros(arm.n))
    np.testing.assert_allclose(H, arm.inertia(q), atol=1e-10)
    np.testing.assert_allclose(bias, arm.gravity(q), atol=1e-9)


def test_urdf_damping_is_kept_unless_asked_not_to():
    panda = selfmotion.load("panda")
    assert np.all(build_mujoco_arm(panda).model.dof_damping > 0)
    assert np.all(build_mujoco_arm(panda, keep_damping=False).model.dof_damping == 0)


BAD_INERTIA = """<robot name="bad"><link name="base"/>
<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" effort="10" velocity="3"/></joint>
<link name="l1"><inertial><mass value="1"/><inertia ixx="1e-6" iyy="1e-6" izz="1" ixy="0" ixz="0" iyz="0"/>
<origin xyz="0.5 0 0"/></inertial></link>
<joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/><axis xyz="0 0 1"/>
<limit lower="-3" upper="3" effort="10" velocity="3"/></joint>
<link name="l2"><inertial><mass value="1"/><inertia ixx="1e-6" iyy="1e-6" izz="1" ixy="0" ixz="0" iyz="0"/>
<origin xyz="0.5 0 0"/></inertial></link></robot>"""


def test_a_model_mujoco_cannot_compile_is_a_clear_error():
    arm = UrdfArm.from_xml(BAD_INERTIA, task="position")
    with pytest.raises(UrdfError, match="MuJoCo cannot compile the model of bad.*A \\+ B >= C"):
        build_mujoco_arm(arm)


def test_diverging_run_keeps_its_partial_series(fig7_points):
    _, unstable = fig7_points
    qd0 = initial_self_motion(ARM, unstable.q, 1.0, "-")
    result = simulate(ARM, unstable.q, qd0, "torque-min", 5.0, engine="mujoco", feedback_gains=GAINS,
                      speed_cap=1.8, samples=51)
    assert result.engine == "mujoco" and result.status == "diverged"
    assert "speed cap 1.8 rad/s passed at t=" in result.reason
    assert result.speed[-1] == pytest.approx(1.8, rel=1e-6) and np.all(result.speed[:-1] < 1.8)
    assert result.t[-1] < 5.0 and result.q.shape == (result.t.size, 3) and result.torque.shape == (result.t.size, 3)
    assert result.evaluations == pytest.approx(result.t[-1] * 1000, abs=2)


def test_bad_engine_options():
    q0 = np.array([-1.0, 2.0, -1.0])
    with pytest.raises(InvalidInputError, match="unknown engine"):
        simulate(ARM, q0, np.zeros(3), "pseudoinverse", 1.0, engine="bullet")
    with pytest.raises(InvalidInputError, match="control_rate"):
        simulate(ARM, q0, np.zeros(3), "pseudoinverse", 1.0, engine="mujoco", control_rate=0.0)


def test_torque_and_qdd_are_the_held_controller_output():
    """On the control grid the recorded torque is the controller's at the recorded state (zero-order hold)."""
    q0 = np.array([-1.0, 2.0, -1.0])
    qd0 = initial_self_motion(ARM, q0, 1.0, "+")
    result = simulate(ARM, q0, qd0, "torque-min", 0.05, engine="mujoco", samples=51)
    assert result.feedback_gains is not None  # the engine's default task feedback, recorded
    ctl = selfmotion.controller(ARM, "torque-min", target=ARM.task(q0), feedback_gains=result.feedback_gains)
    for k in (0, 17, 50):
        np.testing.assert_allclose(ctl.step(result.q[k], result.qd[k], result.t[k]), result.torque[k], atol=1e-9)
        np.testing.assert_allclose(ctl.last_qdd, result.qdd[k], atol=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("direction", ["+", "-"])
def test_engines_agree_on_the_speed_from_e(fig7_points, direction):
    stable, _ = fig7_points
    qd0 = initial_self_motion(ARM, stable.q, 1.0, direction)
    runs = [simulate(ARM, stable.q, qd0, "torque-min", 5.0, engine=engine, feedback_gains=GAINS, samples=51)
            for engine in ("builtin", "mujoco")]
    builtin, mujoco_run = runs
    assert builtin.speed[-1] < 0.5 and mujoco_run.status == "completed"
    assert mujoco_run.speed[-1] == pytest.approx(builtin.speed[-1], rel=5e-3)
    assert mujoco_run.max_task_error < 1e-5


@pytest.mark.slow
def test_engines_agree_on_the_divergence_time_from_f(fig7_points):
    """Fig. 7, F along -u: torque minimization reaches the 10 rad/s cap in both engines within 2 %.

    The sampled loop diverges slightly earlier (the hold lags the torque by half a period, which feeds
    the instability more the faster it goes): at 2 kHz -1.0 % here; at 1 kHz -1.9 % (cap 10 rad/s)
    and -4.8 % (cap 100 rad/s); see docs/elbow-drift.md.
    """
    _, unstable = fig7_points
    qd0 = initial_self_motion(ARM, unstable.q, 1.0, "-")
    builtin = simulate(ARM, unstable.q, qd0, "torque-min", 30.0, speed_cap=10.0, samples=301)
    sampled = simulate(ARM, unstable.q, qd0, "torque-min", 30.0, speed_cap=10.0, samples=301, engine="mujoco",
                       control_rate=2000.0, feedback_gains=GAINS)
    assert builtin.diverged and sampled.diverged
    assert sampled.final_time == pytest.approx(builtin.final_time, rel=0.02)


@pytest.mark.slow
def test_panda_pseudoinverse_self_motion_keeps_the_tip_still_in_mujoco():
    panda = selfmotion.load("panda")
    qd0 = initial_self_motion(panda, PANDA_READY, 1.0, "+")
    result = simulate(panda, PANDA_READY, qd0, "pseudoinverse", 3.0, engine="mujoco", feedback_gains=GAINS,
                      keep_joint_damping=False, samples=31)
    assert result.status == "completed" and result.max_task_error < 1e-4
    assert abs(result.speed[-1] - 1.0) < 0.05  # constant speed up to the hold's drift


# -- issue 18 item 2: runs that say what happened ------------------------------------
def test_panda_default_feedback_holds_the_tip_and_open_loop_is_flagged():
    """The paper's schemes get task feedback by default in MuJoCo; a drifting tip is flagged, in m and rad apart."""
    panda = selfmotion.load("panda")
    qd0 = initial_self_motion(panda, PANDA_READY, 1.0, "+")
    held = simulate(panda, PANDA_READY, qd0, "pseudoinverse", 1.0, engine="mujoco", samples=11)
    gains = held.feedback_gains
    assert gains is not None and np.all(gains[0] == 100.0) and np.all(gains[1] == 20.0) and gains[0].shape == (6,)
    assert held.tip_held and held.task_warning is None
    assert held.max_position_error < 1e-4 and held.max_orientation_error < 2e-3
    drifting = simulate(panda, PANDA_READY, qd0, "pseudoinverse", 1.0, engine="mujoco", samples=11,
                        feedback_gains=(0.0, 0.0))
    assert not drifting.tip_held and "the tip drifted" in drifting.task_warning
    # the split is the arm's own error vector, each part alone; task_error stays their combined norm
    target = panda.task(PANDA_READY)
    vectors = np.array([panda.task_error(q, target) for q in drifting.q])
    np.testing.assert_allclose(drifting.position_error, np.linalg.norm(vectors[:, :3], axis=1), rtol=1e-12)
    np.testing.assert_allclose(drifting.orientation_error, np.linalg.norm(vectors[:, 3:], axis=1), rtol=1e-12)
    np.testing.assert_allclose(drifting.task_error, np.hypot(drifting.position_error, drifting.orientation_error),
                               rtol=1e-12)
    assert drifting.max_orientation_error > 1e-2  # past the 1e-2 rad tolerance: named in the warning
    assert "orientation error" in drifting.task_warning


def test_a_partial_last_period_ends_at_the_duration():
    """1.5 control periods end at 1.5 periods (shortened last period), not after a second whole one.

    Checked against the built-in engine (the exact ODE): over 1.5 ms the hold changes q by ~1e-9 rad,
    while a wrongly labelled end (2 ms) is 5e-4 rad away.
    """
    q0 = np.array([-1.0, 2.0, -1.0])
    qd0 = initial_self_motion(ARM, q0, 1.0, "+")
    exact = simulate(ARM, q0, qd0, "torque-min", 0.0015, samples=2)
    sampled = simulate(ARM, q0, qd0, "torque-min", 0.0015, samples=2, engine="mujoco")
    assert sampled.t[-1] == 0.0015 and sampled.evaluations == 3 and sampled.steps == 4
    np.testing.assert_allclose(sampled.q[-1], exact.q[-1], atol=1e-7)
    slow = simulate(ARM, q0, qd0, "torque-min", 1.5, samples=4, engine="mujoco", control_rate=1.0)
    whole = simulate(ARM, q0, qd0, "torque-min", 2.0, samples=5, engine="mujoco", control_rate=1.0)
    np.testing.assert_allclose(slow.t, [0.0, 0.5, 1.0, 1.5])
    assert slow.status == "completed" and slow.evaluations == 3
    # the default feedback slows down with the loop: critically damped at a tenth of the 1 Hz rate
    np.testing.assert_allclose(slow.feedback_gains, [[0.01, 0.01], [0.2, 0.2]], rtol=1e-12)
    np.testing.assert_allclose(slow.q[:3], whole.q[:3], atol=1e-12)  # the same first period
    assert np.linalg.norm(slow.q[-1] - whole.q[-1]) > 0.1  # 1.5 s is not the 2 s state


def test_ctrl_c_keeps_the_mujoco_series(monkeypatch):
    original, calls = mujoco.mj_step, []

    def interrupted_after_forty_steps(*args):
        calls.append(1)
        if len(calls) > 40:
            raise KeyboardInterrupt
        return original(*args)

    monkeypatch.setattr(mujoco, "mj_step", interrupted_after_forty_steps)
    q0 = np.array([-1.0, 2.0, -1.0])
    qd0 = initial_self_motion(ARM, q0, 1.0, "+")
    result = simulate(ARM, q0, qd0, "pseudoinverse", 100.0, engine="mujoco", samples=11)
    assert result.status == "interrupted" and not result.diverged
    assert result.reason == "interrupted (Ctrl-C) at t=0.02 s"  # 20 periods of 2 substeps were done
    assert result.t[0] == 0.0 and result.t[-1] == pytest.approx(0.02) and result.evaluations == 21
    np.testing.assert_allclose(result.speed, 1.0, rtol=1e-3)  # a real partial series


def test_a_run_that_cannot_fit_in_memory_is_refused_before_it_starts(monkeypatch):
    import selfmotion.validation as validation

    monkeypatch.setattr(validation, "available_memory", lambda: 10**5)
    q0 = np.array([-1.0, 2.0, -1.0])
    with pytest.raises(InvalidInputError, match=r"1e\+04 control updates\) would need about 2.56 MB, more than the"):
        simulate(ARM, q0, np.zeros(3), "pseudoinverse", 10.0, engine="mujoco")


def test_a_mujoco_engine_object_carries_its_rate_and_physics_substeps():
    from selfmotion.engines.choice import MujocoEngine

    q0 = np.array([-1.0, 2.0, -1.0])
    qd0 = initial_self_motion(ARM, q0, 1.0, "+")
    shorthand = simulate(ARM, q0, qd0, "torque-min", 0.02, engine="mujoco", control_rate=500.0, samples=5)
    engine = simulate(ARM, q0, qd0, "torque-min", 0.02, engine=MujocoEngine(control_rate=500.0), samples=5)
    np.testing.assert_array_equal(shorthand.q, engine.q)
    finer = simulate(ARM, q0, qd0, "torque-min", 0.02, engine=MujocoEngine(control_rate=500.0, physics_substeps=8),
                     samples=5)
    assert not np.array_equal(finer.q, engine.q)  # the substeps reach MuJoCo's timestep
    np.testing.assert_allclose(finer.q, engine.q, atol=1e-4)  # and converge to the same motion


def test_rk4_real_limit_is_the_edge_of_stability():
    """``|1 + z + z^2/2 + z^3/6 + z^4/24|`` crosses 1 at ``z = -2.785`` (to 1e-3): the constant is RK4's."""
    from selfmotion.engines.mujoco import RK4_REAL_LIMIT, damping_substeps

    def gain(z):
        return abs(1 + z + z ** 2 / 2 + z ** 3 / 6 + z ** 4 / 24)

    assert gain(-RK4_REAL_LIMIT * 0.9995) < 1.0 < gain(-RK4_REAL_LIMIT * 1.0005)
    assert damping_substeps(1600.0, 120.0) == 5 and 1600.0 / (120.0 * 5) <= RK4_REAL_LIMIT < 1600.0 / (120.0 * 4)
    assert damping_substeps(0.0, 1000.0) == 1 and damping_substeps(1600.0, 120.0, margin=2.0) == 10


def test_a_timestep_too_coarse_for_the_arms_own_damping_is_refused():
    """TIAGo's URDF: 1 N m s/rad on every joint, a 0.04 kg m^2 wrist (decay up to ~1600 1/s). At IsaacLab's 120 Hz
    with 2 substeps (4.2 ms) MuJoCo's RK4 'diverged' in 8 ms from the integrator alone (the bench's TIAGo poses
    4 and 5): refused, naming the substeps that work; with them, and with the damping off, the run completes."""
    from selfmotion.bench.poses import sample_poses
    from selfmotion.controllers import controller
    from selfmotion.engines.mujoco import simulate_mujoco

    arm = selfmotion.load("tiago")
    q = sample_poses(arm, 5, 0, 2)[4]
    ctl = controller(arm, "isaaclab-osc", target=arm.task(q), posture=q)
    with pytest.raises(InvalidInputError, match=r"physics_substeps 2 .* use physics_substeps >= (\d+)") as error:
        simulate_mujoco(arm, q, np.zeros(arm.n), ctl, 0.1, control_rate=120.0, physics_substeps=2)
    needed = int(str(error.value).rsplit(">= ", 1)[1].split()[0])
    assert 3 <= needed <= 8
    run = simulate_mujoco(arm, q, np.zeros(arm.n), ctl, 0.5, control_rate=120.0, physics_substeps=needed)
    assert run.status == "completed" and float(np.max(run.speed)) < 1.0
    undamped = simulate_mujoco(arm, q, np.zeros(arm.n), ctl, 0.1, control_rate=120.0, physics_substeps=2,
                               keep_damping=False)
    assert undamped.status == "completed"

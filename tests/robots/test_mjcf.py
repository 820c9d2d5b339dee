"""MJCF arms: Pinocchio reads the MJCF for the controller, MuJoCo the same file for the plant."""

from __future__ import annotations

import pickle
import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import selfmotion
import selfmotion.errors
from selfmotion.engines.mujoco_model import build_mujoco_arm
from selfmotion.errors import UrdfError, UrdfWarning
from selfmotion.robots.mjcf import MjcfArm, is_mjcf
from selfmotion.simulation.run import initial_self_motion, simulate

LINK = '<inertial pos="0.25 0 0" mass="{mass}" diaginertia="0.01 0.03 0.03"/>'
ARM4 = f"""<mujoco model="arm4">
  <compiler angle="radian"/>
  <option gravity="0 0 -9.81"/>
  <worldbody>
    <body name="link1">
      <joint name="joint1" type="hinge" axis="0 0 1" range="-3 3" actuatorfrcrange="-50 50"/>
      {LINK.format(mass=2.0)}
      <body name="link2" pos="0.5 0 0">
        <joint name="joint2" type="hinge" axis="0 1 0" range="-3 3" actuatorfrcrange="-50 50"/>
        {LINK.format(mass=1.5)}
        <body name="link3" pos="0.5 0 0">
          <joint name="joint3" type="hinge" axis="0 1 0" range="-3 3" actuatorfrcrange="-50 50"/>
          {LINK.format(mass=1.0)}
          <body name="link4" pos="0.5 0 0">
            <joint name="joint4" type="hinge" axis="0 1 0" range="-3 3" actuatorfrcrange="-50 50"/>
            {LINK.format(mass=0.5)}
            <body name="tip" pos="0.5 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""
Q0 = np.array([0.2, -0.4, 0.9, 0.6])


@pytest.fixture()
def mjcf_file(tmp_path):
    path = tmp_path / "arm4.xml"
    path.write_text(ARM4)
    return path


def test_load_says_which_joints_tip_limits_and_gravity_were_taken(mjcf_file):
    arm = selfmotion.load(str(mjcf_file), task="position")
    assert isinstance(arm, MjcfArm) and is_mjcf(ARM4) and not is_mjcf("<robot/>")
    assert arm.joint_names == ("joint1", "joint2", "joint3", "joint4") and arm.tip_frame == "tip"
    np.testing.assert_allclose(arm.limits.lower, -3.0)
    np.testing.assert_allclose(arm.gravity_vector, [0.0, 0.0, -9.81])
    np.testing.assert_allclose(arm.limits.effort, 50.0)
    np.testing.assert_allclose(arm.task(np.zeros(4)), [2.0, 0.0, 0.0], atol=1e-12)
    built = build_mujoco_arm(arm)
    assert "arm4.xml (as written)" in built.description and "joint1, joint2, joint3, joint4" in built.description


def test_mujoco_and_pinocchio_read_the_same_dynamics(mjcf_file):
    import mujoco

    arm = selfmotion.load(str(mjcf_file), task="position")
    built = build_mujoco_arm(arm)
    data = mujoco.MjData(built.model)
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, qd = rng.uniform(-2, 2, 4), rng.normal(size=4)
        data.qpos[built.qpos_index], data.qvel[built.dof_index] = q, qd
        mujoco.mj_forward(built.model, data)
        full = np.zeros((4, 4))
        mujoco.mj_fullM(built.model, data, full)
        np.testing.assert_allclose(full, arm.inertia(q), atol=1e-12)
        np.testing.assert_allclose(data.qfrc_bias, arm.coriolis(q, qd) + arm.gravity(q), atol=1e-10)


def test_locked_joint_is_welded_at_zero(mjcf_file):
    arm = MjcfArm(mjcf_file, task="position", locked_joints={"joint4": 0.0})
    assert arm.n == 3
    built = build_mujoco_arm(arm)
    assert "locked joints joint4 welded at 0" in built.description and built.model.njnt == 3
    bent = MjcfArm(mjcf_file, task="position", locked_joints={"joint4": 0.3})
    with pytest.raises(UrdfError, match="welds the locked MJCF joints at 0"):
        build_mujoco_arm(bent)


def test_self_motion_in_both_engines(mjcf_file):
    arm = selfmotion.load(str(mjcf_file), task="position")
    qd0 = initial_self_motion(arm, Q0, 0.5, "+")
    runs = [simulate(arm, Q0, qd0, "pseudoinverse", 1.0, engine=engine, feedback_gains=(100.0, 20.0), samples=11)
            for engine in ("builtin", "mujoco")]
    assert runs[1].max_task_error < 1e-4
    np.testing.assert_allclose(runs[1].q, runs[0].q, atol=5e-3)  # the held gravity torque drifts it a little


def test_an_mjcf_mujoco_cannot_compile_is_a_clear_error(tmp_path):
    path = tmp_path / "bad.xml"
    path.write_text(ARM4.replace('diaginertia="0.01 0.03 0.03"', 'diaginertia="0.001 0.001 1"', 1))
    with pytest.raises(UrdfError, match="MuJoCo cannot compile .*bad.xml.*A \\+ B >= C"):
        MjcfArm(path, task="position")


def test_cli_simulate_with_an_mjcf_robot(mjcf_file, capsys):
    import json

    from selfmotion.cli import main

    argv = ["simulate", "--robot", str(mjcf_file), "--task", "position", "--q", *map(str, Q0), "--speed", "0.5",
            "--scheme", "pseudoinverse", "--duration", "0.2", "--samples", "3", "--engine", "mujoco",
            "--feedback", "100", "20", "--json"]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["engine"] == "mujoco" and data["robot"] == "arm4" and data["status"] == "completed"


# -- MJCF as MuJoCo reads it: the Panda-like arm of tests/data, and small variants of it -------------------------
PANDA_LIKE = Path(__file__).parents[1] / "data" / "panda_like.xml"
Q7 = np.array([0.1, -0.5, 0.2, -2.0, 0.3, 1.8, 0.6])


def _variant(tmp_path, old, new, name="variant.xml"):
    """The Panda-like MJCF with ``old`` replaced by ``new`` (once), written in ``tmp_path``."""
    text = PANDA_LIKE.read_text()
    assert old in text, old
    path = tmp_path / name
    path.write_text(text.replace(old, new, 1))
    return path


def _panda_like(path=PANDA_LIKE, **options):
    return MjcfArm(path, tip="tcp", **options)


def _mujoco_joint_torque_range(path, joint):
    """The joint torque MuJoCo's actuators deliver at the ends of their control ranges (and beyond)."""
    import mujoco

    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    dof = model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, joint)]
    ends = []
    for sign in (-1.0, 1.0):
        data.ctrl[:] = sign * 1e6  # clamped to ctrlrange by MuJoCo
        mujoco.mj_forward(model, data)
        ends.append(float(data.qfrc_actuator[dof]))
    return ends


def test_effort_limits_are_what_mujocos_actuators_deliver_and_say_where_they_come_from(tmp_path):
    arm = _panda_like()
    np.testing.assert_allclose(arm.limits.effort, [87.0] * 4 + [12.0] * 3)
    for joint, effort in zip(arm.joint_names, arm.limits.effort):  # MuJoCo itself, at saturated controls
        np.testing.assert_allclose(_mujoco_joint_torque_range(PANDA_LIKE, joint), [-effort, effort], rtol=1e-12)
    assert arm.effort_sources[0] == "'joint1': 87 N m from motor 'actuator1': ctrlrange [-8.7, 8.7] x gear 10"
    # forcerange (times gear), an actuatorfrcrange that clips it, an asymmetric range: its smaller end
    path = _variant(tmp_path, '<motor name="actuator5" class="wrist" joint="joint5"/>',
                    '<motor name="actuator5" joint="joint5" gear="3" forcerange="-5 5"/>')
    text = path.read_text().replace('<joint name="joint6" range="-0.0175 3.7525"/>',
                                    '<joint name="joint6" range="-0.0175 3.7525" actuatorfrcrange="-9 10"/>')
    text = text.replace('<motor name="actuator7" class="wrist" joint="joint7"/>',
                        '<motor name="actuator7" joint="joint7" gear="2" ctrlrange="-4 6"/>')
    path.write_text(text)
    arm = _panda_like(path)
    np.testing.assert_allclose(arm.limits.effort[4:], [15.0, 9.0, 8.0])
    for joint, ends in zip(arm.joint_names[4:], ([-15, 15], [-9, 10], [-8, 12])):
        np.testing.assert_allclose(_mujoco_joint_torque_range(path, joint), ends, rtol=1e-12)
    sources = arm.effort_sources
    assert "forcerange [-5, 5] x gear 3" in sources[4]
    assert "15 N m" not in sources[5] and "clipped by the joint's actuatorfrcrange [-9, 10]" in sources[5]
    assert "the smaller end of [-8, 12]" in sources[6]


def test_an_mjcf_without_effort_limits_is_told_so_in_mjcf_terms(tmp_path):
    path = _variant(tmp_path, '<motor name="actuator1" class="arm" joint="joint1"/>', "")
    with pytest.warns(UrdfWarning) as caught:
        arm = _panda_like(path)
    messages = " ".join(str(item.message) for item in caught)
    assert arm.limits.effort[0] == np.inf and "joint(s) joint1 have no (or zero) effort limit in the MJCF" in messages
    assert "URDF" not in messages and "no effort limit (no actuator on it" in arm.effort_sources[0]
    tendon = _variant(tmp_path, '<fixed name="split">', '<fixed name="wrist"><joint joint="joint6" coef="1"/>'
                      '<joint joint="joint7" coef="1"/></fixed><fixed name="split">', "tendon.xml")
    tendon.write_text(tendon.read_text().replace('<motor name="actuator7" class="wrist" joint="joint7"/>',
                                                 '<motor name="actuator7" tendon="wrist" gear="2" ctrlrange="-6 6"/>'))
    with pytest.warns(UrdfWarning, match="joint7 have no"):
        sources = _panda_like(tendon).effort_sources
    assert sources[6] == "'joint7': no effort limit (actuator 'actuator7' drives it through a tendon (not counted))"
    assert sources[5].endswith("x gear 2; actuator 'actuator7' drives it through a tendon (not counted)")
    with pytest.raises(UrdfError, match="^MJCF file not found: .*missing.xml"):
        MjcfArm(tmp_path / "missing.xml")
    with pytest.raises(selfmotion.errors.UnknownFrameError, match="in the MJCF.* Bodies: .*link1"):
        MjcfArm(PANDA_LIKE, tip="nowhere")


def test_armature_is_in_both_engines_and_the_mass_matrices_agree():
    import mujoco

    arm = _panda_like()
    np.testing.assert_allclose(arm.model.armature, 0.1)
    built = build_mujoco_arm(arm)  # refused before: "give every moving body an explicit <inertial>"
    assert "armature 0.1, 0.1" in built.description and "(in both models)" in built.description
    data = mujoco.MjData(built.model)
    no_armature = pin.Model(arm.model)
    no_armature.armature[:] = 0.0
    for q in (Q7, Q7[::-1] - 0.3):
        data.qpos[built.qpos_index] = q
        mujoco.mj_forward(built.model, data)
        full = np.zeros((built.model.nv, built.model.nv))
        mujoco.mj_fullM(built.model, data, full)
        np.testing.assert_allclose(full, arm.inertia(q), atol=1e-12)
        bare = pin.crba(no_armature, no_armature.createData(), q)
        np.testing.assert_allclose(np.diag(arm.inertia(q) - np.triu(bare) - np.triu(bare, 1).T), 0.1, atol=1e-12)


def test_gravcomp_is_gravity_scaled_in_both_engines(tmp_path):
    import mujoco

    plain = _panda_like()
    text = PANDA_LIKE.read_text().replace("<body name=", '<body gravcomp="0.25" name=')
    (tmp_path / "gravcomp.xml").write_text(text)
    arm = _panda_like(tmp_path / "gravcomp.xml")
    assert arm.gravcomp == 0.25
    np.testing.assert_allclose(arm.gravity_vector, plain.gravity_vector)
    np.testing.assert_allclose(arm.gravity(Q7), 0.75 * plain.gravity(Q7), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(arm.rnea(Q7, Q7, Q7), plain.rnea(Q7, Q7, Q7) - 0.25 * plain.gravity(Q7), rtol=1e-10,
                               atol=1e-12)
    np.testing.assert_allclose(selfmotion.kinetics(arm, Q7).torque_gravity, 0.75 * plain.gravity(Q7), rtol=1e-10,
                               atol=1e-12)
    np.testing.assert_allclose(arm.with_gravity(5.0).gravity(Q7), 0.75 * plain.with_gravity(5.0).gravity(Q7),
                               rtol=1e-12, atol=1e-12)
    clone = pickle.loads(pickle.dumps(arm))  # a worker's copy (an atlas) models it too
    assert clone.gravcomp == 0.25 and clone.effort_sources == arm.effort_sources
    np.testing.assert_array_equal(clone.gravity(Q7), arm.gravity(Q7))
    built = build_mujoco_arm(arm)
    assert "gravcomp 0.25" in built.description
    data = mujoco.MjData(built.model)
    data.qpos[built.qpos_index], data.qvel[built.dof_index] = Q7, 0.0
    mujoco.mj_forward(built.model, data)  # MuJoCo: g(q) in qfrc_bias, the compensation a passive force
    np.testing.assert_allclose(data.qfrc_bias - data.qfrc_passive, arm.gravity(Q7), rtol=1e-9, atol=1e-10)
    mixed = tmp_path / "mixed.xml"
    mixed.write_text(text.replace('<body gravcomp="0.25" name="link4"', '<body gravcomp="1" name="link4"'))
    with pytest.raises(UrdfError, match="gravcomp differs between the bodies the arm moves .*'link4' 1"):
        _panda_like(mixed)


@pytest.mark.parametrize("old, new, element", [
    ('<joint name="joint3" range="-2.8973 2.8973"/>', '<joint name="joint3" range="-2.8973 2.8973" stiffness="20"/>',
     "joint 'joint3' has stiffness 20"),
    ('<joint name="joint3" range="-2.8973 2.8973"/>',
     '<joint name="joint3" range="-2.8973 2.8973" actuatorgravcomp="true"/>',
     "joint 'joint3' has actuatorgravcomp"),
    ('<fixed name="split">', '<fixed name="coupled" stiffness="5"><joint joint="joint2" coef="1"/>'
     '<joint joint="joint4" coef="1"/></fixed><fixed name="split">', "tendon 'coupled' has stiffness"),
    ("<equality>", '<equality><joint name="elbow" joint1="joint4" joint2="joint2"/>',
     "equality constraint <joint> 'elbow' couples"),
    ("<equality>", '<equality><connect name="loop" body1="link7" body2="link0" anchor="0 0 0"/>',
     "equality constraint <connect> 'loop' couples"),
    ('<option gravity="0 0 -9.81"/>', '<option gravity="0 0 -9.81" density="1.2" viscosity="1e-5"/>',
     "fluid forces"),
])
def test_what_neither_engine_models_is_refused_naming_the_element(tmp_path, old, new, element):
    with pytest.raises(UrdfError, match=re.escape(element)):
        _panda_like(_variant(tmp_path, old, new))


def test_a_position_servo_loads_for_kinetics_and_is_refused_for_simulation(tmp_path):
    path = _variant(tmp_path, '<motor name="actuator3" class="arm" joint="joint3"/>',
                    '<position name="servo3" joint="joint3" kp="500" kv="50" forcerange="-40 40"/>')
    arm = _panda_like(path)
    assert arm.limits.effort[2] == 40.0 and "actuator 'servo3': forcerange [-40, 40] x gear 1" in arm.effort_sources[2]
    assert arm.unmodelled_actuation() and "servo3" in arm.unmodelled_actuation()[0]
    qd0 = initial_self_motion(arm, Q7, 0.2, "+")
    with pytest.raises(UrdfError, match="actuator 'servo3' is a position servo .*make it a <motor>"):
        simulate(arm, Q7, qd0, "pseudoinverse", 0.01, engine="mujoco", samples=3)
    with pytest.raises(UrdfError, match="actuator 'servo3' is a position servo"):  # the built-in engine too
        simulate(arm, Q7, qd0, "pseudoinverse", 0.01, samples=3)
    with pytest.raises(UrdfError, match="servo3"):
        arm.check_simulable()
    assert _panda_like().unmodelled_actuation() == ()  # motors push nothing at zero control; the gripper is locked


def test_the_panda_like_arm_runs_the_same_in_both_engines():
    arm = _panda_like()
    built = build_mujoco_arm(arm)
    assert "removed with them: <sensor>, <keyframe>, tendon split, equality fingers, actuator gripper" \
        in built.description
    qd0 = initial_self_motion(arm, Q7, 0.3, "+")
    runs = [simulate(arm, Q7, qd0, "pseudoinverse", 0.3, engine=engine, feedback_gains=(100.0, 20.0), samples=4)
            for engine in ("builtin", "mujoco")]
    assert all(run.status == "completed" for run in runs)
    np.testing.assert_allclose(runs[1].q, runs[0].q, atol=1e-4)


def test_an_mjcf_arm_is_drawn_from_its_geoms():
    import mujoco

    from selfmotion.robot_view import motion_frames, robot_geometry

    arm = _panda_like()
    geometry = robot_geometry(arm)
    meshes = {part.name: part for part in geometry.parts if part.kind == "mesh"}
    assert {"link1_geom", "link4_geom", "hand_geom", "left_finger_geom"} <= set(meshes)
    assert not [part for part in geometry.parts if part.kind == "capsule"]
    frames = motion_frames(arm, Q7[None, :])
    model = mujoco.MjModel.from_xml_path(str(PANDA_LIKE))
    data = mujoco.MjData(model)
    data.qpos[:7] = Q7
    mujoco.mj_forward(model, data)
    for name in ("link4_geom", "link6_geom", "hand_geom"):  # centre of the drawn shape = MuJoCo's geom position
        part = meshes[name]
        pose = frames.body_poses[0, part.body]
        centre = pose[:3, :3] @ (part.vertices.min(axis=0) + part.vertices.max(axis=0)) / 2 + pose[:3, 3]
        np.testing.assert_allclose(centre, data.geom_xpos[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)],
                                   atol=1e-6)


def test_cli_html_of_an_mjcf_arm(tmp_path, capsys):
    from selfmotion.cli import main

    html, gif = tmp_path / "run.html", tmp_path / "run.gif"
    argv = ["simulate", "--robot", str(PANDA_LIKE), "--tip", "tcp", "--q", *map(str, Q7),
            "--speed", "0.2", "--scheme", "pseudoinverse", "--duration", "0.05", "--samples", "3", "--html", str(html),
            "--animation", str(gif), "--fps", "10", "--animation-duration", "0.2"]
    assert main(argv) == 0, capsys.readouterr().err
    assert "link4_geom" in html.read_text() and gif.read_bytes()[:6] == b"GIF89a"


def test_an_arm_pinocchio_reads_otherwise_than_mujoco_is_refused_at_load(monkeypatch):
    import selfmotion.robots.mjcf as mjcf

    compile_mjcf = mjcf.compile_mjcf

    def heavier_link4(path, text=None):  # stands for any element Pinocchio's reader would miss
        model = compile_mjcf(path, text)
        model.body_mass[model.body("link4").id] *= 1.1
        return model

    monkeypatch.setattr(mjcf, "compile_mjcf", heavier_link4)  # the arm's compiled model, as MjcfArm reads it
    with pytest.raises(UrdfError, match="Pinocchio and MuJoCo read .*panda_like.xml differently: their mass matrices"):
        _panda_like()


@settings(max_examples=25, deadline=None)
@given(actuators=st.lists(st.tuples(st.sampled_from([-3.0, -1.0, 0.5, 2.0, 10.0]),  # gear
                                    st.one_of(st.none(), st.tuples(st.floats(-9, 0), st.floats(0.5, 9))),  # ctrl
                                    st.one_of(st.none(), st.tuples(st.floats(-20, -0.5), st.floats(0, 20)))),  # force
                          min_size=0, max_size=2),
       joint_range=st.one_of(st.none(), st.tuples(st.floats(-30, -1), st.floats(1, 30))))
def test_joint_effort_is_the_smaller_end_of_the_torque_mujoco_can_deliver(actuators, joint_range):
    import itertools

    import mujoco

    from selfmotion.robots.mjcf_dynamics import joint_effort

    def attribute(name, pair):
        return "" if pair is None else f' {name}="{pair[0]!r} {pair[1]!r}"'

    motors = "".join(f'<motor joint="hinge" gear="{gear!r}"{attribute("ctrlrange", ctrl)}{attribute("forcerange", force)}/>'
                     for gear, ctrl, force in actuators)
    model = mujoco.MjModel.from_xml_string(
        f'<mujoco><worldbody><body><joint name="hinge"{attribute("actuatorfrcrange", joint_range)}/>'
        f'<geom size="0.1"/></body></worldbody><actuator>{motors}</actuator></mujoco>')
    effort, source = joint_effort(model, 0)
    data = mujoco.MjData(model)
    torques = []
    for signs in itertools.product((-1.0, 1.0), repeat=model.nu):  # every actuator saturated either way
        data.ctrl[:] = np.array(signs) * 1e9
        mujoco.mj_forward(model, data)
        torques.append(float(data.qfrc_actuator[0]))
    if not actuators:
        torques = [joint_range[0], joint_range[1]] if joint_range else [-1e18, 1e18]
    expected = min(-min(torques), max(torques))
    if expected >= 1e8 or not expected > 0:  # an unbounded actuator (no ctrlrange, no forcerange): no limit
        assert effort == np.inf and "no" in source.split(":")[1][:12]
    else:
        assert effort == pytest.approx(expected, rel=1e-12), source

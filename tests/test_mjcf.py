"""MJCF arms: Pinocchio reads the MJCF for the controller, MuJoCo the same file for the plant."""

from __future__ import annotations

import numpy as np
import pytest

import selfmotion
from selfmotion.engines.mujoco_model import build_mujoco_arm
from selfmotion.errors import UrdfError
from selfmotion.robots.mjcf import MjcfArm, is_mjcf
from selfmotion.simulation import initial_self_motion, simulate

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

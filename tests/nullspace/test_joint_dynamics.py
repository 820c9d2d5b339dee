"""The arm's own damping, armature and friction as declared by its URDF or MJCF."""

from __future__ import annotations

import numpy as np

import selfmotion as sm
from selfmotion.nullspace.joint_dynamics import declared_joint_dynamics
from selfmotion.robots.mjcf import MjcfArm

ARM = """<mujoco model="arm4">
  <compiler angle="radian"/>
  <default><joint damping="0.4" armature="0.02"/></default>
  <worldbody>
    <body name="link1">
      <joint name="joint1" type="hinge" axis="0 0 1" range="-3 3" frictionloss="0.3"/>
      <inertial pos="0.25 0 0" mass="2" diaginertia="0.01 0.03 0.03"/>
      <body name="link2" pos="0.5 0 0">
        <joint name="joint2" type="hinge" axis="0 1 0" range="-3 3" damping="1.5"/>
        <inertial pos="0.25 0 0" mass="1" diaginertia="0.01 0.03 0.03"/>
        <body name="link3" pos="0.5 0 0">
          <joint name="joint3" type="hinge" axis="0 1 0" range="-3 3" armature="0.1"/>
          <inertial pos="0.25 0 0" mass="1" diaginertia="0.01 0.03 0.03"/>
          <body name="tip" pos="0.5 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
"""


def test_urdf_dynamics_damping_and_friction_are_read():
    xarm = declared_joint_dynamics(sm.load("xarm7"))
    np.testing.assert_array_equal(xarm.damping, [10, 10, 5, 5, 5, 2, 2])
    np.testing.assert_array_equal(xarm.friction, np.ones(7))
    np.testing.assert_array_equal(xarm.armature, np.zeros(7))
    panda = declared_joint_dynamics(sm.load("panda"))
    np.testing.assert_allclose(panda.damping, np.full(7, 0.003))


def test_mjcf_defaults_and_joint_attributes_are_compiled(tmp_path):
    path = tmp_path / "arm4.xml"
    path.write_text(ARM)
    dynamics = declared_joint_dynamics(MjcfArm(path, task="position"))
    np.testing.assert_allclose(dynamics.damping, [0.4, 1.5, 0.4])
    np.testing.assert_allclose(dynamics.armature, [0.02, 0.02, 0.1])
    np.testing.assert_allclose(dynamics.friction, [0.3, 0.0, 0.0])


def test_an_arm_without_a_description_has_none():
    dynamics = declared_joint_dynamics(sm.load("planar3"))
    assert dynamics.source == "none" and not dynamics.damping.any()

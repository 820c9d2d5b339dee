<!-- A Panda-like 7-joint arm for tests/test_mjcf.py (hand-written; inertias rounded from the Panda's):
     torque motors with gear and ctrlrange, a joint armature from a defaults class, a gripper with two
     slide fingers coupled by an equality constraint and driven by a position servo on a fixed tendon. -->
<mujoco model="panda_like">
  <compiler angle="radian" autolimits="true"/>
  <option gravity="0 0 -9.81"/>
  <default>
    <default class="arm">
      <joint armature="0.1" axis="0 0 1"/>
      <motor gear="10" ctrlrange="-8.7 8.7"/>
      <default class="wrist">
        <motor gear="2" ctrlrange="-6 6"/>
      </default>
    </default>
    <default class="finger">
      <joint type="slide" axis="0 1 0" range="0 0.04"/>
    </default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
    <body name="link0">
      <inertial pos="-0.04 0 0.06" mass="0.6" diaginertia="0.003 0.003 0.003"/>
      <geom name="base" type="cylinder" size="0.06 0.05" pos="0 0 0.05"/>
      <body name="link1" pos="0 0 0.333" childclass="arm">
        <joint name="joint1" range="-2.8973 2.8973"/>
        <inertial pos="0 -0.03 -0.07" mass="4.97" diaginertia="0.70 0.70 0.009"/>
        <geom name="link1_geom" type="capsule" fromto="0 0 -0.2 0 0 0" size="0.06"/>
        <body name="link2" quat="0.7071068 -0.7071068 0 0">
          <joint name="joint2" range="-1.7628 1.7628"/>
          <inertial pos="0 -0.07 0.03" mass="0.65" diaginertia="0.008 0.028 0.026"/>
          <geom name="link2_geom" type="capsule" fromto="0 0 0 0 -0.3 0" size="0.06"/>
          <body name="link3" pos="0 -0.316 0" quat="0.7071068 0.7071068 0 0">
            <joint name="joint3" range="-2.8973 2.8973"/>
            <inertial pos="0.04 0.02 -0.07" mass="3.23" diaginertia="0.037 0.036 0.011"/>
            <geom name="link3_geom" type="box" size="0.05 0.05 0.05" pos="0.04 0 -0.05"/>
            <body name="link4" pos="0.0825 0 0" quat="0.7071068 0.7071068 0 0">
              <joint name="joint4" range="-3.0718 -0.0698"/>
              <inertial pos="-0.05 0.1 0.03" mass="3.59" diaginertia="0.026 0.019 0.028"/>
              <geom name="link4_geom" type="sphere" size="0.06"/>
              <body name="link5" pos="-0.0825 0.384 0" quat="0.7071068 -0.7071068 0 0">
                <joint name="joint5" range="-2.8973 2.8973"/>
                <inertial pos="0 0.04 -0.11" mass="1.23" diaginertia="0.036 0.029 0.009"/>
                <geom name="link5_geom" type="capsule" fromto="0 0 -0.25 0 0 0" size="0.05"/>
                <body name="link6" quat="0.7071068 0.7071068 0 0">
                  <joint name="joint6" range="-0.0175 3.7525"/>
                  <inertial pos="0.06 -0.01 0.01" mass="1.67" diaginertia="0.002 0.004 0.005"/>
                  <geom name="link6_geom" type="cylinder" size="0.05 0.05"/>
                  <body name="link7" pos="0.088 0 0" quat="0.7071068 0.7071068 0 0">
                    <joint name="joint7" range="-2.8973 2.8973"/>
                    <inertial pos="0.01 0.01 0.08" mass="0.74" diaginertia="0.013 0.010 0.008"/>
                    <geom name="link7_geom" type="cylinder" size="0.04 0.02" pos="0 0 0.08"/>
                    <body name="hand" pos="0 0 0.107" quat="0.9238795 0 0 -0.3826834">
                      <inertial pos="0 0 0.02" mass="0.73" diaginertia="0.002 0.0005 0.002"/>
                      <geom name="hand_geom" type="box" size="0.02 0.1 0.03" pos="0 0 0.03"/>
                      <body name="left_finger" pos="0 0 0.0584">
                        <joint name="finger_joint1" class="finger"/>
                        <inertial pos="0 0.01 0.02" mass="0.015" diaginertia="2.4e-6 2.4e-6 7.5e-7"/>
                        <geom name="left_finger_geom" type="box" size="0.01 0.01 0.025" pos="0 0.01 0.025"/>
                      </body>
                      <body name="right_finger" pos="0 0 0.0584" quat="0 0 0 1">
                        <joint name="finger_joint2" class="finger"/>
                        <inertial pos="0 0.01 0.02" mass="0.015" diaginertia="2.4e-6 2.4e-6 7.5e-7"/>
                        <geom name="right_finger_geom" type="box" size="0.01 0.01 0.025" pos="0 0.01 0.025"/>
                      </body>
                      <body name="tcp" pos="0 0 0.1034"/>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="split">
      <joint joint="finger_joint1" coef="0.5"/>
      <joint joint="finger_joint2" coef="0.5"/>
    </fixed>
  </tendon>
  <equality>
    <joint name="fingers" joint1="finger_joint1" joint2="finger_joint2" polycoef="0 1 0 0 0"/>
  </equality>
  <actuator>
    <motor name="actuator1" class="arm" joint="joint1"/>
    <motor name="actuator2" class="arm" joint="joint2"/>
    <motor name="actuator3" class="arm" joint="joint3"/>
    <motor name="actuator4" class="arm" joint="joint4"/>
    <motor name="actuator5" class="wrist" joint="joint5"/>
    <motor name="actuator6" class="wrist" joint="joint6"/>
    <motor name="actuator7" class="wrist" joint="joint7"/>
    <general name="gripper" tendon="split" forcerange="-100 100" ctrlrange="0 255"
             gainprm="0.01568627451 0 0" biastype="affine" biasprm="0 -100 -10"/>
  </actuator>
  <sensor>
    <jointpos name="finger_position" joint="finger_joint1"/>
  </sensor>
  <keyframe>
    <key name="home" qpos="0 0 0 -1.57079 0 1.57079 -0.7853 0.04 0.04"/>
  </keyframe>
</mujoco>

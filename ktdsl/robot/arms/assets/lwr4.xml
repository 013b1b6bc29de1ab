<!--
  KUKA LWR IV+ with a Schunk WSG50-like parallel gripper, authored for ktdsl (no third-party meshes).

  Kinematics (public figures): base->A2 0.31 m, A2->A4 0.40 m, A4->A6 0.39 m, A6->flange 0.078 m.
  All joint angles are zero with the arm straight up. A1, A3, A5, A7 turn about the link's z axis;
  A2, A4, A6 about its y axis (positive angles lean the arm towards +x of the base).
  Limits: +-170 deg on A1/A3/A5/A7, +-120 deg on A2/A4/A6; motors are torque sources (gainprm 1,
  biasprm 0) with ctrlrange = the LWR torque limits 176 176 100 100 100 38 38 Nm. The speed limits
  (110 110 128 128 204 184 184 deg/s) have no MJCF field; ktdsl.robot.arm.VELOCITY_LIMITS holds them.
  Masses: base 2.0 kg + links 14.0 kg = 16 kg; inertias follow from the geometry and these masses
  (MuJoCo and Pinocchio both derive them from the geoms, so the two models agree).

  Gripper: two fingers on slide joints `finger_l`, `finger_r` (0..55 mm each, 110 mm stroke), kept
  symmetric by a joint equality as the WSG50 belt does, moved by one position servo `gripper` on the
  tendon `grip_width` (= finger_l + finger_r, the distance between the pads). The servo is force
  limited through `forcerange` (ktdsl sets it per grasp, up to 80 N); finger damping (100 N·s/m) caps
  each finger's speed at force/damping, 0.4 m/s at the default 40 N (WSG50: up to 420 mm/s).
  Site `tcp` sits between the fingertip pads; its z axis is the approach direction, pointing out of
  the gripper.

  Collisions: every robot geom has contype 2, conaffinity 1, so the robot never collides with itself but
  touches anything with contype bit 1 (MuJoCo's default). Pads are condim 4 with friction 1 and stiff
  contacts (solref 0.004, twice the timestep: ~0.4 mm sink at 40 N); priority 1 makes these win over
  the grasped object's contact parameters.

  A SCENE THAT ATTACHES THIS ARM MUST SET (the attached file's <option> is not carried over):
    <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>
  Without cone="elliptic" and impratio="10" a 0.3 kg bottle slips in the grip.
  Attach with ktdsl.robot.arm.attach_arm(scene_spec, "robot_mount"); element names stay unprefixed.
-->
<mujoco model="lwr4_wsg50">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10"/>

  <default>
    <default class="lwr">
      <geom contype="2" conaffinity="1" margin="0" rgba="1 0.45 0.05 1"/>
      <default class="lwr_pitch">
        <joint axis="0 1 0" range="-2.0943951023931953 2.0943951023931953"/>
      </default>
      <default class="lwr_roll">
        <joint axis="0 0 1" range="-2.9670597283903604 2.9670597283903604"/>
      </default>
      <default class="lwr_dark">
        <geom rgba="0.25 0.25 0.27 1"/>
      </default>
      <default class="wsg_finger">
        <joint type="slide" range="0 0.055" damping="100" armature="0.01" solreflimit="0.004 1"/>
        <geom type="box" rgba="0.6 0.6 0.62 1"/>
      </default>
      <default class="wsg_pad">
        <geom type="box" condim="4" friction="1 0.02 0.0001" priority="1" solref="0.004 1" rgba="0.1 0.1 0.1 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="lwr_base" childclass="lwr">
      <geom name="lwr_base" class="lwr_dark" type="cylinder" pos="0 0 0.055" size="0.08 0.055" mass="2.0"/>
      <body name="lwr_link1" pos="0 0 0.11">
        <joint name="a1" class="lwr_roll" armature="0.3" damping="0.5"/>
        <geom name="lwr_link1" type="capsule" fromto="0 0 0.06 0 0 0.2" size="0.065" mass="2.7"/>
        <body name="lwr_link2" pos="0 0 0.2">
          <joint name="a2" class="lwr_pitch" armature="0.3" damping="0.5"/>
          <geom name="lwr_link2_joint" class="lwr_dark" type="cylinder" fromto="0 -0.07 0 0 0.07 0" size="0.06" mass="0.7"/>
          <geom name="lwr_link2" type="capsule" fromto="0 0 0.02 0 0 0.14" size="0.06" mass="2.0"/>
          <body name="lwr_link3" pos="0 0 0.2">
            <joint name="a3" class="lwr_roll" armature="0.2" damping="0.5"/>
            <geom name="lwr_link3" type="capsule" fromto="0 0 0.06 0 0 0.2" size="0.06" mass="2.5"/>
            <body name="lwr_link4" pos="0 0 0.2">
              <joint name="a4" class="lwr_pitch" armature="0.2" damping="0.5"/>
              <geom name="lwr_link4_joint" class="lwr_dark" type="cylinder" fromto="0 -0.065 0 0 0.065 0" size="0.055" mass="0.6"/>
              <geom name="lwr_link4" type="capsule" fromto="0 0 0.02 0 0 0.135" size="0.055" mass="1.9"/>
              <body name="lwr_link5" pos="0 0 0.195">
                <joint name="a5" class="lwr_roll" armature="0.1" damping="0.3"/>
                <geom name="lwr_link5" type="capsule" fromto="0 0 0.055 0 0 0.15" size="0.055" mass="1.7"/>
                <body name="lwr_link6" pos="0 0 0.195">
                  <joint name="a6" class="lwr_pitch" armature="0.05" damping="0.2"/>
                  <geom name="lwr_link6" class="lwr_dark" type="cylinder" fromto="0 -0.055 0 0 0.055 0" size="0.05" mass="1.6"/>
                  <body name="lwr_link7">
                    <joint name="a7" class="lwr_roll" armature="0.05" damping="0.2"/>
                    <geom name="lwr_link7" class="lwr_dark" type="cylinder" fromto="0 0 0.05 0 0 0.078" size="0.04" mass="0.3"/>
                    <site name="flange" pos="0 0 0.078" size="0.01" group="4"/>
                    <body name="wsg50" pos="0 0 0.078">
                      <geom name="wsg50_adapter" class="lwr_dark" type="cylinder" pos="0 0 0.005" size="0.04 0.005" mass="0.1"/>
                      <geom name="wsg50_housing" class="lwr_dark" type="box" pos="0 0 0.046" size="0.073 0.025 0.036" mass="0.9"/>
                      <site name="tcp" pos="0 0 0.157" size="0.006" rgba="0 1 0 1" group="4"/>
                      <body name="finger_l" pos="0 0 0.082">
                        <joint name="finger_l" class="wsg_finger" axis="1 0 0"/>
                        <geom name="finger_l" class="wsg_finger" pos="0.01 0 0.05" size="0.006 0.012 0.05" mass="0.09"/>
                        <geom name="pad_l" class="wsg_pad" pos="0.002 0 0.075" size="0.002 0.012 0.02" mass="0.01"/>
                      </body>
                      <body name="finger_r" pos="0 0 0.082">
                        <joint name="finger_r" class="wsg_finger" axis="-1 0 0"/>
                        <geom name="finger_r" class="wsg_finger" pos="-0.01 0 0.05" size="0.006 0.012 0.05" mass="0.09"/>
                        <geom name="pad_r" class="wsg_pad" pos="-0.002 0 0.075" size="0.002 0.012 0.02" mass="0.01"/>
                      </body>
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

  <contact>
    <exclude body1="finger_l" body2="finger_r"/>
  </contact>

  <tendon>
    <fixed name="grip_width">
      <joint joint="finger_l" coef="1"/>
      <joint joint="finger_r" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <!-- Near-hard (solimp 0.999): a softer coupling lets gravity pull the fingers 2e-5 m apart, which moves
         their centre of mass off the symmetric model that gravity compensation relies on. -->
    <joint name="finger_sync" joint1="finger_r" joint2="finger_l" polycoef="0 1 0 0 0" solref="0.004 1" solimp="0.999 0.9999 0.001"/>
  </equality>

  <actuator>
    <motor name="a1" joint="a1" ctrlrange="-176 176"/>
    <motor name="a2" joint="a2" ctrlrange="-176 176"/>
    <motor name="a3" joint="a3" ctrlrange="-100 100"/>
    <motor name="a4" joint="a4" ctrlrange="-100 100"/>
    <motor name="a5" joint="a5" ctrlrange="-100 100"/>
    <motor name="a6" joint="a6" ctrlrange="-38 38"/>
    <motor name="a7" joint="a7" ctrlrange="-38 38"/>
    <position name="gripper" tendon="grip_width" kp="2000" ctrlrange="-0.05 0.11" forcerange="-40 40"/>
  </actuator>

</mujoco>

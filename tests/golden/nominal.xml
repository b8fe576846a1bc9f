<?xml version="1.0" encoding="utf-8"?>
<mujoco model="nominal">
  <compiler angle="radian" inertiafromgeom="true" autolimits="true"/>
  <option timestep="0.001" integrator="implicit"/>
  <size njmax="75" nconmax="18" nstack="8192"/>
  <default>
    <joint damping="0.1"/>
    <geom friction="2 0.005 0.0001" contype="1" conaffinity="2"/>
  </default>
  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="5 5 0.25" contype="2" conaffinity="1" rgba="0.8 0.85 0.8 1"/>
    <body name="root" pos="0 0 0.3000163232768618">
      <joint name="slide_x" type="slide" axis="1 0 0"/>
      <joint name="slide_z" type="slide" axis="0 0 1"/>
      <body name="base" pos="0 0 0">
        <geom name="torso" type="box" size="0.125 0.05 0.05" mass="1.706" rgba="0.5 0.5 0.55 1"/>
        <body name="l1_left" pos="-0.0625 0 0">
          <joint name="hip_left" type="hinge" axis="0 -1 0"/>
          <geom name="thigh_left" type="capsule" fromto="0 0 0 0.297 0 0" size="0.03" mass="0.481" rgba="0.25 0.45 0.8 1"/>
          <body name="l2_left" pos="0.297 0 0">
            <joint name="knee_left" type="hinge" axis="0 -1 0"/>
            <geom name="shank_left" type="capsule" fromto="0 0 0 0.302 0 0" size="0.025" mass="0.4851" rgba="0.85 0.55 0.2 1"/>
            <geom name="foot_left" type="sphere" pos="0.302 0 0" size="0.03" mass="0" rgba="0.2 0.2 0.2 1"/>
            <site name="left_tip" pos="0.302 0 0"/>
          </body>
        </body>
        <body name="l1_right" pos="0.0625 0 0">
          <joint name="hip_right" type="hinge" axis="0 -1 0"/>
          <geom name="thigh_right" type="capsule" fromto="0 0 0 0.297 0 0" size="0.03" mass="0.481" rgba="0.25 0.45 0.8 1"/>
          <body name="l2_right" pos="0.297 0 0">
            <joint name="knee_right" type="hinge" axis="0 -1 0"/>
            <geom name="shank_right" type="capsule" fromto="0 0 0 0.302 0 0" size="0.025" mass="0.4851" rgba="0.85 0.55 0.2 1"/>
            <geom name="foot_right" type="sphere" pos="0.302 0 0" size="0.03" mass="0" rgba="0.2 0.2 0.2 1"/>
            <site name="right_tip" pos="0.302 0 0"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="loop" body1="l2_left" body2="l2_right" anchor="0.302 0 0" solref="0.01 1" solimp="0.9 0.95 0.001"/>
  </equality>
  <actuator>
    <motor name="motor_left" joint="hip_left" gear="1" ctrllimited="true" ctrlrange="-19.636409554723574 19.636409554723574"/>
    <motor name="motor_right" joint="hip_right" gear="1" ctrllimited="true" ctrlrange="-19.636409554723574 19.636409554723574"/>
  </actuator>
  <keyframe>
    <key name="start" qpos="0 0 -2.4132230063059996 2.0675834901273653 -0.7283696472837937 -2.0675834901273653"/>
  </keyframe>
</mujoco>

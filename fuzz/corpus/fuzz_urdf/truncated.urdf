<?xml version="1.0" encoding="utf-8"?>
<!-- UR5-style arm, written for dhik's tests from Universal Robots' published UR5 kinematics
     ("DH parameters for calculations of kinematics and dynamics", UR5):
       d1 = 89.159 mm, a2 = -425 mm, a3 = -392.25 mm, d4 = 109.15 mm, d5 = 94.65 mm, d6 = 82.3 mm,
       alpha = 90, 0, 0, 90, -90, 0 deg.
     Laid out the way UR-style URDFs are: every joint turns about its frame's y or z, the arm
     stands along +x of base_link at zero, shoulder and elbow offsets sideways along y
     (135.85 - 119.7 + 93 = 109.15 mm = d4), the pitch origins rounded to rpy="0 1.570796 0",
     a 'base' frame rotated 180 deg about z (UR's controller base, the frame of UR's D-H table),
     and a 'tool0' flange frame. Inertials and visuals are left out; a collision box is kept as
     noise for the reader to skip. -->
<robot name="ur5">
  <link name="base_link">
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <link name="shoulder_link"/>
  <link name="upper_arm_link"/>
  <link name="forearm_link"/>
  <link name="wrist_1_link"/>
  <link name="wrist_2_link"/>
  <link name="wrist_3_link"/>
  <link name="ee_link"/>
  <link name="tool0"/>
  <link name="base"/>

  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0.0 0.0 0.089159" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effor
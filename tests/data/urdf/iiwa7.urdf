<?xml version="1.0"?>
<!--
  iiwa-style arm, written for dhik's tests from KUKA's published LBR iiwa 7 R800 kinematics
  (specification; the D-H table of robots/iiwa7.yaml): d = 340, 400, 400, 126 mm between the
  shoulder, elbow, wrist and flange centres, every a = 0, limits +-170, +-120, +-170, +-120, +-170,
  +-120, +-175 deg.  How each distance is split between two link frames is our own choice (only
  the sums are published); the kinematics depend on the sums alone.

  The quirks of real files: axes alternating 0 0 1 and 0 1 0, two of them reversed (0 0 -1,
  0 -1 0), names as a xacro prefix leaves them, the arm mounted on a table ('world' to the arm's
  base, shifted and turned), attributes spread over lines, tabs, comments between elements.
-->
<robot name="lbr_iiwa_7_r800" xmlns:xacro="http://www.ros.org/wiki/xacro">

	<link name="world"/>
  <link   name = "left_arm/iiwa_link_0" />
  <link name="left_arm/iiwa_link_1"/>   <link name="left_arm/iiwa_link_2"/>
  <link name="left_arm/iiwa_link_3"/>
  <link name="left_arm/iiwa_link_4"/>
  <link name="left_arm/iiwa_link_5"/>
  <link name="left_arm/iiwa_link_6"/>
  <link name="left_arm/iiwa_link_7"/>
  <link name="left_arm/iiwa_link_ee"/>

  <!-- the table mount -->
  <joint name="world_to_left_arm::base" type="fixed">
    <parent link="world"/>
    <child link="left_arm/iiwa_link_0"/>
    <origin xyz="0.5 -0.2 0.75" rpy="0 0 0.5235987755982988"/>
  </joint>

  <joint name="left_arm::iiwa_joint_1" type="revolute">
    <parent link="left_arm/iiwa_link_0"/>   <child link="left_arm/iiwa_link_1"/>
    <origin xyz="0 0 0.15"
            rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.71"/>
  </joint>
  <joint name="left_arm::iiwa_joint_2" type="revolute">
    <parent link="left_arm/iiwa_link_1"/>
    <child link="left_arm/iiwa_link_2"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.71"/>
  </joint>
  <joint name="left_arm::iiwa_joint_3" type="revolute">
    <parent link="left_arm/iiwa_link_2"/>
    <child link="left_arm/iiwa_link_3"/>
    <origin xyz="0 0 0.21" rpy="0 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="1.75"/>
  </joint>
  <joint name="left_arm::iiwa_joint_4" type="revolute">
    <parent link="left_arm/iiwa_link_3"/>
    <child link="left_arm/iiwa_link_4"/>
    <origin xyz="0	0	0.19" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="110" velocity="2.27"/>
  </joint>
  <joint name="left_arm::iiwa_joint_5" type="revolute">
    <parent link="left_arm/iiwa_link_4"/>
    <child link="left_arm/iiwa_link_5"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="2.44"/>
  </joint>
  <joint name="left_arm::iiwa_joint_6" type="revolute">
    <parent link="left_arm/iiwa_link_5"/>
    <child link="left_arm/iiwa_link_6"/>
    <origin xyz="0 0 0.1845" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="40" velocity="3.14"/>
  </joint>
  <joint name="left_arm::iiwa_joint_7" type="revolute">
    <parent link="left_arm/iiwa_link_6"/>
    <child link="left_arm/iiwa_link_7"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900767" upper="3.0543261909900767" effort="40" velocity="3.14"/>
  </joint>
  <joint name="left_arm::iiwa_joint_ee" type="fixed">
    <parent link="left_arm/iiwa_link_7"/>
    <child link="left_arm/iiwa_link_ee"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
  <!-- transmissions and plugins, which a kinematics reader skips -->
  <transmission name="left_arm::iiwa_tran_1"><type>transmission_interface/SimpleTransmission</type></transmission>
  <gazebo><plugin name="gazebo_ros_control" filename="libgazebo_ros_control.so"/></gazebo>
</robot>

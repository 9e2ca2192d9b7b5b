<?xml version="1.0"?>
<!-- Stanford (Scheinman) arm, written for dhik's tests from the kinematic data of Stanford AIM-177
     (Figure 2.3, as given in Corke's Robotics Toolbox; robots/stanford.yaml): d1 = 412 mm,
     d2 = 154 mm, d6 = 263 mm, joint 3 prismatic with limits [304.8, 1270] mm and +-170 deg on the
     revolute joints (both assumed, as in robots/stanford.yaml). Laid out as many URDFs are: every
     joint frame parallel to the base, the axes written as base directions (z, y, z, z, x, z), so the
     prismatic boom and the forearm roll share one line at zero. -->
<robot name="stanford">
  <link name="base_link"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="boom"/>
  <link name="link4"/>
  <link name="link5"/>
  <link name="link6"/>
  <link name="flange"/>
  <joint name="j1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="1" velocity="1"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.412"/><axis xyz="0 1 0"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="1" velocity="1"/>
  </joint>
  <joint name="j3" type="prismatic">
    <parent link="link2"/><child link="boom"/>
    <origin xyz="0 0.154 0"/><axis xyz="0 0 1"/>
    <limit lower="0.3048" upper="1.27" effort="1" velocity="1"/>
  </joint>
  <joint name="j4" type="revolute">
    <parent link="boom"/><child link="link4"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="1" velocity="1"/>
  </joint>
  <joint name="j5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="1" velocity="1"/>
  </joint>
  <joint name="j6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="1" velocity="1"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="link6"/><child link="flange"/>
    <origin xyz="0 0 0.263"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- A SCARA on a vertical lift, written for dhik's tests. The SCARA is the seed paper's Table I(d)
     (robots/scara.yaml): a1 = 250 mm, a2 = 350 mm with alpha2 = 180 deg, a prismatic quill (d3,
     limits [0, 300] mm as robots/scara.yaml assumes) and d4 = 114.5 mm, its revolute joints without
     limits (continuous here). The lift under it (travel 0 to 0.5 m, 0.3 m column, the arm's first
     axis 50 mm off the lift's centre line) is our own. The quill moves down, along 0 0 -1, and the
     last joint turns about 0 0 -1, as alpha2 = 180 makes them. -->
<robot name="scara_lift">
  <link name="base_link"/>
  <link name="carriage"/>
  <link name="link1"/>
  <link name="link2"/>
  <link name="quill"/>
  <link name="flange"/>
  <joint name="lift" type="prismatic">
    <parent link="base_link"/>
    <child link="carriage"/>
    <origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="0.5" effort="1000" velocity="0.2"/>
  </joint>
  <joint name="joint1" type="continuous">
    <parent link="carriage"/>
    <child link="link1"/>
    <origin xyz="0.05 0 0.1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="joint2" type="continuous">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.25 0 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="quill_joint" type="prismatic">
    <parent link="link2"/>
    <child link="quill"/>
    <origin xyz="0.35 0 0"/>
    <axis xyz="0 0 -1"/>
    <limit lower="0" upper="0.3" effort="100" velocity="0.5"/>
  </joint>
  <joint name="joint4" type="continuous">
    <parent link="quill"/>
    <child link="flange"/>
    <origin xyz="0 0 -0.1145"/>
    <axis xyz="0 0 -1"/>
    <limit effort="10" velocity="6"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- A URDF with a NaN in an origin: the error must name this file, line 9, the element and the value. -->
<robot name="bad">
  <link name="a"/><link name="b"/><link name="c"/>
  <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
  <joint name="j2" type="continuous">
    <parent link="b"/>
    <child link="c"/>
    <origin xyz="0 0 0.1" rpy="0 NaN 0"/>
  </joint>
</robot>

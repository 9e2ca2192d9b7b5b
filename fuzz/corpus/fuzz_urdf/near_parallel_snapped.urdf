@0
<robot name="np"><link name="l0"/><link name="l1"/><link name="l2"/><link name="l3"/>
<joint name="a" type="revolute"><parent link="l0"/><child link="l1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3"/></joint>
<joint name="b" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.3 0 0.1" rpy="0 3.14159 0"/><axis xyz="0 0 -1"/><limit lower="-3" upper="3"/></joint>
<joint name="c" type="prismatic"><parent link="l2"/><child link="l3"/><origin xyz="0.000002 0 0.2" rpy="1.5708 0 0"/><axis xyz="0 0 1"/><limit lower="0" upper="0.2"/></joint></robot>

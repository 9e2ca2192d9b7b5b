@0 l2 l1
<robot name="t"><link name="l0"/><link name="l1"/><link name="l2"/>
<joint name="a" type="continuous"><parent link="l0"/><child link="l1"/><origin xyz="0 0 0.1"/></joint>
<joint name="b" type="continuous"><parent link="l1"/><child link="l2"/><origin xyz="0.2 0 0" rpy="1.5708 0 0"/></joint></robot>

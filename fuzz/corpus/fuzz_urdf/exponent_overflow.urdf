<robot name="e"><link name="a"/><link name="b"/>
<joint name="j" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0 0 1e999" rpy="0 -1e-999 0"/><axis xyz="1e308 1e308 0"/><limit lower="-1e308" upper="1e308"/></joint></robot>

<robot name="m"><link name="w"/><link name="a"/><link name="b"/><link name="c"/>
<joint name="free" type="floating"><parent link="w"/><child link="a"/></joint>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1"/></joint>
<joint name="m" type="revolute"><parent link="b"/><child link="c"/><mimic joint="j" multiplier="-1"/><limit lower="-1" upper="1"/></joint></robot>

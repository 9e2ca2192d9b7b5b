<robot name="m"><link name="a"/><link name="b"/>
<joint name="j1" type="continuous"><parent link="nowhere"/><child link="b"/><axis xyz="0 0 1"/></joint></robot>

<?xml version="1.0"?>
<!-- A 2-joint arm whose links carry every kind of collision geometry elude reads. -->
<robot name="shapes">
  <link name="base">
    <collision><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry></collision>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="l1"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <link name="l1">
    <collision><origin xyz="0 0 0.2"/><geometry><cylinder length="0.4" radius="0.05"/></geometry></collision>
    <collision><origin xyz="0 0 0"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0 0 0.4"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision><origin xyz="0.1 0 0.2"/><geometry><cylinder length="0.1" radius="0.02"/></geometry></collision>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/>
  </joint>
  <link name="l2">
    <collision><origin xyz="0 0 0.1" rpy="0.3 0.2 0.1"/><geometry><mesh filename="tetra_ascii.stl" scale="2 1 3"/></geometry></collision>
  </link>
  <joint name="tip_joint" type="fixed">
    <parent link="l2"/><child link="tip"/><origin xyz="0 0 0.3" rpy="0 1.5707963267948966 0"/>
  </joint>
  <link name="tip">
    <collision><origin xyz="0 0 0.02"/><geometry><box size="0.3 0.04 0.06"/></geometry></collision>
  </link>
</robot>

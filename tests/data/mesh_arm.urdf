<?xml version="1.0"?>
<!-- A 3-joint arm whose collision geometry is meshes except for link2 (a cylinder): elude reads no
     radius from a mesh, so a scenario with obstacles must set [robot] link_radius. -->
<robot name="mesh_arm">
  <link name="base"/>
  <link name="link1">
    <collision><geometry><mesh filename="package://mesh_arm/meshes/link1.stl"/></geometry></collision>
  </link>
  <link name="link2">
    <collision>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.4"/></geometry>
    </collision>
  </link>
  <link name="link3">
    <collision><geometry><mesh filename="package://mesh_arm/meshes/link3.stl"/></geometry></collision>
  </link>
  <link name="tool"/>
  <joint name="j1" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="2"/>
  </joint>
  <joint name="j2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <joint name="j3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="2"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="link3"/><child link="tool"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
  </joint>
</robot>

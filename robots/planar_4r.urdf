<?xml version="1.0"?>
<!--
  The planar 4R arm of Perdereau, Passi and Drouin (Robotics and Autonomous Systems, 2002): four
  revolute joints about z, links of 0.5 m along x, joint range [-pi, pi]. Kinematically identical to
  elude's Chain::planar(&[0.5; 4], 0.05) (same link and joint names).

  Mass properties (plausible, not from the paper): each link is a uniform rod of 1 kg per 0.5 m,
  centre of mass at mid-link, Iyy = Izz = m l^2 / 12 = 0.0208333 kg m^2 about the centre of mass,
  and a small Ixx = m r^2 / 2 = 0.00125 kg m^2 (r = 0.05 m). Collision: a cylinder of radius 0.05 m
  along each link.
-->
<robot name="planar_4r">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00125" ixy="0" ixz="0" iyy="0.020833333333333332" iyz="0" izz="0.020833333333333332"/>
    </inertial>
    <collision>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.5"/></geometry>
    </collision>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00125" ixy="0" ixz="0" iyy="0.020833333333333332" iyz="0" izz="0.020833333333333332"/>
    </inertial>
    <collision>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.5"/></geometry>
    </collision>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00125" ixy="0" ixz="0" iyy="0.020833333333333332" iyz="0" izz="0.020833333333333332"/>
    </inertial>
    <collision>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.5"/></geometry>
    </collision>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00125" ixy="0" ixz="0" iyy="0.020833333333333332" iyz="0" izz="0.020833333333333332"/>
    </inertial>
    <collision>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.05" length="0.5"/></geometry>
    </collision>
  </link>
  <link name="tip"/>

  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="0"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link4"/>
    <child link="tip"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
  </joint>
</robot>

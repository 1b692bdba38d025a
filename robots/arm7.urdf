<?xml version="1.0"?>
<!--
  arm7: a 7-joint spatial arm with the kinematics of the KUKA LBR iiwa 14 R820.

  Source of the kinematic data: KUKA Roboter GmbH, "LBR iiwa 7 R800, LBR iiwa 14 R820 -
  Specification" (Spez LBR iiwa V7), principal dimensions and axis data of the LBR iiwa 14 R820:
  base to axis A2: 360 mm, A2 to A4: 420 mm, A4 to A6: 400 mm, A6 to the flange: 126 mm;
  axis ranges A1, A3, A5 +/-170 deg, A2, A4, A6 +/-120 deg, A7 +/-175 deg; maximum speeds
  85, 85, 100, 75, 130, 135, 135 deg/s; maximum torques 320, 320, 176, 176, 110, 40, 40 N m.
  Written by hand for elude from that table; it is not a vendor file.

  Frames: all joint frames are parallel to the base frame at q = 0 (arm straight up along z).
  Axes: A1, A3, A5, A7 about z; A2, A6 about y; A4 about -y. The joints on a common line (A1/A3,
  A3/A5, A5/A7) may sit anywhere along it without changing the kinematics; they are placed at
  0.1575, 0.5645, 0.9645 and 1.2610 m (A2 at 0.36 m, A4 at 0.78 m, A6 at 1.18 m) so that every
  link has a body of plausible length. The tool frame is the flange, 1.306 m above the base at q = 0.

  Mass properties and collision radii are plausible values, not vendor data (total 29.9 kg as in the
  specification, 12.4 kg of it in the fixed base): each link is a uniform solid cylinder of the given radius along its
  own z from its joint to the next, Ixx = Iyy = m (3 r^2 + l^2) / 12 and Izz = m r^2 / 2 about the
  centre of mass at mid-link.
-->
<robot name="arm7">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.07875" rpy="0 0 0"/>
      <mass value="12.4"/>
      <inertia ixx="0.0507431" ixy="0" ixz="0" iyy="0.0507431" iyz="0" izz="0.05022"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.07875" rpy="0 0 0"/>
      <geometry><cylinder radius="0.09" length="0.1575"/></geometry>
    </collision>
  </link>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.10125" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0200687" ixy="0" ixz="0" iyy="0.0200687" iyz="0" izz="0.0128"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.10125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.2025"/></geometry>
    </collision>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0 0 0.10225" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.0203401" ixy="0" ixz="0" iyy="0.0203401" iyz="0" izz="0.0128"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.10225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.08" length="0.2045"/></geometry>
    </collision>
  </link>
  <link name="link3">
    <inertial>
      <origin xyz="0 0 0.10775" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.0152851" ixy="0" ixz="0" iyy="0.0152851" iyz="0" izz="0.00735"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.10775" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.2155"/></geometry>
    </collision>
  </link>
  <link name="link4">
    <inertial>
      <origin xyz="0 0 0.09225" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.0109666" ixy="0" ixz="0" iyy="0.0109666" iyz="0" izz="0.006615"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.09225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.1845"/></geometry>
    </collision>
  </link>
  <link name="link5">
    <inertial>
      <origin xyz="0 0 0.10775" rpy="0 0 0"/>
      <mass value="1.7"/>
      <inertia ixx="0.00810904" ixy="0" ixz="0" iyy="0.00810904" iyz="0" izz="0.00306"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.10775" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2155"/></geometry>
    </collision>
  </link>
  <link name="link6">
    <inertial>
      <origin xyz="0 0 0.0405" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.00260415" ixy="0" ixz="0" iyy="0.00260415" iyz="0" izz="0.00324"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0405" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.081"/></geometry>
    </collision>
  </link>
  <link name="link7">
    <inertial>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0002025" ixy="0" ixz="0" iyy="0.0002025" iyz="0" izz="0.00030375"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.0225" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.045"/></geometry>
    </collision>
  </link>
  <link name="tool">
    <!-- A tool (gripper) 0.16 m long on the flange (collision only: no mass in the dynamic model). -->
    <collision>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><box size="0.06 0.08 0.16"/></geometry>
    </collision>
  </link>

  <joint name="joint1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="320" velocity="1.48353"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0 0.2025" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="320" velocity="1.48353"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.2045" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="176" velocity="1.74533"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="176" velocity="1.309"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5"/>
    <origin xyz="0 0 0.1845" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" effort="110" velocity="2.26893"/>
  </joint>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" effort="40" velocity="2.35619"/>
  </joint>
  <joint name="joint7" type="revolute">
    <parent link="link6"/>
    <child link="link7"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05433" upper="3.05433" effort="40" velocity="2.35619"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="link7"/>
    <child link="tool"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>
</robot>

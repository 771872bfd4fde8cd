<?xml version="1.0"?>
<!--
  mm2link_diffdrive: the paper's 2-link mobile manipulator (Table I) on a DIFFERENTIAL-DRIVE base,
  as pinned down by robot_spec.md ("Differential-drive model").  Identical to mm2link.urdf except
  that the two wheels are continuous joints about their local y axis instead of fixed joints:

    wheel_right_joint  at (0, -0.3, 0) in base_link, axis +y
    wheel_left_joint   at (0, +0.3, 0) in base_link, axis +y
  (Pinocchio orders the joints joint_1, joint_2, wheel_left_joint, wheel_right_joint; smc_mm maps
  them onto the paper's eta = (wr, wl) by name.)

  Each wheel: mass Mw = 1 kg, radius R = 0.1 m (visual cylinder, read by smc_mm as the rolling
  radius), inertia about its centre diag(0.01, 0.02, 0.01) kg m^2 (spin Jw = 0.02 about y, each
  diameter 0.01).  Half-track 0.3 m (the wheel origins), axle midpoint at the base origin (the base
  COM), so the arm's joint_1 sits B = 0.25 m ahead of the axle.

  No root joint here: smc_mm adds Pinocchio's planar joint (x, y, yaw) in code and constrains it
  by rolling without slip (smc_mm/bases/diff_drive.py): forward speed R (wr + wl) / 2, yaw rate
  R (wr - wl) / (2 * 0.3), no lateral velocity at the axle.  A positive wheel rate about +y rolls the
  wheel forward (+x).  Base body: 50 kg, inertia diag(1, 1, 1) kg m^2 about its COM.
  The wheel <limit> values (20 N m, 20 rad/s) are not from the paper (it gives no base limit); they
  only keep a URDF reader happy.  Scenario files set wheel torque limits in [actuators].
  The arm (joint_1, joint_2, link inertias, ee frame) is mm2link.urdf's; see its comment.
-->
<robot name="mm2link_diffdrive">
  <material name="base_grey"><color rgba="0.55 0.57 0.60 1.0"/></material>
  <material name="wheel_black"><color rgba="0.12 0.12 0.12 1.0"/></material>
  <material name="link_orange"><color rgba="0.95 0.55 0.15 1.0"/></material>
  <material name="link_blue"><color rgba="0.20 0.45 0.85 1.0"/></material>

  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="50.0"/>
      <inertia ixx="1.0" ixy="0" ixz="0" iyy="1.0" iyz="0" izz="1.0"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <geometry><box size="0.7 0.5 0.2"/></geometry>
      <material name="base_grey"/>
    </visual>
    <visual>
      <origin xyz="0.25 0 0.25" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.1"/></geometry>
      <material name="base_grey"/>
    </visual>
  </link>



  <link name="wheel_right">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.04"/></geometry>
      <material name="wheel_black"/>
    </visual>
  </link>

  <joint name="wheel_right_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_right"/>
    <origin xyz="0 -0.3 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="20.0" velocity="20.0"/>
  </joint>

  <link name="wheel_left">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.1" length="0.04"/></geometry>
      <material name="wheel_black"/>
    </visual>
  </link>

  <joint name="wheel_left_joint" type="continuous">
    <parent link="base_link"/>
    <child link="wheel_left"/>
    <origin xyz="0 0.3 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="20.0" velocity="20.0"/>
  </joint>

  <link name="link_1">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.1035" iyz="0" izz="0.1035"/>
    </inertial>
    <visual>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.03" length="0.5"/></geometry>
      <material name="link_orange"/>
    </visual>
  </link>
  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0.25 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="34.67" velocity="2.8395"/>
  </joint>

  <link name="link_2">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0625" iyz="0" izz="0.0625"/>
    </inertial>
    <visual>
      <origin xyz="0.25 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.025" length="0.5"/></geometry>
      <material name="link_blue"/>
    </visual>
  </link>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="6.45" velocity="2.6875"/>
  </joint>

  <link name="ee">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.035"/></geometry>
      <material name="link_blue"/>
    </visual>
  </link>
  <joint name="ee_fixed" type="fixed">
    <parent link="link_2"/>
    <child link="ee"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!--
  mm2link: the 2-link mobile manipulator of "Trajectory Tracking of a 2-Link Mobile Manipulator
  Using Sliding Mode Control Method" (Table I), holonomic variant, as pinned down by robot_spec.md.

  No root joint here: smc_mm adds Pinocchio's planar joint (x, y, yaw) at the base COM in code,
  because Pinocchio ignores the axis of a URDF <joint type="planar">.
  World z is up; every joint axis is +z, so gravity loads no arm joint.

  How each Table I value was read (SI units throughout):
    Mb = 50      base_link mass 50 kg; its frame origin is the base COM.
    J0 = 1       base_link inertia about its COM diag(1, 1, 1) kg m^2 (only Izz acts in the plane).
    Mw = 1       each wheel 1 kg.
    R  = 0.1     wheel radius 0.1 m (visual cylinder; dynamics unaffected in the holonomic variant).
    Jw = 0.02    wheel inertia about its spin axis (local y) 0.02 kg m^2; each diameter 0.01 (thin disc).
                 Wheels sit at (0, +-0.3, 0) in the base frame (half-track 0.3 m: not in the paper,
                 chosen in robot_spec.md) and are FIXED to the base (holonomic / omni model), so the
                 planar body has mass 52 kg and yaw inertia 1 + 2*(0.01 + 1*0.3^2) = 1.2 kg m^2.
    B  = 0.25    joint_1 sits 0.25 m ahead of the base COM, at (0.25, 0, 0.3) (the 0.3 m height is
                 visual only; it changes no planar dynamics).
    L1 = 0.5     joint_2 sits at the tip of link_1, (0.5, 0, 0) in the link_1 frame.
    M1 = 5       link_1 mass 5 kg, COM at (0.25, 0, 0) (uniform rod).
    J1 = 0.416   read as link_1's inertia ABOUT JOINT 1 (= M1 L1^2 / 3 for a uniform rod, 0.4167);
                 the COM inertia about z is therefore J1 - M1 (L1/2)^2 = 0.416 - 0.3125 = 0.1035.
    L2 = 0.5     the end-effector frame `ee` sits at the tip of link_2, (0.5, 0, 0) in the link_2 frame.
    M2 = 3       link_2 mass 3 kg, COM at (0.25, 0, 0).
    J2 = 0.0625  read as link_2's inertia ABOUT ITS COM (= M2 L2^2 / 12 = 0.0625).
    Inertia about the links' x and y axes does not act in the plane: ixx = 0.001, iyy = izz (rod).
    K11, K12, K21, K22 (Eq. 23 actuator envelope) are not URDF data: see smc_mm/actuators.py.
    The URDF <limit effort> of each arm joint is its stall torque K_i1 (34.67 and 6.45 N m) and
    <limit velocity> the speed at which Eq. 23's envelope reaches zero, K_i1 / K_i2 (2.84 and 2.69 rad/s).
-->
<robot name="mm2link">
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
  <joint name="wheel_left_fixed" type="fixed">
    <parent link="base_link"/>
    <child link="wheel_left"/>
    <origin xyz="0 0.3 0" rpy="0 0 0"/>
  </joint>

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
  <joint name="wheel_right_fixed" type="fixed">
    <parent link="base_link"/>
    <child link="wheel_right"/>
    <origin xyz="0 -0.3 0" rpy="0 0 0"/>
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

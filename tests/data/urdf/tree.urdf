<?xml version="1.0"?>
<!-- A test robot for trajscale's multibody tests: a tree (two branches) with prismatic,
     revolute and continuous joints, unaligned and unnormalized axes, rotated origins and
     inertials, and links merged over fixed joints (one massless, one carrying mass). Joint names
     are not in file order, so the Pinocchio (sorted-by-name) numbering is exercised. -->
<robot name="tree">
  <link name="base">
    <inertial><mass value="5"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <link name="mount"/>
  <link name="carriage">
    <inertial>
      <origin xyz="0.01 -0.02 0.05" rpy="0.1 0.2 0.3"/>
      <mass value="2.0"/>
      <inertia ixx="0.02" ixy="0.001" ixz="-0.002" iyy="0.03" iyz="0.0005" izz="0.025"/>
    </inertial>
  </link>
  <link name="arm1">
    <inertial>
      <origin xyz="0.15 0.0 0.02" rpy="0 0.4 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <link name="arm1_plate">
    <inertial>
      <origin xyz="0.0 0.03 0.0" rpy="0.5 0 -0.2"/>
      <mass value="0.4"/>
      <inertia ixx="0.001" ixy="0.0001" ixz="0" iyy="0.0012" iyz="0" izz="0.0009"/>
    </inertial>
  </link>
  <link name="wrist">
    <inertial>
      <origin xyz="0.0 0.0 0.04"/>
      <mass value="0.8"/>
      <inertia ixx="0.002" ixy="0" ixz="0.0003" iyy="0.0025" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="finger">
    <inertial>
      <origin xyz="0.02 0.0 0.01" rpy="-0.3 0.1 0.7"/>
      <mass value="0.3"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
  <link name="tool"/>
  <link name="side_link">
    <inertial>
      <origin xyz="0.0 0.1 0.0"/>
      <mass value="0.6"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.002"/>
    </inertial>
  </link>

  <joint name="mount_joint" type="fixed">
    <parent link="base"/><child link="mount"/>
    <origin xyz="0 0 0.3" rpy="0 0 0.5"/>
  </joint>
  <joint name="lift" type="prismatic">
    <parent link="mount"/><child link="carriage"/>
    <origin xyz="0.05 0 0.1" rpy="0.2 0 0"/>
    <axis xyz="0 0 2"/>
    <limit lower="-0.2" upper="0.5" effort="200" velocity="0.5"/>
  </joint>
  <joint name="yaw" type="revolute">
    <parent link="carriage"/><child link="arm1"/>
    <origin xyz="0 0.02 0.12" rpy="0.3 -0.2 0.1"/>
    <axis xyz="0.3 0.5 0.8"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="2.0"/>
  </joint>
  <joint name="plate_joint" type="fixed">
    <parent link="arm1"/><child link="arm1_plate"/>
    <origin xyz="0.1 0.0 0.05" rpy="0 0.3 0.6"/>
  </joint>
  <joint name="roll" type="continuous">
    <parent link="arm1"/><child link="wrist"/>
    <origin xyz="0.3 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="wrist"/><child link="finger"/>
    <origin xyz="0 0.01 0.08"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.05" upper="0.05" effort="20" velocity="0.3"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="finger"/><child link="tool"/>
    <origin xyz="0.03 0 0.02" rpy="0.1 0.2 0.3"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="arm1"/><child link="side_link"/>
    <origin xyz="0.1 0.05 0" rpy="-0.4 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="1.5" effort="30" velocity="3.0"/>
  </joint>
</robot>

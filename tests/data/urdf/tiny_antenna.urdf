<?xml version="1.0"?>
<!-- A two-joint arm carrying TIAGo's 1 mg antenna (example-robot-data 6.0.0, tiago.urdf,
     base_antenna_left_link): its rotational inertia has the principal moments -3.5e-8, 3.6e-8 and
     9.1e-8 kg·m², physically impossible but negligible against the arm's (0.2 kg·m²). -->
<robot name="tiny_antenna">
  <link name="base"/>
  <link name="upper">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="fore">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <link name="antenna">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.000001"/>
      <inertia ixx="0.00000002371" ixy="0.00000006119" ixz="0.00000001179" iyy="0.00000002833" iyz="0.00000000774" izz="0.00000003849"/>
    </inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper"/>
    <axis xyz="0 0 1"/>
    <limit effort="50" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/>
    <child link="fore"/>
    <origin xyz="0 0 0.4" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="20" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="antenna_mount" type="fixed">
    <parent link="fore"/>
    <child link="antenna"/>
    <origin xyz="0.3 0.02 0.01" rpy="0 0 0"/>
  </joint>
</robot>

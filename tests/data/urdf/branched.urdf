<?xml version="1.0"?>
<!-- A torso with a one-joint head (a sonar fixed on it, as Baxter's) and a three-joint arm whose
     last link carries a tool flange and a finger with its tip (fixed, as Kinova's j2s6s200). The
     last link depth first is the sonar; the arm's two leaves tie on joints, the flange is nearer. -->
<robot name="branched">
  <link name="torso">
    <inertial><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <link name="head">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="sonar"/>
  <link name="arm_1">
    <inertial><origin xyz="0 0 0.1"/><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="arm_2">
    <inertial><origin xyz="0.15 0 0"/><mass value="1.5"/><inertia ixx="0.005" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="arm_3">
    <inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.003" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="flange"/>
  <link name="finger">
    <inertial><mass value="0.05"/><inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <link name="finger_tip"/>
  <joint name="arm_joint_1" type="revolute">
    <parent link="torso"/><child link="arm_1"/><origin xyz="0.2 0 0.5"/><axis xyz="0 0 1"/>
    <limit effort="50" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="arm_joint_2" type="revolute">
    <parent link="arm_1"/><child link="arm_2"/><origin xyz="0 0 0.2"/><axis xyz="0 1 0"/>
    <limit effort="50" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="arm_joint_3" type="revolute">
    <parent link="arm_2"/><child link="arm_3"/><origin xyz="0.3 0 0"/><axis xyz="0 1 0"/>
    <limit effort="20" lower="-3" upper="3" velocity="2"/>
  </joint>
  <joint name="arm_to_flange" type="fixed">
    <parent link="arm_3"/><child link="flange"/><origin xyz="0.2 0 0"/>
  </joint>
  <joint name="arm_to_finger" type="fixed">
    <parent link="arm_3"/><child link="finger"/><origin xyz="0.2 0.03 0"/>
  </joint>
  <joint name="finger_to_tip" type="fixed">
    <parent link="finger"/><child link="finger_tip"/><origin xyz="0.05 0 0"/>
  </joint>
  <joint name="head_pan" type="revolute">
    <parent link="torso"/><child link="head"/><origin xyz="0 0 0.8"/><axis xyz="0 0 1"/>
    <limit effort="10" lower="-1.5" upper="1.5" velocity="2"/>
  </joint>
  <joint name="head_to_sonar" type="fixed">
    <parent link="head"/><child link="sonar"/><origin xyz="0 0 0.1"/>
  </joint>
</robot>

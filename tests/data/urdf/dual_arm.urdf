<?xml version="1.0"?>
<!-- A test robot for trajscale's multibody tests: two 6-joint arms on a turning torso (13 revolute
     and continuous joints), each with a two-finger gripper whose second finger mimics the first
     (multiplier, offset): 15 coordinates, 17 moving joints. Unaligned axes, rotated origins and
     inertials, fixed links merged, <dynamics> on some joints, and elements a dynamics model
     ignores (<transmission>, <gazebo>, <safety_controller>). The link right_upper has a principal
     moment of -3.5e-8 kg·m² (rounding in a published description; Pinocchio loads it). -->
<robot name="dual_arm">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="20.0"/>
      <inertia ixx="1.2" ixy="0" ixz="0" iyy="1.1" iyz="0" izz="0.9"/>
    </inertial>
  </link>
  <link name="torso">
    <inertial>
      <origin xyz="0.01 -0.02 0.3" rpy="0.1 0 0.2"/>
      <mass value="8.0"/>
      <inertia ixx="0.4" ixy="0.01" ixz="-0.005" iyy="0.35" iyz="0.002" izz="0.12"/>
    </inertial>
  </link>
  <link name="left_mount"></link>
  <link name="left_shoulder_pan">
    <inertial>
      <origin xyz="0.002 -0.008 0.083" rpy="0.01 -0.46 -0.07"/>
      <mass value="2.93"/>
      <inertia ixx="0.02045" ixy="0.001022" ixz="-0.000614" iyy="0.02373" iyz="0.000409" izz="0.00877"/>
    </inertial>
  </link>
  <link name="left_shoulder_lift">
    <inertial>
      <origin xyz="0.027 0.005 0.1" rpy="0.48 -0.45 0.36"/>
      <mass value="2.731"/>
      <inertia ixx="0.01787" ixy="0.000894" ixz="-0.000536" iyy="0.01768" iyz="0.000357" izz="0.01163"/>
    </inertial>
  </link>
  <link name="left_upper">
    <inertial>
      <origin xyz="0.008 -0.008 0.107" rpy="-0.44 -0.44 -0.29"/>
      <mass value="2.123"/>
      <inertia ixx="0.01745" ixy="0.000873" ixz="-0.000523" iyy="0.01697" iyz="0.000349" izz="0.01104"/>
    </inertial>
  </link>
  <link name="left_elbow">
    <inertial>
      <origin xyz="0.012 -0.015 0.109" rpy="0.03 0.38 0.23"/>
      <mass value="1.834"/>
      <inertia ixx="0.01386" ixy="0.000693" ixz="-0.000416" iyy="0.01414" iyz="0.000277" izz="0.00995"/>
    </inertial>
  </link>
  <link name="left_forearm">
    <inertial>
      <origin xyz="-0.028 0.01 0.118" rpy="0.07 0.38 -0.19"/>
      <mass value="1.367"/>
      <inertia ixx="0.01227" ixy="0.000614" ixz="-0.000368" iyy="0.01179" iyz="0.000245" izz="0.00731"/>
    </inertial>
  </link>
  <link name="left_wrist">
    <inertial>
      <origin xyz="0.01 -0.026 0.115" rpy="0.15 0.49 0.32"/>
      <mass value="0.982"/>
      <inertia ixx="0.01002" ixy="0.000501" ixz="-0.000301" iyy="0.0128" iyz="0.0002" izz="0.00591"/>
    </inertial>
  </link>
  <link name="left_tool"></link>
  <link name="left_finger_a">
    <inertial>
      <origin xyz="0 0.01 0.02" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="2e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <link name="left_finger_b">
    <inertial>
      <origin xyz="0 -0.01 0.02" rpy="0.2 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="2.5e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="1.2e-05"/>
    </inertial>
  </link>
  <link name="right_mount"></link>
  <link name="right_shoulder_pan">
    <inertial>
      <origin xyz="-0.026 0.016 0.086" rpy="-0.25 -0.11 0.37"/>
      <mass value="2.809"/>
      <inertia ixx="0.02139" ixy="0.001069" ixz="-0.000642" iyy="0.02069" iyz="0.000428" izz="0.00956"/>
    </inertial>
  </link>
  <link name="right_shoulder_lift">
    <inertial>
      <origin xyz="-0.005 -0.008 0.124" rpy="0.46 -0.35 -0.32"/>
      <mass value="2.753"/>
      <inertia ixx="0.01996" ixy="0.000998" ixz="-0.000599" iyy="0.02486" iyz="0.000399" izz="0.01021"/>
    </inertial>
  </link>
  <link name="right_upper">
    <inertial>
      <origin xyz="0 0.01 0.12" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.0105" ixy="0.010500035" ixz="0" iyy="0.0105" iyz="0" izz="0.024"/>
    </inertial>
  </link>
  <link name="right_elbow">
    <inertial>
      <origin xyz="-0.006 -0.024 0.112" rpy="-0.44 -0.43 -0.29"/>
      <mass value="1.912"/>
      <inertia ixx="0.01512" ixy="0.000756" ixz="-0.000454" iyy="0.01843" iyz="0.000302" izz="0.00842"/>
    </inertial>
  </link>
  <link name="right_forearm">
    <inertial>
      <origin xyz="-0.028 0.022 0.111" rpy="-0.35 -0.25 -0.15"/>
      <mass value="1.2"/>
      <inertia ixx="0.01045" ixy="0.000522" ixz="-0.000313" iyy="0.00983" iyz="0.000209" izz="0.0057"/>
    </inertial>
  </link>
  <link name="right_wrist">
    <inertial>
      <origin xyz="-0.024 -0.009 0.093" rpy="0.33 -0.34 -0.48"/>
      <mass value="1.197"/>
      <inertia ixx="0.0089" ixy="0.000445" ixz="-0.000267" iyy="0.00973" iyz="0.000178" izz="0.00387"/>
    </inertial>
  </link>
  <link name="right_tool"></link>
  <link name="right_finger_a">
    <inertial>
      <origin xyz="0 0.01 0.02" rpy="0 0 0"/>
      <mass value="0.1"/>
      <inertia ixx="2e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="1e-05"/>
    </inertial>
  </link>
  <link name="right_finger_b">
    <inertial>
      <origin xyz="0 -0.01 0.02" rpy="0.2 0 0"/>
      <mass value="0.12"/>
      <inertia ixx="2.5e-05" ixy="0" ixz="0" iyy="3e-05" iyz="0" izz="1.2e-05"/>
    </inertial>
  </link>
  <joint name="torso_joint" type="revolute">
    <parent link="base"/><child link="torso"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="200" velocity="1.5"/>
    <dynamics damping="2.0" friction="1.5"/>
  </joint>
  <joint name="left_mount_joint" type="fixed">
    <parent link="torso"/><child link="left_mount"/>
    <origin xyz="0.05 0.22 0.5" rpy="0.4 0.1 0.2"/>
  </joint>
  <joint name="left_shoulder_pan_joint" type="revolute">
    <parent link="left_mount"/><child link="left_shoulder_pan"/>
    <origin xyz="-0.017 0.03 0.1" rpy="-0.25 -0.05 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.9" effort="150" velocity="2.0"/>
    <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <joint name="left_shoulder_lift_joint" type="revolute">
    <parent link="left_shoulder_pan"/><child link="left_shoulder_lift"/>
    <origin xyz="-0.008 0.03 0.25" rpy="-0.21 -0.23 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.6999999999999997" upper="2.8" effort="130" velocity="2.2"/>
    <safety_controller soft_lower_limit="-2" soft_upper_limit="2" k_position="10" k_velocity="1"/>
  </joint>
  <joint name="left_upper_joint" type="revolute">
    <parent link="left_shoulder_lift"/><child link="left_upper"/>
    <origin xyz="0.007 0.03 0.1" rpy="-0.04 -0.11 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.5999999999999996" upper="2.6999999999999997" effort="110" velocity="2.4"/>
    <dynamics damping="0.7" friction="0.4"/>
  </joint>
  <joint name="left_elbow_joint" type="revolute">
    <parent link="left_upper"/><child link="left_elbow"/>
    <origin xyz="-0.008 0.03 0.25" rpy="0.29 -0.23 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5999999999999996" effort="90" velocity="2.6"/>
  </joint>
  <joint name="left_forearm_joint" type="revolute">
    <parent link="left_elbow"/><child link="left_forearm"/>
    <origin xyz="0.008 0.03 0.1" rpy="0.06 0.05 0"/><axis xyz="0.3 0 1"/>
    <limit lower="-2.4" upper="2.5" effort="70" velocity="2.8"/>
    <dynamics damping="0.9" friction="0.8"/>
  </joint>
  <joint name="left_wrist_joint" type="continuous">
    <parent link="left_forearm"/><child link="left_wrist"/>
    <origin xyz="-0.009 0.03 0.1" rpy="-0.07 0.1 0"/><axis xyz="0 0.6 0.8"/>
    <limit effort="20" velocity="3.0"/>
  </joint>
  <joint name="left_tool_joint" type="fixed">
    <parent link="left_wrist"/><child link="left_tool"/>
    <origin xyz="0 0 0.12" rpy="0 0 0.3"/>
  </joint>
  <joint name="left_finger_a_joint" type="prismatic">
    <parent link="left_wrist"/><child link="left_finger_a"/>
    <origin xyz="0 0.01 0.09" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="50" velocity="0.2"/>
    <dynamics damping="3.0" friction="1.0"/>
  </joint>
  <joint name="left_finger_b_joint" type="prismatic">
    <parent link="left_wrist"/><child link="left_finger_b"/>
    <origin xyz="0 -0.01 0.09" rpy="0 0 0"/><axis xyz="0 -1 0.2"/>
    <limit lower="0" upper="0.04" effort="50" velocity="0.2"/>
    <mimic joint="left_finger_a_joint" multiplier="0.8" offset="0.005"/>
    <dynamics damping="1.0" friction="0.5"/>
  </joint>
  <joint name="right_mount_joint" type="fixed">
    <parent link="torso"/><child link="right_mount"/>
    <origin xyz="0.05 -0.22 0.5" rpy="-0.4 0.1 -0.2"/>
  </joint>
  <joint name="right_shoulder_pan_joint" type="revolute">
    <parent link="right_mount"/><child link="right_shoulder_pan"/>
    <origin xyz="-0.017 -0.03 0.1" rpy="-0.03 0.03 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.9" effort="150" velocity="2.0"/>
    <dynamics damping="0.5" friction="0.0"/>
  </joint>
  <joint name="right_shoulder_lift_joint" type="revolute">
    <parent link="right_shoulder_pan"/><child link="right_shoulder_lift"/>
    <origin xyz="-0.011 -0.03 0.25" rpy="-0.16 -0.01 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.6999999999999997" upper="2.8" effort="130" velocity="2.2"/>
    <safety_controller soft_lower_limit="-2" soft_upper_limit="2" k_position="10" k_velocity="1"/>
  </joint>
  <joint name="right_upper_joint" type="revolute">
    <parent link="right_shoulder_lift"/><child link="right_upper"/>
    <origin xyz="0.007 -0.03 0.1" rpy="-0.27 0.24 0"/><axis xyz="1 0 0"/>
    <limit lower="-2.5999999999999996" upper="2.6999999999999997" effort="110" velocity="2.4"/>
    <dynamics damping="0.7" friction="0.4"/>
  </joint>
  <joint name="right_elbow_joint" type="revolute">
    <parent link="right_upper"/><child link="right_elbow"/>
    <origin xyz="-0.014 -0.03 0.25" rpy="-0.1 -0.27 0"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5999999999999996" effort="90" velocity="2.6"/>
  </joint>
  <joint name="right_forearm_joint" type="revolute">
    <parent link="right_elbow"/><child link="right_forearm"/>
    <origin xyz="-0.005 -0.03 0.1" rpy="-0.23 0.21 0"/><axis xyz="0.3 0 1"/>
    <limit lower="-2.4" upper="2.5" effort="70" velocity="2.8"/>
    <dynamics damping="0.9" friction="0.8"/>
  </joint>
  <joint name="right_wrist_joint" type="revolute">
    <parent link="right_forearm"/><child link="right_wrist"/>
    <origin xyz="0.018 -0.03 0.1" rpy="0.02 -0.21 0"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-2.3" upper="2.4" effort="50" velocity="3.0"/>
  </joint>
  <joint name="right_tool_joint" type="fixed">
    <parent link="right_wrist"/><child link="right_tool"/>
    <origin xyz="0 0 0.12" rpy="0 0 0.3"/>
  </joint>
  <joint name="right_finger_a_joint" type="prismatic">
    <parent link="right_wrist"/><child link="right_finger_a"/>
    <origin xyz="0 0.01 0.09" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="50" velocity="0.2"/>
    <dynamics damping="3.0" friction="1.0"/>
  </joint>
  <joint name="right_finger_b_joint" type="prismatic">
    <parent link="right_wrist"/><child link="right_finger_b"/>
    <origin xyz="0 -0.01 0.09" rpy="0 0 0"/><axis xyz="0 -1 0.2"/>
    <limit lower="0" upper="0.04" effort="50" velocity="0.2"/>
    <mimic joint="right_finger_a_joint" multiplier="1.0" offset="0.0"/>
    <dynamics damping="1.0" friction="0.5"/>
  </joint>
  <transmission name="torso_transmission">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="torso_joint"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="torso_motor"><mechanicalReduction>50</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="torso"><material>Gazebo/Grey</material></gazebo>
</robot>

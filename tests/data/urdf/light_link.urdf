<?xml version="1.0"?>
<!-- A test pendulum: one revolute joint about y, one link of 0.01 kg whose centre of mass is
     0.05 m out along x, 7.5e-5 kg·m² about it: 1e-4 kg·m² about the joint. Its gravity torque is
     m·g·l·cos(q) = 4.905e-3·cos(q) N·m towards q > 0 (x turns towards −z). -->
<robot name="light_link">
  <link name="base"/>
  <link name="link">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="0.01"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="7.5e-5" iyz="0" izz="7.5e-5"/>
    </inertial>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="base"/>
    <child link="link"/>
    <axis xyz="0 1 0"/>
    <limit effort="1.0" lower="-3.14" upper="3.14" velocity="10.0"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- warn: 14:7 link/inertial/origin/xyz link 'l2': the centre of mass is 198 m from the link frame's origin, beyond max(2 x the robot's size 0.3 m, 1 m) = 1 m -->
<robot name="arm">
  <link name="base"/>
  <link name="l1">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <link name="l2">
    <visual><origin xyz="5 5 5"/></visual>
    <inertial>
      <origin xyz="198 0 0" rpy="0 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="j2" type="revolute">
    <origin xyz="0.3 0 0"/>
    <parent link="l1"/>
    <child link="l2"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>

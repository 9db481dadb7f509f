<?xml version="1.0"?>
<!-- warn: 18:5 joint/origin/xyz joint 'j2': 400 m is longer than any robot link (5 m; the largest industrial arms reach about 4 m); if it is in millimetres, write 0.4 -->
<robot name="arm">
  <link name="base"/>
  <link name="l1">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <link name="l2">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <origin xyz="0 0 400"/>
    <parent link="l1"/>
    <child link="l2"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- warn: 17:5 joint/origin/rpy joint 'mount': 90 rad is more than a full turn (2*pi rad); angles are in radians: for 90 degrees write pi/2 | 17:5 joint/origin/xyz joint 'mount': 250 m is longer than any robot link (5 m; the largest industrial arms reach about 4 m); if it is in millimetres, write 0.25 -->
<robot name="arm">
  <link name="world"/>
  <link name="base"/>
  <link name="l1">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="mount" type="fixed">
    <parent link="world"/>
    <child link="base"/>
    <!-- merged away: the model has only j1's frame composed with this one (rpy within pi),
         so the degrees and millimetres are checked here, as written -->
    <origin xyz="0 0 250" rpy="0 0 90"/>
  </joint>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/>
  </joint>
</robot>

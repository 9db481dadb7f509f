<?xml version="1.0"?>
<!-- warn: 11:3 link link 'l2': this link and every link beyond it have zero mass and inertia: joint 'j2' has no dynamics (its rows of B are zero) | 23:3 links[1] the mass matrix B(q) is singular -->
<robot name="arm">
  <link name="base"/>
  <link name="l1">
    <inertial>
      <mass value="1"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <link name="l2"/>
  <link name="l3">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
  <link name="tool"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
  </joint>
  <joint name="j2" type="revolute">
    <origin xyz="0 0 0.3"/>
    <parent link="l1"/>
    <child link="l2"/>
  </joint>
  <joint name="j3" type="prismatic">
    <origin xyz="0 0 0.3"/>
    <parent link="l2"/>
    <child link="l3"/>
  </joint>
  <joint name="tool_joint" type="fixed">
    <parent link="l3"/>
    <child link="tool"/>
  </joint>
</robot>

<?xml version="1.0"?>
<!-- expect: 3:1 sdf the root element is <sdf>; a URDF's is <robot> -->
<sdf version="1.6">
  <model name="arm"/>
</sdf>

<?xml version="1.0"?>
<!-- expect: 3:1 robot no <link> elements | 3:1 robot/name the <robot> element has no name -->
<robot xmlns:xacro="http://wiki.ros.org/xacro">
</robot>

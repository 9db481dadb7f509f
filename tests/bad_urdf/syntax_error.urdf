<?xml version="1.0"?>
<!-- expect: 6:3 - XML syntax error: mismatched tag (<link> opened on line 4 is not closed) -->
<robot name="arm">
  <link name="base">
  <link name="l1"/>
</robot>

<?xml version="1.0"?>
<!-- expect: 3:1 DOCTYPE document type declarations are not allowed -->
<!DOCTYPE robot [
  <!ENTITY a "aaaaaaaaaa">
  <!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
]>
<robot name="arm">
  <link name="base"/>
  <link name="l1" extra="&b;"/>
</robot>

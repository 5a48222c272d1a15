<?xml version="1.0"?>
<!-- Not a usable URDF: the joint names a parent link that does not exist and the XML is cut
     short. Used by unparsable_urdf.yaml. -->
<robot name="broken">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="nowhere"/>
    <child link="base"/>

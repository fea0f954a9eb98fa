<?xml version="1.0"?>
<!-- Malformed-input corpus (tests/malformed/manifest.toml): a xacro file
     that was never expanded to URDF (loaded through xacro_only.toml). -->
<robot name="walker" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="wheel_radius" value="0.1"/>
  <xacro:include filename="$(find walker)/urdf/walker.xacro"/>
  <xacro:walker r="${wheel_radius}"/>
</robot>

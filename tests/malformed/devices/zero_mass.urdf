<?xml version="1.0"?>
<!-- Malformed-input corpus (tests/malformed/manifest.toml): one link of
     mass 0 kg (loaded through zero_mass.toml). -->
<robot name="ghost">
  <link name="base">
    <inertial><mass value="0"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <collision><geometry><box size="0.6 0.4 0.2"/></geometry></collision>
  </link>
</robot>

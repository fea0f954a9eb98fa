//! Integration tests of amble-device: shipped devices, refusals, properties.

mod bundled;
mod properties;
mod refusals;

use std::path::PathBuf;

/// The workspace's `devices/` folder.
pub fn devices_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../devices")
}

/// A minimal valid guide-robot profile without drive wheels (the URDF is
/// passed as a string).
pub const ROBOT_PROFILE: &str = r#"
name = "test-robot"
kind = "guide_robot"
urdf = "test.urdf"
desired_speed = 0.8
[limits]
v_max = 1.0
a_max = 0.5
kappa_max = 2.0
kappa_dot_max = 2.0
"#;

/// One link with one box, mass 3 kg.
pub const ONE_BOX: &str = r#"<robot name="one">
  <link name="base">
    <inertial><mass value="3"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
    <collision><geometry><box size="0.6 0.4 0.2"/></geometry></collision>
  </link>
</robot>"#;

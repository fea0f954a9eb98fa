//! The device files shipped in the workspace's `devices/` folder, compiled in.

use crate::DeviceModel;
use crate::profile::{Profile, build};

/// Text of `devices/walker.toml`: the rollator-style smart walker profile.
pub const BUNDLED_WALKER_PROFILE: &str = include_str!("../../../devices/walker.toml");
/// Text of `devices/walker.urdf`, the URDF the walker profile names.
pub const BUNDLED_WALKER_URDF: &str = include_str!("../../../devices/walker.urdf");
/// Text of `devices/vehicle.toml`: the `CommonRoad` car (BMW 320i) profile.
pub const BUNDLED_VEHICLE_PROFILE: &str = include_str!("../../../devices/vehicle.toml");
/// Workspace-relative path of the walker profile, for naming it in reports.
pub const BUNDLED_WALKER_PROFILE_PATH: &str = "devices/walker.toml";
/// Workspace-relative path of the walker URDF.
pub const BUNDLED_WALKER_URDF_PATH: &str = "devices/walker.urdf";
/// Workspace-relative path of the vehicle profile.
pub const BUNDLED_VEHICLE_PROFILE_PATH: &str = "devices/vehicle.toml";

/// The shipped smart walker ([`BUNDLED_WALKER_PROFILE`] with
/// [`BUNDLED_WALKER_URDF`]).
#[must_use]
pub fn bundled_walker() -> DeviceModel {
    let profile = Profile::from_toml_str(BUNDLED_WALKER_PROFILE, BUNDLED_WALKER_PROFILE_PATH)
        .expect("the bundled walker profile parses (tested)");
    build(
        &profile,
        BUNDLED_WALKER_PROFILE_PATH,
        Some((BUNDLED_WALKER_URDF, BUNDLED_WALKER_URDF_PATH)),
    )
    .expect("the bundled walker is valid (tested)")
}

/// The shipped `CommonRoad` car ([`BUNDLED_VEHICLE_PROFILE`]).
#[must_use]
pub fn bundled_vehicle() -> DeviceModel {
    let profile = Profile::from_toml_str(BUNDLED_VEHICLE_PROFILE, BUNDLED_VEHICLE_PROFILE_PATH)
        .expect("the bundled vehicle profile parses (tested)");
    build(&profile, BUNDLED_VEHICLE_PROFILE_PATH, None)
        .expect("the bundled vehicle is valid (tested)")
}

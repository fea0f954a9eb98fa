//! amble-device: the device model (walker, guide robot, vehicle) from URDF and a TOML profile.
//!
//! A [`DeviceModel`] is plain data: mass, a convex floor footprint in the
//! body frame, drive-wheel geometry and the [`Limits`] a trajectory must
//! respect (ALGORITHM.md §5). Loaders read a small TOML [`Profile`] and, for
//! walkers and guide robots, the URDF beside it: total mass is the sum of
//! the link inertials, the footprint the convex hull of the collision
//! geometry projected on the floor, and the drive wheels give radius, track
//! and a speed limit. Every input is checked once, at loading; a bad file is
//! an [`Error`] naming the file and the problem, never a panic.
//!
//! ```
//! let walker = amble_device::bundled_walker();
//! assert!((walker.wheel_radius.unwrap() - 0.1).abs() < 1e-12);
//! assert!(walker.limits.v_max <= 1.4);
//!
//! let car = amble_device::bundled_vehicle();
//! // κ_max = tan(δ_max) / wheelbase
//! assert!((car.limits.kappa_max - 0.7018).abs() < 1e-4);
//! assert!(car.limits.accel_limit(20.0) < car.limits.a_max);
//! ```

mod bundled;
mod error;
pub mod footprint;
mod limits;
mod model;
mod profile;
mod urdf;

pub use bundled::{
    BUNDLED_VEHICLE_PROFILE, BUNDLED_VEHICLE_PROFILE_PATH, BUNDLED_WALKER_PROFILE,
    BUNDLED_WALKER_PROFILE_PATH, BUNDLED_WALKER_URDF, BUNDLED_WALKER_URDF_PATH, bundled_vehicle,
    bundled_walker,
};
pub use error::{Error, Result};
pub use limits::Limits;
pub use model::{DeviceKind, DeviceModel};
pub use profile::{Profile, ProfileLimits, is_urdf};

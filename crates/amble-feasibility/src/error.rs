//! The crate's one error type: what [`Checker::new`](crate::Checker::new) refuses.

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// Why a [`Checker`](crate::Checker) could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A configuration value is out of range.
    #[error("feasibility config: {name} = {value} (expected {expected})")]
    InvalidConfig {
        /// The field.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
    /// The device footprint is not a proper convex polygon.
    #[error("device footprint with {vertices} vertices is not a proper convex polygon")]
    Footprint {
        /// Number of vertices given.
        vertices: usize,
    },
    /// The device's limits are invalid.
    #[error(transparent)]
    Device(#[from] amble_device::Error),
}

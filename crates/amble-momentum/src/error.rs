//! Errors of the momentum-aware optimisation: invalid configuration or inputs
//! of the wrong shape. What a solve finds is an outcome, never an error.

/// What was wrong with an input of this crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A weight or parameter of [`MomentumConfig`](crate::MomentumConfig) is
    /// out of range.
    #[error("`{name}` = {value} is out of range: {expected}")]
    InvalidParameter {
        /// Field name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
    /// The device mass is not finite and positive.
    #[error("mass m = {value} kg is invalid (must be finite and > 0)")]
    InvalidMass {
        /// The offending mass, kg.
        value: f64,
    },
    /// The time grid is unusable (`dt ≤ 0` or fewer than two samples).
    #[error("grid with dt = {dt} s and {samples} samples is invalid (need dt > 0, ≥ 2 samples)")]
    InvalidGrid {
        /// Step, s.
        dt: f64,
        /// Samples per row, `N + 1`.
        samples: usize,
    },
    /// Two inputs that must agree in size do not.
    #[error("`{what}` has length {found}, expected {expected}")]
    ShapeMismatch {
        /// Which input.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// A candidate index is outside the batch.
    #[error("candidate {index} is outside a batch of {len}")]
    NoSuchCandidate {
        /// Requested index.
        index: usize,
        /// Number of candidates in the batch.
        len: usize,
    },
    /// An input value is NaN or infinite.
    #[error("`{what}` is not finite ({value})")]
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The condensed Hessian is not positive definite (cannot happen with
    /// valid weights; reported rather than panicking).
    #[error("the condensed Hessian of the {axis} axis is not positive definite")]
    NotPositiveDefinite {
        /// `"longitudinal"` or `"lateral"`.
        axis: &'static str,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

//! Errors of polynomial construction, cluster generation and batch filling.

/// What was wrong with an input of this crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A polynomial duration `T` is not finite and positive.
    #[error("polynomial duration T = {t_end} is invalid (must be finite and > 0)")]
    InvalidDuration {
        /// The offending duration, s.
        t_end: f64,
    },
    /// A candidate's terminal time lies beyond the grid's horizon.
    #[error("terminal time T = {t_end} s exceeds the horizon {horizon} s")]
    BeyondHorizon {
        /// The candidate's terminal time, s.
        t_end: f64,
        /// The grid's horizon, s.
        horizon: f64,
    },
    /// A boundary value or state field is NaN or infinite.
    #[error("`{name}` is not finite ({value})")]
    NonFinite {
        /// Name of the value.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A configuration or limit value is out of range.
    #[error("`{name}` = {value} is out of range: {expected}")]
    InvalidConfig {
        /// Field name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What the field must satisfy.
        expected: &'static str,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that every named value is finite.
pub(crate) fn finite(values: &[(&'static str, f64)]) -> Result<()> {
    for &(name, value) in values {
        if !value.is_finite() {
            return Err(Error::NonFinite { name, value });
        }
    }
    Ok(())
}

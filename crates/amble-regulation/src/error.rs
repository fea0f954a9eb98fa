//! Errors of configuration and limit construction (checked once, up front).

/// What was wrong with a configuration or a limit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A scalar parameter is non-finite or out of its range.
    #[error("`{name}` = {value} is out of range: {expected}")]
    InvalidParameter {
        /// Field name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What the field must satisfy.
        expected: &'static str,
    },
    /// A lattice size is even or zero (the reference must be the centre point).
    #[error("lattice size `{name}` = {value} must be odd and at least 1")]
    EvenLattice {
        /// `n_s` or `n_d`.
        name: &'static str,
        /// Its value.
        value: usize,
    },
    /// The horizon set is empty, has a non-positive or non-finite entry, or
    /// more entries than a `u16` index holds.
    #[error("horizon set invalid at entry {index} (T = {value}); need 1..=65535 finite T > 0")]
    InvalidHorizons {
        /// Index of the offending entry (the length if the set is empty or too long).
        index: usize,
        /// Its value (NaN if the set is empty or too long).
        value: f64,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;

/// `Ok` if `value` is finite and `ok(value)` holds.
pub(crate) fn check(
    name: &'static str,
    value: f64,
    ok: impl Fn(f64) -> bool,
    expected: &'static str,
) -> Result<()> {
    if value.is_finite() && ok(value) {
        Ok(())
    } else {
        Err(Error::InvalidParameter {
            name,
            value,
            expected,
        })
    }
}

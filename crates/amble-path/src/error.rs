//! Errors of path construction and frame conversion.

/// What went wrong building a reference path or converting a state.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A polyline coordinate is NaN or infinite.
    #[error("polyline point {index} is not finite: ({x}, {y})")]
    NonFinite {
        /// Index of the offending point in the input.
        index: usize,
        /// Its x coordinate.
        x: f64,
        /// Its y coordinate.
        y: f64,
    },
    /// Fewer than two distinct points remain after dropping duplicates.
    #[error("a path needs at least 2 distinct points, got {distinct}")]
    TooFewPoints {
        /// Number of distinct points.
        distinct: usize,
    },
    /// The polyline reverses direction (a cusp): no smooth path follows it.
    #[error("polyline has a cusp at point {index}: direction turns by {angle_deg:.1}°")]
    Cusp {
        /// Index (after dropping duplicates) of the vertex where it turns back.
        index: usize,
        /// Turning angle at that vertex, degrees.
        angle_deg: f64,
    },
    /// The polyline is so long (or its coordinates so large) that its
    /// resampling would need more than [`MAX_CONTROL_POINTS`](crate::MAX_CONTROL_POINTS)
    /// points.
    #[error("polyline is {length:e} m long: more than {max} control points at spacing {spacing} m")]
    TooLong {
        /// Length of the polyline, m (may be ∞ when coordinates overflow).
        length: f64,
        /// The resampling spacing, m.
        spacing: f64,
        /// The most control points allowed.
        max: usize,
    },
    /// A path option is out of range.
    #[error("path option `{name}` = {value} is invalid (must be finite and positive)")]
    InvalidOption {
        /// Option name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// A state has a non-finite field.
    #[error("state field `{field}` is not finite ({value})")]
    NonFiniteState {
        /// Field name.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The point lies on or beyond the centre of curvature of the path
    /// (`1 − κr·d ≤ 0`): the Frenet frame is singular there.
    #[error("Frenet frame singular at s = {s:.3}: 1 - kappa_r*d = {one_minus_kappa_d:.3e}")]
    Singular {
        /// Arc length of the projection.
        s: f64,
        /// The value of `1 − κr·d`.
        one_minus_kappa_d: f64,
    },
    /// The heading differs from the path's by 90° or more, which the
    /// low-speed form `d′ = (1 − κr d) tan Δθ` cannot express.
    #[error(
        "heading is {delta_deg:.1}° off the path at s = {s:.3}; low-speed Frenet form needs |Δθ| < 90°"
    )]
    HeadingOffPath {
        /// Arc length of the projection.
        s: f64,
        /// Heading difference, degrees.
        delta_deg: f64,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;

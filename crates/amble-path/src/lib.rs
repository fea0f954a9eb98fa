//! Reference paths and the Frenet frame: the geometry every other Amble crate stands on.
//!
//! A [`ReferencePath`] is a C2 curve through a polyline, parameterised by arc
//! length `s`, with heading `θr(s)`, curvature `κr(s)` and its derivative
//! `κr′(s)` evaluated analytically from the spline (no finite differences).
//! A point is written `x(s, d) = r(s) + d·n(s)` with `n` the left unit normal
//! (paper eq. (1)–(2), ALGORITHM.md §1).
//!
//! States are typed by frame: [`CartesianState`] `(x, y, θ, κ, v, a)`,
//! [`FrenetState`] `[s, ṡ, s̈, d, ḋ, d̈]` (time derivatives) and
//! [`FrenetStateLowSpeed`] `[s, ṡ, s̈, d, d′, d″]` (lateral derivatives in s,
//! the form used at walking speed). A value in one frame cannot be passed
//! where another is expected.
//!
//! ```
//! use amble_path::{CartesianState, ReferencePath};
//! let path = ReferencePath::from_polyline(&[[0.0, 0.0], [10.0, 0.0], [20.0, 5.0]])?;
//! let car = CartesianState { x: 5.0, y: 1.0, theta: 0.1, kappa: 0.0, v: 1.2, a: 0.1 };
//! let f = path.to_frenet(&car, None)?;
//! let back = path.to_cartesian(&f)?;
//! assert!((back.x - car.x).abs() < 1e-9 && (back.y - car.y).abs() < 1e-9);
//! # Ok::<(), amble_path::Error>(())
//! ```

mod error;
mod frenet;
mod path;
mod spline;

pub use error::{Error, Result};
pub use frenet::{CartesianState, FrenetState, FrenetStateLowSpeed};
pub use path::{MAX_CONTROL_POINTS, PathOptions, PathPoint, Projection, ReferencePath};

/// Wraps an angle to `(-π, π]`.
#[must_use]
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a.rem_euclid(two_pi);
    if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

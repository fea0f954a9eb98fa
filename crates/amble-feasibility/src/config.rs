//! What the checker checks: the safety margin, which reasons are on, the
//! peer-compatible mode and the collision sub-steps.

use serde::{Deserialize, Serialize};

use crate::{Error, Reason, ReasonSet, Result};

/// Which checks are on (all by default). A check that is off never flags a
/// candidate, except that a failed Frenet → Cartesian conversion is always
/// reported as [`Reason::Curvature`] (see the [crate docs](crate)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
#[expect(
    clippy::struct_excessive_bools,
    reason = "one switch per reason, named as in METRICS.md"
)]
pub struct Checks {
    /// [`Reason::Velocity`].
    pub velocity: bool,
    /// [`Reason::Acceleration`].
    pub acceleration: bool,
    /// [`Reason::Jerk`].
    pub jerk: bool,
    /// [`Reason::Curvature`].
    pub curvature: bool,
    /// [`Reason::YawRate`].
    pub yaw_rate: bool,
    /// [`Reason::CurvatureRate`].
    pub curvature_rate: bool,
    /// [`Reason::LateralAcceleration`].
    pub lateral_acceleration: bool,
    /// [`Reason::Collision`] (obstacles and corridor).
    pub collision: bool,
}

impl Default for Checks {
    fn default() -> Self {
        Self {
            velocity: true,
            acceleration: true,
            jerk: true,
            curvature: true,
            yaw_rate: true,
            curvature_rate: true,
            lateral_acceleration: true,
            collision: true,
        }
    }
}

impl Checks {
    /// Exactly the checks of `set` switched on (the inverse of
    /// [`enabled`](Self::enabled)).
    #[must_use]
    pub fn from_set(set: ReasonSet) -> Self {
        Self {
            velocity: set.contains(Reason::Velocity),
            acceleration: set.contains(Reason::Acceleration),
            jerk: set.contains(Reason::Jerk),
            curvature: set.contains(Reason::Curvature),
            yaw_rate: set.contains(Reason::YawRate),
            curvature_rate: set.contains(Reason::CurvatureRate),
            lateral_acceleration: set.contains(Reason::LateralAcceleration),
            collision: set.contains(Reason::Collision),
        }
    }

    /// The switched-on checks as a set.
    #[must_use]
    pub fn enabled(&self) -> ReasonSet {
        let flags = [
            self.velocity,
            self.acceleration,
            self.jerk,
            self.curvature,
            self.yaw_rate,
            self.curvature_rate,
            self.lateral_acceleration,
            self.collision,
        ];
        Reason::ALL
            .into_iter()
            .zip(flags)
            .filter_map(|(r, on)| on.then_some(r))
            .collect()
    }
}

/// The checks the peer (Frenetix) runs: acceleration, curvature, yaw rate,
/// curvature rate, and its collision check.
pub const PEER_REASONS: ReasonSet = ReasonSet::from_bits(
    Reason::Acceleration.bit()
        | Reason::Curvature.bit()
        | Reason::YawRate.bit()
        | Reason::CurvatureRate.bit()
        | Reason::Collision.bit(),
);

/// Configuration of the [`Checker`](crate::Checker) (serde; every field has
/// a default, unknown fields are refused).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FeasibilityConfig {
    /// Safety margin `m` added around the footprint and inside the corridor
    /// bounds, m (default 0.2). A pose collides when the footprint comes
    /// closer than `m` to an obstacle.
    pub safety_margin: f64,
    /// Which checks are on.
    pub checks: Checks,
    /// Reproduce the peer's checks exactly (for the fidelity table): only
    /// [`PEER_REASONS`], on the un-padded samples `0..valid_samples`, with
    /// the peer's finite differences (see [`Checker`](crate::Checker)).
    /// Collision is still checked over the whole horizon. Default false.
    pub peer_compat: bool,
    /// Evaluate every check, so each failed reason is counted (default
    /// true). False: a candidate stops at its first failed check (faster;
    /// the verdict is the same, the reasons may be fewer).
    pub count_all_reasons: bool,
    /// Collision sub-steps per grid interval `dt` (default 2): the footprint
    /// is checked at `t0 + j·dt/n`, `j = 0..=N·n`, its pose linearly
    /// interpolated between grid samples (heading along the shorter arc)
    /// and the obstacles taken at the same instant. 1 = grid points only.
    pub collision_substeps: usize,
    /// Below this speed (m/s) a device that turns on the spot (every kind
    /// but [`DeviceKind::Vehicle`](amble_device::DeviceKind): a walker or
    /// guide robot on a differential drive) is not held to the curvature
    /// and curvature-rate limits, only to its yaw-rate limit `|κ v| ≤ ω_max`
    /// (and the lateral-acceleration limit): at walking pace a
    /// curvature limit is a comfort bound on the turn radius, and near
    /// rest the low-speed lateral form `d(s)` turns a small heading error
    /// into a large curvature over the few centimetres driven, which
    /// rejected every candidate leaving rest off the centre line (issue 11).
    /// Default 0.2 m/s (a fifth of the walker's pace); 0 turns it off.
    /// A vehicle is always held to both limits.
    pub pivot_speed: f64,
}

impl Default for FeasibilityConfig {
    fn default() -> Self {
        Self {
            safety_margin: 0.2,
            checks: Checks::default(),
            peer_compat: false,
            count_all_reasons: true,
            collision_substeps: 2,
            pivot_speed: 0.2,
        }
    }
}

impl FeasibilityConfig {
    /// Largest accepted [`collision_substeps`](Self::collision_substeps).
    pub const MAX_SUBSTEPS: usize = 64;

    /// The default configuration with `peer_compat` on.
    #[must_use]
    pub fn peer() -> Self {
        Self {
            peer_compat: true,
            ..Self::default()
        }
    }

    /// The reasons actually checked: the switched-on checks, restricted to
    /// [`PEER_REASONS`] under `peer_compat`.
    #[must_use]
    pub fn active(&self) -> ReasonSet {
        let on = self.checks.enabled();
        if self.peer_compat {
            on.intersection(PEER_REASONS)
        } else {
            on
        }
    }

    /// Checks the values: `safety_margin` finite and `≥ 0`,
    /// `1 ≤ collision_substeps ≤ MAX_SUBSTEPS`.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`] naming the field.
    pub fn validate(&self) -> Result<()> {
        if !(self.safety_margin.is_finite() && self.safety_margin >= 0.0) {
            return Err(Error::InvalidConfig {
                name: "safety_margin",
                value: self.safety_margin,
                expected: "a finite number >= 0",
            });
        }
        if !(self.pivot_speed.is_finite() && self.pivot_speed >= 0.0) {
            return Err(Error::InvalidConfig {
                name: "pivot_speed",
                value: self.pivot_speed,
                expected: "a finite number >= 0",
            });
        }
        if !(1..=Self::MAX_SUBSTEPS).contains(&self.collision_substeps) {
            return Err(Error::InvalidConfig {
                name: "collision_substeps",
                value: self.collision_substeps as f64,
                expected: "an integer in 1..=64",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_peer_set() {
        let c = FeasibilityConfig::default();
        assert!(c.validate().is_ok());
        assert_eq!(c.active(), ReasonSet::ALL);
        let p = FeasibilityConfig::peer();
        assert_eq!(p.active(), PEER_REASONS);
        assert!(!p.active().contains(Reason::Velocity));
        assert!(!p.active().contains(Reason::Jerk));
        assert!(!p.active().contains(Reason::LateralAcceleration));
    }

    #[test]
    fn serde_defaults_and_refusals() {
        let c: FeasibilityConfig =
            toml::from_str("safety_margin = 0.3\n[checks]\njerk = false\n").unwrap();
        assert!((c.safety_margin - 0.3).abs() < 1e-15);
        assert!(!c.active().contains(Reason::Jerk));
        assert_eq!(c.collision_substeps, 2);
        assert!(toml::from_str::<FeasibilityConfig>("margin = 1.0").is_err());
        let bad = FeasibilityConfig {
            collision_substeps: 0,
            ..FeasibilityConfig::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(Error::InvalidConfig {
                name: "collision_substeps",
                ..
            })
        ));
        let bad = FeasibilityConfig {
            safety_margin: -0.1,
            ..FeasibilityConfig::default()
        };
        assert!(bad.validate().is_err());
    }
}

//! Kinematic and comfort limits of a device, as the feasibility check reads them.

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// The limits a trajectory must respect (ALGORITHM.md §4, §5).
///
/// Every field that is present must be finite and `> 0`
/// ([`Limits::validate`]). `None` means "no such limit" except where a field
/// says otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Speed limit `v_max`, m/s.
    pub v_max: f64,
    /// Longitudinal (tangential) acceleration limit `a_max`, m/s²; see
    /// [`Limits::accel_limit`].
    pub a_max: f64,
    /// Switching speed `v_switch` of the peer's vehicle form, m/s: above it
    /// the allowed acceleration falls as `a_max·v_switch/v`. `None`: constant
    /// `a_max`.
    pub v_switch: Option<f64>,
    /// Braking (deceleration) limit, m/s². `None`: `a_max` applies to
    /// braking too ([`Limits::brake_limit`]).
    pub a_brake_max: Option<f64>,
    /// Longitudinal jerk limit `j_max`, m/s³. `None`: not checked.
    pub j_long_max: Option<f64>,
    /// Lateral jerk limit `j_lat_max`, m/s³. `None`: not checked.
    pub j_lat_max: Option<f64>,
    /// Curvature limit `κ_max`, 1/m.
    pub kappa_max: f64,
    /// Curvature-rate limit `κ̇_max`, 1/(m·s).
    pub kappa_dot_max: f64,
    /// Yaw-rate limit `ω_max`, rad/s. `None`: `κ_max·v`, the peer's
    /// steered-vehicle form ([`Limits::yaw_rate_limit`]).
    pub yaw_rate_max: Option<f64>,
    /// Lateral-acceleration limit `|v²κ| ≤ a_lat_max`, m/s². `None`: not
    /// checked (the peer's vehicle has none).
    pub a_lat_max: Option<f64>,
}

impl Limits {
    /// The allowed longitudinal acceleration at speed `v` (m/s), m/s²:
    ///
    /// $$ a_{\lim}(v) = \begin{cases} a_{\max} & |v| \le v_{sw} \\\\
    ///    a_{\max}\, v_{sw} / |v| & |v| > v_{sw} \end{cases} $$
    ///
    /// (`a_max` ↔ $a_{\max}$, `v_switch` ↔ $v_{sw}$; without `v_switch`
    /// always `a_max`).
    ///
    /// # References
    ///
    /// M. Althoff, G. Würsching, *`CommonRoad`: Vehicle Models*, TU München
    /// (version 2020a), the acceleration constraint of the longitudinal
    /// dynamics; used in this form by the peer planner Frenetix.
    #[must_use]
    pub fn accel_limit(&self, v: f64) -> f64 {
        let speed = v.abs();
        match self.v_switch {
            Some(v_switch) if speed > v_switch => self.a_max * v_switch / speed,
            _ => self.a_max,
        }
    }

    /// The allowed deceleration magnitude, m/s²: `a_brake_max`, or `a_max`
    /// when absent.
    #[must_use]
    pub fn brake_limit(&self) -> f64 {
        self.a_brake_max.unwrap_or(self.a_max)
    }

    /// The allowed yaw rate at speed `v` (m/s), rad/s: `yaw_rate_max`, or
    /// $\kappa_{\max} |v|$ when absent (the peer's steered-vehicle form).
    #[must_use]
    pub fn yaw_rate_limit(&self, v: f64) -> f64 {
        self.yaw_rate_max.unwrap_or(self.kappa_max * v.abs())
    }

    /// Checks that every limit present is finite and `> 0`.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidLimit`] naming the first offending field and value.
    pub fn validate(&self) -> Result<()> {
        for (name, value) in self.fields() {
            if let Some(value) = value
                && !(value.is_finite() && value > 0.0)
            {
                return Err(Error::InvalidLimit { name, value });
            }
        }
        Ok(())
    }

    /// Every field by name, `None` for an absent optional limit.
    fn fields(&self) -> [(&'static str, Option<f64>); 10] {
        [
            ("v_max", Some(self.v_max)),
            ("a_max", Some(self.a_max)),
            ("v_switch", self.v_switch),
            ("a_brake_max", self.a_brake_max),
            ("j_long_max", self.j_long_max),
            ("j_lat_max", self.j_lat_max),
            ("kappa_max", Some(self.kappa_max)),
            ("kappa_dot_max", Some(self.kappa_dot_max)),
            ("yaw_rate_max", self.yaw_rate_max),
            ("a_lat_max", self.a_lat_max),
        ]
    }
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;

    use super::*;

    fn car() -> Limits {
        Limits {
            v_max: 50.8,
            a_max: 11.5,
            v_switch: Some(7.319),
            a_brake_max: None,
            j_long_max: None,
            j_lat_max: None,
            kappa_max: 0.7018,
            kappa_dot_max: 0.4,
            yaw_rate_max: None,
            a_lat_max: None,
        }
    }

    #[test]
    fn accel_limit_is_constant_below_v_switch_and_falls_above() {
        let l = car();
        assert_relative_eq!(l.accel_limit(0.0), 11.5);
        assert_relative_eq!(l.accel_limit(7.319), 11.5);
        assert_relative_eq!(l.accel_limit(14.638), 5.75, epsilon = 1e-12);
        let walker = Limits {
            v_switch: None,
            ..l
        };
        assert_relative_eq!(walker.accel_limit(40.0), 11.5);
    }

    #[test]
    fn yaw_rate_limit_defaults_to_kappa_times_speed() {
        let l = car();
        assert_relative_eq!(l.yaw_rate_limit(10.0), 7.018, epsilon = 1e-12);
        let fixed = Limits {
            yaw_rate_max: Some(1.0),
            ..l
        };
        assert_relative_eq!(fixed.yaw_rate_limit(10.0), 1.0);
    }

    #[test]
    fn brake_limit_defaults_to_a_max() {
        assert_relative_eq!(car().brake_limit(), 11.5);
        let l = Limits {
            a_brake_max: Some(3.0),
            ..car()
        };
        assert_relative_eq!(l.brake_limit(), 3.0);
    }

    #[test]
    fn validate_names_the_bad_field() {
        assert!(car().validate().is_ok());
        for (bad, name) in [
            (
                Limits {
                    a_max: -1.0,
                    ..car()
                },
                "a_max",
            ),
            (
                Limits {
                    v_max: f64::NAN,
                    ..car()
                },
                "v_max",
            ),
            (
                Limits {
                    j_lat_max: Some(0.0),
                    ..car()
                },
                "j_lat_max",
            ),
            (
                Limits {
                    yaw_rate_max: Some(f64::INFINITY),
                    ..car()
                },
                "yaw_rate_max",
            ),
        ] {
            match bad.validate() {
                Err(Error::InvalidLimit { name: got, .. }) => assert_eq!(got, name),
                other => panic!("expected InvalidLimit({name}), got {other:?}"),
            }
        }
    }
}

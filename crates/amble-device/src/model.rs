//! The device model: the plain data a planner needs about a walker, guide robot or car.

use serde::{Deserialize, Serialize};

use crate::footprint;
use crate::{Error, Limits, Result};

/// What sort of device a model describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeviceKind {
    /// A rollator or smart walker pushed (and steered) with the user.
    Walker,
    /// A guide robot leading a user.
    GuideRobot,
    /// A steered road vehicle (the `CommonRoad` car).
    Vehicle,
}

/// Everything Amble knows about a device: geometry, mass and limits.
///
/// Lengths are in metres, masses in kilograms, in the body frame: x forward,
/// y left, origin at the planning reference point (for a walker or guide
/// robot the midpoint of the drive-wheel axle, for the car the centre of its
/// rectangle). Built by the loaders ([`DeviceModel::from_profile_file`] and
/// friends), which check it once ([`DeviceModel::validate`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DeviceModel {
    /// Name from the profile.
    pub name: String,
    /// Walker, guide robot or vehicle.
    pub kind: DeviceKind,
    /// Mass of the device itself, kg (for URDF: the sum of the link masses).
    pub mass: f64,
    /// Configured user or payload mass carried by the device, kg (0 for a
    /// walker: the user walks).
    pub payload_mass: f64,
    /// Floor footprint: a convex polygon, counter-clockwise, `[x, y]` in m.
    pub footprint: Vec<[f64; 2]>,
    /// Extent of the footprint along x, m.
    pub length: f64,
    /// Extent of the footprint along y, m.
    pub width: f64,
    /// Drive-wheel radius, m (URDF devices with `drive_wheels`).
    pub wheel_radius: Option<f64>,
    /// Distance between the two drive wheels, m.
    pub track: Option<f64>,
    /// Distance between front and rear axle, m (steered vehicles).
    pub wheelbase: Option<f64>,
    /// Kinematic and comfort limits.
    pub limits: Limits,
    /// Nominal pace, m/s (`0 < desired_speed ≤ v_max`).
    pub desired_speed: f64,
}

impl DeviceModel {
    /// Half the width, m.
    #[must_use]
    pub fn half_width(&self) -> f64 {
        0.5 * self.width
    }

    /// Largest forward extent of the footprint from the reference point
    /// (its largest body-frame `x`, at least 0), m: how far ahead of the
    /// planned position the device reaches.
    #[must_use]
    pub fn front_extent(&self) -> f64 {
        self.footprint.iter().map(|p| p[0]).fold(0.0, f64::max)
    }

    /// Largest distance of a footprint vertex from the reference point, m:
    /// the radius of the smallest origin-centred disc holding the footprint.
    #[must_use]
    pub fn bounding_radius(&self) -> f64 {
        self.footprint
            .iter()
            .map(|&[x, y]| x.hypot(y))
            .fold(0.0, f64::max)
    }

    /// `mass + payload_mass`, kg.
    #[must_use]
    pub fn total_mass(&self) -> f64 {
        self.mass + self.payload_mass
    }

    /// The footprint as a parry2d convex shape in the body frame (for
    /// collision checks). `None` only if the model was edited into an
    /// invalid state after loading.
    #[must_use]
    pub fn footprint_shape(&self) -> Option<parry2d_f64::shape::ConvexPolygon> {
        footprint::to_convex_polygon(&self.footprint)
    }

    /// Checks the invariants the loaders guarantee: masses finite (`mass > 0`,
    /// `payload_mass ≥ 0`), footprint a proper counter-clockwise convex
    /// polygon whose extent is `length × width`, optional dimensions finite
    /// and `> 0`, [`Limits::validate`], and `0 < desired_speed ≤ v_max`.
    ///
    /// # Errors
    ///
    /// [`Error::InvalidValue`] (with `file` = the model's name),
    /// [`Error::InvalidLimit`] or [`Error::DegenerateFootprint`].
    pub fn validate(&self) -> Result<()> {
        let file = self.name.as_str();
        positive(file, "mass", self.mass)?;
        non_negative(file, "payload_mass", self.payload_mass)?;
        positive(file, "length", self.length)?;
        positive(file, "width", self.width)?;
        for (field, value) in [
            ("wheel_radius", self.wheel_radius),
            ("track", self.track),
            ("wheelbase", self.wheelbase),
        ] {
            if let Some(value) = value {
                positive(file, field, value)?;
            }
        }
        if !footprint::is_convex_ccw(&self.footprint) {
            // Report a degenerate point set as such, anything else as not convex.
            footprint::hull_or_error(&self.footprint, file)?;
            return Err(Error::InvalidValue {
                file: file.to_owned(),
                field: "footprint".to_owned(),
                value: footprint::area(&self.footprint),
                expected: "a convex counter-clockwise polygon (value: its signed area)",
            });
        }
        let (length, width) = footprint::extent(&self.footprint);
        for (field, stored, actual) in [
            ("length", self.length, length),
            ("width", self.width, width),
        ] {
            if (stored - actual).abs() > 1e-9 {
                return Err(Error::InvalidValue {
                    file: file.to_owned(),
                    field: field.to_owned(),
                    value: stored,
                    expected: "the footprint's extent",
                });
            }
        }
        self.limits.validate()?;
        let v_max = self.limits.v_max;
        if !(self.desired_speed.is_finite()
            && self.desired_speed > 0.0
            && self.desired_speed <= v_max)
        {
            return Err(Error::InvalidValue {
                file: file.to_owned(),
                field: "desired_speed".to_owned(),
                value: self.desired_speed,
                expected: "a finite number with 0 < desired_speed <= limits.v_max",
            });
        }
        Ok(())
    }
}

/// `value` finite and `> 0`, else [`Error::InvalidValue`].
pub(crate) fn positive(file: &str, field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidValue {
            file: file.to_owned(),
            field: field.to_owned(),
            value,
            expected: "a finite number > 0",
        })
    }
}

/// `value` finite and `≥ 0`, else [`Error::InvalidValue`].
pub(crate) fn non_negative(file: &str, field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidValue {
            file: file.to_owned(),
            field: field.to_owned(),
            value,
            expected: "a finite number >= 0",
        })
    }
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;

    use super::*;

    fn boxy() -> DeviceModel {
        DeviceModel {
            name: "boxy".into(),
            kind: DeviceKind::GuideRobot,
            mass: 20.0,
            payload_mass: 5.0,
            footprint: footprint::rectangle(0.6, 0.4),
            length: 0.6,
            width: 0.4,
            wheel_radius: Some(0.08),
            track: Some(0.35),
            wheelbase: None,
            limits: Limits {
                v_max: 1.2,
                a_max: 0.5,
                v_switch: None,
                a_brake_max: None,
                j_long_max: Some(1.0),
                j_lat_max: Some(1.0),
                kappa_max: 2.0,
                kappa_dot_max: 2.0,
                yaw_rate_max: Some(1.0),
                a_lat_max: Some(0.5),
            },
            desired_speed: 1.0,
        }
    }

    #[test]
    fn derived_quantities() {
        let m = boxy();
        assert_relative_eq!(m.half_width(), 0.2);
        assert_relative_eq!(m.bounding_radius(), 0.3f64.hypot(0.2));
        assert_relative_eq!(m.total_mass(), 25.0);
        assert!(m.footprint_shape().is_some());
        assert!(m.validate().is_ok());
    }

    #[test]
    fn validate_refuses_edited_models() {
        let mut cw = boxy();
        cw.footprint.reverse();
        assert!(matches!(cw.validate(), Err(Error::InvalidValue { .. })));
        let fast = DeviceModel {
            desired_speed: 2.0,
            ..boxy()
        };
        assert!(
            matches!(fast.validate(), Err(Error::InvalidValue { ref field, .. }) if field == "desired_speed")
        );
        let wide = DeviceModel {
            width: 0.5,
            ..boxy()
        };
        assert!(
            matches!(wide.validate(), Err(Error::InvalidValue { ref field, .. }) if field == "width")
        );
        let heavy = DeviceModel {
            payload_mass: -1.0,
            ..boxy()
        };
        assert!(heavy.validate().is_err());
    }

    #[test]
    fn serializes_kind_in_snake_case() {
        let s = toml::to_string(&boxy()).expect("serialize");
        assert!(s.contains("kind = \"guide_robot\""), "{s}");
    }
}

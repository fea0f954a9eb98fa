//! The TOML device profile and the loaders that combine it with a URDF.
//!
//! A profile holds what URDF cannot: the user's comfort limits, the pace,
//! which joints drive, and for a vehicle its dimensions. With `urdf = "…"`
//! (relative to the profile file) mass and footprint come from the URDF;
//! without it the profile gives `mass` and `length` × `width` (or
//! `footprint`) directly.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::footprint;
use crate::model::{non_negative, positive};
use crate::urdf;
use crate::{DeviceKind, DeviceModel, Error, Limits, Result};

/// A device profile as written in TOML. Unknown fields are refused.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// Device name.
    pub name: String,
    /// `"walker"`, `"guide_robot"` or `"vehicle"`.
    pub kind: DeviceKind,
    /// URDF path, relative to the profile file. Excludes `mass`, `length`,
    /// `width`.
    pub urdf: Option<String>,
    /// Length of the rectangular footprint, m (no URDF).
    pub length: Option<f64>,
    /// Width of the rectangular footprint, m (no URDF).
    pub width: Option<f64>,
    /// Wheelbase, m (needed with `limits.steering_max`).
    pub wheelbase: Option<f64>,
    /// Device mass, kg (no URDF).
    pub mass: Option<f64>,
    /// User or payload mass carried, kg (default 0).
    #[serde(default)]
    pub payload_mass: f64,
    /// Nominal pace, m/s.
    pub desired_speed: f64,
    /// The two drive-wheel joints of the URDF, left then right.
    pub drive_wheels: Option<Vec<String>>,
    /// Footprint override, `[x, y]` in m in the body frame; its convex hull
    /// is used. Required when the URDF's collision geometry is a mesh.
    pub footprint: Option<Vec<[f64; 2]>>,
    /// The `[limits]` table.
    pub limits: ProfileLimits,
}

/// The `[limits]` table of a profile: [`Limits`] before the URDF and the
/// steering geometry have been folded in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProfileLimits {
    /// Speed limit, m/s. With drive wheels the rim speed (joint velocity
    /// limit × wheel radius) also bounds it; one of the two is needed.
    pub v_max: Option<f64>,
    /// Longitudinal acceleration limit, m/s².
    pub a_max: f64,
    /// See [`Limits::v_switch`], m/s.
    pub v_switch: Option<f64>,
    /// Braking limit, m/s².
    pub a_brake_max: Option<f64>,
    /// Longitudinal jerk limit, m/s³.
    pub j_long_max: Option<f64>,
    /// Lateral jerk limit, m/s³.
    pub j_lat_max: Option<f64>,
    /// Curvature limit, 1/m. Excludes `steering_max`.
    pub kappa_max: Option<f64>,
    /// Largest steering angle `δ_max`, rad, in `(0, π/2)`: gives
    /// `κ_max = tan(δ_max) / wheelbase` (kinematic single-track model).
    pub steering_max: Option<f64>,
    /// Curvature-rate limit, 1/(m·s).
    pub kappa_dot_max: f64,
    /// Yaw-rate limit, rad/s. With drive wheels also bounded by
    /// `2·v_rim/track` (spinning in place at full rim speed).
    pub yaw_rate_max: Option<f64>,
    /// Lateral-acceleration limit, m/s².
    pub a_lat_max: Option<f64>,
}

impl Profile {
    /// Parses a profile; `source_name` names it in errors.
    ///
    /// # Errors
    ///
    /// [`Error::ProfileSyntax`] (TOML or schema error, with line and column).
    pub fn from_toml_str(toml: &str, source_name: &str) -> Result<Self> {
        toml::from_str(toml).map_err(|source| Error::ProfileSyntax {
            file: source_name.to_owned(),
            source,
        })
    }
}

impl DeviceModel {
    /// Loads the profile at `path` and, if it names one, its URDF (relative
    /// to the profile's directory).
    ///
    /// # Errors
    ///
    /// Any [`Error`]: unreadable files, TOML/URDF syntax, invalid values.
    pub fn from_profile_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = read(path)?;
        let base_dir = path.parent().unwrap_or_else(|| Path::new(""));
        Self::from_profile_str(&text, base_dir, &path.display().to_string())
    }

    /// Loads a profile given as text; its `urdf` path is resolved against
    /// `base_dir`, `source_name` names the profile in errors.
    ///
    /// # Errors
    ///
    /// As [`DeviceModel::from_profile_file`].
    pub fn from_profile_str(
        toml: &str,
        base_dir: impl AsRef<Path>,
        source_name: &str,
    ) -> Result<Self> {
        let profile = Profile::from_toml_str(toml, source_name)?;
        // Refuse a bad profile before touching the file system.
        check_profile(&profile, source_name)?;
        match &profile.urdf {
            None => build(&profile, source_name, None),
            Some(rel) => {
                let urdf_path = base_dir.as_ref().join(rel);
                let urdf_text = read(&urdf_path)?;
                build(
                    &profile,
                    source_name,
                    Some((&urdf_text, &urdf_path.display().to_string())),
                )
            }
        }
    }

    /// Builds a model from URDF text and a parsed profile (whose `urdf` path
    /// is only used to name the URDF in errors).
    ///
    /// # Errors
    ///
    /// As [`DeviceModel::from_profile_file`], except I/O.
    pub fn from_urdf_str(urdf: &str, profile: &Profile) -> Result<Self> {
        let profile_file = format!("profile `{}`", profile.name);
        let urdf_file = profile.urdf.as_deref().unwrap_or("<urdf>");
        build(profile, &profile_file, Some((urdf, urdf_file)))
    }
}

/// Whether a device file is a URDF rather than a TOML profile: by its
/// extension (`.urdf`), else by its first non-blank character (`<`).
#[must_use]
pub fn is_urdf(path: &Path, text: &str) -> bool {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("urdf") => true,
        Some(e) if e.eq_ignore_ascii_case("toml") => false,
        _ => text
            .trim_start_matches('\u{feff}')
            .trim_start()
            .starts_with('<'),
    }
}

impl DeviceModel {
    /// Loads a URDF on its own, with the default profile of `kind`: for a
    /// walker or a guide robot the limits, pace and payload of the bundled
    /// walker profile ([`crate::BUNDLED_WALKER_PROFILE`]), and its drive
    /// wheels (`left_wheel_joint`, `right_wheel_joint`) where the URDF has
    /// joints of those names; mass and footprint come from the URDF. A
    /// vehicle needs a profile (wheelbase and steering are not in a URDF).
    ///
    /// # Errors
    ///
    /// [`Error::UrdfNeedsProfile`] for a vehicle, else as
    /// [`DeviceModel::from_profile_file`].
    pub fn from_urdf_file(path: impl AsRef<Path>, kind: DeviceKind) -> Result<Self> {
        let path = path.as_ref();
        let file = path.display().to_string();
        if kind == DeviceKind::Vehicle {
            return Err(Error::UrdfNeedsProfile { file, kind });
        }
        let text = read(path)?;
        let robot = urdf::parse(&text, &file)?;
        let mut profile = Profile::from_toml_str(
            crate::BUNDLED_WALKER_PROFILE,
            crate::BUNDLED_WALKER_PROFILE_PATH,
        )?;
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("urdf");
        profile.name = format!("{stem} (URDF, default {} limits)", kind_name(kind));
        profile.kind = kind;
        profile.urdf = Some(file.clone());
        let has = |name: &str| robot.joints.iter().any(|j| j.name == name);
        if !profile
            .drive_wheels
            .as_ref()
            .is_some_and(|w| w.iter().all(|n| has(n)))
        {
            profile.drive_wheels = None;
        }
        build(&profile, &file, Some((&text, &file)))
    }

    /// Loads a device file: a URDF ([`is_urdf`]) with the default profile
    /// of `urdf_kind` ([`DeviceModel::from_urdf_file`]), anything else as a
    /// TOML profile ([`DeviceModel::from_profile_file`]). The flag says
    /// whether it was a URDF.
    ///
    /// # Errors
    ///
    /// As those two loaders.
    pub fn from_file(path: impl AsRef<Path>, urdf_kind: DeviceKind) -> Result<(Self, bool)> {
        let path = path.as_ref();
        let text = read(path)?;
        if is_urdf(path, &text) {
            Ok((Self::from_urdf_file(path, urdf_kind)?, true))
        } else {
            let base_dir = path.parent().unwrap_or_else(|| Path::new(""));
            let model = Self::from_profile_str(&text, base_dir, &path.display().to_string())?;
            Ok((model, false))
        }
    }
}

/// `walker`, `guide_robot`, `vehicle`.
pub(crate) fn kind_name(kind: DeviceKind) -> &'static str {
    match kind {
        DeviceKind::Walker => "walker",
        DeviceKind::GuideRobot => "guide_robot",
        DeviceKind::Vehicle => "vehicle",
    }
}

fn read(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_owned(),
        source,
    })
}

/// Combines a profile (named `file`) with optional URDF text (and its name).
pub(crate) fn build(
    profile: &Profile,
    file: &str,
    urdf_source: Option<(&str, &str)>,
) -> Result<DeviceModel> {
    check_profile(profile, file)?;
    let payload_mass = profile.payload_mass;
    let override_footprint = match &profile.footprint {
        Some(points) => Some(footprint::hull_or_error(points, file)?),
        None => None,
    };

    let (mass, footprint, drive) = match urdf_source {
        Some((text, urdf_file)) => {
            for (field, value) in [
                ("mass", profile.mass),
                ("length", profile.length),
                ("width", profile.width),
            ] {
                if value.is_some() {
                    return Err(Error::ConflictingFields {
                        file: file.to_owned(),
                        first: "urdf",
                        second: field,
                    });
                }
            }
            let robot = urdf::parse(text, urdf_file)?;
            let info = urdf::analyse(&robot, profile.drive_wheels.as_deref(), urdf_file)?;
            let origin = info.drive.map_or([0.0, 0.0], |d| d.axle_mid);
            let footprint = match (override_footprint, &info.mesh_link) {
                (Some(fp), _) => fp,
                (None, Some(link)) => {
                    return Err(Error::MeshCollision {
                        file: urdf_file.to_owned(),
                        link: link.clone(),
                    });
                }
                (None, None) if info.floor_points.is_empty() => {
                    return Err(Error::NoCollisionGeometry {
                        file: urdf_file.to_owned(),
                    });
                }
                (None, None) => {
                    let body: Vec<[f64; 2]> = info
                        .floor_points
                        .iter()
                        .map(|p| [p[0] - origin[0], p[1] - origin[1]])
                        .collect();
                    footprint::hull_or_error(&body, urdf_file)?
                }
            };
            (info.mass, footprint, info.drive)
        }
        None => {
            if profile.drive_wheels.is_some() {
                return Err(Error::MissingField {
                    file: file.to_owned(),
                    field: "urdf",
                    hint: "drive_wheels are read from a URDF",
                });
            }
            let Some(mass) = profile.mass else {
                return Err(Error::MissingField {
                    file: file.to_owned(),
                    field: "mass",
                    hint: "a profile without urdf gives the mass",
                });
            };
            let footprint = match (override_footprint, profile.length, profile.width) {
                (Some(_), Some(_), _) => {
                    return Err(Error::ConflictingFields {
                        file: file.to_owned(),
                        first: "footprint",
                        second: "length",
                    });
                }
                (Some(_), _, Some(_)) => {
                    return Err(Error::ConflictingFields {
                        file: file.to_owned(),
                        first: "footprint",
                        second: "width",
                    });
                }
                (Some(fp), None, None) => fp,
                (None, Some(length), Some(width)) => footprint::rectangle(length, width),
                (None, None, _) => {
                    return Err(Error::MissingField {
                        file: file.to_owned(),
                        field: "length",
                        hint: "a profile without urdf or footprint gives length and width",
                    });
                }
                (None, Some(_), None) => {
                    return Err(Error::MissingField {
                        file: file.to_owned(),
                        field: "width",
                        hint: "a profile without urdf or footprint gives length and width",
                    });
                }
            };
            (mass, footprint, None)
        }
    };
    let (length, width) = footprint::extent(&footprint);
    let limits = resolve_limits(profile, file, drive.as_ref())?;
    let desired_speed = profile.desired_speed;
    if !(desired_speed.is_finite() && desired_speed > 0.0 && desired_speed <= limits.v_max) {
        return Err(Error::InvalidValue {
            file: file.to_owned(),
            field: "desired_speed".to_owned(),
            value: desired_speed,
            expected: "a finite number with 0 < desired_speed <= v_max",
        });
    }
    let model = DeviceModel {
        name: profile.name.clone(),
        kind: profile.kind,
        mass,
        payload_mass,
        footprint,
        length,
        width,
        wheel_radius: drive.map(|d| d.radius),
        track: drive.map(|d| d.track),
        wheelbase: profile.wheelbase,
        limits,
        desired_speed,
    };
    model.validate()?;
    Ok(model)
}

/// Checks every number the profile gives on its own: masses, dimensions,
/// footprint coordinates and the limits present.
fn check_profile(profile: &Profile, file: &str) -> Result<()> {
    non_negative(file, "payload_mass", profile.payload_mass)?;
    positive(file, "desired_speed", profile.desired_speed)?;
    for (field, value) in [
        ("length", profile.length),
        ("width", profile.width),
        ("wheelbase", profile.wheelbase),
        ("mass", profile.mass),
    ] {
        if let Some(value) = value {
            positive(file, field, value)?;
        }
    }
    if let Some(points) = &profile.footprint
        && let Some(&value) = points.iter().flatten().find(|c| !c.is_finite())
    {
        return Err(Error::InvalidValue {
            file: file.to_owned(),
            field: "footprint".to_owned(),
            value,
            expected: "finite coordinates",
        });
    }
    let p = &profile.limits;
    for (name, value) in [
        ("limits.v_max", p.v_max),
        ("limits.a_max", Some(p.a_max)),
        ("limits.v_switch", p.v_switch),
        ("limits.a_brake_max", p.a_brake_max),
        ("limits.j_long_max", p.j_long_max),
        ("limits.j_lat_max", p.j_lat_max),
        ("limits.kappa_max", p.kappa_max),
        ("limits.steering_max", p.steering_max),
        ("limits.kappa_dot_max", Some(p.kappa_dot_max)),
        ("limits.yaw_rate_max", p.yaw_rate_max),
        ("limits.a_lat_max", p.a_lat_max),
    ] {
        if let Some(value) = value {
            positive(file, name, value)?;
        }
    }
    Ok(())
}

/// Folds drive wheels and steering geometry into the profile's limits.
fn resolve_limits(
    profile: &Profile,
    file: &str,
    drive: Option<&urdf::DriveWheels>,
) -> Result<Limits> {
    let p = &profile.limits;
    let check = |name: &str, value: f64| positive(file, &format!("limits.{name}"), value);
    let rim = drive.and_then(|d| d.rim_speed_max);
    let v_max = match (p.v_max, rim) {
        (Some(v), Some(r)) => check("v_max", v)?.min(r),
        (Some(v), None) => check("v_max", v)?,
        (None, Some(r)) => r,
        (None, None) => {
            return Err(Error::MissingField {
                file: file.to_owned(),
                field: "limits.v_max",
                hint: "no drive-wheel joint velocity limit gives one",
            });
        }
    };
    let kappa_max = match (p.kappa_max, p.steering_max) {
        (Some(_), Some(_)) => {
            return Err(Error::ConflictingFields {
                file: file.to_owned(),
                first: "limits.kappa_max",
                second: "limits.steering_max",
            });
        }
        (Some(k), None) => k,
        (None, Some(delta)) => {
            if !(delta.is_finite() && delta > 0.0 && delta < std::f64::consts::FRAC_PI_2) {
                return Err(Error::InvalidValue {
                    file: file.to_owned(),
                    field: "limits.steering_max".to_owned(),
                    value: delta,
                    expected: "an angle in (0, π/2) rad",
                });
            }
            let Some(wheelbase) = profile.wheelbase else {
                return Err(Error::MissingField {
                    file: file.to_owned(),
                    field: "wheelbase",
                    hint: "limits.steering_max needs it",
                });
            };
            delta.tan() / wheelbase
        }
        (None, None) => {
            return Err(Error::MissingField {
                file: file.to_owned(),
                field: "limits.kappa_max",
                hint: "or limits.steering_max with wheelbase",
            });
        }
    };
    let wheel_yaw = drive.and_then(|d| d.rim_speed_max.map(|r| 2.0 * r / d.track));
    let yaw_rate_max = match (p.yaw_rate_max, wheel_yaw) {
        (Some(y), Some(w)) => Some(check("yaw_rate_max", y)?.min(w)),
        (y, w) => y.or(w),
    };
    let limits = Limits {
        v_max,
        a_max: p.a_max,
        v_switch: p.v_switch,
        a_brake_max: p.a_brake_max,
        j_long_max: p.j_long_max,
        j_lat_max: p.j_lat_max,
        kappa_max,
        kappa_dot_max: p.kappa_dot_max,
        yaw_rate_max,
        a_lat_max: p.a_lat_max,
    };
    limits.validate().map_err(|e| match e {
        Error::InvalidLimit { name, value } => Error::InvalidValue {
            file: file.to_owned(),
            field: format!("limits.{name}"),
            value,
            expected: "a finite number > 0",
        },
        other => other,
    })?;
    Ok(limits)
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;

    use super::*;

    const CAR: &str = r#"
name = "car"
kind = "vehicle"
length = 4.0
width = 2.0
wheelbase = 2.5
mass = 1000
desired_speed = 10
[limits]
v_max = 30
a_max = 5
steering_max = 0.5
kappa_dot_max = 0.4
"#;

    #[test]
    fn steering_angle_gives_kappa() {
        let m = DeviceModel::from_profile_str(CAR, ".", "car.toml").expect("car");
        assert_relative_eq!(m.limits.kappa_max, 0.5f64.tan() / 2.5, epsilon = 1e-12);
        assert_relative_eq!(m.mass, 1000.0);
        assert_eq!(m.footprint, footprint::rectangle(4.0, 2.0));
        assert!(m.limits.yaw_rate_max.is_none());
    }

    #[test]
    fn profile_field_errors() {
        type Check = fn(&Error) -> bool;
        let cases: [(String, Check); 7] = [
            (
                CAR.replace("steering_max = 0.5", "steering_max = 0.5\nkappa_max = 0.2"),
                |e| matches!(e, Error::ConflictingFields { .. }),
            ),
            (CAR.replace("wheelbase = 2.5\n", ""), |e| {
                matches!(
                    e,
                    Error::MissingField {
                        field: "wheelbase",
                        ..
                    }
                )
            }),
            (CAR.replace("mass = 1000\n", ""), |e| {
                matches!(e, Error::MissingField { field: "mass", .. })
            }),
            (CAR.replace("width = 2.0\n", ""), |e| {
                matches!(e, Error::MissingField { field: "width", .. })
            }),
            (
                CAR.replace("desired_speed = 10", "desired_speed = 31"),
                |e| matches!(e, Error::InvalidValue { field, .. } if field == "desired_speed"),
            ),
            (
                CAR.replace("a_max = 5", "a_max = nan"),
                |e| matches!(e, Error::InvalidValue { field, .. } if field == "limits.a_max"),
            ),
            (CAR.replace("v_max = 30\n", ""), |e| {
                matches!(
                    e,
                    Error::MissingField {
                        field: "limits.v_max",
                        ..
                    }
                )
            }),
        ];
        for (text, want) in cases {
            let err = DeviceModel::from_profile_str(&text, ".", "car.toml").expect_err(&text);
            assert!(want(&err), "{err:?}");
            assert!(err.to_string().contains("car.toml"), "{err}");
        }
    }

    #[test]
    fn footprint_override_replaces_the_rectangle() {
        let text = CAR.replace(
            "length = 4.0\nwidth = 2.0\n",
            "footprint = [[2, -1], [2, 1], [-2, 1], [-2, -1], [0, 0]]\n",
        );
        let m = DeviceModel::from_profile_str(&text, ".", "car.toml").expect("car");
        assert_eq!(m.footprint.len(), 4);
        assert_relative_eq!(m.length, 4.0);
        assert_relative_eq!(m.width, 2.0);
        let both = CAR.replace(
            "mass = 1000",
            "mass = 1000\nfootprint = [[2, -1], [2, 1], [-2, 1]]",
        );
        assert!(matches!(
            DeviceModel::from_profile_str(&both, ".", "car.toml"),
            Err(Error::ConflictingFields {
                first: "footprint",
                ..
            })
        ));
    }

    #[test]
    fn missing_urdf_file_is_an_io_error_naming_it() {
        let text = CAR
            .replace("length = 4.0\nwidth = 2.0\n", "urdf = \"no_such.urdf\"\n")
            .replace("mass = 1000\n", "");
        let err = DeviceModel::from_profile_str(&text, "/nonexistent", "car.toml").expect_err("io");
        assert!(matches!(err, Error::Io { .. }));
        assert!(err.to_string().contains("no_such.urdf"), "{err}");
    }
}

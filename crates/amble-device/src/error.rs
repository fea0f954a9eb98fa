//! The crate's one error type: every refusal names the file and what is wrong.

use std::path::PathBuf;

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// Why a device model could not be built.
///
/// `file` is the path (or the `source_name` given to a `*_str` loader) of the
/// profile or URDF the problem was found in.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A profile or URDF file could not be read.
    #[error("cannot read `{}`: {source}", path.display())]
    Io {
        /// The file that was opened.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The profile is not valid TOML or does not match the profile schema
    /// (unknown field, wrong type). The TOML error's text carries the line
    /// and column.
    #[error(
        "{file}: not a valid TOML device profile (expected a profile like devices/walker.toml, or a URDF named *.urdf): {source}"
    )]
    ProfileSyntax {
        /// The profile.
        file: String,
        /// The parser's error (its `Display` shows line and column).
        #[source]
        source: toml::de::Error,
    },
    /// A URDF was given on its own for a kind whose limits it cannot
    /// supply (a vehicle's wheelbase and steering).
    #[error(
        "{file}: a URDF alone cannot describe a {}: give a TOML profile (like devices/vehicle.toml) with its wheelbase and steering limits",
        crate::profile::kind_name(*kind)
    )]
    UrdfNeedsProfile {
        /// The URDF.
        file: String,
        /// The kind asked for.
        kind: crate::DeviceKind,
    },
    /// urdf-rs could not parse the URDF.
    #[error("{file}: not a valid URDF: {source}")]
    UrdfSyntax {
        /// The URDF.
        file: String,
        /// The parser's error.
        #[source]
        source: urdf_rs::UrdfError,
    },
    /// The file uses xacro macros, which this loader does not expand.
    #[error(
        "{file}: contains xacro macros (`<xacro:`); expand it with `xacro` to plain URDF first"
    )]
    Xacro {
        /// The URDF.
        file: String,
    },
    /// The URDF parsed but defines no `<link>`.
    #[error("{file}: the robot has no links")]
    NoLinks {
        /// The URDF.
        file: String,
    },
    /// The XML nests deeper than any URDF does (refused before parsing so a
    /// hostile file cannot exhaust the stack).
    #[error("{file}: XML nested deeper than {max} elements")]
    TooDeep {
        /// The URDF.
        file: String,
        /// The nesting depth accepted.
        max: usize,
    },
    /// A joint names a link that is not defined.
    #[error("{file}: joint `{joint}` refers to undefined link `{link}`")]
    UnknownLink {
        /// The URDF.
        file: String,
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// A link is the child of more than one joint.
    #[error("{file}: link `{link}` is the child of more than one joint")]
    SeveralParents {
        /// The URDF.
        file: String,
        /// The link.
        link: String,
    },
    /// The links do not form a single tree (no root, several roots, or a
    /// cycle).
    #[error("{file}: links do not form one kinematic tree (root links: {roots:?})")]
    NotATree {
        /// The URDF.
        file: String,
        /// The links that are nobody's child.
        roots: Vec<String>,
    },
    /// A number is out of its allowed range (non-finite, negative, zero
    /// where a positive value is needed).
    #[error("{file}: {field} = {value} is invalid: expected {expected}")]
    InvalidValue {
        /// The profile or URDF.
        file: String,
        /// What the number is, e.g. `limits.a_max` or "link `frame` inertial mass".
        field: String,
        /// The offending value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A [`Limits`](crate::Limits) field is not finite and positive.
    #[error("limit `{name}` = {value} is invalid: expected a finite number > 0")]
    InvalidLimit {
        /// The field of `Limits`.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The total mass of the robot is not positive (urdf-rs gives mass 0 to
    /// a link without `<inertial>`).
    #[error(
        "{file}: total mass {mass} kg is not a finite positive number (links without <inertial> count as 0 kg)"
    )]
    NonPositiveMass {
        /// The URDF.
        file: String,
        /// Sum of the link masses, kg.
        mass: f64,
    },
    /// A link's collision geometry is a mesh, which cannot be projected, and
    /// the profile gives no `footprint`.
    #[error("{file}: link `{link}` has mesh collision geometry; give `footprint` in the profile")]
    MeshCollision {
        /// The URDF.
        file: String,
        /// The link with the mesh.
        link: String,
    },
    /// No link has collision geometry and the profile gives no `footprint`.
    #[error("{file}: no link has collision geometry; give `footprint` in the profile")]
    NoCollisionGeometry {
        /// The URDF.
        file: String,
    },
    /// The footprint has fewer than three distinct points or encloses no area.
    #[error(
        "{file}: footprint is degenerate ({distinct_points} distinct points, area {area} m²): \
         need at least 3 points enclosing a positive area"
    )]
    DegenerateFootprint {
        /// The profile or URDF.
        file: String,
        /// Number of distinct finite points.
        distinct_points: usize,
        /// Area of their convex hull, m².
        area: f64,
    },
    /// `drive_wheels` does not name exactly two joints.
    #[error("{file}: `drive_wheels` must name 2 joints (left, right), got {count}")]
    DriveWheelCount {
        /// The profile.
        file: String,
        /// Number of names given.
        count: usize,
    },
    /// A joint named in `drive_wheels` is not in the URDF.
    #[error("{file}: drive-wheel joint `{joint}` not found")]
    DriveWheelNotFound {
        /// The URDF.
        file: String,
        /// The joint name from the profile.
        joint: String,
    },
    /// The child link of a drive-wheel joint has no cylinder (collision or
    /// visual) to take the wheel radius from.
    #[error(
        "{file}: link `{link}` of drive-wheel joint `{joint}` has no cylinder geometry for the wheel radius"
    )]
    WheelRadiusNotFound {
        /// The URDF.
        file: String,
        /// The drive-wheel joint.
        joint: String,
        /// Its child link.
        link: String,
    },
    /// A required profile field is absent.
    #[error("{file}: missing `{field}` ({hint})")]
    MissingField {
        /// The profile.
        file: String,
        /// The field.
        field: &'static str,
        /// When it is needed.
        hint: &'static str,
    },
    /// Two profile fields that exclude each other are both given.
    #[error("{file}: `{first}` and `{second}` cannot both be given")]
    ConflictingFields {
        /// The profile.
        file: String,
        /// One field.
        first: &'static str,
        /// The other.
        second: &'static str,
    },
}

#[cfg(test)]
mod tests {
    /// `anyhow` in binaries needs `Send + Sync + 'static`.
    #[test]
    fn error_is_send_sync_static() {
        fn check<T: Send + Sync + std::error::Error + 'static>() {}
        check::<super::Error>();
    }
}

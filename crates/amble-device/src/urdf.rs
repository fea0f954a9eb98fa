//! Reading what a planner needs from a URDF: mass, floor projection, drive wheels.
//!
//! Link poses come from the joint tree with every joint at position zero
//! (origin `xyz` + `rpy` only), so fixed, continuous, revolute and prismatic
//! joints are treated alike. The floor is the root link's `z = 0` plane;
//! the root's x axis is taken as forward (ROS REP 103).

use std::collections::{HashMap, VecDeque};

use urdf_rs::{Geometry, Pose, Robot};

use crate::{Error, Result};

/// Points sampled on each circle (cylinder end, sphere and capsule outline).
pub(crate) const CIRCLE_SAMPLES: usize = 16;

/// Deepest XML element nesting accepted (a URDF nests about 5 deep).
pub(crate) const MAX_XML_DEPTH: usize = 64;

/// What [`analyse`] reads from a URDF, in the root link's frame.
#[derive(Debug, Clone)]
pub(crate) struct UrdfInfo {
    /// Sum of the link masses, kg (> 0).
    pub mass: f64,
    /// Collision geometry projected on the floor, m.
    pub floor_points: Vec<[f64; 2]>,
    /// First link (if any) whose collision geometry is a mesh.
    pub mesh_link: Option<String>,
    /// The drive wheels, when asked for.
    pub drive: Option<DriveWheels>,
}

/// The two drive wheels named in a profile.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DriveWheels {
    /// Smaller of the two wheel radii, m.
    pub radius: f64,
    /// Floor distance between the two joint origins, m.
    pub track: f64,
    /// Floor midpoint of the two joint origins, m: the reference point.
    pub axle_mid: [f64; 2],
    /// Wheel rim speed limit `velocity·radius`, m/s, if the joints give a
    /// finite, positive velocity limit (the smaller of the two).
    pub rim_speed_max: Option<f64>,
}

/// A rigid transform: rotation matrix (row-major) and translation.
#[derive(Debug, Clone, Copy)]
struct Iso {
    r: [[f64; 3]; 3],
    t: [f64; 3],
}

impl Iso {
    const IDENTITY: Self = Self {
        r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        t: [0.0; 3],
    };

    /// URDF `<origin xyz rpy>`: `R = Rz(yaw)·Ry(pitch)·Rx(roll)` (fixed axes).
    fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        let (sr, cr) = rpy[0].sin_cos();
        let (sp, cp) = rpy[1].sin_cos();
        let (sy, cy) = rpy[2].sin_cos();
        Self {
            r: [
                [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                [-sp, cp * sr, cp * cr],
            ],
            t: xyz,
        }
    }

    fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let mut out = self.t;
        for (i, row) in self.r.iter().enumerate() {
            out[i] += row[0] * p[0] + row[1] * p[1] + row[2] * p[2];
        }
        out
    }

    /// `self ∘ other`: first `other`, then `self`.
    fn then(&self, other: &Self) -> Self {
        let mut r = [[0.0; 3]; 3];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, cell) in row.iter_mut().enumerate() {
                *cell = (0..3).map(|k| self.r[i][k] * other.r[k][j]).sum();
            }
        }
        Self {
            r,
            t: self.apply(other.t),
        }
    }
}

/// Refuses text that is xacro or nests too deeply, then parses it.
pub(crate) fn parse(urdf: &str, file: &str) -> Result<Robot> {
    if urdf.contains("<xacro:") {
        return Err(Error::Xacro {
            file: file.to_owned(),
        });
    }
    if xml_depth(urdf) > MAX_XML_DEPTH {
        return Err(Error::TooDeep {
            file: file.to_owned(),
            max: MAX_XML_DEPTH,
        });
    }
    let robot = urdf_rs::read_from_string(urdf).map_err(|source| Error::UrdfSyntax {
        file: file.to_owned(),
        source,
    })?;
    if robot.links.is_empty() {
        return Err(Error::NoLinks {
            file: file.to_owned(),
        });
    }
    Ok(robot)
}

/// Reads mass, floor projection and (if `drive_wheels` is given) the drive
/// wheels from a parsed robot, checking every number it uses.
pub(crate) fn analyse(
    robot: &Robot,
    drive_wheels: Option<&[String]>,
    file: &str,
) -> Result<UrdfInfo> {
    let poses = link_poses(robot, file)?;

    let mut mass = 0.0;
    for link in &robot.links {
        mass += non_negative(
            file,
            || format!("link `{}` inertial mass", link.name),
            link.inertial.mass.value,
        )?;
    }
    if !(mass > 0.0 && mass.is_finite()) {
        return Err(Error::NonPositiveMass {
            file: file.to_owned(),
            mass,
        });
    }

    let mut floor_points = Vec::new();
    let mut mesh_link = None;
    for link in &robot.links {
        let link_pose = poses[link.name.as_str()];
        for (i, collision) in link.collision.iter().enumerate() {
            let what = || format!("link `{}` collision {i}", link.name);
            let pose = link_pose.then(&pose_of(&collision.origin, file, &what)?);
            if matches!(collision.geometry, Geometry::Mesh { .. }) {
                mesh_link.get_or_insert_with(|| link.name.clone());
                continue;
            }
            project_geometry(&collision.geometry, &pose, file, &what, &mut floor_points)?;
        }
    }

    let drive = match drive_wheels {
        None => None,
        Some(names) => Some(drive_wheels_of(robot, &poses, names, file)?),
    };
    Ok(UrdfInfo {
        mass,
        floor_points,
        mesh_link,
        drive,
    })
}

/// World pose of every link (root at the identity), checking the tree.
fn link_poses<'a>(robot: &'a Robot, file: &str) -> Result<HashMap<&'a str, Iso>> {
    let names: HashMap<&str, ()> = robot.links.iter().map(|l| (l.name.as_str(), ())).collect();
    let mut children: HashMap<&str, Vec<(&str, Iso)>> = HashMap::new();
    let mut has_parent: HashMap<&str, ()> = HashMap::new();
    for joint in &robot.joints {
        for link in [&joint.parent.link, &joint.child.link] {
            if !names.contains_key(link.as_str()) {
                return Err(Error::UnknownLink {
                    file: file.to_owned(),
                    joint: joint.name.clone(),
                    link: link.clone(),
                });
            }
        }
        if has_parent.insert(joint.child.link.as_str(), ()).is_some() {
            return Err(Error::SeveralParents {
                file: file.to_owned(),
                link: joint.child.link.clone(),
            });
        }
        let origin = pose_of(&joint.origin, file, &|| {
            format!("joint `{}` origin", joint.name)
        })?;
        children
            .entry(joint.parent.link.as_str())
            .or_default()
            .push((joint.child.link.as_str(), origin));
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !has_parent.contains_key(n))
        .collect();
    let not_a_tree = || Error::NotATree {
        file: file.to_owned(),
        roots: roots.iter().map(|r| (*r).to_owned()).collect(),
    };
    let [root] = roots.as_slice() else {
        return Err(not_a_tree());
    };
    let mut poses = HashMap::with_capacity(robot.links.len());
    poses.insert(*root, Iso::IDENTITY);
    let mut queue = VecDeque::from([*root]);
    while let Some(parent) = queue.pop_front() {
        let parent_pose = poses[parent];
        for &(child, origin) in children.get(parent).into_iter().flatten() {
            if poses.insert(child, parent_pose.then(&origin)).is_some() {
                return Err(not_a_tree());
            }
            queue.push_back(child);
        }
    }
    // Duplicate link names collapse in `names`; unreached links sit on a cycle.
    if poses.len() != names.len() || names.len() != robot.links.len() {
        return Err(not_a_tree());
    }
    Ok(poses)
}

/// An `<origin>` as a transform, its six numbers checked finite.
fn pose_of(pose: &Pose, file: &str, what: &dyn Fn() -> String) -> Result<Iso> {
    for (key, values) in [("xyz", pose.xyz.0), ("rpy", pose.rpy.0)] {
        for value in values {
            if !value.is_finite() {
                return Err(Error::InvalidValue {
                    file: file.to_owned(),
                    field: format!("{} {key}", what()),
                    value,
                    expected: "a finite number",
                });
            }
        }
    }
    Ok(Iso::from_xyz_rpy(pose.xyz.0, pose.rpy.0))
}

/// Appends the floor projection of one primitive at `pose` to `out`.
///
/// Boxes give their 8 corners. Cylinders give [`CIRCLE_SAMPLES`] points on
/// each end circle in 3D, so a wheel lying on its side projects as a
/// rectangle `2r × length`; spheres and capsules give floor circles around
/// their centre or segment ends. Circles are sampled on the circumscribed
/// polygon (radius `r / cos(π/N)`), so the hull contains the true shape.
fn project_geometry(
    geometry: &Geometry,
    pose: &Iso,
    file: &str,
    what: &dyn Fn() -> String,
    out: &mut Vec<[f64; 2]>,
) -> Result<()> {
    let dim = |name: &str, value: f64| non_negative(file, || format!("{} {name}", what()), value);
    let circumscribe = 1.0 / (std::f64::consts::PI / CIRCLE_SAMPLES as f64).cos();
    let unit_circle = (0..CIRCLE_SAMPLES).map(|k| {
        let phi = std::f64::consts::TAU * k as f64 / CIRCLE_SAMPLES as f64;
        phi.sin_cos()
    });
    let floor = |p: [f64; 3]| [p[0], p[1]];
    match geometry {
        Geometry::Box { size } => {
            let h = [
                dim("box size x", size[0])? / 2.0,
                dim("box size y", size[1])? / 2.0,
                dim("box size z", size[2])? / 2.0,
            ];
            for corner in 0..8 {
                let sign = |bit: usize| if corner >> bit & 1 == 1 { 1.0 } else { -1.0 };
                out.push(floor(pose.apply([
                    sign(0) * h[0],
                    sign(1) * h[1],
                    sign(2) * h[2],
                ])));
            }
        }
        Geometry::Cylinder { radius, length } => {
            let r = dim("cylinder radius", *radius)? * circumscribe;
            let half = dim("cylinder length", *length)? / 2.0;
            for (s, c) in unit_circle {
                for z in [-half, half] {
                    out.push(floor(pose.apply([r * c, r * s, z])));
                }
            }
        }
        Geometry::Sphere { radius } | Geometry::Capsule { radius, .. } => {
            let r = dim("radius", *radius)? * circumscribe;
            let half = match geometry {
                Geometry::Capsule { length, .. } => dim("capsule length", *length)? / 2.0,
                _ => 0.0,
            };
            let ends = [
                floor(pose.apply([0.0, 0.0, -half])),
                floor(pose.apply([0.0, 0.0, half])),
            ];
            for (s, c) in unit_circle {
                for [x, y] in ends {
                    out.push([x + r * c, y + r * s]);
                }
            }
        }
        // Handled by the caller (a mesh cannot be projected without its file).
        Geometry::Mesh { .. } => {}
    }
    Ok(())
}

/// Finds the two drive-wheel joints and reads radius, track, axle midpoint
/// and rim speed limit.
fn drive_wheels_of(
    robot: &Robot,
    poses: &HashMap<&str, Iso>,
    names: &[String],
    file: &str,
) -> Result<DriveWheels> {
    let [left, right] = names else {
        return Err(Error::DriveWheelCount {
            file: file.to_owned(),
            count: names.len(),
        });
    };
    let mut wheels = Vec::with_capacity(2);
    for name in [left, right] {
        let Some(joint) = robot.joints.iter().find(|j| &j.name == name) else {
            return Err(Error::DriveWheelNotFound {
                file: file.to_owned(),
                joint: name.clone(),
            });
        };
        let child = joint.child.link.as_str();
        let link = robot.links.iter().find(|l| l.name == child);
        let cylinder_radius = |g: &Geometry| match g {
            Geometry::Cylinder { radius, .. } => Some(*radius),
            _ => None,
        };
        let radius = link.and_then(|l| {
            l.collision
                .iter()
                .find_map(|c| cylinder_radius(&c.geometry))
                .or_else(|| l.visual.iter().find_map(|v| cylinder_radius(&v.geometry)))
        });
        let Some(radius) = radius else {
            return Err(Error::WheelRadiusNotFound {
                file: file.to_owned(),
                joint: name.clone(),
                link: child.to_owned(),
            });
        };
        let radius = positive(file, || format!("drive wheel `{child}` radius"), radius)?;
        let velocity = joint.limit.velocity;
        if velocity.is_nan() || velocity < 0.0 {
            return Err(Error::InvalidValue {
                file: file.to_owned(),
                field: format!("joint `{name}` limit velocity"),
                value: velocity,
                expected: "a number >= 0 (0 or absent: no limit)",
            });
        }
        // urdf-rs gives 0 (URDF < 1.2) or infinity (1.2) for an absent limit.
        let rim = (velocity > 0.0 && velocity.is_finite()).then_some(velocity * radius);
        let origin = poses[child].t;
        wheels.push((radius, rim, [origin[0], origin[1]]));
    }
    let (r0, rim0, p0) = wheels[0];
    let (r1, rim1, p1) = wheels[1];
    let track = (p1[0] - p0[0]).hypot(p1[1] - p0[1]);
    let track = positive(
        file,
        || format!("track between `{left}` and `{right}`"),
        track,
    )?;
    let rim_speed_max = match (rim0, rim1) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
    Ok(DriveWheels {
        radius: r0.min(r1),
        track,
        axle_mid: [0.5 * (p0[0] + p1[0]), 0.5 * (p0[1] + p1[1])],
        rim_speed_max,
    })
}

fn non_negative(file: &str, what: impl Fn() -> String, value: f64) -> Result<f64> {
    crate::model::non_negative(file, &what(), value)
}

fn positive(file: &str, what: impl Fn() -> String, value: f64) -> Result<f64> {
    crate::model::positive(file, &what(), value)
}

/// Upper bound of the element nesting depth of an XML text (a scan over
/// tags; comments, declarations and quoted attribute values are skipped).
fn xml_depth(text: &str) -> usize {
    let bytes = text.as_bytes();
    let (mut depth, mut max, mut i) = (0usize, 0usize, 0usize);
    while i < bytes.len() {
        if bytes[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &bytes[i..];
        let skip_to = |end: &[u8]| {
            rest.windows(end.len())
                .position(|w| w == end)
                .map_or(bytes.len(), |k| i + k + end.len())
        };
        match rest.get(1) {
            Some(b'/') => {
                depth = depth.saturating_sub(1);
                i += 2;
            }
            _ if rest.starts_with(b"<!--") => i = skip_to(b"-->"),
            _ if rest.starts_with(b"<![CDATA[") => i = skip_to(b"]]>"),
            Some(b'!' | b'?') => i = skip_to(b">"),
            _ => {
                // Scan to the tag's `>` outside quotes; `/>` closes it at once.
                let mut j = i + 1;
                let mut quote = None;
                while j < bytes.len() {
                    match (quote, bytes[j]) {
                        (None, q @ (b'"' | b'\'')) => quote = Some(q),
                        (Some(q), c) if c == q => quote = None,
                        (None, b'>') => break,
                        _ => {}
                    }
                    j += 1;
                }
                max = max.max(depth + 1);
                if !(j < bytes.len() && bytes[j - 1] == b'/') {
                    depth += 1;
                }
                i = j + 1;
            }
        }
    }
    max
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    use super::*;
    use crate::footprint;

    const TWO_LINKS: &str = r#"<robot name="r">
      <link name="base">
        <inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
        <collision><origin xyz="0.1 0 0.2"/><geometry><box size="0.4 0.2 0.1"/></geometry></collision>
      </link>
      <link name="wheel">
        <inertial><mass value="0.5"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
        <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.04"/></geometry></collision>
      </link>
      <joint name="j" type="continuous">
        <origin xyz="0 0.3 0.1"/><parent link="base"/><child link="wheel"/><axis xyz="0 1 0"/>
        <limit effort="1" velocity="10"/>
      </joint>
    </robot>"#;

    #[test]
    fn rpy_matches_urdf_convention() {
        // Yaw π/2 maps x onto y; pitch π/2 maps x onto −z; roll π/2 maps y onto z.
        let yaw = Iso::from_xyz_rpy([0.0; 3], [0.0, 0.0, std::f64::consts::FRAC_PI_2])
            .apply([1.0, 0.0, 0.0]);
        let pitch = Iso::from_xyz_rpy([0.0; 3], [0.0, std::f64::consts::FRAC_PI_2, 0.0])
            .apply([1.0, 0.0, 0.0]);
        let roll = Iso::from_xyz_rpy([0.0; 3], [std::f64::consts::FRAC_PI_2, 0.0, 0.0])
            .apply([0.0, 1.0, 0.0]);
        for (got, want) in [
            (yaw, [0.0, 1.0, 0.0]),
            (pitch, [0.0, 0.0, -1.0]),
            (roll, [0.0, 0.0, 1.0]),
        ] {
            for k in 0..3 {
                assert_relative_eq!(got[k], want[k], epsilon = 1e-12);
            }
        }
    }

    #[test]
    fn mass_and_lying_wheel_projection() {
        let robot = parse(TWO_LINKS, "t.urdf").expect("parse");
        let info = analyse(&robot, None, "t.urdf").expect("analyse");
        assert_relative_eq!(info.mass, 2.5);
        assert_eq!(info.floor_points.len(), 8 + 2 * CIRCLE_SAMPLES);
        // The wheel (axis along y after the roll) projects as a rectangle
        // x ∈ ±r/cos(π/16), y ∈ 0.3 ± 0.02.
        let wheel = &info.floor_points[8..];
        let r = 0.1 / (std::f64::consts::PI / 16.0).cos();
        let max_x = wheel.iter().map(|p| p[0]).fold(f64::MIN, f64::max);
        let (min_y, max_y) = wheel.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
            (lo.min(p[1]), hi.max(p[1]))
        });
        assert_relative_eq!(max_x, r, epsilon = 1e-12);
        assert_relative_eq!(min_y, 0.28, epsilon = 1e-12);
        assert_relative_eq!(max_y, 0.32, epsilon = 1e-12);
    }

    #[test]
    fn tree_errors() {
        let unknown = TWO_LINKS.replace(r#"<child link="wheel"/>"#, r#"<child link="nope"/>"#);
        let robot = parse(&unknown, "t").expect("parse");
        assert!(matches!(
            analyse(&robot, None, "t"),
            Err(Error::UnknownLink { .. })
        ));
        let cycle = TWO_LINKS.replace(
            "</robot>",
            r#"<joint name="back" type="fixed"><parent link="wheel"/><child link="base"/></joint></robot>"#,
        );
        let robot = parse(&cycle, "t").expect("parse");
        assert!(matches!(
            analyse(&robot, None, "t"),
            Err(Error::NotATree { .. })
        ));
        let two_roots = TWO_LINKS.replace(
            r#"<robot name="r">"#,
            r#"<robot name="r"><link name="extra"/>"#,
        );
        let robot = parse(&two_roots, "t").expect("parse");
        assert!(
            matches!(analyse(&robot, None, "t"), Err(Error::NotATree { ref roots, .. }) if roots.len() == 2)
        );
    }

    #[test]
    fn xml_depth_counts_nesting_only() {
        assert_eq!(xml_depth("<a><b/><c x=\"/>\"><d></d></c></a>"), 3);
        assert_eq!(xml_depth("<?xml version=\"1.0\"?><!-- <x><y> --><a/>"), 1);
        assert_eq!(xml_depth("<a><![CDATA[<b><c>]]><!DOCTYPE x></a>"), 1);
        assert_eq!(xml_depth(&"<a>".repeat(1000)), 1000);
        let deep = format!("<robot>{}</robot>", "<link>".repeat(10_000));
        assert!(matches!(parse(&deep, "d"), Err(Error::TooDeep { .. })));
    }

    /// One primitive of a random test robot.
    #[derive(Debug, Clone)]
    enum Shape {
        Cuboid([f64; 3]),
        Cylinder(f64, f64),
        Sphere(f64),
        Capsule(f64, f64),
    }

    fn shape() -> impl Strategy<Value = Shape> {
        prop_oneof![
            (0.01..1.0f64, 0.01..1.0f64, 0.01..1.0f64)
                .prop_map(|(x, y, z)| Shape::Cuboid([x, y, z])),
            (0.01..0.5f64, 0.0..1.0f64).prop_map(|(r, l)| Shape::Cylinder(r, l)),
            (0.01..0.5f64).prop_map(Shape::Sphere),
            (0.01..0.5f64, 0.0..1.0f64).prop_map(|(r, l)| Shape::Capsule(r, l)),
        ]
    }

    /// An origin's `xyz` and `rpy`.
    type XyzRpy = ([f64; 3], [f64; 3]);

    fn pose() -> impl Strategy<Value = XyzRpy> {
        let c = -1.0..1.0f64;
        let a = -3.2..3.2f64;
        ((c.clone(), c.clone(), c), (a.clone(), a.clone(), a))
            .prop_map(|((x, y, z), (r, p, w))| ([x, y, z], [r, p, w]))
    }

    /// A chain of links, each with one primitive at a random pose, joined by
    /// joints at random poses.
    fn chain_urdf(parts: &[(Shape, XyzRpy, XyzRpy)]) -> String {
        let fmt = |v: [f64; 3]| format!("{} {} {}", v[0], v[1], v[2]);
        let mut s = String::from("<robot name=\"random\">");
        for (i, (shape, (cx, cr), _)) in parts.iter().enumerate() {
            let geometry = match shape {
                Shape::Cuboid(size) => format!("<box size=\"{}\"/>", fmt(*size)),
                Shape::Cylinder(r, l) => format!("<cylinder radius=\"{r}\" length=\"{l}\"/>"),
                Shape::Sphere(r) => format!("<sphere radius=\"{r}\"/>"),
                Shape::Capsule(r, l) => format!("<capsule radius=\"{r}\" length=\"{l}\"/>"),
            };
            s += &format!(
                "<link name=\"l{i}\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial>\
                 <collision><origin xyz=\"{}\" rpy=\"{}\"/><geometry>{geometry}</geometry></collision></link>",
                fmt(*cx),
                fmt(*cr)
            );
        }
        for (i, (_, _, (jx, jr))) in parts.iter().enumerate().skip(1) {
            s += &format!(
                "<joint name=\"j{i}\" type=\"revolute\"><origin xyz=\"{}\" rpy=\"{}\"/><parent link=\"l{}\"/><child link=\"l{i}\"/>\
                 <axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>",
                fmt(*jx),
                fmt(*jr),
                i - 1
            );
        }
        s + "</robot>"
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// The footprint hull holds every projected collision point, and
        /// mass is the sum of the link masses.
        #[test]
        fn hull_contains_every_projected_point(
            parts in prop::collection::vec((shape(), pose(), pose()), 1..6)
        ) {
            let text = chain_urdf(&parts);
            let robot = parse(&text, "random").expect("generated URDF parses");
            let info = analyse(&robot, None, "random").expect("generated URDF is valid");
            prop_assert!((info.mass - parts.len() as f64).abs() < 1e-9);
            if let Some(hull) = footprint::convex_hull(&info.floor_points) {
                for p in &info.floor_points {
                    prop_assert!(footprint::contains(&hull, *p, 1e-9), "{p:?} outside");
                }
            }
        }
    }
}

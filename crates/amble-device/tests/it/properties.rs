//! Property tests: the footprint holds the collision geometry; no input panics.

use amble_device::{DeviceModel, Profile, footprint};
use proptest::prelude::*;

use crate::ROBOT_PROFILE;

/// `R = Rz(yaw)·Ry(pitch)·Rx(roll)` applied to `p`, then `+ t`: written
/// here again, independently of the loader.
fn transform(t: [f64; 3], rpy: [f64; 3], p: [f64; 3]) -> [f64; 3] {
    let rx = [
        p[0],
        rpy[0].cos() * p[1] - rpy[0].sin() * p[2],
        rpy[0].sin() * p[1] + rpy[0].cos() * p[2],
    ];
    let ry = [
        rpy[1].cos() * rx[0] + rpy[1].sin() * rx[2],
        rx[1],
        -rpy[1].sin() * rx[0] + rpy[1].cos() * rx[2],
    ];
    let rz = [
        rpy[2].cos() * ry[0] - rpy[2].sin() * ry[1],
        rpy[2].sin() * ry[0] + rpy[2].cos() * ry[1],
        ry[2],
    ];
    [rz[0] + t[0], rz[1] + t[1], rz[2] + t[2]]
}

/// A box or a cylinder at a pose, in a link fixed to the root at a pose.
#[derive(Debug, Clone)]
struct Part {
    cylinder: bool,
    size: [f64; 3],
    joint: ([f64; 3], [f64; 3]),
    origin: ([f64; 3], [f64; 3]),
}

fn part() -> impl Strategy<Value = Part> {
    let pose = || {
        (
            prop::array::uniform3(-1.0..1.0f64),
            prop::array::uniform3(-3.2..3.2f64),
        )
    };
    (
        any::<bool>(),
        prop::array::uniform3(0.02..0.8f64),
        pose(),
        pose(),
    )
        .prop_map(|(cylinder, size, joint, origin)| Part {
            cylinder,
            size,
            joint,
            origin,
        })
}

fn urdf_of(parts: &[Part]) -> String {
    let v = |a: [f64; 3]| format!("{} {} {}", a[0], a[1], a[2]);
    let inertial = r#"<inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>"#;
    let mut s = format!(r#"<robot name="random"><link name="root">{inertial}</link>"#);
    for (i, p) in parts.iter().enumerate() {
        let geometry = if p.cylinder {
            format!(
                r#"<cylinder radius="{}" length="{}"/>"#,
                p.size[0], p.size[1]
            )
        } else {
            format!(r#"<box size="{}"/>"#, v(p.size))
        };
        s += &format!(
            r#"<link name="l{i}">{inertial}<collision><origin xyz="{}" rpy="{}"/><geometry>{geometry}</geometry></collision></link>
               <joint name="j{i}" type="fixed"><origin xyz="{}" rpy="{}"/><parent link="root"/><child link="l{i}"/></joint>"#,
            v(p.origin.0),
            v(p.origin.1),
            v(p.joint.0),
            v(p.joint.1),
        );
    }
    s + "</robot>"
}

/// Points on the surface of a part in the root frame: box corners, or
/// points on the true end circles of a cylinder.
fn surface_points(p: &Part) -> Vec<[f64; 3]> {
    let local: Vec<[f64; 3]> = if p.cylinder {
        let (r, h) = (p.size[0], p.size[1] / 2.0);
        (0..37)
            .flat_map(|k| {
                let a = f64::from(k) * 0.17;
                [
                    [r * a.cos(), r * a.sin(), -h],
                    [r * a.cos(), r * a.sin(), h],
                ]
            })
            .collect()
    } else {
        let h = p.size.map(|x| x / 2.0);
        (0..8)
            .map(|c| {
                let s = |bit: u32| if c >> bit & 1 == 1 { 1.0 } else { -1.0 };
                [s(0) * h[0], s(1) * h[1], s(2) * h[2]]
            })
            .collect()
    };
    local
        .into_iter()
        .map(|q| transform(p.joint.0, p.joint.1, transform(p.origin.0, p.origin.1, q)))
        .collect()
}

/// Printable garbage with URDF and TOML fragments mixed in, so the parsers
/// get past their first byte.
fn garbage() -> impl Strategy<Value = String> {
    let token = prop_oneof![
        Just("<robot name=\"g\">".to_owned()),
        Just("</robot>".to_owned()),
        Just("<link name=\"a\">".to_owned()),
        Just("<link name=\"b\"/>".to_owned()),
        Just("</link>".to_owned()),
        Just("<inertial><mass value=\"".to_owned()),
        Just("\"/></inertial>".to_owned()),
        Just("<collision><geometry><box size=\"".to_owned()),
        Just("<cylinder radius=\"".to_owned()),
        Just("\"/></geometry></collision>".to_owned()),
        Just(
            "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>"
                .to_owned()
        ),
        Just("NaN".to_owned()),
        Just("-inf".to_owned()),
        Just("1e308".to_owned()),
        Just("name = \"x\"\n".to_owned()),
        Just("[limits]\n".to_owned()),
        Just("a_max = ".to_owned()),
        Just("kind = \"walker\"\n".to_owned()),
        Just("urdf = \"walker.urdf\"\n".to_owned()),
        Just("footprint = [[".to_owned()),
        "[ -~]{0,12}",
        any::<String>().prop_map(|s| s.chars().take(8).collect()),
    ];
    prop::collection::vec(token, 0..24).prop_map(|t| t.concat())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn footprint_hull_contains_every_projected_collision_point(parts in prop::collection::vec(part(), 1..5)) {
        let profile = Profile::from_toml_str(ROBOT_PROFILE, "random.toml").expect("profile");
        let text = urdf_of(&parts);
        match DeviceModel::from_urdf_str(&text, &profile) {
            Ok(m) => {
                prop_assert!((m.mass - (parts.len() as f64 + 1.0)).abs() < 1e-9);
                for p in parts.iter().flat_map(surface_points) {
                    prop_assert!(
                        footprint::contains(&m.footprint, [p[0], p[1]], 1e-9),
                        "{p:?} outside {:?}", m.footprint
                    );
                }
            }
            // Thin parts seen edge-on can project to a segment.
            Err(amble_device::Error::DegenerateFootprint { .. }) => {}
            Err(e) => prop_assert!(false, "{e}"),
        }
    }

    #[test]
    fn garbage_never_panics_the_loaders(text in garbage()) {
        let profile = Profile::from_toml_str(ROBOT_PROFILE, "g.toml").expect("profile");
        let _ = DeviceModel::from_urdf_str(&text, &profile);
        let _ = DeviceModel::from_profile_str(&text, crate::devices_dir(), "g.toml");
        let _ = Profile::from_toml_str(&text, "g.toml");
    }

    #[test]
    fn arbitrary_strings_never_panic_the_loaders(text in any::<String>()) {
        let profile = Profile::from_toml_str(ROBOT_PROFILE, "g.toml").expect("profile");
        let _ = DeviceModel::from_urdf_str(&text, &profile);
        let _ = DeviceModel::from_profile_str(&text, crate::devices_dir(), "g.toml");
    }
}

//! Bad files are refused with an error naming the file and the problem.

use amble_device::{DeviceModel, Error, Profile};

use crate::{ONE_BOX, ROBOT_PROFILE};

fn profile() -> Profile {
    Profile::from_toml_str(ROBOT_PROFILE, "test.toml").expect("test profile")
}

#[test]
fn one_box_loads() {
    let m = DeviceModel::from_urdf_str(ONE_BOX, &profile()).expect("one box");
    assert!((m.mass - 3.0).abs() < 1e-12);
    assert!((m.length - 0.6).abs() < 1e-12 && (m.width - 0.4).abs() < 1e-12);
    assert_eq!(m.wheel_radius, None);
}

#[test]
fn xacro_only_file() {
    let xacro = r#"<?xml version="1.0"?>
<robot name="w" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:property name="r" value="0.1"/>
  <xacro:include filename="$(find walker)/urdf/walker.xacro"/>
  <xacro:walker r="${r}"/>
</robot>"#;
    let err = DeviceModel::from_urdf_str(xacro, &profile()).expect_err("xacro");
    assert!(
        matches!(err, Error::Xacro { ref file } if file == "test.urdf"),
        "{err:?}"
    );
    assert!(err.to_string().contains("xacro"), "{err}");
}

#[test]
fn robot_without_links() {
    let err = DeviceModel::from_urdf_str(r#"<robot name="empty"></robot>"#, &profile())
        .expect_err("empty");
    assert!(matches!(err, Error::NoLinks { .. }), "{err:?}");
}

#[test]
fn zero_mass_robot() {
    let no_inertial = r#"<robot name="ghost"><link name="base">
      <collision><geometry><box size="0.6 0.4 0.2"/></geometry></collision></link></robot>"#;
    let err = DeviceModel::from_urdf_str(no_inertial, &profile()).expect_err("massless");
    assert!(
        matches!(err, Error::NonPositiveMass { mass, .. } if mass == 0.0),
        "{err:?}"
    );
    let negative = ONE_BOX.replace(r#"<mass value="3"/>"#, r#"<mass value="-3"/>"#);
    let err = DeviceModel::from_urdf_str(&negative, &profile()).expect_err("negative");
    assert!(
        matches!(err, Error::InvalidValue { ref field, .. } if field.contains("mass")),
        "{err:?}"
    );
}

#[test]
fn non_finite_numbers_in_urdf() {
    for bad in [
        ONE_BOX.replace(r#"size="0.6 0.4 0.2""#, r#"size="0.6 NaN 0.2""#),
        ONE_BOX.replace(r#"<mass value="3"/>"#, r#"<mass value="inf"/>"#),
        ONE_BOX.replace("<geometry>", r#"<origin xyz="0 inf 0"/><geometry>"#),
    ] {
        let err = DeviceModel::from_urdf_str(&bad, &profile()).expect_err(&bad);
        assert!(
            matches!(err, Error::InvalidValue { .. } | Error::UrdfSyntax { .. }),
            "{err:?}"
        );
    }
}

#[test]
fn negative_limit_in_profile() {
    let text = ROBOT_PROFILE.replace("a_max = 0.5", "a_max = -0.5");
    let err = DeviceModel::from_profile_str(&text, crate::devices_dir(), "neg.toml")
        .expect_err("negative a_max");
    assert!(
        matches!(err, Error::InvalidValue { ref file, ref field, value, .. }
            if file == "neg.toml" && field == "limits.a_max" && (value + 0.5).abs() < 1e-12),
        "{err:?}"
    );
    let message = err.to_string();
    assert!(
        message.contains("neg.toml") && message.contains("a_max") && message.contains("-0.5"),
        "{message}"
    );
    for bad in ["0", "nan", "inf"] {
        let text = ROBOT_PROFILE.replace("kappa_dot_max = 2.0", &format!("kappa_dot_max = {bad}"));
        let err = DeviceModel::from_urdf_str(
            ONE_BOX,
            &Profile::from_toml_str(&text, "t").expect("parses"),
        );
        assert!(
            matches!(err, Err(Error::InvalidValue { ref field, .. }) if field == "limits.kappa_dot_max"),
            "{err:?}"
        );
    }
}

#[test]
fn footprint_with_fewer_than_three_points() {
    let text = format!("footprint = [[0.3, 0.2], [-0.3, -0.2]]\n{ROBOT_PROFILE}");
    let p = Profile::from_toml_str(&text, "two.toml").expect("parses");
    let err = DeviceModel::from_urdf_str(ONE_BOX, &p).expect_err("two points");
    assert!(
        matches!(
            err,
            Error::DegenerateFootprint {
                distinct_points: 2,
                ..
            }
        ),
        "{err:?}"
    );
    let collinear = format!("footprint = [[0, 0], [1, 0], [2, 0]]\n{ROBOT_PROFILE}");
    let p = Profile::from_toml_str(&collinear, "line.toml").expect("parses");
    let err = DeviceModel::from_urdf_str(ONE_BOX, &p).expect_err("zero area");
    assert!(
        matches!(
            err,
            Error::DegenerateFootprint {
                distinct_points: 3,
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn unknown_profile_field_reports_line_and_column() {
    let text = ROBOT_PROFILE.replace("a_max = 0.5", "a_max = 0.5\nturbo = true");
    let err = DeviceModel::from_profile_str(&text, ".", "typo.toml").expect_err("unknown field");
    assert!(matches!(err, Error::ProfileSyntax { .. }), "{err:?}");
    let message = err.to_string();
    assert!(message.contains("typo.toml"), "{message}");
    assert!(message.contains("line 9, column 1"), "{message}");
    assert!(message.contains("turbo"), "{message}");
    let top = format!("colour = \"red\"\n{ROBOT_PROFILE}");
    let message = Profile::from_toml_str(&top, "top.toml")
        .expect_err("unknown")
        .to_string();
    assert!(message.contains("line 1"), "{message}");
}

#[test]
fn drive_wheel_problems() {
    let walker = amble_device::BUNDLED_WALKER_URDF;
    let base = amble_device::BUNDLED_WALKER_PROFILE;
    let missing = base.replace("right_wheel_joint", "rear_right_joint");
    let p = Profile::from_toml_str(&missing, "w.toml").expect("parses");
    let err = DeviceModel::from_urdf_str(walker, &p).expect_err("missing joint");
    assert!(
        matches!(err, Error::DriveWheelNotFound { ref joint, .. } if joint == "rear_right_joint"),
        "{err:?}"
    );
    let one = base.replace(
        r#"["left_wheel_joint", "right_wheel_joint"]"#,
        r#"["left_wheel_joint"]"#,
    );
    let p = Profile::from_toml_str(&one, "w.toml").expect("parses");
    assert!(matches!(
        DeviceModel::from_urdf_str(walker, &p),
        Err(Error::DriveWheelCount { count: 1, .. })
    ));
    let boxy = base.replace("right_wheel_joint", "seat_joint");
    let p = Profile::from_toml_str(&boxy, "w.toml").expect("parses");
    assert!(matches!(
        DeviceModel::from_urdf_str(walker, &p),
        Err(Error::WheelRadiusNotFound { .. })
    ));
}

#[test]
fn mesh_collision_needs_a_profile_footprint() {
    let mesh = ONE_BOX.replace(
        r#"<box size="0.6 0.4 0.2"/>"#,
        r#"<mesh filename="package://r/base.stl"/>"#,
    );
    let err = DeviceModel::from_urdf_str(&mesh, &profile()).expect_err("mesh");
    assert!(
        matches!(err, Error::MeshCollision { ref link, .. } if link == "base"),
        "{err:?}"
    );
    let text = format!(
        "footprint = [[0.3, 0.2], [-0.3, 0.2], [-0.3, -0.2], [0.3, -0.2]]\n{ROBOT_PROFILE}"
    );
    let p = Profile::from_toml_str(&text, "mesh.toml").expect("parses");
    let m = DeviceModel::from_urdf_str(&mesh, &p).expect("footprint given");
    assert!((m.length - 0.6).abs() < 1e-12 && (m.width - 0.4).abs() < 1e-12);
}

#[test]
fn missing_profile_file_names_the_path() {
    let err = DeviceModel::from_profile_file("/nonexistent/dir/walker.toml").expect_err("missing");
    assert!(matches!(err, Error::Io { .. }));
    assert!(
        err.to_string().contains("/nonexistent/dir/walker.toml"),
        "{err}"
    );
}

//! The shipped walker and vehicle load with the documented numbers.

use amble_device::{DeviceKind, DeviceModel, bundled_vehicle, bundled_walker};
use approx::assert_relative_eq;

use crate::devices_dir;

#[test]
fn walker_from_files_matches_the_bundled_copy() {
    let from_file =
        DeviceModel::from_profile_file(devices_dir().join("walker.toml")).expect("walker.toml");
    assert_eq!(from_file, bundled_walker());
}

#[test]
fn walker_numbers() {
    let w = bundled_walker();
    assert_eq!(w.kind, DeviceKind::Walker);
    assert_relative_eq!(w.mass, 12.0, epsilon = 1e-9);
    assert_relative_eq!(w.payload_mass, 0.0);
    assert_relative_eq!(w.total_mass(), 12.0, epsilon = 1e-9);
    assert!((0.62..=0.68).contains(&w.length), "length {}", w.length);
    assert!((0.58..=0.62).contains(&w.width), "width {}", w.width);
    assert_relative_eq!(w.wheel_radius.expect("wheel radius"), 0.1, epsilon = 1e-12);
    assert_relative_eq!(w.track.expect("track"), 0.55, epsilon = 1e-12);
    // min(profile 1.4, rim speed 15 rad/s · 0.1 m = 1.5)
    assert_relative_eq!(w.limits.v_max, 1.4);
    assert_relative_eq!(w.desired_speed, 1.0);
    assert_relative_eq!(w.limits.a_max, 0.5);
    assert_eq!(w.limits.j_long_max, Some(2.0));
    assert_eq!(w.limits.j_lat_max, Some(2.0));
    assert_relative_eq!(w.limits.kappa_max, 2.0);
    assert_relative_eq!(w.limits.kappa_dot_max, 2.0);
    assert_eq!(w.limits.yaw_rate_max, Some(1.0));
    assert_eq!(w.limits.a_lat_max, Some(0.5));
    assert_eq!(w.wheelbase, None);
    // Origin at the drive axle midpoint: wheels reach 0.1 m behind it and
    // the handles further back; the frame and casters are ahead.
    let min_x = w.footprint.iter().map(|p| p[0]).fold(f64::MAX, f64::min);
    let max_x = w.footprint.iter().map(|p| p[0]).fold(f64::MIN, f64::max);
    assert!((-0.13..-0.1).contains(&min_x), "rear {min_x}");
    assert!((0.5..0.56).contains(&max_x), "front {max_x}");
    assert!(w.footprint_shape().is_some());
    assert!(w.bounding_radius() > 0.5 && w.bounding_radius() < 0.7);
}

#[test]
fn vehicle_numbers() {
    let v = bundled_vehicle();
    assert_eq!(v.kind, DeviceKind::Vehicle);
    assert_relative_eq!(v.limits.kappa_max, 1.066f64.tan() / 2.5789, epsilon = 1e-12);
    assert_relative_eq!(v.limits.kappa_max, 0.7018, epsilon = 1e-4);
    assert_relative_eq!(v.length, 4.508, epsilon = 1e-12);
    assert_relative_eq!(v.width, 1.61, epsilon = 1e-12);
    assert_relative_eq!(v.half_width(), 0.805, epsilon = 1e-12);
    assert_relative_eq!(v.mass, 1093.0);
    assert_eq!(v.wheelbase, Some(2.5789));
    assert_relative_eq!(v.desired_speed, 10.0);
    assert_relative_eq!(v.limits.v_max, 50.8);
    assert_eq!(v.limits.yaw_rate_max, None);
    assert_eq!(v.limits.j_long_max, None);
    assert_eq!(v.limits.j_lat_max, None);
    assert_eq!(v.limits.a_lat_max, None);
    // a_max below v_switch, a_max·v_switch/v above.
    assert_relative_eq!(v.limits.accel_limit(5.0), 11.5);
    assert_relative_eq!(
        v.limits.accel_limit(20.0),
        11.5 * 7.319 / 20.0,
        epsilon = 1e-12
    );
    assert_relative_eq!(
        v.limits.yaw_rate_limit(10.0),
        10.0 * v.limits.kappa_max,
        epsilon = 1e-12
    );
    // Rectangle centred at the origin.
    for p in &v.footprint {
        assert_relative_eq!(p[0].abs(), 2.254, epsilon = 1e-12);
        assert_relative_eq!(p[1].abs(), 0.805, epsilon = 1e-12);
    }
    let from_file = DeviceModel::from_profile_file(crate::devices_dir().join("vehicle.toml"))
        .expect("vehicle.toml");
    assert_eq!(from_file, v);
}

#[test]
fn a_urdf_alone_loads_with_the_walker_defaults() {
    let urdf = crate::devices_dir().join("walker.urdf");
    let (model, was_urdf) =
        amble_device::DeviceModel::from_file(&urdf, amble_device::DeviceKind::Walker)
            .unwrap_or_else(|e| panic!("{e}"));
    assert!(was_urdf);
    let walker = amble_device::bundled_walker();
    // mass, footprint and drive wheels from the URDF, limits from the
    // walker profile: the bundled walker under another name
    assert_eq!(model.kind, amble_device::DeviceKind::Walker);
    assert_eq!(model.footprint, walker.footprint);
    assert_eq!(model.wheel_radius, walker.wheel_radius);
    assert_eq!(model.track, walker.track);
    assert_eq!(model.limits, walker.limits);
    approx::assert_relative_eq!(model.mass, walker.mass);
    approx::assert_relative_eq!(model.desired_speed, walker.desired_speed);
    assert!(model.name.contains("walker (URDF"), "{}", model.name);
    // a guide robot takes the same defaults under its own kind
    let robot =
        amble_device::DeviceModel::from_urdf_file(&urdf, amble_device::DeviceKind::GuideRobot)
            .unwrap();
    assert_eq!(robot.kind, amble_device::DeviceKind::GuideRobot);
    assert_eq!(robot.limits, walker.limits);
    // a TOML profile is still a profile
    let (toml, was_urdf) = amble_device::DeviceModel::from_file(
        crate::devices_dir().join("walker.toml"),
        amble_device::DeviceKind::Walker,
    )
    .unwrap();
    assert!(!was_urdf);
    assert_eq!(toml, walker);
}

#[test]
fn a_urdf_alone_cannot_be_a_vehicle() {
    let urdf = crate::devices_dir().join("walker.urdf");
    let err = amble_device::DeviceModel::from_urdf_file(&urdf, amble_device::DeviceKind::Vehicle)
        .unwrap_err();
    assert!(
        matches!(err, amble_device::Error::UrdfNeedsProfile { .. }),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains("walker.urdf") && msg.contains("TOML profile"),
        "{msg}"
    );
}

#[test]
fn a_file_that_is_neither_says_what_was_expected() {
    let dir = std::env::temp_dir().join(format!("amble-device-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("robot.cfg");
    std::fs::write(&path, "just some words\n").unwrap();
    let err =
        amble_device::DeviceModel::from_file(&path, amble_device::DeviceKind::Walker).unwrap_err();
    let msg = err.to_string();
    assert!(
        msg.contains("robot.cfg") && msg.contains("not a valid TOML device profile"),
        "{msg}"
    );
    assert!(msg.contains("or a URDF"), "{msg}");
    // content starting with `<` is taken for a URDF whatever the extension
    let xml = dir.join("robot.xml");
    std::fs::copy(crate::devices_dir().join("walker.urdf"), &xml).unwrap();
    assert!(
        amble_device::DeviceModel::from_file(&xml, amble_device::DeviceKind::Walker)
            .unwrap()
            .1
    );
    std::fs::remove_dir_all(&dir).ok();
}

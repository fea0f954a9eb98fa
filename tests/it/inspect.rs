//! Every bundled scenario loads, has a reference path of positive length,
//! and its summary (what `cargo xtask inspect --json` prints) has the keys
//! issue 2 asks for.

use std::path::PathBuf;

use crate::common::{root, scenario_files};

/// The keys `inspect --json` promises (issue 2, item 4).
const SUMMARY_KEYS: [&str; 8] = [
    "format",
    "lanelets",
    "static_obstacles",
    "dynamic_obstacles",
    "initial_velocity",
    "route_lanelets",
    "reference_path_length",
    "max_curvature",
];

fn check(files: &[PathBuf]) {
    for path in files {
        let name = path.display();
        let sc = amble::scenario::load(path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let length = sc.world.reference.length();
        assert!(
            length.is_finite() && length > 0.0,
            "{name}: path length {length}"
        );
        let json = serde_json::to_value(sc.summary()).expect("summary serialises");
        let obj = json.as_object().expect("summary is a JSON object");
        for key in SUMMARY_KEYS {
            assert!(obj.contains_key(key), "{name}: summary lacks `{key}`");
        }
        assert!(obj["format"].is_string(), "{name}: format");
        for key in [
            "lanelets",
            "static_obstacles",
            "dynamic_obstacles",
            "initial_velocity",
            "max_curvature",
        ] {
            let v = obj[key].as_f64().unwrap_or(f64::NAN);
            assert!(v.is_finite() && v >= 0.0, "{name}: {key} = {}", obj[key]);
        }
        assert!(obj["route_lanelets"].is_array(), "{name}: route_lanelets");
        let json_length = obj["reference_path_length"].as_f64().unwrap_or(f64::NAN);
        approx::assert_relative_eq!(json_length, length);
        // the one-line form `inspect --json` prints parses back
        let line = serde_json::to_string(&sc.summary()).expect("one line");
        assert!(!line.contains('\n'));
        assert_eq!(
            serde_json::from_str::<serde_json::Value>(&line).expect("parses"),
            json
        );
    }
}

/// Files of `scenarios/<dir>` that are neither scenarios nor Markdown
/// (sub-folders are checked on their own).
fn strays(dir: &str, ext: &str) -> Vec<PathBuf> {
    std::fs::read_dir(root().join("scenarios").join(dir))
        .expect("read scenario folder")
        .map(|e| e.expect("entry").path())
        .filter(|p| !p.is_dir() && !p.extension().is_some_and(|x| x == ext || x == "md"))
        .collect()
}

#[test]
fn every_commonroad_file_loads_with_a_summary() {
    let files = scenario_files("commonroad", "xml");
    assert!(files.len() >= 3, "bundled CommonRoad files: {files:?}");
    assert_eq!(strays("commonroad", "xml"), Vec::<PathBuf>::new());
    check(&files);
    for path in &files {
        let sc = amble::scenario::load(path).expect("loaded above");
        assert!(
            sc.format.to_string().starts_with("CommonRoad"),
            "{}",
            sc.format
        );
        assert!(!sc.route.is_empty(), "{}: empty route", path.display());
    }
}

#[test]
fn every_walkway_file_loads_with_a_summary() {
    let files = scenario_files("walkway", "toml");
    assert!(files.len() >= 3, "bundled walkway files: {files:?}");
    assert_eq!(strays("walkway", "toml"), Vec::<PathBuf>::new());
    check(&files);
    // the crowds (written by `cargo xtask crowd`)
    let crowds = scenario_files("walkway/crowd", "toml");
    assert_eq!(crowds.len(), 3, "{crowds:?}");
    assert_eq!(strays("walkway/crowd", "toml"), Vec::<PathBuf>::new());
    check(&crowds);
}

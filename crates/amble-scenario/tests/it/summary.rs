//! The summary `cargo xtask inspect` prints: JSON keys and the human block.

use amble_scenario::load;

use crate::scenarios;

const KEYS: &[&str] = &[
    "format",
    "name",
    "lanelets",
    "static_obstacles",
    "dynamic_obstacles",
    "pedestrians",
    "initial_velocity",
    "goal",
    "route_lanelets",
    "route_length",
    "reference_path_length",
    "max_curvature",
    "corridor_width_min",
    "corridor_width_max",
    "speed_limit",
];

#[test]
fn json_has_the_documented_keys() {
    for rel in [
        "commonroad/ZAM_Tjunction-1_27_T-1.xml",
        "walkway/corridor_pedestrians.toml",
    ] {
        let sc = load(scenarios(rel)).unwrap();
        let v = serde_json::to_value(sc.summary()).unwrap();
        for k in KEYS {
            assert!(v.get(k).is_some(), "{rel}: key {k} missing");
        }
        assert!(v["goal"]["s_goal"].as_f64().unwrap() > 0.0);
        assert!(v["reference_path_length"].as_f64().unwrap() > 0.0);
    }
    let sc = load(scenarios("commonroad/ZAM_Tjunction-1_27_T-1.xml")).unwrap();
    let v = serde_json::to_value(sc.summary()).unwrap();
    assert_eq!(v["format"], "CommonRoad 2020a");
    assert_eq!(v["dynamic_obstacles"], 5);
    assert_eq!(
        v["route_lanelets"].as_array().unwrap().last().unwrap(),
        50203
    );
    assert_eq!(v["speed_limit"], 14.0);
}

#[test]
fn display_names_what_a_user_checks_first() {
    let sc = load(scenarios("walkway/corridor_pedestrians.toml")).unwrap();
    let text = sc.summary().to_string();
    for want in [
        "corridor_pedestrians (walkway",
        "0 static, 0 dynamic, 2 pedestrians",
        "initial velocity  0.00 m/s",
        "reference path    30.00 m",
        "corridor width    2.20 .. 2.20 m",
    ] {
        assert!(text.contains(want), "missing {want:?} in\n{text}");
    }
}

//! Behaviour under load (issue 16): collisions told apart (at rest or in
//! motion, and with whom).

use amble::Method;
use amble_eval::{SimConfig, StopReason};

use crate::common::run;

/// A 1.4 m wide corridor closed by a wall 1.2 m ahead of a walker at
/// rest: it cannot move forward, and a pedestrian (id 2: the wall is 1)
/// walks into it from behind at 1 m/s.
const RUN_INTO_STANDING: &str = r#"
name = "run_into_standing"
dt = 0.1
time_limit = 12.0

[path]
centre = [[0, 0], [20, 0]]
width = 1.4

[[static_obstacles]]
kind = "wall"
shape = "rectangle"
length = 0.2
width = 3.0
s = 4.2

[[pedestrians]]
waypoints = [[-3.0, 0.0], [10.0, 0.0]]
speed = 1.0
radius = 0.3

[start]
s = 3.0
speed = 0.0

[goal]
s = 15.0
"#;

#[test]
fn an_agent_walking_into_a_standing_walker_is_a_collision_at_rest_with_its_id() {
    let sc = amble::scenario::from_walkway_str(RUN_INTO_STANDING, "run_into_standing.toml")
        .expect("scenario loads");
    for method in [Method::Baseline, Method::Proposed] {
        let r = run(&sc, method, &SimConfig::default());
        let o = &r.metrics.outcome;
        assert_eq!(r.stop, StopReason::Collision, "{}", method.name());
        assert!(o.collision, "{}", method.name());
        assert!(o.collision_at_rest, "{}: {o:?}", method.name());
        assert_eq!(o.collision_obstacle, Some(2), "{}", method.name());
        let json = serde_json::to_value(&r.metrics).expect("metrics serialise");
        assert_eq!(json["outcome"]["collision_at_rest"], true);
        assert_eq!(json["outcome"]["collision_obstacle"], 2);
    }
}

/// The corridor without the wall: a walker at 1 m/s and a pedestrian
/// coming at 2 m/s from 5 m ahead, too close to stop for (2 s of braking
/// at 0.5 m/s²), so the contact happens in motion.
fn without_wall(pedestrian: &str, speed: &str, time_limit: &str) -> String {
    let wall = "[[static_obstacles]]\nkind = \"wall\"\nshape = \"rectangle\"\nlength = 0.2\nwidth = 3.0\ns = 4.2\n";
    assert!(RUN_INTO_STANDING.contains(wall));
    RUN_INTO_STANDING
        .replace(wall, "")
        .replace(
            "waypoints = [[-3.0, 0.0], [10.0, 0.0]]\nspeed = 1.0",
            pedestrian,
        )
        .replace("s = 3.0\nspeed = 0.0", speed)
        .replace("time_limit = 12.0", time_limit)
}

#[test]
fn a_collision_in_motion_is_not_at_rest() {
    let text = without_wall(
        "waypoints = [[8.0, 0.0], [-3.0, 0.0]]\nspeed = 2.0",
        "s = 3.0\nspeed = 1.0",
        "time_limit = 12.0",
    );
    let sc = amble::scenario::from_walkway_str(&text, "head_on.toml").expect("scenario loads");
    let r = run(&sc, Method::Baseline, &SimConfig::default());
    let o = &r.metrics.outcome;
    assert!(o.collision, "{o:?}");
    let contact = r.executed.last().expect("steps");
    assert!(contact.point.v >= amble_eval::AT_REST_SPEED, "{contact:?}");
    assert!(!o.collision_at_rest, "{o:?}");
    assert_eq!(o.collision_obstacle, Some(1));
}

#[test]
fn no_collision_writes_false_and_null() {
    let text = without_wall(
        "waypoints = [[30.0, 0.0], [29.0, 0.0]]\nspeed = 1.0",
        "s = 3.0\nspeed = 0.0",
        "time_limit = 40.0",
    );
    let sc = amble::scenario::from_walkway_str(&text, "free.toml").expect("scenario loads");
    let r = run(&sc, Method::Baseline, &SimConfig::default());
    let o = &r.metrics.outcome;
    assert!(o.goal_reached && !o.collision, "{o:?}");
    assert!(!o.collision_at_rest);
    assert_eq!(o.collision_obstacle, None);
    let json = serde_json::to_value(&r.metrics).expect("metrics serialise");
    assert_eq!(json["outcome"]["collision_at_rest"], false);
    assert!(json["outcome"]["collision_obstacle"].is_null());
}

//! Walkway format: the shipped scenarios and malformed files.

use amble_scenario::{Error, Format, from_walkway_str, load};
use amble_world::{Motion, ObstacleKind};
use approx::assert_relative_eq;

use crate::{files, fixture, line_of, scenarios};

/// Walker width plus two safety margins, m.
const NEEDED: f64 = 0.6 + 2.0 * 0.2;

#[test]
fn every_walkway_scenario_loads() {
    let list = files(&scenarios("walkway"), "toml");
    let names: Vec<String> = list
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    for want in ["campus_walkway", "corridor_pedestrians", "junction_turn"] {
        assert!(names.iter().any(|n| n == want), "missing {want}");
    }
    for path in &list {
        let sc = load(path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(sc.format, Format::Walkway);
        assert!(sc.world.reference.length() > 0.0);
        assert!(sc.task.goal.s_goal > 0.0);
    }
}

/// Free lateral gaps `(right, left)` beside an obstacle occupying
/// `[d_lo, d_hi]` in a corridor `[r, l]`.
fn gaps(r: f64, l: f64, d_lo: f64, d_hi: f64) -> (f64, f64) {
    (d_lo - r, l - d_hi)
}

#[test]
fn every_obstacle_leaves_room_for_the_walker() {
    for path in files(&scenarios("walkway"), "toml") {
        let sc = load(&path).unwrap();
        let w = &sc.world;
        for o in &w.obstacles {
            // lateral extent of the obstacle over time (static: once)
            let poses: Vec<amble_world::Pose> = match &o.motion {
                Motion::Static(p) => vec![*p],
                Motion::Trajectory(t) => t.iter().map(|s| s.pose).collect(),
            };
            for pose in poses {
                // a pedestrian crossing the walkway blocks it while it
                // crosses (the walker gives way, crossing_near); the room
                // is owed by obstacles that stand or walk along it
                let along = w
                    .reference
                    .eval(w.reference.project(pose.x, pose.y, None).s)
                    .theta;
                if !o.is_static() && (pose.theta - along).cos().abs() < 0.5 {
                    continue;
                }
                let pts: Vec<[f64; 2]> = o
                    .shapes
                    .iter()
                    .flat_map(|s| s.vertices())
                    .map(|p| pose.apply(p))
                    .collect();
                let proj: Vec<_> = pts
                    .iter()
                    .map(|p| w.reference.project(p[0], p[1], None))
                    .collect();
                let s_mid = proj.iter().map(|p| p.s).sum::<f64>() / proj.len() as f64;
                if s_mid < 0.0 || s_mid > w.reference.length() {
                    continue;
                }
                let lo = proj.iter().map(|p| p.d).fold(f64::INFINITY, f64::min);
                let hi = proj.iter().map(|p| p.d).fold(f64::NEG_INFINITY, f64::max);
                let (r, l) = w.corridor.bounds(s_mid);
                let (gr, gl) = gaps(r, l, lo, hi);
                assert!(
                    gr.max(gl) >= NEEDED,
                    "{}: obstacle {} at s = {s_mid:.1} leaves {gr:.2} m / {gl:.2} m",
                    path.display(),
                    o.id
                );
            }
        }
    }
}

#[test]
fn campus_walkway_has_bollards_and_a_bump() {
    let sc = load(scenarios("walkway/campus_walkway.toml")).unwrap();
    let w = &sc.world;
    assert!((38.0..=42.0).contains(&w.reference.length()));
    assert_relative_eq!(w.corridor.width(20.0), 2.4);
    let n = w.obstacles.iter().filter(|o| o.label == "bollard").count();
    assert!((3..=4).contains(&n));
    assert_relative_eq!(w.surface.beta(26.0), 0.6);
    assert_relative_eq!(w.surface.beta(10.0), 0.0);
}

#[test]
fn corridor_pedestrians_walk_towards_the_walker() {
    let sc = load(scenarios("walkway/corridor_pedestrians.toml")).unwrap();
    let peds: Vec<_> = sc
        .world
        .obstacles
        .iter()
        .filter(|o| o.kind == ObstacleKind::Pedestrian)
        .collect();
    assert_eq!(peds.len(), 2);
    for p in peds {
        let a = p.state_at(6.0).unwrap();
        assert!(
            a.velocity[0] < -0.9 && a.velocity[0] > -1.3,
            "{:?}",
            a.velocity
        );
        // sampled at dt and held at the last waypoint until the time limit
        let end = p.state_at(sc.task.time_limit).unwrap();
        assert_relative_eq!(end.pose.x, -1.0, epsilon = 1e-9);
        assert_relative_eq!(end.velocity[0], 0.0);
    }
}

#[test]
fn junction_turns_ninety_degrees_left() {
    let sc = load(scenarios("walkway/junction_turn.toml")).unwrap();
    let r = &sc.world.reference;
    let turn = amble_path::wrap_angle(r.eval(r.length()).theta - r.eval(0.0).theta);
    assert_relative_eq!(turn, std::f64::consts::FRAC_PI_2, epsilon = 1e-3);
    assert!(sc.world.obstacles.iter().any(|o| o.label == "bench"));
    assert_relative_eq!(sc.world.corridor.width(10.0), 2.0);
}

fn minimal() -> String {
    std::fs::read_to_string(fixture("walkway_minimal.toml")).unwrap()
}

fn fail(toml: &str) -> (Error, String) {
    let e = from_walkway_str(toml, "bad.toml").expect_err("malformed walkway loaded");
    let msg = e.to_string();
    assert!(
        msg.starts_with("bad.toml:"),
        "message does not name the file: {msg}"
    );
    assert!(!msg.contains('\n'), "message is not one line: {msg}");
    (e, msg)
}

#[test]
fn negative_width() {
    let t = minimal().replace("width = 2.0", "width = -2.0");
    let (e, msg) = fail(&t);
    let line = line_of(&t, "width = -2.0");
    assert!(
        matches!(&e, Error::InvalidField { field, line: l, .. } if field == "path.width" && *l == line),
        "{msg}"
    );
    assert!(msg.starts_with(&format!("bad.toml:{line}:")), "{msg}");
}

#[test]
fn beta_outside_unit_interval() {
    let t = minimal().replace("beta = 0.4", "beta = 1.5");
    let (e, msg) = fail(&t);
    let line = line_of(&t, "beta = 1.5");
    assert!(
        matches!(&e, Error::InvalidField { field, line: l, .. } if field == "surface[0].beta" && *l == line),
        "{msg}"
    );
}

#[test]
fn other_walkway_errors() {
    let (e, msg) = fail(&minimal().replace("width = 2.0", "width = nan"));
    assert!(
        matches!(&e, Error::InvalidField { field, .. } if field == "path.width"),
        "{msg}"
    );
    let (e, msg) = fail(&minimal().replace("s = 18.0", "s = 30.0"));
    assert!(
        matches!(&e, Error::InvalidField { field, .. } if field == "goal.s"),
        "{msg}"
    );
    assert!(msg.contains("beyond the end of the path"), "{msg}");
    let (e, msg) = fail(&minimal().replace("[[0, 0], [10, 0], [20, 0]]", "[[0, 0]]"));
    assert!(
        matches!(&e, Error::InvalidField { field, .. } if field == "path.centre"),
        "{msg}"
    );
    let t = minimal().replace("radius = 0.5", "radius = 0.5\ncolour = \"red\"");
    let (e, msg) = fail(&t);
    assert!(
        matches!(e, Error::Toml { line, .. } if line == line_of(&t, "colour")),
        "{msg}"
    );
    assert!(msg.contains("colour"), "{msg}");
    let (e, msg) = fail(&minimal().replace("[path]", "[path\n"));
    assert!(matches!(e, Error::Toml { .. }), "{msg}");
    let (e, msg) = fail(&minimal().replace("s = 1.0", "s = 1.0\nx = 3.0\ny = 0.0"));
    assert!(
        matches!(&e, Error::InvalidField { field, .. } if field == "start.s"),
        "{msg}"
    );
    let (e, msg) = fail(&minimal().replace("s = 1.0", "x = 3.0\ny = 5.0"));
    assert!(
        matches!(&e, Error::InvalidField { field, .. } if field == "start"),
        "{msg}"
    );
}

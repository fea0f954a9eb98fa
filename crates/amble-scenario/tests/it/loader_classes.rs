//! One hand-made CommonRoad file per loader class of issue 11
//! (`tests/commonroad/`), each checked for what it loads to, not only that
//! it loads.

use std::path::PathBuf;

use amble_scenario::{Error, ExclusionReason, LoadOptions, load, load_with};
use amble_world::{GoalKind, Motion, ObstacleKind, Shape};
use approx::assert_relative_eq;

use crate::line_of;

/// `<workspace>/tests/commonroad/<name>`.
fn class(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/commonroad")
        .join(name)
}

fn text(name: &str) -> String {
    std::fs::read_to_string(class(name)).unwrap()
}

#[test]
fn time_only_goal_follows_the_lane_of_smallest_heading_change() {
    let sc = load(class("survival_lane_following.xml")).unwrap_or_else(|e| panic!("{e}"));
    let g = &sc.task.goal;
    assert_eq!(g.kind, GoalKind::Survival);
    assert!(g.shapes.is_empty());
    let w = g.time.unwrap();
    assert_relative_eq!(w.start, 4.0, epsilon = 1e-12);
    assert_relative_eq!(w.end, 8.0, epsilon = 1e-12);
    assert_relative_eq!(sc.task.time_limit, 8.5, epsilon = 1e-12);
    // straight on (3), not the left turn (2, the smaller id), and no
    // further than the window needs at 10 m/s (85 m from the lanelet start)
    assert_eq!(sc.route, vec![1, 3]);
    assert!(sc.goal_lanelets.is_empty());
    assert_relative_eq!(sc.route_length, 100.0, epsilon = 1e-9);
    // the goal sits at the route's end, before the straight extension
    assert_relative_eq!(g.s_goal, 100.0, epsilon = 0.05);
    assert!(sc.world.reference.length() > g.s_goal + 10.0);
    assert!(!g.is_reached(&sc.task.initial, 0.0, 7.9));
    assert!(g.is_reached(&sc.task.initial, 0.0, 8.0));
    let summary = sc.summary();
    assert_eq!(summary.goal.kind, "survival");
    assert!(summary.goal.description.contains("survive"), "{summary}");

    // a longer window (a faster pace) takes the chain on into 4
    let opts = LoadOptions {
        survival_pace: 20.0,
        ..LoadOptions::default()
    };
    let far = load_with(class("survival_lane_following.xml"), &opts).unwrap();
    assert_eq!(far.route, vec![1, 3, 4]);
    // and the chain ends where the map does
    let opts = LoadOptions {
        survival_pace: 100.0,
        ..LoadOptions::default()
    };
    let all = load_with(class("survival_lane_following.xml"), &opts).unwrap();
    assert_eq!(all.route, vec![1, 3, 4]);
    assert_relative_eq!(all.route_length, 150.0, epsilon = 1e-9);
}

#[test]
fn occupancy_set_parts_are_present_only_in_their_intervals() {
    let sc = load(class("occupancy_set.xml")).unwrap_or_else(|e| panic!("{e}"));
    let parts: Vec<_> = sc.world.obstacles.iter().filter(|o| o.id == 30).collect();
    assert_eq!(parts.len(), 3, "initial shape + two occupancies");
    assert!(parts.iter().all(|o| o.kind == ObstacleKind::Dynamic));
    // world-frame vertices of the parts present at t
    let placed = |t: f64| -> Vec<Vec<[f64; 2]>> {
        parts
            .iter()
            .filter_map(|o| {
                let st = o.state_at(t)?;
                Some(
                    o.shapes
                        .iter()
                        .flat_map(Shape::vertices)
                        .map(|p| st.pose.apply(p))
                        .collect(),
                )
            })
            .collect()
    };
    let x_range = |v: &[[f64; 2]]| {
        let xs = v.iter().map(|p| p[0]);
        (
            xs.clone().fold(f64::INFINITY, f64::min),
            xs.fold(f64::NEG_INFINITY, f64::max),
        )
    };
    // t = 0: the initial rectangle only (x in [58, 62])
    let at0 = placed(0.0);
    assert_eq!(at0.len(), 1);
    let (lo, hi) = x_range(&at0[0]);
    assert_relative_eq!(lo, 58.0, epsilon = 1e-9);
    assert_relative_eq!(hi, 62.0, epsilon = 1e-9);
    // t = 0.1 (step 1): the first set, exactly as written
    let at1 = placed(0.1);
    assert_eq!(at1.len(), 1);
    let (lo, hi) = x_range(&at1[0]);
    assert_relative_eq!(lo, 61.0, epsilon = 1e-9);
    assert_relative_eq!(hi, 66.0, epsilon = 1e-9);
    assert!(at1[0].iter().all(|p| (p[1].abs() - 1.0).abs() < 1e-9));
    // t = 0.3 (inside steps 2..4): the second set
    let at3 = placed(0.3);
    assert_eq!(at3.len(), 1);
    let (lo, hi) = x_range(&at3[0]);
    assert_relative_eq!(lo, 62.0, epsilon = 1e-9);
    assert_relative_eq!(hi, 72.0, epsilon = 1e-9);
    // after the last interval nothing is there
    assert!(placed(0.5).is_empty());
    // each part moves with the sets' centres (x: 63.5 at 0.1 s, 67 at 0.3 s)
    let st = parts
        .iter()
        .find_map(|o| o.state_at(0.3).filter(|_| o.state_at(0.1).is_none()))
        .unwrap();
    assert!(
        st.velocity[0] > 10.0 && st.velocity[1].abs() < 1e-9,
        "{st:?}"
    );
    // counted as one obstacle
    let s = sc.summary();
    assert_eq!(s.dynamic_obstacles, 1);
    assert_eq!(s.occupancy_parts, 3);
}

#[test]
fn repeated_initial_time_step_is_accepted_when_it_agrees() {
    let sc = load(class("repeated_initial_state.xml")).unwrap_or_else(|e| panic!("{e}"));
    let Motion::Trajectory(tr) = &sc.world.obstacles[0].motion else {
        panic!("dynamic obstacle")
    };
    // initial state, then steps 1 and 2: the repeat is not a sample of its own
    let times: Vec<f64> = tr.iter().map(|p| p.t).collect();
    assert_eq!(times.len(), 3, "{times:?}");
    assert_relative_eq!(times[0], 0.0);
    assert_relative_eq!(times[1], 0.1, epsilon = 1e-12);
    assert_relative_eq!(tr[0].pose.x, 60.0);
}

#[test]
fn repeated_initial_time_step_is_refused_when_it_contradicts() {
    let name = "repeated_initial_state_contradicting.xml";
    let xml = text(name);
    let err = load(class(name)).unwrap_err();
    let Error::ContradictingRepeat {
        line,
        initial_line,
        ref field,
        ref value,
        ref initial,
        ..
    } = err
    else {
        panic!("{err:?}")
    };
    assert_eq!(field, "position");
    assert_eq!(value, "(63, 0)");
    assert_eq!(initial, "(60, 0)");
    assert_eq!(initial_line, line_of(&xml, "<initialState>"));
    assert_eq!(line, line_of(&xml, "<state>"));
    let msg = err.to_string();
    assert!(
        msg.contains("dynamicObstacle 40") && msg.contains("(63, 0)") && msg.contains("(60, 0)"),
        "{msg}"
    );
}

#[test]
fn time_values_of_2018a_are_seconds() {
    let sc = load(class("time_in_seconds_2018a.xml")).unwrap_or_else(|e| panic!("{e}"));
    let w = sc.task.goal.time.unwrap();
    assert_relative_eq!(w.start, 4.0, epsilon = 1e-12);
    assert_relative_eq!(w.end, 5.0, epsilon = 1e-12);
    assert_relative_eq!(sc.task.time_limit, 5.5, epsilon = 1e-12);
    let Motion::Trajectory(tr) = &sc.world.obstacles[0].motion else {
        panic!("dynamic obstacle")
    };
    let times: Vec<f64> = tr.iter().map(|p| p.t).collect();
    assert_eq!(times.len(), 3);
    assert_relative_eq!(times[1], 0.1, epsilon = 1e-12);
    assert_relative_eq!(times[2], 0.2, epsilon = 1e-12);
    // 2018b (and 2020a) keep time steps: the same file as 2018b is ten
    // times faster (steps of 0.1 s)
    let b = text("time_in_seconds_2018a.xml").replace("\"2018a\"", "\"2018b\"");
    let sc = amble_scenario::from_commonroad_str(&b, "b.xml").unwrap();
    assert_relative_eq!(sc.task.goal.time.unwrap().end, 0.5, epsilon = 1e-12);
}

#[test]
fn recorded_ego_is_excluded_and_kept_with_its_reason() {
    let sc = load(class("recorded_ego.xml")).unwrap_or_else(|e| panic!("{e}"));
    let ids: Vec<i64> = sc.world.obstacles.iter().map(|o| o.id).collect();
    assert_eq!(ids, vec![43]);
    assert_eq!(sc.excluded_obstacles.len(), 1);
    let e = &sc.excluded_obstacles[0];
    assert_eq!(e.id, 42);
    assert_eq!(e.reason, ExclusionReason::RecordedEgo);
    assert_eq!(e.reason.name(), "recorded ego");
    assert_eq!(e.parts.len(), 1);
    let s = sc.summary();
    assert_eq!(s.excluded_obstacles.len(), 1);
    assert_eq!(s.excluded_obstacles[0].id, 42);
    assert!(s.to_string().contains("obstacle 42 (recorded ego)"), "{s}");
    let json = serde_json::to_value(&s).unwrap();
    assert_eq!(
        json["excluded_obstacles"],
        serde_json::json!([{"id": 42, "reason": "recorded ego"}])
    );
    // 0.6 m away it is an obstacle like any other
    let moved = text("recorded_ego.xml").replace("<x>10.3</x>", "<x>10.6</x>");
    let sc = amble_scenario::from_commonroad_str(&moved, "m.xml").unwrap();
    assert!(sc.excluded_obstacles.is_empty());
    assert_eq!(sc.world.obstacles.len(), 2);
    // and so it is 0.25 rad off the heading
    let turned = text("recorded_ego.xml").replace(
        "<orientation><exact>0.1</exact></orientation>\n      <time><exact>0</exact>",
        "<orientation><exact>0.25</exact></orientation>\n      <time><exact>0</exact>",
    );
    let sc = amble_scenario::from_commonroad_str(&turned, "t.xml").unwrap();
    assert!(sc.excluded_obstacles.is_empty());
}

#[test]
fn off_road_start_is_refused_with_the_distance() {
    let xml = text("start_off_road.xml");
    let err = load(class("start_off_road.xml")).unwrap_err();
    let Error::StartOffRoad {
        line,
        problem,
        distance,
        lanelet,
        half_width,
        ..
    } = err
    else {
        panic!("{err:?}")
    };
    assert_relative_eq!(distance, 8.25, epsilon = 1e-9);
    assert_relative_eq!(half_width, 1.75, epsilon = 1e-9);
    assert_eq!((problem, lanelet), (100, 1));
    assert_eq!(line, line_of(&xml, "<initialState>"));
    assert!(
        err.to_string()
            .contains("8.25 m from the nearest lanelet (1)"),
        "{err}"
    );
    // within half a lane width of the lanelet it is accepted
    let near = xml.replace("<y>10.0</y>", "<y>3.0</y>");
    assert!(amble_scenario::from_commonroad_str(&near, "n.xml").is_ok());
}

#[test]
fn corridor_covers_adjacent_same_direction_lanes_where_they_are_adjacent() {
    let sc = load(class("adjacent_lane.xml")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(sc.route, vec![1, 2]);
    let c = &sc.world.corridor;
    // beside lanelet 5 (x < 50): both lanes, not the opposite lane 6
    let (r, l) = c.bounds(20.0);
    assert_relative_eq!(r, -1.75, epsilon = 1e-6);
    assert_relative_eq!(l, 5.25, epsilon = 1e-6);
    // past x = 50: the route's lane only
    assert_relative_eq!(c.width(75.0), 3.5, epsilon = 1e-6);
    let (_, right, left) = c.samples();
    assert!(right.iter().zip(left).all(|(r, l)| r < l));
    // the old corridor, for comparison
    let opts = LoadOptions {
        corridor_adjacent: false,
        ..LoadOptions::default()
    };
    let narrow = load_with(class("adjacent_lane.xml"), &opts).unwrap();
    assert_relative_eq!(narrow.world.corridor.width(20.0), 3.5, epsilon = 1e-6);
}

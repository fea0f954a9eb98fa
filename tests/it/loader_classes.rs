//! What the loader classes of issue 11 feed the closed loop: a survival goal
//! succeeds only on the road, and `metrics.json` names the goal's kind and
//! the obstacles left out of the world.

use amble::Method;
use amble::world::GoalKind;
use amble_eval::{SimConfig, StopReason};

use crate::common::{remove, root, run, temp_dir};

fn class(name: &str) -> String {
    let path = root().join("tests/commonroad").join(name);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The survival fixture with its window ending at the start and the start
/// moved to `y`: the run ends at step 0, before any planning.
fn survival_at(y: &str) -> amble::scenario::Scenario {
    let xml = class("survival_lane_following.xml")
        .replace(
            "<intervalStart>40</intervalStart><intervalEnd>80</intervalEnd>",
            "<intervalStart>0</intervalStart><intervalEnd>0</intervalEnd>",
        )
        .replace(
            "<point><x>5.0</x><y>0.0</y></point>",
            &format!("<point><x>5.0</x><y>{y}</y></point>"),
        );
    amble::scenario::from_commonroad_str(&xml, "survival.xml").unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn survival_is_reached_only_inside_the_corridor() {
    let sc = survival_at("0.5");
    assert_eq!(sc.task.goal.kind, GoalKind::Survival);
    let r = run(&sc, Method::Baseline, &SimConfig::default());
    assert_eq!(r.stop, StopReason::Goal);
    assert!(r.metrics.outcome.goal_reached);
    assert_eq!(r.metrics.outcome.goal_kind, GoalKind::Survival);

    // 2.5 m left of the centre line is off the lane (|y| <= 1.75) but
    // within half a lane width of it: the loader accepts the start, and the
    // window ends with the device off the road
    let off = survival_at("2.5");
    let (r_bound, l_bound) = off.world.corridor.bounds(5.0);
    assert!(l_bound < 2.5 && r_bound < 0.0, "{r_bound} {l_bound}");
    let r = run(&off, Method::Baseline, &SimConfig::default());
    assert_eq!(r.stop, StopReason::OffRoad);
    assert!(!r.metrics.outcome.goal_reached);
}

#[test]
fn metrics_name_the_goal_kind_and_the_excluded_obstacles() {
    let xml = class("recorded_ego.xml");
    let sc = amble::scenario::from_commonroad_str(&xml, "recorded_ego.xml").unwrap();
    let sim = SimConfig {
        max_steps: Some(3),
        ..SimConfig::default()
    };
    let r = run(&sc, Method::Baseline, &sim);
    // the recorded ego would have been a collision at t = 0
    assert!(!r.metrics.outcome.collision);
    let dir = temp_dir("excluded");
    r.write(&dir).expect("write");
    let text = std::fs::read_to_string(dir.join("metrics.json")).expect("metrics.json");
    let m: serde_json::Value = serde_json::from_str(&text).expect("parses");
    assert_eq!(
        m["excluded_obstacles"],
        serde_json::json!([{"id": 42, "reason": "recorded ego"}])
    );
    assert_eq!(m["outcome"]["goal_kind"], "region");
    remove(&dir);

    // always present: `[]` when nothing is left out
    let xml = class("occupancy_set.xml");
    let sc = amble::scenario::from_commonroad_str(&xml, "occupancy_set.xml").unwrap();
    let r = run(&sc, Method::Baseline, &sim);
    let v = serde_json::to_value(&r.metrics).unwrap();
    assert_eq!(v["excluded_obstacles"], serde_json::json!([]));
}

/// A parked van blocks the only lane east (`overtaking.xml`): the corridor
/// takes in the lane west beside it from 50 m before the van to 50 m past
/// it (`LoadOptions::overtake_lead`) and nowhere else, not at all across a
/// solid line or with the lead at 0; and both methods pass the van through
/// that lane and reach the goal past it. Without the room both stopped in
/// front of the van until the time limit.
#[test]
fn a_parked_van_is_passed_in_the_other_lane() {
    use amble::scenario::{LoadOptions, from_commonroad_str_with};
    let xml = class("overtaking.xml");
    let load = |xml: &str, opts: &LoadOptions| {
        from_commonroad_str_with(xml, "overtaking.xml", opts).unwrap_or_else(|e| panic!("{e}"))
    };
    let left_at = |sc: &amble::scenario::Scenario, x: f64| sc.world.corridor.bounds(x).1;
    let sc = load(&xml, &LoadOptions::default());
    // the van spans x in [57.75, 62.25]: the room is [7.75, 112.25]
    for (x, left) in [
        (5.0, 1.75),
        (10.0, 5.25),
        (60.0, 5.25),
        (110.0, 5.25),
        (115.0, 1.75),
    ] {
        assert!(
            (left_at(&sc, x) - left).abs() < 1e-6,
            "x = {x}: left bound {} (want {left})",
            left_at(&sc, x)
        );
    }
    let solid = xml.replacen(
        "<lineMarking>dashed</lineMarking>",
        "<lineMarking>solid</lineMarking>",
        1,
    );
    // the shared bound marked solid by the neighbour (lanelet 2) alone,
    // with the route lanelet's own marking dashed or left out: maps often
    // mark a shared bound on one of its two lanelets only
    let dashed = "<lineMarking>dashed</lineMarking>";
    let second = {
        let first = xml.find(dashed).expect("lanelet 1's marking") + dashed.len();
        first + xml[first..].find(dashed).expect("lanelet 2's marking")
    };
    let theirs_solid = format!(
        "{}<lineMarking>solid</lineMarking>{}",
        &xml[..second],
        &xml[second + dashed.len()..]
    );
    let only_theirs = theirs_solid.replacen(dashed, "", 1);
    assert_ne!(theirs_solid, xml);
    assert_ne!(only_theirs, theirs_solid);
    let off = LoadOptions {
        overtake_lead: 0.0,
        ..LoadOptions::default()
    };
    for (what, closed) in [
        (
            "solid on the route's lanelet",
            load(&solid, &LoadOptions::default()),
        ),
        (
            "solid on the neighbour's",
            load(&theirs_solid, &LoadOptions::default()),
        ),
        (
            "solid on the neighbour's alone",
            load(&only_theirs, &LoadOptions::default()),
        ),
        ("lead 0", load(&xml, &off)),
    ] {
        assert!(
            (left_at(&closed, 60.0) - 1.75).abs() < 1e-6,
            "{what}: left bound {}",
            left_at(&closed, 60.0)
        );
    }
    // the van's own lane only: no room where nothing stands in it
    let empty = {
        let a = xml.find("<staticObstacle").expect("obstacle");
        let b = xml.find("</staticObstacle>").expect("obstacle end") + "</staticObstacle>".len();
        format!("{}{}", &xml[..a], &xml[b..])
    };
    assert!((left_at(&load(&empty, &LoadOptions::default()), 60.0) - 1.75).abs() < 1e-6);

    for method in [Method::Baseline, Method::Proposed] {
        let r = run(&sc, method, &SimConfig::default());
        assert_eq!(r.stop, StopReason::Goal, "{}", method.name());
        assert!(!r.metrics.outcome.collision);
        let widest = r
            .executed
            .iter()
            .map(|e| e.point.y)
            .fold(f64::MIN, f64::max);
        assert!(
            widest > 1.75,
            "{}: never left its lane ({widest})",
            method.name()
        );
    }
}

/// A deadline (`deadline_lane_return.xml`): a parked car in the lane, and
/// the goal "in the lane past it between t = 3.5 and 4.0 s". Both methods
/// pass in the lane beside it and are back inside the window. For the
/// proposed method that takes the goal's time window in the cost
/// (`amble_select::cost::deadline_miss`) and the second look at its unrefined
/// set when the refined winner misses the goal (`Plan::fallback`): without
/// them its refinement, keeping each plan like the last, held it in the
/// other lane until 4.4 s.
#[test]
fn the_lane_is_regained_inside_the_goals_time_window() {
    let xml = class("deadline_lane_return.xml");
    let sc = amble::scenario::from_commonroad_str(&xml, "deadline_lane_return.xml")
        .unwrap_or_else(|e| panic!("{e}"));
    for method in [Method::Baseline, Method::Proposed] {
        let r = run(&sc, method, &SimConfig::default());
        assert_eq!(r.stop, StopReason::Goal, "{}", method.name());
        assert!(!r.metrics.outcome.collision);
        let last = r.executed.last().expect("steps").point;
        assert!(
            (3.5..=4.0 + 1e-9).contains(&last.t),
            "{}: {}",
            method.name(),
            last.t
        );
        assert!(last.y < 4.0 && last.x > 75.0, "{last:?}");
        if method == Method::Proposed {
            assert!(
                r.cycles
                    .iter()
                    .any(|c| c.fallback && c.status == amble::PlanStatus::Ok),
                "the unrefined set was never taken"
            );
        }
    }
}

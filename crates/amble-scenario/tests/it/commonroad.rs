//! CommonRoad: the shipped files, the 2018 layout, and malformed inputs.

use amble_scenario::{Error, Format, LoadOptions, from_commonroad_str, load};
use amble_world::{Motion, ObstacleKind, Shape};
use approx::assert_relative_eq;

use crate::{files, fixture, line_of, scenarios};

fn curve() -> String {
    std::fs::read_to_string(fixture("curve_2020a.xml")).unwrap()
}

#[test]
fn every_shipped_commonroad_file_loads_with_a_usable_path_and_corridor() {
    let list = files(&scenarios("commonroad"), "xml");
    assert!(
        list.len() >= 10,
        "expected the shared CommonRoad files, found {}",
        list.len()
    );
    for path in list {
        let sc = load(&path).unwrap_or_else(|e| panic!("{e}"));
        let name = path.display();
        assert_eq!(sc.format, Format::CommonRoad2020a, "{name}");
        assert!(sc.world.reference.length() > 0.0, "{name}");
        assert!(!sc.route.is_empty(), "{name}");
        assert!(
            sc.goal_lanelets.contains(sc.route.last().unwrap()),
            "{name}"
        );
        let i = sc.task.initial;
        let p = sc.world.reference.project(i.x, i.y, None);
        let (r, l) = sc.world.corridor.bounds(p.s);
        assert!(
            r <= p.d && p.d <= l,
            "{name}: start d = {} not in [{r}, {l}]",
            p.d
        );
        assert!(
            (0.0..=sc.world.reference.length()).contains(&sc.task.goal.s_goal),
            "{name}"
        );
        assert!(sc.task.goal.s_goal > p.s, "{name}: goal behind the start");
        assert_relative_eq!(sc.world.dt, 0.1);
        assert!(
            sc.task.time_limit > sc.task.goal.time.unwrap().end,
            "{name}"
        );
        // every dynamic obstacle starts at its initial state and moves forward in time
        for o in &sc.world.obstacles {
            if let Motion::Trajectory(tr) = &o.motion {
                assert!(
                    tr.windows(2).all(|w| w[1].t > w[0].t),
                    "{name}: obstacle {}",
                    o.id
                );
            }
        }
    }
}

#[test]
fn tjunction_has_the_max_speed_sign_and_dynamic_obstacles() {
    let sc = load(scenarios("commonroad/ZAM_Tjunction-1_100_T-1.xml")).unwrap();
    assert_eq!(sc.name, "ZAM_Tjunction-1_100_T-1");
    assert_relative_eq!(sc.world.speed_limit.unwrap(), 14.0);
    assert_eq!(sc.lanelets.len(), 12);
    assert_eq!(sc.world.obstacles.len(), 5);
    assert!(
        sc.world
            .obstacles
            .iter()
            .all(|o| o.kind == ObstacleKind::Dynamic)
    );
    assert_relative_eq!(sc.task.initial.v, 2.477_793_3, epsilon = 1e-9);
    let g = sc.task.goal.time.unwrap();
    assert_relative_eq!(g.start, 14.6, epsilon = 1e-9);
    assert_relative_eq!(g.end, 14.7, epsilon = 1e-9);
    assert_eq!(sc.goal_lanelets, vec![50203]);
    // obstacle 1 begins at its initial state (time 0) and then follows its trajectory
    let Motion::Trajectory(tr) = &sc.world.obstacles[0].motion else {
        panic!("dynamic obstacle without trajectory")
    };
    assert_relative_eq!(tr[0].t, 0.0);
    assert_relative_eq!(tr[0].pose.x, 41.912_828);
    assert_relative_eq!(tr[1].t, 0.1, epsilon = 1e-12);
}

#[test]
fn scenario1_static_obstacles_and_no_speed_limit() {
    let sc = load(scenarios("commonroad/scenario1.xml")).unwrap();
    assert_eq!(sc.world.obstacles.len(), 4);
    assert!(sc.world.obstacles.iter().all(|o| o.is_static()));
    assert!(sc.world.speed_limit.is_none());
    assert_eq!(sc.route, vec![8, 5, 17]);
    let l1 = sc.lanelets.iter().find(|l| l.id == 1).unwrap();
    assert_eq!(l1.successors, vec![3, 12]);
    let adj = l1.adjacent_left.unwrap();
    assert_eq!(adj.id, 2);
    assert!(!adj.same_direction);
    assert_eq!(l1.lanelet_types, vec!["unknown".to_owned()]);
}

#[test]
fn layout_2018_reads_roles_speed_limits_and_shape_goals() {
    let sc = load(fixture("two_lanes_2018a.xml")).unwrap();
    assert_eq!(sc.format, Format::CommonRoad2018);
    assert_eq!(sc.route, vec![100, 101]);
    assert_relative_eq!(sc.world.speed_limit.unwrap(), 8.33);
    let kinds: Vec<ObstacleKind> = sc.world.obstacles.iter().map(|o| o.kind).collect();
    assert_eq!(
        kinds,
        vec![
            ObstacleKind::Static,
            ObstacleKind::Dynamic,
            ObstacleKind::Pedestrian
        ]
    );
    // the pedestrian has no initialState: its first trajectory state starts it
    let Motion::Trajectory(tr) = &sc.world.obstacles[2].motion else {
        panic!()
    };
    assert_eq!(tr.len(), 2);
    // interval values are read as their midpoint
    let Motion::Trajectory(car) = &sc.world.obstacles[1].motion else {
        panic!()
    };
    assert_relative_eq!(car[2].pose.theta, 0.0, epsilon = 1e-12);
    let g = &sc.task.goal;
    assert!(matches!(g.shapes[0], Shape::Rectangle { .. }));
    assert_relative_eq!(g.s_goal, 85.0, epsilon = 1e-6);
    assert_relative_eq!(g.orientation.unwrap().end, 0.3);
    assert_relative_eq!(g.velocity.unwrap().end, 10.0);
    let l100 = sc.lanelets.iter().find(|l| l.id == 100).unwrap();
    assert!(l100.adjacent_left.unwrap().same_direction);
    // the neighbouring lane (200, beside 100) joins the corridor unless
    // asked not to
    assert_relative_eq!(sc.world.corridor.width(20.0), 7.0, epsilon = 1e-6);
    let xml = std::fs::read_to_string(fixture("two_lanes_2018a.xml")).unwrap();
    let opts = LoadOptions {
        corridor_adjacent: false,
        ..LoadOptions::default()
    };
    let narrow = amble_scenario::from_commonroad_str_with(&xml, "two_lanes.xml", &opts).unwrap();
    assert_relative_eq!(narrow.world.corridor.width(20.0), 3.5, epsilon = 1e-6);
}

#[test]
fn curve_fixture_reads_sign_shapes_and_lanelet_goal() {
    let sc = from_commonroad_str(&curve(), "curve.xml").unwrap();
    assert_relative_eq!(sc.world.speed_limit.unwrap(), 8.33);
    assert_eq!(sc.route, vec![1, 2]);
    assert!(matches!(
        sc.world.obstacles[0].shapes[0],
        Shape::Circle { .. }
    ));
    assert!(matches!(
        sc.world.obstacles[1].shapes[0],
        Shape::Polygon { .. }
    ));
    // the goal is the lanelet's outline; its centre-line midpoint gives s_goal
    let g = &sc.task.goal;
    assert!(matches!(&g.shapes[0], Shape::Polygon { points } if points.len() == 12));
    assert_relative_eq!(
        g.s_goal,
        40.0 + 0.5 * 30.0 * std::f64::consts::FRAC_PI_4,
        epsilon = 0.1
    );
    assert_relative_eq!(
        sc.task.time_limit,
        9.0 + amble_scenario::TIME_LIMIT_MARGIN,
        epsilon = 1e-9
    );
}

/// The error of loading `xml` under the name `bad.xml`, with its message.
fn fail(xml: &str) -> (Error, String) {
    let e = from_commonroad_str(xml, "bad.xml").expect_err("malformed input loaded");
    let msg = e.to_string();
    assert!(
        msg.starts_with("bad.xml:"),
        "message does not name the file: {msg}"
    );
    assert!(!msg.contains('\n'), "message is not one line: {msg}");
    (e, msg)
}

#[test]
fn truncated_xml_is_a_syntax_error_with_position() {
    let xml = curve();
    let cut = &xml[..xml.len() / 2];
    let (e, msg) = fail(cut);
    assert!(matches!(e, Error::Xml { line, .. } if line > 1), "{msg}");
    assert!(msg.contains("XML syntax error"), "{msg}");
}

#[test]
fn missing_planning_problem() {
    let xml = curve();
    let (a, b) = (
        xml.find("<planningProblem").unwrap(),
        xml.find("</planningProblem>").unwrap() + "</planningProblem>".len(),
    );
    let cut = format!("{}{}", &xml[..a], &xml[b..]);
    let (e, msg) = fail(&cut);
    assert!(
        matches!(e, Error::MissingPlanningProblem { line, .. } if line == line_of(&cut, "<commonRoad ")),
        "{msg}"
    );
}

#[test]
fn nan_coordinate_names_element_id_and_line() {
    let xml = curve().replacen("<x>25.0</x>", "<x>NaN</x>", 1);
    let (e, msg) = fail(&xml);
    let line = line_of(&xml, "<x>NaN</x>");
    assert!(
        matches!(&e, Error::NonFinite { line: l, element, id: Some(20), field, .. }
            if *l == line && element == "staticObstacle" && field == "x"),
        "{msg}"
    );
    assert!(
        msg.starts_with(&format!("bad.xml:{line}: staticObstacle 20:")),
        "{msg}"
    );
    // infinity too, in a lanelet bound
    let xml = curve().replacen("<y>1.75</y>", "<y>inf</y>", 1);
    let (e, msg) = fail(&xml);
    assert!(matches!(e, Error::NonFinite { id: Some(1), .. }), "{msg}");
}

#[test]
fn obstacle_with_unknown_shape() {
    let xml = curve().replacen(
        "<circle><radius>0.5</radius></circle>",
        "<ellipse><a>0.5</a><b>0.3</b></ellipse>",
        1,
    );
    let (e, msg) = fail(&xml);
    let line = line_of(&xml, "<ellipse>");
    assert!(
        matches!(&e, Error::UnknownShape { line: l, id: Some(20), shape, .. } if *l == line && shape == "ellipse"),
        "{msg}"
    );
    // and one with no shape at all
    let xml = curve().replacen("<circle><radius>0.5</radius></circle>", "", 1);
    let (e, msg) = fail(&xml);
    assert!(matches!(e, Error::EmptyShape { id: Some(20), .. }), "{msg}");
}

#[test]
fn lanelet_with_one_point() {
    let xml = curve();
    let a = xml.find("<leftBound>").unwrap() + "<leftBound>".len();
    let first_end = xml[a..].find("</point>").unwrap() + a + "</point>".len();
    let b = xml[a..].find("<lineMarking>").unwrap() + a;
    let cut = format!("{}{}", &xml[..first_end], &xml[b..]);
    let (e, msg) = fail(&cut);
    assert!(
        matches!(&e, Error::TooFewPoints { id: Some(1), count: 1, min: 2, bound, line, .. }
            if bound == "leftBound" && *line == line_of(&cut, "<leftBound>")),
        "{msg}"
    );
    assert!(
        msg.ends_with("lanelet 1: <leftBound> has 1 point(s), need at least 2"),
        "{msg}"
    );
}

#[test]
fn trajectory_times_must_increase() {
    let xml = curve().replacen(
        "<time><exact>2</exact></time>",
        "<time><exact>1</exact></time>",
        1,
    );
    let (e, msg) = fail(&xml);
    assert!(
        matches!(e, Error::TimeNotIncreasing { id: Some(21), .. }),
        "{msg}"
    );
}

#[test]
fn unknown_goal_lanelet() {
    let xml = curve().replacen("<lanelet ref=\"2\"/>", "<lanelet ref=\"77\"/>", 1);
    let (e, msg) = fail(&xml);
    assert!(
        matches!(&e, Error::UnknownReference { reference: 77, element, .. } if element == "goalState"),
        "{msg}"
    );
}

#[test]
fn unknown_elements_are_refused_not_dropped() {
    let xml = curve().replacen(
        "<laneletType>urban</laneletType>",
        "<speedBump>3</speedBump>",
        1,
    );
    let (e, msg) = fail(&xml);
    assert!(
        matches!(&e, Error::UnknownElement { child, id: Some(1), .. } if child == "speedBump"),
        "{msg}"
    );
    let xml = curve().replacen("<location>", "<occupancySet/><location>", 1);
    let (e, msg) = fail(&xml);
    assert!(matches!(e, Error::UnknownElement { .. }), "{msg}");
}

#[test]
fn other_structural_errors() {
    let (e, msg) = fail(&curve().replacen("<lanelet id=\"2\">", "<lanelet id=\"1\">", 1));
    assert!(matches!(e, Error::DuplicateId { id: 1, .. }), "{msg}");
    let (e, msg) = fail(&curve().replacen("<radius>0.5</radius>", "<radius>-0.5</radius>", 1));
    assert!(matches!(e, Error::InvalidValue { .. }), "{msg}");
    let (e, msg) = fail(&curve().replacen("<x>25.0</x>", "<x>2,5</x>", 1));
    assert!(matches!(e, Error::InvalidNumber { .. }), "{msg}");
    let (e, msg) = fail(&curve().replacen(
        "commonRoadVersion=\"2020a\"",
        "commonRoadVersion=\"2031z\"",
        1,
    ));
    assert!(matches!(e, Error::UnsupportedVersion { .. }), "{msg}");
    let (e, msg) = fail(&curve().replacen(
        "<trafficSignRef ref=\"10\"/>",
        "<trafficSignRef ref=\"11\"/>",
        1,
    ));
    assert!(
        matches!(e, Error::UnknownReference { reference: 11, .. }),
        "{msg}"
    );
    let (e, msg) = fail("<?xml version=\"1.0\"?><osm/>");
    assert!(matches!(e, Error::NotCommonRoad { .. }), "{msg}");
}

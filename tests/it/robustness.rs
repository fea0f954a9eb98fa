//! The planner under bad and awkward states (issue 7): never a non-finite
//! number in a trajectory (both methods); an emergency stop within the
//! device's brake and jerk limits when nothing is feasible; off-path states
//! planned or refused with a clear error; NaN and ±∞ refused at the API
//! boundary naming the field.

use amble::path::{CartesianState, ReferencePath};
use amble::world::{Corridor, Motion, Obstacle, ObstacleKind, Pose, Shape, SurfaceProfile, World};
use amble::{Method, PlanError, PlanStatus, Planner, PlanningState};
use amble_tests::fuzz_targets::{check_plan, small_config};
use proptest::prelude::*;

const METHODS: [Method; 2] = [Method::Baseline, Method::Proposed];

fn planner(method: Method) -> Planner {
    Planner::new(small_config(method), amble::device::bundled_walker()).expect("planner builds")
}

/// A 2.2 m walkway along `points`, with `obstacles`.
fn walkway(points: &[[f64; 2]], obstacles: Vec<Obstacle>) -> World {
    World {
        name: "robustness".into(),
        reference: ReferencePath::from_polyline(points).expect("path"),
        corridor: Corridor::constant(-1.1, 1.1).expect("corridor"),
        obstacles,
        surface: SurfaceProfile::default(),
        speed_limit: None,
        dt: 0.1,
    }
}

fn straight(obstacles: Vec<Obstacle>) -> World {
    walkway(&[[0.0, 0.0], [40.0, 0.0]], obstacles)
}

/// A 0.2 m thick wall across the corridor, its near face at `x`.
fn wall(x: f64) -> Obstacle {
    Obstacle {
        id: 1,
        kind: ObstacleKind::Static,
        label: "wall".into(),
        shapes: vec![Shape::Rectangle {
            length: 0.2,
            width: 4.0,
            center: [0.0, 0.0],
            orientation: 0.0,
        }],
        motion: Motion::Static(Pose {
            x: x + 0.1,
            y: 0.0,
            theta: 0.0,
        }),
    }
}

fn state(x: f64, y: f64, theta: f64, v: f64, a: f64) -> PlanningState {
    PlanningState {
        t: 0.0,
        cartesian: CartesianState {
            x,
            y,
            theta,
            kappa: 0.0,
            v,
            a,
        },
        frenet: None,
        desired_speed: 1.0,
        stop_at: None,
        goal: None,
    }
}

/// Plans, checks [`check_plan`] on success, and returns the status (or the
/// error's message).
fn plan_checked(
    planner: &mut Planner,
    s: &PlanningState,
    world: &World,
) -> Result<PlanStatus, String> {
    match planner.plan(s, world, None) {
        Ok(plan) => {
            check_plan(planner, s, &plan);
            Ok(plan.status)
        }
        Err(e @ PlanError::NonFiniteState { .. }) => panic!("finite state refused: {e}"),
        Err(e) => Err(e.to_string()),
    }
}

/// Sets one field of a state.
type Edit = fn(&mut PlanningState, f64);

#[test]
fn every_non_finite_state_field_is_refused_naming_it() {
    let world = straight(Vec::new());
    for method in METHODS {
        let mut planner = planner(method);
        let good = state(5.0, 0.0, 0.0, 0.8, 0.0);
        let exact = planner
            .initial_point(&good.cartesian, 0.0, &world)
            .expect("on the path");
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut cases: Vec<(&str, PlanningState)> = Vec::new();
            let edits: [(&str, Edit); 16] = [
                ("t", |s, v| s.t = v),
                ("x", |s, v| s.cartesian.x = v),
                ("y", |s, v| s.cartesian.y = v),
                ("theta", |s, v| s.cartesian.theta = v),
                ("kappa", |s, v| s.cartesian.kappa = v),
                ("v", |s, v| s.cartesian.v = v),
                ("a", |s, v| s.cartesian.a = v),
                ("desired_speed", |s, v| s.desired_speed = v),
                ("s", |s, v| s.frenet.as_mut().expect("frenet").s = v),
                ("s_d", |s, v| s.frenet.as_mut().expect("frenet").s_d = v),
                ("s_dd", |s, v| s.frenet.as_mut().expect("frenet").s_dd = v),
                ("d", |s, v| s.frenet.as_mut().expect("frenet").d = v),
                ("d_d", |s, v| s.frenet.as_mut().expect("frenet").d_d = v),
                ("d_dd", |s, v| s.frenet.as_mut().expect("frenet").d_dd = v),
                ("d_p", |s, v| s.frenet.as_mut().expect("frenet").d_p = v),
                ("d_pp", |s, v| s.frenet.as_mut().expect("frenet").d_pp = v),
            ];
            for (field, edit) in edits {
                let mut s = PlanningState {
                    frenet: Some(exact),
                    ..good
                };
                edit(&mut s, bad);
                cases.push((field, s));
            }
            for (field, s) in cases {
                match planner.plan(&s, &world, None) {
                    Err(e @ PlanError::NonFiniteState { field: f, value }) => {
                        assert_eq!(f, field, "{method:?}");
                        assert!(value.is_nan() == bad.is_nan(), "{method:?} {field}");
                        assert!(e.to_string().contains(&format!("`{field}`")), "{e}");
                    }
                    other => panic!("{method:?}: `{field}` = {bad}: {other:?}"),
                }
            }
            // and the planner is unharmed
            let plan = planner.plan(&good, &world, None).expect("plans");
            assert_eq!(plan.status, PlanStatus::Ok, "{method:?}");
        }
    }
}

/// Where a wall goes so that every candidate collides from the first
/// sample (inside the safety margin in front of the footprint).
fn wall_ahead(planner: &Planner, x: f64) -> World {
    let front = planner
        .device()
        .footprint
        .iter()
        .map(|p| p[0])
        .fold(f64::NEG_INFINITY, f64::max);
    straight(vec![wall(x + front + 0.1)])
}

#[test]
fn no_feasible_candidate_gives_an_emergency_stop_within_brake_and_jerk_limits() {
    for method in METHODS {
        let mut planner = planner(method);
        let limits = planner.device().limits;
        let brake = limits.brake_limit();
        let jerk = limits.j_long_max.expect("the walker has a jerk limit");
        let world = wall_ahead(&planner, 5.0);
        for v0 in [0.0, 0.05, 0.2, 0.275, 0.5, 0.8, 1.0, 1.3, 1.4] {
            for a0 in [-0.4, 0.0, 0.4] {
                let s = state(5.0, 0.0, 0.0, v0, a0);
                let plan = planner.plan(&s, &world, None).expect("plans");
                assert_eq!(plan.status, PlanStatus::Emergency, "{method:?} v0 {v0}");
                assert_eq!(plan.feasible, 0);
                check_plan(&planner, &s, &plan);
                for p in &plan.trajectory {
                    assert!(
                        p.s_dd >= -brake - 1e-9,
                        "{method:?} v0 {v0} a0 {a0}: deceleration {} beyond {brake}",
                        -p.s_dd
                    );
                    assert!(
                        p.s_ddd.abs() <= jerk + 1e-9,
                        "{method:?} v0 {v0} a0 {a0}: jerk {} beyond {jerk}",
                        p.s_ddd
                    );
                    assert!(p.s_d >= -1e-9, "{method:?} v0 {v0} a0 {a0}: reverses");
                }
            }
        }
    }
}

#[test]
fn off_path_states_plan_or_are_refused_clearly() {
    let bent = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]];
    for method in METHODS {
        let mut planner = planner(method);
        for world in [straight(Vec::new()), walkway(&bent, Vec::new())] {
            for s in [
                state(5.0, 20.0, 0.0, 0.8, 0.0),  // far left of the corridor
                state(5.0, -20.0, 0.0, 0.8, 0.0), // far right
                state(5.0, 0.0, std::f64::consts::PI, 0.8, 0.0), // heading reversed
                state(5.0, 0.0, std::f64::consts::FRAC_PI_2, 0.8, 0.0), // across
                state(-10.0, 0.0, 0.0, 0.8, 0.0), // before the start
                state(60.0, 0.0, 0.0, 0.8, 0.0),  // past the end
                state(5.0, 1e6, 0.0, 0.8, 0.0),   // a km away
                state(9e6, -9e6, 3.0, 1.4, 0.5),  // 9000 km away
            ] {
                match plan_checked(&mut planner, &s, &world) {
                    Ok(_) => {}
                    Err(msg) => assert!(msg.contains("off the reference path"), "{msg}"),
                }
            }
        }
    }
}

#[test]
fn a_reversed_heading_is_refused_with_its_own_error() {
    let world = straight(Vec::new());
    for method in METHODS {
        let mut planner = planner(method);
        for (theta, v) in [(std::f64::consts::PI, 0.8), (-2.0, 0.0), (1.6, 0.5)] {
            match planner.plan(&state(5.0, 0.0, theta, v, 0.0), &world, None) {
                Err(PlanError::HeadingReversed { s, delta_deg }) => {
                    assert!((s - 5.0).abs() < 1e-6, "{method:?}: s = {s}");
                    approx::assert_abs_diff_eq!(delta_deg, theta.to_degrees(), epsilon = 1e-6);
                }
                other => panic!("{method:?} theta {theta}: {other:?}"),
            }
        }
        // 80° off still plans
        let s = state(5.0, 0.0, 80f64.to_radians(), 0.5, 0.0);
        plan_checked(&mut planner, &s, &world).expect("80° off plans");
    }
}

#[test]
fn absurd_finite_values_are_refused_naming_the_field() {
    // regression (fuzz target `planner`): v = 8.9e281 m/s left the emergency
    // stop unable to build a polynomial, and the plan had no trajectory
    let world = straight(Vec::new());
    for method in METHODS {
        let mut planner = planner(method);
        let good = state(5.0, 0.0, 0.0, 0.8, 0.0);
        for (field, s) in [
            ("v", state(5.0, 0.0, 0.0, 8.9e281, 0.0)),
            ("x", state(1e300, 0.0, 0.0, 0.8, 0.0)),
            ("a", state(5.0, 0.0, 0.0, 0.8, -1e5)),
            ("t", PlanningState { t: 8.3e165, ..good }),
        ] {
            match planner.plan(&s, &world, None) {
                Err(PlanError::StateOutOfRange { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{method:?} {field}: {other:?}"),
            }
        }
        let exact = planner
            .initial_point(&good.cartesian, 0.0, &world)
            .expect("on path");
        let s = PlanningState {
            frenet: Some(amble::TrajectoryPoint { d_p: 1e7, ..exact }),
            ..good
        };
        let err = planner
            .plan(&s, &world, None)
            .expect_err("d_p out of range");
        assert!(err.to_string().contains("`d_p`"), "{err}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn any_finite_state_gives_a_finite_plan_or_a_clear_refusal(
        baseline in any::<bool>(),
        bent in any::<bool>(),
        x in -20.0f64..60.0,
        y in -30.0f64..30.0,
        theta in -7.0f64..7.0,
        kappa in -3.0f64..3.0,
        v in -2.0f64..3.0,
        a in -3.0f64..3.0,
        desired in -1.0f64..3.0,
        wall_at in proptest::option::of(0.0f64..30.0),
    ) {
        let method = if baseline { Method::Baseline } else { Method::Proposed };
        let mut planner = planner(method);
        let obstacles = wall_at.map(wall).into_iter().collect();
        let world = if bent {
            walkway(&[[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]], obstacles)
        } else {
            straight(obstacles)
        };
        let mut s = state(x, y, theta, v, a);
        s.cartesian.kappa = kappa;
        s.desired_speed = desired;
        if let Err(msg) = plan_checked(&mut planner, &s, &world) {
            prop_assert!(msg.contains("off the reference path"), "{}", msg);
        }
    }
}

//! Footprint collision with every obstacle shape, static and dynamic, the
//! corridor, the safety margin, and the clearance metric.

use amble_feasibility::{FeasibilityConfig, Reason, ReasonSet, clearance};
use amble_world::{Motion, Obstacle, ObstacleKind, Pose, Shape, TimedPose};
use approx::assert_relative_eq;

use crate::common::{HALF_L, HALF_W, circle, device, fixed, reasons, run, straight, world};

const COLLISION: ReasonSet = ReasonSet::only(Reason::Collision);

fn rectangle(length: f64, width: f64, orientation: f64) -> Shape {
    Shape::Rectangle {
        length,
        width,
        center: [0.0, 0.0],
        orientation,
    }
}

/// An L-shaped (non-convex) polygon: 2 × 2 with the upper-right quarter cut.
fn l_shape() -> Shape {
    Shape::Polygon {
        points: vec![
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ],
    }
}

/// A pedestrian moving along straight segments between timed positions.
fn walker(samples: &[(f64, f64, f64)]) -> Obstacle {
    Obstacle {
        id: 7,
        kind: ObstacleKind::Pedestrian,
        label: "pedestrian".into(),
        shapes: vec![circle(0.3)],
        motion: Motion::Trajectory(
            samples
                .iter()
                .map(|&(t, x, y)| TimedPose {
                    t,
                    pose: Pose { x, y, theta: 0.0 },
                    v: 0.0,
                })
                .collect(),
        ),
    }
}

#[test]
fn every_static_shape_on_the_path_collides() {
    let b = straight(1.0, 0.0);
    for shape in [circle(0.3), rectangle(0.4, 1.0, 0.7), l_shape()] {
        let w = world(vec![fixed(shape.clone(), 2.0, -0.5)]);
        assert_eq!(reasons(&b, &w), COLLISION, "{shape:?}");
        // the same shape well to the side is clear
        let w = world(vec![fixed(shape.clone(), 2.0, 2.2)]);
        assert!(reasons(&b, &w).is_empty(), "{shape:?}");
    }
}

#[test]
fn the_notch_of_a_non_convex_polygon_is_free() {
    // L at (10, -1.5): solid [10, 12] × [-1.5, -0.5] and [10, 11] × [-1.5, 0.5].
    // The device at y = 1.2 beside the notch (x ∈ [11, 12], y > -0.5) passes
    // a convex hull would have blocked it.
    let mut b = straight(0.0, 0.0);
    for k in 0..b.samples {
        b.x[k] = 11.6;
        b.y[k] = 0.2;
        b.s[k] = 11.6;
        b.d[k] = 0.2;
    }
    let w = world(vec![fixed(l_shape(), 10.0, -1.5)]);
    assert!(reasons(&b, &w).is_empty());
    for k in 0..b.samples {
        b.x[k] = 10.8;
        b.s[k] = 10.8;
    }
    assert_eq!(reasons(&b, &w), COLLISION);
}

#[test]
fn a_rotated_obstacle_pose_is_applied() {
    // a 3 m × 0.2 m bar at (2, 1.5): lengthwise along x it misses the path,
    // rotated by 90° it crosses it
    let b = straight(1.0, 0.0);
    let mut bar = fixed(rectangle(3.0, 0.2, 0.0), 2.0, 1.5);
    assert!(reasons(&b, &world(vec![bar.clone()])).is_empty());
    bar.motion = Motion::Static(Pose {
        x: 2.0,
        y: 1.5,
        theta: std::f64::consts::FRAC_PI_2,
    });
    assert_eq!(reasons(&b, &world(vec![bar])), COLLISION);
}

#[test]
fn dynamic_obstacles_are_taken_at_the_samples_time() {
    let b = straight(1.0, 0.0); // at x = 2 at t0 + 2 s
    let t0 = 10.0;
    // there at t0 (2 m ahead, clear of the device), then leaves sideways
    let leaves = walker(&[(t0, 2.0, 0.0), (t0 + 1.0, 2.0, 5.0), (t0 + 3.0, 2.0, 5.0)]);
    assert!(run(FeasibilityConfig::default(), &b, &world(vec![leaves]), t0).is_feasible(0));
    // there at t0 and gone (its trajectory ends) before the device arrives
    let vanishes = walker(&[(t0, 2.0, 0.0), (t0 + 0.5, 2.0, 0.0)]);
    assert!(run(FeasibilityConfig::default(), &b, &world(vec![vanishes]), t0).is_feasible(0));
    // far away at t0, on the path when the device gets there
    let arrives = walker(&[(t0, 2.0, 5.0), (t0 + 2.0, 2.0, 0.0), (t0 + 3.0, 2.0, 0.0)]);
    let report = run(
        FeasibilityConfig::default(),
        &b,
        &world(vec![arrives.clone()]),
        t0,
    );
    assert_eq!(report.per_candidate[0], COLLISION);
    // the same obstacle seen from t0 = 0 is not there yet: no collision
    assert!(run(FeasibilityConfig::default(), &b, &world(vec![arrives]), 0.0).is_feasible(0));
}

#[test]
fn sub_steps_catch_a_crossing_between_grid_points() {
    // a fast small box crossing the path at x = 0.75, present only for
    // t ∈ [0.74, 0.76] s: between the grid points 0.7 and 0.8, but at the
    // 2-sub-step instant 0.75 s, when the device (1 m/s) is at x = 0.75
    let bar = Obstacle {
        id: 3,
        kind: ObstacleKind::Dynamic,
        label: "cyclist".into(),
        shapes: vec![rectangle(0.2, 0.2, 0.0)],
        motion: Motion::Trajectory(vec![
            TimedPose {
                t: 0.74,
                pose: Pose {
                    x: 0.75,
                    y: -10.0,
                    theta: 0.0,
                },
                v: 0.0,
            },
            TimedPose {
                t: 0.76,
                pose: Pose {
                    x: 0.75,
                    y: 10.0,
                    theta: 0.0,
                },
                v: 0.0,
            },
        ]),
    };
    let b = straight(1.0, 0.0);
    let w = world(vec![bar]);
    let one = FeasibilityConfig {
        collision_substeps: 1,
        ..FeasibilityConfig::default()
    };
    assert!(run(one, &b, &w, 0.0).is_feasible(0));
    assert_eq!(
        run(FeasibilityConfig::default(), &b, &w, 0.0).per_candidate[0],
        COLLISION
    );
}

#[test]
fn leaving_the_corridor_is_a_collision() {
    // corridor ±3, margin 0.2, half width 0.25: |d| ≤ 2.55 is inside
    assert!(reasons(&straight(1.0, 2.5), &world(vec![])).is_empty());
    assert!(reasons(&straight(1.0, -2.5), &world(vec![])).is_empty());
    assert_eq!(reasons(&straight(1.0, 2.6), &world(vec![])), COLLISION);
    assert_eq!(reasons(&straight(1.0, -2.6), &world(vec![])), COLLISION);
    // heading 90° off the path: the half length (0.3) is now lateral
    let mut b = straight(0.0, 2.52);
    b.theta.fill(std::f64::consts::FRAC_PI_2);
    // the corridor check reads the heading relative to the path
    b.heading_offset.fill(std::f64::consts::FRAC_PI_2);
    assert_eq!(reasons(&b, &world(vec![])), COLLISION);
}

#[test]
fn the_safety_margin_is_respected() {
    let margin = 0.2;
    let config = FeasibilityConfig {
        safety_margin: margin,
        ..FeasibilityConfig::default()
    };
    // a circle beside the path: gap to the footprint's side = y − 0.5 − HALF_W
    for (gap, collides) in [(0.5 * margin, true), (2.0 * margin, false)] {
        let w = world(vec![fixed(circle(0.5), 1.5, HALF_W + 0.5 + gap)]);
        let report = run(config, &straight(1.0, 0.0), &w, 0.0);
        assert_eq!(!report.is_feasible(0), collides, "gap {gap}");
        // with no margin neither collides
        let bare = FeasibilityConfig {
            safety_margin: 0.0,
            ..config
        };
        assert!(run(bare, &straight(1.0, 0.0), &w, 0.0).is_feasible(0));
    }
    // the same with a box ahead of a standing device
    for (gap, collides) in [(0.5 * margin, true), (2.0 * margin, false)] {
        let w = world(vec![fixed(
            rectangle(1.0, 1.0, 0.0),
            HALF_L + 0.5 + gap,
            0.0,
        )]);
        let report = run(config, &straight(0.0, 0.0), &w, 0.0);
        assert_eq!(!report.is_feasible(0), collides, "gap {gap}");
    }
}

#[test]
fn clearance_is_the_exact_distance() {
    let fp = device().footprint;
    let at = |x: f64, y: f64, theta: f64| Pose { x, y, theta };
    // circle of radius 0.5 at (5, 2), device at (5, 0): 2 − 0.5 − HALF_W
    let w = world(vec![fixed(circle(0.5), 5.0, 2.0)]);
    assert_relative_eq!(
        clearance(&w, &fp, at(5.0, 0.0, 0.0), 0.0),
        2.0 - 0.5 - HALF_W,
        epsilon = 1e-9
    );
    // diagonal: from the corner (5.3, 0.25) to the centre, minus the radius
    let w = world(vec![fixed(circle(0.5), 7.0, 2.0)]);
    let expect = (7.0 - 5.0 - HALF_L).hypot(2.0 - HALF_W) - 0.5;
    assert_relative_eq!(
        clearance(&w, &fp, at(5.0, 0.0, 0.0), 0.0),
        expect,
        epsilon = 1e-9
    );
    // unit box at (10, 0), device at (8, 0): 10 − 0.5 − (8 + HALF_L)
    let w = world(vec![fixed(rectangle(1.0, 1.0, 0.0), 10.0, 0.0)]);
    assert_relative_eq!(
        clearance(&w, &fp, at(8.0, 0.0, 0.0), 0.0),
        10.0 - 0.5 - 8.0 - HALF_L,
        epsilon = 1e-9
    );
    // turned 90°, the device's half width faces the box
    assert_relative_eq!(
        clearance(&w, &fp, at(8.0, 0.0, std::f64::consts::FRAC_PI_2), 0.0),
        10.0 - 0.5 - 8.0 - HALF_W,
        epsilon = 1e-9
    );
    // overlapping: 0; nothing there: infinity; a moving obstacle at time t
    assert_relative_eq!(clearance(&w, &fp, at(9.8, 0.0, 0.0), 0.0), 0.0);
    assert!(clearance(&world(vec![]), &fp, at(0.0, 0.0, 0.0), 0.0).is_infinite());
    let ped = walker(&[(0.0, 0.0, 5.0), (1.0, 0.0, 3.0)]);
    let w = world(vec![ped]);
    assert_relative_eq!(
        clearance(&w, &fp, at(0.0, 0.0, 0.0), 0.5),
        4.0 - 0.3 - HALF_W,
        epsilon = 1e-9
    );
    assert!(clearance(&w, &fp, at(0.0, 0.0, 0.0), 2.0).is_infinite());
}

/// A pedestrian walking from `(x, y)` at `(vx, vy)` for 20 s.
fn walking(id: i64, x: f64, y: f64, vx: f64, vy: f64) -> Obstacle {
    Obstacle {
        id,
        kind: ObstacleKind::Pedestrian,
        label: "pedestrian".into(),
        shapes: vec![circle(0.3)],
        motion: Motion::Trajectory(
            (0..=200)
                .map(|k| {
                    let t = 0.1 * f64::from(k);
                    TimedPose {
                        t,
                        pose: Pose {
                            x: x + vx * t,
                            y: y + vy * t,
                            theta: vy.atan2(vx),
                        },
                        v: vx.hypot(vy),
                    }
                })
                .collect(),
        ),
    }
}

/// The agents' broad phase: 40 pedestrians that never come near the
/// candidates over the horizon (far ahead, walking away; beside the
/// corridor; crossing only after the horizon) are never placed, and the
/// report is the same as without them, candidate by candidate.
#[test]
fn far_agents_are_culled_and_change_no_result() {
    let mut batch = amble_sampling::CandidateBatch::default();
    let lanes = [-1.0, -0.5, 0.0, 0.5, 1.0];
    let one = straight(1.0, 0.0);
    batch.dt = one.dt;
    batch.resize(lanes.len(), one.samples);
    for (c, &d) in lanes.iter().enumerate() {
        let row = straight(1.0, d);
        let (r, k) = (batch.row(c), one.samples);
        batch.meta.push(row.meta[0]);
        batch.converted[c] = true;
        batch.s[r.clone()].copy_from_slice(&row.s[..k]);
        batch.s_d[r.clone()].copy_from_slice(&row.s_d[..k]);
        batch.d[r.clone()].copy_from_slice(&row.d[..k]);
        batch.x[r.clone()].copy_from_slice(&row.x[..k]);
        batch.y[r.clone()].copy_from_slice(&row.y[..k]);
        batch.v[r].copy_from_slice(&row.v[..k]);
    }
    // near: one crossing the lanes at x = 2 (hits some candidates), one
    // walking towards them on d = 1
    let near = vec![
        walking(1, 2.0, -2.5, 0.0, 0.5),
        walking(2, 6.0, 1.0, -1.0, 0.0),
    ];
    let mut crowd = near.clone();
    for i in 0..40 {
        let f = f64::from(i);
        crowd.push(match i % 3 {
            0 => walking(10 + i64::from(i), 30.0 + f, 0.5, 1.0, 0.1),
            1 => walking(10 + i64::from(i), f, 20.0 + f, 0.2, 0.5),
            // reaches the lanes at t = 12 s, after the 3 s horizon
            _ => walking(10 + i64::from(i), 3.0, -12.0 - f, 0.0, 0.8),
        });
    }
    let config = FeasibilityConfig::default();
    let mut checker = amble_feasibility::Checker::new(config, &device()).unwrap();
    let mut with_crowd = amble_feasibility::FeasibilityReport::default();
    checker.check(&batch, &world(crowd), 0.0, &mut with_crowd);
    assert_eq!(
        checker.near_agents(),
        &[0, 1],
        "only the near agents are placed"
    );
    let alone = run(config, &batch, &world(near), 0.0);
    assert_eq!(with_crowd, alone);
    // the near agents matter: some lanes collide, some do not
    let hits = alone
        .per_candidate
        .iter()
        .filter(|r| r.contains(Reason::Collision))
        .count();
    assert!(hits > 0 && hits < lanes.len(), "{alone:?}");
}

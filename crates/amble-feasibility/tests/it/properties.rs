//! Property test: the broad phase never changes a verdict. On random scenes
//! (every shape kind, static and moving), the checker's collision verdict
//! equals brute force: every obstacle part through the exact test, with no
//! grid and no region.

use amble_feasibility::{
    Checker, CollisionWorld, FeasibilityConfig, FeasibilityReport, Reason, ReasonSet,
};
use amble_sampling::{CandidateBatch, CandidateMeta, Grid};
use amble_world::{Motion, Obstacle, ObstacleKind, Pose, Shape, TimedPose};
use proptest::prelude::*;

use crate::common::{DT, SAMPLES, device, world};

fn shape() -> impl Strategy<Value = Shape> {
    prop_oneof![
        (
            0.05..1.5f64,
            0.05..1.5f64,
            -0.5..0.5f64,
            -0.5..0.5f64,
            -3.0..3.0f64
        )
            .prop_map(|(length, width, cx, cy, orientation)| Shape::Rectangle {
                length,
                width,
                center: [cx, cy],
                orientation,
            }),
        (0.05..1.0f64, -0.5..0.5f64, -0.5..0.5f64).prop_map(|(radius, cx, cy)| Shape::Circle {
            radius,
            center: [cx, cy],
        }),
        // star-shaped polygons (often non-convex): radii at increasing angles
        prop::collection::vec(0.2..1.5f64, 3..9).prop_map(|radii| {
            let n = radii.len();
            Shape::Polygon {
                points: radii
                    .iter()
                    .enumerate()
                    .map(|(i, r)| {
                        let a = std::f64::consts::TAU * i as f64 / n as f64;
                        [r * a.cos(), r * a.sin()]
                    })
                    .collect(),
            }
        }),
    ]
}

fn obstacle() -> impl Strategy<Value = Obstacle> {
    (
        prop::collection::vec(shape(), 1..3),
        (-2.0..14.0f64, -5.0..5.0f64, -3.0..3.0f64),
        prop::option::of((-3.0..3.0f64, -3.0..3.0f64, 0.0..2.0f64)),
    )
        .prop_map(|(shapes, (x, y, theta), motion)| {
            let start = Pose { x, y, theta };
            let motion = match motion {
                None => Motion::Static(start),
                // a straight run from t0 + t_on with velocity (vx, vy) for 2 s
                Some((vx, vy, t_on)) => Motion::Trajectory(
                    (0..=4)
                        .map(|i| {
                            let t = t_on + 0.5 * i as f64;
                            TimedPose {
                                t: 100.0 + t,
                                pose: Pose {
                                    x: x + vx * 0.5 * i as f64,
                                    y: y + vy * 0.5 * i as f64,
                                    theta,
                                },
                                v: vx.hypot(vy),
                            }
                        })
                        .collect(),
                ),
            };
            Obstacle {
                id: 0,
                kind: if matches!(motion, Motion::Static(_)) {
                    ObstacleKind::Static
                } else {
                    ObstacleKind::Dynamic
                },
                label: "random".into(),
                shapes,
                motion,
            }
        })
}

/// A candidate: a constant-curvature arc from a random start.
fn candidate() -> impl Strategy<Value = (f64, f64, f64, f64, f64)> {
    (
        -1.0..4.0f64,
        -3.0..3.0f64,
        -1.0..1.0f64,
        0.0..4.0f64,
        -0.5..0.5f64,
    )
}

fn batch(cands: &[(f64, f64, f64, f64, f64)]) -> CandidateBatch {
    let mut b = CandidateBatch {
        dt: DT,
        ..CandidateBatch::default()
    };
    b.resize(cands.len(), SAMPLES);
    for (c, &(x0, y0, th0, v, kappa)) in cands.iter().enumerate() {
        b.meta.push(CandidateMeta {
            t_end: 3.0,
            s_end: 0.0,
            s_d_end: v,
            s_dd_end: 0.0,
            d_end: 0.0,
            valid_samples: SAMPLES,
            index: [0; 3],
        });
        b.converted[c] = true;
        for (k, i) in b.row(c).enumerate() {
            let t = k as f64 * DT;
            let th = th0 + kappa * v * t;
            let (x, y) = if kappa.abs() < 1e-9 {
                (x0 + v * t * th0.cos(), y0 + v * t * th0.sin())
            } else {
                (
                    x0 + (th.sin() - th0.sin()) / kappa,
                    y0 - (th.cos() - th0.cos()) / kappa,
                )
            };
            b.x[i] = x;
            b.y[i] = y;
            b.theta[i] = th;
        }
    }
    b
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn broad_phase_matches_brute_force(
        obstacles in prop::collection::vec(obstacle(), 0..12),
        cands in prop::collection::vec(candidate(), 1..12),
        substeps in 1usize..4,
    ) {
        let mut w = world(obstacles);
        // a corridor too wide to matter: only obstacles decide
        w.corridor = amble_world::Corridor::constant(-1e6, 1e6).unwrap();
        let b = batch(&cands);
        let mut config = FeasibilityConfig {
            collision_substeps: substeps,
            ..FeasibilityConfig::default()
        };
        config.checks = amble_feasibility::Checks::from_set(ReasonSet::only(Reason::Collision));
        let t0 = 100.5;
        let mut checker = Checker::new(config, &device()).unwrap();
        let mut report = FeasibilityReport::default();
        checker.check(&b, &w, t0, &mut report);

        // every check, on rows moving backwards along the path (which the
        // collision check does not read): the velocity check fails first,
        // so the collision check looks only for the verdict (the
        // bit-reversed scan), which must be the forward scan's
        let mut backwards = b.clone();
        backwards.s_d.fill(-1.0);
        let all = FeasibilityConfig {
            collision_substeps: substeps,
            ..FeasibilityConfig::default()
        };
        let mut all_checker = Checker::new(all, &device()).unwrap();
        let mut all_report = FeasibilityReport::default();
        all_checker.check(&backwards, &w, t0, &mut all_report);

        let fp = checker.footprint().clone();
        let mut brute = CollisionWorld::new(fp.query_radius(), substeps);
        brute.build(&w, t0, Grid { dt: DT, steps: SAMPLES - 1 }, None);
        for c in 0..b.len() {
            let row = b.row(c);
            let mut hit = false;
            for j in 0..brute.instants() {
                let (k, f) = (j / substeps, (j % substeps) as f64 / substeps as f64);
                let i = row.start + k;
                let pose = if j % substeps == 0 {
                    Pose { x: b.x[i], y: b.y[i], theta: b.theta[i] }
                } else {
                    Pose {
                        x: b.x[i] + f * (b.x[i + 1] - b.x[i]),
                        y: b.y[i] + f * (b.y[i + 1] - b.y[i]),
                        theta: b.theta[i] + f * amble_path::wrap_angle(b.theta[i + 1] - b.theta[i]),
                    }
                };
                let exhaustive = brute.collides_exhaustive(&fp, pose, j);
                // the grid of the region-free world agrees too
                prop_assert_eq!(exhaustive, brute.collides(&fp, pose, j));
                if exhaustive {
                    hit = true;
                    break;
                }
            }
            prop_assert_eq!(report.per_candidate[c].contains(Reason::Collision), hit, "candidate {}", c);
            prop_assert!(all_report.per_candidate[c].contains(Reason::Velocity));
            prop_assert_eq!(all_report.per_candidate[c].contains(Reason::Collision), hit, "candidate {} (verdict only)", c);
            prop_assert_eq!(all_report.first_contact[c], None);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The corridor check against its exact answer for a box footprint
    /// driving straight along the reference at a lateral offset: it leaves
    /// the corridor `[−w, w]` iff a side comes within the margin of a
    /// bound. Footprints from a walker's to a car's, corridors narrower and
    /// wider than the footprint's disc (so the disc test is skipped in
    /// some cases and decides in others).
    #[test]
    fn corridor_verdict_is_exact_for_any_footprint_and_width(
        half_l in 0.2f64..2.5,
        half_w in 0.2f64..1.0,
        w in 0.5f64..4.0,
        lateral in -3.0f64..3.0,
    ) {
        let mut dev = device();
        dev.footprint = vec![[-half_l, -half_w], [half_l, -half_w], [half_l, half_w], [-half_l, half_w]];
        dev.length = 2.0 * half_l;
        dev.width = 2.0 * half_w;
        let mut wld = world(Vec::new());
        wld.corridor = amble_world::Corridor::constant(-w, w).unwrap();
        let batch = crate::common::straight(0.5, lateral);
        let config = FeasibilityConfig { count_all_reasons: true, ..FeasibilityConfig::default() };
        let m = config.safety_margin;
        let mut checker = Checker::new(config, &dev).unwrap();
        let mut report = FeasibilityReport::default();
        checker.check(&batch, &wld, 0.0, &mut report);
        let leaves = report.per_candidate[0].contains(Reason::Collision);
        let gap = (w - m - (lateral.abs() + half_w)).abs();
        prop_assume!(gap > 1e-6); // not on the boundary, where rounding decides
        let exact = lateral.abs() + half_w > w - m;
        prop_assert_eq!(leaves, exact, "half {}x{} in ±{} at {}", half_l, half_w, w, lateral);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// The corridor check of a turned footprint against brute force: every
    /// vertex turned by its sample's heading offset (up to ±0.4 rad, past
    /// the checker's small-turn shortcut) and tested against the bounds at
    /// its own `s`, in a corridor whose width changes along the path. The
    /// shortcuts (the disc, the row's tightest bounds, the reach of a small
    /// turn, the turned box) may only skip work, never change the verdict.
    #[test]
    fn turned_corridor_verdict_equals_every_vertex_tested(
        fp in convex_footprint(),
        offsets in prop::collection::vec(-0.4f64..0.4, SAMPLES),
        widths in prop::collection::vec(0.8f64..3.0, 4),
        lateral in -1.5f64..1.5,
    ) {
        let mut dev = device();
        dev.footprint = fp.vertices().to_vec();
        let mut wld = world(Vec::new());
        let s_knots = vec![-5.0, 0.5, 1.0, 20.0];
        let left = widths.clone();
        let right: Vec<f64> = widths.iter().map(|w| -0.8 * w).collect();
        wld.corridor = amble_world::Corridor::new(s_knots, right, left).unwrap();
        let mut batch = crate::common::straight(0.5, lateral);
        batch.heading_offset.copy_from_slice(&offsets);
        let config = FeasibilityConfig { safety_margin: fp.margin(), ..FeasibilityConfig::default() };
        let checker = Checker::new(config, &dev).unwrap();
        let m = checker.footprint().margin();
        let tol = |x: f64, limit: f64| x <= limit + amble_feasibility::TOL * limit.abs().max(1.0);
        let brute = (0..SAMPLES).any(|i| {
            let (sn, cs) = offsets[i].sin_cos();
            checker.footprint().vertices().iter().any(|v| {
                let d_v = batch.d[i] + v[0] * sn + v[1] * cs;
                let s_v = batch.s[i] + v[0] * cs - v[1] * sn;
                let (r, l) = wld.corridor.bounds(s_v);
                !(tol(r + m, d_v) && tol(d_v, l - m))
            })
        });
        prop_assert_eq!(checker.leaves_corridor(&batch, &wld, 0), brute);
    }
}

/// A convex footprint: the hull of 3–8 random points (some with the body
/// origin outside) and a margin in [0, 0.5) m; degenerate hulls, which
/// `Footprint::new` refuses, are rejected cases.
fn convex_footprint() -> impl Strategy<Value = amble_feasibility::Footprint> {
    (
        prop::collection::vec((-1.5f64..2.5, -1.0f64..1.0), 3..9),
        0.0f64..0.5,
    )
        .prop_filter_map("a degenerate hull", |(pts, margin)| {
            let vertices: Vec<[f64; 2]> = pts.iter().map(|&(a, b)| [a, b]).collect();
            amble_feasibility::Footprint::new(&vertices, margin).ok()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// The closed-form disc test of the narrow phase against parry's exact
    /// test of a ball with the rounded footprint: random convex footprints
    /// (hulls of 3–8 points, some with the body origin outside), margins,
    /// discs and poses. Both say "meets" exactly when the disc's centre is
    /// within `ρ + m` of the hull; away from that boundary they agree.
    #[test]
    fn the_disc_test_matches_parry_for_any_convex_footprint(
        fp in convex_footprint(),
        rho in 0.0f64..1.0,
        (x, y, theta) in (-4.0f64..4.0, -4.0f64..4.0, -3.2f64..3.2),
    ) {
        use parry2d_f64::math::{Pose as PPose, Vector};
        use parry2d_f64::query::{distance, intersection_test};
        use parry2d_f64::shape::Ball;
        let margin = fp.margin();
        let at = PPose::new(Vector::new(x, y), theta);
        let ball = Ball::new(rho);
        let origin = PPose::translation(0.0, 0.0);
        // how far the disc is from touching the rounded footprint
        let gap = distance(&origin, fp.polygon(), &at, &ball).unwrap().distance - margin;
        prop_assume!(gap.abs() > 1e-7);
        let parry = intersection_test(&origin, fp.inflated(), &at, &ball)
            .unwrap()
            .intersecting;
        let mine = fp.within([x, y], rho + margin);
        prop_assert_eq!(mine, parry, "gap {}", gap);
        prop_assert_eq!(mine, gap < 0.0, "gap {}", gap);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// The disc test as the collision world runs it, footprint and disc
    /// both posed in the world frame (the footprint's pose inverted onto
    /// the disc's centre, `CollisionWorld`'s narrow phase), with and
    /// without the broad phase, against parry's test of the inflated
    /// footprint at its pose with a ball at the disc's: random convex
    /// footprints, margins, poses and discs, one static disc obstacle
    /// (its shape's centre off the obstacle's origin too).
    #[test]
    fn a_posed_footprint_meets_a_disc_as_parry_says(
        fp in convex_footprint(),
        rho in 0.05f64..1.0,
        (x, y, theta) in (-4.0f64..4.0, -4.0f64..4.0, -3.2f64..3.2),
        (ox, oy, oth, cx, cy) in (-5.0f64..5.0, -5.0f64..5.0, -3.2f64..3.2, -0.5f64..0.5, -0.5f64..0.5),
    ) {
        use parry2d_f64::math::{Pose as PPose, Vector};
        use parry2d_f64::query::{distance, intersection_test};
        use parry2d_f64::shape::Ball;
        let margin = fp.margin();
        let disc = Obstacle {
            id: 1,
            kind: ObstacleKind::Static,
            label: "disc".into(),
            shapes: vec![Shape::Circle { radius: rho, center: [cx, cy] }],
            motion: Motion::Static(Pose { x: ox, y: oy, theta: oth }),
        };
        // the disc's centre in the world frame
        let (c, s) = (oth.cos(), oth.sin());
        let centre = [ox + c * cx - s * cy, oy + s * cx + c * cy];
        let mut w = world(vec![disc]);
        w.corridor = amble_world::Corridor::constant(-1e6, 1e6).unwrap();
        let mut cw = CollisionWorld::new(fp.query_radius(), 1);
        cw.build(&w, 0.0, Grid { dt: DT, steps: 0 }, None);
        let pose = Pose { x, y, theta };
        let at = PPose::new(Vector::new(x, y), theta);
        let ball_at = PPose::translation(centre[0], centre[1]);
        let ball = Ball::new(rho);
        let gap = distance(&at, fp.polygon(), &ball_at, &ball).unwrap().distance - margin;
        prop_assume!(gap.abs() > 1e-7);
        let parry = intersection_test(&at, fp.inflated(), &ball_at, &ball)
            .unwrap()
            .intersecting;
        prop_assert_eq!(parry, gap < 0.0, "gap {}", gap);
        prop_assert_eq!(cw.collides_exhaustive(&fp, pose, 0), parry, "gap {}", gap);
        prop_assert_eq!(cw.collides(&fp, pose, 0), parry, "gap {}", gap);
    }
}

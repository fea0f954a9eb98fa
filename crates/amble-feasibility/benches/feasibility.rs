//! One feasibility check at the default density: 800 candidates × 31
//! samples (T × ṡ1 × d1 = 8 × 10 × 10) for the bundled walker on a straight
//! walkway with 10 obstacles (bollards, benches, a planter, pedestrians).

use amble_feasibility::{Checker, FeasibilityConfig, FeasibilityReport};
use amble_path::ReferencePath;
use amble_sampling::{CandidateBatch, CandidateMeta};
use amble_world::{
    Corridor, Motion, Obstacle, ObstacleKind, Pose, Shape, SurfaceProfile, TimedPose, World,
};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

const SAMPLES: usize = 31;
const DT: f64 = 0.1;

fn obstacle(id: i64, kind: ObstacleKind, shape: Shape, motion: Motion) -> Obstacle {
    Obstacle {
        id,
        kind,
        label: "bench".into(),
        shapes: vec![shape],
        motion,
    }
}

fn at(x: f64, y: f64) -> Motion {
    Motion::Static(Pose { x, y, theta: 0.3 })
}

fn pedestrian(id: i64, x: f64, y: f64, vx: f64, vy: f64) -> Obstacle {
    let motion = Motion::Trajectory(
        (0..=40)
            .map(|i| {
                let t = f64::from(i) * 0.1;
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
    );
    let body = Shape::Circle {
        radius: 0.3,
        center: [0.0, 0.0],
    };
    obstacle(id, ObstacleKind::Pedestrian, body, motion)
}

fn world() -> World {
    let circle = |r: f64| Shape::Circle {
        radius: r,
        center: [0.0, 0.0],
    };
    let rect = |l: f64, w: f64| Shape::Rectangle {
        length: l,
        width: w,
        center: [0.0, 0.0],
        orientation: 0.0,
    };
    let planter = Shape::Polygon {
        points: vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 0.4],
            [0.4, 0.4],
            [0.4, 1.0],
            [0.0, 1.0],
        ],
    };
    let obstacles = vec![
        obstacle(1, ObstacleKind::Static, circle(0.1), at(2.5, 1.3)),
        obstacle(2, ObstacleKind::Static, circle(0.1), at(3.5, -1.4)),
        obstacle(3, ObstacleKind::Static, circle(0.15), at(5.5, 0.2)),
        obstacle(4, ObstacleKind::Static, rect(1.2, 0.4), at(2.0, 2.2)),
        obstacle(5, ObstacleKind::Static, rect(1.2, 0.4), at(4.5, -2.2)),
        obstacle(6, ObstacleKind::Static, planter, at(6.0, 0.8)),
        obstacle(7, ObstacleKind::Static, circle(0.2), at(12.0, 0.0)),
        pedestrian(8, 3.0, -0.7, 0.8, 0.0),
        pedestrian(9, 7.0, -3.0, 0.0, 1.0),
        pedestrian(10, 10.0, 1.2, -1.0, 0.0),
    ];
    World {
        name: "walkway".into(),
        reference: ReferencePath::from_polyline(&[[0.0, 0.0], [10.0, 0.0], [30.0, 0.0]])
            .expect("path"),
        corridor: Corridor::constant(-2.2, 2.2).expect("corridor"),
        obstacles,
        surface: SurfaceProfile::default(),
        speed_limit: None,
        dt: 0.1,
    }
}

/// Quintic blend 0 → 1 over `u ∈ [0, 1]` and its first three derivatives in u.
fn blend(u: f64) -> [f64; 4] {
    let u = u.clamp(0.0, 1.0);
    [
        u * u * u * (10.0 - 15.0 * u + 6.0 * u * u),
        30.0 * u * u * (1.0 - u) * (1.0 - u),
        60.0 * u * (1.0 - u) * (1.0 - 2.0 * u),
        60.0 * (1.0 - 6.0 * u + 6.0 * u * u),
    ]
}

/// 800 candidates from `(s, ṡ, d) = (0, 1, 0)`: speed and offset blended to
/// `(ṡ1, d1)` over T, then held (the padded part).
fn batch() -> CandidateBatch {
    let mut b = CandidateBatch {
        dt: DT,
        ..CandidateBatch::default()
    };
    let ts: Vec<f64> = (0..8).map(|i| 1.1 + f64::from(i) * 1.9 / 7.0).collect();
    let speeds: Vec<f64> = (0..10).map(|i| f64::from(i) * 1.4 / 9.0).collect();
    let offsets: Vec<f64> = (0..10).map(|i| -1.2 + f64::from(i) * 2.4 / 9.0).collect();
    let n = ts.len() * speeds.len() * offsets.len();
    b.resize(n, SAMPLES);
    let mut c = 0;
    for &t_end in &ts {
        for &v1 in &speeds {
            for &d1 in &offsets {
                let valid = ((t_end / DT).round() as usize + 1).min(SAMPLES);
                b.meta.push(CandidateMeta {
                    t_end,
                    s_end: 0.0,
                    s_d_end: v1,
                    s_dd_end: 0.0,
                    d_end: d1,
                    valid_samples: valid,
                    index: [0; 3],
                });
                b.converted[c] = true;
                let (v0, mut s, mut prev_kappa) = (1.0, 0.0, 0.0);
                for (k, i) in b.row(c).enumerate() {
                    let t = k as f64 * DT;
                    let [h, h1, h2, h3] = blend(t / t_end);
                    let s_d = v0 + (v1 - v0) * h;
                    if k > 0 {
                        s += 0.5 * (s_d + b.s_d[i - 1]) * DT;
                    }
                    let s_dd = (v1 - v0) * h1 / t_end;
                    let s_ddd = (v1 - v0) * h2 / (t_end * t_end);
                    let (d, d_d, d_dd) = (d1 * h, d1 * h1 / t_end, d1 * h2 / (t_end * t_end));
                    let v = s_d.hypot(d_d);
                    let kappa = if v > 1e-6 {
                        (s_d * d_dd - d_d * s_dd) / (v * v * v)
                    } else {
                        0.0
                    };
                    b.s[i] = s;
                    b.s_d[i] = s_d;
                    b.s_dd[i] = s_dd;
                    b.s_ddd[i] = s_ddd;
                    b.d[i] = d;
                    b.d_d[i] = d_d;
                    b.d_dd[i] = d_dd;
                    b.d_ddd[i] = d1 * h3 / (t_end * t_end * t_end);
                    b.x[i] = s;
                    b.y[i] = d;
                    b.theta[i] = d_d.atan2(s_d);
                    b.kappa[i] = kappa;
                    b.kappa_dot[i] = if k > 0 {
                        (kappa - prev_kappa) / DT
                    } else {
                        0.0
                    };
                    b.v[i] = v;
                    b.a[i] = if v > 1e-6 {
                        (s_d * s_dd + d_d * d_dd) / v
                    } else {
                        s_dd
                    };
                    prev_kappa = kappa;
                }
                c += 1;
            }
        }
    }
    b
}

fn bench(c: &mut Criterion) {
    let device = amble_device::bundled_walker();
    let (world, batch) = (world(), batch());
    let mut group = c.benchmark_group("feasibility_800x31_10_obstacles");
    for (name, config) in [
        ("default", FeasibilityConfig::default()),
        (
            "first_failure",
            FeasibilityConfig {
                count_all_reasons: false,
                ..FeasibilityConfig::default()
            },
        ),
        ("peer_compat", FeasibilityConfig::peer()),
    ] {
        let mut checker = Checker::new(config, &device).expect("checker");
        let mut report = FeasibilityReport::default();
        checker.check(&batch, &world, 0.0, &mut report);
        eprintln!(
            "{name}: {} of {} feasible, {:?}",
            report.feasible,
            report.len(),
            report.counts_by_name().collect::<Vec<_>>()
        );
        group.bench_function(name, |bch| {
            bch.iter(|| {
                checker.check(black_box(&batch), black_box(&world), 0.0, &mut report);
                black_box(report.feasible)
            });
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

//! Shared fixtures: a box-shaped device, a straight world and a one-candidate
//! batch filled by hand.

use amble_device::{DeviceKind, DeviceModel, Limits};
use amble_feasibility::{Checker, FeasibilityConfig, FeasibilityReport, ReasonSet};
use amble_path::ReferencePath;
use amble_sampling::{CandidateBatch, CandidateMeta};
use amble_world::{Corridor, Motion, Obstacle, ObstacleKind, Pose, Shape, SurfaceProfile, World};

/// Footprint half length (x) and half width (y), m.
pub const HALF_L: f64 = 0.3;
/// Half width, m.
pub const HALF_W: f64 = 0.25;
/// Samples per row (3 s at 0.1 s).
pub const SAMPLES: usize = 31;
/// Grid step, s.
pub const DT: f64 = 0.1;

/// A 0.6 m × 0.5 m guide robot with every limit set.
pub fn device() -> DeviceModel {
    DeviceModel {
        name: "boxy".into(),
        kind: DeviceKind::GuideRobot,
        mass: 20.0,
        payload_mass: 0.0,
        footprint: vec![
            [-HALF_L, -HALF_W],
            [HALF_L, -HALF_W],
            [HALF_L, HALF_W],
            [-HALF_L, HALF_W],
        ],
        length: 2.0 * HALF_L,
        width: 2.0 * HALF_W,
        wheel_radius: None,
        track: None,
        wheelbase: None,
        limits: Limits {
            v_max: 1.5,
            a_max: 1.0,
            v_switch: None,
            a_brake_max: None,
            j_long_max: Some(2.0),
            j_lat_max: Some(2.0),
            kappa_max: 2.0,
            kappa_dot_max: 2.0,
            yaw_rate_max: Some(1.0),
            a_lat_max: Some(1.0),
        },
        desired_speed: 1.0,
    }
}

/// Straight reference along +x from the origin, corridor `d ∈ [−3, 3]`.
pub fn world(obstacles: Vec<Obstacle>) -> World {
    World {
        name: "straight".into(),
        reference: ReferencePath::from_polyline(&[[0.0, 0.0], [50.0, 0.0], [100.0, 0.0]]).unwrap(),
        corridor: Corridor::constant(-3.0, 3.0).unwrap(),
        obstacles,
        surface: SurfaceProfile::default(),
        speed_limit: None,
        dt: 0.1,
    }
}

/// A static obstacle made of one shape at `(x, y)`.
pub fn fixed(shape: Shape, x: f64, y: f64) -> Obstacle {
    Obstacle {
        id: 1,
        kind: ObstacleKind::Static,
        label: "thing".into(),
        shapes: vec![shape],
        motion: Motion::Static(Pose { x, y, theta: 0.0 }),
    }
}

/// A circle of radius `r` at the body origin.
pub fn circle(r: f64) -> Shape {
    Shape::Circle {
        radius: r,
        center: [0.0, 0.0],
    }
}

/// A feasible candidate: straight along `y = lateral` at speed `v` from
/// `x = 0`, every derivative zero.
pub fn straight(v: f64, lateral: f64) -> CandidateBatch {
    let mut b = CandidateBatch {
        dt: DT,
        ..CandidateBatch::default()
    };
    b.resize(1, SAMPLES);
    b.meta.push(CandidateMeta {
        t_end: 3.0,
        s_end: 3.0 * v,
        s_d_end: v,
        s_dd_end: 0.0,
        d_end: lateral,
        valid_samples: SAMPLES,
        index: [0, 0, 0],
    });
    b.converted[0] = true;
    for k in 0..SAMPLES {
        let s = v * k as f64 * DT;
        b.s[k] = s;
        b.s_d[k] = v;
        b.d[k] = lateral;
        b.x[k] = s;
        b.y[k] = lateral;
        b.v[k] = v;
    }
    b
}

/// Runs a fresh checker with `config` on `batch` in `world` at `t0`.
pub fn run(
    config: FeasibilityConfig,
    batch: &CandidateBatch,
    world: &World,
    t0: f64,
) -> FeasibilityReport {
    let mut checker = Checker::new(config, &device()).unwrap();
    let mut report = FeasibilityReport::default();
    checker.check(batch, world, t0, &mut report);
    report
}

/// The reasons of the only candidate under the default config.
pub fn reasons(batch: &CandidateBatch, world: &World) -> ReasonSet {
    run(FeasibilityConfig::default(), batch, world, 0.0).per_candidate[0]
}

//! A walker planned cycle after cycle from simulated odometry, without any
//! scenario file: the world is rebuilt each cycle from "perception" (a
//! polyline path with its widths, a bollard, two tracked pedestrians with a
//! covariance) through `WorldBuilder`, and a `Session` keeps the previous
//! plan. The device moves as each plan does for one cycle; its odometry is
//! the true state plus seeded Gaussian noise, and once a bump pushes it
//! 0.3 m sideways, past the session's tracking tolerance.
//!
//! ```sh
//! cargo run --release -p amble --no-default-features --example walker_live
//! ```

use std::time::Instant;

use amble::world::{TrackedAgent, World, WorldBuilder, goal_region};
use amble::{
    FeasibilityMode, Measurement, Method, PlanStatus, Planner, PlannerConfig, Reinit, Session,
    StartMode, TrajectoryPoint,
};

/// Seeded noise for the simulated sensors: SplitMix64 and Box–Muller.
struct Noise(u64);

impl Noise {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        // (0, 1]
        ((z >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    fn gauss(&mut self, sigma: f64) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        sigma * (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// The walkway from the device's global planner: 30 m with a bend.
const PATH: [[f64; 2]; 4] = [[0.0, 0.0], [12.0, 0.0], [20.0, 3.0], [30.0, 3.0]];

/// True motion of the two pedestrians: position at t = 0 and velocity.
const PEDESTRIANS: [([f64; 2], [f64; 2]); 2] = [
    // walking towards the walker on the far half of the walkway, left side
    ([29.0, 3.6], [-0.6, 0.0]),
    // crossing the walkway ahead of the walker
    ([15.0, -4.0], [0.0, 0.5]),
];

/// Standard deviations of the simulated sensors.
const ODOMETRY_POSITION: f64 = 0.02; // m
const ODOMETRY_HEADING: f64 = 0.01; // rad
const ODOMETRY_SPEED: f64 = 0.02; // m/s
const TRACKING_POSITION: f64 = 0.05; // m, the pedestrians' tracker

/// The world as perceived at time `t`.
fn perceive(t: f64, noise: &mut Noise) -> Result<World, amble::world::BuildError> {
    let mut b = WorldBuilder::new(PATH.to_vec())
        .name("walker_live")
        .vertex_widths(vec![[1.3, 1.3], [1.3, 1.3], [1.0, 1.6], [1.3, 1.3]])
        .static_circle("bollard", [7.0, 0.35], 0.15)
        .surface(16.0, 19.0, 0.6)
        .time(t);
    let var = TRACKING_POSITION * TRACKING_POSITION;
    for (p0, v) in PEDESTRIANS {
        let x = p0[0] + v[0] * t + noise.gauss(TRACKING_POSITION);
        let y = p0[1] + v[1] * t + noise.gauss(TRACKING_POSITION);
        b = b.agent(
            TrackedAgent::constant_velocity([x, y], v, 0.3)
                .with_covariance([[var, 0.0], [0.0, var]]),
        );
    }
    b.build()
}

fn measure(truth: &TrajectoryPoint, noise: &mut Noise) -> Measurement {
    Measurement {
        t: truth.t,
        x: truth.x + noise.gauss(ODOMETRY_POSITION),
        y: truth.y + noise.gauss(ODOMETRY_POSITION),
        heading: truth.theta + noise.gauss(ODOMETRY_HEADING),
        speed: (truth.v + noise.gauss(ODOMETRY_SPEED)).max(0.0),
        accel: truth.a,
    }
}

fn mode_name(mode: StartMode) -> String {
    match mode {
        StartMode::Continued => "continued".into(),
        StartMode::Reinitialised(Reinit::NoPlan) => "re-init (no plan)".into(),
        StartMode::Reinitialised(Reinit::Position { error, .. }) => {
            format!("re-init (position off by {error:.2} m)")
        }
        StartMode::Reinitialised(Reinit::Heading { error, .. }) => {
            format!("re-init (heading off by {:.1}°)", error.to_degrees())
        }
        StartMode::Reinitialised(Reinit::Speed { error, .. }) => {
            format!("re-init (speed off by {error:.2} m/s)")
        }
        StartMode::Reinitialised(other) => format!("re-init ({other:?})"),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut config = PlannerConfig::for_method(Method::Proposed);
    config.feasibility_mode = FeasibilityMode::CheapestFirst;
    let planner = Planner::new(config, amble::device::bundled_walker())?;
    let dt = planner.config().sampling.dt;
    let mut session = Session::new(planner);
    let mut noise = Noise(2026);

    let first = perceive(0.0, &mut noise)?;
    let goal = goal_region(&first, [29.0, 3.0], 0.5, true)?;
    session.set_goal(Some(goal.clone()));

    // the walker starts at rest, a little off the centre line
    let mut truth = TrajectoryPoint {
        x: 0.5,
        y: -0.15,
        theta: 0.05,
        ..TrajectoryPoint::default()
    };
    let (mut continued, mut reinit, mut emergencies) = (0usize, 0usize, 0usize);
    let mut min_clearance = f64::INFINITY;
    let mut wall_ms = Vec::new();
    let mut reached = None;
    for step in 0..900 {
        let t = step as f64 * dt;
        truth.t = t;
        let world = perceive(t, &mut noise)?;
        let clearance = session.planner().clearance(&world, &truth, t);
        min_clearance = min_clearance.min(clearance);
        let s = world.reference.project(truth.x, truth.y, None).s;
        if goal.is_reached(&truth.cartesian(), s, t) {
            reached = Some(t);
            break;
        }
        let m = measure(&truth, &mut noise);
        let started = Instant::now();
        let report = session.cycle(&m, &world)?;
        wall_ms.push(started.elapsed().as_secs_f64() * 1e3);
        match report.mode {
            StartMode::Continued => continued += 1,
            StartMode::Reinitialised(_) => reinit += 1,
        }
        let plan = report.plan;
        if plan.status == PlanStatus::Emergency {
            emergencies += 1;
        }
        println!(
            "t {t:5.1} s  ({:6.2}, {:5.2})  v {:4.2} m/s  clearance {:5.2} m  {:<9}  {:>3} feasible of {:>3} checked  {:5.1} ms  {}",
            truth.x,
            truth.y,
            truth.v,
            clearance,
            format!("{:?}", plan.status),
            plan.feasible,
            plan.candidates.iter().filter(|c| c.checked).count(),
            wall_ms.last().copied().unwrap_or(0.0),
            mode_name(report.mode),
        );
        // the device follows the plan for one cycle: it moves as the plan
        // does from t to t + dt (from its true state, which differs from a
        // re-initialised plan's start by the odometry's noise)
        if let (Some(p0), Some(p1)) = (plan.sample_at(t), plan.sample_at(t + dt)) {
            truth.x += p1.x - p0.x;
            truth.y += p1.y - p0.y;
            truth.theta += amble::path::wrap_angle(p1.theta - p0.theta);
            (truth.kappa, truth.v, truth.a) = (p1.kappa, p1.v, p1.a);
        }
        if step == 120 {
            // a bump pushes the walker sideways
            let (sn, cs) = truth.theta.sin_cos();
            truth.x -= 0.3 * sn;
            truth.y += 0.3 * cs;
        }
    }
    wall_ms.sort_by(f64::total_cmp);
    let median = wall_ms.get(wall_ms.len() / 2).copied().unwrap_or(f64::NAN);
    println!();
    match reached {
        Some(t) => println!("goal reached at t = {t:.1} s"),
        None => println!("goal not reached"),
    }
    println!(
        "{} cycles: {continued} continued from the previous plan, {reinit} re-initialised from odometry, {emergencies} emergency stops",
        wall_ms.len()
    );
    println!("smallest clearance to an obstacle: {min_clearance:.2} m");
    println!("cycle time: median {median:.1} ms");
    Ok(())
}

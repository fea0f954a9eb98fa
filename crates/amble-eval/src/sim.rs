//! The closed loop: plan, execute one step, advance the world, repeat.

use std::time::Instant;

use amble::scenario::Scenario;
use amble::world::GoalKind;
use amble::{Plan, PlanStatus, Planner, PlanningState, TrajectoryPoint};
use serde::Serialize;

use crate::metrics::{
    AbsStats, BoundaryJump, EndpointNn, ExcludedObstacle, Feasibility, InfeasibleRate, Metrics,
    Outcome, PlanConsistency, Timing, median, nearest_neighbour_distances, quantile_sorted,
    second_difference_rms,
};
use crate::{Error, Result};

/// Closed-loop settings.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SimConfig {
    /// Replan every this many steps (1 = every step, the paper's setting;
    /// the peer's default is 3).
    pub replan_every: usize,
    /// Stop after this many steps even before the time limit.
    pub max_steps: Option<usize>,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            replan_every: 1,
            max_steps: None,
        }
    }
}

/// Why a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopReason {
    /// The goal region was reached.
    Goal,
    /// The footprint touched an obstacle.
    Collision,
    /// The time limit (or `max_steps`) ran out.
    TimeLimit,
    /// A survival goal's window ended with the device off the road
    /// (outside the corridor or past the route's end).
    OffRoad,
}

/// One executed state.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ExecutedStep {
    /// Step index.
    pub step: usize,
    /// The state in both frames, with the executed plan's jerks.
    pub point: TrajectoryPoint,
    /// Footprint–obstacle distance at this state, m (∞ without obstacles).
    pub clearance: f64,
    /// Id of the obstacle nearest the footprint at this state (the one
    /// touched at a collision); `None` without obstacles.
    pub nearest_obstacle: Option<i64>,
}

/// Speed below which a collision counts as one at rest
/// (`outcome.collision_at_rest`), m/s.
pub const AT_REST_SPEED: f64 = 0.05;

/// One planning cycle's record (a line of `cycles.jsonl`).
#[derive(Debug, Clone, Serialize)]
pub struct CycleRecord {
    /// Step at which the cycle ran.
    pub step: usize,
    /// Time, s.
    pub t: f64,
    /// Wall time of `plan`, ms.
    pub wall_ms: f64,
    /// Ok or Emergency.
    pub status: PlanStatus,
    /// Whether the lateral motion was d(s).
    pub low_speed: bool,
    /// Whether the proposed method fell back to its unrefined regulated
    /// candidates ([`amble::Plan::fallback`]).
    pub fallback: bool,
    /// Candidates sampled.
    pub candidates: usize,
    /// Feasible candidates.
    pub feasible: usize,
    /// Candidates failing no check but collision (the peer's "feasible").
    pub kinematic_feasible: usize,
    /// Candidates failing each reason (METRICS.md names).
    pub infeasible: std::collections::BTreeMap<&'static str, usize>,
    /// Lattice points dropped for an impossible speed (regulation).
    pub dropped: usize,
    /// Selected candidate index.
    pub selected: Option<usize>,
    /// R_ep of the selected candidate.
    pub r_ep: Option<f64>,
    /// Polish solver status.
    pub solver_status: Option<String>,
    /// Polish solver iterations.
    pub solver_iterations: Option<u32>,
    /// Cost terms of the selected candidate.
    pub cost: amble::CostTerms,
    /// Stage timing, µs.
    pub stages: amble::StageTiming,
    /// |Δs̈, Δd̈| between new and previous plan at t0, m/s².
    pub accel_jump: Option<f64>,
    /// |Δs⃛, Δd⃛| at t0, m/s³.
    pub jerk_jump: Option<f64>,
    /// Every candidate's endpoint `[s, d, T]` as sampled.
    pub endpoints: Vec<[f64; 3]>,
    /// Every candidate's endpoint `[s, d]` after refinement (proposed).
    pub endpoints_refined: Option<Vec<[f64; 2]>>,
    /// Every candidate's sampling parameters `[T index, speed/s index, d index]`.
    pub params: Vec<[u16; 3]>,
    /// Whether the planner's time budget cut the cycle short
    /// ([`amble::Plan::budget_cut`]).
    pub budget_cut: bool,
    /// Whether an emergency cycle took the latest-colliding candidate
    /// instead of the stop ([`amble::Plan::evasive`]).
    pub evasive: bool,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// Scenario name.
    pub scenario: String,
    /// Method name.
    pub method: String,
    /// Device name.
    pub device: String,
    /// Config hash.
    pub config_hash: String,
    /// Executed states, one per step.
    pub executed: Vec<ExecutedStep>,
    /// Planning cycles.
    pub cycles: Vec<CycleRecord>,
    /// Why it stopped.
    pub stop: StopReason,
    /// The metrics of METRICS.md.
    pub metrics: Metrics,
    /// Every cycle's selected plan (for figures); empty unless kept.
    pub plans: Vec<Plan>,
}

/// Runs `scenario` in closed loop with `planner`. `progress(step, total)`
/// is called after every step.
///
/// # Errors
/// If the initial state cannot be put on the reference path, the settings
/// are invalid, or the planner refuses a state (it never should: it
/// returns an emergency plan when nothing is feasible).
pub fn run(
    scenario: &Scenario,
    planner: &mut Planner,
    sim: &SimConfig,
    keep_plans: bool,
    mut progress: impl FnMut(usize, usize),
) -> Result<RunResult> {
    if sim.replan_every == 0 {
        return Err(Error::Setting {
            field: "replan_every",
            reason: "must be at least 1",
        });
    }
    let world = &scenario.world;
    let task = &scenario.task;
    let dt = planner.config().sampling.dt;
    let total_steps = (((task.time_limit - task.t0) / dt).floor().max(0.0) as usize)
        .min(sim.max_steps.unwrap_or(usize::MAX));
    let mut state = planner
        .initial_point(&task.initial, task.t0, world)
        .map_err(|source| Error::Initial {
            scenario: scenario.name.clone(),
            source,
        })?;
    let mut executed: Vec<ExecutedStep> = Vec::with_capacity(total_steps + 1);
    let mut cycles: Vec<CycleRecord> = Vec::new();
    let mut plans = Vec::new();
    let mut prev: Option<Plan> = None;
    let mut current = Plan::default();
    let mut since_plan = usize::MAX;
    let mut stop = StopReason::TimeLimit;
    let mut gaps = ConsistencyAcc::default();
    // the task and the world are fixed over the run
    let goal = planner.goal_window(task, world);
    for step in 0..=total_steps {
        let t = task.t0 + step as f64 * dt;
        let nearest = planner.nearest_obstacle(world, &state, t);
        let clearance = nearest.distance;
        executed.push(ExecutedStep {
            step,
            point: state,
            clearance,
            nearest_obstacle: nearest.id,
        });
        if clearance <= 0.0 {
            stop = StopReason::Collision;
            break;
        }
        if task.goal.is_reached(&state.cartesian(), state.s, t) {
            // a survival goal is met only on the road
            stop = if task.goal.kind != GoalKind::Survival || on_road(world, &state) {
                StopReason::Goal
            } else {
                StopReason::OffRoad
            };
            break;
        }
        if step == total_steps {
            break;
        }
        if since_plan >= sim.replan_every || since_plan + 1 >= current.trajectory.len() {
            let input = PlanningState {
                t,
                cartesian: state.cartesian(),
                frenet: Some(state),
                desired_speed: planner.desired_speed(task, &state, t),
                stop_at: planner.stop_at(task),
                goal,
            };
            let started = Instant::now();
            let previous = if since_plan == usize::MAX {
                None
            } else {
                Some(&current)
            };
            let mut next = Plan::default();
            planner
                .plan_into(&input, world, previous, &mut next)
                .map_err(|source| Error::Plan { t, source })?;
            let wall_ms = started.elapsed().as_secs_f64() * 1e3;
            let record = cycle_record(step, t, wall_ms, &next, previous, world, &mut gaps);
            cycles.push(record);
            // the executed jerk at t is the new plan's own derivative
            if let (Some(e), Some(p0)) = (executed.last_mut(), next.trajectory.first()) {
                e.point.s_ddd = p0.s_ddd;
                e.point.d_ddd = p0.d_ddd;
            }
            prev = Some(std::mem::replace(&mut current, next));
            if keep_plans {
                plans.push(current.clone());
            }
            since_plan = 0;
        }
        since_plan += 1;
        state = current.sample_at(t + dt).unwrap_or(state);
        state.t = task.t0 + (step + 1) as f64 * dt;
        progress(step + 1, total_steps);
    }
    drop(prev);
    let metrics = compute_metrics(scenario, planner, &executed, &cycles, &gaps, dt, stop);
    Ok(RunResult {
        scenario: scenario.name.clone(),
        method: planner.config().method.name().to_string(),
        device: planner.device().name.clone(),
        config_hash: planner.config().hash(),
        executed,
        cycles,
        stop,
        metrics,
        plans,
    })
}

/// Whether the state's reference point lies on the road: within the path
/// and inside the corridor's bounds there.
fn on_road(world: &amble::world::World, p: &TrajectoryPoint) -> bool {
    let (r, l) = world.corridor.bounds(p.s);
    p.s >= 0.0 && p.s <= world.reference.length() && p.d >= r && p.d <= l
}

#[derive(Default)]
struct ConsistencyAcc {
    position_gaps: Vec<f64>,
    terminal_d_jumps: Vec<f64>,
    side_flips: u64,
}

fn cycle_record(
    step: usize,
    t: f64,
    wall_ms: f64,
    plan: &Plan,
    previous: Option<&Plan>,
    world: &amble::world::World,
    acc: &mut ConsistencyAcc,
) -> CycleRecord {
    let mut infeasible = std::collections::BTreeMap::new();
    for (i, r) in amble::feasibility::Reason::ALL.iter().enumerate() {
        infeasible.insert(r.name(), plan.reason_counts[i]);
    }
    let (mut accel_jump, mut jerk_jump) = (None, None);
    if let (Some(prev), Some(new0)) = (previous, plan.trajectory.first()) {
        if let Some(old) = prev.sample_at(t) {
            accel_jump = Some((new0.s_dd - old.s_dd).hypot(new0.d_dd - old.d_dd));
            jerk_jump = Some((new0.s_ddd - old.s_ddd).hypot(new0.d_ddd - old.d_ddd));
        }
        consistency(plan, prev, world, acc);
    }
    let refined = plan.candidates.iter().any(|c| {
        (c.s_end_refined - c.s_end).abs() > 1e-6 || (c.d_end_refined - c.d_end).abs() > 1e-6
    });
    CycleRecord {
        step,
        t,
        wall_ms,
        status: plan.status,
        low_speed: plan.low_speed,
        fallback: plan.fallback,
        candidates: plan.candidates.len(),
        feasible: plan.feasible,
        kinematic_feasible: plan.kinematic_feasible,
        infeasible,
        dropped: plan.dropped,
        selected: plan.selected,
        r_ep: plan.r_ep,
        solver_status: plan.polish.as_ref().map(|p| p.status.clone()),
        solver_iterations: plan.polish.as_ref().map(|p| p.iterations),
        cost: plan.cost,
        stages: plan.timing,
        accel_jump,
        jerk_jump,
        endpoints: plan
            .candidates
            .iter()
            .map(|c| [c.s_end, c.d_end, c.t_end])
            .collect(),
        endpoints_refined: refined.then(|| {
            plan.candidates
                .iter()
                .map(|c| [c.s_end_refined, c.d_end_refined])
                .collect()
        }),
        params: plan.candidates.iter().map(|c| c.index).collect(),
        budget_cut: plan.budget_cut,
        evasive: plan.evasive,
    }
}

/// METRICS.md `plan_consistency` contributions of one cycle.
fn consistency(plan: &Plan, prev: &Plan, world: &amble::world::World, acc: &mut ConsistencyAcc) {
    let (Some(first), Some(prev_last)) = (plan.trajectory.first(), prev.trajectory.last()) else {
        return;
    };
    let mut sum = 0.0;
    let mut n = 0usize;
    for p in &plan.trajectory {
        if p.t > prev_last.t + 1e-9 {
            break;
        }
        if let Some(q) = prev.sample_at(p.t) {
            sum += (p.x - q.x).hypot(p.y - q.y);
            n += 1;
        }
    }
    if n > 0 {
        acc.position_gaps.push(sum / n as f64);
    }
    if let Some(q) = plan.sample_at(prev_last.t) {
        acc.terminal_d_jumps.push((q.d - prev_last.d).abs());
    }
    // side of each nearby obstacle the plans pass on
    let mut flipped = false;
    let mut any_obstacle = false;
    for o in &world.obstacles {
        let Some(st) = o.state_at(first.t) else {
            continue;
        };
        let pr = world.reference.project(st.pose.x, st.pose.y, Some(first.s));
        let in_range = |p: &Plan| {
            p.trajectory.first().is_some_and(|a| a.s <= pr.s)
                && p.trajectory.last().is_some_and(|b| b.s >= pr.s)
        };
        if !(in_range(plan) && in_range(prev)) {
            continue;
        }
        any_obstacle = true;
        let side = |p: &Plan| {
            let i = p
                .trajectory
                .partition_point(|q| q.s < pr.s)
                .min(p.trajectory.len() - 1);
            p.trajectory[i].d > pr.d
        };
        if side(plan) != side(prev) {
            flipped = true;
        }
    }
    if !any_obstacle {
        let last = plan.sample_at(prev_last.t).unwrap_or(*first);
        let c_new = last.d - world.corridor.centre(last.s);
        let c_old = prev_last.d - world.corridor.centre(prev_last.s);
        if c_new.signum() != c_old.signum() && (c_new - c_old).abs() > 0.3 {
            flipped = true;
        }
    }
    if flipped {
        acc.side_flips += 1;
    }
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        v.iter().sum::<f64>() / v.len() as f64
    }
}

fn compute_metrics(
    scenario: &Scenario,
    planner: &Planner,
    executed: &[ExecutedStep],
    cycles: &[CycleRecord],
    gaps: &ConsistencyAcc,
    dt: f64,
    stop: StopReason,
) -> Metrics {
    let jl: Vec<f64> = executed.iter().map(|e| e.point.s_ddd).collect();
    let jt: Vec<f64> = executed.iter().map(|e| e.point.d_ddd).collect();
    let speeds: Vec<f64> = executed.iter().map(|e| e.point.v).collect();
    let a_long = executed.iter().map(|e| e.point.a.abs()).fold(0.0, f64::max);
    let a_lat = executed
        .iter()
        .map(|e| (e.point.v * e.point.v * e.point.kappa).abs())
        .fold(0.0, f64::max);
    let a_peak = executed
        .iter()
        .map(|e| e.point.a.hypot(e.point.v * e.point.v * e.point.kappa))
        .fold(0.0, f64::max);
    let accel_jumps: Vec<f64> = cycles.iter().filter_map(|c| c.accel_jump).collect();
    let jerk_jumps: Vec<f64> = cycles.iter().filter_map(|c| c.jerk_jump).collect();
    let mut nn = Vec::new();
    let mut nn_refined = Vec::new();
    for c in cycles {
        let pts: Vec<[f64; 2]> = c.endpoints.iter().map(|e| [e[0], e[1]]).collect();
        nn.extend(nearest_neighbour_distances(&pts));
        if let Some(r) = &c.endpoints_refined {
            nn_refined.extend(nearest_neighbour_distances(r));
        }
    }
    let total: u64 = cycles.iter().map(|c| c.candidates as u64).sum();
    let feasible: u64 = cycles.iter().map(|c| c.feasible as u64).sum();
    let mut counts = [0u64; 8];
    for c in cycles {
        for (i, r) in amble::feasibility::Reason::ALL.iter().enumerate() {
            counts[i] += *c.infeasible.get(r.name()).unwrap_or(&0) as u64;
        }
    }
    let mut wall: Vec<f64> = cycles.iter().map(|c| c.wall_ms).collect();
    wall.sort_by(f64::total_cmp);
    let cand: Vec<f64> = cycles.iter().map(|c| c.candidates as f64).collect();
    let cps: Vec<f64> = cycles
        .iter()
        .filter(|c| c.wall_ms > 0.0)
        .map(|c| c.candidates as f64 / (c.wall_ms * 1e-3))
        .collect();
    let min_clearance = executed
        .iter()
        .map(|e| e.clearance)
        .fold(f64::INFINITY, f64::min);
    // the first contact: the device's speed and the obstacle touched there
    let contact = executed.iter().find(|e| e.clearance <= 0.0);
    Metrics {
        scenario: scenario.name.clone(),
        method: planner.config().method.name().to_string(),
        device: planner.device().name.clone(),
        config_hash: planner.config().hash(),
        outcome: Outcome {
            goal_reached: stop == StopReason::Goal,
            collision: executed.iter().any(|e| e.clearance <= 0.0),
            steps: executed.len().saturating_sub(1) as u64,
            time_s: executed.len().saturating_sub(1) as f64 * dt,
            emergency_cycles: cycles
                .iter()
                .filter(|c| c.status == PlanStatus::Emergency)
                .count() as u64,
            min_clearance: if min_clearance.is_finite() {
                min_clearance
            } else {
                1e9
            },
            mean_speed: mean(&speeds),
            goal_kind: scenario.task.goal.kind,
            collision_at_rest: contact.is_some_and(|e| e.point.v.abs() < AT_REST_SPEED),
            collision_obstacle: contact.and_then(|e| e.nearest_obstacle),
        },
        jerk_long: AbsStats::of(&jl),
        jerk_lat: AbsStats::of(&jt),
        accel_peak: a_peak,
        accel_long_peak: a_long,
        accel_lat_peak: a_lat,
        velocity_roughness: second_difference_rms(&speeds),
        boundary_jump: BoundaryJump {
            accel_jump_mean: mean(&accel_jumps),
            jerk_jump_mean: mean(&jerk_jumps),
            jerk_jump_max: jerk_jumps.iter().copied().fold(0.0, f64::max),
        },
        plan_consistency: PlanConsistency {
            position_gap_mean: mean(&gaps.position_gaps),
            terminal_d_jump_mean: mean(&gaps.terminal_d_jumps),
            side_flips: gaps.side_flips,
        },
        endpoint_nn: EndpointNn::of(&nn),
        endpoint_nn_refined: (!nn_refined.is_empty()).then(|| EndpointNn::of(&nn_refined)),
        feasibility: Feasibility {
            candidates: total,
            feasible_ratio: if total > 0 {
                feasible as f64 / total as f64
            } else {
                0.0
            },
            infeasible_rate: InfeasibleRate::from_counts(&counts, total),
        },
        timing: Timing {
            threads: u32::try_from(planner.threads()).unwrap_or(u32::MAX),
            cycle_ms_median: quantile_sorted(&wall, 0.5),
            cycle_ms_p95: quantile_sorted(&wall, 0.95),
            candidates_median: median(&cand),
            candidates_per_s: median(&cps),
        },
        excluded_obstacles: scenario
            .excluded_obstacles
            .iter()
            .map(ExcludedObstacle::from)
            .collect(),
    }
}

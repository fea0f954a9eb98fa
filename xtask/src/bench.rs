//! `cargo xtask bench`: the criterion benches, then a cycle-time sweep over
//! density levels for both methods on ZAM_Tjunction-1_100_T-1 (the peer's
//! own bench scenario), the free-road vs junction cycle, and one row with
//! every core; all of it into `bench.json` (docs/PERFORMANCE.md reads it).
//!
//! Method: a closed loop at the default density records the state and the
//! previous plan of every step; each timed case replans a set of those
//! states (the same states for every level) `reps` times with one planner
//! per case, single-threaded, and reports the median and p95 over all those
//! cycles, the median of every stage and the candidates per second.

use std::path::{Path, PathBuf};
use std::time::Instant;

use amble::prelude::*;
use amble::scenario::Scenario;
use amble::{FeasibilityMode, Plan, StageTiming};
use anyhow::{Context, Result};
use rayon::prelude::*;
use serde::Serialize;

/// The options of `cargo xtask bench`.
#[derive(clap::Args)]
pub struct Args {
    /// Fewer states, repetitions and levels, criterion in quick mode.
    #[arg(long)]
    quick: bool,
    /// Output file.
    #[arg(long, default_value = "target/bench/bench.json")]
    out: PathBuf,
    /// Skip the criterion benches (the sweep only).
    #[arg(long)]
    no_criterion: bool,
    /// Only the crowd walkways against the free walkway (no criterion, no
    /// sweep); writes bench.json with the other sections empty.
    #[arg(long)]
    crowd_only: bool,
}

/// The free walkway the crowds are compared with.
const FREE_WALKWAY: &str = "scenarios/walkway/campus_walkway.toml";
/// The crowd walkways: (agents, file).
const CROWDS: [(usize, &str); 3] = [
    (10, "scenarios/walkway/crowd/crowd_10.toml"),
    (25, "scenarios/walkway/crowd/crowd_25.toml"),
    (50, "scenarios/walkway/crowd/crowd_50.toml"),
];

const SCENARIO: &str = "scenarios/commonroad/ZAM_Tjunction-1_100_T-1.xml";

/// One cycle input: the state and the plan it continues.
#[derive(Clone)]
struct Case {
    step: usize,
    state: PlanningState,
    previous: Option<Plan>,
    /// Obstacles within 15 m of the device.
    near: usize,
}

#[derive(Serialize)]
struct Row {
    method: &'static str,
    /// `all` (every candidate checked, the experiments) or
    /// `cheapest_first` (only until the winner, a device).
    feasibility_mode: &'static str,
    level: u32,
    threads: usize,
    /// `none` (one thread), `intra_cycle` (one planner, its feasibility
    /// checks and refinement on `threads`: one cycle's latency) or
    /// `independent_planners` (one planner per thread over the states:
    /// throughput).
    parallelism: &'static str,
    candidates_per_cycle: f64,
    cycles: usize,
    cycle_ms_median: f64,
    cycle_ms_p95: f64,
    cycle_ms_min: f64,
    cycle_ms_max: f64,
    candidates_per_s: f64,
    /// Sampling + conversion + feasibility only.
    check_candidates_per_s: f64,
    stages_us_median: Stages,
}

#[derive(Serialize, Default)]
struct Stages {
    sampling: f64,
    regulation: f64,
    refinement: f64,
    conversion: f64,
    feasibility: f64,
    selection: f64,
    polish: f64,
}

#[derive(Serialize)]
struct NearObstacles {
    method: &'static str,
    feasibility_mode: &'static str,
    free_step: usize,
    free_obstacles_within_15m: usize,
    free_ms_median: f64,
    junction_step: usize,
    junction_obstacles_within_15m: usize,
    junction_ms_median: f64,
    ratio: f64,
    /// The state with the most obstacles within 15 m (earliest on ties).
    busiest_step: usize,
    busiest_obstacles_within_15m: usize,
    busiest_ms_median: f64,
    busiest_ratio: f64,
}

/// Screening (`MomentumConfig::relinearise_best`, and before the
/// refinement `MomentumConfig::refine_best`): how often the winner
/// differs from refining every candidate with every pass, over every
/// recorded state of the proposed method at level 2 (`all` checks).
#[derive(Serialize)]
struct Screening {
    /// `refine_best` (0: every candidate is refined).
    refine_best: usize,
    /// `relinearise_best` (0: every refined candidate).
    relinearise_best: usize,
    states: usize,
    /// States whose selected candidate differs from the one with 0.
    winner_differs: usize,
    winner_differs_fraction: f64,
    /// One timed cycle per state.
    cycle_ms_median: f64,
    refinement_us_median: f64,
}

/// One walkway (free or crowd), one method, the default configuration,
/// single-threaded: recorded closed-loop states replanned `reps` times.
#[derive(Serialize)]
struct CrowdRow {
    method: &'static str,
    scenario: String,
    agents: usize,
    states: usize,
    cycles: usize,
    /// Median over states of the agents within 15 m of the walker.
    agents_within_15m_median: f64,
    cycle_ms_median: f64,
    cycle_ms_p99: f64,
    cycle_ms_max: f64,
    /// p99 / median.
    p99_over_median: f64,
    /// The same ratio over the states' own medians (each state's median
    /// of its repetitions): the planner's variation from state to state,
    /// with the host's interruptions of single cycles left out. Reported
    /// beside `p99_over_median`, which is the figure issue 16 bounds.
    state_p99_over_median: f64,
    /// Median / the same method's free-walkway median.
    ratio_to_free: f64,
    stages_us_median: Stages,
}

/// A closed loop on the largest crowd with `PlannerConfig::time_budget` at
/// half the method's unbudgeted median there: every cycle's wall time
/// against budget + 0.5 ms.
#[derive(Serialize)]
struct BudgetRun {
    method: &'static str,
    scenario: String,
    budget_ms: f64,
    cycles: usize,
    /// Cycles the budget cut short (`Plan::budget_cut`).
    cut: usize,
    emergency: usize,
    cycle_ms_median: f64,
    cycle_ms_p90: f64,
    cycle_ms_p99: f64,
    cycle_ms_max: f64,
    /// Cycles within budget + 0.5 ms.
    within_budget_plus_half_ms: usize,
    goal_reached: bool,
    collision: bool,
    collision_at_rest: bool,
}

#[derive(Serialize)]
struct Report {
    machine: String,
    scenario: &'static str,
    reps: usize,
    states: Vec<usize>,
    sweep: Vec<Row>,
    near_obstacles: Vec<NearObstacles>,
    screening: Vec<Screening>,
    criterion_ns_median: Vec<(String, f64)>,
    peer: serde_json::Value,
    /// The crowd walkways against the free walkway (issue 16).
    crowd: Vec<CrowdRow>,
    /// Closed loops under a time budget on the largest crowd.
    time_budget: Vec<BudgetRun>,
}

/// The median by the workspace's one quantile
/// ([`amble_eval::metrics::median`]); NaN for no values.
fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    amble_eval::metrics::median(v)
}

/// The workspace's one quantile ([`amble_eval::metrics::quantile_sorted`],
/// linear interpolation) of `v`, sorted in place; NaN for no values.
fn quantile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    amble_eval::metrics::quantile_sorted(v, q)
}

/// Closed loop at the default density: every step's input.
fn record(sc: &Scenario, method: Method) -> Result<Vec<Case>> {
    let device = amble::device::bundled_vehicle();
    let mut planner = Planner::new(PlannerConfig::for_method(method), device)?;
    let dt = planner.config().sampling.dt;
    let mut t = sc.task.t0;
    let p0 = planner.initial_point(&sc.task.initial, t, &sc.world)?;
    let goal = planner.goal_window(&sc.task, &sc.world);
    let mut state = PlanningState {
        t,
        cartesian: p0.cartesian(),
        frenet: Some(p0),
        desired_speed: planner.desired_speed(&sc.task, &p0, t),
        stop_at: planner.stop_at(&sc.task),
        goal,
    };
    let mut previous: Option<Plan> = None;
    let mut cases = Vec::new();
    let steps = ((sc.task.goal.time.map_or(10.0, |w| w.end) - t) / dt) as usize;
    for step in 0..steps.min(140) {
        let c = &state.cartesian;
        let near = sc
            .world
            .obstacles
            .iter()
            .filter_map(|o| o.state_at(state.t))
            .filter(|o| (o.pose.x - c.x).hypot(o.pose.y - c.y) < 15.0)
            .count();
        cases.push(Case {
            step,
            state,
            previous: previous.clone(),
            near,
        });
        let plan = planner.plan(&state, &sc.world, previous.as_ref())?;
        t += dt;
        let Some(mut next) = plan.sample_at(t) else {
            break;
        };
        next.t = t;
        state = PlanningState {
            t,
            cartesian: next.cartesian(),
            frenet: Some(next),
            desired_speed: planner.desired_speed(&sc.task, &next, t),
            stop_at: planner.stop_at(&sc.task),
            goal,
        };
        previous = Some(plan);
    }
    Ok(cases)
}

/// Closed loop of the walker with the default configuration of `method`:
/// every step's input (at most `max_steps`), ending at the goal or a
/// collision.
fn record_walker(sc: &Scenario, method: Method, max_steps: usize) -> Result<Vec<Case>> {
    let mut planner = Planner::new(
        PlannerConfig::for_method(method),
        amble::device::bundled_walker(),
    )?;
    let dt = planner.config().sampling.dt;
    let mut t = sc.task.t0;
    let mut p = planner.initial_point(&sc.task.initial, t, &sc.world)?;
    let goal = planner.goal_window(&sc.task, &sc.world);
    let mut previous: Option<Plan> = None;
    let mut cases = Vec::new();
    for step in 0..max_steps {
        let state = PlanningState {
            t,
            cartesian: p.cartesian(),
            frenet: Some(p),
            desired_speed: planner.desired_speed(&sc.task, &p, t),
            stop_at: planner.stop_at(&sc.task),
            goal,
        };
        if planner.clearance(&sc.world, &p, t) <= 0.0
            || sc.task.goal.is_reached(&state.cartesian, p.s, t)
        {
            break;
        }
        let c = &state.cartesian;
        let near = sc
            .world
            .obstacles
            .iter()
            .filter_map(|o| o.state_at(t))
            .filter(|o| (o.pose.x - c.x).hypot(o.pose.y - c.y) < 15.0)
            .count();
        cases.push(Case {
            step,
            state,
            previous: previous.clone(),
            near,
        });
        let plan = planner.plan(&state, &sc.world, previous.as_ref())?;
        t += dt;
        let Some(mut next) = plan.sample_at(t) else {
            break;
        };
        next.t = t;
        p = next;
        previous = Some(plan);
    }
    Ok(cases)
}

/// Like [`time_cases`] with the walker, in `reps` passes over the states:
/// each timed cycle follows a warm-up cycle of its own state, so a stretch
/// of host load falls on one repetition of several states rather than on
/// every repetition of one (and the states' medians leave it out). The
/// times come back state by state, `reps` each.
fn time_walker_cases(
    sc: &Scenario,
    config: &PlannerConfig,
    cases: &[&Case],
    reps: usize,
) -> Result<(Vec<f64>, Vec<StageTiming>)> {
    let mut planner = Planner::new(config.clone(), amble::device::bundled_walker())?;
    let mut out = Plan::default();
    let mut ms = vec![f64::NAN; cases.len() * reps];
    let mut stages = vec![StageTiming::default(); cases.len() * reps];
    for rep in 0..reps {
        for (i, case) in cases.iter().enumerate() {
            planner.plan_into(&case.state, &sc.world, case.previous.as_ref(), &mut out)?;
            let t = Instant::now();
            planner.plan_into(&case.state, &sc.world, case.previous.as_ref(), &mut out)?;
            ms[i * reps + rep] = t.elapsed().as_secs_f64() * 1e3;
            stages[i * reps + rep] = out.timing;
        }
    }
    Ok((ms, stages))
}

/// The crowd rows: for each method the free walkway, then each crowd;
/// states every `stride` steps of a closed loop of at most 600 steps.
fn crowd_rows(root: &Path, stride: usize, reps: usize) -> Result<Vec<CrowdRow>> {
    let mut rows = Vec::new();
    for method in [Method::Baseline, Method::Proposed] {
        let mut free_median = f64::NAN;
        let files = std::iter::once((0, FREE_WALKWAY)).chain(CROWDS);
        for (agents, file) in files {
            let sc = amble::scenario::load(root.join(file))?;
            let cases = record_walker(&sc, method, 600)?;
            let picked: Vec<&Case> = cases.iter().step_by(stride).collect();
            let cfg = PlannerConfig::for_method(method);
            let (mut ms, stages) = time_walker_cases(&sc, &cfg, &picked, reps)?;
            // `ms` is state by state (`reps` each) until sorted below
            let mut per_state: Vec<f64> =
                ms.chunks(reps).map(|c| median(&mut c.to_vec())).collect();
            let state_ratio = quantile(&mut per_state, 0.99) / median(&mut per_state);
            let med = median(&mut ms);
            if agents == 0 {
                free_median = med;
            }
            let p99 = quantile(&mut ms, 0.99);
            let mut near: Vec<f64> = picked.iter().map(|c| c.near as f64).collect();
            let r = CrowdRow {
                method: method.name(),
                scenario: sc.name.clone(),
                agents,
                states: picked.len(),
                cycles: ms.len(),
                agents_within_15m_median: median(&mut near),
                cycle_ms_median: med,
                cycle_ms_p99: p99,
                cycle_ms_max: quantile(&mut ms, 1.0),
                p99_over_median: p99 / med,
                state_p99_over_median: state_ratio,
                ratio_to_free: med / free_median,
                stages_us_median: stage_medians(&stages),
            };
            eprintln!(
                "{:>8} {:<16} {:>2} agents ({} states, {:.0} within 15 m): median {:.3} ms, p99 {:.3} ms ({:.2}x median; states' medians {:.2}x), {:.2}x free walkway",
                r.method,
                r.scenario,
                r.agents,
                r.states,
                r.agents_within_15m_median,
                r.cycle_ms_median,
                r.cycle_ms_p99,
                r.p99_over_median,
                r.state_p99_over_median,
                r.ratio_to_free
            );
            rows.push(r);
        }
    }
    Ok(rows)
}

/// The time-budget runs: a closed loop on the largest crowd per method,
/// budget at half that method's median there (from `crowd`).
fn budget_runs(root: &Path, crowd: &[CrowdRow]) -> Result<Vec<BudgetRun>> {
    let (agents, file) = CROWDS[CROWDS.len() - 1];
    let sc = amble::scenario::load(root.join(file))?;
    let mut out = Vec::new();
    for method in [Method::Baseline, Method::Proposed] {
        let Some(row) = crowd
            .iter()
            .find(|r| r.method == method.name() && r.agents == agents)
        else {
            continue;
        };
        let budget_ms = 0.5 * row.cycle_ms_median;
        let mut cfg = PlannerConfig::for_method(method);
        cfg.time_budget = Some(budget_ms * 1e-3);
        let mut planner = Planner::new(cfg, amble::device::bundled_walker())?;
        let result = amble_eval::run(
            &sc,
            &mut planner,
            &amble_eval::SimConfig::default(),
            false,
            |_, _| {},
        )?;
        let mut ms: Vec<f64> = result.cycles.iter().map(|c| c.wall_ms).collect();
        let within = ms.iter().filter(|&&m| m <= budget_ms + 0.5).count();
        let o = result.metrics.outcome;
        let r = BudgetRun {
            method: method.name(),
            scenario: sc.name.clone(),
            budget_ms,
            cycles: ms.len(),
            cut: result.cycles.iter().filter(|c| c.budget_cut).count(),
            emergency: result
                .cycles
                .iter()
                .filter(|c| c.status == amble::PlanStatus::Emergency)
                .count(),
            cycle_ms_median: median(&mut ms),
            cycle_ms_p90: quantile(&mut ms, 0.9),
            cycle_ms_p99: quantile(&mut ms, 0.99),
            cycle_ms_max: quantile(&mut ms, 1.0),
            within_budget_plus_half_ms: within,
            goal_reached: o.goal_reached,
            collision: o.collision,
            collision_at_rest: o.collision_at_rest,
        };
        eprintln!(
            "{:>8} {} budget {:.3} ms: {} cycles ({} cut), median {:.3} p90 {:.3} p99 {:.3} max {:.3} ms; {} of {} within budget + 0.5 ms",
            r.method,
            r.scenario,
            r.budget_ms,
            r.cycles,
            r.cut,
            r.cycle_ms_median,
            r.cycle_ms_p90,
            r.cycle_ms_p99,
            r.cycle_ms_max,
            r.within_budget_plus_half_ms,
            r.cycles
        );
        out.push(r);
    }
    Ok(out)
}

/// The screening rows: every `stride`-th recorded state of the proposed
/// method, replanned with each `relinearise_best`.
fn screening(sc: &Scenario, stride: usize) -> Result<Vec<Screening>> {
    let cases = record(sc, Method::Proposed)?;
    let picked: Vec<&Case> = cases.iter().step_by(stride).collect();
    let mut reference: Vec<Option<usize>> = Vec::new();
    let mut rows = Vec::new();
    let pairs = [
        (0, 0),
        (0, 16),
        (0, 32),
        (0, 64),
        (0, 128),
        (0, 256),
        (64, 64),
        (128, 64),
        (256, 64),
    ];
    for (pre, k) in pairs {
        let mut cfg = config(Method::Proposed, 2, FeasibilityMode::All);
        cfg.momentum.relinearise_best = k;
        cfg.momentum.refine_best = pre;
        let mut planner = Planner::new(cfg, amble::device::bundled_vehicle())?;
        let mut out = Plan::default();
        let (mut ms, mut refine, mut winners) = (Vec::new(), Vec::new(), Vec::new());
        for case in &picked {
            planner.plan_into(&case.state, &sc.world, case.previous.as_ref(), &mut out)?;
            let t = Instant::now();
            planner.plan_into(&case.state, &sc.world, case.previous.as_ref(), &mut out)?;
            ms.push(t.elapsed().as_secs_f64() * 1e3);
            refine.push(out.timing.refinement_us);
            winners.push(out.selected);
        }
        if (pre, k) == (0, 0) {
            reference.clone_from(&winners);
        }
        let differs = winners
            .iter()
            .zip(&reference)
            .filter(|(a, b)| a != b)
            .count();
        let row = Screening {
            refine_best: pre,
            relinearise_best: k,
            states: picked.len(),
            winner_differs: differs,
            winner_differs_fraction: differs as f64 / picked.len().max(1) as f64,
            cycle_ms_median: median(&mut ms),
            refinement_us_median: median(&mut refine),
        };
        eprintln!(
            "screening refine_best {pre}, relinearise_best {k}: winner differs in {differs}/{} states, median {:.3} ms (refinement {:.0} µs)",
            row.states, row.cycle_ms_median, row.refinement_us_median
        );
        rows.push(row);
    }
    Ok(rows)
}

/// Times `reps` cycles of every case with one planner; returns the cycle
/// times (ms), the stage timings and the candidate counts.
fn time_cases(
    sc: &Scenario,
    config: &PlannerConfig,
    cases: &[&Case],
    reps: usize,
) -> Result<(Vec<f64>, Vec<StageTiming>, Vec<usize>)> {
    let mut planner = Planner::new(config.clone(), amble::device::bundled_vehicle())?;
    let mut out = Plan::default();
    let (mut ms, mut stages, mut counts) = (Vec::new(), Vec::new(), Vec::new());
    for case in cases {
        // one untimed cycle warms this state's buffers
        planner.plan_into(&case.state, &sc.world, case.previous.as_ref(), &mut out)?;
        for _ in 0..reps {
            let t = Instant::now();
            planner.plan_into(&case.state, &sc.world, case.previous.as_ref(), &mut out)?;
            ms.push(t.elapsed().as_secs_f64() * 1e3);
            stages.push(out.timing);
            counts.push(out.candidates.len());
        }
    }
    Ok((ms, stages, counts))
}

fn print_row(r: &Row) {
    eprintln!(
        "{:>8} {:>14} level {} ({} thread(s), {}): {:>7.0} candidates, median {:.3} ms (p95 {:.3}), {:.2e} candidates/s, check {:.2e} candidates/s",
        r.method,
        r.feasibility_mode,
        r.level,
        r.threads,
        r.parallelism,
        r.candidates_per_cycle,
        r.cycle_ms_median,
        r.cycle_ms_p95,
        r.candidates_per_s,
        r.check_candidates_per_s
    );
}

fn stage_medians(stages: &[StageTiming]) -> Stages {
    let m = |f: fn(&StageTiming) -> f64| median(&mut stages.iter().map(f).collect::<Vec<_>>());
    Stages {
        sampling: m(|s| s.sampling_us),
        regulation: m(|s| s.regulation_us),
        refinement: m(|s| s.refinement_us),
        conversion: m(|s| s.conversion_us),
        feasibility: m(|s| s.feasibility_us),
        selection: m(|s| s.selection_us),
        polish: m(|s| s.polish_us),
    }
}

fn mode_name(mode: FeasibilityMode) -> &'static str {
    match mode {
        FeasibilityMode::All => "all",
        FeasibilityMode::CheapestFirst => "cheapest_first",
    }
}

fn config(method: Method, level: u32, mode: FeasibilityMode) -> PlannerConfig {
    let mut c = PlannerConfig::at_density(method, level);
    c.feasibility_mode = mode;
    c
}

fn row(
    method: Method,
    mode: FeasibilityMode,
    level: u32,
    threads: usize,
    mut ms: Vec<f64>,
    stages: &[StageTiming],
    counts: &[usize],
) -> Row {
    let cand = counts.iter().sum::<usize>() as f64 / counts.len().max(1) as f64;
    let check: Vec<f64> = stages
        .iter()
        .map(|s| s.sampling_us + s.conversion_us + s.feasibility_us)
        .collect();
    let mut check = check;
    let check_med = median(&mut check);
    let med = median(&mut ms);
    Row {
        method: method.name(),
        feasibility_mode: mode_name(mode),
        level,
        threads,
        candidates_per_cycle: cand,
        cycles: ms.len(),
        cycle_ms_median: med,
        cycle_ms_p95: quantile(&mut ms, 0.95),
        cycle_ms_min: quantile(&mut ms, 0.0),
        cycle_ms_max: quantile(&mut ms, 1.0),
        parallelism: if threads == 1 { "none" } else { "intra_cycle" },
        candidates_per_s: cand / (med * 1e-3),
        check_candidates_per_s: cand / (check_med * 1e-6),
        stages_us_median: stage_medians(stages),
    }
}

/// Criterion medians from `target/criterion/**/new/estimates.json`.
fn criterion_medians(dir: &Path) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.ends_with("new/estimates.json") {
                let id = p
                    .parent()
                    .and_then(Path::parent)
                    .and_then(|q| q.strip_prefix(dir).ok())
                    .map(|q| q.display().to_string())
                    .unwrap_or_default();
                let v: Option<f64> = std::fs::read_to_string(&p)
                    .ok()
                    .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok())
                    .and_then(|j| j["median"]["point_estimate"].as_f64());
                if let Some(v) = v {
                    out.push((id, v));
                }
            }
        }
    }
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    format!(
        "{cpu}, {} logical cores",
        std::thread::available_parallelism().map_or(1, usize::from)
    )
}

/// Runs the task.
pub fn run(args: &Args, root: &Path) -> Result<()> {
    let (crowd_stride, crowd_reps) = if args.quick { (10, 2) } else { (4, 5) };
    if args.crowd_only {
        let crowd = crowd_rows(root, crowd_stride, crowd_reps)?;
        let time_budget = budget_runs(root, &crowd)?;
        let report = Report {
            machine: machine(),
            scenario: SCENARIO,
            reps: crowd_reps,
            states: Vec::new(),
            sweep: Vec::new(),
            near_obstacles: Vec::new(),
            screening: Vec::new(),
            criterion_ns_median: Vec::new(),
            peer: serde_json::Value::Null,
            crowd,
            time_budget,
        };
        return write_report(args, &report);
    }
    if !args.no_criterion {
        let mut cmd = std::process::Command::new(env!("CARGO"));
        cmd.current_dir(root)
            // only the bench targets: libtest (the libraries' and test
            // binaries' harness) refuses criterion's `--quick`
            .args(["bench", "--workspace", "--locked", "--bench", "*", "--"]);
        if args.quick {
            cmd.arg("--quick");
        }
        let status = cmd.status().context("running cargo bench")?;
        anyhow::ensure!(status.success(), "cargo bench failed: {status}");
    }
    let sc = amble::scenario::load(root.join(SCENARIO))?;
    let (reps, stride, levels): (usize, usize, &[u32]) = if args.quick {
        (2, 20, &[1, 2, 4])
    } else {
        (5, 7, &[0, 1, 2, 3, 4])
    };
    let mut sweep = Vec::new();
    let mut near_obstacles = Vec::new();
    let mut states = Vec::new();
    for method in [Method::Baseline, Method::Proposed] {
        let cases = record(&sc, method)?;
        let picked: Vec<&Case> = cases.iter().step_by(stride).collect();
        states = picked.iter().map(|c| c.step).collect();
        for mode in [FeasibilityMode::All, FeasibilityMode::CheapestFirst] {
            for &level in levels {
                let cfg = config(method, level, mode);
                let (ms, stages, counts) = time_cases(&sc, &cfg, &picked, reps)?;
                let r = row(method, mode, level, 1, ms, &stages, &counts);
                print_row(&r);
                sweep.push(r);
            }
        }
        // every core, the largest level: independent planners, one per
        // thread, over the same states (throughput, not one cycle's latency)
        let level = *levels.last().unwrap_or(&2);
        let mode = FeasibilityMode::CheapestFirst;
        let cfg = config(method, level, mode);
        let threads = rayon::current_num_threads();
        let wall = Instant::now();
        let parts: Vec<_> = picked
            .par_chunks(picked.len().div_ceil(threads).max(1))
            .map(|chunk| time_cases(&sc, &cfg, chunk, reps))
            .collect::<Result<_>>()?;
        let elapsed = wall.elapsed().as_secs_f64();
        let (mut ms, mut stages, mut counts) = (Vec::new(), Vec::new(), Vec::new());
        for (a, b, c) in parts {
            ms.extend(a);
            stages.extend(b);
            counts.extend(c);
        }
        let mut r = row(method, mode, level, threads, ms, &stages, &counts);
        // measured throughput over the wall clock (warm-up cycles included)
        let cycles = (picked.len() * (reps + 1)) as f64;
        r.candidates_per_s = r.candidates_per_cycle * cycles / elapsed;
        r.parallelism = "independent_planners";
        print_row(&r);
        sweep.push(r);
        // every core, the largest level, one planner: PlannerConfig::threads
        // (its feasibility checks and refinement on a pool), both modes
        for mode in [FeasibilityMode::All, FeasibilityMode::CheapestFirst] {
            let mut cfg = config(method, level, mode);
            cfg.threads = threads;
            let (ms, stages, counts) = time_cases(&sc, &cfg, &picked, reps)?;
            let r = row(method, mode, level, threads, ms, &stages, &counts);
            print_row(&r);
            sweep.push(r);
        }

        // free road vs the junction: the state with the fewest obstacles
        // within 15 m (earliest on ties) and the one nearest to the middle
        // of the junction, the sharpest point of the route's reference path
        let free = cases
            .iter()
            .min_by(|a, b| a.near.cmp(&b.near).then(a.step.cmp(&b.step)))
            .context("no cycles recorded")?;
        let path = &sc.world.reference;
        let s_turn = (0..=2000)
            .map(|i| path.length() * f64::from(i) / 2000.0)
            .max_by(|a, b| {
                path.eval(*a)
                    .kappa
                    .abs()
                    .total_cmp(&path.eval(*b).kappa.abs())
            })
            .unwrap_or(0.0);
        let s_of = |c: &Case| c.state.frenet.map_or(f64::INFINITY, |p| p.s);
        let junction = cases
            .iter()
            .min_by(|a, b| {
                (s_of(a) - s_turn)
                    .abs()
                    .total_cmp(&(s_of(b) - s_turn).abs())
            })
            .unwrap_or(free);
        let busiest = cases
            .iter()
            .max_by(|a, b| a.near.cmp(&b.near).then(b.step.cmp(&a.step)))
            .unwrap_or(free);
        let reps_near = if args.quick { 10 } else { 40 };
        for mode in [FeasibilityMode::All, FeasibilityMode::CheapestFirst] {
            let cfg = config(method, 2, mode);
            let (mut f, _, _) = time_cases(&sc, &cfg, &[free], reps_near)?;
            let (mut j, _, _) = time_cases(&sc, &cfg, &[junction], reps_near)?;
            let (mut b, _, _) = time_cases(&sc, &cfg, &[busiest], reps_near)?;
            let (fm, jm, bm) = (median(&mut f), median(&mut j), median(&mut b));
            eprintln!(
                "{:>8} ({}): free road (step {}) {fm:.3} ms, junction (step {}, {} obstacles within 15 m) {jm:.3} ms: {:.2}x",
                method.name(),
                mode_name(mode),
                free.step,
                junction.step,
                junction.near,
                jm / fm
            );
            near_obstacles.push(NearObstacles {
                method: method.name(),
                feasibility_mode: mode_name(mode),
                free_step: free.step,
                free_obstacles_within_15m: free.near,
                free_ms_median: fm,
                junction_step: junction.step,
                junction_obstacles_within_15m: junction.near,
                junction_ms_median: jm,
                ratio: jm / fm,
                busiest_step: busiest.step,
                busiest_obstacles_within_15m: busiest.near,
                busiest_ms_median: bm,
                busiest_ratio: bm / fm,
            });
            eprintln!(
                "{:>8} ({}): busiest (step {}, {} obstacles within 15 m) {bm:.3} ms: {:.2}x free road",
                method.name(),
                mode_name(mode),
                busiest.step,
                busiest.near,
                bm / fm
            );
        }
    }
    let screening = screening(&sc, if args.quick { 3 } else { 1 })?;
    let crowd = crowd_rows(root, crowd_stride, crowd_reps)?;
    let time_budget = budget_runs(root, &crowd)?;
    let peer = std::fs::read_to_string(root.join("docs/peer_bench.json"))
        .ok()
        .and_then(|s| serde_json::from_str(&s).ok())
        .unwrap_or(serde_json::Value::Null);
    let report = Report {
        machine: machine(),
        scenario: SCENARIO,
        reps,
        states,
        sweep,
        near_obstacles,
        screening,
        criterion_ns_median: criterion_medians(&root.join("target/criterion")),
        peer,
        crowd,
        time_budget,
    };
    write_report(args, &report)
}

/// Writes `bench.json` and `bench.md` beside it.
fn write_report(args: &Args, report: &Report) -> Result<()> {
    if let Some(dir) = args.out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&args.out, serde_json::to_string_pretty(report)?)
        .with_context(|| format!("writing {}", args.out.display()))?;
    let md = args.out.with_extension("md");
    std::fs::write(&md, markdown(report)).with_context(|| format!("writing {}", md.display()))?;
    eprintln!("wrote {} and {}", args.out.display(), md.display());
    Ok(())
}

/// The tables of `report` in Markdown (written next to bench.json, quoted
/// by docs/PERFORMANCE.md).
fn markdown(r: &Report) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<!-- written by `cargo xtask bench`; do not edit -->\n\nMachine: {}.\n",
        r.machine
    );
    if r.sweep.is_empty() {
        s.push_str("The sweep was not run (`--crowd-only`).\n");
    } else {
        let _ = writeln!(
            s,
            "Scenario `{}`, {} recorded closed-loop states (steps {:?}), each timed {} times after a warm-up cycle.\n",
            r.scenario,
            r.states.len(),
            r.states,
            r.reps
        );

        s.push_str("| method | checks | level | threads | parallelism | candidates | median ms | p95 ms | min–max ms | candidates/s | check candidates/s | sampling | regulation | refinement | conversion | feasibility | selection | polish |\n");
        s.push_str(
            "|---|---|---:|---:|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for row in &r.sweep {
            let st = &row.stages_us_median;
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {:.0} | {:.3} | {:.3} | {:.3}–{:.3} | {:.2e} | {:.2e} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} |",
                row.method,
                row.feasibility_mode,
                row.level,
                row.threads,
                row.parallelism,
                row.candidates_per_cycle,
                row.cycle_ms_median,
                row.cycle_ms_p95,
                row.cycle_ms_min,
                row.cycle_ms_max,
                row.candidates_per_s,
                row.check_candidates_per_s,
                st.sampling,
                st.regulation,
                st.refinement,
                st.conversion,
                st.feasibility,
                st.selection,
                st.polish
            );
        }
        s.push_str("\nStage columns: medians in µs. \"check candidates/s\": candidates over the median of sampling + conversion + feasibility.\n\n");
        s.push_str("| method | checks | level | free-road step (obstacles within 15 m) | free ms | junction step (obstacles) | junction ms | junction / free | busiest step (obstacles) | busiest ms | busiest / free |\n|---|---|---:|---|---:|---|---:|---:|---|---:|---:|\n");
        for n in &r.near_obstacles {
            let _ = writeln!(
                s,
                "| {} | {} | 2 | {} ({}) | {:.3} | {} ({}) | {:.3} | {:.2} | {} ({}) | {:.3} | {:.2} |",
                n.method,
                n.feasibility_mode,
                n.free_step,
                n.free_obstacles_within_15m,
                n.free_ms_median,
                n.junction_step,
                n.junction_obstacles_within_15m,
                n.junction_ms_median,
                n.ratio,
                n.busiest_step,
                n.busiest_obstacles_within_15m,
                n.busiest_ms_median,
                n.busiest_ratio
            );
        }
    }
    if !r.screening.is_empty() {
        s.push_str("\n| refine_best | relinearise_best | states | winner differs | fraction | cycle ms | refinement µs |\n|---:|---:|---:|---:|---:|---:|---:|\n");
        for x in &r.screening {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {:.3} | {:.3} | {:.0} |",
                x.refine_best,
                x.relinearise_best,
                x.states,
                x.winner_differs,
                x.winner_differs_fraction,
                x.cycle_ms_median,
                x.refinement_us_median
            );
        }
    }
    if !r.crowd.is_empty() {
        s.push_str("\nCrowd walkways (walker, default configuration, one thread): recorded closed-loop states, each timed cycle after a warm-up cycle of its state, in passes over the states.\n\n| method | scenario | agents | agents within 15 m (median) | cycles | median ms | p99 ms | p99 / median | p99 / median of the states' medians | median / free walkway |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
        for c in &r.crowd {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.0} | {} | {:.3} | {:.3} | {:.2} | {:.2} | {:.2} |",
                c.method,
                c.scenario,
                c.agents,
                c.agents_within_15m_median,
                c.cycles,
                c.cycle_ms_median,
                c.cycle_ms_p99,
                c.p99_over_median,
                c.state_p99_over_median,
                c.ratio_to_free
            );
        }
    }
    if !r.time_budget.is_empty() {
        s.push_str("\nTime budget (closed loop, budget = half the method's median on the crowd above): cycle wall time.\n\n| method | scenario | budget ms | cycles | cut | emergency | median ms | p90 ms | p99 ms | max ms | within budget + 0.5 ms | goal | collision |\n|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|\n");
        for b in &r.time_budget {
            let _ = writeln!(
                s,
                "| {} | {} | {:.3} | {} | {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {} of {} | {} | {} |",
                b.method,
                b.scenario,
                b.budget_ms,
                b.cycles,
                b.cut,
                b.emergency,
                b.cycle_ms_median,
                b.cycle_ms_p90,
                b.cycle_ms_p99,
                b.cycle_ms_max,
                b.within_budget_plus_half_ms,
                b.cycles,
                b.goal_reached,
                match (b.collision, b.collision_at_rest) {
                    (false, _) => "no",
                    (true, true) => "at rest",
                    (true, false) => "in motion",
                }
            );
        }
    }
    if !r.criterion_ns_median.is_empty() {
        s.push_str("\n| criterion bench | median |\n|---|---:|\n");
        for (id, ns) in &r.criterion_ns_median {
            let _ = writeln!(s, "| `{id}` | {} |", human_ns(*ns));
        }
    }
    s
}

fn human_ns(ns: f64) -> String {
    if ns >= 1e6 {
        format!("{:.3} ms", ns * 1e-6)
    } else if ns >= 1e3 {
        format!("{:.2} µs", ns * 1e-3)
    } else {
        format!("{ns:.1} ns")
    }
}

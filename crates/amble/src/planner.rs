//! The planning cycle (ALGORITHM.md §0): sample, (regulate), (refine),
//! convert, check, cost, select, (polish); emergency stop when nothing is
//! feasible. Each stage is a method of [`Planner`]; the algorithms they
//! call live in the layer crates (costs, selection and the emergency stop
//! in `amble-select`).

use std::time::Instant;

use amble_device::{DeviceKind, DeviceModel};
use amble_feasibility::{Checker, FeasibilityReport, ReasonSet};
use amble_path::CartesianState;
use amble_sampling::{
    BaselineInputs, CandidateBatch, CandidateSpec, FrenetStart, LateralMode, Terminal,
    TerminalScratch, baseline_terminals_into,
};
use amble_select::{
    Checked, CostContext, CostTerms, EmergencyStop, Lazy, PredictionField, Ranking, StopInput,
    budgeted_selection, cheapest_feasible, cost_every, mark_all_beyond, task, write_row,
};
use amble_world::{StopProfile, Task, World};
use rayon::prelude::*;

use crate::config::{FeasibilityMode, LateralRange, Method, PlannerConfig};
use crate::error::{PlanError, PlannerError};
use crate::plan::{
    CandidateRecord, Plan, PlanStatus, PlanningState, PolishRecord, StageTiming, TrajectoryPoint,
};

/// A planner for one device: reusable buffers, so a cycle allocates
/// nothing once warmed up (apart from the returned plan in [`plan`](Self::plan);
/// [`plan_into`](Self::plan_into) reuses it too).
pub struct Planner {
    config: PlannerConfig,
    device: DeviceModel,
    checker: Checker,
    batch: CandidateBatch,
    scratch: CandidateBatch,
    specs: Vec<CandidateSpec>,
    report: FeasibilityReport,
    scratch_report: FeasibilityReport,
    /// The refined set, kept aside while [`Self::second_look`] tries the
    /// unrefined one (reserved as the cycle's own buffers are).
    kept: KeptSet,
    prediction: PredictionField,
    /// The candidates' swept region of this cycle (the prediction cost's
    /// broad phase).
    swept: amble_feasibility::SweptRegion,
    costs: Vec<CostTerms>,
    r_ep: Vec<f64>,
    sampled_end: Vec<[f64; 2]>,
    terminals: Vec<Terminal>,
    terminal_scratch: TerminalScratch,
    /// Per candidate: checked for feasibility in this cycle.
    checked: Vec<bool>,
    /// Candidate indices by ascending cost ([`FeasibilityMode::CheapestFirst`]).
    order: Vec<usize>,
    /// Terminal times of the baseline's stopping candidates.
    stop_times: Vec<f64>,
    /// Most candidates a cycle can have (the per-candidate buffers, and each
    /// plan's, are reserved to it, so no cycle grows them).
    capacity: usize,
    momentum: crate::proposed::Proposed,
    /// The emergency stop's buffers.
    emergency: EmergencyStop,
    /// Last measured wall time of the refinement and of the polish, s
    /// (what [`PlannerConfig::time_budget`] expects them to take again).
    last_refinement_s: Option<f64>,
    last_polish_s: Option<f64>,
    last_conversion_s: f64,
    /// Polish records a cycle without a polish took from the caller's
    /// plan ([`Self::stash_polish`]).
    spare_polish: Vec<PolishRecord>,
    /// The pool of [`PlannerConfig::threads`] (`None`: one thread, the
    /// caller's).
    pool: Option<rayon::ThreadPool>,
}

impl std::fmt::Debug for Planner {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Planner")
            .field("method", &self.config.method)
            .field("device", &self.device.name)
            .finish_non_exhaustive()
    }
}

/// Bounds of [`Planner::plan_into`]'s range check: positions and arc
/// lengths (m, as the scenario readers), time (s), speeds (m/s),
/// accelerations (m/s²), angles, curvatures and slopes (rad, 1/m, 1).
const MAX_POSITION: f64 = 1e7;
const MAX_TIME: f64 = 1e9;
const MAX_SPEED: f64 = 1e3;
const MAX_ACCEL: f64 = 1e4;
const MAX_GEOMETRY: f64 = 1e6;

/// Each field finite (else [`PlanError::NonFiniteState`]), then within its
/// bound (else [`PlanError::StateOutOfRange`]).
fn finite(fields: &[(&'static str, f64, f64)]) -> Result<(), PlanError> {
    for &(field, value, _) in fields {
        if !value.is_finite() {
            return Err(PlanError::NonFiniteState { field, value });
        }
    }
    for &(field, value, max) in fields {
        if value.abs() > max {
            return Err(PlanError::StateOutOfRange { field, value, max });
        }
    }
    Ok(())
}

impl Planner {
    /// Builds a planner; every setting is checked here, once.
    ///
    /// # Errors
    /// [`PlannerError`] naming the invalid setting.
    pub fn new(config: PlannerConfig, device: DeviceModel) -> Result<Self, PlannerError> {
        config.validate("<config>")?;
        config.sampling.validate()?;
        device.validate()?;
        let mut feasibility = config.feasibility;
        if config.feasibility_mode == FeasibilityMode::CheapestFirst || config.time_budget.is_some()
        {
            // only pass or fail matters: stop a candidate at its first failure
            feasibility.count_all_reasons = false;
        }
        let checker = Checker::new(feasibility, &device)?;
        let momentum = crate::proposed::Proposed::new(&config, &device)?;
        let capacity = config.max_candidates();
        let samples = config.sampling.grid().samples();
        // the cycle's own set, and the one kept aside by the second look
        let KeptSet {
            batch,
            report,
            costs,
            checked,
        } = KeptSet::with_capacity(capacity, samples);
        let pool = if config.threads == 1 {
            None
        } else {
            let threads = config.threads;
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .thread_name(|i| format!("amble-planner-{i}"))
                .build()
                .map_err(|source| PlannerError::Threads { threads, source })?;
            Some(pool)
        };
        let mut planner = Self {
            pool,
            terminals: Vec::with_capacity(capacity),
            terminal_scratch: TerminalScratch::default(),
            checked,
            order: Vec::with_capacity(capacity),
            stop_times: Vec::with_capacity(config.sampling.terminal_times().len()),
            capacity,
            checker,
            batch,
            scratch: CandidateBatch::default(),
            specs: Vec::with_capacity(capacity),
            report,
            scratch_report: FeasibilityReport::default(),
            kept: KeptSet::with_capacity(capacity, samples),
            prediction: PredictionField::default(),
            swept: amble_feasibility::SweptRegion::default(),
            costs,
            r_ep: Vec::with_capacity(capacity),
            sampled_end: Vec::with_capacity(capacity),
            momentum,
            emergency: EmergencyStop::with_samples(samples),
            last_refinement_s: None,
            last_polish_s: None,
            last_conversion_s: 0.0,
            spare_polish: Vec::with_capacity(2),
            config,
            device,
        };
        planner.calibrate();
        Ok(planner)
    }

    /// Under a time budget, one cycle without it on an empty straight
    /// walkway at the device's top speed, run by [`Self::new`]: it measures
    /// the refinement, conversion and polish whose last times the budget's
    /// checks read, so that the first real cycle does not take a stage of
    /// unknown cost as fitting. Near agents a stage costs more than here
    /// (the proposed refinement ≈ 1.5 × on a 50-pedestrian plaza,
    /// `docs/PERFORMANCE.md`); every later cycle reads its own last times.
    fn calibrate(&mut self) {
        let Some(budget) = self.config.time_budget.take() else {
            return;
        };
        let v = self.device.limits.v_max;
        let length = 50.0 + 3.0 * v * self.config.sampling.horizon;
        let world = amble_world::WorldBuilder::new(vec![[0.0, 0.0], [length, 0.0]])
            .constant_widths(2.0, 2.0)
            .name("calibration")
            .build();
        if let Ok(world) = world {
            let state = PlanningState {
                t: 0.0,
                cartesian: CartesianState {
                    x: 1.0,
                    v,
                    ..CartesianState::default()
                },
                frenet: None,
                desired_speed: v,
                stop_at: None,
                goal: None,
            };
            // a cycle's outcome is never an error on this world; the times
            // are what is kept
            let _ = self.plan_into(&state, &world, None, &mut Plan::default());
        }
        // only its times are kept: not an evasive candidate it kept for
        // its own t0, which a first real cycle at the same t0 would read
        self.emergency = EmergencyStop::with_samples(self.config.sampling.grid().samples());
        self.config.time_budget = Some(budget);
    }

    /// Threads a cycle runs on: 1, or the size of the planner's pool
    /// ([`PlannerConfig::threads`], with 0 resolved to the core count).
    #[must_use]
    pub fn threads(&self) -> usize {
        self.pool
            .as_ref()
            .map_or(1, rayon::ThreadPool::current_num_threads)
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// The device.
    #[must_use]
    pub fn device(&self) -> &DeviceModel {
        &self.device
    }

    /// The Frenet + Cartesian point of a measured state (both lateral
    /// forms), jerks 0.
    ///
    /// # Errors
    /// Non-finite state, or a state the path's frame cannot express.
    pub fn initial_point(
        &self,
        c: &CartesianState,
        t: f64,
        world: &World,
    ) -> Result<TrajectoryPoint, amble_path::Error> {
        let path = &world.reference;
        let f = path.to_frenet(c, None)?;
        let (d_p, d_pp) = match path.to_frenet_low_speed(c, Some(f.s)) {
            Ok(l) => (l.d_p, l.d_pp),
            Err(_) => (0.0, 0.0),
        };
        Ok(TrajectoryPoint {
            t,
            s: f.s,
            s_d: f.s_d,
            s_dd: f.s_dd,
            s_ddd: 0.0,
            d: f.d,
            d_d: f.d_d,
            d_dd: f.d_dd,
            d_ddd: 0.0,
            d_p,
            d_pp,
            x: c.x,
            y: c.y,
            theta: c.theta,
            kappa: c.kappa,
            v: c.v,
            a: c.a,
        })
    }

    /// Desired speed at a state for `task` under the configured rule
    /// ([`task::desired_speed`], [`task::DesiredSpeedRule`]):
    /// the device's pace, arriving inside the goal's windows (or the
    /// peer's rule). Always within `[0, v_max]`.
    #[must_use]
    pub fn desired_speed(&self, task: &Task, state: &TrajectoryPoint, t: f64) -> f64 {
        task::desired_speed(
            self.config.task.desired_speed,
            &self.device,
            task,
            state.s,
            state.v,
            t,
        )
    }

    /// Where `task` asks the device to come to rest
    /// ([`PlanningState::stop_at`]).
    #[must_use]
    pub fn stop_at(&self, task: &Task) -> Option<f64> {
        task::stop_at(task)
    }

    /// Where `task`'s destination lies across `world`'s path
    /// ([`PlanningState::goal`], [`task::goal_window`]).
    #[must_use]
    pub fn goal_window(&self, task: &Task, world: &World) -> Option<task::GoalWindow> {
        task::goal_window(task, world)
    }

    /// Footprint–obstacle distance at a state and the obstacle that sets
    /// it ([`amble_feasibility::nearest_obstacle`]; the obstacle touched
    /// at a collision).
    #[must_use]
    pub fn nearest_obstacle(
        &self,
        world: &World,
        p: &TrajectoryPoint,
        t: f64,
    ) -> amble_feasibility::Nearest {
        amble_feasibility::nearest_obstacle(
            world,
            &self.device.footprint,
            amble_world::Pose {
                x: p.x,
                y: p.y,
                theta: p.theta,
            },
            t,
        )
    }

    /// Footprint–obstacle distance at a state (m; ∞ without obstacles).
    #[must_use]
    pub fn clearance(&self, world: &World, p: &TrajectoryPoint, t: f64) -> f64 {
        amble_feasibility::clearance(
            world,
            &self.device.footprint,
            amble_world::Pose {
                x: p.x,
                y: p.y,
                theta: p.theta,
            },
            t,
        )
    }

    /// One planning cycle; see [`plan_into`](Self::plan_into).
    ///
    /// # Errors
    /// As [`plan_into`](Self::plan_into).
    pub fn plan(
        &mut self,
        state: &PlanningState,
        world: &World,
        previous: Option<&Plan>,
    ) -> Result<Plan, PlanError> {
        let mut out = Plan::default();
        self.plan_into(state, world, previous, &mut out)?;
        Ok(out)
    }

    /// One planning cycle written into `out` (its buffers are reused), in
    /// the stages of ALGORITHM.md §0: the start point, the terminal set and
    /// polynomials, the refinement, the conversion, the checks, the costs
    /// and selection (with the proposed method's fallback to its unrefined
    /// set), and the winner's polish or the emergency stop.
    ///
    /// # Errors
    /// [`PlanError::NonFiniteState`] for a NaN/inf input,
    /// [`PlanError::StateOutOfRange`] for a field beyond its bound
    /// (positions and `s`, `d` 10⁷ m; `t` 10⁹ s; speeds 10³ m/s;
    /// accelerations 10⁴ m/s²; `theta`, `kappa`, `d_p`, `d_pp` 10⁶),
    /// [`PlanError::OffPath`] when the state has no Frenet coordinates (on
    /// the far side of a tight curve's centre) and
    /// [`PlanError::HeadingReversed`] when, without a Frenet point, it faces
    /// away from the path. Everything the cycle finds
    /// is an outcome in `out.status`, never an error.
    pub fn plan_into(
        &mut self,
        state: &PlanningState,
        world: &World,
        previous: Option<&Plan>,
        out: &mut Plan,
    ) -> Result<(), PlanError> {
        let t_start = Instant::now();
        let p0 = self.start_point(state, world)?;
        let mut cycle = self.begin(t_start, &p0, state, world);
        self.candidates(&mut cycle, state, world, previous);
        let refined = self.refine(&mut cycle, state, world, previous);
        let t = Instant::now();
        // under a budget, at most half the time left: the rows past it are
        // flagged unconverted, never checked nor chosen
        let half = cycle
            .deadline
            .map(|d| t + d.saturating_duration_since(t) / 2);
        let done = amble_sampling::to_cartesian_until(&mut self.batch, &world.reference, half);
        cycle.budget_cut |= done < self.batch.len();
        let elapsed = t.elapsed().as_secs_f64();
        cycle.timing.conversion_us = elapsed * 1e6;
        // what the whole batch would have taken: a conversion cut short by
        // the budget must not make the next cycle's refinement look as if
        // it fitted (a smaller guess, a shorter conversion, a smaller guess)
        self.last_conversion_s = elapsed * self.batch.len().max(1) as f64 / done.max(1) as f64;
        self.check(&mut cycle, state, world);
        let mut best = self.select(&mut cycle, state, world);
        // every candidate failed: keep the one that collides latest, for a
        // stop that collides sooner (before the fallback refills the batch;
        // not under a time budget, like the fallback)
        if best.is_none() && cycle.deadline.is_none() {
            let set = Checked::new(&self.batch, &self.report, &self.costs);
            let (end, t0) = (cycle.hard_end, state.t);
            self.emergency
                .keep_evasion(&self.checker, set, world, end, t0);
        }
        // a refinement must not leave the device in emergency, nor pass its
        // destination by, when its regulated set as sampled holds a feasible
        // plan (a slower or sideways one; one into the goal)
        let (choice, fallback) = self.second_look(&mut cycle, state, world, best);
        best = choice;
        out.fallback = fallback;
        self.write_records(&cycle, state, out);
        out.evasive = false;
        let previous_polish = out.polish.take();
        out.r_ep = None;
        match best {
            Some((i, _)) => {
                let winner = Winner {
                    i,
                    refined,
                    previous_polish,
                };
                self.finish_selected(&mut cycle, winner, state, world, out);
            }
            None => {
                self.stash_polish(previous_polish);
                out.status = PlanStatus::Emergency;
                out.selected = None;
                out.cost = CostTerms::default();
                let input = StopInput {
                    start: &cycle.start,
                    mode: cycle.mode,
                    sampling: &self.config.sampling,
                    limits: &self.device.limits,
                    hard_end: cycle.hard_end,
                    t0: state.t,
                };
                out.evasive =
                    self.emergency
                        .plan(&input, &self.checker, world, &mut out.trajectory);
            }
        }
        cycle.timing.total_us = t_start.elapsed().as_secs_f64() * 1e6;
        out.timing = cycle.timing;
        out.budget_cut = cycle.budget_cut;
        Ok(())
    }

    /// The cycle's start point: the state's Frenet point if given, else
    /// the measured state projected onto the path; every field checked
    /// (see [`plan_into`](Self::plan_into)).
    fn start_point(
        &self,
        state: &PlanningState,
        world: &World,
    ) -> Result<TrajectoryPoint, PlanError> {
        let c = &state.cartesian;
        finite(&[
            ("t", state.t, MAX_TIME),
            ("x", c.x, MAX_POSITION),
            ("y", c.y, MAX_POSITION),
            ("theta", c.theta, MAX_GEOMETRY),
            ("kappa", c.kappa, MAX_GEOMETRY),
            ("v", c.v, MAX_SPEED),
            ("a", c.a, MAX_ACCEL),
            ("desired_speed", state.desired_speed, MAX_SPEED),
        ])?;
        match state.frenet {
            Some(p) => {
                finite(&[
                    ("s", p.s, MAX_POSITION),
                    ("s_d", p.s_d, MAX_SPEED),
                    ("s_dd", p.s_dd, MAX_ACCEL),
                    ("d", p.d, MAX_POSITION),
                    ("d_d", p.d_d, MAX_SPEED),
                    ("d_dd", p.d_dd, MAX_ACCEL),
                    ("d_p", p.d_p, MAX_GEOMETRY),
                    ("d_pp", p.d_pp, MAX_GEOMETRY),
                ])?;
                Ok(p)
            }
            None => {
                let p = self.initial_point(c, state.t, world)?;
                let dth = amble_path::wrap_angle(c.theta - world.reference.eval(p.s).theta);
                if dth.cos() <= 0.0 {
                    return Err(PlanError::HeadingReversed {
                        s: p.s,
                        delta_deg: dth.to_degrees(),
                    });
                }
                Ok(p)
            }
        }
    }

    /// What every stage of the cycle from `p0` shares: the sampler's start
    /// (moving forward only), the lateral form, the speed limit, the
    /// deadline of the time budget, the route's hard end and the task's
    /// stop.
    fn begin(
        &self,
        t_start: Instant,
        p0: &TrajectoryPoint,
        state: &PlanningState,
        world: &World,
    ) -> Cycle {
        let start = FrenetStart {
            s: p0.s,
            s_d: p0.s_d.max(0.0),
            s_dd: p0.s_dd,
            d: p0.d,
            d_d: p0.d_d,
            d_dd: p0.d_dd,
            d_p: p0.d_p,
            d_pp: p0.d_pp,
        };
        let cfg = &self.config;
        let v_limit = world.speed_limit.map_or(self.device.limits.v_max, |l| {
            l.min(self.device.limits.v_max)
        });
        let deadline = cfg
            .time_budget
            .map(|b| t_start + std::time::Duration::from_secs_f64(b));
        let hard_end = task::hard_end(world, &self.device, cfg.feasibility.safety_margin);
        let stop = task::stop_profile(
            &cfg.task,
            &self.device,
            state.stop_at,
            hard_end,
            start.s,
            v_limit,
            cfg.sampling.horizon,
        );
        Cycle {
            mode: cfg.sampling.lateral_mode(start.s_d),
            start,
            v_limit,
            check_all: cfg.feasibility_mode == FeasibilityMode::All && deadline.is_none(),
            deadline,
            hard_end,
            stop,
            timing: StageTiming::default(),
            budget_cut: false,
            dropped: 0,
        }
    }

    /// Stages 1–2: the terminal set (regulated, or the baseline's grid
    /// with its stopping candidates) into `specs` and `r_ep`, the
    /// polynomials on the grid into `batch`, and each candidate's sampled
    /// endpoint `(s, d)` at its own terminal time, before any refinement
    /// (METRICS.md endpoint_nn).
    fn candidates(
        &mut self,
        cycle: &mut Cycle,
        state: &PlanningState,
        world: &World,
        previous: Option<&Plan>,
    ) {
        let t = Instant::now();
        self.specs.clear();
        self.r_ep.clear();
        let cfg = &self.config;
        if cfg.method.regulates() {
            let tr = Instant::now();
            cycle.dropped = self.momentum.regulate(
                &cycle.start,
                previous,
                state,
                world,
                &self.device,
                cfg,
                cycle.v_limit,
                cycle.stop,
                &mut self.specs,
                &mut self.r_ep,
            );
            cycle.timing.regulation_us = tr.elapsed().as_secs_f64() * 1e6;
        } else {
            self.baseline_terminals(cycle, &state.cartesian, world);
        }
        let grid = self.config.sampling.grid();
        let filled =
            amble_sampling::fill(&mut self.batch, grid, &cycle.start, &self.specs, cycle.mode)
                .is_ok();
        if !filled {
            self.batch.clear();
        }
        self.sampled_end.clear();
        for i in 0..self.batch.len() {
            let k = self.batch.row(i).start + self.batch.meta[i].valid_samples.saturating_sub(1);
            self.sampled_end.push([self.batch.s[k], self.batch.d[k]]);
        }
        cycle.timing.sampling_us = t.elapsed().as_secs_f64() * 1e6 - cycle.timing.regulation_us;
    }

    /// The baseline's terminal grid over its lateral range, and its
    /// stopping candidates while a stop is within reach.
    fn baseline_terminals(&mut self, cycle: &Cycle, c: &CartesianState, world: &World) {
        let cfg = &self.config;
        let start = &cycle.start;
        let (d_min, d_max) = self.lateral_range(world, start.s);
        let mut scfg = cfg.sampling;
        scfg.d_min = d_min;
        scfg.d_max = d_max;
        let inputs = BaselineInputs {
            speed: c.v.max(0.0),
            s_d0: start.s_d,
            d0: start.d,
            v_limit: cycle.v_limit,
            a_max: self.device.limits.a_max,
        };
        if baseline_terminals_into(
            &scfg,
            &inputs,
            &mut self.terminal_scratch,
            &mut self.terminals,
        )
        .is_ok()
        {
            self.specs
                .extend(self.terminals.iter().copied().map(CandidateSpec::from));
        }
        if let (true, Some(stop)) = (cfg.task.stop_candidates, cycle.stop) {
            task::push_stop_candidates(
                &mut self.specs,
                &mut self.stop_times,
                &cfg.sampling,
                start,
                stop.s_stop,
                [start.d, 0.5 * (d_min + d_max)],
            );
        }
        self.r_ep.resize(self.specs.len(), 0.0);
    }

    /// Stage 3: the momentum-aware refinement of every candidate, batched
    /// (on the pool, if any); under a time budget only if its last
    /// measured time fits with the conversion after it and a quarter of
    /// the budget left for the selection. Returns whether the candidates
    /// carry a refined objective.
    fn refine(
        &mut self,
        cycle: &mut Cycle,
        state: &PlanningState,
        world: &World,
        previous: Option<&Plan>,
    ) -> bool {
        let cfg = &self.config;
        let refines = cfg.method.refines() && !self.batch.is_empty();
        let refine_fits = cycle.fits(
            self.last_refinement_s
                .map(|r| r + self.last_conversion_s + 0.25 * cfg.time_budget.unwrap_or(0.0)),
        );
        if refines && !refine_fits {
            cycle.budget_cut = true;
            self.momentum.skip_refinement();
        }
        if refines && refine_fits {
            let t = Instant::now();
            let start = &cycle.start;
            let mut refine = || {
                self.momentum.refine(
                    &mut self.batch,
                    start,
                    previous,
                    state,
                    world,
                    &self.device,
                    cfg,
                );
            };
            match &self.pool {
                Some(pool) => pool.install(refine),
                None => refine(),
            }
            cycle.timing.refinement_us = t.elapsed().as_secs_f64() * 1e6;
            self.last_refinement_s = Some(t.elapsed().as_secs_f64());
        }
        cfg.method.refines() && self.momentum.objective().is_some()
    }

    /// Stage 4, feasibility: every candidate (on the pool, if any), or
    /// (cheapest first, or under a time budget) only the placing of the
    /// obstacles here and the candidates during the selection.
    fn check(&mut self, cycle: &mut Cycle, state: &PlanningState, world: &World) {
        let t = Instant::now();
        let n = self.batch.len();
        let check_all = cycle.check_all;
        if check_all && self.pool.is_none() {
            self.checker
                .check(&self.batch, world, state.t, &mut self.report);
        } else {
            self.checker.prepare(&self.batch, world, state.t);
            self.report.clear();
            self.report.per_candidate.resize(n, ReasonSet::EMPTY);
            if let (true, Some(pool)) = (check_all, &self.pool) {
                // each candidate alone, in chunks across the pool: the same
                // rows as the sequential check
                let (checker, batch) = (&self.checker, &self.batch);
                let chunk = n.div_ceil(4 * pool.current_num_threads()).max(16);
                let report = &mut self.report;
                report.first_contact.resize(n, None);
                pool.install(|| {
                    let sets = report.per_candidate.par_chunks_mut(chunk);
                    let hits = report.first_contact.par_chunks_mut(chunk);
                    sets.zip(hits).enumerate().for_each(|(k, (sets, hits))| {
                        for (j, (set, hit)) in sets.iter_mut().zip(hits).enumerate() {
                            (*set, *hit) =
                                checker.check_candidate_with_contact(batch, world, k * chunk + j);
                        }
                    });
                });
                report.tally();
            }
        }
        self.checked.clear();
        self.checked.resize(n, check_all);
        if check_all {
            mark_all_beyond(&self.batch, &mut self.report, cycle.hard_end);
        }
        cycle.timing.feasibility_us = t.elapsed().as_secs_f64() * 1e6;
    }

    /// Stage 5: the prediction field, every candidate's cost, and the
    /// cheapest feasible candidate: among the checked ones, cheapest
    /// first, or under the time budget ([`budgeted_selection`]).
    fn select(
        &mut self,
        cycle: &mut Cycle,
        state: &PlanningState,
        world: &World,
    ) -> Option<(usize, f64)> {
        let t = Instant::now();
        self.build_prediction(state, world);
        let cfg = &self.config;
        let radius = self.device.bounding_radius();
        let objective = if cfg.method.refines() {
            self.momentum.objective()
        } else {
            None
        };
        let ranking = match (cfg.method, objective) {
            (Method::Proposed | Method::MomentumOnly, Some(j)) => Ranking::Refined(j),
            (Method::RegulationOnly, _) => Ranking::Regulated {
                lambda_ep: cfg.regulation.lambda_ep,
                r_ep: &self.r_ep,
            },
            _ => Ranking::Peer,
        };
        let ctx = CostContext {
            desired_speed: state.desired_speed,
            stop: cycle.stop.as_ref(),
            weights: &cfg.cost,
            ranking,
            goal: state.goal,
            t0: state.t,
        };
        // under a budget: the cost without the prediction term, a lower
        // bound of the total (`budgeted_selection` adds the term)
        let prediction = cycle
            .deadline
            .is_none()
            .then_some((&self.prediction, radius));
        let feasible = cycle.check_all.then_some(&self.report);
        let mut best = cost_every(&self.batch, &ctx, prediction, feasible, &mut self.costs);
        cycle.timing.selection_us = t.elapsed().as_secs_f64() * 1e6;
        if cycle.deadline.is_none() && cycle.check_all {
            return best;
        }
        let t = Instant::now();
        let lazy = Lazy {
            checker: &self.checker,
            batch: &self.batch,
            world,
            hard_end: cycle.hard_end,
            report: &mut self.report,
            checked: &mut self.checked,
            order: &mut self.order,
        };
        if let Some(deadline) = cycle.deadline {
            let field = (&self.prediction, radius);
            let (found, cut) =
                budgeted_selection(lazy, &mut self.costs, field, cfg.cost.prediction, deadline);
            best = found;
            cycle.budget_cut |= cut;
        } else {
            best = cheapest_feasible(lazy, &self.costs);
        }
        cycle.timing.feasibility_us += t.elapsed().as_secs_f64() * 1e6;
        best
    }

    /// The prediction field of this cycle's candidates (their swept region
    /// as its broad phase).
    fn build_prediction(&mut self, state: &PlanningState, world: &World) {
        let grid = self.config.sampling.grid();
        self.swept.build(&self.batch);
        self.prediction.build_near(
            world,
            state.t,
            grid.dt,
            grid.samples(),
            [state.cartesian.x, state.cartesian.y],
            &self.config.prediction,
            Some((&self.swept, self.device.bounding_radius())),
        );
    }

    /// A refining method's second look (the proposed method's, and the
    /// momentum-only ablation's) at its regulated set as sampled
    /// (chosen as the regulation-only method chooses), when the refinement
    /// left nothing feasible or its winner passes the destination by
    /// (`CostTerms::goal_miss` > 0): the refinement keeps consecutive plans
    /// alike, and near a deadline that can hold a car in the lane it
    /// borrowed to pass an obstacle until the goal's time window has closed
    /// (`DEU_Test-1_1_T-1`). The unrefined choice is taken when the refined
    /// set had none or when it misses the destination by less; otherwise
    /// the refined set is put back as it was. Returns the choice and
    /// whether it is the unrefined one. Not under a time budget: the second
    /// look is a whole cycle's sampling, conversion and checks.
    fn second_look(
        &mut self,
        cycle: &mut Cycle,
        state: &PlanningState,
        world: &World,
        best: Option<(usize, f64)>,
    ) -> (Option<(usize, f64)>, bool) {
        let refined_miss = best.map(|(i, _)| self.costs[i].goal_miss);
        if refined_miss.is_some_and(|m| m <= 0.0)
            || !self.config.method.refines()
            || self.specs.is_empty()
            || cycle.deadline.is_some()
        {
            return (best, false);
        }
        let t = Instant::now();
        if best.is_some() {
            self.swap_kept();
        }
        let unrefined = self.unrefined_fallback(cycle, state, world);
        let out = match (unrefined, refined_miss) {
            (Some(i), m) if m.is_none_or(|m| self.costs[i].goal_miss < m) => {
                (Some((i, self.costs[i].total)), true)
            }
            (_, Some(_)) => {
                self.swap_kept();
                (best, false)
            }
            (_, None) => (None, false),
        };
        // as before the second look for the goal: counted with the checks
        cycle.timing.feasibility_us += t.elapsed().as_secs_f64() * 1e6;
        out
    }

    /// Swaps the cycle's candidate set (batch, report, costs, checked)
    /// with the one kept aside ([`Self::second_look`]).
    fn swap_kept(&mut self) {
        let k = &mut self.kept;
        std::mem::swap(&mut self.batch, &mut k.batch);
        std::mem::swap(&mut self.report, &mut k.report);
        std::mem::swap(&mut self.costs, &mut k.costs);
        std::mem::swap(&mut self.checked, &mut k.checked);
    }

    /// The regulated candidates of this cycle re-filled as sampled (no
    /// refinement), converted, every check applied, and the cheapest
    /// feasible one by the regulation-only cost (the peer's terms, the
    /// prediction cost and `λ_ep R_ep`). Leaves that set in `batch`,
    /// `report`, `costs` and `checked`; `None` when it has no feasible one
    /// either.
    fn unrefined_fallback(
        &mut self,
        cycle: &Cycle,
        state: &PlanningState,
        world: &World,
    ) -> Option<usize> {
        let cfg = &self.config;
        let grid = cfg.sampling.grid();
        if amble_sampling::fill(&mut self.batch, grid, &cycle.start, &self.specs, cycle.mode)
            .is_err()
        {
            return None;
        }
        amble_sampling::to_cartesian(&mut self.batch, &world.reference);
        self.checker
            .check(&self.batch, world, state.t, &mut self.report);
        self.checked.clear();
        self.checked.resize(self.batch.len(), true);
        // the prediction field over this set's own swept region (the
        // refined set's may have culled an agent these candidates pass)
        self.build_prediction(state, world);
        mark_all_beyond(&self.batch, &mut self.report, cycle.hard_end);
        let cfg = &self.config;
        let ctx = CostContext {
            desired_speed: state.desired_speed,
            stop: cycle.stop.as_ref(),
            weights: &cfg.cost,
            ranking: Ranking::Regulated {
                lambda_ep: cfg.regulation.lambda_ep,
                r_ep: &self.r_ep,
            },
            goal: state.goal,
            t0: state.t,
        };
        let field = (&self.prediction, self.device.bounding_radius());
        cost_every(
            &self.batch,
            &ctx,
            Some(field),
            Some(&self.report),
            &mut self.costs,
        )
        .map(|(i, _)| i)
    }

    /// Every candidate's record and the cycle's counts into `out`.
    fn write_records(&self, cycle: &Cycle, state: &PlanningState, out: &mut Plan) {
        out.candidates.clear();
        out.candidates.reserve(self.capacity.max(self.batch.len()));
        for i in 0..self.batch.len() {
            let m = &self.batch.meta[i];
            let k_end = self.batch.row(i).start + m.valid_samples.saturating_sub(1);
            out.candidates.push(CandidateRecord {
                t_end: m.t_end,
                s_end: self.sampled_end[i][0],
                d_end: self.sampled_end[i][1],
                s_end_refined: self.batch.s[k_end],
                d_end_refined: self.batch.d[k_end],
                s_d_end: m.s_d_end,
                index: m.index,
                failed: self.report.per_candidate[i],
                checked: self.checked[i],
                cost: self.costs[i].total,
                r_ep: self.r_ep.get(i).copied().unwrap_or(0.0),
            });
        }
        out.reason_counts = self.report.counts;
        out.feasible = self.report.feasible;
        out.kinematic_feasible = self
            .report
            .per_candidate
            .iter()
            .zip(&self.checked)
            .filter(|(_, checked)| **checked)
            .map(|(r, _)| r)
            .filter(|r| {
                let mut kinematic = **r;
                kinematic.remove(amble_feasibility::Reason::Collision);
                kinematic.is_empty()
            })
            .count();
        out.dropped = cycle.dropped;
        out.low_speed = cycle.mode == LateralMode::LowSpeed;
        out.t0 = state.t;
    }

    /// The winner into `out`, polished (proposed method) when the
    /// refinement ran, no fallback was taken and its last time fits the
    /// budget.
    fn finish_selected(
        &mut self,
        cycle: &mut Cycle,
        winner: Winner,
        state: &PlanningState,
        world: &World,
        out: &mut Plan,
    ) {
        let Winner {
            i,
            refined,
            previous_polish,
        } = winner;
        let cfg = &self.config;
        out.status = PlanStatus::Ok;
        out.selected = Some(i);
        out.cost = self.costs[i];
        if cfg.method.regulates() || cfg.method.refines() {
            out.r_ep = Some(self.r_ep.get(i).copied().unwrap_or(0.0));
        }
        write_row(&self.batch, i, state.t, &mut out.trajectory);
        let polishes = cfg.method.refines() && cfg.polish;
        let polish_fits = cycle.fits(self.last_polish_s);
        if polishes && !polish_fits {
            cycle.budget_cut = true;
        }
        // a refinement skipped for the budget, or a fallback to the
        // unrefined set, leaves nothing to polish
        if polishes && polish_fits && refined && !out.fallback {
            let previous_polish = previous_polish.or_else(|| self.spare_polish.pop());
            let t = Instant::now();
            out.polish = Some(self.momentum.polish(
                &mut self.batch,
                i,
                state,
                world,
                &self.device,
                cfg,
                cycle.v_limit,
                cycle.hard_end,
                &mut self.scratch,
                &mut self.checker,
                &mut self.scratch_report,
                &mut out.trajectory,
                previous_polish,
            ));
            cycle.timing.polish_us = t.elapsed().as_secs_f64() * 1e6;
            self.last_polish_s = Some(t.elapsed().as_secs_f64());
        } else {
            self.stash_polish(previous_polish);
        }
    }

    /// Keeps a polish record that a cycle without a polish took from the
    /// caller's plan, for the next polish to reuse its status string: the
    /// two plans of a closed loop alternate, and after a run of cycles
    /// without a polish (fallbacks, emergencies) neither would hold one,
    /// so the next two polishes would each allocate a string. Kept up to
    /// the reserved room (two), dropped beyond it.
    fn stash_polish(&mut self, record: Option<PolishRecord>) {
        if let Some(r) = record
            && self.spare_polish.len() < self.spare_polish.capacity()
        {
            self.spare_polish.push(r);
        }
    }

    /// The baseline's lateral sampling range at `s`: a fixed range, or
    /// the corridor narrowed by the device's half-width and the safety
    /// margin ([`Corridor::narrowed`](amble_world::Corridor::narrowed);
    /// where it is narrower than that, a 2 mm band at its centre, so that
    /// the grid still has a range).
    fn lateral_range(&self, world: &World, s: f64) -> (f64, f64) {
        let corridor = || {
            let margin = self.device.half_width() + self.config.feasibility.safety_margin;
            match world.corridor.narrowed(s, margin) {
                Some((lo, hi)) if lo < hi => (lo, hi),
                _ => {
                    let c = world.corridor.centre(s);
                    (c - 1e-3, c + 1e-3)
                }
            }
        };
        match self.config.lateral {
            LateralRange::Fixed { min, max } => (min, max),
            LateralRange::Corridor => corridor(),
            LateralRange::Auto => match self.device.kind {
                DeviceKind::Vehicle => (self.config.sampling.d_min, self.config.sampling.d_max),
                _ => corridor(),
            },
        }
    }
}

/// A candidate set's buffers ([`Planner::second_look`]).
#[derive(Debug, Clone, Default)]
struct KeptSet {
    batch: CandidateBatch,
    report: FeasibilityReport,
    costs: Vec<CostTerms>,
    checked: Vec<bool>,
}

impl KeptSet {
    /// Buffers reserved as the planner's own are, so that the first second
    /// look of a run (which swaps them in) grows none of them.
    fn with_capacity(capacity: usize, samples: usize) -> Self {
        Self {
            batch: CandidateBatch::with_capacity(capacity, samples),
            report: FeasibilityReport::with_capacity(capacity),
            costs: Vec::with_capacity(capacity),
            checked: Vec::with_capacity(capacity),
        }
    }
}

/// What the stages of one cycle share ([`Planner::plan_into`]).
struct Cycle {
    /// The sampler's start (`ṡ ≥ 0`).
    start: FrenetStart,
    /// `d(t)` or `d(s)`.
    mode: LateralMode,
    /// The device's speed limit, capped by the world's, m/s.
    v_limit: f64,
    /// Every candidate is checked before the selection.
    check_all: bool,
    /// The time budget's deadline.
    deadline: Option<Instant>,
    /// The route's hard end, m ([`task::hard_end`]).
    hard_end: f64,
    /// The task's stop this cycle.
    stop: Option<StopProfile>,
    timing: StageTiming,
    /// A stage was skipped, or candidates left unevaluated, for the budget.
    budget_cut: bool,
    /// Lattice points the regulation dropped for an impossible speed.
    dropped: usize,
}

impl Cycle {
    /// Whether a stage expected to take `expected` s (unknown: 0) still
    /// fits before the deadline (always, without a budget).
    fn fits(&self, expected: Option<f64>) -> bool {
        self.deadline.is_none_or(|d| {
            Instant::now() + std::time::Duration::from_secs_f64(expected.unwrap_or(0.0)) <= d
        })
    }
}

/// The selected candidate, as [`Planner::finish_selected`] takes it.
struct Winner {
    /// Its index in the batch.
    i: usize,
    /// The batch carries a refined objective.
    refined: bool,
    /// The last plan's polish record (its string reused).
    previous_polish: Option<PolishRecord>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use amble_feasibility::Reason;
    use amble_path::ReferencePath;
    use amble_world::{Corridor, Motion, Obstacle, ObstacleKind, Pose, Shape, SurfaceProfile};

    /// A straight 40 m walkway, 2.2 m wide, along +x.
    fn straight_world(obstacles: Vec<Obstacle>) -> World {
        World {
            name: "straight".into(),
            reference: ReferencePath::from_polyline(&[[0.0, 0.0], [40.0, 0.0]]).unwrap(),
            corridor: Corridor::constant(-1.1, 1.1).unwrap(),
            obstacles,
            surface: SurfaceProfile::default(),
            speed_limit: None,
            dt: 0.1,
        }
    }

    /// A 0.2 m thick wall across the whole corridor, its near face at `x`.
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

    /// Under a time budget the planner has measured its stages before its
    /// first cycle ([`Planner::calibrate`]), so that cycle skips a
    /// refinement that cannot fit (before, an unknown time counted as 0
    /// and the first cycle refined whatever the budget); without a budget
    /// nothing is run.
    #[test]
    fn a_budgeted_planner_knows_its_stages_times_before_its_first_cycle() {
        let walker = amble_device::bundled_walker();
        let mut config = PlannerConfig::for_method(Method::Proposed);
        config.time_budget = Some(1e-6);
        let mut planner = Planner::new(config, walker.clone()).unwrap();
        assert_eq!(planner.config().time_budget, Some(1e-6));
        assert!(planner.last_refinement_s.is_some_and(|t| t > 0.0));
        assert!(planner.last_polish_s.is_some());
        assert!(planner.last_conversion_s > 0.0);
        let plan = planner.plan(&state(2.0, 1.0), &straight_world(Vec::new()), None);
        let plan = plan.unwrap();
        assert!(plan.budget_cut);
        assert!(
            plan.timing.refinement_us <= 0.0,
            "refined for {} µs under a 1 µs budget",
            plan.timing.refinement_us
        );
        let unbudgeted = Planner::new(PlannerConfig::for_method(Method::Proposed), walker).unwrap();
        assert!(unbudgeted.last_refinement_s.is_none() && unbudgeted.last_polish_s.is_none());
    }

    fn baseline() -> Planner {
        Planner::new(
            PlannerConfig::for_method(Method::Baseline),
            amble_device::bundled_walker(),
        )
        .unwrap()
    }

    /// The device on the centre line at `x`, heading +x at speed `v`.
    fn state(x: f64, v: f64) -> PlanningState {
        PlanningState {
            t: 0.0,
            cartesian: CartesianState {
                x,
                y: 0.0,
                theta: 0.0,
                kappa: 0.0,
                v,
                a: 0.0,
            },
            frenet: None,
            desired_speed: 1.0,
            stop_at: None,
            goal: None,
        }
    }

    /// Where the wall goes: 0.1 m ahead of the footprint's front, inside the
    /// safety margin, so every candidate collides from its first sample.
    fn wall_ahead(planner: &Planner, x: f64) -> World {
        let front = planner
            .device()
            .footprint
            .iter()
            .map(|p| p[0])
            .fold(f64::NEG_INFINITY, f64::max);
        straight_world(vec![wall(x + front + 0.1)])
    }

    /// Checks an emergency plan: a finite stop, speed falling monotonically
    /// to ~0, deceleration within the device's brake limit.
    fn check_emergency_stop(planner: &Planner, plan: &Plan, v0: f64) {
        assert_eq!(plan.status, PlanStatus::Emergency);
        assert_eq!(plan.selected, None);
        assert_eq!(plan.feasible, 0);
        assert!(!plan.candidates.is_empty());
        assert!(
            plan.candidates
                .iter()
                .all(|c| c.failed.contains(Reason::Collision))
        );
        let traj = &plan.trajectory;
        assert_eq!(traj.len(), planner.config().sampling.grid().samples());
        for p in traj {
            for v in [
                p.t, p.s, p.s_d, p.s_dd, p.s_ddd, p.d, p.x, p.y, p.theta, p.v, p.a,
            ] {
                assert!(v.is_finite(), "{p:?}");
            }
        }
        approx::assert_relative_eq!(traj[0].v, v0, epsilon = 1e-9);
        let brake = planner.device().limits.brake_limit();
        for w in traj.windows(2) {
            assert!(
                w[1].v <= w[0].v + 1e-9,
                "speed rises: {:?} -> {:?}",
                w[0],
                w[1]
            );
            assert!(
                w[1].s >= w[0].s - 1e-9,
                "reverses: {:?} -> {:?}",
                w[0],
                w[1]
            );
        }
        for p in traj {
            assert!(
                p.s_dd >= -brake - 1e-9,
                "s_dd {} beyond brake limit {brake}",
                p.s_dd
            );
            assert!(p.a >= -brake - 1e-9, "a {} beyond brake limit {brake}", p.a);
            approx::assert_abs_diff_eq!(p.d, traj[0].d, epsilon = 1e-9);
        }
        // a quartic stop peaks at 1.5·Δv/T: within the horizon H it stops
        // from up to a·H/1.5, and from faster sheds 0.95 of that
        let last = traj.last().unwrap();
        let horizon = planner.config().sampling.horizon;
        if v0 <= brake * horizon / 1.5 {
            assert!(last.v.abs() < 1e-6 && last.s_d.abs() < 1e-6, "{last:?}");
        } else {
            // the quartic sheds 0.95 of a·H/1.5; where that stop would hit
            // the wall, full braking sheds up to a·H (`hard_brake`)
            let expected = v0 - 0.95 * brake * horizon / 1.5;
            let full = (v0 - brake * horizon).max(0.0);
            assert!(
                last.s_d <= expected + 1e-9 && last.s_d >= full - 1e-9,
                "ends at {} m/s, between {full} and {expected} expected",
                last.s_d
            );
        }
    }

    #[test]
    fn a_wall_across_the_corridor_gives_a_stop_within_the_brake_limit() {
        let mut planner = baseline();
        let world = wall_ahead(&planner, 5.0);
        let plan = planner.plan(&state(5.0, 0.8), &world, None).unwrap();
        check_emergency_stop(&planner, &plan, 0.8);
    }

    #[test]
    fn emergency_stop_from_near_top_speed_stays_within_the_brake_limit() {
        let mut planner = baseline();
        let world = wall_ahead(&planner, 5.0);
        let v0 = 1.3; // below the walker's v_max 1.4 m/s
        let plan = planner.plan(&state(5.0, v0), &world, None).unwrap();
        check_emergency_stop(&planner, &plan, v0);
    }

    #[test]
    fn plan_into_twice_reuses_the_plan_and_repeats_the_result() {
        let mut planner = baseline();
        let world = straight_world(Vec::new());
        let s = state(5.0, 1.0);
        let fresh = planner.plan(&s, &world, None).unwrap();
        let mut out = Plan::default();
        planner.plan_into(&s, &world, None, &mut out).unwrap();
        let (traj_ptr, cand_ptr) = (out.trajectory.as_ptr(), out.candidates.as_ptr());
        let first = out.clone();
        planner.plan_into(&s, &world, None, &mut out).unwrap();
        // the same buffers, refilled
        assert_eq!(out.trajectory.as_ptr(), traj_ptr);
        assert_eq!(out.candidates.as_ptr(), cand_ptr);
        for p in [&first, &fresh] {
            assert_eq!(out.status, PlanStatus::Ok);
            assert_eq!(out.status, p.status);
            assert_eq!(out.selected, p.selected);
            assert_eq!(out.trajectory, p.trajectory);
            assert_eq!(out.candidates, p.candidates);
            assert_eq!(out.cost, p.cost);
            assert_eq!(out.reason_counts, p.reason_counts);
            assert_eq!(out.feasible, p.feasible);
        }
        // an emergency into the same plan, then a normal cycle again
        let blocked = wall_ahead(&planner, 5.0);
        planner.plan_into(&s, &blocked, None, &mut out).unwrap();
        assert_eq!(out.status, PlanStatus::Emergency);
        planner.plan_into(&s, &world, None, &mut out).unwrap();
        assert_eq!(out.selected, first.selected);
        assert_eq!(out.trajectory, first.trajectory);
    }
}

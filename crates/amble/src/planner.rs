//! The planning cycle (ALGORITHM.md §0): sample, (regulate), (refine),
//! convert, check, cost, select, (polish); emergency stop when nothing is
//! feasible.

use std::time::Instant;

use amble_device::{DeviceKind, DeviceModel};
use amble_feasibility::{Checker, FeasibilityReport, ReasonSet};
use amble_path::CartesianState;
use amble_sampling::{
    BaselineInputs, CandidateBatch, CandidateSpec, FrenetStart, LateralMode, Longitudinal,
    Terminal, TerminalScratch, baseline_terminals_into,
};
use amble_world::{Task, World};
use rayon::prelude::*;

use crate::config::{FeasibilityMode, LateralRange, Method, PlannerConfig};
use crate::cost::{PredictionField, baseline_terms};
use crate::plan::{CandidateRecord, CostTerms, Plan, PlanStatus, StageTiming, TrajectoryPoint};

/// The planner could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlannerError {
    /// The configuration is invalid.
    #[error("planner configuration: {0}")]
    Config(#[from] crate::config::ConfigError),
    /// The sampling settings are invalid.
    #[error("sampling configuration: {0}")]
    Sampling(#[from] amble_sampling::Error),
    /// The feasibility settings or the device footprint are invalid.
    #[error("feasibility: {0}")]
    Feasibility(#[from] amble_feasibility::Error),
    /// The regulation settings are invalid.
    #[error("endpoint regulation: {0}")]
    Regulation(#[from] amble_regulation::Error),
    /// The momentum settings are invalid.
    #[error("momentum optimisation: {0}")]
    Momentum(#[from] amble_momentum::Error),
    /// The device model is invalid.
    #[error("device: {0}")]
    Device(#[from] amble_device::Error),
    /// The thread pool of [`PlannerConfig::threads`] could not be started.
    #[error("planner configuration: `threads` = {threads}: {source}")]
    Threads {
        /// The requested count.
        threads: usize,
        /// rayon's error.
        source: rayon::ThreadPoolBuildError,
    },
}

/// A planning request was refused at the API boundary (the planner never
/// fails on what it finds; that is [`PlanStatus::Emergency`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A state field is NaN or infinite.
    #[error("state field `{field}` is not finite ({value})")]
    NonFiniteState {
        /// Field name.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A state field is finite but beyond any physical range (see
    /// [`Planner::plan_into`] for the bounds): a cycle's arithmetic would
    /// overflow.
    #[error("state field `{field}` = {value:e} is out of range (|{field}| <= {max:e})")]
    StateOutOfRange {
        /// Field name.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The largest magnitude accepted.
        max: f64,
    },
    /// The state cannot be expressed on the reference path.
    #[error("state is off the reference path: {0}")]
    OffPath(#[from] amble_path::Error),
    /// A projected state (no Frenet point given) faces 90° or more away
    /// from the path's direction: the planner only moves along the path,
    /// so it cannot start from there (a plan would begin at rest, facing
    /// the wrong way).
    #[error(
        "state is off the reference path: heading is {delta_deg:.1}° off the path's direction at s = {s:.3} m (must be within ±90°)"
    )]
    HeadingReversed {
        /// Arc length of the projection, m.
        s: f64,
        /// Heading minus the path's heading, wrapped to (−180°, 180°].
        delta_deg: f64,
    },
}

/// The input of one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanningState {
    /// Absolute time, s.
    pub t: f64,
    /// The measured Cartesian state.
    pub cartesian: CartesianState,
    /// The same state in the Frenet frame, if known exactly (the previous
    /// plan's sample at `t` in closed loop: exact initial-state continuity).
    /// `None`: projected from `cartesian`.
    pub frenet: Option<TrajectoryPoint>,
    /// Desired (nominal) speed, m/s.
    pub desired_speed: f64,
    /// Arc length where the task asks the device to be at rest (a
    /// destination; [`Planner::stop_at`]), m. `None`: drive on. Either way
    /// the planner stops before the end of the mapped route
    /// ([`crate::task::hard_end`]).
    pub stop_at: Option<f64>,
}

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
    /// Last measured wall time of the refinement and of the polish, s
    /// (what [`PlannerConfig::time_budget`] expects them to take again).
    last_refinement_s: Option<f64>,
    last_polish_s: Option<f64>,
    last_conversion_s: f64,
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
        let mut batch = CandidateBatch::default();
        batch.reserve(capacity, samples);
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
        Ok(Self {
            pool,
            terminals: Vec::with_capacity(capacity),
            terminal_scratch: TerminalScratch::default(),
            checked: Vec::with_capacity(capacity),
            order: Vec::with_capacity(capacity),
            stop_times: Vec::with_capacity(config.sampling.terminal_times().len()),
            capacity,
            checker,
            batch,
            scratch: CandidateBatch::default(),
            specs: Vec::with_capacity(capacity),
            report: FeasibilityReport {
                per_candidate: Vec::with_capacity(capacity),
                ..FeasibilityReport::default()
            },
            scratch_report: FeasibilityReport::default(),
            prediction: PredictionField::default(),
            swept: amble_feasibility::SweptRegion::default(),
            costs: Vec::with_capacity(capacity),
            r_ep: Vec::with_capacity(capacity),
            sampled_end: Vec::with_capacity(capacity),
            momentum,
            last_refinement_s: None,
            last_polish_s: None,
            last_conversion_s: 0.0,
            config,
            device,
        })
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
    /// ([`crate::task::desired_speed`], [`crate::task::DesiredSpeedRule`]):
    /// the device's pace, arriving inside the goal's windows (or the
    /// peer's rule). Always within `[0, v_max]`.
    #[must_use]
    pub fn desired_speed(&self, task: &Task, state: &TrajectoryPoint, t: f64) -> f64 {
        crate::task::desired_speed(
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
        crate::task::stop_at(task)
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

    /// One planning cycle written into `out` (its buffers are reused).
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
        let p0 = match state.frenet {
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
                p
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
                p
            }
        };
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
        let grid = cfg.sampling.grid();
        let mode = cfg.sampling.lateral_mode(start.s_d);
        let v_limit = world.speed_limit.map_or(self.device.limits.v_max, |l| {
            l.min(self.device.limits.v_max)
        });
        let mut timing = StageTiming::default();
        // the time budget: the deadline, and whether a stage was skipped or
        // candidates left unevaluated for it
        let deadline = cfg
            .time_budget
            .map(|b| t_start + std::time::Duration::from_secs_f64(b));
        let fits = |expected: Option<f64>| {
            deadline.is_none_or(|d| {
                Instant::now() + std::time::Duration::from_secs_f64(expected.unwrap_or(0.0)) <= d
            })
        };
        let mut budget_cut = false;
        // the task's stop (destination) and the route's hard end
        let hard_end = crate::task::hard_end(world, &self.device, cfg.feasibility.safety_margin);
        let stop = crate::task::stop_profile(
            &cfg.task,
            &self.device,
            state.stop_at,
            hard_end,
            start.s,
            v_limit,
            cfg.sampling.horizon,
        );

        // 1–2. terminal set and polynomials
        let t = Instant::now();
        self.specs.clear();
        self.r_ep.clear();
        let mut dropped = 0;
        if cfg.method.regulates() {
            let tr = Instant::now();
            dropped = self.momentum.regulate(
                &start,
                previous,
                state,
                world,
                &self.device,
                cfg,
                v_limit,
                stop,
                &mut self.specs,
                &mut self.r_ep,
            );
            timing.regulation_us = tr.elapsed().as_secs_f64() * 1e6;
        } else {
            let (d_min, d_max) = self.lateral_range(world, start.s);
            let mut scfg = cfg.sampling;
            scfg.d_min = d_min;
            scfg.d_max = d_max;
            let inputs = BaselineInputs {
                speed: c.v.max(0.0),
                s_d0: start.s_d,
                d0: start.d,
                v_limit,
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
            if let (true, Some(stop)) = (cfg.task.stop_candidates, stop) {
                push_stop_candidates(
                    &mut self.specs,
                    &mut self.stop_times,
                    &cfg.sampling,
                    &start,
                    stop.s_stop,
                    [start.d, 0.5 * (d_min + d_max)],
                );
            }
            self.r_ep.resize(self.specs.len(), 0.0);
        }
        let filled = amble_sampling::fill(&mut self.batch, grid, &start, &self.specs, mode).is_ok();
        if !filled {
            self.batch.clear();
        }
        // each candidate's sampled endpoint (s, d) at its own terminal time,
        // before any refinement (METRICS.md endpoint_nn)
        self.sampled_end.clear();
        for i in 0..self.batch.len() {
            let k = self.batch.row(i).start + self.batch.meta[i].valid_samples.saturating_sub(1);
            self.sampled_end.push([self.batch.s[k], self.batch.d[k]]);
        }
        timing.sampling_us = t.elapsed().as_secs_f64() * 1e6 - timing.regulation_us;

        // 3. momentum-aware refinement (every candidate, batched; under a
        // time budget only if its last measured time fits with the
        // conversion after it and a quarter of the budget left for the
        // selection)
        let refine_fits = fits(
            self.last_refinement_s
                .map(|r| r + self.last_conversion_s + 0.25 * cfg.time_budget.unwrap_or(0.0)),
        );
        if cfg.method.refines() && !self.batch.is_empty() && !refine_fits {
            budget_cut = true;
            self.momentum.skip_refinement();
        }
        if cfg.method.refines() && !self.batch.is_empty() && refine_fits {
            let t = Instant::now();
            let mut refine = || {
                self.momentum.refine(
                    &mut self.batch,
                    &start,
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
            timing.refinement_us = t.elapsed().as_secs_f64() * 1e6;
            self.last_refinement_s = Some(t.elapsed().as_secs_f64());
        }
        let objective = if cfg.method.refines() {
            self.momentum.objective()
        } else {
            None
        };

        // conversion to Cartesian
        let t = Instant::now();
        amble_sampling::to_cartesian(&mut self.batch, &world.reference);
        timing.conversion_us = t.elapsed().as_secs_f64() * 1e6;
        self.last_conversion_s = t.elapsed().as_secs_f64();

        // 4. feasibility: every candidate, or (CheapestFirst) only the
        // placing of the obstacles here and the candidates after the costs
        let t = Instant::now();
        let n = self.batch.len();
        let check_all = cfg.feasibility_mode == FeasibilityMode::All && deadline.is_none();
        if check_all && self.pool.is_none() {
            self.checker
                .check(&self.batch, world, state.t, &mut self.report);
        } else {
            // the obstacles placed; the rows filled here (every candidate,
            // on the pool) or later (CheapestFirst, in cost order)
            self.checker.prepare(&self.batch, world, state.t);
            self.report.clear();
            self.report.per_candidate.resize(n, ReasonSet::EMPTY);
            if let (true, Some(pool)) = (check_all, &self.pool) {
                // each candidate alone, in chunks across the pool: the same
                // rows as the sequential check
                let (checker, batch) = (&self.checker, &self.batch);
                let chunk = n.div_ceil(4 * pool.current_num_threads()).max(16);
                pool.install(|| {
                    self.report
                        .per_candidate
                        .par_chunks_mut(chunk)
                        .enumerate()
                        .for_each(|(k, sets)| {
                            for (j, set) in sets.iter_mut().enumerate() {
                                *set = checker.check_candidate(batch, world, k * chunk + j);
                            }
                        });
                });
                self.report.tally();
            }
        }
        self.checked.clear();
        self.checked.resize(n, check_all);
        if check_all {
            for i in 0..n {
                if beyond(&self.batch, i, hard_end) {
                    mark_beyond(&mut self.report, i);
                }
            }
        }
        timing.feasibility_us = t.elapsed().as_secs_f64() * 1e6;

        // 5. cost and selection
        let t = Instant::now();
        let radius = self.device.bounding_radius();
        self.swept.build(&self.batch);
        self.prediction.build_near(
            world,
            state.t,
            grid.dt,
            grid.samples(),
            [c.x, c.y],
            &cfg.prediction,
            Some((&self.swept, radius)),
        );
        self.costs.clear();
        let mut best: Option<(usize, f64)> = None;
        let budgeted = deadline.is_some();
        for i in 0..self.batch.len() {
            // under a budget: the cost without the prediction term, a lower
            // bound of the total (`budgeted_selection` adds the term)
            let pred = if budgeted {
                0.0
            } else {
                self.prediction.cost(&self.batch, i, radius)
            };
            let terms = cycle_terms(
                &self.batch,
                i,
                state.desired_speed,
                stop.as_ref(),
                cfg,
                objective,
                &self.r_ep,
                pred,
            );
            self.costs.push(terms);
            let feasible = check_all && self.report.per_candidate[i].is_empty();
            if feasible && terms.total.is_finite() && best.is_none_or(|(_, b)| terms.total < b) {
                best = Some((i, terms.total));
            }
        }
        timing.selection_us = t.elapsed().as_secs_f64() * 1e6;
        if let Some(deadline) = deadline {
            let t = Instant::now();
            let (found, cut) = budgeted_selection(
                Budgeted {
                    checker: &self.checker,
                    batch: &self.batch,
                    prediction: &self.prediction,
                    costs: &mut self.costs,
                    order: &mut self.order,
                    report: &mut self.report,
                    checked: &mut self.checked,
                },
                world,
                cfg.cost.prediction,
                radius,
                hard_end,
                deadline,
            );
            best = found;
            budget_cut |= cut;
            timing.feasibility_us += t.elapsed().as_secs_f64() * 1e6;
        } else if !check_all {
            let t = Instant::now();
            best = cheapest_feasible(
                &self.checker,
                &self.batch,
                world,
                &self.costs,
                &mut self.order,
                &mut self.report,
                &mut self.checked,
                hard_end,
            );
            timing.feasibility_us += t.elapsed().as_secs_f64() * 1e6;
        }

        // a refinement that leaves nothing feasible must not leave the
        // device in emergency when its regulated set, as sampled, holds a
        // feasible plan (a slower or sideways one): choose among those as
        // the regulation-only method does
        out.fallback = false;
        let refined = objective.is_some();
        // (not under a time budget: the second pass is a whole cycle's
        // sampling, conversion and checks)
        if best.is_none() && cfg.method.refines() && !self.specs.is_empty() && deadline.is_none() {
            let t = Instant::now();
            best = self
                .unrefined_fallback(&start, mode, state, world, stop.as_ref(), hard_end)
                .map(|i| (i, self.costs[i].total));
            out.fallback = best.is_some();
            timing.feasibility_us += t.elapsed().as_secs_f64() * 1e6;
        }
        let cfg = &self.config;

        // write the candidate records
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
        out.dropped = dropped;
        out.low_speed = mode == LateralMode::LowSpeed;
        out.t0 = state.t;
        let previous_polish = out.polish.take();
        out.r_ep = None;

        match best {
            Some((i, _)) => {
                out.status = PlanStatus::Ok;
                out.selected = Some(i);
                out.cost = self.costs[i];
                if cfg.method.regulates() || cfg.method.refines() {
                    out.r_ep = Some(self.r_ep.get(i).copied().unwrap_or(0.0));
                }
                write_row(&self.batch, i, state.t, &mut out.trajectory);
                let polish_fits = fits(self.last_polish_s);
                if cfg.method.refines() && cfg.polish && !polish_fits {
                    budget_cut = true;
                }
                // a refinement skipped for the budget, or a fallback to the
                // unrefined set, leaves nothing to polish
                if cfg.method.refines() && cfg.polish && polish_fits && refined && !out.fallback {
                    let t = Instant::now();
                    out.polish = Some(self.momentum.polish(
                        &mut self.batch,
                        i,
                        state,
                        world,
                        &self.device,
                        cfg,
                        v_limit,
                        hard_end,
                        &mut self.scratch,
                        &mut self.checker,
                        &mut self.scratch_report,
                        &mut out.trajectory,
                        previous_polish,
                    ));
                    timing.polish_us = t.elapsed().as_secs_f64() * 1e6;
                    self.last_polish_s = Some(t.elapsed().as_secs_f64());
                }
            }
            None => {
                out.status = PlanStatus::Emergency;
                out.selected = None;
                out.cost = CostTerms::default();
                self.emergency(&start, mode, world, state.t, hard_end, &mut out.trajectory);
            }
        }
        timing.total_us = t_start.elapsed().as_secs_f64() * 1e6;
        out.timing = timing;
        out.budget_cut = budget_cut;
        Ok(())
    }

    /// The regulated candidates of this cycle re-filled as sampled (no
    /// refinement), converted, every check applied, and the cheapest
    /// feasible one by the regulation-only cost (the peer's terms, the
    /// prediction cost and `λ_ep R_ep`). Leaves that set in `batch`,
    /// `report`, `costs` and `checked`; `None` when it has no feasible one
    /// either.
    fn unrefined_fallback(
        &mut self,
        start: &FrenetStart,
        mode: LateralMode,
        state: &PlanningState,
        world: &World,
        stop: Option<&amble_world::StopProfile>,
        hard_end: f64,
    ) -> Option<usize> {
        let cfg = &self.config;
        if amble_sampling::fill(
            &mut self.batch,
            cfg.sampling.grid(),
            start,
            &self.specs,
            mode,
        )
        .is_err()
        {
            return None;
        }
        amble_sampling::to_cartesian(&mut self.batch, &world.reference);
        self.checker
            .check(&self.batch, world, state.t, &mut self.report);
        let n = self.batch.len();
        self.checked.clear();
        self.checked.resize(n, true);
        let radius = self.device.bounding_radius();
        // the prediction field over this set's own swept region (the
        // refined set's may have culled an agent these candidates pass)
        let grid = cfg.sampling.grid();
        self.swept.build(&self.batch);
        self.prediction.build_near(
            world,
            state.t,
            grid.dt,
            grid.samples(),
            [state.cartesian.x, state.cartesian.y],
            &cfg.prediction,
            Some((&self.swept, radius)),
        );
        self.costs.clear();
        let mut best: Option<(usize, f64)> = None;
        for i in 0..n {
            if beyond(&self.batch, i, hard_end) {
                mark_beyond(&mut self.report, i);
            }
            let pred = self.prediction.cost(&self.batch, i, radius);
            let mut terms =
                baseline_terms(&self.batch, i, state.desired_speed, stop, &cfg.cost, pred);
            terms.endpoint_regulation = cfg.regulation.lambda_ep * self.r_ep[i];
            terms.total += terms.endpoint_regulation;
            self.costs.push(terms);
            if self.report.per_candidate[i].is_empty()
                && terms.total.is_finite()
                && best.is_none_or(|(_, b)| terms.total < b)
            {
                best = Some((i, terms.total));
            }
        }
        best.map(|(i, _)| i)
    }

    /// The baseline's lateral sampling range at `s`.
    fn lateral_range(&self, world: &World, s: f64) -> (f64, f64) {
        let corridor = || {
            let (r, l) = world.corridor.bounds(s);
            let m = self.device.half_width() + self.config.feasibility.safety_margin;
            let (lo, hi) = (r + m, l - m);
            if lo < hi {
                (lo, hi)
            } else {
                (0.5 * (r + l) - 1e-3, 0.5 * (r + l) + 1e-3)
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

    /// A stopping manoeuvre within the device's brake limit `a_b`: velocity
    /// keeping to `ṡ = 0` over `T = max(2ṡ0/a_b, t_min)` (peak deceleration
    /// 0.75 a_b), or, if that exceeds the horizon H, to
    /// `ṡ1 = ṡ0 − 0.95 a_b H/1.5` at H; the lateral offset is held.
    ///
    /// From a start with acceleration that stop can brake harder than
    /// `a_b`, exceed the jerk limit or roll backwards, so it is the first of
    /// a few options (the same stop over longer times up to H, then gentler
    /// partial stops at H); the first that keeps `s̈ ≥ −a_b`, `|s⃛| ≤ j_max`
    /// and `ṡ ≥ 0` and stays short of the route's hard end is taken (two
    /// more options come to rest exactly at that end, for a stop the others
    /// would carry past it). When none does (a start outside the limits,
    /// or standing with a negative acceleration), the options are tried
    /// again from the start with `s̈0 = 0`, and the least violating of all
    /// is taken (the violation: the largest excess over `a_b` or `j_max`
    /// in m/s² or m/s³, backward speed in m/s, or distance past the end in m).
    fn emergency(
        &mut self,
        start: &FrenetStart,
        mode: LateralMode,
        world: &World,
        t0: f64,
        hard_end: f64,
        out: &mut Vec<TrajectoryPoint>,
    ) {
        let cfg = &self.config.sampling;
        let a = self.device.limits.brake_limit().max(1e-3);
        let jerk = self.device.limits.j_long_max.unwrap_or(f64::INFINITY);
        // the quartic's peak deceleration is 1.5·Δv/T (for s̈0 = 0): stop in
        // T = 2ṡ0/a (0.75 a), or, when that is longer than the horizon, shed
        // as much speed as 0.95 a allows within it
        let t_full = 2.0 * start.s_d / a;
        let (t_stop, s_d1) = if t_full <= cfg.horizon {
            (t_full.max(cfg.t_min.min(cfg.horizon)), 0.0)
        } else {
            (
                cfg.horizon,
                (start.s_d - 0.95 * a * cfg.horizon / 1.5).max(0.0),
            )
        };
        let spec = |t_end: f64, s_d1: f64| CandidateSpec {
            t_end,
            longitudinal: Longitudinal::VelocityKeeping { s_d1, s_dd1: 0.0 },
            d_end: start.d,
            index: [u16::MAX; 3],
        };
        self.specs.clear();
        self.specs.push(spec(t_stop, s_d1));
        for k in 1..=6 {
            let t_end = t_stop + (cfg.horizon - t_stop) * f64::from(k) / 6.0;
            self.specs.push(spec(t_end, s_d1));
        }
        for f in [0.75, 0.5, 0.25] {
            let shed = f * 0.95 * a * cfg.horizon / 1.5;
            self.specs
                .push(spec(cfg.horizon, (start.s_d - shed).max(0.0)));
        }
        // and to rest exactly at the route's hard end, for a stop that the
        // free stops would carry past it
        if start.s < hard_end && hard_end.is_finite() {
            // the quintic to rest over the gap at about the mean speed of a
            // free stop, and over the free stop's and the horizon's times
            let t_gap = (2.5 * (hard_end - start.s) / start.s_d.max(1e-3))
                .clamp(cfg.t_min.min(cfg.horizon), cfg.horizon);
            for t_end in [t_gap, t_stop, cfg.horizon] {
                self.specs.push(CandidateSpec {
                    t_end,
                    longitudinal: Longitudinal::Position {
                        s1: hard_end,
                        s_d1: 0.0,
                        s_dd1: 0.0,
                    },
                    d_end: start.d,
                    index: [u16::MAX; 3],
                });
            }
        }
        // how far a row leaves the limits (0 within them)
        let violation = |b: &CandidateBatch, c: usize| {
            b.row(c).fold(0.0_f64, |v, i| {
                let over = (-b.s_dd[i] - a)
                    .max(b.s_ddd[i].abs() - jerk)
                    .max(-b.s_d[i])
                    .max(PAST_END_WEIGHT * (b.s[i] - hard_end));
                if over.is_nan() {
                    f64::INFINITY
                } else {
                    v.max(over)
                }
            })
        };
        let level_start = FrenetStart {
            s_dd: 0.0,
            ..*start
        };
        let mut best: Option<(f64, bool, usize)> = None;
        for (level, from) in [(false, start), (true, &level_start)] {
            if best.is_some_and(|(v, _, _)| v <= 1e-9) {
                break;
            }
            if amble_sampling::fill(&mut self.scratch, cfg.grid(), from, &self.specs, mode).is_ok()
            {
                for c in 0..self.scratch.len() {
                    let v = violation(&self.scratch, c);
                    if best.is_none_or(|(b, _, _)| v < b - 1e-9) {
                        best = Some((v, level, c));
                    }
                }
            }
        }
        let Some((_, level, c)) = best else {
            out.clear();
            return;
        };
        let from = if level { &level_start } else { start };
        let spec = [self.specs[c]];
        if amble_sampling::fill(&mut self.scratch, cfg.grid(), from, &spec, mode).is_ok() {
            amble_sampling::to_cartesian(&mut self.scratch, &world.reference);
            let collides = self
                .checker
                .check_candidate(&self.scratch, world, 0)
                .contains(amble_feasibility::Reason::Collision);
            if collides && self.hard_brake(start, mode, world, a, t0, out) {
                return;
            }
            write_row(&self.scratch, 0, t0, out);
        } else {
            out.clear();
        }
    }

    /// Full braking when the comfort-shaped stop collides (issue 11): the
    /// deceleration steps to the brake limit `a_b` at once and stays there
    /// to rest, `ṡ(t) = ṡ0 − a_b t` (the quartic from `s̈0 = −a_b` to
    /// `(0, −a_b)` at `T = ṡ0/a_b`, or to `ṡ0 − a_b H` at the horizon),
    /// half the distance of the quartic stop with a peak of 0.75 `a_b`. It
    /// jumps the acceleration and the jerk at `t0`, so it is taken only when
    /// it does not collide (checked against the prepared world) while the
    /// gentler stop does. Returns whether it was written to `out`.
    fn hard_brake(
        &mut self,
        start: &FrenetStart,
        mode: LateralMode,
        world: &World,
        a: f64,
        t0: f64,
        out: &mut Vec<TrajectoryPoint>,
    ) -> bool {
        let cfg = &self.config.sampling;
        let v0 = start.s_d.max(0.0);
        if v0 <= 1e-3 {
            return false;
        }
        let (t_end, s_d1) = if v0 / a <= cfg.horizon {
            ((v0 / a).max(1e-3), 0.0)
        } else {
            (cfg.horizon, v0 - a * cfg.horizon)
        };
        let from = FrenetStart { s_dd: -a, ..*start };
        let spec = [CandidateSpec {
            t_end,
            longitudinal: Longitudinal::VelocityKeeping { s_d1, s_dd1: -a },
            d_end: start.d,
            index: [u16::MAX; 3],
        }];
        if amble_sampling::fill(&mut self.scratch, cfg.grid(), &from, &spec, mode).is_err() {
            return false;
        }
        amble_sampling::to_cartesian(&mut self.scratch, &world.reference);
        let set = self.checker.check_candidate(&self.scratch, world, 0);
        if set.contains(amble_feasibility::Reason::Collision)
            || set.contains(amble_feasibility::Reason::Velocity)
        {
            return false;
        }
        write_row(&self.scratch, 0, t0, out);
        true
    }
}

/// How much a metre past the route's hard end counts against an emergency
/// stop, against one m/s² over the brake limit (or m/s³ over the jerk
/// limit): leaving the walkway is worse than braking a little harder.
const PAST_END_WEIGHT: f64 = 100.0;

/// What [`budgeted_selection`] reads and fills: the cycle's buffers.
struct Budgeted<'a> {
    checker: &'a Checker,
    batch: &'a CandidateBatch,
    prediction: &'a PredictionField,
    costs: &'a mut [CostTerms],
    order: &'a mut Vec<usize>,
    report: &'a mut FeasibilityReport,
    checked: &'a mut [bool],
}

/// Selection under [`PlannerConfig::time_budget`]: the candidates in
/// ascending order of their cost without the prediction term (in
/// `b.costs`; a lower bound, the term being ≥ 0), each given its
/// prediction cost and, if then cheaper than the best feasible one so
/// far, checked (stopping at its first failed check). It ends when the
/// next lower bound is no less than the best feasible total (the
/// cheapest feasible candidate is then found, as without a budget) or
/// at the deadline (returning the best found: late by at most one
/// candidate's work); the second value says whether the deadline cut
/// it. Candidates never reached keep an infinite cost and count as
/// unchecked.
fn budgeted_selection(
    b: Budgeted<'_>,
    world: &World,
    weight: f64,
    radius: f64,
    hard_end: f64,
    deadline: Instant,
) -> (Option<(usize, f64)>, bool) {
    let Budgeted {
        checker,
        batch,
        prediction,
        costs,
        order: lower,
        report,
        checked,
    } = b;
    lower.clear();
    lower.extend((0..costs.len()).filter(|&i| costs[i].total.is_finite()));
    lower.sort_unstable_by(|&x, &y| costs[x].total.total_cmp(&costs[y].total).then(x.cmp(&y)));
    let mut best: Option<(usize, f64)> = None;
    let mut cut = false;
    let mut reached = 0;
    for (n, &i) in lower.iter().enumerate() {
        let bound = costs[i].total;
        if best.is_some_and(|(_, b)| bound >= b) {
            reached = n;
            break;
        }
        if Instant::now() >= deadline {
            cut = true;
            reached = n;
            break;
        }
        reached = n + 1;
        let pred = prediction.cost(batch, i, radius);
        let terms = &mut costs[i];
        // the total as `cycle_terms` forms it (+ w·P last)
        let p = weight * pred;
        terms.prediction = p;
        terms.total += p;
        let total = terms.total;
        if !(total.is_finite() && best.is_none_or(|(_, b)| total < b)) {
            continue;
        }
        if check_one(checker, batch, world, i, hard_end, report, checked) {
            best = Some((i, total));
        }
    }
    // the candidates never reached: their total is unknown (and, when
    // the bound ended the loop, no less than the winner's)
    for &i in &lower[reached.min(lower.len())..] {
        costs[i].prediction = f64::INFINITY;
        costs[i].total = f64::INFINITY;
    }
    (best, cut)
}

/// The cost terms of candidate `i` as the cycle ranks it: the baseline's
/// terms with prediction cost `pred`, then the method's own (the refined
/// objective `J/m` plus the prediction term, or the endpoint regulation
/// term added).
#[expect(
    clippy::too_many_arguments,
    reason = "one cycle's inputs, passed through"
)]
fn cycle_terms(
    batch: &CandidateBatch,
    i: usize,
    desired_speed: f64,
    stop: Option<&amble_world::StopProfile>,
    cfg: &PlannerConfig,
    objective: Option<&[f64]>,
    r_ep: &[f64],
    pred: f64,
) -> CostTerms {
    let mut terms = baseline_terms(batch, i, desired_speed, stop, &cfg.cost, pred);
    match (cfg.method, objective) {
        (Method::Proposed | Method::MomentumOnly, Some(j)) => {
            terms.momentum = j[i];
            terms.total = j[i] + terms.prediction;
        }
        (Method::RegulationOnly, _) => {
            terms.endpoint_regulation = cfg.regulation.lambda_ep * r_ep[i];
            terms.total += terms.endpoint_regulation;
        }
        _ => {}
    }
    terms
}

/// [`FeasibilityMode::CheapestFirst`]: checks the candidates in ascending
/// cost (ties by index, so the winner is the one [`FeasibilityMode::All`]
/// selects) until one passes, recording each checked one in `report` and
/// `checked`; returns the winner and its cost.
#[expect(
    clippy::too_many_arguments,
    reason = "the cycle's buffers, passed through"
)]
fn cheapest_feasible(
    checker: &Checker,
    batch: &CandidateBatch,
    world: &World,
    costs: &[CostTerms],
    order: &mut Vec<usize>,
    report: &mut FeasibilityReport,
    checked: &mut [bool],
    hard_end: f64,
) -> Option<(usize, f64)> {
    order.clear();
    order.extend((0..costs.len()).filter(|&i| costs[i].total.is_finite()));
    order.sort_unstable_by(|&a, &b| costs[a].total.total_cmp(&costs[b].total).then(a.cmp(&b)));
    for &i in order.iter() {
        if check_one(checker, batch, world, i, hard_end, report, checked) {
            return Some((i, costs[i].total));
        }
    }
    None
}

/// Whether candidate `c` reaches past `hard_end` (the route's hard end,
/// [`crate::task::hard_end`]) anywhere on the grid, padding included.
/// Checks candidate `i` alone (its reasons, and reaching past the hard end
/// as a collision), records it in `report` and `checked`; `true` if it is
/// feasible.
fn check_one(
    checker: &Checker,
    batch: &CandidateBatch,
    world: &World,
    i: usize,
    hard_end: f64,
    report: &mut FeasibilityReport,
    checked: &mut [bool],
) -> bool {
    let mut set = checker.check_candidate(batch, world, i);
    if beyond(batch, i, hard_end) {
        set.insert(amble_feasibility::Reason::Collision);
    }
    report.per_candidate[i] = set;
    checked[i] = true;
    for r in set.iter() {
        report.counts[r.index()] += 1;
    }
    let feasible = set.is_empty();
    if feasible {
        report.feasible += 1;
    }
    feasible
}

pub(crate) fn beyond(batch: &CandidateBatch, c: usize, hard_end: f64) -> bool {
    batch.s[batch.row(c)].iter().any(|&s| s > hard_end + 1e-9)
}

/// Records that candidate `i` leaves the mapped route (counted as a
/// collision with the corridor's end) in a report filled by the checker.
fn mark_beyond(report: &mut FeasibilityReport, i: usize) {
    let set = &mut report.per_candidate[i];
    if set.is_empty() {
        report.feasible -= 1;
    }
    if !set.contains(amble_feasibility::Reason::Collision) {
        set.insert(amble_feasibility::Reason::Collision);
        report.counts[amble_feasibility::Reason::Collision.index()] += 1;
    }
}

/// Stopping candidates for the baseline: the position-target quintic to
/// `(s_stop, 0, 0)` at every terminal time of the grid, for each lateral
/// target in `d_ends` (a stop already passed is a hold where the device is).
fn push_stop_candidates(
    specs: &mut Vec<CandidateSpec>,
    times: &mut Vec<f64>,
    sampling: &amble_sampling::SamplingConfig,
    start: &FrenetStart,
    s_stop: f64,
    d_ends: [f64; 2],
) {
    let s1 = s_stop.max(start.s);
    sampling.terminal_times_into(times);
    for (i, &t_end) in times.iter().enumerate() {
        for (j, d_end) in d_ends.into_iter().enumerate() {
            specs.push(CandidateSpec {
                t_end,
                longitudinal: Longitudinal::Position {
                    s1,
                    s_d1: 0.0,
                    s_dd1: 0.0,
                },
                d_end,
                index: [
                    u16::try_from(i).unwrap_or(u16::MAX),
                    u16::MAX - 1,
                    u16::try_from(j).unwrap_or(u16::MAX),
                ],
            });
        }
    }
}

/// Copies row `c` of a batch into trajectory points at `t0 + k·dt`.
pub(crate) fn write_row(batch: &CandidateBatch, c: usize, t0: f64, out: &mut Vec<TrajectoryPoint>) {
    out.clear();
    let r = batch.row(c);
    for (k, i) in r.enumerate() {
        out.push(TrajectoryPoint {
            t: t0 + k as f64 * batch.dt,
            s: batch.s[i],
            s_d: batch.s_d[i],
            s_dd: batch.s_dd[i],
            s_ddd: batch.s_ddd[i],
            d: batch.d[i],
            d_d: batch.d_d[i],
            d_dd: batch.d_dd[i],
            d_ddd: batch.d_ddd[i],
            d_p: batch.d_p[i],
            d_pp: batch.d_pp[i],
            x: batch.x[i],
            y: batch.y[i],
            theta: batch.theta[i],
            kappa: batch.kappa[i],
            v: batch.v[i],
            a: batch.a[i],
        });
    }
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

//! The proposed method's wiring: endpoint regulation (amble-regulation),
//! the batched momentum-aware refinement and the constrained polish
//! (amble-momentum), with the world seen through [`WorldEnv`].

use amble_device::{DeviceKind, DeviceModel};
use amble_feasibility::{Checker, FeasibilityReport};
use amble_momentum::{
    Environment, ForceLaw, FrenetAgent, PolishLimits, Refiner, SharedInputs, SolverStatus,
    TerminalTarget,
};
use amble_regulation::{CycleInput, LateralOrigin, PreviousPlan, Regulator};
use amble_sampling::{CandidateBatch, CandidateSpec, FrenetStart};
use amble_select::{beyond, write_row};
use amble_world::{DeviceOnPath, PathBlockage, SpeedUpProfile, StopProfile, World};

use crate::config::PlannerConfig;
use crate::error::PlannerError;
use crate::plan::{Plan, PlanStatus, PlanningState, PolishRecord, TrajectoryPoint};

/// Time over which the start-up ramp's acceleration builds up to `a_c`, s
/// ([`SpeedUpProfile::jerk`] `= a_c / RAMP_ONSET`).
const RAMP_ONSET: f64 = 1.0;

/// The world as the momentum objective sees it (ALGORITHM.md §3).
struct WorldEnv<'a> {
    world: &'a World,
    /// Arc length at the cycle's start, m (where `β` is read).
    s0: f64,
    /// `d_c = 0` (the reference path) instead of the corridor centre.
    centre_on_reference: bool,
    /// Offset of the corridor cue's minimum from the lateral origin: the
    /// regulation's free nominal offset `d_nom − d_o` (0 without regulation).
    centre_offset: f64,
    v_nom: f64,
    gamma: f64,
    clearance: f64,
    obstacles: &'a [Vec<FrenetAgent>],
    sigma2: &'a [f64],
    /// The interaction force law ([`InteractionConfig::force_law`](amble_momentum::InteractionConfig::force_law)).
    force: ForceLaw,
    /// The task's stop (destination, route end): caps `v_des(s)`.
    stop: Option<StopProfile>,
    /// The start-up ramp from the cycle's start: caps `v_des(s)`
    /// ([`PlannerConfig::pace_ramp`]).
    ramp: Option<SpeedUpProfile>,
    /// `β` read at `s0` for the whole horizon
    /// ([`PlannerConfig::surface_at_start`]) rather than at each `s`.
    surface_at_start: bool,
}

impl Environment for WorldEnv<'_> {
    /// `v_des(β(s))` at the iterate's own `s` (the paper's `β(s(t))`), or
    /// at the cycle's start `s0` with
    /// [`PlannerConfig::surface_at_start`]; capped below the pace by the
    /// start-up ramp ([`PlannerConfig::pace_ramp`]).
    ///
    /// Where the task asks for a stop, the pace is capped by the stop's
    /// profile at the iterate's own `s` ([`StopProfile::speed_cap`]), so
    /// the cue brakes toward the stop rather than pushing past it.
    fn v_des(&self, s: f64) -> f64 {
        let at = if self.surface_at_start { self.s0 } else { s };
        let pace = (self.v_nom * (1.0 - self.gamma * self.world.surface.beta(at))).max(0.0);
        let pace = match &self.ramp {
            Some(ramp) => pace.min(ramp.speed_cap(s)),
            None => pace,
        };
        match &self.stop {
            Some(stop) => pace.min(stop.speed_cap(s)),
            None => pace,
        }
    }

    fn d_centre(&self, s: f64) -> f64 {
        let origin = if self.centre_on_reference {
            0.0
        } else {
            self.world.corridor.centre(s)
        };
        origin + self.centre_offset
    }

    fn d_bounds(&self, s: f64) -> (f64, f64) {
        let corridor = &self.world.corridor;
        corridor.narrowed(s, self.clearance).unwrap_or_else(|| {
            let c = corridor.centre(s);
            (c, c)
        })
    }

    /// `F_int` of the agents placed at step `k` ([`ForceLaw::force`]).
    fn interaction(&self, k: usize, p: [f64; 2], v: [f64; 2]) -> [f64; 2] {
        match self.obstacles.get(k).filter(|l| !l.is_empty()) {
            Some(list) => self.force.force(list, p, v),
            None => [0.0, 0.0],
        }
    }

    fn sigma2(&self, k: usize) -> f64 {
        self.sigma2.get(k).copied().unwrap_or(0.0)
    }
}

/// State and buffers of the proposed method, reused across cycles.
pub(crate) struct Proposed {
    regulator: Regulator,
    refiner: Refiner,
    targets: Vec<TerminalTarget>,
    eta_ref: Vec<[f64; 4]>,
    objective: Vec<f64>,
    refined_ok: bool,
    prev: [Vec<f64>; 6],
    obstacles: Vec<Vec<FrenetAgent>>,
    sigma2: Vec<f64>,
    shared: Option<SharedInputs>,
    /// `shared` holds this cycle's inputs (its last reset passed the checks).
    shared_ok: bool,
    /// Every term of `J` per candidate, from the last refinement.
    terms: Vec<amble_momentum::ObjectiveTerms>,
    v_nom: f64,
    /// The start-up ramp of this cycle (`None`: off, or not refined yet).
    ramp: Option<SpeedUpProfile>,
    /// The lateral origin is the reference path (`d = 0`), not the corridor
    /// centre: for the lattice ([`LateralOrigin`]) and the corridor cue alike.
    centre_on_reference: bool,
    /// `d_nom − d_o` of the last regulation (ALGORITHM.md §2b item 1): where
    /// the corridor cue pulls. 0 when the method does not regulate.
    centre_offset: f64,
    /// The obstacles' extents in the path frame (what blocks the nominal
    /// motion, ALGORITHM.md §2b item 1).
    blockage: PathBlockage,
    /// Arc length at the start of the last refinement, m.
    s0: f64,
    /// The stop of the last regulation (destination, route end).
    stop: Option<StopProfile>,
    /// Indices of the agents the environment terms see this cycle
    /// ([`amble_feasibility::agents_within`]).
    near: Vec<usize>,
    /// Each of `near`'s agents' last projection `s` while the environment
    /// is built: the next step's warm start.
    hints: Vec<f64>,
}

impl Proposed {
    pub(crate) fn new(config: &PlannerConfig, device: &DeviceModel) -> Result<Self, PlannerError> {
        let mut regulation = config.regulation.clone();
        if regulation.lateral_origin == LateralOrigin::Auto {
            regulation.lateral_origin = match device.kind {
                DeviceKind::Vehicle => LateralOrigin::Reference,
                _ => LateralOrigin::CorridorCentre,
            };
        }
        let capacity = config.max_candidates();
        let samples = config.sampling.grid().samples();
        let mut refiner = Refiner::new(config.momentum.clone())?;
        refiner.reserve(capacity, samples);
        // the planner calls it inside its pool
        refiner.set_parallel(config.threads != 1);
        Ok(Self {
            centre_on_reference: regulation.lateral_origin == LateralOrigin::Reference,
            centre_offset: 0.0,
            s0: 0.0,
            stop: None,
            regulator: Regulator::new(regulation)?,
            refiner,
            targets: Vec::with_capacity(capacity),
            eta_ref: Vec::with_capacity(capacity),
            objective: Vec::with_capacity(capacity),
            refined_ok: false,
            prev: Default::default(),
            obstacles: Vec::new(),
            sigma2: Vec::new(),
            shared: None,
            shared_ok: false,
            terms: Vec::with_capacity(capacity),
            v_nom: 0.0,
            ramp: None,
            blockage: PathBlockage::default(),
            near: Vec::new(),
            hints: Vec::new(),
        })
    }

    /// Marks this cycle's refinement as not run (skipped for the time
    /// budget): [`objective`](Self::objective) is then `None`.
    pub(crate) fn skip_refinement(&mut self) {
        self.refined_ok = false;
    }

    /// The refined objective `J/m` per candidate, if the last refinement ran.
    pub(crate) fn objective(&self) -> Option<&[f64]> {
        self.refined_ok.then_some(self.objective.as_slice())
    }

    /// Endpoint regulation into `specs` and `r_ep`; returns the number of
    /// lattice points dropped for an impossible speed.
    #[expect(
        clippy::too_many_arguments,
        reason = "one cycle's inputs, passed through"
    )]
    pub(crate) fn regulate(
        &mut self,
        start: &FrenetStart,
        previous: Option<&Plan>,
        state: &PlanningState,
        world: &World,
        device: &DeviceModel,
        cfg: &PlannerConfig,
        v_limit: f64,
        stop: Option<StopProfile>,
        specs: &mut Vec<CandidateSpec>,
        r_ep: &mut Vec<f64>,
    ) -> usize {
        self.eta_ref.clear();
        self.stop = stop;
        let margin = cfg.feasibility.safety_margin;
        let Ok(limits) = amble_regulation::Limits::new(
            v_limit,
            device.limits.a_max,
            device.half_width(),
            margin,
        ) else {
            return 0;
        };
        let v_des = (state.desired_speed * (1.0 - cfg.surface_gamma * world.surface.beta(start.s)))
            .clamp(0.0, v_limit);
        let t0 = state.t;
        let horizon = cfg.sampling.horizon;
        let clearance = device.half_width() + margin;
        // every obstacle's extent in the path frame at four instants of
        // the horizon: the nominal path at offset d is blocked when it
        // overlaps one (ALGORITHM.md §2b item 1, "collision-free with the
        // safety margin")
        let on_path = DeviceOnPath {
            s: start.s,
            s_d: start.s_d,
            rear: start.s - device.bounding_radius(),
            clearance,
        };
        self.blockage.build(world, t0, horizon, &on_path);
        let blockage = &self.blockage;
        let free = |d: f64, s_from: f64, s_to: f64| blockage.is_free(d, s_from, s_to);
        let prev = previous_plan(&mut self.prev, previous, t0);
        let input = CycleInput {
            start: start.time_form(),
            previous: prev,
            v_des,
            limits,
            corridor: &world.corridor,
            stop,
        };
        let cluster = self.regulator.regulate(&input, &free);
        self.centre_offset = cluster
            .horizons
            .iter()
            .max_by(|a, b| a.t_end.total_cmp(&b.t_end))
            .filter(|h| h.nominal_free)
            .map_or(0.0, |h| h.nominal.d - h.d_c);
        specs.extend_from_slice(&cluster.specs);
        r_ep.extend_from_slice(&cluster.r_ep);
        self.eta_ref.extend_from_slice(&cluster.eta_ref);
        cluster.counts.impossible_speed
    }

    /// The obstacles in the Frenet frame per grid step (for `F_int`) and
    /// the shared uncertainty `σ²(t_k)` of the robustness term: the
    /// prediction variance of the moving agents, each weighted by how near
    /// it comes to the device's expected position at that step (the previous
    /// plan, continued at constant velocity; without one, constant velocity
    /// from `ξ0`), see [`InteractionConfig::uncertainty_weight`](amble_momentum::InteractionConfig::uncertainty_weight).
    #[expect(
        clippy::too_many_arguments,
        reason = "one cycle's inputs, passed through"
    )]
    fn build_environment(
        &mut self,
        state: &PlanningState,
        world: &World,
        cfg: &PlannerConfig,
        samples: usize,
        start: &FrenetStart,
        previous: Option<&Plan>,
        device_radius: f64,
    ) {
        let ic = cfg.interaction;
        self.obstacles.resize_with(samples, Vec::new);
        self.sigma2.clear();
        let dt = cfg.sampling.dt;
        let c = &state.cartesian;
        let p = &cfg.prediction;
        let previous = previous.filter(|p| p.status == PlanStatus::Ok);
        // the agents' broad phase: only those that can come within the
        // interaction radius over the horizon (the test below, per step)
        let t_last = state.t + samples.saturating_sub(1) as f64 * dt;
        amble_feasibility::agents_within(
            world,
            state.t,
            t_last,
            [c.x, c.y],
            ic.radius,
            &mut self.near,
        );
        self.hints.clear();
        // room for every agent of the world, as `near` has: no warm cycle
        // grows it (`tests/alloc`)
        self.hints.reserve(world.obstacles.len());
        self.hints.resize(self.near.len(), start.s);
        for k in 0..samples {
            let list = &mut self.obstacles[k];
            list.clear();
            list.reserve(world.obstacles.len());
            let t = state.t + k as f64 * dt;
            let expected = match previous.and_then(|p| p.trajectory.last().map(|l| (p, l))) {
                Some((_, last)) if t > last.t => {
                    let extra = t - last.t;
                    [last.s + last.s_d * extra, last.d + last.d_d * extra]
                }
                Some((p, _)) => p.sample_at(t).map_or([start.s, start.d], |q| [q.s, q.d]),
                None => [start.s + start.s_d * k as f64 * dt, start.d],
            };
            let mut near = 0.0_f64;
            for (o, hint) in self
                .near
                .iter()
                .map(|&i| &world.obstacles[i])
                .zip(&mut self.hints)
            {
                let Some(st) = o.state_at(t) else { continue };
                let radius = o.bounding_radius();
                if !ic.reaches([st.pose.x - c.x, st.pose.y - c.y], radius) {
                    continue;
                }
                // warm-started from the agent's own projection a step
                // earlier (it moves centimetres; the device's `s` may be
                // metres away, and the search window grows with the gap)
                let pr = world.reference.project(st.pose.x, st.pose.y, Some(*hint));
                *hint = pr.s;
                let th = world.reference.eval(pr.s).theta;
                let agent =
                    FrenetAgent::new((pr.s, pr.d), th, st.velocity, radius, device_radius, &ic);
                if !o.is_static() {
                    let gap = agent.gap_to(expected);
                    near = near.max(ic.uncertainty_weight(gap));
                }
                list.push(agent);
            }
            let sigma = p.sigma0 + p.sigma_rate * k as f64 * dt;
            self.sigma2.push(sigma * sigma * near);
        }
    }

    /// Batched refinement of every candidate in place.
    #[expect(
        clippy::too_many_arguments,
        reason = "one cycle's inputs, passed through"
    )]
    pub(crate) fn refine(
        &mut self,
        batch: &mut CandidateBatch,
        start: &FrenetStart,
        previous: Option<&Plan>,
        state: &PlanningState,
        world: &World,
        device: &DeviceModel,
        cfg: &PlannerConfig,
    ) {
        self.refined_ok = false;
        let samples = batch.samples;
        let xi0 = start.time_form();
        let dt = batch.dt;
        let v_bar = (0..samples).map(|k| match previous.filter(|p| p.status == PlanStatus::Ok) {
            Some(p) => p
                .sample_at(state.t + k as f64 * dt)
                .map_or([xi0.s_d, xi0.d_d], |q| [q.s_d, q.d_d]),
            None => [xi0.s_d, xi0.d_d],
        });
        let mass = device.total_mass();
        let shared = match &mut self.shared {
            Some(shared) => shared.reset(xi0, v_bar, mass).is_ok(),
            slot @ None => SharedInputs::new(xi0, v_bar.collect(), mass)
                .map(|s| *slot = Some(s))
                .is_ok(),
        };
        self.shared_ok = shared;
        if !shared {
            return;
        }
        // the previous plan's jerk at t0, which the first jerk of every
        // refined plan is kept close to (MomentumConfig::jerk_continuity)
        if let Some(shared) = self.shared.as_mut() {
            shared.set_previous_jerk(
                previous
                    .filter(|p| p.status == PlanStatus::Ok)
                    .and_then(|p| p.sample_at(state.t))
                    .map(|q| [q.s_ddd, q.d_ddd]),
            );
        }
        self.build_environment(
            state,
            world,
            cfg,
            samples,
            start,
            previous,
            device.bounding_radius(),
        );
        self.v_nom = state.desired_speed;
        self.s0 = start.s;
        self.ramp = (cfg.pace_ramp > 0.0).then(|| {
            let accel = (cfg.pace_ramp * device.limits.a_max).min(cfg.regulation.comfort_accel);
            SpeedUpProfile {
                s0: start.s,
                v0: start.s_d,
                a0: if cfg.pace_ramp_continue {
                    start.s_dd
                } else {
                    0.0
                },
                accel,
                jerk: accel / RAMP_ONSET,
            }
        });
        self.targets.clear();
        for c in 0..batch.len() {
            let own = TerminalTarget::from_row(batch, c, [0.0; 4]);
            let eta_ref = self.eta_ref.get(c).copied().unwrap_or(own.eta1);
            self.targets.push(TerminalTarget { eta_ref, ..own });
        }
        let env = WorldEnv {
            world,
            centre_on_reference: self.centre_on_reference,
            centre_offset: self.centre_offset,
            v_nom: self.v_nom,
            s0: self.s0,
            gamma: cfg.surface_gamma,
            clearance: device.half_width() + cfg.feasibility.safety_margin,
            obstacles: &self.obstacles,
            sigma2: &self.sigma2,
            force: cfg.interaction.force_law(),
            surface_at_start: cfg.surface_at_start,
            stop: self.stop,
            ramp: self.ramp,
        };
        let Some(shared) = self.shared.as_ref() else {
            return;
        };
        if self
            .refiner
            .refine_batch_into(batch, &self.targets, shared, &env, &mut self.terms)
            .is_ok()
        {
            self.objective.clear();
            self.objective
                .extend(self.terms.iter().map(|t| t.total / mass));
            self.refined_ok = true;
        }
    }

    /// Polishes candidate `c` with the inequality constraints; if the QP
    /// solves and the polished trajectory passes every check, it replaces
    /// `out`; otherwise `out` keeps the refined candidate.
    #[expect(
        clippy::too_many_arguments,
        reason = "one cycle's inputs, passed through"
    )]
    pub(crate) fn polish(
        &mut self,
        batch: &mut CandidateBatch,
        c: usize,
        state: &PlanningState,
        world: &World,
        device: &DeviceModel,
        cfg: &PlannerConfig,
        v_limit: f64,
        hard_end: f64,
        scratch: &mut CandidateBatch,
        checker: &mut Checker,
        report: &mut FeasibilityReport,
        out: &mut Vec<TrajectoryPoint>,
        previous: Option<PolishRecord>,
    ) -> PolishRecord {
        // the previous record's status string, reused (no allocation)
        let mut name = previous.map(|p| p.status).unwrap_or_default();
        name.clear();
        let record = |mut name: String, what: &str, iterations: u32, applied: bool| {
            name.push_str(what);
            PolishRecord {
                status: name,
                iterations,
                applied,
            }
        };
        let Some(shared) = self.shared.as_ref().filter(|_| self.shared_ok) else {
            return record(name, "NotRefined", 0, false);
        };
        let limits = PolishLimits {
            v_max: v_limit,
            a_max: device.limits.a_max,
            j_max_long: device.limits.j_long_max.unwrap_or(f64::INFINITY),
            j_max_lat: device.limits.j_lat_max.unwrap_or(f64::INFINITY),
        };
        let env = WorldEnv {
            world,
            centre_on_reference: self.centre_on_reference,
            centre_offset: self.centre_offset,
            v_nom: self.v_nom,
            s0: self.s0,
            gamma: cfg.surface_gamma,
            clearance: device.half_width() + cfg.feasibility.safety_margin,
            obstacles: &self.obstacles,
            sigma2: &self.sigma2,
            force: cfg.interaction.force_law(),
            surface_at_start: cfg.surface_at_start,
            stop: self.stop,
            ramp: self.ramp,
        };
        let Some(target) = self.targets.get(c).copied() else {
            return record(name, "NoTarget", 0, false);
        };
        let result = self
            .refiner
            .polish(batch, c, &target, shared, &env, &limits);
        let (status, iterations) = match &result {
            Ok(r) => (r.status, r.iterations),
            Err(_) => (SolverStatus::Unsolved, 0),
        };
        let mut applied = false;
        if status.is_solved() {
            scratch.copy_row_from(batch, c);
            amble_sampling::to_cartesian(scratch, &world.reference);
            checker.check(scratch, world, state.t, report);
            if report.feasible == 1 && !beyond(scratch, 0, hard_end) {
                write_row(scratch, 0, state.t, out);
                applied = true;
            }
        }
        record(name, status.name(), iterations, applied)
    }
}

/// The previous selected plan as slices (copied into reused buffers).
fn previous_plan<'a>(
    buf: &'a mut [Vec<f64>; 6],
    previous: Option<&Plan>,
    t0: f64,
) -> Option<PreviousPlan<'a>> {
    let p = previous.filter(|p| p.status == PlanStatus::Ok && p.trajectory.len() >= 2)?;
    for v in buf.iter_mut() {
        v.clear();
    }
    for q in &p.trajectory {
        for (v, x) in buf.iter_mut().zip([q.s, q.s_d, q.s_dd, q.d, q.d_d, q.d_dd]) {
            v.push(x);
        }
    }
    let dt = p.trajectory[1].t - p.trajectory[0].t;
    let [s, s_d, s_dd, d, d_d, d_dd] = buf;
    Some(PreviousPlan {
        dt,
        elapsed: t0 - p.t0,
        s,
        s_d,
        s_dd,
        d,
        d_d,
        d_dd,
    })
}

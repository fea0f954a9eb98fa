//! The proposed method's wiring: endpoint regulation (amble-regulation),
//! the batched momentum-aware refinement and the constrained polish
//! (amble-momentum), with the world seen through [`WorldEnv`].

use amble_device::DeviceModel;
use amble_feasibility::{Checker, FeasibilityReport};
use amble_momentum::{
    Environment, PolishLimits, Refiner, SharedInputs, SolverStatus, TerminalTarget,
};
use amble_path::FrenetState;
use amble_regulation::{CycleInput, PreviousPlan, Regulator};
use amble_sampling::{CandidateBatch, CandidateSpec, FrenetStart};
use amble_world::World;

use crate::config::PlannerConfig;
use crate::plan::{Plan, PlanStatus, PolishRecord, TrajectoryPoint};
use crate::planner::{PlannerError, PlanningState, write_row};

/// Bounded interaction force (paper eq. (int_main)):
/// `α(r, Δv) = ᾱ · σ((r0 − r)/σ_r) · (1 + c·max(Δv, 0))`, clipped to ᾱ,
/// with r the gap between the device's bounding disc and the obstacle's.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InteractionConfig {
    /// Bound ᾱ of the specific force, m/s².
    pub alpha_max: f64,
    /// Gap at which the force is half its bound, m.
    pub r0: f64,
    /// Width of the logistic ramp, m.
    pub sigma_r: f64,
    /// Closing-speed gain c, s/m.
    pub closing_gain: f64,
    /// Obstacles farther than this are ignored, m.
    pub radius: f64,
}

impl Default for InteractionConfig {
    fn default() -> Self {
        Self {
            alpha_max: 0.5,
            r0: 0.8,
            sigma_r: 0.25,
            closing_gain: 0.5,
            radius: 8.0,
        }
    }
}

/// An obstacle seen in the Frenet frame at one grid step.
#[derive(Debug, Clone, Copy)]
struct FrenetObstacle {
    s: f64,
    d: f64,
    v: [f64; 2],
    radius: f64,
}

/// The world as the momentum objective sees it (ALGORITHM.md §3).
struct WorldEnv<'a> {
    world: &'a World,
    v_nom: f64,
    gamma: f64,
    clearance: f64,
    device_radius: f64,
    obstacles: &'a [Vec<FrenetObstacle>],
    sigma2: &'a [f64],
    interaction: InteractionConfig,
}

impl Environment for WorldEnv<'_> {
    fn v_des(&self, s: f64) -> f64 {
        (self.v_nom * (1.0 - self.gamma * self.world.surface.beta(s))).max(0.0)
    }

    fn d_centre(&self, s: f64) -> f64 {
        self.world.corridor.centre(s)
    }

    fn d_bounds(&self, s: f64) -> (f64, f64) {
        let (r, l) = self.world.corridor.bounds(s);
        let (lo, hi) = (r + self.clearance, l - self.clearance);
        if lo <= hi {
            (lo, hi)
        } else {
            (0.5 * (r + l), 0.5 * (r + l))
        }
    }

    fn interaction(&self, k: usize, p: [f64; 2], v: [f64; 2]) -> [f64; 2] {
        let Some(list) = self.obstacles.get(k) else {
            return [0.0, 0.0];
        };
        let c = &self.interaction;
        let mut f = [0.0, 0.0];
        for o in list {
            let (ds, dd) = (p[0] - o.s, p[1] - o.d);
            let dist = ds.hypot(dd).max(1e-6);
            let n = [ds / dist, dd / dist];
            let gap = dist - o.radius - self.device_radius;
            let closing = -((v[0] - o.v[0]) * n[0] + (v[1] - o.v[1]) * n[1]);
            let ramp = 1.0 / (1.0 + ((gap - c.r0) / c.sigma_r).exp());
            let a =
                (c.alpha_max * ramp * (1.0 + c.closing_gain * closing.max(0.0))).min(c.alpha_max);
            f[0] += a * n[0];
            f[1] += a * n[1];
        }
        let norm = f[0].hypot(f[1]);
        if norm > c.alpha_max {
            let k = c.alpha_max / norm;
            [f[0] * k, f[1] * k]
        } else {
            f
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
    obstacles: Vec<Vec<FrenetObstacle>>,
    sigma2: Vec<f64>,
    shared: Option<SharedInputs>,
    v_nom: f64,
}

impl Proposed {
    pub(crate) fn new(config: &PlannerConfig, _device: &DeviceModel) -> Result<Self, PlannerError> {
        Ok(Self {
            regulator: Regulator::new(config.regulation.clone())?,
            refiner: Refiner::new(config.momentum.clone())?,
            targets: Vec::new(),
            eta_ref: Vec::new(),
            objective: Vec::new(),
            refined_ok: false,
            prev: Default::default(),
            obstacles: Vec::new(),
            sigma2: Vec::new(),
            shared: None,
            v_nom: 0.0,
        })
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
        specs: &mut Vec<CandidateSpec>,
        r_ep: &mut Vec<f64>,
    ) -> usize {
        self.eta_ref.clear();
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
        let free = |d: f64, s_from: f64, s_to: f64| {
            world.obstacles.iter().all(|o| {
                (0..=3).all(|i| {
                    let t = t0 + horizon * f64::from(i) / 3.0;
                    let Some(st) = o.state_at(t) else { return true };
                    let pr = world.reference.project(st.pose.x, st.pose.y, Some(start.s));
                    let r = o.bounding_radius();
                    pr.s < s_from - r || pr.s > s_to + r || (pr.d - d).abs() > r + clearance
                })
            })
        };
        let prev = previous_plan(&mut self.prev, previous, t0);
        let input = CycleInput {
            start: FrenetState {
                s: start.s,
                s_d: start.s_d,
                s_dd: start.s_dd,
                d: start.d,
                d_d: start.d_d,
                d_dd: start.d_dd,
            },
            previous: prev,
            v_des,
            limits,
            corridor: &world.corridor,
        };
        let cluster = self.regulator.regulate(&input, &free);
        specs.extend_from_slice(&cluster.specs);
        r_ep.extend_from_slice(&cluster.r_ep);
        self.eta_ref.extend_from_slice(&cluster.eta_ref);
        cluster.counts.impossible_speed
    }

    fn build_environment(
        &mut self,
        state: &PlanningState,
        world: &World,
        cfg: &PlannerConfig,
        samples: usize,
        s0: f64,
    ) {
        let ic = cfg.interaction;
        self.obstacles.resize_with(samples, Vec::new);
        self.sigma2.clear();
        let dt = cfg.sampling.dt;
        let c = &state.cartesian;
        let mut agents_near = false;
        for k in 0..samples {
            let list = &mut self.obstacles[k];
            list.clear();
            let t = state.t + k as f64 * dt;
            for o in &world.obstacles {
                let Some(st) = o.state_at(t) else { continue };
                if (st.pose.x - c.x).hypot(st.pose.y - c.y) > ic.radius + o.bounding_radius() {
                    continue;
                }
                let pr = world.reference.project(st.pose.x, st.pose.y, Some(s0));
                let th = world.reference.eval(pr.s).theta;
                let (sn, cs) = th.sin_cos();
                let v = [
                    st.velocity[0] * cs + st.velocity[1] * sn,
                    -st.velocity[0] * sn + st.velocity[1] * cs,
                ];
                if !o.is_static() {
                    agents_near = true;
                }
                list.push(FrenetObstacle {
                    s: pr.s,
                    d: pr.d,
                    v,
                    radius: o.bounding_radius(),
                });
            }
        }
        let p = &cfg.prediction;
        for k in 0..samples {
            let sigma = if agents_near {
                p.sigma0 + p.sigma_rate * k as f64 * dt
            } else {
                0.0
            };
            self.sigma2.push(sigma * sigma);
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
        let xi0 = FrenetState {
            s: start.s,
            s_d: start.s_d,
            s_dd: start.s_dd,
            d: start.d,
            d_d: start.d_d,
            d_dd: start.d_dd,
        };
        let dt = batch.dt;
        let v_bar: Vec<[f64; 2]> = (0..samples)
            .map(|k| match previous.filter(|p| p.status == PlanStatus::Ok) {
                Some(p) => p
                    .sample_at(state.t + k as f64 * dt)
                    .map_or([xi0.s_d, xi0.d_d], |q| [q.s_d, q.d_d]),
                None => [xi0.s_d, xi0.d_d],
            })
            .collect();
        let Ok(shared) = SharedInputs::new(xi0, v_bar, device.total_mass()) else {
            return;
        };
        self.build_environment(state, world, cfg, samples, start.s);
        self.v_nom = state.desired_speed;
        self.targets.clear();
        for c in 0..batch.len() {
            let own = TerminalTarget::from_row(batch, c, [0.0; 4]);
            let eta_ref = self.eta_ref.get(c).copied().unwrap_or(own.eta1);
            self.targets.push(TerminalTarget { eta_ref, ..own });
        }
        let env = WorldEnv {
            world,
            v_nom: self.v_nom,
            gamma: cfg.surface_gamma,
            clearance: device.half_width() + cfg.feasibility.safety_margin,
            device_radius: device.bounding_radius(),
            obstacles: &self.obstacles,
            sigma2: &self.sigma2,
            interaction: cfg.interaction,
        };
        if let Ok(stats) = self
            .refiner
            .refine_batch(batch, &self.targets, &shared, &env)
        {
            let m = device.total_mass();
            self.objective.clear();
            self.objective
                .extend(stats.terms.iter().map(|t| t.total / m));
            self.refined_ok = true;
        }
        self.shared = Some(shared);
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
        scratch: &mut CandidateBatch,
        checker: &mut Checker,
        report: &mut FeasibilityReport,
        out: &mut Vec<TrajectoryPoint>,
    ) -> PolishRecord {
        let Some(shared) = self.shared.as_ref() else {
            return PolishRecord {
                status: "NotRefined".into(),
                iterations: 0,
                applied: false,
            };
        };
        let limits = PolishLimits {
            v_max: v_limit,
            a_max: device.limits.a_max,
            j_max_long: device.limits.j_long_max.unwrap_or(f64::INFINITY),
            j_max_lat: device.limits.j_lat_max.unwrap_or(f64::INFINITY),
        };
        let env = WorldEnv {
            world,
            v_nom: self.v_nom,
            gamma: cfg.surface_gamma,
            clearance: device.half_width() + cfg.feasibility.safety_margin,
            device_radius: device.bounding_radius(),
            obstacles: &self.obstacles,
            sigma2: &self.sigma2,
            interaction: cfg.interaction,
        };
        let Some(target) = self.targets.get(c).copied() else {
            return PolishRecord {
                status: "NoTarget".into(),
                iterations: 0,
                applied: false,
            };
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
            copy_row(batch, c, scratch);
            amble_sampling::to_cartesian(scratch, &world.reference);
            checker.check(scratch, world, state.t, report);
            if report.feasible == 1 {
                write_row(scratch, 0, state.t, out);
                applied = true;
            }
        }
        PolishRecord {
            status: format!("{status:?}"),
            iterations,
            applied,
        }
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

/// Copies row `c` of `from` into `to` as its only candidate.
fn copy_row(from: &CandidateBatch, c: usize, to: &mut CandidateBatch) {
    to.clear();
    to.dt = from.dt;
    to.mode = from.mode;
    to.resize(1, from.samples);
    to.meta.push(from.meta[c]);
    to.converted[0] = from.converted[c];
    let r = from.row(c);
    let src = [
        &from.s,
        &from.s_d,
        &from.s_dd,
        &from.s_ddd,
        &from.d,
        &from.d_d,
        &from.d_dd,
        &from.d_ddd,
        &from.d_p,
        &from.d_pp,
        &from.x,
        &from.y,
        &from.theta,
        &from.kappa,
        &from.kappa_dot,
        &from.v,
        &from.a,
    ];
    for (dst, s) in to.per_sample_mut().into_iter().zip(src) {
        dst.copy_from_slice(&s[r.clone()]);
    }
}

//! What a planning cycle returns: the selected trajectory, every candidate's
//! record, the cost terms and a status.

use amble_feasibility::ReasonSet;
use amble_path::{CartesianState, FrenetState};

/// One sample of a planned trajectory, in both frames.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrajectoryPoint {
    /// Absolute time, s.
    pub t: f64,
    /// s, m.
    pub s: f64,
    /// ṡ, m/s.
    pub s_d: f64,
    /// s̈, m/s².
    pub s_dd: f64,
    /// s⃛, m/s³.
    pub s_ddd: f64,
    /// d, m.
    pub d: f64,
    /// ḋ, m/s.
    pub d_d: f64,
    /// d̈, m/s².
    pub d_dd: f64,
    /// d⃛, m/s³.
    pub d_ddd: f64,
    /// d′ = dd/ds.
    pub d_p: f64,
    /// d″, 1/m.
    pub d_pp: f64,
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// θ, rad.
    pub theta: f64,
    /// κ, 1/m.
    pub kappa: f64,
    /// v, m/s.
    pub v: f64,
    /// Tangential a, m/s².
    pub a: f64,
}

impl TrajectoryPoint {
    /// The Cartesian part.
    #[must_use]
    pub fn cartesian(&self) -> CartesianState {
        CartesianState {
            x: self.x,
            y: self.y,
            theta: self.theta,
            kappa: self.kappa,
            v: self.v,
            a: self.a,
        }
    }

    /// The Frenet (time-form) part.
    #[must_use]
    pub fn frenet(&self) -> FrenetState {
        FrenetState {
            s: self.s,
            s_d: self.s_d,
            s_dd: self.s_dd,
            d: self.d,
            d_d: self.d_d,
            d_dd: self.d_dd,
        }
    }
}

/// The outcome of a cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum PlanStatus {
    /// A feasible candidate was selected.
    Ok,
    /// No candidate was feasible: the trajectory is a stopping manoeuvre
    /// within the device limits.
    Emergency,
}

/// Status of the constrained polish of the winner (proposed method).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct PolishRecord {
    /// Solver status name (`Solved`, `AlmostSolved`, `Infeasible`, …).
    pub status: String,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Whether the polished trajectory replaced the refined one.
    pub applied: bool,
}

/// One candidate of the cycle, feasible or not.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct CandidateRecord {
    /// Terminal time T, s.
    pub t_end: f64,
    /// Endpoint `s(T)` of the sampled candidate (the trajectory's own value
    /// at T, before refinement), m.
    pub s_end: f64,
    /// Endpoint `d(T)` of the sampled candidate, m (its target `d1`, unless
    /// the sampler held the lateral offset of a candidate that barely moves).
    pub d_end: f64,
    /// Endpoint `s(T)` after refinement (equal to `s_end` without it), m.
    pub s_end_refined: f64,
    /// Endpoint `d(T)` after refinement, m.
    pub d_end_refined: f64,
    /// Terminal speed target ṡ1, m/s.
    pub s_d_end: f64,
    /// Indices in the generator's grid.
    pub index: [u16; 3],
    /// Failed checks (empty: feasible, if [`checked`](Self::checked)).
    pub failed: ReasonSet,
    /// Whether the candidate was checked at all (always, unless the planner
    /// runs [`FeasibilityMode::CheapestFirst`](crate::FeasibilityMode)).
    pub checked: bool,
    /// Total cost (`f64::INFINITY` if not evaluated).
    pub cost: f64,
    /// Endpoint regulation energy R_ep (0 for the baseline cluster).
    pub r_ep: f64,
}

/// The cost terms of the selected candidate (weighted values).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct CostTerms {
    /// Longitudinal jerk term.
    pub jerk_long: f64,
    /// Lateral jerk term.
    pub jerk_lat: f64,
    /// Velocity offset term.
    pub velocity_offset: f64,
    /// Distance-to-reference term.
    pub distance_to_reference: f64,
    /// Prediction (collision-probability proxy) term.
    pub prediction: f64,
    /// Momentum objective J (proposed method).
    pub momentum: f64,
    /// λ_ep R_ep.
    pub endpoint_regulation: f64,
    /// Sum.
    pub total: f64,
}

/// Wall time of each stage of the cycle, µs.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct StageTiming {
    /// Terminal sets and polynomial evaluation.
    pub sampling_us: f64,
    /// Endpoint regulation.
    pub regulation_us: f64,
    /// Batched momentum refinement.
    pub refinement_us: f64,
    /// Frenet → Cartesian conversion.
    pub conversion_us: f64,
    /// Kinematic checks and collision.
    pub feasibility_us: f64,
    /// Costs and selection.
    pub selection_us: f64,
    /// QP polish.
    pub polish_us: f64,
    /// Whole cycle.
    pub total_us: f64,
}

/// Everything one planning cycle produced.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Plan {
    /// Ok or Emergency.
    pub status: PlanStatus,
    /// Start time of the plan, s.
    pub t0: f64,
    /// The selected (or emergency) trajectory on the common grid.
    pub trajectory: Vec<TrajectoryPoint>,
    /// Index of the selected candidate in `candidates`.
    pub selected: Option<usize>,
    /// Every candidate of the cycle.
    pub candidates: Vec<CandidateRecord>,
    /// Cost terms of the selected candidate.
    pub cost: CostTerms,
    /// Candidates failing each reason (order of `Reason::ALL`).
    pub reason_counts: [usize; 8],
    /// Feasible candidates.
    pub feasible: usize,
    /// Candidates failing no check other than collision (the peer's
    /// "feasible", which counts collision separately).
    pub kinematic_feasible: usize,
    /// Lattice points dropped by regulation for an impossible speed.
    pub dropped: usize,
    /// R_ep of the selected candidate.
    pub r_ep: Option<f64>,
    /// Polish result (proposed method).
    pub polish: Option<PolishRecord>,
    /// Whether the lateral motion was sampled as d(s).
    pub low_speed: bool,
    /// The proposed method found no feasible refined candidate and chose
    /// among its regulated candidates as sampled, unrefined (the
    /// regulation-only selection, `Planner::plan_into`); `candidates` then
    /// describe that unrefined set. Always `false` for the baseline.
    pub fallback: bool,
    /// Stage timing.
    pub timing: StageTiming,
    /// Whether [`PlannerConfig::time_budget`](crate::PlannerConfig::time_budget)
    /// cut the cycle short (a stage skipped, or candidates left unevaluated
    /// that could have been cheaper than the one returned). Always `false`
    /// without a budget.
    pub budget_cut: bool,
}

impl Default for Plan {
    fn default() -> Self {
        Self {
            status: PlanStatus::Ok,
            t0: 0.0,
            trajectory: Vec::new(),
            selected: None,
            candidates: Vec::new(),
            cost: CostTerms::default(),
            reason_counts: [0; 8],
            feasible: 0,
            kinematic_feasible: 0,
            dropped: 0,
            r_ep: None,
            polish: None,
            low_speed: true,
            fallback: false,
            timing: StageTiming::default(),
            budget_cut: false,
        }
    }
}

impl Plan {
    /// The sample at absolute time `t` (linear interpolation; clamped to the
    /// plan's span). `None` for an empty plan.
    #[must_use]
    pub fn sample_at(&self, t: f64) -> Option<TrajectoryPoint> {
        let first = self.trajectory.first()?;
        if self.trajectory.len() == 1 || t <= first.t {
            return Some(*first);
        }
        let dt = self.trajectory[1].t - first.t;
        let pos = (t - first.t) / dt;
        let i = pos.floor() as usize;
        if i + 1 >= self.trajectory.len() {
            return self.trajectory.last().copied();
        }
        let w = pos - i as f64;
        let (a, b) = (&self.trajectory[i], &self.trajectory[i + 1]);
        if w < 1e-9 {
            return Some(*a);
        }
        let l = |x: f64, y: f64| x + w * (y - x);
        Some(TrajectoryPoint {
            t,
            s: l(a.s, b.s),
            s_d: l(a.s_d, b.s_d),
            s_dd: l(a.s_dd, b.s_dd),
            s_ddd: l(a.s_ddd, b.s_ddd),
            d: l(a.d, b.d),
            d_d: l(a.d_d, b.d_d),
            d_dd: l(a.d_dd, b.d_dd),
            d_ddd: l(a.d_ddd, b.d_ddd),
            d_p: l(a.d_p, b.d_p),
            d_pp: l(a.d_pp, b.d_pp),
            x: l(a.x, b.x),
            y: l(a.y, b.y),
            theta: a.theta + w * amble_path::wrap_angle(b.theta - a.theta),
            kappa: l(a.kappa, b.kappa),
            v: l(a.v, b.v),
            a: l(a.a, b.a),
        })
    }
}

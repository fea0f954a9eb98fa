//! What a planning cycle takes ([`PlanningState`]) and returns ([`Plan`]):
//! the selected trajectory, every candidate's record, the cost terms and a
//! status.

use amble_feasibility::ReasonSet;
use amble_path::CartesianState;
pub use amble_select::{CostTerms, TrajectoryPoint};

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
    /// destination; [`Planner::stop_at`](crate::Planner::stop_at)), m. `None`: drive on. Either way
    /// the planner stops before the end of the mapped route
    /// ([`crate::task::hard_end`]).
    pub stop_at: Option<f64>,
    /// Where the destination lies across the path
    /// ([`Planner::goal_window`](crate::Planner::goal_window)): a plan that
    /// passes it by costs more. `None`: no such preference.
    pub goal: Option<amble_select::GoalWindow>,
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
    /// Total cost (`f64::INFINITY` if not evaluated). With every
    /// candidate checked, a candidate that failed a check holds its cost
    /// without the prediction term (a lower bound: it cannot be selected,
    /// so the term is not evaluated for it).
    pub cost: f64,
    /// Endpoint regulation energy R_ep (0 for the baseline cluster).
    pub r_ep: f64,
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
    /// Every candidate of the cycle. When a refining method found no
    /// feasible refined candidate and tried its unrefined fallback (no time
    /// budget set), these, `reason_counts`, `feasible` and
    /// `kinematic_feasible` describe the fallback's unrefined set, whether
    /// or not it found a plan (`fallback` true), so an emergency cycle's
    /// counts are the unrefined set's. When the refined winner passed the
    /// goal by and the unrefined set was tried too, they describe the set
    /// whose choice was kept.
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
    /// A refining method (the proposed one, or the momentum-only
    /// ablation) chose among its regulated candidates as sampled,
    /// unrefined (the regulation-only selection, `Planner::plan_into`): it
    /// found no feasible refined candidate, or its refined winner passed
    /// the goal by and the unrefined choice misses it less
    /// (`CostTerms::goal_miss`); `candidates` then describe that unrefined
    /// set. Always `false` for the baseline and the regulation-only
    /// ablation.
    pub fallback: bool,
    /// Stage timing.
    pub timing: StageTiming,
    /// Whether [`PlannerConfig::time_budget`](crate::PlannerConfig::time_budget)
    /// cut the cycle short (a stage skipped, or candidates left unevaluated
    /// that could have been cheaper than the one returned). Always `false`
    /// without a budget.
    pub budget_cut: bool,
    /// An emergency cycle (every candidate fails a check) whose plan is
    /// not the stop but the candidate that meets its first obstacle latest
    /// ([`amble_select::Evasion`]): the stop would have collided sooner.
    pub evasive: bool,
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
            evasive: false,
        }
    }
}

impl Plan {
    /// The sample at absolute time `t` (linear interpolation; clamped to the
    /// plan's span). `None` for an empty plan.
    #[must_use]
    pub fn sample_at(&self, t: f64) -> Option<TrajectoryPoint> {
        amble_select::sample_at(&self.trajectory, t)
    }
}

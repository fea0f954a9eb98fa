//! What a planning cycle decides from its candidate set (ALGORITHM.md §5):
//! the candidates' costs (the peer's weighted sum, the prediction term and
//! what each method adds), the selection of the cheapest feasible one
//! (every candidate checked, cheapest first, or under a time budget), the
//! emergency stop when none is feasible, what the task asks of the speed
//! (the desired pace, the stop at a destination, the route's hard end),
//! and the plan's samples written from the batch.
//!
//! Both methods share every item here; the facade (`amble`) wires them
//! into a cycle.

pub mod cost;
pub mod emergency;
pub mod evade;
#[cfg(test)]
mod fixture;
pub mod select;
pub mod task;
pub mod trajectory;

pub use cost::{
    CostContext, CostTerms, CostWeights, GOAL_MISS_COST, PREDICTION_CUTOFF, PredictionConfig,
    PredictionField, Ranking, baseline_terms,
};
pub use emergency::{EmergencyStop, PAST_END_WEIGHT, StopInput};
pub use evade::{Checked, Evasion};
pub use select::{
    Lazy, Prediction, beyond, budgeted_selection, cheapest_feasible, check_one, cost_every,
    mark_all_beyond, mark_beyond,
};
pub use task::{DesiredSpeedRule, GoalWindow, TaskConfig};
pub use trajectory::{TrajectoryPoint, sample_at, write_row};

//! Why a planner could not be built ([`PlannerError`]) and why a planning
//! request was refused ([`PlanError`]).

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
    /// The thread pool of [`PlannerConfig::threads`](crate::PlannerConfig::threads) could not be started.
    #[error("planner configuration: `threads` = {threads}: {source}")]
    Threads {
        /// The requested count.
        threads: usize,
        /// rayon's error.
        source: rayon::ThreadPoolBuildError,
    },
}

/// A planning request was refused at the API boundary (the planner never
/// fails on what it finds; that is [`PlanStatus::Emergency`](crate::PlanStatus::Emergency)).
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
    /// [`Planner::plan_into`](crate::Planner::plan_into) for the bounds): a cycle's arithmetic would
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

//! Closed-loop simulation and the metrics of METRICS.md.
//!
//! [`run`] replans every `replan_every` steps, executes the first `dt` of
//! each plan exactly (ALGORITHM.md §6), moves the obstacles along their
//! recorded trajectories, and stops at the goal, a collision or the time
//! limit. [`RunResult::write`] writes `metrics.json`, `trajectory.csv` and
//! `cycles.jsonl`.

pub mod metrics;
mod setup;
mod sim;
mod write;

pub use metrics::Metrics;
pub use setup::{ConfigSource, DeviceSource, default_device, simulate};
pub use sim::{AT_REST_SPEED, CycleRecord, ExecutedStep, RunResult, SimConfig, StopReason, run};
pub use write::{TRAJECTORY_COLUMN_COUNT, TRAJECTORY_COLUMNS};

/// What can go wrong running a scenario.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The planner refused its input.
    #[error("planning cycle at t = {t:.2} s: {source}")]
    Plan {
        /// Time of the cycle.
        t: f64,
        /// The planner's error.
        source: amble::PlanError,
    },
    /// The initial state cannot be expressed on the reference path.
    #[error("initial state of `{scenario}`: {source}")]
    Initial {
        /// Scenario name.
        scenario: String,
        /// The conversion error.
        source: amble::path::Error,
    },
    /// The simulation settings are invalid.
    #[error("simulation setting `{field}` is invalid: {reason}")]
    Setting {
        /// Field.
        field: &'static str,
        /// Why.
        reason: &'static str,
    },
    /// The device file does not load.
    #[error(transparent)]
    Device(#[from] amble::device::Error),
    /// The planner configuration file does not load or holds a bad value.
    #[error(transparent)]
    Config(#[from] amble::ConfigError),
    /// The planner refuses its configuration with this device.
    #[error(transparent)]
    Planner(#[from] amble::PlannerError),
    /// Writing the result files failed.
    #[error("writing {path}: {source}")]
    Io {
        /// File.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;

//! Amble: smooth, temporally consistent trajectories for assistive
//! navigation (smart walkers, guide robots), by the Frenet-frame sampling
//! planner of the paper with endpoint regulation and momentum-aware
//! optimisation, and the peer's baseline (Frenetix) beside it.
//!
//! This facade re-exports each layer as a module and adds only the wiring:
//! [`PlannerConfig`] gathers every layer's settings, [`Planner`] runs one
//! planning cycle (ALGORITHM.md §0) by calling the layers in turn, and
//! [`Session`] drives it from a device's measurements.
//!
//! A device builds its world from live data and drives a [`Session`],
//! which keeps the previous plan and chooses each cycle's start state
//! (`examples/walker_live.rs` runs a walker this way):
//!
//! ```
//! use amble::prelude::*;
//! let world = WorldBuilder::new(vec![[0.0, 0.0], [20.0, 0.0], [30.0, 4.0]])
//!     .constant_widths(1.2, 1.2)
//!     .static_circle("bollard", [6.0, 0.4], 0.15)
//!     .agent(TrackedAgent::constant_velocity([14.0, -0.6], [-0.9, 0.0], 0.3))
//!     .build()?;
//! let planner = Planner::new(PlannerConfig::for_method(Method::Proposed),
//!     amble::device::bundled_walker())?;
//! let mut session = Session::new(planner);
//! let m = Measurement { t: 0.0, x: 1.0, y: 0.1, heading: 0.0, speed: 0.8, accel: 0.0 };
//! let cycle = session.cycle(&m, &world)?;
//! assert_eq!(cycle.plan.status, PlanStatus::Ok);
//! assert!(matches!(cycle.mode, StartMode::Reinitialised(_))); // the first cycle
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! With the `scenario` feature (on by default), `amble::scenario` loads
//! CommonRoad and walkway files, and one cycle can be run by hand:
//!
//! ```
//! # #[cfg(feature = "scenario")] {
//! use amble::prelude::*;
//! let scenario = amble::scenario::load(concat!(env!("CARGO_MANIFEST_DIR"),
//!     "/../../scenarios/walkway/corridor_pedestrians.toml"))?;
//! let mut planner = Planner::new(PlannerConfig::for_method(Method::Proposed),
//!     amble::device::bundled_walker())?;
//! let start = planner.initial_point(&scenario.task.initial, scenario.task.t0, &scenario.world)?;
//! let state = PlanningState { t: scenario.task.t0, cartesian: start.cartesian(),
//!     frenet: Some(start), desired_speed: 1.0, stop_at: None, goal: None };
//! let plan = planner.plan(&state, &scenario.world, None)?;
//! assert_eq!(plan.status, PlanStatus::Ok);
//! # }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod config;
mod config_check;
pub mod config_doc;
mod error;
mod plan;
mod planner;
mod proposed;
mod session;

pub use amble_device as device;
pub use amble_feasibility as feasibility;
pub use amble_momentum as momentum;
pub use amble_path as path;
pub use amble_regulation as regulation;
pub use amble_sampling as sampling;
#[cfg(feature = "scenario")]
pub use amble_scenario as scenario;
pub use amble_select as select;
pub use amble_select::task;
pub use amble_world as world;

pub use config::{
    ConfigError, CostWeights, FeasibilityMode, InteractionConfig, LateralRange, MAX_THREADS,
    Method, PlannerConfig, PredictionConfig,
};
pub use config_check::{MAX_CANDIDATES, MAX_STEPS};
pub use error::{PlanError, PlannerError};
pub use plan::{
    CandidateRecord, CostTerms, Plan, PlanStatus, PlanningState, PolishRecord, StageTiming,
    TrajectoryPoint,
};
pub use planner::Planner;
pub use session::{CycleReport, Measurement, Reinit, Session, SessionError, StartMode, Tolerance};

/// The handful of names most users need.
pub mod prelude {
    pub use crate::{
        Measurement, Method, Plan, PlanStatus, Planner, PlannerConfig, PlanningState, Session,
        StartMode, TrajectoryPoint,
    };
    pub use amble_device::DeviceModel;
    pub use amble_path::{CartesianState, FrenetState};
    pub use amble_world::{Task, TrackedAgent, World, WorldBuilder};
}

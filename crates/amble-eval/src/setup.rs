//! How a closed-loop run is set up from what a user names: a method, a
//! device (bundled or a file), a configuration file and the loop's
//! settings. `cargo xtask simulate` and the Python `amble.simulate` both
//! go through [`simulate`], so their figures are the same.

use std::path::PathBuf;

use amble::device::{DeviceKind, DeviceModel};
use amble::scenario::{Format, Scenario};
use amble::{Method, Planner, PlannerConfig};

use crate::Result;
use crate::sim::{RunResult, SimConfig, run};

/// Where a run's device model comes from.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum DeviceSource {
    /// The bundled device that fits the scenario: the walker for a walkway
    /// file, the car for a CommonRoad file ([`default_device`]); the walker
    /// where there is no scenario.
    #[default]
    Default,
    /// The bundled walker (`devices/walker.toml` + `devices/walker.urdf`).
    Walker,
    /// The bundled CommonRoad car (`devices/vehicle.toml`).
    Vehicle,
    /// A TOML profile, or a URDF alone (mass and footprint from it, the
    /// walker's default limits and pace).
    File(PathBuf),
}

impl DeviceSource {
    /// `"walker"`, `"car"` (or `"vehicle"`) name the bundled devices;
    /// anything else is a file path.
    #[must_use]
    pub fn parse(name: &str) -> Self {
        match name {
            "walker" => Self::Walker,
            "car" | "vehicle" => Self::Vehicle,
            path => Self::File(PathBuf::from(path)),
        }
    }

    /// The device model, and whether it came from a URDF alone (so that
    /// the caller can say its limits are the walker's defaults).
    ///
    /// # Errors
    /// [`Error::Device`](crate::Error::Device): the file does not load (the message names it).
    pub fn load(&self, scenario: Option<&Scenario>) -> Result<(DeviceModel, bool)> {
        Ok(match self {
            Self::Default => (
                scenario.map_or_else(amble::device::bundled_walker, default_device),
                false,
            ),
            Self::Walker => (amble::device::bundled_walker(), false),
            Self::Vehicle => (amble::device::bundled_vehicle(), false),
            Self::File(p) => DeviceModel::from_file(p, DeviceKind::Walker)?,
        })
    }
}

/// The bundled device a scenario runs with unless told otherwise: the
/// walker for a walkway file, the car for a CommonRoad file.
#[must_use]
pub fn default_device(scenario: &Scenario) -> DeviceModel {
    match scenario.format {
        Format::Walkway => amble::device::bundled_walker(),
        _ => amble::device::bundled_vehicle(),
    }
}

/// The planner settings a user names: a configuration file (or the
/// defaults) with the method, and optionally the thread count and the
/// cycle's time budget, put over it.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigSource {
    /// A planner configuration in TOML; `None`: `PlannerConfig::default()`.
    pub file: Option<PathBuf>,
    /// The method, which replaces the file's.
    pub method: Method,
    /// `PlannerConfig::threads`, if given.
    pub threads: Option<usize>,
    /// `PlannerConfig::time_budget`, s, if given.
    pub time_budget: Option<f64>,
}

impl ConfigSource {
    /// The defaults with `method`: no file, no thread count or time
    /// budget over them.
    #[must_use]
    pub fn new(method: Method) -> Self {
        Self {
            file: None,
            method,
            threads: None,
            time_budget: None,
        }
    }

    /// The checked configuration.
    ///
    /// # Errors
    /// [`Error::Config`](crate::Error::Config): the file does not load, or a value (the time
    /// budget among them) is invalid; the message names the file and the
    /// field.
    pub fn load(&self) -> Result<PlannerConfig> {
        let mut cfg = match &self.file {
            Some(p) => PlannerConfig::from_file(p)?,
            None => PlannerConfig::default(),
        };
        cfg.method = self.method;
        if let Some(threads) = self.threads {
            cfg.threads = threads;
        }
        if let Some(budget) = self.time_budget {
            cfg.time_budget = Some(budget);
            cfg.validate("--time-budget")?;
        }
        Ok(cfg)
    }
}

/// Runs `scenario` in closed loop with a planner built from `device` and
/// `config` ([`run`] without kept plans; `progress(step, total)` after
/// every step).
///
/// # Errors
/// [`Error::Planner`](crate::Error::Planner) for a configuration the planner refuses (with this
/// device), and those of [`run`].
pub fn simulate(
    scenario: &Scenario,
    device: DeviceModel,
    config: PlannerConfig,
    sim: &SimConfig,
    progress: impl FnMut(usize, usize),
) -> Result<RunResult> {
    let mut planner = Planner::new(config, device)?;
    run(scenario, &mut planner, sim, false, progress)
}

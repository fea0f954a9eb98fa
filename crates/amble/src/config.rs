//! Planner configuration: the method, and every parameter of every stage,
//! with defaults. Loaded from TOML (`deny_unknown_fields`, so a typo is an
//! error naming the field and line, not a silently ignored setting).

use std::path::Path;

pub use amble_momentum::InteractionConfig;
pub use amble_select::{CostWeights, PredictionConfig};

/// Which planner runs (ALGORITHM.md §0).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The peer's method (Frenetix): independent terminal grid, jerk-based cost.
    Baseline,
    /// Endpoint regulation + momentum-aware refinement (the paper's method).
    Proposed,
    /// Ablation: regulated endpoints, no refinement, baseline cost + λ_ep R_ep.
    RegulationOnly,
    /// Ablation: baseline grid refined by the momentum-aware optimisation.
    MomentumOnly,
}

impl Method {
    /// All four methods.
    pub const ALL: [Method; 4] = [
        Method::Baseline,
        Method::Proposed,
        Method::RegulationOnly,
        Method::MomentumOnly,
    ];

    /// The name used in files and on the command line.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Method::Baseline => "baseline",
            Method::Proposed => "proposed",
            Method::RegulationOnly => "regulation_only",
            Method::MomentumOnly => "momentum_only",
        }
    }

    /// Whether endpoints come from the regulation crate.
    #[must_use]
    pub fn regulates(self) -> bool {
        matches!(self, Method::Proposed | Method::RegulationOnly)
    }

    /// Whether candidates are refined by the momentum optimisation.
    #[must_use]
    pub fn refines(self) -> bool {
        matches!(self, Method::Proposed | Method::MomentumOnly)
    }
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Method::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                format!("unknown method `{s}` (baseline, proposed, regulation_only, momentum_only)")
            })
    }
}

/// Where the baseline's lateral terminal offsets are sampled.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LateralRange {
    /// Vehicles: fixed `[−3, 3]` m (the peer); walkers and robots: the corridor.
    Auto,
    /// A fixed range, m.
    Fixed {
        /// Lowest offset.
        min: f64,
        /// Highest offset.
        max: f64,
    },
    /// The corridor at the current s, narrowed by half-width and margin.
    Corridor,
}

/// Which candidates a cycle checks for feasibility.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FeasibilityMode {
    /// Every candidate, every reason counted per candidate (ALGORITHM.md §4):
    /// what the experiments' feasibility figures need. The default.
    #[default]
    All,
    /// Only as many as the selection needs: the candidates in ascending
    /// cost (ties by index) until the first feasible one, each stopped at
    /// its first failed check. The same winner as [`All`](Self::All) (the
    /// cheapest feasible candidate, lowest index on ties), in a fraction of
    /// the checks; the unchecked candidates are marked so
    /// ([`CandidateRecord::checked`](crate::CandidateRecord::checked)) and
    /// the plan's feasibility counts cover the checked ones only. For a
    /// device, not for the experiments.
    CheapestFirst,
}

/// Everything the planner needs besides the device.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// Which method runs.
    pub method: Method,
    /// Grid, horizons, density level, low-speed switch.
    pub sampling: amble_sampling::SamplingConfig,
    /// Lateral range of the baseline grid.
    pub lateral: LateralRange,
    /// Checks and the safety margin (identical for all methods).
    pub feasibility: amble_feasibility::FeasibilityConfig,
    /// Baseline cost weights.
    pub cost: CostWeights,
    /// Prediction cost.
    pub prediction: PredictionConfig,
    /// Endpoint regulation (proposed, regulation_only).
    pub regulation: amble_regulation::RegulationConfig,
    /// Momentum-aware optimisation (proposed, momentum_only).
    pub momentum: amble_momentum::MomentumConfig,
    /// Interaction force of obstacles in the momentum objective.
    pub interaction: InteractionConfig,
    /// The task: desired-speed rule, stops at a destination and before the
    /// route's end.
    pub task: amble_select::TaskConfig,
    /// Slow-down on irregular surface, `v_des(β) = v_nom (1 − γ β)`.
    pub surface_gamma: f64,
    /// Proposed method: the pace cue reads `β` at the cycle's start `s0`
    /// for the whole horizon (true, a departure kept until issue 12) or at
    /// each iterate's own `s` (false, the paper's `β(s(t))`, the default).
    /// Measured on both sets (docs/FIDELITY.md): on campus_walkway (tuning)
    /// `jerk_long` p95 0.192 either way, acceleration peak 0.265 (true)
    /// against 0.217 (false); on gravel_patch (report) p95 0.210 against
    /// 0.190 and peak 0.263 against 0.232; the boundary jerk jump 10 %
    /// lower with true. The departure did not pay, so it went.
    pub surface_at_start: bool,
    /// Proposed method: while the device is below its pace, the momentum
    /// objective's pace cue aims at a start-up ramp
    /// ([`amble_world::SpeedUpProfile`] from the cycle's start, rising at
    /// `min(pace_ramp · a_max, regulation.comfort_accel)` with a 1 s onset)
    /// rather than at the pace itself. A share of `a_max` in `[0, 1]`; 0
    /// switches it off. Default 0.6, chosen on the tuning set
    /// (docs/FIDELITY.md): without it the walker started from rest at
    /// 0.47 m/s² (`a_max` 0.5) and `jerk_long` p95 was 0.37 / 0.32 / 0.32
    /// m/s³ on campus_walkway / corridor_pedestrians / junction_turn (the
    /// baseline's 0.13); with 0.6 (0.3 m/s² for the walker) 0.175 m/s² and
    /// 0.19 / 0.13 / 0.14; with 0.5 0.12 m/s² and 0.18 / 0.12 / 0.13 but
    /// 8.3 s to 90 % of the pace on stop_in_goal (0.6: 6.5 s; the baseline
    /// 4.8 s). The car's ramp is the 0.5 m/s² comfort cap: on the four
    /// tuning T-junctions its `jerk_long` p95 fell from 0.48–0.52 to
    /// 0.13–0.17 m/s³ (the baseline 1.1–1.2), every goal still reached.
    pub pace_ramp: f64,
    /// Proposed method: start each cycle's start-up ramp (`pace_ramp`) at
    /// the start state's own acceleration `s̈0` (clamped to `[0, a_c]`)
    /// instead of at zero ([`amble_world::SpeedUpProfile::a0`]), so that a
    /// replan during the speed-up continues the ramp rather than restarting
    /// its 1 s onset. Restarting the onset every cycle holds a car at about
    /// 1 m/s² whatever `regulation.comfort_accel` allows (from rest to 90 %
    /// of its 10 m/s pace: 9.7 s with `comfort_accel` 2.0 and
    /// `momentum.f_bar_s` 2.5, 7.5 s with 2.5 and 2.5; with this switch
    /// 5.1 s and 4.3 s, the baseline 4.1 s; `tests/it/task.rs`).
    ///
    /// Default false, chosen on the tuning set: with true, `comfort_accel`
    /// 2.5 and `f_bar_s` 2.5, the four tuning T-junctions' `jerk_long` p95
    /// rose from 0.18 to 1.40–1.57 m/s³ (the baseline 1.12–1.21) and the
    /// walkers' from 0.181 / 0.112 / 0.122 to 0.231 / 0.187 / 0.187 on
    /// campus_walkway / corridor_pedestrians / junction_turn (the baseline
    /// 0.130 / 0.128 / 0.137), their acceleration peak from 0.21–0.25 to
    /// 0.298 m/s²; the boundary jerk jump fell (T-junctions 0.014–0.016 →
    /// 0.008–0.011, walkers 0.0045–0.0104 → 0.0033–0.0094). These
    /// tuning-set figures alone decide it; the report set, measured as well,
    /// agrees (docs/FIDELITY.md). Measured 2026-12-21 with these values
    /// built in as defaults.
    pub pace_ramp_continue: bool,
    /// Polish the winner with the constrained QP.
    pub polish: bool,
    /// Check every candidate (the default) or only until the cheapest
    /// feasible one is found.
    pub feasibility_mode: FeasibilityMode,
    /// Threads for the per-candidate stages of a cycle (the feasibility
    /// checks): 1 (the default) runs them on the caller's thread, N > 1 on
    /// a rayon pool of N threads the planner owns, 0 on one thread per
    /// core. Each candidate is checked alone, so the plan does not depend
    /// on it (a test compares 1 and 2 threads byte for byte).
    pub threads: usize,
    /// Wall-time budget of one cycle, s (`None`, the default: no budget;
    /// TOML `time_budget = 0.005`). With a budget the cycle checks only
    /// until the cheapest feasible candidate (as
    /// [`FeasibilityMode::CheapestFirst`]), evaluates the candidates'
    /// prediction cost and checks in ascending order of the cost without
    /// it (a lower bound: that term is ≥ 0) and stops at the budget,
    /// skips the refinement and the polish when their last measured time
    /// does not fit (before the first cycle, the times of one unbudgeted
    /// cycle on an empty straight walkway that `Planner::new` runs),
    /// converts the candidates for about half the time left
    /// (at least one chunk of
    /// [`CONVERT_CHUNK`](amble_sampling::CONVERT_CHUNK) rows, the clock
    /// read between chunks; those past it are never checked), and returns
    /// the best
    /// feasible candidate found, or the
    /// emergency stop; [`Plan::budget_cut`](crate::Plan::budget_cut) says
    /// whether the budget cut the cycle short. Not in the configuration
    /// hash when off.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_budget: Option<f64>,
}

/// Most threads a planner may ask for ([`PlannerConfig::threads`]).
pub const MAX_THREADS: usize = 256;

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            method: Method::Proposed,
            sampling: amble_sampling::SamplingConfig::default(),
            lateral: LateralRange::Auto,
            feasibility: amble_feasibility::FeasibilityConfig::default(),
            cost: CostWeights::default(),
            prediction: PredictionConfig::default(),
            regulation: amble_regulation::RegulationConfig::default(),
            momentum: amble_momentum::MomentumConfig::default(),
            interaction: InteractionConfig::default(),
            task: amble_select::TaskConfig::default(),
            surface_gamma: 0.5,
            surface_at_start: false,
            pace_ramp: 0.6,
            pace_ramp_continue: false,
            polish: true,
            feasibility_mode: FeasibilityMode::All,
            threads: 1,
            time_budget: None,
        }
    }
}

/// A configuration file could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// TOML syntax or a field is wrong (the message names line and field).
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: String,
        /// toml's message, with line, column and field.
        message: String,
    },
    /// A value is out of range.
    #[error("{path}: `{field}` = {value} is invalid: {reason}")]
    Invalid {
        /// The file (or `<default>`).
        path: String,
        /// The field's dotted name (`regulation.rho`, `regulation.horizons[2]`).
        field: String,
        /// Its value.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
}

impl PlannerConfig {
    /// The default configuration for a method.
    #[must_use]
    pub fn for_method(method: Method) -> Self {
        Self {
            method,
            ..Self::default()
        }
    }

    /// The default configuration for a method at density `level` (the
    /// peer's numbering: 0, 1, 2, 3, 4 → 48, 180, 800, 3564, 12 716 baseline
    /// candidates). The baseline's grid takes the level as it is; the
    /// proposed lattice takes the level's terminal times as its horizons
    /// and `n_s = n_d` = the odd number nearest to `13 (n + 1)/10`, with
    /// `n + 1` the baseline's values per axis (13 at the default level 2),
    /// so both methods grow alike: 5, 9, 13, 23, 45 points per axis.
    #[must_use]
    pub fn at_density(method: Method, level: u32) -> Self {
        let mut c = Self::for_method(method);
        c.sampling.level = level;
        c.regulation.horizons = c.sampling.terminal_times();
        let per_axis = c.sampling.points_per_axis() + 1;
        let n = (13.0 * per_axis as f64 / 10.0).round() as usize;
        let odd = if n % 2 == 1 { n } else { n + 1 };
        c.regulation.n_s = odd;
        c.regulation.n_d = odd;
        c
    }

    /// Most candidates one cycle can generate: the full terminal grid of
    /// the method (the planner reserves every per-candidate buffer to it,
    /// so that no warm cycle allocates).
    #[must_use]
    pub fn max_candidates(&self) -> usize {
        if self.method.regulates() {
            self.regulation.horizons.len() * self.regulation.n_s * self.regulation.n_d
        } else {
            let per_axis = self.sampling.points_per_axis() + 1;
            let times = self.sampling.terminal_times().len();
            // the grid, and the stopping candidates (two lateral ends each)
            times * per_axis * per_axis
                + if self.task.stop_candidates {
                    2 * times
                } else {
                    0
                }
        }
    }

    /// Parses TOML text; `source` names it in errors.
    ///
    /// # Errors
    /// [`ConfigError::Parse`] with line and field, or [`ConfigError::Invalid`].
    pub fn from_toml_str(text: &str, source: &str) -> Result<Self, ConfigError> {
        let cfg: Self = toml::from_str(text).map_err(|e| ConfigError::Parse {
            path: source.to_string(),
            message: e.to_string(),
        })?;
        cfg.validate(source)?;
        Ok(cfg)
    }

    /// Reads a TOML file.
    ///
    /// # Errors
    /// See [`from_toml_str`](Self::from_toml_str), plus I/O.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// A stable 64-bit FNV-1a hash of the configuration's JSON form (hex),
    /// written into `metrics.json` so runs can be matched to settings.
    /// [`threads`](Self::threads) is left out: it does not change the plan.
    #[must_use]
    pub fn hash(&self) -> String {
        let planning = Self {
            threads: 1,
            ..self.clone()
        };
        let json = serde_json::to_string(&planning).unwrap_or_default();
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for b in json.bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
        format!("{h:016x}")
    }
}

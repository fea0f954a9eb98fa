//! Quartic and quintic polynomials from boundary conditions, trajectory
//! clusters in the Frenet frame, and their evaluation on the common grid.
//!
//! One cycle of the baseline (ALGORITHM.md §2, §2a):
//!
//! ```
//! use amble_path::ReferencePath;
//! use amble_sampling::{
//!     BaselineInputs, CandidateBatch, CandidateSpec, FrenetStart, SamplingConfig,
//!     baseline_terminals, fill, to_cartesian,
//! };
//! let path = ReferencePath::from_polyline(&[[0.0, 0.0], [20.0, 0.0], [40.0, 10.0]])?;
//! let cfg = SamplingConfig::default();
//! let start = FrenetStart { s: 2.0, s_d: 1.0, d: 0.2, ..FrenetStart::default() };
//! let inputs = BaselineInputs { speed: 1.0, s_d0: 1.0, d0: 0.2, v_limit: 2.0, a_max: 1.0 };
//! let specs: Vec<CandidateSpec> =
//!     baseline_terminals(&cfg, &inputs)?.into_iter().map(Into::into).collect();
//! let mut batch = CandidateBatch::default();
//! fill(&mut batch, cfg.grid(), &start, &specs, cfg.lateral_mode(start.s_d))?;
//! to_cartesian(&mut batch, &path);
//! assert_eq!(batch.len(), 800);
//! assert!(batch.x.iter().all(|x| x.is_finite()));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod batch;
mod cluster;
mod error;
mod eval;
mod poly;
mod row;

pub use batch::{CandidateBatch, CandidateMeta, Grid, LateralMode};
pub use cluster::{
    BaselineInputs, CandidateSpec, Longitudinal, MAX_LEVEL, SamplingConfig, Terminal,
    TerminalScratch, baseline_terminals, baseline_terminals_into,
};
pub use error::{Error, Result};
pub use eval::{
    CONVERT_CHUNK, FrenetStart, MIN_LOW_SPEED_DISPLACEMENT, MIN_SPEED_FOR_S_DERIVATIVES,
    SINGULAR_ONE_MINUS_KAPPA_D, fill, low_speed_cartesian_at, row_frenet, time_cartesian_at,
    to_cartesian, to_cartesian_until, to_cartesian_while,
};
pub use poly::{Quartic, Quintic};

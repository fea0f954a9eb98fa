//! amble-momentum: momentum-aware local trajectory optimisation (paper §III,
//! ALGORITHM.md §3) — a batched LQ refinement of every sampled candidate
//! (faer) and a constrained QP polish of the winner (clarabel).
//!
//! The model is eq. (7): per Frenet axis a triple integrator with jerk input,
//! discretised exactly ([`Axis`]); `ξ = [s, ṡ, s̈, d, ḋ, d̈]`,
//! `u = [s⃛, d⃛]`. The objective is eq. (mto_obj) over the common horizon,
//! discretised ([`MomentumConfig`] lists every term and its weight as a
//! multiple of the mass). The minimiser (eq. (mto_u_opt)) satisfies the
//! discrete Euler–Lagrange conditions (eq. (EL)); without inequality
//! constraints they are linear with a Hessian that no candidate changes, so
//! [`Refiner`] factors it once and solves all candidates together;
//! [`Refiner::polish`] adds the limits of the admissible region.
//!
//! The world enters only through the [`Environment`] trait: this crate
//! depends on neither the world nor the scenario crate. The other agents'
//! terms, the interaction force `F_int` and the proximity weight of
//! `σ²(t_k)`, are computed here from agents the caller places in the
//! Frenet frame ([`FrenetAgent`], [`ForceLaw`]).
//!
//! ```
//! use amble_momentum::{MomentumConfig, Refiner, SharedInputs, TerminalTarget, UniformEnvironment};
//! use amble_path::FrenetState;
//! use amble_sampling::{CandidateBatch, CandidateMeta};
//!
//! // One candidate: constant pace 1 m/s on the centre line, N = 30, dt = 0.1 s.
//! let mut batch = CandidateBatch { dt: 0.1, ..Default::default() };
//! batch.resize(1, 31);
//! batch.meta.push(CandidateMeta {
//!     t_end: 3.0, s_end: 3.0, s_d_end: 1.0, s_dd_end: 0.0, d_end: 0.0,
//!     valid_samples: 31, index: [0; 3],
//! });
//! for k in 0..31 {
//!     batch.s[k] = 0.1 * k as f64;
//!     batch.s_d[k] = 1.0;
//! }
//! let xi0 = FrenetState { s_d: 1.0, ..Default::default() };
//! let shared = SharedInputs::holding_velocity(xi0, 31, 12.0)?;
//! let target = TerminalTarget::from_row(&batch, 0, [1.0, 0.0, 0.0, 0.0]);
//! let mut refiner = Refiner::new(MomentumConfig::default())?;
//! let stats = refiner.refine_batch(&mut batch, &[target], &shared, &UniformEnvironment::default())?;
//! assert!(stats.refactored && stats.terms[0].total.is_finite());
//! assert_eq!(batch.s_d[0], 1.0); // starts exactly at ξ_0
//! # Ok::<(), amble_momentum::Error>(())
//! ```
//!
//! # References
//! Paper §III "Momentum-aware Local Trajectory Optimization", eq. (7),
//! (mto_obj), (mto_lagrangian_compact), (fext_decomp), (asst_generic),
//! (int_main), (uncertainty_proxy), (mto_u_opt), (EL); eq.
//! (endpoint_reg_energy) of §II.

mod config;
mod env;
mod error;
mod inputs;
mod interaction;
mod model;
mod objective;
mod polish;
mod refine;

pub use config::{LowSpeedLateral, MomentumConfig};
pub use env::{Environment, UniformEnvironment};
pub use error::{Error, Result};
pub use inputs::{SPEED_EPS, SharedInputs, TerminalTarget, Trajectory, write_row};
pub use interaction::{ForceLaw, FrenetAgent, InteractionConfig, RAMP_CUTOFF};
pub use model::Axis;
pub use objective::ObjectiveTerms;
pub use polish::{PolishLimits, PolishResult, SolverStatus};
pub use refine::{RefineStats, Refiner};

//! Endpoint regulation: evenly spaced terminal states of the proposed
//! trajectory cluster inside a bounded deviation region around a reference
//! terminal state (ALGORITHM.md §2b; paper section "Heuristic Trajectory
//! Generation with Endpoint Regulation", eq. (`endpoint_reg_energy`) and
//! eq. (`endpoint_spacing`)).
//!
//! Each cycle, for every horizon `T`, a [`Regulator`] blends the previous
//! plan and the nominal motion into a reference `ξ_ref(T)`, lays an odd
//! lattice (centred on the reference, gaps `≤ Δ0`, lateral values on a fixed
//! grid around the corridor centre) inside the deviation ellipse, drops
//! points with an impossible speed, and regulates each point's terminal
//! velocity and acceleration toward the reference in closed form. The output
//! is a list of [`CandidateSpec`](amble_sampling::CandidateSpec)s with
//! `Longitudinal::Position` targets for `amble-sampling`, plus `η1`, `η_ref`
//! and `R_ep` per candidate for the refinement (§3).
//!
//! ```
//! use amble_path::FrenetState;
//! use amble_regulation::{CycleInput, Limits, RegulationConfig, Regulator};
//! use amble_world::Corridor;
//!
//! let mut reg = Regulator::new(RegulationConfig::default())?;
//! let corridor = Corridor::constant(-1.2, 1.2).unwrap();
//! let input = CycleInput {
//!     start: FrenetState { s_d: 1.0, ..FrenetState::default() },
//!     previous: None,
//!     v_des: 1.0,
//!     limits: Limits::new(1.4, 0.5, 0.3, 0.2)?,
//!     corridor: &corridor,
//!     stop: None,
//! };
//! let nothing_in_the_way = |_d: f64, _s_from: f64, _s_to: f64| true;
//! let cluster = reg.regulate(&input, &nothing_in_the_way);
//! assert!(cluster.len() > 600);
//! assert!(cluster.r_ep.iter().all(|r| *r >= 0.0));
//! # Ok::<(), amble_regulation::Error>(())
//! ```

mod cluster;
mod config;
mod error;
mod input;
mod math;

pub use cluster::{Counts, HorizonInfo, RegulatedCluster, Regulator, SPEED_TOL};
pub use config::{LateralOrigin, RegulationConfig};
pub use error::{Error, Result};
pub use input::{CycleInput, LateralFree, Limits, PreviousPlan};
pub use math::{quintic_min_speed, r_ep, reachable_range, regulate_eta};

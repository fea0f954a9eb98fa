//! Quartic and quintic polynomials from boundary conditions, trajectory
//! clusters in the Frenet frame, and their evaluation on the common grid.

mod batch;

pub use batch::{CandidateBatch, CandidateMeta, Grid, LateralMode};

//! Integration tests of `amble-feasibility`: one hand-made candidate per
//! reason, the peer-compatible mode, collision with every obstacle shape,
//! clearance, and the broad phase against brute force.

mod collision;
mod common;
mod properties;
mod reasons;

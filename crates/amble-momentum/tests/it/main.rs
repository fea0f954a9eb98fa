//! Integration tests of amble-momentum: batched vs single solves, the
//! Euler–Lagrange residual, limits of the objective, and the polish QP.

mod common;
mod objective;
mod polish;
mod refine;

//! amble-feasibility: feasibility checks per reason, and collision with parry2d.
//!
//! A [`Checker`] takes a [`CandidateBatch`](amble_sampling::CandidateBatch)
//! and a [`World`](amble_world::World) and records, for every candidate, the
//! set of [`Reason`]s it fails, with counts per reason (ALGORITHM.md §4). One
//! candidate may fail several; with
//! [`count_all_reasons`](FeasibilityConfig::count_all_reasons) off it stops
//! at the first.
//!
//! # The checks
//!
//! On every sample `k = 0..=N` of the whole horizon (the padded part too;
//! speed, acceleration, curvature, yaw rate and lateral acceleration from
//! `k = 1`, since at `k = 0` they are the present state's, the same for
//! every candidate; the peer's checks keep `k = 0`),
//! with limits from the device ([`amble_device::Limits`]) and every limit
//! `L` passed within a tolerance `x ≤ L + 10⁻⁹·max(|L|, 1)` ([`TOL`]):
//!
//! | reason | check |
//! | --- | --- |
//! | `velocity` | $0 \le v \le v_{\max}$ and $\dot s \ge -10^{-6}$ |
//! | `acceleration` | $-a_{brake} \le a \le a_{\lim}(v)$ with $a_{\lim}$ = [`accel_limit`](amble_device::Limits::accel_limit) and $a_{brake}$ = `a_brake_max`, or $a_{\lim}(v)$ without it |
//! | `jerk` | $\lvert \dddot s \rvert \le j_{long}$, $\lvert \dddot d \rvert \le j_{lat}$ where given |
//! | `curvature` | $\lvert\kappa\rvert \le \kappa_{\max}$ |
//! | `yaw_rate` | $\lvert\dot\theta\rvert \le \omega_{\max}(v)$ with the exact $\dot\theta = \kappa v$ and $\omega_{\max}$ = [`yaw_rate_limit`](amble_device::Limits::yaw_rate_limit) |
//! | `curvature_rate` | $\lvert\dot\kappa\rvert \le \dot\kappa_{\max}$, $\dot\kappa$ the batch's `kappa_dot` |
//! | `lateral_acceleration` | $v^2 \lvert\kappa\rvert \le a_{lat}$ where given |
//! | `collision` | footprint inflated by the margin vs obstacles; footprint inside the corridor |
//!
//! Symbols: `v` ↔ `v`, `a` ↔ `a`, $\dot s$ ↔ `s_d`, $\dddot s$ ↔ `s_ddd`,
//! $\dddot d$ ↔ `d_ddd`, κ ↔ `kappa`, θ ↔ `theta` of the batch.
//! A candidate whose Frenet → Cartesian conversion failed
//! (`converted[c] == false`) fails `curvature` (the conversion fails where
//! `1 − κr·d ≤ 0`, i.e. the path's curvature is beyond what the offset can
//! follow) and nothing else is checked: its Cartesian states are not valid.
//! It is flagged even when the curvature check is off.
//!
//! **Collision.** The device footprint, inflated by the safety margin `m`
//! (a parry2d `RoundShape`: a pose collides when footprint and obstacle are
//! at most `m` apart), is posed at `(x, y, θ)` and tested against static
//! obstacles, dynamic obstacles and pedestrians at the same absolute time
//! ([`Obstacle::state_at`](amble_world::Obstacle::state_at)), at the grid
//! points and at `collision_substeps − 1` instants between them (pose
//! linearly interpolated; between two instants nothing is checked, so the
//! margin should cover the relative motion in `dt/n`). A uniform grid per
//! instant is the broad phase ([`CollisionWorld`]). The corridor part is
//! checked at the grid points: each footprint vertex `(bx, by)` has the
//! approximate Frenet coordinates
//!
//! $$ d_{v} = d + b_{x} \sin\Delta\theta + b_{y} \cos\Delta\theta, \quad
//!    s_{v} = s + b_{x} \cos\Delta\theta - b_{y} \sin\Delta\theta, \quad
//!    \Delta\theta = \theta - \theta_{r}(s), $$
//!
//! (exact on a straight reference, first order in the path curvature
//! otherwise), and must satisfy $d_{right}(s_{v}) + m \le d_{v} \le d_{left}(s_{v}) - m$.
//!
//! # The peer-compatible mode
//!
//! With [`peer_compat`](FeasibilityConfig::peer_compat) the checker does
//! what Frenetix does: only the un-padded samples `0..valid_samples`, only
//! curvature ($\lvert\kappa\rvert \le \kappa_{\max}$), acceleration
//! ($-a_{\max} \le a \le a_{\lim}(v)$), yaw rate as the backward difference
//! $\lvert\Delta\theta/\Delta t\rvert \le \kappa_{\max} v$ (0 at the first
//! sample, rounded to 10⁻⁵ like the peer; Δθ wrapped to (−π, π], which
//! the peer does not do) and curvature rate as
//! $\lvert\Delta\kappa/\Delta t\rvert \le \dot\kappa_{\max}$ (0 at the
//! first sample); no velocity, jerk or lateral-acceleration check. Collision
//! (obstacles and corridor) is still checked, over the whole horizon.
//!
//! # References
//!
//! Frenetix feasibility functions (`CheckAccelerationConstraint`,
//! `CheckYawRateConstraint`, `CheckCurvatureRateConstraint`), TUM-AVS,
//! `frenetix` 0.4.0; see `shared/baseline/README.md`.

pub mod broad;
mod checker;
pub mod collision;
mod config;
mod error;
mod reason;

pub use broad::{SweptRegion, agents_near, agents_within, motion_box};
pub use checker::{Checker, FeasibilityReport, S_D_MIN, TOL};
pub use collision::{CollisionWorld, Footprint, Nearest, Region, clearance, nearest_obstacle};
pub use config::{Checks, FeasibilityConfig, PEER_REASONS};
pub use error::{Error, Result};
pub use reason::{Reason, ReasonSet};

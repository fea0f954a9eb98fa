//! The checker: every candidate of a batch against every active check, with
//! the failed reasons recorded per candidate and counted per reason.

use amble_device::{DeviceModel, Limits};
use amble_sampling::{CandidateBatch, Grid};
use amble_world::{Corridor, Pose, World};
use serde::Serialize;

use crate::collision::{CollisionWorld, Footprint, Region};
use crate::{FeasibilityConfig, Reason, ReasonSet, Result};

/// Relative tolerance on every limit: `x` passes `x ≤ L` when
/// `x ≤ L + TOL·max(|L|, 1)` (so 1e-9 absolute for limits below 1).
pub const TOL: f64 = 1e-9;

/// Lowest accepted `ṡ` of the velocity check, m/s (a stop may round below 0).
pub const S_D_MIN: f64 = -1e-6;

/// `x ≤ limit` within [`TOL`]; false for NaN.
fn le(x: f64, limit: f64) -> bool {
    x <= limit + TOL * limit.abs().max(1.0)
}

/// Largest heading offset `|θ − θr|` (rad) for which
/// [`Checker::leaves_corridor`] tries [`lateral_reach`] before turning the
/// footprint: past it the reach is too loose to pass where the turned box
/// would not.
const SMALL_TURN: f64 = 0.25;

/// Bounds `[lo, hi]` of the lateral offset `v_x sin φ + v_y cos φ` of every
/// body-frame vertex `v` over every turn `|φ| ≤ phi` (m), from
/// `|sin φ| ≤ |φ|` and `1 − φ²/2 ≤ cos φ ≤ 1`, widened by 1e-9 m so
/// that they also hold the rounded `sin_cos` values: a footprint whose
/// reach is inside the bounds is inside them turned by any such angle.
fn lateral_reach(vertices: &[[f64; 2]], phi: f64) -> [f64; 2] {
    let c_min = 1.0 - 0.5 * phi * phi;
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vertices {
        let swing = v[0].abs() * phi;
        let (a, b) = (v[1], v[1] * c_min);
        lo = lo.min(a.min(b) - swing);
        hi = hi.max(a.max(b) + swing);
    }
    [lo - 1e-9, hi + 1e-9]
}

/// What the checker found in one batch. Reused across cycles:
/// [`Checker::check`] clears it and refills it without reallocating once it
/// has held a batch of the same size.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct FeasibilityReport {
    /// Per candidate (batch row), the reasons it failed; empty = feasible.
    pub per_candidate: Vec<ReasonSet>,
    /// Per reason (index [`Reason::index`]), the number of candidates that
    /// failed it. A candidate may count under several reasons.
    pub counts: [usize; Reason::COUNT],
    /// Number of candidates that passed every check.
    pub feasible: usize,
    /// Per candidate, when [`Checker::check`] found it inside the corridor
    /// and meeting an obstacle, and no other check failed it: the time of
    /// its first contact after the batch's start, s (as
    /// [`Checker::contact_in_corridor`]; the evasive choice ranks only the
    /// candidates that fail the collision check alone). `None`: it meets
    /// none, leaves the corridor, another check failed it (its collision
    /// verdict is then found without looking for the first contact), or
    /// its collision check did not run.
    /// Empty when the rows were filled one by one
    /// ([`Checker::check_candidate`]).
    pub first_contact: Vec<Option<f64>>,
}

impl FeasibilityReport {
    /// An empty report with room for `n` candidates, so that a check of a
    /// batch up to that size does not allocate.
    #[must_use]
    pub fn with_capacity(n: usize) -> Self {
        Self {
            per_candidate: Vec::with_capacity(n),
            first_contact: Vec::with_capacity(n),
            ..Self::default()
        }
    }

    /// Empties the report, keeping its allocation.
    pub fn clear(&mut self) {
        self.per_candidate.clear();
        self.first_contact.clear();
        self.counts = [0; Reason::COUNT];
        self.feasible = 0;
    }

    /// Recounts [`counts`](Self::counts) and [`feasible`](Self::feasible)
    /// from [`per_candidate`](Self::per_candidate): for a report whose
    /// rows were filled elsewhere (e.g. by
    /// [`Checker::check_candidate`] on several threads).
    pub fn tally(&mut self) {
        self.counts = [0; Reason::COUNT];
        self.feasible = 0;
        for set in &self.per_candidate {
            for r in set.iter() {
                self.counts[r.index()] += 1;
            }
            if set.is_empty() {
                self.feasible += 1;
            }
        }
    }

    /// Number of candidates checked.
    #[must_use]
    pub fn len(&self) -> usize {
        self.per_candidate.len()
    }

    /// Whether no candidate was checked.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.per_candidate.is_empty()
    }

    /// Whether candidate `c` passed every check (false past the end).
    #[must_use]
    pub fn is_feasible(&self, c: usize) -> bool {
        self.per_candidate.get(c).is_some_and(|s| s.is_empty())
    }

    /// Number of candidates that failed `reason`.
    #[must_use]
    pub fn count(&self, reason: Reason) -> usize {
        self.counts[reason.index()]
    }

    /// `(METRICS.md key, count)` for every reason.
    pub fn counts_by_name(&self) -> impl Iterator<Item = (&'static str, usize)> + '_ {
        Reason::ALL.iter().map(|r| (r.name(), self.count(*r)))
    }

    /// Feasible share of the candidates, `feasible / len` (0 when empty).
    #[must_use]
    pub fn feasible_ratio(&self) -> f64 {
        if self.is_empty() {
            0.0
        } else {
            self.feasible as f64 / self.len() as f64
        }
    }
}

/// Checks candidate batches against a device's limits and a world's
/// obstacles and corridor (ALGORITHM.md §4; the checks are listed in the
/// [crate docs](crate)). Built once per device and configuration; holds the
/// reusable [`CollisionWorld`].
#[derive(Debug, Clone)]
pub struct Checker {
    config: FeasibilityConfig,
    limits: Limits,
    footprint: Footprint,
    active: ReasonSet,
    collision: CollisionWorld,
    /// Whether the footprint's disc (bounding radius + margin each side)
    /// can fit anywhere in the prepared world's corridor; if not, the
    /// corridor check skips its disc test, which could only fail.
    disc_may_fit: bool,
    /// Speed below which curvature and curvature rate are not checked
    /// ([`FeasibilityConfig::pivot_speed`]; 0 for a vehicle).
    pivot_below: f64,
    /// Indices of the obstacles the last [`prepare`](Self::prepare) placed
    /// (the agents' broad phase, [`crate::agents_near`]).
    near: Vec<usize>,
}

impl Checker {
    /// A checker for `device` under `config`.
    ///
    /// # Errors
    /// [`Error::InvalidConfig`](crate::Error::InvalidConfig) for a bad
    /// config, [`Error::Device`](crate::Error::Device) for invalid limits,
    /// [`Error::Footprint`](crate::Error::Footprint) for a degenerate
    /// footprint.
    pub fn new(config: FeasibilityConfig, device: &DeviceModel) -> Result<Self> {
        config.validate()?;
        device.limits.validate()?;
        let footprint = Footprint::new(&device.footprint, config.safety_margin)?;
        let collision = CollisionWorld::new(footprint.query_radius(), config.collision_substeps);
        // a device that turns on the spot below `pivot_speed`
        let pivot_below = if device.kind == amble_device::DeviceKind::Vehicle || config.peer_compat
        {
            0.0
        } else {
            config.pivot_speed
        };
        Ok(Self {
            active: config.active(),
            config,
            pivot_below,
            limits: device.limits,
            footprint,
            collision,
            disc_may_fit: true,
            near: Vec::new(),
        })
    }

    /// Indices (into `world.obstacles`) of the obstacles the last
    /// [`prepare`](Self::prepare) placed: those whose motion over the
    /// horizon reaches the candidates' region ([`crate::agents_near`]).
    #[must_use]
    pub fn near_agents(&self) -> &[usize] {
        &self.near
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &FeasibilityConfig {
        &self.config
    }

    /// The device limits checked against.
    #[must_use]
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    /// The footprint with its safety margin.
    #[must_use]
    pub fn footprint(&self) -> &Footprint {
        &self.footprint
    }

    /// The reasons checked ([`FeasibilityConfig::active`]).
    #[must_use]
    pub fn active(&self) -> ReasonSet {
        self.active
    }

    /// The obstacles as placed by the last [`check`](Self::check).
    #[must_use]
    pub fn collision_world(&self) -> &CollisionWorld {
        &self.collision
    }

    /// Checks every candidate of `batch` (sample `k` at absolute time
    /// `t0 + k·dt`) in `world`, writing `out` (cleared first).
    pub fn check(
        &mut self,
        batch: &CandidateBatch,
        world: &World,
        t0: f64,
        out: &mut FeasibilityReport,
    ) {
        out.clear();
        let n = batch.len();
        out.per_candidate.resize(n, ReasonSet::EMPTY);
        out.first_contact.resize(n, None);
        if n == 0 || batch.samples == 0 {
            out.feasible = n;
            return;
        }
        self.prepare(batch, world, t0);
        let rows = out.per_candidate.iter_mut().zip(&mut out.first_contact);
        for (c, (set, hit)) in rows.enumerate() {
            (*set, *hit) = self.candidate(batch, world, c);
        }
        out.tally();
    }

    /// Places the obstacles for `batch` (the first half of
    /// [`check`](Self::check)); then [`check_candidate`](Self::check_candidate)
    /// checks single candidates of that batch, e.g. the cheapest first until
    /// one passes, when only the winner's feasibility is needed.
    pub fn prepare(&mut self, batch: &CandidateBatch, world: &World, t0: f64) {
        if batch.is_empty() || batch.samples == 0 {
            return;
        }
        // The bounds are linear between the same samples, so the corridor
        // is widest at a sample; the slack (far above `le`'s tolerance)
        // keeps the skip exact, and a NaN width keeps the test.
        let (_, rs, ls) = world.corridor.samples();
        let widest = rs
            .iter()
            .zip(ls)
            .map(|(r, l)| l - r)
            .fold(f64::NEG_INFINITY, f64::max);
        let need = 2.0 * (self.footprint.bounding_radius() + self.footprint.margin());
        let slack = need - 1e-6 * (1.0 + need.abs() + widest.abs());
        self.disc_may_fit = widest.is_nan() || widest >= slack;
        if self.active.contains(Reason::Collision)
            && let Some(region) = Region::around_samples(batch, self.footprint.query_radius())
        {
            let grid = Grid {
                dt: batch.dt,
                steps: batch.samples - 1,
            };
            // the agents' broad phase: only obstacles whose motion over
            // the horizon reaches the candidates' region are placed
            let t1 = t0 + grid.steps as f64 * grid.dt;
            crate::agents_near(world, t0, t1, &region, &mut self.near);
            self.collision
                .build_among(world, Some(&self.near), t0, grid, Some(region));
        }
    }

    /// The failed reasons of candidate `c` of the batch last
    /// [`prepare`](Self::prepare)d (empty past the end of the batch).
    #[must_use]
    pub fn check_candidate(&self, batch: &CandidateBatch, world: &World, c: usize) -> ReasonSet {
        self.check_candidate_with_contact(batch, world, c).0
    }

    /// [`check_candidate`](Self::check_candidate) with the candidate's
    /// first contact, as [`FeasibilityReport::first_contact`] holds it.
    #[must_use]
    pub fn check_candidate_with_contact(
        &self,
        batch: &CandidateBatch,
        world: &World,
        c: usize,
    ) -> (ReasonSet, Option<f64>) {
        if c >= batch.len() || batch.samples == 0 {
            return (ReasonSet::EMPTY, None);
        }
        self.candidate(batch, world, c)
    }

    /// The failed reasons of candidate `c`, and its first contact when it
    /// stays inside the corridor and meets an obstacle.
    fn candidate(
        &self,
        batch: &CandidateBatch,
        world: &World,
        c: usize,
    ) -> (ReasonSet, Option<f64>) {
        if !batch.converted[c] {
            return (ReasonSet::only(Reason::Curvature), None);
        }
        let row = batch.row(c);
        let peer = self.config.peer_compat;
        let checked = if peer {
            let k = batch.meta[c].valid_samples.min(batch.samples);
            row.start..row.start + k
        } else {
            row.clone()
        };
        // the first sample's speed, acceleration and curvature are the
        // present state's, which no candidate can change: a limit it
        // leaves (a braking state a hair past the brake limit in the
        // Cartesian frame) would fail every candidate alike and leave only
        // the emergency stop. Its jerk and curvature rate are the
        // candidate's own, so those checks keep it.
        let after_start = (row.start + 1).min(row.end)..row.end;
        let mut set = ReasonSet::EMPTY;
        let mut contact = None;
        for r in Reason::ALL {
            if !self.active.contains(r) {
                continue;
            }
            let fails = if r == Reason::Collision {
                // keeping the first contact (the evasive choice ranks by
                // it) instead of looking for it again; collision is the
                // last check, so a candidate another check failed needs
                // only the verdict
                let (fails, hit) = self.collision(batch, world, c, set.is_empty());
                contact = hit;
                fails
            } else {
                let range = if !peer && set_by_start(r) {
                    after_start.clone()
                } else {
                    checked.clone()
                };
                self.violates(r, batch, world, c, range)
            };
            if fails {
                set.insert(r);
                if !self.config.count_all_reasons {
                    break;
                }
            }
        }
        (set, contact)
    }

    /// Whether the samples `range` of candidate `c` violate `reason`
    /// (collision always looks at the whole row).
    fn violates(
        &self,
        reason: Reason,
        b: &CandidateBatch,
        world: &World,
        c: usize,
        range: std::ops::Range<usize>,
    ) -> bool {
        let l = &self.limits;
        let peer = self.config.peer_compat;
        // `fails` is generic, not a `&dyn Fn`: each check's test is inlined
        // into its loop instead of an indirect call per sample
        let samples = || range.clone();
        match reason {
            Reason::Velocity => fails(samples(), |i| {
                le(-b.v[i], 0.0) && le(b.v[i], l.v_max) && b.s_d[i] >= S_D_MIN
            }),
            Reason::Acceleration => fails(samples(), |i| {
                let up = l.accel_limit(b.v[i]);
                let down = if peer {
                    l.a_max
                } else {
                    l.a_brake_max.unwrap_or(up)
                };
                le(b.a[i], up) && le(-b.a[i], down)
            }),
            Reason::Jerk => fails(samples(), |i| {
                l.j_long_max.is_none_or(|j| le(b.s_ddd[i].abs(), j))
                    && l.j_lat_max.is_none_or(|j| le(b.d_ddd[i].abs(), j))
            }),
            Reason::Curvature => fails(samples(), |i| {
                b.v[i] < self.pivot_below || le(b.kappa[i].abs(), l.kappa_max)
            }),
            Reason::YawRate if peer => fails(samples(), |i| {
                let rate = if i > range.start {
                    amble_path::wrap_angle(b.theta[i] - b.theta[i - 1]) / b.dt
                } else {
                    0.0
                };
                let rate = (rate * 1e5).round() / 1e5;
                le(rate.abs(), l.kappa_max * b.v[i])
            }),
            Reason::YawRate => fails(samples(), |i| {
                le((b.kappa[i] * b.v[i]).abs(), l.yaw_rate_limit(b.v[i]))
            }),
            Reason::CurvatureRate if peer => fails(samples(), |i| {
                let rate = if i > range.start {
                    (b.kappa[i] - b.kappa[i - 1]) / b.dt
                } else {
                    0.0
                };
                le(rate.abs(), l.kappa_dot_max)
            }),
            Reason::CurvatureRate => fails(samples(), |i| {
                b.v[i] < self.pivot_below || le(b.kappa_dot[i].abs(), l.kappa_dot_max)
            }),
            Reason::LateralAcceleration => l.a_lat_max.is_some_and(|a_lat| {
                fails(samples(), |i| le(b.v[i] * b.v[i] * b.kappa[i].abs(), a_lat))
            }),
            Reason::Collision => self.collision(b, world, c, false).0,
        }
    }

    /// Corridor check at every grid sample of candidate `c`: each footprint
    /// vertex `(bx, by)` must satisfy `right(s_v) + m ≤ d_v ≤ left(s_v) − m`
    /// (crate docs), the footprint turned by the sample's heading offset
    /// `θ − θr` (from the conversion). A sample whose footprint disc
    /// (radius = bounding radius) is inside the tightest bounds over
    /// `s ± radius` passes without turning the footprint (a test skipped
    /// when the disc fits nowhere in the corridor, as a car's in its lane:
    /// it only ever accepts, so skipping it changes no verdict). Both tests
    /// try the tightest bounds over the whole row's reach first, one
    /// look-up per candidate, which accept most samples of a candidate
    /// well inside the corridor.
    pub fn leaves_corridor(&self, b: &CandidateBatch, world: &World, c: usize) -> bool {
        let m = self.footprint.margin();
        let radius = self.footprint.bounding_radius();
        // The tightest bounds over the whole row's reach (every footprint
        // point of every sample lies within `radius` of its sample's s):
        // a sample inside them is inside its own, tighter-or-equal bounds,
        // so most samples pass without a look-up of their own.
        let (s_min, s_max) = b
            .row(c)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), i| {
                (lo.min(b.s[i]), hi.max(b.s[i]))
            });
        let (env_right, env_left) =
            tightest_bounds(&world.corridor, s_min - radius, s_max + radius);
        b.row(c).any(|i| {
            let (s, d) = (b.s[i], b.d[i]);
            if self.disc_may_fit {
                if le(env_right + m, d - radius) && le(d + radius, env_left - m) {
                    return false;
                }
                let (right, left) = tightest_bounds(&world.corridor, s - radius, s + radius);
                if le(right + m, d - radius) && le(d + radius, left - m) {
                    return false;
                }
            }
            // a lateral reach that holds the footprint turned by any angle
            // up to |θ − θr| passes the row's bounds without turning it
            // (no `sin_cos`; a car's disc never fits in its lane, while its
            // heading offset stays small)
            let phi = b.heading_offset[i].abs();
            if phi <= SMALL_TURN {
                let [lo, hi] = lateral_reach(self.footprint.vertices(), phi);
                if le(env_right + m, d + lo) && le(d + hi, env_left - m) {
                    return false;
                }
            }
            let (sn, cs) = b.heading_offset[i].sin_cos();
            // the turned footprint's box in the path frame against the
            // tightest bounds over its s-range: passes without a look-up
            // per vertex (a car's disc never fits in its lane)
            let (mut s_lo, mut s_hi, mut d_lo, mut d_hi) = (s, s, d, d);
            for v in self.footprint.vertices() {
                let (s_v, d_v) = (s + v[0] * cs - v[1] * sn, d + v[0] * sn + v[1] * cs);
                (s_lo, s_hi) = (s_lo.min(s_v), s_hi.max(s_v));
                (d_lo, d_hi) = (d_lo.min(d_v), d_hi.max(d_v));
            }
            if le(env_right + m, d_lo) && le(d_hi, env_left - m) {
                return false;
            }
            let (right, left) = tightest_bounds(&world.corridor, s_lo, s_hi);
            if le(right + m, d_lo) && le(d_hi, left - m) {
                return false;
            }
            self.footprint.vertices().iter().any(|v| {
                let d_v = d + v[0] * sn + v[1] * cs;
                let s_v = s + v[0] * cs - v[1] * sn;
                let (right, left) = world.corridor.bounds(s_v);
                !(le(right + m, d_v) && le(d_v, left - m))
            })
        })
    }

    /// The collision check of candidate `c`: whether it fails (it leaves
    /// the corridor, or meets an obstacle at a collision instant) and, with
    /// `first` and when it stays inside the corridor, its
    /// [`first_contact`](Self::first_contact). Without `first` only the
    /// verdict is looked for, in an order that finds a contact of any
    /// length early ([`any_hit`](Self::any_hit)).
    fn collision(
        &self,
        b: &CandidateBatch,
        world: &World,
        c: usize,
        first: bool,
    ) -> (bool, Option<f64>) {
        if self.leaves_corridor(b, world, c) {
            return (true, None);
        }
        if !first {
            return (self.any_hit(b, c), None);
        }
        let contact = self.first_contact(b, c);
        (contact.is_some(), contact)
    }

    /// [`first_contact`](Self::first_contact) of candidate `c` when it stays
    /// inside the corridor, `None` when it leaves it: what
    /// [`FeasibilityReport::first_contact`] records.
    #[must_use]
    pub fn contact_in_corridor(&self, b: &CandidateBatch, world: &World, c: usize) -> Option<f64> {
        self.collision(b, world, c, true).1
    }

    /// When candidate `c` of the batch last [`prepare`](Self::prepare)d
    /// first meets an obstacle: the first collision instant `j`, as the
    /// time `j·dt/n` after the batch's start (s; `n` the sub-steps), `None`
    /// if it meets none (the corridor is not looked at).
    #[must_use]
    pub fn first_contact(&self, b: &CandidateBatch, c: usize) -> Option<f64> {
        if c >= b.len() || b.samples == 0 {
            return None;
        }
        let n = self.collision.substeps().max(1);
        self.first_hit_instant(b, c)
            .map(|j| j as f64 * b.dt / n as f64)
    }

    /// The first collision instant of candidate `c` ([`first_contact`](Self::first_contact)).
    fn first_hit_instant(&self, b: &CandidateBatch, c: usize) -> Option<usize> {
        let n = self.collision.substeps();
        let start = b.row(c).start;
        (0..(b.samples - 1) * n + 1).find(|&j| self.hits_at(b, start, n, j))
    }

    /// Whether candidate `c` meets an obstacle at any collision instant:
    /// [`first_hit_instant`](Self::first_hit_instant)`.is_some()`, each
    /// instant tested once, in bit-reversed order (the middle instant,
    /// then the quarters, the eighths, …), so that a contact lasting `L` of
    /// the `M` instants is met within about `M/L` tests wherever it lies in
    /// the horizon, where the forward scan tests every instant before it.
    /// Measured on crowd_50 (baseline, one thread), where most candidates
    /// that collide fail another check too: with the forward scan the check
    /// of a candidate that collides took ≈ 2.2 µs, in this order ≈ 0.5 µs
    /// when another check failed it (docs/PERFORMANCE.md, round 9).
    fn any_hit(&self, b: &CandidateBatch, c: usize) -> bool {
        let n = self.collision.substeps();
        let start = b.row(c).start;
        let instants = (b.samples - 1) * n + 1;
        let bits = instants.next_power_of_two().trailing_zeros();
        (0..1usize << bits)
            // reversing the low `bits` bits of i: 0, M/2, M/4, 3M/4, …
            .map(|i| {
                i.reverse_bits()
                    .checked_shr(usize::BITS - bits)
                    .unwrap_or(0)
            })
            .filter(|&j| j < instants)
            .any(|j| self.hits_at(b, start, n, j))
    }

    /// Whether the candidate whose row starts at `start` meets an obstacle
    /// at collision instant `j` (`n` sub-steps per sample): its pose at the
    /// sample, or interpolated between two samples.
    fn hits_at(&self, b: &CandidateBatch, start: usize, n: usize, j: usize) -> bool {
        let (k, w) = (j / n, (j % n) as f64 / n as f64);
        let i = start + k;
        let pose = if j.is_multiple_of(n) {
            Pose {
                x: b.x[i],
                y: b.y[i],
                theta: b.theta[i],
            }
        } else {
            Pose {
                x: b.x[i] + w * (b.x[i + 1] - b.x[i]),
                y: b.y[i] + w * (b.y[i + 1] - b.y[i]),
                theta: b.theta[i] + w * wrap_step(b.theta[i + 1] - b.theta[i]),
            }
        };
        self.collision.collides(&self.footprint, pose, j)
    }
}

/// Whether `reason` checks only what the start state fixes at the first
/// sample (speed, acceleration, curvature and what follows from them), so
/// that every candidate of a cycle has the same value there.
fn set_by_start(reason: Reason) -> bool {
    matches!(
        reason,
        Reason::Velocity
            | Reason::Acceleration
            | Reason::Curvature
            | Reason::YawRate
            | Reason::LateralAcceleration
    )
}

/// Whether some sample of `range` fails the test `ok`.
fn fails(range: std::ops::Range<usize>, ok: impl Fn(usize) -> bool) -> bool {
    !range.into_iter().all(ok)
}

/// A heading step wrapped to `[−π, π]`, for steps within `(−3π, 3π)` (one
/// grid interval); cheaper than [`amble_path::wrap_angle`].
fn wrap_step(d: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if d > PI {
        d - TAU
    } else if d < -PI {
        d + TAU
    } else {
        d
    }
}

/// `(max right, min left)` of the corridor over `s ∈ [lo, hi]`: the
/// bounds are piecewise linear, so the extremes are at the ends or at
/// corridor samples inside.
fn tightest_bounds(corridor: &Corridor, lo: f64, hi: f64) -> (f64, f64) {
    let (r0, l0) = corridor.bounds(lo);
    let (r1, l1) = corridor.bounds(hi);
    let (mut right, mut left) = (r0.max(r1), l0.min(l1));
    let (_, rs, ls) = corridor.samples();
    for k in corridor.samples_between(lo, hi) {
        right = right.max(rs[k]);
        left = left.min(ls[k]);
    }
    (right, left)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tightest_bounds_include_interior_samples() {
        let c = Corridor::new(
            vec![0.0, 5.0, 10.0],
            vec![-2.0, -1.0, -2.0],
            vec![2.0, 0.5, 2.0],
        )
        .unwrap();
        assert_eq!(tightest_bounds(&c, 4.0, 6.0), (-1.0, 0.5));
        let (r, l) = tightest_bounds(&c, 0.0, 2.5);
        assert!((r + 1.5).abs() < 1e-12 && (l - 1.25).abs() < 1e-12);
        assert_eq!(tightest_bounds(&c, -9.0, -1.0), (-2.0, 2.0));
    }

    proptest::proptest! {
        /// The samples' box is the box of the converted rows' points, a
        /// coordinate that is NaN or ±∞ skipped, grown by the pad.
        #[test]
        fn the_samples_box_is_the_box_around_the_converted_points(
            values in proptest::collection::vec(
                proptest::prop_oneof![
                    8 => -50.0f64..50.0,
                    1 => proptest::strategy::Just(f64::NAN),
                    1 => proptest::strategy::Just(f64::INFINITY),
                    1 => proptest::strategy::Just(f64::NEG_INFINITY),
                ],
                2 * 4 * 7,
            ),
            converted in proptest::collection::vec(proptest::bool::ANY, 4),
            pad in 0.0f64..2.0,
        ) {
            let mut b = CandidateBatch::default();
            b.resize(4, 7);
            let meta = amble_sampling::CandidateMeta {
                t_end: 0.6,
                s_end: 0.0,
                s_d_end: 0.0,
                s_dd_end: 0.0,
                d_end: 0.0,
                valid_samples: 7,
                index: [0; 3],
            };
            b.meta = vec![meta; 4];
            b.converted.copy_from_slice(&converted);
            b.x.copy_from_slice(&values[..28]);
            b.y.copy_from_slice(&values[28..]);
            let rows = || (0..4).filter(|&c| b.converted[c]).flat_map(|c| b.row(c));
            let finite = |column: &[f64]| {
                let v: Vec<f64> = rows().map(|i| column[i]).filter(|v| v.is_finite()).collect();
                (!v.is_empty()).then(|| {
                    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
                    (lo, v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
                })
            };
            let want = finite(&b.x).zip(finite(&b.y)).map(|((x0, x1), (y0, y1))| Region {
                min: [x0 - pad, y0 - pad],
                max: [x1 + pad, y1 + pad],
            });
            proptest::prop_assert_eq!(Region::around_samples(&b, pad), want);
        }

        /// The small turn's reach holds every vertex turned by any angle up
        /// to `phi` (the rounded `sin_cos` values, as the turned box uses
        /// them), and is tight to within `|v|·phi²`: a too-narrow reach
        /// would pass a footprint that leaves the corridor.
        #[test]
        fn the_lateral_reach_holds_every_turn_up_to_phi(
            pts in proptest::collection::vec((-2.5f64..2.5, -1.5f64..1.5), 1..8),
            phi in 0.0f64..SMALL_TURN,
            t in -1.0f64..1.0,
        ) {
            let v: Vec<[f64; 2]> = pts.iter().map(|&(a, b)| [a, b]).collect();
            let [lo, hi] = lateral_reach(&v, phi);
            let (sn, cs) = (t * phi).sin_cos();
            for p in &v {
                let d = p[0] * sn + p[1] * cs;
                proptest::prop_assert!(lo <= d && d <= hi, "{p:?} at {}: {d} not in [{lo}, {hi}]", t * phi);
            }
            // tight: the end turns reach within phi² of the bounds
            let reach = |a: f64| v.iter().map(move |p| p[0] * a.sin() + p[1] * a.cos());
            let top = reach(phi).chain(reach(-phi)).fold(f64::NEG_INFINITY, f64::max);
            let bottom = reach(phi).chain(reach(-phi)).fold(f64::INFINITY, f64::min);
            let slack = 3.0 * phi * phi + 1e-8;
            proptest::prop_assert!(hi - top <= slack && bottom - lo <= slack);
        }
    }

    #[test]
    fn tolerance_is_relative_with_an_absolute_floor() {
        assert!(le(1.0 + 0.5e-9, 1.0));
        assert!(!le(1.0 + 2e-9, 1.0));
        assert!(le(1000.0 * (1.0 + 0.5e-9), 1000.0));
        assert!(!le(1000.0 + 1e-5, 1000.0));
        assert!(le(0.5e-9, 0.0));
        assert!(!le(f64::NAN, 1.0));
    }

    #[test]
    fn report_helpers() {
        let mut r = FeasibilityReport {
            per_candidate: vec![ReasonSet::EMPTY, ReasonSet::only(Reason::Jerk)],
            counts: [0, 0, 1, 0, 0, 0, 0, 0],
            feasible: 1,
            first_contact: vec![None, None],
        };
        assert!(r.is_feasible(0) && !r.is_feasible(1) && !r.is_feasible(2));
        assert_eq!(r.count(Reason::Jerk), 1);
        assert!((r.feasible_ratio() - 0.5).abs() < 1e-15);
        assert_eq!(r.counts_by_name().nth(2), Some(("jerk", 1)));
        let cap = r.per_candidate.capacity();
        r.clear();
        assert!(r.is_empty() && r.per_candidate.capacity() == cap && r.feasible == 0);
    }
}

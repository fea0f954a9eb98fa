//! One regulation cycle: reference terminal states, deviation ellipses,
//! lattices, speed screening and regulated terminal states
//! ([`Regulator::regulate`]).

use std::ops::Range;

use amble_path::FrenetState;
use amble_sampling::{CandidateSpec, Longitudinal, Quintic};

use crate::config::{LateralOrigin, RegulationConfig};
use crate::error::Result;
use crate::input::{CycleInput, LateralFree};
use crate::math::{quintic_min_speed, r_ep, reachable_range, regulate_eta};

/// Tolerance of the speed screening, m/s: a point is dropped when `ṡ_nat <
/// −SPEED_TOL`, `ṡ_nat > v_max + SPEED_TOL` or its quintic's smallest speed
/// is below `−SPEED_TOL`.
pub const SPEED_TOL: f64 = 1e-6;

/// Relative tolerance of the ellipse and corridor tests (points on the
/// boundary are inside).
const GEOM_TOL: f64 = 1e-9;

/// Most lateral grid steps searched on each side of the origin for a free
/// nominal offset (±500 m at the default 0.5 m gap). Without it a corridor
/// 10⁶ m or 1e300 m wide made the search run for minutes (fuzz target
/// `planner`); no walkway or road is that wide.
const MAX_GRID_STEPS: i64 = 1000;

/// How many lattice points went where, for one horizon or the whole cycle.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Counts {
    /// Lattice points generated (`n_s·n_d` per horizon; fewer where a
    /// semi-axis is 0).
    pub lattice: usize,
    /// Dropped: outside the deviation ellipse.
    pub outside_ellipse: usize,
    /// Dropped: `d1` outside the corridor narrowed by half-width and margin
    /// at `s1` (only with [`RegulationConfig::clip_to_corridor`]).
    pub outside_corridor: usize,
    /// Dropped: `ṡ_nat ∉ [0, v_max]` or the quintic has `ṡ < 0` somewhere.
    pub impossible_speed: usize,
    /// Kept: candidates in the output.
    pub kept: usize,
}

impl Counts {
    fn add(&mut self, o: &Counts) {
        self.lattice += o.lattice;
        self.outside_ellipse += o.outside_ellipse;
        self.outside_corridor += o.outside_corridor;
        self.impossible_speed += o.impossible_speed;
        self.kept += o.kept;
    }
}

/// Per horizon `T`: the reference, the ellipse and the lattice spacing (for
/// drawing and reporting).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct HorizonInfo {
    /// Terminal time `T`, s.
    pub t_end: f64,
    /// Nominal terminal state `ξ_nom(T)`: `ṡ_nom = ṡ0 + clip(v_des − ṡ0,
    /// ±a_c T)`, `s_nom = s0 + ½(ṡ0 + ṡ_nom)T`, `d = d_nom`, accelerations
    /// and lateral speed 0.
    pub nominal: FrenetState,
    /// Reference terminal state `ξ_ref(T) = (1 − ρ)ξ_prev(T) + ρ ξ_nom(T)`,
    /// with `d` snapped to the lateral grid: the ellipse's centre and the
    /// lattice's centre point.
    pub reference: FrenetState,
    /// Origin of the lateral grid, m: the corridor centre `d_c` at `s_ref`,
    /// or 0 with [`LateralOrigin::Reference`].
    pub d_c: f64,
    /// Longitudinal semi-axis `a_s`, m.
    pub a_s: f64,
    /// Lateral semi-axis `a_d`, m.
    pub a_d: f64,
    /// Longitudinal gap `gap_s = min(Δ0_s, 2a_s/(n_s − 1))`, m.
    pub gap_s: f64,
    /// Lateral gap `gap_d = min(Δ0_d, 2a_d/(n_d − 1))`, m.
    pub gap_d: f64,
    /// Whether the predicate found `d_nom` free (else `d_nom` is the grid
    /// value at `d_c` and every offset in the corridor was blocked).
    pub nominal_free: bool,
    /// Indices of this horizon's candidates in the per-candidate vectors.
    pub candidates: Range<usize>,
    /// This horizon's counts.
    pub counts: Counts,
}

/// The output of one cycle. Per-candidate vectors are parallel: entry `c`
/// of each belongs to `specs[c]`. Buffers are reused across cycles.
#[derive(Debug, Clone, Default)]
pub struct RegulatedCluster {
    /// Candidates: `T`, `Longitudinal::Position { s1, ṡ1 = η1[0], s̈1 =
    /// η1[1] }`, `d_end = d1`, `index = [i_T, i_s, i_d]` (the reference is
    /// `[i_T, (n_s − 1)/2, (n_d − 1)/2]`).
    pub specs: Vec<CandidateSpec>,
    /// Regulated terminal state `η1 = [ṡ, s̈, ḋ, d̈]` (the terminal target
    /// of the refinement; sampling uses `η1[0..2]` and `ḋ = d̈ = 0`).
    pub eta: Vec<[f64; 4]>,
    /// The horizon's reference `η_ref`.
    pub eta_ref: Vec<[f64; 4]>,
    /// `R_ep = ‖W_ep(η1 − η_ref)‖²` (paper eq. (`endpoint_reg_energy`)).
    pub r_ep: Vec<f64>,
    /// Per horizon, in the configured order.
    pub horizons: Vec<HorizonInfo>,
    /// Totals over the horizons.
    pub counts: Counts,
    /// The `ρ` used (1 without a previous plan).
    pub rho: f64,
}

impl RegulatedCluster {
    /// Number of candidates.
    #[must_use]
    pub fn len(&self) -> usize {
        self.specs.len()
    }

    /// Whether there are no candidates.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.specs.is_empty()
    }

    fn clear(&mut self) {
        self.specs.clear();
        self.eta.clear();
        self.eta_ref.clear();
        self.r_ep.clear();
        self.horizons.clear();
        self.counts = Counts::default();
    }
}

/// Endpoint regulation (ALGORITHM.md §2b): builds the proposed cluster's
/// terminal states each cycle into reused buffers.
///
/// Per horizon `T`:
/// 1. reference `ξ_ref = (1 − ρ)ξ_prev(T) + ρ ξ_nom(T)`;
/// 2. ellipse `((s1 − s_ref)/a_s)² + ((d1 − d_ref)/a_d)² ≤ 1`, `a_s` =
///    `share_s` × the reachable half-range of `s(T)`, `a_d` = `share_d` ×
///    (corridor half-width at `s_ref` − half-width − margin);
/// 3. lattice `s1 = s_ref + i·gap_s`, `d1 = d_ref + j·gap_d`, `|i| ≤ (n_s −
///    1)/2`, `|j| ≤ (n_d − 1)/2`, gaps `min(Δ0, 2a/(n − 1))` (paper eq.
///    (`endpoint_spacing`)), `d_ref` snapped to the fixed grid `d_c + k·gap_d`;
/// 4. drop points outside the ellipse, then points with `ṡ_nat = 2(s1 −
///    s0)/T − ṡ0 ∉ [0, v_max]`; regulate `η1 = η_ref + (I + λ_ep
///    W_ep²)⁻¹(η_nat − η_ref)`, `η_nat = [ṡ_nat, 0, 0, 0]`; drop points whose
///    quintic `(s0, ṡ0, s̈0) → (s1, η1[0], η1[1])` has `ṡ < 0` on `[0, T]`;
/// 5. `R_ep = ‖W_ep(η1 − η_ref)‖²`.
///
/// The grid's origin is `d_c`, the corridor centre, or the reference path
/// (`d = 0`) with [`LateralOrigin::Reference`].
///
/// `d_nom` is the value of the lateral grid nearest `d_c` (ties: the side
/// nearer `d0`, then the left) inside the narrowed corridor whose nominal
/// path from `s0` to `s_nom` at the longest horizon is free by the
/// predicate.
///
/// # References
/// Paper eq. (`endpoint_reg_energy`), eq. (`endpoint_spacing`),
/// eq. (`quintic_long`); ALGORITHM.md §2b.
#[derive(Debug, Clone)]
pub struct Regulator {
    config: RegulationConfig,
    out: RegulatedCluster,
}

impl Regulator {
    /// A regulator with a checked configuration.
    ///
    /// # Errors
    /// What [`RegulationConfig::validate`] reports.
    pub fn new(config: RegulationConfig) -> Result<Self> {
        config.validate()?;
        // room for the full lattice, so that no cycle grows the buffers
        let full = config.horizons.len() * config.n_s * config.n_d;
        let mut out = RegulatedCluster::default();
        out.specs.reserve(full);
        out.eta.reserve(full);
        out.eta_ref.reserve(full);
        out.r_ep.reserve(full);
        out.horizons.reserve(config.horizons.len());
        Ok(Self { config, out })
    }

    /// The configuration.
    #[must_use]
    pub fn config(&self) -> &RegulationConfig {
        &self.config
    }

    /// The last cycle's output.
    #[must_use]
    pub fn cluster(&self) -> &RegulatedCluster {
        &self.out
    }

    /// Runs one cycle and returns its cluster (an empty cluster is an
    /// outcome, not an error: the planner then stops).
    pub fn regulate<F: LateralFree + ?Sized>(
        &mut self,
        input: &CycleInput<'_>,
        free: &F,
    ) -> &RegulatedCluster {
        let cfg = &self.config;
        let out = &mut self.out;
        out.clear();
        let rho = if input.previous.is_some() {
            cfg.rho
        } else {
            1.0
        };
        out.rho = rho;

        let x0 = input.start;
        let v0 = x0.s_d;
        let lim = input.limits;
        let v_max = lim.v_max();
        let a_c = cfg.comfort_accel_for(lim.a_max());
        let v_des = input.v_des.clamp(0.0, v_max);
        let clearance = lim.clearance();
        // ξ_nom(T): the closed form of §2b item 1, or, with a stop to make,
        // the same ramp under the stop's speed cap
        let nominal = |t: f64| match input.stop {
            None => {
                let v = v0 + (v_des - v0).clamp(-a_c * t, a_c * t);
                (x0.s + 0.5 * (v0 + v) * t, v)
            }
            Some(stop) => stop.nominal(x0.s, v0, v_des, a_c, t),
        };
        let nominal_speed = |t: f64| nominal(t).1;
        let nominal_s = |t: f64| nominal(t).0;
        let t_long = cfg.horizons.iter().copied().fold(0.0, f64::max);
        let s_to = nominal_s(t_long).max(x0.s);

        let (hs, hd) = ((cfg.n_s - 1) / 2, (cfg.n_d - 1) / 2);
        // the nominal lateral choice depends only on the grid: cache it
        let mut cache: Option<NominalCache> = None;

        for (it, &t) in cfg.horizons.iter().enumerate() {
            // 1. nominal and reference (longitudinal first: d_c needs s_ref)
            let s_d_nom = nominal_speed(t);
            let s_nom = nominal_s(t);
            let prev = input.previous.map(|p| p.state_at(t));
            let blend = |p: Option<f64>, n: f64| p.map_or(n, |p| (1.0 - rho) * p + rho * n);
            let s_ref = blend(prev.map(|p| p.s), s_nom);
            let s_d_ref = blend(prev.map(|p| p.s_d), s_d_nom);
            let s_dd_ref = blend(prev.map(|p| p.s_dd), 0.0);

            // 2. lateral semi-axis and grid at s_ref
            let (right, left) = input.corridor.bounds(s_ref);
            let d_c = match cfg.lateral_origin {
                LateralOrigin::Reference => 0.0,
                LateralOrigin::Auto | LateralOrigin::CorridorCentre => 0.5 * (right + left),
            };
            let usable = (0.5 * (left - right) - clearance).max(0.0);
            let a_d = cfg.share_d * usable;
            let gap_d = gap(cfg.delta0_d, a_d, cfg.n_d);
            // the corridor-centre grid is symmetric in the corridor by
            // construction; an off-centre origin must not search outside it
            let (lo, hi) = match cfg.lateral_origin {
                LateralOrigin::Reference => (right + clearance, left - clearance),
                LateralOrigin::Auto | LateralOrigin::CorridorCentre => (d_c - usable, d_c + usable),
            };
            let k_max = if gap_d > 0.0 {
                ((hi - d_c).max(d_c - lo).max(0.0) / gap_d + GEOM_TOL)
                    .floor()
                    .min(MAX_GRID_STEPS as f64) as i64
            } else {
                0
            };
            let key = (d_c, gap_d, k_max, lo, hi);
            let (d_nom, nominal_free) = match cache {
                Some(c) if c.key == key => c.value,
                _ => {
                    let grid = Grid {
                        origin: d_c,
                        gap: gap_d,
                        k_max,
                        lo,
                        hi,
                    };
                    let value = nominal_lateral(&grid, x0.d, x0.s, s_to, free);
                    cache = Some(NominalCache { key, value });
                    value
                }
            };
            let d_ref_raw = blend(prev.map(|p| p.d), d_nom);
            let d_ref = if gap_d > 0.0 {
                d_c + ((d_ref_raw - d_c) / gap_d).round() * gap_d
            } else {
                d_c
            };
            let d_d_ref = blend(prev.map(|p| p.d_d), 0.0);
            let d_dd_ref = blend(prev.map(|p| p.d_dd), 0.0);
            let eta_ref = [s_d_ref, s_dd_ref, d_d_ref, d_dd_ref];

            // 3. longitudinal semi-axis and gap
            let (lo, hi) = reachable_range(v0, v_max, lim.a_max(), t);
            let a_s = cfg.share_s * 0.5 * (hi - lo);
            let gap_s = gap(cfg.delta0_s, a_s, cfg.n_s);

            // 4. lattice
            let first = out.specs.len();
            let mut counts = Counts::default();
            let is = if gap_s > 0.0 { 0..cfg.n_s } else { hs..hs + 1 };
            for i in is {
                let off_s = (i as f64 - hs as f64) * gap_s;
                let s1 = s_ref + off_s;
                let es = if a_s > 0.0 { off_s / a_s } else { 0.0 };
                let (cr, cl) = input.corridor.bounds(s1);
                // the longitudinal quintic's speed check depends on `s1` (and
                // the horizon) alone: once per row, when a point first needs it
                let mut row_speed_ok = None;
                let js = if gap_d > 0.0 { 0..cfg.n_d } else { hd..hd + 1 };
                for j in js {
                    counts.lattice += 1;
                    let off_d = (j as f64 - hd as f64) * gap_d;
                    let d1 = d_ref + off_d;
                    let ed = if a_d > 0.0 { off_d / a_d } else { 0.0 };
                    if es * es + ed * ed > 1.0 + GEOM_TOL {
                        counts.outside_ellipse += 1;
                        continue;
                    }
                    let tol = GEOM_TOL * (1.0 + d1.abs());
                    if cfg.clip_to_corridor
                        && (d1 < cr + clearance - tol || d1 > cl - clearance + tol)
                    {
                        counts.outside_corridor += 1;
                        continue;
                    }
                    let s_d_nat = 2.0 * (s1 - x0.s) / t - v0;
                    if !(-SPEED_TOL..=v_max + SPEED_TOL).contains(&s_d_nat) {
                        counts.impossible_speed += 1;
                        continue;
                    }
                    let eta =
                        regulate_eta([s_d_nat, 0.0, 0.0, 0.0], eta_ref, cfg.lambda_ep, cfg.w_ep);
                    let speed_ok = *row_speed_ok.get_or_insert_with(|| {
                        Quintic::new([x0.s, v0, x0.s_dd], [s1, eta[0], eta[1]], t)
                            .is_ok_and(|q| quintic_min_speed(&q.coef(), t) >= -SPEED_TOL)
                    });
                    if !speed_ok {
                        counts.impossible_speed += 1;
                        continue;
                    }
                    counts.kept += 1;
                    out.specs.push(CandidateSpec {
                        t_end: t,
                        longitudinal: Longitudinal::Position {
                            s1,
                            s_d1: eta[0],
                            s_dd1: eta[1],
                        },
                        d_end: d1,
                        index: [it as u16, i as u16, j as u16],
                    });
                    out.eta.push(eta);
                    out.eta_ref.push(eta_ref);
                    out.r_ep.push(r_ep(eta, eta_ref, cfg.w_ep));
                }
            }
            out.counts.add(&counts);
            out.horizons.push(HorizonInfo {
                t_end: t,
                nominal: FrenetState {
                    s: s_nom,
                    s_d: s_d_nom,
                    s_dd: 0.0,
                    d: d_nom,
                    d_d: 0.0,
                    d_dd: 0.0,
                },
                reference: FrenetState {
                    s: s_ref,
                    s_d: s_d_ref,
                    s_dd: s_dd_ref,
                    d: d_ref,
                    d_d: d_d_ref,
                    d_dd: d_dd_ref,
                },
                d_c,
                a_s,
                a_d,
                gap_s,
                gap_d,
                nominal_free,
                candidates: first..out.specs.len(),
                counts,
            });
        }
        &self.out
    }
}

/// The last nominal lateral choice: grid `(d_o, gap_d, k_max, lo, hi)` →
/// `(d_nom, free)`.
#[derive(Clone, Copy)]
struct NominalCache {
    key: (f64, f64, i64, f64, f64),
    value: (f64, bool),
}

/// The lateral grid `origin + k·gap`, `|k| ≤ k_max`, of which only the values
/// in `[lo, hi]` (the corridor narrowed by half-width and margin) are
/// admissible nominal offsets.
struct Grid {
    origin: f64,
    gap: f64,
    k_max: i64,
    lo: f64,
    hi: f64,
}

/// `min(Δ0, 2a/(n − 1))`; 0 when `a = 0` or `n = 1` (a single point).
fn gap(delta0: f64, a: f64, n: usize) -> f64 {
    if n < 2 || a <= 0.0 {
        0.0
    } else {
        delta0.min(2.0 * a / (n - 1) as f64)
    }
}

/// The grid value `d_o + k·gap` (`|k| ≤ k_max`, inside `[lo, hi]`) nearest
/// the origin `d_o` whose nominal path is free; ties go to the side nearer
/// `d0`, then to the left (`k > 0`). `(d_o, false)` if none is.
fn nominal_lateral<F: LateralFree + ?Sized>(
    grid: &Grid,
    d0: f64,
    s_from: f64,
    s_to: f64,
    free: &F,
) -> (f64, bool) {
    let tol = GEOM_TOL * (1.0 + grid.lo.abs().max(grid.hi.abs())) + GEOM_TOL;
    let inside = |d: f64| d >= grid.lo - tol && d <= grid.hi + tol;
    let d_c = grid.origin;
    if inside(d_c) && free.lateral_free(d_c, s_from, s_to) {
        return (d_c, true);
    }
    for m in 1..=grid.k_max {
        let (left, right) = (d_c + m as f64 * grid.gap, d_c - m as f64 * grid.gap);
        let order = if (right - d0).abs() < (left - d0).abs() {
            [right, left]
        } else {
            [left, right]
        };
        for d in order {
            if inside(d) && free.lateral_free(d, s_from, s_to) {
                return (d, true);
            }
        }
    }
    (d_c, false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::Limits;
    use amble_world::Corridor;

    fn cycle(
        origin: LateralOrigin,
        d0: f64,
        free: impl Fn(f64, f64, f64) -> bool,
    ) -> RegulatedCluster {
        let cfg = RegulationConfig {
            lateral_origin: origin,
            ..RegulationConfig::default()
        };
        // off-centre corridor: centre at d = 0.6
        let corridor = Corridor::constant(-0.8, 2.0).unwrap();
        let input = CycleInput {
            start: FrenetState {
                s_d: 1.0,
                d: d0,
                ..FrenetState::default()
            },
            previous: None,
            v_des: 1.0,
            limits: Limits::new(1.4, 0.5, 0.3, 0.2).unwrap(),
            corridor: &corridor,
            stop: None,
        };
        let mut reg = Regulator::new(cfg).unwrap();
        reg.regulate(&input, &free).clone()
    }

    #[test]
    fn the_reference_origin_anchors_the_grid_at_d_zero() {
        let all_free = |_: f64, _: f64, _: f64| true;
        let c = cycle(LateralOrigin::Reference, 0.0, all_free);
        assert!(!c.is_empty());
        for h in &c.horizons {
            assert!(h.d_c.abs() < 1e-15 && h.nominal_free);
            assert!(h.reference.d.abs() < 1e-12, "d_ref = {}", h.reference.d);
            for s in &c.specs[h.candidates.clone()] {
                let k = s.d_end / h.gap_d;
                assert!(
                    (k - k.round()).abs() < 1e-9,
                    "d1 = {} off the grid",
                    s.d_end
                );
            }
        }
        // the corridor centre as the origin: the grid sits around 0.6
        let c = cycle(LateralOrigin::CorridorCentre, 0.0, all_free);
        for h in &c.horizons {
            assert!((h.d_c - 0.6).abs() < 1e-12 && (h.reference.d - 0.6).abs() < 1e-12);
        }
        // `Auto` on its own is the corridor centre
        let a = cycle(LateralOrigin::Auto, 0.0, all_free);
        assert_eq!(a.specs, c.specs);
    }

    #[test]
    fn the_nominal_offset_stays_in_the_corridor_with_the_reference_origin() {
        // blocked around d = 0; the narrowed corridor is [−0.3, 1.5], so the
        // right side (nearer d0) has no free grid value left
        let blocked = |d: f64, _: f64, _: f64| d.abs() >= 0.5;
        let c = cycle(LateralOrigin::Reference, -0.1, blocked);
        for h in &c.horizons {
            assert!(h.nominal_free);
            assert!(
                h.nominal.d >= 0.5 && h.nominal.d <= 1.5 + 1e-9,
                "d_nom = {}",
                h.nominal.d
            );
        }
    }
}

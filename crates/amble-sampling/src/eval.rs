//! Evaluation of candidates on the common grid into the batch, and the
//! batched exact Frenet → Cartesian conversion (the per-cycle hot loop).

use amble_path::{CartesianState, FrenetState, FrenetStateLowSpeed, PathPoint, ReferencePath};

use crate::batch::{CandidateBatch, CandidateMeta, Grid, LateralMode};
use crate::cluster::{CandidateSpec, Longitudinal};
use crate::error::{Error, Result, finite};
use crate::poly::{Quartic, Quintic};

/// Below this arc-length displacement (m) a low-speed candidate holds its
/// lateral offset: no quintic over a vanishing `Δσ`.
pub const MIN_LOW_SPEED_DISPLACEMENT: f64 = 1e-3;
/// Below this ṡ (m/s) the s-derivatives of a time-form lateral motion are
/// held at 0 instead of dividing by ṡ.
pub const MIN_SPEED_FOR_S_DERIVATIVES: f64 = 1e-3;
/// `1 − κr d` at or below this is a singular Frenet frame (as `amble-path`).
pub const SINGULAR_ONE_MINUS_KAPPA_D: f64 = 1e-6;
/// Tolerance of `t_k ≤ T` on the grid, s.
const T_EPS: f64 = 1e-9;

/// The state every candidate starts from, with both lateral forms: time
/// derivatives `ḋ, d̈` (used in high-speed mode) and s-derivatives `d′, d″`
/// (used in low-speed mode).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct FrenetStart {
    /// s, m.
    pub s: f64,
    /// ṡ, m/s.
    pub s_d: f64,
    /// s̈, m/s².
    pub s_dd: f64,
    /// d, m.
    pub d: f64,
    /// ḋ, m/s.
    pub d_d: f64,
    /// d̈, m/s².
    pub d_dd: f64,
    /// d′ = dd/ds.
    pub d_p: f64,
    /// d″ = d²d/ds², 1/m.
    pub d_pp: f64,
}

/// `(d′, d″)` from `(ṡ, s̈, ḋ, d̈)`: `d′ = ḋ/ṡ`, `d″ = (d̈ − d′s̈)/ṡ²`, both 0
/// for `ṡ < 1e-3` (never divide by a vanishing speed).
#[inline]
fn s_derivatives(s_d: f64, s_dd: f64, d_d: f64, d_dd: f64) -> (f64, f64) {
    if s_d < MIN_SPEED_FOR_S_DERIVATIVES {
        (0.0, 0.0)
    } else {
        let d_p = d_d / s_d;
        (d_p, (d_dd - d_p * s_dd) / (s_d * s_d))
    }
}

impl FrenetStart {
    /// From a time-form state; `d′, d″` by
    /// `d′ = ḋ/ṡ`, `d″ = (d̈ − d′s̈)/ṡ²` (0 for `ṡ < 1e-3`).
    #[must_use]
    pub fn from_time_form(f: &FrenetState) -> Self {
        let (d_p, d_pp) = s_derivatives(f.s_d, f.s_dd, f.d_d, f.d_dd);
        Self {
            s: f.s,
            s_d: f.s_d,
            s_dd: f.s_dd,
            d: f.d,
            d_d: f.d_d,
            d_dd: f.d_dd,
            d_p,
            d_pp,
        }
    }

    /// The time-form state `(s, ṡ, s̈, d, ḋ, d̈)`, dropping `d′, d″`: the
    /// inverse of [`from_time_form`](Self::from_time_form).
    #[must_use]
    pub fn time_form(&self) -> FrenetState {
        FrenetState {
            s: self.s,
            s_d: self.s_d,
            s_dd: self.s_dd,
            d: self.d,
            d_d: self.d_d,
            d_dd: self.d_dd,
        }
    }

    /// From a low-speed state; `ḋ = d′ṡ`, `d̈ = d″ṡ² + d′s̈`.
    #[must_use]
    pub fn from_low_speed(f: &FrenetStateLowSpeed) -> Self {
        let t = f.to_time_form();
        Self {
            s: f.s,
            s_d: f.s_d,
            s_dd: f.s_dd,
            d: f.d,
            d_d: t.d_d,
            d_dd: t.d_dd,
            d_p: f.d_p,
            d_pp: f.d_pp,
        }
    }

    fn validate(&self) -> Result<()> {
        finite(&[
            ("start.s", self.s),
            ("start.s_d", self.s_d),
            ("start.s_dd", self.s_dd),
            ("start.d", self.d),
            ("start.d_d", self.d_d),
            ("start.d_dd", self.d_dd),
            ("start.d_p", self.d_p),
            ("start.d_pp", self.d_pp),
        ])
    }
}

/// The longitudinal polynomial of one candidate.
enum Lon {
    Quartic(Quartic),
    Quintic(Quintic),
}

impl Lon {
    fn new(start: &FrenetStart, spec: &CandidateSpec) -> Result<Self> {
        let s0 = [start.s, start.s_d, start.s_dd];
        Ok(match spec.longitudinal {
            Longitudinal::VelocityKeeping { s_d1, s_dd1 } => {
                Self::Quartic(Quartic::new(s0, [s_d1, s_dd1], spec.t_end)?)
            }
            Longitudinal::Position { s1, s_d1, s_dd1 } => {
                Self::Quintic(Quintic::new(s0, [s1, s_d1, s_dd1], spec.t_end)?)
            }
        })
    }

    #[inline]
    fn eval(&self, t: f64) -> [f64; 4] {
        match self {
            Self::Quartic(q) => q.eval(t),
            Self::Quintic(q) => q.eval(t),
        }
    }
}

fn check_spec(spec: &CandidateSpec, horizon: f64) -> Result<()> {
    let t_end = spec.t_end;
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(Error::InvalidDuration { t_end });
    }
    if t_end > horizon + T_EPS {
        return Err(Error::BeyondHorizon { t_end, horizon });
    }
    let l = &spec.longitudinal;
    let s1 = match *l {
        Longitudinal::Position { s1, .. } => s1,
        Longitudinal::VelocityKeeping { .. } => 0.0,
    };
    finite(&[
        ("spec.s1", s1),
        ("spec.s_d1", l.s_d1()),
        ("spec.s_dd1", l.s_dd1()),
        ("spec.d_end", spec.d_end),
    ])
}

/// Evaluates every candidate of `specs` from `start` on `grid` into `batch`
/// (cleared first, allocations reused). ALGORITHM.md §2.
///
/// - Longitudinal: quartic (velocity keeping) or quintic (position target)
///   `(s0, ṡ0, s̈0) → target` at T.
/// - [`LateralMode::LowSpeed`]: `d(σ)` quintic in `σ = s(t) − s0`,
///   `(d0, d0′, d0″) → (d1, 0, 0)` over `Δσ = s(T) − s0`; if
///   `Δσ < 1e-3 m` (standstill or backwards) `d ≡ d0`, `d′ = d″ = 0`. Time
///   derivatives by the chain rule (below). The quintic is evaluated at
///   `σ(t)` as it comes; if `s(t)` is not monotone, `σ` may leave
///   `[0, Δσ]` (the polynomial is extrapolated).
/// - [`LateralMode::HighSpeed`]: `d(t)` quintic `(d0, ḋ0, d̈0) → (d1, 0, 0)`
///   over T, `d′ = ḋ/ṡ`, `d″ = (d̈ − d′s̈)/ṡ²` (both 0 for `ṡ < 1e-3`).
/// - Samples with `t_k > T` are padded as the baseline does: constant
///   velocity `ṡ(T)` (`s̈ = s⃛ = 0`) and constant `d(T)` (`ḋ = d̈ = d⃛ = 0`,
///   `d′ = d″ = 0`).
///
/// Low-speed chain rule:
/// $$ \dot d = d'\dot s,\quad \ddot d = d''\dot s^2 + d'\ddot s,\quad
///    \dddot d = d'''\dot s^3 + 3d''\dot s\ddot s + d'\dddot s. $$
///
/// `meta[c].valid_samples` counts the samples with `t_k ≤ T + 1e-9`. The
/// Cartesian columns are not reset (they may hold a previous cycle's values)
/// and `converted` is all false until [`to_cartesian`] runs.
///
/// # Errors
/// Nothing is written (the batch is left empty) if the start state is not
/// finite ([`Error::NonFinite`]) or a spec has `T ≤ 0`
/// ([`Error::InvalidDuration`]), `T > horizon` ([`Error::BeyondHorizon`]) or
/// a non-finite target.
pub fn fill(
    batch: &mut CandidateBatch,
    grid: Grid,
    start: &FrenetStart,
    specs: &[CandidateSpec],
    mode: LateralMode,
) -> Result<()> {
    start.validate().inspect_err(|_| batch.clear())?;
    if !(grid.dt.is_finite() && grid.dt > 0.0) {
        batch.clear();
        return Err(Error::InvalidConfig {
            name: "grid.dt",
            value: grid.dt,
            expected: "finite and > 0",
        });
    }
    let horizon = grid.horizon();
    for spec in specs {
        check_spec(spec, horizon).inspect_err(|_| batch.clear())?;
    }
    let ns = grid.samples();
    batch.dt = grid.dt;
    batch.mode = Some(mode);
    // No clear-and-zero: every Frenet value is overwritten below and every
    // Cartesian value by `to_cartesian` (a row a budget leaves unconverted
    // is flagged, never read), so only growth is initialised.
    batch.meta.clear();
    batch.converted.clear();
    batch.resize(specs.len(), ns);
    batch.meta.reserve(specs.len());
    let mut prev: Option<&CandidateSpec> = None;
    // first rows of the longitudinal profile before this one and of this one
    let mut blocks = (0, 0);
    for (c, spec) in specs.iter().enumerate() {
        let base = c * ns;
        // Rows of one longitudinal profile (in the baseline, every d1 of a
        // (T, ṡ1)) copy it instead of evaluating it again.
        let lon_copied = prev.is_some_and(|p| same_longitudinal(p, spec));
        if lon_copied {
            for v in [
                &mut batch.s,
                &mut batch.s_d,
                &mut batch.s_dd,
                &mut batch.s_ddd,
            ] {
                v.copy_within(base - ns..base, base);
            }
        } else if c > 0 {
            blocks = (blocks.1, c);
        }
        prev = Some(spec);
        // In the time form the lateral row depends on (T, d1) alone: the
        // row at the same place one longitudinal profile back (in the
        // baseline, the same d1 at the ṡ1 before) is copied when it has
        // them, instead of the quintic being solved and evaluated again.
        let back = blocks.0 + (c - blocks.1);
        let lat_copied =
            mode == LateralMode::HighSpeed && back < blocks.1 && same_lateral(&specs[back], spec);
        if lat_copied {
            let from = back * ns..back * ns + ns;
            for v in [
                &mut batch.d,
                &mut batch.d_d,
                &mut batch.d_dd,
                &mut batch.d_ddd,
            ] {
                v.copy_within(from.clone(), base);
            }
        }
        let row = base..base + ns;
        let meta = fill_row(
            RowOut {
                s: &mut batch.s[row.clone()],
                s_d: &mut batch.s_d[row.clone()],
                s_dd: &mut batch.s_dd[row.clone()],
                s_ddd: &mut batch.s_ddd[row.clone()],
                d: &mut batch.d[row.clone()],
                d_d: &mut batch.d_d[row.clone()],
                d_dd: &mut batch.d_dd[row.clone()],
                d_ddd: &mut batch.d_ddd[row.clone()],
                d_p: &mut batch.d_p[row.clone()],
                d_pp: &mut batch.d_pp[row],
            },
            grid.dt,
            start,
            spec,
            mode,
            [lon_copied, lat_copied],
        );
        match meta {
            Ok(m) => batch.meta.push(m),
            Err(e) => {
                batch.clear();
                return Err(e);
            }
        }
    }
    Ok(())
}

/// Whether two specs have bit-identical terminal time and lateral target
/// (the time form's whole lateral row, from one start).
fn same_lateral(a: &CandidateSpec, b: &CandidateSpec) -> bool {
    a.t_end.to_bits() == b.t_end.to_bits() && a.d_end.to_bits() == b.d_end.to_bits()
}

/// Whether two specs have bit-identical longitudinal motion.
fn same_longitudinal(a: &CandidateSpec, b: &CandidateSpec) -> bool {
    let bits = |s: &CandidateSpec| {
        let (kind, s1) = match s.longitudinal {
            Longitudinal::VelocityKeeping { .. } => (0u8, 0.0f64),
            Longitudinal::Position { s1, .. } => (1, s1),
        };
        (
            kind,
            s.t_end.to_bits(),
            s1.to_bits(),
            s.longitudinal.s_d1().to_bits(),
            s.longitudinal.s_dd1().to_bits(),
        )
    };
    bits(a) == bits(b)
}

/// The Frenet columns of one row.
struct RowOut<'a> {
    s: &'a mut [f64],
    s_d: &'a mut [f64],
    s_dd: &'a mut [f64],
    s_ddd: &'a mut [f64],
    d: &'a mut [f64],
    d_d: &'a mut [f64],
    d_dd: &'a mut [f64],
    d_ddd: &'a mut [f64],
    d_p: &'a mut [f64],
    d_pp: &'a mut [f64],
}

/// Fills one row; the longitudinal columns are already there if
/// `lon_copied`.
fn fill_row(
    out: RowOut<'_>,
    dt: f64,
    start: &FrenetStart,
    spec: &CandidateSpec,
    mode: LateralMode,
    [lon_copied, lat_copied]: [bool; 2],
) -> Result<CandidateMeta> {
    let t_end = spec.t_end;
    let ns = out.s.len();
    let valid = (0..ns)
        .take_while(|&k| k as f64 * dt <= t_end + T_EPS)
        .count();
    let lon = Lon::new(start, spec)?;
    let [s_t, s_d_t, _, _] = lon.eval(t_end);
    if !lon_copied {
        for k in 0..ns {
            let t = k as f64 * dt;
            let [s, sd, sdd, sddd] = if k < valid {
                lon.eval(t.min(t_end))
            } else {
                [s_t + s_d_t * (t - t_end), s_d_t, 0.0, 0.0]
            };
            out.s[k] = s;
            out.s_d[k] = sd;
            out.s_dd[k] = sdd;
            out.s_ddd[k] = sddd;
        }
    }
    if lat_copied {
        // d … d⃛ of the row (padding included) are the copied row's; only
        // the s-derivatives depend on this row's s(t)
        for k in 0..ns {
            (out.d_p[k], out.d_pp[k]) = if k < valid {
                s_derivatives(out.s_d[k], out.s_dd[k], out.d_d[k], out.d_dd[k])
            } else {
                (0.0, 0.0)
            };
        }
        return Ok(meta_of(spec, s_t, valid));
    }
    let d_end = [spec.d_end, 0.0, 0.0];
    // Lateral polynomial in σ (low speed) or t (high speed); `None` holds d0.
    let lat = match mode {
        LateralMode::LowSpeed => {
            let span = s_t - start.s;
            (span >= MIN_LOW_SPEED_DISPLACEMENT)
                .then(|| Quintic::new([start.d, start.d_p, start.d_pp], d_end, span))
                .transpose()?
        }
        LateralMode::HighSpeed => Some(Quintic::new(
            [start.d, start.d_d, start.d_dd],
            d_end,
            t_end,
        )?),
    };
    let (d_t, lat_valid) = match &lat {
        None => (start.d, 0),
        Some(q) => (q.eval(q.t_end())[0], valid),
    };
    match (mode, &lat) {
        (_, None) => {}
        (LateralMode::LowSpeed, Some(q)) => {
            for k in 0..valid {
                let (sd, sdd, sddd) = (out.s_d[k], out.s_dd[k], out.s_ddd[k]);
                let [l0, l1, l2, l3] = q.eval(out.s[k] - start.s);
                out.d[k] = l0;
                out.d_d[k] = l1 * sd;
                out.d_dd[k] = l2 * sd * sd + l1 * sdd;
                out.d_ddd[k] = l3 * sd * sd * sd + 3.0 * l2 * sd * sdd + l1 * sddd;
                out.d_p[k] = l1;
                out.d_pp[k] = l2;
            }
        }
        (LateralMode::HighSpeed, Some(q)) => {
            for k in 0..valid {
                let [l0, l1, l2, l3] = q.eval((k as f64 * dt).min(t_end));
                let (dp, dpp) = s_derivatives(out.s_d[k], out.s_dd[k], l1, l2);
                out.d[k] = l0;
                out.d_d[k] = l1;
                out.d_dd[k] = l2;
                out.d_ddd[k] = l3;
                out.d_p[k] = dp;
                out.d_pp[k] = dpp;
            }
        }
    }
    // Held lateral state, and the padding past T: constant d(T).
    for k in lat_valid..ns {
        out.d[k] = d_t;
        out.d_d[k] = 0.0;
        out.d_dd[k] = 0.0;
        out.d_ddd[k] = 0.0;
        out.d_p[k] = 0.0;
        out.d_pp[k] = 0.0;
    }
    Ok(meta_of(spec, s_t, valid))
}

/// The row's record: `spec`'s targets, `s(T)` and the samples up to `T`.
fn meta_of(spec: &CandidateSpec, s_end: f64, valid: usize) -> CandidateMeta {
    CandidateMeta {
        t_end: spec.t_end,
        s_end,
        s_d_end: spec.longitudinal.s_d1(),
        s_dd_end: spec.longitudinal.s_dd1(),
        d_end: spec.d_end,
        valid_samples: valid,
        index: spec.index,
    }
}

/// Wraps `a ∈ (−3π, 3π]` to `(−π, π]` (sums of two angles in `(−π, π]`),
/// like [`amble_path::wrap_angle`] there.
#[inline]
fn wrap(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if a > PI {
        a - TAU
    } else if a <= -PI {
        a + TAU
    } else {
        a
    }
}

#[inline]
fn all_finite(c: &CartesianState) -> bool {
    (c.x + c.y + c.theta + c.kappa + c.v + c.a).is_finite()
}

/// Low-speed Frenet → Cartesian at a known path point `r = r(f.s)`, the
/// formula of [`ReferencePath::low_speed_to_cartesian`] inlined for the
/// batch (tested against it), with `Δθ = atan2(d′, 1 − κr d)`:
/// $$ \theta = \theta_{r} + \Delta\theta,\quad v = \frac{\dot s(1-\kappa_{r} d)}{\cos\Delta\theta},\quad
///    \kappa = \Big(\big(d'' + (\kappa_{r}' d + \kappa_{r} d')\tan\Delta\theta\big)
///    \frac{\cos^2\Delta\theta}{1-\kappa_{r} d} + \kappa_{r}\Big)\frac{\cos\Delta\theta}{1-\kappa_{r} d}, $$
/// $$ a = \ddot s\frac{1-\kappa_{r} d}{\cos\Delta\theta} + \frac{\dot s^2}{\cos\Delta\theta}
///    \Big(d'\big(\frac{\kappa(1-\kappa_{r} d)}{\cos\Delta\theta}-\kappa_{r}\big) - (\kappa_{r}' d+\kappa_{r} d')\Big). $$
///
/// `None` where `1 − κr d ≤ 1e-6` or a result is not finite.
#[inline]
#[must_use]
pub fn low_speed_cartesian_at(r: &PathPoint, f: &FrenetStateLowSpeed) -> Option<CartesianState> {
    low_speed_kernel(&Frame::new(*r), f, None)
}

/// [`low_speed_cartesian_at`] with the path frame's `sin θr, cos θr` known.
#[inline]
fn low_speed_kernel(
    fr: &Frame,
    f: &FrenetStateLowSpeed,
    offset: Option<f64>,
) -> Option<CartesianState> {
    let (r, sin_r, cos_r) = (&fr.r, fr.sin, fr.cos);
    let om = 1.0 - r.kappa * f.d;
    if om.is_nan() || om <= SINGULAR_ONE_MINUS_KAPPA_D {
        return None;
    }
    // cos Δθ = om/hyp, 1/cos Δθ = hyp/om, tan Δθ = d′/om: two divisions.
    let hyp = (om * om + f.d_p * f.d_p).sqrt();
    let inv_om = 1.0 / om;
    let cos = om / hyp;
    let sec = hyp * inv_om;
    let tan = f.d_p * inv_om;
    let kd = r.dkappa * f.d + r.kappa * f.d_p;
    let kappa = ((f.d_pp + kd * tan) * cos * cos * inv_om + r.kappa) * cos * inv_om;
    let kk = kappa * hyp - r.kappa;
    let c = CartesianState {
        x: r.x - f.d * sin_r,
        y: r.y + f.d * cos_r,
        // om > 0, so atan2(d′, om) = atan(d′/om), and atan is the cheaper call
        // (or the batch's vector form of it, [`heading_offsets`]).
        theta: wrap(r.theta + offset.unwrap_or_else(|| tan.atan())),
        kappa,
        v: f.s_d * hyp,
        a: f.s_dd * hyp + f.s_d * f.s_d * sec * (f.d_p * kk - kd),
    };
    all_finite(&c).then_some(c)
}

/// Time-form Frenet → Cartesian at a known path point `r = r(f.s)`, the
/// formula of [`ReferencePath::to_cartesian`] inlined for the batch:
/// $$ \dot p = A\, t_{r} + \dot d\, n_{r},\quad
///    \ddot p = (\dot A - \kappa_{r} \dot s \dot d)\, t_{r} + (\kappa_{r} A \dot s + \ddot d)\, n_{r}, $$
/// `A = ṡ(1 − κr d)`, `Ȧ = s̈(1 − κr d) − ṡ(κr′ṡd + κr ḋ)`; `v = |ṗ|`,
/// `θ = θr + atan2(ḋ, A)`, `a = ṗ·p̈/v`, `κ = (ṗ × p̈)/v³`; at standstill
/// (`v < 1e-9`) `θ = θr`, `κ = 0`.
///
/// `None` where `1 − κr d ≤ 1e-6` or a result is not finite.
#[inline]
#[must_use]
pub fn time_cartesian_at(r: &PathPoint, f: &FrenetState) -> Option<CartesianState> {
    time_kernel(&Frame::new(*r), f, None)
}

/// [`time_cartesian_at`] with the path frame's `sin θr, cos θr` known.
#[inline]
fn time_kernel(fr: &Frame, f: &FrenetState, offset: Option<f64>) -> Option<CartesianState> {
    let (r, sin_r, cos_r) = (&fr.r, fr.sin, fr.cos);
    let om = 1.0 - r.kappa * f.d;
    if om.is_nan() || om <= SINGULAR_ONE_MINUS_KAPPA_D {
        return None;
    }
    let a_big = f.s_d * om;
    let a_dot = f.s_dd * om - f.s_d * (r.dkappa * f.s_d * f.d + r.kappa * f.d_d);
    let (vt, vn) = (a_big, f.d_d);
    let at = a_dot - r.kappa * f.s_d * f.d_d;
    let an = r.kappa * a_big * f.s_d + f.d_dd;
    let v = (vt * vt + vn * vn).sqrt();
    let (x, y) = (r.x - f.d * sin_r, r.y + f.d * cos_r);
    let c = if v < 1e-9 {
        CartesianState {
            x,
            y,
            theta: r.theta,
            kappa: 0.0,
            v,
            a: at,
        }
    } else {
        CartesianState {
            x,
            y,
            theta: wrap(r.theta + offset.unwrap_or_else(|| vn.atan2(vt))),
            kappa: (vt * an - vn * at) / (v * v * v),
            v,
            a: (vt * at + vn * an) / v,
        }
    };
    all_finite(&c).then_some(c)
}

/// A path point with `sin θr`, `cos θr`.
#[derive(Clone, Copy)]
struct Frame {
    r: PathPoint,
    sin: f64,
    cos: f64,
}

impl Frame {
    const ZERO: Self = Self {
        r: PathPoint {
            s: 0.0,
            x: 0.0,
            y: 0.0,
            theta: 0.0,
            kappa: 0.0,
            dkappa: 0.0,
        },
        sin: 0.0,
        cos: 1.0,
    };

    #[inline]
    fn new(r: PathPoint) -> Self {
        let (sin, cos) = r.theta.sin_cos();
        Self { r, sin, cos }
    }

    /// The frame at `s`, its tangent straight from the spline.
    #[inline]
    fn at(path: &ReferencePath, s: f64) -> Self {
        let (r, [sin, cos]) = path.eval_frame(s);
        Self { r, sin, cos }
    }
}

/// Rows up to this many samples share path look-ups (a stack cache).
const FRAME_CACHE: usize = 64;

/// Whether two rows have bit-identical `s` samples.
#[inline]
fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
}

/// Exact Frenet → Cartesian for every sample of the batch (low-speed
/// formulas from `d′, d″` in [`LateralMode::LowSpeed`], time-form formulas
/// in [`LateralMode::HighSpeed`]), writing `x, y, θ, κ, κ̇, v, a`. The
/// heading offset `θ − θr` of rows of up to 64 samples comes from `wide`'s
/// vector `atan2` / `atan`, within a few ulps of the libm call of
/// [`time_cartesian_at`] / [`low_speed_cartesian_at`].
///
/// `κ̇` is the forward difference on the grid, `κ̇_k = (κ_{k+1} − κ_k)/dt`,
/// the last sample repeating the previous one (the peer's Δκ/dt form, not
/// the exact chain rule).
///
/// `converted[c]` is false if any sample of candidate `c` is singular
/// (`1 − κr d ≤ 1e-6`) or gives a non-finite value; the rest of that row then
/// repeats the last good sample (or, at the first sample, the path point
/// `r(s) + d·n` with the path heading and zero κ, v, a), so every value in
/// the batch is finite.
///
/// Allocation-free. Consecutive rows with bit-identical `s(t)` (in the
/// baseline every `d1` of one `(T, ṡ1)`) share their path look-ups, so the
/// path is evaluated once per longitudinal profile (rows of up to 64
/// samples). Does nothing if `fill` was not called (`mode` is `None`).
pub fn to_cartesian(batch: &mut CandidateBatch, path: &ReferencePath) {
    to_cartesian_while(batch, path, || true);
}

/// [`to_cartesian_while`] until the instant `until` (`None`: every row),
/// the clock read after every chunk; returns the rows converted.
pub fn to_cartesian_until(
    batch: &mut CandidateBatch,
    path: &ReferencePath,
    until: Option<std::time::Instant>,
) -> usize {
    to_cartesian_while(batch, path, || {
        until.is_none_or(|u| std::time::Instant::now() < u)
    })
}

/// Rows converted between two calls of `more` in [`to_cartesian_while`].
pub const CONVERT_CHUNK: usize = 16;

/// [`to_cartesian`] of the rows in order for as long as `more()` says so:
/// asked after every [`CONVERT_CHUNK`] rows (the first chunk is always
/// converted, so that a cycle has candidates to check and a region for
/// its collision world).
/// When it says no, the rows left are flagged `converted[c] = false`
/// (their Cartesian values are whatever the batch held before: no check
/// or cost may read them) and the number of rows converted is returned;
/// all of them (`batch.len()`) when `more` never stopped it. For a time
/// budget: `more` reads the clock.
pub fn to_cartesian_while(
    batch: &mut CandidateBatch,
    path: &ReferencePath,
    mut more: impl FnMut() -> bool,
) -> usize {
    let Some(mode) = batch.mode else {
        return 0;
    };
    let ns = batch.samples;
    let inv_dt = 1.0 / batch.dt;
    let cacheable = ns <= FRAME_CACHE;
    let mut cache = [Frame::ZERO; FRAME_CACHE];
    let mut cached: Option<usize> = None;
    // each row's heading offsets (rows the cache holds), [`heading_offsets`]
    let mut offsets = [0.0; FRAME_CACHE];
    for c in 0..batch.len() {
        if c > 0 && c % CONVERT_CHUNK == 0 && !more() {
            batch.converted[c..].fill(false);
            return c;
        }
        let base = c * ns;
        if cacheable
            && !cached.is_some_and(|b| same_bits(&batch.s[b..b + ns], &batch.s[base..base + ns]))
        {
            for (slot, &s) in cache.iter_mut().zip(&batch.s[base..base + ns]) {
                *slot = Frame::at(path, s);
            }
            cached = Some(base);
        }
        if cacheable {
            heading_offsets(mode, batch, base, &cache[..ns], &mut offsets[..ns]);
        }
        let mut ok = true;
        for j in 0..ns {
            let k = base + j;
            let fr = if cacheable {
                cache[j]
            } else {
                Frame::at(path, batch.s[k])
            };
            let out = match mode {
                LateralMode::LowSpeed => low_speed_kernel(
                    &fr,
                    &FrenetStateLowSpeed {
                        s: batch.s[k],
                        s_d: batch.s_d[k],
                        s_dd: batch.s_dd[k],
                        d: batch.d[k],
                        d_p: batch.d_p[k],
                        d_pp: batch.d_pp[k],
                    },
                    cacheable.then_some(offsets[j]),
                ),
                LateralMode::HighSpeed => time_kernel(
                    &fr,
                    &FrenetState {
                        s: batch.s[k],
                        s_d: batch.s_d[k],
                        s_dd: batch.s_dd[k],
                        d: batch.d[k],
                        d_d: batch.d_d[k],
                        d_dd: batch.d_dd[k],
                    },
                    cacheable.then_some(offsets[j]),
                ),
            };
            if let Some(cs) = out {
                batch.x[k] = cs.x;
                batch.y[k] = cs.y;
                batch.theta[k] = cs.theta;
                batch.kappa[k] = cs.kappa;
                batch.v[k] = cs.v;
                batch.a[k] = cs.a;
                batch.heading_offset[k] = wrap(cs.theta - fr.r.theta);
            } else {
                ok = false;
                let fill = if j > 0 {
                    batch.cartesian_at(k - 1)
                } else {
                    placeholder(&fr.r, batch.d[k])
                };
                let offset = if j > 0 {
                    batch.heading_offset[k - 1]
                } else {
                    0.0
                };
                for i in k..base + ns {
                    batch.heading_offset[i] = offset;
                    batch.x[i] = fill.x;
                    batch.y[i] = fill.y;
                    batch.theta[i] = fill.theta;
                    batch.kappa[i] = fill.kappa;
                    batch.v[i] = fill.v;
                    batch.a[i] = fill.a;
                }
                break;
            }
        }
        let kappa = &batch.kappa[base..base + ns];
        let kappa_dot = &mut batch.kappa_dot[base..base + ns];
        for k in 0..ns.saturating_sub(1) {
            kappa_dot[k] = (kappa[k + 1] - kappa[k]) * inv_dt;
        }
        match ns {
            0 => {}
            1 => kappa_dot[0] = 0.0,
            _ => kappa_dot[ns - 1] = kappa_dot[ns - 2],
        }
        batch.converted[c] = ok;
    }
    batch.len()
}

/// The heading offsets `Δθ` of one row's samples, four at a time with
/// `wide`'s vector `atan2` / `atan` (within an ulp or so of libm's, and
/// faster in the portable build: the `heading_offset_24800` bench):
/// `atan2(ḋ, ṡ(1 − κr d))` in the time form, `atan(d′/(1 − κr d))` in the
/// low-speed form, with the same operands as the kernels. Samples the
/// kernels reject (`1 − κr d ≤ 1e-6`, non-finite) get whatever the vector
/// call gives; the kernels never read them.
fn heading_offsets(
    mode: LateralMode,
    batch: &CandidateBatch,
    base: usize,
    frames: &[Frame],
    out: &mut [f64],
) {
    use wide::f64x4;
    let (mut num, mut den) = ([0.0; FRAME_CACHE], [1.0; FRAME_CACHE]);
    for (j, fr) in frames.iter().enumerate() {
        let k = base + j;
        let om = 1.0 - fr.r.kappa * batch.d[k];
        match mode {
            LateralMode::HighSpeed => {
                num[j] = batch.d_d[k];
                den[j] = batch.s_d[k] * om;
            }
            LateralMode::LowSpeed => num[j] = batch.d_p[k] * (1.0 / om),
        }
    }
    let lanes = out.len().div_ceil(4) * 4;
    for q in (0..lanes).step_by(4) {
        let n = f64x4::from([num[q], num[q + 1], num[q + 2], num[q + 3]]);
        let v = match mode {
            LateralMode::HighSpeed => {
                n.atan2(f64x4::from([den[q], den[q + 1], den[q + 2], den[q + 3]]))
            }
            LateralMode::LowSpeed => n.atan(),
        }
        .to_array();
        let end = (q + 4).min(out.len());
        out[q..end].copy_from_slice(&v[..end - q]);
    }
}

/// Finite stand-in for a first sample that cannot be converted.
fn placeholder(r: &PathPoint, d: f64) -> CartesianState {
    let p = r.offset(d);
    let p = if p[0].is_finite() && p[1].is_finite() {
        p
    } else {
        [0.0, 0.0]
    };
    CartesianState {
        x: p[0],
        y: p[1],
        theta: if r.theta.is_finite() { r.theta } else { 0.0 },
        kappa: 0.0,
        v: 0.0,
        a: 0.0,
    }
}

/// One row (candidate `c`) as a trajectory: the time-form Frenet state and
/// the Cartesian state of each sample, `t_k = k·dt`.
///
/// # Panics
/// If `c ≥ batch.len()`.
pub fn row_frenet(
    batch: &CandidateBatch,
    c: usize,
) -> impl ExactSizeIterator<Item = (FrenetState, CartesianState)> + '_ {
    assert!(c < batch.len(), "candidate {c} of {}", batch.len());
    batch
        .row(c)
        .map(|i| (batch.frenet_at(i), batch.cartesian_at(i)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The vector heading offsets are libm's `atan2(ḋ, ṡ(1 − κr d))`
        /// (time form) and `atan(d′/(1 − κr d))` (low-speed form) within
        /// a few ulps, sample for sample, for every row length the frame
        /// cache holds and a row that does not start at 0.
        #[test]
        fn vector_heading_offsets_match_libm(
            // per sample: κr, d, ḋ, ṡ, d′
            samples in prop::collection::vec(
                (-0.2..0.2f64, -2.0..2.0f64, -1.0..1.0f64, 0.0..3.0f64, -1.0..1.0f64),
                1..=FRAME_CACHE,
            ),
            high in any::<bool>(),
        ) {
            let ns = samples.len();
            let mut b = CandidateBatch::default();
            b.resize(2, ns);
            let base = ns;
            let mut frames = vec![Frame::ZERO; ns];
            for (j, (fr, &(kappa, d, d_d, s_d, d_p))) in frames.iter_mut().zip(&samples).enumerate() {
                let k = base + j;
                fr.r.kappa = kappa;
                (b.d[k], b.d_d[k], b.s_d[k], b.d_p[k]) = (d, d_d, s_d, d_p);
            }
            let mode = if high { LateralMode::HighSpeed } else { LateralMode::LowSpeed };
            let mut out = vec![f64::NAN; ns];
            heading_offsets(mode, &b, base, &frames, &mut out);
            for (j, (fr, got)) in frames.iter().zip(&out).enumerate() {
                let k = base + j;
                let om = 1.0 - fr.r.kappa * b.d[k];
                let want = match mode {
                    LateralMode::HighSpeed => b.d_d[k].atan2(b.s_d[k] * om),
                    LateralMode::LowSpeed => (b.d_p[k] * (1.0 / om)).atan(),
                };
                prop_assert!(
                    (got - want).abs() <= 4.0 * f64::EPSILON,
                    "sample {j} of {ns}: {got} against libm's {want}"
                );
            }
        }
    }
}

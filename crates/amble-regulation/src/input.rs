//! What one regulation cycle reads: the start state, the previous plan, the
//! limits, the corridor and a collision predicate for the nominal lateral
//! offset.

use amble_path::FrenetState;
use amble_sampling::CandidateBatch;
use amble_world::{Corridor, StopProfile};

use crate::error::{Result, check};

/// Device limits and clearance, checked once at construction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    v_max: f64,
    a_max: f64,
    half_width: f64,
    safety_margin: f64,
}

impl Limits {
    /// `v_max > 0` (m/s), `a_max > 0` (m/s²), device `half_width ≥ 0` (m)
    /// and `safety_margin ≥ 0` (m).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`](crate::Error::InvalidParameter) naming the value.
    pub fn new(v_max: f64, a_max: f64, half_width: f64, safety_margin: f64) -> Result<Self> {
        check("v_max", v_max, |v| v > 0.0, "> 0")?;
        check("a_max", a_max, |v| v > 0.0, "> 0")?;
        check("half_width", half_width, |v| v >= 0.0, "≥ 0")?;
        check("safety_margin", safety_margin, |v| v >= 0.0, "≥ 0")?;
        Ok(Self {
            v_max,
            a_max,
            half_width,
            safety_margin,
        })
    }

    /// Speed limit `v_max`, m/s.
    #[must_use]
    pub fn v_max(&self) -> f64 {
        self.v_max
    }

    /// Acceleration limit `a_max`, m/s².
    #[must_use]
    pub fn a_max(&self) -> f64 {
        self.a_max
    }

    /// Device half-width, m.
    #[must_use]
    pub fn half_width(&self) -> f64 {
        self.half_width
    }

    /// Safety margin, m.
    #[must_use]
    pub fn safety_margin(&self) -> f64 {
        self.safety_margin
    }

    /// Half-width plus safety margin: how far the device centre keeps from a
    /// corridor bound, m.
    #[must_use]
    pub fn clearance(&self) -> f64 {
        self.half_width + self.safety_margin
    }
}

/// The previous cycle's selected plan, sampled on the common grid
/// (`dt`-spaced, Frenet time derivatives), borrowed from the planner.
///
/// Sample `k` is the plan at `t_start + k·dt`; `elapsed = t0 − t_start` is
/// how far into it the current cycle starts (usually one `dt`). Every slice
/// has the same non-zero length.
#[derive(Debug, Clone, Copy)]
pub struct PreviousPlan<'a> {
    /// Grid step, s.
    pub dt: f64,
    /// `t0 − t_start`, s.
    pub elapsed: f64,
    /// s, m.
    pub s: &'a [f64],
    /// ṡ, m/s.
    pub s_d: &'a [f64],
    /// s̈, m/s².
    pub s_dd: &'a [f64],
    /// d, m.
    pub d: &'a [f64],
    /// ḋ, m/s.
    pub d_d: &'a [f64],
    /// d̈, m/s².
    pub d_dd: &'a [f64],
}

impl<'a> PreviousPlan<'a> {
    /// Candidate `c` of a batch as the previous plan.
    ///
    /// # Panics
    /// If `c` is not a candidate of the batch.
    #[must_use]
    pub fn from_batch(batch: &'a CandidateBatch, c: usize, elapsed: f64) -> Self {
        let r = batch.row(c);
        Self {
            dt: batch.dt,
            elapsed,
            s: &batch.s[r.clone()],
            s_d: &batch.s_d[r.clone()],
            s_dd: &batch.s_dd[r.clone()],
            d: &batch.d[r.clone()],
            d_d: &batch.d_d[r.clone()],
            d_dd: &batch.d_dd[r],
        }
    }

    /// `ξ_prev(τ)`: the plan at `t0 + τ`, linearly interpolated between
    /// samples; past its last sample it is continued at constant velocity
    /// (`s += ṡ_end·Δt`, `d += ḋ_end·Δt`, accelerations 0).
    #[must_use]
    pub fn state_at(&self, tau: f64) -> FrenetState {
        let n = self
            .s
            .len()
            .min(self.s_d.len())
            .min(self.s_dd.len())
            .min(self.d.len())
            .min(self.d_d.len())
            .min(self.d_dd.len());
        if n == 0 {
            return FrenetState::default();
        }
        let t = (self.elapsed + tau).max(0.0);
        let last = n - 1;
        let t_end = last as f64 * self.dt;
        if t >= t_end || self.dt <= 0.0 {
            let extra = (t - t_end).max(0.0);
            // at the last sample itself (to rounding) the plan's own accelerations
            let past = extra > 1e-9;
            return FrenetState {
                s: self.s[last] + self.s_d[last] * extra,
                s_d: self.s_d[last],
                s_dd: if past { 0.0 } else { self.s_dd[last] },
                d: self.d[last] + self.d_d[last] * extra,
                d_d: self.d_d[last],
                d_dd: if past { 0.0 } else { self.d_dd[last] },
            };
        }
        let x = t / self.dt;
        let k = (x.floor() as usize).min(last - 1);
        let w = x - k as f64;
        let lerp = |v: &[f64]| v[k] + w * (v[k + 1] - v[k]);
        FrenetState {
            s: lerp(self.s),
            s_d: lerp(self.s_d),
            s_dd: lerp(self.s_dd),
            d: lerp(self.d),
            d_d: lerp(self.d_d),
            d_dd: lerp(self.d_dd),
        }
    }
}

/// Whether a straight nominal path at constant lateral offset `d` (m) from
/// arc length `s_from` to `s_to` (m), over the planning horizon, is
/// collision-free with the safety margin. The planner implements it from
/// the world; any `Fn(f64, f64, f64) -> bool` is one.
pub trait LateralFree {
    /// `true` if the nominal path at offset `d` over `[s_from, s_to]` is free.
    fn lateral_free(&self, d: f64, s_from: f64, s_to: f64) -> bool;
}

impl<F: Fn(f64, f64, f64) -> bool> LateralFree for F {
    fn lateral_free(&self, d: f64, s_from: f64, s_to: f64) -> bool {
        self(d, s_from, s_to)
    }
}

/// Everything one cycle reads (ALGORITHM.md §2b).
#[derive(Debug, Clone, Copy)]
pub struct CycleInput<'a> {
    /// Start state `ξ0 = [s0, ṡ0, s̈0, d0, ḋ0, d̈0]` at `t0`.
    pub start: FrenetState,
    /// The previous selected plan; `None` in the first cycle and after an
    /// emergency, which makes `ρ = 1` (the reference is the nominal motion).
    pub previous: Option<PreviousPlan<'a>>,
    /// Desired speed `v_des`, m/s (clamped to `[0, v_max]`).
    pub v_des: f64,
    /// Device limits and clearance.
    pub limits: Limits,
    /// The corridor: centre `d_c(s)` and bounds.
    pub corridor: &'a Corridor,
    /// A stop the task asks for (destination or the route's end): the
    /// nominal motion ramps toward `v_des` but never above the stop's
    /// speed cap ([`StopProfile::nominal`]). `None`: the closed form of
    /// ALGORITHM.md §2b item 1.
    pub stop: Option<StopProfile>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn previous_plan_interpolates_and_continues_at_constant_velocity() {
        let s: Vec<f64> = (0..11).map(|k| 0.1 * f64::from(k)).collect(); // ṡ = 1
        let s_d = vec![1.0; 11];
        let s_dd = vec![0.3; 11];
        let d: Vec<f64> = (0..11).map(|k| 0.01 * f64::from(k)).collect(); // ḋ = 0.1
        let d_d = vec![0.1; 11];
        let d_dd = vec![0.2; 11];
        let p = PreviousPlan {
            dt: 0.1,
            elapsed: 0.1,
            s: &s,
            s_d: &s_d,
            s_dd: &s_dd,
            d: &d,
            d_d: &d_d,
            d_dd: &d_dd,
        };
        let x = p.state_at(0.45); // plan time 0.55
        assert_abs_diff_eq!(x.s, 0.55, epsilon = 1e-12);
        assert_abs_diff_eq!(x.d, 0.055, epsilon = 1e-12);
        assert_abs_diff_eq!(x.s_dd, 0.3, epsilon = 1e-12);
        let x = p.state_at(0.9); // exactly the last sample
        assert_abs_diff_eq!(x.s, 1.0, epsilon = 1e-12);
        assert_abs_diff_eq!(x.s_dd, 0.3, epsilon = 1e-12);
        let x = p.state_at(1.9); // 1 s past the end
        assert_abs_diff_eq!(x.s, 2.0, epsilon = 1e-12);
        assert_abs_diff_eq!(x.s_d, 1.0, epsilon = 1e-12);
        assert_abs_diff_eq!(x.d, 0.2, epsilon = 1e-12);
        assert_abs_diff_eq!(x.s_dd, 0.0);
        assert_abs_diff_eq!(x.d_dd, 0.0);
    }

    #[test]
    fn limits_are_checked_once() {
        assert!(Limits::new(1.4, 0.5, 0.3, 0.2).is_ok());
        assert!(Limits::new(0.0, 0.5, 0.3, 0.2).is_err());
        assert!(Limits::new(1.4, f64::NAN, 0.3, 0.2).is_err());
        assert!(Limits::new(1.4, 0.5, -0.1, 0.2).is_err());
    }
}

//! Quintic and quartic polynomials from boundary conditions, in closed form.
//!
//! Both are polynomials in one variable `t ∈ [0, T]` (time for `s(t)` and
//! the high-speed `d(t)`, arc-length displacement for the low-speed `d(s)`).
//! Evaluation outside `[0, T]` extrapolates the polynomial; the batch
//! evaluation never does that and pads past `T` instead (ALGORITHM.md §2).

use crate::error::{Error, Result, finite};

/// `[p(t), p′(t), p″(t), p‴(t)]` of `Σ c_i t^i` by Horner's rule.
#[inline]
fn horner<const N: usize>(c: &[f64; N], t: f64) -> [f64; 4] {
    let (mut p0, mut p1, mut p2, mut p3) = (0.0, 0.0, 0.0, 0.0);
    for &ci in c.iter().rev() {
        p3 = p3 * t + p2;
        p2 = p2 * t + p1;
        p1 = p1 * t + p0;
        p0 = p0 * t + ci;
    }
    // Taylor coefficients: p2 = p″/2, p3 = p‴/6.
    [p0, p1, 2.0 * p2, 6.0 * p3]
}

fn check_duration(t_end: f64) -> Result<()> {
    if t_end.is_finite() && t_end > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidDuration { t_end })
    }
}

/// Quintic `x(t) = Σ_{i=0}^{5} c_i t^i` meeting position, velocity and
/// acceleration at both ends: paper eq. (`quintic_long`) for `s(t)`, and
/// eq. (`quintic_lat`) for the lateral motion (`d(s)` at low speed, `d(t)`
/// at high speed).
///
/// With `x(0) = x0`, `x′(0) = v0`, `x″(0) = a0`, `x(T) = x1`, `x′(T) = v1`,
/// `x″(T) = a1`, the coefficients are, with the residuals of the
/// constant-acceleration motion
/// `h = x1 − (x0 + v0 T + a0 T²/2)`, `Δv = v1 − (v0 + a0 T)`, `Δa = a1 − a0`:
/// $$ c_{0} = x_{0},\quad c_{1} = v_{0},\quad c_{2} = \tfrac{a_{0}}{2},\qquad
///    c_{3} = \frac{10h - 4\Delta v\,T + \tfrac12\Delta a\,T^2}{T^3},\quad
///    c_{4} = \frac{-15h + 7\Delta v\,T - \Delta a\,T^2}{T^4},\quad
///    c_{5} = \frac{6h - 3\Delta v\,T + \tfrac12\Delta a\,T^2}{T^5}. $$
/// Identifiers: `x0, v0, a0` = `start`, `x1, v1, a1` = `end`, `T` = `t_end`.
///
/// # References
/// Paper eq. (`quintic_long`), eq. (`quintic_lat`); Werling et al., "Optimal
/// trajectory generation for dynamic street scenarios in a Frenét frame",
/// ICRA 2010, doi:10.1109/ROBOT.2010.5509799.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quintic {
    coef: [f64; 6],
    t_end: f64,
}

impl Quintic {
    /// Quintic from `start = [x0, v0, a0]` at 0 to `end = [x1, v1, a1]` at
    /// `t_end`.
    ///
    /// # Errors
    /// [`Error::InvalidDuration`] if `t_end ≤ 0` or not finite,
    /// [`Error::NonFinite`] for a non-finite boundary value.
    pub fn new(start: [f64; 3], end: [f64; 3], t_end: f64) -> Result<Self> {
        check_duration(t_end)?;
        let [x0, v0, a0] = start;
        let [x1, v1, a1] = end;
        finite(&[
            ("x0", x0),
            ("v0", v0),
            ("a0", a0),
            ("x1", x1),
            ("v1", v1),
            ("a1", a1),
        ])?;
        let t = t_end;
        let t2 = t * t;
        let h = x1 - (x0 + v0 * t + 0.5 * a0 * t2);
        let dv = v1 - (v0 + a0 * t);
        let da = a1 - a0;
        let c3 = (10.0 * h - 4.0 * dv * t + 0.5 * da * t2) / (t2 * t);
        let c4 = (-15.0 * h + 7.0 * dv * t - da * t2) / (t2 * t2);
        let c5 = (6.0 * h - 3.0 * dv * t + 0.5 * da * t2) / (t2 * t2 * t);
        Ok(Self {
            coef: [x0, v0, 0.5 * a0, c3, c4, c5],
            t_end,
        })
    }

    /// `[x, x′, x″, x‴]` at `t` (meaningful for `t ∈ [0, T]`).
    #[inline]
    #[must_use]
    pub fn eval(&self, t: f64) -> [f64; 4] {
        horner(&self.coef, t)
    }

    /// Coefficients `[c0, …, c5]`.
    #[must_use]
    pub fn coef(&self) -> [f64; 6] {
        self.coef
    }

    /// Duration `T`.
    #[must_use]
    pub fn t_end(&self) -> f64 {
        self.t_end
    }
}

/// Quartic `x(t) = Σ_{i=0}^{4} c_i t^i` for velocity keeping: position,
/// velocity and acceleration at 0, velocity and acceleration at `T`, the
/// terminal position free (the peer's longitudinal polynomial; Werling et
/// al. 2010, §III-B).
///
/// With `Δv = v1 − (v0 + a0 T)` and `Δa = a1 − a0`:
/// $$ c_{0} = x_{0},\quad c_{1} = v_{0},\quad c_{2} = \tfrac{a_{0}}{2},\qquad
///    c_{3} = \frac{3\Delta v - \Delta a\,T}{3T^2},\quad
///    c_{4} = \frac{-2\Delta v + \Delta a\,T}{4T^3}. $$
/// Identifiers: `x0, v0, a0` = `start`, `v1, a1` = `end`, `T` = `t_end`.
///
/// # References
/// Werling et al., "Optimal trajectory generation for dynamic street
/// scenarios in a Frenét frame", ICRA 2010, doi:10.1109/ROBOT.2010.5509799;
/// the longitudinal motion of paper eq. (`quintic_long`) with a free end
/// position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quartic {
    coef: [f64; 5],
    t_end: f64,
}

impl Quartic {
    /// Quartic from `start = [x0, v0, a0]` at 0 to `end = [v1, a1]` at
    /// `t_end`.
    ///
    /// # Errors
    /// [`Error::InvalidDuration`] if `t_end ≤ 0` or not finite,
    /// [`Error::NonFinite`] for a non-finite boundary value.
    pub fn new(start: [f64; 3], end: [f64; 2], t_end: f64) -> Result<Self> {
        check_duration(t_end)?;
        let [x0, v0, a0] = start;
        let [v1, a1] = end;
        finite(&[("x0", x0), ("v0", v0), ("a0", a0), ("v1", v1), ("a1", a1)])?;
        let t = t_end;
        let dv = v1 - (v0 + a0 * t);
        let da = a1 - a0;
        let c3 = (3.0 * dv - da * t) / (3.0 * t * t);
        let c4 = (-2.0 * dv + da * t) / (4.0 * t * t * t);
        Ok(Self {
            coef: [x0, v0, 0.5 * a0, c3, c4],
            t_end,
        })
    }

    /// `[x, x′, x″, x‴]` at `t` (meaningful for `t ∈ [0, T]`).
    #[inline]
    #[must_use]
    pub fn eval(&self, t: f64) -> [f64; 4] {
        horner(&self.coef, t)
    }

    /// Coefficients `[c0, …, c4]`.
    #[must_use]
    pub fn coef(&self) -> [f64; 5] {
        self.coef
    }

    /// Duration `T`.
    #[must_use]
    pub fn t_end(&self) -> f64 {
        self.t_end
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// `|a − b| ≤ 1e-9 · scale`.
    fn close(a: f64, b: f64, scale: f64) -> bool {
        (a - b).abs() <= 1e-9 * scale.max(1.0)
    }

    proptest! {
        #[test]
        fn quintic_meets_boundary_conditions(
            x0 in -100.0..100.0f64, v0 in -20.0..20.0f64, a0 in -10.0..10.0f64,
            x1 in -100.0..100.0f64, v1 in -20.0..20.0f64, a1 in -10.0..10.0f64,
            t in 0.5..5.0f64,
        ) {
            let q = Quintic::new([x0, v0, a0], [x1, v1, a1], t).unwrap();
            let scale = x0.abs() + x1.abs() + (v0.abs() + v1.abs()) * t
                + (a0.abs() + a1.abs()) * t * t;
            let [p, pd, pdd, _] = q.eval(0.0);
            prop_assert!(close(p, x0, scale) && close(pd * t, v0 * t, scale)
                && close(pdd * t * t, a0 * t * t, scale));
            let [p, pd, pdd, _] = q.eval(t);
            prop_assert!(close(p, x1, scale), "x(T) = {p}, want {x1}");
            prop_assert!(close(pd * t, v1 * t, scale), "v(T) = {pd}, want {v1}");
            prop_assert!(close(pdd * t * t, a1 * t * t, scale), "a(T) = {pdd}, want {a1}");
        }

        #[test]
        fn quartic_meets_boundary_conditions(
            x0 in -100.0..100.0f64, v0 in -20.0..20.0f64, a0 in -10.0..10.0f64,
            v1 in -20.0..20.0f64, a1 in -10.0..10.0f64, t in 0.5..5.0f64,
        ) {
            let q = Quartic::new([x0, v0, a0], [v1, a1], t).unwrap();
            let scale = x0.abs() + (v0.abs() + v1.abs()) * t + (a0.abs() + a1.abs()) * t * t;
            let [p, pd, pdd, _] = q.eval(0.0);
            prop_assert!(close(p, x0, scale) && close(pd * t, v0 * t, scale)
                && close(pdd * t * t, a0 * t * t, scale));
            let [_, pd, pdd, _] = q.eval(t);
            prop_assert!(close(pd * t, v1 * t, scale), "v(T) = {pd}, want {v1}");
            prop_assert!(close(pdd * t * t, a1 * t * t, scale), "a(T) = {pdd}, want {a1}");
        }

        #[test]
        fn derivatives_match_finite_differences(
            v0 in -5.0..5.0f64, a0 in -3.0..3.0f64, x1 in -10.0..10.0f64,
            t in 0.5..5.0f64, u in 0.1..0.9f64,
        ) {
            let q = Quintic::new([0.0, v0, a0], [x1, 0.0, 0.0], t).unwrap();
            let (tm, h) = (u * t, 1e-5);
            let [_, _, pdd, pddd] = q.eval(tm);
            let fd = (q.eval(tm + h)[1] - q.eval(tm - h)[1]) / (2.0 * h);
            prop_assert!((fd - pdd).abs() < 1e-5 * (1.0 + pdd.abs()));
            let fd3 = (q.eval(tm + h)[2] - q.eval(tm - h)[2]) / (2.0 * h);
            prop_assert!((fd3 - pddd).abs() < 1e-4 * (1.0 + pddd.abs()));
        }
    }

    #[test]
    fn refuses_bad_duration_and_non_finite_values() {
        for t in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                Quintic::new([0.0; 3], [1.0, 0.0, 0.0], t),
                Err(Error::InvalidDuration { .. })
            ));
            assert!(matches!(
                Quartic::new([0.0; 3], [1.0, 0.0], t),
                Err(Error::InvalidDuration { .. })
            ));
        }
        assert!(matches!(
            Quintic::new([0.0, f64::NAN, 0.0], [1.0, 0.0, 0.0], 1.0),
            Err(Error::NonFinite { name: "v0", .. })
        ));
        assert!(matches!(
            Quartic::new([0.0; 3], [1.0, f64::INFINITY], 1.0),
            Err(Error::NonFinite { name: "a1", .. })
        ));
    }
}

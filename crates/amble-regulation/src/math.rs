//! The closed-form pieces of endpoint regulation: the regulated terminal
//! state, `R_ep`, the reachable range of `s(T)`, and the smallest speed of a
//! longitudinal quintic.

/// Regulated terminal state (ALGORITHM.md §2b item 4):
///
/// $$ \eta_{1} = \eta_{\mathrm{ref}} + (I + \lambda_{ep} W_{ep}^2)^{-1}
///    (\eta_{\mathrm{nat}} - \eta_{\mathrm{ref}}), $$
///
/// the minimiser of `‖η − η_nat‖² + λ_ep ‖W_ep (η − η_ref)‖²` with `W_ep =
/// diag(w)`; component-wise `η1_k = (η_nat,k + λ w_k² η_ref,k)/(1 + λ w_k²)`.
/// `η = [ṡ, s̈, ḋ, d̈]` (m/s, m/s², m/s, m/s²); `lambda` = `λ_ep`, `w` = the
/// diagonal of `W_ep`.
///
/// # References
/// Paper eq. (`endpoint_reg_energy`) (the penalty it minimises).
#[must_use]
pub fn regulate_eta(eta_nat: [f64; 4], eta_ref: [f64; 4], lambda: f64, w: [f64; 4]) -> [f64; 4] {
    std::array::from_fn(|k| eta_ref[k] + (eta_nat[k] - eta_ref[k]) / (1.0 + lambda * w[k] * w[k]))
}

/// Regulated terminal deviation (paper eq. (`endpoint_reg_energy`)):
///
/// $$ \mathcal{R}_{ep} = \lVert W_{ep} (\eta_{i} - \eta_{\mathrm{ref}}) \rVert^2
///    = \sum_{k} w_{k}^2 (\eta_{i,k} - \eta_{\mathrm{ref},k})^2. $$
///
/// # References
/// Paper eq. (`endpoint_reg_energy`).
#[must_use]
pub fn r_ep(eta: [f64; 4], eta_ref: [f64; 4], w: [f64; 4]) -> f64 {
    (0..4)
        .map(|k| {
            let e = w[k] * (eta[k] - eta_ref[k]);
            e * e
        })
        .sum()
}

/// Reachable range `[Δs_min, Δs_max]` of the displacement `s(T) − s0` under
/// `0 ≤ ṡ`, speed limit `v_max` and `|s̈| ≤ a_max`, from speed `v0` (m/s,
/// clamped to ≥ 0; the initial acceleration is ignored):
/// `Δs_max` accelerates at `a_max` to `v_max` (or decelerates to it from
/// above) and cruises; `Δs_min` brakes at `a_max` to a stop and stays.
#[must_use]
pub fn reachable_range(v0: f64, v_max: f64, a_max: f64, t: f64) -> (f64, f64) {
    let v0 = v0.max(0.0);
    let ramp = |v_from: f64, v_to: f64| {
        let sign = if v_to >= v_from { 1.0 } else { -1.0 };
        let t1 = ((v_to - v_from).abs() / a_max).min(t);
        let v1 = v_from + sign * a_max * t1;
        0.5 * (v_from + v1) * t1 + v1 * (t - t1)
    };
    let hi = ramp(v0, v_max);
    let lo = ramp(v0, 0.0);
    (lo, hi.max(lo))
}

/// Smallest speed `min_{t∈[0,T]} ṡ(t)` of a longitudinal quintic (paper
/// eq. (`quintic_long`)) `s(t) = Σ c_i tⁱ` (`c` = its coefficients) over
/// `[0, T]`, exactly: the
/// minimum lies at an end or at a root of `s̈`; the roots of the jerk (a
/// quadratic) split `[0, T]` into pieces on which `s̈` is monotone, and each
/// piece's root is found by bisection.
#[must_use]
pub fn quintic_min_speed(c: &[f64; 6], t: f64) -> f64 {
    let vel =
        |x: f64| c[1] + x * (2.0 * c[2] + x * (3.0 * c[3] + x * (4.0 * c[4] + x * 5.0 * c[5])));
    let acc = |x: f64| 2.0 * c[2] + x * (6.0 * c[3] + x * (12.0 * c[4] + x * 20.0 * c[5]));
    // jerk = 6c3 + 24c4 t + 60c5 t²
    let (qa, qb, qc) = (60.0 * c[5], 24.0 * c[4], 6.0 * c[3]);
    let mut cuts = [0.0, t, t, t, t];
    let mut n = 1;
    let scale = qa.abs().max(qb.abs() / t.max(1e-12)).max(1e-300);
    if qa.abs() > 1e-12 * scale {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let sq = disc.sqrt();
            // numerically stable pair of roots
            let q = -0.5 * (qb + qb.signum() * sq);
            let roots = [q / qa, if q == 0.0 { 0.0 } else { qc / q }];
            for r in roots {
                if r > 0.0 && r < t {
                    cuts[n] = r;
                    n += 1;
                }
            }
        }
    } else if qb.abs() > 0.0 {
        let r = -qc / qb;
        if r > 0.0 && r < t {
            cuts[n] = r;
            n += 1;
        }
    }
    cuts[n] = t;
    cuts[..=n].sort_by(f64::total_cmp);
    let mut min = vel(0.0).min(vel(t));
    for w in cuts[..=n].windows(2) {
        let (mut lo, mut hi) = (w[0], w[1]);
        let (flo, fhi) = (acc(lo), acc(hi));
        if flo == 0.0 {
            min = min.min(vel(lo));
        }
        if flo * fhi >= 0.0 {
            continue;
        }
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if (acc(mid) < 0.0) == (flo < 0.0) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        min = min.min(vel(0.5 * (lo + hi)));
    }
    min
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    use amble_sampling::Quintic;

    proptest! {
        #[test]
        fn min_speed_matches_dense_sampling(
            v0 in 0.0..2.0f64, a0 in -1.0..1.0f64,
            ds in 0.0..6.0f64, v1 in 0.0..2.0f64, a1 in -1.0..1.0f64,
            t in 1.0..3.0f64,
        ) {
            let q = Quintic::new([0.0, v0, a0], [ds, v1, a1], t).unwrap();
            let dense = (0..=20_000)
                .map(|k| q.eval(t * f64::from(k) / 20_000.0)[1])
                .fold(f64::INFINITY, f64::min);
            let exact = quintic_min_speed(&q.coef(), t);
            prop_assert!(exact <= dense + 1e-12);
            prop_assert!(dense - exact < 1e-6, "exact {exact} dense {dense}");
        }

        #[test]
        fn regulation_is_the_minimiser(
            nat in proptest::array::uniform4(-3.0..3.0f64),
            rf in proptest::array::uniform4(-3.0..3.0f64),
            w in proptest::array::uniform4(0.0..3.0f64),
            lambda in 0.0..5.0f64,
        ) {
            let eta = regulate_eta(nat, rf, lambda, w);
            // gradient of ‖η − η_nat‖² + λ‖W(η − η_ref)‖² vanishes
            for k in 0..4 {
                let g = 2.0 * (eta[k] - nat[k]) + 2.0 * lambda * w[k] * w[k] * (eta[k] - rf[k]);
                prop_assert!(g.abs() < 1e-9);
            }
        }
    }

    #[test]
    fn reachable_range_of_a_walker() {
        // v0 = 1, v_max = 1.4, a_max = 0.5, T = 3: 0.96 + 2.2·1.4 = 4.04; stop after 1 m
        let (lo, hi) = reachable_range(1.0, 1.4, 0.5, 3.0);
        assert_abs_diff_eq!(hi, 4.04, epsilon = 1e-12);
        assert_abs_diff_eq!(lo, 1.0, epsilon = 1e-12);
        // too short to reach either limit
        let (lo, hi) = reachable_range(1.0, 1.4, 0.5, 0.5);
        assert_abs_diff_eq!(hi, 0.5 + 0.0625, epsilon = 1e-12);
        assert_abs_diff_eq!(lo, 0.5 - 0.0625, epsilon = 1e-12);
        // above the limit: decelerate to it
        let (_, hi) = reachable_range(2.0, 1.0, 1.0, 2.0);
        assert_abs_diff_eq!(hi, 1.5 + 1.0, epsilon = 1e-12);
    }

    #[test]
    fn r_ep_is_the_weighted_norm() {
        assert_abs_diff_eq!(
            r_ep(
                [1.0, 2.0, 0.0, 0.0],
                [0.0, 0.0, 0.0, 1.0],
                [2.0, 1.0, 1.0, 3.0]
            ),
            4.0 + 4.0 + 9.0
        );
    }
}

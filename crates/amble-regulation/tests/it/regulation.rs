//! The closed-form regulation `η1 = η_ref + (I + λ W²)⁻¹(η_nat − η_ref)`
//! against a direct numerical minimisation of
//! `‖η − η_nat‖² + λ‖W(η − η_ref)‖²`, on random inputs and on every
//! candidate of a cluster; and `R_ep` per candidate.

use amble_regulation::{CycleInput, PreviousPlan, RegulationConfig, Regulator, r_ep, regulate_eta};
use amble_world::Corridor;
use proptest::prelude::*;

/// Minimises `f(η) = ‖η − η_nat‖² + λ‖W(η − η_ref)‖²` by gradient descent
/// with a fixed step below 2/L (L = 2·max(1 + λw²)), knowing nothing of the
/// closed form.
fn minimise(nat: [f64; 4], rf: [f64; 4], lambda: f64, w: [f64; 4]) -> [f64; 4] {
    let f = |x: &[f64; 4]| -> f64 {
        (0..4)
            .map(|k| (x[k] - nat[k]).powi(2) + lambda * (w[k] * (x[k] - rf[k])).powi(2))
            .sum()
    };
    let lip = 2.0
        * (0..4)
            .map(|k| 1.0 + lambda * w[k] * w[k])
            .fold(0.0, f64::max);
    let step = 1.0 / lip;
    let mut x = [0.0; 4];
    for _ in 0..20_000 {
        let g: [f64; 4] = std::array::from_fn(|k| {
            2.0 * (x[k] - nat[k]) + 2.0 * lambda * w[k] * w[k] * (x[k] - rf[k])
        });
        if g.iter().map(|v| v * v).sum::<f64>() < 1e-26 {
            break;
        }
        for k in 0..4 {
            x[k] -= step * g[k];
        }
    }
    // and no nearby point is lower
    let fx = f(&x);
    for k in 0..4 {
        for h in [-1e-4, 1e-4] {
            let mut y = x;
            y[k] += h;
            assert!(f(&y) >= fx);
        }
    }
    x
}

proptest! {
    #[test]
    fn closed_form_equals_direct_minimisation(
        nat in proptest::array::uniform4(-3.0..3.0f64),
        rf in proptest::array::uniform4(-3.0..3.0f64),
        w in proptest::array::uniform4(0.0..3.0f64),
        lambda in 0.0..5.0f64,
    ) {
        let closed = regulate_eta(nat, rf, lambda, w);
        let direct = minimise(nat, rf, lambda, w);
        for k in 0..4 {
            prop_assert!((closed[k] - direct[k]).abs() < 1e-9, "{k}: {} vs {}", closed[k], direct[k]);
        }
    }
}

#[test]
fn every_candidate_carries_the_minimiser_and_its_r_ep() {
    let cfg = RegulationConfig {
        lambda_ep: 2.0,
        w_ep: [1.0, 0.5, 1.5, 0.7],
        ..RegulationConfig::default()
    };
    let corridor = Corridor::constant(-1.2, 1.2).unwrap();
    // a previous plan slower, accelerating and drifting left, so η_ref has
    // all four components non-zero
    let n = 31;
    let s: Vec<f64> = (0..n).map(|k| 0.8 * f64::from(k) * 0.1).collect();
    let s_d = vec![0.8; 31];
    let s_dd = vec![0.1; 31];
    let d: Vec<f64> = (0..n).map(|k| 0.01 * f64::from(k)).collect();
    let d_d = vec![0.1; 31];
    let d_dd = vec![0.02; 31];
    let prev = PreviousPlan {
        dt: 0.1,
        elapsed: 0.1,
        s: &s,
        s_d: &s_d,
        s_dd: &s_dd,
        d: &d,
        d_d: &d_d,
        d_dd: &d_dd,
    };
    let mut start = crate::start(0.8, 0.01);
    start.s = 0.08;
    let input = CycleInput {
        start,
        previous: Some(prev),
        v_des: 1.0,
        limits: crate::walker_limits(),
        corridor: &corridor,
        stop: None,
    };
    let mut reg = Regulator::new(cfg.clone()).unwrap();
    let c = reg.regulate(&input, &|_: f64, _: f64, _: f64| true);
    assert!(c.len() > 300, "{}", c.len());
    for (k, spec) in c.specs.iter().enumerate() {
        let amble_sampling::Longitudinal::Position { s1, s_d1, s_dd1 } = spec.longitudinal else {
            panic!("position target expected");
        };
        let s_d_nat = 2.0 * (s1 - start.s) / spec.t_end - start.s_d;
        let direct = minimise(
            [s_d_nat, 0.0, 0.0, 0.0],
            c.eta_ref[k],
            cfg.lambda_ep,
            cfg.w_ep,
        );
        for (got, want) in c.eta[k].iter().zip(direct) {
            approx::assert_abs_diff_eq!(*got, want, epsilon = 1e-9);
        }
        approx::assert_abs_diff_eq!(s_d1, c.eta[k][0]);
        approx::assert_abs_diff_eq!(s_dd1, c.eta[k][1]);
        approx::assert_abs_diff_eq!(c.r_ep[k], r_ep(c.eta[k], c.eta_ref[k], cfg.w_ep));
        // within the previous plan (past its end the accelerations are 0)
        if spec.t_end + 0.1 <= 3.0 + 1e-9 {
            assert!(c.eta_ref[k].iter().all(|v| v.abs() > 1e-6));
        }
    }
}

//! The polish QP: the polished plan satisfies every limit and starts at
//! `ξ_0`; an infeasible problem falls back without a panic.

use amble_momentum::{MomentumConfig, PolishLimits, Refiner, SharedInputs, SolverStatus};
use amble_path::FrenetState;
use proptest::prelude::*;

use crate::common::{self, End, Street};

const DT: f64 = 0.1;
const N: usize = 30;
const LIMITS: PolishLimits = PolishLimits {
    v_max: 1.5,
    a_max: 1.0,
    j_max_long: 2.0,
    j_max_lat: 2.0,
};
/// Tolerance of the limit checks: clarabel's feasibility tolerance (1e-8,
/// relative) after the exact forward simulation of the solved jerks.
const TOL: f64 = 1e-6;

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn polished_plan_satisfies_every_limit_and_starts_at_xi0(
        s_d in 0.3..1.3_f64,
        s_dd in -0.3..0.3_f64,
        d in -0.8..0.8_f64,
        d_d in -0.2..0.2_f64,
        t_end in 1.5..3.0_f64,
        v1 in 0.0..2.0_f64,
        d1 in -1.5..1.5_f64,
        ds in -1.0..1.0_f64,
    ) {
        let xi0 = FrenetState { s: 1.0, s_d, s_dd, d, d_d, d_dd: 0.0 };
        // Targets that may well violate the limits (v1 up to 2 > v_max, d1
        // outside the corridor): the polish must bring the plan inside.
        let s1 = xi0.s + 0.5 * (s_d + v1) * t_end + ds;
        let (mut b, targets) = common::batch(xi0, &[End { t_end, s1, v1, d1 }], DT, N, 1.1);
        let shared = common::shared(xi0, N + 1, 12.0);
        let env = Street::default();
        let mut r = Refiner::new(MomentumConfig::default()).unwrap();
        r.refine_batch(&mut b, &targets, &shared, &env).unwrap();
        let res = r.polish(&mut b, 0, &targets[0], &shared, &env, &LIMITS).unwrap();
        prop_assert_eq!(res.status, SolverStatus::Solved);
        // clarabel ran exactly when the unconstrained step left the limits
        prop_assert_eq!(res.qp_solves > 0, res.iterations > 0);
        let i0 = b.row(0).start;
        let start = [b.s[i0], b.s_d[i0], b.s_dd[i0], b.d[i0], b.d_d[i0], b.d_dd[i0]];
        for (g, w) in start.iter().zip([xi0.s, xi0.s_d, xi0.s_dd, xi0.d, xi0.d_d, xi0.d_dd]) {
            prop_assert_eq!(g.to_bits(), w.to_bits());
        }
        let (lo, hi) = (-1.2, 1.2);
        for k in 1..=N {
            prop_assert!(b.s_d[k] >= -TOL && b.s_d[k] <= LIMITS.v_max + TOL, "ṡ_{} = {}", k, b.s_d[k]);
            prop_assert!(b.s_dd[k].abs() <= LIMITS.a_max + TOL, "s̈_{} = {}", k, b.s_dd[k]);
            prop_assert!(b.d[k] >= lo - TOL && b.d[k] <= hi + TOL, "d_{} = {}", k, b.d[k]);
        }
        for k in 0..N {
            prop_assert!(b.s_ddd[k].abs() <= LIMITS.j_max_long + TOL, "s⃛_{} = {}", k, b.s_ddd[k]);
            prop_assert!(b.d_ddd[k].abs() <= LIMITS.j_max_lat + TOL, "d⃛_{} = {}", k, b.d_ddd[k]);
        }
        prop_assert!(res.terms.total.is_finite());
    }
}

#[test]
fn infeasible_qp_keeps_the_refined_candidate() {
    // Faster than v_max, and neither the acceleration nor the jerk limit lets
    // it slow down in time.
    let xi0 = FrenetState {
        s: 0.0,
        s_d: 2.0,
        s_dd: 0.0,
        d: 0.0,
        d_d: 0.0,
        d_dd: 0.0,
    };
    let (mut b, targets) = common::batch(
        xi0,
        &[End {
            t_end: 3.0,
            s1: 6.0,
            v1: 2.0,
            d1: 0.0,
        }],
        DT,
        N,
        2.0,
    );
    let shared = SharedInputs::holding_velocity(xi0, N + 1, 12.0).unwrap();
    let env = Street::default();
    let mut r = Refiner::new(MomentumConfig::default()).unwrap();
    r.refine_batch(&mut b, &targets, &shared, &env).unwrap();
    let before = common::row_values(&b, 0);
    let limits = PolishLimits {
        v_max: 1.0,
        a_max: 0.2,
        j_max_long: 0.5,
        j_max_lat: 1.0,
    };
    let res = r
        .polish(&mut b, 0, &targets[0], &shared, &env, &limits)
        .unwrap();
    assert_ne!(res.status, SolverStatus::Solved);
    assert!(res.status.is_infeasible(), "status {:?}", res.status);
    let after = common::row_values(&b, 0);
    assert!(
        before
            .iter()
            .zip(&after)
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
    assert!(res.terms.total.is_finite());
}

#[test]
fn empty_corridor_is_reported_not_panicked() {
    struct Closed;
    impl amble_momentum::Environment for Closed {
        fn v_des(&self, _s: f64) -> f64 {
            1.0
        }
        fn d_centre(&self, _s: f64) -> f64 {
            0.0
        }
        fn d_bounds(&self, _s: f64) -> (f64, f64) {
            (0.5, -0.5)
        }
        fn interaction(&self, _k: usize, _p: [f64; 2], _v: [f64; 2]) -> [f64; 2] {
            [0.0; 2]
        }
        fn sigma2(&self, _k: usize) -> f64 {
            0.0
        }
    }
    let xi0 = common::walker_start();
    let (mut b, targets) = common::batch(
        xi0,
        &[End {
            t_end: 3.0,
            s1: 5.0,
            v1: 1.0,
            d1: 0.0,
        }],
        DT,
        N,
        1.0,
    );
    let shared = common::shared(xi0, N + 1, 12.0);
    let mut r = Refiner::new(MomentumConfig::default()).unwrap();
    let before = common::row_values(&b, 0);
    let res = r
        .polish(&mut b, 0, &targets[0], &shared, &Closed, &LIMITS)
        .unwrap();
    assert!(!res.status.is_solved());
    assert_eq!(before, common::row_values(&b, 0));
}

#[test]
fn polish_without_limits_reproduces_the_unconstrained_solution() {
    // With every limit infinite the QP is the unconstrained problem the
    // batched solve answers (one relinearisation from the refined row).
    let xi0 = common::walker_start();
    let ends = common::ends(&xi0, 1, 2, 2, 3.0);
    let (b0, targets) = common::batch(xi0, &ends, DT, N, 1.1);
    let shared = common::shared(xi0, N + 1, 12.0);
    let env = amble_momentum::UniformEnvironment {
        sigma2: 0.01,
        ..Default::default()
    };
    let cfg = MomentumConfig {
        f_bar_s: f64::INFINITY,
        f_bar_d: f64::INFINITY,
        passes: 1,
        ..MomentumConfig::default()
    };
    let mut r = Refiner::new(cfg).unwrap();
    let mut refined = b0.clone();
    r.refine_batch(&mut refined, &targets, &shared, &env)
        .unwrap();
    let mut polished = refined.clone();
    let inf = PolishLimits {
        v_max: f64::INFINITY,
        a_max: f64::INFINITY,
        j_max_long: f64::INFINITY,
        j_max_lat: f64::INFINITY,
    };
    for (c, target) in targets.iter().enumerate() {
        let res = r
            .polish(&mut polished, c, target, &shared, &env, &inf)
            .unwrap();
        assert_eq!(res.status, SolverStatus::Solved);
        for (a, b) in common::row_values(&refined, c)
            .iter()
            .zip(common::row_values(&polished, c))
        {
            assert!((a - b).abs() < 1e-5 * (1.0 + a.abs()), "{a} vs {b}");
        }
    }
}

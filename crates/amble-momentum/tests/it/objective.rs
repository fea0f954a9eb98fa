//! The objective and its Euler–Lagrange residual: the gradient (costate
//! recursion) agrees with finite differences of `J`, and vanishes at the
//! refined solution.

use amble_momentum::{MomentumConfig, Refiner, SharedInputs, TerminalTarget, Trajectory};
use amble_path::FrenetState;

use crate::common::{self, Frozen, Street};

const DT: f64 = 0.1;
const N: usize = 30;

fn max_abs(g: &[[f64; 2]]) -> f64 {
    g.iter().flatten().fold(0.0, |m, v| m.max(v.abs()))
}

/// `J` as a function of the jerks, the start held at `xi0`.
fn j_of(
    r: &Refiner,
    xi0: FrenetState,
    u: &[[f64; 2]],
    sampled: &Trajectory,
    t: &TerminalTarget,
    sh: &SharedInputs,
) -> f64 {
    r.objective(&Trajectory::from_jerk(xi0, u, DT), sampled, t, sh, &Frozen)
        .unwrap()
        .total
}

#[test]
fn gradient_matches_finite_differences_of_the_objective() {
    let xi0 = common::walker_start();
    let ends = common::ends(&xi0, 1, 2, 2, 3.0);
    let (b, targets) = common::batch(xi0, &ends, DT, N, 1.1);
    let shared = common::shared(xi0, N + 1, 12.0);
    let r = Refiner::new(MomentumConfig::default()).unwrap();
    for (c, target) in targets.iter().enumerate() {
        let sampled = Trajectory::from_row(&b, c);
        // A trajectory that is off the polynomial (perturbed jerks).
        let u: Vec<[f64; 2]> = sampled
            .jerk
            .iter()
            .enumerate()
            .map(|(k, u)| [u[0] + 0.3 * (k as f64).sin(), u[1] - 0.2])
            .collect();
        let traj = Trajectory::from_jerk(xi0, &u, DT);
        let g = r
            .gradient(&traj, &sampled, target, &shared, &Frozen)
            .unwrap();
        let h = 1e-5;
        for k in 0..N {
            for ax in 0..2 {
                let (mut up, mut dn) = (u.clone(), u.clone());
                up[k][ax] += h;
                dn[k][ax] -= h;
                let fd = (j_of(&r, xi0, &up, &sampled, target, &shared)
                    - j_of(&r, xi0, &dn, &sampled, target, &shared))
                    / (2.0 * h);
                assert!(
                    (fd - g[k][ax]).abs() <= 1e-6 * (1.0 + fd.abs()),
                    "k={k} ax={ax}: fd {fd} vs {}",
                    g[k][ax]
                );
            }
        }
    }
}

#[test]
fn euler_lagrange_residual_vanishes_at_the_unsaturated_solution() {
    // Quadratic potentials: one pass solves the problem exactly.
    let xi0 = common::walker_start();
    let ends = common::ends(&xi0, 2, 3, 3, 3.0);
    let (b0, targets) = common::batch(xi0, &ends, DT, N, 1.1);
    let shared = common::shared(xi0, N + 1, 12.0);
    let cfg = MomentumConfig {
        f_bar_s: f64::INFINITY,
        f_bar_d: f64::INFINITY,
        passes: 1,
        ..MomentumConfig::default()
    };
    let mut r = Refiner::new(cfg).unwrap();
    let mut b = b0.clone();
    r.refine_batch(&mut b, &targets, &shared, &Frozen).unwrap();
    for (c, target) in targets.iter().enumerate() {
        let sampled = Trajectory::from_row(&b0, c);
        let scale = max_abs(
            &r.gradient(&sampled, &sampled, target, &shared, &Frozen)
                .unwrap(),
        );
        let res = max_abs(
            &r.gradient(
                &Trajectory::from_row(&b, c),
                &sampled,
                target,
                &shared,
                &Frozen,
            )
            .unwrap(),
        );
        assert!(
            res <= 1e-10 * scale.max(1.0),
            "candidate {c}: residual {res}, scale {scale}"
        );
    }
}

#[test]
fn euler_lagrange_residual_vanishes_at_the_converged_saturated_solution() {
    // Saturated cues and a state-dependent world: at the fixed point of the
    // relinearisation the residual (environment frozen there) is ~0.
    let xi0 = common::walker_start();
    let ends = common::ends(&xi0, 2, 3, 3, 3.0);
    let (b0, targets) = common::batch(xi0, &ends, DT, N, 1.1);
    let shared = common::shared(xi0, N + 1, 12.0);
    let cfg = MomentumConfig {
        f_bar_s: 0.2,
        f_bar_d: 0.2,
        passes: 300,
        ..MomentumConfig::default()
    };
    let mut r = Refiner::new(cfg).unwrap();
    let mut b = b0.clone();
    r.refine_batch(&mut b, &targets, &shared, &Street::default())
        .unwrap();
    for (c, target) in targets.iter().enumerate() {
        let sampled = Trajectory::from_row(&b0, c);
        let scale = max_abs(
            &r.gradient(&sampled, &sampled, target, &shared, &Street::default())
                .unwrap(),
        );
        let res = max_abs(
            &r.gradient(
                &Trajectory::from_row(&b, c),
                &sampled,
                target,
                &shared,
                &Street::default(),
            )
            .unwrap(),
        );
        assert!(
            res <= 1e-8 * scale.max(1.0),
            "candidate {c}: residual {res}, scale {scale}"
        );
    }
}

#[test]
fn refined_objective_is_below_the_sampled_polynomial() {
    let xi0 = common::walker_start();
    let ends = common::ends(&xi0, 3, 3, 3, 3.0);
    let (b0, targets) = common::batch(xi0, &ends, DT, N, 1.1);
    let shared = common::shared(xi0, N + 1, 12.0);
    let mut r = Refiner::new(MomentumConfig::default()).unwrap();
    let mut b = b0.clone();
    let stats = r.refine_batch(&mut b, &targets, &shared, &Frozen).unwrap();
    for (c, target) in targets.iter().enumerate() {
        let sampled = Trajectory::from_row(&b0, c);
        let before = r
            .objective(&sampled, &sampled, target, &shared, &Frozen)
            .unwrap()
            .total;
        assert!(
            stats.terms[c].total <= before,
            "candidate {c}: {} > {before}",
            stats.terms[c].total
        );
    }
}

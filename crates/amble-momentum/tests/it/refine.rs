//! The batched refinement: equal to per-candidate solves, exact start,
//! cache behaviour, limits of the objective's weights.

use amble_momentum::{
    MomentumConfig, ObjectiveTerms, Refiner, SPEED_EPS, SharedInputs, TerminalTarget, Trajectory,
    UniformEnvironment,
};
use amble_path::FrenetState;
use amble_sampling::CandidateBatch;
use approx::assert_relative_eq;

use crate::common::{self, End, Frozen, Street};

const DT: f64 = 0.1;
const N: usize = 30;

#[test]
fn batched_solve_equals_each_candidate_alone() {
    let xi0 = common::walker_start();
    let ends = common::ends(&xi0, 3, 5, 5, N as f64 * DT);
    let (mut batched, targets) = common::batch(xi0, &ends, DT, N, 1.1);
    let mut alone = batched.clone();
    let shared = common::shared(xi0, N + 1, 12.0);
    let env = Street::default();
    // every candidate with every pass (no screening: 75 candidates)
    let cfg = MomentumConfig {
        passes: 3,
        relinearise_best: 0,
        ..MomentumConfig::default()
    };
    let stats = Refiner::new(cfg.clone())
        .unwrap()
        .refine_batch(&mut batched, &targets, &shared, &env)
        .unwrap();
    let mut single = Refiner::new(cfg).unwrap();
    for (c, t) in targets.iter().enumerate() {
        let terms = single.refine_one(&mut alone, c, t, &shared, &env).unwrap();
        assert_relative_eq!(
            terms.total,
            stats.terms[c].total,
            epsilon = 1e-9,
            max_relative = 1e-12
        );
        assert_relative_eq!(terms.r_ep, stats.terms[c].r_ep, epsilon = 1e-9);
        for (a, b) in common::row_values(&batched, c)
            .iter()
            .zip(common::row_values(&alone, c))
        {
            assert!(
                (a - b).abs() <= 1e-9,
                "candidate {c}: batched {a} vs alone {b}"
            );
        }
    }
}

/// `set_parallel`: the candidate columns on a rayon pool of 3 threads give
/// bit-identical rows and terms to the sequential solve (each column is
/// computed alone), over several passes near an obstacle.
#[test]
fn parallel_columns_give_bit_identical_results() {
    let xi0 = common::walker_start();
    let ends = common::ends(&xi0, 3, 5, 5, N as f64 * DT);
    let (mut seq, targets) = common::batch(xi0, &ends, DT, N, 1.1);
    let mut par = seq.clone();
    let shared = common::shared(xi0, N + 1, 12.0);
    let env = Street::default();
    let cfg = MomentumConfig {
        passes: 3,
        ..MomentumConfig::default()
    };
    let a = Refiner::new(cfg.clone())
        .unwrap()
        .refine_batch(&mut seq, &targets, &shared, &env)
        .unwrap();
    let mut r = Refiner::new(cfg).unwrap();
    r.set_parallel(true);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap();
    let b = pool
        .install(|| r.refine_batch(&mut par, &targets, &shared, &env))
        .unwrap();
    assert!(targets.len() > 10);
    assert_eq!(format!("{:?}", a.terms), format!("{:?}", b.terms));
    for c in 0..targets.len() {
        let (x, y) = (common::row_values(&seq, c), common::row_values(&par, c));
        assert!(
            x.iter().zip(&y).all(|(p, q)| p.to_bits() == q.to_bits()),
            "candidate {c}"
        );
    }
}

#[test]
fn every_refined_plan_starts_exactly_at_xi0() {
    let xi0 = common::walker_start();
    let ends = common::ends(&xi0, 2, 3, 3, N as f64 * DT);
    let (mut b, targets) = common::batch(xi0, &ends, DT, N, 1.1);
    // Perturb the sampled start: the refinement must restore ξ_0 regardless.
    for c in 0..b.len() {
        let i = b.row(c).start;
        b.s_d[i] += 0.3;
        b.d[i] -= 0.2;
    }
    let shared = common::shared(xi0, N + 1, 12.0);
    Refiner::new(MomentumConfig::default())
        .unwrap()
        .refine_batch(&mut b, &targets, &shared, &Street::default())
        .unwrap();
    for c in 0..b.len() {
        let i = b.row(c).start;
        let got = [b.s[i], b.s_d[i], b.s_dd[i], b.d[i], b.d_d[i], b.d_dd[i]];
        let want = [xi0.s, xi0.s_d, xi0.s_dd, xi0.d, xi0.d_d, xi0.d_dd];
        for (g, w) in got.iter().zip(want) {
            assert_eq!(g.to_bits(), w.to_bits(), "candidate {c}");
        }
    }
}

#[test]
fn factor_is_cached_while_the_key_is_unchanged() {
    let xi0 = common::walker_start();
    let ends = common::ends(&xi0, 1, 2, 2, 3.0);
    let (b0, targets) = common::batch(xi0, &ends, DT, N, 1.1);
    let shared = common::shared(xi0, N + 1, 12.0);
    let mut r = Refiner::new(MomentumConfig::default()).unwrap();
    let env = UniformEnvironment {
        sigma2: 0.01,
        ..UniformEnvironment::default()
    };
    assert!(
        r.refine_batch(&mut b0.clone(), &targets, &shared, &env)
            .unwrap()
            .refactored
    );
    assert!(
        !r.refine_batch(&mut b0.clone(), &targets, &shared, &env)
            .unwrap()
            .refactored
    );
    let env2 = UniformEnvironment {
        sigma2: 0.02,
        ..env
    };
    assert!(
        r.refine_batch(&mut b0.clone(), &targets, &shared, &env2)
            .unwrap()
            .refactored
    );
    let heavier = common::shared(xi0, N + 1, 80.0);
    assert!(
        r.refine_batch(&mut b0.clone(), &targets, &heavier, &env2)
            .unwrap()
            .refactored
    );
}

#[test]
fn large_endpoint_weight_drives_terminal_rates_to_the_reference() {
    let xi0 = common::walker_start();
    let ends = common::ends(&xi0, 2, 3, 3, 3.0);
    let (mut b, mut targets) = common::batch(xi0, &ends, DT, N, 1.1);
    for t in &mut targets {
        t.eta_ref = [1.05, 0.05, 0.03, -0.02];
    }
    let shared = common::shared(xi0, N + 1, 12.0);
    let cfg = MomentumConfig {
        lambda_ep: 1e7,
        w_ep: [1.0; 4],
        ..MomentumConfig::default()
    };
    let stats = Refiner::new(cfg)
        .unwrap()
        .refine_batch(&mut b, &targets, &shared, &Street::default())
        .unwrap();
    for (c, target) in targets.iter().enumerate() {
        let i = b.row(c).end - 1;
        let eta = [b.s_d[i], b.s_dd[i], b.d_d[i], b.d_dd[i]];
        for (e, r) in eta.iter().zip(target.eta_ref) {
            assert!((e - r).abs() < 1e-4, "candidate {c}: η_N {eta:?} vs η_ref");
        }
        assert!(stats.terms[c].r_ep < 1e-8);
    }
}

#[test]
fn kinetic_term_alone_follows_the_previous_plan_velocity() {
    let v_bar = [1.3, 0.2];
    let cfg = MomentumConfig {
        kinetic: 1.0,
        k_v: 0.0,
        k_d: 0.0,
        interaction: 0.0,
        lambda_s: 0.0,
        lambda_j: 1e-9,
        lambda_u: 0.0,
        w_track: 0.0,
        lambda_ep: 0.0,
        w_terminal: 0.0,
        w_eta: 0.0,
        ..MomentumConfig::default()
    };
    for start_v in [[1.3, 0.2], [0.7, -0.1]] {
        let xi0 = FrenetState {
            s: 1.0,
            s_d: start_v[0],
            s_dd: 0.0,
            d: 0.0,
            d_d: start_v[1],
            d_dd: 0.0,
        };
        let (mut b, targets) = common::batch(
            xi0,
            &[End {
                t_end: 2.0,
                s1: 3.0,
                v1: 0.9,
                d1: 0.5,
            }],
            DT,
            N,
            1.0,
        );
        let shared = SharedInputs::new(xi0, vec![v_bar; N + 1], 50.0).unwrap();
        Refiner::new(cfg.clone())
            .unwrap()
            .refine_batch(&mut b, &targets, &shared, &Street::default())
            .unwrap();
        // From v̄ itself the plan stays on it; from elsewhere it jumps onto it
        // in one step and rings about it by < 1 % (the only resistance is the
        // tiny jerk weight: the discrete optimum is dead-beat).
        let (from, tol) = if start_v
            .iter()
            .zip(v_bar)
            .all(|(a, b)| (a - b).abs() < 1e-15)
        {
            (0, 1e-6)
        } else {
            (1, 1e-2)
        };
        for k in from..=N {
            assert!(
                (b.s_d[k] - v_bar[0]).abs() < tol,
                "k = {k}: ṡ = {}",
                b.s_d[k]
            );
            assert!(
                (b.d_d[k] - v_bar[1]).abs() < tol,
                "k = {k}: ḋ = {}",
                b.d_d[k]
            );
        }
    }
}

#[test]
fn mass_scaled_weights_give_the_same_plan_for_a_walker_and_a_car() {
    let xi0 = common::walker_start();
    let ends = common::ends(&xi0, 2, 3, 3, 3.0);
    let (b0, targets) = common::batch(xi0, &ends, DT, N, 1.1);
    let mut walker = b0.clone();
    let mut car = b0;
    let cfg = MomentumConfig::default();
    let sw = Refiner::new(cfg.clone())
        .unwrap()
        .refine_batch(
            &mut walker,
            &targets,
            &common::shared(xi0, N + 1, 12.0),
            &Street::default(),
        )
        .unwrap();
    let sc = Refiner::new(cfg)
        .unwrap()
        .refine_batch(
            &mut car,
            &targets,
            &common::shared(xi0, N + 1, 1100.0),
            &Street::default(),
        )
        .unwrap();
    for c in 0..walker.len() {
        for (a, b) in common::row_values(&walker, c)
            .iter()
            .zip(common::row_values(&car, c))
        {
            assert!((a - b).abs() <= 1e-8 * (1.0 + a.abs()), "{a} vs {b}");
        }
        assert_relative_eq!(
            sc.terms[c].total / 1100.0,
            sw.terms[c].total / 12.0,
            max_relative = 1e-8
        );
    }
}

#[test]
fn passes_do_not_increase_the_objective_for_a_state_independent_environment() {
    // Each pass minimises a quadratic majoriser of the saturated potentials.
    let xi0 = common::walker_start();
    let ends = common::ends(&xi0, 2, 3, 3, 3.0);
    let (b0, targets) = common::batch(xi0, &ends, DT, N, 1.1);
    let shared = common::shared(xi0, N + 1, 12.0);
    let cfg = MomentumConfig {
        f_bar_s: 0.1,
        f_bar_d: 0.1,
        ..MomentumConfig::default()
    };
    let mut prev: Option<Vec<f64>> = None;
    for passes in [1, 2, 3, 6, 12] {
        let mut b = b0.clone();
        let stats = Refiner::new(MomentumConfig {
            passes,
            ..cfg.clone()
        })
        .unwrap()
        .refine_batch(&mut b, &targets, &shared, &Frozen)
        .unwrap();
        let j: Vec<f64> = stats.terms.iter().map(|t| t.total).collect();
        if let Some(p) = prev {
            for (now, before) in j.iter().zip(&p) {
                assert!(
                    *now <= before + 1e-9 * before.abs(),
                    "passes = {passes}: {now} > {before}"
                );
            }
        }
        prev = Some(j);
    }
}

#[test]
fn lateral_derivatives_in_s_are_held_at_standstill() {
    let xi0 = FrenetState {
        s: 0.0,
        s_d: 0.0,
        s_dd: 0.0,
        d: 0.3,
        d_d: 0.0,
        d_dd: 0.0,
    };
    let (mut b, targets) = common::batch(
        xi0,
        &[End {
            t_end: 3.0,
            s1: 0.0,
            v1: 0.0,
            d1: 0.3,
        }],
        DT,
        N,
        0.0,
    );
    let shared = SharedInputs::holding_velocity(xi0, N + 1, 12.0).unwrap();
    let env = UniformEnvironment {
        v_des: 0.0,
        d_centre: 0.3,
        ..UniformEnvironment::default()
    };
    Refiner::new(MomentumConfig::default())
        .unwrap()
        .refine_batch(&mut b, &targets, &shared, &env)
        .unwrap();
    for k in 0..=N {
        assert!(b.s_d[k].abs() < SPEED_EPS);
        assert!(b.d_p[k].abs() < 1e-300 && b.d_pp[k].abs() < 1e-300);
        assert!(b.d_p[k].is_finite() && b.d_pp[k].is_finite());
    }
}

#[test]
fn shape_errors_are_reported_not_panicked() {
    let xi0 = common::walker_start();
    let (mut b, targets) = common::batch(xi0, &common::ends(&xi0, 1, 2, 1, 3.0), DT, N, 1.1);
    let mut r = Refiner::new(MomentumConfig::default()).unwrap();
    let short = common::shared(xi0, N, 12.0);
    assert!(
        r.refine_batch(&mut b, &targets, &short, &Street::default())
            .is_err()
    );
    let ok = common::shared(xi0, N + 1, 12.0);
    assert!(
        r.refine_batch(&mut b, &targets[..1], &ok, &Street::default())
            .is_err()
    );
    assert!(
        r.refine_one(&mut b, 99, &targets[0], &ok, &Street::default())
            .is_err()
    );
    assert!(SharedInputs::new(xi0, vec![[0.0; 2]; N + 1], 0.0).is_err());
}

/// The screening tests' batch: the walker's start, a 3 × 3 × 4 lattice,
/// and `Street`, a state-dependent environment (saturated cues, `F_int`),
/// so that the second pass moves every candidate.
struct ScreeningCase {
    b0: CandidateBatch,
    targets: Vec<TerminalTarget>,
    shared: SharedInputs,
    env: Street,
}

impl ScreeningCase {
    fn new() -> Self {
        let xi0 = common::walker_start();
        let ends = common::ends(&xi0, 3, 3, 4, 3.0);
        let (b0, targets) = common::batch(xi0, &ends, 0.1, 30, 1.1);
        Self {
            b0,
            targets,
            shared: common::shared(xi0, 31, 12.0),
            env: Street::default(),
        }
    }

    /// A copy of the batch refined with `config`, and its terms.
    fn run(&self, config: MomentumConfig) -> (CandidateBatch, Vec<ObjectiveTerms>) {
        let mut r = Refiner::new(config).unwrap();
        let mut b = self.b0.clone();
        let stats = r
            .refine_batch(&mut b, &self.targets, &self.shared, &self.env)
            .unwrap();
        (b, stats.terms)
    }
}

/// Every value of `a` within 1e-9 (relative) of `b`'s.
fn close(a: &[f64], b: &[f64]) -> bool {
    a.iter()
        .zip(b)
        .all(|(x, y)| (x - y).abs() <= 1e-9 * (1.0 + y.abs()))
}

#[test]
fn screening_relinearises_the_best_and_keeps_the_first_pass_for_the_rest() {
    let case = ScreeningCase::new();
    let targets = &case.targets;
    let run = |passes: usize, best: usize| {
        case.run(MomentumConfig {
            passes,
            relinearise_best: best,
            ..MomentumConfig::default()
        })
    };
    let (all, all_terms) = run(2, 0);
    let (first, first_terms) = run(1, 0);
    let k = 5;
    let (screened, screened_terms) = run(2, k);
    // the K best by J after the first pass
    let mut order: Vec<usize> = (0..targets.len()).collect();
    order.sort_by(|&a, &b| first_terms[a].total.total_cmp(&first_terms[b].total));
    let best = &order[..k];
    let mut moved = 0;
    for c in 0..targets.len() {
        let got = common::row_values(&screened, c);
        let (want, want_j) = if best.contains(&c) {
            (common::row_values(&all, c), all_terms[c].total)
        } else {
            (common::row_values(&first, c), first_terms[c].total)
        };
        assert!(close(&got, &want), "candidate {c}");
        assert!((screened_terms[c].total - want_j).abs() <= 1e-9 * (1.0 + want_j.abs()));
        if !close(&common::row_values(&all, c), &common::row_values(&first, c)) {
            moved += 1;
        }
    }
    assert!(moved > k, "the second pass changed only {moved} candidates");
    // K ≥ the batch: every candidate, every pass
    let (every, every_terms) = run(2, targets.len());
    for c in 0..targets.len() {
        assert!(close(
            &common::row_values(&every, c),
            &common::row_values(&all, c)
        ));
        assert_eq!(every_terms[c].total.to_bits(), all_terms[c].total.to_bits());
    }
}

#[test]
fn screening_before_the_refinement_refines_the_best_as_sampled_and_keeps_the_rest() {
    let case = ScreeningCase::new();
    let (b0, targets, shared, env) = (&case.b0, &case.targets, &case.shared, &case.env);
    let run = |passes: usize, pre: usize| {
        case.run(MomentumConfig {
            passes,
            relinearise_best: 0,
            refine_best: pre,
            ..MomentumConfig::default()
        })
    };
    // J of every candidate as sampled, by the public objective
    let r = Refiner::new(MomentumConfig::default()).unwrap();
    let as_sampled: Vec<f64> = (0..targets.len())
        .map(|c| {
            let t = Trajectory::from_row(b0, c);
            r.objective(&t, &t, &targets[c], shared, env).unwrap().total
        })
        .collect();
    let k = 7;
    let mut order: Vec<usize> = (0..targets.len()).collect();
    order.sort_by(|&a, &b| as_sampled[a].total_cmp(&as_sampled[b]).then(a.cmp(&b)));
    let best = &order[..k];
    for passes in [1, 2] {
        let (all, all_terms) = run(passes, 0);
        let (screened, screened_terms) = run(passes, k);
        for c in 0..targets.len() {
            let got = common::row_values(&screened, c);
            if best.contains(&c) {
                // refined as when every candidate is
                assert!(close(&got, &common::row_values(&all, c)), "candidate {c}");
                let want = all_terms[c].total;
                assert!(close(&[screened_terms[c].total], &[want]), "candidate {c}");
            } else {
                // the row as sampled, bit for bit, and its J there
                assert_eq!(got, common::row_values(b0, c), "candidate {c}");
                let want = as_sampled[c];
                assert!(
                    close(&[screened_terms[c].total], &[want]),
                    "candidate {c}: {} vs {want}",
                    screened_terms[c].total
                );
            }
        }
        // the refinement lowered J, so the screen changed the ranking's input
        assert!(best.iter().all(|&c| all_terms[c].total < as_sampled[c]));
    }
    // K ≥ the batch: no screen
    let (every, every_terms) = run(2, targets.len());
    let (all, all_terms) = run(2, 0);
    for c in 0..targets.len() {
        assert_eq!(common::row_values(&every, c), common::row_values(&all, c));
        assert_eq!(every_terms[c].total.to_bits(), all_terms[c].total.to_bits());
    }
}

//! Batched refinement of 800 candidates (N = 30, dt = 0.1 s) in one
//! multi-right-hand-side solve, against solving them one by one (with the
//! cached factor, and with a fresh factorisation per candidate).

use std::hint::black_box;
use std::time::Duration;

use amble_momentum::{
    Environment, MomentumConfig, Refiner, SharedInputs, TerminalTarget, UniformEnvironment,
};
use amble_path::FrenetState;
use amble_sampling::{CandidateBatch, CandidateMeta};
use criterion::{BatchSize, Criterion, criterion_group, criterion_main};

const DT: f64 = 0.1;
const N: usize = 30;
const CANDIDATES: usize = 800;

/// Varying pace and corridor, one repulsive obstacle, growing uncertainty.
struct Street;

impl Environment for Street {
    fn v_des(&self, s: f64) -> f64 {
        1.2 * (1.0 - 0.3 * (0.5 + 0.5 * (0.7 * s).sin()))
    }
    fn d_centre(&self, s: f64) -> f64 {
        0.2 * (0.3 * s).sin()
    }
    fn d_bounds(&self, _s: f64) -> (f64, f64) {
        (-1.2, 1.2)
    }
    fn interaction(&self, _k: usize, p: [f64; 2], v: [f64; 2]) -> [f64; 2] {
        let (dx, dy) = (p[0] - 4.5, p[1] - 0.4);
        let r = (dx * dx + dy * dy).sqrt().max(1e-6);
        let closing = (-(v[0] * dx + v[1] * dy) / r).max(0.0);
        let alpha = (0.8 / (1.0 + ((r - 1.0) / 0.3).exp()) * (1.0 + 0.5 * closing)).min(0.8);
        [alpha * dx / r, alpha * dy / r]
    }
    fn sigma2(&self, k: usize) -> f64 {
        0.01 + 0.002 * k as f64
    }
}

fn quintic(x0: [f64; 3], x1: [f64; 3], t: f64) -> [f64; 6] {
    let ([p0, v0, a0], [p1, v1, a1]) = (x0, x1);
    let (t2, t3) = (t * t, t * t * t);
    let c3 = (20.0 * (p1 - p0) - (8.0 * v1 + 12.0 * v0) * t - (3.0 * a0 - a1) * t2) / (2.0 * t3);
    let c4 = (30.0 * (p0 - p1) + (14.0 * v1 + 16.0 * v0) * t + (3.0 * a0 - 2.0 * a1) * t2)
        / (2.0 * t3 * t);
    let c5 = (12.0 * (p1 - p0) - 6.0 * (v1 + v0) * t - (a0 - a1) * t2) / (2.0 * t3 * t2);
    [p0, v0, 0.5 * a0, c3, c4, c5]
}

fn eval(c: &[f64; 6], t: f64) -> [f64; 4] {
    [
        c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5])))),
        c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5]))),
        2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5])),
        6.0 * c[3] + t * (24.0 * c[4] + t * 60.0 * c[5]),
    ]
}

/// 800 quintic candidates: 4 horizons × 10 terminal speeds × 20 offsets.
fn fixture() -> (CandidateBatch, Vec<TerminalTarget>, SharedInputs) {
    let xi0 = FrenetState {
        s: 2.0,
        s_d: 1.0,
        s_dd: 0.1,
        d: 0.1,
        d_d: -0.05,
        d_dd: 0.0,
    };
    let n1 = N + 1;
    let mut b = CandidateBatch {
        dt: DT,
        ..Default::default()
    };
    b.resize(CANDIDATES, n1);
    let mut c = 0;
    for it in 0..4 {
        let t_end = 1.5 + 0.5 * it as f64;
        for is in 0..10 {
            let v1 = 0.5 + 0.1 * is as f64;
            let s1 = xi0.s + 0.5 * (xi0.s_d + v1) * t_end;
            for id in 0..20 {
                let d1 = -1.0 + 0.1 * id as f64;
                b.meta.push(CandidateMeta {
                    t_end,
                    s_end: s1,
                    s_d_end: v1,
                    s_dd_end: 0.0,
                    d_end: d1,
                    valid_samples: (t_end / DT).round() as usize + 1,
                    index: [it, is, id],
                });
                let cs = quintic([xi0.s, xi0.s_d, xi0.s_dd], [s1, v1, 0.0], t_end);
                let cd = quintic([xi0.d, xi0.d_d, xi0.d_dd], [d1, 0.0, 0.0], t_end);
                for k in 0..n1 {
                    let t = k as f64 * DT;
                    let (s, d) = if t <= t_end {
                        (eval(&cs, t), eval(&cd, t))
                    } else {
                        ([s1 + v1 * (t - t_end), v1, 0.0, 0.0], [d1, 0.0, 0.0, 0.0])
                    };
                    let i = c * n1 + k;
                    (b.s[i], b.s_d[i], b.s_dd[i], b.s_ddd[i]) = (s[0], s[1], s[2], s[3]);
                    (b.d[i], b.d_d[i], b.d_dd[i], b.d_ddd[i]) = (d[0], d[1], d[2], d[3]);
                }
                c += 1;
            }
        }
    }
    let targets = (0..CANDIDATES)
        .map(|c| TerminalTarget::from_row(&b, c, [1.0, 0.0, 0.0, 0.0]))
        .collect();
    let shared = SharedInputs::holding_velocity(xi0, n1, 12.0).expect("valid inputs");
    (b, targets, shared)
}

fn group(c: &mut Criterion, name: &str, env: &dyn Environment) {
    let (batch, targets, shared) = fixture();
    let cfg = MomentumConfig::default();
    let mut g = c.benchmark_group(name);
    g.sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));

    let mut refiner = Refiner::new(cfg.clone()).expect("valid config");
    g.bench_function("batched", |bench| {
        bench.iter_batched(
            || batch.clone(),
            |mut b| {
                black_box(
                    refiner
                        .refine_batch(&mut b, &targets, &shared, env)
                        .expect("refines"),
                )
            },
            BatchSize::LargeInput,
        );
    });

    let mut refiner = Refiner::new(cfg.clone()).expect("valid config");
    g.bench_function("per_candidate_cached_factor", |bench| {
        bench.iter_batched(
            || batch.clone(),
            |mut b| {
                for (i, t) in targets.iter().enumerate() {
                    black_box(
                        refiner
                            .refine_one(&mut b, i, t, &shared, env)
                            .expect("refines"),
                    );
                }
                b
            },
            BatchSize::LargeInput,
        );
    });

    g.bench_function("per_candidate_fresh_factor", |bench| {
        bench.iter_batched(
            || batch.clone(),
            |mut b| {
                for (i, t) in targets.iter().enumerate() {
                    let mut r = Refiner::new(cfg.clone()).expect("valid config");
                    black_box(r.refine_one(&mut b, i, t, &shared, env).expect("refines"));
                }
                b
            },
            BatchSize::LargeInput,
        );
    });
    g.finish();
}

/// A state-dependent world (every pass evaluates pace, corridor and
/// interaction per candidate and step): the realistic case.
fn street(c: &mut Criterion) {
    group(c, "refine_800_n30_street", &Street);
}

/// A uniform world: almost all the time is the solve itself.
fn uniform(c: &mut Criterion) {
    group(
        c,
        "refine_800_n30_uniform",
        &UniformEnvironment {
            sigma2: 0.01,
            ..UniformEnvironment::default()
        },
    );
}

criterion_group!(benches, street, uniform);
criterion_main!(benches);

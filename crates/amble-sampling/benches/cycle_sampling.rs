//! One cycle of baseline sampling at the default density (800 candidates):
//! `fill` + `to_cartesian` on a curved path.

use amble_path::{FrenetState, ReferencePath};
use amble_sampling::{
    BaselineInputs, CandidateBatch, CandidateSpec, FrenetStart, LateralMode, SamplingConfig,
    baseline_terminals, fill, to_cartesian,
};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn setup() -> (
    ReferencePath,
    SamplingConfig,
    FrenetStart,
    Vec<CandidateSpec>,
) {
    let pts: Vec<[f64; 2]> = (0..120)
        .map(|i| [f64::from(i), 3.0 * (f64::from(i) * 0.15).sin()])
        .collect();
    let path = ReferencePath::from_polyline(&pts).expect("path");
    let cfg = SamplingConfig::default();
    let start = FrenetStart::from_time_form(&FrenetState {
        s: 10.0,
        s_d: 1.2,
        s_dd: 0.3,
        d: 0.4,
        d_d: -0.1,
        d_dd: 0.05,
    });
    let inputs = BaselineInputs {
        speed: start.s_d,
        s_d0: start.s_d,
        d0: start.d,
        v_limit: 2.5,
        a_max: 1.5,
    };
    let specs = baseline_terminals(&cfg, &inputs)
        .expect("terminals")
        .into_iter()
        .map(Into::into)
        .collect();
    (path, cfg, start, specs)
}

fn bench(c: &mut Criterion) {
    let (path, cfg, start, specs) = setup();
    assert_eq!(specs.len(), 800);
    let mut batch = CandidateBatch::default();
    for (name, mode) in [
        ("low_speed", LateralMode::LowSpeed),
        ("high_speed", LateralMode::HighSpeed),
    ] {
        c.bench_function(&format!("fill_to_cartesian_800_{name}"), |b| {
            b.iter(|| {
                fill(&mut batch, cfg.grid(), black_box(&start), &specs, mode).expect("fill");
                to_cartesian(&mut batch, &path);
                black_box(batch.kappa_dot[100])
            });
        });
    }
    c.bench_function("fill_800_low_speed", |b| {
        b.iter(|| {
            fill(
                &mut batch,
                cfg.grid(),
                black_box(&start),
                &specs,
                LateralMode::LowSpeed,
            )
            .expect("fill");
            black_box(batch.d[100])
        });
    });
    fill(
        &mut batch,
        cfg.grid(),
        &start,
        &specs,
        LateralMode::LowSpeed,
    )
    .expect("fill");
    c.bench_function("to_cartesian_800_low_speed", |b| {
        b.iter(|| {
            to_cartesian(&mut batch, &path);
            black_box(batch.kappa_dot[100])
        });
    });
    c.bench_function("path_eval_24800", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for &s in &batch.s {
                acc += path.eval(black_box(s)).kappa;
            }
            acc
        });
    });
    // The conversion's heading offset `atan2(ḋ, A)`, `A = ṡ(1 − κr d)`,
    // on the time form's 24 800 samples of this batch: libm's call (what
    // `to_cartesian` does), `atan(ḋ/A)` (valid for `A > 0`) and `wide`'s
    // vector form in the portable build (docs/PERFORMANCE.md round 11).
    fill(
        &mut batch,
        cfg.grid(),
        &start,
        &specs,
        LateralMode::HighSpeed,
    )
    .expect("fill");
    let (vn, vt): (Vec<f64>, Vec<f64>) = batch
        .d_d
        .iter()
        .zip(&batch.s_d)
        .map(|(&d_d, &s_d)| (d_d, s_d.max(1e-3)))
        .unzip();
    let mut theta = vec![0.0; vn.len()];
    let mut group = c.benchmark_group("heading_offset_24800");
    group.bench_function("libm_atan2", |b| {
        b.iter(|| {
            for ((t, &n), &a) in theta.iter_mut().zip(&vn).zip(&vt) {
                *t = black_box(n).atan2(a);
            }
            black_box(theta[100])
        });
    });
    group.bench_function("libm_atan_of_ratio", |b| {
        b.iter(|| {
            for ((t, &n), &a) in theta.iter_mut().zip(&vn).zip(&vt) {
                *t = (black_box(n) / a).atan();
            }
            black_box(theta[100])
        });
    });
    group.bench_function("wide_f64x4_atan2", |b| {
        b.iter(|| {
            let lanes = theta
                .chunks_exact_mut(4)
                .zip(vn.chunks_exact(4).zip(vt.chunks_exact(4)));
            for (t, (n, a)) in lanes {
                let n = wide::f64x4::from(<[f64; 4]>::try_from(black_box(n)).expect("4 lanes"));
                let a = wide::f64x4::from(<[f64; 4]>::try_from(a).expect("4 lanes"));
                t.copy_from_slice(&n.atan2(a).to_array());
            }
            black_box(theta[100])
        });
    });
    group.finish();
    c.bench_function("baseline_terminals_800", |b| {
        let inputs = BaselineInputs {
            speed: 1.2,
            s_d0: 1.2,
            d0: 0.4,
            v_limit: 2.5,
            a_max: 1.5,
        };
        b.iter(|| baseline_terminals(&cfg, black_box(&inputs)).expect("terminals"));
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);

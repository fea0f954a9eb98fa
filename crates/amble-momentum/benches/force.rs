//! The interaction force `F_int` (paper eq. (int_main)) at 1 024 device
//! positions, from the agents of one grid step: a free walkway (2 agents,
//! about one within the cut-off at a time) and a crowd (16 agents, about
//! half within it), the two cases of docs/PERFORMANCE.md round 9.

use std::hint::black_box;

use amble_momentum::{FrenetAgent, InteractionConfig};
use criterion::{Criterion, criterion_group, criterion_main};

/// `count` agents on a 3 m wide strip ahead of the device, seeded
/// positions and velocities (a fixed linear congruential sequence).
fn agents(count: usize, spread: f64, ic: &InteractionConfig) -> Vec<FrenetAgent> {
    let mut x = 0x2545_f491_u64;
    let mut next = || {
        x = x.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..count)
        .map(|_| {
            let (s, d) = (spread * next(), 3.0 * next() - 1.5);
            let v = [2.0 * next() - 1.0, 2.0 * next() - 1.0];
            FrenetAgent::new((s, d), 0.0, v, 0.3, 0.4, ic)
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let ic = InteractionConfig::default();
    let law = ic.force_law();
    let points: Vec<([f64; 2], [f64; 2])> = (0..1024)
        .map(|i| {
            let t = f64::from(i) / 1024.0;
            (
                [8.0 * t, 1.2 * (7.0 * t).sin()],
                [1.0, 0.1 * (3.0 * t).cos()],
            )
        })
        .collect();
    let mut g = c.benchmark_group("interaction_force_1024_points");
    for (name, list) in [
        ("free_2_agents", agents(2, 8.0, &ic)),
        ("crowd_16_agents", agents(16, 8.0, &ic)),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut sum = [0.0, 0.0];
                for (p, v) in &points {
                    let f = law.force(black_box(&list), *p, *v);
                    sum[0] += f[0];
                    sum[1] += f[1];
                }
                black_box(sum)
            });
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);

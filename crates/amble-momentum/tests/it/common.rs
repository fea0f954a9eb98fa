//! Test fixtures: candidate batches of quintic polynomials (padded at
//! constant velocity past T) and environments with and without state
//! dependence.

use amble_momentum::{Environment, SharedInputs, TerminalTarget};
use amble_path::FrenetState;
use amble_sampling::{CandidateBatch, CandidateMeta};

/// Quintic through `(p0, v0, a0)` at 0 and `(p1, v1, a1)` at `t`.
pub fn quintic(x0: [f64; 3], x1: [f64; 3], t: f64) -> [f64; 6] {
    let [p0, v0, a0] = x0;
    let [p1, v1, a1] = x1;
    let (t2, t3, t4, t5) = (t * t, t * t * t, t.powi(4), t.powi(5));
    let c3 = (20.0 * (p1 - p0) - (8.0 * v1 + 12.0 * v0) * t - (3.0 * a0 - a1) * t2) / (2.0 * t3);
    let c4 =
        (30.0 * (p0 - p1) + (14.0 * v1 + 16.0 * v0) * t + (3.0 * a0 - 2.0 * a1) * t2) / (2.0 * t4);
    let c5 = (12.0 * (p1 - p0) - 6.0 * (v1 + v0) * t - (a0 - a1) * t2) / (2.0 * t5);
    [p0, v0, 0.5 * a0, c3, c4, c5]
}

/// `[p, ṗ, p̈, p⃛]` of a quintic at `t`.
pub fn eval(c: &[f64; 6], t: f64) -> [f64; 4] {
    let p = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
    let v = c[1] + t * (2.0 * c[2] + t * (3.0 * c[3] + t * (4.0 * c[4] + t * 5.0 * c[5])));
    let a = 2.0 * c[2] + t * (6.0 * c[3] + t * (12.0 * c[4] + t * 20.0 * c[5]));
    let j = 6.0 * c[3] + t * (24.0 * c[4] + t * 60.0 * c[5]);
    [p, v, a, j]
}

/// One candidate's end: horizon `t_end`, terminal `s1`, `ṡ1`, `d1`.
#[derive(Debug, Clone, Copy)]
pub struct End {
    pub t_end: f64,
    pub s1: f64,
    pub v1: f64,
    pub d1: f64,
}

/// A batch of quintic candidates from `xi0`, with their targets (read from
/// the padded rows) and `η_ref = [v_ref, 0, 0, 0]`.
pub fn batch(
    xi0: FrenetState,
    ends: &[End],
    dt: f64,
    steps: usize,
    v_ref: f64,
) -> (CandidateBatch, Vec<TerminalTarget>) {
    let n1 = steps + 1;
    let mut b = CandidateBatch {
        dt,
        ..Default::default()
    };
    b.resize(ends.len(), n1);
    for (c, e) in ends.iter().enumerate() {
        b.meta.push(CandidateMeta {
            t_end: e.t_end,
            s_end: e.s1,
            s_d_end: e.v1,
            s_dd_end: 0.0,
            d_end: e.d1,
            valid_samples: ((e.t_end / dt).round() as usize + 1).min(n1),
            index: [c as u16, 0, 0],
        });
        let cs = quintic([xi0.s, xi0.s_d, xi0.s_dd], [e.s1, e.v1, 0.0], e.t_end);
        let cd = quintic([xi0.d, xi0.d_d, xi0.d_dd], [e.d1, 0.0, 0.0], e.t_end);
        for k in 0..n1 {
            let t = k as f64 * dt;
            let i = c * n1 + k;
            let (s, d) = if t <= e.t_end {
                (eval(&cs, t), eval(&cd, t))
            } else {
                (
                    [e.s1 + e.v1 * (t - e.t_end), e.v1, 0.0, 0.0],
                    [e.d1, 0.0, 0.0, 0.0],
                )
            };
            b.s[i] = s[0];
            b.s_d[i] = s[1];
            b.s_dd[i] = s[2];
            b.s_ddd[i] = s[3];
            b.d[i] = d[0];
            b.d_d[i] = d[1];
            b.d_dd[i] = d[2];
            b.d_ddd[i] = d[3];
        }
    }
    let targets = (0..ends.len())
        .map(|c| TerminalTarget::from_row(&b, c, [v_ref, 0.0, 0.0, 0.0]))
        .collect();
    (b, targets)
}

/// A grid of ends around a nominal pace: `n_t` horizons × `n_s` × `n_d`.
pub fn ends(xi0: &FrenetState, n_t: usize, n_s: usize, n_d: usize, horizon: f64) -> Vec<End> {
    let mut out = Vec::new();
    for it in 0..n_t {
        let t_end = horizon * (0.5 + 0.5 * (it + 1) as f64 / n_t as f64);
        for is in 0..n_s {
            let v1 = 0.6 + 0.8 * is as f64 / (n_s.max(2) - 1) as f64;
            let s1 = xi0.s + 0.5 * (xi0.s_d + v1) * t_end;
            for id in 0..n_d {
                let d1 = -0.8 + 1.6 * id as f64 / (n_d.max(2) - 1) as f64;
                out.push(End { t_end, s1, v1, d1 });
            }
        }
    }
    out
}

/// The walking start used by most tests.
pub fn walker_start() -> FrenetState {
    FrenetState {
        s: 2.0,
        s_d: 1.0,
        s_dd: 0.1,
        d: 0.1,
        d_d: -0.05,
        d_dd: 0.0,
    }
}

/// Shared inputs with `v̄` a slowly varying previous plan.
pub fn shared(xi0: FrenetState, n1: usize, mass: f64) -> SharedInputs {
    let v_bar = (0..n1)
        .map(|k| [xi0.s_d + 0.005 * k as f64, 0.02 * (0.2 * k as f64).sin()])
        .collect();
    SharedInputs::new(xi0, v_bar, mass).unwrap()
}

/// An environment whose every quantity depends on the state: varying pace
/// and corridor, a repulsive obstacle, growing uncertainty.
#[derive(Debug, Clone, Copy)]
pub struct Street {
    pub obstacle: [f64; 2],
}

impl Default for Street {
    fn default() -> Self {
        Self {
            obstacle: [4.5, 0.4],
        }
    }
}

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
        let (dx, dy) = (p[0] - self.obstacle[0], p[1] - self.obstacle[1]);
        let r = (dx * dx + dy * dy).sqrt().max(1e-6);
        let closing = (-(v[0] * dx + v[1] * dy) / r).max(0.0);
        let alpha = (0.8 / (1.0 + ((r - 1.0) / 0.3).exp()) * (1.0 + 0.5 * closing)).min(0.8);
        [alpha * dx / r, alpha * dy / r]
    }
    fn sigma2(&self, k: usize) -> f64 {
        0.01 + 0.002 * k as f64
    }
}

/// A state-independent environment (time-varying only), for which the
/// refinement's fixed point is a stationary point of `J` itself.
#[derive(Debug, Clone, Copy, Default)]
pub struct Frozen;

impl Environment for Frozen {
    fn v_des(&self, _s: f64) -> f64 {
        1.1
    }
    fn d_centre(&self, _s: f64) -> f64 {
        0.15
    }
    fn d_bounds(&self, _s: f64) -> (f64, f64) {
        (-1.2, 1.2)
    }
    fn interaction(&self, k: usize, _p: [f64; 2], _v: [f64; 2]) -> [f64; 2] {
        [-0.1 * (0.3 * k as f64).cos(), 0.2 * (0.2 * k as f64).sin()]
    }
    fn sigma2(&self, k: usize) -> f64 {
        0.02 + 0.001 * k as f64
    }
}

/// The quantities of row `c` compared between solves.
pub fn row_values(b: &CandidateBatch, c: usize) -> Vec<f64> {
    let r = b.row(c);
    [
        &b.s, &b.s_d, &b.s_dd, &b.s_ddd, &b.d, &b.d_d, &b.d_dd, &b.d_ddd, &b.d_p, &b.d_pp,
    ]
    .iter()
    .flat_map(|v| v[r.clone()].iter().copied())
    .collect()
}

//! The discretised objective `J` (paper eq. (mto_obj)): its exact value, its
//! gradient by the discrete Euler–Lagrange (costate) recursion, and its
//! quadratic model (candidate-independent diagonal Hessian, per-candidate
//! linear term) that the batched solve and the polish QP share.

use crate::config::MomentumConfig;
use crate::env::Environment;
use crate::inputs::{SharedInputs, TerminalTarget};
use crate::model::Axis;

/// Every term of `J` for one trajectory (paper eq. (mto_obj),
/// (mto_lagrangian_compact)); `total` is their sum. Running terms are summed
/// over `k = 1..=N` (`ξ_0` is fixed), the jerk term over `k = 0..N`.
/// Environment quantities (`v_des`, `d_c`, `F_int`) are evaluated on the
/// trajectory itself.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct ObjectiveTerms {
    /// `Σ dt ½ w_kin m ‖v_k − v̄_k‖²`.
    pub kinetic: f64,
    /// `Σ dt Φ_s(ṡ_k)`, pace cue (eq. (asst_generic)).
    pub assist_pace: f64,
    /// `Σ dt Φ_d(d_k)`, corridor cue (eq. (asst_generic)).
    pub assist_corridor: f64,
    /// `−Σ dt w_int m F_int,k · v_k` (eq. (int_main)).
    pub interaction: f64,
    /// `Σ dt λ_s ‖a_k‖²`, momentum-change suppression.
    pub momentum_change: f64,
    /// `Σ dt λ_j ‖u_k‖²`.
    pub jerk: f64,
    /// `dt ω_c m ‖u_0 − ū_0‖²`, jerk continuity with the previous plan
    /// (0 without one).
    pub jerk_continuity: f64,
    /// `Σ dt λ_u σ²_k (1 + c_u ṡ_k²)` (eq. (uncertainty_proxy)).
    pub robustness: f64,
    /// `Σ dt w_tr ‖p_k − p_poly,k‖²`.
    pub tracking: f64,
    /// `λ_ep R_ep(ξ_N)` (eq. (endpoint_reg_energy)).
    pub endpoint: f64,
    /// `w_T ‖p_N − p_1‖²`.
    pub terminal_position: f64,
    /// `w_η ‖η_N − η_1‖²`.
    pub terminal_rate: f64,
    /// `J`, the sum of the above.
    pub total: f64,
    /// `R_ep = ‖W_ep (η_N − η_ref)‖²` (unweighted, as reported per cycle).
    pub r_ep: f64,
}

/// Absolute weights: the per-kg config times the mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Weights {
    kin: f64,
    k_v: f64,
    f_s: f64,
    k_d: f64,
    f_d: f64,
    int: f64,
    lam_s: f64,
    lam_j: f64,
    jc: f64,
    lam_u: f64,
    c_u: f64,
    tr: f64,
    lam_ep: f64,
    w_ep2: [f64; 4],
    term: f64,
    eta: f64,
}

impl Weights {
    pub(crate) fn new(c: &MomentumConfig, m: f64) -> Self {
        Self {
            kin: c.kinetic * m,
            k_v: c.k_v * m,
            f_s: c.f_bar_s * m,
            k_d: c.k_d * m,
            f_d: c.f_bar_d * m,
            int: c.interaction * m,
            lam_s: c.lambda_s * m,
            lam_j: c.lambda_j * m,
            jc: c.jerk_continuity * m,
            lam_u: c.lambda_u * m,
            c_u: c.c_u,
            tr: c.w_track * m,
            lam_ep: c.lambda_ep * m,
            w_ep2: c.w_ep.map(|w| w * w),
            term: c.w_terminal * m,
            eta: c.w_eta * m,
        }
    }
}

/// Below this `|x|` the series of `tanh` and `log cosh` are used: their
/// first omitted terms (`62/2835 x⁹`, `31/14175 x¹⁰`) are below 10⁻¹⁸ of
/// the value, so they are exact to rounding, without a call of `exp`,
/// `ln_1p` or `tanh` (both cues sit near their minimum most of a run).
const SERIES: f64 = 0.01;

/// `log cosh x`, stable for large `|x|`.
fn log_cosh(x: f64) -> f64 {
    let a = x.abs();
    if a < SERIES {
        let x2 = x * x;
        return x2 * (0.5 + x2 * (-1.0 / 12.0 + x2 * (1.0 / 45.0 - x2 * (17.0 / 2520.0))));
    }
    a + (-2.0 * a).exp().ln_1p() - std::f64::consts::LN_2
}

/// `tanh x` (the series near 0, see [`SERIES`]).
fn tanh(x: f64) -> f64 {
    if x.abs() < SERIES {
        let x2 = x * x;
        return x * (1.0 + x2 * (-1.0 / 3.0 + x2 * (2.0 / 15.0 - x2 * (17.0 / 315.0))));
    }
    x.tanh()
}

/// Whether the potential with curvature `k` and bound `f` is on.
fn active(k: f64, f: f64) -> bool {
    k > 0.0 && f > 0.0
}

/// Saturated potential `(f²/k) log cosh(k e / f)` (quadratic `½ k e²` for
/// `f = ∞`).
fn potential(k: f64, f: f64, e: f64) -> f64 {
    if !active(k, f) {
        0.0
    } else if f.is_infinite() {
        0.5 * k * e * e
    } else {
        f * f / k * log_cosh(k * e / f)
    }
}

/// Its derivative `f tanh(k e / f)`, bounded by `f` (eq. (asst_generic)).
fn potential_grad(k: f64, f: f64, e: f64) -> f64 {
    if !active(k, f) {
        0.0
    } else if f.is_infinite() {
        k * e
    } else {
        f * tanh(k * e / f)
    }
}

/// The longitudinal environment of one candidate column, per step: what
/// depends on `(s_k, ṡ_k)` alone (`v_des(s_k)`, `d_c(s_k)`, the pace cue),
/// kept for the next column. The candidates of one longitudinal target (the
/// lattice's lateral values, in a row) share their sampled `s(t)`, so
/// [`Problem::linear`] and [`Problem::terms`] evaluate it
/// once per target instead of once per candidate, with the same result bit
/// for bit: the key is the exact bits of `(s_k, ṡ_k)`. Valid for one
/// [`Problem`] (one environment): [`invalidate`](Self::invalidate) it
/// before another.
#[derive(Debug, Clone, Default)]
pub(crate) struct LongCache {
    key: Vec<u64>,
    vals: Vec<[f64; 3]>,
    valid: bool,
}

impl LongCache {
    /// Forgets the kept column (a new problem, or another environment).
    pub(crate) fn invalidate(&mut self) {
        self.valid = false;
    }

    /// Whether the kept values belong to the stacked states `xs` (their
    /// `(s_k, ṡ_k)`, `k = 1..=n`, bit for bit); if not, `xs`'s become the
    /// key and the caller fills every `vals[k]`.
    fn matches(&mut self, xs: &[f64], n: usize) -> bool {
        let same = self.valid
            && self.key.len() == 2 * n
            && self
                .key
                .chunks_exact(2)
                .zip(xs[3..].chunks_exact(3))
                .all(|(key, x)| key[0] == x[0].to_bits() && key[1] == x[1].to_bits());
        if same {
            return true;
        }
        self.key.clear();
        for x in xs[3..3 * (n + 1)].chunks_exact(3) {
            self.key
                .extend_from_slice(&[x[0].to_bits(), x[1].to_bits()]);
        }
        self.vals.resize(n + 1, [0.0; 3]);
        self.valid = true;
        false
    }
}

/// Quadratic model of `J` at an iterate, per axis `½ XᵀQX + qᵀX + ½ R‖U‖²`,
/// plus the shared pieces of one cycle.
pub(crate) struct Problem<'a, E: Environment + ?Sized> {
    pub w: Weights,
    pub dt: f64,
    pub shared: &'a SharedInputs,
    pub sigma2: &'a [f64],
    pub env: &'a E,
}

/// The diagonal Hessian of the quadratic model: `qs`, `qd` per axis over the
/// stacked states (`3(N+1)`), `r` per jerk and `r0` more on the first one
/// (jerk continuity). Depends only on N, dt, m, the weights, the shared
/// `σ²_k` and whether a previous jerk is set.
#[derive(Debug, Clone)]
pub(crate) struct Hessian {
    pub qs: Vec<f64>,
    pub qd: Vec<f64>,
    pub r: f64,
    pub r0: f64,
}

impl<E: Environment + ?Sized> Problem<'_, E> {
    pub(crate) fn steps(&self) -> usize {
        self.sigma2.len() - 1
    }

    pub(crate) fn hessian(&self) -> Hessian {
        let mut h = Hessian {
            qs: Vec::new(),
            qd: Vec::new(),
            r: 0.0,
            r0: 0.0,
        };
        self.hessian_into(&mut h);
        h
    }

    /// [`hessian`](Self::hessian) into `h`'s buffers.
    pub(crate) fn hessian_into(&self, h: &mut Hessian) {
        let (w, dt, n) = (&self.w, self.dt, self.steps());
        let Hessian { qs, qd, r, r0 } = h;
        qs.clear();
        qs.resize(3 * (n + 1), 0.0);
        qd.clear();
        qd.resize(3 * (n + 1), 0.0);
        let kv = if active(w.k_v, w.f_s) { w.k_v } else { 0.0 };
        let kd = if active(w.k_d, w.f_d) { w.k_d } else { 0.0 };
        for k in 1..=n {
            let i = 3 * k;
            qs[i] = dt * 2.0 * w.tr;
            qs[i + 1] = dt * (w.kin + kv + 2.0 * w.lam_u * self.sigma2[k] * w.c_u);
            qs[i + 2] = dt * 2.0 * w.lam_s;
            qd[i] = dt * (2.0 * w.tr + kd);
            qd[i + 1] = dt * w.kin;
            qd[i + 2] = dt * 2.0 * w.lam_s;
        }
        let i = 3 * n;
        qs[i] += 2.0 * w.term;
        qd[i] += 2.0 * w.term;
        qs[i + 1] += 2.0 * (w.lam_ep * w.w_ep2[0] + w.eta);
        qs[i + 2] += 2.0 * (w.lam_ep * w.w_ep2[1] + w.eta);
        qd[i + 1] += 2.0 * (w.lam_ep * w.w_ep2[2] + w.eta);
        qd[i + 2] += 2.0 * (w.lam_ep * w.w_ep2[3] + w.eta);
        *r = dt * 2.0 * w.lam_j;
        *r0 = if self.shared.previous_jerk().is_some() {
            dt * 2.0 * w.jc
        } else {
            0.0
        };
    }

    /// The jerk-continuity term's share of the right-hand side `−c` of
    /// the first jerk, per axis: `2 dt ω_c m ū_0` (0 without `ū_0`).
    pub(crate) fn first_jerk_rhs(&self) -> [f64; 2] {
        self.shared
            .previous_jerk()
            .map_or([0.0; 2], |u| u.map(|u| 2.0 * self.dt * self.w.jc * u))
    }

    /// The linear term `q` of the quadratic model at the iterate `(xs, xd)`:
    /// pace and corridor potentials with their `tanh` saturation as a
    /// right-hand-side correction, `F_int` and `v_des`, `d_c` frozen at the
    /// iterate; `ps`, `pd` the sampled polynomial's positions. With a
    /// `cache`, the longitudinal environment (`v_des(s_k)`, `d_c(s_k)` and
    /// the pace cue's saturation correction) is taken from it when the
    /// column before had the same `(s_k, ṡ_k)` bit for bit (candidates of
    /// one longitudinal target share them), and kept there otherwise: the
    /// same values, computed once ([`LongCache`]).
    #[expect(clippy::too_many_arguments, reason = "hot loop over plain slices")]
    pub(crate) fn linear(
        &self,
        t: &TerminalTarget,
        ps: &[f64],
        pd: &[f64],
        xs: &[f64],
        xd: &[f64],
        out_s: &mut [f64],
        out_d: &mut [f64],
        mut cache: Option<&mut LongCache>,
    ) {
        let (w, dt, n) = (&self.w, self.dt, self.steps());
        let v_bar = self.shared.v_bar();
        out_s[..3].fill(0.0);
        out_d[..3].fill(0.0);
        let hit = cache.as_deref_mut().is_some_and(|c| c.matches(xs, n));
        let (kv, kd) = (
            if active(w.k_v, w.f_s) { w.k_v } else { 0.0 },
            if active(w.k_d, w.f_d) { w.k_d } else { 0.0 },
        );
        for k in 1..=n {
            let i = 3 * k;
            let (s, s_d, d, d_d) = (xs[i], xs[i + 1], xd[i], xd[i + 1]);
            // Quadratic part ½k(x − x*)² in the Hessian; the rest of the
            // saturated gradient, f tanh(k e/f) − k e, frozen at the iterate.
            let [v_des, d_c, corr_s] = match cache.as_deref_mut() {
                Some(c) if hit => c.vals[k],
                slot => {
                    let v_des = self.env.v_des(s);
                    let es = s_d - v_des;
                    let v = [
                        v_des,
                        self.env.d_centre(s),
                        potential_grad(w.k_v, w.f_s, es) - kv * es,
                    ];
                    if let Some(c) = slot {
                        c.vals[k] = v;
                    }
                    v
                }
            };
            let f = self.env.interaction(k, [s, d], [s_d, d_d]);
            let ed = d - d_c;
            let corr_d = potential_grad(w.k_d, w.f_d, ed) - kd * ed;
            out_s[i] = -dt * 2.0 * w.tr * ps[k];
            out_s[i + 1] = dt * (-w.kin * v_bar[k][0] - kv * v_des + corr_s - w.int * f[0]);
            out_s[i + 2] = 0.0;
            out_d[i] = dt * (-2.0 * w.tr * pd[k] - kd * d_c + corr_d);
            out_d[i + 1] = dt * (-w.kin * v_bar[k][1] - w.int * f[1]);
            out_d[i + 2] = 0.0;
        }
        let i = 3 * n;
        out_s[i] -= 2.0 * w.term * t.s1;
        out_d[i] -= 2.0 * w.term * t.d1;
        for (j, off) in [(0, 1), (1, 2)] {
            out_s[i + off] -= 2.0 * (w.lam_ep * w.w_ep2[j] * t.eta_ref[j] + w.eta * t.eta1[j]);
        }
        for (j, off) in [(2, 1), (3, 2)] {
            out_d[i + off] -= 2.0 * (w.lam_ep * w.w_ep2[j] * t.eta_ref[j] + w.eta * t.eta1[j]);
        }
    }

    /// Exact value of every term of `J` (no quadratic model). With a
    /// `cache`, the pace cue's potential and `d_c(s_k)` are taken from it
    /// when the column before had the same `(s_k, ṡ_k)` bit for bit, and
    /// kept there otherwise (as in [`linear`](Self::linear)).
    #[expect(clippy::too_many_arguments, reason = "plain slices of one candidate")]
    pub(crate) fn terms(
        &self,
        t: &TerminalTarget,
        ps: &[f64],
        pd: &[f64],
        xs: &[f64],
        xd: &[f64],
        us: &[f64],
        ud: &[f64],
        mut cache: Option<&mut LongCache>,
    ) -> ObjectiveTerms {
        let (w, dt, n) = (&self.w, self.dt, self.steps());
        let v_bar = self.shared.v_bar();
        let mut o = ObjectiveTerms::default();
        let hit = cache.as_deref_mut().is_some_and(|c| c.matches(xs, n));
        for k in 1..=n {
            let i = 3 * k;
            let (s, s_d, s_dd, d, d_d, d_dd) =
                (xs[i], xs[i + 1], xs[i + 2], xd[i], xd[i + 1], xd[i + 2]);
            let [pace, d_c, _] = match cache.as_deref_mut() {
                Some(c) if hit => c.vals[k],
                slot => {
                    let v = [
                        potential(w.k_v, w.f_s, s_d - self.env.v_des(s)),
                        self.env.d_centre(s),
                        0.0,
                    ];
                    if let Some(c) = slot {
                        c.vals[k] = v;
                    }
                    v
                }
            };
            let f = self.env.interaction(k, [s, d], [s_d, d_d]);
            let (dvs, dvd) = (s_d - v_bar[k][0], d_d - v_bar[k][1]);
            o.kinetic += dt * 0.5 * w.kin * (dvs * dvs + dvd * dvd);
            o.assist_pace += dt * pace;
            o.assist_corridor += dt * potential(w.k_d, w.f_d, d - d_c);
            o.interaction -= dt * w.int * (f[0] * s_d + f[1] * d_d);
            o.momentum_change += dt * w.lam_s * (s_dd * s_dd + d_dd * d_dd);
            o.robustness += dt * w.lam_u * self.sigma2[k] * (1.0 + w.c_u * s_d * s_d);
            let (es, ed) = (s - ps[k], d - pd[k]);
            o.tracking += dt * w.tr * (es * es + ed * ed);
        }
        for (a, b) in us.iter().zip(ud) {
            o.jerk += dt * w.lam_j * (a * a + b * b);
        }
        if let (Some(u0), Some(a), Some(b)) = (self.shared.previous_jerk(), us.first(), ud.first())
        {
            let (ea, eb) = (a - u0[0], b - u0[1]);
            o.jerk_continuity = dt * w.jc * (ea * ea + eb * eb);
        }
        let i = 3 * n;
        let eta = [xs[i + 1], xs[i + 2], xd[i + 1], xd[i + 2]];
        let (es, ed) = (xs[i] - t.s1, xd[i] - t.d1);
        o.terminal_position = w.term * (es * es + ed * ed);
        for (j, eta_j) in eta.iter().enumerate() {
            let r = eta_j - t.eta_ref[j];
            o.r_ep += w.w_ep2[j] * r * r;
            let e = eta_j - t.eta1[j];
            o.terminal_rate += w.eta * e * e;
        }
        o.endpoint = w.lam_ep * o.r_ep;
        o.total = o.kinetic
            + o.assist_pace
            + o.assist_corridor
            + o.interaction
            + o.momentum_change
            + o.jerk
            + o.jerk_continuity
            + o.robustness
            + o.tracking
            + o.endpoint
            + o.terminal_position
            + o.terminal_rate;
        o
    }

    /// `∂J/∂u_k` by the discrete Euler–Lagrange (costate) recursion
    /// `λ_N = ∂J/∂x_N`, `λ_k = ∂J/∂x_k + Aᵀλ_{k+1}`,
    /// `∂J/∂u_k = 2 dt λ_j u_k + Bᵀλ_{k+1}`, with the environment frozen at
    /// the trajectory; zero at a stationary point of the relinearised problem.
    #[expect(clippy::too_many_arguments, reason = "plain slices of one candidate")]
    pub(crate) fn gradient(
        &self,
        t: &TerminalTarget,
        ps: &[f64],
        pd: &[f64],
        xs: &[f64],
        xd: &[f64],
        us: &[f64],
        ud: &[f64],
    ) -> Vec<[f64; 2]> {
        let (w, dt, n) = (&self.w, self.dt, self.steps());
        let v_bar = self.shared.v_bar();
        let axis = Axis::new(dt);
        // Partial derivatives of J in the states, per axis.
        let mut gs = vec![0.0; 3 * (n + 1)];
        let mut gd = vec![0.0; 3 * (n + 1)];
        for k in 1..=n {
            let i = 3 * k;
            let (s, s_d, s_dd, d, d_d, d_dd) =
                (xs[i], xs[i + 1], xs[i + 2], xd[i], xd[i + 1], xd[i + 2]);
            let f = self.env.interaction(k, [s, d], [s_d, d_d]);
            gs[i] = dt * 2.0 * w.tr * (s - ps[k]);
            gs[i + 1] = dt
                * (w.kin * (s_d - v_bar[k][0])
                    + potential_grad(w.k_v, w.f_s, s_d - self.env.v_des(s))
                    - w.int * f[0]
                    + 2.0 * w.lam_u * self.sigma2[k] * w.c_u * s_d);
            gs[i + 2] = dt * 2.0 * w.lam_s * s_dd;
            gd[i] = dt
                * (2.0 * w.tr * (d - pd[k])
                    + potential_grad(w.k_d, w.f_d, d - self.env.d_centre(s)));
            gd[i + 1] = dt * (w.kin * (d_d - v_bar[k][1]) - w.int * f[1]);
            gd[i + 2] = dt * 2.0 * w.lam_s * d_dd;
        }
        let i = 3 * n;
        gs[i] += 2.0 * w.term * (xs[i] - t.s1);
        gd[i] += 2.0 * w.term * (xd[i] - t.d1);
        let eta = [xs[i + 1], xs[i + 2], xd[i + 1], xd[i + 2]];
        let g_eta: Vec<f64> = (0..4)
            .map(|j| {
                2.0 * (w.lam_ep * w.w_ep2[j] * (eta[j] - t.eta_ref[j])
                    + w.eta * (eta[j] - t.eta1[j]))
            })
            .collect();
        gs[i + 1] += g_eta[0];
        gs[i + 2] += g_eta[1];
        gd[i + 1] += g_eta[2];
        gd[i + 2] += g_eta[3];
        // Backward sweep of the costates.
        let mut grad = vec![[0.0; 2]; n];
        for (ax, (g, u)) in [(&gs, us), (&gd, ud)].into_iter().enumerate() {
            let mut lam = [g[3 * n], g[3 * n + 1], g[3 * n + 2]];
            for k in (0..n).rev() {
                let b = &axis.b;
                grad[k][ax] =
                    dt * 2.0 * w.lam_j * u[k] + b[0] * lam[0] + b[1] * lam[1] + b[2] * lam[2];
                if let (0, Some(u0)) = (k, self.shared.previous_jerk()) {
                    grad[k][ax] += dt * 2.0 * w.jc * (u[k] - u0[ax]);
                }
                if k == 0 {
                    break;
                }
                let a = &axis.a;
                let mut next = [0.0; 3];
                for (c, nc) in next.iter_mut().enumerate() {
                    *nc = g[3 * k + c] + (0..3).map(|r| a[r][c] * lam[r]).sum::<f64>();
                }
                lam = next;
            }
        }
        grad
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// An environment whose pace and corridor centre vary with `s`, and an
    /// interaction that depends on `d` (so a cache keyed on the wrong
    /// quantity would show).
    struct Varying;

    impl Environment for Varying {
        fn v_des(&self, s: f64) -> f64 {
            1.0 + 0.3 * (0.7 * s).sin()
        }
        fn d_centre(&self, s: f64) -> f64 {
            0.2 * (0.4 * s).cos()
        }
        fn d_bounds(&self, _s: f64) -> (f64, f64) {
            (f64::NEG_INFINITY, f64::INFINITY)
        }
        fn interaction(&self, k: usize, p: [f64; 2], v: [f64; 2]) -> [f64; 2] {
            [0.01 * p[1] * v[0], 0.02 * (p[1] - 0.1 * k as f64).tanh()]
        }
        fn sigma2(&self, _k: usize) -> f64 {
            0.01
        }
    }

    /// Stacked states of one axis from a quadratic in time.
    fn stacked(n: usize, a: f64, b: f64, c: f64) -> Vec<f64> {
        (0..=n)
            .flat_map(|k| {
                let t = 0.1 * k as f64;
                [a + b * t + c * t * t, b + 2.0 * c * t, 2.0 * c]
            })
            .collect()
    }

    #[test]
    fn cached_longitudinal_environment_is_bit_identical_and_keyed_on_s() {
        let n = 20;
        let shared = SharedInputs::new(
            amble_path::FrenetState::default(),
            vec![[1.0, 0.0]; n + 1],
            80.0,
        )
        .unwrap();
        let sigma2 = vec![0.01; n + 1];
        let p = Problem {
            w: Weights::new(&MomentumConfig::default(), 80.0),
            dt: 0.1,
            shared: &shared,
            sigma2: &sigma2,
            env: &Varying,
        };
        let t = TerminalTarget {
            s1: 2.0,
            d1: 0.3,
            eta1: [1.0, 0.0, 0.0, 0.0],
            eta_ref: [1.1, 0.0, 0.0, 0.0],
        };
        let us = vec![0.1; n];
        // two lateral rows on one longitudinal row, then another
        // longitudinal row (the key must change), then the first again
        let columns = [
            (stacked(n, 0.0, 1.0, 0.1), stacked(n, 0.0, 0.0, 0.3)),
            (stacked(n, 0.0, 1.0, 0.1), stacked(n, 0.5, 0.1, -0.2)),
            (stacked(n, 0.0, 1.2, -0.1), stacked(n, 0.5, 0.1, -0.2)),
            (stacked(n, 0.0, 1.0, 0.1), stacked(n, -0.4, 0.0, 0.1)),
        ];
        let ps: Vec<f64> = (0..=n).map(|k| 0.1 * k as f64).collect();
        let pd = vec![0.05; n + 1];
        let (mut lin, mut score) = (LongCache::default(), LongCache::default());
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        for (xs, xd) in &columns {
            let rows = 3 * (n + 1);
            let (mut a_s, mut a_d, mut b_s, mut b_d) = (
                vec![0.0; rows],
                vec![0.0; rows],
                vec![0.0; rows],
                vec![0.0; rows],
            );
            p.linear(&t, &ps, &pd, xs, xd, &mut a_s, &mut a_d, None);
            p.linear(&t, &ps, &pd, xs, xd, &mut b_s, &mut b_d, Some(&mut lin));
            assert_eq!(bits(&a_s), bits(&b_s));
            assert_eq!(bits(&a_d), bits(&b_d));
            let plain = p.terms(&t, &ps, &pd, xs, xd, &us, &us, None);
            let cached = p.terms(&t, &ps, &pd, xs, xd, &us, &us, Some(&mut score));
            assert_eq!(plain, cached);
            assert!(plain.assist_pace > 0.0 && plain.assist_corridor > 0.0);
        }
        // the key: a hit only for the same (s_k, ṡ_k), whatever the lateral row
        let (xs, _) = &columns[0];
        assert!(lin.matches(xs, n), "the last column had the first's s(t)");
        assert!(!lin.matches(&columns[2].0, n));
        let mut moved = xs.clone();
        moved[3 * n + 1] += 1e-12;
        assert!(!lin.matches(&moved, n));
        assert!(!lin.matches(xs, n), "one bit of one ṡ_k differs");
        assert!(lin.matches(xs, n));
        lin.invalidate();
        assert!(!lin.matches(xs, n), "invalidated");
    }

    #[test]
    fn log_cosh_is_stable_and_exact() {
        for x in [-40.0_f64, -3.0, -0.1, 0.0, 0.2, 5.0, 800.0] {
            let direct = if x.abs() < 20.0 {
                x.cosh().ln()
            } else {
                x.abs() - std::f64::consts::LN_2
            };
            assert_relative_eq!(log_cosh(x), direct, epsilon = 1e-12);
        }
    }

    #[test]
    fn series_branches_match_the_library_functions() {
        for i in -200..=200 {
            // across the switch at |x| = 0.01, and far inside it
            let x = f64::from(i) * 1e-4 * if i % 3 == 0 { 0.001 } else { 1.0 };
            assert_relative_eq!(tanh(x), x.tanh(), max_relative = 4e-16, epsilon = 1e-300);
            // cosh x − 1 = 2 sinh²(x/2): a reference accurate near 0
            let sh = (0.5 * x).sinh();
            let exact = (2.0 * sh * sh).ln_1p();
            // the series is exact to rounding; the stable large-|x| form
            // cancels a little near 0 (1e-12 relative at |x| = 0.014)
            let tol = if x.abs() < SERIES { 1e-15 } else { 1e-11 };
            assert!(
                (log_cosh(x) - exact).abs() <= tol * exact.abs() + 1e-300,
                "log_cosh({x}): {} vs {exact}",
                log_cosh(x)
            );
        }
    }

    #[test]
    fn potential_gradient_is_bounded_and_consistent() {
        let (k, f) = (2.0, 0.7);
        for e in [-10.0, -0.3, 0.0, 0.4, 25.0] {
            let g = potential_grad(k, f, e);
            assert!(g.abs() <= f + 1e-15);
            let h = 1e-6;
            let fd = (potential(k, f, e + h) - potential(k, f, e - h)) / (2.0 * h);
            assert_relative_eq!(g, fd, epsilon = 1e-7);
        }
        assert_relative_eq!(potential(k, f64::INFINITY, 0.5), 0.25);
        assert!(potential(0.0, f, 0.5).abs() < 1e-300);
    }
}

//! How the world enters the optimisation: a trait the planner implements
//! from its world and scenario (this crate depends on neither).

/// The environment seen by the objective, all in the Frenet frame `(s, d)`.
///
/// Every method is called with values of the current iterate (the sampled
/// polynomial in the first pass), so within one linear solve the terms they
/// shape are fixed: the refinement is a fixed-point iteration on them.
/// `Sync`: a parallel refinement ([`Refiner::set_parallel`](crate::Refiner::set_parallel)) shares it across threads.
pub trait Environment: Sync {
    /// Desired pace `v_des(β(s)) = v_nom (1 − γ β(s))`, m/s, with `β ∈ [0, 1]`
    /// the surface-irregularity descriptor (paper eq. (asst_generic)).
    fn v_des(&self, s: f64) -> f64;

    /// Corridor centre `d_c(s)`, m: the minimum of the corridor potential
    /// `Φ_d` (paper eq. (asst_generic), lateral component).
    fn d_centre(&self, s: f64) -> f64;

    /// Admissible lateral range `(d_lo, d_hi)` at `s`, m, already narrowed by
    /// the device half-width and the safety margin; used only by the polish
    /// QP. Infinite ends are unconstrained.
    fn d_bounds(&self, s: f64) -> (f64, f64);

    /// Interaction `F_int = Σ_j α(r_ij, Δv_ij) n_ij` at step `k` for the agent
    /// at `p = [s, d]` moving with `v = [ṡ, ḋ]` (paper eq. (int_main),
    /// (int_compact_aligned)), as a **specific** force in N/kg = m/s²,
    /// bounded by `ᾱ`. The objective multiplies it by `w_int m`.
    fn interaction(&self, k: usize, p: [f64; 2], v: [f64; 2]) -> [f64; 2];

    /// Uncertainty `σ²(t_k)`, m², of `Ψ_u = Tr Σ = σ²(1 + c_u ṡ²)` (paper eq.
    /// (uncertainty_proxy)). Shared by every candidate, so the `ṡ²` part stays
    /// in the candidate-independent Hessian; a change refactors it.
    fn sigma2(&self, k: usize) -> f64;
}

/// An environment that is the same everywhere: constant pace and corridor,
/// no interaction unless given, constant uncertainty. Useful for tests,
/// benches and open-space runs.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct UniformEnvironment {
    /// `v_des`, m/s.
    pub v_des: f64,
    /// `d_c`, m.
    pub d_centre: f64,
    /// `(d_lo, d_hi)`, m.
    pub d_bounds: (f64, f64),
    /// Constant specific force `F_int`, N/kg.
    pub interaction: [f64; 2],
    /// `σ²`, m².
    pub sigma2: f64,
}

impl Default for UniformEnvironment {
    fn default() -> Self {
        Self {
            v_des: 1.2,
            d_centre: 0.0,
            d_bounds: (f64::NEG_INFINITY, f64::INFINITY),
            interaction: [0.0; 2],
            sigma2: 0.0,
        }
    }
}

impl Environment for UniformEnvironment {
    fn v_des(&self, _s: f64) -> f64 {
        self.v_des
    }
    fn d_centre(&self, _s: f64) -> f64 {
        self.d_centre
    }
    fn d_bounds(&self, _s: f64) -> (f64, f64) {
        self.d_bounds
    }
    fn interaction(&self, _k: usize, _p: [f64; 2], _v: [f64; 2]) -> [f64; 2] {
        self.interaction
    }
    fn sigma2(&self, _k: usize) -> f64 {
        self.sigma2
    }
}

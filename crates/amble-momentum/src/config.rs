//! Weights of the momentum-aware objective, each a multiple of the device
//! mass `m`, so one set of defaults serves a 12 kg walker and a 1.1 t car.

use crate::error::{Error, Result};

/// What the refinement does with the lateral motion of a batch sampled in
/// the low-speed form `d(s)` (ALGORITHM.md §3 "Low-speed mode").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LowSpeedLateral {
    /// Refine `d(t)` like `s(t)` and derive `d′ = ḋ/ṡ`, `d″` from it
    /// (held at 0 below [`SPEED_EPS`](crate::SPEED_EPS)).
    #[default]
    RefineTime,
    /// Keep the sampled path `d(s)` and refine only `s(t)`: the lateral
    /// state is `d(s(t))` with the chain rule, `d⃛ = d‴ṡ³ + 3d″ṡs̈ + d′s⃛`.
    KeepPath,
}

/// Weights and solver passes of the objective `J` (paper eq. (mto_obj),
/// ALGORITHM.md §3). With `m` the mass of [`SharedInputs`](crate::SharedInputs):
///
/// $$
/// J = \sum_{k=1}^{N} \Delta t \Big[ \tfrac12 w_{kin} m \|v_k-\bar v_k\|^2 +
///   \Phi_s(\dot s_k) + \Phi_d(d_k) - w_{int} m F_{int,k}\cdot v_k +
///   \ell_s m \|a_k\|^2 + \ell_u m \sigma^2_k (1 + c_u \dot s_k^2) +
///   \omega_{tr} m \|p_k - p_{poly,k}\|^2 \Big] +
///   \sum_{k=0}^{N-1} \Delta t\, \ell_j m \|u_k\|^2 +
///   \ell_{ep} m R_{ep}(\xi_N) + \omega_T m \|p_N - p_1\|^2 +
///   \omega_\eta m \|\eta_N - \eta_1\|^2
/// $$
///
/// with `Φ_s(ṡ) = (F̄_s²/k_v) log cosh(k_v (ṡ − v_des)/F̄_s)`, `k_v = κ_v m`,
/// `F̄_s = f̄_s m` (paper eq. (asst_generic)), and `Φ_d` likewise with
/// `k_d = κ_d m`, `F̄_d = f̄_d m` toward the corridor centre `d_c`.
///
/// Units: the running terms are energies (J) except `Φ_s` and the
/// interaction term, which are powers (W) as in the paper's Lagrangian
/// (eq. (mto_lagrangian_compact) mixes both); the terminal terms carry the
/// units of the running sum, kg·m²/s. Every field below is per kg.
///
/// # References
/// Paper §III, eq. (mto_obj), (mto_lagrangian_compact), (asst_generic),
/// (int_main), (uncertainty_proxy), (endpoint_reg_energy).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MomentumConfig {
    /// `w_kin`, dimensionless: kinetic energy `½ w_kin m ‖v − v̄‖²` of the
    /// velocity relative to the previous committed plan. Default 4 (was 1):
    /// the cross-segment consistency is what keeps consecutive plans alike;
    /// with 1 (the other defaults as they are) the car's executed
    /// `jerk_long` median/IQR on ZAM_Tjunction-1_100_T-1 was 0.12/0.54 m/s³
    /// and `jerk_jump_mean` 0.18, with 4 0.035/0.10 and 0.039 (the
    /// baseline: 0.19/0.77, 0.26); walkers change little.
    pub kinetic: f64,
    /// `κ_v`, 1/s: curvature of the pace potential, `k_v = κ_v m` (N·s/m).
    /// 0 switches the pace cue off. Default 16 (was 0.5): near `v_des` the
    /// cue is quadratic, so a weak one makes small speed losses nearly free
    /// and the selection braked in front of every bollard instead of
    /// steering round it (campus_walkway 41.5 s and `jerk_long` median
    /// 0.011 m/s³ with 0.5, 40.5 s and 0.0026 with 4, 40.3 s and 0.00002
    /// with 16; the baseline: 40.1 s, 0.0004).
    pub k_v: f64,
    /// `f̄_s`, m/s² (N/kg): bound of the pace cue `F̄_s = f̄_s m`; `+∞` makes
    /// `Φ_s` purely quadratic. Default 1 (was 0.5): with 0.5 the walker's
    /// `jerk_long` IQR on campus_walkway was 0.032 m/s³ (the baseline's
    /// 0.0096), with 1 0.0067; 1.5 brings back the car's jerk (IQR 0.57 on
    /// ZAM_Tjunction-1_100_T-1 against 0.10).
    pub f_bar_s: f64,
    /// `κ_d`, 1/s²: curvature of the corridor potential, `k_d = κ_d m` (N/m).
    /// 0 switches the corridor cue off. Default 0.5.
    pub k_d: f64,
    /// `f̄_d`, m/s² (N/kg): bound of the corridor cue `F̄_d = f̄_d m`; `+∞`
    /// makes `Φ_d` purely quadratic. Default 0.5.
    pub f_bar_d: f64,
    /// `w_int`, dimensionless: the interaction term is `−w_int m F_int·v`
    /// with `F_int` the specific force (N/kg) of
    /// [`Environment::interaction`](crate::Environment::interaction). Default 1.
    pub interaction: f64,
    /// `ℓ_s`, s²: momentum-change suppression `λ_s ‖a‖²`, `λ_s = ℓ_s m`.
    /// Default 0.1.
    pub lambda_s: f64,
    /// `ℓ_j`, s⁴: jerk regulariser `λ_j ‖u‖²`, `λ_j = ℓ_j m`; must be > 0
    /// (it keeps the Hessian positive definite). Default 0.25 (was 2, chosen
    /// when the walker's jerk limit was 1 m/s³; it is 2 m/s³ now and the
    /// polish QP bounds the winner's jerk): with 2 a 0.55 m lateral shift
    /// over 3 s cost more than slowing by 0.5 m/s, so the walker slowed to
    /// 0.3 m/s in front of the last bollard of campus_walkway; with the
    /// present defaults and 2, `jerk_long` median/IQR there were
    /// 0.0035/0.045 m/s³ against 0.00002/0.0067 with 0.25.
    pub lambda_j: f64,
    /// `ω_c`, s⁴ (as `ℓ_j`): jerk continuity across replans,
    /// `Δt ω_c m ‖u_0 − ū_0‖²` with `ū_0` the previous plan's jerk at `t_0`
    /// ([`SharedInputs::set_previous_jerk`](crate::SharedInputs::set_previous_jerk);
    /// off without a previous plan). The kinetic term keeps consecutive
    /// plans' velocities alike, the start state their accelerations; this
    /// term is the next derivative, the boundary jerk jump of METRICS.md.
    /// 0 switches it off. Default chosen on the tuning set
    /// (docs/FIDELITY.md).
    pub jerk_continuity: f64,
    /// `ℓ_u`, 1/s²: robustness weight `λ_u = ℓ_u m` on
    /// `Ψ_u = σ²(t)(1 + c_u ṡ²)` with `σ²` in m². Default 0.1 (was 1): the
    /// speed gradient `2 λ_u σ² c_u ṡ` outweighs the bounded pace cue as soon
    /// as `σ²` grows, so with 1 the walker crawled toward the pedestrians of
    /// corridor_pedestrians until no candidate was feasible (collision at
    /// 16.1 s, when `σ²` was on whenever an agent was within 8 m); with the
    /// proximity-weighted `σ²` of the planner, 1 still gives `jerk_long`
    /// median 0.004 m/s³ there and 0.27 on ZAM_Tjunction-1_100_T-1, 0.1 gives
    /// 0.0006 and 0.035.
    pub lambda_u: f64,
    /// `c_u`, s²/m²: speed amplification of the uncertainty. Default 1.
    pub c_u: f64,
    /// `ω_tr`, 1/s²: pull toward the sampled polynomial,
    /// `w_tr = ω_tr m`. Default 1.
    pub w_track: f64,
    /// `ℓ_ep`, s: endpoint-regulation weight `λ_ep = ℓ_ep m` on
    /// `R_ep = ‖W_ep (η_N − η_ref)‖²`. Default 1.
    pub lambda_ep: f64,
    /// Diagonal of `W_ep` for `η = [ṡ, s̈, ḋ, d̈]`; units 1, s, 1, s.
    /// Default `[1, 0.5, 1, 0.5]`.
    pub w_ep: [f64; 4],
    /// `ω_T`, 1/s: terminal position target `w_T = ω_T m`. Default 3 (was
    /// 10): a softer pin to each candidate's lattice endpoint lets the
    /// winners of consecutive cycles agree more; on junction_turn the
    /// `jerk_jump_mean` was 0.0046 m/s³ with 10 (the baseline's 0.0042),
    /// 0.0037 with 3.
    pub w_terminal: f64,
    /// `ω_η`, s (speeds) and s³ (accelerations): terminal velocity and
    /// acceleration target `w_η = ω_η m`. Default 1.
    pub w_eta: f64,
    /// Passes of the batched refinement: each relinearises the saturation
    /// and `F_int` at the previous iterate (the first at the sampled
    /// polynomial). ≥ 1. Default 2.
    pub passes: usize,
    /// Screening: when > 0 (and fewer than the batch), only the
    /// `relinearise_best` candidates with the lowest `J` after the first
    /// pass get the later, relinearised passes; every other candidate keeps
    /// its first-pass solution (the exact minimiser of the quadratic model
    /// linearised at its sampled polynomial) and its `J` there. 0 refines
    /// every candidate with every pass. Not applied to low-speed batches
    /// with [`KeepPath`](LowSpeedLateral::KeepPath). Default 64: on the
    /// recorded states of ZAM_Tjunction-1_100_T-1 (`cargo xtask bench`,
    /// the screening table of docs/PERFORMANCE.md) it is measured against
    /// 0 for how often the winner changes.
    pub relinearise_best: usize,
    /// Screening before the refinement: when > 0 (and fewer than the
    /// batch), `J` is scored on every candidate's sampled polynomial and
    /// only the `refine_best` lowest are refined (the first pass, then the
    /// later passes on the [`relinearise_best`](Self::relinearise_best)
    /// of them); every other candidate keeps its sampled polynomial and
    /// its `J` there, and is checked and ranked as it is. 0 refines every
    /// candidate. Not applied to low-speed batches with
    /// [`KeepPath`](LowSpeedLateral::KeepPath). Default 0 (off), on the
    /// tuning set of `scenarios/sets.toml` (`cargo xtask experiments --set
    /// tuning`): with 128 the proposed feasible share fell from 0.98–0.99
    /// to 0.87–0.91 on its four T-junctions and from 0.80–0.85 to
    /// 0.33–0.41 on its three walkways, the unrefined quintics breaking the
    /// limits. The cost it saves and how often it changes the winner are
    /// in the screening table of docs/PERFORMANCE.md (`cargo xtask bench`,
    /// on ZAM_Tjunction-1_100_T-1 of the report set: measured, not used to
    /// choose).
    pub refine_best: usize,
    /// QP solves of the polish, `F_int` relinearised between them. ≥ 1.
    /// Default 1.
    pub polish_passes: usize,
    /// Iteration cap of each polish QP. Default 100.
    pub polish_max_iter: u32,
    /// Lateral handling of low-speed (`d(s)`) batches (ALGORITHM.md §3 asks
    /// which gives the smoother executed path). Default
    /// [`RefineTime`](LowSpeedLateral::RefineTime), measured against
    /// [`KeepPath`](LowSpeedLateral::KeepPath) with the polish off for both
    /// (the polish re-times `d`): on campus_walkway `jerk_long` IQR 0.0076
    /// vs 0.049 m/s³, `jerk_lat` median 0.025 vs 0.023, `jerk_jump_mean` 0.022
    /// vs 0.032, feasible share 0.84 vs 0.37 (the sampled `d(s)` quintics
    /// break the yaw-rate limit in 20 % of the candidates, the refined `d(t)`
    /// in 0.1 %); corridor_pedestrians and junction_turn alike (feasible
    /// 0.88 vs 0.48 and 0.84 vs 0.50).
    pub low_speed_lateral: LowSpeedLateral,
}

/// Default of [`MomentumConfig::jerk_continuity`].
const JERK_CONTINUITY: f64 = 0.5;

impl Default for MomentumConfig {
    fn default() -> Self {
        Self {
            kinetic: 4.0,
            k_v: 16.0,
            f_bar_s: 1.0,
            k_d: 0.5,
            f_bar_d: 0.5,
            interaction: 1.0,
            lambda_s: 0.1,
            lambda_j: 0.25,
            jerk_continuity: JERK_CONTINUITY,
            lambda_u: 0.1,
            c_u: 1.0,
            w_track: 1.0,
            lambda_ep: 1.0,
            w_ep: [1.0, 0.5, 1.0, 0.5],
            w_terminal: 3.0,
            w_eta: 1.0,
            passes: 2,
            relinearise_best: 64,
            refine_best: 0,
            polish_passes: 1,
            polish_max_iter: 100,
            low_speed_lateral: LowSpeedLateral::RefineTime,
        }
    }
}

impl MomentumConfig {
    /// Checks every field; called by [`Refiner::new`](crate::Refiner::new).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite weight,
    /// `lambda_j ≤ 0`, or zero passes.
    pub fn validate(&self) -> Result<()> {
        let nonneg = [
            ("kinetic", self.kinetic),
            ("k_v", self.k_v),
            ("k_d", self.k_d),
            ("interaction", self.interaction),
            ("lambda_s", self.lambda_s),
            ("jerk_continuity", self.jerk_continuity),
            ("lambda_u", self.lambda_u),
            ("c_u", self.c_u),
            ("w_track", self.w_track),
            ("lambda_ep", self.lambda_ep),
            ("w_ep[0]", self.w_ep[0]),
            ("w_ep[1]", self.w_ep[1]),
            ("w_ep[2]", self.w_ep[2]),
            ("w_ep[3]", self.w_ep[3]),
            ("w_terminal", self.w_terminal),
            ("w_eta", self.w_eta),
        ];
        for (name, value) in nonneg {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidParameter {
                    name,
                    value,
                    expected: "finite and ≥ 0",
                });
            }
        }
        for (name, value) in [("f_bar_s", self.f_bar_s), ("f_bar_d", self.f_bar_d)] {
            if value.is_nan() || value < 0.0 {
                return Err(Error::InvalidParameter {
                    name,
                    value,
                    expected: "≥ 0 (may be +inf)",
                });
            }
        }
        if !(self.lambda_j.is_finite() && self.lambda_j > 0.0) {
            return Err(Error::InvalidParameter {
                name: "lambda_j",
                value: self.lambda_j,
                expected: "finite and > 0",
            });
        }
        for (name, value) in [
            ("passes", self.passes),
            ("polish_passes", self.polish_passes),
        ] {
            if value == 0 {
                return Err(Error::InvalidParameter {
                    name,
                    value: 0.0,
                    expected: "≥ 1",
                });
            }
        }
        if self.polish_max_iter == 0 {
            return Err(Error::InvalidParameter {
                name: "polish_max_iter",
                value: 0.0,
                expected: "≥ 1",
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        MomentumConfig::default().validate().unwrap();
    }

    #[test]
    fn missing_fields_take_their_defaults() {
        let c: MomentumConfig = serde_json::from_str(r#"{"passes": 3}"#).unwrap();
        assert_eq!(
            c,
            MomentumConfig {
                passes: 3,
                ..MomentumConfig::default()
            }
        );
        assert!(serde_json::from_str::<MomentumConfig>(r#"{"pases": 3}"#).is_err());
    }

    #[test]
    fn rejects_bad_weights() {
        let c = MomentumConfig {
            lambda_j: 0.0,
            ..MomentumConfig::default()
        };
        assert!(matches!(
            c.validate(),
            Err(Error::InvalidParameter {
                name: "lambda_j",
                ..
            })
        ));
        let c = MomentumConfig {
            kinetic: -1.0,
            ..MomentumConfig::default()
        };
        assert!(c.validate().is_err());
        let c = MomentumConfig {
            f_bar_s: f64::INFINITY,
            ..MomentumConfig::default()
        };
        c.validate().unwrap();
        let c = MomentumConfig {
            passes: 0,
            ..MomentumConfig::default()
        };
        assert!(c.validate().is_err());
    }
}

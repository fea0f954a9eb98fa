//! Parameters of endpoint regulation ([`RegulationConfig`]), with defaults.

use crate::error::{Error, Result, check};

/// Origin `d_o` of the fixed lateral grid `d_o + k·gap_d` (and the side the
/// nominal offset `d_nom` stays nearest to).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LateralOrigin {
    /// Resolved by the caller. The planner uses
    /// [`Reference`](Self::Reference) for vehicles and
    /// [`CorridorCentre`](Self::CorridorCentre) otherwise; the regulator
    /// on its own treats it as `CorridorCentre`.
    #[default]
    Auto,
    /// The corridor centre `d_c(s_ref) = ½(d_right + d_left)` (ALGORITHM.md
    /// §2b). Right for walkways, whose corridor is laid around the walkway.
    CorridorCentre,
    /// The reference path, `d = 0`. A vehicle's reference is its lane's
    /// centre line while the lanelet bounds that make its corridor widen and
    /// shift through a junction: on `ZAM_Tjunction-1_27_T-1` `d_c` wanders
    /// by up to 0.28 m, and a grid anchored there moves under the lateral
    /// targets every cycle. Proposed method, closed loop: executed
    /// `jerk_lat` median 0.025 m/s³ there with the corridor centre, 0.008
    /// with the reference (0.037 vs 0.018 on `ZAM_Tjunction-1_36_T-1`).
    Reference,
}

/// Parameters of endpoint regulation (ALGORITHM.md §2b).
///
/// Symbols ↔ fields: `ρ` = [`rho`](Self::rho), `a_c` =
/// [`comfort_accel_for`](Self::comfort_accel_for), `Δ0_s`, `Δ0_d` =
/// [`delta0_s`](Self::delta0_s), [`delta0_d`](Self::delta0_d), `n_s`, `n_d` =
/// [`n_s`](Self::n_s), [`n_d`](Self::n_d), `λ_ep` =
/// [`lambda_ep`](Self::lambda_ep), `W_ep = diag(w_ep)` over
/// `η = [ṡ, s̈, ḋ, d̈]`.
///
/// The defaults give about as many candidates as the baseline's 800 at
/// density level 2: a 13 × 13 lattice per horizon, clipped to the ellipse
/// and screened for speed, keeps 854 on a walker at 1 m/s (`v_max` 1.4,
/// `a_max` 0.5, corridor 2.4 m) and 848 on a car at 3 m/s (`a_max` 11.5,
/// corridor 7 m); the integration tests check both within ±15 %. Fewer
/// remain when the pace is at `v_max` (points ahead of the reference would
/// need `ṡ_nat > v_max`: ~500 for the walker at 1.4 m/s).
///
/// # References
/// Paper eq. (`endpoint_reg_energy`) and eq. (`endpoint_spacing`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RegulationConfig {
    /// Blend `ρ ∈ [0, 1]` of the nominal motion into the reference,
    /// `ξ_ref = (1 − ρ)·ξ_prev + ρ·ξ_nom`. Default 0.4. `ρ = 1` is used
    /// whenever there is no previous plan (first cycle, after an emergency).
    pub rho: f64,
    /// Largest comfort acceleration of the nominal speed change, m/s²
    /// (the absolute cap of `a_c`, [`comfort_accel_for`](Self::comfort_accel_for)).
    /// Default 0.5. Raising it to 2–3.5 for the car (with the pace cue's
    /// bound `f_bar_s` raised to match) brings it from rest to 90 % of its
    /// pace in 2.8–3.8 s (the baseline 3.8 s; 0.5 takes longer than 12 s),
    /// but raised the proposed method's executed `jerk_long` p95 on the
    /// three low-speed T-junctions from 0.50–0.56 to 1.4–2.7 m/s³, above
    /// the baseline's: left for the tuning of issue 12.
    pub comfort_accel: f64,
    /// Share `∈ (0, 1]` of the device's `a_max` in `a_c`. Default 0.5: the
    /// walker ramps its pace at 0.25 m/s² (its `a_max` 0.5 bounds the whole
    /// candidate set; the nominal motion keeps half of it in reserve).
    pub comfort_share: f64,
    /// Share `∈ (0, 1]` of the reachable half-range of `s(T)` used as the
    /// longitudinal semi-axis `a_s`. Default 0.6.
    pub share_s: f64,
    /// Share `∈ (0, 1]` of the free corridor half-width (minus device
    /// half-width and safety margin) used as the lateral semi-axis `a_d`.
    /// Default 1.0.
    pub share_d: f64,
    /// Largest longitudinal gap `Δ0_s > 0` between lattice neighbours, m.
    /// Default 1.0 (binds for cars, whose reachable range is tens of metres;
    /// not for walkers).
    pub delta0_s: f64,
    /// Largest lateral gap `Δ0_d > 0` between lattice neighbours, m.
    /// Default 0.5 (binds only in corridors wider than ~8 m).
    pub delta0_d: f64,
    /// Lattice points along s per horizon (odd). Default 13.
    pub n_s: usize,
    /// Lattice points along d per horizon (odd). Default 13.
    pub n_d: usize,
    /// Terminal times `T` of the cluster, s, the baseline's set
    /// `{1.1, 1.4, …, 2.9} ∪ {3.0}` by default
    /// ([`SamplingConfig::terminal_times`](amble_sampling::SamplingConfig::terminal_times)
    /// at the defaults); pass the planner's own set to keep the two equal.
    pub horizons: Vec<f64>,
    /// Regulation weight `λ_ep ≥ 0`. Default 1.0.
    pub lambda_ep: f64,
    /// Diagonal of `W_ep` over `η = [ṡ, s̈, ḋ, d̈]` (each ≥ 0; units s/m,
    /// s²/m, s/m, s²/m so that `R_ep` is dimensionless). Default
    /// `[1, 1, 1, 1]`.
    pub w_ep: [f64; 4],
    /// Also drop lattice points whose `d1` lies outside the corridor
    /// narrowed by the device half-width and the safety margin at `s1`
    /// (counted in [`Counts::outside_corridor`](crate::Counts)). Only
    /// matters when the reference is off-centre. Default true.
    pub clip_to_corridor: bool,
    /// Origin of the fixed lateral grid. Default
    /// [`Auto`](LateralOrigin::Auto).
    pub lateral_origin: LateralOrigin,
}

impl Default for RegulationConfig {
    fn default() -> Self {
        Self {
            rho: 0.4,
            comfort_accel: 0.5,
            comfort_share: 0.5,
            share_s: 0.6,
            share_d: 1.0,
            delta0_s: 1.0,
            delta0_d: 0.5,
            n_s: 13,
            n_d: 13,
            horizons: amble_sampling::SamplingConfig::default().terminal_times(),
            lambda_ep: 1.0,
            w_ep: [1.0; 4],
            clip_to_corridor: true,
            lateral_origin: LateralOrigin::Auto,
        }
    }
}

impl RegulationConfig {
    /// The comfort acceleration `a_c` of the nominal motion for a device
    /// whose acceleration limit is `a_max` (m/s²):
    /// `a_c = min(comfort_accel, comfort_share · a_max)`.
    #[must_use]
    pub fn comfort_accel_for(&self, a_max: f64) -> f64 {
        self.comfort_accel.min(self.comfort_share * a_max)
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the field, [`Error::EvenLattice`],
    /// or [`Error::InvalidHorizons`].
    pub fn validate(&self) -> Result<()> {
        check("rho", self.rho, |v| (0.0..=1.0).contains(&v), "0 ≤ ρ ≤ 1")?;
        check("comfort_accel", self.comfort_accel, |v| v > 0.0, "> 0")?;
        check(
            "comfort_share",
            self.comfort_share,
            |v| v > 0.0 && v <= 1.0,
            "0 < share ≤ 1",
        )?;
        check(
            "share_s",
            self.share_s,
            |v| v > 0.0 && v <= 1.0,
            "0 < share ≤ 1",
        )?;
        check(
            "share_d",
            self.share_d,
            |v| v > 0.0 && v <= 1.0,
            "0 < share ≤ 1",
        )?;
        check("delta0_s", self.delta0_s, |v| v > 0.0, "> 0")?;
        check("delta0_d", self.delta0_d, |v| v > 0.0, "> 0")?;
        check("lambda_ep", self.lambda_ep, |v| v >= 0.0, "≥ 0")?;
        const W: [&str; 4] = ["w_ep[0]", "w_ep[1]", "w_ep[2]", "w_ep[3]"];
        for (name, &w) in W.iter().zip(&self.w_ep) {
            check(name, w, |v| v >= 0.0, "≥ 0")?;
        }
        for (name, n) in [("n_s", self.n_s), ("n_d", self.n_d)] {
            if n % 2 == 0 || n > usize::from(u16::MAX) {
                return Err(Error::EvenLattice { name, value: n });
            }
        }
        if self.horizons.is_empty() || self.horizons.len() > usize::from(u16::MAX) {
            return Err(Error::InvalidHorizons {
                index: self.horizons.len(),
                value: f64::NAN,
            });
        }
        for (index, &value) in self.horizons.iter().enumerate() {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidHorizons { index, value });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_horizons_match_the_baseline() {
        let h = RegulationConfig::default().horizons;
        let want = [1.1, 1.4, 1.7, 2.0, 2.3, 2.6, 2.9, 3.0];
        assert_eq!(h.len(), want.len());
        for (a, b) in h.iter().zip(want) {
            approx::assert_abs_diff_eq!(*a, b, epsilon = 1e-12);
        }
    }

    #[test]
    fn defaults_validate_and_bad_values_are_named() {
        RegulationConfig::default().validate().unwrap();
        let c = RegulationConfig {
            n_s: 12,
            ..RegulationConfig::default()
        };
        assert!(matches!(
            c.validate(),
            Err(Error::EvenLattice { name: "n_s", .. })
        ));
        let c = RegulationConfig {
            share_d: 1.5,
            ..RegulationConfig::default()
        };
        assert!(matches!(
            c.validate(),
            Err(Error::InvalidParameter {
                name: "share_d",
                ..
            })
        ));
        let c = RegulationConfig {
            horizons: vec![1.0, f64::NAN],
            ..RegulationConfig::default()
        };
        assert!(matches!(
            c.validate(),
            Err(Error::InvalidHorizons { index: 1, .. })
        ));
    }

    #[test]
    fn partial_config_deserialises_over_defaults() {
        let c: RegulationConfig = toml::from_str("rho = 0.3\nn_d = 11\n").unwrap();
        assert_eq!(c.n_d, 11);
        approx::assert_abs_diff_eq!(c.rho, 0.3);
        assert_eq!(c.n_s, RegulationConfig::default().n_s);
        assert!(toml::from_str::<RegulationConfig>("rh0 = 0.3").is_err());
    }
}

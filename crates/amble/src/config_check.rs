//! The checks of [`PlannerConfig::validate`] beyond the planner-level
//! fields: each layer's own `validate`, its error re-named with the
//! section (`regulation.rho`), the interaction and prediction divisors,
//! and the bounds on a cycle's size.

use crate::config::{ConfigError, PlannerConfig};

/// Most grid steps of a plan (`sampling.horizon / sampling.dt`).
pub const MAX_STEPS: f64 = 2000.0;

/// Most candidates of one cycle ([`PlannerConfig::max_candidates`]): the
/// planner reserves every per-candidate buffer to it (about 5 kB per
/// candidate at the default 31 samples), so 10⁵ is about 0.5 GB. The
/// baseline's density level 5 (87 120) fits, level 6 (338 000) does not.
pub const MAX_CANDIDATES: usize = 100_000;

/// Most passes of the refinement and of the polish, and iterations of one
/// polish QP: beyond them a cycle takes seconds, and the defaults are 2, 1
/// and 100.
const MAX_PASSES: usize = 20;
const MAX_POLISH_ITER: u32 = 10_000;

fn invalid(source: &str, field: String, value: f64, reason: &'static str) -> ConfigError {
    ConfigError::Invalid {
        path: source.to_string(),
        field,
        value,
        reason,
    }
}

/// Every section's checks (see the [module docs](self)).
///
/// # Errors
/// [`ConfigError::Invalid`] naming the first bad field by its dotted name.
pub(crate) fn sections(cfg: &PlannerConfig, source: &str) -> Result<(), ConfigError> {
    let bad = |field: String, value: f64, reason| Err(invalid(source, field, value, reason));
    if let Err(amble_sampling::Error::InvalidConfig {
        name,
        value,
        expected,
    }) = cfg.sampling.validate()
    {
        return bad(format!("sampling.{name}"), value, expected);
    }
    let steps = cfg.sampling.horizon / cfg.sampling.dt;
    if steps > MAX_STEPS {
        return bad(
            "sampling.horizon".into(),
            cfg.sampling.horizon,
            "at most 2000 steps of sampling.dt",
        );
    }
    if (steps - steps.round()).abs() > 1e-6 * steps.max(1.0) {
        return bad(
            "sampling.horizon".into(),
            cfg.sampling.horizon,
            "must be a whole number of sampling.dt steps (the grid would round it)",
        );
    }
    if let Err(e) = cfg.feasibility.validate() {
        return match e {
            amble_feasibility::Error::InvalidConfig {
                name,
                value,
                expected,
            } => bad(format!("feasibility.{name}"), value, expected),
            _ => bad("feasibility".into(), f64::NAN, "invalid"),
        };
    }
    if let Err(e) = cfg.regulation.validate() {
        return match e {
            amble_regulation::Error::InvalidParameter {
                name,
                value,
                expected,
            } => bad(format!("regulation.{name}"), value, expected),
            amble_regulation::Error::EvenLattice { name, value } => bad(
                format!("regulation.{name}"),
                value as f64,
                "must be odd (and at most 65535)",
            ),
            amble_regulation::Error::InvalidHorizons { index, value } => bad(
                format!("regulation.horizons[{index}]"),
                value,
                "need 1..=65535 finite T > 0",
            ),
            _ => bad("regulation".into(), f64::NAN, "invalid"),
        };
    }
    for (i, &t) in cfg.regulation.horizons.iter().enumerate() {
        if t > cfg.sampling.horizon + 1e-9 {
            return bad(
                format!("regulation.horizons[{i}]"),
                t,
                "must not exceed sampling.horizon",
            );
        }
    }
    if let Err(e) = cfg.momentum.validate() {
        return match e {
            amble_momentum::Error::InvalidParameter {
                name,
                value,
                expected,
            } => bad(format!("momentum.{name}"), value, expected),
            _ => bad("momentum".into(), f64::NAN, "invalid"),
        };
    }
    for (field, value) in [
        ("momentum.passes", cfg.momentum.passes),
        ("momentum.polish_passes", cfg.momentum.polish_passes),
    ] {
        if value > MAX_PASSES {
            return bad(field.into(), value as f64, "must be at most 20");
        }
    }
    if cfg.momentum.polish_max_iter > MAX_POLISH_ITER {
        return bad(
            "momentum.polish_max_iter".into(),
            f64::from(cfg.momentum.polish_max_iter),
            "must be at most 10000",
        );
    }
    let candidates = cfg.max_candidates();
    if candidates > MAX_CANDIDATES {
        let field = if cfg.method.regulates() {
            "regulation.n_s"
        } else {
            "sampling.level"
        };
        return bad(
            field.into(),
            candidates as f64,
            "a cycle of more than 100 000 candidates (the value is the count)",
        );
    }
    if !(cfg.prediction.sigma0.is_finite() && cfg.prediction.sigma0 > 0.0) {
        return bad(
            "prediction.sigma0".into(),
            cfg.prediction.sigma0,
            "must be > 0 (the prediction cost divides by it)",
        );
    }
    let ic = &cfg.interaction;
    for (field, value) in [
        ("interaction.alpha_max", ic.alpha_max),
        ("interaction.closing_gain", ic.closing_gain),
        ("interaction.radius", ic.radius),
    ] {
        if !(value.is_finite() && value >= 0.0) {
            return bad(field.into(), value, "must be finite and >= 0");
        }
    }
    for (field, value) in [
        ("interaction.r0", ic.r0),
        ("interaction.uncertainty_r0", ic.uncertainty_r0),
    ] {
        if !(value.is_finite() && value.abs() <= 1e3) {
            return bad(field.into(), value, "must be finite, within ±1000 m");
        }
    }
    for (field, value) in [
        ("interaction.sigma_r", ic.sigma_r),
        ("interaction.uncertainty_sigma_r", ic.uncertainty_sigma_r),
    ] {
        if !(value.is_finite() && value >= 1e-6) {
            return bad(
                field.into(),
                value,
                "must be finite and >= 1e-6 (the ramp divides by it)",
            );
        }
    }
    if !(ic.longitudinal_share.is_finite() && (0.0..=1.0).contains(&ic.longitudinal_share)) {
        return bad(
            "interaction.longitudinal_share".into(),
            ic.longitudinal_share,
            "must be in [0, 1]",
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::{ConfigError, PlannerConfig};

    fn field_of(c: &PlannerConfig) -> String {
        match c.validate("t") {
            Err(ConfigError::Invalid { field, .. }) => field,
            other => panic!("expected a refusal, got {other:?}"),
        }
    }

    #[test]
    fn the_known_divisors_and_every_section_are_named() {
        let mut c = PlannerConfig::default();
        c.interaction.sigma_r = 0.0;
        assert_eq!(field_of(&c), "interaction.sigma_r");
        let mut c = PlannerConfig::default();
        c.prediction.sigma0 = 0.0;
        assert_eq!(field_of(&c), "prediction.sigma0");
        let mut c = PlannerConfig::default();
        c.interaction.uncertainty_sigma_r = f64::NAN;
        assert_eq!(field_of(&c), "interaction.uncertainty_sigma_r");
        let mut c = PlannerConfig::default();
        c.regulation.rho = 1.5;
        assert_eq!(field_of(&c), "regulation.rho");
        let mut c = PlannerConfig::default();
        c.regulation.n_d = 12;
        assert_eq!(field_of(&c), "regulation.n_d");
        let mut c = PlannerConfig::default();
        c.regulation.horizons[2] = 4.0;
        assert_eq!(field_of(&c), "regulation.horizons[2]");
        let mut c = PlannerConfig::default();
        c.momentum.lambda_j = 0.0;
        assert_eq!(field_of(&c), "momentum.lambda_j");
        let mut c = PlannerConfig::default();
        c.sampling.dt = -0.1;
        assert_eq!(field_of(&c), "sampling.dt");
        let mut c = PlannerConfig::default();
        c.sampling.dt = 1e-4;
        assert_eq!(field_of(&c), "sampling.horizon");
        let mut c = PlannerConfig::default();
        c.sampling.dt = 0.24;
        assert_eq!(field_of(&c), "sampling.horizon");
        let mut c = PlannerConfig::default();
        c.feasibility.collision_substeps = 0;
        assert_eq!(field_of(&c), "feasibility.collision_substeps");
        let mut c = PlannerConfig::for_method(crate::Method::Baseline);
        c.sampling.level = 6;
        assert_eq!(field_of(&c), "sampling.level");
        let mut c = PlannerConfig::for_method(crate::Method::Baseline);
        c.sampling.level = 5;
        c.validate("t").unwrap();
        let mut c = PlannerConfig::default();
        c.momentum.passes = 21;
        assert_eq!(field_of(&c), "momentum.passes");
        let mut c = PlannerConfig::default();
        c.interaction.longitudinal_share = -0.1;
        assert_eq!(field_of(&c), "interaction.longitudinal_share");
        // the message names it too, and Planner::new refuses it
        let mut c = PlannerConfig::default();
        c.interaction.sigma_r = 0.0;
        let e = crate::Planner::new(c, amble_device::bundled_walker()).unwrap_err();
        assert!(e.to_string().contains("`interaction.sigma_r` = 0"), "{e}");
    }
}

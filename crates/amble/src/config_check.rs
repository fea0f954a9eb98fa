//! [`PlannerConfig::validate`]: the planner-level fields, then each
//! layer's own `validate`, its error re-named with the section
//! (`regulation.rho`), the interaction and prediction divisors, and the
//! bounds on a cycle's size.

use crate::config::{ConfigError, LateralRange, MAX_THREADS, PlannerConfig};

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

/// A bad field: its dotted name, its value and what is required.
type Bad = (String, f64, &'static str);

fn bad(field: impl Into<String>, value: f64, reason: &'static str) -> Result<(), Bad> {
    Err((field.into(), value, reason))
}

impl PlannerConfig {
    /// Checks every field: the planner-level values here, then each
    /// section's own checks, the divisors and the size of a cycle
    /// (`config_check.rs`). Called by [`Planner::new`](crate::Planner::new)
    /// and by the TOML readers.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the first bad field by its dotted
    /// name.
    pub fn validate(&self, source: &str) -> Result<(), ConfigError> {
        let bad = |field: &str, value, reason| {
            Err(ConfigError::Invalid {
                path: source.to_string(),
                field: field.to_string(),
                value,
                reason,
            })
        };
        if self.threads > MAX_THREADS {
            return bad("threads", self.threads as f64, "must be at most 256");
        }
        if !(self.pace_ramp.is_finite() && (0.0..=1.0).contains(&self.pace_ramp)) {
            return bad("pace_ramp", self.pace_ramp, "must be in [0, 1]");
        }
        if let Some(b) = self.time_budget
            && !(b.is_finite() && b > 0.0 && b <= 60.0)
        {
            return bad("time_budget", b, "must be in (0, 60] s");
        }
        if !(self.surface_gamma.is_finite() && (0.0..=1.0).contains(&self.surface_gamma)) {
            return bad("surface_gamma", self.surface_gamma, "must be in [0, 1]");
        }
        for (field, value) in [
            ("cost.jerk_long", self.cost.jerk_long),
            ("cost.jerk_lat", self.cost.jerk_lat),
            ("cost.velocity_offset", self.cost.velocity_offset),
            (
                "cost.distance_to_reference",
                self.cost.distance_to_reference,
            ),
            ("cost.prediction", self.cost.prediction),
            ("prediction.sigma0", self.prediction.sigma0),
            ("prediction.sigma_rate", self.prediction.sigma_rate),
            ("prediction.radius", self.prediction.radius),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return bad(field, value, "must be finite and >= 0");
            }
        }
        let share = self.task.stop_decel_share;
        if !(share.is_finite() && share > 0.0 && share <= 1.0) {
            return bad("task.stop_decel_share", share, "must be in (0, 1]");
        }
        if let LateralRange::Fixed { min, max } = self.lateral
            && !(min.is_finite() && max.is_finite() && min < max)
        {
            return bad("lateral.min", min, "need finite min < max");
        }
        sections(self, source)
    }
}

/// Every section's checks (see the [module docs](self)), in the order a
/// file is read: the grid, the layers' own checks, the size of a cycle,
/// the divisors.
///
/// # Errors
/// [`ConfigError::Invalid`] naming the first bad field by its dotted name.
fn sections(cfg: &PlannerConfig, source: &str) -> Result<(), ConfigError> {
    grid(cfg)
        .and_then(|()| feasibility_and_regulation(cfg))
        .and_then(|()| momentum(cfg))
        .and_then(|()| size(cfg))
        .and_then(|()| divisors(cfg))
        .map_err(|(field, value, reason)| ConfigError::Invalid {
            path: source.to_string(),
            field,
            value,
            reason,
        })
}

/// `sampling`: its own checks, and a horizon of at most [`MAX_STEPS`]
/// whole steps.
fn grid(cfg: &PlannerConfig) -> Result<(), Bad> {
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
            "sampling.horizon",
            cfg.sampling.horizon,
            "at most 2000 steps of sampling.dt",
        );
    }
    if (steps - steps.round()).abs() > 1e-6 * steps.max(1.0) {
        return bad(
            "sampling.horizon",
            cfg.sampling.horizon,
            "must be a whole number of sampling.dt steps (the grid would round it)",
        );
    }
    Ok(())
}

/// `feasibility` and `regulation`: their own checks, and the regulation's
/// horizons within the sampling horizon.
fn feasibility_and_regulation(cfg: &PlannerConfig) -> Result<(), Bad> {
    if let Err(e) = cfg.feasibility.validate() {
        return match e {
            amble_feasibility::Error::InvalidConfig {
                name,
                value,
                expected,
            } => bad(format!("feasibility.{name}"), value, expected),
            _ => bad("feasibility", f64::NAN, "invalid"),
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
            _ => bad("regulation", f64::NAN, "invalid"),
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
    Ok(())
}

/// `momentum`: its own checks, and at most [`MAX_PASSES`] passes and
/// [`MAX_POLISH_ITER`] polish iterations.
fn momentum(cfg: &PlannerConfig) -> Result<(), Bad> {
    if let Err(e) = cfg.momentum.validate() {
        return match e {
            amble_momentum::Error::InvalidParameter {
                name,
                value,
                expected,
            } => bad(format!("momentum.{name}"), value, expected),
            _ => bad("momentum", f64::NAN, "invalid"),
        };
    }
    for (field, value) in [
        ("momentum.passes", cfg.momentum.passes),
        ("momentum.polish_passes", cfg.momentum.polish_passes),
    ] {
        if value > MAX_PASSES {
            return bad(field, value as f64, "must be at most 20");
        }
    }
    if cfg.momentum.polish_max_iter > MAX_POLISH_ITER {
        return bad(
            "momentum.polish_max_iter",
            f64::from(cfg.momentum.polish_max_iter),
            "must be at most 10000",
        );
    }
    Ok(())
}

/// At most [`MAX_CANDIDATES`] candidates a cycle.
fn size(cfg: &PlannerConfig) -> Result<(), Bad> {
    let candidates = cfg.max_candidates();
    if candidates > MAX_CANDIDATES {
        let field = if cfg.method.regulates() {
            "regulation.n_s"
        } else {
            "sampling.level"
        };
        return bad(
            field,
            candidates as f64,
            "a cycle of more than 100 000 candidates (the value is the count)",
        );
    }
    Ok(())
}

/// The prediction's and the interaction's divisors and ranges.
fn divisors(cfg: &PlannerConfig) -> Result<(), Bad> {
    if !(cfg.prediction.sigma0.is_finite() && cfg.prediction.sigma0 > 0.0) {
        return bad(
            "prediction.sigma0",
            cfg.prediction.sigma0,
            "must be > 0 (the prediction cost divides by it)",
        );
    }
    if let Err(e) = cfg.interaction.validate() {
        return match e {
            amble_momentum::Error::InvalidParameter {
                name,
                value,
                expected,
            } => bad(format!("interaction.{name}"), value, expected),
            _ => bad("interaction", f64::NAN, "invalid"),
        };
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

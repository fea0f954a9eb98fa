//! The planner configuration as a TOML file a person can read: every field
//! of [`PlannerConfig`] with its unit and meaning as a comment
//! ([`documented_toml`]; `cargo xtask config --defaults` prints the
//! defaults, `configs/default.toml` is its output).

use std::fmt::Write as _;

use crate::config::PlannerConfig;

/// Each field's dotted name and its unit and meaning, in the order of the
/// structs. A test checks that every field of the serialised configuration
/// is here and every entry here is a field.
pub const FIELD_DOCS: &[(&str, &str)] = &[
    // top level
    (
        "method",
        "which planner runs: \"baseline\" (the peer, Frenetix), \"proposed\" (endpoint regulation + momentum-aware refinement), \"regulation_only\", \"momentum_only\" (ablations)",
    ),
    (
        "lateral",
        "lateral range of the baseline's terminal grid: \"auto\" (vehicles [-3, 3] m, walkers the corridor), \"corridor\", or { fixed = { min = m, max = m } }",
    ),
    (
        "surface_gamma",
        "1; slow-down on irregular surface, v_des(beta) = v_nom (1 - gamma beta), in [0, 1]",
    ),
    (
        "surface_at_start",
        "bool; the proposed method's pace cue reads beta at the cycle's start for the whole horizon (true) or at each sample's own s (false, the paper's beta(s(t)))",
    ),
    (
        "pace_ramp",
        "share of a_max in [0, 1]; below its pace the proposed method's pace cue aims at a start-up ramp rising at min(pace_ramp a_max, regulation.comfort_accel) with a 1 s onset; 0 = off",
    ),
    (
        "pace_ramp_continue",
        "bool; the proposed method's start-up ramp starts at the start state's own acceleration (true) or restarts its onset from zero acceleration every cycle (false)",
    ),
    (
        "polish",
        "bool; polish the proposed method's winner with the constrained QP",
    ),
    (
        "feasibility_mode",
        "\"all\": check every candidate, each reason counted (the experiments); \"cheapest_first\": check in cost order until the first feasible one (same plan, fewer checks; for a device)",
    ),
    (
        "threads",
        "count; threads for the per-candidate work: 1 = the caller's thread, N > 1 a pool of N, 0 = one per core (at most 256); the plan does not depend on it",
    ),
    // sampling
    ("sampling.dt", "s; step of the common time grid (> 0)"),
    (
        "sampling.horizon",
        "s; planning horizon H (a whole number N = H/dt of steps, 1 to 2000)",
    ),
    ("sampling.t_min", "s; shortest terminal time (<= horizon)"),
    (
        "sampling.t_step",
        "s; step between terminal times (> 0); unset: the peer's level-dependent step floor(1/((level+1) dt)) dt",
    ),
    (
        "sampling.level",
        "count; density level, the peer's numbering: 0, 1, 2, 3, 4 -> 48, 180, 800, 3564, 12716 baseline candidates (<= 8, and at most 100 000 candidates: level 5)",
    ),
    (
        "sampling.d_min",
        "m; lowest terminal lateral offset of the baseline grid (vehicles; a walker uses the corridor)",
    ),
    (
        "sampling.d_max",
        "m; highest terminal lateral offset (>= d_min)",
    ),
    (
        "sampling.low_speed_threshold",
        "m/s; below this speed the lateral motion is d(s) (low-speed form), >= 0",
    ),
    // feasibility
    (
        "feasibility.safety_margin",
        "m; margin around the footprint and inside the corridor bounds (>= 0)",
    ),
    (
        "feasibility.peer_compat",
        "bool; reproduce the peer's checks exactly (acceleration, curvature, yaw rate, curvature rate, collision) for the fidelity table",
    ),
    (
        "feasibility.count_all_reasons",
        "bool; evaluate every check so each failed reason is counted (false: stop a candidate at its first failure)",
    ),
    (
        "feasibility.collision_substeps",
        "count; collision checks per grid interval dt, poses interpolated (1..=64)",
    ),
    (
        "feasibility.pivot_speed",
        "m/s; below it a device that turns on the spot is held to its yaw-rate limit only, not to curvature and curvature rate (>= 0; 0 = off; vehicles always held)",
    ),
    (
        "feasibility.checks.velocity",
        "bool; check the speed limit v_max",
    ),
    (
        "feasibility.checks.acceleration",
        "bool; check the acceleration and braking limits",
    ),
    ("feasibility.checks.jerk", "bool; check the jerk limit"),
    (
        "feasibility.checks.curvature",
        "bool; check the curvature limit",
    ),
    (
        "feasibility.checks.yaw_rate",
        "bool; check the yaw-rate limit",
    ),
    (
        "feasibility.checks.curvature_rate",
        "bool; check the curvature-rate limit",
    ),
    (
        "feasibility.checks.lateral_acceleration",
        "bool; check the lateral-acceleration limit",
    ),
    (
        "feasibility.checks.collision",
        "bool; check collisions with obstacles and the corridor",
    ),
    // cost
    (
        "cost.jerk_long",
        "weight (>= 0) of the squared longitudinal jerk integral, the peer's cost",
    ),
    (
        "cost.jerk_lat",
        "weight (>= 0) of the squared lateral jerk integral",
    ),
    (
        "cost.velocity_offset",
        "weight (>= 0) of the offset from the desired speed over the plan's second half and at its end",
    ),
    (
        "cost.distance_to_reference",
        "weight (>= 0) of the mean |d| from the reference path (the end counted 5 times)",
    ),
    (
        "cost.prediction",
        "weight (>= 0) of the collision-probability proxy against predicted agents",
    ),
    // prediction
    (
        "prediction.sigma0",
        "m; position uncertainty of a prediction at t0 (> 0: the prediction cost divides by it)",
    ),
    (
        "prediction.sigma_rate",
        "m/s; growth of that uncertainty along the horizon (>= 0)",
    ),
    (
        "prediction.radius",
        "m; agents farther than this from the device are left out of the prediction cost (>= 0)",
    ),
    // regulation
    (
        "regulation.rho",
        "1; blend of the nominal motion into the reference terminal state, xi_ref = (1 - rho) xi_prev + rho xi_nom, in [0, 1]",
    ),
    (
        "regulation.comfort_accel",
        "m/s^2; largest comfort acceleration of the nominal speed change (> 0)",
    ),
    (
        "regulation.comfort_share",
        "1; share of the device's a_max in the comfort acceleration, in (0, 1]",
    ),
    (
        "regulation.share_s",
        "1; share of the reachable half-range of s(T) used as the longitudinal semi-axis, in (0, 1]",
    ),
    (
        "regulation.share_d",
        "1; share of the free corridor half-width used as the lateral semi-axis, in (0, 1]",
    ),
    (
        "regulation.delta0_s",
        "m; largest longitudinal gap between lattice neighbours (> 0)",
    ),
    (
        "regulation.delta0_d",
        "m; largest lateral gap between lattice neighbours (> 0)",
    ),
    (
        "regulation.n_s",
        "count; lattice points along s per horizon (odd; horizons x n_s x n_d at most 100 000)",
    ),
    (
        "regulation.n_d",
        "count; lattice points along d per horizon (odd)",
    ),
    (
        "regulation.horizons",
        "s; terminal times T of the regulated cluster (each > 0 and <= sampling.horizon)",
    ),
    (
        "regulation.lambda_ep",
        "weight (>= 0) of the regulation energy R_ep in the ablation's cost",
    ),
    (
        "regulation.w_ep",
        "s/m, s^2/m, s/m, s^2/m; diagonal of W_ep over eta = [s_d, s_dd, d_d, d_dd] (each >= 0)",
    ),
    (
        "regulation.clip_to_corridor",
        "bool; drop lattice points outside the corridor narrowed by the device half-width and the margin",
    ),
    (
        "regulation.lateral_origin",
        "origin of the fixed lateral grid: \"auto\" (vehicles the reference, walkers the corridor centre), \"corridor_centre\", \"reference\"",
    ),
    // momentum
    (
        "momentum.kinetic",
        "1 (x mass); w_kin, kinetic energy of the velocity relative to the previous plan (>= 0)",
    ),
    (
        "momentum.k_v",
        "1/s (x mass); kappa_v, curvature of the pace potential; 0 = off (>= 0)",
    ),
    (
        "momentum.f_bar_s",
        "m/s^2 (x mass); bound of the pace cue; inf = purely quadratic (>= 0)",
    ),
    (
        "momentum.k_d",
        "1/s^2 (x mass); kappa_d, curvature of the corridor potential; 0 = off (>= 0)",
    ),
    (
        "momentum.f_bar_d",
        "m/s^2 (x mass); bound of the corridor cue; inf = purely quadratic (>= 0)",
    ),
    (
        "momentum.interaction",
        "1 (x mass); w_int, weight of the interaction work -w_int m F_int . v (>= 0)",
    ),
    (
        "momentum.lambda_s",
        "s^2 (x mass); momentum-change suppression on |a|^2 (>= 0)",
    ),
    (
        "momentum.lambda_j",
        "s^4 (x mass); jerk regulariser on |u|^2 (> 0: keeps the Hessian positive definite)",
    ),
    (
        "momentum.jerk_continuity",
        "s^4 per kg (as lambda_j); jerk continuity across replans, dt w_c m |u_0 - u_0,prev|^2 with the previous plan's jerk at t0 (the boundary jerk jump); 0 = off",
    ),
    (
        "momentum.lambda_u",
        "1/s^2 (x mass); robustness weight on sigma^2(t) (1 + c_u s_d^2) (>= 0)",
    ),
    (
        "momentum.c_u",
        "s^2/m^2; speed amplification of the uncertainty (>= 0)",
    ),
    (
        "momentum.w_track",
        "1/s^2 (x mass); pull toward the sampled polynomial (>= 0)",
    ),
    (
        "momentum.lambda_ep",
        "s (x mass); endpoint-regulation weight on R_ep (>= 0)",
    ),
    (
        "momentum.w_ep",
        "1, s, 1, s; diagonal of W_ep over eta = [s_d, s_dd, d_d, d_dd] (each >= 0)",
    ),
    (
        "momentum.w_terminal",
        "1/s (x mass); terminal position target (>= 0)",
    ),
    (
        "momentum.w_eta",
        "s, s^3 (x mass); terminal velocity and acceleration target (>= 0)",
    ),
    (
        "momentum.passes",
        "count; passes of the batched refinement, each relinearised at the previous iterate (1..=20)",
    ),
    (
        "momentum.relinearise_best",
        "count; only this many lowest-J candidates get the later passes; 0 = all",
    ),
    (
        "momentum.refine_best",
        "count; only this many candidates, lowest J as sampled, are refined at all; 0 = all",
    ),
    (
        "momentum.polish_passes",
        "count; QP solves of the polish (1..=20)",
    ),
    (
        "momentum.polish_max_iter",
        "count; iteration cap of each polish QP (1..=10000)",
    ),
    (
        "momentum.low_speed_lateral",
        "lateral handling of low-speed d(s) batches: \"refine_time\" (refine d(t)) or \"keep_path\" (keep d(s), refine s(t))",
    ),
    // interaction
    (
        "interaction.alpha_max",
        "m/s^2; bound of the interaction force's specific magnitude (>= 0)",
    ),
    (
        "interaction.r0",
        "m; gap at which the force is half its bound",
    ),
    (
        "interaction.sigma_r",
        "m; width of the force's logistic ramp (> 0: divides the gap)",
    ),
    (
        "interaction.closing_gain",
        "s/m; gain c of the closing speed on the force (>= 0)",
    ),
    (
        "interaction.radius",
        "m; obstacles farther than this are ignored by the force (>= 0)",
    ),
    (
        "interaction.uncertainty_r0",
        "m; gap at which an agent's prediction uncertainty counts half in sigma^2(t)",
    ),
    (
        "interaction.uncertainty_sigma_r",
        "m; width of that logistic ramp (> 0: divides the gap)",
    ),
    (
        "interaction.longitudinal_share",
        "1; share of the force's longitudinal component that acts, in [0, 1] (0: it only steers)",
    ),
    // task
    (
        "task.desired_speed",
        "desired-speed rule: \"pace\" (the device's pace, timed into the goal's window) or \"peer\" (Frenetix's rule)",
    ),
    (
        "task.stop_decel_share",
        "1; share of the braking limit used to stop at a destination or before the route's end, in (0, 1]",
    ),
    (
        "task.stop_candidates",
        "bool; add stopping candidates to the baseline's grid while a stop is within reach",
    ),
];

/// Fields whose default is unset (an `Option` at `None`): written as a
/// commented-out line, so the file still lists them.
const UNSET_BY_DEFAULT: &[(&str, &str)] = &[("sampling.t_step", "0.3")];

/// The documentation of one dotted field, if it has one.
#[must_use]
pub fn field_doc(field: &str) -> Option<&'static str> {
    FIELD_DOCS
        .iter()
        .find(|(name, _)| *name == field)
        .map(|(_, doc)| *doc)
}

/// Every leaf of a TOML table as `(dotted name, value)`, arrays of
/// numbers and inline tables (the `lateral` variants) as one leaf.
#[must_use]
pub fn leaves(table: &toml::Table) -> Vec<(String, toml::Value)> {
    fn walk(prefix: &str, table: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
        for (key, value) in table {
            let name = if prefix.is_empty() {
                key.clone()
            } else {
                format!("{prefix}.{key}")
            };
            match value {
                toml::Value::Table(t) if field_doc(&name).is_none() => walk(&name, t, out),
                v => out.push((name, v.clone())),
            }
        }
    }
    let mut out = Vec::new();
    walk("", table, &mut out);
    out
}

/// `config` as TOML with every field's unit and meaning in a comment above
/// it, in the order of [`FIELD_DOCS`]; a field at an unset default is a
/// commented-out line. [`PlannerConfig::from_toml_str`] reads it back to
/// `config`.
///
/// # Panics
/// Never for a [`PlannerConfig`] (every field serialises; a test checks
/// every field is documented).
#[must_use]
pub fn documented_toml(config: &PlannerConfig) -> String {
    let table = toml::Table::try_from(config).expect("a PlannerConfig serialises to TOML");
    let values: std::collections::HashMap<String, toml::Value> =
        leaves(&table).into_iter().collect();
    let mut out = String::new();
    out.push_str(
        "# Amble planner configuration: every field of amble::PlannerConfig, its unit\n\
         # and meaning. Generated by `cargo xtask config --defaults`; read with\n\
         # `--config FILE` or PlannerConfig::from_file. Any field may be left out\n\
         # (it takes its default); an unknown field is an error.\n",
    );
    let mut section = "";
    for (name, doc) in FIELD_DOCS {
        let (sec, key) = name.rsplit_once('.').unwrap_or(("", name));
        if sec != section {
            section = sec;
            let _ = write!(out, "\n[{sec}]\n");
        } else {
            out.push('\n');
        }
        wrap_comment(&mut out, doc);
        match values.get(*name) {
            Some(v) => {
                let _ = writeln!(out, "{key} = {v}");
            }
            None => {
                let example = UNSET_BY_DEFAULT
                    .iter()
                    .find(|(n, _)| n == name)
                    .map_or("…", |(_, e)| e);
                let _ = writeln!(out, "# {key} = {example}   (unset by default)");
            }
        }
    }
    out
}

/// `doc` as `# ` comment lines of at most 78 characters (a word longer
/// than a line stays whole).
fn wrap_comment(out: &mut String, doc: &str) {
    const WIDTH: usize = 78;
    let mut line = String::from("#");
    for word in doc.split_whitespace() {
        if line.len() > 1 && line.chars().count() + 1 + word.chars().count() > WIDTH {
            out.push_str(&line);
            out.push('\n');
            line = String::from("#");
        }
        line.push(' ');
        line.push_str(word);
    }
    out.push_str(&line);
    out.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_is_documented_and_every_doc_is_a_field() {
        let table = toml::Table::try_from(PlannerConfig::default()).unwrap();
        let leaves = leaves(&table);
        for (name, _) in &leaves {
            assert!(
                field_doc(name).is_some(),
                "`{name}` has no entry in FIELD_DOCS"
            );
        }
        for (name, _) in FIELD_DOCS {
            let present = leaves.iter().any(|(n, _)| n == name);
            let unset = UNSET_BY_DEFAULT.iter().any(|(n, _)| n == name);
            assert!(present || unset, "FIELD_DOCS has `{name}`, not a field");
        }
    }

    #[test]
    fn documented_toml_reads_back_to_the_same_configuration() {
        let mut c = PlannerConfig::for_method(crate::Method::Baseline);
        c.sampling.t_step = Some(0.2);
        c.regulation.rho = 0.25;
        c.lateral = crate::LateralRange::Fixed {
            min: -1.0,
            max: 2.0,
        };
        let text = documented_toml(&c);
        assert_eq!(PlannerConfig::from_toml_str(&text, "x").unwrap(), c);
        let text = documented_toml(&PlannerConfig::default());
        assert!(text.contains("# t_step = 0.3   (unset by default)"));
        assert!(
            text.lines()
                .all(|l| !l.starts_with('#') || l.chars().count() <= 78)
        );
        assert_eq!(
            PlannerConfig::from_toml_str(&text, "x").unwrap(),
            PlannerConfig::default()
        );
    }
}

//! The planner configuration a person reads (issue 14): the committed
//! `configs/default.toml` is what `cargo xtask config --defaults` prints and
//! reads back to `PlannerConfig::default()`; and a property test over
//! perturbed configurations: each is either refused naming a field, or
//! plans on a small world with no NaN anywhere in the plan.

use amble::config_doc::{documented_toml, field_doc, leaves};
use amble::world::{Pose, TrackedAgent, WorldBuilder};
use amble::{ConfigError, Measurement, Method, Planner, PlannerConfig, Session};
use amble_tests::fuzz_targets::check_plan;
use proptest::prelude::*;

use crate::common::root;

#[test]
fn committed_default_toml_is_the_generators_output_and_reads_back_to_the_defaults() {
    let path = root().join("configs/default.toml");
    let committed = std::fs::read_to_string(&path).expect("configs/default.toml");
    assert!(
        committed == documented_toml(&PlannerConfig::default()),
        "configs/default.toml is stale: run `cargo xtask config --defaults --out configs/default.toml`"
    );
    let parsed = PlannerConfig::from_file(&path).expect("configs/default.toml parses");
    assert_eq!(parsed, PlannerConfig::default());
    // every field is in it, each with a comment above it
    let table = toml::Table::try_from(PlannerConfig::default()).unwrap();
    let lines: Vec<&str> = committed.lines().collect();
    for (name, _) in leaves(&table) {
        let key = name.rsplit('.').next().unwrap_or(&name);
        let at = lines
            .iter()
            .position(|l| l.starts_with(&format!("{key} = ")))
            .unwrap_or_else(|| panic!("`{name}` missing from configs/default.toml"));
        assert!(lines[at - 1].starts_with('#'), "`{name}` has no comment");
    }
}

/// A small walkway with a bollard and a pedestrian coming the other way.
fn small_world() -> amble::world::World {
    WorldBuilder::new(vec![[0.0, 0.0], [12.0, 0.0], [20.0, 3.0]])
        .constant_widths(1.2, 1.2)
        .static_circle("bollard", [5.0, 0.5], 0.15)
        .static_box(
            "bench",
            Pose {
                x: 9.0,
                y: -1.0,
                theta: 0.0,
            },
            1.2,
            0.4,
        )
        .agent(
            TrackedAgent::constant_velocity([8.0, -0.3], [-0.8, 0.0], 0.3)
                .with_covariance([[0.02, 0.0], [0.0, 0.02]]),
        )
        .build()
        .expect("small world")
}

/// One perturbation of a leaf of the configuration's TOML.
fn perturb(value: &toml::Value, kind: u8, scale: f64, index: usize) -> toml::Value {
    use toml::Value as V;
    match value {
        V::Float(x) => V::Float(match kind % 8 {
            0 => 0.0,
            1 => -x,
            2 => x * scale,
            3 => f64::NAN,
            4 => f64::INFINITY,
            5 => 1e-9,
            6 => 1e9,
            _ => x + scale,
        }),
        V::Integer(n) => V::Integer(match kind % 6 {
            0 => 0,
            1 => -1,
            2 => n + 1,
            3 => n + 2,
            4 => 2 * n,
            _ => 1_000_000,
        }),
        V::Boolean(b) => V::Boolean(!b),
        V::Array(items) if !items.is_empty() => {
            let mut items = items.clone();
            let i = index % items.len();
            items[i] = perturb(&items[i], kind, scale, index);
            V::Array(items)
        }
        other => other.clone(),
    }
}

/// Sets the dotted leaf `name` of `table` to `value`.
fn set(table: &mut toml::Table, name: &str, value: toml::Value) {
    let mut parts: Vec<&str> = name.split('.').collect();
    let last = parts.pop().expect("a name");
    let mut t = table;
    for p in parts {
        t = t
            .get_mut(p)
            .and_then(toml::Value::as_table_mut)
            .expect("a section");
    }
    t.insert(last.to_string(), value);
}

/// Whether a refusal names a field the configuration has.
fn names_a_field(e: &ConfigError, perturbed: &[String]) -> bool {
    match e {
        ConfigError::Invalid { field, .. } => {
            let base = field.split('[').next().unwrap_or(field);
            field_doc(base).is_some()
        }
        // toml's message for a value of the wrong type names the key
        ConfigError::Parse { message, .. } => perturbed.iter().any(|name| {
            let key = name.rsplit('.').next().unwrap_or(name);
            message.contains(key)
        }),
        _ => false,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Random perturbations of one to three fields (0, negated, scaled,
    /// NaN, ∞, 1e-9, 1e9, shifted; integers 0, −1, +1, +2, doubled, 10⁶;
    /// booleans flipped), for each method: the configuration is refused
    /// naming a field, or the planner builds and three cycles of a
    /// session on a small world give plans without a NaN (emergency stops
    /// within the brake limit).
    #[test]
    fn perturbed_configurations_are_refused_by_name_or_plan_without_nan(
        method in 0usize..4,
        edits in proptest::collection::vec((any::<prop::sample::Index>(), 0u8..48, 0.0f64..3.0, 0usize..8), 1..=3),
    ) {
        let base = PlannerConfig::for_method(Method::ALL[method]);
        let mut table = toml::Table::try_from(&base).unwrap();
        let all = leaves(&table);
        let mut perturbed = Vec::new();
        for (pick, kind, scale, index) in &edits {
            let (name, value) = &all[pick.index(all.len())];
            if name == "method" || name == "threads" {
                continue; // the method is chosen above; threads only spawn
            }
            set(&mut table, name, perturb(value, *kind, *scale, *index));
            perturbed.push(name.clone());
        }
        let text = toml::to_string(&table).unwrap();
        let cfg = match PlannerConfig::from_toml_str(&text, "perturbed") {
            Ok(cfg) => cfg,
            Err(e) => {
                prop_assert!(names_a_field(&e, &perturbed), "{perturbed:?}: {e}");
                return Ok(());
            }
        };
        let planner = Planner::new(cfg, amble::device::bundled_walker());
        let planner = match planner {
            Ok(p) => p,
            Err(e) => return Err(TestCaseError::fail(format!(
                "{perturbed:?}: validate() passed but Planner::new refused: {e}"))),
        };
        let world = small_world();
        let mut session = Session::new(planner);
        let mut m = Measurement { t: 0.0, x: 1.0, y: 0.2, heading: 0.05, speed: 0.6, accel: 0.0 };
        for _ in 0..3 {
            let report = session.cycle(&m, &world).map_err(|e| TestCaseError::fail(format!("{perturbed:?}: {e}")))?;
            let plan = report.plan.clone();
            let state = amble::PlanningState {
                t: m.t,
                cartesian: report.start.cartesian(),
                frenet: Some(report.start),
                desired_speed: 1.0,
                stop_at: None,
                goal: None,
            };
            check_plan(session.planner(), &state, &plan);
            let next = plan.sample_at(m.t + 0.1).expect("a plan");
            m = Measurement { t: m.t + 0.1, x: next.x, y: next.y, heading: next.theta, speed: next.v, accel: next.a };
        }
    }
}

//! Whole closed-loop runs: the baseline reaches the goal on every bundled
//! walkway, a run writes the METRICS.md contract and two parseable logs,
//! every method runs without NaN, and runs are deterministic.

use amble::Method;
use amble_eval::{RunResult, SimConfig, StopReason};
use serde_json::Value;

use crate::common::{at, key_paths, remove, run, scenario, temp_dir, walkways};

/// The "File shape" block of `../shared/spec/METRICS.md`, verbatim: every
/// key path in it is a contract (keys may be added, never renamed or
/// dropped).
const METRICS_SHAPE: &str = r#"{
  "scenario": "ZAM_Tjunction-1_42_T-1",
  "method": "proposed",
  "device": "walker",
  "config_hash": "…",
  "outcome": {"goal_reached": true, "collision": false, "steps": 60, "time_s": 6.0, "emergency_cycles": 0,
              "min_clearance": 0.4, "mean_speed": 1.0},
  "jerk_long": {"median": 0.0, "iqr": 0.0, "p95": 0.0, "max_abs": 0.0},
  "jerk_lat":  {"median": 0.0, "iqr": 0.0, "p95": 0.0, "max_abs": 0.0},
  "accel_peak": 0.0, "accel_long_peak": 0.0, "accel_lat_peak": 0.0,
  "velocity_roughness": 0.0,
  "boundary_jump": {"accel_jump_mean": 0.0, "jerk_jump_mean": 0.0, "jerk_jump_max": 0.0},
  "plan_consistency": {"position_gap_mean": 0.0, "terminal_d_jump_mean": 0.0, "side_flips": 0},
  "endpoint_nn": {"mean": 0.0, "std": 0.0, "min": 0.0, "max": 0.0, "cv": 0.0},
  "feasibility": {"candidates": 0, "feasible_ratio": 0.0,
    "infeasible_rate": {"velocity": 0.0, "acceleration": 0.0, "jerk": 0.0, "curvature": 0.0,
                        "yaw_rate": 0.0, "curvature_rate": 0.0, "lateral_acceleration": 0.0,
                        "collision": 0.0}},
  "timing": {"threads": 1, "cycle_ms_median": 0.0, "cycle_ms_p95": 0.0,
             "candidates_median": 0, "candidates_per_s": 0.0}
}"#;

/// The JSON kind of a value, for comparing a file with the contract.
fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "bool",
        Value::Number(_) => "number",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    }
}

/// Every key path of the contract exists in `metrics` with the same kind,
/// and every number is finite (serde_json writes NaN as `null`).
fn assert_metrics_contract(metrics: &Value, what: &str) {
    let shape: Value = serde_json::from_str(METRICS_SHAPE).expect("contract parses");
    let contract = key_paths(&shape);
    assert_eq!(contract.len(), 49, "key paths of the METRICS.md shape");
    for (path, example) in &contract {
        let got =
            at(metrics, path).unwrap_or_else(|| panic!("{what}: metrics.json lacks `{path}`"));
        assert_eq!(kind(got), kind(example), "{what}: `{path}` = {got}");
        if let Some(x) = got.as_f64() {
            assert!(x.is_finite(), "{what}: `{path}` = {x}");
        }
    }
    // keys added beside the contract (allowed by METRICS.md) are not
    // checked here
}

fn metrics_value(r: &RunResult) -> Value {
    serde_json::to_value(&r.metrics).expect("metrics serialise")
}

fn assert_finite_states(r: &RunResult, what: &str) {
    for e in &r.executed {
        let p = &e.point;
        let fields = [
            ("t", p.t),
            ("s", p.s),
            ("s_d", p.s_d),
            ("s_dd", p.s_dd),
            ("s_ddd", p.s_ddd),
            ("d", p.d),
            ("d_d", p.d_d),
            ("d_dd", p.d_dd),
            ("d_ddd", p.d_ddd),
            ("d_p", p.d_p),
            ("d_pp", p.d_pp),
            ("x", p.x),
            ("y", p.y),
            ("theta", p.theta),
            ("kappa", p.kappa),
            ("v", p.v),
            ("a", p.a),
        ];
        for (name, v) in fields {
            assert!(v.is_finite(), "{what}: step {} {name} = {v}", e.step);
        }
        assert!(!e.clearance.is_nan(), "{what}: step {} clearance", e.step);
    }
}

#[test]
fn baseline_reaches_the_goal_on_every_walkway() {
    let files = walkways();
    assert!(files.len() >= 3);
    for path in files {
        let sc = amble::scenario::load(&path).expect("walkway loads");
        let r = run(&sc, Method::Baseline, &SimConfig::default());
        let o = &r.metrics.outcome;
        assert_eq!(r.stop, StopReason::Goal, "{}: {o:?}", sc.name);
        assert!(o.goal_reached && !o.collision, "{}: {o:?}", sc.name);
        assert!(o.min_clearance > 0.0, "{}: {o:?}", sc.name);
        assert_finite_states(&r, &sc.name);
    }
}

#[test]
fn a_run_writes_the_metrics_contract_and_parseable_logs() {
    let sc = scenario("walkway/corridor_pedestrians.toml");
    let sim = SimConfig {
        max_steps: Some(30),
        ..SimConfig::default()
    };
    let r = run(&sc, Method::Baseline, &sim);
    let dir = temp_dir("contract");
    r.write(&dir).expect("write result files");

    let text = std::fs::read_to_string(dir.join("metrics.json")).expect("metrics.json");
    let metrics: Value = serde_json::from_str(&text).expect("metrics.json parses");
    assert_metrics_contract(&metrics, "baseline");
    assert_eq!(metrics["scenario"], "corridor_pedestrians");
    assert_eq!(metrics["method"], "baseline");
    assert_eq!(metrics["outcome"]["steps"], 30);

    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).expect("trajectory.csv");
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    for col in ["step", "t", "x", "y", "v", "a", "s", "d", "s_ddd", "d_ddd"] {
        assert!(header.contains(&col), "trajectory.csv lacks column `{col}`");
    }
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .map(|c| {
                    c.parse::<f64>()
                        .unwrap_or_else(|e| panic!("`{c}` in `{l}`: {e}"))
                })
                .collect()
        })
        .collect();
    assert_eq!(rows.len(), r.executed.len());
    assert_eq!(rows.len(), 31);
    for row in &rows {
        assert_eq!(row.len(), header.len());
        assert!(row.iter().all(|v| v.is_finite()));
    }

    let jsonl = std::fs::read_to_string(dir.join("cycles.jsonl")).expect("cycles.jsonl");
    let cycles: Vec<Value> = jsonl
        .lines()
        .map(|l| serde_json::from_str(l).expect("cycle line parses"))
        .collect();
    assert_eq!(cycles.len(), r.cycles.len());
    assert!(!cycles.is_empty());
    for c in &cycles {
        for key in [
            "step",
            "t",
            "candidates",
            "feasible",
            "infeasible",
            "endpoints",
            "params",
        ] {
            assert!(c.get(key).is_some(), "cycle lacks `{key}`: {c}");
        }
        let n = c["candidates"].as_u64().expect("candidates");
        assert_eq!(c["endpoints"].as_array().map(Vec::len), Some(n as usize));
    }
    remove(&dir);
}

#[test]
fn every_method_runs_thirty_steps_without_nan() {
    let sc = scenario("walkway/campus_walkway.toml");
    let sim = SimConfig {
        max_steps: Some(30),
        ..SimConfig::default()
    };
    for method in Method::ALL {
        let r = run(&sc, method, &sim);
        let what = method.name();
        assert_eq!(r.executed.len(), 31, "{what}");
        assert!(!r.cycles.is_empty(), "{what}");
        assert_finite_states(&r, what);
        let metrics = metrics_value(&r);
        assert_metrics_contract(&metrics, what);
        assert_eq!(metrics["method"], what);
    }
}

#[test]
fn the_same_run_twice_gives_the_same_files() {
    let sc = scenario("walkway/corridor_pedestrians.toml");
    let sim = SimConfig {
        max_steps: Some(30),
        ..SimConfig::default()
    };
    for method in [Method::Baseline, Method::Proposed] {
        let dirs = [temp_dir("det-a"), temp_dir("det-b")];
        for dir in &dirs {
            run(&sc, method, &sim).write(dir).expect("write");
        }
        let read = |name: &str| {
            dirs.clone()
                .map(|d| std::fs::read_to_string(d.join(name)).expect(name))
        };
        let [mut a, mut b] = read("metrics.json")
            .map(|t| serde_json::from_str::<Value>(&t).expect("metrics.json parses"));
        for m in [&mut a, &mut b] {
            m.as_object_mut().expect("object").remove("timing");
        }
        assert_eq!(a, b, "{}: metrics.json differs", method.name());
        let [ta, tb] = read("trajectory.csv");
        assert_eq!(ta, tb, "{}: trajectory.csv differs", method.name());
        for d in &dirs {
            remove(d);
        }
    }
}

/// `FeasibilityMode::CheapestFirst` checks a fraction of the candidates
/// but selects the same one as checking them all: the executed runs are
/// bit-identical, both methods, on a walkway and on a T-junction.
#[test]
fn checking_only_the_cheapest_selects_the_same_plans() {
    use amble::{FeasibilityMode, Planner, PlannerConfig};
    let sim = SimConfig {
        max_steps: Some(40),
        ..SimConfig::default()
    };
    for name in [
        "walkway/corridor_pedestrians.toml",
        "commonroad/ZAM_Tjunction-1_100_T-1.xml",
    ] {
        let sc = scenario(name);
        for method in [Method::Baseline, Method::Proposed] {
            let go = |mode| {
                let mut cfg = PlannerConfig::for_method(method);
                cfg.feasibility_mode = mode;
                let mut planner =
                    Planner::new(cfg, crate::common::default_device(&sc)).expect("planner");
                amble_eval::run(&sc, &mut planner, &sim, true, |_, _| {}).expect("run")
            };
            let (all, cheap) = (go(FeasibilityMode::All), go(FeasibilityMode::CheapestFirst));
            assert_eq!(
                all.executed.len(),
                cheap.executed.len(),
                "{name} {}",
                method.name()
            );
            for (a, b) in all.executed.iter().zip(&cheap.executed) {
                assert_eq!(
                    format!("{:?}", a.point),
                    format!("{:?}", b.point),
                    "{name} {} step {}",
                    method.name(),
                    a.step
                );
            }
            // and it did check fewer
            let checked = |r: &RunResult| -> usize {
                r.plans
                    .iter()
                    .map(|p| p.candidates.iter().filter(|c| c.checked).count())
                    .sum()
            };
            assert!(
                checked(&cheap) < checked(&all),
                "{name} {}: {} vs {}",
                method.name(),
                checked(&cheap),
                checked(&all)
            );
        }
    }
}

/// `PlannerConfig::threads`: the feasibility checks on a pool of 2 or 3
/// threads give the same plans as on the caller's thread, every
/// candidate's reasons included, on a T-junction with obstacles.
#[test]
fn a_thread_pool_gives_the_same_plans_as_one_thread() {
    use amble::{Planner, PlannerConfig};
    let sim = SimConfig {
        max_steps: Some(25),
        ..SimConfig::default()
    };
    let sc = scenario("commonroad/ZAM_Tjunction-1_100_T-1.xml");
    for method in [Method::Baseline, Method::Proposed] {
        let go = |threads| {
            let mut cfg = PlannerConfig::for_method(method);
            cfg.threads = threads;
            let mut planner =
                Planner::new(cfg, crate::common::default_device(&sc)).expect("planner");
            amble_eval::run(&sc, &mut planner, &sim, true, |_, _| {}).expect("run")
        };
        let one = go(1);
        assert_eq!(one.metrics.timing.threads, 1);
        let infeasible: usize = one
            .plans
            .iter()
            .flat_map(|p| &p.candidates)
            .filter(|c| !c.failed.is_empty())
            .count();
        assert!(
            infeasible > 0,
            "{}: the run must reject some candidates",
            method.name()
        );
        for threads in [2, 3] {
            let many = go(threads);
            assert_eq!(many.metrics.timing.threads, threads as u32);
            assert_eq!(
                one.plans.len(),
                many.plans.len(),
                "{} {threads}",
                method.name()
            );
            for (a, b) in one.plans.iter().zip(&many.plans) {
                assert_eq!(
                    format!("{:?}", a.candidates),
                    format!("{:?}", b.candidates),
                    "{} {threads} threads",
                    method.name()
                );
                assert_eq!(
                    format!("{:?}", a.trajectory),
                    format!("{:?}", b.trajectory),
                    "{} {threads} threads",
                    method.name()
                );
            }
        }
    }
}

#[test]
fn too_many_threads_are_refused_naming_the_field() {
    let cfg = amble::PlannerConfig {
        threads: amble::MAX_THREADS + 1,
        ..amble::PlannerConfig::default()
    };
    let err = cfg.validate("test.toml").expect_err("refused");
    assert!(err.to_string().contains("threads"), "{err}");
}

#[test]
fn the_config_hash_ignores_threads_but_not_planning_settings() {
    let one = amble::PlannerConfig::default();
    let four = amble::PlannerConfig {
        threads: 4,
        ..one.clone()
    };
    let other = amble::PlannerConfig {
        polish: !one.polish,
        ..one.clone()
    };
    assert_eq!(one.hash(), four.hash());
    assert_ne!(one.hash(), other.hash());
}

//! The golden `metrics.json` of a short baseline run (see
//! `golden/README.md` for why it exists and how to update it).

use amble::Method;
use amble_eval::SimConfig;
use serde_json::Value;

use crate::common::{root, run, scenario};

/// Relative tolerance of number comparisons.
const REL: f64 = 1e-9;
/// Absolute floor for numbers that should be 0 but carry rounding noise.
const ABS: f64 = 1e-12;

/// Keys not compared: `config_hash` hashes the whole `PlannerConfig`,
/// including the proposed method's settings, which do not change what the
/// baseline does.
const NOT_COMPARED: [&str; 1] = ["config_hash"];

/// Every difference between `got` and `want` beyond the tolerance, as
/// `path: got vs want` lines.
fn diff(path: &str, got: &Value, want: &Value, out: &mut Vec<String>) {
    match (got, want) {
        (Value::Number(g), Value::Number(w)) => {
            let (g, w) = (
                g.as_f64().unwrap_or(f64::NAN),
                w.as_f64().unwrap_or(f64::NAN),
            );
            let tol = REL * g.abs().max(w.abs()) + ABS;
            if (g - w).abs() > tol || g.is_nan() || w.is_nan() {
                out.push(format!("{path}: {g:e} vs golden {w:e}"));
            }
        }
        (Value::Object(g), Value::Object(w)) => {
            for (k, wv) in w {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                if NOT_COMPARED.contains(&p.as_str()) {
                    continue;
                }
                match g.get(k) {
                    Some(gv) => diff(&p, gv, wv, out),
                    None => out.push(format!("{p}: missing (golden {wv})")),
                }
            }
            for k in g.keys().filter(|k| !w.contains_key(*k)) {
                out.push(format!("{path}.{k}: not in the golden file"));
            }
        }
        (g, w) if g != w => out.push(format!("{path}: {g} vs golden {w}")),
        _ => {}
    }
}

#[test]
fn corridor_baseline_40_steps_matches_golden_metrics() {
    let sc = scenario("walkway/corridor_pedestrians.toml");
    let sim = SimConfig {
        replan_every: 1,
        max_steps: Some(40),
    };
    let r = run(&sc, Method::Baseline, &sim);
    let mut got = serde_json::to_value(&r.metrics).expect("metrics serialise");
    got.as_object_mut().expect("object").remove("timing");

    let path = root().join("tests/it/golden/corridor_baseline_40.metrics.json");
    if std::env::var_os("UPDATE_GOLDEN").is_some_and(|v| v == "1") {
        let text = serde_json::to_string_pretty(&got).expect("pretty JSON") + "\n";
        std::fs::write(&path, text).expect("write golden file");
        return;
    }
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run `UPDATE_GOLDEN=1 cargo test -p amble-tests golden` to create it",
            path.display()
        )
    });
    let want: Value = serde_json::from_str(&text).expect("golden file parses");
    let mut out = Vec::new();
    diff("", &got, &want, &mut out);
    assert!(
        out.is_empty(),
        "baseline metrics differ from {} (review, then UPDATE_GOLDEN=1 if intended):\n{}",
        path.display(),
        out.join("\n")
    );
}

#[test]
fn golden_comparison_tolerates_rounding_only() {
    let want: Value = serde_json::json!({"a": 1.0, "b": {"c": 0.0, "d": true}, "config_hash": "x"});
    let mut out = Vec::new();
    let near =
        serde_json::json!({"a": 1.0 + 1e-12, "b": {"c": 1e-14, "d": true}, "config_hash": "y"});
    diff("", &near, &want, &mut out);
    assert!(out.is_empty(), "{out:?}");
    let far = serde_json::json!({"a": 1.0 + 1e-6, "b": {"c": 0.0, "d": false, "e": 1}});
    diff("", &far, &want, &mut out);
    assert_eq!(out.len(), 3, "{out:?}");
}

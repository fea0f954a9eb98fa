//! Shared helpers: workspace paths, bundled scenarios, one closed-loop run,
//! unique temporary folders and JSON key paths.

use std::path::{Path, PathBuf};

use amble::device::DeviceModel;
use amble::scenario::{Format, Scenario};
use amble::{Method, Planner, PlannerConfig};
use amble_eval::{RunResult, SimConfig};
use serde_json::Value;

/// The workspace root (this crate lives in `tests/`).
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("tests/ has a parent")
        .to_path_buf()
}

/// The files of `scenarios/<dir>` with extension `ext`, sorted.
pub fn scenario_files(dir: &str, ext: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("scenarios").join(dir))
        .unwrap_or_else(|e| panic!("scenarios/{dir}: {e}"))
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    files.sort();
    files
}

/// The bundled walkway scenarios.
pub fn walkways() -> Vec<PathBuf> {
    scenario_files("walkway", "toml")
}

/// A bundled scenario by its path below `scenarios/`.
pub fn scenario(rel: &str) -> Scenario {
    let path = root().join("scenarios").join(rel);
    amble::scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The device `cargo xtask simulate` uses by default for a scenario.
pub fn default_device(sc: &Scenario) -> DeviceModel {
    match sc.format {
        Format::Walkway => amble::device::bundled_walker(),
        _ => amble::device::bundled_vehicle(),
    }
}

/// One closed-loop run with the default configuration of `method`.
pub fn run(sc: &Scenario, method: Method, sim: &SimConfig) -> RunResult {
    let mut planner = Planner::new(PlannerConfig::for_method(method), default_device(sc))
        .expect("default planner builds");
    amble_eval::run(sc, &mut planner, sim, false, |_, _| {})
        .unwrap_or_else(|e| panic!("{} {}: {e}", sc.name, method.name()))
}

/// A fresh, unique folder under the system temporary directory.
pub fn temp_dir(tag: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static COUNTER: AtomicUsize = AtomicUsize::new(0);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!(
        "amble-tests-{tag}-{}-{nanos}-{n}",
        std::process::id()
    ));
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

/// Removes a folder made by [`temp_dir`] (best effort).
pub fn remove(dir: &Path) {
    let _ = std::fs::remove_dir_all(dir);
}

/// Every key path of a JSON object, depth first (`outcome.steps`, …), with
/// the leaf value.
pub fn key_paths(v: &Value) -> Vec<(String, Value)> {
    fn walk(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
        if let Value::Object(map) = v {
            for (k, child) in map {
                let path = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                if child.is_object() {
                    walk(&path, child, out);
                } else {
                    out.push((path, child.clone()));
                }
            }
        }
    }
    let mut out = Vec::new();
    walk("", v, &mut out);
    out
}

/// The value at a dotted key path.
pub fn at<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(v, |v, k| v.get(k))
}

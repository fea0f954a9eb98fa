//! `cargo xtask simulate` is deterministic (issue 7): the same scenario and
//! configuration give byte-identical `metrics.json` (wall-clock timing
//! fields aside) and `trajectory.csv` across runs, for both methods, on a
//! walkway with pedestrians and a CommonRoad scenario with the car.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Lines of `metrics.json` that hold wall-clock figures and the thread
/// count they were measured with (METRICS.md `timing`); every other byte
/// must repeat.
const TIMING_FIELDS: [&str; 4] = [
    "\"threads\"",
    "\"cycle_ms_median\"",
    "\"cycle_ms_p95\"",
    "\"candidates_per_s\"",
];

/// Thread counts each run is repeated with, all compared with the first
/// (`PlannerConfig::threads`, passed as `--threads`): the caller's thread
/// alone, and pools of 2 and 3 (more threads than this machine's cores,
/// so that chunks finish out of order).
const THREADS: [usize; 3] = [1, 2, 3];

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask has a parent")
        .to_path_buf()
}

/// Runs `cargo xtask simulate` into `out` and returns (metrics.json without
/// the timing lines, trajectory.csv).
fn simulate(scenario: &str, method: &str, threads: usize, out: &Path) -> (String, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_xtask"));
    cmd.arg("simulate")
        .arg("--scenario")
        .arg(root().join(scenario))
        .arg("--method")
        .arg(method)
        .arg("--out")
        .arg(out);
    if threads != 1 {
        cmd.arg("--threads").arg(threads.to_string());
    }
    let output = cmd.output().expect("xtask runs");
    assert!(
        output.status.success(),
        "{scenario} {method}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let metrics = std::fs::read_to_string(out.join("metrics.json")).expect("metrics.json");
    let metrics: String = metrics
        .lines()
        .filter(|l| !TIMING_FIELDS.iter().any(|f| l.trim_start().starts_with(f)))
        .map(|l| format!("{l}\n"))
        .collect();
    let trajectory = std::fs::read_to_string(out.join("trajectory.csv")).expect("trajectory.csv");
    (metrics, trajectory)
}

#[test]
fn simulate_gives_byte_identical_metrics_and_trajectory_across_runs_and_threads() {
    let tmp = std::env::temp_dir().join(format!("amble-xtask-determinism-{}", std::process::id()));
    for scenario in [
        "scenarios/walkway/corridor_pedestrians.toml",
        "scenarios/commonroad/scenario1.xml",
    ] {
        for method in ["baseline", "proposed"] {
            let mut first: Option<(String, String)> = None;
            for threads in THREADS {
                // twice on one thread, once on each pool
                let runs = if threads == 1 { 2 } else { 1 };
                for run in 0..runs {
                    let out = tmp.join(format!("{method}-{threads}-{run}"));
                    let files = simulate(scenario, method, threads, &out);
                    assert!(
                        files.1.lines().count() > 10,
                        "{scenario} {method}: short run"
                    );
                    match &first {
                        None => first = Some(files),
                        Some((m, t)) => {
                            let what =
                                format!("{scenario} {method}, {threads} thread(s), run {run}");
                            assert!(*m == files.0, "{what}: metrics.json differs");
                            assert!(*t == files.1, "{what}: trajectory.csv differs");
                        }
                    }
                }
            }
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

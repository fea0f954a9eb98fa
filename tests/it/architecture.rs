//! The dependency edges stated as "Architecture invariant" lines in
//! `docs/ARCHITECTURE.md`, checked against `cargo metadata`.

use std::collections::{BTreeMap, BTreeSet};
use std::process::Command;

use serde_json::Value;

use crate::common::root;

/// Workspace packages: name → (manifest folder, direct non-dev dependencies).
struct Workspace {
    packages: BTreeMap<String, Package>,
}

struct Package {
    dir: std::path::PathBuf,
    /// Normal and build dependencies (dev-dependencies do not shape the
    /// layering a user of the crate sees).
    deps: BTreeSet<String>,
}

fn workspace() -> Workspace {
    let out = Command::new(env!("CARGO"))
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .arg("--manifest-path")
        .arg(root().join("Cargo.toml"))
        .output()
        .expect("run cargo metadata");
    assert!(
        out.status.success(),
        "cargo metadata failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let meta: Value = serde_json::from_slice(&out.stdout).expect("cargo metadata JSON");
    let mut packages = BTreeMap::new();
    for p in meta["packages"].as_array().expect("packages") {
        let name = p["name"].as_str().expect("package name").to_string();
        let manifest = std::path::PathBuf::from(p["manifest_path"].as_str().expect("manifest"));
        let deps = p["dependencies"]
            .as_array()
            .expect("dependencies")
            .iter()
            .filter(|d| d["kind"].as_str() != Some("dev"))
            .map(|d| d["name"].as_str().expect("dependency name").to_string())
            .collect();
        let dir = manifest.parent().expect("manifest folder").to_path_buf();
        packages.insert(name, Package { dir, deps });
    }
    Workspace { packages }
}

impl Workspace {
    fn deps(&self, name: &str) -> &BTreeSet<String> {
        &self
            .packages
            .get(name)
            .unwrap_or_else(|| panic!("no workspace package `{name}`"))
            .deps
    }

    /// The Amble crates `name` depends on directly.
    fn amble_deps(&self, name: &str) -> BTreeSet<&str> {
        self.deps(name)
            .iter()
            .map(String::as_str)
            .filter(|d| *d == "amble" || d.starts_with("amble-"))
            .collect()
    }
}

#[test]
fn dependency_edges_match_architecture_md() {
    let ws = workspace();
    let set = |names: &[&'static str]| names.iter().copied().collect::<BTreeSet<&str>>();

    // amble-path: depends on no other Amble crate
    assert_eq!(ws.amble_deps("amble-path"), set(&[]), "amble-path");
    // amble-world: depends only on amble-path
    assert_eq!(
        ws.amble_deps("amble-world"),
        set(&["amble-path"]),
        "amble-world"
    );
    // amble-device: knows nothing of paths or planning
    assert_eq!(ws.amble_deps("amble-device"), set(&[]), "amble-device");
    // amble-sampling: only the path
    assert_eq!(
        ws.amble_deps("amble-sampling"),
        set(&["amble-path"]),
        "amble-sampling"
    );
    // amble-momentum: not on the world or scenario crates
    let momentum = ws.amble_deps("amble-momentum");
    for forbidden in ["amble-world", "amble-scenario"] {
        assert!(
            !momentum.contains(forbidden),
            "amble-momentum depends on {forbidden}"
        );
    }
    // amble-feasibility: never the planner (facade) or the loaders
    let feasibility = ws.amble_deps("amble-feasibility");
    for forbidden in ["amble", "amble-scenario"] {
        assert!(
            !feasibility.contains(forbidden),
            "amble-feasibility depends on {forbidden}"
        );
    }
    // amble-regulation: produces specs; does not check feasibility or refine
    let regulation = ws.amble_deps("amble-regulation");
    for forbidden in ["amble", "amble-feasibility", "amble-momentum"] {
        assert!(
            !regulation.contains(forbidden),
            "amble-regulation depends on {forbidden}"
        );
    }
    // amble-eval depends on the facade, never the other way round
    assert!(
        !ws.amble_deps("amble").contains("amble-eval"),
        "amble depends on amble-eval"
    );
    assert!(ws.amble_deps("amble-eval").contains("amble"), "amble-eval");
    // amble-capi and the Python bindings: public items of the facade and
    // the evaluation crate only (the bindings are outside the workspace;
    // their manifest is read below)
    assert_eq!(
        ws.amble_deps("amble-capi"),
        set(&["amble", "amble-eval"]),
        "amble-capi"
    );
    let bindings = std::fs::read_to_string(root().join("bindings/python/Cargo.toml"))
        .expect("read bindings/python/Cargo.toml");
    let bindings: toml::Table = bindings.parse().expect("bindings/python/Cargo.toml");
    let amble_deps: BTreeSet<&str> = bindings["dependencies"]
        .as_table()
        .expect("[dependencies]")
        .keys()
        .map(String::as_str)
        .filter(|d| *d == "amble" || d.starts_with("amble-"))
        .collect();
    assert_eq!(amble_deps, set(&["amble", "amble-eval"]), "bindings/python");
    // xtask: on the facade and the evaluation crate
    let xtask = ws.amble_deps("xtask");
    assert!(
        xtask.contains("amble") && xtask.contains("amble-eval"),
        "xtask depends on {xtask:?}"
    );
}

/// "the only crate of the workspace with `unsafe` code": every other
/// package takes the workspace's lints, which forbid it.
#[test]
fn only_the_c_abi_opts_out_of_the_workspace_lints() {
    let ws = workspace();
    for (name, p) in &ws.packages {
        let manifest = std::fs::read_to_string(p.dir.join("Cargo.toml")).expect("manifest");
        let manifest: toml::Table = manifest.parse().expect("manifest TOML");
        let inherits = manifest
            .get("lints")
            .and_then(|l| l.get("workspace"))
            .and_then(toml::Value::as_bool)
            == Some(true);
        assert_eq!(
            inherits,
            name != "amble-capi",
            "`{name}`: [lints] workspace = true"
        );
    }
}

#[test]
fn no_package_depends_on_the_test_library_outside_its_tests() {
    // "amble-tests is a dev-dependency only"
    let ws = workspace();
    for (name, p) in &ws.packages {
        assert!(
            !p.deps.contains("amble-tests"),
            "`{name}` depends on amble-tests"
        );
    }
}

#[test]
fn only_amble_scenario_parses_scenario_files() {
    // "the only crate that parses scenario files": roxmltree (CommonRoad
    // XML) is a direct dependency of amble-scenario alone
    let ws = workspace();
    let xml: Vec<&str> = ws
        .packages
        .iter()
        .filter(|(_, p)| p.deps.contains("roxmltree"))
        .map(|(n, _)| n.as_str())
        .collect();
    assert_eq!(xml, ["amble-scenario"]);
}

#[test]
fn every_crate_folder_is_its_package_and_documented() {
    let ws = workspace();
    let doc = std::fs::read_to_string(root().join("docs/ARCHITECTURE.md"))
        .expect("read docs/ARCHITECTURE.md");
    let mut folders: Vec<String> = std::fs::read_dir(root().join("crates"))
        .expect("read crates/")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.join("Cargo.toml").is_file())
        .map(|p| {
            p.file_name()
                .expect("folder name")
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    folders.sort();
    assert!(!folders.is_empty(), "no crates under crates/");
    for folder in &folders {
        let package = ws
            .packages
            .get(folder)
            .unwrap_or_else(|| panic!("crates/{folder} is not a package named `{folder}`"));
        assert_eq!(
            package.dir.file_name().map(|f| f.to_string_lossy()),
            Some(folder.as_str().into()),
            "package `{folder}` lives in {}",
            package.dir.display()
        );
        assert!(
            doc.contains(&format!("`crates/{folder}`")),
            "docs/ARCHITECTURE.md has no section for crates/{folder}"
        );
    }
    // and every workspace package under crates/ has its folder
    for (name, p) in &ws.packages {
        if p.dir.parent().is_some_and(|d| d.ends_with("crates")) {
            assert!(
                folders.contains(name),
                "package `{name}` at {}",
                p.dir.display()
            );
        }
    }
}

#[test]
fn the_facade_without_default_features_has_no_scenario_loaders() {
    // issue 14: `default-features = false` leaves out amble-scenario and
    // its XML parser (TOML stays: configurations and device profiles);
    // `.ci/run` builds and lints that configuration
    let tree = |features: &[&str]| {
        let out = Command::new(env!("CARGO"))
            .args(["tree", "-p", "amble", "-e", "normal", "--prefix", "none"])
            .args(["--offline", "--manifest-path"])
            .arg(root().join("Cargo.toml"))
            .args(features)
            .output()
            .expect("run cargo tree");
        assert!(
            out.status.success(),
            "cargo tree failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .filter_map(|l| l.split_whitespace().next().map(str::to_owned))
            .collect::<BTreeSet<String>>()
    };
    let bare = tree(&["--no-default-features"]);
    for absent in ["amble-scenario", "roxmltree"] {
        assert!(!bare.contains(absent), "{absent} without default features");
    }
    assert!(
        bare.contains("toml") && bare.contains("amble-world"),
        "{bare:?}"
    );
    let full = tree(&[]);
    assert!(full.contains("amble-scenario") && full.contains("roxmltree"));
}

/// Every `.rs` file under `dir`, recursively.
fn rust_files(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() && p.file_name().is_some_and(|n| n != "target") {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// One percentile definition in the workspace (issue 14): the linear
/// interpolation of `amble_eval::metrics::quantile_sorted`. Any other
/// function named like a quantile or a median must call it.
#[test]
fn there_is_one_quantile_definition() {
    let root = root();
    let mut files = Vec::new();
    for d in ["crates", "xtask", "tests"] {
        rust_files(&root.join(d), &mut files);
    }
    let home = root.join("crates/amble-eval/src/metrics.rs");
    let mut offenders = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let t = line.trim_start();
            let named = ["fn quantile", "fn percentile", "fn median", "fn p95"]
                .iter()
                .any(|n| t.starts_with(n) || t.starts_with(&format!("pub {n}")));
            if !named || *f == home {
                continue;
            }
            // the body: up to the line that closes it at this indent
            let indent = line.len() - t.len();
            let close = format!("{}}}", " ".repeat(indent));
            let end = lines[i..]
                .iter()
                .position(|l| l.trim_end() == close)
                .map_or(lines.len(), |k| i + k);
            let body = lines[i..=end.min(lines.len() - 1)].join("\n");
            if !(body.contains("quantile_sorted") || body.contains("metrics::median")) {
                offenders.push(format!("{}:{}", f.display(), i + 1));
            }
        }
    }
    assert!(
        offenders.is_empty(),
        "quantiles of their own: {offenders:?}"
    );
}

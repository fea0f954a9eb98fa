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
    // amble-select: costs, selection and the emergency stop, shared by
    // both methods; never the facade, the loaders, the regulation or the
    // refinement
    assert_eq!(
        ws.amble_deps("amble-select"),
        set(&[
            "amble-device",
            "amble-feasibility",
            "amble-path",
            "amble-sampling",
            "amble-world"
        ]),
        "amble-select"
    );
    assert!(
        ws.amble_deps("amble").contains("amble-select"),
        "the facade wires amble-select"
    );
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

/// The facade's modules (`crates/amble/src/*.rs`): the module name and its
/// non-test code, comments and the contents of string and character
/// literals blanked (line breaks kept, so line numbers hold).
fn facade_modules() -> Vec<(String, String)> {
    let dir = root().join("crates/amble/src");
    let mut files = Vec::new();
    rust_files(&dir, &mut files);
    files.sort();
    assert!(files.len() > 3, "no facade sources under {}", dir.display());
    files
        .iter()
        .map(|f| {
            let text = std::fs::read_to_string(f).unwrap();
            let name = f.file_stem().unwrap().to_string_lossy().into_owned();
            (name, code_only(non_test(&text)))
        })
        .collect()
}

/// `text` up to its unit-test module (`#[cfg(test)]` then `mod tests`).
fn non_test(text: &str) -> &str {
    let mut offset = 0;
    let mut lines = text.split_inclusive('\n').peekable();
    while let Some(line) = lines.next() {
        if line.trim() == "#[cfg(test)]"
            && lines
                .peek()
                .is_some_and(|next| next.trim_start().starts_with("mod tests"))
        {
            return &text[..offset];
        }
        offset += line.len();
    }
    text
}

/// `code` with comments and the contents of string and character literals
/// replaced by spaces (line breaks kept). Raw strings are not handled: the
/// facade has none, and one would only blank less.
fn code_only(code: &str) -> String {
    let c: Vec<char> = code.chars().collect();
    let mut out = String::with_capacity(code.len());
    let blank = |ch: char| if ch == '\n' { '\n' } else { ' ' };
    let mut i = 0;
    while i < c.len() {
        match (c[i], c.get(i + 1).copied()) {
            ('/', Some('/')) => {
                while i < c.len() && c[i] != '\n' {
                    out.push(' ');
                    i += 1;
                }
            }
            ('/', Some('*')) => {
                while i < c.len() && !(c[i] == '*' && c.get(i + 1) == Some(&'/')) {
                    out.push(blank(c[i]));
                    i += 1;
                }
                out.push_str("  ");
                i += 2;
            }
            ('"', _) => {
                out.push('"');
                i += 1;
                while i < c.len() && c[i] != '"' {
                    if c[i] == '\\' {
                        out.push(' ');
                        i += 1;
                    }
                    if i < c.len() {
                        out.push(blank(c[i]));
                        i += 1;
                    }
                }
                out.push('"');
                i += 1;
            }
            // a character literal ('x', '\n', '{'), not a lifetime ('a)
            ('\'', Some(next))
                if (next == '\\' && c.get(i + 3) == Some(&'\'')) || c.get(i + 2) == Some(&'\'') =>
            {
                let len = if next == '\\' { 4 } else { 3 };
                out.push_str(&" ".repeat(len));
                i += len;
            }
            (ch, _) => {
                out.push(ch);
                i += 1;
            }
        }
    }
    out
}

/// Every `fn` with a body in `code` (as [`code_only`] leaves it): its name,
/// first line (1-based) and length in lines, signature to closing brace.
fn functions(code: &str) -> Vec<(String, usize, usize)> {
    let bytes = code.as_bytes();
    let ident = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
    let mut found = Vec::new();
    let mut i = 0;
    while let Some(k) = code[i..].find("fn ") {
        let at = i + k;
        i = at + 3;
        if at > 0 && ident(bytes[at - 1]) {
            continue;
        }
        let name: String = code[i..]
            .chars()
            .take_while(|&ch| ch.is_alphanumeric() || ch == '_')
            .collect();
        if name.is_empty() {
            continue;
        }
        // the body's opening brace: the first `{` or `;` outside brackets
        let mut depth = 0i32;
        let mut j = i;
        let open = loop {
            match bytes.get(j) {
                None => break None,
                Some(b'(' | b'[') => depth += 1,
                Some(b')' | b']') => depth -= 1,
                Some(b';') if depth == 0 => break None,
                Some(b'{') if depth == 0 => break Some(j),
                _ => {}
            }
            j += 1;
        };
        let Some(open) = open else { continue };
        let mut braces = 0i32;
        let mut end = open;
        for (n, &b) in bytes[open..].iter().enumerate() {
            match b {
                b'{' => braces += 1,
                b'}' => braces -= 1,
                _ => {}
            }
            if braces == 0 {
                end = open + n;
                break;
            }
        }
        let line = code[..at].matches('\n').count() + 1;
        let lines = code[at..=end].matches('\n').count() + 1;
        found.push((name, line, lines));
    }
    found
}

/// The facade modules each module names through `crate::` (directly, or
/// through a name `lib.rs` re-exports from a module).
fn module_imports(modules: &[(String, String)]) -> BTreeMap<String, BTreeSet<String>> {
    let names: BTreeSet<&str> = modules.iter().map(|(n, _)| n.as_str()).collect();
    // the crate root's re-exports: `pub use module::{A, B}` / `pub use module::A`
    let mut reexport: BTreeMap<String, String> = BTreeMap::new();
    let lib = &modules.iter().find(|(n, _)| n == "lib").expect("lib.rs").1;
    for stmt in lib.split(';') {
        let Some(rest) = stmt.trim().strip_prefix("pub use ") else {
            continue;
        };
        let Some((module, items)) = rest.split_once("::") else {
            continue;
        };
        if !names.contains(module) {
            continue;
        }
        for item in items.trim_matches(|ch| ch == '{' || ch == '}').split(',') {
            let item = item.trim();
            if !item.is_empty() {
                reexport.insert(item.to_string(), module.to_string());
            }
        }
    }
    let first_segments = |path: &str| -> Vec<String> {
        let path = path.trim_start();
        if let Some(group) = path.strip_prefix('{') {
            let group = group.split('}').next().unwrap_or("");
            group
                .split(',')
                .map(|p| p.trim().split("::").next().unwrap_or("").to_string())
                .collect()
        } else {
            vec![
                path.chars()
                    .take_while(|&ch| ch.is_alphanumeric() || ch == '_')
                    .collect(),
            ]
        }
    };
    let mut graph = BTreeMap::new();
    for (name, code) in modules {
        if name == "lib" {
            continue;
        }
        let mut deps = BTreeSet::new();
        for (k, _) in code.match_indices("crate::") {
            for seg in first_segments(&code[k + "crate::".len()..]) {
                let target = if names.contains(seg.as_str()) {
                    Some(seg)
                } else {
                    reexport.get(&seg).cloned()
                };
                if let Some(t) = target.filter(|t| t != name) {
                    deps.insert(t);
                }
            }
        }
        graph.insert(name.clone(), deps);
    }
    graph
}

/// A circle in `graph`, as the modules along it, if there is one.
fn find_circle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        graph: &BTreeMap<String, BTreeSet<String>>,
        node: &str,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) -> Option<Vec<String>> {
        if let Some(k) = path.iter().position(|p| p == node) {
            let mut circle = path[k..].to_vec();
            circle.push(node.to_string());
            return Some(circle);
        }
        if done.contains(node) {
            return None;
        }
        path.push(node.to_string());
        for next in graph.get(node).into_iter().flatten() {
            if let Some(c) = visit(graph, next, path, done) {
                return Some(c);
            }
        }
        path.pop();
        done.insert(node.to_string());
        None
    }
    let mut done = BTreeSet::new();
    graph
        .keys()
        .find_map(|n| visit(graph, n, &mut Vec::new(), &mut done))
}

/// Calls that mark numeric work: the transcendental and root functions an
/// algorithm (a cost, a force, a distance) is made of.
const FLOAT_MATH: [&str; 11] = [
    ".exp(",
    ".ln(",
    ".sqrt(",
    ".hypot(",
    ".powi(",
    ".powf(",
    ".sin(",
    ".cos(",
    ".sin_cos(",
    ".atan2(",
    ".tanh(",
];

/// The facade functions allowed to call [`FLOAT_MATH`], with why.
const FLOAT_MATH_ALLOWED: [(&str, &str, &str); 2] = [
    // the start point's check that the device faces along the path
    ("planner", "start_point", "heading check"),
    // the session compares a measurement with the plan's sample
    ("session", "continuation", "tracking error"),
];

/// The facade's non-test code, lines that hold code, per module (`*`: the
/// whole facade): wiring and settings. A budget that a new algorithm in
/// the facade overruns: the sizes after issue 14 moved costs, selection,
/// the emergency stop, the task's speed rule, the path-frame extents and
/// the row copies out (3 300 lines before, 2 617 after), rounded up by
/// about 2 %; `proposed` and `config` shrank again when the interaction
/// force, the uncertainty weight and `InteractionConfig` moved to
/// `amble-momentum` (2 539 lines after). `planner` went from 800 to 845
/// with `Planner::second_look` (issue 11), wiring that runs the unrefined
/// fallback when the refined winner misses the goal and keeps the set
/// that misses it less, and to 847 with the time budget's share of the
/// conversion (issue 16: the deadline handed to
/// `amble_sampling::to_cartesian_until`), and to 872 (the facade 2 590 ->
/// 2 612) with buffers: the second look's set reserved like the cycle's
/// own (`KeptSet::with_capacity`), the polish record's string kept across
/// cycles without a polish (`Planner::stash_polish`), and the
/// conversion's time scaled to the whole batch when a budget cut it: a
/// warm cycle that takes the second look allocated before (`tests/alloc`
/// now runs `deadline_lane_return.xml`), and to 901 (the facade 2 640)
/// with `Planner::calibrate`: under a time budget, one cycle without it at
/// construction, so the first real cycle's budget checks read measured
/// stage times instead of taking an unknown refinement as fitting;
/// `proposed` went from 470 to 480 (the facade 2 640 -> 2 655) with each
/// agent's projection warm-started from its own a step earlier (its
/// buffer reserved for every agent, `tests/alloc`), wiring that placed
/// the agents before. Raise one only for wiring or settings.
const FACADE_BUDGET: [(&str, usize); 10] = [
    ("config", 200),
    ("config_check", 240),
    ("config_doc", 420),
    ("error", 50),
    ("lib", 45),
    ("plan", 100),
    ("planner", 901),
    ("proposed", 480),
    ("session", 290),
    ("*", 2655),
];

/// Longest function the facade may hold, lines (issue 14: "no function
/// over ~120 lines").
const MAX_FN_LINES: usize = 120;

fn code_lines(code: &str) -> usize {
    code.lines().filter(|l| !l.trim().is_empty()).count()
}

/// Issue 14: the facade holds wiring only. Its modules import each other
/// without a circle, no function is longer than [`MAX_FN_LINES`], only the
/// functions of [`FLOAT_MATH_ALLOWED`] call [`FLOAT_MATH`], and each
/// module keeps to its budget of [`FACADE_BUDGET`].
#[test]
fn the_facade_holds_wiring_only() {
    let modules = facade_modules();
    let graph = module_imports(&modules);
    assert!(
        graph.values().any(|d| !d.is_empty()),
        "no imports found: the scanner is broken"
    );
    assert_eq!(find_circle(&graph), None, "an import circle: {graph:?}");
    let mut problems = Vec::new();
    for (name, code) in &modules {
        for (f, line, lines) in functions(code) {
            if lines > MAX_FN_LINES {
                problems.push(format!("{name}.rs:{line}: fn {f} is {lines} lines"));
            }
        }
        for (f, line, lines) in functions(code) {
            let body: String = code.lines().skip(line - 1).take(lines).collect();
            let allowed = FLOAT_MATH_ALLOWED
                .iter()
                .any(|(m, g, _)| m == name && *g == f);
            if !allowed && FLOAT_MATH.iter().any(|call| body.contains(call)) {
                problems.push(format!("{name}.rs:{line}: fn {f} does numeric work"));
            }
        }
        let budget = FACADE_BUDGET
            .iter()
            .find(|(m, _)| m == name)
            .map(|(_, b)| *b);
        match budget {
            Some(b) if code_lines(code) > b => problems.push(format!(
                "{name}.rs: {} lines of code, budget {b}",
                code_lines(code)
            )),
            Some(_) => {}
            None => problems.push(format!("{name}.rs: a new facade module without a budget")),
        }
    }
    let total: usize = modules.iter().map(|(_, c)| code_lines(c)).sum();
    let whole = FACADE_BUDGET.iter().find(|(m, _)| *m == "*").unwrap().1;
    if total > whole {
        problems.push(format!("the facade: {total} lines of code, budget {whole}"));
    }
    assert!(problems.is_empty(), "{problems:#?}");
}

/// The scanner behind [`the_facade_holds_wiring_only`] finds what it
/// looks for: a circle, a long function, a function and its body, and
/// comments and strings left out.
#[test]
fn the_facade_scanner_finds_circles_long_functions_and_math() {
    let graph: BTreeMap<String, BTreeSet<String>> = [
        ("a", vec!["b"]),
        ("b", vec!["c"]),
        ("c", vec!["a"]),
        ("d", vec![]),
    ]
    .into_iter()
    .map(|(n, d)| (n.to_string(), d.into_iter().map(String::from).collect()))
    .collect();
    let circle = find_circle(&graph).expect("the circle a → b → c → a");
    assert_eq!(circle.first(), circle.last());
    assert_eq!(circle.len(), 4);
    let mut acyclic = graph.clone();
    acyclic.get_mut("c").unwrap().clear();
    assert_eq!(find_circle(&acyclic), None);

    let body = "    let x = 1;\n".repeat(130);
    let code = code_only(&format!(
        "// fn commented() {{}}\nfn short(a: [u8; 2]) -> u8 {{ a[0] }}\n\
         pub(crate) fn long() {{\n{body}    let s = \"fn in_a_string() {{\";\n}}\n\
         fn math(x: f64) -> f64 {{\n    x.sqrt()\n}}\n"
    ));
    let fns = functions(&code);
    let names: Vec<&str> = fns.iter().map(|(n, _, _)| n.as_str()).collect();
    assert_eq!(names, ["short", "long", "math"]);
    assert_eq!((fns[1].1, fns[1].2), (3, 133));
    assert!(fns[1].2 > MAX_FN_LINES);
    let (_, line, lines) = &fns[2];
    let math: String = code.lines().skip(line - 1).take(*lines).collect();
    assert!(FLOAT_MATH.iter().any(|call| math.contains(call)));

    let modules = vec![
        ("lib".to_string(), "pub use b::{B, C};\n".to_string()),
        ("a".to_string(), "use crate::B;\n".to_string()),
        ("b".to_string(), "use crate::a::X;\n".to_string()),
    ];
    let graph = module_imports(&modules);
    assert!(find_circle(&graph).is_some(), "{graph:?}");
    let text = "fn a() {}\n#[cfg(test)]\nmod tests {\n    fn b() {}\n}\n";
    assert_eq!(non_test(text), "fn a() {}\n");
}

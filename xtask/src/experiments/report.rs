//! `report.md`: the tables of Experiments 1–3 built from the `metrics.json`
//! values (as read back from the files), a plain-language reading generated
//! from the same numbers, and links to the figures.
//!
//! Every number in a table is a value of a metrics file (or of the peer's
//! file) printed with a fixed number of decimals; relative changes are
//! `(X − B) / |B|`, computed from those values. Nothing here is a claim
//! written in advance.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write;

use serde_json::Value;

use super::HorizonNn;
use super::outcome;
use super::summary::Failure;

/// One scenario of the report.
#[derive(Debug, Clone)]
pub(crate) struct ScenarioRow {
    /// `S1`, `S2`, … (used in the figures).
    pub label: String,
    /// The file as given.
    pub file: String,
    /// Scenario name.
    pub name: String,
    /// `CommonRoad` or `walkway`.
    pub format: String,
    /// Device name.
    pub device: String,
}

/// The peer's figures, per scenario index.
#[derive(Debug, Clone)]
pub(crate) struct PeerInput {
    /// Run of the peer file used.
    pub run: String,
    /// Scenario index → the peer's metrics object.
    pub by_scenario: BTreeMap<usize, Value>,
}

/// Paths of the figures, relative to the report.
#[derive(Debug, Clone, Default)]
pub(crate) struct Figures {
    /// Fig. 2: profiles along s, per scenario index.
    pub profiles: Vec<(usize, String)>,
    /// The person's view: the same profiles over time, per scenario index.
    pub person: Vec<(usize, String)>,
    /// Fig. 3: jerk boxplots.
    pub boxplot: Option<String>,
    /// Fig. 4: trajectory clusters, per scenario index.
    pub clusters: Vec<(usize, String)>,
    /// Fig. 5: endpoint NN histograms.
    pub nn_hist: Option<String>,
    /// Fig. 6a: feasible ratio.
    pub feasible: Option<String>,
    /// Fig. 6b: infeasibility per reason.
    pub reasons: Option<String>,
    /// Top views of the executed paths, per scenario index.
    pub top_views: Vec<(usize, String)>,
}

/// What the report says of the batch as a whole: how it was run, what
/// failed, how each file ended.
#[derive(Debug, Clone, Default)]
pub(crate) struct Batch {
    /// The command that wrote the report.
    pub command: String,
    /// `I/N` if the report covers one shard only.
    pub shard: Option<String>,
    /// The folders the runs were read from.
    pub sources: Vec<String>,
    /// `--max-steps`.
    pub max_steps: Option<usize>,
    /// Files that did not load and runs that failed.
    pub failures: Vec<Failure>,
    /// The per-file outcome table's rows.
    pub outcomes: Vec<outcome::Row>,
}

/// Everything the report is built from.
pub(crate) struct Input {
    /// Scenarios in order.
    pub scenarios: Vec<ScenarioRow>,
    /// Method names in order.
    pub methods: Vec<String>,
    /// `(scenario index, method)` → `metrics.json`.
    pub metrics: BTreeMap<(usize, String), Value>,
    /// `(scenario index, method)` → per-horizon endpoint NN.
    pub horizons: BTreeMap<(usize, String), Vec<HorizonNn>>,
    /// `--peer`.
    pub peer: Option<PeerInput>,
    /// `--jobs`.
    pub jobs: usize,
    /// `--replan`.
    pub replan: usize,
    /// Wall time of the runs, s.
    pub run_seconds: f64,
    /// Figure links.
    pub figures: Figures,
    /// The batch: command, shard, failures, outcomes.
    pub batch: Batch,
}

/// The eight infeasibility reasons of METRICS.md, in its order, with labels.
pub(crate) const REASONS: [(&str, &str); 8] = [
    ("velocity", "velocity"),
    ("acceleration", "acceleration"),
    ("jerk", "jerk"),
    ("curvature", "curvature"),
    ("yaw_rate", "yaw rate"),
    ("curvature_rate", "curvature rate"),
    ("lateral_acceleration", "lateral acceleration"),
    ("collision", "collision"),
];

/// The one-letter column label of a method.
pub(crate) fn short(method: &str) -> &'static str {
    match method {
        "baseline" => "B",
        "proposed" => "P",
        "regulation_only" => "R",
        "momentum_only" => "M",
        "peer" => "F",
        _ => "?",
    }
}

/// A column: the peer or a method.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Col {
    Peer,
    Method(String),
}

/// Fixed-decimal cell of a value.
pub(crate) fn num(v: f64, dec: usize) -> String {
    format!("{v:.dec$}")
}

/// Relative change `(x − r)/|r|` in per cent; `None` where the reference
/// is below one unit of the last shown decimal (`dec`), where a ratio
/// would only magnify rounding noise.
fn rel(x: Option<f64>, r: Option<f64>, dec: usize) -> Option<f64> {
    let resolution = 10f64.powi(-(dec as i32));
    match (x, r) {
        (Some(x), Some(r)) if r.abs() >= resolution => Some(100.0 * (x - r) / r.abs()),
        _ => None,
    }
}

fn rel_cell(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_string(), |v| format!("{v:+.1} %"))
}

fn sample_std(v: &[f64]) -> Option<f64> {
    if v.len() < 2 {
        return None;
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    Some((v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64).sqrt())
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// The median by the workspace's one quantile
/// ([`amble_eval::metrics::median`]); `None` for no values.
fn median(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| amble_eval::metrics::median(v))
}

impl Input {
    /// The method the others are compared with: baseline if run, else the first.
    fn reference(&self) -> &str {
        self.methods
            .iter()
            .find(|m| *m == "baseline")
            .or_else(|| self.methods.first())
            .map_or("baseline", String::as_str)
    }

    fn others(&self) -> Vec<&str> {
        let r = self.reference();
        self.methods
            .iter()
            .map(String::as_str)
            .filter(|m| *m != r)
            .collect()
    }

    /// Peer first, then the methods in order.
    fn cols(&self) -> Vec<Col> {
        let mut c = Vec::new();
        if self.peer.is_some() {
            c.push(Col::Peer);
        }
        c.extend(self.methods.iter().map(|m| Col::Method(m.clone())));
        c
    }

    fn col_label(c: &Col) -> &'static str {
        match c {
            Col::Peer => "F",
            Col::Method(m) => short(m),
        }
    }

    fn value(&self, c: &Col, si: usize, pointer: &str) -> Option<&Value> {
        match c {
            Col::Peer => self.peer.as_ref()?.by_scenario.get(&si)?.pointer(pointer),
            Col::Method(m) => self.metrics.get(&(si, m.clone()))?.pointer(pointer),
        }
    }

    fn get(&self, c: &Col, si: usize, pointer: &str) -> Option<f64> {
        self.value(c, si, pointer).and_then(Value::as_f64)
    }

    fn getm(&self, m: &str, si: usize, pointer: &str) -> Option<f64> {
        self.get(&Col::Method(m.to_string()), si, pointer)
    }

    fn cell(&self, c: &Col, si: usize, pointer: &str, dec: usize) -> String {
        if pointer.ends_with("min_clearance") && self.get(c, si, pointer).is_some_and(|v| v >= 1e8)
        {
            return "no obstacle".to_string();
        }
        match self.value(c, si, pointer) {
            Some(Value::Bool(b)) => if *b { "yes" } else { "no" }.to_string(),
            Some(v) => v.as_f64().map_or_else(|| "—".to_string(), |x| num(x, dec)),
            None => "—".to_string(),
        }
    }

    fn scenario_cell(&self, si: usize) -> String {
        let s = &self.scenarios[si];
        format!("{} {}", s.label, s.name)
    }

    /// A table with one row per scenario; per stat one column per source
    /// and the relative change of each method against the reference.
    fn stat_table(&self, stats: &[(&str, &str, usize, bool)]) -> String {
        let cols = self.cols();
        let reference = self.reference().to_string();
        let others = self.others();
        let mut head = vec!["Scenario".to_string()];
        for (name, _, _, delta) in stats {
            for c in &cols {
                head.push(format!("{name} {}", Self::col_label(c)));
            }
            if *delta {
                for o in &others {
                    head.push(format!("Δ {}", short(o)));
                }
            }
        }
        let mut t = table_head(&head, 1);
        for si in 0..self.scenarios.len() {
            let mut row = vec![self.scenario_cell(si)];
            for (_, p, dec, delta) in stats {
                for c in &cols {
                    row.push(self.cell(c, si, p, *dec));
                }
                if *delta {
                    for o in &others {
                        row.push(rel_cell(rel(
                            self.getm(o, si, p),
                            self.getm(&reference, si, p),
                            *dec,
                        )));
                    }
                }
            }
            t.push_str(&table_row(&row));
        }
        t
    }

    /// How each other method compares with the reference on `pointer` over
    /// the scenarios, in words. Values equal at `dec` decimals count as
    /// unchanged.
    fn reading(&self, pointer: &str, what: &str, dec: usize) -> String {
        let reference = self.reference();
        let mut out = String::new();
        for o in self.others() {
            let (mut lower, mut higher, mut equal) = (0, 0, 0);
            let mut changes = Vec::new();
            for si in 0..self.scenarios.len() {
                let (Some(x), Some(r)) =
                    (self.getm(o, si, pointer), self.getm(reference, si, pointer))
                else {
                    continue;
                };
                if num(x, dec) == num(r, dec) {
                    equal += 1;
                } else if x < r {
                    lower += 1;
                } else {
                    higher += 1;
                }
                if let Some(c) = rel(Some(x), Some(r), dec) {
                    changes.push(c);
                }
            }
            let n = lower + higher + equal;
            if n == 0 {
                continue;
            }
            let mut s = if lower > higher {
                let mut s = format!("{o} lowers {what} on {lower} of {n} scenarios");
                if higher > 0 {
                    let _ = write!(s, " and raises it on {higher}");
                }
                s
            } else if higher > lower {
                let mut s = format!("{o} raises {what} on {higher} of {n} scenarios");
                if lower > 0 {
                    let _ = write!(s, " and lowers it on {lower}");
                }
                s
            } else if lower == 0 {
                format!(
                    "{o} and {reference} are equal on {what} at the shown precision on all {n} scenarios"
                )
            } else {
                format!(
                    "{o} is mixed on {what}: lower on {lower} of {n} scenarios, higher on {higher}"
                )
            };
            if equal > 0 && equal < n {
                let _ = write!(s, " (equal at the shown precision on {equal})");
            }
            if let Some(m) = median(&changes).filter(|_| equal < n) {
                let _ = write!(s, "; median relative change {m:+.1} %");
                if changes.len() < n {
                    let _ = write!(
                        s,
                        " over the {} scenario{} where {reference} is not 0 at the shown precision",
                        changes.len(),
                        if changes.len() == 1 { "" } else { "s" }
                    );
                }
            }
            let _ = writeln!(out, "- {s}.");
        }
        out
    }
}

/// Header and rule; the first `left` columns are text (left-aligned).
fn table_head(cells: &[String], left: usize) -> String {
    let mut t = table_row(cells);
    t.push('|');
    for (i, _) in cells.iter().enumerate() {
        t.push_str(if i < left { ":---|" } else { "---:|" });
    }
    t.push('\n');
    t
}

fn table_row(cells: &[String]) -> String {
    let mut t = String::from("|");
    for c in cells {
        let _ = write!(t, " {c} |");
    }
    t.push('\n');
    t
}

fn image(out: &mut String, alt: &str, path: &str) {
    let _ = writeln!(out, "![{alt}]({path})\n");
}

/// Which scenarios tuned the defaults (`scenarios/sets.toml`), and which
/// of this report's scenarios are among them.
fn tuning_note(md: &mut String, input: &Input) {
    let Ok(sets) = super::sets::Sets::load(&crate::root()) else {
        let _ = writeln!(
            md,
            "The tuning set could not be read ({}).\n",
            super::sets::SETS
        );
        return;
    };
    let tuning = sets.tuning_names();
    let here: Vec<&str> = input
        .scenarios
        .iter()
        .filter(|s| {
            tuning.iter().any(|t| {
                *t == s.name
                    || s.file.ends_with(&format!("{t}.xml"))
                    || s.file.ends_with(&format!("{t}.toml"))
            })
        })
        .map(|s| s.name.as_str())
        .collect();
    let _ = writeln!(
        md,
        "Defaults were chosen on the tuning set of `{}`: {}. {}\n",
        super::sets::SETS,
        tuning.join(", "),
        if here.is_empty() {
            "No scenario of this report is in it.".to_string()
        } else {
            format!(
                "Scenarios of this report in the tuning set: {}.",
                here.join(", ")
            )
        }
    );
}

/// The whole report.
pub(crate) fn build(input: &Input) -> String {
    let mut md = String::new();
    let reference = input.reference();
    let _ = writeln!(md, "# Experiments\n");
    tuning_note(&mut md, input);
    let b = &input.batch;
    let _ = writeln!(
        md,
        "Generated by `{}` from the `metrics.json`, `trajectory.csv` and `cycles.jsonl` files of \
         each run ({}; `summary.json` beside this report holds every metrics file and every \
         failure). Closed loop, replanning every {} step{}{}. Columns: {}{}; Δ X is the relative \
         change (X − {r})/|{r}| of method X against {reference}; — means the figure is not \
         available.\n",
        b.command,
        match b.sources.as_slice() {
            [one] => format!("under `{one}`"),
            many => format!(
                "under the folders {}",
                many.iter()
                    .map(|s| format!("`{s}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        },
        input.replan,
        if input.replan == 1 { "" } else { "s" },
        b.max_steps.map_or(String::new(), |n| format!(
            ", every run stopped after at most {n} steps"
        )),
        input.peer.as_ref().map_or(String::new(), |p| format!(
            "F = Frenetix (peer file, run `{}`), ",
            p.run
        )),
        input
            .methods
            .iter()
            .map(|m| format!("{} = {m}", short(m)))
            .collect::<Vec<_>>()
            .join(", "),
        r = short(reference),
    );
    if let Some(s) = &b.shard {
        let _ = writeln!(
            md,
            "This report covers shard {s} of the scenario list only; `cargo xtask report` merges \
             the shards' folders into one.\n"
        );
    }
    let _ = writeln!(
        md,
        "{} runs took {:.0} s with {} parallel job{}. {}\n",
        input.metrics.len(),
        input.run_seconds,
        input.jobs,
        if input.jobs == 1 { "" } else { "s" },
        if input.jobs == 1 {
            "Timing figures are single-threaded (one run at a time, the planner on one thread)."
        } else {
            "Timing figures were taken with several runs in parallel and are not single-threaded \
             figures; rerun with `--jobs 1` for those."
        }
    );
    let mut t = table_head(
        &[
            "Label".into(),
            "Scenario".into(),
            "File".into(),
            "Format".into(),
            "Device".into(),
        ],
        5,
    );
    for s in &input.scenarios {
        t.push_str(&table_row(&[
            s.label.clone(),
            s.name.clone(),
            s.file.replace('|', "\\|"),
            s.format.clone(),
            s.device.clone(),
        ]));
    }
    let _ = writeln!(md, "{t}");
    failures(input, &mut md);

    if let Some(t) = claims(input) {
        let _ = writeln!(
            md,
            "## The claims, proposed against baseline\n\nPer scenario, whether each claim of \
             issue 12 holds for the proposed method (P) against the baseline (B), with both \
             figures (P / B): jerk p95 not higher (longitudinal, lateral), acceleration peak not \
             higher, boundary jerk jump at most half, endpoint nearest-neighbour std lower, \
             feasible share not lower, goal reached with no collision (both methods).\n\n{t}"
        );
    }
    experiment1(input, &mut md);
    experiment2(input, &mut md);
    experiment3(input, &mut md);
    outcomes(input, &mut md);
    md
}

/// The claims table of issue 12 (`None` without both the baseline and the
/// proposed method): one row per scenario, a last row counting where each
/// claim holds.
pub(crate) fn claims(input: &Input) -> Option<String> {
    let has = |m: &str| input.methods.iter().any(|x| x == m);
    if !(has("baseline") && has("proposed")) {
        return None;
    }
    // (column, pointer, holds(p, b))
    type Holds = fn(f64, f64) -> bool;
    let not_higher: Holds = |p, b| p <= b + 1e-9;
    let cols: [(&str, &str, Holds, usize); 6] = [
        ("jerk_long p95", "/jerk_long/p95", not_higher, 3),
        ("jerk_lat p95", "/jerk_lat/p95", not_higher, 3),
        ("accel peak", "/accel_peak", not_higher, 3),
        (
            "jerk jump ≤ ½",
            "/boundary_jump/jerk_jump_mean",
            |p, b| p <= 0.5 * b + 1e-12,
            4,
        ),
        ("NN std lower", "/endpoint_nn/std", |p, b| p < b, 4),
        (
            "feasible not lower",
            "/feasibility/feasible_ratio",
            |p, b| p >= b - 1e-12,
            3,
        ),
    ];
    let mut head: Vec<String> = vec!["Scenario".into()];
    head.extend(cols.iter().map(|c| c.0.to_string()));
    head.push("goal, no collision".into());
    let mut t = table_head(&head, 1);
    let mut held = [0usize; 7];
    let mut rows = 0;
    for (si, sc) in input.scenarios.iter().enumerate() {
        let mut cells = vec![format!("{} {}", sc.label, sc.name)];
        for (k, (_, ptr, holds, dec)) in cols.iter().enumerate() {
            let (p, b) = (
                input.getm("proposed", si, ptr),
                input.getm("baseline", si, ptr),
            );
            cells.push(match (p, b) {
                (Some(p), Some(b)) => {
                    let ok = holds(p, b);
                    held[k] += usize::from(ok);
                    format!(
                        "{} {} / {}",
                        if ok { "✓" } else { "✗" },
                        num(p, *dec),
                        num(b, *dec)
                    )
                }
                _ => "—".into(),
            });
        }
        let ok = |m: &str| {
            input.value(&Col::Method(m.into()), si, "/outcome/goal_reached")
                == Some(&Value::Bool(true))
                && input.value(&Col::Method(m.into()), si, "/outcome/collision")
                    == Some(&Value::Bool(false))
        };
        let both = ok("proposed") && ok("baseline");
        held[6] += usize::from(both);
        cells.push(format!(
            "{} P {} / B {}",
            if both { "✓" } else { "✗" },
            if ok("proposed") { "yes" } else { "no" },
            if ok("baseline") { "yes" } else { "no" }
        ));
        t.push_str(&table_row(&cells));
        rows += 1;
    }
    let mut last = vec!["holds on".to_string()];
    last.extend(held.iter().map(|h| format!("{h} of {rows}")));
    t.push_str(&table_row(&last));
    Some(t)
}

/// Table I of the report (sampled endpoints), for the README.
pub(crate) fn table_one(input: &Input) -> String {
    nn_table(input, "/endpoint_nn", false)
}

/// The failures table: files that did not load, runs that stopped with an
/// error, each with its reason.
fn failures(input: &Input, md: &mut String) {
    let _ = writeln!(md, "## Failures\n");
    let f = &input.batch.failures;
    if f.is_empty() {
        let _ = writeln!(md, "Every file loaded and every run finished.\n");
        return;
    }
    let loads = f.iter().filter(|x| x.method.is_none()).count();
    let _ = writeln!(
        md,
        "{loads} file{} did not load and {} run{} stopped with an error; the batch went on \
         without them (`--strict` makes this exit status 1).\n",
        if loads == 1 { "" } else { "s" },
        f.len() - loads,
        if f.len() - loads == 1 { "" } else { "s" },
    );
    let mut t = table_head(
        &[
            "File".into(),
            "Scenario".into(),
            "Method".into(),
            "Stage".into(),
            "Reason".into(),
        ],
        5,
    );
    for x in f {
        t.push_str(&table_row(&[
            x.file.replace('|', "\\|"),
            x.scenario.clone().unwrap_or_else(|| "—".into()),
            x.method.clone().unwrap_or_else(|| "all".into()),
            x.stage.outcome().to_string(),
            x.reason.replace('|', "\\|").replace(['\n', '\r'], " "),
        ]));
    }
    let _ = writeln!(md, "{t}");
}

/// The per-file outcome table and its counts per method.
fn outcomes(input: &Input, md: &mut String) {
    let _ = writeln!(md, "## Outcome per file\n");
    let rows = &input.batch.outcomes;
    let _ = writeln!(md, "{}", outcome::counts(rows, &input.methods));
    let _ = writeln!(md, "{}", outcome::table(rows));
}

fn experiment1(input: &Input, md: &mut String) {
    let _ = writeln!(md, "## Experiment 1: local smoothness\n");
    let _ = writeln!(
        md,
        "Jerk of the executed trajectory in the Frenet frame, statistics of |s⃛| and |d⃛| over all \
         executed steps (m/s³); acceleration peaks of the executed trajectory (m/s²); boundary \
         jumps |Δa|, |Δj| at t0 between each new plan and the previous one.\n"
    );
    let _ = writeln!(md, "### Longitudinal jerk |s⃛| (m/s³)\n");
    let _ = writeln!(
        md,
        "{}",
        input.stat_table(&[
            ("median", "/jerk_long/median", 3, true),
            ("IQR", "/jerk_long/iqr", 3, true),
            ("p95", "/jerk_long/p95", 3, true),
        ])
    );
    let _ = writeln!(md, "### Lateral jerk |d⃛| (m/s³)\n");
    let _ = writeln!(
        md,
        "{}",
        input.stat_table(&[
            ("median", "/jerk_lat/median", 3, true),
            ("IQR", "/jerk_lat/iqr", 3, true),
            ("p95", "/jerk_lat/p95", 3, true),
        ])
    );
    let _ = writeln!(
        md,
        "### Acceleration peaks (m/s²)\n\npeak a = max |a| (tangential and normal combined), a_long tangential, a_lat = v²κ.\n"
    );
    let _ = writeln!(
        md,
        "{}",
        input.stat_table(&[
            ("peak a", "/accel_peak", 3, true),
            ("peak a_long", "/accel_long_peak", 3, true),
            ("peak a_lat", "/accel_lat_peak", 3, true),
        ])
    );
    let _ = writeln!(
        md,
        "### Boundary jumps at replanning\n\nΔa = |a_new(t0) − a_old(t0)| (m/s²), Δj = |j_new(t0) − j_old(t0)| (m/s³), over the replanning steps.\n"
    );
    let _ = writeln!(
        md,
        "{}",
        input.stat_table(&[
            ("mean Δa", "/boundary_jump/accel_jump_mean", 3, true),
            ("mean Δj", "/boundary_jump/jerk_jump_mean", 3, true),
            ("max Δj", "/boundary_jump/jerk_jump_max", 3, true),
        ])
    );
    let _ = writeln!(md, "### Reading\n");
    let mut r = String::new();
    r.push_str(&input.reading("/jerk_long/median", "the median longitudinal jerk", 3));
    r.push_str(&input.reading("/jerk_long/iqr", "the IQR of the longitudinal jerk", 3));
    r.push_str(&input.reading("/jerk_lat/median", "the median lateral jerk", 3));
    r.push_str(&input.reading("/jerk_lat/iqr", "the IQR of the lateral jerk", 3));
    r.push_str(&input.reading("/accel_peak", "the acceleration peak", 3));
    r.push_str(&input.reading(
        "/boundary_jump/jerk_jump_mean",
        "the mean jerk jump at replanning",
        3,
    ));
    r.push_str(&input.reading(
        "/boundary_jump/accel_jump_mean",
        "the mean acceleration jump at replanning",
        3,
    ));
    let _ = writeln!(md, "{r}");
    for (si, p) in &input.figures.profiles {
        image(
            md,
            &format!(
                "Fig. 2 ({}): velocity, acceleration and jerk along s",
                input.scenarios[*si].label
            ),
            p,
        );
    }
    if let Some(p) = &input.figures.boxplot {
        image(md, "Fig. 3: boxplots of |s⃛| and |d⃛|", p);
    }
    if !input.figures.person.is_empty() {
        let _ = writeln!(
            md,
            "### The person's view\n\nSpeed, acceleration and the two jerks of the executed \
             trajectory over time, both methods in one figure per scenario: where each method \
             jolts the person holding the device, and when.\n"
        );
    }
    for (si, p) in &input.figures.person {
        image(
            md,
            &format!(
                "The person's view ({}): speed, acceleration and jerk over time",
                input.scenarios[*si].label
            ),
            p,
        );
    }
}

fn experiment2(input: &Input, md: &mut String) {
    let _ = writeln!(md, "## Experiment 2: endpoint density\n");
    let _ = writeln!(
        md,
        "Nearest-neighbour distance (m) between candidate endpoints (s, d) in the Frenet frame, \
         each candidate's endpoint at its own terminal time, all horizons of a cycle pooled, then \
         all cycles pooled (METRICS.md `endpoint_nn`). Layout of the paper's Table I; the std of \
         scenario means is the sample std (n − 1) of the per-scenario means, the average \
         within-scenario std the mean of the per-scenario stds.\n"
    );
    let _ = writeln!(md, "### Endpoint NN distance, sampled endpoints (m)\n");
    let _ = writeln!(md, "{}", nn_table(input, "/endpoint_nn", false));

    let refined: Vec<&String> = input
        .methods
        .iter()
        .filter(|m| {
            (0..input.scenarios.len())
                .any(|si| input.getm(m, si, "/endpoint_nn_refined/mean").is_some())
        })
        .collect();
    if refined.is_empty() {
        let _ = writeln!(
            md,
            "No method refined its endpoints, so the sampled endpoints are the trajectories' \
             endpoints.\n"
        );
    } else {
        let _ = writeln!(
            md,
            "### Endpoint NN distance, refined endpoints (m)\n\n{} move{} the endpoints in the \
             momentum-aware refinement (ALGORITHM.md §3); the same statistics of the refined \
             endpoints, Δ against the method's own sampled endpoints:\n",
            refined
                .iter()
                .map(|m| m.as_str())
                .collect::<Vec<_>>()
                .join(", "),
            if refined.len() == 1 { "s" } else { "" }
        );
        let _ = writeln!(md, "{}", nn_table(input, "/endpoint_nn_refined", true));
    }

    let _ = writeln!(md, "### Per horizon T\n");
    let _ = writeln!(
        md,
        "From `cycles.jsonl`: for each horizon T, the nearest neighbour among the endpoints of \
         the same T in the same cycle, pooled over cycles (mean ± std, m; n endpoints).\n"
    );
    let _ = writeln!(md, "{}", horizon_table(input));

    let _ = writeln!(md, "### Reading\n");
    let mut r = String::new();
    r.push_str(&input.reading(
        "/endpoint_nn/std",
        "the within-scenario std of the endpoint NN distance",
        3,
    ));
    r.push_str(&input.reading("/endpoint_nn/mean", "the mean endpoint NN distance", 3));
    r.push_str(&input.reading(
        "/endpoint_nn/cv",
        "the coefficient of variation (std/mean) of the endpoint NN distance",
        3,
    ));
    let reference = input.reference();
    for o in input.others() {
        let (ra, rb) = (
            across(input, reference, "/endpoint_nn"),
            across(input, o, "/endpoint_nn"),
        );
        if let (Some(a), Some(b)) = (ra.1, rb.1) {
            let _ = writeln!(
                r,
                "- Average within-scenario std: {} {} → {} {} ({}).",
                reference,
                num(a, 3),
                o,
                num(b, 3),
                rel_cell(rel(Some(b), Some(a), 3))
            );
        }
        if let (Some(a), Some(b)) = (ra.0, rb.0) {
            let _ = writeln!(
                r,
                "- Std of scenario means: {} {} → {} {} ({}).",
                reference,
                num(a, 3),
                o,
                num(b, 3),
                rel_cell(rel(Some(b), Some(a), 3))
            );
        }
    }
    let _ = writeln!(md, "{r}");
    for (si, p) in &input.figures.clusters {
        image(
            md,
            &format!(
                "Fig. 4 ({}): candidate endpoints and the selected trajectory at one cycle",
                input.scenarios[*si].label
            ),
            p,
        );
    }
    if let Some(p) = &input.figures.nn_hist {
        image(md, "Fig. 5: endpoint NN distance histograms", p);
    }
}

/// (std of scenario means, mean within-scenario std) of `base` for one source.
fn across(input: &Input, m: &str, base: &str) -> (Option<f64>, Option<f64>) {
    let col = if m == "peer" {
        Col::Peer
    } else {
        Col::Method(m.to_string())
    };
    across_col(input, &col, base)
}

fn across_col(input: &Input, col: &Col, base: &str) -> (Option<f64>, Option<f64>) {
    let means: Vec<f64> = (0..input.scenarios.len())
        .filter_map(|si| input.get(col, si, &format!("{base}/mean")))
        .collect();
    let stds: Vec<f64> = (0..input.scenarios.len())
        .filter_map(|si| input.get(col, si, &format!("{base}/std")))
        .collect();
    (sample_std(&means), mean(&stds))
}

/// Table I: Scenario | Method | Mean ± Std | Min | Max | Δ mean | Δ std.
/// `own` compares each method with its own sampled endpoints instead of the
/// reference method.
fn nn_table(input: &Input, base: &str, own: bool) -> String {
    let reference = input.reference().to_string();
    let mut t = table_head(
        &[
            "Scenario".into(),
            "Method".into(),
            "Mean ± Std".into(),
            "Min".into(),
            "Max".into(),
            "Δ mean".into(),
            "Δ std".into(),
        ],
        2,
    );
    let cols: Vec<Col> = input
        .cols()
        .into_iter()
        .filter(|c| {
            (0..input.scenarios.len()).any(|si| input.get(c, si, &format!("{base}/mean")).is_some())
        })
        .collect();
    let p = |k: &str| format!("{base}/{k}");
    for si in 0..input.scenarios.len() {
        let mut first = true;
        for c in &cols {
            let Some(mean) = input.get(c, si, &p("mean")) else {
                continue;
            };
            let std = input.get(c, si, &p("std"));
            let (dm, ds) = match c {
                Col::Method(m) if own => (
                    rel(Some(mean), input.getm(m, si, "/endpoint_nn/mean"), 3),
                    rel(std, input.getm(m, si, "/endpoint_nn/std"), 3),
                ),
                Col::Method(m) if *m != reference => (
                    rel(Some(mean), input.getm(&reference, si, &p("mean")), 3),
                    rel(std, input.getm(&reference, si, &p("std")), 3),
                ),
                _ => (None, None),
            };
            t.push_str(&table_row(&[
                if first {
                    input.scenario_cell(si)
                } else {
                    String::new()
                },
                Input::col_label(c).to_string(),
                format!(
                    "{} ± {}",
                    num(mean, 3),
                    std.map_or_else(|| "—".to_string(), |s| num(s, 3))
                ),
                input.cell(c, si, &p("min"), 3),
                input.cell(c, si, &p("max"), 3),
                rel_cell(dm),
                rel_cell(ds),
            ]));
            first = false;
        }
    }
    for (k, label) in [
        (0, "Std of scenario means"),
        (1, "Avg. within-scenario Std"),
    ] {
        let mut first = true;
        let ref_v = {
            let v = across_col(input, &Col::Method(reference.clone()), base);
            if k == 0 { v.0 } else { v.1 }
        };
        for c in &cols {
            let v = across_col(input, c, base);
            let v = if k == 0 { v.0 } else { v.1 };
            let d = match c {
                Col::Method(m) if *m != reference && !own => rel(v, ref_v, 3),
                _ => None,
            };
            t.push_str(&table_row(&[
                if first {
                    label.to_string()
                } else {
                    String::new()
                },
                Input::col_label(c).to_string(),
                v.map_or_else(|| "—".to_string(), |x| num(x, 3)),
                "—".into(),
                "—".into(),
                "—".into(),
                rel_cell(d),
            ]));
            first = false;
        }
    }
    t
}

fn horizon_table(input: &Input) -> String {
    let reference = input.reference().to_string();
    let others = input.others();
    let refining: Vec<&String> = input
        .methods
        .iter()
        .filter(|m| {
            input
                .horizons
                .iter()
                .any(|((_, mm), h)| mm == *m && h.iter().any(|x| x.refined.is_some()))
        })
        .collect();
    let mut head = vec!["Scenario".to_string(), "T (s)".to_string()];
    for m in &input.methods {
        head.push(format!("{} sampled", short(m)));
    }
    for o in &others {
        head.push(format!("Δ std {}", short(o)));
    }
    for m in &refining {
        head.push(format!("{} refined", short(m)));
    }
    let mut t = table_head(&head, 2);
    let cell = |h: Option<&HorizonNn>, refined: bool| -> String {
        let Some(h) = h else {
            return "—".to_string();
        };
        let e = if refined { h.refined } else { Some(h.sampled) };
        e.map_or_else(
            || "—".to_string(),
            |e| format!("{} ± {} ({})", num(e.mean, 3), num(e.std, 3), h.count),
        )
    };
    for si in 0..input.scenarios.len() {
        let find = |m: &str, key: i64| -> Option<&HorizonNn> {
            input
                .horizons
                .get(&(si, m.to_string()))?
                .iter()
                .find(|h| (h.t * 1000.0).round() as i64 == key)
        };
        let keys: BTreeSet<i64> = input
            .methods
            .iter()
            .filter_map(|m| input.horizons.get(&(si, m.clone())))
            .flatten()
            .map(|h| (h.t * 1000.0).round() as i64)
            .collect();
        for (k, key) in keys.iter().enumerate() {
            let mut row = vec![
                if k == 0 {
                    input.scenario_cell(si)
                } else {
                    String::new()
                },
                num(*key as f64 / 1000.0, 2),
            ];
            for m in &input.methods {
                row.push(cell(find(m, *key), false));
            }
            for o in &others {
                row.push(rel_cell(rel(
                    find(o, *key).map(|h| h.sampled.std),
                    find(&reference, *key).map(|h| h.sampled.std),
                    3,
                )));
            }
            for m in &refining {
                row.push(cell(find(m, *key), true));
            }
            t.push_str(&table_row(&row));
        }
    }
    t
}

fn experiment3(input: &Input, md: &mut String) {
    let _ = writeln!(md, "## Experiment 3: feasibility and safety\n");
    let _ = writeln!(
        md,
        "Shares of all candidates over all cycles (METRICS.md `feasibility`); a candidate can \
         fail several checks, so the reasons need not add up to 1 − feasible ratio.\n"
    );
    let _ = writeln!(md, "### Feasible ratio\n");
    let _ = writeln!(
        md,
        "{}",
        input.stat_table(&[
            ("feasible", "/feasibility/feasible_ratio", 4, true),
            ("candidates", "/feasibility/candidates", 0, true),
        ])
    );
    let cols = input.cols();
    let reference = input.reference().to_string();
    let others = input.others();
    let shown: Vec<(&str, &str)> = REASONS
        .iter()
        .copied()
        .filter(|(k, _)| {
            (0..input.scenarios.len()).any(|si| {
                cols.iter().any(|c| {
                    input
                        .get(c, si, &format!("/feasibility/infeasible_rate/{k}"))
                        .is_some_and(|v| v > 0.0)
                })
            })
        })
        .collect();
    let zero: Vec<&str> = REASONS
        .iter()
        .filter(|r| !shown.contains(r))
        .map(|r| r.1)
        .collect();
    let _ = writeln!(md, "### Infeasibility rate per reason\n");
    let mut head = vec!["Scenario".to_string(), "Reason".to_string()];
    for c in &cols {
        head.push(Input::col_label(c).to_string());
    }
    for o in &others {
        head.push(format!("Δ {}", short(o)));
    }
    let mut t = table_head(&head, 2);
    for si in 0..input.scenarios.len() {
        for (k, (key, label)) in shown.iter().enumerate() {
            let p = format!("/feasibility/infeasible_rate/{key}");
            let mut row = vec![
                if k == 0 {
                    input.scenario_cell(si)
                } else {
                    String::new()
                },
                (*label).to_string(),
            ];
            for c in &cols {
                row.push(input.cell(c, si, &p, 4));
            }
            for o in &others {
                row.push(rel_cell(rel(
                    input.getm(o, si, &p),
                    input.getm(&reference, si, &p),
                    4,
                )));
            }
            t.push_str(&table_row(&row));
        }
    }
    let _ = writeln!(md, "{t}");
    if !zero.is_empty() {
        let _ = writeln!(
            md,
            "Reasons at 0 for every run (omitted): {}.\n",
            zero.join(", ")
        );
    }
    let _ = writeln!(md, "### Outcome\n");
    let _ = writeln!(
        md,
        "{}",
        input.stat_table(&[
            ("goal", "/outcome/goal_reached", 0, false),
            ("collision", "/outcome/collision", 0, false),
            ("time (s)", "/outcome/time_s", 1, true),
            ("emergency cycles", "/outcome/emergency_cycles", 0, true),
            ("min clearance (m)", "/outcome/min_clearance", 3, true),
            ("mean speed (m/s)", "/outcome/mean_speed", 3, true),
        ])
    );
    let _ = writeln!(
        md,
        "\"no obstacle\": the metrics file holds its sentinel (1e9 m) for a run without obstacles.\n"
    );
    let _ = writeln!(md, "### Timing\n");
    let _ = writeln!(
        md,
        "{}",
        input.stat_table(&[
            ("cycle ms median", "/timing/cycle_ms_median", 2, true),
            ("cycle ms p95", "/timing/cycle_ms_p95", 2, true),
            ("candidates/cycle", "/timing/candidates_median", 0, true),
        ])
    );
    let _ = writeln!(
        md,
        "{}{}\n",
        if input.jobs == 1 {
            "Amble's timings are single-threaded (`--jobs 1`)."
        } else {
            "Amble's timings were taken with several runs in parallel (`--jobs` > 1): not single-threaded figures."
        },
        if input.peer.is_some() {
            " The peer's timing includes its Python layer and used 2 threads (its file's `timing.threads`)."
        } else {
            ""
        }
    );
    let _ = writeln!(md, "### Reading\n");
    let mut r = String::new();
    r.push_str(&input.reading("/feasibility/feasible_ratio", "the feasible ratio", 4));
    for (key, label) in &shown {
        r.push_str(&input.reading(
            &format!("/feasibility/infeasible_rate/{key}"),
            &format!("the {label} infeasibility rate"),
            4,
        ));
    }
    let mut failures = Vec::new();
    // collisions in motion, at rest (`outcome.collision_at_rest`)
    let mut collisions = [0usize; 2];
    for si in 0..input.scenarios.len() {
        for m in &input.methods {
            let col = Col::Method(m.clone());
            let goal = input
                .value(&col, si, "/outcome/goal_reached")
                .and_then(Value::as_bool);
            let coll = input
                .value(&col, si, "/outcome/collision")
                .and_then(Value::as_bool);
            let at_rest = input
                .value(&col, si, "/outcome/collision_at_rest")
                .and_then(Value::as_bool)
                == Some(true);
            if coll == Some(true) {
                collisions[usize::from(at_rest)] += 1;
            }
            if goal == Some(false) || coll == Some(true) {
                failures.push(format!(
                    "{} / {}{}{}",
                    input.scenarios[si].label,
                    m,
                    if goal == Some(false) {
                        ": goal not reached"
                    } else {
                        ""
                    },
                    match (coll == Some(true), at_rest) {
                        (true, true) => ", collision at rest",
                        (true, false) => ", collision",
                        _ => "",
                    }
                ));
            }
        }
    }
    if collisions.iter().any(|&n| n > 0) {
        let _ = writeln!(
            r,
            "- Collisions: {} in motion, {} at rest (device below 0.05 m/s: something ran into it).",
            collisions[0], collisions[1]
        );
    }
    if failures.is_empty() {
        let _ = writeln!(r, "- Every run reached its goal without a collision.");
    } else {
        let _ = writeln!(
            r,
            "- Runs that did not reach the goal or collided: {}.",
            failures.join("; ")
        );
    }
    let _ = writeln!(md, "{r}");
    if let Some(p) = &input.figures.feasible {
        image(md, "Fig. 6a: feasible ratio", p);
    }
    if let Some(p) = &input.figures.reasons {
        image(md, "Fig. 6b: infeasibility rate per reason", p);
    }
    for (si, p) in &input.figures.top_views {
        image(
            md,
            &format!(
                "Top view ({}): executed paths over the map",
                input.scenarios[*si].label
            ),
            p,
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use amble_eval::Metrics;

    fn metrics(scenario: &str, method: &str, k: f64) -> Value {
        let mut m = Metrics {
            scenario: scenario.into(),
            method: method.into(),
            ..Metrics::default()
        };
        m.jerk_long.median = 0.123_456 * k;
        m.jerk_long.iqr = 0.5 * k;
        m.jerk_long.p95 = 2.0 + k;
        m.jerk_lat.median = 0.01 * k;
        m.accel_peak = 1.5 * k;
        m.boundary_jump.jerk_jump_mean = 0.7 / k;
        m.endpoint_nn.mean = 0.5 + 0.01 * k;
        m.endpoint_nn.std = 0.2 / k;
        m.endpoint_nn.min = 0.1;
        m.endpoint_nn.max = 0.9 + 0.001 * k;
        m.feasibility.feasible_ratio = 0.55 + 0.01 * k;
        m.feasibility.candidates = 1000;
        m.feasibility.infeasible_rate.curvature_rate = 0.04 / k;
        m.outcome.goal_reached = true;
        serde_json::to_value(m).unwrap()
    }

    fn input() -> Input {
        let scenarios = ["s_one", "s_two"];
        let mut map = BTreeMap::new();
        for (si, s) in scenarios.iter().enumerate() {
            map.insert(
                (si, "baseline".to_string()),
                metrics(s, "baseline", 1.0 + si as f64),
            );
            map.insert(
                (si, "proposed".to_string()),
                metrics(s, "proposed", 2.0 + si as f64),
            );
        }
        let mut peer = BTreeMap::new();
        peer.insert(
            0,
            serde_json::json!({"jerk_long": {"median": 0.8317, "iqr": 2.9, "p95": 10.5},
                               "endpoint_nn": {"mean": 0.1218, "std": 0.1666, "min": 0.0, "max": 0.75},
                               "feasibility": {"feasible_ratio": 0.5692, "infeasible_rate": {"curvature_rate": 0.4277}}}),
        );
        Input {
            scenarios: scenarios
                .iter()
                .enumerate()
                .map(|(i, s)| ScenarioRow {
                    label: format!("S{}", i + 1),
                    file: format!("{s}.toml"),
                    name: (*s).to_string(),
                    format: "walkway".into(),
                    device: "walker".into(),
                })
                .collect(),
            methods: vec!["baseline".into(), "proposed".into()],
            metrics: map,
            horizons: BTreeMap::new(),
            peer: Some(PeerInput {
                run: "replan1_gt".into(),
                by_scenario: peer,
            }),
            jobs: 1,
            replan: 1,
            run_seconds: 1.0,
            figures: Figures::default(),
            batch: Batch::default(),
        }
    }

    /// The rows of the first table after the line containing `heading`.
    fn table(md: &str, heading: &str) -> Vec<Vec<String>> {
        md.lines()
            .skip_while(|l| !l.contains(heading))
            .skip(1)
            .skip_while(|l| !l.starts_with('|'))
            .take_while(|l| l.starts_with('|'))
            .map(|l| {
                l.trim_matches('|')
                    .split('|')
                    .map(|c| c.trim().to_string())
                    .collect()
            })
            .collect()
    }

    fn f(v: &Value, p: &str, dec: usize) -> String {
        num(v.pointer(p).unwrap().as_f64().unwrap(), dec)
    }

    #[test]
    fn table_cells_are_the_metrics_values() {
        let input = input();
        let md = build(&input);
        // Experiment 1: header, rule, then one row per scenario
        let t = table(&md, "### Longitudinal jerk");
        assert_eq!(t[0][..4], ["Scenario", "median F", "median B", "median P"]);
        for si in 0..2 {
            let b = &input.metrics[&(si, "baseline".to_string())];
            let p = &input.metrics[&(si, "proposed".to_string())];
            let row = &t[2 + si];
            assert_eq!(row[0], format!("S{} {}", si + 1, ["s_one", "s_two"][si]));
            assert_eq!(row[2], f(b, "/jerk_long/median", 3));
            assert_eq!(row[3], f(p, "/jerk_long/median", 3));
            let (bv, pv) = (
                b["jerk_long"]["median"].as_f64().unwrap(),
                p["jerk_long"]["median"].as_f64().unwrap(),
            );
            assert_eq!(row[4], format!("{:+.1} %", 100.0 * (pv - bv) / bv));
            assert_eq!(row[6], f(b, "/jerk_long/iqr", 3));
            assert_eq!(row[10], f(b, "/jerk_long/p95", 3));
            assert_eq!(row[11], f(p, "/jerk_long/p95", 3));
        }
        assert_eq!(t[2][1], "0.832");
        assert_eq!(t[3][1], "—");

        // Experiment 2, Table I layout
        let t = table(&md, "### Endpoint NN distance, sampled");
        let b0 = &input.metrics[&(0, "baseline".to_string())];
        let p1 = &input.metrics[&(1, "proposed".to_string())];
        assert_eq!(t[2][1], "F");
        assert_eq!(t[2][2], "0.122 ± 0.167");
        assert_eq!(t[3][1], "B");
        assert_eq!(
            t[3][2],
            format!(
                "{} ± {}",
                f(b0, "/endpoint_nn/mean", 3),
                f(b0, "/endpoint_nn/std", 3)
            )
        );
        assert_eq!(t[3][3], f(b0, "/endpoint_nn/min", 3));
        assert_eq!(t[3][4], f(b0, "/endpoint_nn/max", 3));
        let last_p = t
            .iter()
            .rposition(|r| r[1] == "P" && r[0].is_empty() && r[3] != "—")
            .unwrap();
        assert_eq!(
            t[last_p][2],
            format!(
                "{} ± {}",
                f(p1, "/endpoint_nn/mean", 3),
                f(p1, "/endpoint_nn/std", 3)
            )
        );
        // std of scenario means (sample std) and average within-scenario std
        let means: Vec<f64> = (0..2)
            .map(|si| {
                input.metrics[&(si, "proposed".to_string())]["endpoint_nn"]["mean"]
                    .as_f64()
                    .unwrap()
            })
            .collect();
        let stds: Vec<f64> = (0..2)
            .map(|si| {
                input.metrics[&(si, "proposed".to_string())]["endpoint_nn"]["std"]
                    .as_f64()
                    .unwrap()
            })
            .collect();
        let m = 0.5 * (means[0] + means[1]);
        let sd = (((means[0] - m).powi(2) + (means[1] - m).powi(2)) / 1.0).sqrt();
        let row = t
            .iter()
            .position(|r| r[0] == "Std of scenario means")
            .unwrap();
        let p_row = &t[row..].iter().find(|r| r[1] == "P").unwrap();
        assert_eq!(p_row[2], num(sd, 3));
        let row = t
            .iter()
            .position(|r| r[0] == "Avg. within-scenario Std")
            .unwrap();
        let p_row = &t[row..].iter().find(|r| r[1] == "P").unwrap();
        assert_eq!(p_row[2], num(0.5 * (stds[0] + stds[1]), 3));

        // Experiment 3
        let t = table(&md, "### Feasible ratio");
        for si in 0..2 {
            let b = &input.metrics[&(si, "baseline".to_string())];
            let p = &input.metrics[&(si, "proposed".to_string())];
            assert_eq!(t[2 + si][2], f(b, "/feasibility/feasible_ratio", 4));
            assert_eq!(t[2 + si][3], f(p, "/feasibility/feasible_ratio", 4));
        }
        let t = table(&md, "### Infeasibility rate per reason");
        let row = t.iter().find(|r| r[1] == "curvature rate").unwrap();
        assert_eq!(row[2], "0.4277");
        assert_eq!(
            row[3],
            f(b0, "/feasibility/infeasible_rate/curvature_rate", 4)
        );
        assert!(md.contains("Reasons at 0 for every run (omitted): velocity"));
    }

    #[test]
    fn readings_follow_the_numbers() {
        let mut input = input();
        let md = build(&input);
        // proposed's jerk_long median is higher in both synthetic scenarios
        assert!(md.contains("proposed raises the median longitudinal jerk on 2 of 2 scenarios"));
        assert!(
            md.contains("proposed lowers the mean jerk jump at replanning on 2 of 2 scenarios")
        );
        // flip one scenario: the sentence changes with the numbers
        let p = input.metrics.get_mut(&(0, "proposed".to_string())).unwrap();
        p["jerk_long"]["median"] = serde_json::json!(0.0001);
        let md = build(&input);
        assert!(md.contains(
            "proposed is mixed on the median longitudinal jerk: lower on 1 of 2 scenarios, higher on 1"
        ));
    }

    #[test]
    fn collisions_at_rest_are_counted_apart() {
        let mut input = input();
        assert!(!build(&input).contains("- Collisions:"));
        for (key, at_rest) in [((0, "baseline"), false), ((1, "proposed"), true)] {
            let m = input.metrics.get_mut(&(key.0, key.1.to_string())).unwrap();
            m["outcome"]["collision"] = true.into();
            m["outcome"]["collision_at_rest"] = at_rest.into();
        }
        let md = build(&input);
        assert!(md.contains("- Collisions: 1 in motion, 1 at rest"), "{md}");
        assert!(md.contains("S1 / baseline, collision;"), "{md}");
        assert!(md.contains("S2 / proposed, collision at rest"), "{md}");
    }
}

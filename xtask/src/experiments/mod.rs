//! `cargo xtask experiments` and `cargo xtask report`: the paper's three
//! experiments (smoothness, endpoint density, feasibility) on a set of
//! scenarios and methods, run in closed loop, written as result files, one
//! `summary.json`, SVG figures and a `report.md` whose tables are built from
//! the written `metrics.json` files (issue 5); at scale, a file that does
//! not load or a run that fails is recorded with its reason and the batch
//! goes on, `--shard I/N` runs one slice of the list, and `report` merges
//! shard folders into one report (issue 11).
//!
//! The work is split in stages: [`run_all`] runs every (scenario, method)
//! pair of the shard and writes its files; [`write_report`] merges the
//! summaries of one or more folders ([`summary::merge`]), reads every run
//! back ([`load_run`]) and turns what was read into `summary.json`, the
//! [`figures`], the [`report`](mod@report) and the [`outcome`] table. A whole run is the
//! report stage over its own folder, so one unsharded run and the merge of
//! its shards give the same content.

mod figures;
mod outcome;
mod report;
mod sets;
mod shard;
mod summary;

use std::collections::{BTreeMap, HashMap};
use std::panic::AssertUnwindSafe;
use std::path::{Path, PathBuf};
use std::time::Instant;

use amble::scenario::{Format, Scenario};
use amble::{Method, Planner, PlannerConfig};
use amble_eval::metrics::{EndpointNn, nearest_neighbour_distances};
use anyhow::{Context, Result, bail};
use rayon::prelude::*;

use shard::Shard;
use summary::{BatchTiming, Failure, FileEntry, Source, Stage, Summary};

/// Command-line arguments of `cargo xtask experiments`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// CommonRoad XML / walkway TOML files or folders of them; default: the
    /// set `--set` names in `scenarios/sets.toml`.
    #[arg(long, num_args = 1..)]
    scenarios: Vec<PathBuf>,
    /// Which set of `scenarios/sets.toml` to run when `--scenarios` is not
    /// given: `report` (the paper's three low-speed T-junctions with the
    /// car, walkways no default was tuned on) or `tuning` (the scenarios
    /// defaults are chosen on).
    #[arg(long, value_enum, default_value = "report")]
    set: sets::Which,
    /// Comma-separated methods: baseline, proposed, regulation_only, momentum_only.
    #[arg(long, value_delimiter = ',', default_value = "baseline,proposed")]
    methods: Vec<String>,
    /// Output folder (relative paths from the workspace root).
    #[arg(long, default_value = "target/experiments")]
    out: PathBuf,
    /// Runs in parallel (timing figures are single-threaded only with 1).
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// A results file shaped like `../shared/baseline/peer.json`: adds a
    /// Frenetix column.
    #[arg(long)]
    peer: Option<PathBuf>,
    /// Replan every N steps.
    #[arg(long, default_value_t = 1)]
    replan: usize,
    /// Stop every run after this many steps (quick checks; the outcome is
    /// then a time-out unless the goal came first).
    #[arg(long)]
    max_steps: Option<usize>,
    /// Run only the I-th of N disjoint slices of the scenario list (file k,
    /// from 0, is in slice k mod N + 1); merge the slices' folders with
    /// `cargo xtask report`.
    #[arg(long, value_parser = clap::value_parser!(Shard))]
    shard: Option<Shard>,
    /// Exit with status 1 if a file failed to load or a run failed (the
    /// report is written either way).
    #[arg(long)]
    strict: bool,
    /// Write no figures (large batches; the tables do not need them).
    #[arg(long)]
    no_figures: bool,
    /// Also write the per-file outcome table (file, goal kind, method,
    /// outcome, reason) as a Markdown page to this file (relative paths
    /// from the workspace root), e.g. `docs/CORPUS.md`.
    #[arg(long)]
    table: Option<PathBuf>,
    /// Also rewrite the README's generated blocks (the claims table and
    /// Table I, between their `<!-- experiments:… -->` markers) and
    /// `docs/figures/fig6a_feasible_ratio.svg` from this run: how the
    /// README's experiment tables are made (`cargo xtask experiments --peer
    /// ../shared/baseline/peer.json --docs`).
    #[arg(long)]
    docs: bool,
}

/// Command-line arguments of `cargo xtask report`.
#[derive(clap::Args, Debug)]
pub struct ReportArgs {
    /// Folders written by `cargo xtask experiments` (the shards of one
    /// batch, or one whole run), relative paths from the workspace root.
    #[arg(required = true, num_args = 1..)]
    dirs: Vec<PathBuf>,
    /// Output folder for the merged summary.json, report.md and figures
    /// (the run folders stay where they are).
    #[arg(long, default_value = "target/report")]
    out: PathBuf,
    /// As for `experiments`: adds a Frenetix column.
    #[arg(long)]
    peer: Option<PathBuf>,
    /// Exit with status 1 if any file failed to load or any run failed.
    #[arg(long)]
    strict: bool,
    /// Write no figures.
    #[arg(long)]
    no_figures: bool,
    /// Also write the per-file outcome table to this file.
    #[arg(long)]
    table: Option<PathBuf>,
}

/// One candidate's endpoint in a kept cycle.
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub(crate) struct ClusterPoint {
    /// Sampled endpoint `s(T)`, m.
    pub s_end: f64,
    /// Sampled endpoint `d(T)`, m.
    pub d_end: f64,
    /// Refined endpoint `s(T)`, m.
    pub s_end_refined: f64,
    /// Refined endpoint `d(T)`, m.
    pub d_end_refined: f64,
    /// Whether the candidate passed every check.
    pub feasible: bool,
}

/// One representative planning cycle kept for the cluster figure, written
/// as `cluster.json` beside the run's other files.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub(crate) struct ClusterSnapshot {
    /// Step of the cycle.
    pub step: usize,
    /// Time of the cycle, s.
    pub t: f64,
    /// Every candidate of the cycle.
    pub candidates: Vec<ClusterPoint>,
    /// The selected trajectory in the Frenet frame, `(s, d)`, m.
    pub selected: Vec<(f64, f64)>,
}

/// One executed state as read back from `trajectory.csv`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct TrajRow {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub v: f64,
    pub a: f64,
    pub s: f64,
    pub s_ddd: f64,
    pub d_ddd: f64,
}

/// Endpoint nearest-neighbour statistics of one horizon T.
#[derive(Debug, Clone, Copy)]
pub(crate) struct HorizonNn {
    /// Horizon, s.
    pub t: f64,
    /// Endpoints (candidates) pooled over cycles.
    pub count: usize,
    /// Sampled endpoints.
    pub sampled: EndpointNn,
    /// Refined endpoints (methods that refine).
    pub refined: Option<EndpointNn>,
}

/// Everything read back about one (scenario, method) run.
#[derive(Debug, Clone)]
pub(crate) struct RunData {
    /// `metrics.json` as written.
    pub metrics: serde_json::Value,
    /// `trajectory.csv`.
    pub traj: Vec<TrajRow>,
    /// Pooled endpoint NN distances (sampled), from `cycles.jsonl`.
    pub nn: Vec<f64>,
    /// Per horizon, from `cycles.jsonl`.
    pub horizons: Vec<HorizonNn>,
    /// `cluster.json`, where written.
    pub cluster: Option<ClusterSnapshot>,
}

/// A scenario of the report with its short label.
pub(crate) struct Entry {
    /// `S1`, `S2`, …
    pub label: String,
    /// The file as given.
    pub file: String,
    /// The loaded scenario.
    pub scenario: Scenario,
    /// The device profile's name.
    pub device: String,
}

/// Peer figures for the report (`--peer`).
pub(crate) struct Peer {
    /// Which run of the file was used.
    pub run: String,
    /// Per scenario name, the peer's metrics object.
    pub by_scenario: BTreeMap<String, serde_json::Value>,
}

/// A file of this shard that loaded, to be run.
struct Job {
    /// Position in the whole list.
    index: usize,
    /// The path as given.
    file: String,
    /// Its result folder under the output folder.
    folder: String,
    /// The loaded scenario.
    scenario: Scenario,
}

/// What the report stage is asked for.
struct ReportOptions {
    peer: Option<Peer>,
    figures: bool,
    table: Option<PathBuf>,
    /// Rewrite the README's generated blocks and its Fig. 6a copy.
    docs: bool,
    /// The command line, for the report and the table page.
    command: String,
}

/// A path from the command line: relative ones from the workspace root.
fn from_root(p: &Path) -> PathBuf {
    if p.is_absolute() {
        p.to_path_buf()
    } else {
        crate::root().join(p)
    }
}

/// `cargo xtask …` as invoked.
fn command_line() -> String {
    let args: Vec<String> = std::env::args().skip(1).collect();
    format!("cargo xtask {}", args.join(" "))
}

/// Runs the experiments (of one shard, with `--shard`) and writes the
/// report of what ran.
pub fn run(args: &Args) -> Result<()> {
    let started = Instant::now();
    if args.jobs == 0 {
        bail!("--jobs must be at least 1");
    }
    if args.replan == 0 {
        bail!("--replan must be at least 1");
    }
    if args.max_steps == Some(0) {
        bail!("--max-steps must be at least 1");
    }
    let methods = parse_methods(&args.methods)?;
    let out = from_root(&args.out);
    let peer = args
        .peer
        .as_deref()
        .map(|p| load_peer(p, args.replan))
        .transpose()?;
    let all = scenario_files(&args.scenarios, args.set)?;
    let total = all.len();
    let mine: Vec<(usize, PathBuf)> = all
        .into_iter()
        .enumerate()
        .filter(|(k, _)| args.shard.is_none_or(|s| s.holds(*k)))
        .collect();
    let (jobs, files, mut failures) = load_jobs(&mine);
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    failures.extend(run_all(
        &jobs,
        &methods,
        &out,
        args.jobs,
        &RunSettings {
            replan: args.replan,
            max_steps: args.max_steps,
            keep_cluster: !args.no_figures,
        },
    )?);
    let run_s = started.elapsed().as_secs_f64();
    let mut summary = Summary {
        shard: args.shard.map(|s| s.to_string()),
        files_total: total,
        methods: methods.iter().map(|m| m.name().to_string()).collect(),
        replan: args.replan,
        max_steps: args.max_steps,
        files,
        failures,
        runs: Vec::new(),
        timing: BatchTiming {
            run_seconds: run_s,
            jobs: args.jobs,
        },
    };
    summary.sort_failures();
    let cache = jobs.into_iter().map(|j| (j.index, j.scenario)).collect();
    let report = write_report(
        &[Source {
            dir: out.clone(),
            summary,
        }],
        &out,
        cache,
        &ReportOptions {
            peer,
            figures: !args.no_figures,
            table: args.table.as_deref().map(from_root),
            docs: args.docs,
            command: command_line(),
        },
    )?;
    println!(
        "{} runs in {:.0} s ({} job{}), report {:.0} s in total: {}",
        report.finished,
        run_s,
        args.jobs,
        if args.jobs == 1 { "" } else { "s" },
        started.elapsed().as_secs_f64(),
        report.path.display()
    );
    report.check(args.strict)
}

/// `cargo xtask report DIR…`: one report over the folders of a batch's shards.
pub fn report(args: &ReportArgs) -> Result<()> {
    let mut sources = Vec::new();
    for d in &args.dirs {
        let dir = from_root(d);
        let summary = Summary::read(&dir)?;
        sources.push(Source { dir, summary });
    }
    let out = from_root(&args.out);
    std::fs::create_dir_all(&out).with_context(|| format!("creating {}", out.display()))?;
    let replan = sources.first().map_or(1, |s| s.summary.replan);
    let peer = args
        .peer
        .as_deref()
        .map(|p| load_peer(p, replan))
        .transpose()?;
    let report = write_report(
        &sources,
        &out,
        BTreeMap::new(),
        &ReportOptions {
            peer,
            figures: !args.no_figures,
            table: args.table.as_deref().map(from_root),
            docs: false,
            command: command_line(),
        },
    )?;
    println!(
        "{} runs from {} folder{}: {}",
        report.finished,
        sources.len(),
        if sources.len() == 1 { "" } else { "s" },
        report.path.display()
    );
    report.check(args.strict)
}

fn format_name(f: Format) -> &'static str {
    match f {
        Format::Walkway => "walkway",
        _ => "CommonRoad",
    }
}

fn parse_methods(names: &[String]) -> Result<Vec<Method>> {
    let mut out: Vec<Method> = Vec::new();
    for n in names {
        let m: Method = n
            .trim()
            .parse()
            .map_err(|e: String| anyhow::anyhow!("--methods: {e}"))?;
        if !out.contains(&m) {
            out.push(m);
        }
    }
    if out.is_empty() {
        bail!("--methods: no method given");
    }
    Ok(out)
}

/// Scenario files given on the command line (folders expanded, sorted), or
/// the set `which` of `scenarios/sets.toml`.
fn scenario_files(given: &[PathBuf], which: sets::Which) -> Result<Vec<PathBuf>> {
    let root = crate::root();
    if given.is_empty() {
        return Ok(sets::Sets::load(&root)?.get(which).to_vec());
    }
    let mut files = Vec::new();
    for g in given {
        if g.is_dir() {
            let found = files_in(g)?;
            if found.is_empty() {
                bail!("no .xml or .toml scenario in {}", g.display());
            }
            files.extend(found);
        } else if g.is_file() {
            files.push(g.clone());
        } else {
            bail!("{}: no such file or folder", g.display());
        }
    }
    Ok(files)
}

fn files_in(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml" || x == "xml"))
        .collect();
    files.sort();
    Ok(files)
}

/// An error and its causes on one line, leaving out a cause whose text the
/// message before it already ends with (errors that print their source).
fn one_line(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        if !text.ends_with(&c) {
            if !text.is_empty() {
                text.push_str(": ");
            }
            text.push_str(&c);
        }
    }
    text.replace(['\n', '\r'], " ")
}

/// The text of a caught panic.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(no message)".to_string())
}

/// Loads the shard's files: the ones that load become jobs (each with its
/// result folder, [`summary::folders`]); the others become failures.
fn load_jobs(files: &[(usize, PathBuf)]) -> (Vec<Job>, Vec<FileEntry>, Vec<Failure>) {
    let mut jobs: Vec<Job> = Vec::new();
    let mut entries = Vec::new();
    let mut failures = Vec::new();
    for (index, f) in files {
        let file = f.display().to_string();
        let mut entry = FileEntry {
            index: *index,
            file: file.clone(),
            path: std::fs::canonicalize(f).unwrap_or_else(|_| f.clone()),
            scenario: None,
            format: None,
            device: None,
            goal_kind: None,
        };
        let loaded = std::panic::catch_unwind(|| {
            amble::scenario::load(f).map_err(|e| e.to_string().replace(['\n', '\r'], " "))
        });
        let reason = match loaded {
            Ok(Ok(scenario)) => {
                entry.scenario = Some(scenario.name.clone());
                entry.format = Some(format_name(scenario.format).to_string());
                entry.device = Some(amble_eval::default_device(&scenario).name.clone());
                entry.goal_kind = Some(scenario.task.goal.kind.name().to_string());
                jobs.push(Job {
                    index: *index,
                    file: file.clone(),
                    folder: String::new(),
                    scenario,
                });
                None
            }
            Ok(Err(e)) => Some(e),
            Err(p) => Some(format!("the loader panicked: {}", panic_text(p.as_ref()))),
        };
        if let Some(reason) = reason {
            failures.push(Failure {
                index: *index,
                file,
                scenario: None,
                method: None,
                stage: Stage::Load,
                reason,
            });
        }
        entries.push(entry);
    }
    let folders = summary::folders(&entries);
    for j in &mut jobs {
        j.folder = folders.get(&j.index).cloned().unwrap_or_default();
    }
    (jobs, entries, failures)
}

/// The peer's run matching `--replan`: `replan1_gt` for 1, `default_gt`
/// (the peer's default, every 3 steps) otherwise.
fn load_peer(path: &Path, replan: usize) -> Result<Peer> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let runs = v
        .get("runs")
        .and_then(|r| r.as_object())
        .with_context(|| format!("{}: no `runs` object", path.display()))?;
    let wanted = if replan == 1 {
        "replan1_gt"
    } else {
        "default_gt"
    };
    let (run, obj) = runs
        .get_key_value(wanted)
        .or_else(|| runs.iter().next())
        .with_context(|| format!("{}: `runs` is empty", path.display()))?;
    if run != wanted {
        eprintln!(
            "warning: {} has no run `{wanted}`; using `{run}`",
            path.display()
        );
    }
    if replan != 1 && replan != 3 {
        eprintln!(
            "warning: the peer's runs replan every 1 or 3 steps; comparing with --replan {replan}"
        );
    }
    let by_scenario = obj
        .as_object()
        .map(|o| o.iter().map(|(k, v)| (k.clone(), v.clone())).collect())
        .unwrap_or_default();
    Ok(Peer {
        run: run.clone(),
        by_scenario,
    })
}

/// Settings every run of the batch shares.
struct RunSettings {
    replan: usize,
    max_steps: Option<usize>,
    /// Keep cycles for the cluster figure (`cluster.json`).
    keep_cluster: bool,
}

/// Keep every this many cycles' plans for the cluster figure.
const KEEP_EVERY: usize = 3;

/// Runs every (scenario, method) pair and writes its files under
/// `out/SCENARIO/METHOD/` (an earlier run's folder is removed first, so a
/// failed run leaves no stale result); a run that fails or panics is a
/// [`Failure`] and the batch goes on. With `keep_cluster`, each run's
/// folder also gets `cluster.json`: the kept cycle nearest to the middle of
/// the scenario's shortest run.
fn run_all(
    jobs: &[Job],
    methods: &[Method],
    out: &Path,
    threads: usize,
    settings: &RunSettings,
) -> Result<Vec<Failure>> {
    let bar = indicatif::ProgressBar::new((jobs.len() * methods.len()) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "experiments [{bar:30}] {pos}/{len} runs {elapsed} (eta {eta}) {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(250));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("building the thread pool")?;
    let results: Vec<Result<Vec<Failure>>> = pool.install(|| {
        jobs.par_iter()
            .map(|job| {
                let dir = out.join(&job.folder);
                let mut failures = Vec::new();
                let mut kept = Vec::new();
                for &m in methods {
                    let run_dir = dir.join(m.name());
                    if run_dir.exists() {
                        std::fs::remove_dir_all(&run_dir)
                            .with_context(|| format!("removing {}", run_dir.display()))?;
                    }
                    let label = format!("{} {}", job.scenario.name, m.name());
                    let r = std::panic::catch_unwind(AssertUnwindSafe(|| {
                        run_pair(&job.scenario, m, settings, &run_dir, |s, n| {
                            bar.set_message(format!("{label}: step {s}/{n}"));
                        })
                    }));
                    bar.inc(1);
                    let reason = match r {
                        Ok(Ok((last, snaps))) => {
                            kept.push((m, last, snaps));
                            continue;
                        }
                        Ok(Err(e)) => one_line(&e),
                        Err(p) => format!("panicked: {}", panic_text(p.as_ref())),
                    };
                    failures.push(Failure {
                        index: job.index,
                        file: job.file.clone(),
                        scenario: Some(job.scenario.name.clone()),
                        method: Some(m.name().to_string()),
                        stage: Stage::Run,
                        reason,
                    });
                }
                let target = kept.iter().map(|k| k.1).min().unwrap_or(0) / 2;
                for (m, _, snaps) in kept {
                    if let Some(s) = snaps.into_iter().min_by_key(|s| s.step.abs_diff(target)) {
                        let p = dir.join(m.name()).join("cluster.json");
                        std::fs::write(&p, serde_json::to_string(&s)? + "\n")
                            .with_context(|| format!("writing {}", p.display()))?;
                    }
                }
                Ok(failures)
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut failures = Vec::new();
    for r in results {
        failures.extend(r?);
    }
    Ok(failures)
}

/// One closed-loop run written into `dir`; returns the last executed step
/// and the kept cycles.
fn run_pair(
    scenario: &Scenario,
    method: Method,
    settings: &RunSettings,
    dir: &Path,
    mut progress: impl FnMut(usize, usize),
) -> Result<(usize, Vec<ClusterSnapshot>)> {
    let device = amble_eval::default_device(scenario);
    let mut planner = Planner::new(PlannerConfig::for_method(method), device)?;
    let sim = amble_eval::SimConfig {
        replan_every: settings.replan,
        max_steps: settings.max_steps,
    };
    let mut last_report = Instant::now();
    let result = amble_eval::run(
        scenario,
        &mut planner,
        &sim,
        settings.keep_cluster,
        |s, n| {
            if last_report.elapsed().as_millis() > 200 {
                progress(s, n);
                last_report = Instant::now();
            }
        },
    )?;
    result.write(dir)?;
    let snaps = result
        .cycles
        .iter()
        .zip(&result.plans)
        .enumerate()
        .filter(|(k, _)| k % KEEP_EVERY == 0)
        .map(|(_, (c, p))| ClusterSnapshot {
            step: c.step,
            t: c.t,
            candidates: p
                .candidates
                .iter()
                .map(|q| ClusterPoint {
                    s_end: q.s_end,
                    d_end: q.d_end,
                    s_end_refined: q.s_end_refined,
                    d_end_refined: q.d_end_refined,
                    feasible: q.failed.is_empty(),
                })
                .collect(),
            selected: p.trajectory.iter().map(|q| (q.s, q.d)).collect(),
        })
        .collect();
    let last = result.executed.last().map_or(0, |e| e.step);
    Ok((last, snaps))
}

/// What the report stage wrote.
struct Written {
    /// `report.md`.
    path: PathBuf,
    /// Finished runs.
    finished: usize,
    /// Failures recorded.
    failures: usize,
}

impl Written {
    /// Says how many failures there were; an error with `--strict`.
    fn check(&self, strict: bool) -> Result<()> {
        if self.failures == 0 {
            return Ok(());
        }
        let text = format!(
            "{} failure{} (files that did not load, runs that stopped with an error): see the failures table of {}",
            self.failures,
            if self.failures == 1 { "" } else { "s" },
            self.path.display()
        );
        if strict {
            bail!("{text} (--strict)");
        }
        eprintln!("warning: {text}");
        Ok(())
    }
}

/// The report stage: merges the sources' summaries, reads every finished
/// run back from its folder, and writes `out/summary.json`, the figures,
/// `out/report.md` and, if asked, the outcome table page. `cache` holds
/// scenarios already loaded (by list position); the others are read again
/// from their files.
fn write_report(
    sources: &[Source],
    out: &Path,
    mut cache: BTreeMap<usize, Scenario>,
    opts: &ReportOptions,
) -> Result<Written> {
    let merged = summary::merge(sources)?;
    let mut summary = merged.summary;
    let methods: Vec<Method> = summary
        .methods
        .iter()
        .map(|m| {
            m.parse()
                .map_err(|e: String| anyhow::anyhow!("summary.json: {e}"))
        })
        .collect::<Result<_>>()?;
    // the loaded files, labelled in list order
    let mut entries: Vec<Entry> = Vec::new();
    let mut positions: Vec<usize> = Vec::new();
    for f in &summary.files {
        let Some(name) = &f.scenario else { continue };
        let scenario = match cache.remove(&f.index) {
            Some(s) => s,
            None => amble::scenario::load(&f.path).with_context(|| {
                format!("reading {} again (it loaded when the batch ran)", f.file)
            })?,
        };
        if &scenario.name != name {
            bail!(
                "{} now holds scenario `{}`, not `{name}` as when the batch ran",
                f.file,
                scenario.name
            );
        }
        entries.push(Entry {
            label: format!("S{}", entries.len() + 1),
            file: f.file.clone(),
            device: f.device.clone().unwrap_or_default(),
            scenario,
        });
        positions.push(f.index);
    }
    let mut runs: HashMap<(usize, Method), RunData> = HashMap::new();
    for (ei, &index) in positions.iter().enumerate() {
        let dir = merged
            .dirs
            .get(&index)
            .with_context(|| format!("no result folder for {}", entries[ei].file))?;
        for &m in &methods {
            if summary.failed(index, m.name()) {
                continue;
            }
            let data = load_run(&dir.join(m.name()))?;
            summary.runs.push(data.metrics.clone());
            runs.insert((ei, m), data);
        }
    }
    summary.write(out)?;

    let figs = if opts.figures && !runs.is_empty() {
        let fig_dir = out.join("figures");
        std::fs::create_dir_all(&fig_dir)
            .with_context(|| format!("creating {}", fig_dir.display()))?;
        let snapshots: HashMap<(usize, Method), ClusterSnapshot> = runs
            .iter()
            .filter_map(|(k, d)| d.cluster.clone().map(|c| (*k, c)))
            .collect();
        figures::draw_all(
            &fig_dir,
            &entries,
            &methods,
            &runs,
            &snapshots,
            opts.peer.as_ref(),
        )?
    } else {
        report::Figures::default()
    };

    // the per-file outcome table
    let views: BTreeMap<(usize, String), outcome::RunView<'_>> = runs
        .iter()
        .map(|(&(ei, m), d)| {
            (
                (positions[ei], m.name().to_string()),
                outcome::RunView {
                    metrics: &d.metrics,
                    traj: &d.traj,
                },
            )
        })
        .collect();
    let goals: BTreeMap<usize, amble::world::GoalRegion> = positions
        .iter()
        .zip(&entries)
        .map(|(&i, e)| (i, e.scenario.task.goal.clone()))
        .collect();
    let rows = outcome::rows(&summary, &views, &goals);

    let input = report::Input {
        scenarios: entries
            .iter()
            .map(|e| report::ScenarioRow {
                label: e.label.clone(),
                file: e.file.clone(),
                name: e.scenario.name.clone(),
                format: format_name(e.scenario.format).to_string(),
                device: e.device.clone(),
            })
            .collect(),
        methods: summary.methods.clone(),
        metrics: runs
            .iter()
            .map(|(&(i, m), d)| ((i, m.name().to_string()), d.metrics.clone()))
            .collect(),
        horizons: runs
            .iter()
            .map(|(&(i, m), d)| ((i, m.name().to_string()), d.horizons.clone()))
            .collect(),
        peer: opts.peer.as_ref().map(|p| report::PeerInput {
            run: p.run.clone(),
            by_scenario: entries
                .iter()
                .enumerate()
                .filter_map(|(i, e)| p.by_scenario.get(&e.scenario.name).map(|v| (i, v.clone())))
                .collect(),
        }),
        jobs: summary.timing.jobs,
        replan: summary.replan,
        run_seconds: summary.timing.run_seconds,
        figures: figs,
        batch: report::Batch {
            command: opts.command.clone(),
            shard: summary.shard.clone(),
            sources: sources
                .iter()
                .map(|s| s.dir.display().to_string())
                .collect(),
            max_steps: summary.max_steps,
            failures: summary.failures.clone(),
            outcomes: rows.clone(),
        },
    };
    let md = report::build(&input);
    let p = out.join("report.md");
    std::fs::write(&p, md).with_context(|| format!("writing {}", p.display()))?;
    if let Some(t) = &opts.table {
        if let Some(parent) = t.parent() {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("creating {}", parent.display()))?;
        }
        std::fs::write(t, outcome::page(&opts.command, &rows, &summary.methods))
            .with_context(|| format!("writing {}", t.display()))?;
        println!("wrote {}", t.display());
    }
    if opts.docs {
        write_docs(&input, out)?;
    }
    Ok(Written {
        path: p,
        finished: runs.len(),
        failures: summary.failures.len(),
    })
}

/// Replaces the text between `<!-- experiments:NAME -->` and
/// `<!-- /experiments:NAME -->` in `text` with `body`.
fn replace_block(text: &str, name: &str, body: &str) -> Result<String> {
    let (open, close) = (
        format!("<!-- experiments:{name} -->"),
        format!("<!-- /experiments:{name} -->"),
    );
    let (Some(a), Some(b)) = (text.find(&open), text.find(&close)) else {
        bail!("README.md has no {open} … {close} block");
    };
    if b < a {
        bail!("README.md: {close} comes before {open}");
    }
    Ok(format!(
        "{}{open}\n{}\n{}",
        &text[..a],
        body.trim_end(),
        &text[b..]
    ))
}

/// `--docs`: the README's claims table and Table I, and the copy of Fig. 6a
/// under `docs/figures/`, from this report.
fn write_docs(input: &report::Input, out: &Path) -> Result<()> {
    let root = crate::root();
    let readme = root.join("README.md");
    let mut text = std::fs::read_to_string(&readme)
        .with_context(|| format!("reading {}", readme.display()))?;
    if let Some(claims) = report::claims(input) {
        text = replace_block(&text, "claims", &claims)?;
    }
    text = replace_block(&text, "table1", &report::table_one(input))?;
    std::fs::write(&readme, text).with_context(|| format!("writing {}", readme.display()))?;
    let fig = out.join("figures/fig6a_feasible_ratio.svg");
    if fig.is_file() {
        let to = root.join("docs/figures/fig6a_feasible_ratio.svg");
        std::fs::copy(&fig, &to)
            .with_context(|| format!("copying {} to {}", fig.display(), to.display()))?;
    }
    println!("wrote the generated blocks of {}", readme.display());
    Ok(())
}

/// The part of a `cycles.jsonl` line the report reads.
#[derive(serde::Deserialize)]
struct CycleLine {
    endpoints: Vec<[f64; 3]>,
    #[serde(default)]
    endpoints_refined: Option<Vec<[f64; 2]>>,
}

/// Reads one run's `metrics.json`, `trajectory.csv`, `cycles.jsonl` and,
/// where written, `cluster.json`.
pub(crate) fn load_run(dir: &Path) -> Result<RunData> {
    let p = dir.join("metrics.json");
    let text = std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
    let metrics: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", p.display()))?;

    let p = dir.join("trajectory.csv");
    let text = std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .with_context(|| format!("{}: no column `{name}`", p.display()))
    };
    let (ct, cx, cy, cv, ca, cs, cj, cjd) = (
        col("t")?,
        col("x")?,
        col("y")?,
        col("v")?,
        col("a")?,
        col("s")?,
        col("s_ddd")?,
        col("d_ddd")?,
    );
    let mut traj = Vec::new();
    for (n, line) in lines.enumerate() {
        let f: Vec<f64> = line
            .split(',')
            .map(str::parse)
            .collect::<std::result::Result<_, _>>()
            .with_context(|| format!("{}: line {}", p.display(), n + 2))?;
        let g = |i: usize| f.get(i).copied().unwrap_or(f64::NAN);
        traj.push(TrajRow {
            t: g(ct),
            x: g(cx),
            y: g(cy),
            v: g(cv),
            a: g(ca),
            s: g(cs),
            s_ddd: g(cj),
            d_ddd: g(cjd),
        });
    }

    let p = dir.join("cycles.jsonl");
    let text = std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
    let mut nn = Vec::new();
    let mut per_t: BTreeMap<i64, (Vec<f64>, Vec<f64>, bool)> = BTreeMap::new();
    for (n, line) in text.lines().enumerate() {
        let c: CycleLine = serde_json::from_str(line)
            .with_context(|| format!("{}: line {}", p.display(), n + 1))?;
        let pts: Vec<[f64; 2]> = c.endpoints.iter().map(|e| [e[0], e[1]]).collect();
        nn.extend(nearest_neighbour_distances(&pts));
        // per horizon: the nearest neighbour among the endpoints of the same T
        let mut groups: BTreeMap<i64, Vec<usize>> = BTreeMap::new();
        for (k, e) in c.endpoints.iter().enumerate() {
            groups.entry(horizon_key(e[2])).or_default().push(k);
        }
        for (key, idx) in groups {
            let slot = per_t.entry(key).or_default();
            let pts: Vec<[f64; 2]> = idx
                .iter()
                .map(|&k| [c.endpoints[k][0], c.endpoints[k][1]])
                .collect();
            slot.0.extend(nearest_neighbour_distances(&pts));
            if let Some(r) = &c.endpoints_refined {
                let pts: Vec<[f64; 2]> = idx.iter().filter_map(|&k| r.get(k).copied()).collect();
                slot.1.extend(nearest_neighbour_distances(&pts));
                slot.2 = true;
            }
        }
    }
    let horizons = per_t
        .into_iter()
        .map(|(key, (s, r, refined))| HorizonNn {
            t: key as f64 / 1000.0,
            count: s.len(),
            sampled: EndpointNn::of(&s),
            refined: refined.then(|| EndpointNn::of(&r)),
        })
        .collect();
    let p = dir.join("cluster.json");
    let cluster = if p.exists() {
        let text =
            std::fs::read_to_string(&p).with_context(|| format!("reading {}", p.display()))?;
        Some(serde_json::from_str(&text).with_context(|| format!("parsing {}", p.display()))?)
    } else {
        None
    };
    Ok(RunData {
        metrics,
        traj,
        nn,
        horizons,
        cluster,
    })
}

/// Horizons compared at millisecond resolution.
fn horizon_key(t: f64) -> i64 {
    (t * 1000.0).round() as i64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(index: usize, file: &str) -> Job {
        let path = crate::root().join(file);
        let scenario = amble::scenario::load(&path).expect("bundled scenario loads");
        Job {
            index,
            file: file.to_string(),
            folder: scenario.name.clone(),
            scenario,
        }
    }

    /// A run the planner refuses (a NaN start) is a failure naming the
    /// method and the planner's reason; the other runs still happen, and
    /// the failed run leaves no folder from an earlier run behind.
    #[test]
    fn a_failed_run_is_recorded_and_the_batch_goes_on() {
        let out = std::env::temp_dir().join(format!("amble-run-failure-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let good = job(0, "scenarios/walkway/campus_walkway.toml");
        let mut bad = job(1, "scenarios/walkway/junction_turn.toml");
        bad.scenario.task.initial.v = f64::NAN;
        // a stale result of an earlier batch where this run succeeded
        let stale = out.join(&bad.scenario.name).join("baseline");
        std::fs::create_dir_all(&stale).unwrap();
        std::fs::write(stale.join("metrics.json"), "{}").unwrap();
        let settings = RunSettings {
            replan: 1,
            max_steps: Some(3),
            keep_cluster: true,
        };
        let failures = run_all(
            &[good, bad],
            &[Method::Baseline, Method::Proposed],
            &out,
            1,
            &settings,
        )
        .unwrap();
        assert_eq!(failures.len(), 2, "{failures:?}");
        for (f, m) in failures.iter().zip(["baseline", "proposed"]) {
            assert_eq!(
                (f.index, f.stage, f.method.as_deref()),
                (1, Stage::Run, Some(m))
            );
            assert_eq!(
                f.reason,
                "initial state of `junction_turn`: state field `v` is not finite (NaN)"
            );
        }
        assert!(!stale.exists(), "stale result left behind");
        for m in ["baseline", "proposed"] {
            let d = out.join("campus_walkway").join(m);
            let run = load_run(&d).unwrap();
            assert_eq!(run.traj.len(), 4, "{m}: 3 steps and the start");
            assert!(run.cluster.is_some(), "{m}: no cluster.json");
        }
        let _ = std::fs::remove_dir_all(&out);
    }
}

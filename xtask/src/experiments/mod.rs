//! `cargo xtask experiments`: the paper's three experiments (smoothness,
//! endpoint density, feasibility) on a set of scenarios and methods, run in
//! closed loop, written as result files, one `summary.json`, SVG figures and
//! a `report.md` whose tables are built from the written `metrics.json`
//! files (issue 5).
//!
//! The work is split in three stages: [`run_all`] runs every (scenario,
//! method) pair and writes its files; [`load_run`] reads them back; the
//! [`report`] and [`figures`] modules turn what was read into the report.

mod figures;
mod report;

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::time::Instant;

use amble::scenario::{Format, Scenario};
use amble::{Method, Planner, PlannerConfig};
use amble_eval::metrics::{EndpointNn, nearest_neighbour_distances};
use anyhow::{Context, Result, bail};
use rayon::prelude::*;

/// Command-line arguments of `cargo xtask experiments`.
#[derive(clap::Args, Debug)]
pub struct Args {
    /// CommonRoad XML / walkway TOML files or folders of them; default: the
    /// three low-speed CommonRoad T-junctions (vehicle) and the bundled
    /// walkways (walker).
    #[arg(long, num_args = 1..)]
    scenarios: Vec<PathBuf>,
    /// Comma-separated methods: baseline, proposed, regulation_only, momentum_only.
    #[arg(long, value_delimiter = ',', default_value = "baseline,proposed")]
    methods: Vec<String>,
    /// Output folder.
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
}

/// The default scenario set of issue 5.
const DEFAULT_COMMONROAD: [&str; 3] = [
    "scenarios/commonroad/ZAM_Tjunction-1_100_T-1.xml",
    "scenarios/commonroad/ZAM_Tjunction-1_36_T-1.xml",
    "scenarios/commonroad/ZAM_Tjunction-1_27_T-1.xml",
];

/// One representative planning cycle kept for the cluster figure.
#[derive(Debug, Clone)]
pub(crate) struct ClusterSnapshot {
    /// Step of the cycle.
    pub step: usize,
    /// Time of the cycle, s.
    pub t: f64,
    /// Every candidate of the cycle.
    pub candidates: Vec<amble::CandidateRecord>,
    /// The selected trajectory in the Frenet frame, `(s, d)`, m.
    pub selected: Vec<(f64, f64)>,
}

/// One executed state as read back from `trajectory.csv`.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct TrajRow {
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
}

/// A scenario of the experiment with its short label.
pub(crate) struct Entry {
    /// `S1`, `S2`, …
    pub label: String,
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

/// Runs the experiments.
pub fn run(args: &Args) -> Result<()> {
    let started = Instant::now();
    if args.jobs == 0 {
        bail!("--jobs must be at least 1");
    }
    if args.replan == 0 {
        bail!("--replan must be at least 1");
    }
    let methods = parse_methods(&args.methods)?;
    let out = if args.out.is_absolute() {
        args.out.clone()
    } else {
        crate::root().join(&args.out)
    };
    let entries = load_entries(&args.scenarios)?;
    let peer = args
        .peer
        .as_deref()
        .map(|p| load_peer(p, args.replan))
        .transpose()?;

    let snapshots = run_all(&entries, &methods, &out, args.jobs, args.replan)?;
    let run_s = started.elapsed().as_secs_f64();

    // everything below reads the files just written
    let mut runs: HashMap<(usize, Method), RunData> = HashMap::new();
    let mut summary = Vec::new();
    for (i, e) in entries.iter().enumerate() {
        for &m in &methods {
            let dir = out.join(&e.scenario.name).join(m.name());
            let data = load_run(&dir)?;
            summary.push(data.metrics.clone());
            runs.insert((i, m), data);
        }
    }
    let p = out.join("summary.json");
    std::fs::write(&p, serde_json::to_string_pretty(&summary)? + "\n")
        .with_context(|| format!("writing {}", p.display()))?;

    let fig_dir = out.join("figures");
    std::fs::create_dir_all(&fig_dir)?;
    let figs = figures::draw_all(
        &fig_dir,
        &entries,
        &methods,
        &runs,
        &snapshots,
        peer.as_ref(),
    )?;

    let input = report::Input {
        scenarios: entries
            .iter()
            .map(|e| report::ScenarioRow {
                label: e.label.clone(),
                name: e.scenario.name.clone(),
                format: format_name(e.scenario.format).to_string(),
                device: e.device.clone(),
            })
            .collect(),
        methods: methods.iter().map(|m| m.name().to_string()).collect(),
        metrics: runs
            .iter()
            .map(|(&(i, m), d)| ((i, m.name().to_string()), d.metrics.clone()))
            .collect(),
        horizons: runs
            .iter()
            .map(|(&(i, m), d)| ((i, m.name().to_string()), d.horizons.clone()))
            .collect(),
        peer: peer.as_ref().map(|p| report::PeerInput {
            run: p.run.clone(),
            by_scenario: entries
                .iter()
                .enumerate()
                .filter_map(|(i, e)| p.by_scenario.get(&e.scenario.name).map(|v| (i, v.clone())))
                .collect(),
        }),
        jobs: args.jobs,
        replan: args.replan,
        run_seconds: run_s,
        figures: figs,
    };
    let md = report::build(&input);
    let p = out.join("report.md");
    std::fs::write(&p, md).with_context(|| format!("writing {}", p.display()))?;
    println!(
        "{} runs in {:.0} s ({} job{}), report {:.0} s in total: {}",
        entries.len() * methods.len(),
        run_s,
        args.jobs,
        if args.jobs == 1 { "" } else { "s" },
        started.elapsed().as_secs_f64(),
        p.display()
    );
    Ok(())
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
/// the default set.
fn scenario_files(given: &[PathBuf]) -> Result<Vec<PathBuf>> {
    let root = crate::root();
    if given.is_empty() {
        let mut files: Vec<PathBuf> = DEFAULT_COMMONROAD.iter().map(|p| root.join(p)).collect();
        files.extend(files_in(&root.join("scenarios/walkway"))?);
        return Ok(files);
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

fn load_entries(given: &[PathBuf]) -> Result<Vec<Entry>> {
    let mut entries: Vec<Entry> = Vec::new();
    for f in scenario_files(given)? {
        let scenario = amble::scenario::load(&f)?;
        if entries.iter().any(|e| e.scenario.name == scenario.name) {
            bail!(
                "two scenarios are named `{}` ({}); their results would share a folder",
                scenario.name,
                f.display()
            );
        }
        let device = crate::default_device(&scenario).name.clone();
        entries.push(Entry {
            label: format!("S{}", entries.len() + 1),
            scenario,
            device,
        });
    }
    Ok(entries)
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

/// A finished pair: its key, last executed step and kept cycles.
type PairOutcome = ((usize, Method), usize, Vec<ClusterSnapshot>);

/// Keep every this many cycles' plans for the cluster figure.
const KEEP_EVERY: usize = 3;

/// Runs every (scenario, method) pair and writes its files; returns one
/// representative cycle per scenario and method (the kept cycle nearest to
/// the middle of the shorter run of the scenario).
fn run_all(
    entries: &[Entry],
    methods: &[Method],
    out: &Path,
    jobs: usize,
    replan: usize,
) -> Result<HashMap<(usize, Method), ClusterSnapshot>> {
    let pairs: Vec<(usize, Method)> = (0..entries.len())
        .flat_map(|i| methods.iter().map(move |&m| (i, m)))
        .collect();
    let bar = indicatif::ProgressBar::new(pairs.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "experiments [{bar:30}] {pos}/{len} runs {elapsed} (eta {eta}) {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.enable_steady_tick(std::time::Duration::from_millis(250));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .context("building the thread pool")?;
    let results: Vec<Result<PairOutcome>> = pool.install(|| {
        pairs
            .par_iter()
            .map(|&(i, m)| {
                let e = &entries[i];
                let label = format!("{} {}", e.scenario.name, m.name());
                let r = run_pair(
                    &e.scenario,
                    m,
                    replan,
                    &out.join(&e.scenario.name),
                    |s, n| {
                        bar.set_message(format!("{label}: step {s}/{n}"));
                    },
                );
                bar.inc(1);
                r.map(|(last, snaps)| ((i, m), last, snaps))
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut last_step: BTreeMap<usize, usize> = BTreeMap::new();
    let mut all = Vec::new();
    for r in results {
        let (key, last, snaps) = r?;
        let e = last_step.entry(key.0).or_insert(usize::MAX);
        *e = (*e).min(last);
        all.push((key, snaps));
    }
    let mut chosen = HashMap::new();
    for (key, snaps) in all {
        let target = last_step.get(&key.0).copied().unwrap_or(0) / 2;
        if let Some(s) = snaps.into_iter().min_by_key(|s| s.step.abs_diff(target)) {
            chosen.insert(key, s);
        }
    }
    Ok(chosen)
}

/// One closed-loop run written under `dir/METHOD`; returns the last
/// executed step and the kept cycles.
fn run_pair(
    scenario: &Scenario,
    method: Method,
    replan: usize,
    dir: &Path,
    mut progress: impl FnMut(usize, usize),
) -> Result<(usize, Vec<ClusterSnapshot>)> {
    let device = crate::default_device(scenario);
    let mut planner = Planner::new(PlannerConfig::for_method(method), device)?;
    let sim = amble_eval::SimConfig {
        replan_every: replan,
        ..amble_eval::SimConfig::default()
    };
    let mut last_report = Instant::now();
    let result = amble_eval::run(scenario, &mut planner, &sim, true, |s, n| {
        if last_report.elapsed().as_millis() > 200 {
            progress(s, n);
            last_report = Instant::now();
        }
    })
    .with_context(|| format!("{} / {}", scenario.name, method.name()))?;
    result.write(&dir.join(method.name()))?;
    let snaps = result
        .cycles
        .iter()
        .zip(&result.plans)
        .enumerate()
        .filter(|(k, _)| k % KEEP_EVERY == 0)
        .map(|(_, (c, p))| ClusterSnapshot {
            step: c.step,
            t: c.t,
            candidates: p.candidates.clone(),
            selected: p.trajectory.iter().map(|q| (q.s, q.d)).collect(),
        })
        .collect();
    let last = result.executed.last().map_or(0, |e| e.step);
    Ok((last, snaps))
}

/// The part of a `cycles.jsonl` line the report reads.
#[derive(serde::Deserialize)]
struct CycleLine {
    endpoints: Vec<[f64; 3]>,
    #[serde(default)]
    endpoints_refined: Option<Vec<[f64; 2]>>,
}

/// Reads one run's `metrics.json`, `trajectory.csv` and `cycles.jsonl`.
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
    let (cx, cy, cv, ca, cs, cj, cjd) = (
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
    Ok(RunData {
        metrics,
        traj,
        nn,
        horizons,
    })
}

/// Horizons compared at millisecond resolution.
fn horizon_key(t: f64) -> i64 {
    (t * 1000.0).round() as i64
}

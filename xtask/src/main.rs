//! Amble's task runner: `cargo xtask demo | inspect | simulate | experiments | report | bench | config | crowd | capi-header | ci`.

mod bench;
mod capi;
mod crowd;
mod experiments;
mod inspect;

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use amble::device::DeviceModel;
use amble::scenario::Scenario;
use amble::{Method, PlannerConfig};
use amble_eval::DeviceSource;
use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "cargo xtask", about = "Amble tasks: demos, runs, checks")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run the bundled walkway scenarios with the bundled walker, both methods.
    Demo {
        /// Fewer scenarios' worth of output (used by CI).
        #[arg(long)]
        quick: bool,
        /// Output folder.
        #[arg(long, default_value = "target/demo")]
        out: PathBuf,
    },
    /// Print what a scenario file holds.
    Inspect {
        /// CommonRoad XML or walkway TOML file.
        #[arg(long)]
        scenario: PathBuf,
        /// One JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Run one scenario in closed loop and write metrics.json, trajectory.csv, cycles.jsonl.
    Simulate {
        /// CommonRoad XML or walkway TOML file.
        #[arg(long)]
        scenario: PathBuf,
        /// baseline | proposed | regulation_only | momentum_only.
        #[arg(long, default_value = "proposed")]
        method: Method,
        /// Device profile (TOML) or URDF (walker defaults); default: the bundled car for CommonRoad, the walker for walkways.
        #[arg(long)]
        device: Option<PathBuf>,
        /// Planner configuration (TOML); default: built-in defaults.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Replan every N steps.
        #[arg(long, default_value_t = 1)]
        replan: usize,
        /// Planner threads (`PlannerConfig::threads`; 0 = one per core); default: the configuration's.
        #[arg(long)]
        threads: Option<usize>,
        /// Output folder; default target/simulate/SCENARIO/METHOD.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Cycle time budget in ms (`PlannerConfig::time_budget`); prints the cycle-time distribution against it.
        #[arg(long)]
        time_budget: Option<f64>,
    },
    /// Experiments 1–3 of the paper on a set of scenarios: result files, figures, report.md.
    Experiments(experiments::Args),
    /// Merge the folders of `experiments --shard` runs into one summary.json and report.md.
    Report(experiments::ReportArgs),
    /// Criterion benches and the cycle-time sweep into bench.json (docs/PERFORMANCE.md).
    Bench(bench::Args),
    /// Print a planner configuration as TOML with every field's unit and meaning (configs/default.toml).
    Config {
        /// The default configuration (`PlannerConfig::default()`).
        #[arg(long, conflicts_with = "config", required_unless_present = "config")]
        defaults: bool,
        /// A configuration file, checked and printed in full with its defaults filled in.
        #[arg(long)]
        config: Option<PathBuf>,
        /// Write to this file instead of stdout.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Write a crowd walkway (8 m x 60 m plaza, N pedestrians) from a seed.
    Crowd(crowd::Args),
    /// Generate the C header of amble-capi (crates/amble-capi/include/amble.h) with cbindgen.
    CapiHeader {
        /// Only check that the committed header is the generated one.
        #[arg(long)]
        check: bool,
    },
    /// Run what CI runs (.ci/run).
    Ci,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo { quick, out } => demo(quick, &out),
        Command::Inspect { scenario, json } => inspect::run(&scenario, json),
        Command::Simulate {
            scenario,
            method,
            device,
            config,
            replan,
            threads,
            out,
            time_budget,
        } => simulate(
            &scenario,
            method,
            device.as_deref(),
            config.as_deref(),
            (replan, threads, time_budget),
            out,
        ),
        Command::Experiments(args) => experiments::run(&args),
        Command::Report(args) => experiments::report(&args),
        Command::Bench(args) => bench::run(&args, &root()),
        Command::Config {
            defaults: _,
            config,
            out,
        } => print_config(config.as_deref(), out.as_deref()),
        Command::Crowd(args) => crowd::run(&args),
        Command::CapiHeader { check } => capi::run(&root(), check),
        Command::Ci => ci(),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// The workspace root (xtask lives one level below it).
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// `--device FILE`: a TOML profile, or a URDF loaded with the walker's
/// default limits (said on stderr); none: the scenario's bundled device.
fn load_device(path: Option<&Path>, scenario: &Scenario) -> Result<DeviceModel> {
    let source = path.map_or(DeviceSource::Default, |p| {
        DeviceSource::File(p.to_path_buf())
    });
    let (model, urdf) = source.load(Some(scenario))?;
    if let (Some(p), true) = (path, urdf) {
        eprintln!(
            "note: {} is a URDF: mass and footprint from it, limits and pace the walker's defaults ({}); give a TOML profile naming it to set them",
            p.display(),
            amble::device::BUNDLED_WALKER_PROFILE_PATH
        );
    }
    Ok(model)
}

fn progress_bar(len: usize, label: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix:>28} [{bar:30}] {pos}/{len} steps {elapsed}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    bar.set_prefix(label.to_string());
    bar
}

fn run_one(
    scenario: &Scenario,
    device: DeviceModel,
    config: PlannerConfig,
    replan: usize,
    out: &Path,
) -> Result<amble_eval::RunResult> {
    let sim = amble_eval::SimConfig {
        replan_every: replan,
        ..amble_eval::SimConfig::default()
    };
    let label = format!("{} {}", scenario.name, config.method.name());
    let bar = progress_bar(0, &label);
    let started = std::time::Instant::now();
    let result = amble_eval::simulate(scenario, device, config, &sim, |step, total| {
        if started.elapsed().as_secs_f64() > 1.0 {
            bar.set_length(total as u64);
            bar.set_position(step as u64);
        }
    })?;
    bar.finish_and_clear();
    result.write(out)?;
    Ok(result)
}

fn simulate(
    scenario_path: &Path,
    method: Method,
    device: Option<&Path>,
    config: Option<&Path>,
    (replan, threads, time_budget_ms): (usize, Option<usize>, Option<f64>),
    out: Option<PathBuf>,
) -> Result<()> {
    let scenario = amble::scenario::load(scenario_path)?;
    let device = load_device(device, &scenario)?;
    let cfg = amble_eval::ConfigSource {
        file: config.map(Path::to_path_buf),
        method,
        threads,
        time_budget: time_budget_ms.map(|ms| ms * 1e-3),
    }
    .load()?;
    let out = out.unwrap_or_else(|| {
        root()
            .join("target/simulate")
            .join(&scenario.name)
            .join(method.name())
    });
    let r = run_one(&scenario, device, cfg, replan, &out)?;
    let m = &r.metrics;
    println!(
        "{} / {}: {:?} after {:.1} s, goal {}, collision {}, jerk_long median {:.3}, feasible {:.1} %, cycle {:.2} ms",
        m.scenario,
        m.method,
        r.stop,
        m.outcome.time_s,
        m.outcome.goal_reached,
        m.outcome.collision,
        m.jerk_long.median,
        100.0 * m.feasibility.feasible_ratio,
        m.timing.cycle_ms_median
    );
    if let Some(budget) = time_budget_ms {
        println!("{}", budget_distribution(&r.cycles, budget));
    }
    println!("wrote {}", out.display());
    Ok(())
}

/// The cycle times of a run against a time budget (ms): quantiles, how
/// many returned within the budget + 0.5 ms, how many the budget cut.
fn budget_distribution(cycles: &[amble_eval::CycleRecord], budget: f64) -> String {
    let mut ms: Vec<f64> = cycles.iter().map(|c| c.wall_ms).collect();
    ms.sort_by(f64::total_cmp);
    let q = |p: f64| amble_eval::metrics::quantile_sorted(&ms, p);
    let within = ms.iter().filter(|&&m| m <= budget + 0.5).count();
    let cut = cycles.iter().filter(|c| c.budget_cut).count();
    let emergency = cycles
        .iter()
        .filter(|c| c.status == amble::PlanStatus::Emergency)
        .count();
    format!(
        "time budget {budget:.3} ms: {} cycles, {cut} cut short, {emergency} emergency; cycle ms p50 {:.3}, p90 {:.3}, p99 {:.3}, max {:.3}; {within} of {} within budget + 0.5 ms",
        ms.len(),
        q(0.5),
        q(0.9),
        q(0.99),
        q(1.0),
        ms.len()
    )
}

fn demo(quick: bool, out: &Path) -> Result<()> {
    let dir = root().join("scenarios/walkway");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .with_context(|| format!("reading {}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    if quick {
        files.truncate(1);
    }
    if files.is_empty() {
        bail!("no walkway scenarios in {}", dir.display());
    }
    let out = if out.is_absolute() {
        out.to_path_buf()
    } else {
        root().join(out)
    };
    println!(
        "{:<24} {:<9} {:>5} {:>9} {:>11} {:>11} {:>9} {:>9}",
        "scenario", "method", "goal", "collision", "jerk_long", "jerk_jump", "feasible", "cycle_ms"
    );
    for f in &files {
        let scenario = amble::scenario::load(f)?;
        for method in [Method::Baseline, Method::Proposed] {
            let cfg = PlannerConfig::for_method(method);
            let dir = out.join(&scenario.name).join(method.name());
            let r = run_one(&scenario, amble::device::bundled_walker(), cfg, 1, &dir)?;
            let m = &r.metrics;
            println!(
                "{:<24} {:<9} {:>5} {:>9} {:>11.3} {:>11.3} {:>8.1}% {:>9.2}",
                m.scenario,
                m.method,
                m.outcome.goal_reached,
                m.outcome.collision,
                m.jerk_long.median,
                m.boundary_jump.jerk_jump_mean,
                100.0 * m.feasibility.feasible_ratio,
                m.timing.cycle_ms_median
            );
        }
    }
    println!("results under {}", out.display());
    Ok(())
}

/// `cargo xtask config`: the documented TOML of the defaults or of a file.
fn print_config(config: Option<&Path>, out: Option<&Path>) -> Result<()> {
    let cfg = match config {
        Some(p) => PlannerConfig::from_file(p)?,
        None => PlannerConfig::default(),
    };
    let text = amble::config_doc::documented_toml(&cfg);
    match out {
        Some(p) => std::fs::write(p, text).with_context(|| format!("writing {}", p.display()))?,
        None => print!("{text}"),
    }
    Ok(())
}

fn ci() -> Result<()> {
    let status = std::process::Command::new("bash")
        .arg(root().join(".ci/run"))
        .current_dir(root())
        .status()
        .context("running .ci/run")?;
    if !status.success() {
        bail!(".ci/run failed ({status})");
    }
    Ok(())
}

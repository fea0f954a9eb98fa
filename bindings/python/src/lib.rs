//! Python bindings of Amble: the extension module `amble._amble`, which
//! `python/amble/__init__.py` re-exports as `amble`.
//!
//! - `load_scenario(path)` and `simulate(scenario, …)`: a closed-loop run
//!   through `amble_eval::simulate`, the code path of `cargo xtask
//!   simulate`, so the metrics are the same figures;
//! - `Planner`, `World`, `Plan`: a device's planning cycle through
//!   `amble::Session` (the previous plan kept between calls) and
//!   `amble::world::WorldBuilder`;
//! - errors as exceptions (`AmbleError` and its subclasses) carrying the
//!   Rust error's message: file, field and line.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use amble::world::{TrackedAgent, WorldBuilder};
use amble::{Measurement, Method, PlanStatus, Planner as RustPlanner, Reinit, Session, StartMode};
use amble_eval::{ConfigSource, DeviceSource, SimConfig, TRAJECTORY_COLUMN_COUNT};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2};
use pyo3::exceptions::{PyException, PyUserWarning};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

pyo3::create_exception!(
    amble,
    AmbleError,
    PyException,
    "Base class of every error Amble raises; the message is the Rust error's (file, field, line)."
);
pyo3::create_exception!(
    amble,
    ScenarioError,
    AmbleError,
    "A scenario file does not load (the message names the file, the element or field, and the line)."
);
pyo3::create_exception!(
    amble,
    DeviceError,
    AmbleError,
    "A device profile or URDF does not load (the message names the file and the field)."
);
pyo3::create_exception!(
    amble,
    ConfigError,
    AmbleError,
    "A planner configuration does not load or holds a bad value (file and dotted field)."
);
pyo3::create_exception!(
    amble,
    WorldError,
    AmbleError,
    "World() refused a value (the message names it: `path[3].x`, `obstacles[1].radius`)."
);
pyo3::create_exception!(
    amble,
    PlanError,
    AmbleError,
    "The planner refused the state (a NaN or out-of-range field, named; the device off the path)."
);

/// The message of `e` followed by its sources, as `cargo xtask` prints
/// an error (`{:#}` of anyhow): `outer: inner: …`.
fn message(e: &dyn std::error::Error) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let part = s.to_string();
        // a variant that formats its source already says it
        if !text.ends_with(&part) {
            text.push_str(": ");
            text.push_str(&part);
        }
        source = s.source();
    }
    text
}

/// An `amble_eval` error as the exception of its kind.
fn eval_error(e: &amble_eval::Error) -> PyErr {
    let text = message(e);
    match e {
        amble_eval::Error::Device(_) => DeviceError::new_err(text),
        amble_eval::Error::Config(_) | amble_eval::Error::Planner(_) => ConfigError::new_err(text),
        amble_eval::Error::Plan { .. } => PlanError::new_err(text),
        _ => AmbleError::new_err(text),
    }
}

fn parse_method(method: &str) -> PyResult<Method> {
    method
        .parse()
        .map_err(|e: String| pyo3::exceptions::PyValueError::new_err(e))
}

/// The device a name or path stands for, with a warning when a URDF alone
/// gave it (its limits and pace are then the walker's defaults).
fn load_device(
    py: Python<'_>,
    source: &DeviceSource,
    scenario: Option<&amble::scenario::Scenario>,
) -> PyResult<amble::device::DeviceModel> {
    let (model, urdf) = source.load(scenario).map_err(|e| eval_error(&e))?;
    if let (true, DeviceSource::File(p)) = (urdf, source) {
        let note = format!(
            "{} is a URDF: mass and footprint from it, limits and pace the walker's defaults ({}); give a TOML profile naming it to set them",
            p.display(),
            amble::device::BUNDLED_WALKER_PROFILE_PATH
        );
        let note = std::ffi::CString::new(note).unwrap_or_default();
        PyErr::warn(py, &py.get_type::<PyUserWarning>(), &note, 1)?;
    }
    Ok(model)
}

/// A loaded scenario: a CommonRoad XML or walkway TOML file, its world
/// (reference path, corridor, obstacles) and its task.
#[pyclass(module = "amble", frozen)]
struct Scenario {
    inner: Arc<amble::scenario::Scenario>,
    path: PathBuf,
}

#[pymethods]
impl Scenario {
    /// The scenario's name (the CommonRoad benchmark id or the walkway's).
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// `"commonroad"` or `"walkway"`.
    #[getter]
    fn format(&self) -> &'static str {
        match self.inner.format {
            amble::scenario::Format::Walkway => "walkway",
            amble::scenario::Format::CommonRoad2020a | amble::scenario::Format::CommonRoad2018 => {
                "commonroad"
            }
        }
    }

    /// The file it was loaded from, as given.
    #[getter]
    fn path(&self) -> String {
        self.path.display().to_string()
    }

    /// Number of obstacles in the world.
    #[getter]
    fn obstacles(&self) -> usize {
        self.inner.world.obstacles.len()
    }

    /// Length of the reference path, m.
    #[getter]
    fn path_length(&self) -> f64 {
        self.inner.world.reference.length()
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, format={:?}, path={:?})",
            self.inner.name,
            self.format(),
            self.path.display().to_string()
        )
    }
}

/// Loads a scenario: CommonRoad XML (2020a, 2018a/b) or Amble's walkway
/// TOML. Raises `ScenarioError` naming the file, element or field, and
/// line of a malformed file.
#[pyfunction]
fn load_scenario(py: Python<'_>, path: PathBuf) -> PyResult<Scenario> {
    let loaded = py
        .detach(|| amble::scenario::load(&path))
        .map_err(|e| ScenarioError::new_err(message(&e)))?;
    Ok(Scenario {
        inner: Arc::new(loaded),
        path,
    })
}

/// Runs `scenario` in closed loop (replanning every `replan` steps) and
/// returns `(metrics, trajectory)`: `metrics` the dict of `metrics.json`,
/// `trajectory` a float array with the columns of `trajectory.csv`
/// (`TRAJECTORY_COLUMNS`), unrounded.
///
/// `device`: `None` (the bundled walker for a walkway, the car for a
/// CommonRoad file), `"walker"`, `"car"`, or a profile/URDF path.
/// `config`: a planner configuration file (TOML) or `None`.
#[pyfunction]
#[pyo3(signature = (scenario, method = "proposed", device = None, config = None, *, replan = 1, max_steps = None))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    method: &str,
    device: Option<String>,
    config: Option<PathBuf>,
    replan: usize,
    max_steps: Option<usize>,
) -> PyResult<Bound<'py, PyTuple>> {
    let method = parse_method(method)?;
    let source = device
        .as_deref()
        .map_or(DeviceSource::Default, DeviceSource::parse);
    let device = load_device(py, &source, Some(&scenario.inner))?;
    let config = ConfigSource {
        file: config,
        ..ConfigSource::new(method)
    }
    .load()
    .map_err(|e| eval_error(&e))?;
    let sim = SimConfig {
        replan_every: replan,
        max_steps,
    };
    let inner = Arc::clone(&scenario.inner);
    let result = py
        .detach(move || amble_eval::simulate(&inner, device, config, &sim, |_, _| {}))
        .map_err(|e| eval_error(&e))?;
    let json = serde_json::to_string(&result.metrics)
        .map_err(|e| AmbleError::new_err(format!("metrics: {e}")))?;
    let metrics = py.import("json")?.call_method1("loads", (json,))?;
    let flat: Vec<f64> = result.executed.iter().flat_map(|e| e.row()).collect();
    let rows = result.executed.len();
    let trajectory = Array2::from_shape_vec((rows, TRAJECTORY_COLUMN_COUNT), flat)
        .map_err(|e| AmbleError::new_err(format!("trajectory: {e}")))?
        .into_pyarray(py);
    PyTuple::new(py, [metrics, trajectory.into_any()])
}

/// One obstacle dict of `World(obstacles=…)`, read into the builder.
fn add_obstacle(
    b: WorldBuilder,
    index: usize,
    o: &Bound<'_, PyDict>,
    names: &mut Names,
) -> PyResult<WorldBuilder> {
    let field = |key: &str| format!("obstacles[{index}].{key}");
    let bad = |text: String| WorldError::new_err(text);
    const KEYS: [&str; 7] = [
        "circle",
        "polygon",
        "position",
        "velocity",
        "trajectory",
        "covariance",
        "label",
    ];
    for key in o.keys() {
        let key: String = key
            .extract()
            .map_err(|_| bad(format!("`obstacles[{index}]`: keys must be strings")))?;
        if !KEYS.contains(&key.as_str()) {
            return Err(bad(format!(
                "`obstacles[{index}]`: unknown key `{key}` (expected one of {})",
                KEYS.join(", ")
            )));
        }
    }
    let extract = |key: &str| o.get_item(key);
    let label: String = match extract("label")? {
        Some(v) => v
            .extract()
            .map_err(|_| bad(format!("`{}` must be a str", field("label"))))?,
        None => format!("obstacles[{index}]"),
    };
    let pair = |key: &str| -> PyResult<Option<[f64; 2]>> {
        extract(key)?
            .map(|v| {
                v.extract::<[f64; 2]>()
                    .map_err(|_| bad(format!("`{}` must be [x, y]", field(key))))
            })
            .transpose()
    };
    match (extract("circle")?, extract("polygon")?) {
        (Some(r), None) => {
            let radius: f64 = r
                .extract()
                .map_err(|_| bad(format!("`{}` must be the radius (m)", field("circle"))))?;
            let trajectory: Option<Vec<[f64; 3]>> = extract("trajectory")?
                .map(|v| {
                    v.extract().map_err(|_| {
                        bad(format!("`{}` must be [[t, x, y], …]", field("trajectory")))
                    })
                })
                .transpose()?;
            let covariance: Option<[[f64; 2]; 2]> = extract("covariance")?
                .map(|v| {
                    v.extract().map_err(|_| {
                        bad(format!(
                            "`{}` must be [[a, b], [c, d]]",
                            field("covariance")
                        ))
                    })
                })
                .transpose()?;
            let position = pair("position")?;
            let velocity = pair("velocity")?;
            let agent = match (position, velocity, trajectory) {
                (Some(p), None, None) if covariance.is_none() => {
                    names.statics.push(index);
                    return Ok(b.static_circle(&label, p, radius));
                }
                (Some(p), v, None) => {
                    TrackedAgent::constant_velocity(p, v.unwrap_or([0.0; 2]), radius)
                }
                (None, None, Some(samples)) => TrackedAgent::predicted(samples, radius),
                _ => {
                    return Err(bad(format!(
                        "`obstacles[{index}]`: a circle needs `position` (and `velocity` for a moving one) or a `trajectory`, not both"
                    )));
                }
            };
            let agent = match covariance {
                Some(c) => agent.with_covariance(c),
                None => agent,
            };
            names.agents.push(index);
            Ok(b.agent(agent))
        }
        (None, Some(p)) => {
            for key in ["position", "velocity", "trajectory", "covariance"] {
                if extract(key)?.is_some() {
                    return Err(bad(format!(
                        "`{}`: a polygon is static, its vertices in the world frame",
                        field(key)
                    )));
                }
            }
            let points: Vec<[f64; 2]> = p
                .extract()
                .map_err(|_| bad(format!("`{}` must be [[x, y], …]", field("polygon"))))?;
            names.statics.push(index);
            Ok(b.static_polygon(&label, points))
        }
        _ => Err(bad(format!(
            "`obstacles[{index}]` needs exactly one of `circle` (radius, m) and `polygon` (vertices)"
        ))),
    }
}

/// Which obstacle dict each of the builder's static shapes and agents came
/// from, to name a bad value by the caller's index.
#[derive(Default)]
struct Names {
    statics: Vec<usize>,
    agents: Vec<usize>,
}

impl Names {
    /// The builder's `static_shapes[i]` / `agents[i]` as `obstacles[k]`.
    fn rename(&self, text: &str) -> String {
        let mut out = text.to_string();
        for (prefix, list) in [("static_shapes", &self.statics), ("agents", &self.agents)] {
            for (i, k) in list.iter().enumerate().rev() {
                out = out.replace(&format!("`{prefix}[{i}]"), &format!("`obstacles[{k}]"));
            }
        }
        out
    }
}

/// A width argument: one number for the whole path, or one per point.
#[derive(FromPyObject)]
enum Width {
    Constant(f64),
    PerPoint(Vec<f64>),
}

/// A world for `Planner.plan`: the reference path (a polyline, m), the
/// corridor's widths to the left and right edge (a number, or one per
/// path point), and the obstacles at time `t`:
///
/// - `{"circle": r, "position": [x, y]}`: a static disc;
/// - `{"circle": r, "position": [x, y], "velocity": [vx, vy]}`: a tracked
///   agent at constant velocity (optionally `"covariance": [[..], [..]]`,
///   m², which widens its disc);
/// - `{"circle": r, "trajectory": [[t, x, y], …]}`: a predicted agent;
/// - `{"polygon": [[x, y], …]}`: a static polygon;
///
/// each with an optional `"label"`. Every value is checked; a bad one
/// raises `WorldError` naming it (`path[3].x`, `obstacles[1].radius`).
#[pyclass(module = "amble", frozen)]
struct World {
    inner: Arc<amble::world::World>,
}

#[pymethods]
impl World {
    #[new]
    #[pyo3(signature = (path, left, right, obstacles = None, *, t = 0.0))]
    fn new(
        path: Vec<[f64; 2]>,
        left: Width,
        right: Width,
        obstacles: Option<Vec<Bound<'_, PyDict>>>,
        t: f64,
    ) -> PyResult<Self> {
        let n = path.len();
        let mut b = WorldBuilder::new(path).time(t);
        b = match (left, right) {
            (Width::Constant(l), Width::Constant(r)) => b.constant_widths(l, r),
            (l, r) => {
                let per = |w: Width| match w {
                    Width::Constant(c) => vec![c; n],
                    Width::PerPoint(v) => v,
                };
                let (l, r) = (per(l), per(r));
                if l.len() != r.len() {
                    return Err(WorldError::new_err(format!(
                        "`left` has {} widths and `right` {}: give one per path point",
                        l.len(),
                        r.len()
                    )));
                }
                b.vertex_widths(l.into_iter().zip(r).map(|(l, r)| [l, r]).collect())
            }
        };
        let mut names = Names::default();
        for (i, o) in obstacles.unwrap_or_default().iter().enumerate() {
            b = add_obstacle(b, i, o, &mut names)?;
        }
        let world = b
            .build()
            .map_err(|e| WorldError::new_err(names.rename(&message(&e))))?;
        Ok(Self {
            inner: Arc::new(world),
        })
    }

    /// Length of the reference path, m.
    #[getter]
    fn length(&self) -> f64 {
        self.inner.reference.length()
    }

    /// Number of obstacles.
    #[getter]
    fn obstacles(&self) -> usize {
        self.inner.obstacles.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "World(length={:.2}, obstacles={})",
            self.inner.reference.length(),
            self.inner.obstacles.len()
        )
    }
}

/// Columns of `Plan.trajectory`.
const PLAN_COLUMNS: [&str; 7] = ["t", "x", "y", "heading", "v", "a", "kappa"];

/// The outcome of `Planner.plan`.
#[pyclass(module = "amble", frozen)]
struct Plan {
    /// `"ok"` or `"emergency"` (no candidate was feasible: the trajectory
    /// is a stop within the device's brake and jerk limits).
    #[pyo3(get)]
    status: &'static str,
    /// `"continued"` (from the previous plan) or `"reinitialised"` (from
    /// the measurement).
    #[pyo3(get)]
    mode: &'static str,
    /// Why the cycle was re-initialised (`None` when it continued).
    #[pyo3(get)]
    reason: Option<String>,
    /// Candidates generated this cycle.
    #[pyo3(get)]
    candidates: usize,
    /// Candidates that passed every feasibility check.
    #[pyo3(get)]
    feasible: usize,
    trajectory: Vec<f64>,
}

#[pymethods]
impl Plan {
    /// The trajectory: one row per sample, columns `t, x, y, heading, v,
    /// a, kappa` (`PLAN_COLUMNS`; s, m, m, rad, m/s, m/s², 1/m).
    #[getter]
    fn trajectory<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let rows = self.trajectory.len() / PLAN_COLUMNS.len();
        Array2::from_shape_vec((rows, PLAN_COLUMNS.len()), self.trajectory.clone())
            .map(|a| a.into_pyarray(py))
            .map_err(|e| AmbleError::new_err(format!("trajectory: {e}")))
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan(status={:?}, mode={:?}, points={})",
            self.status,
            self.mode,
            self.trajectory.len() / PLAN_COLUMNS.len()
        )
    }
}

fn reason(r: Reinit) -> String {
    match r {
        Reinit::NoPlan => "no previous plan".into(),
        Reinit::OutsidePlan { t, start, end } => {
            format!("t = {t:.3} s outside the previous plan's [{start:.3}, {end:.3}] s")
        }
        Reinit::Position { error, tolerance } => {
            format!("position off the plan by {error:.3} m (tolerance {tolerance} m)")
        }
        Reinit::Heading { error, tolerance } => {
            format!("heading off the plan by {error:.3} rad (tolerance {tolerance} rad)")
        }
        Reinit::Speed { error, tolerance } => {
            format!("speed off the plan by {error:.3} m/s (tolerance {tolerance} m/s)")
        }
        Reinit::PathChanged => "the reference path changed".into(),
        other => format!("{other:?}"),
    }
}

/// A planner for a device: it keeps its previous plan between calls and
/// continues from it while the measured state tracks it (within 0.2 m,
/// 0.2 rad, 0.2 m/s); `reset()` forgets it.
///
/// `method`: `"proposed"`, `"baseline"`, `"regulation_only"`,
/// `"momentum_only"`; `device`: `"walker"`, `"car"` or a profile/URDF
/// path; `config`: a planner configuration file (TOML) or `None`.
#[pyclass(module = "amble", frozen)]
struct Planner {
    session: Mutex<Session>,
    method: Method,
}

#[pymethods]
impl Planner {
    #[new]
    #[pyo3(signature = (method = "proposed", device = "walker", config = None))]
    fn new(py: Python<'_>, method: &str, device: &str, config: Option<PathBuf>) -> PyResult<Self> {
        let method = parse_method(method)?;
        let model = load_device(py, &DeviceSource::parse(device), None)?;
        let config = ConfigSource {
            file: config,
            ..ConfigSource::new(method)
        }
        .load()
        .map_err(|e| eval_error(&e))?;
        let planner =
            RustPlanner::new(config, model).map_err(|e| ConfigError::new_err(message(&e)))?;
        Ok(Self {
            session: Mutex::new(Session::new(planner)),
            method,
        })
    }

    /// The method's name.
    #[getter]
    fn method(&self) -> &'static str {
        self.method.name()
    }

    /// One planning cycle from the measured state (s, m, m, rad, m/s,
    /// m/s²) on `world`. Raises `PlanError` naming a NaN or out-of-range
    /// field, or a state off the path; the previous plan is then
    /// forgotten.
    #[pyo3(signature = (world, *, t, x, y, heading, speed = 0.0, accel = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn plan(
        &self,
        py: Python<'_>,
        world: &World,
        t: f64,
        x: f64,
        y: f64,
        heading: f64,
        speed: f64,
        accel: f64,
    ) -> PyResult<Plan> {
        let m = Measurement {
            t,
            x,
            y,
            heading,
            speed,
            accel,
        };
        let world = Arc::clone(&world.inner);
        py.detach(|| {
            let mut session = self
                .session
                .lock()
                .map_err(|_| AmbleError::new_err("the planner was poisoned by a panic"))?;
            let report = session
                .cycle(&m, &world)
                .map_err(|e| PlanError::new_err(message(&e)))?;
            let (mode, why) = match report.mode {
                StartMode::Continued => ("continued", None),
                StartMode::Reinitialised(r) => ("reinitialised", Some(reason(r))),
            };
            let plan = report.plan;
            let trajectory = plan
                .trajectory
                .iter()
                .flat_map(|q| [q.t, q.x, q.y, q.theta, q.v, q.a, q.kappa])
                .collect();
            Ok(Plan {
                status: match plan.status {
                    PlanStatus::Ok => "ok",
                    PlanStatus::Emergency => "emergency",
                },
                mode,
                reason: why,
                candidates: plan.candidates.len(),
                feasible: plan.feasible,
                trajectory,
            })
        })
    }

    /// Forgets the previous plan: the next `plan` starts from its
    /// measurement.
    fn reset(&self) -> PyResult<()> {
        self.session
            .lock()
            .map_err(|_| AmbleError::new_err("the planner was poisoned by a panic"))?
            .reset();
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("Planner(method={:?})", self.method.name())
    }
}

/// The extension module; `amble/__init__.py` re-exports it.
#[pymodule]
fn _amble(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_function(wrap_pyfunction!(load_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_class::<Scenario>()?;
    m.add_class::<World>()?;
    m.add_class::<Planner>()?;
    m.add_class::<Plan>()?;
    m.add("AmbleError", py.get_type::<AmbleError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("DeviceError", py.get_type::<DeviceError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("WorldError", py.get_type::<WorldError>())?;
    m.add("PlanError", py.get_type::<PlanError>())?;
    let columns: Vec<&str> = amble_eval::TRAJECTORY_COLUMNS.split(',').collect();
    m.add("TRAJECTORY_COLUMNS", PyTuple::new(py, columns)?)?;
    m.add("PLAN_COLUMNS", PyTuple::new(py, PLAN_COLUMNS)?)?;
    Ok(())
}

//! Scenario loaders: CommonRoad XML (2020a and the 2018a/b layout) and the
//! Amble walkway format (TOML), each turned into an [`amble_world::World`]
//! and an [`amble_world::Task`].
//!
//! For CommonRoad, the loader finds the route from the lanelet holding the
//! initial position to the goal lanelets (Dijkstra over successors; a lane
//! change to an adjacent same-direction lanelet only if no successor route
//! exists), joins the route's centre lines, extends them past the goal and
//! smooths them into the reference path, and builds the corridor from the
//! route lanelets' bounds and those of their same-direction neighbours. A
//! goal with no position (only a time window: "drive safely until t") is a
//! [`GoalKind::Survival`] goal, routed by lane following from the start
//! lanelet. An obstacle recorded at the planning problem's initial state
//! (the ego itself, in files made for criticality metrics) is left out of
//! the world and listed in [`Scenario::excluded_obstacles`]. A walkway file
//! gives the centre line and widths directly.
//!
//! ```
//! let toml = r#"
//! time_limit = 30.0
//! [path]
//! centre = [[0, 0], [20, 0]]
//! width = 2.0
//! [start]
//! s = 1.0
//! [goal]
//! s = 18.0
//! "#;
//! let sc = amble_scenario::from_walkway_str(toml, "mini.toml")?;
//! assert_eq!(sc.format, amble_scenario::Format::Walkway);
//! println!("{}", sc.summary());
//! # Ok::<(), amble_scenario::Error>(())
//! ```

#![expect(
    clippy::result_large_err,
    reason = "errors carry file, line, element, id and value by design; a load builds at most one"
)]

mod commonroad;
mod error;
mod geom;
mod route;
mod summary;
mod walkway;

use std::path::{Path, PathBuf};

use amble_path::PathOptions;
use amble_world::{GoalKind, GoalRegion, Obstacle, Shape, SurfaceProfile, Task, World};

pub use error::{Error, Result};
pub use summary::{ExcludedSummary, GoalSummary, Summary};

/// Added to the end of a CommonRoad goal's time window to give the run
/// time limit, s.
pub const TIME_LIMIT_MARGIN: f64 = 0.5;

/// Which reader produced a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum Format {
    /// CommonRoad XML, version 2020a.
    CommonRoad2020a,
    /// CommonRoad XML, versions 2018a/2018b (`<obstacle><role>`, lanelet
    /// `<speedLimit>`).
    CommonRoad2018,
    /// The Amble walkway format (TOML).
    Walkway,
}

impl std::fmt::Display for Format {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Format::CommonRoad2020a => "CommonRoad 2020a",
            Format::CommonRoad2018 => "CommonRoad 2018",
            Format::Walkway => "walkway",
        })
    }
}

/// A neighbouring lanelet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Adjacent {
    /// Its id.
    pub id: i64,
    /// Whether it runs in the same direction (`drivingDir="same"`).
    pub same_direction: bool,
}

/// A CommonRoad lanelet: a stretch of lane between two bounds.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Lanelet {
    /// Id from the file.
    pub id: i64,
    /// Left bound, in driving direction, m.
    pub left: Vec<[f64; 2]>,
    /// Right bound, m.
    pub right: Vec<[f64; 2]>,
    /// Centre line: midpoints of the bounds (resampled to equal counts
    /// first if the bounds' vertex counts differ), m.
    pub centre: Vec<[f64; 2]>,
    /// Predecessor ids.
    pub predecessors: Vec<i64>,
    /// Successor ids.
    pub successors: Vec<i64>,
    /// Left neighbour.
    pub adjacent_left: Option<Adjacent>,
    /// Right neighbour.
    pub adjacent_right: Option<Adjacent>,
    /// `laneletType` values (`urban`, `intersection`, …).
    pub lanelet_types: Vec<String>,
    /// Speed limit, m/s: the lowest of its MAX_SPEED traffic signs (2020a)
    /// or its `<speedLimit>` (2018).
    pub speed_limit: Option<f64>,
    /// `lineMarking` of the left bound (`solid`, `dashed`, …), if given.
    pub left_marking: Option<String>,
    /// `lineMarking` of the right bound, if given.
    pub right_marking: Option<String>,
}

impl Lanelet {
    /// The lanelet's outline: left bound forward, right bound backward.
    #[must_use]
    pub fn polygon(&self) -> Vec<[f64; 2]> {
        self.left
            .iter()
            .copied()
            .chain(self.right.iter().rev().copied())
            .collect()
    }

    /// Length of the centre line, m.
    #[must_use]
    pub fn length(&self) -> f64 {
        geom::length(&self.centre)
    }

    /// Whether the point lies inside the lanelet's outline.
    #[must_use]
    pub fn contains(&self, p: [f64; 2]) -> bool {
        amble_world::point_in_polygon(&self.polygon(), p)
    }
}

/// How CommonRoad maps become reference paths and corridors.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadOptions {
    /// Smoothing of the joined centre lines.
    pub path: PathOptions,
    /// Spacing of corridor samples along s, m.
    pub corridor_step: f64,
    /// Widen the corridor over the same-direction neighbours of the route's
    /// lanelets (where their bounds touch the route's), so a lane change or
    /// an evasion can be sampled into them; `false` keeps to the route's
    /// own bounds (and those of a lane change it makes).
    pub corridor_adjacent: bool,
    /// Overtaking room, m: along the stretch where a static obstacle stands
    /// in the corridor, from this far before it to this far past it, the
    /// corridor also takes in the route's opposite-direction neighbours
    /// across a bound not marked `solid` (a two-lane road's other lane, to
    /// pass a parked or broken-down vehicle; `ZAM_Over-1_1` of the corpus).
    /// Elsewhere the other lane stays out. 0 switches it off; default 50
    /// (2.5 s at 20 m/s before the obstacle to leave the lane, as much
    /// after it to come back). Only with
    /// [`corridor_adjacent`](Self::corridor_adjacent).
    pub overtake_lead: f64,
    /// Straight extension of the path past the end of the goal lanelet, m.
    pub goal_extension: f64,
    /// Cost of a lane change in the route search, m of driving.
    pub lane_change_penalty: f64,
    /// Pace assumed for a goal with only a time window, m/s: its
    /// lane-following route is made at least `(window end − t0) ·
    /// max(survival_pace, initial speed, start lanelet's speed limit)`
    /// long where the map allows (the default is the bundled car's pace).
    pub survival_pace: f64,
}

impl Default for LoadOptions {
    fn default() -> Self {
        Self {
            path: PathOptions {
                spacing: 1.0,
                smoothing_passes: 6,
                ..PathOptions::default()
            },
            corridor_step: 0.5,
            corridor_adjacent: true,
            overtake_lead: 50.0,
            goal_extension: 20.0,
            lane_change_penalty: 50.0,
            survival_pace: 10.0,
        }
    }
}

/// Why an obstacle of the file was left out of the world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ExclusionReason {
    /// Its initial state coincides with the planning problem's (same time
    /// step, position within [`EGO_POSITION_TOL`], heading within
    /// [`EGO_HEADING_TOL`]): it is the ego vehicle, recorded among the
    /// obstacles.
    RecordedEgo,
}

impl ExclusionReason {
    /// Words for messages and `metrics.json` (`"recorded ego"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::RecordedEgo => "recorded ego",
        }
    }
}

/// An obstacle of the file that is not part of the world.
#[derive(Debug, Clone, PartialEq)]
pub struct ExcludedObstacle {
    /// Its id in the file.
    pub id: i64,
    /// Why it was left out.
    pub reason: ExclusionReason,
    /// What it would have added to the world.
    pub parts: Vec<Obstacle>,
}

/// An obstacle starting within this distance of the planning problem's
/// initial position (and at its time step and heading) is the recorded
/// ego, m.
pub const EGO_POSITION_TOL: f64 = 0.5;
/// ... and within this heading difference, rad.
pub const EGO_HEADING_TOL: f64 = 0.2;

/// A loaded scenario: the map as read, the route, and the world and task a
/// planner works on.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The file it came from (as given to [`load`], or the source name).
    pub source: PathBuf,
    /// Which reader produced it.
    pub format: Format,
    /// Scenario name (CommonRoad `benchmarkID`, walkway `name`, else the
    /// file stem).
    pub name: String,
    /// All lanelets of the map (empty for walkways).
    pub lanelets: Vec<Lanelet>,
    /// Lanelet ids of the route, start to goal (empty for walkways).
    pub route: Vec<i64>,
    /// Length of the route's joined centre lines (the walkway's centre
    /// polyline), before extension and smoothing, m.
    pub route_length: f64,
    /// Goal lanelets of the task: those its goal names, else those holding
    /// a goal shape's centre (empty for walkways). The route ends in one.
    pub goal_lanelets: Vec<i64>,
    /// Ids of the file's planning problems; the first is the task.
    pub planning_problems: Vec<i64>,
    /// Every goal state of the task's planning problem; `task.goal` is the
    /// first (the route leads to it).
    pub goals: Vec<GoalRegion>,
    /// The planning world.
    pub world: World,
    /// The task.
    pub task: Task,
    /// Obstacles of the file left out of `world` (the recorded ego), in
    /// file order.
    pub excluded_obstacles: Vec<ExcludedObstacle>,
}

impl Scenario {
    /// What a user checks first (see [`Summary`]).
    #[must_use]
    pub fn summary(&self) -> Summary {
        Summary::of(self)
    }
}

/// Loads a scenario with default [`LoadOptions`]: `.xml` as CommonRoad,
/// `.toml` as a walkway; other extensions by content (`<` first → XML).
///
/// # Errors
/// [`Error::Io`] if the file cannot be read, else the reader's errors.
pub fn load(path: impl AsRef<Path>) -> Result<Scenario> {
    load_with(path, &LoadOptions::default())
}

/// [`load`] with options.
///
/// # Errors
/// As [`load`].
pub fn load_with(path: impl AsRef<Path>, opts: &LoadOptions) -> Result<Scenario> {
    let path = path.as_ref();
    let bytes = std::fs::read(path).map_err(|cause| Error::Io {
        path: path.to_owned(),
        cause,
    })?;
    let text = String::from_utf8(bytes).map_err(|e| Error::Io {
        path: path.to_owned(),
        cause: std::io::Error::new(std::io::ErrorKind::InvalidData, e),
    })?;
    let name = path.display().to_string();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let mut sc = match ext.as_deref() {
        Some("xml") => from_commonroad_str_with(&text, &name, opts)?,
        Some("toml") => from_walkway_str(&text, &name)?,
        _ if text
            .trim_start_matches('\u{feff}')
            .trim_start()
            .starts_with('<') =>
        {
            from_commonroad_str_with(&text, &name, opts)?
        }
        _ => from_walkway_str(&text, &name)?,
    };
    sc.source = path.to_owned();
    Ok(sc)
}

fn stem(source_name: &str) -> String {
    Path::new(source_name)
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or(source_name)
        .to_owned()
}

/// Reads a CommonRoad scenario from a string with default [`LoadOptions`];
/// `source_name` names it in errors.
///
/// # Errors
/// Malformed XML, missing or invalid elements, unknown references, no
/// route, or a path or corridor that cannot be built.
pub fn from_commonroad_str(xml: &str, source_name: &str) -> Result<Scenario> {
    from_commonroad_str_with(xml, source_name, &LoadOptions::default())
}

/// [`from_commonroad_str`] with options.
///
/// # Errors
/// As [`from_commonroad_str`].
pub fn from_commonroad_str_with(
    xml: &str,
    source_name: &str,
    opts: &LoadOptions,
) -> Result<Scenario> {
    let file = source_name;
    let parsed = commonroad::parse(xml, file)?;
    // `parse` guarantees at least one problem with at least one goal
    let problem = &parsed.problems[0];
    let goal = &problem.goals[0];
    let index: std::collections::HashMap<i64, usize> = parsed
        .lanelets
        .iter()
        .enumerate()
        .map(|(i, l)| (l.id, i))
        .collect();
    let start = [problem.initial.x, problem.initial.y];
    if let Some((i, distance, half_width)) = route::nearest_lanelet(&parsed.lanelets, start)
        && distance > half_width
    {
        return Err(Error::StartOffRoad {
            file: file.to_owned(),
            line: problem.initial_line,
            problem: problem.id,
            x: start[0],
            y: start[1],
            distance,
            lanelet: parsed.lanelets[i].id,
            half_width,
        });
    }
    // the ego vehicle recorded among the obstacles (files made for
    // criticality metrics): at the planning problem's initial state
    let half_step = 0.5 * parsed.dt;
    let is_ego = |ob: &commonroad::FileObstacle| {
        ob.initial.is_some_and(|(t, pose)| {
            (t - problem.t0).abs() < half_step
                && (pose.x - start[0]).hypot(pose.y - start[1]) <= EGO_POSITION_TOL
                && amble_path::wrap_angle(pose.theta - problem.initial.theta).abs()
                    <= EGO_HEADING_TOL
        })
    };
    // static obstacles' outlines, the recorded ego's not among them: where
    // one stands in the corridor, the route may borrow the opposite lane
    // to pass it
    let statics: Vec<Vec<[f64; 2]>> = parsed
        .obstacles
        .iter()
        .filter(|ob| !is_ego(ob))
        .flat_map(|ob| &ob.parts)
        .filter_map(|o| match &o.motion {
            amble_world::Motion::Static(pose) => Some((o, *pose)),
            _ => None,
        })
        .flat_map(|(o, pose)| {
            o.shapes
                .iter()
                .map(move |sh| sh.vertices().iter().map(|&p| pose.apply(p)).collect())
        })
        .collect();
    let survival = goal.shapes.is_empty() && goal.lanelets.is_empty();
    let goal_lanelets = if survival {
        Vec::new()
    } else {
        goal_lanelet_indices(&parsed.lanelets, &index, goal)
    };
    let geo = if survival {
        let start_limit = route::lanelets_at(&parsed.lanelets, start)
            .iter()
            .filter_map(|&i| parsed.lanelets[i].speed_limit)
            .fold(0.0, f64::max);
        let pace = opts
            .survival_pace
            .max(problem.initial.v.abs())
            .max(start_limit);
        let window = (goal.time.end - problem.t0).max(0.0);
        route::build_following(
            file,
            &parsed.lanelets,
            start,
            problem.initial.theta,
            window * pace,
            &statics,
            opts,
        )?
    } else {
        // a region goal ends the task where the route does (the goal
        // lanelets are its last); CommonRoad maps end where the recording
        // did, just past them, so the corridor runs on over the path's
        // straight extension: with the map's end as the hard end 4 of the
        // corpus's region goals could not be entered at their goal speed
        let geo = route::build(
            file,
            &parsed.lanelets,
            start,
            problem.initial.theta,
            &goal_lanelets,
            &statics,
            opts,
        )?;
        let end = geo.reference.length();
        route::RouteGeometry {
            corridor: geo.corridor.clone().with_end(end),
            ..geo
        }
    };
    let route_set: std::collections::HashSet<i64> = geo.route.iter().copied().collect();
    let speed_limit = parsed
        .lanelets
        .iter()
        .filter(|l| route_set.contains(&l.id))
        .filter_map(|l| l.speed_limit)
        .reduce(f64::min);
    let goals: Vec<GoalRegion> = problem
        .goals
        .iter()
        .map(|g| goal_region(&parsed.lanelets, &index, &geo, g))
        .collect();
    let task = Task {
        initial: problem.initial,
        t0: problem.t0,
        goal: goals[0].clone(),
        time_limit: goal.time.end + TIME_LIMIT_MARGIN,
    };
    let name = if parsed.name.is_empty() {
        stem(file)
    } else {
        parsed.name.clone()
    };
    let goal_ids = goal_lanelets
        .iter()
        .map(|&i| parsed.lanelets[i].id)
        .collect();
    let (mut obstacles, mut excluded_obstacles) = (Vec::new(), Vec::new());
    for ob in parsed.obstacles {
        if is_ego(&ob) {
            excluded_obstacles.push(ExcludedObstacle {
                id: ob.id,
                reason: ExclusionReason::RecordedEgo,
                parts: ob.parts,
            });
        } else {
            obstacles.extend(ob.parts);
        }
    }
    let world = World {
        name: name.clone(),
        reference: geo.reference,
        corridor: geo.corridor,
        obstacles,
        surface: SurfaceProfile::default(),
        speed_limit,
        dt: parsed.dt,
    };
    Ok(Scenario {
        source: PathBuf::from(source_name),
        format: parsed.format,
        name,
        lanelets: parsed.lanelets,
        route: geo.route,
        route_length: geo.route_length,
        goal_lanelets: goal_ids,
        planning_problems: parsed.problems.iter().map(|p| p.id).collect(),
        goals,
        world,
        task,
        excluded_obstacles,
    })
}

/// Goal lanelets: those the goal names, else those holding a goal shape's
/// centre (or the nearest to it).
fn goal_lanelet_indices(
    lanelets: &[Lanelet],
    index: &std::collections::HashMap<i64, usize>,
    goal: &commonroad::GoalSpec,
) -> Vec<usize> {
    let mut out: Vec<usize> = goal
        .lanelets
        .iter()
        .filter_map(|id| index.get(id).copied())
        .collect();
    if out.is_empty() {
        for s in &goal.shapes {
            out.extend(route::lanelets_at(lanelets, commonroad::shape_centre(s)));
        }
    }
    out.sort_unstable();
    out.dedup();
    out
}

/// The goal region in the world frame, with `s_goal` the projection of its
/// centre (a goal lanelet's centre-line midpoint, a shape's centre; of
/// several, the one nearest the path).
fn goal_region(
    lanelets: &[Lanelet],
    index: &std::collections::HashMap<i64, usize>,
    geo: &route::RouteGeometry,
    g: &commonroad::GoalSpec,
) -> GoalRegion {
    if g.shapes.is_empty() && g.lanelets.is_empty() {
        // only a time window: drive safely to its end, as far as the
        // lane-following route goes
        return GoalRegion {
            kind: GoalKind::Survival,
            shapes: Vec::new(),
            time: Some(g.time),
            velocity: g.velocity,
            orientation: g.orientation,
            s_goal: geo.route_end_s,
        };
    }
    let mut centres: Vec<[f64; 2]> = g.shapes.iter().map(commonroad::shape_centre).collect();
    let mut shapes = g.shapes.clone();
    for id in &g.lanelets {
        if let Some(&i) = index.get(id) {
            let l = &lanelets[i];
            shapes.push(Shape::Polygon {
                points: l.polygon(),
            });
            let cum = geom::cumulative(&l.centre);
            centres.push(geom::point_at(&l.centre, &cum, 0.5 * l.length()));
        }
    }
    let path = &geo.reference;
    let s_goal = centres
        .iter()
        .map(|c| path.project(c[0], c[1], None))
        .min_by(|a, b| a.d.abs().total_cmp(&b.d.abs()))
        .map_or(path.length(), |p| p.s.clamp(0.0, path.length()));
    GoalRegion {
        kind: GoalKind::Region,
        shapes,
        time: Some(g.time),
        velocity: g.velocity,
        orientation: g.orientation,
        s_goal,
    }
}

/// Reads a walkway scenario (TOML) from a string; `source_name` names it in
/// errors.
///
/// # Errors
/// TOML syntax or schema errors ([`Error::Toml`]), values out of range
/// ([`Error::InvalidField`]), or a path that cannot be built.
pub fn from_walkway_str(toml: &str, source_name: &str) -> Result<Scenario> {
    let w = walkway::parse(toml, source_name)?;
    let name = w.name.clone().unwrap_or_else(|| stem(source_name));
    let mut world = w.world;
    world.name.clone_from(&name);
    Ok(Scenario {
        source: PathBuf::from(source_name),
        format: Format::Walkway,
        name,
        lanelets: Vec::new(),
        route: Vec::new(),
        route_length: w.centre_length,
        goal_lanelets: Vec::new(),
        planning_problems: Vec::new(),
        goals: vec![w.task.goal.clone()],
        world,
        task: w.task,
        excluded_obstacles: Vec::new(),
    })
}

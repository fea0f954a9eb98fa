//! A validated [`World`] from live data: the reference path from a polyline
//! with its corridor widths, static shapes, tracked agents (constant
//! velocity or a predicted trajectory, with a position covariance), surface
//! `β(s)` and where the route ends. Every value is checked in
//! [`WorldBuilder::build`]; a bad one is a [`BuildError`] naming it
//! (`path[3]`, `agents[1].trajectory[2].t`, …), never a silently dropped
//! obstacle or a NaN inside the planner.

use amble_path::{PathOptions, ReferencePath};

use crate::{
    Corridor, CorridorError, GoalKind, GoalRegion, Interval, Motion, Obstacle, ObstacleKind, Pose,
    STOP_SPEED, Shape, SurfaceProfile, SurfaceZone, TimedPose, World,
};

/// Largest coordinate magnitude accepted, m (as the scenario loaders).
pub const MAX_COORD: f64 = 1e7;

/// Most trajectory samples of one constant-velocity agent
/// (`prediction_span / dt`).
const MAX_AGENT_SAMPLES: f64 = 1e5;

/// A value handed to [`WorldBuilder`] is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum BuildError {
    /// A number is NaN or infinite.
    #[error("`{field}` is not finite ({value})")]
    NonFinite {
        /// Dotted name of the value (`path[3].x`, `agents[0].radius`).
        field: String,
        /// The value.
        value: f64,
    },
    /// A finite number outside its range.
    #[error("`{field}` = {value} is out of range: {expected}")]
    OutOfRange {
        /// Dotted name of the value.
        field: String,
        /// The value.
        value: f64,
        /// What is required.
        expected: &'static str,
    },
    /// The path polyline has fewer than two points.
    #[error("`path` has {points} point(s); a reference path needs at least 2")]
    TooFewPoints {
        /// Number of points given.
        points: usize,
    },
    /// Two consecutive path points coincide (a zero-length segment; per
    /// vertex widths could not be placed).
    #[error("`path[{index}]` coincides with `path[{}]` (a zero-length segment)", index - 1)]
    RepeatedPoint {
        /// Index of the second of the two points.
        index: usize,
    },
    /// The polyline cannot be made into a smooth path (a cusp, too long).
    #[error("`path`: {0}")]
    Path(#[source] amble_path::Error),
    /// Per-vertex widths whose count differs from the path's points.
    #[error("`widths`: {count} width pair(s) for {points} path points (give one per point)")]
    WidthCount {
        /// Width pairs given.
        count: usize,
        /// Path points.
        points: usize,
    },
    /// Both widths of a station are zero: its left edge does not lie left
    /// of its right edge.
    #[error(
        "`{field}`: left = {left} m and right = {right} m leave no corridor (left + right must be > 0)"
    )]
    ZeroWidth {
        /// Dotted name (`widths[2]`).
        field: String,
        /// Distance to the left edge, m.
        left: f64,
        /// Distance to the right edge, m.
        right: f64,
    },
    /// Trajectory times that do not increase.
    #[error("`{field}`: t = {value} s does not come after the previous sample's t = {previous} s")]
    TimesNotIncreasing {
        /// Dotted name of the sample's time (`agents[1].trajectory[3].t`).
        field: String,
        /// The previous sample's time, s.
        previous: f64,
        /// This sample's time, s.
        value: f64,
    },
    /// A predicted trajectory with fewer than two samples.
    #[error("`{field}` has {samples} sample(s); a predicted trajectory needs at least 2")]
    TooFewSamples {
        /// Dotted name (`agents[0].trajectory`).
        field: String,
        /// Samples given.
        samples: usize,
    },
    /// A position covariance that is not symmetric positive definite.
    #[error(
        "`{field}` = [[{}, {}], [{}, {}]] m² is not symmetric positive definite",
        covariance[0][0], covariance[0][1], covariance[1][0], covariance[1][1]
    )]
    CovarianceNotPositiveDefinite {
        /// Dotted name (`agents[1].covariance`).
        field: String,
        /// The matrix.
        covariance: [[f64; 2]; 2],
    },
    /// A shape that covers no area (a polygon of fewer than 3 points or
    /// of zero area).
    #[error("`{field}`: the shape is empty ({reason})")]
    EmptyShape {
        /// Dotted name (`static_shapes[2]`).
        field: String,
        /// Why.
        reason: &'static str,
    },
    /// The corridor could not be built from the widths.
    #[error("`widths`: {0}")]
    Corridor(#[source] CorridorError),
}

/// Result alias of the builder.
pub type BuildResult<T> = Result<T, BuildError>;

/// Widths of the corridor around the path: distances (m, each `≥ 0`, their
/// sum `> 0`) from the centre line to the left and to the right edge.
#[derive(Debug, Clone, PartialEq)]
pub enum Widths {
    /// The same at every arc length.
    Constant {
        /// Distance to the left edge, m.
        left: f64,
        /// Distance to the right edge, m.
        right: f64,
    },
    /// One `[left, right]` pair per path point, linear in between (placed
    /// at each point's projection onto the smoothed path).
    PerVertex(Vec<[f64; 2]>),
}

/// How a tracked agent moves.
#[derive(Debug, Clone, PartialEq)]
pub enum AgentMotion {
    /// From `position` at the builder's time, at this velocity `[vx, vy]`
    /// (m/s) for [`WorldBuilder::prediction_span`] seconds.
    ConstantVelocity([f64; 2]),
    /// Predicted positions `[t, x, y]` (s, m), times strictly increasing;
    /// the agent is present only within their span.
    Predicted(Vec<[f64; 3]>),
}

/// An agent from perception: a disc of `radius` moving as `motion`, with
/// an optional position covariance.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackedAgent {
    /// Pedestrian (the default) or another dynamic agent.
    pub kind: ObstacleKind,
    /// Radius of the agent's disc, m (> 0).
    pub radius: f64,
    /// Position at the builder's time, m (constant velocity only; a
    /// predicted trajectory starts at its first sample).
    pub position: [f64; 2],
    /// How it moves.
    pub motion: AgentMotion,
    /// Position covariance `Σ` (m², symmetric positive definite). The
    /// agent's disc grows by `k √λ_max(Σ)`, `k` =
    /// [`WorldBuilder::covariance_sigmas`]: the planner's collision check
    /// then keeps the device `k` standard deviations (along the most
    /// uncertain direction) clear of the agent's estimated disc.
    pub covariance: Option<[[f64; 2]; 2]>,
}

impl TrackedAgent {
    /// A pedestrian at `position` walking at `velocity` (m/s).
    #[must_use]
    pub fn constant_velocity(position: [f64; 2], velocity: [f64; 2], radius: f64) -> Self {
        Self {
            kind: ObstacleKind::Pedestrian,
            radius,
            position,
            motion: AgentMotion::ConstantVelocity(velocity),
            covariance: None,
        }
    }

    /// A pedestrian along predicted positions `[t, x, y]`.
    #[must_use]
    pub fn predicted(samples: Vec<[f64; 3]>, radius: f64) -> Self {
        let position = samples.first().map_or([0.0, 0.0], |p| [p[1], p[2]]);
        Self {
            kind: ObstacleKind::Pedestrian,
            radius,
            position,
            motion: AgentMotion::Predicted(samples),
            covariance: None,
        }
    }

    /// The same agent with a position covariance (m²).
    #[must_use]
    pub fn with_covariance(mut self, covariance: [[f64; 2]; 2]) -> Self {
        self.covariance = Some(covariance);
        self
    }

    /// The same agent of another kind (a cyclist as
    /// [`ObstacleKind::Dynamic`]).
    #[must_use]
    pub fn with_kind(mut self, kind: ObstacleKind) -> Self {
        self.kind = kind;
        self
    }
}

/// A static shape in the world frame.
#[derive(Debug, Clone, PartialEq)]
enum StaticShape {
    Circle { center: [f64; 2], radius: f64 },
    Box { pose: Pose, length: f64, width: f64 },
    Polygon { pose: Pose, points: Vec<[f64; 2]> },
}

/// Builds a [`World`] from a device's live data, checking every value.
///
/// ```
/// use amble_world::{TrackedAgent, WorldBuilder};
/// let world = WorldBuilder::new(vec![[0.0, 0.0], [20.0, 0.0], [30.0, 5.0]])
///     .constant_widths(1.2, 1.2)
///     .static_circle("bollard", [8.0, 0.4], 0.15)
///     .agent(TrackedAgent::constant_velocity([15.0, -0.5], [-1.0, 0.0], 0.3)
///         .with_covariance([[0.04, 0.0], [0.0, 0.04]]))
///     .build()?;
/// assert_eq!(world.obstacles.len(), 2);
/// assert!(WorldBuilder::new(vec![[0.0, 0.0]]).build().is_err());
/// # Ok::<(), amble_world::BuildError>(())
/// ```
#[derive(Debug, Clone)]
pub struct WorldBuilder {
    name: String,
    path: Vec<[f64; 2]>,
    path_options: PathOptions,
    widths: Widths,
    shapes: Vec<(String, StaticShape)>,
    agents: Vec<TrackedAgent>,
    surface: Vec<SurfaceZone>,
    speed_limit: Option<f64>,
    route_end: Option<f64>,
    time: f64,
    dt: f64,
    prediction_span: f64,
    covariance_sigmas: f64,
}

impl WorldBuilder {
    /// A builder for the path through `path` (m, world frame). Defaults: a
    /// corridor of 1 m to each side, no obstacles, no surface zones, the
    /// route ending where the path does, time 0, `dt` 0.1 s, agents
    /// predicted 10 s ahead, covariances inflating discs by 2 σ.
    #[must_use]
    pub fn new(path: Vec<[f64; 2]>) -> Self {
        Self {
            name: String::new(),
            path,
            path_options: PathOptions::default(),
            widths: Widths::Constant {
                left: 1.0,
                right: 1.0,
            },
            shapes: Vec::new(),
            agents: Vec::new(),
            surface: Vec::new(),
            speed_limit: None,
            route_end: None,
            time: 0.0,
            dt: 0.1,
            prediction_span: 10.0,
            covariance_sigmas: 2.0,
        }
    }

    /// Names the world ([`World::name`]).
    #[must_use]
    pub fn name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// How the polyline is resampled and smoothed (the loaders' defaults
    /// otherwise).
    #[must_use]
    pub fn path_options(mut self, options: PathOptions) -> Self {
        self.path_options = options;
        self
    }

    /// The same widths (m, to the left and to the right edge) everywhere.
    #[must_use]
    pub fn constant_widths(mut self, left: f64, right: f64) -> Self {
        self.widths = Widths::Constant { left, right };
        self
    }

    /// One `[left, right]` width pair (m) per path point.
    #[must_use]
    pub fn vertex_widths(mut self, widths: Vec<[f64; 2]>) -> Self {
        self.widths = Widths::PerVertex(widths);
        self
    }

    /// A static disc (bollard, post) centred at `center` (m).
    #[must_use]
    pub fn static_circle(mut self, label: &str, center: [f64; 2], radius: f64) -> Self {
        self.shapes
            .push((label.to_owned(), StaticShape::Circle { center, radius }));
        self
    }

    /// A static box of `length` (along the pose's heading) × `width` (m),
    /// centred at `pose` (bench, parked car).
    #[must_use]
    pub fn static_box(mut self, label: &str, pose: Pose, length: f64, width: f64) -> Self {
        self.shapes.push((
            label.to_owned(),
            StaticShape::Box {
                pose,
                length,
                width,
            },
        ));
        self
    }

    /// A static simple polygon, vertices in order, world frame (m).
    #[must_use]
    pub fn static_polygon(self, label: &str, points: Vec<[f64; 2]>) -> Self {
        self.static_polygon_at(label, Pose::default(), points)
    }

    /// A static simple polygon whose vertices (in order, m) are given in
    /// the frame of `pose` (a shape from a map, placed where it stands).
    #[must_use]
    pub fn static_polygon_at(mut self, label: &str, pose: Pose, points: Vec<[f64; 2]>) -> Self {
        self.shapes
            .push((label.to_owned(), StaticShape::Polygon { pose, points }));
        self
    }

    /// A tracked agent.
    #[must_use]
    pub fn agent(mut self, agent: TrackedAgent) -> Self {
        self.agents.push(agent);
        self
    }

    /// A stretch `[s_start, s_end]` (m of arc length) of irregular surface,
    /// `β ∈ [0, 1]`.
    #[must_use]
    pub fn surface(mut self, s_start: f64, s_end: f64, beta: f64) -> Self {
        self.surface.push(SurfaceZone {
            s_start,
            s_end,
            beta,
        });
        self
    }

    /// Speed limit of the map, m/s.
    #[must_use]
    pub fn speed_limit(mut self, v: f64) -> Self {
        self.speed_limit = Some(v);
        self
    }

    /// Where the mapped route ends, m of arc length (`(0, length]`; the
    /// path's end by default): the planner stops before it.
    #[must_use]
    pub fn route_end(mut self, s_end: f64) -> Self {
        self.route_end = Some(s_end);
        self
    }

    /// Time of the data (the agents' positions), s.
    #[must_use]
    pub fn time(mut self, t: f64) -> Self {
        self.time = t;
        self
    }

    /// Step of the constant-velocity agents' trajectories, s (also
    /// [`World::dt`]).
    #[must_use]
    pub fn dt(mut self, dt: f64) -> Self {
        self.dt = dt;
        self
    }

    /// How far ahead a constant-velocity agent is predicted, s (it is
    /// absent after that: rebuild the world each cycle, as a device does).
    #[must_use]
    pub fn prediction_span(mut self, span: f64) -> Self {
        self.prediction_span = span;
        self
    }

    /// `k` of the covariance inflation `k √λ_max(Σ)` of an agent's radius
    /// ([`TrackedAgent::covariance`]), `≥ 0`.
    #[must_use]
    pub fn covariance_sigmas(mut self, k: f64) -> Self {
        self.covariance_sigmas = k;
        self
    }

    /// Checks every value and builds the world.
    ///
    /// # Errors
    /// The first bad value as a [`BuildError`] naming it.
    pub fn build(self) -> BuildResult<World> {
        let time = finite("time", self.time)?;
        let dt = positive("dt", self.dt)?;
        let span = positive("prediction_span", self.prediction_span)?;
        if span / dt > MAX_AGENT_SAMPLES {
            return Err(BuildError::OutOfRange {
                field: "prediction_span".into(),
                value: span,
                expected: "at most 1e5 steps of dt",
            });
        }
        let sigmas = non_negative("covariance_sigmas", self.covariance_sigmas)?;
        let reference = reference_path(&self.path, &self.path_options)?;
        let length = reference.length();
        let s_end = match self.route_end {
            Some(s) => {
                let s = finite("route_end", s)?;
                if s <= 0.0 || s > length + 1e-9 {
                    return Err(BuildError::OutOfRange {
                        field: "route_end".into(),
                        value: s,
                        expected: "in (0, path length]",
                    });
                }
                s
            }
            None => length,
        };
        let corridor = self.corridor(&reference, s_end)?;
        let mut obstacles = Vec::with_capacity(self.shapes.len() + self.agents.len());
        for (i, (label, shape)) in self.shapes.iter().enumerate() {
            let id = next_id(&obstacles);
            obstacles.push(static_obstacle(
                &format!("static_shapes[{i}]"),
                id,
                label,
                shape,
            )?);
        }
        for (i, agent) in self.agents.iter().enumerate() {
            let id = next_id(&obstacles);
            let field = format!("agents[{i}]");
            obstacles.push(tracked(&field, id, agent, time, dt, span, sigmas)?);
        }
        let mut zones = Vec::with_capacity(self.surface.len());
        for (i, z) in self.surface.iter().enumerate() {
            let f = |name: &str| format!("surface[{i}].{name}");
            let s_start = non_negative(&f("s_start"), z.s_start)?;
            let s_end = finite(&f("s_end"), z.s_end)?;
            if s_end <= s_start {
                return Err(BuildError::OutOfRange {
                    field: f("s_end"),
                    value: s_end,
                    expected: "> s_start",
                });
            }
            let beta = finite(&f("beta"), z.beta)?;
            if !(0.0..=1.0).contains(&beta) {
                return Err(BuildError::OutOfRange {
                    field: f("beta"),
                    value: beta,
                    expected: "in [0, 1]",
                });
            }
            zones.push(SurfaceZone {
                s_start,
                s_end,
                beta,
            });
        }
        let speed_limit = self
            .speed_limit
            .map(|v| positive("speed_limit", v))
            .transpose()?;
        Ok(World {
            name: self.name,
            reference,
            corridor,
            obstacles,
            surface: SurfaceProfile { zones },
            speed_limit,
            dt,
        })
    }

    fn corridor(&self, reference: &ReferencePath, s_end: f64) -> BuildResult<Corridor> {
        let (s, left, right) = match &self.widths {
            Widths::Constant { left, right } => {
                let (l, r) = width_pair("widths", [*left, *right])?;
                (vec![0.0], vec![l], vec![r])
            }
            Widths::PerVertex(pairs) => {
                if pairs.len() != self.path.len() {
                    return Err(BuildError::WidthCount {
                        count: pairs.len(),
                        points: self.path.len(),
                    });
                }
                let (mut s, mut left, mut right) = (Vec::new(), Vec::new(), Vec::new());
                let mut hint = None;
                for (i, (p, w)) in self.path.iter().zip(pairs).enumerate() {
                    let (l, r) = width_pair(&format!("widths[{i}]"), *w)?;
                    let si = reference.project(p[0], p[1], hint).s.clamp(0.0, s_end);
                    hint = Some(si);
                    match s.last() {
                        // a vertex projecting onto (or behind) the previous
                        // station: keep the narrower of the two
                        Some(&prev) if si <= prev + 1e-6 => {
                            let k = s.len() - 1;
                            left[k] = f64::min(left[k], l);
                            right[k] = f64::min(right[k], r);
                        }
                        _ => {
                            s.push(si);
                            left.push(l);
                            right.push(r);
                        }
                    }
                }
                (s, left, right)
            }
        };
        corridor_from_widths(s, left, right, s_end).map_err(BuildError::Corridor)
    }
}

/// The corridor of widths measured from the centre line (m, `left`, `right`
/// each `≥ 0`, at stations `s` strictly increasing) ending at `s_end`: the
/// bounds `d_left = left`, `d_right = −right`. The walkway loader and
/// [`WorldBuilder`] both build their corridor here.
///
/// # Errors
/// [`CorridorError`] naming the bad station.
pub fn corridor_from_widths(
    s: Vec<f64>,
    left: Vec<f64>,
    right: Vec<f64>,
    s_end: f64,
) -> Result<Corridor, CorridorError> {
    let right = right.into_iter().map(|r| -r).collect();
    Corridor::new(s, right, left).map(|c| c.with_end(s_end))
}

/// A goal region for a builder's world: a disc of `radius` (m) at
/// `center`, its arc length by projection; `stop`: the device is to come
/// to rest in it (speed window `[0, STOP_SPEED]`,
/// [`GoalRegion::asks_for_stop`]).
///
/// # Errors
/// A non-finite centre, a radius not `> 0`, or a centre that projects
/// beyond the path's ends.
pub fn goal_region(
    world: &World,
    center: [f64; 2],
    radius: f64,
    stop: bool,
) -> BuildResult<GoalRegion> {
    let center = point("goal.center", center)?;
    let radius = positive("goal.radius", radius)?;
    let path = &world.reference;
    let pr = path.project(center[0], center[1], None);
    if pr.s < -1e-6 || pr.s > path.length() + 1e-6 {
        return Err(BuildError::OutOfRange {
            field: "goal.center".into(),
            value: pr.s,
            expected: "a point beside the path (its projection's arc length within the path)",
        });
    }
    Ok(GoalRegion {
        kind: GoalKind::Region,
        shapes: vec![Shape::Circle { radius, center }],
        time: None,
        velocity: stop.then_some(Interval {
            start: 0.0,
            end: STOP_SPEED,
        }),
        orientation: None,
        s_goal: pr.s.clamp(0.0, path.length()),
    })
}

fn next_id(obstacles: &[Obstacle]) -> i64 {
    i64::try_from(obstacles.len() + 1).unwrap_or(i64::MAX)
}

fn finite(field: &str, value: f64) -> BuildResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(BuildError::NonFinite {
            field: field.to_owned(),
            value,
        })
    }
}

fn positive(field: &str, value: f64) -> BuildResult<f64> {
    let v = finite(field, value)?;
    if v > 0.0 {
        Ok(v)
    } else {
        Err(BuildError::OutOfRange {
            field: field.to_owned(),
            value: v,
            expected: "> 0",
        })
    }
}

fn non_negative(field: &str, value: f64) -> BuildResult<f64> {
    let v = finite(field, value)?;
    if v >= 0.0 {
        Ok(v)
    } else {
        Err(BuildError::OutOfRange {
            field: field.to_owned(),
            value: v,
            expected: "≥ 0",
        })
    }
}

fn coordinate(field: &str, value: f64) -> BuildResult<f64> {
    let v = finite(field, value)?;
    if v.abs() <= MAX_COORD {
        Ok(v)
    } else {
        Err(BuildError::OutOfRange {
            field: field.to_owned(),
            value: v,
            expected: "within ±1e7 m",
        })
    }
}

fn point(field: &str, p: [f64; 2]) -> BuildResult<[f64; 2]> {
    Ok([
        coordinate(&format!("{field}.x"), p[0])?,
        coordinate(&format!("{field}.y"), p[1])?,
    ])
}

fn width_pair(field: &str, [left, right]: [f64; 2]) -> BuildResult<(f64, f64)> {
    let l = non_negative(&format!("{field}.left"), left)?;
    let r = non_negative(&format!("{field}.right"), right)?;
    if l > 1000.0 || r > 1000.0 {
        let (name, value) = if l > 1000.0 {
            ("left", l)
        } else {
            ("right", r)
        };
        return Err(BuildError::OutOfRange {
            field: format!("{field}.{name}"),
            value,
            expected: "at most 1000 m",
        });
    }
    if l + r <= 0.0 {
        return Err(BuildError::ZeroWidth {
            field: field.to_owned(),
            left: l,
            right: r,
        });
    }
    Ok((l, r))
}

/// The reference path through `path`, each point checked and named.
fn reference_path(path: &[[f64; 2]], options: &PathOptions) -> BuildResult<ReferencePath> {
    if path.len() < 2 {
        return Err(BuildError::TooFewPoints { points: path.len() });
    }
    for (i, p) in path.iter().enumerate() {
        point(&format!("path[{i}]"), *p)?;
        if i > 0 && (p[0] - path[i - 1][0]).hypot(p[1] - path[i - 1][1]) <= 1e-9 {
            return Err(BuildError::RepeatedPoint { index: i });
        }
    }
    ReferencePath::from_polyline_with(path, options).map_err(BuildError::Path)
}

fn static_obstacle(
    field: &str,
    id: i64,
    label: &str,
    shape: &StaticShape,
) -> BuildResult<Obstacle> {
    let f = |name: &str| format!("{field}.{name}");
    let (shape, pose) = match shape {
        StaticShape::Circle { center, radius } => {
            let center = point(&f("center"), *center)?;
            let radius = positive(&f("radius"), *radius)?;
            (
                Shape::Circle {
                    radius,
                    center: [0.0, 0.0],
                },
                Pose {
                    x: center[0],
                    y: center[1],
                    theta: 0.0,
                },
            )
        }
        StaticShape::Box {
            pose,
            length,
            width,
        } => {
            let xy = point(&f("pose"), [pose.x, pose.y])?;
            let theta = finite(&f("pose.theta"), pose.theta)?;
            let length = positive(&f("length"), *length)?;
            let width = positive(&f("width"), *width)?;
            (
                Shape::Rectangle {
                    length,
                    width,
                    center: [0.0, 0.0],
                    orientation: 0.0,
                },
                Pose {
                    x: xy[0],
                    y: xy[1],
                    theta,
                },
            )
        }
        StaticShape::Polygon { pose, points } => {
            let xy = point(&f("pose"), [pose.x, pose.y])?;
            let theta = finite(&f("pose.theta"), pose.theta)?;
            let pts = points
                .iter()
                .enumerate()
                .map(|(i, p)| point(&f(&format!("points[{i}]")), *p))
                .collect::<BuildResult<Vec<_>>>()?;
            if pts.len() < 3 {
                return Err(BuildError::EmptyShape {
                    field: field.to_owned(),
                    reason: "a polygon needs at least 3 points",
                });
            }
            if polygon_area(&pts) <= 1e-12 {
                return Err(BuildError::EmptyShape {
                    field: field.to_owned(),
                    reason: "the polygon's area is zero",
                });
            }
            (
                Shape::Polygon { points: pts },
                Pose {
                    x: xy[0],
                    y: xy[1],
                    theta,
                },
            )
        }
    };
    Ok(Obstacle {
        id,
        kind: ObstacleKind::Static,
        label: label.to_owned(),
        shapes: vec![shape],
        motion: Motion::Static(pose),
    })
}

/// Absolute area of a polygon (shoelace).
fn polygon_area(p: &[[f64; 2]]) -> f64 {
    let n = p.len();
    let twice: f64 = (0..n)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            a[0] * b[1] - b[0] * a[1]
        })
        .sum();
    0.5 * twice.abs()
}

/// `√λ_max` of a symmetric positive definite 2×2 matrix, or `None`.
fn covariance_sigma(c: [[f64; 2]; 2]) -> Option<f64> {
    let [[a, b], [b2, d]] = c;
    let all_finite = [a, b, b2, d].iter().all(|v| v.is_finite());
    let scale = a.abs().max(d.abs()).max(f64::MIN_POSITIVE);
    if !all_finite || (b - b2).abs() > 1e-9 * scale || a <= 0.0 || a * d - b * b <= 0.0 {
        return None;
    }
    let mean = 0.5 * (a + d);
    let half_gap = (0.5 * (a - d)).hypot(b);
    Some((mean + half_gap).sqrt())
}

fn tracked(
    field: &str,
    id: i64,
    agent: &TrackedAgent,
    time: f64,
    dt: f64,
    span: f64,
    sigmas: f64,
) -> BuildResult<Obstacle> {
    let f = |name: &str| format!("{field}.{name}");
    let mut radius = positive(&f("radius"), agent.radius)?;
    if radius > 100.0 {
        return Err(BuildError::OutOfRange {
            field: f("radius"),
            value: radius,
            expected: "at most 100 m",
        });
    }
    if let Some(c) = agent.covariance {
        let sigma =
            covariance_sigma(c).ok_or_else(|| BuildError::CovarianceNotPositiveDefinite {
                field: f("covariance"),
                covariance: c,
            })?;
        radius += sigmas * sigma;
    }
    let samples = match &agent.motion {
        AgentMotion::ConstantVelocity(v) => {
            let p = point(&f("position"), agent.position)?;
            let vx = finite(&f("velocity.x"), v[0])?;
            let vy = finite(&f("velocity.y"), v[1])?;
            let speed = vx.hypot(vy);
            if speed > 100.0 {
                return Err(BuildError::OutOfRange {
                    field: f("velocity"),
                    value: speed,
                    expected: "a speed of at most 100 m/s",
                });
            }
            let theta = if speed > 1e-9 { vy.atan2(vx) } else { 0.0 };
            let n = (span / dt).ceil() as usize;
            (0..=n)
                .map(|k| {
                    let tau = k as f64 * dt;
                    TimedPose {
                        t: time + tau,
                        pose: Pose {
                            x: p[0] + vx * tau,
                            y: p[1] + vy * tau,
                            theta,
                        },
                        v: speed,
                    }
                })
                .collect()
        }
        AgentMotion::Predicted(points) => predicted(&f("trajectory"), points)?,
    };
    Ok(Obstacle {
        id,
        kind: agent.kind,
        label: match agent.kind {
            ObstacleKind::Pedestrian => "pedestrian",
            ObstacleKind::Dynamic => "dynamic",
            ObstacleKind::Static => "static",
        }
        .to_owned(),
        shapes: vec![Shape::Circle {
            radius,
            center: [0.0, 0.0],
        }],
        motion: if agent.kind == ObstacleKind::Static {
            Motion::Static(samples[0].pose)
        } else {
            Motion::Trajectory(samples)
        },
    })
}

/// Timed poses of predicted `[t, x, y]` samples: heading and speed of each
/// segment (the last sample keeps the last segment's).
fn predicted(field: &str, points: &[[f64; 3]]) -> BuildResult<Vec<TimedPose>> {
    if points.len() < 2 {
        return Err(BuildError::TooFewSamples {
            field: field.to_owned(),
            samples: points.len(),
        });
    }
    for (i, p) in points.iter().enumerate() {
        let t = finite(&format!("{field}[{i}].t"), p[0])?;
        point(&format!("{field}[{i}]"), [p[1], p[2]])?;
        if i > 0 && t <= points[i - 1][0] {
            return Err(BuildError::TimesNotIncreasing {
                field: format!("{field}[{i}].t"),
                previous: points[i - 1][0],
                value: t,
            });
        }
    }
    let mut out = Vec::with_capacity(points.len());
    let (mut theta, mut v) = (0.0, 0.0);
    for (i, p) in points.iter().enumerate() {
        if let Some(q) = points.get(i + 1) {
            let (dx, dy) = (q[1] - p[1], q[2] - p[2]);
            let dist = dx.hypot(dy);
            v = dist / (q[0] - p[0]);
            if !(v.is_finite() && v <= 100.0) {
                return Err(BuildError::OutOfRange {
                    field: format!("{field}[{}]", i + 1),
                    value: v,
                    expected: "a speed of at most 100 m/s from the previous sample",
                });
            }
            if dist > 1e-9 {
                theta = dy.atan2(dx);
            }
        }
        out.push(TimedPose {
            t: p[0],
            pose: Pose {
                x: p[1],
                y: p[2],
                theta,
            },
            v,
        });
    }
    // a standing start takes the heading of its first move
    if let Some(first_move) = out.iter().position(|s| s.v > 0.0) {
        let theta = out[first_move].pose.theta;
        for s in &mut out[..first_move] {
            s.pose.theta = theta;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line() -> WorldBuilder {
        WorldBuilder::new(vec![[0.0, 0.0], [10.0, 0.0], [20.0, 0.0]])
    }

    fn field_of(e: &BuildError) -> String {
        match e {
            BuildError::NonFinite { field, .. }
            | BuildError::OutOfRange { field, .. }
            | BuildError::ZeroWidth { field, .. }
            | BuildError::TimesNotIncreasing { field, .. }
            | BuildError::TooFewSamples { field, .. }
            | BuildError::CovarianceNotPositiveDefinite { field, .. }
            | BuildError::EmptyShape { field, .. } => field.clone(),
            other => format!("{other:?}"),
        }
    }

    #[test]
    fn builds_the_path_corridor_and_obstacles() {
        let w = line()
            .constant_widths(1.5, 0.5)
            .static_circle("bollard", [5.0, 0.3], 0.2)
            .static_box(
                "bench",
                Pose {
                    x: 12.0,
                    y: 1.2,
                    theta: 0.0,
                },
                1.5,
                0.5,
            )
            .agent(TrackedAgent::constant_velocity(
                [15.0, 0.0],
                [-1.0, 0.0],
                0.3,
            ))
            .surface(2.0, 4.0, 0.5)
            .time(3.0)
            .build()
            .unwrap();
        assert!((w.reference.length() - 20.0).abs() < 1e-6);
        assert_eq!(w.corridor.bounds(7.0), (-0.5, 1.5));
        assert!((w.corridor.s_end() - w.reference.length()).abs() < 1e-12);
        assert_eq!(w.obstacles.len(), 3);
        assert!(w.obstacles[0].shapes[0].contains([0.1, 0.1]));
        assert!(matches!(w.obstacles[0].motion, Motion::Static(p) if (p.x - 5.0).abs() < 1e-12));
        // the pedestrian is at its position at the builder's time and walks on
        let ped = &w.obstacles[2];
        assert_eq!(ped.kind, ObstacleKind::Pedestrian);
        assert!(ped.state_at(2.9).is_none());
        let st = ped.state_at(4.0).unwrap();
        assert!((st.pose.x - 14.0).abs() < 1e-9 && (st.velocity[0] + 1.0).abs() < 1e-9);
        assert!((w.surface.beta(3.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_polygon_at_a_pose_is_placed_there() {
        let square = vec![[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]];
        let pose = Pose {
            x: 6.0,
            y: 1.0,
            theta: std::f64::consts::FRAC_PI_4,
        };
        let w = line()
            .static_polygon_at("kiosk", pose, square.clone())
            .static_polygon("slab", square)
            .build()
            .unwrap();
        let Motion::Static(p) = w.obstacles[0].motion else {
            panic!("static");
        };
        assert_eq!(p, pose);
        // the corner (0.5, 0.5), turned by 45°, lies straight above the centre, √2/2 away
        let corner = p.apply([0.5, 0.5]);
        assert!(
            (corner[0] - 6.0).abs() < 1e-12 && (corner[1] - (1.0 + 0.5_f64.sqrt())).abs() < 1e-12
        );
        assert!(matches!(w.obstacles[1].motion, Motion::Static(q) if q == Pose::default()));
        let bad = Pose {
            theta: f64::NAN,
            ..pose
        };
        let e = line()
            .static_polygon_at("kiosk", bad, vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
            .build()
            .unwrap_err();
        assert_eq!(field_of(&e), "static_shapes[0].pose.theta");
    }

    #[test]
    fn per_vertex_widths_are_placed_at_the_vertices() {
        let w = line()
            .vertex_widths(vec![[1.0, 1.0], [2.0, 0.5], [1.0, 1.0]])
            .build()
            .unwrap();
        let (r, l) = w.corridor.bounds(10.0);
        assert!((l - 2.0).abs() < 0.05 && (r + 0.5).abs() < 0.05, "{r} {l}");
        let (r, l) = w.corridor.bounds(5.0);
        assert!((l - 1.5).abs() < 0.05 && (r + 0.75).abs() < 0.05, "{r} {l}");
    }

    #[test]
    fn covariance_inflates_the_agent_disc() {
        let agent = TrackedAgent::constant_velocity([5.0, 0.0], [0.0, 0.0], 0.3)
            .with_covariance([[0.04, 0.0], [0.0, 0.01]]);
        let w = line()
            .agent(agent.clone())
            .covariance_sigmas(1.0)
            .build()
            .unwrap();
        // √λ_max = 0.2
        assert!((w.obstacles[0].bounding_radius() - 0.5).abs() < 1e-12);
        let w = line().agent(agent).covariance_sigmas(0.0).build().unwrap();
        assert!((w.obstacles[0].bounding_radius() - 0.3).abs() < 1e-12);
        // a rotated covariance: eigenvalues 0.05 and 0.01 whatever the axes
        let c = [[0.03, 0.02], [0.02, 0.03]];
        assert!((covariance_sigma(c).unwrap() - 0.05_f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn predicted_trajectory_gives_heading_and_speed() {
        let agent =
            TrackedAgent::predicted(vec![[0.0, 5.0, 1.0], [1.0, 5.0, 1.0], [2.0, 5.0, 0.0]], 0.3);
        let w = line().agent(agent).build().unwrap();
        let st = w.obstacles[0].state_at(1.5).unwrap();
        assert!((st.pose.y - 0.5).abs() < 1e-12);
        assert!((st.velocity[1] + 1.0).abs() < 1e-9, "{:?}", st.velocity);
        assert!(w.obstacles[0].state_at(2.5).is_none());
    }

    #[test]
    fn refuses_each_bad_value_naming_it() {
        let cases: Vec<(WorldBuilder, &str)> = vec![
            (line().time(f64::NAN), "time"),
            (
                WorldBuilder::new(vec![[0.0, 0.0], [f64::INFINITY, 0.0]]),
                "path[1].x",
            ),
            (line().constant_widths(-0.5, 1.0), "widths.left"),
            (line().constant_widths(1.0, f64::NAN), "widths.right"),
            (line().constant_widths(0.0, 0.0), "widths"),
            (
                line().vertex_widths(vec![[1.0, 1.0], [1.0, -1.0], [1.0, 1.0]]),
                "widths[1].right",
            ),
            (
                line().static_circle("b", [1.0, 1.0], 0.0),
                "static_shapes[0].radius",
            ),
            (
                line().static_circle("b", [1.0, f64::NAN], 0.2),
                "static_shapes[0].center.y",
            ),
            (
                line().static_polygon("p", vec![[0.0, 0.0], [1.0, 0.0]]),
                "static_shapes[0]",
            ),
            (
                line().static_polygon("p", vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]),
                "static_shapes[0]",
            ),
            (
                line().static_box("b", Pose::default(), 1.0, -1.0),
                "static_shapes[0].width",
            ),
            (
                line().agent(TrackedAgent::predicted(
                    vec![[0.0, 1.0, 1.0], [1.0, 2.0, 1.0], [1.0, 3.0, 1.0]],
                    0.3,
                )),
                "agents[0].trajectory[2].t",
            ),
            (
                line().agent(TrackedAgent::predicted(vec![[0.0, 1.0, 1.0]], 0.3)),
                "agents[0].trajectory",
            ),
            (
                line().agent(
                    TrackedAgent::constant_velocity([1.0, 1.0], [0.0, 0.0], 0.3)
                        .with_covariance([[0.04, 0.05], [0.05, 0.04]]),
                ),
                "agents[0].covariance",
            ),
            (
                line().agent(
                    TrackedAgent::constant_velocity([1.0, 1.0], [0.0, 0.0], 0.3)
                        .with_covariance([[0.04, 0.01], [0.0, 0.04]]),
                ),
                "agents[0].covariance",
            ),
            (
                line().agent(TrackedAgent::constant_velocity(
                    [1.0, 1.0],
                    [f64::NAN, 0.0],
                    0.3,
                )),
                "agents[0].velocity.x",
            ),
            (
                line().agent(TrackedAgent::constant_velocity([1.0, 1.0], [0.0, 0.0], 0.0)),
                "agents[0].radius",
            ),
            (line().surface(1.0, 0.5, 0.2), "surface[0].s_end"),
            (line().surface(0.0, 2.0, 1.5), "surface[0].beta"),
            (line().speed_limit(0.0), "speed_limit"),
            (line().route_end(25.0), "route_end"),
            (line().dt(0.0), "dt"),
        ];
        for (builder, want) in cases {
            let e = builder.build().unwrap_err();
            assert_eq!(field_of(&e), want, "{e}");
            assert!(e.to_string().contains(want), "{e}");
        }
    }

    #[test]
    fn refuses_empty_and_degenerate_paths() {
        assert!(matches!(
            WorldBuilder::new(vec![]).build(),
            Err(BuildError::TooFewPoints { points: 0 })
        ));
        assert!(matches!(
            WorldBuilder::new(vec![[1.0, 1.0]]).build(),
            Err(BuildError::TooFewPoints { points: 1 })
        ));
        let e = WorldBuilder::new(vec![[0.0, 0.0], [5.0, 0.0], [5.0, 0.0]])
            .build()
            .unwrap_err();
        assert!(matches!(e, BuildError::RepeatedPoint { index: 2 }), "{e}");
        assert!(e.to_string().contains("path[2]"), "{e}");
        // a cusp is the path crate's error, under `path`
        let e = WorldBuilder::new(vec![[0.0, 0.0], [5.0, 0.0], [0.0, 0.1]])
            .build()
            .unwrap_err();
        assert!(matches!(e, BuildError::Path(_)), "{e}");
        assert!(matches!(
            line().vertex_widths(vec![[1.0, 1.0]]).build(),
            Err(BuildError::WidthCount {
                count: 1,
                points: 3
            })
        ));
    }

    #[test]
    fn goal_region_projects_onto_the_path() {
        let w = line().build().unwrap();
        let g = goal_region(&w, [18.0, 0.2], 0.5, true).unwrap();
        assert!((g.s_goal - 18.0).abs() < 1e-3 && g.asks_for_stop());
        assert!(
            !goal_region(&w, [18.0, 0.2], 0.5, false)
                .unwrap()
                .asks_for_stop()
        );
        let e = goal_region(&w, [18.0, 0.2], -1.0, true).unwrap_err();
        assert_eq!(field_of(&e), "goal.radius");
        let e = goal_region(&w, [40.0, 0.0], 0.5, true).unwrap_err();
        assert_eq!(field_of(&e), "goal.center");
    }
}

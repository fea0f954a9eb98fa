//! The planning world as plain data: reference path, corridor, obstacles and
//! their motion, surface irregularity `β(s)`, and the task (start, goal).
//!
//! Loaders (`amble-scenario`) build these, a device through the validated
//! [`WorldBuilder`]; planners and checkers read them.
//! Nothing here does I/O.

use amble_path::{CartesianState, ReferencePath};

mod builder;
mod extent;

pub use builder::{
    AgentMotion, BuildError, BuildResult, MAX_COORD, TrackedAgent, Widths, WorldBuilder,
    corridor_from_widths, goal_region,
};
pub use extent::{DeviceOnPath, PathBlockage, PathExtent, path_extent};

/// A pose in the plane: position (m) and heading (rad).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Pose {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Heading, rad.
    pub theta: f64,
}

impl Pose {
    /// Maps a point from this pose's local frame to the world frame.
    #[must_use]
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.theta.sin_cos();
        [self.x + c * p[0] - s * p[1], self.y + s * p[0] + c * p[1]]
    }

    /// Composes `self ∘ other` (other expressed in self's frame).
    #[must_use]
    pub fn compose(&self, other: &Pose) -> Pose {
        let p = self.apply([other.x, other.y]);
        Pose {
            x: p[0],
            y: p[1],
            theta: self.theta + other.theta,
        }
    }
}

/// A closed interval `[start, end]`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Interval {
    /// Lower end.
    pub start: f64,
    /// Upper end.
    pub end: f64,
}

impl Interval {
    /// Whether `v` lies in the interval.
    #[must_use]
    pub fn contains(&self, v: f64) -> bool {
        v >= self.start && v <= self.end
    }

    /// Midpoint.
    #[must_use]
    pub fn mid(&self) -> f64 {
        0.5 * (self.start + self.end)
    }
}

/// A planar shape in a local frame (an obstacle's body frame, or the world
/// frame for goal regions).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Shape {
    /// Rectangle of `length` (along its own x) × `width`, centred at
    /// `center`, rotated by `orientation`.
    Rectangle {
        /// Extent along the rectangle's own x axis, m.
        length: f64,
        /// Extent along its y axis, m.
        width: f64,
        /// Centre in the local frame, m.
        center: [f64; 2],
        /// Rotation in the local frame, rad.
        orientation: f64,
    },
    /// Circle.
    Circle {
        /// Radius, m.
        radius: f64,
        /// Centre in the local frame, m.
        center: [f64; 2],
    },
    /// Simple polygon (vertices in order; not necessarily convex).
    Polygon {
        /// Vertices in the local frame, m.
        points: Vec<[f64; 2]>,
    },
}

impl Shape {
    /// Polygon vertices of the shape (a circle as a regular 16-gon that
    /// circumscribes it), in the local frame.
    #[must_use]
    pub fn vertices(&self) -> Vec<[f64; 2]> {
        let mut out = Vec::new();
        self.for_each_vertex(|v| out.push(v));
        out
    }

    /// [`vertices`](Self::vertices) one by one, without allocating (the
    /// planner's per-cycle obstacle extents).
    pub fn for_each_vertex(&self, mut f: impl FnMut([f64; 2])) {
        match self {
            Shape::Rectangle {
                length,
                width,
                center,
                orientation,
            } => {
                let pose = Pose {
                    x: center[0],
                    y: center[1],
                    theta: *orientation,
                };
                let (l, w) = (0.5 * length, 0.5 * width);
                for p in [[l, w], [-l, w], [-l, -w], [l, -w]] {
                    f(pose.apply(p));
                }
            }
            Shape::Circle { radius, center } => {
                let n = 16;
                let r = radius / (std::f64::consts::PI / f64::from(n)).cos();
                for i in 0..n {
                    let a = std::f64::consts::TAU * f64::from(i) / f64::from(n);
                    f([center[0] + r * a.cos(), center[1] + r * a.sin()]);
                }
            }
            Shape::Polygon { points } => points.iter().copied().for_each(f),
        }
    }

    /// Distance from the local origin to the farthest point of the shape.
    #[must_use]
    pub fn bounding_radius(&self) -> f64 {
        match self {
            Shape::Circle { radius, center } => center[0].hypot(center[1]) + radius,
            _ => {
                let mut r = 0.0_f64;
                self.for_each_vertex(|p| r = r.max(p[0].hypot(p[1])));
                r
            }
        }
    }

    /// Whether the local point `p` lies inside the shape (boundary included).
    #[must_use]
    pub fn contains(&self, p: [f64; 2]) -> bool {
        match self {
            Shape::Rectangle {
                length,
                width,
                center,
                orientation,
            } => {
                let (s, c) = orientation.sin_cos();
                let (dx, dy) = (p[0] - center[0], p[1] - center[1]);
                let (lx, ly) = (c * dx + s * dy, -s * dx + c * dy);
                lx.abs() <= 0.5 * length && ly.abs() <= 0.5 * width
            }
            Shape::Circle { radius, center } => {
                (p[0] - center[0]).hypot(p[1] - center[1]) <= *radius
            }
            Shape::Polygon { points } => point_in_polygon(points, p),
        }
    }
}

/// Even–odd point-in-polygon test.
#[must_use]
pub fn point_in_polygon(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    let n = poly.len();
    if n < 3 {
        return false;
    }
    let mut inside = false;
    let mut j = n - 1;
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] <= x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// What kind of thing an obstacle is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum ObstacleKind {
    /// Never moves (parked car, bollard, bench, wall).
    Static,
    /// Moves along a recorded or predicted trajectory (vehicle, cyclist).
    Dynamic,
    /// A pedestrian (moves; the assistive planner keeps a wider berth).
    Pedestrian,
}

/// One sample of an obstacle's trajectory.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TimedPose {
    /// Time, s.
    pub t: f64,
    /// Pose at that time.
    pub pose: Pose,
    /// Speed along the heading, m/s.
    pub v: f64,
}

/// How an obstacle moves.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Motion {
    /// Fixed pose for all time.
    Static(Pose),
    /// Samples strictly increasing in time; present only within their span.
    Trajectory(Vec<TimedPose>),
}

/// An obstacle: a group of shapes in its body frame, and its motion.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Obstacle {
    /// Identifier from the source file.
    pub id: i64,
    /// Static, dynamic or pedestrian.
    pub kind: ObstacleKind,
    /// The source's type label (`car`, `bollard`, `pedestrian`, …).
    pub label: String,
    /// Shapes in the body frame (a union).
    pub shapes: Vec<Shape>,
    /// Motion over time.
    pub motion: Motion,
}

/// Pose and Cartesian velocity of an obstacle at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleState {
    /// Pose.
    pub pose: Pose,
    /// Velocity `[vx, vy]`, m/s.
    pub velocity: [f64; 2],
}

impl Obstacle {
    /// Pose and velocity at time `t` (linear interpolation between samples;
    /// `None` before the first or after the last sample of a trajectory).
    #[must_use]
    pub fn state_at(&self, t: f64) -> Option<ObstacleState> {
        match &self.motion {
            Motion::Static(pose) => Some(ObstacleState {
                pose: *pose,
                velocity: [0.0, 0.0],
            }),
            Motion::Trajectory(samples) => {
                let first = samples.first()?;
                let last = samples.last()?;
                const EPS: f64 = 1e-9;
                if t < first.t - EPS || t > last.t + EPS {
                    return None;
                }
                let i = samples
                    .partition_point(|p| p.t <= t)
                    .clamp(1, samples.len().max(2) - 1);
                if samples.len() == 1 {
                    let (s, c) = first.pose.theta.sin_cos();
                    return Some(ObstacleState {
                        pose: first.pose,
                        velocity: [first.v * c, first.v * s],
                    });
                }
                let (a, b) = (&samples[i - 1], &samples[i]);
                let w = ((t - a.t) / (b.t - a.t)).clamp(0.0, 1.0);
                let dth = amble_path::wrap_angle(b.pose.theta - a.pose.theta);
                let theta = a.pose.theta + w * dth;
                let v = a.v + w * (b.v - a.v);
                let (s, c) = theta.sin_cos();
                Some(ObstacleState {
                    pose: Pose {
                        x: a.pose.x + w * (b.pose.x - a.pose.x),
                        y: a.pose.y + w * (b.pose.y - a.pose.y),
                        theta,
                    },
                    velocity: [v * c, v * s],
                })
            }
        }
    }

    /// Largest distance from the body origin to any point of its shapes, m.
    #[must_use]
    pub fn bounding_radius(&self) -> f64 {
        self.shapes
            .iter()
            .map(Shape::bounding_radius)
            .fold(0.0, f64::max)
    }

    /// Whether the obstacle moves.
    #[must_use]
    pub fn is_static(&self) -> bool {
        matches!(self.motion, Motion::Static(_))
    }
}

/// The drivable corridor around the reference path: right and left bounds
/// `d_right(s) < d_left(s)` (m, signed along the left normal), piecewise
/// linear in `s`, held constant beyond the ends.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Corridor {
    s: Vec<f64>,
    right: Vec<f64>,
    left: Vec<f64>,
    /// Lookup table over `[s_0, s_last]` (built by [`Corridor::new`]; empty
    /// after deserialising, when [`bounds`](Corridor::bounds) falls back to
    /// a binary search).
    #[serde(skip)]
    index: BucketIndex,
    /// Where the mapped walkway or road ends (`None`: it does not end).
    #[serde(default)]
    end: Option<f64>,
}

/// Uniform buckets over the corridor's `s` range: bucket `b` holds the
/// first sample index whose `s` lies beyond the bucket's start, so a lookup
/// is one multiply and a short forward scan (O(1) for the corridors of a
/// route, whose samples are about evenly spaced) instead of a binary search.
/// Measured on the proposed cycle of ZAM_Tjunction-1_100 (corridor of 400+
/// samples): the binary search was 15 % of the cycle's time.
#[derive(Debug, Clone, Default, PartialEq)]
struct BucketIndex {
    s0: f64,
    inv_h: f64,
    first: Vec<u32>,
}

impl BucketIndex {
    fn new(s: &[f64]) -> Self {
        let n = s.len();
        if n < 8 || n > u32::MAX as usize {
            return Self::default();
        }
        let (s0, span) = (s[0], s[n - 1] - s[0]);
        let buckets = 2 * n;
        let inv_h = buckets as f64 / span;
        let mut first = Vec::with_capacity(buckets + 1);
        let mut i = 0;
        for b in 0..=buckets {
            let start = s0 + b as f64 / inv_h;
            while i < n && s[i] <= start {
                i += 1;
            }
            // a bucket's first candidate never lies past the true answer
            first.push(u32::try_from(i.saturating_sub(1)).unwrap_or(0));
        }
        Self { s0, inv_h, first }
    }

    /// `s.partition_point(|&v| v <= x)` for `x` inside `(s_0, s_last)`.
    fn upper(&self, s: &[f64], x: f64) -> usize {
        if self.first.is_empty() {
            return s.partition_point(|&v| v <= x);
        }
        let b = (((x - self.s0) * self.inv_h) as usize).min(self.first.len() - 1);
        let mut i = self.first[b] as usize;
        while i > 0 && s[i - 1] > x {
            i -= 1;
        }
        while i < s.len() && s[i] <= x {
            i += 1;
        }
        i
    }
}

/// A corridor could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CorridorError {
    /// The three sample vectors differ in length or are empty.
    #[error("corridor samples: {s} s, {right} right, {left} left (need equal, non-zero counts)")]
    Lengths {
        /// Number of `s` samples.
        s: usize,
        /// Number of right-bound samples.
        right: usize,
        /// Number of left-bound samples.
        left: usize,
    },
    /// A sample is non-finite, `s` is not increasing, or right ≥ left.
    #[error("corridor sample {index} invalid: s = {s}, right = {right}, left = {left}")]
    Sample {
        /// Index of the sample.
        index: usize,
        /// Its arc length.
        s: f64,
        /// Right bound.
        right: f64,
        /// Left bound.
        left: f64,
    },
}

impl Corridor {
    /// Corridor from samples; `s` strictly increasing, `right < left`.
    ///
    /// # Errors
    /// [`CorridorError`] naming the bad sample.
    pub fn new(s: Vec<f64>, right: Vec<f64>, left: Vec<f64>) -> Result<Self, CorridorError> {
        if s.is_empty() || s.len() != right.len() || s.len() != left.len() {
            return Err(CorridorError::Lengths {
                s: s.len(),
                right: right.len(),
                left: left.len(),
            });
        }
        for i in 0..s.len() {
            let ok = s[i].is_finite()
                && right[i].is_finite()
                && left[i].is_finite()
                && right[i] < left[i]
                && (i == 0 || s[i] > s[i - 1]);
            if !ok {
                return Err(CorridorError::Sample {
                    index: i,
                    s: s[i],
                    right: right[i],
                    left: left[i],
                });
            }
        }
        let index = BucketIndex::new(&s);
        Ok(Self {
            s,
            right,
            left,
            index,
            end: None,
        })
    }

    /// The same corridor ending at arc length `s_end` (m): nothing past it
    /// is drivable ([`s_end`](Self::s_end)). A non-finite `s_end` leaves it
    /// without an end.
    #[must_use]
    pub fn with_end(mut self, s_end: f64) -> Self {
        self.end = s_end.is_finite().then_some(s_end);
        self
    }

    /// A corridor of constant bounds.
    ///
    /// # Errors
    /// If `right >= left` or a bound is not finite.
    pub fn constant(right: f64, left: f64) -> Result<Self, CorridorError> {
        Self::new(vec![0.0], vec![right], vec![left])
    }

    /// `(d_right(s), d_left(s))`.
    #[must_use]
    pub fn bounds(&self, s: f64) -> (f64, f64) {
        let n = self.s.len();
        if n == 1 || s <= self.s[0] {
            return (self.right[0], self.left[0]);
        }
        if s >= self.s[n - 1] {
            return (self.right[n - 1], self.left[n - 1]);
        }
        let i = self.index.upper(&self.s, s).clamp(1, n - 1);
        let w = (s - self.s[i - 1]) / (self.s[i] - self.s[i - 1]);
        (
            self.right[i - 1] + w * (self.right[i] - self.right[i - 1]),
            self.left[i - 1] + w * (self.left[i] - self.left[i - 1]),
        )
    }

    /// Indices of the samples with `lo < s_i < hi` (the bucket look-up of
    /// [`bounds`](Self::bounds); empty when `hi ≤ lo`).
    #[must_use]
    pub fn samples_between(&self, lo: f64, hi: f64) -> std::ops::Range<usize> {
        let n = self.s.len();
        let from = if lo < self.s[0] {
            0
        } else if lo >= self.s[n - 1] {
            n
        } else {
            self.index.upper(&self.s, lo)
        };
        let mut to = if hi > self.s[n - 1] {
            n
        } else if hi <= self.s[0] {
            0
        } else {
            self.index.upper(&self.s, hi)
        };
        while to > from && self.s[to - 1] >= hi {
            to -= 1;
        }
        from..to.max(from)
    }

    /// Centre `d_c(s)` of the corridor.
    #[must_use]
    pub fn centre(&self, s: f64) -> f64 {
        let (r, l) = self.bounds(s);
        0.5 * (r + l)
    }

    /// The band the device centre may use at `s`: the corridor narrowed
    /// by `margin` on each side, `(d_right(s) + margin, d_left(s) − margin)`
    /// (a single line where the two meet), or `None` where the corridor is
    /// narrower than `2·margin`. What to do there is the caller's: the
    /// baseline's grid samples a thin band at the [`centre`](Self::centre),
    /// the momentum objective's bounds close on it.
    #[must_use]
    pub fn narrowed(&self, s: f64, margin: f64) -> Option<(f64, f64)> {
        let (r, l) = self.bounds(s);
        let (lo, hi) = (r + margin, l - margin);
        (lo <= hi).then_some((lo, hi))
    }

    /// Width `d_left − d_right` at `s`.
    #[must_use]
    pub fn width(&self, s: f64) -> f64 {
        let (r, l) = self.bounds(s);
        l - r
    }

    /// Arc length where the mapped walkway or road ends, m (∞ for a
    /// corridor built without an end, [`with_end`](Self::with_end)).
    /// Bounds are held constant past the last sample for look-ups, but
    /// nothing past the end is drivable: the planner stops before it
    /// (`amble::task::hard_end`).
    #[must_use]
    pub fn s_end(&self) -> f64 {
        self.end.unwrap_or(f64::INFINITY)
    }

    /// The samples `(s, right, left)`.
    #[must_use]
    pub fn samples(&self) -> (&[f64], &[f64], &[f64]) {
        (&self.s, &self.right, &self.left)
    }
}

/// A stretch of irregular surface (bumps, cobbles, tactile paving) along the
/// path, with descriptor `β ∈ [0, 1]` (paper eq. (13): `v_des(β)`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SurfaceZone {
    /// Start, arc length m.
    pub s_start: f64,
    /// End, arc length m.
    pub s_end: f64,
    /// Irregularity β ∈ [0, 1].
    pub beta: f64,
}

/// Surface irregularity along the path: `β(s)` = the largest β of the zones
/// covering `s`, 0 elsewhere.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SurfaceProfile {
    /// The zones.
    pub zones: Vec<SurfaceZone>,
}

impl SurfaceProfile {
    /// `β(s)`.
    #[must_use]
    pub fn beta(&self, s: f64) -> f64 {
        self.zones
            .iter()
            .filter(|z| s >= z.s_start && s <= z.s_end)
            .map(|z| z.beta)
            .fold(0.0, f64::max)
    }
}

/// What kind of task a goal states.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GoalKind {
    /// Reach a region (positions, and the given speed, heading and time
    /// windows).
    #[default]
    Region,
    /// Only a time window ("drive safely until t"): reached when the end
    /// of the window is reached on the road with no collision.
    Survival,
}

impl GoalKind {
    /// The name written to `metrics.json` (`outcome.goal_kind`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Region => "region",
            Self::Survival => "survival",
        }
    }
}

/// Speeds at or below this end of a goal's speed window make the goal a
/// request to stop there (m/s): see [`GoalRegion::asks_for_stop`].
pub const STOP_SPEED: f64 = 0.5;

/// The goal of a task (CommonRoad goal region or walkway goal).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GoalRegion {
    /// Region or survival (time window only).
    #[serde(default)]
    pub kind: GoalKind,
    /// Position shapes in the world frame (any one suffices); empty = any
    /// position past `s_goal`.
    pub shapes: Vec<Shape>,
    /// Time window, s.
    pub time: Option<Interval>,
    /// Speed window, m/s.
    pub velocity: Option<Interval>,
    /// Heading window, rad.
    pub orientation: Option<Interval>,
    /// Arc length on the reference path of the goal's centre, m.
    pub s_goal: f64,
}

impl GoalRegion {
    /// Whether a state at time `t` and arc length `s` satisfies the goal:
    /// every given condition holds at once, the time window included
    /// (CommonRoad's definition: arriving early is not reaching the goal).
    #[must_use]
    pub fn is_reached(&self, state: &CartesianState, s: f64, t: f64) -> bool {
        if self.kind == GoalKind::Survival {
            return self.time.is_some_and(|w| t >= w.end - 1e-9);
        }
        let pos_ok = if self.shapes.is_empty() {
            s >= self.s_goal
        } else {
            self.shapes.iter().any(|sh| sh.contains([state.x, state.y]))
        };
        let vel_ok = self.velocity.is_none_or(|i| i.contains(state.v));
        let ori_ok = self.orientation.is_none_or(|i| {
            let mid = i.mid();
            let half = 0.5 * (i.end - i.start);
            amble_path::wrap_angle(state.theta - mid).abs() <= half
        });
        let time_ok = self.time.is_none_or(|i| i.contains(t));
        pos_ok && vel_ok && ori_ok && time_ok
    }
}

impl GoalRegion {
    /// Whether the goal asks the device to stop in it: a region goal whose
    /// speed window starts at (or below) 0 and ends at or below
    /// [`STOP_SPEED`] (a walkway destination, a CommonRoad goal with
    /// velocity `[0, 0.05]`).
    #[must_use]
    pub fn asks_for_stop(&self) -> bool {
        self.kind == GoalKind::Region
            && self
                .velocity
                .is_some_and(|w| w.start <= 1e-9 && w.end <= STOP_SPEED)
    }
}

/// A stop the task asks for: the device's reference point comes to rest at
/// `s_stop` (a destination, or the end of the mapped route), braking at
/// most `decel` and, in the last metres, with the deceleration ramping
/// down at most at `jerk`. Used as a cap on the speed a planner aims for:
/// the speed from which that braking stops in `Δ = max(s_stop − s, 0)`,
/// [`SpeedUpProfile`]'s profile from rest run backwards from `s_stop`
/// (`v_cap(s) = v_up(Δ)` with `v0 = 0`, `a_c = a_b`): a deceleration of
/// `a_b` that falls linearly to 0 at rate `j` over the last `a_b/j`
/// seconds, so the approach has no deceleration step and never brakes
/// harder than `a_b`. (The earlier `min(√(2 a_b Δ), (4.5 j Δ²)^{1/3})`
/// braked at up to `4/3 a_b` where the two branches met.)
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopProfile {
    /// Arc length where the reference point must be at rest, m.
    pub s_stop: f64,
    /// Deceleration `a_b > 0` of the approach, m/s².
    pub decel: f64,
    /// Jerk `j > 0` of the final approach, m/s³.
    pub jerk: f64,
}

impl StopProfile {
    /// The speed cap `v_cap(s)` at arc length `s` (0 at and past `s_stop`).
    #[must_use]
    pub fn speed_cap(&self, s: f64) -> f64 {
        jerk_limited_speed(0.0, 0.0, self.decel, self.jerk, self.s_stop - s)
    }

    /// Nominal motion toward the speed `v_des` under the cap: from `(s0,
    /// v0)`, speeding up at most at `accel` and never above
    /// `min(v_des, v_cap(s))`, integrated in steps of at most 10 ms up to
    /// time `t` (s). Returns `(s(t), ṡ(t))`; `ṡ` never negative and `s`
    /// never beyond `max(s0, s_stop)`.
    #[must_use]
    pub fn nominal(&self, s0: f64, v0: f64, v_des: f64, accel: f64, t: f64) -> (f64, f64) {
        const STEP: f64 = 0.01;
        let n = (t.max(0.0) / STEP).ceil().clamp(1.0, 1e5) as usize;
        let h = t.max(0.0) / n as f64;
        let (mut s, mut v) = (s0, v0.max(0.0));
        for _ in 0..n {
            let target = v_des.min(self.speed_cap(s)).max(0.0);
            let v_next = if v < target {
                (v + accel.max(0.0) * h).min(target)
            } else {
                target
            };
            s += 0.5 * (v + v_next) * h;
            v = v_next;
        }
        (s.min(s0.max(self.s_stop)), v)
    }
}

/// The start-up counterpart of [`StopProfile`]: from speed `v0` and
/// acceleration `a0` at arc length `s0` the device speeds up with the
/// acceleration growing at rate `jerk` from `a0` to `accel` and then held
/// there. Used as a cap on the pace a planner aims for while it is below it.
/// With `â0 = clamp(a0, 0, a_c)`, `t1 = (a_c − â0)/j`,
/// `Δ1 = v0 t1 + ½ â0 t1² + j t1³/6`, `v1 = v0 + â0 t1 + j t1²/2` and
/// `Δ = max(s − s0, 0)`:
///
/// $$ v_{up}(s) = \begin{cases} v_0 + \hat a_0 t + \tfrac12 j t^2,\ \ v_0 t + \tfrac12 \hat a_0 t^2 + \tfrac16 j t^3 = \Delta & \Delta \le \Delta_1 \\
///    \sqrt{v_1^2 + 2 a_c (\Delta - \Delta_1)} & \Delta > \Delta_1 \end{cases} $$
///
/// the first branch by the cubic's one non-negative root (Cardano when
/// `â0 = 0`, else Newton's method from `t1`, which converges from above on
/// the convex, increasing left side). A start from rest (`a0 = 0`) is then
/// free of an acceleration step and never above `a_c`; a replan during the
/// speed-up (`a0` the start state's acceleration) continues the ramp where
/// the device is on it instead of restarting its onset from zero
/// acceleration, which held a car at about half its `a_c`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedUpProfile {
    /// Arc length of the start, m.
    pub s0: f64,
    /// Speed at the start, m/s (negative read as 0).
    pub v0: f64,
    /// Acceleration at the start, m/s² (read clamped to `[0, accel]`).
    pub a0: f64,
    /// Acceleration `a_c > 0` of the speed-up, m/s².
    pub accel: f64,
    /// Jerk `j > 0` of its onset, m/s³.
    pub jerk: f64,
}

impl SpeedUpProfile {
    /// The speed cap `v_up(s)` at arc length `s` (`v0` at and before `s0`).
    #[must_use]
    pub fn speed_cap(&self, s: f64) -> f64 {
        let a0 = self.a0.clamp(0.0, self.accel.max(0.0));
        jerk_limited_speed(self.v0, a0, self.accel, self.jerk, s - self.s0)
    }
}

/// The speed reached over the distance `gap` (m; negative read as 0) from
/// `v0` with the acceleration growing at `jerk` from `a0 ∈ [0, accel]` to
/// `accel` and held there ([`SpeedUpProfile`]; run backwards from rest,
/// [`StopProfile`]). With `a0 = 0` the onset's cubic is solved by Cardano's
/// formula; otherwise by Newton's method from `t1`, which on the cubic's
/// increasing, convex side falls monotonically to the root.
fn jerk_limited_speed(v0: f64, a0: f64, accel: f64, jerk: f64, gap: f64) -> f64 {
    let gap = gap.max(0.0);
    let v0 = v0.max(0.0);
    let (a, j) = (accel.max(1e-9), jerk.max(1e-9));
    let t1 = ((a - a0) / j).max(0.0);
    let gap1 = v0 * t1 + 0.5 * a0 * t1 * t1 + j * t1 * t1 * t1 / 6.0;
    if gap > gap1 {
        let v1 = v0 + a0 * t1 + 0.5 * j * t1 * t1;
        return (v1 * v1 + 2.0 * a * (gap - gap1)).sqrt();
    }
    let t = if a0 > 0.0 {
        // f(t) = v0 t + ½ a0 t² + j t³/6 − Δ with f(t1) ≥ 0
        let mut t = t1;
        for _ in 0..60 {
            let f = v0 * t + 0.5 * a0 * t * t + j * t * t * t / 6.0 - gap;
            let df = v0 + a0 * t + 0.5 * j * t * t;
            if df <= 0.0 {
                break;
            }
            let next = (t - f / df).max(0.0);
            let done = (t - next).abs() <= 1e-15 * (1.0 + t);
            t = next;
            if done {
                break;
            }
        }
        t
    } else {
        // t³ + p t + q = 0 with p = 6 v0/j ≥ 0, q = −6Δ/j: one real root
        let (p, q) = (6.0 * v0 / j, -6.0 * gap / j);
        let r = (0.25 * q * q + p * p * p / 27.0).sqrt();
        ((-0.5 * q + r).cbrt() + (-0.5 * q - r).cbrt()).max(0.0)
    };
    v0 + a0 * t + 0.5 * j * t * t
}

/// Everything a planner sees of the environment.
#[derive(Debug, Clone)]
pub struct World {
    /// Scenario name.
    pub name: String,
    /// The reference path.
    pub reference: ReferencePath,
    /// Drivable corridor around it.
    pub corridor: Corridor,
    /// Obstacles (static, dynamic, pedestrians).
    pub obstacles: Vec<Obstacle>,
    /// Surface irregularity β(s).
    pub surface: SurfaceProfile,
    /// Speed limit from the map, m/s (`None` = device limit only).
    pub speed_limit: Option<f64>,
    /// Time step of the scenario's recorded trajectories, s.
    pub dt: f64,
}

/// What to do in a world: start state and time, goal, time limit.
#[derive(Debug, Clone, PartialEq)]
pub struct Task {
    /// Initial state.
    pub initial: CartesianState,
    /// Initial time, s.
    pub t0: f64,
    /// Goal region.
    pub goal: GoalRegion,
    /// Time at which a run stops if the goal is not reached, s.
    pub time_limit: f64,
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn stop() -> StopProfile {
        StopProfile {
            s_stop: 10.0,
            decel: 0.5,
            jerk: 1.0,
        }
    }

    proptest! {
        /// Following the speed-up cap exactly from `v0` (integrated in
        /// small steps) never accelerates faster than `accel`, nor does the
        /// acceleration grow faster than `jerk` , and the cap
        /// never falls.
        #[test]
        fn following_the_speed_up_cap_stays_within_both_limits(
            v0 in 0.0f64..2.0, accel in 0.1f64..3.0, jerk in 0.2f64..4.0,
        ) {
            let p = SpeedUpProfile { s0: 3.0, v0, a0: 0.0, accel, jerk };
            prop_assert!((p.speed_cap(3.0) - v0).abs() < 1e-12);
            prop_assert!((p.speed_cap(-10.0) - v0).abs() < 1e-12);
            let h = 1e-3;
            let (mut s, mut v, mut a_prev) = (3.0, v0, 0.0);
            for k in 0..20_000 {
                // the speed the cap allows a step ahead at the present speed
                let v_next = p.speed_cap(s + v.max(1e-6) * h).max(v);
                let a = (v_next - v) / h;
                prop_assert!(a <= accel * (1.0 + 1e-3) + 1e-6, "a {a} > {accel} at step {k}");
                // (the first steps from rest are the explicit scheme's own start)
                if k > 50 {
                    prop_assert!((a - a_prev) / h <= jerk * 1.05 + 1e-3 || a <= a_prev,
                        "jerk {} > {jerk} at step {k}", (a - a_prev) / h);
                }
                s += 0.5 * (v + v_next) * h;
                v = v_next;
                a_prev = a;
            }
            prop_assert!(p.speed_cap(s + 1.0) >= p.speed_cap(s));
        }
    }

    proptest! {
        /// A replan during the speed-up changes nothing ahead: the profile
        /// restarted from the state it reaches at any time `tau` (its arc
        /// length, speed and acceleration there) gives the same cap from
        /// there on as the original, in the onset and after it. The old cap,
        /// which restarted its onset from zero acceleration, fails this.
        #[test]
        fn a_speed_up_restarted_on_its_own_ramp_is_the_same_ramp(
            v0 in 0.0f64..5.0, a_share in 0.0f64..1.0, accel in 0.1f64..3.0,
            jerk in 0.2f64..4.0, tau_share in 0.0f64..2.0, ahead in 0.0f64..60.0,
        ) {
            let a0 = a_share * accel;
            let p = SpeedUpProfile { s0: 1.0, v0, a0, accel, jerk };
            let t1 = (accel - a0) / jerk;
            let tau = tau_share * t1;
            // the state on the ramp at tau, in closed form
            let (s, v, a) = if tau <= t1 {
                (
                    1.0 + v0 * tau + 0.5 * a0 * tau * tau + jerk * tau.powi(3) / 6.0,
                    v0 + a0 * tau + 0.5 * jerk * tau * tau,
                    a0 + jerk * tau,
                )
            } else {
                let s1 = 1.0 + v0 * t1 + 0.5 * a0 * t1 * t1 + jerk * t1.powi(3) / 6.0;
                let v1 = v0 + a0 * t1 + 0.5 * jerk * t1 * t1;
                let dt = tau - t1;
                (s1 + v1 * dt + 0.5 * accel * dt * dt, v1 + accel * dt, accel)
            };
            prop_assert!((p.speed_cap(s) - v).abs() <= 1e-9 * (1.0 + v), "cap {} at the state's speed {v}", p.speed_cap(s));
            let q = SpeedUpProfile { s0: s, v0: v, a0: a, accel, jerk };
            let (vp, vq) = (p.speed_cap(s + ahead), q.speed_cap(s + ahead));
            prop_assert!((vp - vq).abs() <= 1e-9 * (1.0 + vp), "{vp} vs restarted {vq}");
        }

        /// From a start acceleration the cap rises at that acceleration
        /// (its slope in time at the start), and a start acceleration of
        /// (nearly) zero is the start from zero.
        #[test]
        fn the_speed_up_starts_at_its_start_acceleration(
            v0 in 0.1f64..5.0, a_share in 0.0f64..1.0, accel in 0.1f64..3.0, jerk in 0.2f64..4.0,
        ) {
            let a0 = a_share * accel;
            let p = SpeedUpProfile { s0: 0.0, v0, a0, accel, jerk };
            // dv/dt = v dv/ds at the start
            let eps = 1e-7;
            let slope = v0 * (p.speed_cap(eps) - v0) / eps;
            prop_assert!((slope - a0).abs() <= 1e-4 * (1.0 + a0), "slope {slope}, a0 {a0}");
            let zero = SpeedUpProfile { a0: 0.0, ..p };
            let tiny = SpeedUpProfile { a0: 1e-12, ..p };
            for gap in [0.0, 0.3, 2.0, 20.0] {
                prop_assert!((zero.speed_cap(gap) - tiny.speed_cap(gap)).abs() < 1e-9);
            }
        }
    }

    proptest! {
        /// Following the cap exactly stops at `s_stop` within both limits:
        /// from the cap's speed at any gap, the deceleration needed never
        /// exceeds `decel`, it is 0 past the stop, and it rises with the gap.
        #[test]
        fn speed_cap_stops_within_the_deceleration(gap in 0.0_f64..50.0, more in 0.001_f64..5.0) {
            let p = stop();
            let v = p.speed_cap(p.s_stop - gap);
            prop_assert!(v * v <= 2.0 * p.decel * gap + 1e-12);
            prop_assert!(p.speed_cap(p.s_stop - gap - more) >= v);
            prop_assert!(p.speed_cap(p.s_stop + more).abs() < 1e-300);
        }

        /// Driving the cap down to the stop (small time steps) never brakes
        /// harder than `decel`, nor changes the deceleration faster than
        /// `jerk` (the old two-branch cap braked at 4/3 `decel` where its
        /// branches met).
        #[test]
        fn driving_the_stop_cap_brakes_within_both_limits(decel in 0.1f64..3.0, jerk in 0.2f64..4.0) {
            let p = StopProfile { s_stop: 10.0, decel, jerk };
            let h = 1e-3;
            let (mut s, mut v, mut a_prev) = (0.0, p.speed_cap(0.0), None::<f64>);
            for k in 0..200_000 {
                if v < 1e-4 {
                    break;
                }
                let v_next = p.speed_cap(s + v * h).min(v);
                let a = (v_next - v) / h;
                prop_assert!(a >= -decel * (1.0 + 1e-3) - 1e-6, "a {a} at step {k}");
                if let (Some(prev), true) = (a_prev, k > 50) {
                    prop_assert!(((a - prev) / h).abs() <= jerk * 1.05 + 1e-2, "jerk {} at step {k}", (a - prev) / h);
                }
                s += 0.5 * (v + v_next) * h;
                v = v_next;
                a_prev = Some(a);
            }
            prop_assert!(s <= 10.0 + 1e-6);
        }

        /// The nominal motion never passes the stop, never goes backwards
        /// and never exceeds the cap or `v_des`.
        #[test]
        fn nominal_motion_stays_behind_the_stop(
            s0 in 0.0_f64..12.0, v0 in 0.0_f64..2.0, v_des in 0.0_f64..2.0, t in 0.0_f64..6.0,
        ) {
            let p = stop();
            let (s, v) = p.nominal(s0, v0, v_des, 0.5, t);
            prop_assert!(s >= s0 - 1e-12);
            prop_assert!(s <= s0.max(p.s_stop) + 1e-12);
            prop_assert!(v >= 0.0);
            prop_assert!(v <= v_des.max(v0) + 1e-12);
        }
    }

    #[test]
    fn speed_cap_matches_both_profiles() {
        let p = stop();
        // far out the constant-deceleration branch, from where the last
        // a_b/j = 0.5 s of ramped braking begin (Δ1 = j t1³/6, v1 = j t1²/2)
        let (t1, j, a) = (0.5_f64, 1.0, 0.5);
        let (gap1, v1) = (j * t1.powi(3) / 6.0, 0.5 * j * t1 * t1);
        let want = (v1 * v1 + 2.0 * a * (4.0 - gap1)).sqrt();
        assert!((p.speed_cap(6.0) - want).abs() < 1e-12);
        assert!(p.speed_cap(6.0) < 2.0);
        // close in the jerk branch: (4.5 * 1 * 0.01^2)^(1/3)
        assert!((p.speed_cap(9.99) - (4.5e-4_f64).cbrt()).abs() < 1e-12);
        // a long enough run from rest ends at rest at the stop
        let (s, v) = p.nominal(0.0, 0.0, 1.0, 0.5, 60.0);
        assert!((s - 10.0).abs() < 0.01, "stopped at {s}");
        assert!(v < 0.01);
    }

    proptest! {
        /// The bucket lookup finds the same interval as a binary search, on
        /// uneven spacing (gaps from 1 mm to 5 m), at and between samples
        /// and beyond both ends.
        #[test]
        fn corridor_lookup_matches_binary_search(
            gaps in proptest::collection::vec(0.001_f64..5.0, 1..60),
            probes in proptest::collection::vec(-0.2_f64..1.2, 1..40),
        ) {
            let mut s = vec![-3.0];
            for g in &gaps {
                s.push(s[s.len() - 1] + g);
            }
            let n = s.len();
            let right: Vec<f64> = (0..n).map(|i| -1.0 - (i as f64 * 0.7).sin().abs()).collect();
            let left: Vec<f64> = (0..n).map(|i| 1.0 + (i as f64 * 0.3).cos().abs()).collect();
            let c = Corridor::new(s.clone(), right.clone(), left.clone()).unwrap();
            let span = s[n - 1] - s[0];
            let xs = probes.iter().map(|p| s[0] + p * span).chain(s.iter().copied());
            for x in xs {
                let got = c.bounds(x);
                let want = if n == 1 || x <= s[0] {
                    (right[0], left[0])
                } else if x >= s[n - 1] {
                    (right[n - 1], left[n - 1])
                } else {
                    let i = s.partition_point(|&v| v <= x).clamp(1, n - 1);
                    let w = (x - s[i - 1]) / (s[i] - s[i - 1]);
                    (
                        right[i - 1] + w * (right[i] - right[i - 1]),
                        left[i - 1] + w * (left[i] - left[i - 1]),
                    )
                };
                prop_assert_eq!(got.0.to_bits(), want.0.to_bits(), "x = {}", x);
                prop_assert_eq!(got.1.to_bits(), want.1.to_bits(), "x = {}", x);
                // the samples strictly inside (x − 1, x + 0.5)
                let (lo, hi) = (x - 1.0, x + 0.5);
                let want = s.partition_point(|&v| v <= lo)..s.partition_point(|&v| v < hi);
                prop_assert_eq!(c.samples_between(lo, hi), want.start..want.end.max(want.start));
            }
        }
    }

    #[test]
    fn obstacle_interpolates_and_vanishes() {
        let o = Obstacle {
            id: 1,
            kind: ObstacleKind::Dynamic,
            label: "car".into(),
            shapes: vec![Shape::Rectangle {
                length: 4.0,
                width: 2.0,
                center: [0.0, 0.0],
                orientation: 0.0,
            }],
            motion: Motion::Trajectory(vec![
                TimedPose {
                    t: 0.0,
                    pose: Pose {
                        x: 0.0,
                        y: 0.0,
                        theta: 0.0,
                    },
                    v: 1.0,
                },
                TimedPose {
                    t: 1.0,
                    pose: Pose {
                        x: 1.0,
                        y: 0.0,
                        theta: 0.0,
                    },
                    v: 1.0,
                },
            ]),
        };
        let st = o.state_at(0.5).unwrap();
        assert!((st.pose.x - 0.5).abs() < 1e-12);
        assert!((st.velocity[0] - 1.0).abs() < 1e-12);
        assert!(o.state_at(1.5).is_none());
        assert!(o.state_at(-0.1).is_none());
        assert!((o.bounding_radius() - 5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn corridor_interpolates_and_refuses_bad_samples() {
        let c = Corridor::new(vec![0.0, 10.0], vec![-1.0, -2.0], vec![1.0, 3.0]).unwrap();
        assert_eq!(c.bounds(5.0), (-1.5, 2.0));
        assert_eq!(c.bounds(20.0), (-2.0, 3.0));
        assert!((c.centre(5.0) - 0.25).abs() < 1e-12);
        assert!(matches!(
            Corridor::new(vec![0.0, 1.0], vec![-1.0, 2.0], vec![1.0, 1.0]),
            Err(CorridorError::Sample { index: 1, .. })
        ));
        assert!(Corridor::new(vec![0.0, 0.0], vec![-1.0, -1.0], vec![1.0, 1.0]).is_err());
    }

    #[test]
    fn shapes_contain_points() {
        let r = Shape::Rectangle {
            length: 2.0,
            width: 1.0,
            center: [1.0, 1.0],
            orientation: std::f64::consts::FRAC_PI_2,
        };
        assert!(r.contains([1.0, 1.9]));
        assert!(!r.contains([1.9, 1.0]));
        let p = Shape::Polygon {
            points: vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]],
        };
        assert!(p.contains([1.0, 1.0]) && !p.contains([3.0, 1.0]));
        let c = Shape::Circle {
            radius: 1.0,
            center: [0.0, 0.0],
        };
        assert!(c.contains([0.6, 0.6]) && !c.contains([0.8, 0.8]));
        // circumscribing polygon contains the circle
        let v = c.vertices();
        assert!(v.iter().all(|p| p[0].hypot(p[1]) >= 1.0 - 1e-12));
    }

    #[test]
    fn surface_takes_largest_beta() {
        let s = SurfaceProfile {
            zones: vec![
                SurfaceZone {
                    s_start: 0.0,
                    s_end: 5.0,
                    beta: 0.3,
                },
                SurfaceZone {
                    s_start: 4.0,
                    s_end: 6.0,
                    beta: 0.8,
                },
            ],
        };
        assert!((s.beta(4.5) - 0.8).abs() < 1e-12);
        assert!((s.beta(1.0) - 0.3).abs() < 1e-12);
        assert!(s.beta(7.0).abs() < 1e-12);
    }
}

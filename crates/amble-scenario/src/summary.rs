//! What a user checks first about a loaded scenario, as a serialisable
//! record and a human-readable block (`cargo xtask inspect`).

use std::fmt;

use amble_world::{ObstacleKind, Shape};

use crate::Scenario;

/// An obstacle of the file left out of the world, and why: the record
/// `inspect --json` and `metrics.json` (`excluded_obstacles`) both write.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct ExcludedSummary {
    /// Its id in the file.
    pub id: i64,
    /// Why (`"recorded ego"`).
    pub reason: String,
}

impl From<&crate::ExcludedObstacle> for ExcludedSummary {
    fn from(e: &crate::ExcludedObstacle) -> Self {
        Self {
            id: e.id,
            reason: e.reason.name().to_owned(),
        }
    }
}

/// The goal in a few words, and where it lies on the path.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct GoalSummary {
    /// `"region"` or `"survival"` (a time window only).
    pub kind: String,
    /// Short description (position, time, speed and heading windows).
    pub description: String,
    /// Arc length of the goal's centre on the reference path, m.
    pub s_goal: f64,
}

/// Key facts of a scenario; serialises to one flat JSON object.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Reader and version (`CommonRoad 2020a`, `CommonRoad 2018`, `walkway`).
    pub format: String,
    /// Scenario name.
    pub name: String,
    /// Source file.
    pub source: String,
    /// Number of lanelets in the map.
    pub lanelets: usize,
    /// Obstacles that never move.
    pub static_obstacles: usize,
    /// Moving obstacles other than pedestrians.
    pub dynamic_obstacles: usize,
    /// Pedestrians.
    pub pedestrians: usize,
    /// World parts of obstacles with a set-based prediction (one per
    /// occupancy, plus the initial state), counted once each above.
    pub occupancy_parts: usize,
    /// Obstacles of the file left out of the world.
    pub excluded_obstacles: Vec<ExcludedSummary>,
    /// Initial speed, m/s.
    pub initial_velocity: f64,
    /// The goal.
    pub goal: GoalSummary,
    /// Lanelet ids of the route (empty for walkways).
    pub route_lanelets: Vec<i64>,
    /// Length of the route's centre lines, m.
    pub route_length: f64,
    /// Length of the smoothed, extended reference path, m.
    pub reference_path_length: f64,
    /// Largest `|κr|` of the reference path, 1/m.
    pub max_curvature: f64,
    /// Narrowest corridor sample, m.
    pub corridor_width_min: f64,
    /// Widest corridor sample, m.
    pub corridor_width_max: f64,
    /// Speed limit of the map, m/s.
    pub speed_limit: Option<f64>,
    /// Time step, s.
    pub dt: f64,
    /// Run time limit, s.
    pub time_limit: f64,
}

fn interval(name: &str, unit: &str, i: Option<amble_world::Interval>) -> Option<String> {
    i.map(|i| format!("{name} in [{:.2}, {:.2}] {unit}", i.start, i.end))
}

fn describe(shape: &Shape) -> String {
    match shape {
        Shape::Circle { radius, center } => format!(
            "circle r = {radius:.2} m at ({:.2}, {:.2})",
            center[0], center[1]
        ),
        Shape::Rectangle {
            length,
            width,
            center,
            ..
        } => format!(
            "rectangle {length:.2} x {width:.2} m at ({:.2}, {:.2})",
            center[0], center[1]
        ),
        Shape::Polygon { points } => format!("polygon of {} points", points.len()),
    }
}

impl Summary {
    /// Summary of a scenario.
    #[must_use]
    pub fn of(sc: &Scenario) -> Self {
        // an obstacle with a set-based prediction is several world parts
        // sharing the file's id: count each id once
        let mut per_id: std::collections::HashMap<i64, usize> = std::collections::HashMap::new();
        let mut counts = [0usize; 3];
        for o in &sc.world.obstacles {
            let n = per_id.entry(o.id).or_insert(0);
            *n += 1;
            if *n == 1 {
                counts[match o.kind {
                    ObstacleKind::Static => 0,
                    ObstacleKind::Dynamic => 1,
                    ObstacleKind::Pedestrian => 2,
                }] += 1;
            }
        }
        let count = |k: ObstacleKind| match k {
            ObstacleKind::Static => counts[0],
            ObstacleKind::Dynamic => counts[1],
            ObstacleKind::Pedestrian => counts[2],
        };
        let occupancy_parts: usize = per_id.values().filter(|&&n| n > 1).sum();
        let (_, right, left) = sc.world.corridor.samples();
        let widths = right.iter().zip(left).map(|(r, l)| l - r);
        let g = &sc.task.goal;
        let mut parts = Vec::new();
        let mut named: Vec<String> = Vec::new();
        let mut shapes: Vec<String> = Vec::new();
        for shape in &g.shapes {
            let lanelet = match shape {
                Shape::Polygon { points } => sc
                    .lanelets
                    .iter()
                    .find(|l| sc.goal_lanelets.contains(&l.id) && l.polygon() == *points),
                _ => None,
            };
            match lanelet {
                Some(l) => named.push(l.id.to_string()),
                None => shapes.push(describe(shape)),
            }
        }
        if !named.is_empty() {
            parts.push(format!("lanelet {}", named.join(" or ")));
        }
        if !shapes.is_empty() {
            let mut text = shapes.join(" or ");
            if named.is_empty() && !sc.goal_lanelets.is_empty() {
                let ids: Vec<String> = sc.goal_lanelets.iter().map(i64::to_string).collect();
                text.push_str(&format!(" (in lanelet {})", ids.join(", ")));
            }
            parts.push(text);
        }
        if g.kind == amble_world::GoalKind::Survival {
            parts.push(format!(
                "survive (no position; lane following to s = {:.2} m)",
                g.s_goal
            ));
        } else if parts.is_empty() {
            parts.push(format!("past s = {:.2} m", g.s_goal));
        }
        parts.extend(interval("t", "s", g.time));
        parts.extend(interval("v", "m/s", g.velocity));
        parts.extend(interval("heading", "rad", g.orientation));
        Self {
            format: sc.format.to_string(),
            name: sc.name.clone(),
            source: sc.source.display().to_string(),
            lanelets: sc.lanelets.len(),
            static_obstacles: count(ObstacleKind::Static),
            dynamic_obstacles: count(ObstacleKind::Dynamic),
            pedestrians: count(ObstacleKind::Pedestrian),
            occupancy_parts,
            excluded_obstacles: sc
                .excluded_obstacles
                .iter()
                .map(ExcludedSummary::from)
                .collect(),
            initial_velocity: sc.task.initial.v,
            goal: GoalSummary {
                kind: g.kind.name().to_owned(),
                description: parts.join("; "),
                s_goal: g.s_goal,
            },
            route_lanelets: sc.route.clone(),
            route_length: sc.route_length,
            reference_path_length: sc.world.reference.length(),
            max_curvature: sc.world.reference.max_abs_curvature(),
            corridor_width_min: widths.clone().fold(f64::INFINITY, f64::min),
            corridor_width_max: widths.fold(f64::NEG_INFINITY, f64::max),
            speed_limit: sc.world.speed_limit,
            dt: sc.world.dt,
            time_limit: sc.task.time_limit,
        }
    }
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{} ({}, {})", self.name, self.format, self.source)?;
        writeln!(f, "  lanelets          {}", self.lanelets)?;
        writeln!(
            f,
            "  obstacles         {} static, {} dynamic, {} pedestrians",
            self.static_obstacles, self.dynamic_obstacles, self.pedestrians
        )?;
        if self.occupancy_parts > 0 {
            writeln!(
                f,
                "  set-based         {} occupancy parts (each present only in its time interval)",
                self.occupancy_parts
            )?;
        }
        if self.excluded_obstacles.is_empty() {
            writeln!(f, "  excluded          none")?;
        } else {
            let list: Vec<String> = self
                .excluded_obstacles
                .iter()
                .map(|e| format!("obstacle {} ({})", e.id, e.reason))
                .collect();
            writeln!(f, "  excluded          {}", list.join(", "))?;
        }
        writeln!(f, "  initial velocity  {:.2} m/s", self.initial_velocity)?;
        writeln!(
            f,
            "  goal              {}: {} (s_goal = {:.2} m)",
            self.goal.kind, self.goal.description, self.goal.s_goal
        )?;
        if self.route_lanelets.is_empty() {
            writeln!(
                f,
                "  route             centre line, {:.2} m",
                self.route_length
            )?;
        } else {
            let ids: Vec<String> = self.route_lanelets.iter().map(i64::to_string).collect();
            writeln!(
                f,
                "  route             {} ({:.2} m)",
                ids.join(" -> "),
                self.route_length
            )?;
        }
        writeln!(
            f,
            "  reference path    {:.2} m, max |kappa| {:.4} 1/m",
            self.reference_path_length, self.max_curvature
        )?;
        writeln!(
            f,
            "  corridor width    {:.2} .. {:.2} m",
            self.corridor_width_min, self.corridor_width_max
        )?;
        match self.speed_limit {
            Some(v) => writeln!(f, "  speed limit       {v:.2} m/s")?,
            None => writeln!(f, "  speed limit       none")?,
        }
        write!(
            f,
            "  dt, time limit    {} s, {:.2} s",
            self.dt, self.time_limit
        )
    }
}

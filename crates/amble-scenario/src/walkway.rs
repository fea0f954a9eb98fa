//! The native walkway format (TOML) for the assistive case: a centre line
//! with widths, static obstacles, pedestrians walking waypoints, surface
//! zones `β(s)`, start and goal. `scenarios/README.md` documents the format.

use amble_path::{CartesianState, PathOptions, ReferencePath};
use amble_world::{
    Corridor, GoalRegion, Interval, Motion, Obstacle, ObstacleKind, Pose, Shape, SurfaceProfile,
    SurfaceZone, Task, TimedPose, World,
};
use serde::Deserialize;
use toml::Spanned;

use crate::error::{Error, Result};
use crate::geom;

/// Largest coordinate magnitude accepted, m.
const MAX_COORD: f64 = 1e7;
/// Most trajectory samples per pedestrian (`time_limit / dt`).
const MAX_SAMPLES: f64 = 1e6;

type S<T> = Spanned<T>;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRaw {
    name: Option<String>,
    #[expect(dead_code, reason = "free text for readers of the file")]
    description: Option<String>,
    dt: Option<S<f64>>,
    time_limit: S<f64>,
    speed_limit: Option<S<f64>>,
    path: S<PathRaw>,
    #[serde(default)]
    static_obstacles: Vec<S<StaticRaw>>,
    #[serde(default)]
    pedestrians: Vec<S<PedestrianRaw>>,
    #[serde(default)]
    surface: Vec<S<SurfaceRaw>>,
    start: S<StartRaw>,
    goal: S<GoalRaw>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PathRaw {
    centre: S<Vec<S<[f64; 2]>>>,
    width: Option<S<f64>>,
    width_left: Option<S<f64>>,
    width_right: Option<S<f64>>,
    #[serde(default)]
    widths: Vec<S<WidthRaw>>,
    smoothing_passes: Option<S<u32>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct WidthRaw {
    s: S<f64>,
    left: S<f64>,
    right: S<f64>,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
enum Kind {
    Bollard,
    Bench,
    Wall,
    Other,
}

impl Kind {
    fn label(self) -> &'static str {
        match self {
            Kind::Bollard => "bollard",
            Kind::Bench => "bench",
            Kind::Wall => "wall",
            Kind::Other => "other",
        }
    }
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(rename_all = "lowercase")]
enum ShapeKind {
    Circle,
    Rectangle,
    Polygon,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StaticRaw {
    kind: Kind,
    shape: ShapeKind,
    position: Option<S<[f64; 2]>>,
    s: Option<S<f64>>,
    d: Option<S<f64>>,
    orientation: Option<S<f64>>,
    radius: Option<S<f64>>,
    length: Option<S<f64>>,
    width: Option<S<f64>>,
    points: Option<S<Vec<S<[f64; 2]>>>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PedestrianRaw {
    waypoints: S<Vec<S<[f64; 2]>>>,
    speed: S<f64>,
    radius: Option<S<f64>>,
    start_time: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SurfaceRaw {
    s_start: S<f64>,
    s_end: S<f64>,
    beta: S<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StartRaw {
    s: Option<S<f64>>,
    d: Option<S<f64>>,
    x: Option<S<f64>>,
    y: Option<S<f64>>,
    heading: Option<S<f64>>,
    speed: Option<S<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct GoalRaw {
    s: Option<S<f64>>,
    d: Option<S<f64>>,
    x: Option<S<f64>>,
    y: Option<S<f64>>,
    radius: Option<S<f64>>,
    time: Option<S<[f64; 2]>>,
    speed: Option<S<[f64; 2]>>,
}

/// A loaded walkway: what `Scenario` needs.
#[derive(Debug, Clone)]
pub(crate) struct Walkway {
    pub name: Option<String>,
    pub world: World,
    pub task: Task,
    pub centre_length: f64,
}

/// Line and column (1-based) of a byte offset.
fn line_col(src: &str, offset: usize) -> (u32, u32) {
    let offset = offset.min(src.len());
    let before = src.get(..offset).unwrap_or(src);
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (
        u32::try_from(line).unwrap_or(u32::MAX),
        u32::try_from(col).unwrap_or(u32::MAX),
    )
}

struct Check<'a> {
    file: &'a str,
    src: &'a str,
}

impl Check<'_> {
    fn err(
        &self,
        span: std::ops::Range<usize>,
        field: &str,
        value: impl std::fmt::Display,
        expected: impl Into<String>,
    ) -> Error {
        let (line, column) = line_col(self.src, span.start);
        Error::InvalidField {
            file: self.file.to_owned(),
            line,
            column,
            field: field.to_owned(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }

    /// A finite number within `[lo, hi]` (`open_lo`: `> lo`).
    fn num(&self, v: &S<f64>, field: &str, lo: f64, hi: f64, open_lo: bool) -> Result<f64> {
        let x = *v.get_ref();
        let ok = x.is_finite() && x <= hi && if open_lo { x > lo } else { x >= lo };
        if ok {
            return Ok(x);
        }
        let expected = if !x.is_finite() {
            "must be a finite number".to_owned()
        } else if open_lo {
            format!("must be > {lo} and ≤ {hi}")
        } else {
            format!("must lie in [{lo}, {hi}]")
        };
        Err(self.err(v.span(), field, x, expected))
    }

    fn any(&self, v: &S<f64>, field: &str) -> Result<f64> {
        self.num(v, field, -MAX_COORD, MAX_COORD, false)
    }

    fn point(&self, p: &S<[f64; 2]>, field: &str) -> Result<[f64; 2]> {
        let [x, y] = *p.get_ref();
        if x.is_finite() && y.is_finite() && x.abs() <= MAX_COORD && y.abs() <= MAX_COORD {
            Ok([x, y])
        } else {
            Err(self.err(
                p.span(),
                field,
                format!("[{x}, {y}]"),
                "coordinates must be finite and within ±1e7 m",
            ))
        }
    }

    fn points(&self, v: &S<Vec<S<[f64; 2]>>>, field: &str, min: usize) -> Result<Vec<[f64; 2]>> {
        let pts = v
            .get_ref()
            .iter()
            .enumerate()
            .map(|(i, p)| self.point(p, &format!("{field}[{i}]")))
            .collect::<Result<Vec<_>>>()?;
        if pts.len() < min {
            return Err(self.err(
                v.span(),
                field,
                format!("{} point(s)", pts.len()),
                format!("at least {min} points"),
            ));
        }
        Ok(pts)
    }

    fn unused<T>(&self, v: &Option<S<T>>, field: &str, why: &str) -> Result<()> {
        match v {
            Some(v) => Err(self.err(v.span(), field, "(given)", why.to_owned())),
            None => Ok(()),
        }
    }
}

/// Parses and checks a walkway file.
pub(crate) fn parse(src: &str, file: &str) -> Result<Walkway> {
    let raw: FileRaw = toml::from_str(src).map_err(|e| {
        let (line, column) = e.span().map_or((0, 0), |sp| line_col(src, sp.start));
        Error::Toml {
            file: file.to_owned(),
            line,
            column,
            message: e.message().trim().to_owned(),
        }
    })?;
    let c = Check { file, src };
    let dt = match &raw.dt {
        Some(v) => c.num(v, "dt", 0.0, 10.0, true)?,
        None => 0.1,
    };
    let time_limit = c.num(&raw.time_limit, "time_limit", 0.0, 86_400.0, true)?;
    if time_limit / dt > MAX_SAMPLES {
        return Err(c.err(
            raw.time_limit.span(),
            "time_limit",
            time_limit,
            format!("at most {MAX_SAMPLES} steps of dt = {dt} s"),
        ));
    }
    let speed_limit = raw
        .speed_limit
        .as_ref()
        .map(|v| c.num(v, "speed_limit", 0.0, 100.0, true))
        .transpose()?;

    // path
    let p = raw.path.get_ref();
    let centre = c.points(&p.centre, "path.centre", 2)?;
    let centre_length = geom::length(&centre);
    if centre_length > crate::route::MAX_PATH_LENGTH {
        return Err(c.err(
            p.centre.span(),
            "path.centre",
            format!("{centre_length:.0} m"),
            format!("at most {} m long", crate::route::MAX_PATH_LENGTH),
        ));
    }
    let mut opts = PathOptions::default();
    if let Some(n) = &p.smoothing_passes {
        if *n.get_ref() > 100 {
            return Err(c.err(
                n.span(),
                "path.smoothing_passes",
                n.get_ref(),
                "at most 100",
            ));
        }
        opts.smoothing_passes = *n.get_ref() as usize;
    }
    let reference =
        ReferencePath::from_polyline_with(&centre, &opts).map_err(|cause| Error::Path {
            file: file.to_owned(),
            cause,
        })?;
    let len = reference.length();
    let corridor = corridor(&c, p, len)?;

    // obstacles
    let mut obstacles = Vec::new();
    for (i, o) in raw.static_obstacles.iter().enumerate() {
        let id = i64::try_from(obstacles.len() + 1).unwrap_or(i64::MAX);
        obstacles.push(static_obstacle(
            &c,
            o,
            &format!("static_obstacles[{i}]"),
            id,
            &reference,
        )?);
    }
    for (i, o) in raw.pedestrians.iter().enumerate() {
        let id = i64::try_from(obstacles.len() + 1).unwrap_or(i64::MAX);
        obstacles.push(pedestrian(
            &c,
            o,
            &format!("pedestrians[{i}]"),
            id,
            dt,
            time_limit,
        )?);
    }

    // surface
    let mut zones = Vec::new();
    for (i, z) in raw.surface.iter().enumerate() {
        let f = |name: &str| format!("surface[{i}].{name}");
        let z = z.get_ref();
        let s_start = c.num(&z.s_start, &f("s_start"), 0.0, len, false)?;
        let s_end = c.num(&z.s_end, &f("s_end"), 0.0, MAX_COORD, false)?;
        if s_end <= s_start {
            return Err(c.err(
                z.s_end.span(),
                &f("s_end"),
                s_end,
                format!("must exceed s_start = {s_start}"),
            ));
        }
        let beta = c.num(&z.beta, &f("beta"), 0.0, 1.0, false)?;
        zones.push(SurfaceZone {
            s_start,
            s_end,
            beta,
        });
    }

    let initial = start(&c, &raw.start, &reference, &corridor)?;
    let goal = goal(&c, &raw.goal, &reference)?;
    let world = World {
        name: raw.name.clone().unwrap_or_default(),
        reference,
        corridor,
        obstacles,
        surface: SurfaceProfile { zones },
        speed_limit,
        dt,
    };
    Ok(Walkway {
        name: raw.name,
        world,
        task: Task {
            initial,
            t0: 0.0,
            goal,
            time_limit,
        },
        centre_length,
    })
}

fn corridor(c: &Check, p: &PathRaw, len: f64) -> Result<Corridor> {
    let (left0, right0) = match (&p.width, &p.width_left, &p.width_right) {
        (Some(w), None, None) => {
            let w = c.num(w, "path.width", 0.0, 1000.0, true)?;
            (0.5 * w, 0.5 * w)
        }
        (None, Some(l), Some(r)) => {
            let l = c.num(l, "path.width_left", 0.0, 1000.0, false)?;
            let r = c.num(r, "path.width_right", 0.0, 1000.0, false)?;
            (l, r)
        }
        (Some(w), _, _) => {
            return Err(c.err(
                w.span(),
                "path.width",
                w.get_ref(),
                "give either `width` or both `width_left` and `width_right`, not both",
            ));
        }
        (None, l, r) => {
            let span = l.as_ref().or(r.as_ref()).map_or(0..0, Spanned::span);
            return Err(c.err(
                span,
                "path.width",
                "(missing)",
                "give `width`, or both `width_left` and `width_right`",
            ));
        }
    };
    if left0 + right0 <= 0.0 {
        let span = p.width_left.as_ref().map_or(0..0, Spanned::span);
        return Err(c.err(
            span,
            "path.width_left",
            left0,
            "left + right width must be > 0",
        ));
    }
    let (mut s, mut right, mut left) = (vec![0.0], vec![right0], vec![left0]);
    for (i, w) in p.widths.iter().enumerate() {
        let f = |name: &str| format!("path.widths[{i}].{name}");
        let w = w.get_ref();
        let prev = s.last().copied().unwrap_or(0.0);
        let si = c.num(&w.s, &f("s"), prev, len, i > 0 || prev > 0.0)?;
        let l = c.num(&w.left, &f("left"), 0.0, 1000.0, false)?;
        let r = c.num(&w.right, &f("right"), 0.0, 1000.0, false)?;
        if l + r <= 0.0 {
            return Err(c.err(
                w.left.span(),
                &f("left"),
                l,
                "left + right width must be > 0",
            ));
        }
        if si == 0.0 {
            (right[0], left[0]) = (r, l);
        } else {
            s.push(si);
            right.push(r);
            left.push(l);
        }
    }
    amble_world::corridor_from_widths(s, left, right, len).map_err(|cause| Error::Corridor {
        file: c.file.to_owned(),
        cause,
    })
}

fn static_obstacle(
    c: &Check,
    o: &S<StaticRaw>,
    field: &str,
    id: i64,
    path: &ReferencePath,
) -> Result<Obstacle> {
    let f = |name: &str| format!("{field}.{name}");
    let r = o.get_ref();
    let shape_needs = |v: &Option<S<f64>>, name: &str, kind: &str| -> Result<f64> {
        match v {
            Some(v) => c.num(v, &f(name), 0.0, 1000.0, true),
            None => Err(c.err(
                o.span(),
                &f(name),
                "(missing)",
                format!("a {kind} needs `{name}`"),
            )),
        }
    };
    let label = r.kind.label().to_owned();
    if let ShapeKind::Polygon = r.shape {
        for (v, name) in [(&r.s, "s"), (&r.d, "d"), (&r.orientation, "orientation")] {
            c.unused(
                v,
                &f(name),
                "polygon points are in the world frame; no pose",
            )?;
        }
        c.unused(
            &r.position,
            &f("position"),
            "polygon points are in the world frame; no pose",
        )?;
        for (v, name) in [
            (&r.radius, "radius"),
            (&r.length, "length"),
            (&r.width, "width"),
        ] {
            c.unused(v, &f(name), "not used by a polygon")?;
        }
        let Some(points) = &r.points else {
            return Err(c.err(
                o.span(),
                &f("points"),
                "(missing)",
                "a polygon needs `points`",
            ));
        };
        return Ok(Obstacle {
            id,
            kind: ObstacleKind::Static,
            label,
            shapes: vec![Shape::Polygon {
                points: c.points(points, &f("points"), 3)?,
            }],
            motion: Motion::Static(Pose::default()),
        });
    }
    c.unused(&r.points, &f("points"), "only a polygon has `points`")?;
    let xy = match (&r.position, &r.s) {
        (Some(p), None) => {
            c.unused(&r.d, &f("d"), "`d` goes with `s`, not with `position`")?;
            c.point(p, &f("position"))?
        }
        (None, Some(s)) => {
            let s = c.num(s, &f("s"), 0.0, path.length(), false)?;
            let d =
                r.d.as_ref()
                    .map(|d| c.any(d, &f("d")))
                    .transpose()?
                    .unwrap_or(0.0);
            path.point(s, d)
        }
        (Some(p), Some(_)) => {
            return Err(c.err(
                p.span(),
                &f("position"),
                "(given)",
                "give `position` or `s`, not both",
            ));
        }
        (None, None) => {
            return Err(c.err(
                o.span(),
                &f("position"),
                "(missing)",
                "give `position = [x, y]` or `s` (and `d`)",
            ));
        }
    };
    let theta = match &r.orientation {
        Some(v) => c.any(v, &f("orientation"))?,
        None => path.eval(path.project(xy[0], xy[1], None).s).theta,
    };
    let shape = match r.shape {
        ShapeKind::Circle => {
            c.unused(&r.length, &f("length"), "not used by a circle")?;
            c.unused(&r.width, &f("width"), "not used by a circle")?;
            Shape::Circle {
                radius: shape_needs(&r.radius, "radius", "circle")?,
                center: [0.0, 0.0],
            }
        }
        _ => {
            c.unused(&r.radius, &f("radius"), "not used by a rectangle")?;
            Shape::Rectangle {
                length: shape_needs(&r.length, "length", "rectangle")?,
                width: shape_needs(&r.width, "width", "rectangle")?,
                center: [0.0, 0.0],
                orientation: 0.0,
            }
        }
    };
    Ok(Obstacle {
        id,
        kind: ObstacleKind::Static,
        label,
        shapes: vec![shape],
        motion: Motion::Static(Pose {
            x: xy[0],
            y: xy[1],
            theta,
        }),
    })
}

/// Pose and speed at time `t` of a walker that stands at `w[0]` until
/// `start`, then walks the waypoints at `speed` and stops at the last.
fn walk(w: &[[f64; 2]], cum: &[f64], speed: f64, start: f64, t: f64) -> (Pose, f64) {
    let total = cum.last().copied().unwrap_or(0.0);
    let dist = ((t - start) * speed).clamp(0.0, total);
    let moving = t >= start && dist < total && total > 0.0;
    let p = geom::point_at(w, cum, dist);
    let theta = if w.len() >= 2 {
        geom::heading_at(w, dist.min(total - 1e-9).max(0.0))
    } else {
        0.0
    };
    (
        Pose {
            x: p[0],
            y: p[1],
            theta,
        },
        if moving { speed } else { 0.0 },
    )
}

fn pedestrian(
    c: &Check,
    o: &S<PedestrianRaw>,
    field: &str,
    id: i64,
    dt: f64,
    time_limit: f64,
) -> Result<Obstacle> {
    let f = |name: &str| format!("{field}.{name}");
    let r = o.get_ref();
    let w = geom::dedup_near(&c.points(&r.waypoints, &f("waypoints"), 1)?, 1e-6);
    let speed = c.num(&r.speed, &f("speed"), 0.0, 10.0, true)?;
    let radius = match &r.radius {
        Some(v) => c.num(v, &f("radius"), 0.0, 10.0, true)?,
        None => 0.3,
    };
    let start = match &r.start_time {
        Some(v) => c.num(v, &f("start_time"), 0.0, time_limit, false)?,
        None => 0.0,
    };
    let cum = geom::cumulative(&w);
    let n = (time_limit / dt).ceil() as usize;
    let samples = (0..=n)
        .map(|k| {
            let t = k as f64 * dt;
            let (pose, v) = walk(&w, &cum, speed, start, t);
            TimedPose { t, pose, v }
        })
        .collect();
    Ok(Obstacle {
        id,
        kind: ObstacleKind::Pedestrian,
        label: "pedestrian".to_owned(),
        shapes: vec![Shape::Circle {
            radius,
            center: [0.0, 0.0],
        }],
        motion: Motion::Trajectory(samples),
    })
}

/// Where a start or goal is: `s` (+ `d`) or `x`, `y`.
struct Place<'a> {
    s: &'a Option<S<f64>>,
    d: &'a Option<S<f64>>,
    x: &'a Option<S<f64>>,
    y: &'a Option<S<f64>>,
}

/// `(x, y)` of a [`Place`].
fn place(
    c: &Check,
    table: &str,
    span: std::ops::Range<usize>,
    Place { s, d, x, y }: Place,
    path: &ReferencePath,
) -> Result<[f64; 2]> {
    let f = |name: &str| format!("{table}.{name}");
    match (s, x, y) {
        (Some(s), None, None) => {
            let sv = *s.get_ref();
            if sv.is_finite() && sv > path.length() {
                return Err(c.err(
                    s.span(),
                    &f("s"),
                    sv,
                    format!("lies beyond the end of the path ({:.2} m)", path.length()),
                ));
            }
            let sv = c.num(s, &f("s"), 0.0, path.length(), false)?;
            let dv = d
                .as_ref()
                .map(|d| c.any(d, &f("d")))
                .transpose()?
                .unwrap_or(0.0);
            Ok(path.point(sv, dv))
        }
        (None, Some(x), Some(y)) => {
            c.unused(d, &f("d"), "`d` goes with `s`, not with `x`, `y`")?;
            Ok([c.any(x, &f("x"))?, c.any(y, &f("y"))?])
        }
        (Some(s), _, _) => Err(c.err(
            s.span(),
            &f("s"),
            "(given)",
            "give `s` or `x` and `y`, not both",
        )),
        _ => Err(c.err(
            span,
            &f("s"),
            "(missing)",
            "give `s` (and `d`) or both `x` and `y`",
        )),
    }
}

fn start(
    c: &Check,
    st: &S<StartRaw>,
    path: &ReferencePath,
    corridor: &Corridor,
) -> Result<CartesianState> {
    let r = st.get_ref();
    let xy = place(
        c,
        "start",
        st.span(),
        Place {
            s: &r.s,
            d: &r.d,
            x: &r.x,
            y: &r.y,
        },
        path,
    )?;
    let pr = path.project(xy[0], xy[1], None);
    let (lo, hi) = corridor.bounds(pr.s);
    if pr.s < -1e-6 || pr.s > path.length() + 1e-6 || pr.d < lo || pr.d > hi {
        return Err(c.err(
            st.span(),
            "start",
            format!("({:.2}, {:.2})", xy[0], xy[1]),
            format!(
                "lies outside the walkway (s = {:.2} m, d = {:.2} m)",
                pr.s, pr.d
            ),
        ));
    }
    let pp = path.eval(pr.s);
    let (theta, kappa) = match &r.heading {
        Some(h) => (c.any(h, "start.heading")?, 0.0),
        None => (pp.theta, pp.kappa / (1.0 - pp.kappa * pr.d).max(1e-3)),
    };
    let v = match &r.speed {
        Some(v) => c.num(v, "start.speed", 0.0, 10.0, false)?,
        None => 0.0,
    };
    Ok(CartesianState {
        x: xy[0],
        y: xy[1],
        theta,
        kappa,
        v,
        a: 0.0,
    })
}

fn window(c: &Check, v: &Option<S<[f64; 2]>>, field: &str, hi: f64) -> Result<Option<Interval>> {
    let Some(v) = v else { return Ok(None) };
    let [a, b] = *v.get_ref();
    if a.is_finite() && b.is_finite() && a >= 0.0 && a <= b && b <= hi {
        Ok(Some(Interval { start: a, end: b }))
    } else {
        Err(c.err(
            v.span(),
            field,
            format!("[{a}, {b}]"),
            format!("need 0 ≤ start ≤ end ≤ {hi}"),
        ))
    }
}

fn goal(c: &Check, g: &S<GoalRaw>, path: &ReferencePath) -> Result<GoalRegion> {
    let r = g.get_ref();
    let xy = place(
        c,
        "goal",
        g.span(),
        Place {
            s: &r.s,
            d: &r.d,
            x: &r.x,
            y: &r.y,
        },
        path,
    )?;
    let pr = path.project(xy[0], xy[1], None);
    if pr.s < -1e-6 || pr.s > path.length() + 1e-6 {
        return Err(c.err(
            g.span(),
            "goal",
            format!("({:.2}, {:.2})", xy[0], xy[1]),
            format!(
                "lies beyond the path (s = {:.2} m of {:.2} m)",
                pr.s,
                path.length()
            ),
        ));
    }
    let radius = match &r.radius {
        Some(v) => c.num(v, "goal.radius", 0.0, 1000.0, true)?,
        None => 0.5,
    };
    Ok(GoalRegion {
        kind: amble_world::GoalKind::Region,
        shapes: vec![Shape::Circle { radius, center: xy }],
        time: window(c, &r.time, "goal.time", 86_400.0)?,
        velocity: window(c, &r.speed, "goal.speed", 100.0)?,
        orientation: None,
        s_goal: pr.s.clamp(0.0, path.length()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
name = "mini"
time_limit = 30.0
[path]
centre = [[0, 0], [20, 0]]
width = 2.0
[start]
s = 1.0
[goal]
s = 18.0
"#;

    #[test]
    fn minimal_file_loads_with_defaults() {
        let w = parse(MINIMAL, "mini.toml").unwrap();
        assert!((w.world.dt - 0.1).abs() < 1e-12);
        assert!((w.world.corridor.width(5.0) - 2.0).abs() < 1e-12);
        assert!((w.task.goal.s_goal - 18.0).abs() < 1e-6);
        assert!((w.task.initial.x - 1.0).abs() < 1e-6);
    }

    #[test]
    fn line_col_counts_from_one() {
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
        assert_eq!(line_col("ab", 0), (1, 1));
    }

    #[test]
    fn pedestrian_walks_then_holds() {
        let w = [[0.0, 0.0], [2.0, 0.0]];
        let cum = geom::cumulative(&w);
        let (p, v) = walk(&w, &cum, 1.0, 1.0, 0.5);
        assert!(p.x.abs() < 1e-12 && v == 0.0);
        let (p, v) = walk(&w, &cum, 1.0, 1.0, 2.0);
        assert!((p.x - 1.0).abs() < 1e-12 && (v - 1.0).abs() < 1e-12);
        let (p, v) = walk(&w, &cum, 1.0, 1.0, 9.0);
        assert!((p.x - 2.0).abs() < 1e-12 && v == 0.0);
    }

    #[test]
    fn unused_shape_fields_are_refused() {
        let src = MINIMAL.replace(
            "[start]",
            "[[static_obstacles]]\nkind = \"bollard\"\nshape = \"circle\"\ns = 5.0\nradius = 0.1\nlength = 1.0\n[start]",
        );
        let e = parse(&src, "x.toml").unwrap_err();
        assert!(
            matches!(&e, Error::InvalidField { field, .. } if field == "static_obstacles[0].length"),
            "{e}"
        );
    }

    #[test]
    fn goal_beyond_path_is_refused() {
        let e = parse(&MINIMAL.replace("s = 18.0", "s = 25.0"), "x.toml").unwrap_err();
        assert!(e.to_string().contains("beyond the end of the path"), "{e}");
        assert!(e.to_string().starts_with("x.toml:10:"), "{e}");
    }
}

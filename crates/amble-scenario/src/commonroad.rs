//! CommonRoad XML reader (layouts 2020a and 2018a/b) with roxmltree: the
//! file's content as plain data, every value checked, every unknown element
//! refused.

use std::collections::HashMap;

use amble_path::CartesianState;
use amble_world::{Interval, Motion, Obstacle, ObstacleKind, Pose, Shape, TimedPose};
use roxmltree::Node;

use crate::error::{Error, Result};
use crate::geom;
use crate::{Adjacent, Format, Lanelet};

/// Largest coordinate magnitude accepted, m (larger values are typos or
/// corrupt files, and would overflow the geometry downstream).
const MAX_COORD: f64 = 1e7;

/// State variables of CommonRoad states that Amble does not use.
const IGNORED_STATE_FIELDS: &[&str] = &[
    "slipAngle",
    "steeringAngle",
    "steeringAngleSpeed",
    "rollAngle",
    "rollRate",
    "pitchAngle",
    "pitchRate",
    "velocityY",
    "positionZ",
    "velocityZ",
    "jerk",
    "curvature",
    "curvatureChange",
];

/// A planning problem as written.
#[derive(Debug, Clone)]
pub(crate) struct Problem {
    pub id: i64,
    /// Line of its `<initialState>`.
    pub initial_line: u32,
    pub initial: CartesianState,
    pub t0: f64,
    pub goals: Vec<GoalSpec>,
}

/// One `<goalState>`; times already in seconds.
#[derive(Debug, Clone)]
pub(crate) struct GoalSpec {
    pub shapes: Vec<Shape>,
    pub lanelets: Vec<i64>,
    pub time: Interval,
    pub velocity: Option<Interval>,
    pub orientation: Option<Interval>,
}

/// One obstacle element of the file: the parts it becomes in the world
/// (one, or with an `occupancySet` one more per occupancy) and its initial
/// state, for recognising the recorded ego.
#[derive(Debug, Clone)]
pub(crate) struct FileObstacle {
    pub id: i64,
    /// Time (s) and pose of its initial state (the first trajectory state
    /// when it has no `<initialState>`), if it has one.
    pub initial: Option<(f64, Pose)>,
    /// What it adds to the world; every part carries the file's id.
    pub parts: Vec<Obstacle>,
}

/// The content of a CommonRoad file.
#[derive(Debug, Clone)]
pub(crate) struct Parsed {
    pub format: Format,
    pub name: String,
    pub dt: f64,
    pub lanelets: Vec<Lanelet>,
    pub obstacles: Vec<FileObstacle>,
    pub problems: Vec<Problem>,
}

/// A trajectory state repeating the initial state's time agrees with it
/// when positions differ by at most this, m ...
const REPEAT_POS_TOL: f64 = 0.01;
/// ... headings by at most this, rad ...
const REPEAT_THETA_TOL: f64 = 0.01;
/// ... and speeds (where both give one) by at most this, m/s.
const REPEAT_V_TOL: f64 = 0.01;

/// Who owns a value, for messages: element name and id.
#[derive(Debug, Clone, Copy)]
struct Owner<'s> {
    element: &'s str,
    id: Option<i64>,
}

/// A state (`initialState`, trajectory `state`) as written; time in steps.
#[derive(Debug, Clone, Copy, Default)]
struct StateRaw {
    line: u32,
    position: Option<[f64; 2]>,
    orientation: Option<f64>,
    time: Option<f64>,
    velocity: Option<f64>,
    acceleration: Option<f64>,
    yaw_rate: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Role {
    Static,
    Dynamic,
    Environment,
}

/// A reference to check once everything is read.
struct Ref {
    line: u32,
    element: &'static str,
    id: Option<i64>,
    child: &'static str,
    target: &'static str,
    reference: i64,
}

struct Reader<'a, 'i> {
    file: &'a str,
    doc: &'a roxmltree::Document<'i>,
    dt: f64,
    /// Seconds per unit of a `<time>` value: `dt` (values are time steps),
    /// or 1 for the 2018a layout, whose time values are seconds.
    time_unit: f64,
    refs: Vec<Ref>,
}

fn elements<'a, 'i>(n: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> {
    n.children().filter(Node::is_element)
}

fn text<'a>(n: Node<'a, '_>) -> &'a str {
    n.text().unwrap_or("").trim()
}

fn tag<'a>(n: Node<'a, '_>) -> &'a str {
    n.tag_name().name()
}

/// The `lineMarking` of a bound element, if it has a non-empty one.
fn marking(bound: Node<'_, '_>) -> Option<String> {
    elements(bound)
        .find(|c| tag(*c) == "lineMarking")
        .map(|c| text(c).to_owned())
        .filter(|m| !m.is_empty())
}

/// Parses a CommonRoad document.
pub(crate) fn parse(xml: &str, file: &str) -> Result<Parsed> {
    let opts = roxmltree::ParsingOptions {
        nodes_limit: 20_000_000,
        ..roxmltree::ParsingOptions::default()
    };
    let doc = roxmltree::Document::parse_with_options(xml, opts).map_err(|e| {
        let (line, column) = match e {
            // these carry no position: the input ends too early
            roxmltree::Error::UnclosedRootNode | roxmltree::Error::UnexpectedEndOfStream => {
                end_position(xml)
            }
            _ => (e.pos().row, e.pos().col),
        };
        Error::Xml {
            file: file.to_owned(),
            line,
            column,
            cause: e,
        }
    })?;
    let mut r = Reader {
        file,
        doc: &doc,
        dt: 0.1,
        time_unit: 0.1,
        refs: Vec::new(),
    };
    r.document()
}

/// Line and column (1-based) just past the end of `text`.
fn end_position(text: &str) -> (u32, u32) {
    let line = text.bytes().filter(|&b| b == b'\n').count() + 1;
    let col = text.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (
        u32::try_from(line).unwrap_or(u32::MAX),
        u32::try_from(col).unwrap_or(u32::MAX),
    )
}

impl<'a, 'i> Reader<'a, 'i> {
    fn line(&self, n: Node) -> u32 {
        self.doc.text_pos_at(n.range().start).row
    }

    fn missing(&self, n: Node, o: Owner, child: &str) -> Error {
        Error::MissingElement {
            file: self.file.to_owned(),
            line: self.line(n),
            element: o.element.to_owned(),
            id: o.id,
            child: child.to_owned(),
        }
    }

    fn unknown(&self, c: Node, o: Owner) -> Error {
        Error::UnknownElement {
            file: self.file.to_owned(),
            line: self.line(c),
            element: o.element.to_owned(),
            id: o.id,
            child: tag(c).to_owned(),
        }
    }

    fn unsupported(&self, c: Node, o: Owner) -> Error {
        Error::Unsupported {
            file: self.file.to_owned(),
            line: self.line(c),
            element: o.element.to_owned(),
            id: o.id,
            child: tag(c).to_owned(),
        }
    }

    fn invalid(&self, n: Node, o: Owner, field: &str, value: f64, expected: &str) -> Error {
        Error::InvalidValue {
            file: self.file.to_owned(),
            line: self.line(n),
            element: o.element.to_owned(),
            id: o.id,
            field: field.to_owned(),
            value,
            expected: expected.to_owned(),
        }
    }

    fn child(n: Node<'a, 'i>, name: &str) -> Option<Node<'a, 'i>> {
        elements(n).find(|c| tag(*c) == name)
    }

    fn req(&self, n: Node<'a, 'i>, name: &str, o: Owner) -> Result<Node<'a, 'i>> {
        Self::child(n, name).ok_or_else(|| self.missing(n, o, name))
    }

    /// Integer attribute (`id`, `ref`).
    fn int_attr(&self, n: Node, attr: &str, o: Owner) -> Result<i64> {
        let text = n.attribute(attr).ok_or_else(|| Error::MissingAttribute {
            file: self.file.to_owned(),
            line: self.line(n),
            element: o.element.to_owned(),
            id: o.id,
            attribute: attr.to_owned(),
        })?;
        text.trim().parse().map_err(|_| Error::InvalidNumber {
            file: self.file.to_owned(),
            line: self.line(n),
            element: o.element.to_owned(),
            id: o.id,
            field: format!("@{attr}"),
            text: text.to_owned(),
        })
    }

    /// The element's text as a finite number.
    fn number(&self, n: Node, o: Owner) -> Result<f64> {
        let text = text(n);
        let v: f64 = text.parse().map_err(|_| Error::InvalidNumber {
            file: self.file.to_owned(),
            line: self.line(n),
            element: o.element.to_owned(),
            id: o.id,
            field: tag(n).to_owned(),
            text: text.to_owned(),
        })?;
        if !v.is_finite() {
            return Err(Error::NonFinite {
                file: self.file.to_owned(),
                line: self.line(n),
                element: o.element.to_owned(),
                id: o.id,
                field: tag(n).to_owned(),
                value: v,
            });
        }
        Ok(v)
    }

    fn coord(&self, n: Node, o: Owner) -> Result<f64> {
        let v = self.number(n, o)?;
        if v.abs() > MAX_COORD {
            return Err(self.invalid(n, o, tag(n), v, "coordinates must lie within ±1e7 m"));
        }
        Ok(v)
    }

    fn positive(&self, n: Node, o: Owner) -> Result<f64> {
        let v = self.number(n, o)?;
        if !(v > 0.0 && v <= MAX_COORD) {
            return Err(self.invalid(n, o, tag(n), v, "must be positive (and at most 1e7)"));
        }
        Ok(v)
    }

    /// `<exact>` or `<intervalStart>`/`<intervalEnd>` as an interval.
    fn interval(&self, n: Node<'a, 'i>, o: Owner) -> Result<Interval> {
        let (mut exact, mut start, mut end) = (None, None, None);
        for c in elements(n) {
            match tag(c) {
                "exact" => exact = Some(self.number(c, o)?),
                "intervalStart" => start = Some(self.number(c, o)?),
                "intervalEnd" => end = Some(self.number(c, o)?),
                _ => return Err(self.unknown(c, o)),
            }
        }
        if let Some(v) = exact {
            return Ok(Interval { start: v, end: v });
        }
        match (start, end) {
            (Some(s), Some(e)) if s <= e => Ok(Interval { start: s, end: e }),
            (Some(s), Some(_)) => {
                Err(self.invalid(n, o, tag(n), s, "intervalStart must not exceed intervalEnd"))
            }
            (None, _) => Err(self.missing(n, o, "exact")),
            (Some(_), None) => Err(self.missing(n, o, "intervalEnd")),
        }
    }

    /// A value: exact, or the midpoint of its interval.
    fn value(&self, n: Node<'a, 'i>, o: Owner) -> Result<f64> {
        Ok(self.interval(n, o)?.mid())
    }

    /// `<x>`, `<y>` children (a `<z>` is allowed and ignored).
    fn xy(&self, n: Node<'a, 'i>, o: Owner) -> Result<[f64; 2]> {
        let (mut x, mut y) = (None, None);
        for c in elements(n) {
            match tag(c) {
                "x" => x = Some(self.coord(c, o)?),
                "y" => y = Some(self.coord(c, o)?),
                "z" => {}
                _ => return Err(self.unknown(c, o)),
            }
        }
        let x = x.ok_or_else(|| self.missing(n, o, "x"))?;
        let y = y.ok_or_else(|| self.missing(n, o, "y"))?;
        Ok([x, y])
    }

    /// Points of a polyline element (`leftBound`, `polygon`), with `min`
    /// points required. `lineMarking` is allowed here (a bound's is read by
    /// [`marking`]).
    fn points(&self, n: Node<'a, 'i>, o: Owner, min: usize) -> Result<Vec<[f64; 2]>> {
        let mut pts = Vec::new();
        for c in elements(n) {
            match tag(c) {
                "point" => pts.push(self.xy(c, o)?),
                "lineMarking" => {}
                _ => return Err(self.unknown(c, o)),
            }
        }
        if pts.len() < min {
            return Err(Error::TooFewPoints {
                file: self.file.to_owned(),
                line: self.line(n),
                element: o.element.to_owned(),
                id: o.id,
                bound: tag(n).to_owned(),
                count: pts.len(),
                min,
            });
        }
        Ok(pts)
    }

    /// A lanelet bound: at least 2 points, not crossing itself.
    fn bound(&self, n: Node<'a, 'i>, o: Owner) -> Result<Vec<[f64; 2]>> {
        let pts = self.points(n, o, 2)?;
        match geom::self_crossing(&pts) {
            None => Ok(pts),
            Some((first, second)) => Err(Error::SelfIntersecting {
                file: self.file.to_owned(),
                line: self.line(n),
                element: o.element.to_owned(),
                id: o.id,
                bound: tag(n).to_owned(),
                first,
                second,
            }),
        }
    }

    fn document(&mut self) -> Result<Parsed> {
        let root = self.doc.root_element();
        let root_line = self.line(root);
        if tag(root) != "commonRoad" {
            return Err(Error::NotCommonRoad {
                file: self.file.to_owned(),
                line: root_line,
                root: tag(root).to_owned(),
            });
        }
        let o = Owner {
            element: "commonRoad",
            id: None,
        };
        let version = root.attribute("commonRoadVersion").map(str::trim);
        let format = match version {
            Some("2020a") => Format::CommonRoad2020a,
            Some("2018a" | "2018b") => Format::CommonRoad2018,
            Some(v) => {
                return Err(Error::UnsupportedVersion {
                    file: self.file.to_owned(),
                    line: root_line,
                    version: v.to_owned(),
                });
            }
            None if elements(root).any(|c| tag(c) == "obstacle") => Format::CommonRoad2018,
            None => Format::CommonRoad2020a,
        };
        let dt_text = root
            .attribute("timeStepSize")
            .ok_or_else(|| Error::MissingAttribute {
                file: self.file.to_owned(),
                line: root_line,
                element: o.element.to_owned(),
                id: None,
                attribute: "timeStepSize".to_owned(),
            })?;
        let dt: f64 = dt_text.trim().parse().map_err(|_| Error::InvalidNumber {
            file: self.file.to_owned(),
            line: root_line,
            element: o.element.to_owned(),
            id: None,
            field: "@timeStepSize".to_owned(),
            text: dt_text.to_owned(),
        })?;
        if !(dt.is_finite() && dt > 0.0 && dt <= 10.0) {
            return Err(self.invalid(root, o, "@timeStepSize", dt, "must lie in (0, 10] s"));
        }
        self.dt = dt;
        // 2018a wrote times in seconds (0.1, 0.2, ...); 2018b and 2020a in steps
        self.time_unit = if version == Some("2018a") { 1.0 } else { dt };
        let name = root
            .attribute("benchmarkID")
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(str::to_owned);

        let (mut lanelet_nodes, mut sign_nodes, mut obstacle_nodes, mut problem_nodes) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let is2018 = format == Format::CommonRoad2018;
        for c in elements(root) {
            match tag(c) {
                "lanelet" => lanelet_nodes.push(c),
                "trafficSign" => sign_nodes.push(c),
                "staticObstacle" if !is2018 => obstacle_nodes.push((c, Some(Role::Static))),
                "dynamicObstacle" if !is2018 => obstacle_nodes.push((c, Some(Role::Dynamic))),
                "environmentObstacle" if !is2018 => {
                    obstacle_nodes.push((c, Some(Role::Environment)));
                }
                "obstacle" if is2018 => obstacle_nodes.push((c, None)),
                "planningProblem" => problem_nodes.push(c),
                "location" | "tags" | "scenarioTags" | "geoTransformation" | "trafficLight"
                | "intersection" | "comment" => {}
                "phantomObstacle" => return Err(self.unsupported(c, o)),
                _ => return Err(self.unknown(c, o)),
            }
        }

        // traffic signs first: lanelets refer to them
        let mut sign_speed: HashMap<i64, (u32, Option<f64>)> = HashMap::new();
        for n in sign_nodes {
            let (id, speed) = self.traffic_sign(n)?;
            if let Some((first_line, _)) = sign_speed.insert(id, (self.line(n), speed)) {
                return Err(self.duplicate(n, "trafficSign", id, first_line));
            }
        }

        let mut lanelets = Vec::with_capacity(lanelet_nodes.len());
        let mut lanelet_line: HashMap<i64, u32> = HashMap::new();
        for n in lanelet_nodes {
            let (lanelet, signs) = self.lanelet(n)?;
            if let Some(first_line) = lanelet_line.insert(lanelet.id, self.line(n)) {
                return Err(self.duplicate(n, "lanelet", lanelet.id, first_line));
            }
            let mut lanelet = lanelet;
            for (line, sign) in signs {
                match sign_speed.get(&sign) {
                    None => {
                        return Err(Error::UnknownReference {
                            file: self.file.to_owned(),
                            line,
                            element: "lanelet".to_owned(),
                            id: Some(lanelet.id),
                            child: "trafficSignRef".to_owned(),
                            target: "traffic sign",
                            reference: sign,
                        });
                    }
                    Some((_, Some(v))) => {
                        lanelet.speed_limit = Some(lanelet.speed_limit.map_or(*v, |w| w.min(*v)));
                    }
                    Some((_, None)) => {}
                }
            }
            lanelets.push(lanelet);
        }

        let mut obstacles = Vec::with_capacity(obstacle_nodes.len());
        let mut obstacle_line: HashMap<i64, u32> = HashMap::new();
        for (n, role) in obstacle_nodes {
            let ob = self.obstacle(n, role)?;
            if let Some(first_line) = obstacle_line.insert(ob.id, self.line(n)) {
                return Err(self.duplicate(n, tag(n), ob.id, first_line));
            }
            obstacles.push(ob);
        }

        let mut problems = Vec::with_capacity(problem_nodes.len());
        for n in problem_nodes {
            problems.push(self.planning_problem(n)?);
        }

        for r in &self.refs {
            if !lanelet_line.contains_key(&r.reference) {
                return Err(Error::UnknownReference {
                    file: self.file.to_owned(),
                    line: r.line,
                    element: r.element.to_owned(),
                    id: r.id,
                    child: r.child.to_owned(),
                    target: r.target,
                    reference: r.reference,
                });
            }
        }
        if problems.is_empty() {
            return Err(Error::MissingPlanningProblem {
                file: self.file.to_owned(),
                line: root_line,
            });
        }
        if lanelets.is_empty() {
            return Err(Error::NoLanelets {
                file: self.file.to_owned(),
                line: root_line,
            });
        }
        Ok(Parsed {
            format,
            name: name.unwrap_or_default(),
            dt,
            lanelets,
            obstacles,
            problems,
        })
    }

    fn duplicate(&self, n: Node, element: &str, id: i64, first_line: u32) -> Error {
        Error::DuplicateId {
            file: self.file.to_owned(),
            line: self.line(n),
            element: element.to_owned(),
            id,
            first_line,
        }
    }

    /// A traffic sign: its id and its speed limit if it is a MAX_SPEED sign.
    fn traffic_sign(&self, n: Node<'a, 'i>) -> Result<(i64, Option<f64>)> {
        let id = self.int_attr(
            n,
            "id",
            Owner {
                element: "trafficSign",
                id: None,
            },
        )?;
        let o = Owner {
            element: "trafficSign",
            id: Some(id),
        };
        let mut speed: Option<f64> = None;
        for c in elements(n) {
            match tag(c) {
                "trafficSignElement" => {
                    let sign_id = text(self.req(c, "trafficSignID", o)?);
                    let mut values = Vec::new();
                    for e in elements(c) {
                        match tag(e) {
                            "trafficSignID" => {}
                            "additionalValue" => values.push(e),
                            _ => return Err(self.unknown(e, o)),
                        }
                    }
                    if matches!(sign_id, "274" | "MAX_SPEED") {
                        let v = values
                            .first()
                            .ok_or_else(|| self.missing(c, o, "additionalValue"))?;
                        let v = self.positive(*v, o)?;
                        speed = Some(speed.map_or(v, |w| w.min(v)));
                    }
                }
                "position" | "virtual" => {}
                _ => return Err(self.unknown(c, o)),
            }
        }
        Ok((id, speed))
    }

    /// A lanelet and the traffic signs it refers to (`(line, sign id)`).
    fn lanelet(&mut self, n: Node<'a, 'i>) -> Result<(Lanelet, Vec<(u32, i64)>)> {
        let id = self.int_attr(
            n,
            "id",
            Owner {
                element: "lanelet",
                id: None,
            },
        )?;
        let o = Owner {
            element: "lanelet",
            id: Some(id),
        };
        let (mut left, mut right) = (None, None);
        let mut l = Lanelet {
            id,
            left: Vec::new(),
            right: Vec::new(),
            centre: Vec::new(),
            predecessors: Vec::new(),
            successors: Vec::new(),
            adjacent_left: None,
            adjacent_right: None,
            lanelet_types: Vec::new(),
            speed_limit: None,
            left_marking: None,
            right_marking: None,
        };
        let mut signs = Vec::new();
        for c in elements(n) {
            let name = tag(c);
            match name {
                "leftBound" => {
                    left = Some(self.bound(c, o)?);
                    l.left_marking = marking(c);
                }
                "rightBound" => {
                    right = Some(self.bound(c, o)?);
                    l.right_marking = marking(c);
                }
                "predecessor" | "successor" => {
                    let r = self.int_attr(c, "ref", o)?;
                    let child = if name == "predecessor" {
                        l.predecessors.push(r);
                        "predecessor"
                    } else {
                        l.successors.push(r);
                        "successor"
                    };
                    self.push_ref(c, id, child, r);
                }
                "adjacentLeft" | "adjacentRight" => {
                    let r = self.int_attr(c, "ref", o)?;
                    let dir = c
                        .attribute("drivingDir")
                        .ok_or_else(|| Error::MissingAttribute {
                            file: self.file.to_owned(),
                            line: self.line(c),
                            element: "lanelet".to_owned(),
                            id: Some(id),
                            attribute: "drivingDir".to_owned(),
                        })?;
                    let same_direction = match dir.trim() {
                        "same" => true,
                        "opposite" => false,
                        other => {
                            return Err(Error::InvalidText {
                                file: self.file.to_owned(),
                                line: self.line(c),
                                element: "lanelet".to_owned(),
                                id: Some(id),
                                field: format!("{name}@drivingDir"),
                                text: other.to_owned(),
                                expected: "\"same\" or \"opposite\"".to_owned(),
                            });
                        }
                    };
                    let adj = Some(Adjacent {
                        id: r,
                        same_direction,
                    });
                    let child = if name == "adjacentLeft" {
                        l.adjacent_left = adj;
                        "adjacentLeft"
                    } else {
                        l.adjacent_right = adj;
                        "adjacentRight"
                    };
                    self.push_ref(c, id, child, r);
                }
                "laneletType" => l.lanelet_types.push(text(c).to_owned()),
                "trafficSignRef" => signs.push((self.line(c), self.int_attr(c, "ref", o)?)),
                "speedLimit" => {
                    let v = self.positive(c, o)?;
                    l.speed_limit = Some(l.speed_limit.map_or(v, |w| w.min(v)));
                }
                "userOneWay" | "userBidirectional" | "stopLine" | "trafficLightRef" => {}
                _ => return Err(self.unknown(c, o)),
            }
        }
        l.left = left.ok_or_else(|| self.missing(n, o, "leftBound"))?;
        l.right = right.ok_or_else(|| self.missing(n, o, "rightBound"))?;
        l.centre = geom::centre_line(&l.left, &l.right);
        Ok((l, signs))
    }

    fn push_ref(&mut self, c: Node, id: i64, child: &'static str, reference: i64) {
        let line = self.line(c);
        self.refs.push(Ref {
            line,
            element: "lanelet",
            id: Some(id),
            child,
            target: "lanelet",
            reference,
        });
    }

    /// Shapes inside a `<shape>` (or `<shapeGroup>`), in their local frame.
    fn shapes(&self, n: Node<'a, 'i>, o: Owner, out: &mut Vec<Shape>) -> Result<()> {
        for c in elements(n) {
            match tag(c) {
                "rectangle" | "circle" | "polygon" => out.push(self.shape(c, o)?),
                "shapeGroup" => self.shapes(c, o, out)?,
                other => {
                    return Err(Error::UnknownShape {
                        file: self.file.to_owned(),
                        line: self.line(c),
                        element: o.element.to_owned(),
                        id: o.id,
                        shape: other.to_owned(),
                    });
                }
            }
        }
        Ok(())
    }

    fn shape_list(&self, n: Node<'a, 'i>, o: Owner) -> Result<Vec<Shape>> {
        let mut out = Vec::new();
        self.shapes(n, o, &mut out)?;
        if out.is_empty() {
            return Err(Error::EmptyShape {
                file: self.file.to_owned(),
                line: self.line(n),
                element: o.element.to_owned(),
                id: o.id,
            });
        }
        Ok(out)
    }

    /// One `<rectangle>`, `<circle>` or `<polygon>`.
    fn shape(&self, n: Node<'a, 'i>, o: Owner) -> Result<Shape> {
        match tag(n) {
            "polygon" => Ok(Shape::Polygon {
                points: self.points(n, o, 3)?,
            }),
            kind => {
                let (mut length, mut width, mut radius) = (None, None, None);
                let (mut center, mut orientation) = ([0.0, 0.0], 0.0);
                for c in elements(n) {
                    match (kind, tag(c)) {
                        ("rectangle", "length") => length = Some(self.positive(c, o)?),
                        ("rectangle", "width") => width = Some(self.positive(c, o)?),
                        ("rectangle", "orientation") => orientation = self.number(c, o)?,
                        ("circle", "radius") => radius = Some(self.positive(c, o)?),
                        (_, "center") => center = self.xy(c, o)?,
                        _ => return Err(self.unknown(c, o)),
                    }
                }
                if kind == "circle" {
                    Ok(Shape::Circle {
                        radius: radius.ok_or_else(|| self.missing(n, o, "radius"))?,
                        center,
                    })
                } else {
                    Ok(Shape::Rectangle {
                        length: length.ok_or_else(|| self.missing(n, o, "length"))?,
                        width: width.ok_or_else(|| self.missing(n, o, "width"))?,
                        center,
                        orientation,
                    })
                }
            }
        }
    }

    /// A `<position>` of a state: a point, or the centre of a shape.
    fn state_position(&self, n: Node<'a, 'i>, o: Owner) -> Result<[f64; 2]> {
        let mut found = None;
        for c in elements(n) {
            let p = match tag(c) {
                "point" => self.xy(c, o)?,
                "rectangle" | "circle" | "polygon" => shape_centre(&self.shape(c, o)?),
                "shapeGroup" => shape_centre(&self.shape_list(c, o)?[0]),
                "lanelet" => return Err(self.unsupported(c, o)),
                _ => return Err(self.unknown(c, o)),
            };
            found.get_or_insert(p);
        }
        found.ok_or_else(|| self.missing(n, o, "point"))
    }

    fn state(&self, n: Node<'a, 'i>, o: Owner) -> Result<StateRaw> {
        let mut s = StateRaw {
            line: self.line(n),
            ..StateRaw::default()
        };
        for c in elements(n) {
            match tag(c) {
                "position" => s.position = Some(self.state_position(c, o)?),
                "orientation" => s.orientation = Some(self.value(c, o)?),
                "time" => s.time = Some(self.value(c, o)?),
                "velocity" => s.velocity = Some(self.value(c, o)?),
                "acceleration" => s.acceleration = Some(self.value(c, o)?),
                "yawRate" => s.yaw_rate = Some(self.value(c, o)?),
                name if IGNORED_STATE_FIELDS.contains(&name) => {}
                _ => return Err(self.unknown(c, o)),
            }
        }
        Ok(s)
    }

    fn req_state_pose(&self, n: Node, s: &StateRaw, o: Owner) -> Result<(Pose, f64)> {
        let p = s.position.ok_or_else(|| self.missing(n, o, "position"))?;
        let theta = s
            .orientation
            .ok_or_else(|| self.missing(n, o, "orientation"))?;
        let time = s.time.ok_or_else(|| self.missing(n, o, "time"))?;
        Ok((
            Pose {
                x: p[0],
                y: p[1],
                theta,
            },
            time,
        ))
    }

    fn obstacle(&self, n: Node<'a, 'i>, role: Option<Role>) -> Result<FileObstacle> {
        let element = tag(n);
        let id = self.int_attr(n, "id", Owner { element, id: None })?;
        let o = Owner {
            element,
            id: Some(id),
        };
        let mut role = role;
        let (mut label, mut shapes, mut initial, mut trajectory) = (None, None, None, Vec::new());
        let mut occupancies = Vec::new();
        for c in elements(n) {
            match tag(c) {
                "role" if element == "obstacle" => {
                    role = Some(match text(c) {
                        "static" => Role::Static,
                        "dynamic" => Role::Dynamic,
                        other => {
                            return Err(Error::InvalidText {
                                file: self.file.to_owned(),
                                line: self.line(c),
                                element: element.to_owned(),
                                id: Some(id),
                                field: "role".to_owned(),
                                text: other.to_owned(),
                                expected: "\"static\" or \"dynamic\"".to_owned(),
                            });
                        }
                    });
                }
                "type" => label = Some(text(c).to_owned()),
                "shape" => shapes = Some(self.shape_list(c, o)?),
                "initialState" => initial = Some((c, self.state(c, o)?)),
                "trajectory" => {
                    for st in elements(c) {
                        if tag(st) != "state" {
                            return Err(self.unknown(st, o));
                        }
                        trajectory.push((st, self.state(st, o)?));
                    }
                }
                "occupancySet" => occupancies.push(c),
                "signalSeries" | "initialSignalState" => {}
                "probabilityDistribution" => {
                    return Err(self.unsupported(c, o));
                }
                _ => return Err(self.unknown(c, o)),
            }
        }
        let role = role.ok_or_else(|| self.missing(n, o, "role"))?;
        let label = label.ok_or_else(|| self.missing(n, o, "type"))?;
        let shapes = shapes.ok_or_else(|| self.missing(n, o, "shape"))?;
        if role != Role::Dynamic
            && let Some(&c) = occupancies.first()
        {
            // a set-based prediction of something that does not move
            return Err(self.unsupported(c, o));
        }
        let mut occupancy = Vec::new();
        for c in occupancies {
            occupancy.extend(self.occupancy_set(c, o)?);
        }
        let kind = if label == "pedestrian" {
            ObstacleKind::Pedestrian
        } else {
            ObstacleKind::Dynamic
        };
        let mut first_pose = None;
        let motion = match role {
            Role::Environment => {
                let motion = Motion::Static(Pose::default());
                return Ok(FileObstacle {
                    id,
                    initial: None,
                    parts: vec![Obstacle {
                        id,
                        kind: ObstacleKind::Static,
                        label,
                        shapes,
                        motion,
                    }],
                });
            }
            Role::Static => {
                let (sn, s) = initial.ok_or_else(|| self.missing(n, o, "initialState"))?;
                let p = s.position.ok_or_else(|| self.missing(sn, o, "position"))?;
                let pose = Pose {
                    x: p[0],
                    y: p[1],
                    theta: s.orientation.unwrap_or(0.0),
                };
                if let Some(time) = s.time {
                    first_pose = Some((time * self.time_unit, pose));
                }
                return Ok(FileObstacle {
                    id,
                    initial: first_pose,
                    parts: vec![Obstacle {
                        id,
                        kind: ObstacleKind::Static,
                        label,
                        shapes,
                        motion: Motion::Static(pose),
                    }],
                });
            }
            Role::Dynamic => {
                if initial.is_none() && (element != "obstacle" || trajectory.is_empty()) {
                    return Err(self.missing(n, o, "initialState"));
                }
                let mut samples: Vec<TimedPose> = Vec::with_capacity(trajectory.len() + 1);
                let mut prev: Option<(f64, Pose, &StateRaw)> = None;
                for (k, (sn, s)) in initial.iter().chain(trajectory.iter()).enumerate() {
                    let (pose, time) = self.req_state_pose(*sn, s, o)?;
                    if let Some((p, p_pose, p_state)) = prev
                        && time <= p
                    {
                        // a first trajectory state at the initial state's
                        // time: the same state written twice (accepted), or
                        // two states at one instant (refused)
                        if k == 1 && initial.is_some() && (time - p).abs() < 1e-12 {
                            self.check_repeat(s, &pose, p_state, &p_pose, o, time)?;
                            continue;
                        }
                        return Err(Error::TimeNotIncreasing {
                            file: self.file.to_owned(),
                            line: s.line,
                            element: element.to_owned(),
                            id: Some(id),
                            time,
                            previous: p,
                        });
                    }
                    prev = Some((time, pose, s));
                    samples.push(TimedPose {
                        t: time * self.time_unit,
                        pose,
                        v: s.velocity.unwrap_or(0.0),
                    });
                }
                first_pose = samples.first().map(|f| (f.t, f.pose));
                Motion::Trajectory(samples)
            }
        };
        let mut parts = Vec::with_capacity(occupancy.len() + 1);
        let Motion::Trajectory(mut samples) = motion else {
            unreachable!("static and environment obstacles returned above")
        };
        let half = 0.5 * self.dt;
        if !occupancy.is_empty() && samples.len() == 1 {
            // only the initial state beside the set-based prediction: its
            // shape holds until the first occupancy takes over
            let mut end = samples[0];
            end.t += half;
            samples.push(end);
        }
        parts.push(Obstacle {
            id,
            kind,
            label: label.clone(),
            shapes,
            motion: Motion::Trajectory(samples),
        });
        parts.extend(occupancy_parts(id, kind, &label, &occupancy, half));
        Ok(FileObstacle {
            id,
            initial: first_pose,
            parts,
        })
    }

    /// A trajectory state at the initial state's time must repeat it.
    fn check_repeat(
        &self,
        s: &StateRaw,
        pose: &Pose,
        init: &StateRaw,
        init_pose: &Pose,
        o: Owner,
        time: f64,
    ) -> Result<()> {
        let dist = (pose.x - init_pose.x).hypot(pose.y - init_pose.y);
        let dtheta = amble_path::wrap_angle(pose.theta - init_pose.theta).abs();
        let conflict = if dist > REPEAT_POS_TOL {
            Some((
                "position",
                format!("({}, {})", pose.x, pose.y),
                format!("({}, {})", init_pose.x, init_pose.y),
            ))
        } else if dtheta > REPEAT_THETA_TOL {
            Some((
                "orientation",
                pose.theta.to_string(),
                init_pose.theta.to_string(),
            ))
        } else {
            match (s.velocity, init.velocity) {
                (Some(v), Some(w)) if (v - w).abs() > REPEAT_V_TOL => {
                    Some(("velocity", v.to_string(), w.to_string()))
                }
                _ => None,
            }
        };
        match conflict {
            None => Ok(()),
            Some((field, value, initial)) => Err(Error::ContradictingRepeat {
                file: self.file.to_owned(),
                line: s.line,
                element: o.element.to_owned(),
                id: o.id,
                time,
                initial_line: init.line,
                field: field.to_owned(),
                value,
                initial,
            }),
        }
    }

    /// The occupancies of an `<occupancySet>`: shapes in the world frame and
    /// their time span in seconds (an exact time `k` covers
    /// `[k·dt − dt/2, k·dt + dt/2]`, so that every instant lies in the span
    /// of the nearest time step's set).
    fn occupancy_set(&self, n: Node<'a, 'i>, o: Owner) -> Result<Vec<Occupancy>> {
        let mut out = Vec::new();
        for c in elements(n) {
            if tag(c) != "occupancy" {
                return Err(self.unknown(c, o));
            }
            let (mut shapes, mut time) = (None, None);
            for e in elements(c) {
                match tag(e) {
                    "shape" => shapes = Some(self.shape_list(e, o)?),
                    "time" => time = Some(self.interval(e, o)?),
                    _ => return Err(self.unknown(e, o)),
                }
            }
            let shapes = shapes.ok_or_else(|| self.missing(c, o, "shape"))?;
            let time = time.ok_or_else(|| self.missing(c, o, "time"))?;
            let (start, end) = (time.start * self.time_unit, time.end * self.time_unit);
            let (start, end) = if end - start < 1e-9 {
                (start - 0.5 * self.dt, end + 0.5 * self.dt)
            } else {
                (start, end)
            };
            out.push(Occupancy { shapes, start, end });
        }
        Ok(out)
    }

    fn planning_problem(&mut self, n: Node<'a, 'i>) -> Result<Problem> {
        let element = "planningProblem";
        let id = self.int_attr(n, "id", Owner { element, id: None })?;
        let o = Owner {
            element,
            id: Some(id),
        };
        let mut initial = None;
        let mut goals = Vec::new();
        for c in elements(n) {
            match tag(c) {
                "initialState" => initial = Some((c, self.state(c, o)?)),
                "goalState" => goals.push(self.goal_state(c, id)?),
                _ => return Err(self.unknown(c, o)),
            }
        }
        let (sn, s) = initial.ok_or_else(|| self.missing(n, o, "initialState"))?;
        let (pose, time) = self.req_state_pose(sn, &s, o)?;
        let v = s.velocity.ok_or_else(|| self.missing(sn, o, "velocity"))?;
        if goals.is_empty() {
            return Err(self.missing(n, o, "goalState"));
        }
        let kappa = match s.yaw_rate {
            Some(w) if v.abs() > 0.1 => w / v,
            _ => 0.0,
        };
        Ok(Problem {
            id,
            initial_line: s.line,
            initial: CartesianState {
                x: pose.x,
                y: pose.y,
                theta: pose.theta,
                kappa,
                v,
                a: s.acceleration.unwrap_or(0.0),
            },
            t0: time * self.time_unit,
            goals,
        })
    }

    fn goal_state(&mut self, n: Node<'a, 'i>, problem: i64) -> Result<GoalSpec> {
        let o = Owner {
            element: "goalState",
            id: Some(problem),
        };
        let (mut shapes, mut lanelets) = (Vec::new(), Vec::new());
        let (mut time, mut velocity, mut orientation) = (None, None, None);
        for c in elements(n) {
            match tag(c) {
                "position" => {
                    for p in elements(c) {
                        match tag(p) {
                            "lanelet" => {
                                let r = self.int_attr(p, "ref", o)?;
                                lanelets.push(r);
                                let line = self.line(p);
                                self.refs.push(Ref {
                                    line,
                                    element: "goalState",
                                    id: Some(problem),
                                    child: "lanelet",
                                    target: "lanelet",
                                    reference: r,
                                });
                            }
                            "rectangle" | "circle" | "polygon" => shapes.push(self.shape(p, o)?),
                            "shapeGroup" => shapes.extend(self.shape_list(p, o)?),
                            other => {
                                return Err(Error::UnknownShape {
                                    file: self.file.to_owned(),
                                    line: self.line(p),
                                    element: o.element.to_owned(),
                                    id: o.id,
                                    shape: other.to_owned(),
                                });
                            }
                        }
                    }
                    if shapes.is_empty() && lanelets.is_empty() {
                        return Err(Error::EmptyShape {
                            file: self.file.to_owned(),
                            line: self.line(c),
                            element: o.element.to_owned(),
                            id: o.id,
                        });
                    }
                }
                "time" => time = Some(self.interval(c, o)?),
                "velocity" => velocity = Some(self.interval(c, o)?),
                "orientation" => orientation = Some(self.interval(c, o)?),
                _ => return Err(self.unknown(c, o)),
            }
        }
        let time = time.ok_or_else(|| self.missing(n, o, "time"))?;
        Ok(GoalSpec {
            shapes,
            lanelets,
            time: Interval {
                start: time.start * self.time_unit,
                end: time.end * self.time_unit,
            },
            velocity,
            orientation,
        })
    }
}

/// One occupancy of a set-based prediction: world-frame shapes and the
/// span (s) over which they are occupied.
#[derive(Debug, Clone)]
struct Occupancy {
    shapes: Vec<Shape>,
    start: f64,
    end: f64,
}

/// One world part per occupancy, present only within its span: the body
/// pose sits at the shapes' centre, heading along the motion of the
/// centres from the previous to the next occupancy, with the speed of that
/// motion (0 and heading 0 where the centres do not move), and the shapes
/// are re-expressed in that body frame, so the placed shapes are exactly
/// the file's polygons.
fn occupancy_parts(
    id: i64,
    kind: ObstacleKind,
    label: &str,
    occ: &[Occupancy],
    half_step: f64,
) -> Vec<Obstacle> {
    let centre = |o: &Occupancy| {
        let (mut x, mut y) = (0.0, 0.0);
        for sh in &o.shapes {
            let c = shape_centre(sh);
            x += c[0];
            y += c[1];
        }
        let n = o.shapes.len().max(1) as f64;
        [x / n, y / n]
    };
    let centres: Vec<[f64; 2]> = occ.iter().map(centre).collect();
    let mid = |o: &Occupancy| 0.5 * (o.start + o.end);
    (0..occ.len())
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(occ.len() - 1));
            let (da, dt) = (
                [centres[b][0] - centres[a][0], centres[b][1] - centres[a][1]],
                mid(&occ[b]) - mid(&occ[a]),
            );
            let dist = da[0].hypot(da[1]);
            let (theta, v) = if dt > 1e-9 && dist > 1e-6 {
                (da[1].atan2(da[0]), dist / dt)
            } else {
                (0.0, 0.0)
            };
            let pose = Pose {
                x: centres[k][0],
                y: centres[k][1],
                theta,
            };
            let shapes = occ[k].shapes.iter().map(|s| to_body(s, &pose)).collect();
            let (start, mut end) = (occ[k].start, occ[k].end);
            if end - start < 1e-9 {
                end = start + half_step;
            }
            Obstacle {
                id,
                kind,
                label: label.to_owned(),
                shapes,
                motion: Motion::Trajectory(vec![
                    TimedPose { t: start, pose, v },
                    TimedPose { t: end, pose, v },
                ]),
            }
        })
        .collect()
}

/// A world-frame shape expressed in the frame of `pose`.
fn to_body(s: &Shape, pose: &Pose) -> Shape {
    let (sn, cs) = pose.theta.sin_cos();
    let local = |p: [f64; 2]| {
        let (dx, dy) = (p[0] - pose.x, p[1] - pose.y);
        [cs * dx + sn * dy, -sn * dx + cs * dy]
    };
    match s {
        Shape::Polygon { points } => Shape::Polygon {
            points: points.iter().map(|&p| local(p)).collect(),
        },
        Shape::Circle { radius, center } => Shape::Circle {
            radius: *radius,
            center: local(*center),
        },
        Shape::Rectangle {
            length,
            width,
            center,
            orientation,
        } => Shape::Rectangle {
            length: *length,
            width: *width,
            center: local(*center),
            orientation: orientation - pose.theta,
        },
    }
}

/// Centre of a shape in its own frame.
pub(crate) fn shape_centre(s: &Shape) -> [f64; 2] {
    match s {
        Shape::Rectangle { center, .. } | Shape::Circle { center, .. } => *center,
        Shape::Polygon { points } => geom::centroid(points),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = r#"<commonRoad commonRoadVersion="2020a" timeStepSize="0.1">"#;

    #[test]
    fn intervals_read_as_midpoints_and_refuse_reversal() {
        let xml = format!(
            "{HEAD}<lanelet id=\"1\"><leftBound><point><x>0</x><y>1</y></point><point><x>9</x><y>1</y></point></leftBound>\
             <rightBound><point><x>0</x><y>-1</y></point><point><x>9</x><y>-1</y></point></rightBound></lanelet>\
             <planningProblem id=\"7\"><initialState><position><point><x>1</x><y>0</y></point></position>\
             <orientation><intervalStart>-0.2</intervalStart><intervalEnd>0.4</intervalEnd></orientation>\
             <time><exact>3</exact></time><velocity><exact>2</exact></velocity><yawRate><exact>0.5</exact></yawRate></initialState>\
             <goalState><position><circle><radius>1</radius><center><x>8</x><y>0</y></center></circle></position>\
             <time><intervalStart>10</intervalStart><intervalEnd>20</intervalEnd></time></goalState></planningProblem></commonRoad>"
        );
        let p = parse(&xml, "t.xml").unwrap();
        let i = p.problems[0].initial;
        assert!((i.theta - 0.1).abs() < 1e-12);
        assert!((i.kappa - 0.25).abs() < 1e-12);
        assert!((p.problems[0].t0 - 0.3).abs() < 1e-12);
        let g = &p.problems[0].goals[0];
        assert!((g.time.start - 1.0).abs() < 1e-12 && (g.time.end - 2.0).abs() < 1e-12);
        assert_eq!(p.lanelets[0].centre, vec![[0.0, 0.0], [9.0, 0.0]]);

        let bad = xml.replace(
            "<intervalEnd>0.4</intervalEnd>",
            "<intervalEnd>-0.4</intervalEnd>",
        );
        assert!(matches!(
            parse(&bad, "t.xml"),
            Err(Error::InvalidValue { .. })
        ));
        let no_goal = xml
            .replace("<goalState>", "<!--")
            .replace("</goalState>", "-->");
        assert!(matches!(
            parse(&no_goal, "t.xml"),
            Err(Error::MissingElement { child, .. }) if child == "goalState"
        ));
    }

    #[test]
    fn end_position_is_just_past_the_text() {
        assert_eq!(end_position("ab\ncde"), (2, 4));
        assert_eq!(end_position(""), (1, 1));
    }
}

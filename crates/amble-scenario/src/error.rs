//! The one error type of the scenario loaders: every variant names the file,
//! and where the input has one, the line, the element and its id.

use std::path::PathBuf;

/// `lanelet 5`, `planningProblem`, … for messages.
fn who(element: &str, id: Option<i64>) -> String {
    match id {
        Some(id) => format!("{element} {id}"),
        None => element.to_owned(),
    }
}

/// What went wrong loading a scenario.
///
/// Messages are one line, `FILE:LINE: ELEMENT ID: what is wrong`, for
/// example `scenarios/x.xml:123: lanelet 5: <leftBound> has 1 point(s), need
/// at least 2`. An underlying error (I/O, XML syntax, geometry) is part of
/// the message and kept in the variant's `cause` field, not repeated as
/// [`std::error::Error::source`].
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The file could not be read.
    #[error("{}: cannot read: {cause}", path.display())]
    Io {
        /// The path given.
        path: PathBuf,
        /// The OS error.
        cause: std::io::Error,
    },
    /// The XML is not well formed (for example truncated).
    #[error("{file}:{line}:{column}: XML syntax error: {cause}")]
    Xml {
        /// Source name.
        file: String,
        /// Line, 1-based.
        line: u32,
        /// Column, 1-based.
        column: u32,
        /// The parser's error.
        cause: roxmltree::Error,
    },
    /// The root element is not `<commonRoad>`.
    #[error("{file}:{line}: root element is <{root}>, expected <commonRoad>")]
    NotCommonRoad {
        /// Source name.
        file: String,
        /// Line of the root element.
        line: u32,
        /// Its tag name.
        root: String,
    },
    /// `commonRoadVersion` names a version this reader does not know.
    #[error(
        "{file}:{line}: commonRoadVersion \"{version}\" is not supported (2018a, 2018b, 2020a)"
    )]
    UnsupportedVersion {
        /// Source name.
        file: String,
        /// Line of the root element.
        line: u32,
        /// The attribute's value.
        version: String,
    },
    /// A required child element is missing.
    #[error("{file}:{line}: {}: missing <{child}>", who(element, *id))]
    MissingElement {
        /// Source name.
        file: String,
        /// Line of the parent element.
        line: u32,
        /// The parent element.
        element: String,
        /// The parent's id, if it has one.
        id: Option<i64>,
        /// The missing child.
        child: String,
    },
    /// A required attribute is missing.
    #[error("{file}:{line}: {}: missing attribute `{attribute}`", who(element, *id))]
    MissingAttribute {
        /// Source name.
        file: String,
        /// Line of the element.
        line: u32,
        /// The element.
        element: String,
        /// Its id, if it has one.
        id: Option<i64>,
        /// The attribute.
        attribute: String,
    },
    /// A number does not parse.
    #[error("{file}:{line}: {}: <{field}> \"{text}\" is not a number", who(element, *id))]
    InvalidNumber {
        /// Source name.
        file: String,
        /// Line of the value.
        line: u32,
        /// The element that owns the value.
        element: String,
        /// Its id, if it has one.
        id: Option<i64>,
        /// Tag (or `@attribute`) holding the number.
        field: String,
        /// The text found.
        text: String,
    },
    /// A text value is not one of the allowed words.
    #[error("{file}:{line}: {}: <{field}> \"{text}\" is not valid; expected {expected}", who(element, *id))]
    InvalidText {
        /// Source name.
        file: String,
        /// Line of the value.
        line: u32,
        /// The element that owns the value.
        element: String,
        /// Its id, if it has one.
        id: Option<i64>,
        /// Tag (or `@attribute`) holding the text.
        field: String,
        /// The text found.
        text: String,
        /// What is allowed.
        expected: String,
    },
    /// A coordinate or value is NaN or infinite.
    #[error("{file}:{line}: {}: <{field}> is {value}; values must be finite", who(element, *id))]
    NonFinite {
        /// Source name.
        file: String,
        /// Line of the value.
        line: u32,
        /// The element that owns the value.
        element: String,
        /// Its id, if it has one.
        id: Option<i64>,
        /// Tag holding the value.
        field: String,
        /// The value.
        value: f64,
    },
    /// A value is out of its range (negative length, interval reversed, …).
    #[error("{file}:{line}: {}: <{field}> = {value}: {expected}", who(element, *id))]
    InvalidValue {
        /// Source name.
        file: String,
        /// Line of the value.
        line: u32,
        /// The element that owns the value.
        element: String,
        /// Its id, if it has one.
        id: Option<i64>,
        /// Tag holding the value.
        field: String,
        /// The value.
        value: f64,
        /// What it must be.
        expected: String,
    },
    /// A polyline or polygon has too few points.
    #[error("{file}:{line}: {}: <{bound}> has {count} point(s), need at least {min}", who(element, *id))]
    TooFewPoints {
        /// Source name.
        file: String,
        /// Line of the polyline element.
        line: u32,
        /// The owner (`lanelet`, `polygon`, …).
        element: String,
        /// Its id, if it has one.
        id: Option<i64>,
        /// The polyline's tag (`leftBound`, `polygon`, …).
        bound: String,
        /// Points found.
        count: usize,
        /// Points needed.
        min: usize,
    },
    /// A lanelet bound crosses itself (its lane would have no well-defined
    /// inside).
    #[error("{file}:{line}: {}: <{bound}> crosses itself (segment {first} and segment {second}, 0-based)", who(element, *id))]
    SelfIntersecting {
        /// Source name.
        file: String,
        /// Line of the polyline element.
        line: u32,
        /// The owner (`lanelet`).
        element: String,
        /// Its id, if it has one.
        id: Option<i64>,
        /// The polyline's tag (`leftBound`, `rightBound`).
        bound: String,
        /// The earlier of the two crossing segments.
        first: usize,
        /// The later one.
        second: usize,
    },
    /// An element this reader does not know (and so cannot be sure carries
    /// no data).
    #[error("{file}:{line}: {}: unknown element <{child}>", who(element, *id))]
    UnknownElement {
        /// Source name.
        file: String,
        /// Line of the unknown element.
        line: u32,
        /// Its parent.
        element: String,
        /// The parent's id, if it has one.
        id: Option<i64>,
        /// The unknown tag.
        child: String,
    },
    /// A known CommonRoad element that this reader does not implement
    /// (`occupancySet`, `probabilityDistribution`, `phantomObstacle`).
    #[error("{file}:{line}: {}: <{child}> is not supported", who(element, *id))]
    Unsupported {
        /// Source name.
        file: String,
        /// Line of the element.
        line: u32,
        /// Its parent.
        element: String,
        /// The parent's id, if it has one.
        id: Option<i64>,
        /// The unsupported tag.
        child: String,
    },
    /// A shape element other than rectangle, circle, polygon, shapeGroup.
    #[error(
        "{file}:{line}: {}: unknown shape <{shape}> (expected rectangle, circle, polygon or shapeGroup)",
        who(element, *id)
    )]
    UnknownShape {
        /// Source name.
        file: String,
        /// Line of the shape.
        line: u32,
        /// The owner (obstacle, goal, …).
        element: String,
        /// Its id, if it has one.
        id: Option<i64>,
        /// The tag found.
        shape: String,
    },
    /// A `<shape>` with nothing in it.
    #[error("{file}:{line}: {}: <shape> holds no rectangle, circle or polygon", who(element, *id))]
    EmptyShape {
        /// Source name.
        file: String,
        /// Line of the `<shape>`.
        line: u32,
        /// The owner.
        element: String,
        /// Its id, if it has one.
        id: Option<i64>,
    },
    /// Trajectory times are not strictly increasing.
    #[error(
        "{file}:{line}: {}: time step {time} does not come after {previous}; trajectory times must increase",
        who(element, *id)
    )]
    TimeNotIncreasing {
        /// Source name.
        file: String,
        /// Line of the offending state.
        line: u32,
        /// The obstacle.
        element: String,
        /// Its id.
        id: Option<i64>,
        /// Time step of the state.
        time: f64,
        /// Time step of the state before it.
        previous: f64,
    },
    /// A trajectory's first state has the initial state's time but
    /// describes another state.
    #[error(
        "{file}:{line}: {}: the trajectory state at time {time} repeats the time of the initialState (line {initial_line}) but its {field} {value} contradicts the initialState's {initial}",
        who(element, *id)
    )]
    ContradictingRepeat {
        /// Source name.
        file: String,
        /// Line of the trajectory state.
        line: u32,
        /// The obstacle.
        element: String,
        /// Its id.
        id: Option<i64>,
        /// The shared time value, as written.
        time: f64,
        /// Line of the initial state.
        initial_line: u32,
        /// The value that differs (`position`, `orientation`, `velocity`).
        field: String,
        /// The trajectory state's value.
        value: String,
        /// The initial state's value.
        initial: String,
    },
    /// The planning problem's initial position lies off the road: farther
    /// than half a lane width from every lanelet.
    #[error(
        "{file}:{line}: planningProblem {problem}: the initial position ({x}, {y}) is {distance:.2} m from the nearest lanelet ({lanelet}), more than half its width ({half_width:.2} m); the start must lie on the road"
    )]
    StartOffRoad {
        /// Source name.
        file: String,
        /// Line of the initial state.
        line: u32,
        /// The planning problem's id.
        problem: i64,
        /// Initial x, m.
        x: f64,
        /// Initial y, m.
        y: f64,
        /// Distance to the nearest lanelet's outline, m.
        distance: f64,
        /// Id of the nearest lanelet.
        lanelet: i64,
        /// Half its width there, m.
        half_width: f64,
    },
    /// A reference to a lanelet or traffic sign that does not exist.
    #[error("{file}:{line}: {}: <{child}> refers to unknown {target} {reference}", who(element, *id))]
    UnknownReference {
        /// Source name.
        file: String,
        /// Line of the referring element.
        line: u32,
        /// The element holding the reference.
        element: String,
        /// Its id, if it has one.
        id: Option<i64>,
        /// The referring tag (`successor`, `lanelet`, `trafficSignRef`, …).
        child: String,
        /// What kind of thing is referred to (`lanelet`, `traffic sign`).
        target: &'static str,
        /// The id referred to.
        reference: i64,
    },
    /// Two elements of one kind share an id.
    #[error("{file}:{line}: {element} {id} is defined twice (first at line {first_line})")]
    DuplicateId {
        /// Source name.
        file: String,
        /// Line of the second definition.
        line: u32,
        /// The kind of element.
        element: String,
        /// The id.
        id: i64,
        /// Line of the first definition.
        first_line: u32,
    },
    /// The scenario has no `<planningProblem>`.
    #[error(
        "{file}:{line}: commonRoad: no <planningProblem>; a scenario needs one to define start and goal"
    )]
    MissingPlanningProblem {
        /// Source name.
        file: String,
        /// Line of the root element.
        line: u32,
    },
    /// The scenario has no lanelets, so there is no road to follow.
    #[error("{file}:{line}: commonRoad: no <lanelet>; a reference path needs a road")]
    NoLanelets {
        /// Source name.
        file: String,
        /// Line of the root element.
        line: u32,
    },
    /// No route through the lanelet graph reaches a goal lanelet.
    #[error("{file}: no route from lanelet(s) {from:?} to goal lanelet(s) {to:?}")]
    NoRoute {
        /// Source name.
        file: String,
        /// Start candidates.
        from: Vec<i64>,
        /// Goal lanelets.
        to: Vec<i64>,
    },
    /// The reference path could not be built.
    #[error("{file}: reference path: {cause}")]
    Path {
        /// Source name.
        file: String,
        /// The geometry crate's error.
        cause: amble_path::Error,
    },
    /// The reference path would be unreasonably long (a typo in a
    /// coordinate, most likely).
    #[error("{file}: reference path would be {length:.0} m long, more than the {max:.0} m allowed")]
    PathTooLong {
        /// Source name.
        file: String,
        /// Polyline length, m.
        length: f64,
        /// The limit, m.
        max: f64,
    },
    /// No corridor sample could be found (the path lies outside every
    /// route lanelet).
    #[error(
        "{file}: corridor: none of {samples} normals along the path crosses the route's bounds"
    )]
    CorridorUnbuildable {
        /// Source name.
        file: String,
        /// Samples tried.
        samples: usize,
    },
    /// The corridor samples were refused by `amble-world`.
    #[error("{file}: corridor: {cause}")]
    Corridor {
        /// Source name.
        file: String,
        /// The world crate's error.
        cause: amble_world::CorridorError,
    },
    /// A walkway file is not valid TOML or does not match the format
    /// (unknown field, wrong type, missing field).
    #[error("{file}:{line}:{column}: {message}")]
    Toml {
        /// Source name.
        file: String,
        /// Line, 1-based (0 if the parser gave no position).
        line: u32,
        /// Column, 1-based (0 if unknown).
        column: u32,
        /// The parser's message.
        message: String,
    },
    /// A walkway field has a value outside its range.
    #[error("{file}:{line}:{column}: `{field}` = {value}: {expected}")]
    InvalidField {
        /// Source name.
        file: String,
        /// Line, 1-based.
        line: u32,
        /// Column, 1-based.
        column: u32,
        /// Dotted field path (`path.width`, `surface[1].beta`).
        field: String,
        /// The value as written.
        value: String,
        /// What it must be.
        expected: String,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;

//! The one error type of the crate.
//!
//! Every variant carries what a user needs to find and fix the input: the
//! route id, the index of the waypoint or element, the field and the value.
//! The `Display` text is the message the CLI and the Python bindings show.

use std::fmt;
use std::path::PathBuf;

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Which of the two loss-map axes a lookup left.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    Speed,
    Curvature,
}

/// What an error is about, displayed as `route "r17"` or `link "L3"`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RouteId {
    /// "route" or "link".
    pub kind: &'static str,
    pub id: String,
}

impl RouteId {
    pub fn route(id: impl Into<String>) -> RouteId {
        RouteId {
            kind: "route",
            id: id.into(),
        }
    }

    pub fn link(id: impl Into<String>) -> RouteId {
        RouteId {
            kind: "link",
            id: id.into(),
        }
    }
}

impl fmt::Display for RouteId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {:?}", self.kind, self.id)
    }
}

impl From<&str> for RouteId {
    fn from(s: &str) -> Self {
        RouteId::route(s)
    }
}

impl From<String> for RouteId {
    fn from(s: String) -> Self {
        RouteId::route(s)
    }
}

/// `x` with at most `decimals` decimals and no trailing zeros: 2.1, 34.25, 3.
pub(crate) fn num(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

fn at_index(index: Option<usize>) -> String {
    index.map_or_else(String::new, |i| format!(" (#{i})"))
}

/// Everything that can go wrong in prt-core: a [`ErrorKind`] behind one
/// pointer, so that a `Result` stays two words wide on the hot paths and in
/// the batch's `(id, Error)` values.
#[derive(Clone, PartialEq)]
pub struct Error(Box<ErrorKind>);

impl Error {
    /// What went wrong, with its data.
    pub fn kind(&self) -> &ErrorKind {
        &self.0
    }

    /// The kind by value, to take its data apart.
    pub fn into_kind(self) -> ErrorKind {
        *self.0
    }
}

impl From<ErrorKind> for Error {
    fn from(kind: ErrorKind) -> Error {
        Error(Box::new(kind))
    }
}

impl fmt::Debug for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for Error {}

/// The kinds of [`Error`], each with the data a user needs to fix the input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    #[error("{route}: {count} waypoint(s) given, at least 2 are needed")]
    TooFewWaypoints { route: RouteId, count: usize },

    #[error("{route}: waypoint {index} has a non-finite coordinate {axis} = {value}")]
    NonFiniteWaypoint {
        route: RouteId,
        index: usize,
        axis: char,
        value: f64,
    },

    #[error(
        "{route}: waypoint {index} ({x}, {y}) is {distance_m:e} m from waypoint {prev} in plan; \
         consecutive waypoints must differ"
    )]
    DuplicateWaypoint {
        route: RouteId,
        index: usize,
        prev: usize,
        x: f64,
        y: f64,
        distance_m: f64,
    },

    #[error(
        "{route}: waypoint {index} has {found} coordinates, expected {expected} like waypoint 0"
    )]
    WaypointDimension {
        route: RouteId,
        index: usize,
        found: usize,
        expected: usize,
    },

    #[error("{route}{}: {reason}", at_index(*index))]
    InvalidRoute {
        route: RouteId,
        index: Option<usize>,
        reason: String,
    },

    #[error("network: {reason}")]
    InvalidNetwork { reason: String },

    #[error("{source_name}: {reason}")]
    InvalidInput { source_name: String, reason: String },

    #[error(
        "{route}: link {from_link:?} ends {} m and {}° away from where link {to_link:?} begins \
         (at most 0.05 m and 3°)",
        num(*gap_m, 3), num(*kink_deg, 2)
    )]
    LinkJoint {
        route: RouteId,
        from_link: String,
        to_link: String,
        gap_m: f64,
        kink_deg: f64,
    },

    #[error("{route}: {count} waypoints given, at most {max} are accepted")]
    TooManyWaypoints {
        route: RouteId,
        count: usize,
        max: usize,
    },

    #[error("{route}: waypoint {index} has {axis} = {value:e} m, beyond the ±{max_m:e} m accepted")]
    WaypointTooFar {
        route: RouteId,
        index: usize,
        axis: char,
        value: f64,
        max_m: f64,
    },

    #[error("{route}: the curvature is not finite at s = {} m (the centerline turns back on itself)", num(*s_m, 2))]
    NonFiniteCurvature { route: RouteId, s_m: f64 },

    #[error(
        "{route}: the spline through waypoints {index} and {} turns back on itself \
         (a cusp: its plan speed falls to {} of the chord); spread or drop waypoints",
        index + 1, num(*ratio, 4)
    )]
    WaypointCusp {
        route: RouteId,
        index: usize,
        ratio: f64,
    },

    #[error("{route}: length {} m is not finite or above the {} km accepted", num(*length_m, 1), max_length_m / 1000.0)]
    RouteTooLong {
        route: RouteId,
        length_m: f64,
        max_length_m: f64,
    },

    #[error(
        "{route}: {field} = {value} is not finite: the input's numbers are too large to evaluate"
    )]
    NonFiniteResult {
        route: RouteId,
        field: &'static str,
        value: f64,
    },

    #[error("step_m = {value} must be finite and positive")]
    InvalidSettingsStep { value: f64 },

    #[error(
        "the evaluation of this route panicked (a bug: please report it with the route): {message}"
    )]
    Panicked { message: String },

    #[error("the evaluation was cancelled before this route ran")]
    Cancelled,

    #[error("{route}: no elements given")]
    NoElements { route: RouteId },

    #[error("{route}: element {index} ({kind}): {field} = {value} {reason}")]
    InvalidElement {
        route: RouteId,
        index: usize,
        kind: &'static str,
        field: &'static str,
        value: f64,
        reason: &'static str,
    },

    #[error("{route}: step_m = {step_m} {reason} (route length {length_m:.3} m)")]
    InvalidStep {
        route: RouteId,
        step_m: f64,
        length_m: f64,
        reason: &'static str,
    },

    #[error("{route}: max_speed_mps = {value} must be finite and positive")]
    InvalidRouteSpeed { route: RouteId, value: f64 },

    #[error("limits: {field} = {value} must be finite and positive")]
    InvalidLimit { field: &'static str, value: f64 },

    #[error("vehicle: {field} = {value} {reason}")]
    InvalidVehicle {
        field: &'static str,
        value: f64,
        reason: &'static str,
    },

    #[error("speed_mps = {value} must not be negative")]
    InvalidStateSpeed { value: f64 },

    #[error("{field} = {value} must be finite")]
    InvalidParameter { field: &'static str, value: f64 },

    #[error(
        "{route}: radius {} m at s = {} m is below the loss map's smallest radius {min_radius_m} m",
        num(*radius_m, 3), num(*s_m, 1)
    )]
    CurvatureOutsideLossMap {
        route: RouteId,
        s_m: f64,
        radius_m: f64,
        min_radius_m: f64,
    },

    #[error(
        "{route}: speed {} m/s at s = {} m is above the loss map's largest speed {max_speed_mps} m/s",
        num(*speed_mps, 3), num(*s_m, 1)
    )]
    SpeedOutsideLossMap {
        route: RouteId,
        s_m: f64,
        speed_mps: f64,
        max_speed_mps: f64,
    },

    #[error("{field} = {value} is outside the loss map, whose {bound}")]
    StateOutsideLossMap {
        field: &'static str,
        value: f64,
        bound: String,
    },

    #[error("{route}: speed {speed_mps} m/s at s = {s_m:.1} m is negative or not finite")]
    InvalidSpeed {
        route: RouteId,
        s_m: f64,
        speed_mps: f64,
    },

    #[error("loss map {source_name}: line {line}, column {column}: {value:?} {reason}")]
    LossMapFormat {
        source_name: String,
        line: u64,
        column: usize,
        value: String,
        reason: String,
    },

    #[error("loss map {source_name}: {reason}")]
    LossMapShape { source_name: String, reason: String },

    #[error("cannot read {path}: {reason}")]
    Io { path: PathBuf, reason: String },

    #[error("unknown {kind} preset {name:?}; known: {known}")]
    UnknownPreset {
        kind: &'static str,
        name: String,
        known: &'static str,
    },

    #[error("{route}: speed trace: {reason}")]
    InvalidTrace { route: RouteId, reason: String },

    #[error(
        "{route}: the vehicle stands still between s = {s0_m:.2} m and s = {s1_m:.2} m, so it never arrives"
    )]
    Standstill {
        route: RouteId,
        s0_m: f64,
        s1_m: f64,
    },
}

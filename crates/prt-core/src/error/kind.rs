//! The kinds of [`Error`] and their messages.
//!
//! Numbers in messages go through one formatter, [`Num`]: the shortest
//! digits that read back as the same `f64` (never more than 17 significant
//! ones), in exponent form (`1e308`, `2.5e-12`) when the magnitude is very
//! large or very small. Where a message sets a value beside the bound it
//! broke ("above the largest speed 15 m/s"), [`num_vs`] prints the value
//! with as many digits as it takes to differ from the bound
//! (`15.0000001`), and no more than its usual rounding otherwise.

use std::fmt;
use std::path::PathBuf;

use super::{Axis, Error, GradeAt, IdKind, IoCause, LinkEnd, RouteId};

/// A number for a message: Rust's shortest round-trip digits, positional
/// for 1e-5 <= |x| < 1e16 (and for 0), exponent form otherwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x = self.0;
        if x == 0.0 || !x.is_finite() || (1e-5..1e16).contains(&x.abs()) {
            write!(f, "{x}")
        } else {
            write!(f, "{x:e}")
        }
    }
}

/// What bounds the loss map on `axis` where a state's `value` left it.
fn loss_map_bound(axis: Axis, value: f64, bound: f64) -> String {
    match axis {
        Axis::Speed if value < 0.0 => "smallest speed is 0 m/s".to_owned(),
        Axis::Speed => format!("largest speed is {} m/s", Num(bound)),
        Axis::Curvature => format!(
            "largest curvature is {} 1/m (radius {} m)",
            Num(bound),
            Num(1.0 / bound)
        ),
    }
}

/// `x` with at most `decimals` decimals and no trailing zeros: 2.1, 34.25,
/// 3; [`Num`]'s exponent form beyond 1e16.
pub(crate) fn num(x: f64, decimals: usize) -> String {
    if !(x.abs() < 1e16) {
        return Num(x).to_string();
    }
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_owned()
    } else {
        s
    }
}

/// `x` with exactly `decimals` decimals (3.000); [`Num`]'s exponent form beyond 1e16.
fn fixed(x: f64, decimals: usize) -> String {
    if !(x.abs() < 1e16) {
        return Num(x).to_string();
    }
    format!("{x:.decimals$}")
}

/// `value` rounded as [`num`] with `decimals`, or with more decimals where
/// that rounding would land on `bound` or past it (15.0000001 beside 15,
/// not 15): as printed, it compares with the bound as it does.
pub(crate) fn num_vs(value: f64, decimals: usize, bound: f64) -> String {
    digits_vs(value, decimals, bound, num)
}

/// [`num_vs`] for [`fixed`].
fn fixed_vs(value: f64, decimals: usize, bound: f64) -> String {
    digits_vs(value, decimals, bound, fixed)
}

fn digits_vs(
    value: f64,
    decimals: usize,
    bound: f64,
    print: impl Fn(f64, usize) -> String,
) -> String {
    let side = value.partial_cmp(&bound);
    for d in decimals..=17 {
        let text = print(value, d);
        if text.parse::<f64>().ok().and_then(|p| p.partial_cmp(&bound)) == side {
            return text;
        }
    }
    Num(value).to_string()
}

fn at_index(index: Option<usize>) -> String {
    index.map_or_else(String::new, |i| format!(" (#{i})"))
}

/// serde_json's position suffix, as its own messages end: none when the
/// value was not read from text (line 0).
fn json_at(line: usize, column: usize) -> String {
    if line == 0 {
        String::new()
    } else {
        format!(" at line {line} column {column}")
    }
}

/// What a missing element key takes.
fn needs_hint(field: &str) -> &'static str {
    if field == "direction" {
        " (\"left\" or \"right\")"
    } else {
        ""
    }
}

/// The keys an element type has, after a key it does not.
fn foreign_hint(kind: &str, field: &str, accepted: &[&str]) -> String {
    if kind == "clothoid" && field == "radius_m" {
        " (use start_radius_m and end_radius_m)".to_owned()
    } else {
        format!(" (a {kind} has {})", accepted.join(", "))
    }
}

/// Where a link's geometry begins or ends, beside its node.
fn off_node(
    end: LinkEnd,
    node: &str,
    geometry_at: &[f64; 3],
    node_at: &[f64; 3],
    gap_m: f64,
) -> String {
    let [x, y, z] = node_at.map(Num);
    let gap = fixed_vs(gap_m, 3, crate::geometry::JOINT_GAP_TOLERANCE_M);
    match end {
        // a start off its node is a waypoint as given: printed as given
        LinkEnd::From => format!(
            "its geometry starts at ({}, {}, {}), {gap} m from its {end} {node:?} at ({x}, {y}, {z})",
            Num(geometry_at[0]),
            Num(geometry_at[1]),
            Num(geometry_at[2])
        ),
        LinkEnd::To => format!(
            "its geometry ends at ({}, {}, {}), {gap} m from its {end} {node:?} at ({x}, {y}, {z})",
            fixed(geometry_at[0], 3),
            fixed(geometry_at[1], 3),
            fixed(geometry_at[2], 3)
        ),
    }
}

/// A joint's gap or kink beside its tolerance: with the digits to differ
/// from it where it is beyond.
fn joint_num(value: f64, decimals: usize, tolerance: f64) -> String {
    if value > tolerance {
        num_vs(value, decimals, tolerance)
    } else {
        num(value, decimals)
    }
}

/// `" in <path>"` after a duplicate key, where the object is not the route itself.
fn in_path(at: &str) -> String {
    if at.is_empty() {
        String::new()
    } else {
        format!(" in {at}")
    }
}

/// `"line N: "` before a JSON Lines route's message.
fn line_prefix(line: Option<usize>) -> String {
    line.map_or_else(String::new, |l| format!("line {l}: "))
}

/// The broken links a path search reached, each after "; unusable: ".
fn unusable_list(links: &[Error]) -> String {
    links.iter().map(|e| format!("; unusable: {e}")).collect()
}

/// The kinds of [`Error`], each with the data a user needs to fix the input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    #[error("{route}: {count} waypoint(s) given, at least 2 are needed")]
    TooFewWaypoints { route: RouteId, count: usize },

    #[error("{route}: waypoint {index} has a non-finite coordinate {axis} = {}", Num(*value))]
    NonFiniteWaypoint {
        route: RouteId,
        index: usize,
        axis: char,
        value: f64,
    },

    #[error(
        "{route}: waypoint {index} ({}, {}) is {distance_m:e} m from waypoint {prev} in plan; \
         consecutive waypoints must differ",
        Num(*x), Num(*y)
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

    #[error("{route}: a link cannot be a chain of links")]
    ChainInLink { route: RouteId },

    // The input as a whole. `index` in the variants below is the route's
    // place in the input (absent for a link), `element` the element's
    // place in its route.
    #[error("{source_name}: is empty")]
    EmptyInput { source_name: String },

    #[error(
        "{source_name}: must hold one JSON object {{...}} (for one route per line, name the file .jsonl)"
    )]
    InputNotObject { source_name: String },

    /// A JSON input that is GeoJSON: read as such only by its name, so
    /// that a file's reading never depends on a guess at its content.
    #[error(
        "{source_name}: is GeoJSON (a FeatureCollection): name the file .geojson to read its LineStrings as routes, with the settings from --config"
    )]
    GeoJsonNamedJson { source_name: String },

    /// A `.geojson` input whose top level is not a FeatureCollection
    /// (`found`: its `"type"`, if it has one).
    #[error("{source_name}: a GeoJSON input must be a FeatureCollection, found {}",
        found.as_ref().map_or_else(|| "no \"type\"".to_owned(), |t| format!("type {t:?}")))]
    NotFeatureCollection {
        source_name: String,
        found: Option<String>,
    },

    /// A GeoJSON feature that is no route (see [`crate::input::GeoJsonFault`]).
    #[error("{route} (#{index}): GeoJSON feature {index}: {fault}")]
    GeoJsonFeature {
        route: RouteId,
        index: usize,
        fault: crate::input::GeoJsonFault,
    },

    /// The input is not JSON, or not of the input's form: `message` is
    /// serde_json's, its position apart (`line` 0 when it has none).
    #[error("{source_name}: {message}{}", json_at(*line, *column))]
    InvalidJson {
        source_name: String,
        line: usize,
        column: usize,
        message: String,
    },

    /// A route whose text is not a JSON value serde_json can hold (its
    /// nesting meets the recursion limit, a number is beyond f64): that
    /// route's error, with serde_json's message at a position in the
    /// route's own text. `route` is its id if that can be read, else `#index`.
    #[error(
        "{route} (#{index}): {message}{} (in routes[{index}]'s own text)",
        json_at(*line, *column)
    )]
    InvalidRouteText {
        route: RouteId,
        index: usize,
        line: usize,
        column: usize,
        message: String,
    },

    /// A key given twice in one object of a route (or of a JSON Lines
    /// line, whose number is `line`): `at` is the object's path in the
    /// route (`elements[2]`), empty for the route object itself. `route` is
    /// its id if that can be read (not when `id` is the key twice), else `#index`.
    #[error(
        "{route} (#{index}): {}duplicate key {key:?}{}: each key may be given once",
        line_prefix(*line), in_path(at)
    )]
    DuplicateKey {
        route: RouteId,
        index: usize,
        line: Option<usize>,
        key: String,
        at: String,
    },

    #[error("{source_name}: needs \"routes\", or a network with \"links\"")]
    NoRoutes { source_name: String },

    #[error("{path}: a config file holds settings and a network, not routes")]
    RoutesInConfig { path: PathBuf },

    // One route's JSON
    /// A route object not of the route's form: serde_json's message.
    #[error("{route} (#{index}): {message}")]
    InvalidRouteJson {
        route: RouteId,
        index: usize,
        message: String,
    },

    /// An element object not of its type's form: serde_json's message.
    #[error("{route}{}: element {element}: {message}", at_index(*index))]
    InvalidElementJson {
        route: RouteId,
        index: Option<usize>,
        element: usize,
        message: String,
    },

    #[error(
        "{route}{}: element {element}: unknown type {found:?}; expected \"line\", \"arc\" or \"clothoid\"",
        at_index(*index)
    )]
    UnknownElementType {
        route: RouteId,
        index: Option<usize>,
        element: usize,
        found: String,
    },

    /// A key of another element type (`accepted` are this type's keys).
    #[error(
        "{route}{}: element {element}: {kind} has no field {field}{}",
        at_index(*index), foreign_hint(kind, field, accepted)
    )]
    ForeignElementField {
        route: RouteId,
        index: Option<usize>,
        element: usize,
        kind: &'static str,
        field: &'static str,
        accepted: &'static [&'static str],
    },

    #[error(
        "{route}{}: element {element}: {kind} needs {field}{}",
        at_index(*index), needs_hint(field)
    )]
    MissingElementField {
        route: RouteId,
        index: Option<usize>,
        element: usize,
        kind: &'static str,
        field: &'static str,
    },

    #[error(
        "{route}{}: element {element}: clothoid needs start_radius_m or end_radius_m (null means straight)",
        at_index(*index)
    )]
    ClothoidWithoutRadius {
        route: RouteId,
        index: Option<usize>,
        element: usize,
    },

    #[error("{route}{}: has both waypoints and elements; give one", at_index(*index))]
    WaypointsAndElements {
        route: RouteId,
        index: Option<usize>,
    },

    #[error("{route}{}: needs waypoints or elements", at_index(*index))]
    NoGeometry {
        route: RouteId,
        index: Option<usize>,
    },

    #[error("{route}{}: start goes with elements, not waypoints", at_index(*index))]
    StartWithWaypoints {
        route: RouteId,
        index: Option<usize>,
    },

    #[error("link {link:?}: a link's elements start at its from-node; give only start.heading_deg")]
    StartOnLink { link: String },

    // JSON Lines: a line that is not a route is that route's error, under
    // the id "#index"
    #[error("{route} (#{index}): line {line} is longer than {} MiB", max_bytes >> 20)]
    LineTooLong {
        route: RouteId,
        index: usize,
        line: usize,
        max_bytes: u64,
    },

    #[error("{route} (#{index}): line {line}: not UTF-8 text ({utf8_error})")]
    LineNotUtf8 {
        route: RouteId,
        index: usize,
        line: usize,
        utf8_error: std::str::Utf8Error,
    },

    #[error("{route} (#{index}): line {line}: not a JSON object")]
    LineNotObject {
        route: RouteId,
        index: usize,
        line: usize,
    },

    /// A line that is not JSON: serde_json's message, at a column of the line.
    #[error("{route} (#{index}): line {line}: {message} at column {column}")]
    InvalidLineJson {
        route: RouteId,
        index: usize,
        line: usize,
        column: usize,
        message: String,
    },

    #[error("cannot read {path}: line {line}: {cause}")]
    ReadLine {
        path: PathBuf,
        line: usize,
        cause: IoCause,
    },

    // The network as a whole: it cannot be built
    #[error("network: node {node:?} (#{index}): {field} = {} must be finite", Num(*value))]
    NonFiniteNode {
        node: String,
        index: usize,
        field: &'static str,
        value: f64,
    },

    #[error("network: {kind} id {id:?} is used twice")]
    DuplicateId { kind: IdKind, id: String },

    #[error("network: station_pairs = {found:?}: expected \"all\" or a list of [from, to] pairs")]
    UnknownStationPairs { found: String },

    // One link: it is kept with its error, which the routes over it give
    #[error("link {link:?}: {end} {node:?} is not in \"nodes\"")]
    UnknownNode {
        link: String,
        end: LinkEnd,
        node: String,
    },

    /// The link's geometry begins (`From`) or ends (`To`) more than
    /// `JOINT_GAP_TOLERANCE_M` from its node.
    #[error("link {link:?}: {}", off_node(*end, node, geometry_at, node_at, *gap_m))]
    LinkOffNode {
        link: String,
        end: LinkEnd,
        node: String,
        geometry_at: [f64; 3],
        node_at: [f64; 3],
        gap_m: f64,
    },

    // One route over the network
    #[error("{route}{}: has links and its own geometry; give one", at_index(*index))]
    LinksAndGeometry {
        route: RouteId,
        index: Option<usize>,
    },

    #[error("{route}{}: follows links, but the input has no \"links\"", at_index(*index))]
    NoNetwork {
        route: RouteId,
        index: Option<usize>,
    },

    #[error("{route}{}: links is empty", at_index(*index))]
    NoLinks {
        route: RouteId,
        index: Option<usize>,
    },

    #[error("{route}{}: link {link:?} is not in \"links\"", at_index(*index))]
    UnknownLink {
        route: RouteId,
        index: Option<usize>,
        link: String,
    },

    /// The route takes a link that cannot be driven, for `link_error`.
    #[error("{route}{}: {link_error}", at_index(*index))]
    BrokenLink {
        route: RouteId,
        index: Option<usize>,
        link: String,
        link_error: Error,
    },

    #[error(
        "{route}{}: link {from_link:?} ends at node {end_node:?}, but the next link {to_link:?} starts at node {start_node:?}",
        at_index(*index)
    )]
    LinksNotJoined {
        route: RouteId,
        index: Option<usize>,
        from_link: String,
        end_node: String,
        to_link: String,
        start_node: String,
    },

    #[error("{route}{}: station {station:?} is not in \"stations\"", at_index(*index))]
    UnknownStation {
        route: RouteId,
        index: Option<usize>,
        station: String,
    },

    #[error(
        "{route}{}: station {station:?} is at node {node:?}, which is not in \"nodes\"",
        at_index(*index)
    )]
    StationAtUnknownNode {
        route: RouteId,
        index: Option<usize>,
        station: String,
        node: String,
    },

    #[error(
        "{route}{}: stations {from_station:?} and {to_station:?} are at the same node {node:?}",
        at_index(*index)
    )]
    SameNode {
        route: RouteId,
        index: Option<usize>,
        from_station: String,
        to_station: String,
        node: String,
    },

    /// No path between the stations' nodes; `unusable` are the broken links
    /// (their errors) leaving a node the search reached, by link id.
    #[error(
        "{route}{}: no path along the one-way links from station {from_station:?} (node {from_node:?}) \
         to station {to_station:?} (node {to_node:?}){}",
        at_index(*index), unusable_list(unusable)
    )]
    NoPath {
        route: RouteId,
        index: Option<usize>,
        from_station: String,
        from_node: String,
        to_station: String,
        to_node: String,
        unusable: Vec<Error>,
    },

    #[error(
        "{route}: link {from_link:?} ends {} m and {}° away from where link {to_link:?} begins \
         (at most {} m and {}°)",
        joint_num(*gap_m, 3, crate::geometry::JOINT_GAP_TOLERANCE_M),
        joint_num(*kink_deg, 2, crate::geometry::JOINT_KINK_TOLERANCE_DEG),
        Num(crate::geometry::JOINT_GAP_TOLERANCE_M),
        Num(crate::geometry::JOINT_KINK_TOLERANCE_DEG)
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

    #[error(
        "{route}: length {} m is not finite or above the {} km accepted",
        num_vs(*length_m, 1, *max_length_m), Num(max_length_m / 1000.0)
    )]
    RouteTooLong {
        route: RouteId,
        length_m: f64,
        max_length_m: f64,
    },

    #[error(
        "{route}: {field} = {} is not finite: the input's numbers are too large to evaluate",
        Num(*value)
    )]
    NonFiniteResult {
        route: RouteId,
        field: &'static str,
        value: f64,
    },

    #[error("step_m = {} must be finite and positive", Num(*value))]
    InvalidSettingsStep { value: f64 },

    #[error(
        "the evaluation of this route panicked (a bug: please report it with the route): {message}"
    )]
    Panicked { message: String },

    #[error("the evaluation was cancelled before this route ran")]
    Cancelled,

    /// A read given up on its [`crate::Cancel`] (an interrupt) while the
    /// file's open or read was blocked (a FIFO with no writer).
    #[error("reading {path} was interrupted before it ended")]
    ReadCancelled { path: PathBuf },

    #[error("{route}: no elements given")]
    NoElements { route: RouteId },

    #[error("{route}: element {index} ({kind}): {field} = {} {reason}", Num(*value))]
    InvalidElement {
        route: RouteId,
        index: usize,
        kind: &'static str,
        field: &'static str,
        value: f64,
        reason: &'static str,
    },

    #[error(
        "{route}: step_m = {} {reason} (route length {} m)",
        Num(*step_m), fixed(*length_m, 3)
    )]
    InvalidStep {
        route: RouteId,
        step_m: f64,
        length_m: f64,
        reason: &'static str,
    },

    #[error("{route}: max_speed_mps = {} must be finite and positive", Num(*value))]
    InvalidRouteSpeed { route: RouteId, value: f64 },

    #[error("limits: {field} = {} must be finite and positive", Num(*value))]
    InvalidLimit { field: &'static str, value: f64 },

    /// A [`crate::drive_loop::DriveLoop`] parameter out of its range.
    #[error("drive loop: {field} = {} {reason}", Num(*value))]
    InvalidDriveLoop {
        field: &'static str,
        value: f64,
        reason: &'static str,
    },

    /// The drive loop's time step too long beside the motor's lag: the
    /// run would be exact per step but sample the loop too coarsely.
    #[error(
        "drive loop: dt_s = {} must be at most {} × motor_lag_s = {} s",
        Num(*dt_s), Num(*max_ratio), Num(max_ratio * motor_lag_s)
    )]
    DriveLoopStepTooLong {
        dt_s: f64,
        motor_lag_s: f64,
        max_ratio: f64,
    },

    /// The drive loop's pod did not come to rest at the route's end within
    /// its step budget (a drive too weak for the resistance, or a pod held
    /// at rest short of the end).
    #[error(
        "{route}: drive loop: the pod did not arrive within {steps} steps ({} s); \
         it is at s = {} m of {} m at {} m/s",
        num(*time_s, 2), fixed(*s_m, 3), fixed(*length_m, 3), num(*speed_mps, 3)
    )]
    DriveLoopNoArrival {
        route: RouteId,
        steps: usize,
        time_s: f64,
        s_m: f64,
        speed_mps: f64,
        length_m: f64,
    },
    /// A jerk limit of the comfort driving ([`crate::comfort::Comfort`]).
    #[error("comfort: {field} = {} must be finite and positive", Num(*value))]
    InvalidComfort { field: &'static str, value: f64 },

    #[error("vehicle: {field} = {} {reason}", Num(*value))]
    InvalidVehicle {
        field: &'static str,
        value: f64,
        reason: &'static str,
    },

    /// A field of the `"sizing"` object: `field` is its path (`supply.efficiency`).
    #[error("sizing: {field} = {} {reason}", Num(*value))]
    InvalidSizing {
        field: &'static str,
        value: f64,
        reason: &'static str,
    },

    #[error(
        "sizing: supercapacitor.min_voltage_v = {} must be below max_voltage_v = {}",
        Num(*min_voltage_v), Num(*max_voltage_v)
    )]
    SizingVoltages {
        min_voltage_v: f64,
        max_voltage_v: f64,
    },

    #[error("sizing: fleet.departures[{index}] (route {route:?}): t_s = {} must be finite", Num(*value))]
    InvalidDeparture {
        index: usize,
        route: String,
        value: f64,
    },

    #[error("sizing: fleet.departures[{index}]: route {route:?} is not a route of the batch")]
    UnknownDepartureRoute { index: usize, route: String },

    /// A given supercapacitor that the configured supply cannot keep from
    /// running empty: where it does, and the smallest supply that would do.
    #[error(
        "{route}: the supercapacitor of {} F ({} kJ usable) runs out at t = {} s, s = {} m, \
         on a supply of {} W; this route needs supply.max_power_w of at least {} W \
         or supercapacitor.capacitance_f of at least {} F",
        Num(*capacitance_f), num(*capacity_j / 1e3, 3), num(*t_s, 2), num(*s_m, 1),
        Num(*max_power_w), num(*min_supply_power_w, 0), num(*needed_capacitance_f, 3)
    )]
    SupercapExhausted {
        route: RouteId,
        t_s: f64,
        s_m: f64,
        capacitance_f: f64,
        capacity_j: f64,
        max_power_w: f64,
        min_supply_power_w: f64,
        needed_capacitance_f: f64,
    },

    /// A supply of nothing, and a supercapacitor not full at the stop: it is never recharged.
    #[error(
        "{route}: supply.max_power_w = {} never recharges the supercapacitor's deficit of {} kJ at the stop",
        Num(*max_power_w), num(*deficit_j / 1e3, 3)
    )]
    SupplyNeverRecharges {
        route: RouteId,
        max_power_w: f64,
        deficit_j: f64,
    },

    #[error("speed_mps = {} must not be negative", Num(*value))]
    InvalidStateSpeed { value: f64 },

    /// A vehicle state's value beyond what a PRT vehicle meets: its
    /// magnitude must be at most `max` (`unit` follows it in the message).
    #[error("{field} = {} must be at most {}{unit} in magnitude", Num(*value), Num(*max))]
    ImplausibleState {
        field: &'static str,
        value: f64,
        max: f64,
        unit: &'static str,
    },

    /// A vehicle state's power breakdown that came out infinite or NaN:
    /// `field` is the power (`power_kinetic_w`, ...).
    #[error(
        "{field} = {} is not finite: the vehicle's or the state's numbers are too large to evaluate",
        Num(*value)
    )]
    NonFiniteBreakdown { field: &'static str, value: f64 },

    #[error("{field} = {} must be finite", Num(*value))]
    InvalidParameter { field: &'static str, value: f64 },

    #[error(
        "{route}: radius {} m at s = {} m is below the loss map's smallest radius {} m",
        num_vs(*radius_m, 3, *min_radius_m), num(*s_m, 1), Num(*min_radius_m)
    )]
    CurvatureOutsideLossMap {
        route: RouteId,
        s_m: f64,
        radius_m: f64,
        min_radius_m: f64,
    },

    #[error(
        "{route}: speed {} m/s at s = {} m is above the loss map's largest speed {} m/s",
        num_vs(*speed_mps, 3, *max_speed_mps), num(*s_m, 1), Num(*max_speed_mps)
    )]
    SpeedOutsideLossMap {
        route: RouteId,
        s_m: f64,
        speed_mps: f64,
        max_speed_mps: f64,
    },

    /// A vehicle state (no route) outside the loss map: the axis it left,
    /// its value there and the map's bound on that axis (the largest speed,
    /// m/s, or the largest curvature, 1/m).
    #[error(
        "{} = {} is outside the loss map, whose {}",
        axis.field(), Num(*value), loss_map_bound(*axis, *value, *bound)
    )]
    StateOutsideLossMap { axis: Axis, value: f64, bound: f64 },

    #[error(
        "{route}: speed {} m/s at s = {} m is negative or not finite",
        Num(*speed_mps), fixed(*s_m, 1)
    )]
    InvalidSpeed {
        route: RouteId,
        s_m: f64,
        speed_mps: f64,
    },

    #[error("loss map {source_name}: line {line}, column {column}: {value:?} {problem}")]
    LossMapFormat {
        source_name: String,
        line: u64,
        column: usize,
        value: String,
        problem: crate::loss_map::CellProblem,
    },

    #[error("loss map {source_name}: {problem}")]
    LossMapShape {
        source_name: String,
        problem: crate::loss_map::TableProblem,
    },

    #[error("cannot read {path}: {cause}")]
    Io { path: PathBuf, cause: IoCause },

    #[error("unknown {kind} preset {name:?}; known: {known}")]
    UnknownPreset {
        kind: &'static str,
        name: String,
        known: &'static str,
    },

    #[error(
        "driving: unknown mode {name:?}; the modes are {}",
        crate::driving::Mode::ALL.map(|m| m.name()).join(", ")
    )]
    UnknownDrivingMode { name: String },

    #[error(
        "{route}: has a speed_trace and its own driving mode {mode}, which makes its own \
         profile; drop one, or use the drive_loop mode to follow the trace"
    )]
    TraceBesideMode { route: RouteId, mode: &'static str },

    /// An error of a route's own part that does not know the route (its
    /// `"driving"` object), with the route's name put in front.
    #[error("{route}: {inner}")]
    InRoute { route: RouteId, inner: Error },

    #[error("{route}: speed_trace: {problem}")]
    TraceForm { route: RouteId, problem: String },

    #[error("{route}: speed_trace file {path}: {cause}")]
    TraceFile {
        route: RouteId,
        path: PathBuf,
        cause: IoCause,
    },

    #[error("{route}: speed_trace file {path}, line {line}: {problem}")]
    TraceCsv {
        route: RouteId,
        path: PathBuf,
        line: u64,
        problem: String,
    },

    #[error("{route}: speed trace: {axis} has {axis_values} values, speed_mps has {speed_values}")]
    TraceLength {
        route: RouteId,
        /// "s_m" or "t_s".
        axis: &'static str,
        axis_values: usize,
        speed_values: usize,
    },

    #[error("{route}: speed trace: {points} point(s) given, at least 2 are needed")]
    TraceTooShort { route: RouteId, points: usize },

    #[error("{route}: speed trace: {field}[{index}] = {} is not finite", Num(*value))]
    TraceNonFinite {
        route: RouteId,
        field: &'static str,
        index: usize,
        value: f64,
    },

    #[error(
        "{route}: speed trace: speed_mps[{index}] = {} must be finite and not negative",
        Num(*value)
    )]
    TraceSpeed {
        route: RouteId,
        index: usize,
        value: f64,
    },

    #[error(
        "{route}: speed trace: {field}[{index}] = {} does not increase from {}",
        Num(*value), Num(*previous)
    )]
    TraceNotIncreasing {
        route: RouteId,
        field: &'static str,
        index: usize,
        value: f64,
        previous: f64,
    },

    #[error(
        "{route}: speed trace: it covers {} m, the route is {} m long \
         (at most {} m apart)",
        fixed(*covered_m, 3), fixed(*length_m, 3), fixed(*tolerance_m, 3)
    )]
    TraceDistance {
        route: RouteId,
        covered_m: f64,
        length_m: f64,
        /// [`crate::speed_trace::trace_length_tolerance_m`] of the length.
        tolerance_m: f64,
    },

    #[error(
        "{route}: the profile has {speeds} speeds and {times} times for a track of {samples} samples"
    )]
    ProfileLength {
        route: RouteId,
        speeds: usize,
        times: usize,
        samples: usize,
    },

    #[error(
        "{route}: the profile's time_s[{index}] = {} does not increase from {}",
        Num(*value), Num(*previous)
    )]
    ProfileNotIncreasing {
        route: RouteId,
        index: usize,
        value: f64,
        previous: f64,
    },

    #[error("threads = {threads}: {problem}")]
    ThreadPool {
        threads: usize,
        problem: crate::batch::ThreadPoolProblem,
    },

    #[error("synth: {field} = {} {problem}", Num(*value))]
    InvalidSynthOption {
        field: &'static str,
        value: f64,
        problem: crate::synth::SynthProblem,
    },

    #[error(
        "{route}: the vehicle stands still between s = {} m and s = {} m, so it never arrives",
        fixed(*s0_m, 2), fixed(*s1_m, 2)
    )]
    Standstill {
        route: RouteId,
        s0_m: f64,
        s1_m: f64,
    },

    /// A grade beyond [`crate::geometry::MAX_GRADE_PERMILLE`] either way: an
    /// element's `grade_permille`, or the rise between two waypoints over
    /// their distance in plan.
    #[error(
        "{route}: {at}: grade {} ‰ is steeper than the ±{} ‰ (45°) accepted",
        num_vs(*grade_permille, 3, if *grade_permille < 0.0 { -max_permille } else { *max_permille }),
        Num(*max_permille)
    )]
    GradeTooSteep {
        route: RouteId,
        at: GradeAt,
        grade_permille: f64,
        max_permille: f64,
    },

    // A fleet of pods (crate::fleet).
    /// One pod's step (or its placing) that cannot be applied; no pod was
    /// moved. `step` is the fleet's count of applied steps before it.
    #[error("pod {pod} ({route}), step {step}: {problem}")]
    PodStep {
        pod: usize,
        route: RouteId,
        step: u64,
        problem: crate::fleet::PodProblem,
    },

    #[error("fleet: no route {route:?} among its {routes} route(s)")]
    UnknownFleetRoute { route: String, routes: usize },

    #[error("fleet: route {route:?} is given twice")]
    DuplicateFleetRoute { route: String },

    #[error("fleet: no pod {pod}, it has {pods}")]
    UnknownPod { pod: usize, pods: usize },

    /// An array of the wrong length: an input has one value per pod or one
    /// for all, an output one place per pod.
    #[error("fleet: {field} has {len} values for {pods} pod(s)")]
    FleetColumnLength {
        field: &'static str,
        len: usize,
        pods: usize,
    },
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_exponents_where_huge_or_tiny() {
        for (x, want) in [
            (1e308, "1e308"),
            (-1e300, "-1e300"),
            (2.5e-12, "2.5e-12"),
            (0.0, "0"),
            (0.1, "0.1"),
            (15.0000001, "15.0000001"),
            (1e15, "1000000000000000"),
            (1e16, "1e16"),
            (0.00001, "0.00001"),
            (f64::INFINITY, "inf"),
            (f64::NAN, "NaN"),
        ] {
            assert_eq!(Num(x).to_string(), want);
        }
        // never more than 17 significant digits, and always the same f64 back
        let mut state = 7u64;
        for _ in 0..10_000 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let x = f64::from_bits(state >> 1);
            if !x.is_finite() {
                continue;
            }
            let text = Num(x).to_string();
            assert_eq!(text.parse::<f64>().unwrap(), x, "{text}");
            let digits = text
                .split('e')
                .next()
                .unwrap()
                .chars()
                .filter(char::is_ascii_digit)
                .collect::<String>();
            assert!(digits.trim_start_matches('0').len() <= 17, "{text}");
            assert!(text.len() <= 24, "{text}");
        }
        assert_eq!(num(1e308, 1), "1e308");
        assert_eq!(fixed(1e308, 3), "1e308");
        assert_eq!(fixed(3.0, 3), "3.000");
    }

    #[test]
    fn a_value_beside_its_bound_differs_from_it_as_printed() {
        assert_eq!(num_vs(15.0000001, 3, 15.0), "15.0000001");
        assert_eq!(num_vs(15.4, 3, 15.0), "15.4");
        assert_eq!(num_vs(2.1, 3, 3.0), "2.1");
        assert_eq!(num_vs(2.99999999, 3, 3.0), "2.99999999");
        assert_eq!(num_vs(-1000.0001, 3, -1000.0), "-1000.0001");
        assert_eq!(num_vs(1e6, 1, 1e6 - 1.0), "1000000");
        // the next f64 above 15: all its digits
        let next = f64::from_bits(15f64.to_bits() + 1);
        assert_eq!(num_vs(next, 3, 15.0), Num(next).to_string());
        assert_eq!(fixed_vs(0.0500001, 3, 0.05), "0.0500001");
        assert_eq!(fixed_vs(3.0, 3, 0.05), "3.000");
    }
}

//! The kinds of [`Error`] and their messages.

use std::path::PathBuf;

use super::{Axis, Error, IdKind, IoCause, LinkEnd, RouteId};

/// What bounds the loss map on `axis` where a state's `value` left it.
fn loss_map_bound(axis: Axis, value: f64, bound: f64) -> String {
    match axis {
        Axis::Speed if value < 0.0 => "smallest speed is 0 m/s".to_owned(),
        Axis::Speed => format!("largest speed is {bound} m/s"),
        Axis::Curvature => format!(
            "largest curvature is {bound} 1/m (radius {} m)",
            1.0 / bound
        ),
    }
}

/// `x` with at most `decimals` decimals and no trailing zeros: 2.1, 34.25, 3.
fn num(x: f64, decimals: usize) -> String {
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
    let [x, y, z] = *node_at;
    match end {
        // a start off its node is a waypoint as given: printed as given
        LinkEnd::From => format!(
            "its geometry starts at ({}, {}, {}), {gap_m:.3} m from its {end} {node:?} at ({x}, {y}, {z})",
            geometry_at[0], geometry_at[1], geometry_at[2]
        ),
        LinkEnd::To => format!(
            "its geometry ends at ({:.3}, {:.3}, {:.3}), {gap_m:.3} m from its {end} {node:?} at ({x}, {y}, {z})",
            geometry_at[0], geometry_at[1], geometry_at[2]
        ),
    }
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

    /// The input is not JSON, or not of the input's form: `message` is
    /// serde_json's, its position apart (`line` 0 when it has none).
    #[error("{source_name}: {message}{}", json_at(*line, *column))]
    InvalidJson {
        source_name: String,
        line: usize,
        column: usize,
        message: String,
    },

    /// A route's text that serde_json reads whole but not on its own (its
    /// nesting meets the recursion limit): serde_json's message, at a
    /// position in that route's text.
    #[error(
        "{source_name}: routes[{index}]: {message}{} (of that route's text)",
        json_at(*line, *column)
    )]
    InvalidRouteText {
        source_name: String,
        index: usize,
        line: usize,
        column: usize,
        message: String,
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
    #[error("network: node {node:?} (#{index}): {field} = {value} must be finite")]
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

    /// A vehicle state (no route) outside the loss map: the axis it left,
    /// its value there and the map's bound on that axis (the largest speed,
    /// m/s, or the largest curvature, 1/m).
    #[error(
        "{} = {value} is outside the loss map, whose {}",
        axis.field(), loss_map_bound(*axis, *value, *bound)
    )]
    StateOutsideLossMap { axis: Axis, value: f64, bound: f64 },

    #[error("{route}: speed {speed_mps} m/s at s = {s_m:.1} m is negative or not finite")]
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

    #[error("{route}: speed trace: {field}[{index}] = {value} is not finite")]
    TraceNonFinite {
        route: RouteId,
        field: &'static str,
        index: usize,
        value: f64,
    },

    #[error("{route}: speed trace: speed_mps[{index}] = {value} must be finite and not negative")]
    TraceSpeed {
        route: RouteId,
        index: usize,
        value: f64,
    },

    #[error("{route}: speed trace: {field}[{index}] = {value} does not increase from {previous}")]
    TraceNotIncreasing {
        route: RouteId,
        field: &'static str,
        index: usize,
        value: f64,
        previous: f64,
    },

    #[error(
        "{route}: speed trace: it covers {covered_m:.3} m, the route is {length_m:.3} m long \
         (at most {} % apart)",
        tolerance * 100.0
    )]
    TraceDistance {
        route: RouteId,
        covered_m: f64,
        length_m: f64,
        /// Relative: 0.01 is 1 %.
        tolerance: f64,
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

    #[error("{route}: the profile's time_s[{index}] = {value} does not increase from {previous}")]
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

    #[error("synth: {field} = {value} {problem}")]
    InvalidSynthOption {
        field: &'static str,
        value: f64,
        problem: crate::synth::SynthProblem,
    },

    #[error(
        "{route}: the vehicle stands still between s = {s0_m:.2} m and s = {s1_m:.2} m, so it never arrives"
    )]
    Standstill {
        route: RouteId,
        s0_m: f64,
        s1_m: f64,
    },
}

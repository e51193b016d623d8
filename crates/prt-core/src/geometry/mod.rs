//! The track centerline: alignment elements and waypoint splines, sampled
//! along arc length into a [`Track`].
//!
//! Conventions:
//! - `s` is the horizontal arc length (chainage), as in railway alignment
//!   design; elevation `z` and grade `i = dz/ds` ride on it. For the grades
//!   of a guideway (a few per cent) the 3-D length differs by less than
//!   0.2 % (1 − cos(atan 0.06)).
//! - Heading is measured from the +x axis, counter-clockwise, in radians, and
//!   is continuous (unwrapped) along the route.
//! - Curvature is signed: positive turning left (counter-clockwise), negative
//!   turning right.
//!
//! Where each part lives:
//! - `element`: the alignment elements as given (line, arc, clothoid);
//! - `route`: a route's geometry, its preparation, and the joints of a
//!   chain of links;
//! - `track`: the sampled columns;
//! - `sampler`: the sampling grid over a route's parts, and the joints the
//!   speed limit must see;
//! - `alignment`: elements prepared and evaluated;
//! - `spline`: the waypoint spline, its tridiagonal solve, and the walk to
//!   given arc lengths (with its mathematics).

mod alignment;
mod element;
mod route;
mod sampler;
mod spline;
mod track;

pub use element::{Direction, Element, ElementKind};
pub use route::{
    Geometry, JOINT_GAP_TOLERANCE_M, JOINT_KINK_TOLERANCE_DEG, Link, LinkStretch, Pose, Route,
    SpeedZone, link_ends,
};
pub(crate) use sampler::Sampled;
pub use track::{Spacing, Track};

/// The largest waypoint coordinate accepted, m (a tenth of the way to the
/// Moon: anything farther is a unit or projection mistake, and loses the
/// precision a 0.1 m step needs).
pub const MAX_COORDINATE_M: f64 = 1e8;

/// The steepest grade accepted either way, ‰: 1000 ‰ is a rise of 1 m per
/// metre of run, 45°. A guideway climbs a few per cent; anything steeper
/// than this is a unit mistake (per cent or metres for per mille), and gives
/// grade powers no vehicle has (1e6 ‰ gives 58 MW on 20 m). An element's
/// `grade_permille` and the rise between two waypoints over their distance
/// in plan are held to it; a spline between waypoints within it may still
/// overshoot it a little between them.
pub const MAX_GRADE_PERMILLE: f64 = 1000.0;

/// The most waypoints in one route: a spline through more would take
/// gigabytes; at 1 m spacing this is 1000 km, the longest route accepted.
pub const MAX_WAYPOINTS: usize = 1_000_000;

/// The longest route accepted, m: longer than any guideway between two stops,
/// and short enough that sampling it stays within memory.
pub const MAX_LENGTH_M: f64 = 1_000_000.0;

/// A bound on segments per route (1000 km at 0.1 m): the track and its profile
/// take about 130 bytes a sample, so this caps one route near 1.3 GB.
pub const MAX_SEGMENTS: usize = 10_000_000;

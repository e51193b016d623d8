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

use serde::{Deserialize, Serialize};

use crate::arith::{self, Arith, Fused, Plain, fmax};
use crate::error::{Error, ErrorKind, Result, RouteId};

/// Which way a curve turns, seen in the direction of travel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    Left,
    Right,
}

impl Direction {
    fn sign(self) -> f64 {
        match self {
            Direction::Left => 1.0,
            Direction::Right => -1.0,
        }
    }
}

/// The shape of one alignment element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ElementKind {
    /// A straight.
    Line,
    /// A circular arc of constant radius.
    Arc { radius_m: f64, direction: Direction },
    /// A clothoid (Euler spiral): curvature linear in arc length from
    /// 1/start_radius to 1/end_radius; `None` is a straight end (curvature 0).
    Clothoid {
        start_radius_m: Option<f64>,
        end_radius_m: Option<f64>,
        direction: Direction,
    },
}

/// One alignment element, as railway alignments are designed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Element {
    pub kind: ElementKind,
    pub length_m: f64,
    /// Rise per 1000 m of run along this element (positive uphill).
    pub grade_permille: f64,
}

impl Element {
    pub fn line(length_m: f64) -> Element {
        Element {
            kind: ElementKind::Line,
            length_m,
            grade_permille: 0.0,
        }
    }

    pub fn arc(length_m: f64, radius_m: f64, direction: Direction) -> Element {
        Element {
            kind: ElementKind::Arc {
                radius_m,
                direction,
            },
            length_m,
            grade_permille: 0.0,
        }
    }

    pub fn clothoid(
        length_m: f64,
        start_radius_m: Option<f64>,
        end_radius_m: Option<f64>,
        direction: Direction,
    ) -> Element {
        Element {
            kind: ElementKind::Clothoid {
                start_radius_m,
                end_radius_m,
                direction,
            },
            length_m,
            grade_permille: 0.0,
        }
    }

    pub fn with_grade_permille(mut self, grade_permille: f64) -> Element {
        self.grade_permille = grade_permille;
        self
    }

    /// "line", "arc" or "clothoid".
    pub fn kind_name(&self) -> &'static str {
        match self.kind {
            ElementKind::Line => "line",
            ElementKind::Arc { .. } => "arc",
            ElementKind::Clothoid { .. } => "clothoid",
        }
    }

    fn validate(&self, route: &RouteId, index: usize) -> Result<()> {
        let kind = self.kind_name();
        let bad = |field: &'static str, value: f64, reason: &'static str| {
            Error::from(ErrorKind::InvalidElement {
                route: route.clone(),
                index,
                kind,
                field,
                value,
                reason,
            })
        };
        if !(self.length_m.is_finite() && self.length_m > 0.0) {
            return Err(bad(
                "length_m",
                self.length_m,
                "must be finite and positive",
            ));
        }
        if !self.grade_permille.is_finite() {
            return Err(bad("grade_permille", self.grade_permille, "must be finite"));
        }
        let radius_ok = |r: f64| r.is_finite() && r > 0.0;
        match self.kind {
            ElementKind::Line => {}
            ElementKind::Arc { radius_m, .. } => {
                if !radius_ok(radius_m) {
                    return Err(bad("radius_m", radius_m, "must be finite and positive"));
                }
            }
            ElementKind::Clothoid {
                start_radius_m,
                end_radius_m,
                ..
            } => {
                if let Some(r) = start_radius_m
                    && !radius_ok(r)
                {
                    return Err(bad(
                        "start_radius_m",
                        r,
                        "must be finite and positive (null for a straight end)",
                    ));
                }
                if let Some(r) = end_radius_m
                    && !radius_ok(r)
                {
                    return Err(bad(
                        "end_radius_m",
                        r,
                        "must be finite and positive (null for a straight end)",
                    ));
                }
            }
        }
        Ok(())
    }

    /// Signed curvature at the start and at the end, 1/m.
    fn end_curvatures(&self) -> (f64, f64) {
        let k = |r: Option<f64>| r.map_or(0.0, |r| 1.0 / r);
        match self.kind {
            ElementKind::Line => (0.0, 0.0),
            ElementKind::Arc {
                radius_m,
                direction,
            } => {
                let c = direction.sign() / radius_m;
                (c, c)
            }
            ElementKind::Clothoid {
                start_radius_m,
                end_radius_m,
                direction,
            } => (
                direction.sign() * k(start_radius_m),
                direction.sign() * k(end_radius_m),
            ),
        }
    }
}

/// Where and how a route given by elements begins.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
    pub heading_rad: f64,
}

/// A route's centerline before sampling.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// Points `[x, y, z]` in m, interpolated by a C2 cubic spline.
    Waypoints(Vec<[f64; 3]>),
    /// Alignment elements in order, from a starting pose.
    Elements { start: Pose, elements: Vec<Element> },
    /// Network links driven one after the other (their geometry is waypoints or elements).
    Chain(Vec<Link>),
}

/// One network link of a route that follows links.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    pub id: String,
    pub geometry: Geometry,
    /// The link's own top speed, if lower than the limits'.
    pub max_speed_mps: Option<f64>,
}

/// A stretch of the route with its own top speed (e.g. a network link's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedZone {
    pub start_m: f64,
    pub end_m: f64,
    pub max_speed_mps: f64,
}

/// A route between two stops.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    pub id: String,
    pub geometry: Geometry,
    /// Overrides the limits' top speed along the whole route when lower.
    pub max_speed_mps: Option<f64>,
}

impl Route {
    /// A route through plan waypoints `[x, y]` (elevation 0).
    pub fn from_waypoints_2d(id: impl Into<String>, points: &[[f64; 2]]) -> Route {
        let points = points.iter().map(|&[x, y]| [x, y, 0.0]).collect();
        Route {
            id: id.into(),
            geometry: Geometry::Waypoints(points),
            max_speed_mps: None,
        }
    }

    /// A route through waypoints `[x, y, z]`.
    pub fn from_waypoints(id: impl Into<String>, points: Vec<[f64; 3]>) -> Route {
        Route {
            id: id.into(),
            geometry: Geometry::Waypoints(points),
            max_speed_mps: None,
        }
    }

    /// A route of alignment elements starting at the origin heading along +x.
    pub fn from_elements(id: impl Into<String>, elements: Vec<Element>) -> Route {
        Route {
            id: id.into(),
            geometry: Geometry::Elements {
                start: Pose::default(),
                elements,
            },
            max_speed_mps: None,
        }
    }

    pub fn with_max_speed_mps(mut self, max_speed_mps: f64) -> Route {
        self.max_speed_mps = Some(max_speed_mps);
        self
    }

    /// Samples the centerline every `step_m` (rounded so the end is a sample).
    pub fn sample(&self, step_m: f64) -> Result<Track> {
        self.sample_with(step_m, true)
    }

    /// The same without plan positions: `x_m` and `y_m` stay empty. The
    /// evaluation needs only heading, curvature and elevation, and skipping
    /// the position integral saves most of the sampling time.
    pub fn sample_without_positions(&self, step_m: f64) -> Result<Track> {
        self.sample_with(step_m, false)
    }

    /// The centerline's length, m (for a spline, its arc length), which
    /// needs the geometry prepared but not sampled.
    pub fn length_m(&self) -> Result<f64> {
        Ok(self.prepare()?.length_m)
    }

    /// The length without preparing anything, m: exact for elements, the
    /// plan polyline through the waypoints for a spline (which is a little
    /// longer). Not checked: bad geometry gives what its numbers give.
    pub fn approximate_length_m(&self) -> f64 {
        fn of(geometry: &Geometry) -> f64 {
            match geometry {
                Geometry::Elements { elements, .. } => elements.iter().map(|e| e.length_m).sum(),
                Geometry::Waypoints(points) => points
                    .windows(2)
                    .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
                    .sum(),
                Geometry::Chain(links) => links.iter().map(|l| of(&l.geometry)).sum(),
            }
        }
        of(&self.geometry)
    }

    fn sample_with(&self, step_m: f64, positions: bool) -> Result<Track> {
        self.prepare()?
            .sample_columns(step_m, positions, true, Track::default())
    }

    /// The geometry checked and ready to sample: every part prepared (a
    /// spline's arc length integrated), the joints between links checked.
    pub(crate) fn prepare(&self) -> Result<PreparedRoute<'_>> {
        let route = RouteId::from(self.id.as_str());
        if let Some(v) = self.max_speed_mps
            && !(v.is_finite() && v > 0.0)
        {
            return Err(ErrorKind::InvalidRouteSpeed { route, value: v }.into());
        }
        let parts: Vec<(Prepared, Option<f64>)> = match &self.geometry {
            Geometry::Chain(links) => {
                let mut parts = Vec::with_capacity(links.len());
                for link in links {
                    if let Some(v) = link.max_speed_mps
                        && !(v.is_finite() && v > 0.0)
                    {
                        return Err(ErrorKind::InvalidRouteSpeed {
                            route: RouteId::link(&link.id),
                            value: v,
                        }
                        .into());
                    }
                    parts.push((
                        Prepared::new(&RouteId::link(&link.id), &link.geometry)?,
                        link.max_speed_mps,
                    ));
                }
                check_joints(&route, links, &parts)?;
                parts
            }
            geometry => vec![(Prepared::new(&route, geometry)?, None)],
        };
        let length_m = parts.iter().map(|(p, _)| p.length_m()).sum();
        Ok(PreparedRoute {
            route: self,
            parts,
            length_m,
        })
    }
}

/// A route whose geometry is prepared ([`Route::prepare`]).
pub(crate) struct PreparedRoute<'a> {
    route: &'a Route,
    parts: Vec<(Prepared, Option<f64>)>,
    pub length_m: f64,
}

impl PreparedRoute<'_> {
    /// The number of samples at `step_m`, or the step's error.
    pub fn sample_count(&self, step_m: f64) -> Result<usize> {
        Ok(segment_count(&self.route.id, self.length_m, step_m)? + 1)
    }

    /// For a summary only: without positions, and without the per-sample
    /// curvature and grade columns, which only a trace shows.
    /// Also without `s_m` ([`Track::s_at`] gives it), and into the buffers
    /// of `track`, which a batch reuses from route to route: a long route's
    /// columns are megabytes, and fresh ones would page-fault on every route.
    pub fn sample_for_summary_into(&self, step_m: f64, track: &mut Track) -> Result<()> {
        *track = self.sample_columns(step_m, false, false, std::mem::take(track))?;
        Ok(())
    }

    /// Samples without positions, with every trace column.
    pub fn sample_without_positions(&self, step_m: f64) -> Result<Track> {
        self.sample_columns(step_m, false, true, Track::default())
    }

    fn sample_columns(
        &self,
        step_m: f64,
        positions: bool,
        trace_columns: bool,
        buffers: Track,
    ) -> Result<Track> {
        let route = self.route;
        let mut track = sample_parts(
            &route.id,
            &self.parts,
            step_m,
            positions,
            trace_columns,
            buffers,
        )?;
        if let Some(v) = route.max_speed_mps {
            track.speed_zones.push(SpeedZone {
                start_m: 0.0,
                end_m: track.length_m,
                max_speed_mps: v,
            });
        }
        Ok(track)
    }
}

/// `x` held to [0, hi] (hi ≥ 0): two compares, where `f64::clamp` also
/// checks its bounds on every call in the sampling loops.
#[inline(always)]
fn within(x: f64, hi: f64) -> f64 {
    if x < 0.0 {
        0.0
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// Where a link begins and ends, and its length.
pub fn link_ends(link: &Link) -> Result<([f64; 3], [f64; 3], f64)> {
    let p = Prepared::new(&RouteId::link(&link.id), &link.geometry)?;
    let (a, b) = (p.point_at(0.0), p.point_at(p.length_m()));
    Ok(([a.x, a.y, a.z], [b.x, b.y, b.z], p.length_m()))
}

/// Largest gap between consecutive links of a chain, m.
pub const JOINT_GAP_TOLERANCE_M: f64 = 0.05;
/// Largest kink between consecutive links of a chain, degrees.
pub const JOINT_KINK_TOLERANCE_DEG: f64 = 3.0;

fn check_joints(route: &RouteId, links: &[Link], parts: &[(Prepared, Option<f64>)]) -> Result<()> {
    for k in 1..parts.len() {
        let end = parts[k - 1].0.point_at(parts[k - 1].0.length_m());
        let start = parts[k].0.point_at(0.0);
        let gap_m = (end.x - start.x)
            .hypot(end.y - start.y)
            .hypot(end.z - start.z);
        let kink_deg = (unwrap_angle(end.heading, start.heading) - end.heading)
            .abs()
            .to_degrees();
        if gap_m > JOINT_GAP_TOLERANCE_M || kink_deg > JOINT_KINK_TOLERANCE_DEG {
            return Err(ErrorKind::LinkJoint {
                route: route.clone(),
                from_link: links[k - 1].id.clone(),
                to_link: links[k].id.clone(),
                gap_m,
                kink_deg,
            }
            .into());
        }
    }
    Ok(())
}

/// One evaluated point of a centerline.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Point {
    x: f64,
    y: f64,
    z: f64,
    heading: f64,
    /// Signed curvature just after the point (the element that begins there).
    curvature: f64,
    /// Signed curvature just before it (differs from `curvature` on a joint with a jump).
    left_curvature: f64,
    grade: f64,
}

/// What an evaluation needs: positions or not, and which of the requested
/// points are samples (the others are segment middles, which need only
/// their curvature).
#[derive(Debug, Clone, Copy)]
struct Want {
    positions: bool,
    /// Index parity of the samples among the requested points.
    sample_parity: usize,
}

impl Want {
    fn is_sample(self, idx: usize) -> bool {
        idx % 2 == self.sample_parity
    }

    /// One point, in full.
    const ONE: Want = Want {
        positions: true,
        sample_parity: 0,
    };
}

/// Where evaluated points go. A trait with an always-inlined method rather
/// than a closure: the sampling loop's sink is large, and as a closure it
/// was called, not inlined, once per grid point.
trait Sink {
    fn take(&mut self, p: Point);
}

/// Keeps the last point (for single evaluations).
struct Last(Point);

impl Sink for Last {
    #[inline(always)]
    fn take(&mut self, p: Point) {
        self.0 = p;
    }
}

/// A centerline ready to evaluate.
enum Prepared {
    Alignment(Alignment),
    Spline(Spline),
}

impl Prepared {
    fn new(id: &RouteId, geometry: &Geometry) -> Result<Prepared> {
        Ok(match geometry {
            Geometry::Waypoints(points) => Prepared::Spline(Spline::new(id, points)?),
            Geometry::Elements { start, elements } => {
                Prepared::Alignment(Alignment::new(id, *start, elements)?)
            }
            Geometry::Chain(_) => {
                return Err(ErrorKind::InvalidRoute {
                    route: id.clone(),
                    index: None,
                    reason: "a link cannot be a chain of links".into(),
                }
                .into());
            }
        })
    }

    fn length_m(&self) -> f64 {
        match self {
            Prepared::Alignment(a) => a.length_m,
            Prepared::Spline(s) => s.length_m(),
        }
    }

    fn eval(&self, s: &[f64], want: Want, emit: &mut impl Sink) {
        match self {
            Prepared::Alignment(a) => a.eval(s, want, emit),
            Prepared::Spline(sp) => sp.eval(s, want, emit),
        }
    }

    fn fill_summary(&self, at: &PartGrid, t: &mut Track, joints: &mut Vec<JointSample>) {
        match self {
            Prepared::Alignment(a) => a.fill_summary(at, t, joints),
            Prepared::Spline(sp) => sp.fill_summary(at, t, joints),
        }
    }

    /// Element joints inside the part: local s and the larger |κ| of their two sides.
    fn joints(&self) -> Vec<(f64, f64)> {
        match self {
            Prepared::Alignment(a) => a
                .elements
                .windows(2)
                .map(|w| {
                    (
                        w[1].start_m,
                        w[0].curvature(w[0].length_m).abs().max(w[1].k0.abs()),
                    )
                })
                .collect(),
            Prepared::Spline(_) => Vec::new(),
        }
    }

    fn point_at(&self, s: f64) -> Point {
        let mut out = Last(Point::default());
        self.eval(&[s], Want::ONE, &mut out);
        out.0
    }
}

/// The sampling grid: samples at even indices k (s = k ds / 2), segment
/// middles at odd ones, the last sample exactly at the end.
#[derive(Clone, Copy)]
struct Grid {
    half: f64,
    n: usize,
    length_m: f64,
}

impl Grid {
    #[inline(always)]
    fn s(self, k: usize) -> f64 {
        if k == 2 * self.n {
            self.length_m
        } else {
            k as f64 * self.half
        }
    }

    /// The first grid index in `lo..hi` where `pred` holds, `hi` if none;
    /// `pred` must be false and then true along the grid.
    fn first(self, lo: usize, hi: usize, pred: impl Fn(f64) -> bool) -> usize {
        partition_index(lo, hi, |k| !pred(self.s(k)))
    }
}

/// `slice::partition_point` over the indices `lo..hi`: the first index
/// where `pred` fails, `hi` if none; `pred` must hold and then fail.
pub(crate) fn partition_index(lo: usize, hi: usize, pred: impl Fn(usize) -> bool) -> usize {
    let (mut lo, mut hi) = (lo, hi);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if pred(mid) {
            lo = mid + 1;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Lengthens `column` by `count` zeros to be written in place; where they start.
fn grow(column: &mut Vec<f64>, count: usize) -> usize {
    let from = column.len();
    column.resize(from + count, 0.0);
    from
}

/// A sample whose curvature before it differs from the one after it (a
/// joint with a jump): its index and |κ| on the side before.
type JointSample = (usize, f64);

/// The track being built from the points of [`sample_parts`], in grid order:
/// samples (even grid indices) and segment middles (odd). The speed-limit
/// column holds |κ| after each sample until [`finish_limits`] combines it
/// with the joints' other sides.
struct TrackBuilder {
    t: Track,
    joints: Vec<JointSample>,
    /// The grid index of the next point, and of the part's first.
    kk: usize,
    k_first: usize,
    /// The curvature before a joint on the part's first point.
    joint_left: Option<f64>,
    /// Added to the part's headings.
    offset: f64,
    positions: bool,
    /// Per-sample s, curvature and grade, which only a trace needs.
    trace_columns: bool,
    grid: Grid,
}

impl Sink for TrackBuilder {
    #[inline(always)]
    fn take(&mut self, mut q: Point) {
        let kk = self.kk;
        self.kk += 1;
        if kk == self.k_first
            && let Some(left) = self.joint_left
        {
            q.left_curvature = left;
        }
        let t = &mut self.t;
        if kk % 2 == 1 {
            t.segment_curvature_per_m.push(q.curvature);
            return;
        }
        if self.trace_columns {
            // the same value as `Track::s_at`
            t.s_m.push(self.grid.s(kk));
        }
        if self.positions {
            t.x_m.push(q.x);
            t.y_m.push(q.y);
        }
        t.z_m.push(q.z);
        t.heading_rad.push(q.heading + self.offset);
        if self.trace_columns {
            t.curvature_per_m.push(q.curvature);
            t.grade.push(q.grade);
        }
        let (right, left) = (q.curvature.abs(), q.left_curvature.abs());
        t.limit_curvature_per_m.push(right);
        if left != right {
            self.joints.push((kk / 2, left));
        }
    }
}

/// Samples parts laid end to end on one uniform grid over their total length.
///
/// The grid has the samples at i ds and, between them, the segment middles
/// at (i + ½) ds. A sample on a joint belongs to the part that begins there
/// and its speed-limit curvature is the larger of the two sides; headings
/// are made continuous across joints; each part's own top speed becomes a
/// speed zone.
fn sample_parts(
    route: &str,
    parts: &[(Prepared, Option<f64>)],
    step_m: f64,
    positions: bool,
    trace_columns: bool,
    mut t: Track,
) -> Result<Track> {
    let lengths: Vec<f64> = parts.iter().map(|(p, _)| p.length_m()).collect();
    let length_m: f64 = lengths.iter().sum();
    let n = segment_count(route, length_m, step_m)?;
    t.reset(route, length_m, n, positions, trace_columns);
    let grid = Grid {
        half: t.step_m / 2.0,
        n,
        length_m,
    };
    let joint_tol = 1e-9 * length_m.max(1.0);
    // The speed limit at a sample takes the larger |κ| of its two sides; a joint
    // between two samples (and so any element shorter than a step) lends both
    // of its sides to both samples around it (below). Where the curvature is
    // continuous the samples' own values stand, which keeps the profile second
    // order in the step. Each segment's largest |κ| (ends, middle, joints
    // inside) is kept for the loss map's range check.
    let mut b = TrackBuilder {
        t,
        joints: Vec::new(),
        kk: 0,
        k_first: 0,
        joint_left: None,
        offset: 0.0,
        positions,
        trace_columns,
        grid,
    };
    let mut local = Vec::new();
    let (mut k, mut start) = (0usize, 0.0f64);
    for (p, (part, max_speed)) in parts.iter().enumerate() {
        let end = start + lengths[p];
        let k_first = k;
        k = if p + 1 == parts.len() {
            2 * n + 1
        } else {
            grid.first(k, 2 * n + 1, |s| s >= end - joint_tol)
        };
        // continuous heading across the joint, and its other side's curvature
        b.joint_left = None;
        if p > 0 {
            let before = parts[p - 1].0.point_at(lengths[p - 1]);
            let raw = part.point_at(0.0).heading;
            // the previous part's end heading as its samples have it: a spline's
            // point_at gives atan2's value in (-π, π], which its summed turns
            // may have left by whole turns
            let mut end = before.heading + b.offset;
            if let Some(&last) = b.t.heading_rad.last()
                && (end - last).abs() > std::f64::consts::PI
            {
                end = unwrap_angle(last, end);
            }
            // what makes this part's headings continue the previous part's
            b.offset = unwrap_angle(end, raw) - raw;
            if k > k_first && within(grid.s(k_first) - start, lengths[p]) <= joint_tol {
                b.joint_left = Some(before.curvature);
            }
        }
        b.k_first = k_first;
        b.kk = k_first;
        if !positions && !trace_columns {
            let at = PartGrid {
                grid,
                ks: k_first..k,
                start_m: start,
                length_m: lengths[p],
                heading_offset: b.offset,
                joint_left: b.joint_left,
            };
            part.fill_summary(&at, &mut b.t, &mut b.joints);
        } else {
            local.clear();
            local.extend((k_first..k).map(|k| within(grid.s(k) - start, lengths[p])));
            let want = Want {
                positions,
                sample_parity: k_first % 2,
            };
            part.eval(&local, want, &mut b);
        }
        if let Some(v) = max_speed {
            b.t.speed_zones.push(SpeedZone {
                start_m: start,
                end_m: end,
                max_speed_mps: *v,
            });
        }
        start = end;
    }
    let TrackBuilder { mut t, joints, .. } = b;
    debug_assert_eq!(t.z_m.len(), n + 1);
    debug_assert_eq!(t.segment_curvature_per_m.len(), n);
    if let Some(k) = first_non_finite(&t) {
        return Err(ErrorKind::NonFiniteCurvature {
            route: RouteId::from(route),
            s_m: grid.s(k),
        }
        .into());
    }
    // joints between samples: both sides count at both samples around them
    let mut start = 0.0;
    let mut between = Vec::new();
    for (p, (part, _)) in parts.iter().enumerate() {
        let mut inside = part.joints();
        if p > 0 {
            let before = parts[p - 1].0.point_at(lengths[p - 1]).curvature.abs();
            inside.push((0.0, before.max(part.point_at(0.0).curvature.abs())));
        }
        for (s_local, k) in inside {
            let f = (start + s_local) / t.step_m;
            if (f - f.round()).abs() * t.step_m <= joint_tol {
                continue; // on a sample: its two sides are already there
            }
            between.push(((f.floor() as usize).min(n - 1), k));
        }
        start += lengths[p];
    }
    finish_limits(&mut t, &joints, &between);
    Ok(t)
}

/// The first grid index whose curvature is not finite, if any.
fn first_non_finite(t: &Track) -> Option<usize> {
    let bad = |column: &[f64]| column.iter().position(|k| !k.is_finite());
    let sample = bad(&t.limit_curvature_per_m).map(|i| 2 * i);
    let middle = bad(&t.segment_curvature_per_m).map(|j| 2 * j + 1);
    match (sample, middle) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// Turns the speed-limit column from |κ| after each sample into the larger of
/// its two sides, and builds each segment's sharpest |κ| (its ends, its
/// middle, and the joints `between` samples, given as segment index and |κ|).
fn finish_limits(t: &mut Track, joints: &[JointSample], between: &[(usize, f64)]) {
    let limit = &mut t.limit_curvature_per_m;
    let mids = &t.segment_curvature_per_m;
    let seg = &mut t.segment_max_curvature_per_m;
    seg.clear();
    seg.extend(
        limit
            .windows(2)
            .zip(mids)
            .map(|(ends, mid)| fmax(fmax(ends[0], mid.abs()), ends[1])),
    );
    // a segment ending on a joint sees the curvature before it there
    for &(i, left) in joints {
        if i > 0 {
            seg[i - 1] = fmax(fmax(limit[i - 1], mids[i - 1].abs()), left);
        }
    }
    for &(i, left) in joints {
        limit[i] = fmax(limit[i], left);
    }
    for &(i, k) in between {
        seg[i] = fmax(seg[i], k);
        limit[i] = fmax(limit[i], k);
        limit[i + 1] = fmax(limit[i + 1], k);
    }
}

/// Where a part lies on the sampling grid (its grid indices and its span
/// of s), and what it continues from the part before it.
struct PartGrid {
    grid: Grid,
    ks: std::ops::Range<usize>,
    start_m: f64,
    length_m: f64,
    /// Added to the part's own headings so that they continue the last one's.
    heading_offset: f64,
    /// The curvature on the other side of a joint at the part's first grid
    /// point, if there is one there.
    joint_left: Option<f64>,
}

impl PartGrid {
    /// The part's own s at grid index k, as [`sample_parts`] gives it to `eval`.
    #[inline(always)]
    fn local_s(&self, k: usize) -> f64 {
        within(self.grid.s(k) - self.start_m, self.length_m)
    }
}

/// A centerline sampled at a uniform arc-length step.
///
/// Per sample (n + 1 of them, s = 0 … length): position, heading, curvature,
/// grade. Per segment (n of them, between samples i and i + 1): the curvature
/// at the segment's middle, which the loss-map lookup uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Track {
    pub route_id: String,
    pub length_m: f64,
    /// The step actually used: length / n.
    pub step_m: f64,
    pub s_m: Vec<f64>,
    /// Plan position; empty if sampled with [`Route::sample_without_positions`].
    pub x_m: Vec<f64>,
    pub y_m: Vec<f64>,
    pub z_m: Vec<f64>,
    pub heading_rad: Vec<f64>,
    /// Signed curvature; at a joint between elements, the element that begins there.
    pub curvature_per_m: Vec<f64>,
    /// |curvature| for the speed limit: at a joint with a jump, the larger of
    /// the two sides; a joint between two samples counts at both of them, so
    /// a short sharp element between samples is not missed.
    pub limit_curvature_per_m: Vec<f64>,
    /// Grade dz/ds; at a joint, the element that begins there.
    pub grade: Vec<f64>,
    /// Signed curvature at the middle of each segment.
    pub segment_curvature_per_m: Vec<f64>,
    /// The largest |curvature| on each segment (ends, middle, joints inside).
    pub segment_max_curvature_per_m: Vec<f64>,
    /// Stretches with a lower top speed than the limits'.
    pub speed_zones: Vec<SpeedZone>,
}

impl Track {
    pub fn sample_count(&self) -> usize {
        self.z_m.len()
    }

    pub fn segment_count(&self) -> usize {
        self.z_m.len() - 1
    }

    /// Arc length at sample `i`: `s_m[i]`, also where `s_m` was not kept.
    #[inline]
    pub fn s_at(&self, i: usize) -> f64 {
        let n = self.segment_count();
        if i == n {
            self.length_m
        } else {
            // as the sampling grid has it: sample i is grid point 2 i at a half step
            (2 * i) as f64 * (self.step_m / 2.0)
        }
    }

    /// Empties the columns for `n` segments, keeping their allocations.
    fn reset(&mut self, route_id: &str, length_m: f64, n: usize, positions: bool, trace: bool) {
        self.route_id.clear();
        self.route_id.push_str(route_id);
        self.length_m = length_m;
        self.step_m = length_m / n as f64;
        for (column, wanted) in [
            (&mut self.s_m, trace),
            (&mut self.x_m, positions),
            (&mut self.y_m, positions),
            (&mut self.z_m, true),
            (&mut self.heading_rad, true),
            (&mut self.curvature_per_m, trace),
            (&mut self.limit_curvature_per_m, true),
            (&mut self.grade, trace),
        ] {
            column.clear();
            if wanted {
                column.reserve(n + 1);
            }
        }
        for column in [
            &mut self.segment_curvature_per_m,
            &mut self.segment_max_curvature_per_m,
        ] {
            column.clear();
            column.reserve(n);
        }
        self.speed_zones.clear();
    }

    /// Heading at any s (clamped to the route), linear between samples.
    pub fn heading_at(&self, s_m: f64) -> f64 {
        let s = s_m.clamp(0.0, self.length_m);
        let n = self.segment_count();
        let f = s / self.step_m;
        let i = (f.floor() as usize).min(n - 1);
        let t = f - i as f64;
        (1.0 - t) * self.heading_rad[i] + t * self.heading_rad[i + 1]
    }
}

/// The number of segments for a route of `length_m` at `step_m`.
fn segment_count(route: &str, length_m: f64, step_m: f64) -> Result<usize> {
    let bad = |reason| {
        Error::from(ErrorKind::InvalidStep {
            route: RouteId::from(route),
            step_m,
            length_m,
            reason,
        })
    };
    if !(step_m.is_finite() && step_m > 0.0) {
        return Err(bad("must be finite and positive"));
    }
    if !(length_m.is_finite() && length_m <= MAX_LENGTH_M) {
        return Err(ErrorKind::RouteTooLong {
            route: RouteId::from(route),
            length_m,
            max_length_m: MAX_LENGTH_M,
        }
        .into());
    }
    let n = (length_m / step_m).round();
    if n < 2.0 {
        return Err(bad(
            "must be at most half the route length, so the route has two segments or more",
        ));
    }
    if n > MAX_SEGMENTS as f64 {
        return Err(bad(
            "gives more than 10 million segments; use a larger step",
        ));
    }
    Ok(n as usize)
}

/// The largest waypoint coordinate accepted, m (a tenth of the way to the
/// Moon: anything farther is a unit or projection mistake, and loses the
/// precision a 0.1 m step needs).
pub const MAX_COORDINATE_M: f64 = 1e8;

/// The most waypoints in one route: a spline through more would take
/// gigabytes; at 1 m spacing this is 1000 km, the longest route accepted.
pub const MAX_WAYPOINTS: usize = 1_000_000;

/// The longest route accepted, m: longer than any guideway between two stops,
/// and short enough that sampling it stays within memory.
pub const MAX_LENGTH_M: f64 = 1_000_000.0;

/// A spline span whose plan speed |dp/du| (about 1 for chord-length
/// parameters) falls below this somewhere doubles back on itself.
const MIN_PLAN_SPEED_RATIO: f64 = 0.05;

/// A bound on segments per route (1000 km at 0.1 m): the track and its profile
/// take about 130 bytes a sample, so this caps one route near 1.3 GB.
pub const MAX_SEGMENTS: usize = 10_000_000;

// ---------------------------------------------------------------------------
// Gauss–Legendre quadrature

const GL5_X: [f64; 5] = [
    -0.906_179_845_938_664,
    -0.538_469_310_105_683_1,
    0.0,
    0.538_469_310_105_683_1,
    0.906_179_845_938_664,
];
const GL5_W: [f64; 5] = [
    0.236_926_885_056_189_1,
    0.478_628_670_499_366_5,
    0.568_888_888_888_888_9,
    0.478_628_670_499_366_5,
    0.236_926_885_056_189_1,
];

/// 3-point Gauss–Legendre over [a, b] (b may be below a): exact for degree 5.
#[inline(always)]
fn gl3(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    const X: f64 = 0.774_596_669_241_483_4; // sqrt(3/5)
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    half * (5.0 / 9.0 * (f(mid - half * X) + f(mid + half * X)) + 8.0 / 9.0 * f(mid))
}

fn gl5(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
    half * GL5_X
        .iter()
        .zip(GL5_W)
        .map(|(&x, w)| w * f(mid + half * x))
        .sum::<f64>()
}

/// Adaptive Gauss–Legendre: splits until the two halves agree with the whole to `rel_tol`.
fn integrate_adaptive(
    f: &impl Fn(f64) -> f64,
    a: f64,
    b: f64,
    whole: f64,
    rel_tol: f64,
    depth: u32,
) -> f64 {
    let m = 0.5 * (a + b);
    let (left, right) = (gl5(f, a, m), gl5(f, m, b));
    let halves = left + right;
    // relative to the integral or to the interval (|f| is about 1 for a chord-length spline)
    if depth == 0
        || !halves.is_finite()
        || (halves - whole).abs() <= rel_tol * halves.abs().max(b - a)
    {
        return halves;
    }
    integrate_adaptive(f, a, m, left, rel_tol, depth - 1)
        + integrate_adaptive(f, m, b, right, rel_tol, depth - 1)
}

fn integrate(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    integrate_adaptive(&f, a, b, gl5(&f, a, b), 1e-13, 24)
}

fn unwrap_angle(prev: f64, raw: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let mut d = (raw - prev) % TAU;
    if d > PI {
        d -= TAU;
    } else if d < -PI {
        d += TAU;
    }
    prev + d
}

// ---------------------------------------------------------------------------
// Alignment elements

struct PreparedElement {
    start_m: f64,
    length_m: f64,
    k0: f64,
    /// dκ/ds along the element.
    k_slope: f64,
    heading0: f64,
    z0: f64,
    grade: f64,
}

impl PreparedElement {
    fn curvature(&self, u: f64) -> f64 {
        self.k0 + self.k_slope * u
    }
    fn heading(&self, u: f64) -> f64 {
        self.heading0 + u * (self.k0 + 0.5 * self.k_slope * u)
    }
    fn end_m(&self) -> f64 {
        self.start_m + self.length_m
    }
    /// ∫ (cos θ, sin θ) du from u0 to u1 within this element.
    fn displacement(&self, u0: f64, u1: f64) -> (f64, f64) {
        let h = u1 - u0;
        if h <= 0.0 {
            return (0.0, 0.0);
        }
        let kmax = self.curvature(u0).abs().max(self.curvature(u1).abs());
        let panels = ((kmax * h / 0.25).ceil() as usize).max(1);
        let w = h / panels as f64;
        let (mut dx, mut dy) = (0.0, 0.0);
        for p in 0..panels {
            let (a, b) = (u0 + p as f64 * w, u0 + (p + 1) as f64 * w);
            dx += gl5(|u| self.heading(u).cos(), a, b);
            dy += gl5(|u| self.heading(u).sin(), a, b);
        }
        (dx, dy)
    }
}

struct Alignment {
    start: Pose,
    elements: Vec<PreparedElement>,
    length_m: f64,
}

impl Alignment {
    fn new(route: &RouteId, start: Pose, elements: &[Element]) -> Result<Alignment> {
        if elements.is_empty() {
            return Err(ErrorKind::NoElements {
                route: route.clone(),
            }
            .into());
        }
        let mut prepared = Vec::with_capacity(elements.len());
        let (mut s, mut heading, mut z) = (0.0, start.heading_rad, start.z_m);
        for (index, el) in elements.iter().enumerate() {
            el.validate(route, index)?;
            let (k0, k1) = el.end_curvatures();
            let p = PreparedElement {
                start_m: s,
                length_m: el.length_m,
                k0,
                k_slope: (k1 - k0) / el.length_m,
                heading0: heading,
                z0: z,
                grade: el.grade_permille / 1000.0,
            };
            s += el.length_m;
            heading = p.heading(el.length_m);
            z += p.grade * el.length_m;
            prepared.push(p);
        }
        Ok(Alignment {
            start,
            elements: prepared,
            length_m: s,
        })
    }

    /// Points at ascending arc lengths `s` within the alignment. Positions
    /// are integrated only if `want.positions`, and only at samples.
    fn eval(&self, s: &[f64], want: Want, emit: &mut impl Sink) {
        // joints closer than this to a sample count as lying on it
        let joint_tol = 1e-9 * self.length_m.max(1.0);
        let last = self.elements.len() - 1;
        let (mut k, mut x, mut y) = (0usize, self.start.x_m, self.start.y_m);
        // where the position was last integrated to, and in which element
        let (mut s_pos, mut k_pos) = (0.0f64, 0usize);
        for (idx, &s) in s.iter().enumerate() {
            while k < last && self.elements[k].end_m() <= s + joint_tol {
                k += 1;
            }
            let el = &self.elements[k];
            let u = within(s - el.start_m, el.length_m);
            if want.positions && want.is_sample(idx) {
                // integrate the position from the last sample across any joints
                while k_pos < k {
                    let e = &self.elements[k_pos];
                    let (dx, dy) =
                        e.displacement((s_pos - e.start_m).clamp(0.0, e.length_m), e.length_m);
                    x += dx;
                    y += dy;
                    s_pos = e.end_m();
                    k_pos += 1;
                }
                let (dx, dy) = el.displacement((s_pos - el.start_m).clamp(0.0, el.length_m), u);
                x += dx;
                y += dy;
                s_pos = s;
            }
            let curvature = el.curvature(u);
            let left_curvature = if k > 0 && u <= joint_tol {
                let before = &self.elements[k - 1];
                before.curvature(before.length_m)
            } else {
                curvature
            };
            emit.take(Point {
                x,
                y,
                z: el.z0 + el.grade * u,
                heading: el.heading(u),
                curvature,
                left_curvature,
                grade: el.grade,
            });
        }
    }
}

impl Alignment {
    /// The summary's columns (elevation, heading, |κ|, the middles' κ) at the
    /// grid points of `at`, appended to `t`: the values of [`Alignment::eval`],
    /// computed element by element in loops over slices rather than point by
    /// point through a sink.
    fn fill_summary(&self, at: &PartGrid, t: &mut Track, joints: &mut Vec<JointSample>) {
        #[cfg(target_arch = "x86_64")]
        if arith::wide_vectors_available() {
            // SAFETY: the processor has the features `fill_summary_wide` is compiled for
            return unsafe { self.fill_summary_wide(at, t, joints) };
        }
        self.fill_summary_with(at, t, joints)
    }

    /// [`Alignment::fill_summary`] compiled for AVX-512, whose slice loops
    /// then run eight samples at a time. The same operations in the same
    /// order (nothing is fused), so the same results bit for bit.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn fill_summary_wide(&self, at: &PartGrid, t: &mut Track, joints: &mut Vec<JointSample>) {
        self.fill_summary_with(at, t, joints)
    }

    #[inline(always)]
    fn fill_summary_with(&self, at: &PartGrid, t: &mut Track, joints: &mut Vec<JointSample>) {
        let joint_tol = 1e-9 * self.length_m.max(1.0);
        let last = self.elements.len() - 1;
        let mut k = at.ks.start;
        for (e, el) in self.elements.iter().enumerate() {
            if k == at.ks.end {
                break;
            }
            // this element's points: up to the first that `eval` would give the next one
            let k_end = if e == last {
                at.ks.end
            } else {
                let end_m = el.end_m();
                at.grid.first(k, at.ks.end, |s| {
                    end_m <= within(s - at.start_m, at.length_m) + joint_tol
                })
            };
            let u = |k: usize| within(at.local_s(k) - el.start_m, el.length_m);
            // samples: the even grid indices in k..k_end
            let (i0, i1) = (k.div_ceil(2), k_end.div_ceil(2));
            let from = grow(&mut t.z_m, i1 - i0);
            grow(&mut t.heading_rad, i1 - i0);
            grow(&mut t.limit_curvature_per_m, i1 - i0);
            for (((i, z), h), lim) in (i0..i1)
                .zip(&mut t.z_m[from..])
                .zip(&mut t.heading_rad[from..])
                .zip(&mut t.limit_curvature_per_m[from..])
            {
                let u = u(2 * i);
                *z = el.z0 + el.grade * u;
                *h = el.heading(u) + at.heading_offset;
                *lim = el.curvature(u).abs();
            }
            // the first sample on a joint: the curvature before it
            if i0 < i1 {
                let u0 = u(2 * i0);
                let left = if 2 * i0 == at.ks.start && at.joint_left.is_some() {
                    at.joint_left
                } else if e > 0 && u0 <= joint_tol {
                    let before = &self.elements[e - 1];
                    Some(before.curvature(before.length_m))
                } else {
                    None
                };
                if let Some(left) = left.map(f64::abs)
                    && left != t.limit_curvature_per_m[from]
                {
                    joints.push((i0, left));
                }
            }
            // middles: the odd grid indices
            let (j0, j1) = (k / 2, k_end / 2);
            let from = grow(&mut t.segment_curvature_per_m, j1 - j0);
            for (j, c) in (j0..j1).zip(&mut t.segment_curvature_per_m[from..]) {
                *c = el.curvature(u(2 * j + 1));
            }
            k = k_end;
        }
    }
}

// ---------------------------------------------------------------------------
// Waypoint spline

/// A natural C2 cubic spline through the waypoints, parametrised by the
/// plan chord length; each coordinate is a cubic per span.
struct Spline {
    spans: Vec<Span>,
}

/// One cubic of a spline, with what the walk needs of it side by side.
struct Span {
    /// Coefficients [a, b, c, d] of p(u) = a + b u + c u² + d u³, each [x, y, z].
    coef: [[f64; 3]; 4],
    /// |dp/du|² in plan as a quartic in u, lowest power first.
    speed2: [f64; 5],
    /// The same for dp/du and d²p/du² (and so 6 d = d³p/du³), so that the
    /// walk multiplies no constants in.
    d1: [[f64; 3]; 3],
    d2: [[f64; 3]; 2],
    /// Parameter length h.
    width: f64,
    /// Horizontal arc length.
    length_m: f64,
}

impl Spline {
    fn new(route: &RouteId, points: &[[f64; 3]]) -> Result<Spline> {
        let rid = || route.clone();
        if points.len() < 2 {
            return Err(ErrorKind::TooFewWaypoints {
                route: rid(),
                count: points.len(),
            }
            .into());
        }
        if points.len() > MAX_WAYPOINTS {
            return Err(ErrorKind::TooManyWaypoints {
                route: rid(),
                count: points.len(),
                max: MAX_WAYPOINTS,
            }
            .into());
        }
        for (index, p) in points.iter().enumerate() {
            for (axis, &value) in ['x', 'y', 'z'].iter().zip(p) {
                if !value.is_finite() {
                    return Err(ErrorKind::NonFiniteWaypoint {
                        route: rid(),
                        index,
                        axis: *axis,
                        value,
                    }
                    .into());
                }
                if value.abs() > MAX_COORDINATE_M {
                    return Err(ErrorKind::WaypointTooFar {
                        route: rid(),
                        index,
                        axis: *axis,
                        value,
                        max_m: MAX_COORDINATE_M,
                    }
                    .into());
                }
            }
        }
        let n = points.len() - 1;
        let mut h = Vec::with_capacity(n);
        for j in 0..n {
            let (a, b) = (points[j], points[j + 1]);
            let d = (b[0] - a[0]).hypot(b[1] - a[1]);
            let scale = a[0].abs().max(a[1].abs()).max(1.0);
            if !(d > 1e-9 * scale) {
                return Err(ErrorKind::DuplicateWaypoint {
                    route: rid(),
                    index: j + 1,
                    prev: j,
                    x: b[0],
                    y: b[1],
                    distance_m: d,
                }
                .into());
            }
            h.push(d);
        }
        // second derivatives m_j with natural ends (m_0 = m_n = 0): tridiagonal solve (Thomas)
        let mut m = vec![[0.0f64; 3]; n + 1];
        if n >= 2 {
            let size = n - 1;
            let mut diag = vec![0.0; size];
            let mut upper = vec![0.0; size];
            let mut rhs = vec![[0.0f64; 3]; size];
            for r in 0..size {
                let j = r + 1;
                diag[r] = 2.0 * (h[j - 1] + h[j]);
                upper[r] = h[j];
                for (c, out) in rhs[r].iter_mut().enumerate() {
                    *out = 6.0
                        * ((points[j + 1][c] - points[j][c]) / h[j]
                            - (points[j][c] - points[j - 1][c]) / h[j - 1]);
                }
            }
            // forward sweep; lower[r] = h[r] (= h[j - 1])
            for r in 1..size {
                let w = h[r] / diag[r - 1];
                diag[r] -= w * upper[r - 1];
                let prev = rhs[r - 1];
                for (x, p) in rhs[r].iter_mut().zip(prev) {
                    *x -= w * p;
                }
            }
            for r in (0..size).rev() {
                for c in 0..3 {
                    let next = if r + 1 < size { m[r + 2][c] } else { 0.0 };
                    m[r + 1][c] = (rhs[r][c] - upper[r] * next) / diag[r];
                }
            }
        }
        let mut spans = Vec::with_capacity(n);
        for j in 0..n {
            let hj = h[j];
            let mut coef = [[0.0; 3]; 4];
            for c in 0..3 {
                let (y0, y1, m0, m1) = (points[j][c], points[j + 1][c], m[j][c], m[j + 1][c]);
                coef[0][c] = y0;
                coef[1][c] = (y1 - y0) / hj - hj * (2.0 * m0 + m1) / 6.0;
                coef[2][c] = m0 / 2.0;
                coef[3][c] = (m1 - m0) / (6.0 * hj);
            }
            spans.push(coef);
        }
        // a chord-length spline runs at about unit plan speed; where it nearly stops, the
        // waypoints double back (a cusp) and arc length, heading and curvature break down
        for (j, coef) in spans.iter().enumerate() {
            let ratio = (0..=32)
                .map(|q| {
                    let u = h[j] * q as f64 / 32.0;
                    let d = [
                        coef[1][0] + u * (2.0 * coef[2][0] + 3.0 * u * coef[3][0]),
                        coef[1][1] + u * (2.0 * coef[2][1] + 3.0 * u * coef[3][1]),
                    ];
                    d[0] * d[0] + d[1] * d[1]
                })
                .fold(f64::INFINITY, f64::min)
                .sqrt();
            if !(ratio >= MIN_PLAN_SPEED_RATIO) {
                return Err(ErrorKind::WaypointCusp {
                    route: rid(),
                    index: j,
                    ratio,
                }
                .into());
            }
        }
        let spans = spans
            .iter()
            .zip(h)
            .map(|(coef, width)| {
                let [_, b, c, d] = *coef;
                let q = speed_squared_quartic(coef);
                let mut span = Span {
                    coef: *coef,
                    speed2: q,
                    d1: [b, c.map(|c| 2.0 * c), d.map(|d| 3.0 * d)],
                    d2: [c.map(|c| 2.0 * c), d.map(|d| 6.0 * d)],
                    width,
                    length_m: 0.0,
                };
                span.length_m = integrate(|u| span.plan_speed(u), 0.0, width);
                span
            })
            .collect();
        Ok(Spline { spans })
    }

    fn length_m(&self) -> f64 {
        self.spans.iter().map(|span| span.length_m).sum()
    }

    /// Points at ascending arc lengths `s` along the spline; a segment
    /// middle (not a sample) gets only its curvature.
    ///
    /// The samples and the middles are walked to by two walks, each from its
    /// own previous point a whole step back: two dependency chains, which
    /// the processor runs side by side, where one through every point was
    /// twice as long.
    fn eval(&self, s: &[f64], want: Want, emit: &mut impl Sink) {
        #[cfg(target_arch = "x86_64")]
        if arith::fused_available() {
            // SAFETY: the processor has the features `eval_fused` is compiled for
            return unsafe { self.eval_fused(s, want, emit) };
        }
        self.eval_with::<Plain>(s, want, emit)
    }

    /// [`Spline::eval`] compiled for AVX2 and FMA, with fused multiply-adds.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn eval_fused(&self, s: &[f64], want: Want, emit: &mut impl Sink) {
        self.eval_with::<Fused>(s, want, emit)
    }

    #[inline(always)]
    fn eval_with<A: Arith>(&self, s: &[f64], want: Want, emit: &mut impl Sink) {
        let (mut samples, mut middles) = (Walk::<A>::new(self), Walk::<A>::new(self));
        let mut heading = Heading::default();
        for (idx, &target) in s.iter().enumerate() {
            let at = if want.is_sample(idx) {
                samples.to(target)
            } else {
                middles.to(target)
            };
            let curvature = at.curvature();
            if !want.is_sample(idx) {
                emit.take(Point {
                    curvature,
                    left_curvature: curvature,
                    ..Point::default()
                });
                continue;
            }
            let p = if want.positions {
                at.span.point(at.u)
            } else {
                [0.0, 0.0, at.span.z_at(at.u)]
            };
            emit.take(Point {
                x: p[0],
                y: p[1],
                z: p[2],
                heading: heading.next([at.d1[0], at.d1[1]], at.inv_speed),
                curvature,
                left_curvature: curvature,
                grade: at.span.dz(at.u) * at.inv_speed,
            });
        }
    }

    /// The summary's columns at the grid points of `at` (as `eval` gives
    /// them), appended to `t`.
    fn fill_summary(&self, at: &PartGrid, t: &mut Track, joints: &mut Vec<JointSample>) {
        #[cfg(target_arch = "x86_64")]
        if arith::fused_available() {
            // SAFETY: the processor has the features `fill_summary_fused` is compiled for
            return unsafe { self.fill_summary_fused(at, t, joints) };
        }
        self.fill_summary_with::<Plain>(at, t, joints)
    }

    /// [`Spline::fill_summary`] compiled for AVX2 and FMA, with fused multiply-adds.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn fill_summary_fused(&self, at: &PartGrid, t: &mut Track, joints: &mut Vec<JointSample>) {
        self.fill_summary_with::<Fused>(at, t, joints)
    }

    #[inline(always)]
    fn fill_summary_with<A: Arith>(
        &self,
        at: &PartGrid,
        t: &mut Track,
        joints: &mut Vec<JointSample>,
    ) {
        // two walks, as in `eval`, stepped side by side: sample i, then the
        // middle after it (the walks are independent, so the order between
        // them changes nothing but how well they overlap)
        let (mut samples, mut middles) = (Walk::<A>::new(self), Walk::<A>::new(self));
        let mut heading = Heading::default();
        let (i0, i1) = (at.ks.start.div_ceil(2), at.ks.end.div_ceil(2));
        let (j0, j1) = (at.ks.start / 2, at.ks.end / 2);
        let from = grow(&mut t.z_m, i1 - i0);
        grow(&mut t.heading_rad, i1 - i0);
        grow(&mut t.limit_curvature_per_m, i1 - i0);
        let from_mid = grow(&mut t.segment_curvature_per_m, j1 - j0);
        let (z, h, lim) = (
            &mut t.z_m[from..],
            &mut t.heading_rad[from..],
            &mut t.limit_curvature_per_m[from..],
        );
        let mids = &mut t.segment_curvature_per_m[from_mid..];
        // a part that starts on a middle has it first
        let lead = usize::from(at.ks.start % 2 == 1 && j1 > j0);
        if lead == 1 {
            mids[0] = middles.to(at.local_s(at.ks.start)).curvature();
        }
        for m in 0..i1 - i0 {
            let k = 2 * (i0 + m);
            let p = samples.to(at.local_s(k));
            let curvature = p.curvature();
            z[m] = p.span.z_at(p.u);
            h[m] = heading.next([p.d1[0], p.d1[1]], p.inv_speed) + at.heading_offset;
            lim[m] = curvature.abs();
            if k == at.ks.start
                && let Some(left) = at.joint_left.map(f64::abs)
                && left != curvature.abs()
            {
                joints.push((k / 2, left));
            }
            if let Some(c) = mids.get_mut(m + lead) {
                *c = middles.to(at.local_s(k + 1)).curvature();
            }
        }
    }
}

impl Span {
    fn point(&self, u: f64) -> [f64; 3] {
        let [a, b, c, d] = &self.coef;
        std::array::from_fn(|k| a[k] + u * (b[k] + u * (c[k] + u * d[k])))
    }

    /// dz/du.
    fn dz(&self, u: f64) -> f64 {
        let [b, c2, d3] = &self.d1;
        b[2] + u * (c2[2] + u * d3[2])
    }

    /// dp/du and d²p/du² in plan only, which is all the walk needs.
    #[inline(always)]
    fn plan_derivatives<A: Arith>(&self, u: f64) -> ([f64; 2], [f64; 2]) {
        let [b, c2, d3] = &self.d1;
        let [e2, d6] = &self.d2;
        (
            std::array::from_fn(|k| A::madd(u, A::madd(u, d3[k], c2[k]), b[k])),
            std::array::from_fn(|k| A::madd(u, d6[k], e2[k])),
        )
    }

    /// |dp/du| in plan, from the span's quartic for |dp/du|².
    #[inline(always)]
    fn plan_speed(&self, u: f64) -> f64 {
        // 0 where rounding leaves it below zero (or NaN)
        fmax(0.0, self.plan_speed_squared::<Plain>(u)).sqrt()
    }

    /// |dp/du|² in plan, which rounding may leave a little below zero where
    /// the speed nearly vanishes.
    #[inline(always)]
    fn plan_speed_squared<A: Arith>(&self, u: f64) -> f64 {
        let q = &self.speed2;
        // Estrin's scheme: half the dependency depth of Horner's, and this is
        // on the arc-length solve's critical path
        let u2 = u * u;
        A::madd(
            u2,
            A::madd(u2, q[4], A::madd(q[3], u, q[2])),
            A::madd(q[1], u, q[0]),
        )
    }

    /// One Newton step on the arc length from `guess`, for a short hop from
    /// (`u_ref`, `s_ref`) to `target`: `None` if its estimated error is above
    /// a picometre. After an exact Newton step the error is about ½ σ' du²
    /// (σ = ds/du); σ' is taken at the guess, doubled, plus 1e-3 for its
    /// change over the step (an estimate, not a bound: where σ' ≈ 0 and σ''
    /// is large the rest, ~σ'' du³ / 6, is a few picometres at most). The
    /// slope at the guess is its own root, taken beside the integral's, so
    /// the step waits for one root, not two and a division.
    ///
    /// Consecutive points of a walk wait on each other, so the work from the
    /// guess to the step is ordered for a short chain: the rule's nodes and
    /// weights are scaled from the hop, whatever does not need the guess is
    /// formed beside it, and the roots take no guard (a negative |dp/du|²
    /// or a zero speed give a NaN or infinite step, which fails the check).
    #[inline(always)]
    fn newton_step<A: Arith>(
        &self,
        (u_ref, s_ref): (f64, f64),
        target: f64,
        guess: f64,
    ) -> Option<(f64, f64)> {
        const X: f64 = 0.774_596_669_241_483_4; // sqrt(3/5), as in gl3
        let width = self.width;
        let uu = clamp_to(guess, width);
        let speed = |u: f64| self.plan_speed_squared::<A>(u).sqrt();
        // the slope and its derivatives at the guess from p' and p'' (sums of
        // squares and products), not from the speed quartic, whose terms
        // cancel where the plan speed dips on a sharp turn
        let (g1, g2) = self.plan_derivatives::<A>(uu);
        let g3 = self.d2[1]; // p''' = 6 d
        let dot = |a: [f64; 2], b: [f64; 2]| A::madd(a[0], b[0], a[1] * b[1]);
        let inv_slope = 1.0 / dot(g1, g1).sqrt();
        // 3-point Gauss–Legendre over [u_ref, uu], as gl3 but in the hop d
        let (d, behind) = (uu - u_ref, s_ref - target);
        let (side, middle) = (0.5 * (1.0 - X), 0.5);
        let ends = speed(A::madd(side, d, u_ref)) + speed(A::madd(-side, d, uu));
        let arc = A::madd(
            d * (5.0 / 18.0),
            ends,
            (d * (4.0 / 9.0)) * speed(A::madd(middle, d, u_ref)),
        );
        let step = (behind + arc) * inv_slope;
        // σ' = p'·p'' / σ, doubled, for the error estimate
        let sigma1 = dot(g1, g2) * inv_slope;
        let bound = 2.0 * sigma1.abs() + 1e-3;
        // a root beyond the span's ends is left to the fallback, which
        // takes the slope at the clamped point itself
        let u = uu - step;
        if !(0.5 * bound * step * step <= 1e-12 && u >= 0.0 && u <= width) {
            return None;
        }
        // 1/σ at u = uu - step without a root or a division, to second order
        // in the step: 1/σ(uu) (1 + a step + b step²), a = σ'/σ,
        // b = (σ'/σ)² - σ''/(2σ), σ'' = (|p''|² + p'·p''' - σ'²) / σ; what is
        // left is ~step³
        let sigma2 = (dot(g2, g2) + dot(g1, [g3[0], g3[1]]) - sigma1 * sigma1) * inv_slope;
        let a1 = sigma1 * inv_slope;
        let b1 = a1 * a1 - 0.5 * sigma2 * inv_slope;
        let inv_speed = inv_slope * (1.0 + step * (a1 + step * b1));
        Some((u, inv_speed))
    }

    fn z_at(&self, u: f64) -> f64 {
        let [a, b, c, d] = &self.coef;
        a[2] + u * (b[2] + u * (c[2] + u * d[2]))
    }

    /// The parameter in span `j` at arc length `target`, from a known point
    /// (`u_ref`, `s_ref`) of the span a little before it: Newton on the arc
    /// length from a second-order guess. Short hops (the sampling grid's)
    /// integrate with 3-point Gauss–Legendre, exact to ~1e-15 m there; long
    /// ones with the adaptive rule.
    fn solve_arc_length(&self, u_ref: f64, s_ref: f64, target: f64, slope: Option<Slope>) -> f64 {
        let width = self.width;
        let hop = target - s_ref;
        let Slope { inv_speed, accel } = slope.unwrap_or_else(|| {
            let (d1, d2) = self.plan_derivatives::<Plain>(u_ref);
            Slope::at(d1, d2)
        });
        // s(u) ≈ s_ref + speed du + accel du² / 2, accel = d²s/du²
        let first = hop * inv_speed;
        let mut uu = (u_ref + first * (1.0 - 0.5 * accel * first * inv_speed)).clamp(0.0, width);
        if hop.abs() <= 0.5
            && let Some((u, _)) = self.newton_step::<Plain>((u_ref, s_ref), target, uu)
        {
            return u;
        }
        let short = hop.abs() <= 1.0;
        for _ in 0..8 {
            let arc = if short {
                gl3(|x| self.plan_speed(x), u_ref, uu)
            } else {
                integral_signed(|x| self.plan_speed(x), u_ref, uu)
            };
            let step = (s_ref + arc - target) / self.plan_speed(uu).max(1e-300);
            uu = (uu - step).clamp(0.0, width);
            // Newton converges quadratically: after a step du the arc-length error
            // is about |accel| du² / 2; stop once that is below a picometre
            if 0.5 * accel.abs().max(1.0) * step * step <= 1e-12 {
                break;
            }
        }
        uu
    }
}

/// `x` held to [0, `hi`] (NaN stays NaN), as `f64::clamp` without its
/// check that the bounds are ordered.
#[inline(always)]
fn clamp_to(x: f64, hi: f64) -> f64 {
    if x < 0.0 {
        0.0
    } else if x > hi {
        hi
    } else {
        x
    }
}

/// The reciprocal of ds/du, and d²s/du², at a point of a span.
#[derive(Clone, Copy)]
struct Slope {
    inv_speed: f64,
    accel: f64,
}

impl Slope {
    #[inline(always)]
    fn at(d1: [f64; 2], d2: [f64; 2]) -> Slope {
        let speed = fmax(1e-300, (d1[0] * d1[0] + d1[1] * d1[1]).sqrt());
        Slope::with(d1, d2, 1.0 / speed)
    }

    /// With 1/σ already known.
    #[inline(always)]
    fn with(d1: [f64; 2], d2: [f64; 2], inv_speed: f64) -> Slope {
        Slope {
            inv_speed,
            accel: (d1[0] * d2[0] + d1[1] * d2[1]) * inv_speed,
        }
    }
}

/// A solved point of the spline: span, parameter and derivatives there.
struct SplinePoint<'a> {
    span: &'a Span,
    #[cfg(test)]
    j: usize,
    u: f64,
    /// dp/du and d²p/du² in plan.
    d1: [f64; 2],
    d2: [f64; 2],
    inv_speed: f64,
}

impl SplinePoint<'_> {
    /// Signed plan curvature (d1 × d2) / |d1|³.
    #[inline(always)]
    fn curvature(&self) -> f64 {
        let inv = self.inv_speed;
        (self.d1[0] * self.d2[1] - self.d1[1] * self.d2[0]) * (inv * inv * inv)
    }
}

/// Walks a spline to ascending arc lengths, each from the point before.
struct Walk<'a, A: Arith> {
    arith: std::marker::PhantomData<A>,
    spline: &'a Spline,
    length_m: f64,
    /// The span walked on, its index, and where it starts and ends.
    span: &'a Span,
    j: usize,
    span_start: f64,
    span_end: f64,
    u: f64,
    s_at_u: f64,
    /// At `u`, once known there.
    slope: Option<Slope>,
    /// The last points solved in this span, newest first, and how many.
    solved: [f64; 3],
    count: usize,
}

impl<'a, A: Arith> Walk<'a, A> {
    #[inline(always)]
    fn new(spline: &'a Spline) -> Walk<'a, A> {
        let span = &spline.spans[0];
        Walk {
            arith: std::marker::PhantomData,
            spline,
            length_m: spline.length_m(),
            span,
            j: 0,
            span_start: 0.0,
            span_end: span.length_m,
            u: 0.0,
            s_at_u: 0.0,
            slope: None,
            solved: [0.0; 3],
            count: 0,
        }
    }

    #[inline(always)]
    fn to(&mut self, target: f64) -> SplinePoint<'a> {
        if self.span_end <= target {
            self.advance(target);
        }
        let span = self.span;
        let mut known_inv = None;
        self.u = if target >= self.length_m {
            span.width
        } else {
            // on the grid's even hops, the parabola through the last three points
            // guesses to ~h³ |d³u/ds³|, and one Newton step lands well below a picometre
            let [a, b, c] = self.solved;
            let guessed = if self.count == 3 && target - self.s_at_u <= 0.5 {
                span.newton_step::<A>((self.u, self.s_at_u), target, A::madd(3.0, a, c - 3.0 * b))
            } else {
                None
            };
            match guessed {
                Some((u, inv)) => {
                    known_inv = Some(inv);
                    u
                }
                None => span.solve_arc_length(self.u, self.s_at_u, target, self.slope),
            }
        };
        self.solved = [self.u, self.solved[0], self.solved[1]];
        self.count = (self.count + 1).min(3);
        self.s_at_u = target;
        let (d1, d2) = span.plan_derivatives::<A>(self.u);
        // 1/σ from the Newton step where it took one: a root and a division
        // at the end of every point held the processor's window up
        let slope = match known_inv {
            Some(inv) => Slope::with(d1, d2, inv),
            None => Slope::at(d1, d2),
        };
        self.slope = Some(slope);
        SplinePoint {
            span,
            #[cfg(test)]
            j: self.j,
            u: self.u,
            d1,
            d2,
            inv_speed: slope.inv_speed,
        }
    }

    /// On to the span that holds `target` (or the last).
    #[cold]
    fn advance(&mut self, target: f64) {
        let last = self.spline.spans.len() - 1;
        while self.j < last && self.span_end <= target {
            self.j += 1;
            self.span = &self.spline.spans[self.j];
            self.span_start = self.span_end;
            self.span_end = self.span_start + self.span.length_m;
            self.u = 0.0;
            self.s_at_u = self.span_start;
            self.slope = None;
            self.count = 0;
        }
    }
}

/// A continuous heading from tangents met in order: the first by atan2, each
/// next one by the turn from the one before, which on the sampling grid is
/// a small angle and needs no atan2.
#[derive(Default)]
struct Heading {
    last: Option<(f64, [f64; 2], f64)>,
}

impl Heading {
    /// The heading of tangent `d`, whose length is 1 / `inv_length`.
    #[inline(always)]
    fn next(&mut self, d: [f64; 2], inv_length: f64) -> f64 {
        let heading = match self.last {
            None => d[1].atan2(d[0]),
            Some((h, p, inv_p)) => h + turn_angle(p, d, inv_p * inv_length),
        };
        self.last = Some((heading, d, inv_length));
        heading
    }
}

/// The signed angle from direction `a` to direction `b`, in (-π, π], where
/// `inv_lengths` is 1 / (|a| |b|): for a small turn, asin of the sine by
/// its series (the tangent cross / dot would take a division, whose wait
/// at the end of every sample held the processor up).
#[inline(always)]
fn turn_angle(a: [f64; 2], b: [f64; 2], inv_lengths: f64) -> f64 {
    let cross = a[0] * b[1] - a[1] * b[0];
    let dot = a[0] * b[0] + a[1] * b[1];
    let sin = cross * inv_lengths;
    if dot > 0.0 && sin.abs() <= 0.03 {
        // the first term left out, 231/13312 x¹³, is below 1e-20 |x|
        let x2 = sin * sin;
        sin * (1.0
            + x2 * (1.0 / 6.0
                + x2 * (3.0 / 40.0
                    + x2 * (5.0 / 112.0 + x2 * (35.0 / 1152.0 + x2 * (63.0 / 2816.0))))))
    } else {
        cross.atan2(dot)
    }
}

/// |p'(u)|² in plan for p(u) = a + b u + c u² + d u³: the quartic
/// Σ (b + 2 c u + 3 d u²)² over x and y, lowest power first.
fn speed_squared_quartic(coef: &[[f64; 3]; 4]) -> [f64; 5] {
    let mut q = [0.0; 5];
    for ((&b, &c), &d) in coef[1][..2].iter().zip(&coef[2][..2]).zip(&coef[3][..2]) {
        q[0] += b * b;
        q[1] += 4.0 * b * c;
        q[2] += 4.0 * c * c + 6.0 * b * d;
        q[3] += 12.0 * c * d;
        q[4] += 9.0 * d * d;
    }
    q
}

/// ∫ f from a to b, b may be below a.
fn integral_signed(f: impl Fn(f64) -> f64, a: f64, b: f64) -> f64 {
    if b >= a {
        integrate(f, a, b)
    } else {
        -integrate(f, b, a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    /// A walk of either arithmetic (fused outside an FMA-compiled function
    /// is the C library's `fma`: slow, and rounded the same).
    enum Walks<'a> {
        Plain(Walk<'a, Plain>),
        Fused(Walk<'a, Fused>),
    }

    impl<'a> Walks<'a> {
        fn new(spline: &'a Spline, fused: bool) -> Walks<'a> {
            if fused {
                Walks::Fused(Walk::new(spline))
            } else {
                Walks::Plain(Walk::new(spline))
            }
        }

        fn to(&mut self, target: f64) -> SplinePoint<'a> {
            match self {
                Walks::Plain(w) => w.to(target),
                Walks::Fused(w) => w.to(target),
            }
        }
    }

    #[test]
    fn line_samples_round_so_the_end_is_a_sample() {
        let t = Route::from_elements("r", vec![Element::line(10.04)])
            .sample(0.1)
            .unwrap();
        assert_eq!(t.segment_count(), 100); // 100.4 rounds to 100
        assert_eq!(*t.s_m.last().unwrap(), 10.04);
        assert_relative_eq!(t.step_m, 0.1004, max_relative = 1e-12);
        assert_relative_eq!(*t.x_m.last().unwrap(), 10.04, max_relative = 1e-12);
        assert!(t.curvature_per_m.iter().all(|&k| k == 0.0));
    }

    #[test]
    fn arc_closes_a_circle() {
        let r = 20.0;
        let t = Route::from_elements("c", vec![Element::arc(2.0 * PI * r, r, Direction::Left)])
            .sample(0.1)
            .unwrap();
        assert_relative_eq!(*t.x_m.last().unwrap(), 0.0, epsilon = 1e-9);
        assert_relative_eq!(*t.y_m.last().unwrap(), 0.0, epsilon = 1e-9);
        assert_relative_eq!(
            *t.heading_rad.last().unwrap(),
            2.0 * PI,
            max_relative = 1e-12
        );
        // every sample lies on the circle about (0, R)
        for i in 0..t.sample_count() {
            assert_relative_eq!(t.x_m[i].hypot(t.y_m[i] - r), r, max_relative = 1e-12);
        }
        assert!(
            t.curvature_per_m
                .iter()
                .all(|&k| (k - 1.0 / r).abs() < 1e-15)
        );
    }

    #[test]
    fn right_arc_turns_clockwise() {
        let t = Route::from_elements("c", vec![Element::arc(10.0, 10.0, Direction::Right)])
            .sample(0.1)
            .unwrap();
        assert!(t.curvature_per_m[5] < 0.0);
        assert_relative_eq!(*t.heading_rad.last().unwrap(), -1.0, max_relative = 1e-12);
        assert!(*t.y_m.last().unwrap() < 0.0);
    }

    #[test]
    fn clothoid_curvature_is_linear_and_matches_fresnel_series() {
        // from straight to R = 50 over 40 m: A^2 = R L = 2000
        let (l, r) = (40.0, 50.0);
        let t = Route::from_elements(
            "k",
            vec![Element::clothoid(l, None, Some(r), Direction::Left)],
        )
        .sample(0.01)
        .unwrap();
        let mid = t.sample_count() / 2;
        assert_relative_eq!(t.curvature_per_m[mid], 0.5 / r, max_relative = 1e-9);
        assert_relative_eq!(
            *t.heading_rad.last().unwrap(),
            l / (2.0 * r),
            max_relative = 1e-12
        );
        // x = L (1 - θ²/10 + θ⁴/216), y = L (θ/3 - θ³/42 + θ⁵/1320), θ = L / 2R
        let th: f64 = l / (2.0 * r);
        let x = l * (1.0 - th.powi(2) / 10.0 + th.powi(4) / 216.0 - th.powi(6) / 9360.0);
        let y = l * (th / 3.0 - th.powi(3) / 42.0 + th.powi(5) / 1320.0 - th.powi(7) / 75600.0);
        assert_relative_eq!(*t.x_m.last().unwrap(), x, max_relative = 1e-9);
        assert_relative_eq!(*t.y_m.last().unwrap(), y, max_relative = 1e-8);
    }

    #[test]
    fn curvature_jump_uses_the_larger_side_for_the_limit() {
        let t = Route::from_elements(
            "j",
            vec![
                Element::line(5.0),
                Element::arc(5.0, 10.0, Direction::Left),
                Element::line(5.0),
            ],
        )
        .sample(0.1)
        .unwrap();
        assert_eq!(t.curvature_per_m[50], 0.1); // the arc begins at sample 50
        assert_eq!(t.limit_curvature_per_m[50], 0.1);
        assert_eq!(t.curvature_per_m[100], 0.0); // the line begins at sample 100
        assert_eq!(t.limit_curvature_per_m[100], 0.1); // but the arc ends there
        assert_eq!(t.limit_curvature_per_m[101], 0.0);
        assert_eq!(t.segment_curvature_per_m[49], 0.0);
        assert_eq!(t.segment_curvature_per_m[50], 0.1);
        assert_eq!(t.segment_curvature_per_m[99], 0.1);
        assert_eq!(t.segment_curvature_per_m[100], 0.0);
    }

    #[test]
    fn grade_gives_elevation() {
        let t = Route::from_elements(
            "g",
            vec![
                Element::line(100.0).with_grade_permille(20.0),
                Element::line(50.0).with_grade_permille(-10.0),
            ],
        )
        .sample(0.5)
        .unwrap();
        assert_relative_eq!(t.z_m[200], 2.0, max_relative = 1e-12);
        assert_relative_eq!(*t.z_m.last().unwrap(), 1.5, max_relative = 1e-12);
        assert_eq!(t.grade[199], 0.02);
        assert_eq!(t.grade[200], -0.01);
    }

    #[test]
    fn spline_through_two_points_is_a_straight() {
        let t = Route::from_waypoints_2d("w", &[[0.0, 0.0], [30.0, 40.0]])
            .sample(0.1)
            .unwrap();
        assert_relative_eq!(t.length_m, 50.0, max_relative = 1e-14);
        assert!(t.curvature_per_m.iter().all(|k| k.abs() < 1e-12));
        assert_relative_eq!(t.x_m[250], 15.0, max_relative = 1e-12);
        assert_relative_eq!(
            t.heading_rad[0],
            (40.0f64).atan2(30.0),
            max_relative = 1e-12
        );
    }

    #[test]
    fn spline_interpolates_and_samples_at_true_arc_length() {
        let pts: Vec<[f64; 2]> = vec![
            [0.0, 0.0],
            [20.0, 5.0],
            [40.0, -3.0],
            [55.0, 10.0],
            [60.0, 30.0],
        ];
        let route = Route::from_waypoints_2d("w", &pts);
        let t = route.sample(0.05).unwrap();
        // each sample is step_m of arc length from the previous: check by a fine polyline
        let fine = route.sample(0.001).unwrap();
        let poly: f64 = (1..fine.sample_count())
            .map(|i| (fine.x_m[i] - fine.x_m[i - 1]).hypot(fine.y_m[i] - fine.y_m[i - 1]))
            .sum();
        // a polyline at 1 mm under-measures by ~ L κ² h² / 24, far below 1e-6
        assert_relative_eq!(poly, t.length_m, max_relative = 1e-7);
        // every waypoint lies on the sampled curve
        for p in &pts {
            let d = (0..fine.sample_count())
                .map(|i| (fine.x_m[i] - p[0]).hypot(fine.y_m[i] - p[1]))
                .fold(f64::MAX, f64::min);
            assert!(d < 1e-3, "waypoint {p:?} is {d} m from the curve");
        }
    }

    #[test]
    fn spline_samples_are_evenly_spaced_in_arc_length() {
        // consecutive samples on a curve of curvature κ are a chord ds (1 - κ² ds² / 24) apart
        let pts: Vec<[f64; 2]> = vec![
            [0.0, 0.0],
            [20.0, 5.0],
            [40.0, -3.0],
            [55.0, 10.0],
            [60.0, 30.0],
            [45.0, 45.0],
        ];
        let t = Route::from_waypoints_2d("w", &pts).sample(0.1).unwrap();
        let ds = t.step_m;
        let mut worst = 0.0f64;
        for i in 1..t.sample_count() {
            let chord = (t.x_m[i] - t.x_m[i - 1]).hypot(t.y_m[i] - t.y_m[i - 1]);
            let k = 0.5 * (t.curvature_per_m[i] + t.curvature_per_m[i - 1]);
            let want = ds * (1.0 - k * k * ds * ds / 24.0);
            worst = worst.max(((chord - want) / ds).abs());
        }
        // 1e-7 of a step is 10 nm: the next terms of the chord series, not misplacement
        assert!(worst < 1e-7, "worst spacing error {worst}");
    }

    /// The walk's 1/σ (from its Newton step's series, or a root where it
    /// fell back) and its headings (summed small turns) against the direct
    /// formulas at the same points: 1/|dp/du| and atan2 of the tangent. On
    /// synthesized routes, and on three-point splines that turn back by
    /// 150–178°, where the plan speed dips and a slope taken from the speed
    /// quartic lost up to 1e-13 to cancellation (1.4e-14 on these: the
    /// test failed; 1.6e-15 from p').
    #[test]
    fn walked_slopes_and_headings_are_the_direct_ones() {
        let routes = crate::synth::routes(
            12,
            22,
            &crate::synth::SynthOptions {
                min_length_m: 50.0,
                max_length_m: 400.0,
                waypoint_share: 1.0,
            },
        );
        let mut splines: Vec<Vec<[f64; 3]>> = routes
            .iter()
            .map(|r| match &r.geometry {
                Geometry::Waypoints(points) => points.clone(),
                _ => panic!("waypoints asked for"),
            })
            .collect();
        let mut rng = crate::synth::Rng::new(3);
        while splines.len() < 12 + 200 {
            let (a, b) = (rng.uniform(0.5, 30.0), rng.uniform(0.5, 30.0));
            let turn = rng.uniform(2.6, 3.1);
            let points = vec![
                [0.0, 0.0, 0.0],
                [a, 0.0, 0.0],
                [a + b * turn.cos(), b * turn.sin(), 1.0],
            ];
            if Spline::new(&RouteId::from("sharp"), &points).is_ok() {
                splines.push(points);
            }
        }
        let (mut worst_inv, mut worst_heading) = (0.0f64, 0.0f64);
        for (points, fused) in splines.iter().flat_map(|p| [(p, false), (p, true)]) {
            let spline = Spline::new(&RouteId::from("w"), points).unwrap();
            for hop in [0.01, 0.05, 0.1, 0.3] {
                let mut walk = Walks::new(&spline, fused);
                let mut heading = Heading::default();
                let mut direct_last: Option<f64> = None;
                let n = (spline.length_m() / hop) as usize;
                for k in 0..n {
                    let p = walk.to(k as f64 * hop);
                    let speed = p.d1[0].hypot(p.d1[1]);
                    worst_inv = worst_inv.max((p.inv_speed * speed - 1.0).abs());
                    let walked = heading.next([p.d1[0], p.d1[1]], p.inv_speed);
                    let raw = p.d1[1].atan2(p.d1[0]);
                    let direct = direct_last.map_or(raw, |last| unwrap_angle(last, raw));
                    direct_last = Some(direct);
                    worst_heading = worst_heading.max((walked - direct).abs());
                }
            }
        }
        assert!(worst_inv < 1e-14, "worst relative 1/σ error {worst_inv:e}");
        assert!(
            worst_heading < 1e-12,
            "worst heading error {worst_heading:e} rad"
        );
    }

    /// The walk's points lie at their arc lengths: from each span's start,
    /// the adaptive integrals over the hops between the solved parameters add
    /// up to every target within 1e-11 m. On the grid's hops (the samples'
    /// and the middles' walks at 0.1 m, and 0.05 m) that is the parabola's
    /// guess and one Newton step; on a span's first hops, the Taylor guess; on
    /// 0.3 m hops, the same within the Newton check. Tight and gentle
    /// synthesized routes.
    #[test]
    fn spline_walk_lands_at_true_arc_length() {
        let routes = crate::synth::routes(
            12,
            21,
            &crate::synth::SynthOptions {
                min_length_m: 50.0,
                max_length_m: 400.0,
                waypoint_share: 1.0,
            },
        );
        let mut worst = 0.0f64;
        for (route, fused) in routes.iter().flat_map(|r| [(r, false), (r, true)]) {
            let Geometry::Waypoints(points) = &route.geometry else {
                panic!("waypoints asked for")
            };
            let spline = Spline::new(&RouteId::from("w"), points).unwrap();
            for (hop, offset) in [(0.1, 0.0), (0.1, 0.05), (0.05, 0.0), (0.3, 0.0)] {
                let mut walk = Walks::new(&spline, fused);
                let n = ((spline.length_m() - offset) / hop) as usize;
                // the true arc length at the last solved point, and where it is
                let (mut span, mut u_last, mut s_true) = (0, 0.0, 0.0);
                for k in 0..n {
                    let target = offset + k as f64 * hop;
                    let p = walk.to(target);
                    while span < p.j {
                        let rest = integrate(
                            |x| spline.spans[span].plan_speed(x),
                            u_last,
                            spline.spans[span].width,
                        );
                        (s_true, span, u_last) = (s_true + rest, span + 1, 0.0);
                    }
                    s_true += integrate(|x| spline.spans[span].plan_speed(x), u_last, p.u);
                    u_last = p.u;
                    worst = worst.max((s_true - target).abs());
                }
            }
        }
        assert!(worst < 1e-11, "worst arc-length error {worst:e} m");
    }

    #[test]
    fn too_many_waypoints_are_refused_before_any_work() {
        let points: Vec<[f64; 3]> = (0..=MAX_WAYPOINTS).map(|k| [k as f64, 0.0, 0.0]).collect();
        let err = Route::from_waypoints("many", points)
            .sample(1.0)
            .unwrap_err()
            .to_string();
        assert_eq!(
            err,
            "route \"many\": 1000001 waypoints given, at most 1000000 are accepted"
        );
    }

    #[test]
    fn waypoints_that_double_back_are_refused_not_hung() {
        for pts in [
            vec![[0.0, 0.0], [10.0, 0.0], [5.0, 0.0]],
            vec![[0.0, 0.0], [10.0, 0.0], [9.999, 0.0], [20.0, 0.0]],
        ] {
            let err = Route::from_waypoints_2d("cusp", &pts)
                .sample(0.1)
                .unwrap_err();
            assert!(
                matches!(err.kind(), ErrorKind::WaypointCusp { index, .. } if index + 1 < pts.len()),
                "{err}"
            );
            assert!(err.to_string().contains("turns back on itself"), "{err}");
        }
    }

    #[test]
    fn spline_arc_length_integration_is_below_1e_minus_6() {
        // compare the adaptive Gauss-Legendre span lengths with a composite Simpson rule at 200k panels
        let pts = [
            [0.0, 0.0, 0.0],
            [10.0, 30.0, 1.0],
            [50.0, 20.0, 2.0],
            [60.0, -40.0, 0.0],
        ];
        let spline = Spline::new(&RouteId::from("w"), &pts).unwrap();
        for j in 0..3 {
            let h = spline.spans[j].width;
            let m = 200_000;
            let dx = h / m as f64;
            let mut simpson = spline.spans[j].plan_speed(0.0) + spline.spans[j].plan_speed(h);
            for k in 1..m {
                simpson +=
                    if k % 2 == 1 { 4.0 } else { 2.0 } * spline.spans[j].plan_speed(k as f64 * dx);
            }
            simpson *= dx / 3.0;
            assert_relative_eq!(spline.spans[j].length_m, simpson, max_relative = 1e-10);
        }
    }

    #[test]
    fn spline_on_a_circle_has_its_curvature() {
        let r = 25.0;
        let pts: Vec<[f64; 2]> = (0..=72)
            .map(|k| {
                let a = k as f64 * 2.0 * PI / 72.0;
                [r * a.sin(), r * (1.0 - a.cos())]
            })
            .collect();
        let t = Route::from_waypoints_2d("o", &pts).sample(0.1).unwrap();
        assert_relative_eq!(t.length_m, 2.0 * PI * r, max_relative = 1e-4);
        // away from the natural ends the curvature is 1/R
        let n = t.sample_count();
        for i in n / 4..3 * n / 4 {
            assert_relative_eq!(t.curvature_per_m[i], 1.0 / r, max_relative = 2e-3);
        }
        assert_relative_eq!(
            *t.heading_rad.last().unwrap() - t.heading_rad[0],
            2.0 * PI,
            max_relative = 1e-2
        );
    }

    #[test]
    fn spline_with_elevation_has_grade() {
        let t = Route::from_waypoints("z", vec![[0.0, 0.0, 0.0], [100.0, 0.0, 3.0]])
            .sample(0.1)
            .unwrap();
        assert_relative_eq!(t.grade[300], 0.03, max_relative = 1e-12);
        assert_relative_eq!(t.length_m, 100.0, max_relative = 1e-14);
    }

    #[test]
    fn bad_geometry_is_named() {
        let msg = |r: Route| r.sample(0.1).unwrap_err().to_string();
        assert_eq!(
            msg(Route::from_waypoints_2d("a", &[[0.0, 0.0]])),
            "route \"a\": 1 waypoint(s) given, at least 2 are needed"
        );
        assert_eq!(
            msg(Route::from_waypoints_2d(
                "b",
                &[[0.0, 0.0], [1.0, f64::NAN]]
            )),
            "route \"b\": waypoint 1 has a non-finite coordinate y = NaN"
        );
        assert!(
            msg(Route::from_waypoints_2d(
                "c",
                &[[0.0, 0.0], [5.0, 0.0], [5.0, 0.0]]
            ))
            .starts_with("route \"c\": waypoint 2 (5, 0) is 0e0 m from waypoint 1")
        );
        assert_eq!(
            msg(Route::from_elements(
                "d",
                vec![
                    Element::line(10.0),
                    Element::arc(5.0, -3.0, Direction::Left)
                ]
            )),
            "route \"d\": element 1 (arc): radius_m = -3 must be finite and positive"
        );
        assert_eq!(
            msg(Route::from_elements("e", vec![Element::line(0.0)])),
            "route \"e\": element 0 (line): length_m = 0 must be finite and positive"
        );
        assert!(
            msg(Route::from_elements(
                "f",
                vec![Element::clothoid(5.0, None, Some(0.0), Direction::Left)]
            ))
            .starts_with(
                "route \"f\": element 0 (clothoid): end_radius_m = 0 must be finite and positive"
            )
        );
        assert_eq!(
            msg(Route::from_elements("g", vec![])),
            "route \"g\": no elements given"
        );
        let err = Route::from_elements("h", vec![Element::line(1.0)])
            .sample(0.8)
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("route \"h\": step_m = 0.8 must be at most half the route length"),
            "{err}"
        );
        let err = Route::from_elements("i", vec![Element::line(1.0)])
            .sample(-0.1)
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("route \"i\": step_m = -0.1 must be finite and positive"),
            "{err}"
        );
    }

    /// The summary sampler's columns are the general sampler's, bit for bit,
    /// at every step in `steps`.
    /// Both ways: with the processor's wide and fused variants where it has
    /// them, and with the plain code throughout.
    fn assert_summary_is_general(route: &Route, steps: &[f64]) {
        assert_summary_is_general_here(route, steps);
        arith::with_plain(|| assert_summary_is_general_here(route, steps));
    }

    fn assert_summary_is_general_here(route: &Route, steps: &[f64]) {
        let mut scratch = Track::default();
        for &step in steps {
            let full = route.sample_without_positions(step).unwrap();
            route
                .prepare()
                .unwrap()
                .sample_for_summary_into(step, &mut scratch)
                .unwrap();
            let id = format!("{} at {step} m", route.id);
            assert_eq!(scratch.z_m, full.z_m, "{id}");
            assert_eq!(scratch.heading_rad, full.heading_rad, "{id}");
            assert_eq!(
                scratch.limit_curvature_per_m, full.limit_curvature_per_m,
                "{id}"
            );
            assert_eq!(
                scratch.segment_curvature_per_m, full.segment_curvature_per_m,
                "{id}"
            );
            assert_eq!(
                scratch.segment_max_curvature_per_m, full.segment_max_curvature_per_m,
                "{id}"
            );
            assert_eq!(scratch.speed_zones, full.speed_zones, "{id}");
            assert_eq!(
                (scratch.length_m, scratch.step_m),
                (full.length_m, full.step_m)
            );
            for i in [0, full.segment_count() / 2, full.segment_count()] {
                assert_eq!(scratch.s_at(i), full.s_m[i], "{id}");
            }
        }
    }

    /// The summary's element loops give the general sampler's columns bit
    /// for bit: on synthesized element routes at several steps (joints on,
    /// near and between samples) and on the network example's link chains.
    #[test]
    fn summary_columns_are_the_general_samplers() {
        let mut routes = crate::synth::routes(
            40,
            5,
            &crate::synth::SynthOptions {
                min_length_m: 20.0,
                max_length_m: 800.0,
                waypoint_share: 0.0,
            },
        );
        let network = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/examples/network.json"
        );
        let input = crate::network::Input::from_path(network, None).unwrap();
        routes.extend(input.routes.into_iter().map(|r| r.unwrap()));
        for route in &routes {
            assert_summary_is_general(route, &[0.1, 0.25, 1.0, 3.7]);
        }
    }

    /// The FMA-compiled spline sampler (where this processor has FMA) and
    /// the plain one differ by rounding only: here 1e-13 m in x, 9e-15 rad
    /// in heading, 2e-16 1/m in curvature. Where it has no FMA, both runs
    /// take the plain one and agree exactly.
    #[test]
    fn fused_and_plain_sampling_agree() {
        let routes = crate::synth::routes(
            30,
            9,
            &crate::synth::SynthOptions {
                min_length_m: 20.0,
                max_length_m: 2000.0,
                waypoint_share: 1.0,
            },
        );
        let mut worst = [0.0f64; 4];
        for route in routes.iter().chain(&mixed_chains(20, 4)) {
            for step in [0.1, 0.37] {
                let fused = route.sample(step).unwrap();
                let plain = arith::with_plain(|| route.sample(step).unwrap());
                let columns = [
                    (&fused.x_m, &plain.x_m),
                    (&fused.heading_rad, &plain.heading_rad),
                    (&fused.curvature_per_m, &plain.curvature_per_m),
                    (
                        &fused.segment_curvature_per_m,
                        &plain.segment_curvature_per_m,
                    ),
                ];
                for (w, (a, b)) in worst.iter_mut().zip(columns) {
                    assert_eq!(a.len(), b.len());
                    for (x, y) in a.iter().zip(b) {
                        *w = w.max((x - y).abs());
                    }
                }
            }
        }
        let [x, heading, curvature, middles] = worst;
        // where the fused build runs, it must be what ran
        #[cfg(target_arch = "x86_64")]
        let fused_ran = arith::fused_available();
        #[cfg(not(target_arch = "x86_64"))]
        let fused_ran = false;
        assert_eq!(
            worst.iter().any(|&w| w > 0.0),
            fused_ran,
            "fused and plain runs differ exactly where the fused build runs: {worst:?}"
        );
        assert!(x < 1e-10, "x differs by {x:e} m");
        assert!(heading < 1e-12, "heading differs by {heading:e} rad");
        assert!(curvature < 1e-14, "curvature differs by {curvature:e} 1/m");
        assert!(
            middles < 1e-14,
            "segment curvature differs by {middles:e} 1/m"
        );
    }

    /// Chains of links laid end to end along a synthesized element route:
    /// each link one or two of its elements, as those elements or as
    /// waypoints on them every 0.5–2 m; some lines split around a piece of
    /// 1–40 cm that is its own link (a 2-point spline or a line); some links
    /// with their own top speed. Chains whose joints fail the kink check
    /// (a natural spline's end tangent) are left out.
    fn mixed_chains(count: usize, seed: u64) -> Vec<Route> {
        let mut rng = crate::synth::Rng::new(seed);
        let mut out = Vec::new();
        for c in 0..count {
            let target = rng.uniform(20.0, 150.0);
            let elements = crate::synth::elements(&mut rng, target);
            let whole = Route::from_elements("whole", elements.clone());
            let track = whole.sample(0.005).unwrap();
            let at = |s: f64| {
                let i = ((s / track.step_m).round() as usize).min(track.segment_count());
                (
                    [track.x_m[i], track.y_m[i], track.z_m[i]],
                    track.heading_rad[i],
                )
            };
            let pose = |s: f64| {
                let ([x_m, y_m, z_m], heading_rad) = at(s);
                Pose {
                    x_m,
                    y_m,
                    z_m,
                    heading_rad,
                }
            };
            let mut links = Vec::new();
            let mut push = |geometry: Geometry, rng: &mut crate::synth::Rng| {
                let max_speed_mps = (rng.unit() < 0.2).then_some(6.0);
                links.push(Link {
                    id: format!("l{}", links.len()),
                    geometry,
                    max_speed_mps,
                });
            };
            let (mut e, mut s0) = (0, 0.0);
            while e < elements.len() {
                let el = &elements[e];
                if el.kind == ElementKind::Line && el.length_m > 1.0 && rng.unit() < 0.4 {
                    let (a, tiny) = (rng.uniform(0.2, el.length_m - 0.6), rng.uniform(0.01, 0.4));
                    let rest = el.length_m - a - tiny;
                    let line = |len: f64| Element::line(len).with_grade_permille(el.grade_permille);
                    push(
                        Geometry::Elements {
                            start: pose(s0),
                            elements: vec![line(a)],
                        },
                        &mut rng,
                    );
                    push(
                        if rng.unit() < 0.5 {
                            Geometry::Waypoints(vec![at(s0 + a).0, at(s0 + a + tiny).0])
                        } else {
                            Geometry::Elements {
                                start: pose(s0 + a),
                                elements: vec![line(tiny)],
                            }
                        },
                        &mut rng,
                    );
                    push(
                        Geometry::Elements {
                            start: pose(s0 + a + tiny),
                            elements: vec![line(rest)],
                        },
                        &mut rng,
                    );
                    s0 += el.length_m;
                    e += 1;
                    continue;
                }
                let g = if rng.unit() < 0.5 { 1 } else { 2 }.min(elements.len() - e);
                let group = elements[e..e + g].to_vec();
                let s1 = s0 + group.iter().map(|el| el.length_m).sum::<f64>();
                if rng.unit() < 0.5 {
                    push(
                        Geometry::Elements {
                            start: pose(s0),
                            elements: group,
                        },
                        &mut rng,
                    );
                } else {
                    let spacing = rng.uniform(0.5, 2.0);
                    let n = ((s1 - s0) / spacing).ceil().max(1.0) as usize;
                    let points = (0..=n)
                        .map(|q| at(s0 + (s1 - s0) * q as f64 / n as f64).0)
                        .collect();
                    push(Geometry::Waypoints(points), &mut rng);
                }
                (e, s0) = (e + g, s1);
            }
            let route = Route {
                id: format!("chain-{c}"),
                geometry: Geometry::Chain(links),
                max_speed_mps: None,
            };
            if route.prepare().is_ok() {
                out.push(route);
            }
        }
        out
    }

    /// The summary's loops (elements and spline) give the general sampler's
    /// columns bit for bit on chains that mix curved splines and elements,
    /// with links shorter than a step, at steps from 5 cm to 3.7 m.
    #[test]
    fn summary_columns_match_on_mixed_chains() {
        let routes = mixed_chains(40, 77);
        assert!(
            routes.len() >= 20,
            "only {} chains passed the joint check",
            routes.len()
        );
        for route in &routes {
            assert_summary_is_general(route, &[0.05, 0.1, 0.37, 1.0, 3.7]);
        }
    }

    /// A spline link shorter than half a step between grid points (it holds
    /// no grid point and starts on a middle) once made the summary panic.
    #[test]
    fn a_spline_link_between_grid_points_is_sampled() {
        let line = |id: &str, x: f64, len: f64| Link {
            id: id.into(),
            geometry: Geometry::Elements {
                start: Pose {
                    x_m: x,
                    ..Pose::default()
                },
                elements: vec![Element::line(len)],
            },
            max_speed_mps: None,
        };
        let route = Route {
            id: "r".into(),
            geometry: Geometry::Chain(vec![
                line("a", 0.0, 2.25),
                Link {
                    id: "b".into(),
                    geometry: Geometry::Waypoints(vec![[2.25, 0.0, 0.0], [2.35, 0.0, 0.0]]),
                    max_speed_mps: None,
                },
                line("c", 2.35, 10.0),
            ]),
            max_speed_mps: None,
        };
        assert_summary_is_general(&route, &[1.0]);
    }

    /// Headings stay continuous across the joint after a spline link whose
    /// heading passes ±π (its end heading was taken as atan2 gives it, a
    /// whole turn off the samples'), and the evaluation does not depend on
    /// which way the layout points.
    #[test]
    fn headings_stay_continuous_past_pi_across_links() {
        use crate::{Driving, Settings, evaluate_route};
        let layout = |turn: f64| {
            // a 30° left curve of R = 40 m starting at heading 170° + turn, then a line
            let h0 = 170f64.to_radians() + turn;
            let points: Vec<[f64; 3]> = (0..=10)
                .map(|q| {
                    let a = h0 + 30f64.to_radians() * q as f64 / 10.0;
                    let (cx, cy) = (-40.0 * h0.sin(), 40.0 * h0.cos());
                    [cx + 40.0 * a.sin(), cy - 40.0 * a.cos(), 0.0]
                })
                .collect();
            let end = *points.last().unwrap();
            let spline = Link {
                id: "curve".into(),
                geometry: Geometry::Waypoints(points),
                max_speed_mps: None,
            };
            let prepared = Prepared::new(&RouteId::link("curve"), &spline.geometry).unwrap();
            let p = prepared.point_at(prepared.length_m());
            let line = Link {
                id: "line".into(),
                geometry: Geometry::Elements {
                    start: Pose {
                        x_m: end[0],
                        y_m: end[1],
                        z_m: 0.0,
                        heading_rad: p.heading,
                    },
                    elements: vec![Element::line(50.0)],
                },
                max_speed_mps: None,
            };
            Route {
                id: "r".into(),
                geometry: Geometry::Chain(vec![spline, line]),
                max_speed_mps: None,
            }
        };
        let (across, turned) = (layout(0.0), layout(-1.0));
        let track = across.sample(0.1).unwrap();
        let jump = track
            .heading_rad
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0, f64::max);
        assert!(jump < 0.01, "heading jumps by {jump} rad between samples");
        let settings = Settings::default();
        let a = evaluate_route(&across, &settings, &Driving::MinimumTime, false).unwrap();
        let b = evaluate_route(&turned, &settings, &Driving::MinimumTime, false).unwrap();
        let rel = (a.summary.energy_motoring_j - b.summary.energy_motoring_j).abs()
            / b.summary.energy_motoring_j;
        assert!(
            rel < 1e-9,
            "motoring {} vs {}",
            a.summary.energy_motoring_j,
            b.summary.energy_motoring_j
        );
    }
}

//! Sampling: the uniform grid over a route's parts, the points evaluated on
//! it, and the joints between parts and elements that the speed limit and
//! the loss map's range check must see.

use super::alignment::Alignment;
use super::route::{Geometry, PreparedRoute, Route, SpeedZone};
use super::spline::Spline;
use super::track::{Spacing, Track, segment_count};
use crate::arith::fmax;
use crate::error::{ErrorKind, Result, RouteId};
use crate::numeric::{partition_index, unwrap_angle, within};

/// One evaluated point of a centerline.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Point {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) z: f64,
    pub(super) heading: f64,
    /// Signed curvature just after the point (the element that begins there).
    pub(super) curvature: f64,
    /// Signed curvature just before it (differs from `curvature` on a joint with a jump).
    pub(super) left_curvature: f64,
    pub(super) grade: f64,
}

/// What an evaluation needs: positions or not, and which of the requested
/// points are samples (the others are segment middles, which need only
/// their curvature).
#[derive(Debug, Clone, Copy)]
pub(super) struct Want {
    pub(super) positions: bool,
    /// Index parity of the samples among the requested points.
    sample_parity: usize,
}

impl Want {
    pub(super) fn is_sample(self, idx: usize) -> bool {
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
/// is called, not inlined, once per grid point.
pub(super) trait Sink {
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
pub(super) enum Prepared {
    Alignment(Alignment),
    Spline(Spline),
}

impl Prepared {
    pub(super) fn new(id: &RouteId, geometry: &Geometry) -> Result<Prepared> {
        Ok(match geometry {
            Geometry::Waypoints(points) => Prepared::Spline(Spline::new(id, points)?),
            Geometry::Elements { start, elements } => {
                Prepared::Alignment(Alignment::new(id, *start, elements)?)
            }
            Geometry::Chain(_) => {
                return Err(ErrorKind::ChainInLink { route: id.clone() }.into());
            }
        })
    }

    pub(super) fn length_m(&self) -> f64 {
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
            Prepared::Alignment(a) => a.joints(),
            Prepared::Spline(_) => Vec::new(),
        }
    }

    pub(super) fn point_at(&self, s: f64) -> Point {
        let mut out = Last(Point::default());
        self.eval(&[s], Want::ONE, &mut out);
        out.0
    }
}

/// The sampling grid: samples at even indices k (s = k ds / 2), segment
/// middles at odd ones, the last sample exactly at the end and the last
/// middle halfway to it.
#[derive(Clone, Copy)]
pub(super) struct Grid {
    half: f64,
    n: usize,
    length_m: f64,
    /// s of the last segment's middle.
    last_middle_m: f64,
    /// The first grid index not at k ds / 2: the last sample, or the last
    /// middle when the last segment has a length of its own.
    first_special: usize,
}

impl Grid {
    fn new(t: &Track, n: usize) -> Grid {
        let half = t.step_m / 2.0;
        let last_middle_m = if t.last_step_differs() {
            0.5 * ((2 * (n - 1)) as i64 as f64 * half + t.length_m)
        } else {
            (2 * n - 1) as i64 as f64 * half
        };
        Grid {
            half,
            n,
            length_m: t.length_m,
            last_middle_m,
            first_special: if t.last_step_differs() {
                2 * n - 1
            } else {
                2 * n
            },
        }
    }

    #[inline(always)]
    fn s(self, k: usize) -> f64 {
        if k >= self.first_special {
            if k == 2 * self.n {
                self.length_m
            } else {
                self.last_middle_m
            }
        } else {
            // through i64, which converts in one instruction where usize takes
            // several; the same value, as a grid index is far below 2^53
            k as i64 as f64 * self.half
        }
    }

    /// The first grid index in `lo..hi` where `pred` holds, `hi` if none;
    /// `pred` must be false and then true along the grid.
    pub(super) fn first(self, lo: usize, hi: usize, pred: impl Fn(f64) -> bool) -> usize {
        partition_index(lo, hi, |k| !pred(self.s(k)))
    }
}

/// A sample whose curvature before it differs from the one after it (a
/// joint with a jump): its index and |κ| on the side before.
pub(super) type JointSample = (usize, f64);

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

/// Samples parts laid end to end on one grid over their total length,
/// spaced as `spacing` says.
///
/// The grid has the samples at i ds and, between them, the segment middles
/// at (i + ½) ds (the last sample at the end, the last middle halfway to
/// it). A sample on a joint belongs to the part that begins there and its
/// speed-limit curvature is the larger of the two sides; headings are made
/// continuous across joints; each part's own top speed becomes a speed zone.
///
/// With `keep`, what the parts leave is kept in it for the next route, and
/// the parts before the one it names are taken from it: `t` holds the
/// previous route's columns, which shared those parts (see [`Sampled`]).
pub(super) fn sample_parts(
    route: &str,
    parts: &[(Prepared, Option<f64>)],
    (step_m, spacing): (f64, Spacing),
    positions: bool,
    trace_columns: bool,
    mut t: Track,
    mut keep: Option<(&mut Sampled, usize)>,
) -> Result<Track> {
    let lengths: Vec<f64> = parts.iter().map(|(p, _)| p.length_m()).collect();
    let length_m: f64 = lengths.iter().sum();
    let n = segment_count(route, length_m, step_m)?;
    // where to go on from what the last route left, if anywhere
    let resume = match &keep {
        Some((kept, shared)) if !positions && !trace_columns => {
            kept.resume_point(parts, &lengths, *shared, n)
        }
        _ => Resume::Afresh,
    };
    let (first_part, mark) = match (&keep, resume) {
        (Some((kept, _)), Resume::AtPart(p) | Resume::Inside { part: p, .. }) => (p, kept.marks[p]),
        _ => (0, PartMark::default()),
    };
    // the samples and segment middles kept
    let kept_columns = match resume {
        Resume::Afresh => None,
        Resume::AtPart(_) => Some((mark.samples, mark.middles)),
        Resume::Inside { sample, .. } => Some((sample, sample)),
    };
    if let Some(columns) = kept_columns {
        t.resume(route, length_m, n, (spacing, step_m), columns, mark.zones);
    } else {
        t.reset(
            route,
            length_m,
            n,
            (spacing, step_m),
            positions,
            trace_columns,
        );
    }
    let grid = Grid::new(&t, n);
    // how near a grid point is to a joint to count as on it: relative to the
    // route's length, or, spaced from the start, to the distance from the
    // start, so that routes sharing a start agree on what they share
    let joint_tol = |s: f64| match spacing {
        Spacing::Even => 1e-9 * length_m.max(1.0),
        Spacing::FromStart => 1e-9 * s.max(1.0),
    };
    let (mut joints, mut between) = match &mut keep {
        Some((kept, _)) => (
            std::mem::take(&mut kept.joints),
            std::mem::take(&mut kept.between),
        ),
        None => (Vec::new(), Vec::new()),
    };
    // the joints of the samples kept (they come in order of their sample)
    let samples_kept = kept_columns.map_or(0, |(samples, _)| samples);
    while joints.last().is_some_and(|&(i, _)| i >= samples_kept) {
        joints.pop();
    }
    between.truncate(mark.between);
    // The speed limit at a sample takes the larger |κ| of its two sides; a joint
    // between two samples (and so any element shorter than a step) lends both
    // of its sides to both samples around it (below). Where the curvature is
    // continuous the samples' own values stand, which keeps the profile second
    // order in the step. Each segment's largest |κ| (ends, middle, joints
    // inside) is kept for the loss map's range check.
    let mut b = TrackBuilder {
        t,
        joints,
        kk: 0,
        k_first: 0,
        joint_left: None,
        offset: mark.offset,
        positions,
        trace_columns,
        grid,
    };
    let mut local = Vec::new();
    let (mut k, mut start) = (mark.k, mark.start_m);
    if let Some((kept, _)) = &mut keep {
        // inside a part, its own mark stays
        let inside = matches!(resume, Resume::Inside { .. });
        kept.marks.truncate(first_part + usize::from(inside));
    }
    for (p, (part, max_speed)) in parts.iter().enumerate().skip(first_part) {
        // going on inside the part: from that sample, with the part's own offset
        let inside = match resume {
            Resume::Inside { sample, .. } if p == first_part => Some(2 * sample),
            _ => None,
        };
        if let (Some((kept, _)), None) = (&mut keep, inside) {
            kept.marks.push(PartMark {
                k,
                start_m: start,
                offset: b.offset,
                own_offset: 0.0,
                samples: b.t.z_m.len(),
                middles: b.t.segment_curvature_per_m.len(),
                between: between.len(),
                zones: b.t.speed_zones.len(),
            });
        }
        let end = start + lengths[p];
        let k_first = inside.unwrap_or(k);
        k = if p + 1 == parts.len() {
            2 * n + 1
        } else {
            grid.first(k_first, 2 * n + 1, |s| s >= end - joint_tol(end))
        };
        // continuous heading across the joint, and its other side's curvature
        b.joint_left = None;
        if inside.is_some() {
            b.offset = mark.own_offset;
        } else if p > 0 {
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
            if k > k_first && within(grid.s(k_first) - start, lengths[p]) <= joint_tol(start) {
                b.joint_left = Some(before.curvature);
            }
        }
        if let (Some((kept, _)), None) = (&mut keep, inside)
            && let Some(m) = kept.marks.last_mut()
        {
            m.own_offset = b.offset;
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
        // joints between samples: both sides count at both samples around them
        let mut inside = part.joints();
        if p > 0 {
            let before = parts[p - 1].0.point_at(lengths[p - 1]).curvature.abs();
            inside.push((0.0, before.max(part.point_at(0.0).curvature.abs())));
        }
        for (s_local, kappa) in inside {
            let s = start + s_local;
            let f = s / b.t.step_m;
            let i = (f.floor() as usize).min(n - 1);
            let on_sample = if i + 1 == n && b.t.last_step_differs() {
                // the last segment is not a step long: its ends are the samples
                (s - b.t.s_at(i)).abs().min((length_m - s).abs()) <= joint_tol(s)
            } else {
                (f - f.round()).abs() * b.t.step_m <= joint_tol(s)
            };
            if !on_sample {
                // (on a sample, its two sides are already there)
                between.push((i, kappa));
            }
        }
        start = end;
    }
    let TrackBuilder { mut t, joints, .. } = b;
    debug_assert_eq!(t.z_m.len(), n + 1);
    debug_assert_eq!(t.segment_curvature_per_m.len(), n);
    // from the last sample before the first part sampled now: the ones
    // before it are the previous route's, finished
    let from = kept_columns.map_or(0, |(samples, _)| samples - 1);
    if let (Some((kept, _)), Some(_)) = (&mut keep, kept_columns) {
        t.limit_curvature_per_m[from] = kept.raw_limit[from];
    }
    if let Some(k) = first_non_finite(&t, from) {
        return Err(ErrorKind::NonFiniteCurvature {
            route: RouteId::from(route),
            s_m: grid.s(k),
        }
        .into());
    }
    if let Some((kept, _)) = &mut keep {
        kept.raw_limit.truncate(from);
        kept.raw_limit
            .extend_from_slice(&t.limit_curvature_per_m[from..]);
    }
    finish_limits(&mut t, &joints, &between, from);
    if let Some((kept, _)) = keep {
        (kept.joints, kept.between, kept.segments) = (joints, between, n);
        kept.unchanged = if kept_columns.is_some() { from } else { 0 };
    }
    Ok(t)
}

/// The first grid index whose curvature is not finite, if any, from sample
/// `from` on.
fn first_non_finite(t: &Track, from: usize) -> Option<usize> {
    let bad = |column: &[f64]| {
        let from = from.min(column.len());
        column[from..]
            .iter()
            .position(|k| !k.is_finite())
            .map(|i| from + i)
    };
    let sample = bad(&t.limit_curvature_per_m).map(|i| 2 * i);
    let middle = bad(&t.segment_curvature_per_m).map(|j| 2 * j + 1);
    match (sample, middle) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}

/// Turns the speed-limit column from |κ| after each sample into the larger of
/// its two sides, and builds each segment's sharpest |κ| (its ends, its
/// middle, and the joints `between` samples, given as segment index and |κ|),
/// for samples and segments from `from` on (the ones before are finished).
fn finish_limits(t: &mut Track, joints: &[JointSample], between: &[(usize, f64)], from: usize) {
    let limit = &mut t.limit_curvature_per_m;
    let mids = &t.segment_curvature_per_m;
    let seg = &mut t.segment_max_curvature_per_m;
    seg.truncate(from);
    seg.extend(
        limit[from..]
            .windows(2)
            .zip(&mids[from..])
            .map(|(ends, mid)| fmax(fmax(ends[0], mid.abs()), ends[1])),
    );
    // a segment ending on a joint sees the curvature before it there
    for &(i, left) in joints {
        if i > from {
            seg[i - 1] = fmax(fmax(limit[i - 1], mids[i - 1].abs()), left);
        }
    }
    for &(i, left) in joints {
        if i >= from {
            limit[i] = fmax(limit[i], left);
        }
    }
    for &(i, k) in between {
        if i >= from {
            seg[i] = fmax(seg[i], k);
            limit[i] = fmax(limit[i], k);
        }
        if i + 1 >= from {
            limit[i + 1] = fmax(limit[i + 1], k);
        }
    }
}

/// The state of sampling before a part: its first grid index and s, the
/// heading offset so far, and how long the columns and lists were.
#[derive(Debug, Clone, Copy, Default)]
struct PartMark {
    k: usize,
    start_m: f64,
    offset: f64,
    samples: usize,
    middles: usize,
    between: usize,
    zones: usize,
    /// The part's own heading offset (`offset` carried across its joint).
    own_offset: f64,
}

/// Where a route's sampling goes on from what the last route left.
#[derive(Debug, Clone, Copy)]
enum Resume {
    /// From the start: nothing is kept.
    Afresh,
    /// From the start of this part, the parts before it kept.
    AtPart(usize),
    /// From this sample inside this part (the last route's last, which this
    /// route goes on past), everything before the sample kept.
    Inside { part: usize, sample: usize },
}

/// What sampling a route left for the next one that begins with the same
/// parts: the state before each part, and the joints found. With the grid
/// spaced from the start, a part's grid points and values depend only on
/// the parts before it, so the next route can keep the columns up to the
/// sample before its first part of its own and sample from there; only
/// the speed-limit curvature of that sample and the segments from it on
/// are finished again, since that part's joints may reach them.
#[derive(Default)]
pub(crate) struct Sampled {
    /// The last route's prepared parts, for the next route's first links.
    parts: Vec<(Prepared, Option<f64>)>,
    marks: Vec<PartMark>,
    joints: Vec<JointSample>,
    between: Vec<(usize, f64)>,
    /// The last route's segment count.
    segments: usize,
    /// The last route's speed-limit curvature before the joints were taken
    /// in: where a route goes on from, its joints may differ.
    raw_limit: Vec<f64>,
    /// How many of the last route's first samples (and segments, one fewer)
    /// it kept from the route before it.
    unchanged: usize,
}

impl Sampled {
    /// Forgets what the last route left.
    pub(crate) fn clear(&mut self) {
        self.parts.clear();
        self.marks.clear();
        self.joints.clear();
        self.between.clear();
        self.segments = 0;
        self.unchanged = 0;
        self.raw_limit.clear();
    }

    /// `route` prepared, its first `shared_links` links taken from the
    /// last route's (which began with the same ones).
    pub(crate) fn prepare<'r>(
        &mut self,
        route: &'r Route,
        shared_links: usize,
    ) -> Result<PreparedRoute<'r>> {
        let mut parts = std::mem::take(&mut self.parts);
        parts.truncate(shared_links);
        route.prepare_after(parts)
    }

    /// Keeps `prepared`'s parts for the next route.
    pub(crate) fn keep_parts(&mut self, prepared: PreparedRoute<'_>) {
        self.parts = prepared.into_parts();
    }

    /// The segment count of the route sampled last (0 after [`Sampled::clear`]).
    pub(crate) fn segments(&self) -> usize {
        self.segments
    }

    /// How many samples the route sampled last kept from the one before
    /// (their columns, and the segments between them, unchanged): 0 if none.
    pub(crate) fn unchanged(&self) -> usize {
        self.unchanged
    }

    /// Where a route of `parts` (of `lengths`, `n` segments), whose first
    /// `shared` parts are the last route's, goes on from: inside the last
    /// route's last part if this one goes on past it and the part's points
    /// are evaluated one by one (elements: a spline's walk carries its
    /// state from point to point), else at the start of the first part of
    /// its own or its last part. Only where the parts come to the same s,
    /// and where all that is kept lies a whole segment short of either
    /// route's last sample (whose grid points and joints are the route's own).
    fn resume_point(
        &self,
        parts: &[(Prepared, Option<f64>)],
        lengths: &[f64],
        shared: usize,
        n: usize,
    ) -> Resume {
        let last = self.marks.len();
        let before = |p: usize| lengths[..p].iter().fold(0.0, |s, l| s + l);
        let short_of_ends = |k: usize| k + 4 <= 2 * n.min(self.segments);
        if last == 0 || shared == 0 {
            return Resume::Afresh;
        }
        if shared >= last && parts.len() > last {
            let (part, mark) = (last - 1, &self.marks[last - 1]);
            let sample = self.segments.saturating_sub(2);
            if matches!(parts[part].0, Prepared::Alignment(_))
                && sample > mark.samples
                && short_of_ends(2 * sample)
                && before(part).to_bits() == mark.start_m.to_bits()
            {
                return Resume::Inside { part, sample };
            }
        }
        let part = shared.min(last - 1).min(parts.len() - 1);
        let mark = &self.marks[part];
        if part > 0 && short_of_ends(mark.k) && before(part).to_bits() == mark.start_m.to_bits() {
            Resume::AtPart(part)
        } else {
            Resume::Afresh
        }
    }
}

/// Where a part lies on the sampling grid (its grid indices and its span
/// of s), and what it continues from the part before it.
pub(super) struct PartGrid {
    pub(super) grid: Grid,
    pub(super) ks: std::ops::Range<usize>,
    pub(super) start_m: f64,
    pub(super) length_m: f64,
    /// Added to the part's own headings so that they continue the last one's.
    pub(super) heading_offset: f64,
    /// The curvature on the other side of a joint at the part's first grid
    /// point, if there is one there.
    pub(super) joint_left: Option<f64>,
}

impl PartGrid {
    /// The part's own s at grid index k, as [`sample_parts`] gives it to `eval`.
    #[inline(always)]
    pub(super) fn local_s(&self, k: usize) -> f64 {
        within(self.grid.s(k) - self.start_m, self.length_m)
    }

    /// [`PartGrid::local_s`] at `count` grid indices two apart from
    /// `first`, appended to `out`: the same values, in a loop the compiler
    /// runs a register's width at a time (the lanes' targets, where one
    /// `local_s` a target cost a dense route 0.4–0.7 µs more). Below the
    /// grid's first special index, s is k ds / 2 with k formed as `first`
    /// plus an i32 (both exact in f64, so their sum is k itself), which
    /// converts in lanes where a usize does not.
    #[inline(always)]
    pub(super) fn extend_local_s(&self, first: usize, count: usize, out: &mut Vec<f64>) {
        let grid = self.grid;
        let regular = count.min(grid.first_special.saturating_sub(first).div_ceil(2));
        // past an i32's offsets (never, at the lanes' bound) every index
        // goes by `local_s`
        let regular = if i32::try_from(2 * regular).is_ok() {
            regular
        } else {
            0
        };
        let (half, start, length) = (grid.half, self.start_m, self.length_m);
        let base = first as i64 as f64;
        let from = out.len();
        out.resize(from + count, 0.0);
        let (head, tail) = out[from..].split_at_mut(regular);
        for (m, s) in head.iter_mut().enumerate() {
            *s = within((base + f64::from(2 * m as i32)) * half - start, length);
        }
        for (m, s) in tail.iter_mut().enumerate() {
            *s = self.local_s(first + 2 * (regular + m));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arith;
    use crate::geometry::{Direction, Element, ElementKind, Link, Pose, Route};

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
        for (&step, spacing) in steps
            .iter()
            .flat_map(|s| [(s, Spacing::Even), (s, Spacing::FromStart)])
        {
            let prepared = route.prepare().unwrap();
            let full = prepared.sample_without_positions(step, spacing).unwrap();
            prepared
                .sample_for_summary_into(step, spacing, &mut scratch)
                .unwrap();
            let id = format!("{} at {step} m, {spacing:?}", route.id);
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
                (scratch.length_m, scratch.step_m, scratch.last_step_m),
                (full.length_m, full.step_m, full.last_step_m)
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
                    section: None,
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
                geometry: Geometry::Chain(links.into_iter().map(std::sync::Arc::new).collect()),
                max_speed_mps: None,
                driving: Default::default(),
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

    /// A spline link shorter than half a step between grid points, which
    /// holds no grid point and starts on a middle, is sampled by the summary
    /// as by the general sampler.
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
            section: None,
        };
        let route = Route {
            id: "r".into(),
            geometry: Geometry::Chain(vec![
                line("a", 0.0, 2.25).into(),
                Link {
                    id: "b".into(),
                    geometry: Geometry::Waypoints(vec![[2.25, 0.0, 0.0], [2.35, 0.0, 0.0]]),
                    max_speed_mps: None,
                    section: None,
                }
                .into(),
                line("c", 2.35, 10.0).into(),
            ]),
            max_speed_mps: None,
            driving: Default::default(),
        };
        assert_summary_is_general(&route, &[1.0]);
    }

    /// Headings stay continuous across the joint after a spline link whose
    /// heading passes ±π (its end heading as atan2 gives it is a whole turn
    /// off its samples'), and the evaluation does not depend on which way
    /// the layout points.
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
                section: None,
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
                section: None,
            };
            Route {
                id: "r".into(),
                geometry: Geometry::Chain(vec![spline.into(), line.into()]),
                max_speed_mps: None,
                driving: Default::default(),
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

    /// The lanes' targets, a run at a time, are `local_s` at each index,
    /// bit for bit: both parities, runs that cross the grid's first special
    /// index (the last sample, and a last middle of a shorter last step),
    /// and parts whose start and end clip the grid.
    #[test]
    fn extended_targets_are_local_s_bit_for_bit() {
        for (half, n, length_m, differs) in [
            // half a step, segments, length (a last step longer or not)
            (0.25, 301, 150.3, true),
            (0.25, 300, 150.0, false),
            (0.025, 3002, 150.07, true),
            (0.0925, 23, 4.1, true),
        ] {
            let last_middle_m = if differs {
                0.5 * ((2 * (n - 1)) as i64 as f64 * half + length_m)
            } else {
                (2 * n - 1) as i64 as f64 * half
            };
            let grid = Grid {
                half,
                n,
                length_m,
                last_middle_m,
                first_special: if differs { 2 * n - 1 } else { 2 * n },
            };
            for (start_m, part_m) in [(0.0, length_m), (3.3, 40.0), (length_m - 1.7, 1.7)] {
                let at = PartGrid {
                    grid,
                    ks: 0..2 * n + 1,
                    start_m,
                    length_m: part_m,
                    heading_offset: 0.0,
                    joint_left: None,
                };
                for first in [0, 1, 6, 7, 2 * n - 5, 2 * n - 4, 2 * n - 1, 2 * n] {
                    let count = (2 * n + 2 - first) / 2;
                    let mut got = vec![-1.0];
                    at.extend_local_s(first, count, &mut got);
                    assert_eq!(got.len(), count + 1);
                    for (m, s) in got[1..].iter().enumerate() {
                        let k = first + 2 * m;
                        assert_eq!(s.to_bits(), at.local_s(k).to_bits(), "k = {k}");
                    }
                }
            }
        }
    }
}

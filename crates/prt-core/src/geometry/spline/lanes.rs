//! The walk four or eight spans at a time, in the lanes of AVX2 or AVX-512
//! registers.
//!
//! A walk's points wait on each other only within a span: each is solved
//! from the one before it there, or from the span's start. On dense
//! waypoints (a metre apart, as GIS and CAD exports give them) a span holds
//! two or three of a walk's points, so the scalar walk is not one long
//! chain but many short ones, and its cost is the instructions of each
//! point's Newton step. Here the spans that hold points are taken a lane
//! each, as many at a time as the width has lanes ([`width`]), and their
//! first points are solved together, then their second, and so on: the
//! same operations in the same order as the scalar walk's short Newton
//! step, in every lane at once. Fused multiply-adds, square roots and
//! divisions round the same in a lane as alone, so every point is the
//! scalar walk's bit for bit, in either width.
//!
//! A lane whose step is not taken (no guess within reach, the step's check
//! failed, or the spline's end) is solved by the scalar walk's own code
//! ([`InSpan::solve`]) from the same state, so that what the lanes give is
//! what [`super::walk::Walk::to`] gives, point for point, in every case.
//!
//! The summary's columns at each point (curvature, z, and the tangent the
//! headings turn by) are formed in the lanes as well, from the span's
//! coefficients already there, and written to the columns by the point's
//! index: only the headings, each the one before it turned, are left to
//! a loop in order.

mod width;

pub(super) use width::{Avx2, Avx512, Width};

use super::walk::{InSpan, Slope, headings_into, plan_curvature};
use super::{PartColumns, Span, Spline};
use crate::arith::Fused;
use crate::geometry::sampler::{JointSample, PartGrid};
use crate::geometry::track::Track;
use crate::numeric::{GL3_X, zeroed};

/// The most grid points (samples and middles) of a part the lanes take:
/// their buffers, kept by each thread from part to part, hold a sample's
/// target, tangent and 1/σ (32 bytes) and a middle's target (8 bytes),
/// about 2.6 MB at this bound (a 6.5 km part at step 0.1 m), and each span
/// that holds targets and its place in the order (56 bytes): 0.4 MB for
/// such a part of waypoints a metre apart, at most 7.3 MB where every
/// target is in a span of its own.
pub(super) const MAX_GRID_POINTS: usize = 1 << 17;

/// A thread's buffers for the targets and what the walks give there, kept
/// from part to part.
#[derive(Default)]
struct Scratch {
    targets: [Vec<f64>; 2],
    /// The spans that hold targets, in order, and their indices grouped by
    /// length.
    lanes: Vec<Lane>,
    order: Vec<usize>,
    /// The samples' tangents (x, y) and 1/σ, for their headings.
    tangent: [Vec<f64>; 2],
    inv_speed: Vec<f64>,
    /// The turns between them ([`headings_into`]).
    turns: Vec<f64>,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::default();
    /// Points the lanes left to the scalar walk, for the tests to see both
    /// kinds.
    #[cfg(test)]
    static LEFT: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// [`Spline::fill_summary`] with the samples' and the middles' walks each
/// solved in lanes of width `w`, their points' columns with them, then the
/// headings in order. Inlined into a function compiled for the width's
/// features.
#[inline(always)]
pub(super) fn fill_summary<W: Width>(
    w: W,
    spline: &Spline,
    at: &PartGrid,
    t: &mut Track,
    joints: &mut Vec<JointSample>,
) {
    let mut scratch = SCRATCH.with_borrow_mut(std::mem::take);
    let Scratch {
        targets,
        lanes,
        order,
        tangent,
        inv_speed,
        turns,
    } = &mut scratch;
    let cols = PartColumns::grow(at, t);
    let [sample_s, middle_s] = targets;
    sample_s.clear();
    at.extend_local_s(2 * cols.i0, cols.z.len(), sample_s);
    middle_s.clear();
    at.extend_local_s(2 * cols.j0 + 1, cols.middles.len(), middle_s);
    let n = cols.z.len();
    for column in tangent.iter_mut().chain([&mut *inv_speed]) {
        zeroed(column, n);
    }
    let [tangent_x, tangent_y] = tangent;
    let points = [
        Points {
            curvature: &mut *cols.limit,
            z: &mut *cols.z,
            tangent: [tangent_x, tangent_y],
            inv_speed,
        },
        Points {
            curvature: &mut *cols.middles,
            z: &mut [],
            tangent: [&mut [], &mut []],
            inv_speed: &mut [],
        },
    ];
    solve(w, spline, [sample_s, middle_s], (lanes, order), points);
    // the headings in order, each the last one turned by the angle between
    // their tangents
    headings_into(
        [tangent_x, tangent_y],
        inv_speed,
        at.heading_offset,
        turns,
        cols.heading,
    );
    cols.check_joint(at, joints);
    SCRATCH.with_borrow_mut(|kept| *kept = scratch);
}

/// Where a walk's points go, each at its target's index: the samples' |κ|
/// (the speed limit's), z, tangent and 1/σ (for the headings); the
/// middles' κ, and nothing else (the other columns empty).
pub(super) struct Points<'a> {
    pub(super) curvature: &'a mut [f64],
    pub(super) z: &'a mut [f64],
    pub(super) tangent: [&'a mut [f64]; 2],
    pub(super) inv_speed: &'a mut [f64],
}

impl Points<'_> {
    /// Point `i`, at `u` in `span` with 1/σ `inv_speed` there: its columns
    /// as the scalar fill forms them, for a lane the scalar walk solved.
    #[inline(always)]
    fn put_scalar(&mut self, i: usize, span: &Span, u: f64, inv_speed: f64) {
        let (d1, d2) = span.plan_derivatives::<Fused>(u);
        let curvature = plan_curvature(d1, d2, inv_speed);
        if self.z.is_empty() {
            self.curvature[i] = curvature;
        } else {
            self.curvature[i] = curvature.abs();
            self.z[i] = span.z_at(u);
            self.tangent[0][i] = d1[0];
            self.tangent[1][i] = d1[1];
            self.inv_speed[i] = inv_speed;
        }
    }
}

/// The spans' fields the short Newton step reads, a lane each.
struct SpanLanes<W: Width> {
    width: W::F,
    /// |dp/du|² in plan, lowest power first.
    q: [W::F; 5],
    /// dp/du's coefficients in plan: b, 2c, 3d, each x and y.
    d1: [[W::F; 2]; 3],
    /// d²p/du²'s: 2c, 6d.
    d2: [[W::F; 2]; 2],
    /// z's cubic: a, b, c, d.
    z: [W::F; 4],
}

/// The walk's state in each lane, as [`InSpan`] holds it.
struct StateLanes<W: Width> {
    u: W::F,
    s_at_u: W::F,
    inv_speed: W::F,
    accel: W::F,
    before: [W::F; 2],
    /// The span's points held, as f64.
    count: W::F,
}

impl<W: Width> Clone for StateLanes<W> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<W: Width> Copy for StateLanes<W> {}

/// The same as the lanes stand in memory, for the scalar walk to read and
/// write a lane at a time.
struct StateArrays<W: Width> {
    u: W::Floats,
    s_at_u: W::Floats,
    inv_speed: W::Floats,
    accel: W::Floats,
    before: [W::Floats; 2],
    count: W::Floats,
}

impl<W: Width> Default for StateArrays<W> {
    fn default() -> Self {
        let zeros = W::Floats::default();
        StateArrays {
            u: zeros,
            s_at_u: zeros,
            inv_speed: zeros,
            accel: zeros,
            before: [zeros; 2],
            count: zeros,
        }
    }
}

impl<W: Width> StateArrays<W> {
    fn set(&mut self, r: usize, at: &InSpan) {
        self.u.as_mut()[r] = at.u;
        self.s_at_u.as_mut()[r] = at.s_at_u;
        self.inv_speed.as_mut()[r] = at.slope.inv_speed;
        self.accel.as_mut()[r] = at.slope.accel;
        self.before[0].as_mut()[r] = at.before[0];
        self.before[1].as_mut()[r] = at.before[1];
        self.count.as_mut()[r] = at.count as f64;
    }

    fn get(&self, r: usize) -> InSpan {
        InSpan {
            u: self.u.as_ref()[r],
            s_at_u: self.s_at_u.as_ref()[r],
            slope: Slope {
                inv_speed: self.inv_speed.as_ref()[r],
                accel: self.accel.as_ref()[r],
            },
            before: [self.before[0].as_ref()[r], self.before[1].as_ref()[r]],
            count: self.count.as_ref()[r] as usize,
        }
    }

    #[inline(always)]
    fn load(&self, w: W) -> StateLanes<W> {
        StateLanes {
            u: w.load(&self.u),
            s_at_u: w.load(&self.s_at_u),
            inv_speed: w.load(&self.inv_speed),
            accel: w.load(&self.accel),
            before: [w.load(&self.before[0]), w.load(&self.before[1])],
            count: w.load(&self.count),
        }
    }

    #[inline(always)]
    fn of(w: W, state: &StateLanes<W>) -> StateArrays<W> {
        StateArrays {
            u: w.store(state.u),
            s_at_u: w.store(state.s_at_u),
            inv_speed: w.store(state.inv_speed),
            accel: w.store(state.accel),
            before: [w.store(state.before[0]), w.store(state.before[1])],
            count: w.store(state.count),
        }
    }
}

/// An f64 a lane, lane r's `f(r)`.
#[inline(always)]
fn floats<W: Width>(w: W, f: impl Fn(usize) -> f64) -> W::F {
    let mut v = W::Floats::default();
    for (r, x) in v.as_mut().iter_mut().enumerate() {
        *x = f(r);
    }
    w.load(&v)
}

/// An i64 a lane, lane r's `f(r)`.
#[inline(always)]
fn ints<W: Width>(w: W, f: impl Fn(usize) -> i64) -> W::I {
    let mut v = W::Ints::default();
    for (r, x) in v.as_mut().iter_mut().enumerate() {
        *x = f(r);
    }
    w.load_i(&v)
}

/// The two walks to each of their targets (each ascending, along the
/// spline from its start), as [`super::walk::Walk::to`] gives them one by
/// one, into `out`; `lanes` is room for the spans that hold them, in order,
/// and `order` for their indices grouped by length ([`by_length`]).
#[inline(always)]
fn solve<W: Width>(
    w: W,
    spline: &Spline,
    targets: [&[f64]; 2],
    (lanes, order): (&mut Vec<Lane>, &mut Vec<usize>),
    mut out: [Points; 2],
) {
    lanes_of(spline, targets, lanes);
    by_length(lanes, order);
    for indices in order.chunks(W::LANES) {
        let mut group = [Lane::default(); WIDEST];
        for (lane, &i) in group.iter_mut().zip(indices) {
            *lane = lanes[i];
        }
        let group = &group[..indices.len()];
        solve_group(w, &spline.spans, spline.length_m, targets, group, &mut out);
    }
}

/// The most lanes of any width: a group's lanes are copied out of
/// [`by_length`]'s order into an array this long.
const WIDEST: usize = 8;
const _: () = assert!(<Avx2 as Width>::LANES <= WIDEST && <Avx512 as Width>::LANES <= WIDEST);

/// The indices of `lanes` into `order`, longest first by the points they
/// hold (a walk's lanes are each stepped as often as the longest of its
/// group's): counted out into buckets, one for each number of points below
/// [`LENGTH_BUCKETS`] − 1 and the longer ones together in the last, each
/// bucket in span order. On dense waypoints most spans hold two of each
/// walk's points and a few one or three (where a sample falls on a span's
/// end), so in span order most groups would take a third step for one or
/// two of their lanes. Each lane is solved from its own span's state alone
/// and its points are written by their indices, so the order changes no
/// result.
///
/// The lanes' two halves are counted and placed side by side, each with
/// its own counts and places: most lanes fall in one bucket, and a single
/// count would be one chain of increments through memory, a lane a link.
fn by_length(lanes: &[Lane], order: &mut Vec<usize>) {
    let bucket = |lane: &Lane| {
        let [(a, b), (c, d)] = lane.ranges;
        (b - a + d - c).min(LENGTH_BUCKETS - 1)
    };
    let (front, back) = lanes.split_at(lanes.len() / 2);
    let mut count = [[0usize; LENGTH_BUCKETS]; 2];
    for (a, b) in front.iter().zip(back) {
        count[0][bucket(a)] += 1;
        count[1][bucket(b)] += 1;
    }
    if let Some(odd) = back.get(front.len()) {
        count[1][bucket(odd)] += 1;
    }
    order.clear();
    order.extend(0..lanes.len());
    let mut start = [[0usize; LENGTH_BUCKETS]; 2];
    let mut at = 0;
    for k in (0..LENGTH_BUCKETS).rev() {
        let [ahead, behind] = [count[0][k], count[1][k]];
        if ahead + behind == lanes.len() {
            // all in one bucket: span order is the grouping
            return;
        }
        (start[0][k], start[1][k]) = (at, at + ahead);
        at += ahead + behind;
    }
    let [start_front, start_back] = &mut start;
    let half = front.len();
    for (i, (a, b)) in front.iter().zip(back).enumerate() {
        let (p, q) = (&mut start_front[bucket(a)], &mut start_back[bucket(b)]);
        (order[*p], order[*q]) = (i, half + i);
        (*p, *q) = (*p + 1, *q + 1);
    }
    if let Some(odd) = back.get(half) {
        order[start_back[bucket(odd)]] = 2 * half;
    }
}

/// The buckets [`by_length`] counts lanes into: a lane of both walks'
/// points together, up to one less than this.
const LENGTH_BUCKETS: usize = 16;

/// A group's spans' points of both walks (a span a lane), solved a point
/// of each walk in every lane at a time.
#[inline(always)]
fn solve_group<W: Width>(
    w: W,
    spans: &[Span],
    length_m: f64,
    targets: [&[f64]; 2],
    group: &[Lane],
    out: &mut [Points; 2],
) {
    let Group {
        span,
        mut walks,
        longest: [samples_longest, middles_longest],
    } = Group::new(w, spans, group);
    // the two walks stepped by name, not by a loop over the pair: compiled
    // so, a dense route costs 0.7 µs less (measured in turn, three times)
    let [samples, middles] = &mut walks;
    let [sample_out, middle_out] = out;
    for t in 0..samples_longest.max(middles_longest) {
        if t < samples_longest {
            samples.next::<true>(w, t, spans, group, &span, length_m, targets[0], sample_out);
        }
        if t < middles_longest {
            middles.next::<false>(w, t, spans, group, &span, length_m, targets[1], middle_out);
        }
    }
}
/// A span that holds targets of either walk: its index, where it starts
/// along the spline, and each walk's range of targets there (empty where
/// it has none).
#[derive(Clone, Copy, Default)]
pub(super) struct Lane {
    j: usize,
    start_m: f64,
    ranges: [(usize, usize); 2],
}

/// The spans that hold targets of either walk (each walk's ascending), in
/// order, as each walk's [`SpanCursor`] moves on to them: a target belongs
/// to the span it is below the end of (one at a span's end to the next),
/// and past the last span's end to the last. Both walks are taken in one
/// pass over the spans, each span's end the one before it plus its length,
/// as the cursor adds them: on dense waypoints a walk has a point or two a
/// span, and a pass over the targets that asked each one whether it was in
/// the last one's span mispredicted that branch about once a span.
fn lanes_of(spline: &Spline, targets: [&[f64]; 2], lanes: &mut Vec<Lane>) {
    lanes.clear();
    let [samples, middles] = targets;
    let last = spline.spans.len() - 1;
    let (mut i, mut k, mut start_m) = (0, 0, 0.0);
    for (j, span) in spline.spans.iter().enumerate() {
        if i == samples.len() && k == middles.len() {
            break;
        }
        let end_m = start_m + span.length_m;
        let (i0, k0) = (i, k);
        if j == last {
            (i, k) = (samples.len(), middles.len());
        } else {
            // not below the end, as the cursor moves on: a NaN target
            // stays where the cursor stands
            while i < samples.len() && !(end_m <= samples[i]) {
                i += 1;
            }
            while k < middles.len() && !(end_m <= middles[k]) {
                k += 1;
            }
        }
        if i > i0 || k > k0 {
            lanes.push(Lane {
                j,
                start_m,
                ranges: [(i0, i), (k0, k)],
            });
        }
        start_m = end_m;
    }
}

/// A group's spans, a lane each, for both walks: the samples' walk and the
/// middles' walk are two chains the processor runs side by side.
struct Group<W: Width> {
    span: SpanLanes<W>,
    walks: [Chain<W>; 2],
    /// The most points each walk has in one of the lanes: none for a walk
    /// with no targets in this group, which is then not stepped here (and
    /// so never gathers from an empty walk's targets).
    longest: [usize; 2],
}

impl<W: Width> Group<W> {
    #[inline(always)]
    fn new(w: W, spans: &[Span], group: &[Lane]) -> Group<W> {
        let lanes = group.len();
        // a lane with no span repeats the last one, and its results are not kept
        let lane = |r: usize| group[r.min(lanes - 1)];
        let offsets = ints(w, |r| (lane(r).j * size_of::<Span>()) as i64);
        let base = spans.as_ptr().cast::<u8>();
        let field = |offset: usize| {
            // SAFETY: each lane's offset is that of a span of `spans`, and
            // `offset` is that of one of a span's f64s
            unsafe { w.gather_bytes(base.add(offset), offsets) }
        };
        let f64s = size_of::<f64>();
        let span = SpanLanes {
            width: field(std::mem::offset_of!(Span, width)),
            q: std::array::from_fn(|k| field(std::mem::offset_of!(Span, speed2) + k * f64s)),
            d1: std::array::from_fn(|p| {
                std::array::from_fn(|c| field(std::mem::offset_of!(Span, d1) + (3 * p + c) * f64s))
            }),
            d2: std::array::from_fn(|p| {
                std::array::from_fn(|c| field(std::mem::offset_of!(Span, d2) + (3 * p + c) * f64s))
            }),
            z: std::array::from_fn(|p| {
                field(std::mem::offset_of!(Span, coef) + (3 * p + 2) * f64s)
            }),
        };
        // each lane at its span's start, as `InSpan::start` puts a walk
        // there, with `Slope::at_start`'s operations on the lanes of the
        // span's dp/du and d²p/du² at u = 0 (b and 2c), just gathered
        let start = {
            let [b, c2, _] = &span.d1;
            let (add, mul) = (|a, b| w.add(a, b), |a, b| w.mul(a, b));
            let speed = w.sqrt(add(mul(b[0], b[0]), mul(b[1], b[1])));
            let tiny = w.splat(1e-300);
            let inv_speed = w.div(w.splat(1.0), w.blend(w.gt(speed, tiny), tiny, speed));
            let zero = w.splat(0.0);
            StateLanes {
                u: zero,
                s_at_u: floats(w, |r| lane(r).start_m),
                inv_speed,
                accel: mul(add(mul(b[0], c2[0]), mul(b[1], c2[1])), inv_speed),
                before: [zero; 2],
                count: zero,
            }
        };
        let walks: [Chain<W>; 2] = std::array::from_fn(|k| Chain {
            state: start,
            first: ints(w, |r| lane(r).ranges[k].0 as i64),
            end: ints(w, |r| {
                if r < lanes {
                    lane(r).ranges[k].1 as i64
                } else {
                    0
                }
            }),
            // an empty range (i, i) reads the target before it (the walk's
            // first where i is 0), one of the walk's, and keeps nothing
            last: ints(w, |r| (lane(r).ranges[k].1 as i64 - 1).max(0)),
        });
        let longest = std::array::from_fn(|k| {
            group
                .iter()
                .map(|lane| lane.ranges[k].1 - lane.ranges[k].0)
                .max()
                .unwrap_or(0)
        });
        Group {
            span,
            walks,
            longest,
        }
    }
}

/// One walk's chain through a group's lanes: its state, and in each lane
/// its range of targets (`last` the range's last, or where the range is
/// empty a target of the walk's that it only reads).
struct Chain<W: Width> {
    state: StateLanes<W>,
    first: W::I,
    end: W::I,
    last: W::I,
}

impl<W: Width> Chain<W> {
    /// Each lane's `t`-th point of its range, where it has one, into `out`
    /// (the samples' columns where `SAMPLES`, else the middles').
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn next<const SAMPLES: bool>(
        &mut self,
        w: W,
        t: usize,
        spans: &[Span],
        group: &[Lane],
        span: &SpanLanes<W>,
        length_m: f64,
        targets: &[f64],
        out: &mut Points,
    ) {
        let state = self.state;
        // a lane past its range's end repeats its last target, and its
        // result is not kept
        let at = w.add_i(self.first, t as i64);
        let active = w.gt_i(self.end, at);
        let index = w.blend_i(w.gt_i(at, self.last), at, self.last);
        // SAFETY: every lane's index is one of `targets`
        let target = unsafe { w.gather(targets.as_ptr(), index) };
        let Stepped {
            taken,
            u,
            inv_speed,
            accel,
        } = step(w, span, &state, target, length_m);
        let kept = w.and(taken, active);
        // the state moves on in the lanes whose step was taken, as
        // `InSpan::moved` moves it
        let moved = |old, new| w.blend(kept, old, new);
        self.state = StateLanes {
            u: moved(state.u, u),
            s_at_u: moved(state.s_at_u, target),
            inv_speed: moved(state.inv_speed, inv_speed),
            accel: moved(state.accel, accel),
            before: [
                moved(state.before[0], state.u),
                moved(state.before[1], state.before[0]),
            ],
            count: moved(
                state.count,
                w.min(w.add(state.count, w.splat(1.0)), w.splat(3.0)),
            ),
        };
        // the columns at the points, as `Points::put_scalar` forms them:
        // `plan_derivatives` with fused multiply-adds, `plan_curvature` and
        // `z_at` without
        let (mul, add, sub) = (|a, b| w.mul(a, b), |a, b| w.add(a, b), |a, b| w.sub(a, b));
        let [b, c2, d3] = &span.d1;
        let [e2, d6] = &span.d2;
        let d1_at = |k: usize| w.fma(u, w.fma(u, d3[k], c2[k]), b[k]);
        let d2_at = |k: usize| w.fma(u, d6[k], e2[k]);
        let (d1, d2) = ([d1_at(0), d1_at(1)], [d2_at(0), d2_at(1)]);
        let cross = sub(mul(d1[0], d2[1]), mul(d1[1], d2[0]));
        let curvature = mul(cross, mul(mul(inv_speed, inv_speed), inv_speed));
        let index = w.store_i(index);
        let (kept, left) = (w.bits(kept), w.bits(w.and_not(taken, active)));
        if SAMPLES {
            let [za, zb, zc, zd] = span.z;
            let z = add(za, mul(u, add(zb, mul(u, add(zc, mul(u, zd))))));
            let (limit, z) = (w.store(w.abs(curvature)), w.store(z));
            let (tx, ty, inv) = (w.store(d1[0]), w.store(d1[1]), w.store(inv_speed));
            for r in 0..W::LANES {
                if kept & (1 << r) != 0 {
                    let i = index.as_ref()[r] as usize;
                    out.curvature[i] = limit.as_ref()[r];
                    out.z[i] = z.as_ref()[r];
                    out.tangent[0][i] = tx.as_ref()[r];
                    out.tangent[1][i] = ty.as_ref()[r];
                    out.inv_speed[i] = inv.as_ref()[r];
                }
            }
        } else {
            let curvature = w.store(curvature);
            for r in 0..W::LANES {
                if kept & (1 << r) != 0 {
                    out.curvature[index.as_ref()[r] as usize] = curvature.as_ref()[r];
                }
            }
        }
        if left != 0 {
            // the lanes the step left, by the scalar walk from their state
            let mut arrays = StateArrays::of(w, &self.state);
            let target = w.store(target);
            for r in (0..W::LANES).filter(|r| left & (1 << r) != 0) {
                #[cfg(test)]
                LEFT.set(LEFT.get() + 1);
                let target = target.as_ref()[r];
                let mut at = arrays.get(r);
                // SAFETY: either width's token stands for AVX2 and FMA
                let span = &spans[group[r].j];
                let (u, slope) = unsafe { scalar(span, &at, target, length_m) };
                at.moved(u, target, slope);
                arrays.set(r, &at);
                out.put_scalar(index.as_ref()[r] as usize, span, u, slope.inv_speed);
            }
            self.state = arrays.load(w);
        }
    }
}

/// A point as the scalar walk solves it: the span's end at the spline's
/// end, else [`InSpan::solve`], and the slope from the derivatives where
/// the Newton step did not give it. Out of line and compiled for AVX2 and
/// FMA, which both widths have, so that it rounds as the fused walk does.
#[target_feature(enable = "avx2,fma")]
#[cold]
fn scalar(span: &Span, at: &InSpan, target: f64, length_m: f64) -> (f64, Slope) {
    let (u, known) = if target >= length_m {
        (span.width, None)
    } else {
        at.solve::<Fused>(span, target)
    };
    let slope = known.unwrap_or_else(|| {
        let (d1, d2) = span.plan_derivatives::<Fused>(u);
        Slope::at(d1, d2)
    });
    (u, slope)
}

/// The short Newton step in every lane from the guess the scalar walk
/// takes there (the parabola through the span's last three points, else
/// the Taylor guess), with the same operations in the same order as
/// `Span::newton_step`: the mask of lanes where it is taken (the guess
/// within reach, the check passed, the target before the spline's end),
/// and the parameter, 1/σ and σ' in each lane.
#[inline(always)]
fn step<W: Width>(
    w: W,
    span: &SpanLanes<W>,
    state: &StateLanes<W>,
    target: W::F,
    length_m: f64,
) -> Stepped<W> {
    let splat = |x: f64| w.splat(x);
    let fma = |a, b, c| w.fma(a, b, c);
    let (add, sub, mul) = (|a, b| w.add(a, b), |a, b| w.sub(a, b), |a, b| w.mul(a, b));
    let le = |a, b| w.le(a, b);
    let zero = splat(0.0);
    // `numeric::within`: below 0 is 0, above hi is hi, NaN stays
    let within = |x, hi| {
        let x = w.blend(w.lt(x, zero), x, zero);
        w.blend(w.gt(x, hi), x, hi)
    };
    let width = span.width;
    let (u_ref, s_ref) = (state.u, state.s_at_u);
    let hop = sub(target, s_ref);
    // `InSpan::solve`: the parabola's guess where the span has three points
    // and the hop is short
    let [b, c] = state.before;
    let parabola = within(fma(splat(3.0), u_ref, sub(c, mul(splat(3.0), b))), width);
    let by_parabola = w.and(w.eq(state.count, splat(3.0)), le(hop, splat(0.5)));
    // `Span::solve_arc_length`: the Taylor guess s ≈ s_ref + σ du + σ' du² / 2
    let (inv_speed, accel) = (state.inv_speed, state.accel);
    let first = mul(hop, inv_speed);
    let taylor = within(
        fma(
            first,
            fma(mul(mul(splat(-0.5), accel), first), inv_speed, splat(1.0)),
            u_ref,
        ),
        width,
    );
    let reach = w.or(by_parabola, le(w.abs(hop), splat(0.5)));
    let uu = w.blend(by_parabola, taylor, parabola);
    // `Span::newton_step`
    let speed = |u| {
        let q = &span.q;
        let u2 = mul(u, u);
        w.sqrt(fma(
            u2,
            fma(u2, q[4], fma(q[3], u, q[2])),
            fma(q[1], u, q[0]),
        ))
    };
    let [b, c2, d3] = &span.d1;
    let [e2, d6] = &span.d2;
    let g1: [W::F; 2] = std::array::from_fn(|k| fma(uu, fma(uu, d3[k], c2[k]), b[k]));
    let g2: [W::F; 2] = std::array::from_fn(|k| fma(uu, d6[k], e2[k]));
    let dot = |a: [W::F; 2], b: [W::F; 2]| fma(a[0], b[0], mul(a[1], b[1]));
    let inv_slope = w.div(splat(1.0), w.sqrt(dot(g1, g1)));
    let (d, behind) = (sub(uu, u_ref), sub(s_ref, target));
    let (side, middle) = (0.5 * (1.0 - GL3_X), 0.5);
    let ends = add(
        speed(fma(splat(side), d, u_ref)),
        speed(fma(splat(-side), d, uu)),
    );
    let arc = fma(
        mul(d, splat(5.0 / 18.0)),
        ends,
        mul(
            mul(d, splat(4.0 / 9.0)),
            speed(fma(splat(middle), d, u_ref)),
        ),
    );
    let step = mul(add(behind, arc), inv_slope);
    let sigma1 = mul(dot(g1, g2), inv_slope);
    let bound = add(w.abs(sigma1), splat(5e-4));
    let u = sub(uu, step);
    let checked = w.and(
        le(mul(mul(bound, step), step), splat(1e-12)),
        w.and(le(zero, u), le(u, width)),
    );
    let before_end = w.lt(target, splat(length_m));
    let taken = w.and(w.and(checked, reach), before_end);
    // d6 is p''' = 6 d
    let sigma2 = mul(
        fma(w.neg(sigma1), sigma1, add(dot(g2, g2), dot(g1, *d6))),
        inv_slope,
    );
    let a1 = mul(sigma1, inv_slope);
    let b1 = fma(a1, a1, mul(mul(splat(-0.5), sigma2), inv_slope));
    let inv_speed = mul(inv_slope, fma(step, fma(step, b1, a1), splat(1.0)));
    let accel = fma(w.neg(step), sigma2, sigma1);
    Stepped {
        taken,
        u,
        inv_speed,
        accel,
    }
}

/// What the short Newton step gives in each lane: whether it was taken,
/// and the parameter, 1/σ and σ' it gives.
struct Stepped<W: Width> {
    taken: W::M,
    u: W::F,
    inv_speed: W::F,
    accel: W::F,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::RouteId;
    use crate::geometry::spline::walk::{SpanCursor, Walk};

    /// Waypoint sets: synthesized routes (gentle and tight), dense ones a
    /// metre apart, three-point splines that turn back by 150–178° (where
    /// the plan speed dips and the short step's check fails), and splines
    /// of long spans (where most points take the parabola's guess).
    fn splines() -> Vec<Spline> {
        let mut points = super::super::fixtures::synth_waypoints(10, 31, 20.0, 300.0);
        let mut rng = crate::synth::Rng::new(5);
        for _ in 0..12 {
            // dense: a metre or so apart on a wandering curve
            let (mut x, mut y, mut h) = (0.0, 0.0, 0.0);
            let n = 20 + (rng.next_u64() % 120) as usize;
            let turn = rng.uniform(-0.08, 0.08);
            points.push(
                (0..n)
                    .map(|k| {
                        let p = [x, y, 0.01 * k as f64];
                        let d = rng.uniform(0.6, 1.6);
                        h += turn * d;
                        x += d * f64::cos(h);
                        y += d * f64::sin(h);
                        p
                    })
                    .collect(),
            );
        }
        points.extend(super::super::fixtures::sharp_turns(&mut rng, 40));
        points.push(vec![
            [0.0, 0.0, 0.0],
            [400.0, 30.0, 2.0],
            [800.0, -20.0, 0.0],
        ]);
        points.push(vec![[0.0, 0.0, 0.0], [3.0, 0.0, 0.0]]);
        points
            .iter()
            .filter_map(|p| Spline::new(&RouteId::from("lanes"), p).ok())
            .collect()
    }

    /// Ascending targets from `offset`, `hop` apart, the last one at or
    /// beyond the spline's end (held to it, as the grid holds its last).
    fn targets(spline: &Spline, offset: f64, hop: f64) -> Vec<f64> {
        let n = ((spline.length_m() - offset) / hop).max(0.0) as usize;
        let mut t: Vec<f64> = (0..=n).map(|k| offset + k as f64 * hop).collect();
        t.push(spline.length_m());
        t.retain(|&s| s <= spline.length_m());
        t
    }

    /// [`solve`]'s room for the lanes and their order.
    type Room<'a> = (&'a mut Vec<Lane>, &'a mut Vec<usize>);

    #[target_feature(enable = "avx2,fma")]
    fn solve_avx2(s: &Spline, t: [&[f64]; 2], l: Room, o: [Points; 2]) {
        solve(Avx2::detect().unwrap(), s, t, l, o)
    }

    #[target_feature(enable = "avx2,fma,avx512f")]
    fn solve_avx512(s: &Spline, t: [&[f64]; 2], l: Room, o: [Points; 2]) {
        solve(Avx512::detect().unwrap(), s, t, l, o)
    }

    /// The lanes hold each target where a walk's own cursor puts it, also
    /// where the targets stop short of the spline's end (the early stop),
    /// go on past it (all on the last span), are at the spans' ends, are
    /// one walk's only, or are none at all.
    #[test]
    fn lanes_are_the_cursors_spans() {
        let mut cases = 0;
        for spline in splines() {
            let length = spline.length_m();
            let grid = |from: f64, to: f64, hop: f64| -> Vec<f64> {
                (0..)
                    .map(|k| from + k as f64 * hop)
                    .take_while(|&s| s <= to)
                    .collect()
            };
            let ends: Vec<f64> = spline
                .spans
                .iter()
                .scan(0.0, |s, span| {
                    *s += span.length_m;
                    Some(*s)
                })
                .collect();
            for (samples, middles) in [
                (grid(0.0, 0.4 * length, 0.5), grid(0.25, 0.3 * length, 0.5)),
                (grid(0.0, 0.4 * length, 0.5), vec![]),
                (vec![], grid(0.1, 0.2 * length, 0.7)),
                (grid(0.0, length + 7.0, 0.5), grid(0.25, length + 3.0, 0.5)),
                (grid(length, length + 2.0, 0.5), vec![length + 1.0]),
                (ends.clone(), ends[..ends.len() / 2].to_vec()),
                (vec![], vec![]),
            ] {
                let mut lanes = vec![];
                lanes_of(&spline, [&samples, &middles], &mut lanes);
                each_target_in_its_cursors_span(&spline, [&samples, &middles], &lanes);
                cases += 1;
            }
        }
        assert!(cases > 100, "{cases} cases");
    }

    /// The lanes' order by length holds each lane once, longest first (by
    /// both walks' points, the longest past the last bucket together),
    /// each bucket in span order; lanes all of one length keep span order.
    #[test]
    fn lanes_ordered_by_length_are_each_lane_once_longest_first() {
        let lane = |j: usize, samples: usize, middles: usize| Lane {
            j,
            start_m: j as f64,
            ranges: [(0, samples), (1, 1 + middles)],
        };
        let mut rng = crate::synth::Rng::new(11);
        let mut cases: Vec<Vec<Lane>> = [0, 1, 7, 150, 400]
            .into_iter()
            .map(|n| {
                (0..n)
                    .map(|j| {
                        // samples mostly two, some one or three, a few long;
                        // middles none to two
                        let samples = match rng.next_u64() % 20 {
                            0 => 40 + (rng.next_u64() % 30) as usize,
                            1..=3 => 1,
                            4..=6 => 3,
                            _ => 2,
                        };
                        lane(j, samples, (rng.next_u64() % 3) as usize)
                    })
                    .collect()
            })
            .collect();
        cases.push((0..9).map(|j| lane(j, 2, 2)).collect());
        for lanes in cases {
            let n = lanes.len();
            let mut order = vec![99; 3];
            by_length(&lanes, &mut order);
            let bucket = |i: usize| {
                let length: usize = lanes[i].ranges.map(|(a, b)| b - a).iter().sum();
                length.min(LENGTH_BUCKETS - 1)
            };
            let mut each = order.clone();
            each.sort_unstable();
            assert_eq!(each, (0..n).collect::<Vec<_>>());
            assert!(order.windows(2).all(|p| {
                bucket(p[0]) > bucket(p[1]) || (bucket(p[0]) == bucket(p[1]) && p[0] < p[1])
            }));
        }
    }

    /// Both walks in lanes give the columns the scalar walk's points give,
    /// bit for bit (the samples' |κ|, z, tangent and 1/σ, the middles' κ),
    /// on hops the short step takes
    /// and on ones it leaves to the scalar walk (0.7 m, and where the plan
    /// speed dips), with targets at the spans' own ends, at the spline's
    /// end, and with no middles. Each width the processor has (this
    /// project's machines have both) is checked; on one with AVX2 and FMA
    /// at least the four lanes are.
    #[test]
    fn lanes_are_the_scalar_walk_bit_for_bit() {
        let mut widths = vec![];
        if Avx2::detect().is_some() {
            // SAFETY: the processor has AVX2 and FMA
            same_as_scalar(|s, t, l, o| unsafe { solve_avx2(s, t, l, o) });
            widths.push(Avx2::LANES);
        }
        if Avx512::detect().is_some() {
            // SAFETY: the processor has AVX-512F, AVX2 and FMA
            same_as_scalar(|s, t, l, o| unsafe { solve_avx512(s, t, l, o) });
            widths.push(Avx512::LANES);
        }
        eprintln!("lanes checked at widths {widths:?}");
        let has_avx2 =
            std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma");
        assert!(!has_avx2 || !widths.is_empty());
    }

    fn same_as_scalar(solve: impl Fn(&Spline, [&[f64]; 2], Room, [Points; 2])) {
        let mut points = 0usize;
        LEFT.set(0);
        for spline in splines() {
            let ends: Vec<f64> = spline
                .spans
                .iter()
                .scan(0.0, |s, span| {
                    *s += span.length_m;
                    Some(*s)
                })
                .filter(|&s| s < spline.length_m())
                .collect();
            let mut cases = vec![];
            // the grid's samples a step apart and the middles between them
            for (step, offset) in [
                (0.1, 0.0),
                (0.25, 0.0),
                (0.5, 0.0),
                (0.5, 0.3),
                (0.37, 0.1),
                (0.7, 0.0),
            ] {
                cases.push((
                    targets(&spline, offset, step),
                    targets(&spline, offset + 0.5 * step, step),
                ));
            }
            cases.push((ends.clone(), vec![]));
            cases.push((vec![], ends));
            for (samples, middles) in cases {
                let mut lanes = vec![];
                let column = |n: usize| vec![f64::NAN; n];
                let (n, m) = (samples.len(), middles.len());
                let (mut limit, mut z, mut tx, mut ty, mut inv) =
                    (column(n), column(n), column(n), column(n), column(n));
                let mut curvature = column(m);
                let out = [
                    Points {
                        curvature: &mut limit,
                        z: &mut z,
                        tangent: [&mut tx, &mut ty],
                        inv_speed: &mut inv,
                    },
                    Points {
                        curvature: &mut curvature,
                        z: &mut [],
                        tangent: [&mut [], &mut []],
                        inv_speed: &mut [],
                    },
                ];
                let mut order = vec![];
                solve(&spline, [&samples, &middles], (&mut lanes, &mut order), out);
                each_target_in_its_cursors_span(&spline, [&samples, &middles], &lanes);
                let same = |a: f64, b: f64, what: &str, at: f64| {
                    assert_eq!(a.to_bits(), b.to_bits(), "{what} at {at}: {a} vs {b}");
                };
                let mut walk = Walk::<Fused>::new(&spline);
                for (i, &target) in samples.iter().enumerate() {
                    let p = walk.to(target);
                    same(limit[i], p.curvature().abs(), "|κ|", target);
                    same(z[i], p.span.z_at(p.u), "z", target);
                    same(tx[i], p.d1[0], "tangent x", target);
                    same(ty[i], p.d1[1], "tangent y", target);
                    same(inv[i], p.inv_speed, "1/σ", target);
                }
                let mut walk = Walk::<Fused>::new(&spline);
                for (i, &target) in middles.iter().enumerate() {
                    same(curvature[i], walk.to(target).curvature(), "κ", target);
                }
                points += n + m;
            }
        }
        // most by the lanes, and thousands left to the scalar walk (the
        // sharp turns' dips and the long hops)
        let left = LEFT.get();
        assert!(
            points > 100_000 && (2_000..points / 2).contains(&left),
            "{left} of {points} points left"
        );
    }

    /// Every lane's targets are those a walk's own [`SpanCursor`] puts in
    /// its span, every target in one lane, each walk's in order, and no
    /// lane without targets.
    fn each_target_in_its_cursors_span(spline: &Spline, targets: [&[f64]; 2], lanes: &[Lane]) {
        for (w, targets) in targets.into_iter().enumerate() {
            let mut cursor = SpanCursor::new(&spline.spans);
            let mut of_lanes = lanes
                .iter()
                .flat_map(|lane| (lane.ranges[w].0..lane.ranges[w].1).map(move |i| (i, lane)));
            for (i, &target) in targets.iter().enumerate() {
                cursor.advance(&spline.spans, target);
                let (at, lane) = of_lanes.next().expect("every target in a lane");
                assert_eq!((at, lane.j), (i, cursor.j), "target {target}");
                assert_eq!(lane.start_m.to_bits(), cursor.start_m.to_bits());
            }
            assert!(of_lanes.next().is_none());
        }
        assert!(lanes.iter().all(|l| l.ranges.iter().any(|(a, b)| b > a)));
        assert!(lanes.windows(2).all(|p| p[0].j < p[1].j));
    }
}

//! The walk four spans at a time, in the lanes of AVX2 registers.
//!
//! A walk's points wait on each other only within a span: each is solved
//! from the one before it there, or from the span's start. On dense
//! waypoints (a metre apart, as GIS and CAD exports give them) a span holds
//! two or three of a walk's points, so the scalar walk is not one long
//! chain but many short ones, and its cost is the instructions of each
//! point's Newton step. Here the spans that hold points are taken four at
//! a time, one a lane, and their first points are solved together, then
//! their second, and so on: the same operations in the same order as the
//! scalar walk's short Newton step, four at once. Fused multiply-adds,
//! square roots and divisions round the same in a lane as alone, so every
//! point is the scalar walk's bit for bit.
//!
//! A lane whose step is not taken (no guess within reach, the step's check
//! failed, or the spline's end) is solved by the scalar walk's own code
//! ([`InSpan::solve`]) from the same state, so that what the lanes give is
//! what [`super::walk::Walk::to`] gives, point for point, in every case.

use std::arch::x86_64::{
    __m256d, __m256i, _CMP_EQ_OQ, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _mm256_add_epi64,
    _mm256_add_pd, _mm256_and_pd, _mm256_andnot_pd, _mm256_blendv_epi8, _mm256_blendv_pd,
    _mm256_castsi256_pd, _mm256_cmp_pd, _mm256_cmpgt_epi64, _mm256_div_pd, _mm256_fmadd_pd,
    _mm256_i64gather_pd, _mm256_loadu_pd, _mm256_loadu_si256, _mm256_min_pd, _mm256_movemask_pd,
    _mm256_mul_pd, _mm256_or_pd, _mm256_set1_epi64x, _mm256_set1_pd, _mm256_setzero_pd,
    _mm256_sqrt_pd, _mm256_storeu_pd, _mm256_storeu_si256, _mm256_sub_pd, _mm256_xor_pd,
};

use super::walk::{Heading, InSpan, Slope, SpanCursor, plan_curvature};
use super::{PartColumns, Span, Spline};
use crate::arith::Fused;
use crate::geometry::sampler::{JointSample, PartGrid};
use crate::geometry::track::Track;
use crate::numeric::GL3_X;

/// The most grid points (samples and middles) of a part the lanes take:
/// their buffers, kept by each thread from part to part, hold 28 bytes a
/// point (about 3.7 MB at this bound, a 6.5 km part at step 0.1 m).
pub(super) const MAX_GRID_POINTS: usize = 1 << 17;

/// A thread's buffers for the targets and what the walks give there, kept
/// from part to part.
#[derive(Default)]
struct Scratch {
    targets: [Vec<f64>; 2],
    runs: [Vec<Run>; 2],
    lanes: Vec<Lane>,
    samples: Solved,
    middles: Solved,
}

thread_local! {
    static SCRATCH: std::cell::RefCell<Scratch> = std::cell::RefCell::default();
    /// Points the lanes left to the scalar walk, for the tests to see both
    /// kinds.
    #[cfg(test)]
    static LEFT: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// [`Spline::fill_summary`] with the samples' and the middles' walks each
/// solved in lanes, then the columns formed from their points in order.
#[target_feature(enable = "avx2,fma")]
pub(super) fn fill_summary(
    spline: &Spline,
    at: &PartGrid,
    t: &mut Track,
    joints: &mut Vec<JointSample>,
) {
    let mut scratch = SCRATCH.with_borrow_mut(std::mem::take);
    let Scratch {
        targets,
        runs,
        lanes,
        samples,
        middles,
    } = &mut scratch;
    let cols = PartColumns::grow(at, t);
    let [sample_s, middle_s] = targets;
    sample_s.clear();
    sample_s.extend((0..cols.z.len()).map(|m| at.local_s(2 * (cols.i0 + m))));
    middle_s.clear();
    middle_s.extend((0..cols.middles.len()).map(|q| at.local_s(2 * (cols.j0 + q) + 1)));
    solve(
        spline,
        [sample_s, middle_s],
        runs,
        lanes,
        [samples, middles],
    );
    let mut heading = Heading::default();
    let solved = samples.span.iter().zip(&samples.u).zip(&samples.inv_speed);
    for (m, ((&j, &u), &inv)) in solved.enumerate() {
        let span = &spline.spans[j as usize];
        let (d1, d2) = span.plan_derivatives::<Fused>(u);
        cols.z[m] = span.z_at(u);
        cols.heading[m] = heading.next([d1[0], d1[1]], inv) + at.heading_offset;
        cols.limit[m] = plan_curvature(d1, d2, inv).abs();
    }
    let solved = middles.span.iter().zip(&middles.u).zip(&middles.inv_speed);
    for (c, ((&j, &u), &inv)) in cols.middles.iter_mut().zip(solved) {
        let (d1, d2) = spline.spans[j as usize].plan_derivatives::<Fused>(u);
        *c = plan_curvature(d1, d2, inv);
    }
    cols.check_joint(at, joints);
    SCRATCH.with_borrow_mut(|kept| *kept = scratch);
}

/// What a walk gives at each of its targets: the span, the parameter in it
/// and 1/σ there.
#[derive(Default)]
pub(super) struct Solved {
    pub(super) span: Vec<u32>,
    pub(super) u: Vec<f64>,
    pub(super) inv_speed: Vec<f64>,
}

/// A span that holds targets: its index, its targets' range and where it
/// starts along the spline.
#[derive(Clone, Copy)]
pub(super) struct Run {
    j: usize,
    first: usize,
    end: usize,
    start_m: f64,
}

/// Four f64s, a lane each, as they stand in memory.
type Lanes = [f64; 4];

/// The spans' fields the short Newton step reads, a lane each.
struct SpanLanes {
    width: __m256d,
    /// |dp/du|² in plan, lowest power first.
    q: [__m256d; 5],
    /// dp/du's coefficients in plan: b, 2c, 3d, each x and y.
    d1: [[__m256d; 2]; 3],
    /// d²p/du²'s: 2c, 6d.
    d2: [[__m256d; 2]; 2],
}

/// The walk's state in each lane, as [`InSpan`] holds it.
#[derive(Clone, Copy)]
struct StateLanes {
    u: __m256d,
    s_at_u: __m256d,
    inv_speed: __m256d,
    accel: __m256d,
    before: [__m256d; 2],
    /// The span's points held, as f64.
    count: __m256d,
}

/// The same as the lanes stand in memory, for the scalar walk to read and
/// write a lane at a time.
#[derive(Clone, Copy, Default)]
struct StateArrays {
    u: Lanes,
    s_at_u: Lanes,
    inv_speed: Lanes,
    accel: Lanes,
    before: [Lanes; 2],
    count: Lanes,
}

impl StateArrays {
    fn set(&mut self, r: usize, at: &InSpan) {
        self.u[r] = at.u;
        self.s_at_u[r] = at.s_at_u;
        self.inv_speed[r] = at.slope.inv_speed;
        self.accel[r] = at.slope.accel;
        self.before[0][r] = at.before[0];
        self.before[1][r] = at.before[1];
        self.count[r] = at.count as f64;
    }

    fn get(&self, r: usize) -> InSpan {
        InSpan {
            u: self.u[r],
            s_at_u: self.s_at_u[r],
            slope: Slope {
                inv_speed: self.inv_speed[r],
                accel: self.accel[r],
            },
            before: [self.before[0][r], self.before[1][r]],
            count: self.count[r] as usize,
        }
    }

    #[target_feature(enable = "avx2,fma")]
    fn load(&self) -> StateLanes {
        StateLanes {
            u: load(&self.u),
            s_at_u: load(&self.s_at_u),
            inv_speed: load(&self.inv_speed),
            accel: load(&self.accel),
            before: [load(&self.before[0]), load(&self.before[1])],
            count: load(&self.count),
        }
    }

    #[target_feature(enable = "avx2,fma")]
    fn of(state: &StateLanes) -> StateArrays {
        StateArrays {
            u: store(state.u),
            s_at_u: store(state.s_at_u),
            inv_speed: store(state.inv_speed),
            accel: store(state.accel),
            before: [store(state.before[0]), store(state.before[1])],
            count: store(state.count),
        }
    }
}

#[target_feature(enable = "avx2,fma")]
fn load(v: &Lanes) -> __m256d {
    // SAFETY: four f64s
    unsafe { _mm256_loadu_pd(v.as_ptr()) }
}

#[target_feature(enable = "avx2,fma")]
fn store(v: __m256d) -> Lanes {
    let mut out = [0.0; 4];
    // SAFETY: four f64s
    unsafe { _mm256_storeu_pd(out.as_mut_ptr(), v) };
    out
}

#[target_feature(enable = "avx2,fma")]
fn load_i(v: &[i64; 4]) -> __m256i {
    // SAFETY: four i64s
    unsafe { _mm256_loadu_si256(v.as_ptr().cast()) }
}

#[target_feature(enable = "avx2,fma")]
fn store_i(v: __m256i) -> [i64; 4] {
    let mut out = [0; 4];
    // SAFETY: four i64s
    unsafe { _mm256_storeu_si256(out.as_mut_ptr().cast(), v) };
    out
}

/// The two walks to each of their targets (each ascending, along the
/// spline from its start), as [`super::walk::Walk::to`] gives them one by
/// one, into `out`; `runs` and `lanes` are room for the spans that hold
/// them.
#[target_feature(enable = "avx2,fma")]
fn solve(
    spline: &Spline,
    targets: [&[f64]; 2],
    runs: &mut [Vec<Run>; 2],
    lanes: &mut Vec<Lane>,
    out: [&mut Solved; 2],
) {
    let [samples, middles] = out;
    for (w, out) in [(0, &mut *samples), (1, &mut *middles)] {
        let n = targets[w].len();
        out.span.clear();
        out.span.resize(n, 0);
        out.u.clear();
        out.u.resize(n, 0.0);
        out.inv_speed.clear();
        out.inv_speed.resize(n, 0.0);
        spans_of(spline, targets[w], &mut runs[w], &mut out.span);
    }
    merge(&runs[0], &runs[1], lanes);
    let mut out = [samples, middles];
    for group in lanes.chunks(4) {
        solve_group(&spline.spans, spline.length_m, targets, group, &mut out);
    }
}

/// Up to four spans' points of both walks, solved a point of each walk in
/// every lane at a time.
#[target_feature(enable = "avx2,fma")]
fn solve_group(
    spans: &[Span],
    length_m: f64,
    targets: [&[f64]; 2],
    group: &[Lane],
    out: &mut [&mut Solved; 2],
) {
    let Group {
        span,
        mut walks,
        longest,
    } = Group::new(spans, group);
    for t in 0..longest {
        for (w, chain) in walks.iter_mut().enumerate() {
            if !targets[w].is_empty() {
                chain.next(t, spans, group, &span, length_m, targets[w], out[w]);
            }
        }
    }
}

/// The spans that hold targets, in order, as the scalar walk moves on to
/// them (by its [`SpanCursor`]), and each target's span.
fn spans_of(spline: &Spline, targets: &[f64], runs: &mut Vec<Run>, span_of: &mut [u32]) {
    let mut cursor = SpanCursor::new(&spline.spans);
    runs.clear();
    for (i, &target) in targets.iter().enumerate() {
        cursor.advance(&spline.spans, target);
        let j = cursor.j;
        span_of[i] = j as u32;
        match runs.last_mut() {
            Some(run) if run.j == j => run.end = i + 1,
            _ => runs.push(Run {
                j,
                first: i,
                end: i + 1,
                start_m: cursor.start_m,
            }),
        }
    }
}

/// A span that holds targets of either walk, and each walk's range there
/// (empty where it has none).
#[derive(Clone, Copy)]
pub(super) struct Lane {
    j: usize,
    start_m: f64,
    ranges: [(usize, usize); 2],
}

/// The two walks' runs merged by span (both are in span order; a span both
/// walks reach starts at the same s in each, as both add the same lengths).
fn merge(samples: &[Run], middles: &[Run], lanes: &mut Vec<Lane>) {
    lanes.clear();
    let (mut a, mut b) = (0, 0);
    let lane = |run: &Run, w: usize| {
        let mut ranges = [(0, 0); 2];
        ranges[w] = (run.first, run.end);
        Lane {
            j: run.j,
            start_m: run.start_m,
            ranges,
        }
    };
    while a < samples.len() || b < middles.len() {
        match (samples.get(a), middles.get(b)) {
            (Some(x), Some(y)) if x.j == y.j => {
                let mut both = lane(x, 0);
                both.ranges[1] = (y.first, y.end);
                lanes.push(both);
                (a, b) = (a + 1, b + 1);
            }
            (Some(x), y) if y.is_none_or(|y| x.j < y.j) => {
                lanes.push(lane(x, 0));
                a += 1;
            }
            (_, Some(y)) => {
                lanes.push(lane(y, 1));
                b += 1;
            }
            (_, None) => unreachable!("a sample run is taken above"),
        }
    }
}

/// Up to four spans, a lane each, for both walks: the samples' walk and
/// the middles' walk are two chains the processor runs side by side.
struct Group {
    span: SpanLanes,
    walks: [Chain; 2],
    /// The most points a walk has in one of the lanes.
    longest: usize,
}

impl Group {
    #[target_feature(enable = "avx2,fma")]
    fn new(spans: &[Span], group: &[Lane]) -> Group {
        let lanes = group.len();
        // a lane with no span repeats the last one, and its results are not kept
        let lane = |r: usize| group[r.min(lanes - 1)];
        let offsets = load_i(&std::array::from_fn(|r| {
            (lane(r).j * size_of::<Span>()) as i64
        }));
        let base = spans.as_ptr().cast::<u8>();
        let field = |offset: usize| {
            // SAFETY: each lane's offset is that of a span of `spans`, and
            // `offset` is that of one of a span's f64s
            unsafe { _mm256_i64gather_pd::<1>(base.add(offset).cast(), offsets) }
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
        };
        let mut starts = StateArrays::default();
        for r in 0..4 {
            let lane = lane(r);
            starts.set(r, &InSpan::start(&spans[lane.j], lane.start_m));
        }
        let start = starts.load();
        // a walk with no targets is not stepped at all (`solve_group`)
        let walks: [Chain; 2] = std::array::from_fn(|w| Chain {
            state: start,
            first: load_i(&std::array::from_fn(|r| lane(r).ranges[w].0 as i64)),
            end: load_i(&std::array::from_fn(|r| {
                if r < lanes {
                    lane(r).ranges[w].1 as i64
                } else {
                    0
                }
            })),
            // an empty range reads the walk's first target, and keeps nothing
            last: load_i(&std::array::from_fn(|r| {
                (lane(r).ranges[w].1 as i64 - 1).max(0)
            })),
        });
        let longest = group
            .iter()
            .flat_map(|lane| lane.ranges.map(|(first, end)| end - first))
            .max()
            .unwrap_or(0);
        Group {
            span,
            walks,
            longest,
        }
    }
}

/// One walk's chain through a group's lanes: its state, and in each lane
/// its range of targets (`last` the range's last, or the walk's first
/// target where the range is empty).
struct Chain {
    state: StateLanes,
    first: __m256i,
    end: __m256i,
    last: __m256i,
}

impl Chain {
    /// Each lane's `t`-th point of its range, where it has one.
    #[target_feature(enable = "avx2,fma")]
    #[allow(clippy::too_many_arguments)]
    fn next(
        &mut self,
        t: usize,
        spans: &[Span],
        group: &[Lane],
        span: &SpanLanes,
        length_m: f64,
        targets: &[f64],
        out: &mut Solved,
    ) {
        let state = self.state;
        // a lane past its range's end repeats its last target, and its
        // result is not kept
        let at = _mm256_add_epi64(self.first, _mm256_set1_epi64x(t as i64));
        let active = _mm256_castsi256_pd(_mm256_cmpgt_epi64(self.end, at));
        let index = _mm256_blendv_epi8(at, self.last, _mm256_cmpgt_epi64(at, self.last));
        // SAFETY: every lane's index is one of `targets`
        let target = unsafe { _mm256_i64gather_pd::<8>(targets.as_ptr(), index) };
        let (taken, u, (inv_speed, accel)) = step(span, &state, target, length_m);
        let kept = _mm256_and_pd(taken, active);
        // the state moves on in the lanes whose step was taken, as
        // `InSpan::moved` moves it
        let moved = |old, new| _mm256_blendv_pd(old, new, kept);
        let one = _mm256_set1_pd(1.0);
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
                _mm256_min_pd(_mm256_add_pd(state.count, one), _mm256_set1_pd(3.0)),
            ),
        };
        let (index, u, inv_speed) = (store_i(index), store(u), store(inv_speed));
        let (kept, left) = (
            _mm256_movemask_pd(kept),
            _mm256_movemask_pd(_mm256_andnot_pd(taken, active)),
        );
        for r in 0..4 {
            if kept & (1 << r) != 0 {
                let i = index[r] as usize;
                out.u[i] = u[r];
                out.inv_speed[i] = inv_speed[r];
            }
        }
        if left != 0 {
            // the lanes the step left, by the scalar walk from their state
            let mut arrays = StateArrays::of(&self.state);
            let target = store(target);
            for r in (0..4).filter(|r| left & (1 << r) != 0) {
                #[cfg(test)]
                LEFT.set(LEFT.get() + 1);
                let mut at = arrays.get(r);
                let (u, slope) = scalar(&spans[group[r].j], &at, target[r], length_m);
                at.moved(u, target[r], slope);
                arrays.set(r, &at);
                let i = index[r] as usize;
                out.u[i] = u;
                out.inv_speed[i] = slope.inv_speed;
            }
            self.state = arrays.load();
        }
    }
}

/// A point as the scalar walk solves it: the span's end at the spline's
/// end, else [`InSpan::solve`], and the slope from the derivatives where
/// the Newton step did not give it.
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
#[target_feature(enable = "avx2,fma")]
fn step(
    span: &SpanLanes,
    state: &StateLanes,
    target: __m256d,
    length_m: f64,
) -> (__m256d, __m256d, (__m256d, __m256d)) {
    let splat = |x: f64| _mm256_set1_pd(x);
    let fma = |a, b, c| _mm256_fmadd_pd(a, b, c);
    let (add, sub, mul) = (
        |a, b| _mm256_add_pd(a, b),
        |a, b| _mm256_sub_pd(a, b),
        |a, b| _mm256_mul_pd(a, b),
    );
    let abs = |a| _mm256_and_pd(a, _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX)));
    let neg = |a| _mm256_xor_pd(a, splat(-0.0));
    let le = |a, b| _mm256_cmp_pd::<_CMP_LE_OQ>(a, b);
    // `numeric::within`: below 0 is 0, above hi is hi, NaN stays
    let within = |x, hi| {
        let below = _mm256_cmp_pd::<_CMP_LT_OQ>(x, _mm256_setzero_pd());
        let x = _mm256_blendv_pd(x, _mm256_setzero_pd(), below);
        _mm256_blendv_pd(x, hi, _mm256_cmp_pd::<_CMP_GT_OQ>(x, hi))
    };
    let width = span.width;
    let (u_ref, s_ref) = (state.u, state.s_at_u);
    let hop = sub(target, s_ref);
    // `InSpan::solve`: the parabola's guess where the span has three points
    // and the hop is short
    let [b, c] = state.before;
    let parabola = within(fma(splat(3.0), u_ref, sub(c, mul(splat(3.0), b))), width);
    let by_parabola = _mm256_and_pd(
        _mm256_cmp_pd::<_CMP_EQ_OQ>(state.count, splat(3.0)),
        le(hop, splat(0.5)),
    );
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
    let reach = _mm256_or_pd(by_parabola, le(abs(hop), splat(0.5)));
    let uu = _mm256_blendv_pd(taylor, parabola, by_parabola);
    // `Span::newton_step`
    let speed = |u| {
        let q = &span.q;
        let u2 = mul(u, u);
        _mm256_sqrt_pd(fma(
            u2,
            fma(u2, q[4], fma(q[3], u, q[2])),
            fma(q[1], u, q[0]),
        ))
    };
    let [b, c2, d3] = &span.d1;
    let [e2, d6] = &span.d2;
    let g1: [__m256d; 2] = std::array::from_fn(|k| fma(uu, fma(uu, d3[k], c2[k]), b[k]));
    let g2: [__m256d; 2] = std::array::from_fn(|k| fma(uu, d6[k], e2[k]));
    let dot = |a: [__m256d; 2], b: [__m256d; 2]| fma(a[0], b[0], mul(a[1], b[1]));
    let inv_slope = _mm256_div_pd(splat(1.0), _mm256_sqrt_pd(dot(g1, g1)));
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
    let bound = add(abs(sigma1), splat(5e-4));
    let u = sub(uu, step);
    let checked = _mm256_and_pd(
        le(mul(mul(bound, step), step), splat(1e-12)),
        _mm256_and_pd(le(_mm256_setzero_pd(), u), le(u, width)),
    );
    let before_end = _mm256_cmp_pd::<_CMP_LT_OQ>(target, splat(length_m));
    let taken = _mm256_and_pd(_mm256_and_pd(checked, reach), before_end);
    // d6 is p''' = 6 d
    let sigma2 = mul(
        fma(neg(sigma1), sigma1, add(dot(g2, g2), dot(g1, *d6))),
        inv_slope,
    );
    let a1 = mul(sigma1, inv_slope);
    let b1 = fma(a1, a1, mul(mul(splat(-0.5), sigma2), inv_slope));
    let inv_speed = mul(inv_slope, fma(step, fma(step, b1, a1), splat(1.0)));
    let accel = fma(neg(step), sigma2, sigma1);
    (taken, u, (inv_speed, accel))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arith;
    use crate::error::RouteId;
    use crate::geometry::spline::walk::Walk;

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

    /// Both walks in lanes give what the scalar walk gives at every point,
    /// bit for bit: span, parameter and 1/σ, on hops the short step takes
    /// and on ones it leaves to the scalar walk (0.7 m, and where the plan
    /// speed dips), with targets at the spans' own ends, at the spline's
    /// end, and with no middles.
    #[test]
    fn lanes_are_the_scalar_walk_bit_for_bit() {
        if !arith::fused_available() {
            return;
        }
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
                let (mut runs, mut lanes) = ([vec![], vec![]], vec![]);
                let (mut a, mut b) = (Solved::default(), Solved::default());
                // SAFETY: the processor has AVX2 and FMA
                unsafe {
                    solve(
                        &spline,
                        [&samples, &middles],
                        &mut runs,
                        &mut lanes,
                        [&mut a, &mut b],
                    )
                };
                for (targets, solved) in [(&samples, &a), (&middles, &b)] {
                    let mut walk = Walk::<Fused>::new(&spline);
                    for (i, &target) in targets.iter().enumerate() {
                        let p = walk.to(target);
                        assert_eq!(solved.span[i] as usize, p.j, "span at {target}");
                        assert_eq!(
                            solved.u[i].to_bits(),
                            p.u.to_bits(),
                            "u at {target}: {} vs {}",
                            solved.u[i],
                            p.u
                        );
                        assert_eq!(
                            solved.inv_speed[i].to_bits(),
                            p.inv_speed.to_bits(),
                            "1/σ at {target}"
                        );
                    }
                    points += targets.len();
                }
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
}

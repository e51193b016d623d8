//! The waypoint spline: a natural C2 cubic through the waypoints,
//! parametrised by the plan chord length, and its sampling by two arc-length
//! walks (one for the samples, one for the segment middles).
//!
//! The spans and their evaluation are here; the natural-spline system is
//! solved in [`tridiagonal`], and the walk to given arc lengths, with its
//! mathematics, is in [`walk`]. Where the processor has AVX2 and FMA, the
//! summary's walks run four spans at a time in [`lanes`] (eight with
//! AVX-512), to the same points bit for bit.

#[cfg(target_arch = "x86_64")]
mod lanes;
#[cfg(test)]
mod reference;
mod tridiagonal;
mod walk;

#[cfg(target_arch = "x86_64")]
use crate::arith;
use crate::arith::{Arith, Fused, Plain, fmax};
use crate::error::{ErrorKind, GradeAt, Result, RouteId};
use crate::numeric::{gl5, grow, integrate, zeroed};

use super::sampler::{JointSample, PartGrid, Point, Sink, Want};
use super::track::Track;
use super::{MAX_COORDINATE_M, MAX_GRADE_PERMILLE, MAX_WAYPOINTS};
use walk::{Heading, Walk};

/// A spline span whose plan speed |dp/du| (about 1 for chord-length
/// parameters) falls below this somewhere doubles back on itself.
const MIN_PLAN_SPEED_RATIO: f64 = 0.05;

/// A thread's buffers for a spline's setup (the chords, their reciprocals
/// and slopes, the system), kept from spline to spline: a batch of dense
/// routes would otherwise allocate, zero and free five of them a route.
/// Kept only for splines of at most [`MAX_KEPT_CHORDS`] chords.
#[derive(Default)]
struct SetupScratch {
    h: Vec<f64>,
    inv_h: Vec<f64>,
    slopes: Vec<[f64; 3]>,
    system: tridiagonal::NaturalSystem,
}

/// The most chords whose setup buffers a thread keeps: 72 bytes a chord,
/// 1.2 MB at this bound (a 16 km route of waypoints a metre apart).
const MAX_KEPT_CHORDS: usize = 1 << 14;

thread_local! {
    static SETUP: std::cell::RefCell<SetupScratch> = std::cell::RefCell::default();
    /// The spans' vector of the last spline the thread dropped, for its
    /// next spline: a dense route's is 40 KB, which glibc serves from its
    /// large bins, consolidating the small ones first.
    static SPANS: std::cell::Cell<Option<Vec<Span>>> = const { std::cell::Cell::new(None) };
}

/// The most spans whose vector a thread keeps: 1.1 MB at 272 bytes a span.
const MAX_KEPT_SPANS: usize = 1 << 12;

impl Drop for Spline {
    fn drop(&mut self) {
        if self.spans.capacity() <= MAX_KEPT_SPANS {
            SPANS.set(Some(std::mem::take(&mut self.spans)));
        }
    }
}

/// A natural C2 cubic spline through the waypoints, parametrised by the
/// plan chord length; each coordinate is a cubic per span.
pub(super) struct Spline {
    spans: Vec<Span>,
    /// The spans' lengths added up, in order.
    length_m: f64,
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
    pub(super) fn new(route: &RouteId, points: &[[f64; 3]]) -> Result<Spline> {
        #[cfg(target_arch = "x86_64")]
        if arith::fused_available() {
            // SAFETY: the processor has the features `new_wide` is compiled for
            return unsafe { Self::new_wide(route, points) };
        }
        Self::new_with(route, points)
    }

    /// [`Spline::new`] compiled for AVX2, which lets the compiler put the
    /// spans' divisions and square roots side by side in wide registers.
    /// Without FMA and with no `mul_add` here, it rounds as the plain build
    /// does, bit for bit (Rust never fuses a multiply and an add itself).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn new_wide(route: &RouteId, points: &[[f64; 3]]) -> Result<Spline> {
        Self::new_with(route, points)
    }

    #[inline(always)]
    fn new_with(route: &RouteId, points: &[[f64; 3]]) -> Result<Spline> {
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
        // |v| <= the bound fails for NaN and ±infinity as well as for a
        // coordinate too far, so one compare a coordinate (and no branch)
        // finds whether any is bad; which one, and why, only then
        let within = points
            .iter()
            .flatten()
            .fold(true, |ok, v| ok & (v.abs() <= MAX_COORDINATE_M));
        if !within {
            check_coordinates(route, points)?;
        }
        let n = points.len() - 1;
        // each chord's width h_j in plan, its reciprocal and its slope
        // (P_{j+1} − P_j) / h_j, which the system's right-hand side and the
        // cubic's linear term share. The chords are measured from both ends
        // at once, and each inner waypoint's row goes into the system as its
        // second chord comes: the rows above the middle one from the first
        // chord on, those below it from the last back, so that the system's
        // two eliminations run beside each other and beside the chords' own
        // work (see `tridiagonal`)
        let mut scratch = SETUP.with_borrow_mut(std::mem::take);
        let SetupScratch {
            h,
            inv_h,
            slopes,
            system,
        } = &mut scratch;
        zeroed(h, n);
        zeroed(inv_h, n);
        zeroed(slopes, n);
        system.reset(n);
        let (h, inv_h, slopes) = (&mut h[..], &mut inv_h[..], &mut slopes[..]);
        let k = system.twist();
        for t in 0..n.div_ceil(2) {
            let (top, bottom) = (t, n - 1 - t);
            for j in [top, bottom] {
                match chord(route, points, j) {
                    Ok((d, inv_d, slope)) => (h[j], inv_h[j], slopes[j]) = (d, inv_d, slope),
                    // the first bad chord along the route, which this one
                    // measured from the far end may not be
                    Err(e) => return Err(first_bad_chord(route, points, e)),
                }
            }
            if (1..k).contains(&top) {
                system.push_above(top, [h[top - 1], h[top]], [slopes[top - 1], slopes[top]]);
            }
            let below = bottom + 1;
            if below > k && below < n {
                system.push_below(
                    below,
                    [h[bottom], h[below]],
                    [slopes[bottom], slopes[below]],
                );
            }
        }
        // the spans outwards from the middle row, each as soon as the
        // substitution gives the second derivative at its far end (natural
        // ends: m_0 = m_n = 0), so that each span's work runs beside the
        // substitution's two chains; each is written to its own slot
        let mut spans: Vec<Span> = match SPANS.take() {
            Some(mut kept) if kept.capacity() >= n => {
                kept.clear();
                kept
            }
            _ => Vec::with_capacity(n),
        };
        let mut spans_out = SpanSlots {
            points,
            h,
            inv_h,
            slopes,
            slots: &mut spans.spare_capacity_mut()[..n],
            first_cusp: None,
        };
        if k == 0 {
            spans_out.build(0, [0.0; 3], [0.0; 3]);
        } else {
            let mk = system.solve_twist([h[k - 1], h[k]], [slopes[k - 1], slopes[k]]);
            // m_{j+1} of the next span above the middle, m_j of the next below
            let (mut above, mut below) = (mk, mk);
            for t in 0..n - k {
                if t < k {
                    let j = k - 1 - t;
                    let m0 = if j > 0 {
                        system.substitute(j, h[j], above)
                    } else {
                        [0.0; 3]
                    };
                    spans_out.build(j, m0, above);
                    above = m0;
                }
                let j = k + t;
                let m1 = if j + 1 < n {
                    system.substitute(j + 1, h[j], below)
                } else {
                    [0.0; 3]
                };
                spans_out.build(j, below, m1);
                below = m1;
            }
        }
        if let Some((index, ratio)) = spans_out.first_cusp {
            return Err(ErrorKind::WaypointCusp {
                route: rid(),
                index,
                ratio,
            }
            .into());
        }
        // SAFETY: with no cusp, the loop wrote each of the n slots, which the
        // vector's capacity holds
        unsafe { spans.set_len(n) };
        // (a spline refused above leaves the thread to allocate them anew)
        if n <= MAX_KEPT_CHORDS {
            SETUP.with_borrow_mut(|kept| *kept = scratch);
        }
        // added up first to last
        let length_m = spans.iter().fold(0.0, |sum, span| sum + span.length_m);
        Ok(Spline { spans, length_m })
    }

    pub(super) fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Points at ascending arc lengths `s` along the spline; a segment
    /// middle (not a sample) gets only its curvature.
    ///
    /// The samples and the middles are walked to by two walks, each from its
    /// own previous point a whole step back: two dependency chains, which
    /// the processor runs side by side, where one through every point would
    /// be twice as long.
    pub(super) fn eval(&self, s: &[f64], want: Want, emit: &mut impl Sink) {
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
    pub(super) fn fill_summary(&self, at: &PartGrid, t: &mut Track, joints: &mut Vec<JointSample>) {
        #[cfg(target_arch = "x86_64")]
        {
            use lanes::{Avx2, Avx512, Width};
            // the lanes keep each grid point's target (and a sample's tangent
            // and 1/σ) for the part: past `lanes::MAX_GRID_POINTS` the scalar
            // walk, which keeps nothing, gives the same points
            if at.ks.len() <= lanes::MAX_GRID_POINTS {
                if let Some(w) = Avx512::detect() {
                    // SAFETY: the token stands for the features it is compiled for
                    return unsafe { self.fill_summary_avx512(w, at, t, joints) };
                }
                if let Some(w) = Avx2::detect() {
                    // SAFETY: as above
                    return unsafe { self.fill_summary_avx2(w, at, t, joints) };
                }
            }
            if arith::fused_available() {
                // SAFETY: the processor has the features `fill_summary_fused` is compiled for
                return unsafe { self.fill_summary_fused(at, t, joints) };
            }
        }
        self.fill_summary_with::<Plain>(at, t, joints)
    }

    /// [`Spline::fill_summary`] compiled for AVX2 and FMA, with fused
    /// multiply-adds, by the scalar walk.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn fill_summary_fused(&self, at: &PartGrid, t: &mut Track, joints: &mut Vec<JointSample>) {
        self.fill_summary_with::<Fused>(at, t, joints)
    }

    /// [`Spline::fill_summary`] with the walks four spans at a time.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn fill_summary_avx2(
        &self,
        w: lanes::Avx2,
        at: &PartGrid,
        t: &mut Track,
        joints: &mut Vec<JointSample>,
    ) {
        lanes::fill_summary(w, self, at, t, joints)
    }

    /// [`Spline::fill_summary`] with the walks eight spans at a time.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma,avx512f")]
    fn fill_summary_avx512(
        &self,
        w: lanes::Avx512,
        at: &PartGrid,
        t: &mut Track,
        joints: &mut Vec<JointSample>,
    ) {
        lanes::fill_summary(w, self, at, t, joints)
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
        let cols = PartColumns::grow(at, t);
        let (i0, mids) = (cols.i0, &mut *cols.middles);
        // a part that starts on a middle has it first
        let lead = usize::from(at.ks.start % 2 == 1 && !mids.is_empty());
        if lead == 1 {
            mids[0] = middles.to(at.local_s(at.ks.start)).curvature();
        }
        for m in 0..cols.z.len() {
            let k = 2 * (i0 + m);
            let p = samples.to(at.local_s(k));
            let curvature = p.curvature();
            cols.z[m] = p.span.z_at(p.u);
            cols.heading[m] = heading.next([p.d1[0], p.d1[1]], p.inv_speed) + at.heading_offset;
            cols.limit[m] = curvature.abs();
            if let Some(c) = mids.get_mut(m + lead) {
                *c = middles.to(at.local_s(k + 1)).curvature();
            }
        }
        cols.check_joint(at, joints);
    }
}

/// A part's summary columns, each grown by the part's samples (even grid
/// indices from `i0`) or middles (odd ones, the `j`-th at 2 j + 1 from
/// `j0`) and cut to that length, so that the fill loops' stores take no
/// bounds checks.
struct PartColumns<'t> {
    i0: usize,
    j0: usize,
    z: &'t mut [f64],
    heading: &'t mut [f64],
    limit: &'t mut [f64],
    middles: &'t mut [f64],
}

impl<'t> PartColumns<'t> {
    #[inline(always)]
    fn grow(at: &PartGrid, t: &'t mut Track) -> PartColumns<'t> {
        let (i0, i1) = (at.ks.start.div_ceil(2), at.ks.end.div_ceil(2));
        let (j0, j1) = (at.ks.start / 2, at.ks.end / 2);
        let (n, n_mid) = (i1 - i0, j1 - j0);
        let from = grow(&mut t.z_m, n);
        grow(&mut t.heading_rad, n);
        grow(&mut t.limit_curvature_per_m, n);
        let from_mid = grow(&mut t.segment_curvature_per_m, n_mid);
        PartColumns {
            i0,
            j0,
            z: &mut t.z_m[from..][..n],
            heading: &mut t.heading_rad[from..][..n],
            limit: &mut t.limit_curvature_per_m[from..][..n],
            middles: &mut t.segment_curvature_per_m[from_mid..][..n_mid],
        }
    }

    /// A part that starts on a sample at a joint: the only sample the
    /// joint's other side can be, so it is checked here, not in the loops.
    #[inline(always)]
    fn check_joint(&self, at: &PartGrid, joints: &mut Vec<JointSample>) {
        if 2 * self.i0 == at.ks.start
            && let (Some(&first), Some(left)) = (self.limit.first(), at.joint_left.map(f64::abs))
            && left != first
        {
            joints.push((self.i0, left));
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
        plan_speed_of(&self.speed2, u)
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

    fn z_at(&self, u: f64) -> f64 {
        let [a, b, c, d] = &self.coef;
        a[2] + u * (b[2] + u * (c[2] + u * d[2]))
    }
}

/// Where a spline's setup writes its spans, each to its own slot as the
/// substitution gives its ends' second derivatives, from the chords'
/// widths, reciprocals and slopes; and the first span along the route that
/// doubles back, if any.
struct SpanSlots<'a> {
    points: &'a [[f64; 3]],
    h: &'a [f64],
    inv_h: &'a [f64],
    slopes: &'a [[f64; 3]],
    slots: &'a mut [std::mem::MaybeUninit<Span>],
    first_cusp: Option<(usize, f64)>,
}

impl SpanSlots<'_> {
    /// Span `j`, of second derivatives `m0` and `m1` at its ends, written to
    /// its slot, or its cusp kept if it is the first one along the route.
    /// A method inlined into the setup, not a closure: a closure takes the
    /// target features of the function it is written in, here `new_with`,
    /// which has none, and the compiler keeps this one out of line, so it
    /// would build without `new_wide`'s AVX2 (as plain SSE2: two lanes, and
    /// a register copy an operation).
    #[inline(always)]
    fn build(&mut self, j: usize, m0: [f64; 3], m1: [f64; 3]) {
        let (h, inv_h) = (self.h[j], self.inv_h[j]);
        match span_at(self.points[j], self.slopes[j], h, inv_h, m0, m1) {
            Ok(span) => {
                self.slots[j].write(span);
            }
            Err(ratio) => {
                if self.first_cusp.is_none_or(|(first, _)| j < first) {
                    self.first_cusp = Some((j, ratio));
                }
            }
        }
    }
}

/// Chord `j` of the waypoints: its width in plan, the width's reciprocal
/// and its slope (P_{j+1} − P_j) / h_j, or the error of a waypoint that
/// repeats the one before it or of a grade beyond the bound.
#[inline(always)]
fn chord(route: &RouteId, points: &[[f64; 3]], j: usize) -> Result<(f64, f64, [f64; 3])> {
    let (a, b) = (points[j], points[j + 1]);
    // a root of the sum of squares, not hypot: with coordinates held to
    // MAX_COORDINATE_M the squares neither overflow nor matter below 1e-9
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let d = (dx * dx + dy * dy).sqrt();
    let scale = a[0].abs().max(a[1].abs()).max(1.0);
    if !(d > 1e-9 * scale) {
        return Err(ErrorKind::DuplicateWaypoint {
            route: route.clone(),
            index: j + 1,
            prev: j,
            x: b[0],
            y: b[1],
            distance_m: d,
        }
        .into());
    }
    let inv_d = 1.0 / d;
    let slope = [dx * inv_d, dy * inv_d, (b[2] - a[2]) * inv_d];
    // the rise over the distance in plan, held to the bound
    let grade_permille = slope[2] * 1000.0;
    if grade_permille.abs() > MAX_GRADE_PERMILLE {
        return Err(ErrorKind::GradeTooSteep {
            route: route.clone(),
            at: GradeAt::Waypoints { from: j },
            grade_permille,
            max_permille: MAX_GRADE_PERMILLE,
        }
        .into());
    }
    Ok((d, inv_d, slope))
}

/// The error of the first bad chord along the route, `found` being the
/// error of one of them.
#[cold]
fn first_bad_chord(route: &RouteId, points: &[[f64; 3]], found: crate::Error) -> crate::Error {
    (0..points.len() - 1)
        .find_map(|j| chord(route, points, j).err())
        .unwrap_or(found)
}

/// The span of a chord from `point` of `slope`, width `width` (and its
/// reciprocal), and the second derivatives `m0`, `m1` at its ends; or the
/// least ratio of its plan speed where it nearly stops (a cusp).
#[inline(always)]
fn span_at(
    point: [f64; 3],
    slope: [f64; 3],
    width: f64,
    inv_width: f64,
    m0: [f64; 3],
    m1: [f64; 3],
) -> std::result::Result<Span, f64> {
    // the linear term is the chord's slope less the curvature's share
    let coef = [
        point,
        std::array::from_fn(|c| slope[c] - width * (2.0 * m0[c] + m1[c]) * (1.0 / 6.0)),
        std::array::from_fn(|c| m0[c] * 0.5),
        std::array::from_fn(|c| (m1[c] - m0[c]) * (inv_width * (1.0 / 6.0))),
    ];
    let speed2 = speed_squared_quartic(&coef);
    // a chord-length spline runs at about unit plan speed; where it nearly stops,
    // the waypoints double back (a cusp) and arc length, heading and curvature
    // break down (the error names the first such span)
    if !steady_speed_clears_cusp(&speed2, width) && !plan_speed_clears_cusp(&coef, width) {
        let ratio = sampled_plan_speed_min(&coef, width);
        if !(ratio >= MIN_PLAN_SPEED_RATIO) {
            return Err(ratio);
        }
    }
    let [_, b, c, d] = coef;
    Ok(Span {
        coef,
        speed2,
        d1: [b, c.map(|c| 2.0 * c), d.map(|d| 3.0 * d)],
        d2: [c.map(|c| 2.0 * c), d.map(|d| 6.0 * d)],
        width,
        length_m: arc_length(&speed2, width),
    })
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

/// The span's horizontal arc length ∫₀ʰ σ: one 5-point Gauss–Legendre
/// rule where the speed² quartic Q varies little over the span, else the
/// adaptive rule (to 1e-13).
///
/// With Q = Q₀ (1 + ε(u)), σ = √Q₀ (1 + ε/2 − ε²/8 + ε³/16 − …). ε is a
/// quartic, so the rule (exact to degree 9) integrates the first three
/// terms exactly and misses only part of the ε³ term and beyond. The
/// rule is taken where |ε| ≤ 1 % provably (the quartic's coefficients'
/// sum at h bounds it): there a test finds it within 5e-13 relative of
/// the adaptive rule (and within 1e-11 at 5 %, so the error goes as
/// about ε³). Dense waypoints (a metre apart on curves of 30 m radius or
/// more) take the single rule on every span.
///
/// Inlined, so that the single rule compiles with `Spline::new` (for AVX2
/// where it is); the adaptive rule stays out of line.
#[inline(always)]
fn arc_length(q: &[f64; 5], h: f64) -> f64 {
    if speed_squared_drift(q, h) <= 0.01 * q[0] {
        gl5(|u| plan_speed_of(q, u), 0.0, h)
    } else {
        arc_length_adaptive(q, h)
    }
}

/// [`arc_length`] by the adaptive rule, to 1e-13.
#[inline(never)]
fn arc_length_adaptive(q: &[f64; 5], h: f64) -> f64 {
    integrate(|u| plan_speed_of(q, u), 0.0, h)
}

/// How far the speed² quartic `q` can move from q[0] = |p'(0)|² over
/// [0, h]: its other terms' magnitudes added up at h.
#[inline(always)]
fn speed_squared_drift(q: &[f64; 5], h: f64) -> f64 {
    h * (q[1].abs() + h * (q[2].abs() + h * (q[3].abs() + h * q[4].abs())))
}

/// Whether the plan speed provably stays above the cusp bound, read off the
/// speed² quartic `q` without a square root: where it moves by at most 1 %
/// from q[0] (as on every dense span), |p'|² ≥ 0.99 q[0], and q[0] ≥ 2 times
/// the bound² leaves |p'| at least 1.4 times the bound, a margin far above
/// the quartic's rounding. A span that fails this takes the check below.
#[inline(always)]
fn steady_speed_clears_cusp(q: &[f64; 5], h: f64) -> bool {
    speed_squared_drift(q, h) <= 0.01 * q[0]
        && q[0] >= 2.0 * MIN_PLAN_SPEED_RATIO * MIN_PLAN_SPEED_RATIO
}

/// |p'(u)| in plan from the speed² quartic `q` (0 where rounding leaves
/// the quartic below zero, or NaN).
#[inline(always)]
fn plan_speed_of(q: &[f64; 5], u: f64) -> f64 {
    // Estrin's scheme, as `Span::plan_speed_squared` in plain arithmetic
    let u2 = u * u;
    fmax(
        0.0,
        u2 * (u2 * q[4] + (q[3] * u + q[2])) + (q[1] * u + q[0]),
    )
    .sqrt()
}

/// Whether the plan speed |p'(u)| provably stays above the cusp bound on
/// the whole span: |b| − 2|c| h − 3|d| h² bounds it from below (p' = b +
/// 2 c u + 3 d u²), with a margin for rounding. A dense or gentle span
/// passes here, without the 33-point scan; one that does not is scanned.
#[inline(always)]
fn plan_speed_clears_cusp(coef: &[[f64; 3]; 4], h: f64) -> bool {
    let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1]).sqrt();
    let [_, b, c, d] = *coef;
    let low = norm(b) - h * (2.0 * norm(c) + 3.0 * h * norm(d));
    low >= MIN_PLAN_SPEED_RATIO * (1.0 + 1e-6)
}

/// The least plan speed |p'(u)| of a span at 33 evenly spaced points: the
/// cusp check's measure (a 33rd of the span resolves a dip of the plan
/// speed on any span the bound above leaves).
fn sampled_plan_speed_min(coef: &[[f64; 3]; 4], h: f64) -> f64 {
    (0..=32)
        .map(|q| {
            let u = h * q as f64 / 32.0;
            let d = [
                coef[1][0] + u * (2.0 * coef[2][0] + 3.0 * u * coef[3][0]),
                coef[1][1] + u * (2.0 * coef[2][1] + 3.0 * u * coef[3][1]),
            ];
            d[0] * d[0] + d[1] * d[1]
        })
        .fold(f64::INFINITY, f64::min)
        .sqrt()
}

/// The first waypoint coordinate that is not finite or lies beyond
/// MAX_COORDINATE_M, as an error.
#[cold]
fn check_coordinates(route: &RouteId, points: &[[f64; 3]]) -> Result<()> {
    for (index, p) in points.iter().enumerate() {
        for (axis, &value) in ['x', 'y', 'z'].iter().zip(p) {
            if !value.is_finite() {
                return Err(ErrorKind::NonFiniteWaypoint {
                    route: route.clone(),
                    index,
                    axis: *axis,
                    value,
                }
                .into());
            }
            if value.abs() > MAX_COORDINATE_M {
                return Err(ErrorKind::WaypointTooFar {
                    route: route.clone(),
                    index,
                    axis: *axis,
                    value,
                    max_m: MAX_COORDINATE_M,
                }
                .into());
            }
        }
    }
    Ok(())
}

/// Waypoint sets the walk's tests share.
#[cfg(test)]
mod fixtures {
    use super::Spline;
    use crate::error::RouteId;
    use crate::geometry::Geometry;

    /// The waypoints of `count` synthesized routes (seed `seed`) of the
    /// given lengths, all waypoints.
    pub(super) fn synth_waypoints(
        count: usize,
        seed: u64,
        min_length_m: f64,
        max_length_m: f64,
    ) -> Vec<Vec<[f64; 3]>> {
        let options = crate::synth::SynthOptions {
            min_length_m,
            max_length_m,
            waypoint_share: 1.0,
        };
        crate::synth::routes(count, seed, &options)
            .iter()
            .map(|r| match &r.geometry {
                Geometry::Waypoints(points) => points.clone(),
                _ => panic!("waypoints asked for"),
            })
            .collect()
    }

    /// `count` three-point splines that turn back by 150–178°, where the
    /// plan speed dips (only ones the spline takes, with no cusp).
    pub(super) fn sharp_turns(rng: &mut crate::synth::Rng, count: usize) -> Vec<Vec<[f64; 3]>> {
        let mut turns = Vec::with_capacity(count);
        while turns.len() < count {
            let (a, b) = (rng.uniform(0.5, 30.0), rng.uniform(0.5, 30.0));
            let turn = rng.uniform(2.6, 3.1);
            let points = vec![
                [0.0, 0.0, 0.0],
                [a, 0.0, 0.0],
                [a + b * turn.cos(), b * turn.sin(), 1.0],
            ];
            if Spline::new(&RouteId::from("sharp"), &points).is_ok() {
                turns.push(points);
            }
        }
        turns
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{MAX_WAYPOINTS, Route};
    use approx::assert_relative_eq;
    use std::f64::consts::PI;

    /// Every field of every span, then the length, as bits: two splines
    /// with the same are the same spline.
    fn bits(s: &Spline) -> Vec<u64> {
        let span = |span: &Span| {
            let Span {
                coef,
                speed2,
                d1,
                d2,
                width,
                length_m,
            } = span;
            let columns = coef.iter().chain(d1).chain(d2).flatten();
            columns
                .chain(speed2)
                .chain([width, length_m])
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
        };
        s.spans
            .iter()
            .flat_map(span)
            .chain([s.length_m.to_bits()])
            .collect()
    }

    /// A spline set up in a thread's kept buffers, after longer and
    /// shorter ones and one refused, is the one set up on a fresh thread,
    /// bit for bit.
    #[test]
    fn kept_setup_buffers_leave_no_trace() {
        let route = RouteId::from("kept");
        let arc = |n: usize, r: f64| -> Vec<[f64; 3]> {
            (0..n)
                .map(|k| {
                    let a = k as f64 / r;
                    [r * a.sin(), r * (1.0 - a.cos()), 0.01 * k as f64]
                })
                .collect()
        };
        let shapes = [
            arc(151, 40.0),
            arc(9, 7.0),
            arc(400, 90.0),
            arc(2, 5.0),
            arc(37, 12.0),
        ];
        let fresh: Vec<Vec<u64>> = shapes
            .iter()
            .map(|p| {
                let p = p.clone();
                let route = route.clone();
                std::thread::spawn(move || bits(&Spline::new(&route, &p).unwrap()))
                    .join()
                    .unwrap()
            })
            .collect();
        // refused at its spans (a cusp) and at its chords (a repeated point)
        let cusp = [[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [5.0, 0.0, 0.0]];
        let repeated = [
            [0.0, 0.0, 0.0],
            [3.0, 1.0, 0.0],
            [3.0, 1.0, 0.0],
            [5.0, 0.0, 0.0],
        ];
        for _ in 0..2 {
            for (p, expected) in shapes.iter().zip(&fresh) {
                assert!(Spline::new(&route, &cusp).is_err());
                assert!(Spline::new(&route, &repeated).is_err());
                assert_eq!(&bits(&Spline::new(&route, p).unwrap()), expected);
            }
        }
    }

    /// The chords are measured from both ends at once; an error still
    /// names the first bad chord along the route, wherever the other is.
    #[test]
    fn the_first_bad_chord_is_named() {
        let route = RouteId::from("r");
        let straight =
            |n: usize| -> Vec<[f64; 3]> { (0..n).map(|k| [k as f64, 0.0, 0.0]).collect() };
        for n in [3, 4, 9, 40, 41] {
            for (first, second) in [(1, n - 2), (n - 2, 1), (0, n - 2), (n / 2, n / 2 + 1)] {
                if first + 1 >= n || second + 1 >= n || first == second {
                    continue;
                }
                // chord `first` rises too steeply, chord `second` ends on its own start
                let mut p = straight(n);
                for q in p.iter_mut().skip(first + 1) {
                    q[2] += 5.0;
                }
                for (k, q) in p.iter_mut().enumerate().skip(second + 1) {
                    q[0] = (k - 1) as f64;
                }
                let lowest = first.min(second);
                let err = match Spline::new(&route, &p) {
                    Err(e) => e.into_kind(),
                    Ok(_) => panic!("{n} waypoints, chords {first} and {second} are bad"),
                };
                match (err, lowest == first) {
                    (
                        ErrorKind::GradeTooSteep {
                            at: GradeAt::Waypoints { from },
                            ..
                        },
                        true,
                    ) => {
                        assert_eq!(from, first, "{n} waypoints")
                    }
                    (ErrorKind::DuplicateWaypoint { prev, .. }, false) => {
                        assert_eq!(prev, second, "{n} waypoints")
                    }
                    (other, _) => panic!("{n} waypoints, chords {first}, {second}: {other:?}"),
                }
            }
        }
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

    /// The spans are built outwards from the middle row; of two cusps, one
    /// either side of it, the error still names the first along the route.
    #[test]
    fn the_first_of_two_cusps_is_named() {
        let cusp_at = |pts: &[[f64; 2]]| match Route::from_waypoints_2d("cusps", pts).sample(0.1) {
            Err(e) => match e.into_kind() {
                ErrorKind::WaypointCusp { index, .. } => index,
                other => panic!("{other:?}"),
            },
            Ok(_) => panic!("{} waypoints double back", pts.len()),
        };
        for n in [12, 13, 30, 31] {
            // along x, 10 m apart, doubling back by a millimetre at the given
            // waypoints; the spans are built from the middle one outwards, so
            // the pairs put the later-built cusp first along the route, then
            // second
            let line = |back: &[usize]| -> Vec<[f64; 2]> {
                (0..n)
                    .map(|k| {
                        let x = if back.contains(&k) {
                            10.0 * (k - 1) as f64 - 0.001
                        } else {
                            10.0 * k as f64
                        };
                        [x, 0.0]
                    })
                    .collect()
            };
            let middle = n / 2;
            for (a, b) in [(2, middle + 2), (middle - 1, n - 2)] {
                let (first, second, both) = (
                    cusp_at(&line(&[a])),
                    cusp_at(&line(&[b])),
                    cusp_at(&line(&[a, b])),
                );
                assert!(
                    first < second,
                    "{n} waypoints: cusps at {first} and {second}"
                );
                assert_eq!(both, first, "{n} waypoints, doubling back at {a} and {b}");
            }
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

    /// The setup compiled for AVX2 (`Spline::new` where the processor has
    /// it) gives the plain build's spans bit for bit, as `new_wide` says:
    /// on synthesized routes and on dense ones that turn up to 0.6 rad a
    /// span. On a processor without AVX2 there is nothing to compare.
    #[test]
    fn the_wide_setup_is_the_plain_one_bit_for_bit() {
        let mut routes = fixtures::synth_waypoints(60, 5, 20.0, 900.0);
        let mut rng = crate::synth::Rng::new(3);
        routes.extend((0..60).map(|_| {
            let (spacing, turn) = (rng.uniform(0.2, 3.0), rng.uniform(-0.6, 0.6));
            let (mut x, mut y, mut h) = (0.0, 0.0, 0.0);
            (0..rng.uniform(2.0, 90.0) as usize)
                .map(|_| {
                    let p = [x, y, rng.uniform(-0.5, 0.5)];
                    h += turn * rng.uniform(0.0, 1.0);
                    (x, y) = (x + spacing * h.cos(), y + spacing * h.sin());
                    p
                })
                .collect()
        }));
        #[cfg(target_arch = "x86_64")]
        let wide_checked = std::is_x86_feature_detected!("avx2");
        #[cfg(not(target_arch = "x86_64"))]
        let wide_checked = false;
        eprintln!("the AVX2 setup checked: {wide_checked}");
        let wide_setup = |route: &RouteId, points: &[[f64; 3]]| {
            #[cfg(target_arch = "x86_64")]
            if wide_checked {
                // SAFETY: the processor has AVX2, all `new_wide` is compiled for
                return unsafe { Spline::new_wide(route, points) };
            }
            Spline::new_with(route, points)
        };
        let mut spans = 0;
        for points in &routes {
            let route = RouteId::from("r");
            let (wide, plain) = (wide_setup(&route, points), Spline::new_with(&route, points));
            let (wide, plain) = match (wide, plain) {
                (Ok(wide), Ok(plain)) => (wide, plain),
                (Err(a), Err(b)) => {
                    assert_eq!(a.to_string(), b.to_string());
                    continue;
                }
                (a, b) => panic!("one refused: {:?} {:?}", a.err(), b.err()),
            };
            assert_eq!(bits(&plain), bits(&wide));
            spans += wide.spans.len();
        }
        assert!(spans > 3000, "{spans} spans");
    }

    /// Where a span's single Gauss–Legendre rule is taken (its speed²
    /// quartic varies by at most 1 %), it gives the adaptive rule's length to
    /// 1e-12 (5e-13 seen): on dense waypoints (0.1–2 m apart, turning up to 0.3 rad a
    /// span) and on synthesized routes, whose spans are longer.
    #[test]
    fn a_spans_single_rule_is_the_adaptive_one() {
        let mut rng = crate::synth::Rng::new(11);
        let mut routes: Vec<Vec<[f64; 3]>> = (0..200)
            .map(|_| {
                let spacing = rng.uniform(0.1, 2.0);
                let turn = rng.uniform(-0.3, 0.3);
                let (mut x, mut y, mut h) = (0.0, 0.0, 0.0);
                (0..40)
                    .map(|_| {
                        let p = [x, y, rng.uniform(-0.01, 0.01)];
                        h += turn * rng.uniform(0.0, 1.0);
                        x += spacing * f64::cos(h);
                        y += spacing * f64::sin(h);
                        p
                    })
                    .collect()
            })
            .collect();
        let options = crate::synth::SynthOptions {
            min_length_m: 50.0,
            max_length_m: 800.0,
            waypoint_share: 1.0,
        };
        routes.extend(crate::synth::routes(40, 9, &options).into_iter().map(
            |r| match r.geometry {
                crate::geometry::Geometry::Waypoints(points) => points,
                _ => unreachable!("waypoints asked for"),
            },
        ));
        let (mut single, mut worst) = (0, 0.0f64);
        for points in &routes {
            let Ok(spline) = Spline::new(&RouteId::from("d"), points) else {
                continue;
            };
            for span in &spline.spans {
                let adaptive = integrate(|u| span.plan_speed(u), 0.0, span.width);
                let q = &span.speed2;
                let h = span.width;
                let drift = h * (q[1].abs() + h * (q[2].abs() + h * (q[3].abs() + h * q[4].abs())));
                if drift <= 0.01 * q[0] {
                    single += 1;
                }
                worst = worst.max((span.length_m - adaptive).abs() / adaptive);
            }
        }
        assert!(single > 3000, "only {single} spans took the single rule");
        assert!(worst <= 1e-12, "worst relative difference {worst:e}");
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
}

//! The walk: points of a spline at given arc lengths, each solved from the
//! one before it, with heading, curvature and grade there.
//!
//! # Arc length
//!
//! A span is the cubic p(u) = a + b u + c u² + d u³ on 0 ≤ u ≤ h (h its
//! plan chord). Its plan speed and arc length from the span's start are
//!
//! ```text
//! σ(u) = |p′(u)|  (x and y only) = √Q(u),   Q(u) = Σ_{x,y} (b + 2c u + 3d u²)²
//! s(u) = ∫₀ᵘ σ(v) dv
//! ```
//!
//! Q is the quartic `Span::speed2`. The chord-length parameter keeps σ near
//! 1, and the spline's cusp check keeps it at 0.05 or more on 33 points of
//! each span. A span's length s(h) is integrated once, adaptively to 1e-13
//! (`numeric::integrate`); a span starts where the ones before it end.
//!
//! A walk meets its targets s* in ascending order: the sampling grid gives
//! it one every step (the samples and the segment middles have a walk
//! each). Each point is solved from the last one (u₀, s₀) of the same span,
//! or from the span's start (0, its start s), taking s₀ as exact:
//!
//! ```text
//! F(u) = s₀ + ∫_{u₀}^{u} σ − s* = 0,    F′ = σ > 0,   F″ = σ′
//! Newton:  u ← u − F(u) / σ(u)
//! σ′ = p′·p″ / σ,   σ″ = (|p″|² + p′·p‴ − σ′²) / σ     (from σ² = p′·p′)
//! ```
//!
//! A point's arc-length error is therefore the error of the point before it
//! in the span plus its own hop's; the errors add along a span and start
//! again from zero (to the span lengths' 1e-13) at each span. The route's
//! last point is the last span's end, u = h, without a solve.
//!
//! # One Newton step
//!
//! From a guess ũ (held to [0, h]), with δ = ũ − u₀ and σ, σ′, σ″ taken at
//! ũ from p′, p″ and p‴ (not from Q, whose terms cancel where σ dips), the
//! step and the point are
//!
//! ```text
//! t  = (s₀ − s* + G₃) / σ(ũ),   u₁ = ũ − t
//! ```
//!
//! with G₃ the hop integral below. By Taylor's theorem with F(ũ) exact,
//! F(u₁) = F(ũ) − σ(ũ) t + ½ σ′(ξ) t² = ½ σ′(ξ) t², ξ between u₁ and ũ, so
//! the step is accepted where
//!
//! ```text
//! ½ (2 |σ′(ũ)| + 10⁻³) t² ≤ 10⁻¹² m    and   0 ≤ u₁ ≤ h
//! ```
//!
//! (doubling σ′ and adding 10⁻³ allow for σ′(ξ) ≠ σ′(ũ): an estimate, not a
//! bound). A negative Q or a zero σ from rounding gives a NaN or infinite
//! t, which fails the test. This test covers the step's own residual, not
//! the error of G₃.
//!
//! # The hop integral
//!
//! ```text
//! G₃ = δ·5/18 · [σ(u₀ + δ(1 − √(3/5))/2) + σ(u₀ + δ(1 + √(3/5))/2)] + δ·4/9 · σ(u₀ + δ/2)
//! ```
//!
//! is 3-point Gauss–Legendre on [u₀, ũ], σ here √Q. The n-point rule on
//! [a, b] has the error
//!
//! ```text
//! E_n = (b − a)^{2n+1} (n!)⁴ / ((2n + 1) ((2n)!)³) · f^{(2n)}(ξ),   a < ξ < b
//! E_3 = (b − a)⁷ · 6⁴ / (7 · 720³) · f⁽⁶⁾(ξ) = (b − a)⁷ / 2016000 · f⁽⁶⁾(ξ)
//! ```
//!
//! so it is exact where σ is a polynomial of degree 5 or less. σ = √Q is
//! not: for σ varying by Δσ over a length ℓ, σ⁽⁶⁾ ~ 6! Δσ / ℓ⁶ and
//! E_3 ~ δ (δ/ℓ)⁶ Δσ / 2800. On a gentle span and a grid hop (δ ≪ ℓ, the
//! span's own scale) that is far below a picometre; where the plan speed
//! dips on a sharp turn, ℓ is the dip's width, and the error grows as the
//! sixth power of the hop over it. Nothing checks E_3. The reference test
//! (`reference.rs`) measures the sum: within 1e-9 m (2e-10 m seen) where
//! the waypoints are 20 to 100 steps apart and turn by up to 1 rad; with
//! turns of up to 150° it reaches 0.2 mm (and 1 mrad in heading) at steps
//! of 0.05–0.15 m, 10 µm with the waypoints 100 to 400 steps apart.
//!
//! # 1/σ at the point
//!
//! The step leaves 1/σ(u₁) from the guess's own 1/σ(ũ), without a root or
//! a division. With a = σ′/σ and β = σ″/(2σ), γ = σ‴/(6σ) at ũ,
//!
//! ```text
//! σ(ũ − t) = σ (1 − a t + β t² − γ t³ + …)
//! 1/σ(ũ − t) = (1/σ) (1 + a t + (a² − β) t² + (a³ − 2aβ + γ) t³ + O(t⁴))
//! ```
//!
//! The walk keeps the first three terms, 1/σ(u₁) ≈ (1/σ)(1 + t (a + t b)),
//! b = a² − σ″/(2σ); the relative error left is
//! (a³ − a σ″/σ + σ‴/(6σ)) t³ + O(t⁴). The acceptance test keeps
//! |t| ≤ √(2·10⁻¹² / 10⁻³) ≈ 4.5·10⁻⁵, so t³ < 10⁻¹³; after the guess below
//! t is the guess's error, and the 1/σ error is at rounding level. This
//! 1/σ gives the curvature (p′ × p″)/σ³, the grade (dz/du)/σ and the
//! heading's turn. The next guess takes d²s/du² = σ′(u₁) as
//! σ′(ũ) − t σ″(ũ), off by ~t² σ‴: only the guess uses it, and the next
//! step's own residual test holds whatever it costs there.
//!
//! # The guess
//!
//! The walk keeps the parameters of its last three points in the span,
//! u_k, u_{k−1}, u_{k−2}. On the grid the targets are equally spaced, H
//! apart; the parabola through the three points (s, u) gives at the next
//! target s_k + H
//!
//! ```text
//! ũ = 3 u_k − 3 u_{k−1} + u_{k−2}      (u_k + ∇u_k + ∇²u_k)
//! u(s_k + H) − ũ = ∇³u_{k+1} = H³ u‴(ζ),   u′ = 1/σ, u″ = −σ′/σ³, u‴ = (3σ′² − σσ″)/σ⁵
//! ```
//!
//! That makes |t| ≈ H³ |u‴| and leaves ½ σ′ t² ≈ ½ σ′ H⁶ u‴² after the one
//! Newton step: with H = 0.1 m and σ′, u‴ of 10⁻² (per metre, per metre²)
//! that is 5·10⁻¹³ m. One step suffices, and the acceptance test confirms
//! it. The guess is taken once the span has three points and the hop is at
//! most 0.5 m; unequal spacing gives a poorer guess, which the test
//! catches.
//!
//! # The fallback
//!
//! At a span's first points, on a failed test, and on hops above 0.5 m, the
//! guess is the second-order inverse of s(u₀ + Δ) ≈ s₀ + σ Δ + ½ σ′ Δ² at
//! u₀: with the hop η = s* − s₀, Δ ≈ (η/σ)(1 − ½ σ′ (η/σ) / σ). On hops up
//! to 0.5 m one Newton step as above follows (in plain arithmetic); where
//! its test fails, or on longer hops, up to eight Newton steps with σ = √Q,
//! the hop integral by G₃ (hops up to 1 m) or by the adaptive rule
//! (longer), each step held to the span, until
//! ½ max(|σ′(u₀)|, 1) t² ≤ 10⁻¹² m.
//!
//! # Heading
//!
//! The first point's heading is atan2(p′_y, p′_x); each next one adds the
//! turn θ from the last tangent a to this one b, sin θ = (a × b)/(|a| |b|)
//! with 1/(|a| |b|) the product of the two points' 1/σ. Where a·b > 0 and
//! |sin θ| ≤ 0.03,
//!
//! ```text
//! θ = asin x = x + x³/6 + 3x⁵/40 + 5x⁷/112 + 35x⁹/1152 + 63x¹¹/2816,   x = sin θ
//! ```
//!
//! whose first term left out, 231 x¹³/13312, is below 231/13312 · 0.03¹² |x|
//! ≈ 9·10⁻²¹ |x|; elsewhere θ = atan2(a × b, a·b).

use super::{Span, Spline};
use crate::arith::{Arith, fmax};
use crate::numeric::{GL3_X, gl3, integral_signed, within};

impl Span {
    /// One Newton step on the arc length from `uu` (held to the span by the
    /// caller), for a short hop from (`u_ref`, `s_ref`) to `target`: `None`
    /// if its estimated error is above a picometre. After an exact Newton
    /// step the error is about ½ σ' du² (σ = ds/du); σ' is taken at the
    /// guess, doubled, plus 1e-3 for its change over the step (an estimate,
    /// not a bound: where σ' ≈ 0 and σ'' is large the rest, ~σ'' du³ / 6, is
    /// a few picometres at most). The slope at the guess is its own root,
    /// taken beside the integral's, so the step waits for one root, not two
    /// and a division.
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
        uu: f64,
    ) -> Option<(f64, Slope)> {
        let width = self.width;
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
        let (side, middle) = (0.5 * (1.0 - GL3_X), 0.5);
        let ends = speed(A::madd(side, d, u_ref)) + speed(A::madd(-side, d, uu));
        let arc = A::madd(
            d * (5.0 / 18.0),
            ends,
            (d * (4.0 / 9.0)) * speed(A::madd(middle, d, u_ref)),
        );
        let step = (behind + arc) * inv_slope;
        // σ' = p'·p'' / σ for the error estimate ½ (2 |σ'| + 1e-3) step²,
        // taken as (|σ'| + 5e-4) step²: the same number, as halving and
        // doubling are exact
        let sigma1 = dot(g1, g2) * inv_slope;
        let bound = sigma1.abs() + 5e-4;
        // a root beyond the span's ends is left to the fallback, which
        // takes the slope at the clamped point itself
        let u = uu - step;
        if !(bound * step * step <= 1e-12 && u >= 0.0 && u <= width) {
            return None;
        }
        // 1/σ at u = uu - step without a root or a division, to second order
        // in the step: 1/σ(uu) (1 + a step + b step²), a = σ'/σ,
        // b = (σ'/σ)² - σ''/(2σ), σ'' = (|p''|² + p'·p''' - σ'²) / σ; what is
        // left is ~step³
        let sigma2 = A::madd(-sigma1, sigma1, dot(g2, g2) + dot(g1, [g3[0], g3[1]])) * inv_slope;
        let a1 = sigma1 * inv_slope;
        let b1 = A::madd(a1, a1, -0.5 * sigma2 * inv_slope);
        let inv_speed = inv_slope * A::madd(step, A::madd(step, b1, a1), 1.0);
        // and σ' there, for the next point's guess, to first order in the
        // step (only the guess takes it, and the next step corrects that)
        let accel = A::madd(-step, sigma2, sigma1);
        Some((u, Slope { inv_speed, accel }))
    }

    /// The parameter in this span at arc length `target`, from a known point
    /// (`u_ref`, `s_ref`) of the span a little before it: Newton on the arc
    /// length from a second-order guess. Hops up to 1 m (the sampling
    /// grid's) integrate with 3-point Gauss–Legendre, whose error (see the
    /// module doc) is far below a picometre where σ is smooth on the hop's
    /// scale; longer ones with the adaptive rule.
    ///
    /// With the parameter, 1/σ and σ' there when the short hop's Newton step
    /// gave them (from its series, as [`Span::newton_step`] says), else `None`.
    ///
    /// Inlined into the walk (where every point of a span met at most twice
    /// comes here); the Newton loop past the first step is a call of its own.
    #[inline(always)]
    fn solve_arc_length<A: Arith>(
        &self,
        u_ref: f64,
        s_ref: f64,
        target: f64,
        Slope { inv_speed, accel }: Slope,
    ) -> (f64, Option<Slope>) {
        let width = self.width;
        let hop = target - s_ref;
        // s(u) ≈ s_ref + speed du + accel du² / 2, accel = d²s/du²
        let first = hop * inv_speed;
        let uu = within(
            A::madd(first, A::madd(-0.5 * accel * first, inv_speed, 1.0), u_ref),
            width,
        );
        if hop.abs() <= 0.5
            && let Some(found) = self.newton_step::<A>((u_ref, s_ref), target, uu)
        {
            return (found.0, Some(found.1));
        }
        (self.newton_loop(u_ref, s_ref, target, accel, uu), None)
    }

    /// Up to eight Newton steps from `uu` with σ = √Q (the hop integral by
    /// the 3-point rule up to 1 m, else the adaptive one), where the one
    /// short step of [`Span::solve_arc_length`] does not do.
    #[cold]
    #[inline(never)]
    fn newton_loop(&self, u_ref: f64, s_ref: f64, target: f64, accel: f64, mut uu: f64) -> f64 {
        let width = self.width;
        let hop = target - s_ref;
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

/// The reciprocal of ds/du, and d²s/du², at a point of a span.
#[derive(Clone, Copy)]
pub(super) struct Slope {
    pub(super) inv_speed: f64,
    pub(super) accel: f64,
}

impl Slope {
    /// At a span's start, u = 0, where p' and p'' are the span's `b` and `2 c`.
    #[inline(always)]
    pub(super) fn at_start(span: &Span) -> Slope {
        let [b, c2, _] = &span.d1;
        Slope::at([b[0], b[1]], [c2[0], c2[1]])
    }

    #[inline(always)]
    pub(super) fn at(d1: [f64; 2], d2: [f64; 2]) -> Slope {
        let inv_speed = 1.0 / fmax(1e-300, (d1[0] * d1[0] + d1[1] * d1[1]).sqrt());
        Slope {
            inv_speed,
            accel: (d1[0] * d2[0] + d1[1] * d2[1]) * inv_speed,
        }
    }
}

/// A solved point of the spline: span, parameter and derivatives there.
pub(super) struct SplinePoint<'a> {
    pub(super) span: &'a Span,
    /// The span's index.
    #[cfg(test)]
    pub(super) j: usize,
    pub(super) u: f64,
    /// dp/du and d²p/du² in plan.
    pub(super) d1: [f64; 2],
    pub(super) d2: [f64; 2],
    /// 1 / |dp/du| in plan (1/σ).
    pub(super) inv_speed: f64,
}

impl SplinePoint<'_> {
    /// Signed plan curvature (d1 × d2) / |d1|³.
    #[inline(always)]
    pub(super) fn curvature(&self) -> f64 {
        plan_curvature(self.d1, self.d2, self.inv_speed)
    }
}

/// Signed plan curvature (d1 × d2) / |d1|³ from dp/du, d²p/du² and 1/|dp/du|.
#[inline(always)]
pub(super) fn plan_curvature(d1: [f64; 2], d2: [f64; 2], inv: f64) -> f64 {
    (d1[0] * d2[1] - d1[1] * d2[0]) * (inv * inv * inv)
}

/// Walks a spline to ascending arc lengths, each from the point before.
pub(super) struct Walk<'a, A: Arith> {
    arith: std::marker::PhantomData<A>,
    spline: &'a Spline,
    length_m: f64,
    /// The span walked on, and where it lies.
    span: &'a Span,
    cursor: SpanCursor,
    at: InSpan,
}

/// Which span a walk is on, where that span starts and where it ends along
/// the spline: each end the one before it plus the span's length, as the
/// spline's length adds them up, so that the last span ends at it exactly.
#[derive(Clone, Copy)]
pub(super) struct SpanCursor {
    pub(super) j: usize,
    pub(super) start_m: f64,
    end_m: f64,
}

impl SpanCursor {
    /// On the spline's first span.
    #[inline(always)]
    pub(super) fn new(spans: &[Span]) -> SpanCursor {
        SpanCursor {
            j: 0,
            start_m: 0.0,
            end_m: spans[0].length_m,
        }
    }

    /// On to the span that holds `target` (a target at a span's end is the
    /// next one's), or the last; whether it moved. Inlined, as on dense
    /// waypoints a walk moves on every point or two.
    #[inline(always)]
    pub(super) fn advance(&mut self, spans: &[Span], target: f64) -> bool {
        let last = spans.len() - 1;
        let moves = self.j < last && self.end_m <= target;
        while self.j < last && self.end_m <= target {
            self.j += 1;
            self.start_m = self.end_m;
            self.end_m = self.start_m + spans[self.j].length_m;
        }
        moves
    }
}

/// Where a walk stands in its span: the last point solved there (or the
/// span's start), its arc length and the slope there, the two points solved
/// in the span before it, newest first, and how many of the span's points
/// these three hold.
#[derive(Clone, Copy)]
pub(super) struct InSpan {
    pub(super) u: f64,
    pub(super) s_at_u: f64,
    pub(super) slope: Slope,
    pub(super) before: [f64; 2],
    pub(super) count: usize,
}

impl InSpan {
    /// At the start of `span`, arc length `s` along the spline.
    #[inline(always)]
    pub(super) fn start(span: &Span, s: f64) -> InSpan {
        InSpan {
            u: 0.0,
            s_at_u: s,
            slope: Slope::at_start(span),
            before: [0.0; 2],
            count: 0,
        }
    }

    /// The parameter at arc length `target` in `span` (at or after this
    /// point, before the spline's end), and 1/σ and σ' there where the
    /// Newton step gave them.
    #[inline(always)]
    pub(super) fn solve<A: Arith>(&self, span: &Span, target: f64) -> (f64, Option<Slope>) {
        // on the grid's even hops, the parabola through the last three points
        // guesses to ~h³ |d³u/ds³|, and one Newton step lands well below a picometre
        let [b, c] = self.before;
        let guessed = if self.count == 3 && target - self.s_at_u <= 0.5 {
            let parabola = within(A::madd(3.0, self.u, c - 3.0 * b), span.width);
            span.newton_step::<A>((self.u, self.s_at_u), target, parabola)
        } else {
            None
        };
        match guessed {
            Some((u, slope)) => (u, Some(slope)),
            None => span.solve_arc_length::<A>(self.u, self.s_at_u, target, self.slope),
        }
    }

    /// On to the point `u` at `target`, with `slope` there.
    #[inline(always)]
    pub(super) fn moved(&mut self, u: f64, target: f64, slope: Slope) {
        self.before = [self.u, self.before[0]];
        self.u = u;
        self.count = (self.count + 1).min(3);
        self.s_at_u = target;
        self.slope = slope;
    }
}

impl<'a, A: Arith> Walk<'a, A> {
    /// A walk from the spline's start.
    #[inline(always)]
    pub(super) fn new(spline: &'a Spline) -> Walk<'a, A> {
        let span = &spline.spans[0];
        Walk {
            arith: std::marker::PhantomData,
            spline,
            length_m: spline.length_m,
            span,
            cursor: SpanCursor::new(&spline.spans),
            at: InSpan::start(span, 0.0),
        }
    }

    /// The point at arc length `target`, at or after the last one's.
    #[inline(always)]
    pub(super) fn to(&mut self, target: f64) -> SplinePoint<'a> {
        if self.cursor.advance(&self.spline.spans, target) {
            self.span = &self.spline.spans[self.cursor.j];
            self.at = InSpan::start(self.span, self.cursor.start_m);
        }
        let span = self.span;
        let (u, known) = if target >= self.length_m {
            (span.width, None)
        } else {
            self.at.solve::<A>(span, target)
        };
        let (d1, d2) = span.plan_derivatives::<A>(u);
        // 1/σ and σ' from the Newton step where it took one: a root and a
        // division at the end of every point would hold the processor's
        // window up
        let slope = known.unwrap_or_else(|| Slope::at(d1, d2));
        self.at.moved(u, target, slope);
        SplinePoint {
            span,
            #[cfg(test)]
            j: self.cursor.j,
            u,
            d1,
            d2,
            inv_speed: slope.inv_speed,
        }
    }
}

/// A continuous heading from tangents met in order: the first by atan2, each
/// next one by the turn from the one before, which on the sampling grid is
/// a small angle and needs no atan2.
#[derive(Default)]
pub(super) struct Heading {
    last: Option<(f64, [f64; 2], f64)>,
}

impl Heading {
    /// The heading of tangent `d`, whose length is 1 / `inv_length`.
    #[inline(always)]
    pub(super) fn next(&mut self, d: [f64; 2], inv_length: f64) -> f64 {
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
/// at the end of every sample would hold the processor up).
#[inline(always)]
fn turn_angle(a: [f64; 2], b: [f64; 2], inv_lengths: f64) -> f64 {
    small_turn(a, b, inv_lengths).unwrap_or_else(|| large_turn(a, b))
}

/// [`turn_angle`] where the turn is small (by the series), else `None`:
/// no branch, so that a loop of them runs in vector lanes.
#[inline(always)]
fn small_turn(a: [f64; 2], b: [f64; 2], inv_lengths: f64) -> Option<f64> {
    let cross = a[0] * b[1] - a[1] * b[0];
    let dot = a[0] * b[0] + a[1] * b[1];
    let sin = cross * inv_lengths;
    // the first term left out, 231/13312 x¹³, is below 1e-20 |x|
    let x2 = sin * sin;
    let series = sin
        * (1.0
            + x2 * (1.0 / 6.0
                + x2 * (3.0 / 40.0
                    + x2 * (5.0 / 112.0 + x2 * (35.0 / 1152.0 + x2 * (63.0 / 2816.0))))));
    (dot > 0.0 && sin.abs() <= 0.03).then_some(series)
}

/// [`turn_angle`] where the turn is not small.
#[inline(never)]
fn large_turn(a: [f64; 2], b: [f64; 2]) -> f64 {
    let cross = a[0] * b[1] - a[1] * b[0];
    let dot = a[0] * b[0] + a[1] * b[1];
    cross.atan2(dot)
}

/// The headings at tangents (`x`, `y`) of lengths 1 / `inv_length`, plus
/// `offset`, into `out`: what [`Heading::next`] gives one by one, bit for
/// bit. The turns come first, in a loop over the tangents with no branch
/// (which the compiler runs in vector lanes), each small one by the series
/// and the rest marked NaN; then the headings, each the last one turned,
/// in order, a large turn taken by atan2 there. A turn by the series is
/// finite (|sin| ≤ 0.03), so NaN marks only the large ones.
#[inline(always)]
pub(super) fn headings_into(
    [x, y]: [&[f64]; 2],
    inv_length: &[f64],
    offset: f64,
    turns: &mut Vec<f64>,
    out: &mut [f64],
) {
    let n = out.len();
    let (x, y, inv_length) = (&x[..n], &y[..n], &inv_length[..n]);
    if n == 0 {
        return;
    }
    crate::numeric::zeroed(turns, n);
    let pairs = x.windows(2).zip(y.windows(2)).zip(inv_length.windows(2));
    for (turn, ((x, y), inv)) in turns[1..].iter_mut().zip(pairs) {
        *turn = small_turn([x[0], y[0]], [x[1], y[1]], inv[0] * inv[1]).unwrap_or(f64::NAN);
    }
    let mut heading = y[0].atan2(x[0]);
    out[0] = heading + offset;
    for i in 1..n {
        let turn = match turns[i] {
            t if t.is_nan() => large_turn([x[i - 1], y[i - 1]], [x[i], y[i]]),
            t => t,
        };
        heading += turn;
        out[i] = heading + offset;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arith::{Fused, Plain};
    use crate::error::RouteId;
    use crate::geometry::Geometry;
    use crate::numeric::{integrate, unwrap_angle};

    /// The headings of a column of tangents are [`Heading::next`]'s one by
    /// one, bit for bit: small turns (the series), large ones and reversals
    /// (atan2), tangents of any length, a zero tangent, and columns of
    /// every length from 0.
    #[test]
    fn headings_into_is_heading_next_bit_for_bit() {
        let mut rng = crate::synth::Rng::new(17);
        let (mut turns, mut large) = (Vec::new(), 0);
        for n in (0..40).chain([300, 1000]) {
            let (mut angle, mut x, mut y, mut inv) =
                (rng.uniform(-3.0, 3.0), vec![], vec![], vec![]);
            for k in 0..n {
                // mostly small turns, now and then a large one
                angle += match k % 23 {
                    7 => rng.uniform(-3.1, 3.1),
                    _ => rng.uniform(-0.04, 0.04),
                };
                let length = if k % 97 == 50 {
                    0.0
                } else {
                    rng.uniform(0.5, 2.0)
                };
                x.push(length * angle.cos());
                y.push(length * angle.sin());
                inv.push(1.0 / length.max(1e-300));
            }
            let offset = rng.uniform(-10.0, 10.0);
            let mut out = vec![f64::NAN; n];
            headings_into([&x, &y], &inv, offset, &mut turns, &mut out);
            let mut heading = Heading::default();
            for k in 0..n {
                let one = heading.next([x[k], y[k]], inv[k]) + offset;
                assert_eq!(out[k].to_bits(), one.to_bits(), "{n} tangents, at {k}");
                large += usize::from(k > 0 && turns[k].is_nan());
            }
        }
        assert!(large > 50, "{large} large turns");
    }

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

    /// The walk's 1/σ (from its Newton step's series, or a root where it
    /// falls back) and its headings (summed small turns) against the direct
    /// formulas at the same points: 1/|dp/du| and atan2 of the tangent. On
    /// synthesized routes, and on three-point splines that turn back by
    /// 150–178°, where the plan speed dips: there a slope taken from the
    /// speed quartic would lose up to 1e-13 to cancellation (1.4e-14 on
    /// these, above this test's bound), where one from p' loses 1.6e-15.
    #[test]
    fn walked_slopes_and_headings_are_the_direct_ones() {
        let mut splines = super::super::fixtures::synth_waypoints(12, 22, 50.0, 400.0);
        let mut rng = crate::synth::Rng::new(3);
        splines.extend(super::super::fixtures::sharp_turns(&mut rng, 200));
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
}

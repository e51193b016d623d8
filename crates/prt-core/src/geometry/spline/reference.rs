//! A plain reference sampler for the walk ([`super::walk`]), and the
//! property test that holds the sampling to it.
//!
//! Given a spline's spans (their coefficients and parameter widths only),
//! the reference places each point at its arc length by Newton on the
//! adaptive integral s(u) = ∫₀ᵘ σ from the span's start, iterated to
//! convergence (kept in a bracket by bisection), and takes the heading as
//! atan2 of p'(u), unwrapped, and the curvature as (p' × p'') / σ³, all from
//! the coefficients directly: no guesses carried from point to point, no
//! series, no fixed-rule hops, no summed turns. It is slow, and shares with
//! the walk only the spline it is given.

use super::Spline;
use crate::numeric::{gl5, integrate_adaptive, unwrap_angle};

/// What the reference asks of the adaptive rule: tighter than the walk's
/// span lengths (1e-13), and deep enough for any span the cusp check passes.
const REL_TOL: f64 = 1e-14;
const DEPTH: u32 = 30;

/// One span as the reference sees it: p(u) = a + b u + c u² + d u³ on [0, h].
struct Cubic {
    coef: [[f64; 3]; 4],
    width: f64,
    /// ∫₀ʰ σ, by the reference's own integral.
    length_m: f64,
}

impl Cubic {
    fn point(&self, u: f64) -> [f64; 3] {
        let [a, b, c, d] = &self.coef;
        std::array::from_fn(|k| a[k] + u * (b[k] + u * (c[k] + u * d[k])))
    }

    /// p'(u) and p''(u) in plan.
    fn derivatives(&self, u: f64) -> ([f64; 2], [f64; 2]) {
        let [_, b, c, d] = &self.coef;
        (
            std::array::from_fn(|k| b[k] + 2.0 * c[k] * u + 3.0 * d[k] * u * u),
            std::array::from_fn(|k| 2.0 * c[k] + 6.0 * d[k] * u),
        )
    }

    /// σ(u) = |p'(u)| in plan.
    fn sigma(&self, u: f64) -> f64 {
        let (d1, _) = self.derivatives(u);
        d1[0].hypot(d1[1])
    }

    /// s(u) = ∫₀ᵘ σ.
    fn arc(&self, u: f64) -> f64 {
        let f = |v: f64| self.sigma(v);
        integrate_adaptive(&f, 0.0, u, gl5(f, 0.0, u), REL_TOL, DEPTH)
    }

    /// The u in [0, h] where s(u) = `s`: Newton's u ← u − (s(u) − s) / σ(u),
    /// bisecting instead where a step would leave the bracket, until the
    /// update is below 1e-15 of the span.
    fn solve(&self, s: f64) -> f64 {
        let (mut lo, mut hi) = (0.0, self.width);
        let mut u = (s / self.length_m * self.width).clamp(0.0, self.width);
        for _ in 0..200 {
            let residual = self.arc(u) - s;
            if residual == 0.0 {
                break;
            }
            if residual > 0.0 {
                hi = u;
            } else {
                lo = u;
            }
            let newton = u - residual / self.sigma(u);
            let next = if newton >= lo && newton <= hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let done = (next - u).abs() <= 1e-15 * self.width;
            u = next;
            if done || lo == hi {
                break;
            }
        }
        u
    }
}

/// One reference point.
#[derive(Debug, Clone, Copy)]
pub(super) struct Sample {
    pub(super) position: [f64; 3],
    /// atan2 of p'(u), unwrapped along the points.
    pub(super) heading: f64,
    pub(super) curvature: f64,
}

/// The reference samples of `spline` at `n` equal steps of its length (n + 1
/// samples, the last at the end), and its segment middles (n of them).
pub(super) fn sample(spline: &Spline, n: usize) -> (Vec<Sample>, Vec<Sample>) {
    let spans: Vec<Cubic> = spline
        .spans
        .iter()
        .map(|span| {
            let mut cubic = Cubic {
                coef: span.coef,
                width: span.width,
                length_m: 0.0,
            };
            cubic.length_m = cubic.arc(span.width);
            cubic
        })
        .collect();
    let length_m: f64 = spans.iter().map(|c| c.length_m).sum();
    let step = length_m / n as f64;
    let at = |s: f64, previous: Option<f64>| {
        // the span holding s, and s from its start
        let (mut j, mut start) = (0, 0.0);
        while j + 1 < spans.len() && start + spans[j].length_m <= s {
            start += spans[j].length_m;
            j += 1;
        }
        let cubic = &spans[j];
        let u = cubic.solve((s - start).clamp(0.0, cubic.length_m));
        let (d1, d2) = cubic.derivatives(u);
        let raw = d1[1].atan2(d1[0]);
        let sigma = d1[0].hypot(d1[1]);
        Sample {
            position: cubic.point(u),
            heading: previous.map_or(raw, |h| unwrap_angle(h, raw)),
            curvature: (d1[0] * d2[1] - d1[1] * d2[0]) / (sigma * sigma * sigma),
        }
    };
    let mut samples: Vec<Sample> = Vec::with_capacity(n + 1);
    for i in 0..=n {
        let s = if i == n { length_m } else { i as f64 * step };
        samples.push(at(s, samples.last().map(|p| p.heading)));
    }
    let mut middles: Vec<Sample> = Vec::with_capacity(n);
    for i in 0..n {
        middles.push(at(
            (i as f64 + 0.5) * step,
            middles.last().map(|p| p.heading),
        ));
    }
    (samples, middles)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arith;
    use crate::error::RouteId;
    use crate::geometry::{Route, Track};
    use proptest::prelude::*;
    use proptest::test_runner::{Config, TestCaseError, TestRunner};
    use std::cell::Cell;

    /// How far the walk may be from the reference: in position (m), in
    /// heading (rad), and in curvature (1/m).
    const POSITION_TOL_M: f64 = 1e-9;
    const HEADING_TOL_RAD: f64 = 1e-9;
    const CURVATURE_TOL_PER_M: f64 = 1e-9;

    /// The generated polylines' legs, in steps, their total, and their
    /// sharpest turn at a vertex: where the walk holds to the tolerances
    /// with a margin (2e-10 m the worst of 12000 cases). Its hop integral
    /// is 3-point Gauss–Legendre without an error check, and the hops'
    /// errors add along a span (see the walk's module doc): sharper turns,
    /// or waypoints closer than a few steps, leave it micrometres to
    /// millimetres off, and longer spans at metre steps add picometres a
    /// hop.
    const MIN_LEG_STEPS: f64 = 20.0;
    const MAX_LEG_STEPS: f64 = 100.0;
    const MAX_STEPS: f64 = 3000.0;
    const SHARP_TURN_RAD: f64 = 1.0;

    /// Waypoints of a random polyline, and a sampling step of 0.05–1 m: 2 to
    /// 50 points; legs of 20 to 100 steps, varied from leg to leg, up to
    /// 3000 steps in all; each vertex turns gently (up to ±0.3 rad) or, one
    /// in four, sharply (up to ±SHARP_TURN_RAD); the elevation wanders by up
    /// to ±2 m a leg.
    fn waypoints_and_step() -> impl Strategy<Value = (Vec<[f64; 3]>, f64)> {
        let turn = prop_oneof![3 => -0.3f64..0.3, 1 => -SHARP_TURN_RAD..SHARP_TURN_RAD];
        let leg = (MIN_LEG_STEPS.ln()..MAX_LEG_STEPS.ln(), turn, -2.0f64..2.0);
        (
            proptest::collection::vec(leg, 1..50),
            0.05f64..1.0,
            -3.2f64..3.2,
            (-500.0f64..500.0, -500.0f64..500.0),
        )
            .prop_map(|(legs, step, heading0, (x0, y0))| {
                let (mut p, mut heading) = ([x0, y0, 0.0], heading0);
                let (mut points, mut steps) = (vec![p], 0.0);
                for (log_steps, turn, dz) in legs {
                    if steps >= MAX_STEPS {
                        break;
                    }
                    let length = log_steps.exp() * step;
                    steps += log_steps.exp();
                    p = [
                        p[0] + length * heading.cos(),
                        p[1] + length * heading.sin(),
                        p[2] + dz,
                    ];
                    points.push(p);
                    heading += turn;
                }
                (points, step)
            })
    }

    /// The largest differences from the reference over one sampling:
    /// position, heading, curvature.
    fn differences(
        track: &Track,
        samples: &[Sample],
        middles: &[Sample],
        positions: bool,
    ) -> [f64; 3] {
        let mut worst = [0.0f64; 3];
        for (i, r) in samples.iter().enumerate() {
            let mut dp = (track.z_m[i] - r.position[2]).abs();
            if positions {
                dp = dp
                    .max((track.x_m[i] - r.position[0]).abs())
                    .max((track.y_m[i] - r.position[1]).abs());
                worst[2] = worst[2].max((track.curvature_per_m[i] - r.curvature).abs());
            } else {
                // a lone spline has no joints: the limit column is |κ|
                worst[2] = worst[2].max((track.limit_curvature_per_m[i] - r.curvature.abs()).abs());
            }
            worst[0] = worst[0].max(dp);
            worst[1] = worst[1].max((track.heading_rad[i] - r.heading).abs());
        }
        for (c, r) in track.segment_curvature_per_m.iter().zip(middles) {
            worst[2] = worst[2].max((c - r.curvature).abs());
        }
        worst
    }

    /// The spline walk lands where the reference does: within 1e-9 m of its
    /// positions (x, y, z), 1e-9 rad of its headings and 1e-9 1/m of its
    /// curvatures, at every sample (and of its curvature at every segment
    /// middle), on random waypoint polylines at random steps; on the traced sampler ([`Route::sample`])
    /// and the summary's fill, each with the processor's fused variant
    /// (where it has FMA) and with the plain one. The worst differences
    /// over the run are printed (`--nocapture`). `PROPTEST_CASES` sets the
    /// number of cases (default 32).
    #[test]
    fn walk_lands_on_the_reference() {
        let cases = std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(32);
        let mut runner = TestRunner::new(Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        });
        let worst = Cell::new([0.0f64; 3]);
        let result = runner.run(&waypoints_and_step(), |(points, step)| {
            // inputs the spline refuses (a cusp) are not this test's
            prop_assume!(Spline::new(&RouteId::from("p"), &points).is_ok());
            let spline = Spline::new(&RouteId::from("p"), &points).unwrap();
            let route = Route::from_waypoints("p", points);
            let traced = |plain: bool| {
                let sample = || route.sample(step).unwrap();
                if plain {
                    arith::with_plain(sample)
                } else {
                    sample()
                }
            };
            let summary = |plain: bool| {
                let fill = || {
                    let mut t = Track::default();
                    route
                        .prepare()
                        .unwrap()
                        .sample_for_summary_into(step, crate::Spacing::Even, &mut t)
                        .unwrap();
                    t
                };
                if plain {
                    arith::with_plain(fill)
                } else {
                    fill()
                }
            };
            let n = traced(false).segment_count();
            let (samples, middles) = sample(&spline, n);
            for (name, track, positions) in [
                ("traced", traced(false), true),
                ("traced, plain", traced(true), true),
                ("summary", summary(false), false),
                ("summary, plain", summary(true), false),
            ] {
                prop_assert_eq!(track.segment_count(), n);
                let d = differences(&track, &samples, &middles, positions);
                let mut w = worst.get();
                for (w, d) in w.iter_mut().zip(d) {
                    *w = w.max(d);
                }
                worst.set(w);
                let [position, heading, curvature] = d;
                if !(position <= POSITION_TOL_M
                    && heading <= HEADING_TOL_RAD
                    && curvature <= CURVATURE_TOL_PER_M)
                {
                    return Err(TestCaseError::fail(format!(
                        "{name} at {step} m, {n} segments: position {position:e} m, \
                         heading {heading:e} rad, curvature {curvature:e} 1/m"
                    )));
                }
            }
            Ok(())
        });
        let [position, heading, curvature] = worst.get();
        println!(
            "walk against the reference over {cases} cases: worst position {position:e} m, \
             heading {heading:e} rad, curvature {curvature:e} 1/m"
        );
        if let Err(e) = result {
            panic!("{e}");
        }
    }
}

//! Random but plausible candidate routes, deterministic for a seed: for
//! demos, tests and benchmarks.
//!
//! A route leaves its stop on a straight, then alternates curves and
//! straights until it reaches its drawn length (50 m to 2 km, log-uniform).
//! A curve is a clothoid from the straight to a radius of 5–150 m
//! (log-uniform), a circular arc turning 15°–120°, and a clothoid back.
//! Straights may climb or fall at up to 40 ‰. About one route in five has a
//! lower top speed of its own, and about half are given as waypoints (every
//! 4–10 m along the same kind of alignment) instead of elements.

use crate::error::{ErrorKind, Result};
use crate::geometry::{Direction, Element, ElementKind, Geometry, Route};

/// SplitMix64: small, fast, and the same on every platform.
#[derive(Debug, Clone)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed ^ 0x9E37_79B9_7F4A_7C15)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }

    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// Options for [`routes`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthOptions {
    pub min_length_m: f64,
    pub max_length_m: f64,
    /// Share of routes given as waypoints rather than elements.
    pub waypoint_share: f64,
}

/// The shortest route length [`SynthOptions`] accepts, m.
pub const MIN_LENGTH_M: f64 = 10.0;

/// What is wrong with a length of [`SynthOptions`].
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SynthProblem {
    #[error("must be finite")]
    NotFinite,
    #[error("must be at least {shortest_m} m")]
    TooShort { shortest_m: f64 },
    #[error("must be at least min_length_m = {min_length_m}")]
    BelowMinLength { min_length_m: f64 },
}

impl SynthOptions {
    /// The default options with these lengths, [validated](SynthOptions::validate).
    pub fn with_lengths(min_length_m: f64, max_length_m: f64) -> Result<SynthOptions> {
        let options = SynthOptions {
            min_length_m,
            max_length_m,
            ..SynthOptions::default()
        };
        options.validate()?;
        Ok(options)
    }

    /// The lengths must be finite with `MIN_LENGTH_M <= min_length_m <= max_length_m`;
    /// the error names the field and its value.
    pub fn validate(&self) -> Result<()> {
        let bad = |field, value, problem| {
            Err(ErrorKind::InvalidSynthOption {
                field,
                value,
                problem,
            }
            .into())
        };
        let (min, max) = (self.min_length_m, self.max_length_m);
        if !min.is_finite() {
            return bad("min_length_m", min, SynthProblem::NotFinite);
        }
        if !(min >= MIN_LENGTH_M) {
            return bad(
                "min_length_m",
                min,
                SynthProblem::TooShort {
                    shortest_m: MIN_LENGTH_M,
                },
            );
        }
        if !max.is_finite() {
            return bad("max_length_m", max, SynthProblem::NotFinite);
        }
        if !(max >= min) {
            return bad(
                "max_length_m",
                max,
                SynthProblem::BelowMinLength { min_length_m: min },
            );
        }
        Ok(())
    }
}

impl Default for SynthOptions {
    fn default() -> Self {
        SynthOptions {
            min_length_m: 50.0,
            max_length_m: 2000.0,
            waypoint_share: 0.5,
        }
    }
}

/// Alignment elements of one random route of about `target_m`.
pub fn elements(rng: &mut Rng, target_m: f64) -> Vec<Element> {
    let mut out = Vec::new();
    let mut length = 0.0;
    let push = |out: &mut Vec<Element>, e: Element, length: &mut f64| {
        *length += e.length_m;
        out.push(e);
    };
    let grade = |rng: &mut Rng| {
        if rng.chance(0.4) {
            rng.uniform(-40.0, 40.0).round()
        } else {
            0.0
        }
    };
    let first = rng.uniform(10.0, 40.0).min(0.4 * target_m);
    push(
        &mut out,
        Element::line(first).with_grade_permille(grade(rng)),
        &mut length,
    );
    while length < target_m - 15.0 {
        let radius = rng.log_uniform(5.0, 150.0);
        let turn = rng.uniform(15.0, 120.0).to_radians();
        let dir = if rng.chance(0.5) {
            Direction::Left
        } else {
            Direction::Right
        };
        // transitions: a third of the turn each, at most 30 m
        let spiral = (radius * turn / 3.0).min(30.0);
        // each spiral turns spiral / 2R, so the arc turns the rest
        let arc = radius * turn - spiral;
        push(
            &mut out,
            Element::clothoid(spiral, None, Some(radius), dir),
            &mut length,
        );
        push(
            &mut out,
            Element::arc(arc.max(1.0), radius, dir),
            &mut length,
        );
        push(
            &mut out,
            Element::clothoid(spiral, Some(radius), None, dir),
            &mut length,
        );
        let straight = rng.log_uniform(8.0, 300.0);
        push(
            &mut out,
            Element::line(straight).with_grade_permille(grade(rng)),
            &mut length,
        );
    }
    if length < target_m {
        push(
            &mut out,
            Element::line(target_m - length + 5.0),
            &mut length,
        );
    }
    out
}

/// `count` routes numbered `synth-0`, `synth-1`, … from `seed`.
pub fn routes(count: usize, seed: u64, options: &SynthOptions) -> Vec<Route> {
    (0..count).map(|k| route(k, seed, options)).collect()
}

/// Route number `index` of the batch for `seed`, independent of the others.
pub fn route(index: usize, seed: u64, options: &SynthOptions) -> Route {
    let mut rng = Rng::new(seed.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ index as u64);
    let target = rng.log_uniform(options.min_length_m, options.max_length_m);
    let els: Vec<Element> = elements(&mut rng, target)
        .into_iter()
        .map(|mut e| {
            e.length_m = mm(e.length_m).max(0.001);
            e.kind = match e.kind {
                ElementKind::Arc {
                    radius_m,
                    direction,
                } => ElementKind::Arc {
                    radius_m: mm(radius_m),
                    direction,
                },
                ElementKind::Clothoid {
                    start_radius_m,
                    end_radius_m,
                    direction,
                } => ElementKind::Clothoid {
                    start_radius_m: start_radius_m.map(mm),
                    end_radius_m: end_radius_m.map(mm),
                    direction,
                },
                ElementKind::Line => ElementKind::Line,
            };
            e
        })
        .collect();
    let max_speed = rng.chance(0.2).then(|| rng.uniform(6.0, 10.0).round());
    let id = format!("synth-{index}");
    let mut route = Route::from_elements(id, els);
    if rng.chance(options.waypoint_share) {
        // sparse on straights, dense enough on curves that the spline keeps the radius
        let spacing = rng.uniform(4.0, 10.0);
        let track = route.sample(0.25).expect("synthesized elements are valid");
        let n = track.sample_count();
        let mut points = vec![[0.0, 0.0, mm(track.z_m[0])]];
        let mut last_s = 0.0;
        for i in 1..n {
            // the tightest curvature within one spacing ahead decides
            let ahead = ((spacing / 0.25) as usize).min(n - 1 - i);
            let k = track.limit_curvature_per_m[i..=i + ahead]
                .iter()
                .cloned()
                .fold(0.0, f64::max);
            let local = spacing.min(0.4 / k.max(1e-9));
            if track.s_m[i] - last_s >= local || i == n - 1 {
                points.push([mm(track.x_m[i]), mm(track.y_m[i]), mm(track.z_m[i])]);
                last_s = track.s_m[i];
            }
        }
        points.dedup();
        route.geometry = Geometry::Waypoints(points);
    }
    route.max_speed_mps = max_speed;
    route
}

/// Rounds to the millimetre, so a route written to JSON is short and reads back identical.
fn mm(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deterministic_for_a_seed_and_varied() {
        let a = routes(20, 7, &SynthOptions::default());
        let b = routes(20, 7, &SynthOptions::default());
        assert_eq!(a, b);
        assert_ne!(a, routes(20, 8, &SynthOptions::default()));
        let waypoints = a
            .iter()
            .filter(|r| matches!(r.geometry, Geometry::Waypoints(_)))
            .count();
        assert!(waypoints > 0 && waypoints < 20, "{waypoints}");
        for r in &a {
            let t = r.sample(0.5).unwrap();
            assert!(
                t.length_m >= 45.0 && t.length_m <= 2100.0,
                "{} {}",
                r.id,
                t.length_m
            );
        }
    }

    #[test]
    fn lengths_are_validated() {
        assert_eq!(
            SynthOptions::with_lengths(50.0, 2000.0).unwrap(),
            SynthOptions::default()
        );
        assert!(SynthOptions::with_lengths(10.0, 10.0).is_ok());
        let err = |min, max| {
            SynthOptions::with_lengths(min, max)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            err(5.0, 100.0),
            "synth: min_length_m = 5 must be at least 10 m"
        );
        assert_eq!(
            err(f64::NAN, 100.0),
            "synth: min_length_m = NaN must be finite"
        );
        assert_eq!(
            err(100.0, 50.0),
            "synth: max_length_m = 50 must be at least min_length_m = 100"
        );
        assert_eq!(
            err(100.0, f64::INFINITY),
            "synth: max_length_m = inf must be finite"
        );
    }

    #[test]
    fn synthesized_routes_stay_inside_the_loss_map() {
        let settings = crate::Settings::default();
        for r in routes(300, 1, &SynthOptions::default()) {
            let track = r.sample(0.5).unwrap();
            let worst = track
                .limit_curvature_per_m
                .iter()
                .cloned()
                .fold(0.0, f64::max);
            assert!(worst <= 1.0 / 4.0, "{}: radius {} m", r.id, 1.0 / worst);
            crate::evaluate_route(
                &r,
                &crate::Settings {
                    step_m: 0.5,
                    ..settings.clone()
                },
                &crate::Driving::MinimumTime,
                false,
            )
            .unwrap();
        }
    }
}

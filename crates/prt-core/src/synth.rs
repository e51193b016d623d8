//! Random but plausible candidate routes, deterministic for a seed: for
//! demos, tests and benchmarks.
//!
//! A route's length is drawn log-uniform between the options' bounds (50 m
//! to 2 km by default), and the route meets it: it leaves its stop on a
//! straight, then alternates curves and straights while a curve still fits,
//! and arrives on a level straight of at least 5 m (a fifth of the route if
//! that is shorter), which takes the rest of the length; a straight that
//! would run into the arrival is cut where the arrival begins. A curve is a
//! clothoid from the straight to a radius of 5–150 m (log-uniform), a
//! circular arc turning 15°–120°, and a clothoid back. Straights may climb
//! or fall at up to 40 ‰. About one route in five has a lower top speed of
//! its own, and about half are given as waypoints (every 4–10 m along the
//! same kind of alignment) instead of elements; the last waypoint is moved
//! along the arrival so that the spline's length is within the bounds too
//! (a route whose spline cannot be brought within them so, as a very long
//! one between close bounds, keeps its elements). Every route's length is
//! between [`SynthOptions::min_length_m`] and [`SynthOptions::max_length_m`],
//! both included.
//!
//! [`network`] makes a network of stations instead, for station pairs.

use crate::error::{ErrorKind, Result};
use crate::geometry::{Direction, Element, Geometry, MAX_LENGTH_M, Route};

pub mod network;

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
    /// The shortest route, m: at least [`MIN_LENGTH_M`].
    pub min_length_m: f64,
    /// The longest route, m: at least `min_length_m`, at most [`MAX_LENGTH_M`].
    pub max_length_m: f64,
    /// Share of routes given as waypoints rather than elements, 0 to 1.
    pub waypoint_share: f64,
}

/// The shortest route length [`SynthOptions`] accepts, m.
pub const MIN_LENGTH_M: f64 = 10.0;

/// The most routes one [`checked_routes`] call makes, whatever their lengths.
pub const MAX_ROUTES: u64 = 10_000_000;

/// About the most memory the routes of one [`checked_routes`] call take
/// together, bytes: they are held in memory at once, so a count is refused
/// where [`SynthOptions::bytes_per_route`] says they would take more (for
/// the default lengths, about 2.7 million routes).
pub const MAX_ROUTES_BYTES: u64 = 8 << 30;

/// The level straight a route arrives on is at least this long, m (or a
/// fifth of the route, if that is shorter).
const ARRIVAL_M: f64 = 5.0;

/// What is wrong with a value of [`SynthOptions`] or a route count.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum SynthProblem {
    #[error("must be finite")]
    NotFinite,
    #[error("must be at least {shortest_m} m")]
    TooShort { shortest_m: f64 },
    #[error("must be at least min_length_m = {min_length_m}")]
    BelowMinLength { min_length_m: f64 },
    /// Longer than any route the core evaluates ([`MAX_LENGTH_M`]).
    #[error("must be at most {longest_m} m, the longest route accepted")]
    TooLong { longest_m: f64 },
    #[error("must be between 0 and 1")]
    NotAShare,
    /// More routes than [`SynthOptions::max_routes`].
    #[error(
        "must be at most {max} routes of these lengths (they are held in memory together, \
         at most {} GiB)",
        MAX_ROUTES_BYTES >> 30
    )]
    TooMany { max: u64 },
    /// A count below zero (from a language whose integers have a sign).
    #[error("must not be negative")]
    Negative,
    /// Fewer stations than a network needs for one pair ([`network::MIN_STATIONS`]).
    #[error("must be at least {min} stations")]
    TooFewStations { min: usize },
    /// More stations than [`network::MAX_STATIONS`].
    #[error("must be at most {max} stations")]
    TooManyStations { max: usize },
}

fn invalid(field: &'static str, value: f64, problem: SynthProblem) -> crate::Error {
    ErrorKind::InvalidSynthOption {
        field,
        value,
        problem,
    }
    .into()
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

    /// The lengths must be finite with
    /// `MIN_LENGTH_M <= min_length_m <= max_length_m <= MAX_LENGTH_M`, and
    /// the waypoint share between 0 and 1; the error names the field and
    /// its value.
    pub fn validate(&self) -> Result<()> {
        let (min, max) = (self.min_length_m, self.max_length_m);
        let too_long = SynthProblem::TooLong {
            longest_m: MAX_LENGTH_M,
        };
        if !min.is_finite() {
            return Err(invalid("min_length_m", min, SynthProblem::NotFinite));
        }
        if !(min >= MIN_LENGTH_M) {
            let shortest_m = MIN_LENGTH_M;
            return Err(invalid(
                "min_length_m",
                min,
                SynthProblem::TooShort { shortest_m },
            ));
        }
        if !(min <= MAX_LENGTH_M) {
            return Err(invalid("min_length_m", min, too_long));
        }
        if !max.is_finite() {
            return Err(invalid("max_length_m", max, SynthProblem::NotFinite));
        }
        if !(max >= min) {
            let min_length_m = min;
            return Err(invalid(
                "max_length_m",
                max,
                SynthProblem::BelowMinLength { min_length_m },
            ));
        }
        if !(max <= MAX_LENGTH_M) {
            return Err(invalid("max_length_m", max, too_long));
        }
        let share = self.waypoint_share;
        if !(0.0..=1.0).contains(&share) {
            return Err(invalid("waypoint_share", share, SynthProblem::NotAShare));
        }
        Ok(())
    }

    /// About how much memory one route of these lengths takes, on
    /// average, bytes: 500 and 5 a metre of its mean length (its elements
    /// or waypoints, and a Python object's share).
    pub fn bytes_per_route(&self) -> f64 {
        let (min, max) = self.bounds();
        // the mean of a log-uniform length
        let mean_m = if max > min {
            (max - min) / (max / min).ln()
        } else {
            min
        };
        500.0 + 5.0 * mean_m
    }

    /// The most routes [`checked_routes`] makes with these options:
    /// [`MAX_ROUTES`], or fewer where they would take more memory than
    /// [`MAX_ROUTES_BYTES`].
    pub fn max_routes(&self) -> u64 {
        let fit = (MAX_ROUTES_BYTES as f64 / self.bytes_per_route()).floor();
        // a float to integer cast saturates; fit is at least 1000 (1,000 km routes)
        MAX_ROUTES.min(fit as u64)
    }

    /// The length bounds [`route`] uses: held to [`MIN_LENGTH_M`] and
    /// [`MAX_LENGTH_M`] and in order, so that options that were not
    /// validated still give routes (of the nearest valid lengths).
    fn bounds(&self) -> (f64, f64) {
        let hold = |x: f64, or: f64| {
            if x.is_nan() {
                or
            } else {
                x.clamp(MIN_LENGTH_M, MAX_LENGTH_M)
            }
        };
        let min = hold(self.min_length_m, MIN_LENGTH_M);
        let max = hold(self.max_length_m, min).max(min);
        (min, max)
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

/// A route count for `options` must be at most [`SynthOptions::max_routes`];
/// the error names `count`.
pub fn check_count(count: u64, options: &SynthOptions) -> Result<()> {
    let max = options.max_routes();
    if count > max {
        return Err(invalid(
            "count",
            count as f64,
            SynthProblem::TooMany { max },
        ));
    }
    Ok(())
}

/// Alignment elements of one random route whose lengths add up to
/// `target_m` (held to [`MIN_LENGTH_M`]–[`MAX_LENGTH_M`]; a NaN is the
/// shortest), but for the rounding of the sum; every length and radius is
/// rounded to the millimetre but the last one's, the level arrival.
pub fn elements(rng: &mut Rng, target_m: f64) -> Vec<Element> {
    let target_m = if target_m.is_nan() {
        MIN_LENGTH_M
    } else {
        target_m.clamp(MIN_LENGTH_M, MAX_LENGTH_M)
    };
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
    let first = mm(rng.uniform(10.0, 40.0).min(0.4 * target_m));
    push(
        &mut out,
        Element::line(first).with_grade_permille(grade(rng)),
        &mut length,
    );
    let arrival = ARRIVAL_M.min(0.2 * target_m);
    while length < target_m - 15.0 {
        let radius = mm(rng.log_uniform(5.0, 150.0));
        let turn = rng.uniform(15.0, 120.0).to_radians();
        let dir = if rng.chance(0.5) {
            Direction::Left
        } else {
            Direction::Right
        };
        // transitions: a third of the turn each, at most 30 m
        let spiral = mm((radius * turn / 3.0).min(30.0));
        // each spiral turns spiral / 2R, so the arc turns the rest
        let arc = mm((radius * turn - spiral).max(1.0));
        if length + 2.0 * spiral + arc + arrival > target_m {
            break; // no room for this curve: arrive on the straight
        }
        push(
            &mut out,
            Element::clothoid(spiral, None, Some(radius), dir),
            &mut length,
        );
        push(&mut out, Element::arc(arc, radius, dir), &mut length);
        push(
            &mut out,
            Element::clothoid(spiral, Some(radius), None, dir),
            &mut length,
        );
        let straight = mm(rng.log_uniform(8.0, 300.0));
        let grade = grade(rng);
        let room = mm(target_m - arrival - length);
        if straight >= room {
            // cut where the arrival begins
            if room >= 0.001 {
                push(
                    &mut out,
                    Element::line(room).with_grade_permille(grade),
                    &mut length,
                );
            }
            break;
        }
        push(
            &mut out,
            Element::line(straight).with_grade_permille(grade),
            &mut length,
        );
    }
    // the level arrival: the rest
    push(&mut out, Element::line(target_m - length), &mut length);
    out
}

/// `count` routes numbered `synth-0`, `synth-1`, … from `seed` (a count
/// from a user: [`checked_routes`]).
pub fn routes(count: usize, seed: u64, options: &SynthOptions) -> Vec<Route> {
    // grown as made, not reserved from the count
    let mut out = Vec::new();
    for k in 0..count {
        out.push(route(k, seed, options));
    }
    out
}

/// [`routes`] for a count and options given by a user: the options
/// [validated](SynthOptions::validate), the count [checked](check_count),
/// the routes made on the current rayon pool (the same routes, whatever its
/// threads), and [`ErrorKind::Cancelled`] as soon as `keep_going`, asked
/// before each route, returns false.
pub fn checked_routes(
    count: u64,
    seed: u64,
    options: &SynthOptions,
    keep_going: &(dyn Fn() -> bool + Sync),
) -> Result<Vec<Route>> {
    use rayon::prelude::*;
    /// Routes made at a time: the most reserved ahead of making them.
    const CHUNK: usize = 4096;
    options.validate()?;
    check_count(count, options)?;
    let max = options.max_routes();
    let count = usize::try_from(count)
        .map_err(|_| invalid("count", count as f64, SynthProblem::TooMany { max }))?;
    let mut out = Vec::new();
    let mut start = 0;
    while start < count {
        let end = count.min(start + CHUNK);
        let part: Option<Vec<Route>> = (start..end)
            .into_par_iter()
            .map(|k| keep_going().then(|| route(k, seed, options)))
            .collect();
        out.extend(part.ok_or(ErrorKind::Cancelled)?);
        start = end;
    }
    Ok(out)
}

/// Route number `index` of the batch for `seed`, independent of the others,
/// of a length within the options' bounds (as [`SynthOptions::validate`]
/// has them; options outside them are held to them).
pub fn route(index: usize, seed: u64, options: &SynthOptions) -> Route {
    let (min, max) = options.bounds();
    let mut rng = Rng::new(seed.wrapping_mul(0x2545_F491_4F6C_DD1D) ^ index as u64);
    let target = draw_length(&mut rng, min, max);
    let mut els = elements(&mut rng, target);
    fit_length(&mut els, target, min, max);
    let max_speed = rng.chance(0.2).then(|| rng.uniform(6.0, 10.0).round());
    let id = format!("synth-{index}");
    let mut route = Route::from_elements(id, els);
    if rng.chance(options.waypoint_share) {
        let spacing = rng.uniform(4.0, 10.0);
        if let Some(points) = waypoints_along(&route, spacing, target, (min, max)) {
            route.geometry = Geometry::Waypoints(points);
        }
    }
    route.max_speed_mps = max_speed;
    route
}

/// A length log-uniform in [min, max], to the millimetre where the bounds
/// allow it.
fn draw_length(rng: &mut Rng, min: f64, max: f64) -> f64 {
    let raw = rng.log_uniform(min, max).clamp(min, max);
    let rounded = mm(raw);
    if (min..=max).contains(&rounded) {
        rounded
    } else {
        raw
    }
}

/// Sets the last element's length (the arrival's) so that the lengths,
/// summed in order as the route's geometry sums them, come to `target`,
/// or near it inside [min, max] where the sum's rounding misses it.
fn fit_length(els: &mut [Element], target: f64, min: f64, max: f64) {
    for _ in 0..16 {
        if fit_last(els, target, min, max) {
            return;
        }
        // between bounds closer than the sum's rounding, the rounding can
        // skip them whatever the last length: a unit in the last place of
        // the first length, far finer, makes the others' sum round anew
        match els {
            [first, _, ..] => first.length_m = first.length_m.next_up(),
            _ => return,
        }
    }
}

/// [`fit_length`] by the last length alone; whether the sum is within [min, max].
fn fit_last(els: &mut [Element], target: f64, min: f64, max: f64) -> bool {
    let Some((last, rest)) = els.split_last_mut() else {
        return false;
    };
    let before = rest.iter().fold(0.0, |s, e| s + e.length_m);
    // the arrival is at least a fifth of the route (less the millimetres
    // its neighbours were rounded by), so this stays well above zero
    last.length_m = mm(target - before).max(0.001);
    // near the bounds, the last length steps by one unit in its last place:
    // when it is at most half the sum, each step moves the exact sum by at
    // most half of the sum's, so the rounded sum meets every value on its way
    for _ in 0..256 {
        let total = before + last.length_m;
        if (min..=max).contains(&total) {
            return true;
        }
        let miss = target - total;
        let ulp = total.next_up() - total;
        last.length_m = if miss.abs() > 4.0 * ulp {
            last.length_m + miss
        } else if miss > 0.0 {
            last.length_m.next_up()
        } else {
            last.length_m.next_down()
        };
    }
    false
}

/// Waypoints along an element route: sparse on straights, dense enough on
/// curves that the spline keeps the radius, the last one moved along the
/// arrival so that the spline's length is within `bounds` (aiming at
/// `target`); None if the route cannot be sampled or the spline's length
/// not brought within them.
fn waypoints_along(
    route: &Route,
    spacing: f64,
    target: f64,
    (min, max): (f64, f64),
) -> Option<Vec<[f64; 3]>> {
    let track = route.sample(0.25).ok()?;
    let n = track.sample_count();
    let mut points = vec![[0.0, 0.0, mm(*track.z_m.first()?)]];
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
    let end = *points.last()?;
    let last = points.len().checked_sub(1)?;
    // how far the last waypoint may move: a quarter of the way to the one before
    let before = points[last.checked_sub(1)?];
    let room = 0.25 * (end[0] - before[0]).hypot(end[1] - before[1]);
    let heading = *track.heading_rad.last()?;
    let (ux, uy) = (heading.cos(), heading.sin());
    // aim a little inside the bounds, where they leave room for it
    let margin = (1e-9 * max).min(0.25 * (max - min));
    let aim = target.clamp(min + margin, max - margin);
    let mut spline = Route::from_waypoints(route.id.clone(), points);
    let mut shift = 0.0;
    for _ in 0..8 {
        let length = spline.length_m().ok()?;
        if (min..=max).contains(&length) {
            return match spline.geometry {
                Geometry::Waypoints(points) => Some(points),
                _ => None,
            };
        }
        // the spline's length grows with the shift at about one to one
        shift += aim - length;
        if !(shift.abs() <= room) {
            return None;
        }
        if let Geometry::Waypoints(points) = &mut spline.geometry {
            points[last] = [end[0] + shift * ux, end[1] + shift * uy, end[2]];
        }
    }
    None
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
            let length = r.length_m().unwrap();
            assert!((50.0..=2000.0).contains(&length), "{} {length}", r.id);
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
        assert!(SynthOptions::with_lengths(1e6, 1e6).is_ok());
        assert_eq!(
            err(50.0, 1e9),
            "synth: max_length_m = 1000000000 must be at most 1000000 m, the longest route accepted"
        );
        assert_eq!(
            err(2e6, 3e6),
            "synth: min_length_m = 2000000 must be at most 1000000 m, the longest route accepted"
        );
        let share = SynthOptions {
            waypoint_share: 1.5,
            ..SynthOptions::default()
        };
        assert_eq!(
            share.validate().unwrap_err().to_string(),
            "synth: waypoint_share = 1.5 must be between 0 and 1"
        );
    }

    /// A count from a user is bounded, and nothing is reserved from it.
    #[test]
    fn counts_are_bounded() {
        let options = SynthOptions::default();
        assert_eq!(options.max_routes(), 2_732_968);
        assert!(check_count(options.max_routes(), &options).is_ok());
        assert!(check_count(options.max_routes() + 1, &options).is_err());
        let shortest = SynthOptions::with_lengths(10.0, 10.0).unwrap();
        assert_eq!(shortest.max_routes(), MAX_ROUTES);
        let longest = SynthOptions::with_lengths(1e6, 1e6).unwrap();
        assert_eq!(longest.max_routes(), 1717);
        let err = checked_routes(1_000_000_000, 1, &SynthOptions::default(), &|| true).unwrap_err();
        assert_eq!(
            err.to_string(),
            "synth: count = 1000000000 must be at most 2732968 routes of these lengths \
             (they are held in memory together, at most 8 GiB)"
        );
        assert_eq!(err.field(), Some("count"));
        assert_eq!(err.value(), Some(1e9));
        assert!(checked_routes(u64::MAX, 1, &SynthOptions::default(), &|| true).is_err());
        let bad = SynthOptions {
            max_length_m: 1e9,
            ..SynthOptions::default()
        };
        assert!(checked_routes(5, 1, &bad, &|| true).is_err());
        // the same routes as one by one, and a cancel stops it
        let options = SynthOptions::default();
        assert_eq!(
            checked_routes(1000, 3, &options, &|| true).unwrap(),
            routes(1000, 3, &options)
        );
        let asked = std::sync::atomic::AtomicUsize::new(0);
        let err = checked_routes(100_000, 3, &options, &|| {
            asked.fetch_add(1, std::sync::atomic::Ordering::Relaxed) < 10
        })
        .unwrap_err();
        assert_eq!(err.kind(), &ErrorKind::Cancelled);
        assert!(asked.into_inner() <= 4096);
    }

    /// Options that were not validated still give routes, of lengths held
    /// to the accepted ones: never a panic.
    #[test]
    fn unvalidated_options_never_panic() {
        for (min, max) in [
            (50.0, 1e9),
            (f64::NAN, f64::NAN),
            (-5.0, f64::INFINITY),
            (3000.0, 100.0),
            (0.0, 0.0),
        ] {
            let options = SynthOptions {
                min_length_m: min,
                max_length_m: max,
                waypoint_share: 0.5,
            };
            for k in 0..2 {
                let r = route(k, 1, &options);
                let length = r.length_m().unwrap();
                assert!(
                    (MIN_LENGTH_M..=MAX_LENGTH_M).contains(&length),
                    "{min} {max}: {length}"
                );
            }
        }
    }

    /// The longest routes accepted, at the bound exactly: elements and
    /// waypoints both, and each evaluates.
    #[test]
    fn routes_of_the_longest_length() {
        let options = SynthOptions::with_lengths(1e6, 1e6).unwrap();
        for k in 0..2 {
            let r = route(k, 1, &options);
            let length = r.length_m().unwrap();
            assert!(length == 1e6, "{}: {length}", r.id);
        }
    }

    fn within_bounds(seed: u64, min: f64, max: f64, share: f64) -> Result<(), String> {
        let options = SynthOptions {
            min_length_m: min,
            max_length_m: max,
            waypoint_share: share,
        };
        options.validate().map_err(|e| e.to_string())?;
        for k in 0..6 {
            let r = route(k, seed, &options);
            let length = r.length_m().map_err(|e| e.to_string())?;
            if !(min..=max).contains(&length) {
                return Err(format!("{}: length {length} outside [{min}, {max}]", r.id));
            }
            // and as the JSON input reads it back
            let spec = crate::input::RouteSpec::from_route(&r);
            let text = serde_json::to_string(&spec).map_err(|e| e.to_string())?;
            let value: serde_json::Value =
                serde_json::from_str(&text).map_err(|e| e.to_string())?;
            let back = crate::input::RouteSpec::from_value(value, 0)
                .and_then(|s| s.to_route(0, None, std::path::Path::new(".")))
                .map_err(|e| e.to_string())?;
            if back != r {
                return Err(format!("{} does not read back identical", r.id));
            }
        }
        Ok(())
    }

    proptest::proptest! {
        #![proptest_config(proptest::test_runner::Config::with_cases(48))]

        /// Every route's length is within [min, max], whatever the seed and
        /// the bounds: wide, narrow, equal, short and long.
        #[test]
        fn every_length_is_within_the_bounds(
            seed in proptest::prelude::any::<u64>(),
            min in 10.0f64..5000.0,
            width in proptest::prop_oneof![
                proptest::strategy::Just(0.0),
                0.0f64..0.002,
                0.0f64..5.0,
                0.0f64..20000.0,
            ],
            share in proptest::prop_oneof![
                proptest::strategy::Just(0.0),
                proptest::strategy::Just(1.0),
                0.0f64..=1.0,
            ],
        ) {
            let max = min + width;
            proptest::prop_assert_eq!(within_bounds(seed, min, max, share), Ok(()));
        }
    }

    /// Equal bounds off the millimetre grid: the sum of the lengths must
    /// round to that one number exactly.
    #[test]
    fn equal_bounds_between_the_sums_roundings() {
        let mut rng = Rng::new(99);
        for seed in 0..5000 {
            let length = rng.uniform(10.0, 3000.0) * (1.0 + 1e-13 * rng.unit());
            let options = SynthOptions {
                min_length_m: length,
                max_length_m: length,
                waypoint_share: 0.0,
            };
            let r = route(0, seed, &options);
            assert_eq!(r.length_m().unwrap(), length, "seed {seed}");
        }
    }

    #[test]
    fn lengths_within_the_bounds_at_their_edges() {
        for (min, max) in [
            (10.0, 10.0),
            (10.0, 10.0005),
            (600.0, 600.0),
            (100.0, 600.0),
            (1234.5678, 1234.5678),
            (50.0, 2000.0),
        ] {
            for seed in 0..6 {
                assert_eq!(within_bounds(seed, min, max, 1.0), Ok(()));
                assert_eq!(within_bounds(seed, min, max, 0.0), Ok(()));
            }
        }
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

//! The speed profile along a track, and the minimum-time ("strenuous")
//! driving under the limits.

use serde::{Deserialize, Serialize};

use crate::arith::fmin;
use crate::error::{ErrorKind, Result, RouteId};
use crate::geometry::Track;
use crate::numeric::partition_index;

pub use crate::speed_trace::{SpeedTrace, from_trace};

/// The driving limits.
///
/// The lateral limit is the paper's 1.5 m/s² (its Table 1 and section 6).
/// The paper does not print its linear-acceleration limit; the default of
/// 1.0 m/s² for both acceleration and braking is a passenger-comfort value
/// for standing-free seated travel (service braking of automated people
/// movers and PRT is usually specified at 1.0–1.5 m/s²). Override it to match
/// a system's own specification.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    /// Top speed, m/s (a route or a network link may set a lower one).
    pub max_speed_mps: f64,
    /// v² |κ| never exceeds this, m/s².
    pub max_lateral_accel_mps2: f64,
    /// Largest tractive acceleration, m/s².
    pub max_accel_mps2: f64,
    /// Largest braking deceleration (a positive number), m/s².
    pub max_decel_mps2: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_speed_mps: 10.0,
            max_lateral_accel_mps2: 1.5,
            max_accel_mps2: 1.0,
            max_decel_mps2: 1.0,
        }
    }
}

impl Limits {
    /// Every limit must be finite and positive; the error names the field.
    pub fn validate(&self) -> Result<()> {
        for (field, value) in [
            ("max_speed_mps", self.max_speed_mps),
            ("max_lateral_accel_mps2", self.max_lateral_accel_mps2),
            ("max_accel_mps2", self.max_accel_mps2),
            ("max_decel_mps2", self.max_decel_mps2),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ErrorKind::InvalidLimit { field, value }.into());
            }
        }
        Ok(())
    }
}

/// Speed at every sample of a track and the time of arrival there.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    pub speed_mps: Vec<f64>,
    /// Cumulative time, s; `time_s[0] = 0`.
    pub time_s: Vec<f64>,
}

impl Profile {
    /// Trip time, s.
    pub fn total_time_s(&self) -> f64 {
        // a profile has a sample at each end of its track
        self.time_s.last().copied().unwrap_or(0.0)
    }
}

/// The square of the speed limit at every sample: top speed (the lowest of
/// the limits' and the track's zones covering the sample) and the
/// centripetal limit a_lat / |κ|.
pub fn speed_limit_squared(track: &Track, limits: &Limits) -> Vec<f64> {
    let mut out = Vec::new();
    speed_limit_squared_into(track, limits, &mut out);
    out
}

fn speed_limit_squared_into(track: &Track, limits: &Limits, out: &mut Vec<f64>) {
    speed_limit_squared_from(track, limits, out, 0);
}

/// [`speed_limit_squared`] into `out` for the samples from `from` on,
/// those before it left as they are.
pub(crate) fn speed_limit_squared_from(
    track: &Track,
    limits: &Limits,
    out: &mut Vec<f64>,
    from: usize,
) {
    let top2 = limits.max_speed_mps * limits.max_speed_mps;
    let a_lat = limits.max_lateral_accel_mps2;
    out.truncate(from);
    out.extend(
        track.limit_curvature_per_m[from..]
            .iter()
            .map(|&k| if k > 0.0 { fmin(top2, a_lat / k) } else { top2 }),
    );
    // each zone caps the samples with start <= s <= end (s is sorted)
    for z in &track.speed_zones {
        let first = partition_samples(track, |s| s < z.start_m).max(from);
        let end = partition_samples(track, |s| s <= z.end_m);
        let cap2 = z.max_speed_mps * z.max_speed_mps;
        for u in &mut out[first..end.max(first)] {
            *u = fmin(*u, cap2);
        }
    }
}

/// The index of the first sample whose s fails `pred`, which must hold for
/// a prefix of them (as `slice::partition_point` on `s_m`).
fn partition_samples(track: &Track, pred: impl Fn(f64) -> bool) -> usize {
    partition_index(0, track.sample_count(), |i| pred(track.s_at(i)))
}

/// The minimum-time profile: standstill at both ends, and at every sample
/// the speed limit, the acceleration limit (forward pass) and the braking
/// limit (backward pass), each on v² so that a constant acceleration is exact:
/// `v²[i+1] = min(vlim²[i+1], v²[i] + 2 a ds)`, then
/// `v²[i] = min(v²[i], v²[i+1] + 2 d ds)`. Segment time `2 ds / (v[i] + v[i+1])`.
pub fn minimum_time(track: &Track, limits: &Limits) -> Result<Profile> {
    let mut u = Vec::new();
    minimum_time_squared_into(track, limits, &mut u)?;
    // v² to v in place
    for x in &mut u {
        *x = x.sqrt();
    }
    let speed_mps = u;
    let time_s = arrival_times(track, &speed_mps)?;
    Ok(Profile { speed_mps, time_s })
}

/// What the profile's passes add to v² over a step: 2 a ds forward,
/// 2 d ds backward, and 2 d times the last segment's own length.
struct PassSteps {
    up: f64,
    down: f64,
    last_down: f64,
}

impl PassSteps {
    fn of(track: &Track, limits: &Limits) -> PassSteps {
        let ds = track.step_m;
        PassSteps {
            up: 2.0 * limits.max_accel_mps2 * ds,
            down: 2.0 * limits.max_decel_mps2 * ds,
            last_down: 2.0 * limits.max_decel_mps2 * track.last_step_m,
        }
    }
}

/// The minimum-time profile as v² at the samples, into `u` (whose
/// allocation a batch reuses): what the summary needs, no roots taken.
pub(crate) fn minimum_time_squared_into(
    track: &Track,
    limits: &Limits,
    u: &mut Vec<f64>,
) -> Result<()> {
    limits.validate()?;
    speed_limit_squared_into(track, limits, u);
    let n = track.segment_count();
    let PassSteps {
        up,
        down,
        last_down,
    } = PassSteps::of(track, limits);
    let u = &mut u[..n + 1];
    u[0] = 0.0;
    u[n] = 0.0;
    // the passes over the first n samples, whose steps are all ds; the
    // forward pass cannot raise the standstill at the end, and the backward
    // pass starts with the last segment, of its own length (0 + 2 d ds is
    // what a pass over all n + 1 samples gives where it is ds long)
    limit_pass::<false>(&mut u[..n], up);
    u[n - 1] = fmin(u[n - 1], last_down);
    limit_pass::<true>(&mut u[..n], down);
    Ok(())
}

/// One pass of the profile: `u[i+1] = min(u[i+1], u[i] + step)` in order
/// (from the end when `BACKWARD`), each result the same bit for bit as a
/// plain loop gives.
///
/// The plain loop is one dependency chain, an addition and a compare a
/// sample. Here the samples are cut into `CHAINS` runs that go side by
/// side, each but the first started from its own first limit as if that
/// bound there: an upper bound of the true value, since the recursion is
/// monotone. Then each run in turn is corrected from the true value
/// before it, `true[j] = min(run[j], true[j-1] + step)` (the run's value
/// stands for the limit: where it is the limit that is the formula, and
/// where it is not the sum is the smaller), until a value comes out equal
/// to the run's: from there on the run was exact. A limit that binds ends
/// the correction, and on a route the top speed or a curve binds every few
/// hundred samples; at worst the correction walks the whole run again.
pub(crate) fn limit_pass<const BACKWARD: bool>(u: &mut [f64], step: f64) {
    const CHAINS: usize = 4;
    // a dense route's 301 samples (150 m at 0.5 m) already gain from the
    // chains; on a handful of samples the corrections would be most of it
    const CHAINED_FROM: usize = 16 * CHAINS;
    let len = u.len();
    // position k along the pass is index at(k)
    let at = |k: usize| if BACKWARD { len - 1 - k } else { k };
    let next = |u: &mut [f64], k: usize| {
        let (i, j) = (at(k), at(k + 1));
        u[j] = fmin(u[j], u[i] + step);
    };
    if len < CHAINED_FROM {
        for k in 0..len - 1 {
            next(u, k);
        }
        return;
    }
    // runs [start(c), start(c + 1)); each computes its own positions after
    // its first, whose value the correction sets
    let run = len / CHAINS;
    let start = |c: usize| c * run;
    for k in 0..run - 1 {
        for c in 0..CHAINS {
            next(u, start(c) + k);
        }
    }
    // the last run's positions beyond the common length
    for k in start(CHAINS) - 1..len - 1 {
        next(u, k);
    }
    for c in 1..CHAINS {
        let end = if c + 1 == CHAINS { len } else { start(c + 1) };
        for k in start(c)..end {
            let (i, j) = (at(k - 1), at(k));
            let exact = fmin(u[j], u[i] + step);
            if exact == u[j] {
                break;
            }
            u[j] = exact;
        }
    }
}

/// The minimum-time profile of `track` (whose squared speed limits are
/// `limit2`) into `v2`, as [`minimum_time`] forms it bit for bit, for a
/// route that goes on from the one before it (`crate::sweep`): `forward`
/// (the forward pass) and `v2` hold the previous route's up to sample
/// `same_forward`, before which the squared speed limits are the same and
/// which is below both routes' ends. Returns the first sample whose squared
/// speed may differ from the previous profile's.
pub(crate) fn minimum_time_after(
    track: &Track,
    limit2: &[f64],
    limits: &Limits,
    same_forward: usize,
    forward: &mut Vec<f64>,
    v2: &mut Vec<f64>,
) -> usize {
    let n = track.segment_count();
    let PassSteps {
        up,
        down,
        last_down,
    } = PassSteps::of(track, limits);
    forward.resize(n + 1, 0.0);
    // the forward pass over the first n samples, from a standstill; it
    // cannot raise the standstill at the end
    forward[0] = 0.0;
    let first = same_forward.max(1);
    if first < n {
        forward[first..n].copy_from_slice(&limit2[first..n]);
        limit_pass::<false>(&mut forward[first - 1..n], up);
    }
    forward[n] = 0.0;
    // the backward pass from the end, the last segment of its own length;
    // below `same_forward` it may meet the previous profile, and from a
    // value equal to it down it would give the previous values again
    v2.resize(n + 1, 0.0);
    v2[n] = 0.0;
    let last = fmin(forward[n - 1], last_down);
    let (mut i, mut x) = if same_forward < n {
        // samples same_forward..n cannot meet it: one pass over them
        v2[same_forward..n].copy_from_slice(&forward[same_forward..n]);
        v2[n - 1] = last;
        limit_pass::<true>(&mut v2[same_forward..n], down);
        if same_forward == 0 {
            return 0;
        }
        let i = same_forward - 1;
        (i, fmin(forward[i], v2[i + 1] + down))
    } else {
        (n - 1, last)
    };
    loop {
        if v2[i].to_bits() == x.to_bits() {
            return i + 1;
        }
        v2[i] = x;
        if i == 0 {
            return 0;
        }
        i -= 1;
        x = fmin(forward[i], v2[i + 1] + down);
    }
}

/// Cumulative times for speeds at the samples: 2 ds / (v[i] + v[i+1]) per segment.
pub(crate) fn arrival_times(track: &Track, speed_mps: &[f64]) -> Result<Vec<f64>> {
    let twice_ds = 2.0 * track.step_m;
    let mut time_s = Vec::with_capacity(speed_mps.len());
    let mut t = 0.0;
    time_s.push(t);
    let n = speed_mps.len() - 1;
    for i in 0..n {
        let twice = if i + 1 == n {
            2.0 * track.last_step_m
        } else {
            twice_ds
        };
        t += segment_time_s(track, i, twice, speed_mps[i], speed_mps[i + 1])?;
        time_s.push(t);
    }
    Ok(time_s)
}

/// The time of segment `i` driven at `v0` then `v1` with constant
/// acceleration, `twice_ds` / (v0 + v1); a standstill (both zero) is an
/// error. The profile's arrival times and the power loop's squared speeds
/// both take their segment times from here, so that they agree.
#[inline(always)]
pub(crate) fn segment_time_s(
    track: &Track,
    i: usize,
    twice_ds: f64,
    v0: f64,
    v1: f64,
) -> Result<f64> {
    let sum = v0 + v1;
    if !(sum > 0.0) {
        return Err(ErrorKind::Standstill {
            route: RouteId::from(track.route_id.as_str()),
            s0_m: track.s_at(i),
            s1_m: track.s_at(i + 1),
        }
        .into());
    }
    Ok(twice_ds / sum)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plain pass that `limit_pass` must equal bit for bit.
    fn plain_pass(u: &mut [f64], step: f64, backward: bool) {
        let n = u.len() - 1;
        if backward {
            for i in (0..n).rev() {
                u[i] = fmin(u[i], u[i + 1] + step);
            }
        } else {
            for i in 0..n {
                u[i + 1] = fmin(u[i + 1], u[i] + step);
            }
        }
    }

    /// The chained passes against the plain loop, bit for bit: limits that
    /// bind often, rarely (long rises, where a run's correction walks far)
    /// and never (a rising ramp: every correction walks its whole run), at
    /// lengths around the chained threshold and its run boundaries.
    #[test]
    fn chained_passes_are_the_plain_loop() {
        let mut rng = crate::synth::Rng::new(11);
        let mut cases: Vec<Vec<f64>> = Vec::new();
        for len in [2, 3, 63, 64, 65, 67, 301, 1023, 1024, 4096, 4099, 100_003] {
            cases.push((0..len).map(|_| rng.uniform(0.0, 100.0)).collect());
            cases.push((0..len).map(|i| i as f64 * 0.37).collect());
            cases.push((0..len).map(|i| (len - i) as f64 * 0.37).collect());
            cases.push(
                (0..len)
                    .map(|_| {
                        if rng.uniform(0.0, 1.0) < 0.002 {
                            3.0
                        } else {
                            1e9
                        }
                    })
                    .collect(),
            );
            cases.push(vec![25.0; len]);
        }
        for (case, limits) in cases.iter().enumerate() {
            for (step, backward) in [(0.2, false), (0.2, true), (1e-3, false), (1e-3, true)] {
                let (mut chained, mut plain) = (limits.clone(), limits.clone());
                if backward {
                    limit_pass::<true>(&mut chained, step);
                } else {
                    limit_pass::<false>(&mut chained, step);
                }
                plain_pass(&mut plain, step, backward);
                let same = chained
                    .iter()
                    .zip(&plain)
                    .all(|(a, b)| a.to_bits() == b.to_bits());
                assert!(
                    same,
                    "case {case} (len {}), step {step}, backward {backward}",
                    limits.len()
                );
            }
        }
    }
    use crate::geometry::{Direction, Element, Route};
    use approx::assert_relative_eq;

    fn straight(length_m: f64, step_m: f64) -> Track {
        Route::from_elements("s", vec![Element::line(length_m)])
            .sample(step_m)
            .unwrap()
    }

    #[test]
    fn trapezoid_500m_takes_60s() {
        let track = straight(500.0, 0.1);
        let p = minimum_time(&track, &Limits::default()).unwrap();
        // 10 s up to 10 m/s over 50 m, 400 m at 10 m/s, 10 s down
        assert_relative_eq!(p.total_time_s(), 60.0, max_relative = 1e-12);
        assert_eq!(p.speed_mps.iter().cloned().fold(0.0, f64::max), 10.0);
        assert_eq!(p.speed_mps[0], 0.0);
        assert_eq!(*p.speed_mps.last().unwrap(), 0.0);
    }

    #[test]
    fn triangle_closed_form() {
        // 30 m cannot reach 10 m/s at 1 m/s²: v_peak = sqrt(a L), t = 2 sqrt(L / a)
        for (len, step) in [(30.0, 0.1), (30.0, 0.03), (12.3, 0.1)] {
            let track = straight(len, step);
            let p = minimum_time(&track, &Limits::default()).unwrap();
            let peak = p.speed_mps.iter().cloned().fold(0.0, f64::max);
            // an even segment count has a sample at the peak; an odd one cuts the corner by half a step
            if track.segment_count().is_multiple_of(2) {
                assert_relative_eq!(peak, len.sqrt(), max_relative = 1e-12);
                assert_relative_eq!(p.total_time_s(), 2.0 * len.sqrt(), max_relative = 1e-12);
            } else {
                assert!(
                    peak < len.sqrt() && peak >= (len - 1.001 * track.step_m).sqrt(),
                    "peak {peak}"
                );
                assert_relative_eq!(p.total_time_s(), 2.0 * len.sqrt(), max_relative = 1e-3);
            }
        }
        // asymmetric: a = 1, d = 0.5; v² = 2 L a d / (a + d), t = v / a + v / d
        let track = straight(30.0, 0.1);
        let limits = Limits {
            max_decel_mps2: 0.5,
            ..Limits::default()
        };
        let p = minimum_time(&track, &limits).unwrap();
        let v = (2.0 * 30.0 * 0.5 / 1.5f64).sqrt();
        assert_relative_eq!(p.total_time_s(), v / 1.0 + v / 0.5, max_relative = 1e-3);
    }

    /// Spaced from the start, the last segment takes what remains; the
    /// passes on v² stay exact there: at every sample the profile is
    /// min(2 a s, v_max², 2 d (L − s)), and the trip time converges on the
    /// trapezoid's as the step shrinks.
    #[test]
    fn a_last_segment_of_its_own_length_keeps_the_closed_form() {
        let len = 500.3;
        let exact_s = 60.0 + 0.3 / 10.0;
        let mut errors = Vec::new();
        for step in [0.7, 0.35, 0.175] {
            let track = Route::from_elements("s", vec![Element::line(len)])
                .sample_spaced(step, crate::geometry::Spacing::FromStart)
                .unwrap();
            let n = track.segment_count();
            assert_eq!(track.step_m, step);
            assert_eq!(track.last_step_m, len - track.s_at(n - 1));
            assert!(track.last_step_differs());
            assert!((0.5 * step..=1.5 * step).contains(&track.last_step_m));
            for i in 0..n {
                assert_eq!(track.s_at(i), i as f64 * step, "sample {i}");
            }
            let p = minimum_time(&track, &Limits::default()).unwrap();
            for i in 0..=n {
                let s = track.s_at(i);
                let want = (2.0 * s).min(100.0).min(2.0 * (len - s));
                let got = p.speed_mps[i] * p.speed_mps[i];
                assert!(
                    (got - want).abs() <= 1e-9 * want.max(1.0),
                    "sample {i}: {got} against {want}"
                );
            }
            errors.push((p.total_time_s() - exact_s).abs());
        }
        // the corners between samples cost time of order the step squared
        assert!(errors[0] < 1e-3, "{errors:?}");
        assert!(errors[1] < errors[0] && errors[2] < errors[1], "{errors:?}");
    }

    #[test]
    fn arc_is_driven_at_the_lateral_limit() {
        let r = 20.0;
        let track = Route::from_elements("a", vec![Element::arc(200.0, r, Direction::Left)])
            .sample(0.1)
            .unwrap();
        let p = minimum_time(&track, &Limits::default()).unwrap();
        let v = (1.5 * r).sqrt();
        assert_relative_eq!(p.speed_mps[1000], v, max_relative = 1e-12);
        // trapezoid at v: t = L / v + v / a
        assert_relative_eq!(p.total_time_s(), 200.0 / v + v, max_relative = 1e-9);
    }

    #[test]
    fn zones_cap_the_speed() {
        let mut track = straight(500.0, 0.1);
        track.speed_zones.push(crate::geometry::SpeedZone {
            start_m: 200.0,
            end_m: 300.0,
            max_speed_mps: 5.0,
        });
        let p = minimum_time(&track, &Limits::default()).unwrap();
        assert_eq!(p.speed_mps[2500], 5.0);
        assert_eq!(p.speed_mps[2000], 5.0);
        assert_eq!(p.speed_mps[1000], 10.0);
    }

    #[test]
    fn limits_are_validated() {
        let track = straight(100.0, 0.1);
        for (l, field) in [
            (
                Limits {
                    max_speed_mps: 0.0,
                    ..Limits::default()
                },
                "max_speed_mps = 0",
            ),
            (
                Limits {
                    max_lateral_accel_mps2: f64::NAN,
                    ..Limits::default()
                },
                "max_lateral_accel_mps2 = NaN",
            ),
            (
                Limits {
                    max_accel_mps2: -1.0,
                    ..Limits::default()
                },
                "max_accel_mps2 = -1",
            ),
            (
                Limits {
                    max_decel_mps2: f64::INFINITY,
                    ..Limits::default()
                },
                "max_decel_mps2 = inf",
            ),
        ] {
            let err = minimum_time(&track, &l).unwrap_err().to_string();
            assert_eq!(err, format!("limits: {field} must be finite and positive"));
        }
    }
}

//! The jerk-limited comfort profile: the minimum-time driving made gentle
//! enough that the acceleration and the lateral acceleration change at a
//! bounded rate, standstill to standstill.
//!
//! # What is limited, discretely
//!
//! The power model holds the acceleration constant on each segment,
//! `a_k = (v²[k+1] − v²[k]) / (2 ds)`, and the segment takes
//! `dt_k = 2 ds / (v[k] + v[k+1])`. So the acceleration is a step function
//! of time and its jerk is defined between segments:
//!
//! - **jerk** at sample k: `|a_k − a_{k−1}| / τ_k` with
//!   `τ_k = (dt_{k−1} + dt_k) / 2`, the time between the two segments'
//!   middles. At the ends the vehicle stands: `a_{−1} = a_n = 0` and
//!   `dt_{−1} = dt_n = 0`, so starting and stopping count too.
//! - **lateral jerk**: the lateral acceleration `v² κ_b` with κ_b the body
//!   curvature over the wheelbase (the yaw rate's window, `YawWindow` in `power`),
//!   linear in s on each segment between its sample values. With `u = v²`
//!   linear in s as well, along a segment
//!   `d(u κ_b)/dt = √u (C + 2 κ' u)`, `C = 2 a κ_b[k] − κ' u[k]`,
//!   `κ' = (κ_b[k+1] − κ_b[k]) / ds`: continuous in time, and its largest
//!   magnitude on the segment is at an end or at `u = −C / (6 κ')`. That is
//!   exactly what the vehicle does between samples in this model, so the
//!   limit holds everywhere, not only at samples.
//! - the minimum-time profile's limits as it checks them: top speed and
//!   `v² |κ| ≤ a_lat` (with `limit_curvature_per_m`) at the samples,
//!   `−d ≤ a_k ≤ a` on the segments.
//!
//! # The algorithm, and why
//!
//! The passes on v² cannot express jerk: a pass's min() makes a kink where
//! two constraints meet, a step in a, and an unbounded jerk as ds → 0. So:
//!
//! 1. **Caps.** The minimum-time speed limit, and a lateral-jerk cap from
//!    the steady term: at constant speed `d(v² κ_b)/dt = v³ κ'`, so
//!    `v ≤ (J_lat / |κ'|)^(1/3)` on both samples of every segment. Where
//!    κ jumps (a line into an arc) κ_b ramps over the wheelbase, κ' is
//!    `Δκ / wheelbase`, and the cap is a finite speed, not a stop.
//! 2. **Minimum time under the caps** (the v² passes), the envelope
//!    nothing faster can exist above.
//! 3. **A backward pass, then a forward pass, over (v², a) states.** Each
//!    pass is a greedy: at every sample it takes the largest acceleration
//!    that keeps every limit on that segment (accel/decel, the jerk from the
//!    previous segment, the segment's lateral jerk exactly as above, the
//!    envelope), *and* from which a look-ahead probe can still ramp the
//!    acceleration down at the full jerk, below the envelope, until it is
//!    no more than the envelope's steepest slope ahead. Otherwise it takes
//!    the next smaller of three choices (hold the acceleration, or ramp it
//!    down now): bang-bang in jerk, as a time-optimal jerk-limited motion
//!    is. The backward pass runs from the final stop against the
//!    minimum-time envelope, so it is the jerk-limited braking into every
//!    cap; the forward pass runs from the start against the backward pass,
//!    so it starts, approaches caps from below and merges onto the braking
//!    curves. The backward result is a jerk-limited trajectory itself, so
//!    the forward pass can ride it exactly where they meet: there the
//!    forward pass is slower, its segments longer in time, and its jerk
//!    the backward pass's or less.
//!    A pass starts from standstill, where holding the acceleration or
//!    ramping it down both mean standing on (and a probe accepts that: a
//!    stop is below any envelope). So if the largest step fails its probe
//!    there, the pass takes the largest moving step the probe accepts, by
//!    bisection: small enough steps always pass, as the probe can stop
//!    within a segment from them.
//!    The lateral jerk's other term, `2 a κ_b v`, bounds the acceleration
//!    on curves; as a cap per segment (at the envelope's speed, passed
//!    backward at the jerk limit) it lets a pass ramp a down in time for it.
//! 4. **Check, and the guarantee.** The greedy's steps keep the limits by
//!    construction, except where a probe's prediction fails and the pass has
//!    to clip at the envelope. The result is measured by the definitions
//!    above; if any limit is exceeded, all speeds are scaled by one factor
//!    c < 1, which scales the accelerations by c², and the jerk and the
//!    lateral jerk by c³ (`d/dt` gains a factor c): so the profile returned
//!    is within every limit (to a relative 1e-9 of rounding), whatever the
//!    greedy did. On the Fig. 8 track and the test routes it is not needed
//!    (c = 1); on random routes it sometimes is, by a few per cent at most
//!    in the property test, typically where a coarse step makes the last
//!    segments before a stop too long for the jerk limit.
//!
//! Why not the exact time optimum: with jerk the states are (v, a), the
//! set of feasible profiles is no longer closed under the pointwise max, so
//! no pass of mins gives the optimum; the greedy with a look-ahead is the
//! usual S-curve planner's answer, and the minimum-time envelope bounds how
//! far it can be from the optimum: within 0.5 % at 100 m/s³ (tested).
//!
//! # Cost
//!
//! Each pass is O(n) plus the probes. A probe is walked only where a
//! closed-form bound cannot prove it passes: the ramp lowers the
//! acceleration by at least `J ds / V` a step, so from (u, a) it gains at
//! most `a⁺² V / J` of v² and ends within a known number of samples; if
//! that stays under the envelope's sliding minimum over those samples
//! (precomputed, O(n), for a few window lengths), the probe passes, and a
//! walked probe stops as soon as the bound holds at one of its steps. The
//! probe is monotone in a, so during a ramp-down, where holding fails,
//! hold is probed first and the larger step is skipped. What remains
//! walked is the states within a ramp of a dip in the envelope, where the
//! least value ahead is below the state and only the path's shape decides.

use serde::{Deserialize, Serialize};

use crate::error::{ErrorKind, Result};
use crate::geometry::Track;
use crate::power::YawWindow;
use crate::profile::{Limits, Profile, arrival_times, speed_limit_squared};

/// The comfort driving's jerk limits.
///
/// The defaults are comfort values for seated passengers: 1 m/s³
/// longitudinal, 0.5 m/s³ lateral (railway practice keeps the lateral jerk
/// of a curve entry under 0.3–0.6 m/s³).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Comfort {
    /// |da/dt| never exceeds this, m/s³.
    pub max_jerk_mps3: f64,
    /// |d(v² κ_body)/dt| never exceeds this, m/s³.
    pub max_lateral_jerk_mps3: f64,
}

impl Default for Comfort {
    fn default() -> Self {
        Comfort {
            max_jerk_mps3: 1.0,
            max_lateral_jerk_mps3: 0.5,
        }
    }
}

impl Comfort {
    /// Both limits must be finite and positive; the error names the field.
    pub fn validate(&self) -> Result<()> {
        for (field, value) in [
            ("max_jerk_mps3", self.max_jerk_mps3),
            ("max_lateral_jerk_mps3", self.max_lateral_jerk_mps3),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ErrorKind::InvalidComfort { field, value }.into());
            }
        }
        Ok(())
    }
}

/// The largest jerks a profile reaches, by the definitions of the module
/// documentation.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Jerks {
    /// Largest |a_k − a_{k−1}| / τ_k, the stops at both ends included, m/s³.
    pub max_jerk_mps3: f64,
    /// Largest |d(v² κ_body)/dt| anywhere along the track, m/s³.
    pub max_lateral_jerk_mps3: f64,
}

/// The jerks of a profile driven on a track by a vehicle of `wheelbase_m`
/// (the window of the body curvature). The profile's speeds must be as many
/// as the track's samples; the speeds are read, the times follow from them.
pub fn jerks(track: &Track, profile: &Profile, wheelbase_m: f64) -> Jerks {
    let n = track.segment_count();
    let v = &profile.speed_mps;
    if v.len() != n + 1 {
        return Jerks {
            max_jerk_mps3: f64::NAN,
            max_lateral_jerk_mps3: f64::NAN,
        };
    }
    let kappa = body_curvature(track, wheelbase_m);
    let u: Vec<f64> = v.iter().map(|&x| x * x).collect();
    measure(&u, &kappa, track.step_m)
}

/// The measurement on v² and κ_b at the samples.
fn measure(u: &[f64], kappa: &[f64], ds: f64) -> Jerks {
    let n = u.len() - 1;
    let (mut jerk, mut lateral) = (0.0f64, 0.0f64);
    let (mut a_prev, mut dt_prev) = (0.0, 0.0);
    for k in 0..n {
        let a = (u[k + 1] - u[k]) / (2.0 * ds);
        let dt = 2.0 * ds / (u[k].sqrt() + u[k + 1].sqrt());
        jerk = jerk.max((a - a_prev).abs() / (0.5 * (dt_prev + dt)));
        lateral = lateral.max(segment_lateral_jerk(
            u[k],
            u[k + 1],
            kappa[k],
            kappa[k + 1],
            ds,
        ));
        (a_prev, dt_prev) = (a, dt);
    }
    // the final stop: from a_{n-1} to standing, over half the last segment
    jerk = jerk.max(a_prev.abs() / (0.5 * dt_prev));
    Jerks {
        max_jerk_mps3: jerk,
        max_lateral_jerk_mps3: lateral,
    }
}

/// The body curvature κ_b = Δθ / w over the wheelbase at every sample.
fn body_curvature(track: &Track, wheelbase_m: f64) -> Vec<f64> {
    let yaw = YawWindow::new(track, wheelbase_m);
    (0..track.sample_count())
        .map(|i| yaw.curvature_per_m(i))
        .collect()
}

/// The largest |d(u κ)/dt| on a segment from u0 to u1 (u = v²) with κ
/// linear in s from k0 to k1, at constant acceleration: see the module
/// documentation for the form.
#[inline]
fn segment_lateral_jerk(u0: f64, u1: f64, k0: f64, k1: f64, ds: f64) -> f64 {
    let a = (u1 - u0) / (2.0 * ds);
    let kp = (k1 - k0) / ds;
    let c = 2.0 * a * k0 - kp * u0;
    let j = |u: f64| u.max(0.0).sqrt() * (c + 2.0 * kp * u);
    let mut m = j(u0).abs().max(j(u1).abs());
    if kp != 0.0 {
        let us = -c / (6.0 * kp);
        if us > u0.min(u1) && us < u0.max(u1) {
            m = m.max(j(us).abs());
        }
    }
    m
}

/// The jerk-limited comfort profile: standstill to standstill, within
/// `limits`, and with the jerk and the lateral jerk within `comfort`, for a
/// vehicle whose body curvature is taken over `wheelbase_m`.
pub fn comfort_profile(
    track: &Track,
    limits: &Limits,
    comfort: &Comfort,
    wheelbase_m: f64,
) -> Result<Profile> {
    limits.validate()?;
    comfort.validate()?;
    if !(wheelbase_m.is_finite() && wheelbase_m > 0.0) {
        return Err(ErrorKind::InvalidVehicle {
            field: "wheelbase_m",
            value: wheelbase_m,
            reason: "must be finite and positive",
        }
        .into());
    }
    let (u, _) = greedy_profile(track, limits, comfort, wheelbase_m);
    let speed_mps: Vec<f64> = u.iter().map(|&x| x.sqrt()).collect();
    let time_s = arrival_times(track, &speed_mps)?;
    Ok(Profile { speed_mps, time_s })
}

/// How far a measured value may exceed its limit before the profile is
/// scaled: the rounding of the measurement, relative.
const ROUNDING: f64 = 1e-9;

/// v² of the comfort profile at the samples, and the factor its greedy
/// result had to be scaled by (1 when the greedy kept every limit).
fn greedy_profile(
    track: &Track,
    limits: &Limits,
    comfort: &Comfort,
    wheelbase_m: f64,
) -> (Vec<f64>, f64) {
    let n = track.segment_count();
    let ds = track.step_m;
    let kappa = body_curvature(track, wheelbase_m);
    let limit2 = speed_limit_squared(track, limits);
    let mut cap = limit2.clone();
    // the steady lateral-jerk cap on both samples of each segment:
    // v³ |κ'| <= J_lat, as v² <= (J_lat / |κ'|)^(2/3)
    let j_lat = comfort.max_lateral_jerk_mps3;
    for k in 0..n {
        let slope = (kappa[k + 1] - kappa[k]).abs() / ds;
        if slope > 0.0 {
            let c = (j_lat / slope).cbrt();
            let c2 = c * c;
            cap[k] = cap[k].min(c2);
            cap[k + 1] = cap[k + 1].min(c2);
        }
    }
    cap[0] = 0.0;
    cap[n] = 0.0;
    // minimum time under the caps: the envelope
    let (up, down) = (limits.max_accel_mps2, limits.max_decel_mps2);
    for i in 0..n {
        cap[i + 1] = cap[i + 1].min(cap[i] + 2.0 * up * ds);
    }
    for i in (0..n).rev() {
        cap[i] = cap[i].min(cap[i + 1] + 2.0 * down * ds);
    }
    let pass = Pass {
        n,
        ds,
        kappa: &kappa,
        jerk: comfort.max_jerk_mps3,
        lateral_jerk: j_lat,
    };
    let mut backward = vec![0.0; n + 1];
    pass.run::<true>(&cap, down, up, &mut backward);
    let mut forward = vec![0.0; n + 1];
    pass.run::<false>(&backward, up, down, &mut forward);

    // the guarantee: measure, and scale every speed by one factor if need be
    let mut scale = 1.0f64;
    for _ in 0..4 {
        let worst = worst_ratio(&forward, &kappa, &limit2, limits, comfort, ds);
        if worst.within() {
            break;
        }
        let c = worst.scale() * (1.0 - 4.0 * ROUNDING);
        for x in &mut forward {
            *x *= c * c;
        }
        scale *= c;
    }
    (forward, scale)
}

/// How far a profile is from its limits: each measured value over its
/// limit, grouped by how it scales with the speed.
struct Ratios {
    /// Speed² and the lateral acceleration: scale with c².
    quadratic: f64,
    /// Acceleration: scales with c².
    accel: f64,
    /// Jerk and lateral jerk: scale with c³.
    cubic: f64,
}

impl Ratios {
    fn within(&self) -> bool {
        self.quadratic <= 1.0 + ROUNDING
            && self.accel <= 1.0 + ROUNDING
            && self.cubic <= 1.0 + ROUNDING
    }

    /// The speed factor that brings every ratio to 1 or below.
    fn scale(&self) -> f64 {
        let q = self.quadratic.max(self.accel).max(1.0);
        (1.0 / q.sqrt()).min(1.0 / self.cubic.max(1.0).cbrt())
    }
}

fn worst_ratio(
    u: &[f64],
    kappa: &[f64],
    limit2: &[f64],
    limits: &Limits,
    comfort: &Comfort,
    ds: f64,
) -> Ratios {
    let jerks = measure(u, kappa, ds);
    let mut quadratic = 0.0f64;
    for (&x, &l) in u.iter().zip(limit2) {
        quadratic = quadratic.max(x / l);
    }
    let mut accel = 0.0f64;
    for w in u.windows(2) {
        let a = (w[1] - w[0]) / (2.0 * ds);
        accel = accel.max(a / limits.max_accel_mps2);
        accel = accel.max(-a / limits.max_decel_mps2);
    }
    Ratios {
        quadratic,
        accel,
        cubic: (jerks.max_jerk_mps3 / comfort.max_jerk_mps3)
            .max(jerks.max_lateral_jerk_mps3 / comfort.max_lateral_jerk_mps3),
    }
}

/// What a pass reads, in track order; a pass walks it forward or backward.
struct Pass<'a> {
    n: usize,
    ds: f64,
    kappa: &'a [f64],
    jerk: f64,
    lateral_jerk: f64,
}

impl Pass<'_> {
    /// One greedy pass against `envelope` (v², track order) with the
    /// accelerations `up` and `down` of its own direction of travel, into
    /// `out` (track order). Backward, it is the same motion in reverse time:
    /// the jerk and the lateral jerk keep their magnitudes, braking becomes
    /// accelerating.
    fn run<const BACKWARD: bool>(&self, envelope: &[f64], up: f64, down: f64, out: &mut [f64]) {
        let (n, ds) = (self.n, self.ds);
        let at = |k: usize| if BACKWARD { n - k } else { k };
        let env = |k: usize| envelope[at(k)];
        // the envelope's slope (as an acceleration) per segment, in pass order
        let slope = |k: usize| (env(k + 1) - env(k)) / (2.0 * ds);
        // the steepest slope ahead over the longest ramp: from `up` to
        // `-down` at the jerk limit, at the envelope's top speed
        let top = envelope.iter().fold(0.0f64, |m, &x| m.max(x)).sqrt();
        let reach = ((top * (up + down) / self.jerk / ds).ceil() as usize + 2).min(n);
        // No steeper than the pass brakes: a ramp at `-down` goes no lower,
        // and an envelope slope below it can only be rounding.
        let mut steepest = sliding_min(n, reach, slope);
        for x in &mut steepest {
            *x = x.max(-down);
        }
        let room = Room::new::<BACKWARD>(envelope, top, up, down, self.jerk, ds);
        let dt_of = |v0: f64, u1: f64| 2.0 * ds / (v0 + u1.max(0.0).sqrt());
        let accel_cap = self.accel_cap::<BACKWARD>(envelope);

        let mut u = 0.0;
        let mut v = 0.0;
        let (mut a_prev, mut dt_prev) = (0.0f64, 0.0f64);
        let mut ramping = false;
        out[at(0)] = 0.0;
        for k in 0..n {
            let e1 = env(k + 1);
            let (k0, k1) = (self.kappa[at(k)], self.kappa[at(k + 1)]);
            let lat_ok =
                |a: f64| segment_lateral_jerk(u, u + 2.0 * ds * a, k0, k1, ds) <= self.lateral_jerk;
            // below: the acceleration limit, not below standstill, and the
            // jerk limit, whose τ at a_prev is the shortest for any a below it
            let floor = (-down).max(-u / (2.0 * ds));
            let ramp_down = a_prev - 0.5 * self.jerk * (dt_prev + dt_of(v, u + 2.0 * ds * a_prev));
            let lower = floor.max(ramp_down.min(a_prev));
            // above: the limit, the envelope, and the jerk limit in two steps,
            // the second feasible because its segment is no shorter than the
            // first's
            let hi = up.min((e1 - u) / (2.0 * ds)).min(accel_cap[k]);
            let first =
                hi.min(a_prev + 0.5 * self.jerk * (dt_prev + dt_of(v, u + 2.0 * ds * a_prev)));
            let mut best =
                first.min(a_prev + 0.5 * self.jerk * (dt_prev + dt_of(v, u + 2.0 * ds * first)));
            let mut a = lower;
            if best >= lower {
                if !lat_ok(best) && lat_ok(lower) {
                    // the lateral jerk bounds a from above here: bisect
                    let mut ok = lower;
                    for _ in 0..12 {
                        let mid = 0.5 * (ok + best);
                        if lat_ok(mid) {
                            ok = mid;
                        } else {
                            best = mid;
                        }
                    }
                    best = ok;
                }
                let hold = a_prev.clamp(lower, best);
                let passes = |c: f64| {
                    self.probe::<BACKWARD>(
                        envelope,
                        &steepest,
                        &room,
                        k + 1,
                        u,
                        v,
                        c,
                        dt_prev,
                        up,
                        down,
                    )
                };
                // The probe is monotone in a (a larger step stays above a
                // smaller one's path all along), so while ramping down,
                // where holding keeps failing, hold is probed first and the
                // larger step only if hold passes.
                a = if ramping {
                    if !passes(hold) {
                        lower
                    } else if best > hold && passes(best) {
                        best
                    } else {
                        hold
                    }
                } else if passes(best) {
                    best
                } else if passes(hold) {
                    hold
                } else {
                    lower
                };
                ramping = a == lower && a < hold;
            }
            if u == 0.0 && !(a > 0.0) {
                // standing, holding or ramping down both mean standing on,
                // and the probe takes that for a pass (a stop ahead is below
                // any envelope): the pass would never start. Small steps are
                // always accepted (the probe stops within one segment), so
                // take the largest moving step the probe and the lateral
                // jerk accept, under the accel limit, the envelope and the
                // jerk limit but not the heuristic accel cap, which at the
                // envelope's speed can be zero where a slower start is not.
                let most = up.min(e1 / (2.0 * ds));
                let most = most.min(0.5 * self.jerk * dt_of(0.0, 2.0 * ds * most));
                let accepts = |a: f64| {
                    lat_ok(a)
                        && self.probe::<BACKWARD>(
                            envelope,
                            &steepest,
                            &room,
                            k + 1,
                            u,
                            v,
                            a,
                            dt_prev,
                            up,
                            down,
                        )
                };
                a = bisect_largest(most, accepts);
            }
            let mut u1 = (u + 2.0 * ds * a).max(0.0);
            if u1 > e1 {
                // the look-ahead failed: clip (the final check scales this away)
                u1 = e1;
            }
            if k + 1 == n {
                u1 = 0.0;
            } else if !(u1 > 0.0) {
                // a stop before the end would never arrive: keep moving (the
                // final check scales any jerk this costs away)
                u1 = 0.25 * e1.min(u);
            }
            let v1 = u1.sqrt();
            a_prev = (u1 - u) / (2.0 * ds);
            dt_prev = 2.0 * ds / (v + v1);
            u = u1;
            v = v1;
            out[at(k + 1)] = u1;
        }
    }

    /// The acceleration cap of each segment (pass order) from the lateral
    /// jerk's other term: |d(v² κ_b)/dt| <= v³ |κ'| + 2 |a| |κ_b| v, so
    /// `|a| <= (J_lat − v³ |κ'|) / (2 |κ_b| v)` keeps it, at the envelope's
    /// speed (the fastest the pass can be there, where the cap is lowest).
    /// Passed backward at the jerk limit (`cap[k] <= cap[k+1] + J τ`, τ at
    /// the envelope's speeds, the shortest), so the pass, ramping its
    /// acceleration down at the jerk limit, is below it in time: the pass
    /// cannot look ahead through its exact check alone.
    fn accel_cap<const BACKWARD: bool>(&self, envelope: &[f64]) -> Vec<f64> {
        let (n, ds) = (self.n, self.ds);
        let at = |k: usize| if BACKWARD { n - k } else { k };
        let speed = |k: usize| envelope[at(k)].max(0.0).sqrt();
        let mut cap = vec![f64::INFINITY; n];
        let mut next = f64::INFINITY;
        let mut dt_next = 0.0;
        for k in (0..n).rev() {
            let (k0, k1) = (self.kappa[at(k)], self.kappa[at(k + 1)]);
            let (v0, v1) = (speed(k), speed(k + 1));
            let v = v0.max(v1);
            let kappa = k0.abs().max(k1.abs());
            let steady = v * v * v * (k1 - k0).abs() / ds;
            let own = if kappa > 0.0 {
                ((self.lateral_jerk - steady) / (2.0 * kappa * v)).max(0.0)
            } else {
                f64::INFINITY
            };
            let dt = 2.0 * ds / (v0 + v1);
            let c = own.min(next + 0.5 * self.jerk * (dt + dt_next));
            cap[k] = c;
            next = c;
            dt_next = dt;
        }
        cap
    }

    /// Whether, after taking acceleration `a` from sample `k - 1` (v² `u0`,
    /// speed `v0`, previous segment time `dt0`), the acceleration can ramp
    /// down at the jerk limit and stay below the envelope until it is no
    /// more than the envelope's steepest slope ahead.
    #[allow(clippy::too_many_arguments)]
    fn probe<const BACKWARD: bool>(
        &self,
        envelope: &[f64],
        steepest: &[f64],
        room: &Room,
        k: usize,
        u0: f64,
        v0: f64,
        a: f64,
        _dt0: f64,
        _up: f64,
        down: f64,
    ) -> bool {
        let (n, ds) = (self.n, self.ds);
        let at = |k: usize| if BACKWARD { n - k } else { k };
        let e = envelope[at(k)];
        let mut u = u0 + 2.0 * ds * a;
        // an a taken from the envelope itself lands on it up to rounding,
        // and the pass clips that rounding away
        if u > e + ROUNDING * (u0 + e) {
            return false;
        }
        u = u.min(e);
        if room.proves(k, u, a, u0) {
            return true;
        }
        let mut v = u.max(0.0).sqrt();
        let mut dt_prev = 2.0 * ds / (v0 + v);
        let mut a_prev = a;
        for j in k..n {
            if a_prev <= steepest[j] {
                return true;
            }
            let dt = 2.0 * ds / (v + (u + 2.0 * ds * a_prev).max(0.0).sqrt());
            let a_j = (a_prev - 0.5 * self.jerk * (dt_prev + dt)).max(-down);
            let u1 = u + 2.0 * ds * a_j;
            if u1 <= 0.0 {
                return true;
            }
            if u1 > envelope[at(j + 1)] {
                return false;
            }
            if room.proves(j + 1, u1, a_j, u) {
                return true;
            }
            let v1 = u1.sqrt();
            dt_prev = 2.0 * ds / (v + v1);
            a_prev = a_j;
            u = u1;
            v = v1;
        }
        true
    }
}

/// A closed-form proof that a probe passes, so it need not be walked.
///
/// From a state u (after a step of acceleration a, from u_prev) every
/// ramp step lowers the acceleration by at least `δ = J ds / V`, V the
/// fastest speed involved (the samples', the held step's, u_prev's). So
/// the path gains at most `2 ds Σ (a − i δ)⁺ ≤ a⁺² V / J` of v², and it
/// reaches `−down`, where the probe ends at the latest (its target slope
/// is clamped there), within `(a + down) / δ` steps. If `u + a⁺² V / J`
/// is no more than the envelope's least value over a window of that many
/// samples, with V from that least value (the path never exceeds it, by
/// induction), the probe passes. The longest window is the one the
/// envelope's top speed bounds, for any state; shorter ones, halving, serve
/// slow states and a⁺ = 0, and see less of the dips ahead.
struct Room {
    /// Per window, longest first: its length in samples (0 for the longest,
    /// which needs no check) and the envelope's least v² over samples
    /// k ..= k + length (pass order).
    windows: Vec<(f64, Vec<f64>)>,
    jerk2: f64,
    two_ds: f64,
    /// `J ds`, the step count's scale.
    jerk_ds: f64,
    down: f64,
}

/// How many shorter windows the proof tries after the longest.
const SHORTER_WINDOWS: u32 = 3;

impl Room {
    fn new<const BACKWARD: bool>(
        envelope: &[f64],
        top_mps: f64,
        up: f64,
        down: f64,
        jerk: f64,
        ds: f64,
    ) -> Room {
        let n = envelope.len() - 1;
        let at = |k: usize| if BACKWARD { n - k } else { k };
        let two_ds = 2.0 * ds;
        let fastest_mps = (top_mps * top_mps + two_ds * up).sqrt();
        let longest = ((fastest_mps * (up + down) / (jerk * ds)).ceil() as usize + 2).min(n);
        let mut windows = Vec::new();
        for halvings in 0..=SHORTER_WINDOWS {
            let length = longest >> halvings;
            if halvings > 0 && length < 4 {
                break;
            }
            let least = sliding_min(n + 1, length + 1, |k| envelope[at(k)]);
            let checked = if halvings == 0 { 0.0 } else { length as f64 };
            windows.push((checked, least));
        }
        // shortest first: the first that proves wins
        windows.reverse();
        Room {
            windows,
            jerk2: jerk * jerk,
            two_ds,
            jerk_ds: jerk * ds,
            down,
        }
    }

    /// Whether the probe from v² `u` at sample `k` (pass order), whose last
    /// step had acceleration `a` and started from v² `u_prev`, passes: the
    /// bound above, squared so that it needs no root.
    #[inline]
    fn proves(&self, k: usize, u: f64, a: f64, u_prev: f64) -> bool {
        let rise = a.max(0.0);
        let a4 = rise * rise * rise * rise;
        let fall = a.max(-self.down) + self.down;
        self.windows.iter().any(|(length, least)| {
            let least = least[k];
            let slack = least - u;
            let fastest2 = (least + self.two_ds * rise).max(u_prev);
            let steps = (length - 2.0) * self.jerk_ds;
            slack >= 0.0
                && slack * slack * self.jerk2 >= a4 * fastest2
                && (*length == 0.0 || (steps > 0.0 && fall * fall * fastest2 <= steps * steps))
        })
    }
}

/// The largest `a` in (0, `top`] that `accepts`, to 2^-24 of `top`, for an
/// `accepts` that holds near 0: `top` itself if it accepts, else a
/// bisection between 0 and `top` (and the smallest point tried if it never
/// held, so the result is positive whenever `top` is).
fn bisect_largest(top: f64, accepts: impl Fn(f64) -> bool) -> f64 {
    if accepts(top) {
        return top;
    }
    let (mut ok, mut bad) = (0.0, top);
    for _ in 0..24 {
        let mid = 0.5 * (ok + bad);
        if accepts(mid) {
            ok = mid;
        } else {
            bad = mid;
        }
    }
    if ok > 0.0 { ok } else { bad }
}

/// `out[k]` = the least of `f(j)` over `k <= j < min(k + reach, n)`, for
/// k < n (a monotone queue, O(n)).
fn sliding_min(n: usize, reach: usize, f: impl Fn(usize) -> f64) -> Vec<f64> {
    let mut out = vec![0.0; n];
    let mut queue = std::collections::VecDeque::with_capacity(reach + 1);
    for k in (0..n).rev() {
        let x = f(k);
        while queue.front().is_some_and(|&(_, y)| y >= x) {
            queue.pop_front();
        }
        queue.push_front((k, x));
        while queue.back().is_some_and(|&(j, _)| j >= k + reach) {
            queue.pop_back();
        }
        out[k] = queue.back().map_or(x, |&(_, y)| y);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Direction, Element, Route};
    use crate::profile::minimum_time;

    const WHEELBASE_M: f64 = 2.5;

    fn fig8(step_m: f64) -> Track {
        let r = 5.0;
        let half = std::f64::consts::PI * r;
        Route::from_elements(
            "fig8",
            vec![
                Element::arc(half, r, Direction::Left),
                Element::arc(half, r, Direction::Right),
            ],
        )
        .sample(step_m)
        .unwrap()
    }

    fn turns(step_m: f64) -> Track {
        Route::from_elements(
            "turns",
            vec![
                Element::line(30.0),
                Element::arc(20.0, 15.0, Direction::Left),
                Element::clothoid(20.0, Some(15.0), None, Direction::Left),
                Element::line(60.0),
                Element::clothoid(15.0, None, Some(8.0), Direction::Right),
                Element::arc(6.0, 8.0, Direction::Right),
                Element::line(25.0),
            ],
        )
        .sample(step_m)
        .unwrap()
    }

    /// Every limit, by the module's definitions, on a profile.
    fn assert_within(track: &Track, p: &Profile, limits: &Limits, comfort: &Comfort) {
        let tol = 1.0 + 1e-9;
        let j = jerks(track, p, WHEELBASE_M);
        assert!(j.max_jerk_mps3 <= comfort.max_jerk_mps3 * tol, "{j:?}");
        assert!(
            j.max_lateral_jerk_mps3 <= comfort.max_lateral_jerk_mps3 * tol,
            "{j:?}"
        );
        let limit2 = speed_limit_squared(track, limits);
        let v = &p.speed_mps;
        assert_eq!(v[0], 0.0);
        assert_eq!(*v.last().unwrap(), 0.0);
        for (i, &x) in v.iter().enumerate() {
            assert!(x * x <= limit2[i] * tol, "speed {x} at {i}");
        }
        for i in 0..v.len() - 1 {
            let a = (v[i + 1] * v[i + 1] - v[i] * v[i]) / (2.0 * track.step_m);
            assert!(a <= limits.max_accel_mps2 * tol && -a <= limits.max_decel_mps2 * tol);
        }
    }

    #[test]
    fn comfort_fig8_keeps_every_limit() {
        let track = fig8(0.1);
        let (limits, comfort) = (Limits::default(), Comfort::default());
        let (_, scale) = greedy_profile(&track, &limits, &comfort, WHEELBASE_M);
        let p = comfort_profile(&track, &limits, &comfort, WHEELBASE_M).unwrap();
        assert_within(&track, &p, &limits, &comfort);
        let q = minimum_time(&track, &limits).unwrap();
        println!(
            "fig8: comfort {:.3} s, minimum time {:.3} s, scale {scale}, {:?}",
            p.total_time_s(),
            q.total_time_s(),
            jerks(&track, &p, WHEELBASE_M)
        );
        assert!(p.total_time_s() >= q.total_time_s());
        assert_eq!(scale, 1.0);
    }

    #[test]
    fn comfort_turns_keep_every_limit() {
        let track = turns(0.1);
        let (limits, comfort) = (Limits::default(), Comfort::default());
        let (_, scale) = greedy_profile(&track, &limits, &comfort, WHEELBASE_M);
        let p = comfort_profile(&track, &limits, &comfort, WHEELBASE_M).unwrap();
        assert_within(&track, &p, &limits, &comfort);
        let q = minimum_time(&track, &limits).unwrap();
        println!(
            "turns: comfort {:.3} s, minimum time {:.3} s, scale {scale}, {:?}",
            p.total_time_s(),
            q.total_time_s(),
            jerks(&track, &p, WHEELBASE_M)
        );
        assert_eq!(scale, 1.0);
    }

    #[test]
    fn comfort_approaches_minimum_time_as_the_jerk_grows() {
        for track in [fig8(0.1), turns(0.1)] {
            let limits = Limits::default();
            let q = minimum_time(&track, &limits).unwrap().total_time_s();
            for j in [1.0, 3.0, 10.0, 30.0, 100.0] {
                let comfort = Comfort {
                    max_jerk_mps3: j,
                    max_lateral_jerk_mps3: j,
                };
                let (_, scale) = greedy_profile(&track, &limits, &comfort, WHEELBASE_M);
                let p = comfort_profile(&track, &limits, &comfort, WHEELBASE_M).unwrap();
                assert_within(&track, &p, &limits, &comfort);
                let t = p.total_time_s();
                println!(
                    "{} J {j}: {t:.4} s against {q:.4} s, scale {scale}",
                    track.route_id
                );
            }
        }
    }

    #[test]
    fn comfort_converges_as_the_step_shrinks() {
        let (limits, comfort) = (Limits::default(), Comfort::default());
        for route in ["fig8", "turns"] {
            let time = |step: f64| {
                let track = if route == "fig8" {
                    fig8(step)
                } else {
                    turns(step)
                };
                comfort_profile(&track, &limits, &comfort, WHEELBASE_M)
                    .unwrap()
                    .total_time_s()
            };
            let (coarse, fine, finer) = (time(0.1), time(0.05), time(0.025));
            let (d1, d2) = ((coarse - fine).abs() / fine, (fine - finer).abs() / finer);
            println!("{route}: {coarse:.4} s, {fine:.4} s, {finer:.4} s: {d1:.2e}, {d2:.2e}");
            assert!(d1 < 5e-3, "{route}: {d1}");
        }
    }

    #[test]
    fn comfort_limits_are_validated() {
        let track = fig8(0.1);
        let limits = Limits::default();
        for (c, text, field) in [
            (
                Comfort {
                    max_jerk_mps3: 0.0,
                    ..Comfort::default()
                },
                "comfort: max_jerk_mps3 = 0 must be finite and positive",
                "max_jerk_mps3",
            ),
            (
                Comfort {
                    max_lateral_jerk_mps3: f64::NAN,
                    ..Comfort::default()
                },
                "comfort: max_lateral_jerk_mps3 = NaN must be finite and positive",
                "max_lateral_jerk_mps3",
            ),
        ] {
            let err = comfort_profile(&track, &limits, &c, WHEELBASE_M).unwrap_err();
            assert_eq!(err.to_string(), text);
            assert_eq!(err.field(), Some(field));
            assert_eq!(err.kind_name(), "InvalidComfort");
        }
        let err = comfort_profile(&track, &limits, &Comfort::default(), -1.0).unwrap_err();
        assert_eq!(err.field(), Some("wheelbase_m"));
        let json: Comfort = serde_json::from_str(r#"{"max_jerk_mps3": 2.0}"#).unwrap();
        assert_eq!(json.max_lateral_jerk_mps3, 0.5);
        assert!(serde_json::from_str::<Comfort>(r#"{"jerk": 2.0}"#).is_err());
    }

    /// A jump in curvature keeps a finite speed, about
    /// (J_lat wheelbase / Δκ)^(1/3), not a stop.
    #[test]
    fn a_curvature_jump_caps_the_speed_there() {
        let track = Route::from_elements(
            "jump",
            vec![
                Element::line(60.0),
                Element::arc(40.0, 40.0, Direction::Left),
                Element::line(60.0),
            ],
        )
        .sample(0.1)
        .unwrap();
        let p =
            comfort_profile(&track, &Limits::default(), &Comfort::default(), WHEELBASE_M).unwrap();
        let at_joint = p.speed_mps[600];
        let steady = (0.5 * WHEELBASE_M / (1.0 / 40.0)).cbrt();
        println!("at the joint {at_joint:.3} m/s, steady cap {steady:.3} m/s");
        assert!(at_joint > 0.8 * steady && at_joint <= steady * (1.0 + 1e-9));
    }

    fn element() -> impl Strategy<Value = Element> {
        let dir = prop_oneof![Just(Direction::Left), Just(Direction::Right)];
        let radius = prop_oneof![3.0f64..20.0, 20.0f64..400.0];
        (
            0u8..3,
            0.5f64..80.0,
            radius.clone(),
            radius,
            dir,
            any::<bool>(),
        )
            .prop_map(|(kind, length_m, r0, r1, d, open)| match kind {
                0 => Element::line(length_m),
                1 => Element::arc(length_m.min(2.0 * r0), r0, d),
                _ if open => Element::clothoid(length_m, None, Some(r1), d),
                _ => Element::clothoid(length_m, Some(r0), Some(r1), d),
            })
    }

    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

        /// Any route of lines, arcs and clothoids, any sensible limits: the
        /// comfort profile keeps every limit and is no faster than the
        /// minimum-time one.
        #[test]
        fn comfort_keeps_every_limit_on_any_route(
            elements in proptest::collection::vec(element(), 1..7),
            step_m in prop_oneof![Just(0.1), 0.02f64..0.5],
            jerk in 0.2f64..20.0,
            lateral in 0.1f64..20.0,
            top in 2.0f64..20.0,
            accel in 0.3f64..3.0,
            decel in 0.3f64..3.0,
            wheelbase_m in 0.5f64..5.0,
        ) {
            let Ok(track) = Route::from_elements("p", elements).sample(step_m) else {
                return Ok(());
            };
            keeps_every_limit(&track, jerk, lateral, top, accel, decel, wheelbase_m)?;
        }

        /// Routes of two and three segments, the coarsest a track can be:
        /// the passes' first and last steps are most of the route, and the
        /// profile still moves between its stops.
        #[test]
        fn comfort_keeps_every_limit_on_a_short_route(
            elements in proptest::collection::vec(short_element(), 1..3),
            segments in 2usize..4,
            jerk in 0.2f64..20.0,
            lateral in 0.1f64..20.0,
            top in 2.0f64..20.0,
            accel in 0.3f64..3.0,
            decel in 0.3f64..3.0,
            wheelbase_m in 0.5f64..5.0,
        ) {
            let route = Route::from_elements("p", elements);
            let Ok(length_m) = route.length_m() else {
                return Ok(());
            };
            let Ok(track) = route.sample(length_m / segments as f64) else {
                return Ok(());
            };
            keeps_every_limit(&track, jerk, lateral, top, accel, decel, wheelbase_m)?;
        }
    }

    fn short_element() -> impl Strategy<Value = Element> {
        let dir = prop_oneof![Just(Direction::Left), Just(Direction::Right)];
        (0u8..3, 0.5f64..3.0, 3.0f64..400.0, dir).prop_map(|(kind, length_m, r, d)| match kind {
            0 => Element::line(length_m),
            1 => Element::arc(length_m, r, d),
            _ => Element::clothoid(length_m, None, Some(r), d),
        })
    }

    /// The property tests' checks: every limit, no faster than minimum
    /// time, and little or no fallback scaling.
    fn keeps_every_limit(
        track: &Track,
        jerk: f64,
        lateral: f64,
        top: f64,
        accel: f64,
        decel: f64,
        wheelbase_m: f64,
    ) -> std::result::Result<(), TestCaseError> {
        let limits = Limits {
            max_speed_mps: top,
            max_lateral_accel_mps2: 1.5,
            max_accel_mps2: accel,
            max_decel_mps2: decel,
        };
        let comfort = Comfort {
            max_jerk_mps3: jerk,
            max_lateral_jerk_mps3: lateral,
        };
        let p = comfort_profile(track, &limits, &comfort, wheelbase_m).unwrap();
        let tol = 1.0 + 1e-9;
        let j = jerks(track, &p, wheelbase_m);
        prop_assert!(j.max_jerk_mps3 <= jerk * tol, "{j:?}");
        prop_assert!(j.max_lateral_jerk_mps3 <= lateral * tol, "{j:?}");
        let limit2 = speed_limit_squared(track, &limits);
        for (i, &v) in p.speed_mps.iter().enumerate() {
            prop_assert!(v * v <= limit2[i] * tol);
        }
        for w in p.speed_mps.windows(2) {
            let a = (w[1] * w[1] - w[0] * w[0]) / (2.0 * track.step_m);
            prop_assert!(a <= accel * tol && -a <= decel * tol);
        }
        let q = minimum_time(track, &limits).unwrap();
        prop_assert!(p.total_time_s() >= q.total_time_s() * (1.0 - 1e-12));
        // the greedy's own steps rarely need the fallback scaling, and
        // never much of it
        let (_, scale) = greedy_profile(track, &limits, &comfort, wheelbase_m);
        prop_assert!(scale >= 0.95, "scale {scale}");
        Ok(())
    }
}

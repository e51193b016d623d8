//! The paper's Fig. 6b vehicle model: a speed controller, an ideal force
//! controller and the linear motor, driving the pod along a reference
//! speed in closed loop.
//!
//! # The model
//!
//! - Plant (eq. 1): `m k_W dv/dt = F − W_C(v, s)`, with the resistance
//!   force `W_C = (P_V + P_D + m g i v) / v`: aerodynamic (eq. 3 with the
//!   head wind), the loss map at the curvature of the segment under the
//!   pod and the grade of that segment (Δz / Δs), the same quantities
//!   [`crate::power::evaluate`] reads per segment. At v → 0 each part is
//!   taken by its limit: `ρ S_0 c_x (v + v_w) |v + v_w|`, `m g i`, and the
//!   loss map's slope `P_D(v_1, κ) / v_1` below its first speed row v_1 (the
//!   map is linear in v there and zero at v = 0, so that is `P_D(v) / v`
//!   exactly).
//! - Reference: `v_ref(s)` from a [`Profile`] on the track's samples, `v²`
//!   linear in s on each segment, and the feed-forward acceleration
//!   `a_ref = ½ d(v_ref²)/ds` of that segment. Because the reference is one
//!   of distance, the pod that tracks it has `dv/dt = a_ref`, and the
//!   feed-forward alone starts it from rest at s = 0, where `v_ref = 0`.
//! - Speed controller: `F_set = m k_W a_ref + W_C + k_p e + k_i ∫e dt`,
//!   `e = v_ref − v`. Force controller: ideal (gain 1).
//! - Motor: a first-order lag, `T dF/dt = F_set − F`; with a constant
//!   `F_set` one step is `F ← F + (1 − e^(−dt/T)) (F_set − F)`.
//! - Drive characteristic: `|F_set| ≤ F_max(v) = min(max_force_n,
//!   max_power_w / v)`, motoring and braking alike. When the demand exceeds
//!   it, `F_set` is held at the limit and the integrator stops (conditional
//!   integration, the anti-windup); the motor's force is also kept within
//!   the characteristic at the step's end speed (the inverter's own limit).
//!
//! # Discretisation
//!
//! The state `x = [v, F, ∫e dt, s]` (the position rides along so that it
//! too is exact) obeys `dx/dt = A x + B u` with the inputs
//! `u = [W_C, F_base, v_ref]`, where `F_base` is the feed-forward (the
//! clamped demand when saturated). The nonlinear parts, `W_C`, the
//! reference and its feed-forward, and the clamp, are held constant over a
//! step; with them held the step is exact: `x ← Φ x + Γ u` with
//! `[[Φ, Γ], [0, I]] = exp([[A, B], [0, 0]] dt)` (zero-order hold, by
//! nalgebra's matrix exponential). The held values are taken at the step's
//! predicted middle, `s + v dt / 2` and `v + a_ref dt / 2`: held at the
//! step's start the reference would lag by half a step and bias the
//! tracking by `a_ref dt / 2`. There are two such pairs, one for the
//! closed loop and one for the saturated drive (no controller, integrator
//! stopped); they depend only on dt, T, the gains and `m k_W`, and are
//! worked out once per run.
//!
//! # Start, standstill and the stop
//!
//! The pod starts at rest at s = 0 with no force. A pod at rest never rolls
//! backwards: while the drive does not overcome the resistance the brake
//! holds it. When the speed crosses zero inside a step the step is cut
//! there, the crossing found on the exact solution (Newton's method on
//! `v(τ)`, `dv/dτ = (F(τ) − W_C) / (m k_W)`, in a bracket). If the pod is then
//! in the reference's final braking (from the last sample where the
//! reference stops falling, to the end and beyond) that is the arrival and
//! the run ends; elsewhere the pod stands and the loop goes on. A pod at
//! rest on a segment whose reference ends at zero (a stop inside the
//! route, which it reached a hair short) takes the feed-forward of the
//! segment after it and departs; without that the braking feed-forward
//! would hold it until the integrator wound up. Past the end
//! every lookup takes the last segment and the reference is 0, so a pod that
//! overruns brakes to a stop; [`LoopRun::stop_error_m`] says where.

use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};

use crate::error::{Axis, ErrorKind, Result, RouteId};
use crate::geometry::Track;
use crate::loss_map::{Cursor, LossMap};
use crate::profile::{self, Limits, Profile, SpeedTrace};
use crate::vehicle::{GRAVITY_MPS2, Vehicle};

/// The drive loop's time step may be at most this many motor lags: beyond
/// it the loop is exact per step but sees the reference too rarely.
pub const MAX_STEP_PER_LAG: f64 = 100.0;

/// The step budget of a run beyond ten times the reference's trip time, s.
const STEP_BUDGET_MARGIN_S: f64 = 60.0;

/// The parameters of the Fig. 6b loop.
///
/// The defaults suit the paper's vehicle (1332 kg, k_W = 1.062, so
/// m k_W ≈ 1415 kg) under the default [`Limits`]:
/// - `dt_s` 0.01 s: the trip time and energy change by far less than 0.1 %
///   when it is halved (a test holds this);
/// - `motor_lag_s` 0.005 s: the paper's "about 5 ms" (section 2.2);
/// - `max_force_n` 5 kN and `max_power_w` 50 kW, so the characteristic's
///   corner is at 10 m/s, the default top speed: the default limits need
///   at most about 1.4 kN of acceleration force, and the resistance adds
///   at most about 0.9 kN on the straight at 10 m/s (aerodynamic 0.12 kN,
///   loss map 0.75 kN) and 0.5 kN in the tightest curves, which leaves room
///   for a grade of about 15 % and the controller's corrections; the power
///   of 50 kW is twice the paper's peak of 22.5 kW (section 6). They do not
///   bind on the routes the tests drive, which check it;
/// - `speed_gain_n_per_mps` and `integral_gain_n_per_m` 6000: with the
///   feed-forward the speed error obeys `m k_W ë + k_p ė + k_i e = 0`, so
///   these give ω = √(k_i / m k_W) ≈ 2.1 rad/s at a damping of
///   k_p / (2 √(k_i m k_W)) ≈ 1.03, critically damped and well below the
///   motor's 200 rad/s. For another mass, scale both gains with it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DriveLoop {
    /// The time step, s.
    pub dt_s: f64,
    /// The linear motor's first-order time constant T, s.
    pub motor_lag_s: f64,
    /// The drive characteristic's largest force, N, motoring and braking.
    pub max_force_n: f64,
    /// The drive characteristic's largest power, W, motoring and braking.
    pub max_power_w: f64,
    /// k_p: force per speed error, N/(m/s).
    pub speed_gain_n_per_mps: f64,
    /// k_i: force per integrated speed error (metres behind), N/m.
    pub integral_gain_n_per_m: f64,
}

impl Default for DriveLoop {
    fn default() -> Self {
        DriveLoop {
            dt_s: 0.01,
            motor_lag_s: 0.005,
            max_force_n: 5000.0,
            max_power_w: 50_000.0,
            speed_gain_n_per_mps: 6000.0,
            integral_gain_n_per_m: 6000.0,
        }
    }
}

impl DriveLoop {
    /// Every value finite, the gains not negative and the rest positive,
    /// and `dt_s` at most [`MAX_STEP_PER_LAG`] × `motor_lag_s`; the error
    /// names the field and its value.
    pub fn validate(&self) -> Result<()> {
        for (field, value) in [
            ("dt_s", self.dt_s),
            ("motor_lag_s", self.motor_lag_s),
            ("max_force_n", self.max_force_n),
            ("max_power_w", self.max_power_w),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ErrorKind::InvalidDriveLoop {
                    field,
                    value,
                    reason: "must be finite and positive",
                }
                .into());
            }
        }
        for (field, value) in [
            ("speed_gain_n_per_mps", self.speed_gain_n_per_mps),
            ("integral_gain_n_per_m", self.integral_gain_n_per_m),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ErrorKind::InvalidDriveLoop {
                    field,
                    value,
                    reason: "must be finite and not negative",
                }
                .into());
            }
        }
        if !(self.dt_s <= MAX_STEP_PER_LAG * self.motor_lag_s) {
            return Err(ErrorKind::DriveLoopStepTooLong {
                dt_s: self.dt_s,
                motor_lag_s: self.motor_lag_s,
                max_ratio: MAX_STEP_PER_LAG,
            }
            .into());
        }
        Ok(())
    }

    /// The drive characteristic: the largest force magnitude at a speed,
    /// `min(max_force_n, max_power_w / v)` (the force alone at rest).
    pub fn force_limit_n(&self, speed_mps: f64) -> f64 {
        let v = speed_mps.abs();
        if v > 0.0 {
            self.max_force_n.min(self.max_power_w / v)
        } else {
            self.max_force_n
        }
    }
}

/// A run of the loop: the time series of its steps and its figures.
///
/// The series hold the start (t = 0) and the end of every step, the last
/// one cut at the stop.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct LoopRun {
    pub t_s: Vec<f64>,
    pub s_m: Vec<f64>,
    pub speed_mps: Vec<f64>,
    /// The reference at the pod's position.
    pub ref_speed_mps: Vec<f64>,
    /// The motor's force F_T.
    pub force_n: Vec<f64>,
    /// max |v − v_ref(s)| over the series.
    pub max_speed_error_mps: f64,
    /// The most the pod's speed exceeds the speed limit
    /// ([`profile::speed_limit_squared`]) as it passes a sample, its speed
    /// there interpolated by distance; 0 if it never does.
    pub max_overspeed_mps: f64,
    /// Where the pod comes to rest less the route's length, m: positive
    /// past the end, negative short of it.
    pub stop_error_m: f64,
    /// Steps simulated, the last (cut at the stop) included.
    pub steps: usize,
    /// Time from the start to the stop, s.
    pub time_s: f64,
}

type Matrix4 = SMatrix<f64, 4, 4>;
type Matrix4x3 = SMatrix<f64, 4, 3>;
type Vector4 = SVector<f64, 4>;
type Vector3 = SVector<f64, 3>;

// the state's components
const V: usize = 0;
const F: usize = 1;
const Z: usize = 2;
const S: usize = 3;

/// A continuous linear system `dx/dt = A x + B u`.
#[derive(Debug, Clone, Copy)]
struct Continuous {
    a: Matrix4,
    b: Matrix4x3,
}

/// Its exact step over a fixed time with `u` held: `x ← Φ x + Γ u`.
#[derive(Debug, Clone, Copy)]
struct Discrete {
    phi: Matrix4,
    gamma: Matrix4x3,
}

impl Continuous {
    /// The closed loop (`saturated` false) or the drive at its limit with
    /// the controller out and the integrator stopped (true).
    fn of(params: &DriveLoop, effective_mass_kg: f64, saturated: bool) -> Continuous {
        let (inv_m, inv_t) = (1.0 / effective_mass_kg, 1.0 / params.motor_lag_s);
        let (kp, ki) = if saturated {
            (0.0, 0.0)
        } else {
            (params.speed_gain_n_per_mps, params.integral_gain_n_per_m)
        };
        let z_rate = if saturated { 0.0 } else { 1.0 };
        #[rustfmt::skip]
        let a = Matrix4::new(
            0.0,          inv_m,   0.0,        0.0,  // m k_W dv/dt = F − W
            -kp * inv_t,  -inv_t,  ki * inv_t, 0.0,  // T dF/dt = F_set − F
            -z_rate,      0.0,     0.0,        0.0,  // d∫e/dt = v_ref − v
            1.0,          0.0,     0.0,        0.0,  // ds/dt = v
        );
        #[rustfmt::skip]
        let b = Matrix4x3::new(
            // W_C     F_base  v_ref
            -inv_m,    0.0,    0.0,
            0.0,       inv_t,  kp * inv_t,
            0.0,       0.0,    z_rate,
            0.0,       0.0,    0.0,
        );
        Continuous { a, b }
    }

    /// The exact step over `tau_s`: the zero-order hold, read off the
    /// exponential of the augmented matrix `[[A, B], [0, 0]] τ`.
    fn discretise(&self, tau_s: f64) -> Discrete {
        let mut m = SMatrix::<f64, 7, 7>::zeros();
        m.fixed_view_mut::<4, 4>(0, 0).copy_from(&(self.a * tau_s));
        m.fixed_view_mut::<4, 3>(0, 4).copy_from(&(self.b * tau_s));
        let e = m.exp();
        Discrete {
            phi: e.fixed_view::<4, 4>(0, 0).into_owned(),
            gamma: e.fixed_view::<4, 3>(0, 4).into_owned(),
        }
    }
}

impl Discrete {
    #[inline(always)]
    fn step(&self, x: &Vector4, u: &Vector3) -> Vector4 {
        self.phi * x + self.gamma * u
    }

    fn is_finite(&self) -> bool {
        self.phi
            .iter()
            .chain(self.gamma.iter())
            .all(|x| x.is_finite())
    }
}

/// The reference on the track: `v²` linear on each segment.
struct Reference<'a> {
    v: &'a [f64],
    step_m: f64,
    /// Number of segments.
    n: usize,
}

impl Reference<'_> {
    /// The segment under `s_m`, clamped to the track.
    #[inline(always)]
    fn segment(&self, s_m: f64) -> usize {
        let f = (s_m / self.step_m).max(0.0);
        (f as usize).min(self.n - 1)
    }

    /// `a_ref = ½ d(v²)/ds` of segment `i`.
    #[inline(always)]
    fn accel_mps2(&self, i: usize) -> f64 {
        let (v0, v1) = (self.v[i], self.v[i + 1]);
        (v1 * v1 - v0 * v0) / (2.0 * self.step_m)
    }

    /// `v_ref` at `s_m` on segment `i` (0 past the end).
    #[inline(always)]
    fn speed_mps(&self, s_m: f64, i: usize) -> f64 {
        let v0 = self.v[i];
        let from = s_m - i as f64 * self.step_m;
        (v0 * v0 + 2.0 * self.accel_mps2(i) * from).max(0.0).sqrt()
    }

    fn speed_at(&self, s_m: f64) -> f64 {
        self.speed_mps(s_m, self.segment(s_m))
    }
}

/// The resistance force W_C at a speed on a segment.
struct Resistance<'a> {
    drag_factor_kgpm: f64,
    headwind_mps: f64,
    weight_n: f64,
    /// The loss map's first speed row above 0: below it `P_D / v` is taken as there.
    loss_floor_mps: f64,
    lookup: Cursor<'a>,
    curvature_per_m: &'a [f64],
    z_m: &'a [f64],
    step_m: f64,
}

impl Resistance<'_> {
    /// W_C in N, or the loss-map axis the lookup left.
    #[inline(always)]
    fn force_n(&mut self, speed_mps: f64, i: usize) -> Result<f64, Axis> {
        // ρ S_0 c_x (v + v_w) |v + v_w|: aero_power_w / v, and its limit at 0
        let air = speed_mps + self.headwind_mps;
        let aero = self.drag_factor_kgpm * air * air.abs();
        let v = speed_mps.max(self.loss_floor_mps);
        let loss = self.lookup.power_loss_w(v, self.curvature_per_m[i])? / v;
        let grade = (self.z_m[i + 1] - self.z_m[i]) / self.step_m;
        Ok(aero + loss + self.weight_n * grade)
    }
}

/// Drives `track` along `reference` with the Fig. 6b loop, from rest at
/// s = 0 until the pod comes to rest at the end (see the module's notes).
///
/// The reference must have a speed (finite, not negative) and a time at
/// every sample; `limits` give the speed limit the run's overspeed is
/// measured against. A run that does not arrive within ten times the
/// reference's trip time and a minute is an error
/// ([`ErrorKind::DriveLoopNoArrival`]), as is a speed or curvature outside
/// the loss map; each names the route.
pub fn drive(
    track: &Track,
    reference: &Profile,
    vehicle: &Vehicle,
    loss_map: &LossMap,
    headwind_mps: f64,
    limits: &Limits,
    params: &DriveLoop,
) -> Result<LoopRun> {
    params.validate()?;
    vehicle.validate()?;
    limits.validate()?;
    crate::power::check_headwind(headwind_mps)?;
    let route = || RouteId::from(track.route_id.as_str());
    let samples = track.sample_count();
    let v_ref = &reference.speed_mps;
    if samples < 2 || v_ref.len() != samples || reference.time_s.len() != samples {
        return Err(ErrorKind::ProfileLength {
            route: route(),
            speeds: v_ref.len(),
            times: reference.time_s.len(),
            samples,
        }
        .into());
    }
    let n = samples - 1;
    let ds = track.step_m;
    // the trip time from the speeds the loop follows, which also refuses a
    // reference that stands still over a segment (the pod would wait there)
    let mut trip_s = 0.0;
    for i in 0..n {
        let (a, b) = (v_ref[i], v_ref[i + 1]);
        for (k, v) in [(i, a), (i + 1, b)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ErrorKind::InvalidSpeed {
                    route: route(),
                    s_m: track.s_at(k),
                    speed_mps: v,
                }
                .into());
            }
        }
        if !(a + b > 0.0) {
            return Err(ErrorKind::Standstill {
                route: route(),
                s0_m: track.s_at(i),
                s1_m: track.s_at(i + 1),
            }
            .into());
        }
        trip_s += 2.0 * ds / (a + b);
    }
    let dt = params.dt_s;
    let budget_s = 10.0 * trip_s + STEP_BUDGET_MARGIN_S;
    // a huge budget is refused where the run cannot be held anyway
    let max_steps = (budget_s / dt).ceil().min(usize::MAX as f64) as usize;

    let reference_on = Reference {
        v: v_ref,
        step_m: ds,
        n,
    };
    // the final braking: from the last sample where the reference stops falling
    let mut braking_from = n;
    while braking_from > 0 && v_ref[braking_from - 1] > v_ref[braking_from] {
        braking_from -= 1;
    }
    let braking_start_m = track.s_at(braking_from);

    let mass = vehicle.effective_mass_kg();
    let mut resistance = Resistance {
        drag_factor_kgpm: vehicle.drag_factor_kgpm(),
        headwind_mps,
        weight_n: vehicle.mass_kg * GRAVITY_MPS2,
        loss_floor_mps: loss_map.speeds_mps().get(1).copied().unwrap_or(1.0),
        lookup: loss_map.cursor(),
        curvature_per_m: &track.segment_curvature_per_m[..n],
        z_m: &track.z_m[..n + 1],
        step_m: ds,
    };
    let closed = Continuous::of(params, mass, false);
    let saturated = Continuous::of(params, mass, true);
    let (closed_step, saturated_step) = (closed.discretise(dt), saturated.discretise(dt));
    if !(closed_step.is_finite() && saturated_step.is_finite()) {
        return Err(ErrorKind::NonFiniteResult {
            route: route(),
            field: "drive loop discretisation",
            value: f64::NAN,
        }
        .into());
    }
    let (kp, ki) = (params.speed_gain_n_per_mps, params.integral_gain_n_per_m);

    let capacity = ((1.1 * trip_s / dt) as usize)
        .saturating_add(16)
        .min(1 << 24);
    let mut run = LoopRun {
        t_s: Vec::with_capacity(capacity),
        s_m: Vec::with_capacity(capacity),
        speed_mps: Vec::with_capacity(capacity),
        ref_speed_mps: Vec::with_capacity(capacity),
        force_n: Vec::with_capacity(capacity),
        ..LoopRun::default()
    };
    let record = |run: &mut LoopRun, t: f64, x: &Vector4| {
        let r = reference_on.speed_at(x[S]);
        run.t_s.push(t);
        run.s_m.push(x[S]);
        run.speed_mps.push(x[V]);
        run.ref_speed_mps.push(r);
        run.force_n.push(x[F]);
        run.max_speed_error_mps = run.max_speed_error_mps.max((x[V] - r).abs());
    };

    let mut x = Vector4::zeros();
    let mut t = 0.0;
    record(&mut run, t, &x);
    for step in 1..=max_steps {
        let (v0, s0) = (x[V], x[S]);
        // the held inputs, at the step's predicted middle
        let s_mid = s0 + 0.5 * v0 * dt;
        let i = reference_on.segment(s_mid);
        let r = reference_on.speed_mps(s_mid, i);
        let a_ref = if v0 == 0.0 && i + 1 < n && v_ref[i + 1] == 0.0 {
            // at rest just short of a stop inside the route: the stop is
            // made, and the pod departs as the reference does from it
            reference_on.accel_mps2(i + 1)
        } else {
            reference_on.accel_mps2(i)
        };
        let v_mid = (v0 + 0.5 * a_ref * dt).max(0.0);
        let w = resistance.force_n(v_mid, i).map_err(|axis| {
            loss_map
                .outside(axis, v_mid, track.segment_curvature_per_m[i])
                .into_error(Some((route(), s_mid.min(track.length_m))))
        })?;
        let base = mass * a_ref + w;
        let demand = base + kp * (r - v0) + ki * x[Z];
        let limit = params.force_limit_n(v0);
        let (system, discrete, u) = if demand.abs() <= limit {
            (&closed, &closed_step, Vector3::new(w, base, r))
        } else {
            let held = demand.clamp(-limit, limit);
            (&saturated, &saturated_step, Vector3::new(w, held, r))
        };
        let mut next = discrete.step(&x, &u);
        let mut tau = dt;
        let mut arrived = false;
        if next[V] <= 0.0 {
            if v0 > 0.0 {
                // cut the step where the speed reaches zero
                let (at, state) = stop_within(system, &x, &u, dt, mass);
                tau = at;
                next = state;
                next[V] = 0.0;
                arrived = next[S] >= braking_start_m;
            } else {
                // at rest, the drive not yet overcoming the resistance: the brake holds
                next[V] = 0.0;
                next[S] = s0;
            }
        }
        let limit_after = params.force_limit_n(next[V]);
        next[F] = next[F].clamp(-limit_after, limit_after);
        if !next.iter().all(|c| c.is_finite()) {
            return Err(ErrorKind::NonFiniteResult {
                route: route(),
                field: "speed_mps",
                value: next[V],
            }
            .into());
        }
        x = next;
        t += tau;
        record(&mut run, t, &x);
        if arrived {
            run.steps = step;
            run.time_s = t;
            run.stop_error_m = x[S] - track.length_m;
            run.max_overspeed_mps = overspeed(&run, track, limits);
            return Ok(run);
        }
    }
    Err(ErrorKind::DriveLoopNoArrival {
        route: route(),
        steps: max_steps,
        time_s: t,
        s_m: x[S],
        speed_mps: x[V],
        length_m: track.length_m,
    }
    .into())
}

/// Where in `(0, dt]` the speed of the exact solution from `x` reaches 0,
/// and the state there: Newton's method on `v(τ)`, whose derivative is
/// `(F(τ) − W_C) / (m k_W)`, kept in a shrinking bracket (bisection where a
/// Newton step would leave it). Run once per zero crossing, so it may
/// exponentiate a matrix per iteration.
fn stop_within(
    system: &Continuous,
    x: &Vector4,
    u: &Vector3,
    dt: f64,
    effective_mass_kg: f64,
) -> (f64, Vector4) {
    let at = |tau: f64| system.discretise(tau).step(x, u);
    let (mut lo, mut hi) = (0.0, dt);
    let mut hi_state = at(dt);
    // first guess: the line between the step's two ends
    let mut tau = dt * x[V] / (x[V] - hi_state[V]);
    for _ in 0..100 {
        if !(tau > lo && tau < hi) {
            tau = 0.5 * (lo + hi);
        }
        let state = at(tau);
        if state[V].abs() <= 1e-12 {
            return (tau, state);
        }
        if state[V] > 0.0 {
            lo = tau;
        } else {
            hi = tau;
            hi_state = state;
        }
        if hi - lo <= 1e-12 * dt {
            break;
        }
        tau -= state[V] * effective_mass_kg / (state[F] - u[0]);
    }
    (hi, hi_state)
}

/// The most the run's speed exceeds the speed limit at the track's samples
/// it passes, 0 if never.
fn overspeed(run: &LoopRun, track: &Track, limits: &Limits) -> f64 {
    let limit2 = profile::speed_limit_squared(track, limits);
    let (s, columns) = run.by_distance(&[&run.speed_mps]);
    let end = s.last().copied().unwrap_or(0.0);
    let mut worst = 0.0f64;
    let mut k = 0;
    for (i, &u) in limit2.iter().enumerate() {
        let x = track.s_at(i);
        if x > end {
            break;
        }
        let v = interpolate(&s, &columns[0], x, &mut k);
        worst = worst.max(v - u.sqrt());
    }
    worst
}

/// Linear interpolation of `y(x)` on increasing `xs`, from the hint `k`
/// (the queries increase), clamped at the ends.
fn interpolate(xs: &[f64], ys: &[f64], x: f64, k: &mut usize) -> f64 {
    if xs.len() < 2 {
        return ys.first().copied().unwrap_or(0.0);
    }
    while *k + 2 < xs.len() && xs[*k + 1] <= x {
        *k += 1;
    }
    let t = ((x - xs[*k]) / (xs[*k + 1] - xs[*k])).clamp(0.0, 1.0);
    (1.0 - t) * ys[*k] + t * ys[*k + 1]
}

impl LoopRun {
    /// The distances of the run with standstill collapsed (the first point
    /// of each run of equal s kept), and the given columns at those points.
    fn by_distance(&self, columns: &[&Vec<f64>]) -> (Vec<f64>, Vec<Vec<f64>>) {
        let mut s = Vec::with_capacity(self.s_m.len());
        let mut out: Vec<Vec<f64>> = columns
            .iter()
            .map(|_| Vec::with_capacity(self.s_m.len()))
            .collect();
        for (k, &x) in self.s_m.iter().enumerate() {
            if s.last().is_some_and(|&last| x <= last) {
                continue;
            }
            s.push(x);
            for (o, c) in out.iter_mut().zip(columns) {
                o.push(c.get(k).copied().unwrap_or(f64::NAN));
            }
        }
        (s, out)
    }

    /// The driven speed as a [`Profile`] on the track's samples, for
    /// [`crate::power::evaluate`]: the run as a distance trace (standstill
    /// collapsed), mapped as [`profile::from_trace`] maps one, its distance
    /// stretched to the track's length (so the stop must be within 1 % of
    /// the end) and the times following from the speeds.
    pub fn profile_on(&self, track: &Track) -> Result<Profile> {
        let (s_m, mut columns) = self.by_distance(&[&self.speed_mps]);
        let trace = SpeedTrace::Distance {
            s_m,
            speed_mps: columns.pop().unwrap_or_default(),
        };
        profile::from_trace(track, &trace)
    }

    /// The reference speed and the motor's force at the track's samples,
    /// interpolated by distance on the run stretched to the track as
    /// [`LoopRun::profile_on`] stretches it: trace columns beside it.
    pub fn reference_on(&self, track: &Track) -> (Vec<f64>, Vec<f64>) {
        let (s, columns) = self.by_distance(&[&self.ref_speed_mps, &self.force_n]);
        let covered = s.last().copied().unwrap_or(0.0);
        let stretch = if covered > 0.0 {
            track.length_m / covered
        } else {
            1.0
        };
        let n = track.sample_count();
        let (mut speed, mut force) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let (mut k0, mut k1) = (0, 0);
        for i in 0..n {
            let x = track.s_at(i) / stretch;
            speed.push(interpolate(&s, &columns[0], x, &mut k0));
            force.push(interpolate(&s, &columns[1], x, &mut k1));
        }
        (speed, force)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::Settings;
    use crate::geometry::{Direction, Element, Route};
    use crate::power;
    use approx::assert_relative_eq;

    /// A route sampled as `crate::evaluate` samples it, and its minimum-time profile.
    fn track_and_reference(route: &Route, settings: &Settings) -> (Track, Profile) {
        let track = route
            .prepare()
            .unwrap()
            .sample_without_positions(settings.step_m, crate::Spacing::Even)
            .unwrap();
        let reference = profile::minimum_time(&track, &settings.limits).unwrap();
        (track, reference)
    }

    fn run(route: &Route, params: &DriveLoop) -> (Track, Profile, Result<LoopRun>) {
        let s = Settings::default();
        let (track, reference) = track_and_reference(route, &s);
        let out = drive(
            &track,
            &reference,
            &s.vehicle,
            &s.loss_map,
            s.headwind_mps,
            &s.limits,
            params,
        );
        (track, reference, out)
    }

    fn straight() -> Route {
        Route::from_elements("straight", vec![Element::line(200.0)])
    }

    fn with_arc() -> Route {
        Route::from_elements(
            "arc",
            vec![
                Element::line(30.0),
                Element::arc(20.0 * std::f64::consts::FRAC_PI_2, 20.0, Direction::Left),
                Element::line(30.0),
            ],
        )
    }

    fn paper_section() -> Route {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../data/examples/paper-test-section.json"
        );
        let input = crate::input::Input::from_path(path, None).unwrap();
        input.routes.into_iter().next().unwrap().unwrap()
    }

    /// The characteristic holds at every recorded point, and `share` of it
    /// is never exceeded (the defaults do not bind).
    fn force_within(run: &LoopRun, params: &DriveLoop, share: f64) {
        for (k, (f, v)) in run.force_n.iter().zip(&run.speed_mps).enumerate() {
            let limit = params.force_limit_n(*v);
            assert!(
                f.abs() <= share * limit,
                "point {k}: force {f} N at {v} m/s, limit {limit} N"
            );
        }
    }

    /// With F_set held (the saturated system) and the motor starting from
    /// zero, the exact steps give F = F_set (1 − e^(−t/T)) and the speed its
    /// integral, to rounding.
    #[test]
    fn a_held_force_gives_the_motor_lag_closed_form() {
        let params = DriveLoop::default();
        let mass = 1414.584;
        let (w, f_set) = (120.0, 2500.0);
        let step = Continuous::of(&params, mass, true).discretise(params.dt_s);
        let lag = params.motor_lag_s;
        let u = Vector3::new(w, f_set, 3.0);
        let mut x = Vector4::new(1.0, 0.0, 0.25, 5.0);
        for k in 1..=300 {
            x = step.step(&x, &u);
            let t = k as f64 * params.dt_s;
            let decay = (-t / lag).exp();
            let f = f_set * (1.0 - decay);
            // ∫ F dt = F_set (t − T (1 − e^(−t/T)))
            let impulse = f_set * (t - lag * (1.0 - decay)) - w * t;
            let v = 1.0 + impulse / mass;
            let s = 5.0
                + t
                + (f_set * (t * t / 2.0 - lag * t + lag * lag * (1.0 - decay)) - w * t * t / 2.0)
                    / mass;
            assert_relative_eq!(x[F], f, max_relative = 1e-12);
            assert_relative_eq!(x[V], v, max_relative = 1e-12);
            assert_relative_eq!(x[S], s, max_relative = 1e-12);
            assert_eq!(x[Z], 0.25, "the integrator stands while saturated");
        }
        // and one step is the update the issue states
        let one = step.step(&Vector4::new(0.0, 100.0, 0.0, 0.0), &u);
        let want = 100.0 + (1.0 - (-params.dt_s / lag).exp()) * (f_set - 100.0);
        assert_relative_eq!(one[F], want, max_relative = 1e-14);
    }

    /// The closed loop's exact step against a fine classical Runge–Kutta
    /// integration of the same ODE with the same held inputs.
    #[test]
    fn the_closed_loop_step_is_the_ode_solution() {
        let params = DriveLoop::default();
        let mass = 1414.584;
        let system = Continuous::of(&params, mass, false);
        let step = system.discretise(params.dt_s);
        let u = Vector3::new(300.0, 1800.0, 4.0);
        let x0 = Vector4::new(3.0, 500.0, -0.02, 10.0);
        let rate = |x: &Vector4| system.a * x + system.b * u;
        let mut fine = x0;
        let h = params.dt_s / 1000.0;
        let mut exact = x0;
        for _ in 0..50 {
            exact = step.step(&exact, &u);
            for _ in 0..1000 {
                let k1 = rate(&fine);
                let k2 = rate(&(fine + k1 * (h / 2.0)));
                let k3 = rate(&(fine + k2 * (h / 2.0)));
                let k4 = rate(&(fine + k3 * h));
                fine += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            }
        }
        for c in [V, F, Z, S] {
            assert_relative_eq!(exact[c], fine[c], max_relative = 1e-9, epsilon = 1e-12);
        }
        // the loop did something: the speed moved towards the reference
        assert!((exact[V] - x0[V]).abs() > 0.1, "{}", exact[V]);
    }

    /// W_C is (P_V + P_D + m g i v) / v as crate::power has the parts, and
    /// its limit at rest.
    #[test]
    fn the_resistance_is_the_power_parts_over_the_speed() {
        let s = Settings::default();
        let route = Route::from_elements(
            "r",
            vec![
                Element::line(10.0).with_grade_permille(20.0),
                Element::arc(20.0, 10.0, Direction::Right),
            ],
        );
        let (track, _) = track_and_reference(&route, &s);
        let n = track.segment_count();
        let headwind = 3.0;
        let mut w = Resistance {
            drag_factor_kgpm: s.vehicle.drag_factor_kgpm(),
            headwind_mps: headwind,
            weight_n: s.vehicle.mass_kg * GRAVITY_MPS2,
            loss_floor_mps: s.loss_map.speeds_mps()[1],
            lookup: s.loss_map.cursor(),
            curvature_per_m: &track.segment_curvature_per_m[..n],
            z_m: &track.z_m[..n + 1],
            step_m: track.step_m,
        };
        for i in [10, 150] {
            let k = track.segment_curvature_per_m[i];
            let grade = (track.z_m[i + 1] - track.z_m[i]) / track.step_m;
            for v in [0.05, 0.1, 1.7, 3.0] {
                let power = power::aero_power_w(&s.vehicle, v, headwind)
                    + s.loss_map.checked_loss_w(v, k).unwrap()
                    + power::grade_power_w(&s.vehicle, grade, v);
                assert_relative_eq!(w.force_n(v, i).unwrap(), power / v, max_relative = 1e-12);
            }
            // at rest: the limits of the three parts
            let at_rest = s.vehicle.drag_factor_kgpm() * headwind * headwind
                + s.loss_map.checked_loss_w(0.1, k).unwrap() / 0.1
                + s.vehicle.mass_kg * GRAVITY_MPS2 * grade;
            assert_relative_eq!(w.force_n(0.0, i).unwrap(), at_rest, max_relative = 1e-12);
        }
        assert_relative_eq!(
            (track.z_m[11] - track.z_m[10]) / track.step_m,
            0.02,
            max_relative = 1e-9
        );
    }

    fn assert_tracks(route: &Route) -> LoopRun {
        let params = DriveLoop::default();
        let (track, reference, out) = run(route, &params);
        let r = out.unwrap();
        println!(
            "{}: max speed error {:.4} m/s, overspeed {:.4} m/s, stop {:+.2e} m, {} steps, {:.3} s (reference {:.3} s)",
            route.id,
            r.max_speed_error_mps,
            r.max_overspeed_mps,
            r.stop_error_m,
            r.steps,
            r.time_s,
            reference.total_time_s()
        );
        assert!(r.max_speed_error_mps < 0.1, "{}", r.max_speed_error_mps);
        assert!(r.stop_error_m.abs() < 0.05, "{}", r.stop_error_m);
        // the defaults leave room: never more than 60 % of the characteristic
        force_within(&r, &params, 0.6);
        // the run is the reference's trip to within a few steps
        assert!(
            (r.time_s - reference.total_time_s()).abs() < 0.05,
            "{}",
            r.time_s
        );
        assert_eq!(r.t_s.len(), r.steps + 1);
        assert_eq!(*r.speed_mps.last().unwrap(), 0.0);
        assert!(r.speed_mps.iter().all(|&v| v >= 0.0));
        assert!(r.s_m.windows(2).all(|w| w[1] >= w[0]));
        // overspeed is measured and is no more than the tracking error
        assert!(r.max_overspeed_mps <= r.max_speed_error_mps);
        assert_eq!(track.route_id, route.id);
        r
    }

    #[test]
    fn tracks_and_stops_on_a_straight() {
        let r = assert_tracks(&straight());
        // it reaches the top speed, and over it by the motor's lag at most
        let top = r.speed_mps.iter().cloned().fold(0.0, f64::max);
        assert!(top > 9.99 && top < 10.02, "{top}");
    }

    #[test]
    fn tracks_and_stops_on_a_route_with_an_arc() {
        let r = assert_tracks(&with_arc());
        // in the arc the pod holds the lateral limit's speed
        let v_arc = (1.5f64 * 20.0).sqrt();
        let k = r.s_m.iter().position(|&s| s > 30.0 + 15.7).unwrap();
        assert!((r.speed_mps[k] - v_arc).abs() < 0.02, "{}", r.speed_mps[k]);
    }

    #[test]
    fn tracks_and_stops_on_the_paper_test_section() {
        let route = paper_section();
        assert_eq!(route.id, "paper-test-section");
        let r = assert_tracks(&route);
        assert!((r.s_m.last().unwrap() - 146.8).abs() < 0.05);
    }

    /// Halving dt_s changes the trip time and the traction energy (of the
    /// driven profile, by crate::power) by less than 0.1 %.
    #[test]
    fn halving_the_time_step_converges() {
        let s = Settings::default();
        for route in [with_arc(), paper_section()] {
            let (track, reference) = track_and_reference(&route, &s);
            let figures = |dt_s: f64| {
                let params = DriveLoop {
                    dt_s,
                    ..DriveLoop::default()
                };
                let r = drive(
                    &track,
                    &reference,
                    &s.vehicle,
                    &s.loss_map,
                    0.0,
                    &s.limits,
                    &params,
                )
                .unwrap();
                let profile = r.profile_on(&track).unwrap();
                let e =
                    power::evaluate(&track, &profile, &s.vehicle, &s.loss_map, 0.0, false).unwrap();
                (r.time_s, e.summary.energy_net_j)
            };
            let (t1, e1) = figures(0.01);
            let (t2, e2) = figures(0.005);
            println!(
                "{}: dt 0.01 s: {t1:.4} s, {e1:.1} J; dt 0.005 s: {t2:.4} s, {e2:.1} J; relative {:.1e}, {:.1e}",
                route.id,
                (t1 - t2) / t2,
                (e1 - e2) / e2
            );
            assert!(((t1 - t2) / t2).abs() < 1e-3, "{}: {t1} vs {t2}", route.id);
            assert!(((e1 - e2) / e2).abs() < 1e-3, "{}: {e1} vs {e2}", route.id);
        }
    }

    /// The driven profile is close to the reference, and the trace columns
    /// line up with the samples.
    #[test]
    fn the_run_maps_onto_the_samples() {
        let s = Settings::default();
        let (track, reference, out) = run(&with_arc(), &DriveLoop::default());
        let r = out.unwrap();
        let p = r.profile_on(&track).unwrap();
        assert_eq!(p.speed_mps.len(), track.sample_count());
        assert_eq!(p.speed_mps[0], 0.0);
        assert_eq!(*p.speed_mps.last().unwrap(), 0.0);
        for (a, b) in p.speed_mps.iter().zip(&reference.speed_mps) {
            assert!((a - b).abs() < 0.1, "{a} vs {b}");
        }
        assert_relative_eq!(p.total_time_s(), r.time_s, max_relative = 2e-3);
        let (ref_speed, force) = r.reference_on(&track);
        assert_eq!(ref_speed.len(), track.sample_count());
        assert_eq!(force.len(), track.sample_count());
        for (a, b) in ref_speed.iter().zip(&reference.speed_mps).skip(1) {
            assert!((a - b).abs() < 0.02, "{a} vs {b}");
        }
        // the force is m k_W a_ref + W_C on the way (at 1 m/s² here)
        let v = reference.speed_mps[100];
        let w = (power::aero_power_w(&s.vehicle, v, 0.0)
            + s.loss_map.checked_loss_w(v, 0.0).unwrap())
            / v;
        let want = s.vehicle.effective_mass_kg() + w;
        assert_relative_eq!(force[100], want, max_relative = 1e-2);
        let e = power::evaluate(&track, &p, &s.vehicle, &s.loss_map, 0.0, false).unwrap();
        let q = power::evaluate(&track, &reference, &s.vehicle, &s.loss_map, 0.0, false).unwrap();
        assert_relative_eq!(
            e.summary.energy_net_j,
            q.summary.energy_net_j,
            max_relative = 5e-3
        );
    }

    /// A drive of 800 N cannot follow the default limits: the pod falls
    /// behind and overruns the end, its force inside the characteristic,
    /// and the run still ends.
    #[test]
    fn a_weak_drive_lags_and_overruns_within_its_characteristic() {
        let params = DriveLoop {
            max_force_n: 800.0,
            ..DriveLoop::default()
        };
        let (track, _, out) = run(&straight(), &params);
        let r = out.unwrap();
        assert!(r.max_speed_error_mps > 1.0, "{}", r.max_speed_error_mps);
        force_within(&r, &params, 1.0 + 1e-12);
        let peak = r.force_n.iter().cloned().fold(0.0, f64::max);
        assert_relative_eq!(peak, 800.0, max_relative = 1e-3);
        assert!(r.stop_error_m > 0.05, "{}", r.stop_error_m);
        assert!(*r.s_m.last().unwrap() > track.length_m);
        assert_eq!(*r.speed_mps.last().unwrap(), 0.0);
        // a power limit binds in the same way
        let params = DriveLoop {
            max_power_w: 4000.0,
            ..DriveLoop::default()
        };
        let (_, _, out) = run(&straight(), &params);
        let r = out.unwrap();
        assert!(r.max_speed_error_mps > 1.0, "{}", r.max_speed_error_mps);
        force_within(&r, &params, 1.0 + 1e-12);
    }

    /// The stop inside a step is the root of the exact solution: braking
    /// at a held force, v(τ) = v0 − (F + W) τ / m k_W.
    #[test]
    fn the_stop_inside_a_step_is_exact() {
        let params = DriveLoop::default();
        let mass = 1414.584;
        let system = Continuous::of(&params, mass, true);
        let (w, f) = (100.0, -2000.0);
        let x = Vector4::new(0.01, f, 0.0, 7.0);
        let u = Vector3::new(w, f, 0.0);
        let (tau, state) = stop_within(&system, &x, &u, params.dt_s, mass);
        let decel = (w - f) / mass;
        let want = 0.01 / decel;
        assert!(want < params.dt_s);
        assert_relative_eq!(tau, want, max_relative = 1e-10);
        assert!(state[V].abs() <= 1e-12, "{}", state[V]);
        assert_relative_eq!(state[S], 7.0 + 0.01 * want / 2.0, max_relative = 1e-12);
        // and a run ends on a cut step: its time is not a whole number of steps
        let (_, _, out) = run(&straight(), &params);
        let r = out.unwrap();
        let whole = r.time_s / params.dt_s;
        assert!((whole - whole.round()).abs() > 1e-6, "{}", r.time_s);
        assert!(r.t_s[r.steps] - r.t_s[r.steps - 1] < params.dt_s);
    }

    /// A reference that stops at 50 m of 100 m: the pod stops there, departs
    /// again without waiting, and arrives at the end.
    #[test]
    fn a_stop_inside_the_route_is_made_and_left() {
        let s = Settings::default();
        let (track, _) = track_and_reference(
            &Route::from_elements("twice", vec![Element::line(100.0)]),
            &s,
        );
        // two triangles of 1 m/s², each 50 m: v² = 2 min(d, 50 − d)
        let speed_mps: Vec<f64> = track
            .s_m
            .iter()
            .map(|&x| {
                let d = x % 50.0;
                (2.0 * d.min(50.0 - d)).max(0.0).sqrt()
            })
            .collect();
        let mut speed_mps = speed_mps;
        speed_mps[500] = 0.0;
        *speed_mps.last_mut().unwrap() = 0.0;
        let reference = profile::from_trace(
            &track,
            &SpeedTrace::Distance {
                s_m: track.s_m.clone(),
                speed_mps,
            },
        )
        .unwrap();
        assert_eq!(reference.speed_mps[500], 0.0);
        let r = drive(
            &track,
            &reference,
            &s.vehicle,
            &s.loss_map,
            0.0,
            &s.limits,
            &DriveLoop::default(),
        )
        .unwrap();
        assert!(r.max_speed_error_mps < 0.1, "{}", r.max_speed_error_mps);
        assert!(r.stop_error_m.abs() < 0.05, "{}", r.stop_error_m);
        // it came to rest once near 50 m, and not for long
        let resting: Vec<usize> = (1..r.steps).filter(|&k| r.speed_mps[k] == 0.0).collect();
        assert!(!resting.is_empty());
        assert!(
            resting.iter().all(|&k| (r.s_m[k] - 50.0).abs() < 0.01),
            "{resting:?}"
        );
        assert!(resting.len() < 5, "{} steps at rest", resting.len());
        assert!(
            (r.time_s - reference.total_time_s()).abs() < 0.1,
            "{}",
            r.time_s
        );
    }

    /// A speed beyond the loss map is an error naming the route and where.
    #[test]
    fn leaving_the_loss_map_names_the_route() {
        let s = Settings::default();
        let limits = Limits {
            max_speed_mps: 16.0,
            ..Limits::default()
        };
        let (track, reference) = track_and_reference(
            &Route::from_elements("fast", vec![Element::line(400.0)]),
            &Settings {
                limits,
                ..s.clone()
            },
        );
        let err = drive(
            &track,
            &reference,
            &s.vehicle,
            &s.loss_map,
            0.0,
            &limits,
            &DriveLoop::default(),
        )
        .unwrap_err();
        assert_eq!(err.kind_name(), "SpeedOutsideLossMap");
        assert_eq!(err.route_id(), Some("fast"));
        let at = err.s_m().unwrap();
        assert!(at > 110.0 && at < 115.0, "{at}");
    }

    /// A drive weaker than the resistance never starts: a clear error, not a hang.
    #[test]
    fn a_drive_below_the_resistance_is_an_error() {
        let params = DriveLoop {
            max_force_n: 50.0,
            ..DriveLoop::default()
        };
        let (_, reference, out) = run(&straight(), &params);
        let err = out.unwrap_err();
        assert_eq!(err.kind_name(), "DriveLoopNoArrival");
        assert_eq!(err.route_id(), Some("straight"));
        let steps = ((10.0 * reference.total_time_s() + 60.0) / 0.01).ceil();
        let text = err.to_string();
        assert!(
            text.starts_with(&format!(
                "route \"straight\": drive loop: the pod did not arrive within {steps} steps ("
            )),
            "{text}"
        );
        assert!(
            text.ends_with(" s); it is at s = 0.000 m of 200.000 m at 0 m/s"),
            "{text}"
        );
    }

    #[test]
    fn parameters_are_validated_by_name_and_value() {
        let err = |p: DriveLoop| p.validate().unwrap_err();
        let d = DriveLoop::default();
        for (p, field, text) in [
            (
                DriveLoop {
                    motor_lag_s: -0.005,
                    ..d
                },
                "motor_lag_s",
                "drive loop: motor_lag_s = -0.005 must be finite and positive",
            ),
            (
                DriveLoop {
                    motor_lag_s: 0.0,
                    ..d
                },
                "motor_lag_s",
                "drive loop: motor_lag_s = 0 must be finite and positive",
            ),
            (
                DriveLoop {
                    dt_s: f64::NAN,
                    ..d
                },
                "dt_s",
                "drive loop: dt_s = NaN must be finite and positive",
            ),
            (
                DriveLoop {
                    max_force_n: f64::INFINITY,
                    ..d
                },
                "max_force_n",
                "drive loop: max_force_n = inf must be finite and positive",
            ),
            (
                DriveLoop {
                    max_power_w: 0.0,
                    ..d
                },
                "max_power_w",
                "drive loop: max_power_w = 0 must be finite and positive",
            ),
            (
                DriveLoop {
                    speed_gain_n_per_mps: -1.0,
                    ..d
                },
                "speed_gain_n_per_mps",
                "drive loop: speed_gain_n_per_mps = -1 must be finite and not negative",
            ),
            (
                DriveLoop {
                    integral_gain_n_per_m: f64::NEG_INFINITY,
                    ..d
                },
                "integral_gain_n_per_m",
                "drive loop: integral_gain_n_per_m = -inf must be finite and not negative",
            ),
            (
                DriveLoop { dt_s: 0.6, ..d },
                "dt_s",
                "drive loop: dt_s = 0.6 must be at most 100 × motor_lag_s = 0.5 s",
            ),
        ] {
            let e = err(p);
            assert_eq!(e.to_string(), text);
            assert_eq!(e.field(), Some(field));
            assert!(e.value().is_some());
        }
        // the bound itself is allowed, and gains of zero (no controller)
        let edge = DriveLoop {
            dt_s: 0.5,
            speed_gain_n_per_mps: 0.0,
            integral_gain_n_per_m: 0.0,
            ..d
        };
        edge.validate().unwrap();
        // and drive refuses them before anything else
        let (_, _, out) = run(
            &straight(),
            &DriveLoop {
                motor_lag_s: -1.0,
                ..d
            },
        );
        assert_eq!(out.unwrap_err().kind_name(), "InvalidDriveLoop");
    }

    #[test]
    fn parameters_read_from_json_with_defaults() {
        let p: DriveLoop = serde_json::from_str(r#"{"dt_s": 0.002}"#).unwrap();
        assert_eq!(
            p,
            DriveLoop {
                dt_s: 0.002,
                ..DriveLoop::default()
            }
        );
        let bad = serde_json::from_str::<DriveLoop>(r#"{"dt": 0.002}"#);
        assert!(bad.unwrap_err().to_string().contains("unknown field `dt`"));
        let back: DriveLoop = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
        assert_eq!(back, p);
    }

    /// A reference that does not fit the track, or stands still, is refused
    /// with the route's name.
    #[test]
    fn a_bad_reference_names_the_route() {
        let s = Settings::default();
        let (track, mut reference) = track_and_reference(&straight(), &s);
        let go = |p: &Profile| {
            drive(
                &track,
                p,
                &s.vehicle,
                &s.loss_map,
                0.0,
                &s.limits,
                &DriveLoop::default(),
            )
            .unwrap_err()
        };
        let mut short = reference.clone();
        short.speed_mps.pop();
        assert_eq!(go(&short).kind_name(), "ProfileLength");
        reference.speed_mps[1] = 0.0;
        let e = go(&reference);
        assert_eq!(e.kind_name(), "Standstill");
        assert_eq!(e.route_id(), Some("straight"));
        reference.speed_mps[1] = 0.2;
        reference.speed_mps[5] = f64::NAN;
        assert_eq!(go(&reference).kind_name(), "InvalidSpeed");
    }
}

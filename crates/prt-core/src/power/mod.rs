//! The traction power P_T = P_K + P_V + P_D (eq. 5–8) along a driven track,
//! its energies, and the same breakdown for one vehicle state.
//!
//! Per segment between samples i and i + 1, with mean speed
//! `vm = (v[i] + v[i+1]) / 2` and duration dt:
//! - kinetic P_K = ΔE / dt with E = m k_W v² / 2 + J_Y ω² / 2 (eq. 6 integrated,
//!   so exact in energy), where the yaw rate ω = v · (θ(s + w/2) − θ(s − w/2)) / w
//!   is the body's heading change across its wheelbase w (the window clipped
//!   to the route). A jump in curvature between a line and an arc therefore
//!   gives a finite yaw power that converges as the step shrinks;
//! - aerodynamic P_V = ρ S_0 c_x (vm + v_w) |vm + v_w| vm (eq. 3 and 7, no
//!   factor 1/2), v_w the head wind;
//! - additional P_D = map(vm, κ at the segment's middle) + m g i vm (eq. 8),
//!   with the segment's grade i = Δz / Δs, so the grade energy is exactly
//!   m g Δz.

use serde::Serialize;

use crate::arith::fmax;
use crate::error::{Axis, Error, ErrorKind, Result, RouteId};
use crate::geometry::Track;
use crate::loss_map::LossMap;
use crate::profile::Profile;
use crate::vehicle::{GRAVITY_MPS2, Vehicle};

mod segments;

pub(crate) use segments::BLOCK;
use segments::{Block, Constants, Driven, Given, Squared};

/// The four parts of the traction power and their sum, W.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct PowerBreakdown {
    /// P_K: translational and yaw kinetic energy rate (eq. 6).
    pub power_kinetic_w: f64,
    /// P_V: aerodynamic resistance (eq. 7).
    pub power_aero_w: f64,
    /// The loss-map part of P_D (eq. 8, F_R v).
    pub power_loss_w: f64,
    /// The grade part of P_D (eq. 8, m g i v).
    pub power_grade_w: f64,
    /// P_T, the sum of the four.
    pub power_traction_w: f64,
}

/// W_V v: ρ S_0 c_x (v + v_w) |v + v_w| v (eq. 3 and 7), v_w a head wind.
pub fn aero_power_w(vehicle: &Vehicle, speed_mps: f64, headwind_mps: f64) -> f64 {
    let air = speed_mps + headwind_mps;
    vehicle.drag_factor_kgpm() * air * air.abs() * speed_mps
}

/// A head wind must be finite; the error names the field and the value.
pub(crate) fn check_headwind(headwind_mps: f64) -> Result<()> {
    if headwind_mps.is_finite() {
        Ok(())
    } else {
        Err(ErrorKind::InvalidParameter {
            field: "headwind_mps",
            value: headwind_mps,
        }
        .into())
    }
}

/// m g i v: the grade part of eq. (8).
pub fn grade_power_w(vehicle: &Vehicle, grade: f64, speed_mps: f64) -> f64 {
    vehicle.mass_kg * GRAVITY_MPS2 * grade * speed_mps
}

/// One vehicle's state, as a simulator that moves vehicles itself knows it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VehicleState {
    pub speed_mps: f64,
    pub accel_mps2: f64,
    /// Signed curvature of the path under the vehicle, 1/m.
    pub curvature_per_m: f64,
    /// dκ/dt, 1/(m s): the rate at which the curvature under the vehicle changes.
    pub curvature_rate_per_m_s: f64,
    /// Grade dz/ds (0.02 = 20 ‰).
    pub grade: f64,
    pub headwind_mps: f64,
}

/// The largest speed a vehicle state may have, m/s (360 km/h: no PRT
/// vehicle comes near it; a loss map that extrapolates is not asked beyond it).
pub const MAX_STATE_SPEED_MPS: f64 = 100.0;
/// The largest acceleration or deceleration of a vehicle state, m/s² (about 10 g).
pub const MAX_STATE_ACCEL_MPS2: f64 = 100.0;
/// The largest curvature of a vehicle state, 1/m (a radius of 0.1 m; a loss
/// map that does not extrapolate refuses far less).
pub const MAX_STATE_CURVATURE_PER_M: f64 = 10.0;
/// The largest rate of change of a vehicle state's curvature, 1/(m s).
pub const MAX_STATE_CURVATURE_RATE_PER_M_S: f64 = 1000.0;
/// The steepest grade of a vehicle state: 1 (1000 ‰, 45°), as for a route's elements.
pub const MAX_STATE_GRADE: f64 = 1.0;
/// The strongest head or tail wind of a vehicle state, m/s.
pub const MAX_STATE_HEADWIND_MPS: f64 = 100.0;

/// A state's value must be at most `max` in magnitude.
fn plausible(field: &'static str, value: f64, max: f64, unit: &'static str) -> Result<()> {
    if value.abs() <= max {
        Ok(())
    } else {
        Err(ErrorKind::ImplausibleState {
            field,
            value,
            max,
            unit,
        }
        .into())
    }
}

/// The power breakdown of one vehicle state, without a route.
///
/// P_K = m k_W v a + J_Y ω ε with the yaw rate ω = v κ and the yaw
/// acceleration ε = dω/dt = a κ + v dκ/dt (eq. 6 at an instant); the rest as
/// for a route. Every value must be finite and of a plausible magnitude
/// (the `MAX_STATE_*` bounds: a grade of at most 1, 1000 ‰), the speed not
/// negative, and inside the loss map (which is asked first, so a speed or
/// curvature beyond it is named as outside the map); a breakdown that still
/// comes out infinite (a vehicle of absurd numbers) is an error naming the
/// power. Every error names the field and its value.
pub fn power_breakdown(
    vehicle: &Vehicle,
    loss_map: &LossMap,
    state: &VehicleState,
) -> Result<PowerBreakdown> {
    let VehicleState {
        speed_mps: v,
        accel_mps2: a,
        curvature_per_m: k,
        curvature_rate_per_m_s: k_dot,
        grade,
        headwind_mps,
    } = *state;
    for (field, value) in [
        ("speed_mps", v),
        ("accel_mps2", a),
        ("curvature_per_m", k),
        ("curvature_rate_per_m_s", k_dot),
        ("grade", grade),
        ("headwind_mps", headwind_mps),
    ] {
        if !value.is_finite() {
            return Err(ErrorKind::InvalidParameter { field, value }.into());
        }
    }
    if v < 0.0 {
        return Err(ErrorKind::InvalidStateSpeed { value: v }.into());
    }
    vehicle.validate()?;
    plausible("accel_mps2", a, MAX_STATE_ACCEL_MPS2, " m/s²")?;
    plausible(
        "curvature_rate_per_m_s",
        k_dot,
        MAX_STATE_CURVATURE_RATE_PER_M_S,
        " 1/(m s)",
    )?;
    plausible("grade", grade, MAX_STATE_GRADE, " (1000 ‰)")?;
    plausible("headwind_mps", headwind_mps, MAX_STATE_HEADWIND_MPS, " m/s")?;
    let power_loss_w = loss_map.checked_loss_w(v, k)?;
    // reached beyond the map's own bounds only where it extrapolates
    plausible("speed_mps", v, MAX_STATE_SPEED_MPS, " m/s")?;
    plausible("curvature_per_m", k, MAX_STATE_CURVATURE_PER_M, " 1/m")?;
    let omega = v * k;
    let epsilon = a * k + v * k_dot;
    let power_kinetic_w =
        vehicle.effective_mass_kg() * v * a + vehicle.yaw_inertia_kgm2 * omega * epsilon;
    let power_aero_w = aero_power_w(vehicle, v, headwind_mps);
    let power_grade_w = grade_power_w(vehicle, grade, v);
    let breakdown = PowerBreakdown {
        power_kinetic_w,
        power_aero_w,
        power_loss_w,
        power_grade_w,
        power_traction_w: power_kinetic_w + power_aero_w + power_loss_w + power_grade_w,
    };
    for (field, value) in [
        ("power_kinetic_w", breakdown.power_kinetic_w),
        ("power_aero_w", breakdown.power_aero_w),
        ("power_loss_w", breakdown.power_loss_w),
        ("power_grade_w", breakdown.power_grade_w),
        ("power_traction_w", breakdown.power_traction_w),
    ] {
        if !value.is_finite() {
            return Err(ErrorKind::NonFiniteBreakdown { field, value }.into());
        }
    }
    Ok(breakdown)
}

/// What one route costs: the figures of the paper's section 6, SI units.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Summary {
    pub route_id: String,
    pub length_m: f64,
    pub time_s: f64,
    pub mean_speed_mps: f64,
    pub max_speed_mps: f64,
    /// max v² |κ| over the samples (the larger side at a curvature jump).
    pub max_lateral_accel_mps2: f64,
    /// Largest acceleration over a segment, m/s².
    pub max_accel_mps2: f64,
    /// Largest deceleration over a segment (positive), m/s².
    pub max_decel_mps2: f64,
    /// ∫ P_T dt: the traction energy with ideal regeneration.
    pub energy_net_j: f64,
    /// ∫ max(P_T, 0) dt: drawn by the drive.
    pub energy_motoring_j: f64,
    /// ∫ min(P_T, 0) dt: returned by braking (not positive).
    pub energy_braking_j: f64,
    /// ∫ P_K dt: the net change of kinetic energy (zero between two stops).
    pub energy_kinetic_j: f64,
    pub energy_aero_j: f64,
    /// The loss-map part of P_D.
    pub energy_loss_j: f64,
    /// The grade part of P_D: m g Δz.
    pub energy_grade_j: f64,
    pub peak_power_w: f64,
    /// energy_net / time.
    pub mean_power_w: f64,
    /// peak / mean; NaN when the mean is not positive (a downhill run).
    pub peak_factor: f64,
    pub sample_count: usize,
}

/// The per-sample trace of a route.
///
/// One row per sample. `accel_mps2` and the power columns hold the values of
/// the segment that starts at the sample, held until the next one (as a
/// simulator logs step by step), so `Σ power[i] (t[i+1] − t[i])` is the
/// energy; the last row, the arrival, holds zeros there.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct Trace {
    pub s_m: Vec<f64>,
    pub t_s: Vec<f64>,
    pub speed_mps: Vec<f64>,
    pub accel_mps2: Vec<f64>,
    pub curvature_per_m: Vec<f64>,
    pub grade: Vec<f64>,
    pub power_kinetic_w: Vec<f64>,
    pub power_aero_w: Vec<f64>,
    pub power_loss_w: Vec<f64>,
    pub power_grade_w: Vec<f64>,
    pub power_traction_w: Vec<f64>,
    /// Columns a driving or a later analysis adds (a drive loop's reference
    /// speed and force), one value a sample like the others, SI.
    pub extra: Vec<TraceColumn>,
}

/// A named column of a [`Trace`] beyond the fixed ones; the name carries
/// the unit (`reference_speed_mps`, `force_n`).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct TraceColumn {
    pub name: &'static str,
    pub values: Vec<f64>,
}

impl Trace {
    fn with_capacity(n: usize) -> Trace {
        let v = || Vec::with_capacity(n);
        Trace {
            s_m: v(),
            t_s: v(),
            speed_mps: v(),
            accel_mps2: v(),
            curvature_per_m: v(),
            grade: v(),
            power_kinetic_w: v(),
            power_aero_w: v(),
            power_loss_w: v(),
            power_grade_w: v(),
            power_traction_w: v(),
            extra: Vec::new(),
        }
    }

    pub fn len(&self) -> usize {
        self.s_m.len()
    }

    pub fn is_empty(&self) -> bool {
        self.s_m.is_empty()
    }
}

/// A route's summary and, when asked for, its trace.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    pub summary: Summary,
    pub trace: Option<Trace>,
    /// What the driving reports beside the summary (the caller that chose
    /// the driving fills it in; [`evaluate`] knows only the profile).
    pub driving: crate::driving::DrivingReport,
}

/// The yaw-rate factor ω / v at each sample: the heading change across the
/// wheelbase, per metre, the window clipped to the route. Inside the route
/// the window's ends sit the same fraction of a step from samples, so the
/// interpolation weights are worked out once. The comfort profile reads
/// the same window for its body curvature, so both use one definition.
pub(crate) struct YawWindow<'a> {
    track: &'a Track,
    half_m: f64,
    /// The window's half width in samples: whole part and fraction.
    whole: usize,
    frac: f64,
    /// The segments a step long: all of them, or all but a last one of
    /// another length, which the interior formula must not reach into.
    even_segments: usize,
    /// 1 / the window's width, which the interior formula multiplies by.
    inv_width: f64,
}

impl<'a> YawWindow<'a> {
    pub(crate) fn new(track: &'a Track, wheelbase_m: f64) -> YawWindow<'a> {
        let half_m = 0.5 * wheelbase_m;
        let offset = half_m / track.step_m;
        let whole = offset.floor();
        let n = track.segment_count();
        YawWindow {
            track,
            half_m,
            whole: whole as usize,
            frac: offset - whole,
            even_segments: if track.last_step_differs() { n - 1 } else { n },
            inv_width: 1.0 / (2.0 * half_m),
        }
    }

    #[inline(always)]
    pub(crate) fn curvature_per_m(&self, i: usize) -> f64 {
        let t = self.track;
        let m = self.whole;
        if i > m && i + m < self.even_segments {
            let h = &t.heading_rad;
            return self.interior([h[i + m], h[i + m + 1]], [h[i - m - 1], h[i - m]]);
        }
        let s = t.s_at(i);
        let lo = (s - self.half_m).max(0.0);
        let hi = (s + self.half_m).min(t.length_m);
        (t.heading_at(hi) - t.heading_at(lo)) / (hi - lo)
    }

    /// [`YawWindow::curvature_per_m`] at samples `from..from + out.len()`:
    /// the interior ones by a loop of the formula alone (which vectorises),
    /// the ones near the route's ends one at a time.
    #[inline(always)]
    pub(crate) fn fill(&self, from: usize, out: &mut [f64]) {
        let m = self.whole;
        let end = from + out.len();
        // interior: m < i < even_segments - m
        let (lo, hi) = (
            from.max(m + 1),
            end.min(self.even_segments.saturating_sub(m)),
        );
        if lo >= hi {
            for (i, o) in (from..end).zip(out.iter_mut()) {
                *o = self.curvature_per_m(i);
            }
            return;
        }
        for i in (from..lo).chain(hi..end) {
            out[i - from] = self.curvature_per_m(i);
        }
        let h = &self.track.heading_rad;
        let ahead = &h[lo + m..hi + m + 1];
        let behind = &h[lo - m - 1..hi - m];
        for ((o, a), b) in out[lo - from..hi - from]
            .iter_mut()
            .zip(ahead.windows(2))
            .zip(behind.windows(2))
        {
            *o = self.interior([a[0], a[1]], [b[0], b[1]]);
        }
    }

    /// The interior formula, from the two headings around the window's
    /// far end (`ahead`) and its near end (`behind`), in order along s.
    #[inline(always)]
    fn interior(&self, ahead: [f64; 2], behind: [f64; 2]) -> f64 {
        let f = self.frac;
        let hi = (1.0 - f) * ahead[0] + f * ahead[1];
        let lo = f * behind[0] + (1.0 - f) * behind[1];
        (hi - lo) * self.inv_width
    }
}

/// Powers and energies of a track driven with a profile.
pub fn evaluate(
    track: &Track,
    profile: &Profile,
    vehicle: &Vehicle,
    loss_map: &LossMap,
    headwind_mps: f64,
    with_trace: bool,
) -> Result<Evaluation> {
    let n = track.segment_count();
    let (v, t) = (&profile.speed_mps, &profile.time_s);
    if v.len() != n + 1 || t.len() != n + 1 {
        return Err(ErrorKind::ProfileLength {
            route: RouteId::from(track.route_id.as_str()),
            speeds: v.len(),
            times: t.len(),
            samples: n + 1,
        }
        .into());
    }
    let mut trace = with_trace.then(|| Trace::with_capacity(n + 1));
    let summary = evaluate_driven(
        track,
        &Given {
            speed_mps: &v[..n + 1],
            time_s: &t[..n + 1],
        },
        vehicle,
        loss_map,
        headwind_mps,
        trace.as_mut(),
    )?;
    Ok(Evaluation {
        summary,
        trace,
        driving: Default::default(),
    })
}

/// The summary of a track driven with the speeds whose squares are `v2`
/// (the minimum-time profile as its passes leave it): the segment times are
/// 2 ds / (v[i] + v[i+1]), as [`profile::minimum_time`] has them.
///
/// [`profile::minimum_time`]: crate::profile::minimum_time
pub(crate) fn evaluate_squared(
    track: &Track,
    v2: &[f64],
    vehicle: &Vehicle,
    loss_map: &LossMap,
    headwind_mps: f64,
) -> Result<Summary> {
    evaluate_squared_rows(
        track,
        v2,
        vehicle,
        loss_map,
        headwind_mps,
        None::<&mut Trace>,
    )
}

/// [`evaluate_squared`], giving each segment's row to `rows` (if any) as it
/// goes: the per-segment series of the summary's fast path, for what needs a
/// few columns of a trace but not all of them (sizing).
pub(crate) fn evaluate_squared_rows<R: Rows>(
    track: &Track,
    v2: &[f64],
    vehicle: &Vehicle,
    loss_map: &LossMap,
    headwind_mps: f64,
    rows: Option<&mut R>,
) -> Result<Summary> {
    let n = track.segment_count();
    if v2.len() != n + 1 {
        // one squared speed per sample, as the profile's passes leave them
        return Err(ErrorKind::ProfileLength {
            route: RouteId::from(track.route_id.as_str()),
            speeds: v2.len(),
            times: v2.len(),
            samples: n + 1,
        }
        .into());
    }
    let driven = Squared::new(track, v2);
    evaluate_driven(track, &driven, vehicle, loss_map, headwind_mps, rows)
}

/// Where the power loop puts each sample's row: a [`Trace`], or fewer columns.
pub(crate) trait Rows {
    /// Sample `i` at `time_s` and `speed_mps`; `accel` and the powers `p`
    /// (kinetic, aero, loss, grade, traction) are its segment's, zeros at the arrival.
    fn row(
        &mut self,
        track: &Track,
        i: usize,
        time_s: f64,
        speed_mps: f64,
        accel: f64,
        p: [f64; 5],
    );
}

impl Rows for Trace {
    #[inline(always)]
    fn row(
        &mut self,
        track: &Track,
        i: usize,
        time_s: f64,
        speed_mps: f64,
        accel: f64,
        p: [f64; 5],
    ) {
        push_row(self, track, i, time_s, speed_mps, accel, p);
    }
}

/// The power loop: per segment P_K, P_V, P_D (map and grade), summed into
/// the summary, and into the trace if one is given. The values that need
/// no running state come a block at a time from [`Block`] (see
/// [`segments`] for why); the loss map, the sums, the maxima and the
/// errors go segment by segment, in order, so the first error met is the
/// one reported.
fn evaluate_driven<R: Rows>(
    track: &Track,
    driven: &impl Driven,
    vehicle: &Vehicle,
    loss_map: &LossMap,
    headwind_mps: f64,
    trace: Option<&mut R>,
) -> Result<Summary> {
    let k = Loop::new(track, vehicle, loss_map, headwind_mps)?;
    let start = k.start(driven)?;
    let end = k.run(driven, 0, start, trace, |_| {})?;
    k.finish(driven, end)
}

/// The power loop's running values at the start of a segment: the sums,
/// the maxima, the time so far, and the speed and kinetic energy at the
/// segment's first sample. A route that shares every segment before it
/// with another (the same samples, the same speeds) can go on from the
/// other's values there, and ends with the same numbers as from the start.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Running {
    /// net, motoring, braking, kinetic, aero, loss, grade
    e: [f64; 7],
    peak: f64,
    max_lat: f64,
    max_acc: f64,
    max_dec: f64,
    max_speed: f64,
    time_s: f64,
    v0: f64,
    e_kin0: f64,
}

/// What the power loop reads besides the speeds: the track, the vehicle's
/// and the wind's constants, the yaw window and the loss map.
pub(crate) struct Loop<'a> {
    track: &'a Track,
    loss_map: &'a LossMap,
    constants: Constants,
    yaw: YawWindow<'a>,
}

impl<'a> Loop<'a> {
    pub(crate) fn new(
        track: &'a Track,
        vehicle: &Vehicle,
        loss_map: &'a LossMap,
        headwind_mps: f64,
    ) -> Result<Loop<'a>> {
        vehicle.validate()?;
        check_headwind(headwind_mps)?;
        Ok(Loop {
            track,
            loss_map,
            constants: Constants::new(vehicle, headwind_mps, track),
            yaw: YawWindow::new(track, vehicle.wheelbase_m),
        })
    }

    /// How far the yaw window reaches from a sample, in samples, either way.
    pub(crate) fn yaw_reach(&self) -> usize {
        self.yaw.whole + 1
    }

    fn route(&self) -> RouteId {
        RouteId::from(self.track.route_id.as_str())
    }

    fn bad_speed(&self, i: usize, speed_mps: f64) -> Error {
        Error::from(ErrorKind::InvalidSpeed {
            route: self.route(),
            s_m: self.track.s_at(i),
            speed_mps,
        })
    }

    /// The running values before the first segment.
    fn start(&self, driven: &impl Driven) -> Result<Running> {
        let v0 = driven.speed_mps(0);
        if !(v0.is_finite() && v0 >= 0.0) {
            return Err(self.bad_speed(0, v0));
        }
        Ok(Running {
            e: [0.0; 7],
            peak: f64::NEG_INFINITY,
            max_lat: 0.0,
            max_acc: 0.0,
            max_dec: 0.0,
            max_speed: v0,
            time_s: 0.0,
            v0,
            e_kin0: self.constants.kinetic_j(v0, self.yaw.curvature_per_m(0)),
        })
    }

    /// Segments `first..n` from the running values `r` at `first` (a
    /// multiple of [`BLOCK`]), calling `at_block` with the running values
    /// at the start of each block.
    fn run<R: Rows>(
        &self,
        driven: &impl Driven,
        first: usize,
        mut r: Running,
        mut trace: Option<&mut R>,
        mut at_block: impl FnMut(Running),
    ) -> Result<Running> {
        debug_assert!(first.is_multiple_of(BLOCK));
        let (track, loss_map) = (self.track, self.loss_map);
        let n = track.segment_count();
        let mut lookup = loss_map.cursor();
        // the per-sample and per-segment columns, cut to their lengths once so the
        // loop's indexing needs no bounds checks
        let limit = &track.limit_curvature_per_m[..n + 1];
        let (seg_curvature, seg_sharpest) = (
            &track.segment_curvature_per_m[..n],
            &track.segment_max_curvature_per_m[..n],
        );
        let mut block = Block::new();
        for from in (first..n).step_by(BLOCK) {
            // by value: a reference would keep the running values in memory
            at_block(r);
            let len = BLOCK.min(n - from);
            r.e_kin0 = block.fill(
                &self.constants,
                track,
                driven,
                &self.yaw,
                &mut lookup,
                from,
                len,
                r.e_kin0,
            );
            for j in 0..len {
                let i = from + j;
                let v0 = r.v0;
                let v1 = block.v[j + 1];
                let dt = if block.valid {
                    block.dt[j]
                } else {
                    // the block has a bad speed or time: the first one is this
                    // segment's error unless one before it comes first
                    if !(v1.is_finite() && v1 >= 0.0) {
                        return Err(self.bad_speed(i + 1, v1));
                    }
                    driven.segment_time_s(track, i, v0, v1)?
                };
                r.max_speed = fmax(r.max_speed, v1);
                r.max_lat = fmax(r.max_lat, v0 * v0 * limit[i]);
                let vm = block.vm[j];
                let s_mid = || 0.5 * (track.s_at(i) + track.s_at(i + 1));
                let accel = block.accel[j];
                r.max_acc = fmax(r.max_acc, accel);
                r.max_dec = fmax(r.max_dec, -accel);

                let d_kin = block.d_kin[j];
                let (p_kin, p_aero, p_grade) = (block.p_kin[j], block.p_aero[j], block.p_grade[j]);
                let curvature = seg_curvature[i];
                // the map must cover the sharpest point of the segment, not only its
                // middle, so a curvature outside it is named by the sharpest
                let sharpest = seg_sharpest[i];
                let outside = |axis: Axis| {
                    loss_map
                        .outside(axis, vm, sharpest)
                        .into_error(Some((self.route(), s_mid())))
                };
                // past the block's losses, the first segment outside the map:
                // the lookup gives its error
                let p_loss = if j < block.losses {
                    block.p_loss[j]
                } else {
                    lookup.power_loss_w(vm, curvature).map_err(outside)?
                };
                if !loss_map.covers_curvature(sharpest) {
                    return Err(outside(Axis::Curvature));
                }
                let p_total = p_kin + p_aero + p_loss + p_grade;
                r.peak = fmax(r.peak, p_total);
                let e_total = p_total * dt;
                let e = &mut r.e;
                e[0] += e_total;
                // motoring or braking, by selection rather than a branch (the
                // sign changes too often to predict); adding +0 to the other
                // sum leaves it as it was, since neither is ever -0
                let motoring = p_total > 0.0;
                e[1] += if motoring { e_total } else { 0.0 };
                e[2] += if motoring { 0.0 } else { e_total };
                e[3] += d_kin;
                e[4] += p_aero * dt;
                e[5] += p_loss * dt;
                e[6] += p_grade * dt;
                if let Some(tr) = trace.as_deref_mut() {
                    let row = [p_kin, p_aero, p_loss, p_grade, p_total];
                    tr.row(track, i, driven.time_s(i, r.time_s), v0, accel, row);
                }
                r.time_s += dt;
                r.v0 = v1;
            }
        }
        if let Some(tr) = trace {
            let n = track.segment_count();
            tr.row(track, n, driven.time_s(n, r.time_s), r.v0, 0.0, [0.0; 5]);
        }
        Ok(r)
    }

    /// The summary from the running values after the last segment.
    fn finish(&self, driven: &impl Driven, r: Running) -> Result<Summary> {
        let track = self.track;
        let n = track.segment_count();
        let max_lat = fmax(r.max_lat, r.v0 * r.v0 * track.limit_curvature_per_m[n]);
        let time_s = driven.time_s(n, r.time_s);
        let e = r.e;
        let peak = r.peak;
        let mean_power_w = e[0] / time_s;
        let summary = Summary {
            route_id: track.route_id.clone(),
            length_m: track.length_m,
            time_s,
            mean_speed_mps: track.length_m / time_s,
            max_speed_mps: r.max_speed,
            max_lateral_accel_mps2: max_lat,
            max_accel_mps2: r.max_acc,
            max_decel_mps2: r.max_dec,
            energy_net_j: e[0],
            energy_motoring_j: e[1],
            energy_braking_j: e[2],
            energy_kinetic_j: e[3],
            energy_aero_j: e[4],
            energy_loss_j: e[5],
            energy_grade_j: e[6],
            peak_power_w: peak,
            mean_power_w,
            peak_factor: if mean_power_w > 0.0 {
                peak / mean_power_w
            } else {
                f64::NAN
            },
            sample_count: n + 1,
        };
        for (field, value) in [
            ("time_s", summary.time_s),
            ("energy_net_j", summary.energy_net_j),
            ("energy_motoring_j", summary.energy_motoring_j),
            ("energy_braking_j", summary.energy_braking_j),
            ("energy_aero_j", summary.energy_aero_j),
            ("energy_grade_j", summary.energy_grade_j),
            ("peak_power_w", summary.peak_power_w),
            ("mean_power_w", summary.mean_power_w),
        ] {
            if !value.is_finite() {
                return Err(ErrorKind::NonFiniteResult {
                    route: self.route(),
                    field,
                    value,
                }
                .into());
            }
        }
        Ok(summary)
    }
}

/// The summary of a track driven with the squared speeds `v2`, as
/// [`evaluate_squared`] gives it, going on from `resume` (the running
/// values at segment `first`, a multiple of [`BLOCK`]) when given, and
/// pushing the running values at the start of each block from there onto
/// `at_blocks` (which the caller has cut to `first / BLOCK` entries).
pub(crate) fn evaluate_squared_from(
    k: &Loop<'_>,
    v2: &[f64],
    resume: Option<(usize, Running)>,
    at_blocks: &mut Vec<Running>,
) -> Result<Summary> {
    let driven = Squared::new(k.track, v2);
    let (first, start) = match resume {
        Some(at) => at,
        None => (0, k.start(&driven)?),
    };
    let end = k.run(&driven, first, start, None::<&mut Trace>, |r| {
        at_blocks.push(r)
    })?;
    k.finish(&driven, end)
}

fn push_row(
    tr: &mut Trace,
    track: &Track,
    i: usize,
    time_s: f64,
    speed_mps: f64,
    accel: f64,
    p: [f64; 5],
) {
    tr.s_m.push(track.s_at(i));
    tr.t_s.push(time_s);
    tr.speed_mps.push(speed_mps);
    tr.accel_mps2.push(accel);
    tr.curvature_per_m.push(track.curvature_per_m[i]);
    tr.grade.push(track.grade[i]);
    tr.power_kinetic_w.push(p[0]);
    tr.power_aero_w.push(p[1]);
    tr.power_loss_w.push(p[2]);
    tr.power_grade_w.push(p[3]);
    tr.power_traction_w.push(p[4]);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Table 2: V [m/s], P_W1 [kW] (no wind), P_W2 [kW] (25 km/h head wind).
    const TABLE2_AERO: [(f64, f64, f64); 11] = [
        (0.1, 0.000, 0.006),
        (0.5, 0.000, 0.034),
        (1.0, 0.001, 0.077),
        (1.5, 0.004, 0.131),
        (2.0, 0.010, 0.196),
        (2.5, 0.019, 0.273),
        (5.0, 0.153, 0.874),
        (7.5, 0.517, 1.917),
        (10.0, 1.225, 3.517),
        (12.5, 2.392, 5.788),
        (15.0, 4.134, 8.847),
    ];

    /// Rounds W to kW at the table's three decimals.
    fn kw3(w: f64) -> f64 {
        (w / 1000.0 * 1000.0).round() / 1000.0
    }

    #[test]
    fn table2_aerodynamic_power_to_the_printed_digit() {
        let vehicle = Vehicle::eco_mobility();
        let wind = 25.0 / 3.6;
        for (v, pw1, pw2) in TABLE2_AERO {
            assert_eq!(kw3(aero_power_w(&vehicle, v, 0.0)), pw1, "P_W1 at {v} m/s");
            assert_eq!(kw3(aero_power_w(&vehicle, v, wind)), pw2, "P_W2 at {v} m/s");
        }
    }

    #[test]
    fn state_breakdown_parts() {
        let vehicle = Vehicle::eco_mobility();
        let map = LossMap::eco_mobility();
        let s = VehicleState {
            speed_mps: 5.0,
            accel_mps2: 0.5,
            curvature_per_m: 1.0 / 20.0,
            curvature_rate_per_m_s: 0.01,
            grade: 0.01,
            headwind_mps: 0.0,
        };
        let p = power_breakdown(&vehicle, &map, &s).unwrap();
        let (omega, eps) = (5.0 / 20.0, 0.5 / 20.0 + 5.0 * 0.01);
        let want_k = 1332.0 * 1.062 * 5.0 * 0.5 + 1800.0 * omega * eps;
        assert!((p.power_kinetic_w - want_k).abs() < 1e-9);
        assert_eq!(p.power_loss_w, 4010.0);
        assert!((p.power_grade_w - 1332.0 * GRAVITY_MPS2 * 0.01 * 5.0).abs() < 1e-9);
        let sum = p.power_kinetic_w + p.power_aero_w + p.power_loss_w + p.power_grade_w;
        assert_eq!(p.power_traction_w, sum);

        let far = VehicleState {
            speed_mps: 16.0,
            ..s
        };
        assert_eq!(
            power_breakdown(&vehicle, &map, &far)
                .unwrap_err()
                .to_string(),
            "speed_mps = 16 is outside the loss map, whose largest speed is 15 m/s"
        );
        let tight = VehicleState {
            curvature_per_m: -0.5,
            ..s
        };
        assert!(
            power_breakdown(&vehicle, &map, &tight)
                .unwrap_err()
                .to_string()
                .contains("curvature_per_m = -0.5")
        );
        let bad_vehicle = Vehicle {
            mass_kg: -5.0,
            ..vehicle
        };
        assert_eq!(
            power_breakdown(&bad_vehicle, &map, &s)
                .unwrap_err()
                .to_string(),
            "vehicle: mass_kg = -5 must be finite and positive"
        );
        let backwards = VehicleState {
            speed_mps: -1.0,
            ..s
        };
        assert_eq!(
            power_breakdown(&vehicle, &map, &backwards)
                .unwrap_err()
                .to_string(),
            "speed_mps = -1 must not be negative"
        );
        let nan = VehicleState {
            grade: f64::NAN,
            ..s
        };
        assert_eq!(
            power_breakdown(&vehicle, &map, &nan)
                .unwrap_err()
                .to_string(),
            "grade = NaN must be finite"
        );
    }

    /// No state gives an infinite or NaN power: implausible values are
    /// refused by name, and what the bounds let through is checked after.
    #[test]
    fn state_breakdown_is_finite_or_an_error() {
        let vehicle = Vehicle::eco_mobility();
        let map = LossMap::eco_mobility();
        let wide = LossMap::eco_mobility().with_out_of_range(crate::OutOfRange::Extrapolate);
        let s = VehicleState {
            speed_mps: 5.0,
            accel_mps2: 0.5,
            curvature_per_m: 0.01,
            curvature_rate_per_m_s: 0.0,
            grade: 0.0,
            headwind_mps: 0.0,
        };
        let err = |map: &LossMap, state: VehicleState| {
            let e = power_breakdown(&vehicle, map, &state).unwrap_err();
            (e.to_string(), e.field().map(str::to_owned), e.value())
        };
        assert_eq!(
            err(&map, VehicleState { grade: 1e308, ..s }),
            (
                "grade = 1e308 must be at most 1 (1000 ‰) in magnitude".to_owned(),
                Some("grade".to_owned()),
                Some(1e308)
            )
        );
        assert_eq!(
            err(
                &map,
                VehicleState {
                    accel_mps2: -1e308,
                    ..s
                }
            )
            .0,
            "accel_mps2 = -1e308 must be at most 100 m/s² in magnitude"
        );
        assert_eq!(
            err(&map, VehicleState { grade: 1000.0, ..s }).0,
            "grade = 1000 must be at most 1 (1000 ‰) in magnitude"
        );
        assert_eq!(
            err(
                &map,
                VehicleState {
                    headwind_mps: 1e200,
                    ..s
                }
            )
            .1
            .as_deref(),
            Some("headwind_mps")
        );
        assert_eq!(
            err(
                &map,
                VehicleState {
                    curvature_rate_per_m_s: 1e308,
                    ..s
                }
            )
            .1
            .as_deref(),
            Some("curvature_rate_per_m_s")
        );
        // beyond the map: named by the map, unless it extrapolates
        assert!(
            err(
                &map,
                VehicleState {
                    speed_mps: 1e300,
                    ..s
                }
            )
            .0
            .contains("outside the loss map")
        );
        assert_eq!(
            err(
                &wide,
                VehicleState {
                    speed_mps: 1e300,
                    ..s
                }
            )
            .0,
            "speed_mps = 1e300 must be at most 100 m/s in magnitude"
        );
        assert_eq!(
            err(
                &wide,
                VehicleState {
                    curvature_per_m: -1e300,
                    ..s
                }
            )
            .1
            .as_deref(),
            Some("curvature_per_m")
        );
        // a vehicle of absurd numbers: the power that overflowed is named
        let heavy = Vehicle {
            mass_kg: 1e308,
            ..vehicle
        };
        let e = power_breakdown(&heavy, &map, &s).unwrap_err();
        assert_eq!(e.field(), Some("power_kinetic_w"));
        assert_eq!(
            e.to_string(),
            "power_kinetic_w = inf is not finite: the vehicle's or the state's numbers are too large to evaluate"
        );
        // the bounds themselves are accepted
        let edge = VehicleState {
            speed_mps: 15.0,
            accel_mps2: -MAX_STATE_ACCEL_MPS2,
            curvature_per_m: -1.0 / 3.0,
            curvature_rate_per_m_s: MAX_STATE_CURVATURE_RATE_PER_M_S,
            grade: -MAX_STATE_GRADE,
            headwind_mps: MAX_STATE_HEADWIND_MPS,
        };
        let p = power_breakdown(&vehicle, &map, &edge).unwrap();
        assert!(p.power_traction_w.is_finite());
        let far = VehicleState {
            speed_mps: MAX_STATE_SPEED_MPS,
            curvature_per_m: MAX_STATE_CURVATURE_PER_M,
            ..edge
        };
        assert!(
            power_breakdown(&vehicle, &wide, &far)
                .unwrap()
                .power_traction_w
                .is_finite()
        );
    }

    /// The yaw window's interior shortcut (the interpolation weights of its
    /// ends worked out once) is its clipped general formula
    /// (θ(hi) − θ(lo)) / (hi − lo), hi and lo the window's ends held to the
    /// route, wherever the shortcut is taken: on splines and on clothoids,
    /// arcs and curvature jumps, at steps that do and do not divide the
    /// half wheelbase, and for windows narrower than a step. The two differ
    /// only by rounding: of the interpolation weight (s / step − k, a few
    /// ulps of the sample index, times the heading change over a step) and
    /// of the headings themselves; the heading change across the window
    /// must agree to 8 ulps of each.
    #[test]
    fn yaw_window_interior_formula_is_the_clipped_general_one() {
        use crate::synth::{self, SynthOptions};
        use crate::{Direction, Element, Route};
        let mut routes = synth::routes(
            14,
            17,
            &SynthOptions {
                min_length_m: 30.0,
                max_length_m: 400.0,
                ..SynthOptions::default()
            },
        );
        routes.push(Route::from_elements(
            "turns",
            vec![
                Element::line(10.0),
                Element::clothoid(20.0, None, Some(8.0), Direction::Left),
                Element::arc(6.0, 8.0, Direction::Left),
                Element::clothoid(15.0, Some(8.0), Some(30.0), Direction::Left),
                Element::arc(3.0, 5.0, Direction::Right),
                Element::clothoid(12.0, Some(5.0), None, Direction::Right),
                Element::line(7.0),
            ],
        ));
        routes.push(Route::from_waypoints_2d(
            "spline",
            &[
                [0.0, 0.0],
                [12.0, 4.0],
                [20.0, -3.0],
                [31.0, 6.0],
                [45.0, 0.0],
            ],
        ));
        let (mut interior, mut worst) = (0usize, 0.0f64);
        for route in &routes {
            for step in [0.1, 0.07, 0.25, 0.033, 0.5] {
                let track = route.sample(step).unwrap();
                let (n, ds, h) = (track.segment_count(), track.step_m, &track.heading_rad);
                let largest = |f: &dyn Fn(usize) -> f64| (0..n).fold(0.0f64, |m, k| m.max(f(k)));
                let tol = 8.0
                    * f64::EPSILON
                    * ((n + 1) as f64 * largest(&|k| (h[k + 1] - h[k]).abs())
                        + largest(&|k| h[k].abs()).max(h[n].abs()));
                for wheelbase_m in [2.5, 1.0, 3.3, 0.04, 0.2, 2.0 * ds, 7.0 * ds, 5.5 * ds] {
                    let yaw = YawWindow::new(&track, wheelbase_m);
                    assert_eq!(yaw.half_m, 0.5 * wheelbase_m);
                    for i in 0..=n {
                        let s = track.s_at(i);
                        let lo = (s - yaw.half_m).max(0.0);
                        let hi = (s + yaw.half_m).min(track.length_m);
                        let general = (track.heading_at(hi) - track.heading_at(lo)) / (hi - lo);
                        let got = yaw.curvature_per_m(i);
                        let err = (got - general).abs() * (hi - lo);
                        worst = worst.max(err / tol);
                        assert!(
                            err <= tol,
                            "{}: step {ds}, wheelbase {wheelbase_m}, sample {i} of {n}: \
                             {got} against {general} 1/m",
                            route.id
                        );
                        if i > yaw.whole && i + yaw.whole < n {
                            interior += 1;
                        }
                    }
                }
            }
        }
        println!("{interior} interior samples, worst difference {worst:.2} of the bound");
        assert!(interior > 1_000_000, "{interior} interior samples");
    }
}

#[cfg(test)]
mod profile_checks {
    use super::*;
    use crate::geometry::{Element, Route};

    #[test]
    fn a_profile_that_does_not_fit_the_track_is_an_error() {
        let track = Route::from_elements("p", vec![Element::line(10.0)])
            .sample(0.1)
            .unwrap();
        let (v, m) = (Vehicle::eco_mobility(), LossMap::eco_mobility());
        let short = Profile {
            speed_mps: vec![1.0; 50],
            time_s: (0..50).map(f64::from).collect(),
        };
        let err = evaluate(&track, &short, &v, &m, 0.0, false)
            .unwrap_err()
            .to_string();
        assert_eq!(
            err,
            "route \"p\": the profile has 50 speeds and 50 times for a track of 101 samples"
        );
        let mut nan = crate::minimum_time(&track, &crate::Limits::default()).unwrap();
        nan.speed_mps[7] = f64::NAN;
        let err = evaluate(&track, &nan, &v, &m, 0.0, false)
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("route \"p\": speed NaN m/s at s = 0.7 m"),
            "{err}"
        );
    }
}

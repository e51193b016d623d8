//! The per-segment values of the power loop that need no running state,
//! worked out a block of segments at a time: the speeds at the samples and
//! each segment's time, mean speed, acceleration, change of kinetic energy
//! and kinetic, aerodynamic and grade powers.
//!
//! A segment driven with squared speeds takes a root and two divisions
//! (its speed, time and kinetic power; with the times given, one division),
//! the slowest operations of the loop: its acceleration, grade and yaw
//! factor multiply by reciprocals of the step and the window's width,
//! formed once. Here each is a loop of its own over a block, with no
//! branch and no running state, which the compiler turns into vector
//! instructions (eight at a time with AVX-512, two with the baseline
//! SSE2). IEEE division and
//! square root are exactly rounded however many go at once, and every
//! value is formed by the same operations in the same order as one segment
//! at a time would form it, so the results are the same bit for bit (a
//! test holds them to the one-at-a-time loop). What depends on the order of
//! the segments (the loss map's cursor, the sums, the maxima and which
//! error comes first) stays in the scalar loop that reads the block.

use super::YawWindow;
use crate::error::{ErrorKind, Result, RouteId};
use crate::geometry::Track;
use crate::loss_map::Cursor;
use crate::vehicle::{GRAVITY_MPS2, Vehicle};

/// Segments per block: the block's columns (some 9 kB) stay in the first
/// level cache, and the loops are long enough to amortise their set-up.
pub(crate) const BLOCK: usize = 128;

/// The speeds a track is driven with, as the power loop reads them.
pub(super) trait Driven {
    /// The speed at sample `i`.
    fn speed_mps(&self, i: usize) -> f64;
    /// The speeds at samples `from..from + out.len()`, as [`Driven::speed_mps`] gives them.
    fn speeds_into(&self, from: usize, out: &mut [f64]);
    /// The times of segments `from..from + out.len()`, driven at `v` (the
    /// speeds at their samples, one more than `out`): the value
    /// [`Driven::segment_time_s`] gives where it gives one, and anything
    /// where it gives an error, which [`Driven::times_valid`] finds.
    fn times_into(&self, from: usize, v: &[f64], out: &mut [f64]);
    /// Whether every segment of `times_into` has a time (no error).
    fn times_valid(&self, from: usize, v: &[f64], dt: &[f64]) -> bool;
    /// The time from sample `i` to `i + 1`, driven at `v0` and then `v1`; an
    /// error if it is not positive.
    fn segment_time_s(&self, track: &Track, i: usize, v0: f64, v1: f64) -> Result<f64>;
    /// The time at sample `i`, given the segment times summed up to it.
    fn time_s(&self, i: usize, summed_s: f64) -> f64;
}

/// Speeds and times given as columns (a [`crate::profile::Profile`]).
pub(super) struct Given<'a> {
    pub(super) speed_mps: &'a [f64],
    pub(super) time_s: &'a [f64],
}

impl Driven for Given<'_> {
    #[inline(always)]
    fn speed_mps(&self, i: usize) -> f64 {
        self.speed_mps[i]
    }

    #[inline(always)]
    fn speeds_into(&self, from: usize, out: &mut [f64]) {
        out.copy_from_slice(&self.speed_mps[from..from + out.len()]);
    }

    #[inline(always)]
    fn times_into(&self, from: usize, _: &[f64], out: &mut [f64]) {
        let t = &self.time_s[from..from + out.len() + 1];
        for (o, w) in out.iter_mut().zip(t.windows(2)) {
            *o = w[1] - w[0];
        }
    }

    #[inline(always)]
    fn times_valid(&self, _: usize, _: &[f64], dt: &[f64]) -> bool {
        dt.iter().fold(true, |ok, &d| ok & (d > 0.0))
    }

    #[inline(always)]
    fn segment_time_s(&self, track: &Track, i: usize, _: f64, _: f64) -> Result<f64> {
        let t = self.time_s;
        let dt = t[i + 1] - t[i];
        if !(dt > 0.0) {
            return Err(ErrorKind::ProfileNotIncreasing {
                route: RouteId::from(track.route_id.as_str()),
                index: i + 1,
                value: t[i + 1],
                previous: t[i],
            }
            .into());
        }
        Ok(dt)
    }

    #[inline(always)]
    fn time_s(&self, i: usize, _: f64) -> f64 {
        self.time_s[i]
    }
}

/// Squared speeds; the times follow from them.
pub(super) struct Squared<'a> {
    pub(super) v2: &'a [f64],
    pub(super) twice_ds: f64,
    /// The last segment: its index and twice its length.
    last: usize,
    twice_last_ds: f64,
}

impl<'a> Squared<'a> {
    pub(super) fn new(track: &Track, v2: &'a [f64]) -> Squared<'a> {
        Squared {
            v2,
            twice_ds: 2.0 * track.step_m,
            last: track.segment_count() - 1,
            twice_last_ds: 2.0 * track.last_step_m,
        }
    }

    #[inline(always)]
    fn twice_length(&self, i: usize) -> f64 {
        if i == self.last {
            self.twice_last_ds
        } else {
            self.twice_ds
        }
    }
}

impl Driven for Squared<'_> {
    #[inline(always)]
    fn speed_mps(&self, i: usize) -> f64 {
        self.v2[i].sqrt()
    }

    #[inline(always)]
    fn speeds_into(&self, from: usize, out: &mut [f64]) {
        let v2 = &self.v2[from..from + out.len()];
        for (o, &x) in out.iter_mut().zip(v2) {
            *o = x.sqrt();
        }
    }

    #[inline(always)]
    fn times_into(&self, from: usize, v: &[f64], out: &mut [f64]) {
        for (o, w) in out.iter_mut().zip(v.windows(2)) {
            *o = self.twice_ds / (w[0] + w[1]);
        }
        // the last segment, of its own length
        if let Some(j) = self.last.checked_sub(from)
            && j < out.len()
        {
            out[j] = self.twice_last_ds / (v[j] + v[j + 1]);
        }
    }

    #[inline(always)]
    fn times_valid(&self, _: usize, v: &[f64], _: &[f64]) -> bool {
        v.windows(2).fold(true, |ok, w| ok & (w[0] + w[1] > 0.0))
    }

    #[inline(always)]
    fn segment_time_s(&self, track: &Track, i: usize, v0: f64, v1: f64) -> Result<f64> {
        crate::profile::segment_time_s(track, i, self.twice_length(i), v0, v1)
    }

    #[inline(always)]
    fn time_s(&self, _: usize, summed_s: f64) -> f64 {
        summed_s
    }
}

/// The vehicle's and the wind's constants as the powers use them, each
/// product formed as the per-segment formulas would form it first.
pub(super) struct Constants {
    /// ½ m k_W and ½ J_Y: the kinetic energy (½ m k_W) v² + (½ J_Y) ω².
    half_m: f64,
    half_j: f64,
    /// ρ S_0 c_x.
    drag: f64,
    /// m g.
    weight_n: f64,
    headwind_mps: f64,
    /// The step, and the last segment's length and index.
    ds: f64,
    last_ds: f64,
    last: usize,
    /// 1 / (2 ds) and 1 / ds, and the same for the last segment's length:
    /// the loops multiply by them, as a division a segment would wait on the
    /// divider the speeds' roots and the times need.
    inv_two_ds: f64,
    inv_ds: f64,
    inv_two_last_ds: f64,
    inv_last_ds: f64,
}

impl Constants {
    pub(super) fn new(vehicle: &Vehicle, headwind_mps: f64, track: &Track) -> Constants {
        Constants {
            half_m: 0.5 * vehicle.effective_mass_kg(),
            half_j: 0.5 * vehicle.yaw_inertia_kgm2,
            drag: vehicle.drag_factor_kgpm(),
            weight_n: vehicle.mass_kg * GRAVITY_MPS2,
            headwind_mps,
            ds: track.step_m,
            last_ds: track.last_step_m,
            last: track.segment_count() - 1,
            inv_two_ds: 1.0 / (2.0 * track.step_m),
            inv_ds: 1.0 / track.step_m,
            inv_two_last_ds: 1.0 / (2.0 * track.last_step_m),
            inv_last_ds: 1.0 / track.last_step_m,
        }
    }

    /// The kinetic energy at speed `v` where the yaw factor ω / v is `yaw`.
    #[inline(always)]
    pub(super) fn kinetic_j(&self, v: f64, yaw: f64) -> f64 {
        let omega = v * yaw;
        self.half_m * v * v + self.half_j * omega * omega
    }
}

/// A block's columns, segment j of the block being segment `from + j` of
/// the track.
pub(super) struct Block {
    pub(super) from: usize,
    pub(super) len: usize,
    /// Speeds at the block's samples, `len + 1` of them.
    pub(super) v: [f64; BLOCK + 1],
    pub(super) dt: [f64; BLOCK],
    pub(super) vm: [f64; BLOCK],
    pub(super) accel: [f64; BLOCK],
    pub(super) d_kin: [f64; BLOCK],
    pub(super) p_kin: [f64; BLOCK],
    pub(super) p_aero: [f64; BLOCK],
    pub(super) p_grade: [f64; BLOCK],
    /// The yaw factor at the sample after each segment, then the kinetic
    /// energy there.
    kin: [f64; BLOCK],
    /// Whether every speed and time of the block is valid; where not, the
    /// scalar loop finds the first bad one and its error.
    pub(super) valid: bool,
    /// The loss map's power at each segment's mean speed and middle
    /// curvature, for the first `losses` segments: up to the first one
    /// outside the map, whose error the scalar loop's own lookup gives.
    pub(super) p_loss: [f64; BLOCK],
    pub(super) losses: usize,
}

impl Block {
    pub(super) fn new() -> Block {
        Block {
            from: 0,
            len: 0,
            v: [0.0; BLOCK + 1],
            dt: [0.0; BLOCK],
            vm: [0.0; BLOCK],
            accel: [0.0; BLOCK],
            d_kin: [0.0; BLOCK],
            p_kin: [0.0; BLOCK],
            p_aero: [0.0; BLOCK],
            p_grade: [0.0; BLOCK],
            kin: [0.0; BLOCK],
            valid: true,
            p_loss: [0.0; BLOCK],
            losses: 0,
        }
    }

    /// The block of segments `from..from + len`, after a kinetic energy of
    /// `e_kin0` at sample `from`; returns the kinetic energy at its last sample.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn fill(
        &mut self,
        k: &Constants,
        track: &Track,
        driven: &impl Driven,
        yaw: &YawWindow,
        lookup: &mut Cursor,
        from: usize,
        len: usize,
        e_kin0: f64,
    ) -> f64 {
        #[cfg(target_arch = "x86_64")]
        if crate::arith::wide_vectors_available() {
            // SAFETY: the processor has the features `fill_wide` is compiled for
            return unsafe { self.fill_wide(k, track, driven, yaw, lookup, from, len, e_kin0) };
        }
        self.fill_with(k, track, driven, yaw, lookup, from, len, e_kin0)
    }

    /// [`Block::fill`] compiled for AVX-512: the same operations, eight at a time.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    fn fill_wide(
        &mut self,
        k: &Constants,
        track: &Track,
        driven: &impl Driven,
        yaw: &YawWindow,
        lookup: &mut Cursor,
        from: usize,
        len: usize,
        e_kin0: f64,
    ) -> f64 {
        self.fill_with(k, track, driven, yaw, lookup, from, len, e_kin0)
    }

    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn fill_with(
        &mut self,
        k: &Constants,
        track: &Track,
        driven: &impl Driven,
        yaw: &YawWindow,
        lookup: &mut Cursor,
        from: usize,
        len: usize,
        e_kin0: f64,
    ) -> f64 {
        assert!((1..=BLOCK).contains(&len));
        self.from = from;
        self.len = len;
        let v = &mut self.v[..len + 1];
        driven.speeds_into(from, v);
        let v = &self.v[..len + 1];
        let dt = &mut self.dt[..len];
        driven.times_into(from, v, dt);
        let z = &track.z_m[from..from + len + 1];
        let segments = v
            .windows(2)
            .zip(z.windows(2))
            .zip(self.vm[..len].iter_mut())
            .zip(self.accel[..len].iter_mut())
            .zip(self.p_aero[..len].iter_mut())
            .zip(self.p_grade[..len].iter_mut());
        for (((((w, zw), vm), accel), p_aero), p_grade) in segments {
            let (v0, v1) = (w[0], w[1]);
            let m = 0.5 * (v0 + v1);
            *vm = m;
            *accel = (v1 * v1 - v0 * v0) * k.inv_two_ds;
            let air = m + k.headwind_mps;
            *p_aero = k.drag * air * air.abs() * m;
            let grade = (zw[1] - zw[0]) * k.inv_ds;
            *p_grade = k.weight_n * grade * m;
        }
        // the last segment, where it is of another length than the others
        if k.last_ds != k.ds
            && let Some(j) = k.last.checked_sub(from)
            && j < len
        {
            let (v0, v1) = (v[j], v[j + 1]);
            self.accel[j] = (v1 * v1 - v0 * v0) * k.inv_two_last_ds;
            let grade = (z[j + 1] - z[j]) * k.inv_last_ds;
            self.p_grade[j] = k.weight_n * grade * self.vm[j];
        }
        let kin = &mut self.kin[..len];
        yaw.fill(from + 1, kin);
        for (e, &v1) in kin.iter_mut().zip(&v[1..]) {
            *e = k.kinetic_j(v1, *e);
        }
        let kin = &self.kin[..len];
        self.d_kin[0] = kin[0] - e_kin0;
        for ((d, &e1), &e0) in self.d_kin[1..len].iter_mut().zip(&kin[1..]).zip(kin) {
            *d = e1 - e0;
        }
        for ((p, &d), &t) in self.p_kin[..len].iter_mut().zip(&self.d_kin).zip(&*dt) {
            *p = d / t;
        }
        self.losses = lookup.losses_into(
            &self.vm[..len],
            &track.segment_curvature_per_m[from..from + len],
            &mut self.p_loss[..len],
        );
        let speeds_ok = v[1..]
            .iter()
            .fold(true, |ok, &x| ok & (x.is_finite() & (x >= 0.0)));
        self.valid = speeds_ok && driven.times_valid(from, v, &self.dt[..len]);
        kin[len - 1]
    }
}

#[cfg(test)]
mod tests {
    use super::super::{Summary, Trace, evaluate, evaluate_driven};
    use super::*;
    use crate::arith::fmax;
    use crate::error::{Axis, Error};
    use crate::geometry::Spacing;
    use crate::loss_map::LossMap;
    use crate::profile::{self, Limits};
    use crate::synth::{self, SynthOptions};

    /// The power loop one segment at a time, as the blocked loop must give
    /// it bit for bit: energies, peak, maxima and time, or the first error.
    fn one_at_a_time(
        track: &Track,
        driven: &impl Driven,
        vehicle: &Vehicle,
        loss_map: &LossMap,
        headwind_mps: f64,
    ) -> std::result::Result<Vec<f64>, String> {
        let route = || RouteId::from(track.route_id.as_str());
        let n = track.segment_count();
        let bad_speed = |i: usize, speed_mps: f64| {
            Error::from(ErrorKind::InvalidSpeed {
                route: route(),
                s_m: track.s_at(i),
                speed_mps,
            })
            .to_string()
        };
        let (half_m, half_j) = (
            0.5 * vehicle.effective_mass_kg(),
            0.5 * vehicle.yaw_inertia_kgm2,
        );
        let yaw = YawWindow::new(track, vehicle.wheelbase_m);
        let kinetic = |i: usize, v: f64| {
            let omega = v * yaw.curvature_per_m(i);
            half_m * v * v + half_j * omega * omega
        };
        let mut lookup = loss_map.cursor();
        let mut e = [0.0f64; 7];
        let (mut peak, mut max_lat, mut max_acc, mut max_dec) =
            (f64::NEG_INFINITY, 0.0f64, 0.0f64, 0.0f64);
        let mut v0 = driven.speed_mps(0);
        if !(v0.is_finite() && v0 >= 0.0) {
            return Err(bad_speed(0, v0));
        }
        let mut max_speed = v0;
        let mut time_s = 0.0;
        let mut e_kin0 = kinetic(0, v0);
        for i in 0..n {
            let ds = track.segment_length_m(i);
            let v1 = driven.speed_mps(i + 1);
            if !(v1.is_finite() && v1 >= 0.0) {
                return Err(bad_speed(i + 1, v1));
            }
            max_speed = fmax(max_speed, v1);
            let dt = driven
                .segment_time_s(track, i, v0, v1)
                .map_err(|e| e.to_string())?;
            max_lat = fmax(max_lat, v0 * v0 * track.limit_curvature_per_m[i]);
            let vm = 0.5 * (v0 + v1);
            // by the reciprocals the blocks multiply by, formed as they form them
            let accel = (v1 * v1 - v0 * v0) * (1.0 / (2.0 * ds));
            max_acc = fmax(max_acc, accel);
            max_dec = fmax(max_dec, -accel);
            let e_kin1 = kinetic(i + 1, v1);
            let d_kin = e_kin1 - e_kin0;
            e_kin0 = e_kin1;
            let p_kin = d_kin / dt;
            let p_aero = super::super::aero_power_w(vehicle, vm, headwind_mps);
            let sharpest = track.segment_max_curvature_per_m[i];
            let s_mid = 0.5 * (track.s_at(i) + track.s_at(i + 1));
            let outside = |axis: Axis| {
                loss_map
                    .outside(axis, vm, sharpest)
                    .into_error(Some((route(), s_mid)))
                    .to_string()
            };
            let p_loss = lookup
                .power_loss_w(vm, track.segment_curvature_per_m[i])
                .map_err(outside)?;
            if !loss_map.covers_curvature(sharpest) {
                return Err(outside(Axis::Curvature));
            }
            let grade = (track.z_m[i + 1] - track.z_m[i]) * (1.0 / ds);
            let p_grade = super::super::grade_power_w(vehicle, grade, vm);
            let p_total = p_kin + p_aero + p_loss + p_grade;
            peak = fmax(peak, p_total);
            e[0] += p_total * dt;
            if p_total > 0.0 {
                e[1] += p_total * dt;
            } else {
                e[2] += p_total * dt;
            }
            e[3] += d_kin;
            e[4] += p_aero * dt;
            e[5] += p_loss * dt;
            e[6] += p_grade * dt;
            time_s += dt;
            v0 = v1;
        }
        max_lat = fmax(max_lat, v0 * v0 * track.limit_curvature_per_m[n]);
        let time_s = driven.time_s(n, time_s);
        let mut out = e.to_vec();
        out.extend([peak, max_speed, max_lat, max_acc, max_dec, time_s]);
        Ok(out)
    }

    fn figures(s: &Summary) -> Vec<f64> {
        vec![
            s.energy_net_j,
            s.energy_motoring_j,
            s.energy_braking_j,
            s.energy_kinetic_j,
            s.energy_aero_j,
            s.energy_loss_j,
            s.energy_grade_j,
            s.peak_power_w,
            s.max_speed_mps,
            s.max_lateral_accel_mps2,
            s.max_accel_mps2,
            s.max_decel_mps2,
            s.time_s,
        ]
    }

    fn same(
        what: &str,
        blocked: Result<Summary>,
        reference: std::result::Result<Vec<f64>, String>,
    ) -> bool {
        match (blocked, reference) {
            (Ok(s), Ok(r)) => {
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&figures(&s)), bits(&r), "{what}");
                true
            }
            (Err(b), Err(r)) => {
                assert_eq!(b.to_string(), r, "{what}");
                false
            }
            (b, r) => panic!("{what}: blocked {b:?}, one at a time {r:?}"),
        }
    }

    /// The blocked loop against the one at a time, bit for bit, on routes of
    /// elements and of waypoints, with speeds given squared (the summary's
    /// path) and as a profile (the trace's), with wind and odd wheelbases,
    /// on the plain and the wide variants; and with a bad speed, a
    /// standstill, a time that does not increase, or a speed or a segment
    /// curvature beyond the loss map at places around the block boundaries,
    /// where the same error must come first.
    #[test]
    fn blocks_give_the_loop_one_segment_at_a_time_bit_for_bit() {
        let map = LossMap::eco_mobility();
        let fast = Limits {
            max_speed_mps: 2.0 * map.max_speed_mps(),
            ..Limits::default()
        };
        let routes: Vec<_> = [0.0, 1.0]
            .into_iter()
            .flat_map(|waypoint_share| {
                synth::routes(
                    6,
                    21,
                    &SynthOptions {
                        min_length_m: 20.0,
                        max_length_m: 600.0,
                        waypoint_share,
                    },
                )
            })
            .collect();
        // and tracks of two and three segments, shorter than a block
        let short = crate::geometry::Route::from_elements(
            "short",
            vec![crate::geometry::Element::arc(
                1.0,
                20.0,
                crate::geometry::Direction::Left,
            )],
        );
        // evenly spaced, and spaced from the start with a last segment of its own length
        let tracks: Vec<_> = routes
            .iter()
            .flat_map(|route| [0.1, 0.37, 1.3].map(|step| (route, step)))
            .chain([(&short, 0.5), (&short, 0.33), (&short, 0.4)])
            .flat_map(|(route, step)| [Spacing::Even, Spacing::FromStart].map(|s| (route, step, s)))
            .collect();
        let (mut compared, mut errors) = (0usize, 0usize);
        // the map's errors met, by axis: the blocks' lookups stop at the
        // first pair outside, and the loop's own lookup names it
        let (mut too_fast, mut too_sharp) = (0usize, 0usize);
        let beyond_speed = (1.2 * map.max_speed_mps()).powi(2);
        let beyond_curvature = 1.5 * map.max_curvature_per_m();
        let mut run = || {
            for &(route, step, spacing) in &tracks {
                let track = route.sample_spaced(step, spacing).unwrap();
                let n = track.segment_count();
                for (wheelbase_m, headwind_mps) in [(2.5, 0.0), (0.7, 3.0), (9.1, -2.0)] {
                    let vehicle = Vehicle {
                        wheelbase_m,
                        ..Vehicle::eco_mobility()
                    };
                    for limits in [Limits::default(), fast] {
                        let mut v2 = Vec::new();
                        profile::minimum_time_squared_into(&track, &limits, &mut v2).unwrap();
                        let mut cases = vec![v2.clone()];
                        for k in [1, 5, 127, 128, 129, 255, 256, n / 2, n - 1, n] {
                            if k > n {
                                continue;
                            }
                            for bad in [f64::NAN, -1.0, f64::INFINITY] {
                                let mut c = v2.clone();
                                c[k] = bad;
                                cases.push(c);
                            }
                            if k < n {
                                let mut c = v2.clone();
                                (c[k], c[k + 1]) = (0.0, 0.0);
                                cases.push(c);
                            }
                            // a speed the profile allows, but the map does not hold
                            let mut c = v2.clone();
                            c[k] = beyond_speed;
                            cases.push(c);
                        }
                        // the blocked loop against the one at a time on `track`
                        // driven with `v2`: the reference's error, if any
                        let compare = |track: &Track, v2: &[f64], what: &str| {
                            let squared = Squared::new(track, v2);
                            let blocked = evaluate_driven(
                                track,
                                &squared,
                                &vehicle,
                                &map,
                                headwind_mps,
                                None::<&mut Trace>,
                            );
                            let reference =
                                one_at_a_time(track, &squared, &vehicle, &map, headwind_mps);
                            let error = reference.as_ref().err().cloned();
                            same(what, blocked, reference);
                            error
                        };
                        let mut count = |error: Option<String>| {
                            compared += 1;
                            let Some(e) = error else { return };
                            errors += 1;
                            too_fast += usize::from(e.contains("loss map's largest speed"));
                            too_sharp += usize::from(e.contains("loss map's smallest radius"));
                        };
                        for c in &cases {
                            count(compare(
                                &track,
                                c,
                                &format!("{} step {step} squared", route.id),
                            ));
                        }
                        // a segment's middle curvature beyond the map
                        for k in [1, 127, 128, 129, n / 2, n - 1] {
                            if k >= n {
                                continue;
                            }
                            let mut bent = track.clone();
                            bent.segment_curvature_per_m[k] = beyond_curvature;
                            count(compare(
                                &bent,
                                &v2,
                                &format!("{} step {step} bent at {k}", route.id),
                            ));
                        }
                        let p = profile::minimum_time(&track, &limits).unwrap();
                        let mut profiles = vec![p.clone()];
                        for k in [2, 128, 129, n / 2, n] {
                            if k > n {
                                continue;
                            }
                            let mut q = p.clone();
                            q.time_s[k] = q.time_s[k - 1];
                            profiles.push(q);
                        }
                        for q in &profiles {
                            let given = Given {
                                speed_mps: &q.speed_mps,
                                time_s: &q.time_s,
                            };
                            let what = format!("{} step {step} given", route.id);
                            let blocked = evaluate(&track, q, &vehicle, &map, headwind_mps, true)
                                .map(|e| e.summary);
                            let reference =
                                one_at_a_time(&track, &given, &vehicle, &map, headwind_mps);
                            compared += 1;
                            errors += usize::from(!same(&what, blocked, reference));
                        }
                    }
                }
            }
        };
        run();
        crate::arith::with_plain(&mut run);
        assert!(
            compared > 10_000 && errors > compared / 3 && too_fast > 100 && too_sharp > 100,
            "{compared} compared, {errors} errors, {too_fast} too fast, {too_sharp} too sharp"
        );
    }

    /// A trace's rows are the summary's segments: their powers times the
    /// segment times add up to the summary's energies.
    #[test]
    fn trace_rows_carry_the_blocks_powers() {
        let route = &synth::routes(1, 4, &SynthOptions::default())[0];
        let track = route.sample_spaced(0.1, Spacing::FromStart).unwrap();
        assert!(track.last_step_differs());
        let p = profile::minimum_time(&track, &Limits::default()).unwrap();
        let map = LossMap::eco_mobility();
        let ev = evaluate(&track, &p, &Vehicle::eco_mobility(), &map, 0.0, true).unwrap();
        let tr = ev.trace.unwrap();
        let mut net = 0.0;
        for i in 0..tr.len() - 1 {
            net += tr.power_traction_w[i] * (tr.t_s[i + 1] - tr.t_s[i]);
        }
        assert_eq!(net.to_bits(), ev.summary.energy_net_j.to_bits());
    }
}

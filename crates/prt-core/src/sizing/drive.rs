//! The drive characteristic: the forces and powers a route asks of the
//! drive, the rating that covers them, and the batch's force envelope over
//! speed.
//!
//! The moving RMS force is the largest RMS of F over any window of
//! `thermal_time_constant_s` inside the trip. F² is constant per segment,
//! so the window's integral is piecewise linear in where the window starts,
//! with corners where either end of the window meets a sample: its largest
//! value is at one of them, and a sweep with two pointers over the running
//! integral finds it in one pass.

use serde::Serialize;

use super::Segments;
use super::spec::DriveSpec;

/// The width of the envelope's speed bins, m/s: [0, 0.5), [0.5, 1.0), ...
pub const ENVELOPE_BIN_MPS: f64 = 0.5;

/// Relative slack of the coverage test, so that the rating derived from a
/// segment's own figures always covers it.
const COVER_SLACK: f64 = 1e-9;

/// What a route asks of the drive, and the rating suggested for it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DriveFigures {
    /// max F, N.
    pub peak_motoring_force_n: f64,
    /// min F (negative while braking), N.
    pub peak_braking_force_n: f64,
    /// max P_T, W.
    pub peak_power_w: f64,
    /// sqrt(Σ F² dt / T), N.
    pub rms_force_n: f64,
    /// The largest RMS of F over a window of thermal_time_constant_s (the
    /// whole trip if it is shorter), N.
    pub max_moving_rms_force_n: f64,
    /// margin × peak_motoring_force_n, N.
    pub rated_force_n: f64,
    /// margin × peak_power_w, W.
    pub rated_power_w: f64,
    /// rated_power_w / rated_force_n, m/s: where F(v) = min(rated_force_n,
    /// rated_power_w / v) turns from constant force to constant power.
    /// None when the rated force is not positive.
    pub base_speed_mps: Option<f64>,
    /// Motoring segments the rated characteristic does not cover (only with
    /// a margin below 1): reported, never hidden.
    pub uncovered_segments: usize,
    /// Where the first of them starts, s from the departure.
    pub first_uncovered_t_s: Option<f64>,
}

/// The drive characteristic of a route's segments.
pub fn drive_figures(segments: &Segments<'_>, drive: &DriveSpec) -> DriveFigures {
    let n = segments.len();
    let (mut f_max, mut f_min, mut p_max) = (f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    // F² per segment and its running integral at each sample, for the moving window
    let mut f2 = Vec::with_capacity(n);
    let mut integral = Vec::with_capacity(n + 1);
    integral.push(0.0);
    let mut sum = 0.0;
    for seg in segments.iter() {
        let f = seg.force_n();
        f_max = f_max.max(f);
        f_min = f_min.min(f);
        p_max = p_max.max(seg.power_traction_w);
        f2.push(f * f);
        sum += f * f * seg.dt_s;
        integral.push(sum);
    }
    if n == 0 {
        (f_max, f_min, p_max) = (0.0, 0.0, 0.0);
    }
    let total_s = segments.time_s();
    let rms = if total_s > 0.0 {
        (sum / total_s).sqrt()
    } else {
        0.0
    };
    let moving = max_window_mean(
        segments.times_s(),
        &f2,
        &integral,
        drive.thermal_time_constant_s,
    )
    .map_or(rms, f64::sqrt);
    let rated_force_n = drive.margin * f_max;
    let rated_power_w = drive.margin * p_max;
    let (mut uncovered, mut first) = (0usize, None);
    // with a margin of at least 1 the rating is at least every segment's
    // force and power (rounding is monotone), so only a smaller one is looked at
    if drive.margin < 1.0 {
        for seg in segments.iter() {
            if seg.power_traction_w > 0.0 {
                let limit = rated_force_n.min(rated_power_w / seg.speed_mps);
                if seg.force_n() > limit * (1.0 + COVER_SLACK) {
                    uncovered += 1;
                    first.get_or_insert(seg.t0_s);
                }
            }
        }
    }
    DriveFigures {
        peak_motoring_force_n: f_max,
        peak_braking_force_n: f_min,
        peak_power_w: p_max,
        rms_force_n: rms,
        max_moving_rms_force_n: moving,
        rated_force_n,
        rated_power_w,
        base_speed_mps: (rated_force_n > 0.0).then(|| rated_power_w / rated_force_n),
        uncovered_segments: uncovered,
        first_uncovered_t_s: first,
    }
}

/// The largest mean of F² over a window of `window_s` inside the trip;
/// None when the trip is not longer than the window. `t` holds the sample
/// times, `f2` each segment's F², `integral` ∫ F² dt at each sample.
fn max_window_mean(t: &[f64], f2: &[f64], integral: &[f64], window_s: f64) -> Option<f64> {
    let n = f2.len();
    if n == 0 || t.len() != n + 1 || integral.len() != n + 1 {
        return None;
    }
    let (t0, t_end) = (t[0], t[n]);
    if !(t_end - t0 > window_s) {
        return None;
    }
    // the running integral at time x, with k the segment holding x
    let at = |k: usize, x: f64| integral[k] + f2[k] * (x - t[k]);
    let mut best = f64::NEG_INFINITY;
    // windows that start at a sample
    let mut k = 0;
    for (i, &before) in integral[..n].iter().enumerate() {
        let end = t[i] + window_s;
        if end > t_end {
            break;
        }
        while k + 1 < n && t[k + 1] <= end {
            k += 1;
        }
        best = best.max(at(k, end) - before);
    }
    // windows that end at a sample
    let mut k = 0;
    for (j, &until) in integral.iter().enumerate().skip(1) {
        let start = t[j] - window_s;
        if start < t0 {
            continue;
        }
        while k + 1 < n && t[k + 1] <= start {
            k += 1;
        }
        best = best.max(until - at(k, start));
    }
    Some(best.max(0.0) / window_s)
}

/// The `p`-th percentile (0..=100) of `values`, by linear interpolation
/// between the closest ranks (numpy's default); None when empty. Sorts them.
pub fn percentile(values: &mut [f64], p: f64) -> Option<f64> {
    if values.is_empty() {
        return None;
    }
    values.sort_unstable_by(f64::total_cmp);
    let h = (values.len() - 1) as f64 * p / 100.0;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(values.len() - 1);
    Some(values[lo] + (h - lo as f64) * (values[hi] - values[lo]))
}

/// One speed bin of the envelope, as the `--envelope` CSV has it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeRow {
    pub speed_bin_lo_mps: f64,
    pub speed_bin_hi_mps: f64,
    /// The largest force of the bin's motoring segments (P_T > 0), N.
    pub max_motoring_force_n: Option<f64>,
    /// The strongest braking force of its braking segments (P_T < 0): the
    /// most negative, N.
    pub max_braking_force_n: Option<f64>,
    /// The 95th percentile of its motoring segments' forces, by count, N.
    pub p95_motoring_force_n: Option<f64>,
    /// Every segment of the bin.
    pub segments: usize,
}

/// The force envelope over speed of every segment of every route added, in
/// bins of [`ENVELOPE_BIN_MPS`] of vm. It keeps each motoring force (8
/// bytes a motoring segment) for the exact percentile.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Envelope {
    bins: Vec<Bin>,
}

#[derive(Debug, Clone, Default, PartialEq)]
struct Bin {
    motoring_n: Vec<f64>,
    braking_min_n: Option<f64>,
    segments: usize,
}

impl Envelope {
    /// Adds a route's segments.
    pub fn add(&mut self, segments: &Segments<'_>) {
        for seg in segments.iter() {
            let k = (seg.speed_mps / ENVELOPE_BIN_MPS).floor() as usize;
            if k >= self.bins.len() {
                self.bins.resize_with(k + 1, Bin::default);
            }
            let bin = &mut self.bins[k];
            bin.segments += 1;
            let f = seg.force_n();
            if seg.power_traction_w > 0.0 {
                bin.motoring_n.push(f);
            } else if seg.power_traction_w < 0.0 {
                bin.braking_min_n = Some(bin.braking_min_n.map_or(f, |b| b.min(f)));
            }
        }
    }

    /// Adds another envelope's segments (a worker's part of the batch).
    pub fn merge(&mut self, other: Envelope) {
        if other.bins.len() > self.bins.len() {
            self.bins.resize_with(other.bins.len(), Bin::default);
        }
        for (mine, theirs) in self.bins.iter_mut().zip(other.bins) {
            mine.segments += theirs.segments;
            mine.motoring_n.extend(theirs.motoring_n);
            mine.braking_min_n = match (mine.braking_min_n, theirs.braking_min_n) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            };
        }
    }

    /// Every bin from 0 m/s to the fastest one with a segment, empty ones included.
    pub fn rows(self) -> Vec<EnvelopeRow> {
        self.bins
            .into_iter()
            .enumerate()
            .map(|(k, mut bin)| EnvelopeRow {
                speed_bin_lo_mps: k as f64 * ENVELOPE_BIN_MPS,
                speed_bin_hi_mps: (k + 1) as f64 * ENVELOPE_BIN_MPS,
                max_motoring_force_n: bin.motoring_n.iter().copied().reduce(f64::max),
                max_braking_force_n: bin.braking_min_n,
                p95_motoring_force_n: percentile(&mut bin.motoring_n, 95.0),
                segments: bin.segments,
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;

    use super::super::testing::{trace, trapezoid};
    use super::*;
    use crate::{Driving, Element, Route, Settings, evaluate_route};

    fn figures(tr: &crate::Trace, drive: &DriveSpec) -> DriveFigures {
        drive_figures(&Segments::of(tr, "t").unwrap(), drive)
    }

    /// A flat straight driven at minimum time: in the acceleration phase
    /// F = m k_W a + W_C(v), with W_C(v) = ρ S_0 c_x v² + P_loss(v, 0) / v.
    #[test]
    fn trapezoid_force_is_inertia_plus_resistance() {
        let settings = Settings::default();
        let route = Route::from_elements("flat", vec![Element::line(300.0)]);
        let tr = evaluate_route(&route, &settings, &Driving::MinimumTime, true)
            .unwrap()
            .trace
            .unwrap();
        let segments = Segments::of(&tr, "flat").unwrap();
        let (veh, map) = (&settings.vehicle, &settings.loss_map);
        let a = settings.limits.max_accel_mps2;
        let mut checked = 0;
        for (i, seg) in segments.iter().enumerate() {
            // the acceleration phase, short of the top speed
            if tr.speed_mps[i + 1] >= settings.limits.max_speed_mps - 1e-9 {
                break;
            }
            let v = seg.speed_mps;
            let resistance_n =
                veh.drag_factor_kgpm() * v * v + map.power_loss_w(v, 0.0).unwrap() / v;
            assert_relative_eq!(
                seg.force_n(),
                veh.effective_mass_kg() * a + resistance_n,
                max_relative = 1e-9
            );
            checked += 1;
        }
        assert!(checked > 100, "{checked}");
        let d = figures(&tr, &DriveSpec::default());
        assert!(d.peak_motoring_force_n >= veh.effective_mass_kg() * a);
        assert!(d.peak_braking_force_n < -0.5 * veh.effective_mass_kg() * a);
        assert_eq!(d.uncovered_segments, 0);
    }

    /// The RMS of the hand trapezoid: 10 s each of 1100 N, 100 N and −900 N.
    #[test]
    fn rms_force_by_hand() {
        let tr = trapezoid(0.5);
        let d = figures(&tr, &DriveSpec::default());
        let rms = ((1100.0f64.powi(2) + 100.0f64.powi(2) + 900.0f64.powi(2)) / 3.0).sqrt();
        assert_relative_eq!(d.rms_force_n, rms, max_relative = 1e-12);
        assert_relative_eq!(d.peak_motoring_force_n, 1100.0, max_relative = 1e-12);
        assert_relative_eq!(d.peak_braking_force_n, -900.0, max_relative = 1e-12);
        // the cruise's P_T = 100 N × 10 m/s is below the end of the ramp's 1100 × 9.75
        assert_relative_eq!(d.peak_power_w, 1100.0 * 9.75, max_relative = 1e-12);
        assert_relative_eq!(d.base_speed_mps.unwrap(), 9.75, max_relative = 1e-12);
        // a window of the whole trip or longer is the trip's RMS
        for tau in [30.0, 100.0] {
            let long = DriveSpec {
                thermal_time_constant_s: tau,
                ..DriveSpec::default()
            };
            assert_relative_eq!(
                figures(&tr, &long).max_moving_rms_force_n,
                rms,
                max_relative = 1e-12
            );
        }
        // 10 s: the ramp alone; 15 s: the ramp and half the cruise, or half the cruise and the braking
        let moving = |tau: f64| {
            let drive = DriveSpec {
                thermal_time_constant_s: tau,
                ..DriveSpec::default()
            };
            figures(&tr, &drive).max_moving_rms_force_n
        };
        assert_relative_eq!(moving(10.0), 1100.0, max_relative = 1e-12);
        let ramp_and_cruise = ((1100.0f64.powi(2) * 10.0 + 100.0f64.powi(2) * 5.0) / 15.0).sqrt();
        assert_relative_eq!(moving(15.0), ramp_and_cruise, max_relative = 1e-12);
        // 4.25 s: off the samples' grid, still inside the ramp
        assert_relative_eq!(moving(4.25), 1100.0, max_relative = 1e-12);
        // a margin below 1 leaves the peak segments uncovered, and says so
        let low = DriveSpec {
            margin: 0.99,
            ..DriveSpec::default()
        };
        let d = figures(&tr, &low);
        assert_eq!(d.uncovered_segments, 20);
        assert_eq!(d.first_uncovered_t_s, Some(0.0));
    }

    /// Forces of 10, 30, 20 and 0 N for 1 s each: the best window of 2 s
    /// holds the 30 N and the 20 N, whichever way it slides.
    #[test]
    fn moving_window_sees_every_placement() {
        let tr = trace(&[
            (1.0, 5.0, 5.0, 10.0),
            (1.0, 5.0, 5.0, 30.0),
            (1.0, 5.0, 5.0, 20.0),
            (1.0, 5.0, 5.0, 0.0),
        ]);
        let drive = DriveSpec {
            thermal_time_constant_s: 2.0,
            ..DriveSpec::default()
        };
        let d = figures(&tr, &drive);
        assert_relative_eq!(
            d.max_moving_rms_force_n,
            ((900.0 + 400.0) / 2.0f64).sqrt(),
            max_relative = 1e-12
        );
        // 0 N for 1 s, 10 N for 0.5 s, 30 N for 1 s, a window of 1.2 s:
        // best where it ends at the arrival, 0.2 s × 10² + 1 s × 30²
        let tr = trace(&[
            (1.0, 5.0, 5.0, 0.0),
            (0.5, 5.0, 5.0, 10.0),
            (1.0, 5.0, 5.0, 30.0),
        ]);
        let drive = DriveSpec {
            thermal_time_constant_s: 1.2,
            ..DriveSpec::default()
        };
        let d = figures(&tr, &drive);
        assert_relative_eq!(
            d.max_moving_rms_force_n,
            (920.0 / 1.2f64).sqrt(),
            max_relative = 1e-12
        );
    }

    #[test]
    fn percentile_is_numpys_linear() {
        // numpy.percentile([1, 2, 3, 4, 5], 95) == 4.8; ([7], 95) == 7
        assert_relative_eq!(
            percentile(&mut [5.0, 1.0, 4.0, 2.0, 3.0], 95.0).unwrap(),
            4.8,
            max_relative = 1e-12
        );
        assert_eq!(percentile(&mut [7.0], 95.0), Some(7.0));
        assert_eq!(percentile(&mut [], 95.0), None);
        // numpy.percentile(range(100, 120), 95) == 118.05
        let mut v: Vec<f64> = (100..120).rev().map(f64::from).collect();
        assert_relative_eq!(
            percentile(&mut v, 95.0).unwrap(),
            118.05,
            max_relative = 1e-12
        );
    }

    /// The hand trapezoid in 0.5 s segments: ramp and braking put one
    /// motoring and one braking segment into each bin below 10 m/s (vm =
    /// 0.25, 0.75, ...); the cruise, here with forces 100 + k N, fills the
    /// bin [10, 10.5).
    #[test]
    fn envelope_bins_by_hand() {
        let mut segs = Vec::new();
        for k in 0..20 {
            segs.push((0.5, 0.5 * k as f64, 0.5 * (k + 1) as f64, 1100.0));
        }
        for k in 0..20 {
            segs.push((0.5, 10.0, 10.0, 100.0 + k as f64));
        }
        for k in 0..20 {
            segs.push((
                0.5,
                10.0 - 0.5 * k as f64,
                10.0 - 0.5 * (k + 1) as f64,
                -900.0,
            ));
        }
        let tr = trace(&segs);
        let mut env = Envelope::default();
        env.add(&Segments::of(&tr, "t").unwrap());
        let rows = env.rows();
        assert_eq!(rows.len(), 21);
        for (k, row) in rows.iter().enumerate().take(20) {
            assert_eq!(
                (row.speed_bin_lo_mps, row.speed_bin_hi_mps),
                (0.5 * k as f64, 0.5 * (k + 1) as f64)
            );
            assert_eq!(row.segments, 2);
            assert_relative_eq!(
                row.max_motoring_force_n.unwrap(),
                1100.0,
                max_relative = 1e-12
            );
            assert_relative_eq!(
                row.p95_motoring_force_n.unwrap(),
                1100.0,
                max_relative = 1e-12
            );
            assert_relative_eq!(
                row.max_braking_force_n.unwrap(),
                -900.0,
                max_relative = 1e-12
            );
        }
        let top = &rows[20];
        assert_eq!((top.speed_bin_lo_mps, top.segments), (10.0, 20));
        assert_relative_eq!(
            top.max_motoring_force_n.unwrap(),
            119.0,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            top.p95_motoring_force_n.unwrap(),
            118.05,
            max_relative = 1e-12
        );
        assert_eq!(top.max_braking_force_n, None);
        // two halves merged are the whole
        let (mut a, mut b) = (Envelope::default(), Envelope::default());
        a.add(&Segments::of(&trace(&segs[..30]), "a").unwrap());
        b.add(&Segments::of(&trace(&segs[30..]), "b").unwrap());
        a.merge(b);
        let merged = a.rows();
        assert_eq!(merged.len(), 21);
        assert_relative_eq!(
            merged[20].p95_motoring_force_n.unwrap(),
            118.05,
            max_relative = 1e-12
        );
        assert_eq!(merged.iter().map(|r| r.segments).sum::<usize>(), 60);
    }
}

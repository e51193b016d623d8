//! A pod's sampled track with what a step reads from it, worked out once
//! per route: the yaw window's body curvature at every sample, the speed
//! limit and the minimum-time profile, and whether the loss map covers the
//! whole track.

use crate::Settings;
use crate::error::Result;
use crate::geometry::{Route, Track};
use crate::power::YawWindow;
use crate::profile;

/// What a step reads at sample j, side by side so that a step's lookups
/// fall on one cache line, two rows to a line (pods spread over long routes
/// would otherwise miss the cache once per column).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(align(32))]
pub(crate) struct Row {
    pub z_m: f64,
    /// ω / v: [`YawWindow::curvature_per_m`], as the evaluation's kinetic
    /// energy reads it.
    pub body_curvature_per_m: f64,
    pub curvature_per_m: f64,
    /// Of segment j (from sample j to j + 1); the last row repeats the last segment's.
    pub segment_curvature_per_m: f64,
}

/// Rows by sample index: a track's, or the copy of one segment's that a
/// pod keeps ([`super::near::Window`]), read by the same functions.
pub(crate) trait Rows {
    fn row(&self, j: usize) -> &Row;
}

impl Rows for [Row] {
    #[inline(always)]
    fn row(&self, j: usize) -> &Row {
        &self[j]
    }
}

/// A per-sample value at `at`, linear between samples; the sample's own
/// value where `w = 0`.
#[inline(always)]
pub(crate) fn sample_value<R: Rows + ?Sized>(r: &R, at: At, value: impl Fn(&Row) -> f64) -> f64 {
    if at.w == 0.0 {
        value(r.row(at.j))
    } else {
        (1.0 - at.w) * value(r.row(at.j)) + at.w * value(r.row(at.j + 1))
    }
}

/// The signed curvature at `at` for the loss map: piecewise linear
/// through the sample curvatures and each segment's middle value, so the
/// middle of a segment gives exactly that segment's value.
#[inline(always)]
pub(crate) fn loss_curvature_per_m<R: Rows + ?Sized>(r: &R, at: At) -> f64 {
    let here = r.row(at.j);
    if at.w == 0.0 {
        // at a sample (the end's only there)
        return here.curvature_per_m;
    }
    let u = 2.0 * at.w;
    if u < 1.0 {
        (1.0 - u) * here.curvature_per_m + u * here.segment_curvature_per_m
    } else {
        let u = u - 1.0;
        (1.0 - u) * here.segment_curvature_per_m + u * r.row(at.j + 1).curvature_per_m
    }
}

/// A route's track as the fleet steps pods along it.
#[derive(Debug, Clone)]
pub(crate) struct PodTrack {
    pub track: Track,
    /// Per sample: the columns a step reads.
    pub rows: Vec<Row>,
    /// The speed limit squared at each sample ([`profile::speed_limit_squared`]).
    pub limit_speed2: Vec<f64>,
    /// The minimum-time profile's speed at each sample.
    pub minimum_time_speed_mps: Vec<f64>,
    /// Whether every segment's sharpest curvature is inside the loss map,
    /// so a step need not look at them one by one.
    pub covered: bool,
}

/// Where an arc length falls on a track: sample `j` and the fraction `w`
/// of the step beyond it; `w` is 0 exactly at a sample, and `j` is the
/// last sample only there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct At {
    pub j: usize,
    pub w: f64,
}

impl PodTrack {
    /// Samples `route` as the minimum-time evaluation does (without
    /// positions, at the settings' step and the route's spacing) and works
    /// out the columns a step reads.
    pub fn new(route: &Route, settings: &Settings) -> Result<PodTrack> {
        let track = route
            .prepare()?
            .sample_without_positions(settings.step_m, route.minimum_time_spacing())?;
        let yaw = YawWindow::new(&track, settings.vehicle.wheelbase_m);
        let n = track.segment_count();
        let rows = (0..=n)
            .map(|j| {
                let segment = j.min(n - 1);
                Row {
                    z_m: track.z_m[j],
                    body_curvature_per_m: yaw.curvature_per_m(j),
                    curvature_per_m: track.curvature_per_m[j],
                    segment_curvature_per_m: track.segment_curvature_per_m[segment],
                }
            })
            .collect();
        let limit_speed2 = profile::speed_limit_squared(&track, &settings.limits);
        let minimum_time_speed_mps = profile::minimum_time(&track, &settings.limits)?.speed_mps;
        let map = &settings.loss_map;
        let covered = track
            .segment_max_curvature_per_m
            .iter()
            .all(|&k| map.covers_curvature(k));
        Ok(PodTrack {
            track,
            rows,
            limit_speed2,
            minimum_time_speed_mps,
            covered,
        })
    }

    pub fn length_m(&self) -> f64 {
        self.track.length_m
    }

    pub fn segment_count(&self) -> usize {
        self.track.segment_count()
    }

    /// Where `s_m` (inside the track) falls. A sample's own arc length
    /// ([`Track::s_at`]) is found as that sample with `w = 0`, whatever the
    /// rounding of `s / step`, so a step between two samples reads their
    /// columns as the evaluation does.
    #[inline(always)]
    pub fn locate(&self, s_m: f64) -> At {
        let t = &self.track;
        let n = t.segment_count();
        if !(s_m > 0.0) {
            return At { j: 0, w: 0.0 };
        }
        if s_m >= t.length_m {
            return At { j: n, w: 0.0 };
        }
        // the quotient is at most one off the sample below s
        let mut j = ((s_m / t.step_m) as usize).min(n - 1);
        if s_m < t.s_at(j) {
            j -= 1;
        } else if s_m >= t.s_at(j + 1) {
            j += 1;
        }
        At {
            j,
            w: (s_m - t.s_at(j)) / t.segment_length_m(j),
        }
    }

    /// A per-sample value at `at`, linear between samples; the sample's
    /// own value where `w = 0`.
    #[inline(always)]
    pub fn sample_value(&self, at: At, value: impl Fn(&Row) -> f64) -> f64 {
        sample_value(&self.rows[..], at, value)
    }

    /// The sharpest curvature (magnitude) on the segments a stretch from
    /// `a` to `b` (`a` not after `b`) covers; the segment under `a` when
    /// the stretch is a point.
    pub fn sharpest_per_m(&self, a: At, b: At) -> f64 {
        let n = self.segment_count();
        let first = a.j.min(n - 1);
        // a stretch ending at a sample does not reach into the segment beyond it
        let last = if b.w == 0.0 {
            b.j.saturating_sub(1)
        } else {
            b.j
        }
        .max(first)
        .min(n - 1);
        self.track.segment_max_curvature_per_m[first..=last]
            .iter()
            .fold(0.0f64, |m, &k| m.max(k))
    }

    /// The speed limit at `s_m` (clamped to the track), m/s: at a sample,
    /// its [`profile::speed_limit_squared`] value; between two samples the
    /// lower of theirs, and no more than the top speed of a zone that
    /// holds `s_m` (one shorter than a step holds no sample).
    pub fn speed_limit_mps(&self, s_m: f64) -> f64 {
        let s = s_m.clamp(0.0, self.length_m());
        let at = self.locate(s);
        let u = &self.limit_speed2;
        let mut v2 = if at.w == 0.0 {
            u[at.j]
        } else {
            u[at.j].min(u[at.j + 1])
        };
        for z in &self.track.speed_zones {
            if z.start_m <= s && s <= z.end_m {
                v2 = v2.min(z.max_speed_mps * z.max_speed_mps);
            }
        }
        v2.sqrt()
    }

    /// The minimum-time profile's speed at `s_m` (clamped to the track),
    /// m/s: the sample's at a sample, and between samples v² linear in s
    /// (the profile's constant acceleration over a segment).
    pub fn minimum_time_speed_mps(&self, s_m: f64) -> f64 {
        let at = self.locate(s_m.clamp(0.0, self.length_m()));
        let v = &self.minimum_time_speed_mps;
        if at.w == 0.0 {
            v[at.j]
        } else {
            let (a, b) = (v[at.j] * v[at.j], v[at.j + 1] * v[at.j + 1]);
            ((1.0 - at.w) * a + at.w * b).sqrt()
        }
    }
}

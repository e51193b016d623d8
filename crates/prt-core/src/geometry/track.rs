//! A centerline sampled at a uniform step: the columns the profile and the
//! power evaluation read, and how many segments a route gets.

use super::route::SpeedZone;
use super::{MAX_LENGTH_M, MAX_SEGMENTS};
use crate::error::{Error, ErrorKind, Result, RouteId};

/// A centerline sampled at a uniform arc-length step.
///
/// Per sample (n + 1 of them, s = 0 … length): position, heading, curvature,
/// grade. Per segment (n of them, between samples i and i + 1): the curvature
/// at the segment's middle, which the loss-map lookup uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Track {
    pub route_id: String,
    pub length_m: f64,
    /// The step actually used: length / n.
    pub step_m: f64,
    pub s_m: Vec<f64>,
    /// Plan position; empty if sampled with [`Route::sample_without_positions`](super::Route::sample_without_positions).
    pub x_m: Vec<f64>,
    pub y_m: Vec<f64>,
    pub z_m: Vec<f64>,
    pub heading_rad: Vec<f64>,
    /// Signed curvature; at a joint between elements, the element that begins there.
    pub curvature_per_m: Vec<f64>,
    /// |curvature| for the speed limit: at a joint with a jump, the larger of
    /// the two sides; a joint between two samples counts at both of them, so
    /// a short sharp element between samples is not missed.
    pub limit_curvature_per_m: Vec<f64>,
    /// Grade dz/ds; at a joint, the element that begins there.
    pub grade: Vec<f64>,
    /// Signed curvature at the middle of each segment.
    pub segment_curvature_per_m: Vec<f64>,
    /// The largest |curvature| on each segment (ends, middle, joints inside).
    pub segment_max_curvature_per_m: Vec<f64>,
    /// Stretches with a lower top speed than the limits'.
    pub speed_zones: Vec<SpeedZone>,
}

impl Track {
    pub fn sample_count(&self) -> usize {
        self.z_m.len()
    }

    pub fn segment_count(&self) -> usize {
        self.z_m.len() - 1
    }

    /// Arc length at sample `i`: `s_m[i]`, also where `s_m` is not kept.
    #[inline]
    pub fn s_at(&self, i: usize) -> f64 {
        let n = self.segment_count();
        if i == n {
            self.length_m
        } else {
            // as the sampling grid has it: sample i is grid point 2 i at a half step
            (2 * i) as i64 as f64 * (self.step_m / 2.0)
        }
    }

    /// Empties the columns for `n` segments, keeping their allocations.
    pub(super) fn reset(
        &mut self,
        route_id: &str,
        length_m: f64,
        n: usize,
        positions: bool,
        trace: bool,
    ) {
        self.route_id.clear();
        self.route_id.push_str(route_id);
        self.length_m = length_m;
        self.step_m = length_m / n as f64;
        for (column, wanted) in [
            (&mut self.s_m, trace),
            (&mut self.x_m, positions),
            (&mut self.y_m, positions),
            (&mut self.z_m, true),
            (&mut self.heading_rad, true),
            (&mut self.curvature_per_m, trace),
            (&mut self.limit_curvature_per_m, true),
            (&mut self.grade, trace),
        ] {
            column.clear();
            if wanted {
                column.reserve(n + 1);
            }
        }
        for column in [
            &mut self.segment_curvature_per_m,
            &mut self.segment_max_curvature_per_m,
        ] {
            column.clear();
            column.reserve(n);
        }
        self.speed_zones.clear();
    }

    /// Heading at any s (clamped to the route), linear between samples.
    pub fn heading_at(&self, s_m: f64) -> f64 {
        let s = s_m.clamp(0.0, self.length_m);
        let n = self.segment_count();
        let f = s / self.step_m;
        let i = (f.floor() as usize).min(n - 1);
        let t = f - i as f64;
        (1.0 - t) * self.heading_rad[i] + t * self.heading_rad[i + 1]
    }
}

/// The number of segments for a route of `length_m` at `step_m`.
pub(super) fn segment_count(route: &str, length_m: f64, step_m: f64) -> Result<usize> {
    let bad = |reason| {
        Error::from(ErrorKind::InvalidStep {
            route: RouteId::from(route),
            step_m,
            length_m,
            reason,
        })
    };
    if !(step_m.is_finite() && step_m > 0.0) {
        return Err(bad("must be finite and positive"));
    }
    if !(length_m.is_finite() && length_m <= MAX_LENGTH_M) {
        return Err(ErrorKind::RouteTooLong {
            route: RouteId::from(route),
            length_m,
            max_length_m: MAX_LENGTH_M,
        }
        .into());
    }
    let n = (length_m / step_m).round();
    if n < 2.0 {
        return Err(bad(
            "must be at most half the route length, so the route has two segments or more",
        ));
    }
    if n > MAX_SEGMENTS as f64 {
        return Err(bad(
            "gives more than 10 million segments; use a larger step",
        ));
    }
    Ok(n as usize)
}

#[cfg(test)]
mod tests {
    use crate::geometry::{Element, Route};
    use approx::assert_relative_eq;

    #[test]
    fn line_samples_round_so_the_end_is_a_sample() {
        let t = Route::from_elements("r", vec![Element::line(10.04)])
            .sample(0.1)
            .unwrap();
        assert_eq!(t.segment_count(), 100); // 100.4 rounds to 100
        assert_eq!(*t.s_m.last().unwrap(), 10.04);
        assert_relative_eq!(t.step_m, 0.1004, max_relative = 1e-12);
        assert_relative_eq!(*t.x_m.last().unwrap(), 10.04, max_relative = 1e-12);
        assert!(t.curvature_per_m.iter().all(|&k| k == 0.0));
    }
}

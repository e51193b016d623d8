//! A centerline sampled at a step: the columns the profile and the power
//! evaluation read, how the samples are spaced, and how many segments a
//! route gets.

use super::route::SpeedZone;
use super::{MAX_LENGTH_M, MAX_SEGMENTS};
use crate::error::{Error, ErrorKind, Result, RouteId};

/// How a route's samples are spaced along it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Spacing {
    /// n equal steps of length / n, n the nearest whole number to
    /// length / step: every step close to the one asked for.
    #[default]
    Even,
    /// Steps of exactly the one asked for from the start, and a last one of
    /// what remains (between a half and one and a half steps). Routes that
    /// share a start then share their samples up to where they part, which
    /// lets a batch evaluate routes from one station together; station-pair
    /// and link routes driven in minimum time are sampled so.
    FromStart,
}

/// A centerline sampled along its arc length.
///
/// Per sample (n + 1 of them, s = 0 … length): position, heading, curvature,
/// grade. Per segment (n of them, between samples i and i + 1): the curvature
/// at the segment's middle, which the loss-map lookup uses.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Track {
    pub route_id: String,
    pub length_m: f64,
    /// The step between samples: length / n when evenly spaced, the step
    /// asked for when spaced from the start.
    pub step_m: f64,
    /// The last segment's length: `step_m` when evenly spaced, what remains
    /// after n − 1 steps when spaced from the start.
    pub last_step_m: f64,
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
        grid: (Spacing, f64),
        positions: bool,
        trace: bool,
    ) {
        self.set_shape(route_id, length_m, n, grid);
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

    /// Keeps the first `samples` samples, `middles` segment middles and
    /// `zones` speed zones (the previous route's, which shared them) for a
    /// route of `n` segments, whose sampling goes on from there.
    pub(super) fn resume(
        &mut self,
        route_id: &str,
        length_m: f64,
        n: usize,
        grid: (Spacing, f64),
        (samples, middles): (usize, usize),
        zones: usize,
    ) {
        self.set_shape(route_id, length_m, n, grid);
        for column in [
            &mut self.z_m,
            &mut self.heading_rad,
            &mut self.limit_curvature_per_m,
        ] {
            column.truncate(samples);
            column.reserve((n + 1).saturating_sub(samples));
        }
        self.segment_curvature_per_m.truncate(middles);
        self.segment_curvature_per_m
            .reserve(n.saturating_sub(middles));
        self.segment_max_curvature_per_m.reserve(n);
        self.speed_zones.truncate(zones);
    }

    /// Sets the route's id, length and steps for `n` segments.
    fn set_shape(&mut self, route_id: &str, length_m: f64, n: usize, grid: (Spacing, f64)) {
        self.route_id.clear();
        self.route_id.push_str(route_id);
        self.length_m = length_m;
        match grid {
            (Spacing::Even, _) => {
                self.step_m = length_m / n as f64;
                self.last_step_m = self.step_m;
            }
            (Spacing::FromStart, step_m) => {
                self.step_m = step_m;
                // the same value as s_at(n) - s_at(n - 1)
                self.last_step_m = length_m - (2 * (n - 1)) as i64 as f64 * (step_m / 2.0);
            }
        }
    }

    /// Whether the last segment is shorter or longer than the others.
    #[inline]
    pub fn last_step_differs(&self) -> bool {
        self.last_step_m != self.step_m
    }

    /// The length of segment `i`.
    #[inline]
    pub fn segment_length_m(&self, i: usize) -> f64 {
        if i + 1 == self.segment_count() {
            self.last_step_m
        } else {
            self.step_m
        }
    }

    /// Heading at any s (clamped to the route), linear between samples.
    pub fn heading_at(&self, s_m: f64) -> f64 {
        let s = s_m.clamp(0.0, self.length_m);
        let n = self.segment_count();
        let f = s / self.step_m;
        let i = (f.floor() as usize).min(n - 1);
        let t = if i + 1 == n && self.last_step_differs() {
            (s - self.s_at(i)) / self.last_step_m
        } else {
            f - i as f64
        };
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

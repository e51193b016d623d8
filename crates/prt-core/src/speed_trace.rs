//! A driving given from outside: a simulator's or a measurement's speed
//! trace, checked, and mapped onto a track's samples.
//!
//! A trace is data, so the limits are not enforced on it (the summary
//! reports how far it goes beyond them); the loss map's range is, as for
//! any driving, when its powers are evaluated.

use serde::{Deserialize, Serialize};

use crate::error::{ErrorKind, Result, RouteId};
use crate::geometry::Track;
use crate::profile::{Profile, arrival_times};

/// Speed against time or against distance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged, deny_unknown_fields)]
pub enum SpeedTrace {
    /// Speed against distance travelled from the first stop.
    Distance { s_m: Vec<f64>, speed_mps: Vec<f64> },
    /// Speed against time; the distance is its trapezoidal integral.
    Time { t_s: Vec<f64>, speed_mps: Vec<f64> },
}

/// A trace's distance may differ from the route length by this much, m, or
/// by [`TRACE_LENGTH_TOLERANCE`] of the length where that is more: a GPS or
/// odometer log of a real run ends a little short or long, and a trace
/// beyond both is the wrong route's.
pub const TRACE_LENGTH_TOLERANCE_M: f64 = 1.0;
/// The relative part of the distance tolerance: 0.005 is 0.5 %.
pub const TRACE_LENGTH_TOLERANCE: f64 = 0.005;

/// How far a trace's distance may differ from a route of `length_m`, m.
pub fn trace_length_tolerance_m(length_m: f64) -> f64 {
    TRACE_LENGTH_TOLERANCE_M.max(TRACE_LENGTH_TOLERANCE * length_m)
}

/// The axis of a trace given as named columns (a JSON object, a Python
/// dict), from its keys: `"t_s"` or `"s_m"`, beside `"speed_mps"`; else
/// what is wrong with the keys, as the input's message says it.
pub fn axis_of_keys<'a>(
    keys: impl IntoIterator<Item = &'a str> + Clone,
) -> std::result::Result<&'static str, String> {
    let has = |key: &str| keys.clone().into_iter().any(|k| k == key);
    let axis = match (has("t_s"), has("s_m")) {
        (true, false) => "t_s",
        (false, true) => "s_m",
        _ => {
            return Err("give exactly one of t_s (against time) and s_m (against distance)".into());
        }
    };
    if let Some(other) = keys
        .into_iter()
        .find(|k| !["t_s", "s_m", "speed_mps"].contains(k))
    {
        return Err(format!(
            "unknown key {other:?}; the keys are t_s or s_m, and speed_mps"
        ));
    }
    Ok(axis)
}

impl SpeedTrace {
    /// The trace of columns named by [`axis_of_keys`]: against time for
    /// `"t_s"`, against distance otherwise.
    pub fn from_columns(axis: &str, axis_values: Vec<f64>, speed_mps: Vec<f64>) -> SpeedTrace {
        if axis == "t_s" {
            SpeedTrace::Time {
                t_s: axis_values,
                speed_mps,
            }
        } else {
            SpeedTrace::Distance {
                s_m: axis_values,
                speed_mps,
            }
        }
    }

    /// The name of the axis column, `"t_s"` or `"s_m"`, and the two columns.
    pub fn columns(&self) -> (&'static str, &[f64], &[f64]) {
        match self {
            SpeedTrace::Distance { s_m, speed_mps } => ("s_m", s_m, speed_mps),
            SpeedTrace::Time { t_s, speed_mps } => ("t_s", t_s, speed_mps),
        }
    }

    /// Checks the trace of `route` sample by sample: columns of one length,
    /// at least two samples, a finite axis that increases, speeds finite and
    /// not negative. Each error names the route and the sample's index.
    pub fn validate(&self, route: &str) -> Result<()> {
        let route = || RouteId::from(route);
        let (axis_name, axis, speed) = self.columns();
        if axis.len() != speed.len() {
            return Err(ErrorKind::TraceLength {
                route: route(),
                axis: axis_name,
                axis_values: axis.len(),
                speed_values: speed.len(),
            }
            .into());
        }
        if axis.len() < 2 {
            return Err(ErrorKind::TraceTooShort {
                route: route(),
                points: axis.len(),
            }
            .into());
        }
        for (k, (&x, &v)) in axis.iter().zip(speed).enumerate() {
            if !x.is_finite() {
                return Err(ErrorKind::TraceNonFinite {
                    route: route(),
                    field: axis_name,
                    index: k,
                    value: x,
                }
                .into());
            }
            if !(v.is_finite() && v >= 0.0) {
                return Err(ErrorKind::TraceSpeed {
                    route: route(),
                    index: k,
                    value: v,
                }
                .into());
            }
            if k > 0 && x <= axis[k - 1] {
                return Err(ErrorKind::TraceNotIncreasing {
                    route: route(),
                    field: axis_name,
                    index: k,
                    value: x,
                    previous: axis[k - 1],
                }
                .into());
            }
        }
        Ok(())
    }

    /// The distance from the first sample at each sample, with the speed
    /// there; a run at standstill (no distance gained) is one point.
    fn distance_points(&self) -> (Vec<f64>, Vec<f64>) {
        let (_, axis, speed) = self.columns();
        let mut dist = Vec::with_capacity(axis.len());
        let mut vel = Vec::with_capacity(axis.len());
        let mut d = 0.0;
        for k in 0..axis.len() {
            if k > 0 {
                d = match self {
                    SpeedTrace::Distance { .. } => axis[k] - axis[0],
                    SpeedTrace::Time { .. } => {
                        d + 0.5 * (speed[k - 1] + speed[k]) * (axis[k] - axis[k - 1])
                    }
                };
            }
            if dist.last() == Some(&d) {
                continue;
            }
            dist.push(d);
            vel.push(speed[k]);
        }
        (dist, vel)
    }
}

/// Maps a speed trace onto the track's samples.
///
/// The trace's distance from its first sample must match the route length
/// to within [`trace_length_tolerance_m`], and is stretched to it exactly;
/// the speed at each sample is interpolated linearly in distance. Times
/// come from the speeds (`2 ds / (v[i] + v[i+1])`), so standing time inside
/// the trace is not part of `time_s`: at standstill there is no traction
/// power in this model.
pub fn from_trace(track: &Track, trace: &SpeedTrace) -> Result<Profile> {
    trace.validate(&track.route_id)?;
    let (dist, vel) = trace.distance_points();
    let covered = dist.last().copied().unwrap_or(0.0);
    let tolerance_m = trace_length_tolerance_m(track.length_m);
    if !((covered - track.length_m).abs() <= tolerance_m) || dist.len() < 2 {
        return Err(ErrorKind::TraceDistance {
            route: RouteId::from(track.route_id.as_str()),
            covered_m: covered,
            length_m: track.length_m,
            tolerance_m,
        }
        .into());
    }
    let stretch = track.length_m / covered;
    let mut speed_mps = Vec::with_capacity(track.sample_count());
    let mut k = 0;
    for i in 0..track.sample_count() {
        let x = track.s_at(i) / stretch;
        while k + 2 < dist.len() && dist[k + 1] <= x {
            k += 1;
        }
        let t = ((x - dist[k]) / (dist[k + 1] - dist[k])).clamp(0.0, 1.0);
        speed_mps.push((1.0 - t) * vel[k] + t * vel[k + 1]);
    }
    let time_s = arrival_times(track, &speed_mps)?;
    Ok(Profile { speed_mps, time_s })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::{Limits, minimum_time};
    use approx::assert_relative_eq;

    fn straight(length_m: f64, step_m: f64) -> Track {
        crate::geometry::Route::from_elements("s", vec![crate::Element::line(length_m)])
            .sample(step_m)
            .unwrap()
    }

    #[test]
    fn a_distance_trace_maps_onto_the_samples() {
        let track = straight(100.0, 0.1);
        // a constant 5 m/s, recorded every 2 m, with a 0.5 % short distance axis
        let s_m: Vec<f64> = (0..=50).map(|k| k as f64 * 2.0 * 0.995).collect();
        let speed_mps = vec![5.0; 51];
        let p = from_trace(&track, &SpeedTrace::Distance { s_m, speed_mps }).unwrap();
        assert!(p.speed_mps.iter().all(|&v| (v - 5.0).abs() < 1e-12));
        assert_relative_eq!(p.total_time_s(), 20.0, max_relative = 1e-12);
    }

    #[test]
    fn a_time_trace_integrates_to_distance() {
        let track = straight(100.0, 0.1);
        // the minimum-time trapezoid, as a simulator would log it at 10 ms, standing 3 s at the start
        let mut t_s = vec![];
        let mut speed_mps = vec![];
        let t_total = 100.0 / 10.0 + 10.0; // 20 s
        for k in 0..=2300 {
            let t = k as f64 * 0.01;
            let tt = (t - 3.0).max(0.0);
            let v = if tt < 10.0 {
                tt
            } else {
                (t_total - tt).clamp(0.0, 10.0)
            };
            t_s.push(t);
            speed_mps.push(v);
        }
        let p = from_trace(&track, &SpeedTrace::Time { t_s, speed_mps }).unwrap();
        let q = minimum_time(&track, &Limits::default()).unwrap();
        assert_relative_eq!(p.total_time_s(), q.total_time_s(), max_relative = 1e-3);
        for (a, b) in p.speed_mps.iter().zip(&q.speed_mps).skip(10).take(980) {
            assert!((a - b).abs() < 0.02, "{a} vs {b}");
        }
    }

    #[test]
    fn bad_traces_are_named() {
        let track = straight(100.0, 0.1);
        let err = |tr: SpeedTrace| from_trace(&track, &tr).unwrap_err().to_string();
        assert_eq!(
            err(SpeedTrace::Distance {
                s_m: vec![0.0, 50.0],
                speed_mps: vec![1.0]
            }),
            "route \"s\": speed trace: s_m has 2 values, speed_mps has 1"
        );
        assert_eq!(
            err(SpeedTrace::Distance {
                s_m: vec![0.0, 50.0, 40.0],
                speed_mps: vec![1.0; 3]
            }),
            "route \"s\": speed trace: s_m[2] = 40 does not increase from 50"
        );
        assert_eq!(
            err(SpeedTrace::Time {
                t_s: vec![0.0, 10.0],
                speed_mps: vec![1.0, -1.0]
            }),
            "route \"s\": speed trace: speed_mps[1] = -1 must be finite and not negative"
        );
        assert_eq!(
            err(SpeedTrace::Distance {
                s_m: vec![0.0, 50.0],
                speed_mps: vec![1.0; 2]
            }),
            "route \"s\": speed trace: it covers 50.000 m, the route is 100.000 m long (at most 1.000 m apart)"
        );
        let e = err(SpeedTrace::Distance {
            s_m: vec![0.0, 50.0, 100.0],
            speed_mps: vec![0.0, 0.0, 0.0],
        });
        assert_eq!(
            e,
            "route \"s\": the vehicle stands still between s = 0.00 m and s = 0.10 m, so it never arrives"
        );
    }

    /// The distance may be off by 1 m, or by 0.5 % on a route longer than
    /// 200 m; a hair beyond either is refused with both lengths.
    #[test]
    fn the_distance_tolerance_is_one_metre_or_half_a_percent() {
        for (length_m, off_m) in [(100.0, 1.0), (1000.0, 5.0)] {
            let track = straight(length_m, 0.5);
            let trace = |covered_m: f64| SpeedTrace::Distance {
                s_m: vec![0.0, covered_m],
                speed_mps: vec![5.0, 5.0],
            };
            for covered in [length_m - off_m, length_m + off_m] {
                let p = from_trace(&track, &trace(covered)).unwrap();
                assert_relative_eq!(p.total_time_s(), length_m / 5.0, max_relative = 1e-12);
            }
            for covered in [length_m - off_m * 1.001, length_m + off_m * 1.001] {
                let e = from_trace(&track, &trace(covered)).unwrap_err();
                assert_eq!(e.kind_name(), "TraceDistance");
                let text = e.to_string();
                assert!(text.contains(&format!("{length_m:.3} m long")), "{text}");
                assert!(
                    text.contains(&format!("at most {off_m:.3} m apart")),
                    "{text}"
                );
            }
        }
    }

    /// A trace of one sample, and one whose axis is not finite, name the sample.
    #[test]
    fn short_and_non_finite_traces_are_named() {
        let track = straight(100.0, 0.1);
        let err = |tr: SpeedTrace| from_trace(&track, &tr).unwrap_err().to_string();
        assert_eq!(
            err(SpeedTrace::Time {
                t_s: vec![0.0],
                speed_mps: vec![1.0]
            }),
            "route \"s\": speed trace: 1 point(s) given, at least 2 are needed"
        );
        assert_eq!(
            err(SpeedTrace::Time {
                t_s: vec![0.0, f64::NAN, 3.0],
                speed_mps: vec![1.0; 3]
            }),
            "route \"s\": speed trace: t_s[1] = NaN is not finite"
        );
    }
}

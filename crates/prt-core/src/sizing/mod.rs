//! Sizing from the duty cycles (the paper's further work): the drive
//! characteristic, the supercapacitor on a limited contactless supply, and
//! the substation that feeds a fleet.
//!
//! A route is sized from its per-segment series as [`Trace`] holds it: row
//! i's power P_T holds from `t_s[i]` to `t_s[i + 1]`, at the mean speed
//! vm = (v_i + v_{i+1}) / 2. Per segment:
//! - the force F = P_T / vm;
//! - the DC-link power P_dc = P_T / drive.efficiency when P_T > 0, else
//!   P_T × drive.regen_efficiency;
//! - S = supply.max_power_w × supply.efficiency, the most the supply gives
//!   the DC link.
//!
//! | file | what it holds |
//! | --- | --- |
//! | `spec` | the `"sizing"` input object ([`SizingSpec`]), its defaults and checks |
//! | `drive` | the drive characteristic of a route ([`DriveFigures`]) and the batch's [`Envelope`] |
//! | `supercap` | the sequent-peak deficit, the capacitance, the inverse supply ([`SupercapFigures`]) |
//! | `fleet` | dispatch, each pod's draw and the substation load ([`LoadSeries`], [`FleetFigures`], per section [`FleetLoad`]) |
//! | `duty` | a route's duty cycle through the evaluation's fast path: the four columns of a trace sizing reads |
//! | `batch` | a batch sized on the worker pool, the worst route of each figure ([`Sizer`]) |

mod batch;
mod drive;
mod duty;
mod fleet;
mod spec;
mod supercap;

use serde::Serialize;

use crate::error::{ErrorKind, Result, RouteId};
use crate::power::Trace;

pub use batch::{BatchSizing, SizedRoute, Sizer, SizingReport, Worst};
pub use drive::{DriveFigures, ENVELOPE_BIN_MPS, Envelope, EnvelopeRow, drive_figures, percentile};
pub use fleet::{
    FleetFigures, FleetLoad, LOAD_BIN_S, LoadFigures, LoadSeries, PodDraw, PodLoad, Schedule,
    SectionMap, pod_draw, pod_load,
};
pub use spec::{Departure, DriveSpec, FleetSpec, SizingSpec, SupercapSpec, SupplySpec};
pub use supercap::{
    SupercapFigures, TraceColumns, min_supply_power_w, supercap_figures, trace_columns,
};

/// One route's sizing: every figure under the name the JSON output gives it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RouteSizing {
    pub route_id: String,
    /// The trip's time, s.
    pub time_s: f64,
    #[serde(flatten)]
    pub drive: DriveFigures,
    #[serde(flatten)]
    pub supercap: SupercapFigures,
}

/// The keys of a [`RouteSizing`] as it serializes, in its order: what a
/// record of a failed route sets to null beside `route_id` and its error.
pub const ROUTE_SIZING_FIELDS: [&str; 22] = [
    "route_id",
    "time_s",
    "peak_motoring_force_n",
    "peak_braking_force_n",
    "peak_power_w",
    "rms_force_n",
    "max_moving_rms_force_n",
    "rated_force_n",
    "rated_power_w",
    "base_speed_mps",
    "uncovered_segments",
    "first_uncovered_t_s",
    "sc_energy_j",
    "sc_capacitance_f",
    "sc_peak_power_w",
    "sc_current_at_min_voltage_a",
    "esr_ok",
    "sc_final_deficit_j",
    "recharge_time_s",
    "min_supply_power_w",
    "resistor_energy_j",
    "no_sc_supply_power_w",
];

/// Sizes one driven route (its [`Trace`]) under `spec`, which must be
/// [valid](SizingSpec::validate). A supercapacitor of given capacitance
/// that the supply cannot keep from running empty, or a deficit a supply
/// of nothing never recharges, is the route's error.
pub fn size_route(trace: &Trace, route_id: &str, spec: &SizingSpec) -> Result<RouteSizing> {
    size_segments(&Segments::of(trace, route_id)?, spec)
}

/// [`size_route`] of segments already read.
pub fn size_segments(segments: &Segments<'_>, spec: &SizingSpec) -> Result<RouteSizing> {
    Ok(RouteSizing {
        route_id: segments.route_id().to_owned(),
        time_s: segments.time_s(),
        drive: drive_figures(segments, &spec.drive),
        supercap: supercap_figures(segments, spec)?,
    })
}

/// One segment of a driven trip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Its start, from the departure, s.
    pub t0_s: f64,
    pub dt_s: f64,
    /// The mean speed vm = (v_i + v_{i+1}) / 2, m/s.
    pub speed_mps: f64,
    pub power_traction_w: f64,
    /// Where it starts along the route, and its length, m.
    pub s0_m: f64,
    pub ds_m: f64,
}

impl Segment {
    /// F = P_T / vm, N.
    #[inline(always)]
    pub fn force_n(&self) -> f64 {
        self.power_traction_w / self.speed_mps
    }
}

/// A trace read as segments, checked once: times increasing and finite,
/// every segment moving (vm > 0, so that a force exists).
#[derive(Debug, Clone, Copy)]
pub struct Segments<'a> {
    trace: &'a Trace,
    route_id: &'a str,
}

impl<'a> Segments<'a> {
    /// The segments of `trace`; an error naming `route_id` where the
    /// vehicle stands still over a segment (no force can be had there).
    pub fn of(trace: &'a Trace, route_id: &'a str) -> Result<Segments<'a>> {
        let (t, v) = (&trace.t_s, &trace.speed_mps);
        let n = t.len();
        if v.len() != n || trace.power_traction_w.len() != n || trace.s_m.len() != n {
            return Err(ErrorKind::ProfileLength {
                route: RouteId::from(route_id),
                speeds: v.len(),
                times: n,
                samples: trace.power_traction_w.len(),
            }
            .into());
        }
        for i in 0..n.saturating_sub(1) {
            let dt = t[i + 1] - t[i];
            if !(dt > 0.0 && dt.is_finite()) {
                return Err(ErrorKind::ProfileNotIncreasing {
                    route: RouteId::from(route_id),
                    index: i + 1,
                    value: t[i + 1],
                    previous: t[i],
                }
                .into());
            }
            if !(v[i] + v[i + 1] > 0.0) {
                return Err(ErrorKind::Standstill {
                    route: RouteId::from(route_id),
                    s0_m: trace.s_m[i],
                    s1_m: trace.s_m[i + 1],
                }
                .into());
            }
        }
        Ok(Segments { trace, route_id })
    }

    /// The route the segments are of, which errors name.
    pub fn route_id(&self) -> &'a str {
        self.route_id
    }

    pub fn len(&self) -> usize {
        self.trace.t_s.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The sample times as the trace has them (from its first), s.
    pub fn times_s(&self) -> &'a [f64] {
        &self.trace.t_s
    }

    /// The trip's time T, s.
    pub fn time_s(&self) -> f64 {
        let t = &self.trace.t_s;
        match (t.first(), t.last()) {
            (Some(a), Some(b)) => b - a,
            _ => 0.0,
        }
    }

    /// Segment `i` (`i < len()`).
    #[inline(always)]
    pub fn get(&self, i: usize) -> Segment {
        let tr = self.trace;
        Segment {
            t0_s: tr.t_s[i] - tr.t_s[0],
            dt_s: tr.t_s[i + 1] - tr.t_s[i],
            speed_mps: 0.5 * (tr.speed_mps[i] + tr.speed_mps[i + 1]),
            power_traction_w: tr.power_traction_w[i],
            s0_m: tr.s_m[i],
            ds_m: tr.s_m[i + 1] - tr.s_m[i],
        }
    }

    pub fn iter(&self) -> impl Iterator<Item = Segment> + '_ {
        (0..self.len()).map(|i| self.get(i))
    }
}

/// P_dc: the DC-link power of a traction power, W.
#[inline(always)]
pub fn dc_link_power_w(power_traction_w: f64, drive: &DriveSpec) -> f64 {
    if power_traction_w > 0.0 {
        power_traction_w / drive.efficiency
    } else {
        power_traction_w * drive.regen_efficiency
    }
}

#[cfg(test)]
pub(crate) mod testing {
    //! Traces built by hand, for closed forms.

    use crate::power::Trace;

    /// A trace of segments `(dt_s, v0_mps, v1_mps, force_n)` in a row (each
    /// v0 the previous v1), P_T = F vm; the arrival row holds zero power.
    pub fn trace(segments: &[(f64, f64, f64, f64)]) -> Trace {
        let mut tr = Trace::default();
        let (mut t, mut s) = (0.0, 0.0);
        for &(dt, v0, v1, f) in segments {
            let vm = 0.5 * (v0 + v1);
            tr.t_s.push(t);
            tr.s_m.push(s);
            tr.speed_mps.push(v0);
            tr.power_traction_w.push(f * vm);
            t += dt;
            s += vm * dt;
        }
        let last = segments.last().map_or(0.0, |seg| seg.2);
        tr.t_s.push(t);
        tr.s_m.push(s);
        tr.speed_mps.push(last);
        tr.power_traction_w.push(0.0);
        tr
    }

    /// The trapezoid of the tests: 0 → 10 m/s at 1 m/s² in 10 s with
    /// F = 1100 N (1000 N of m k_W a, 100 N of resistance), 10 s of cruise
    /// at 10 m/s with F = 100 N, 10 s of braking to 0 with F = −900 N; in
    /// segments of `dt_s`.
    pub fn trapezoid(dt_s: f64) -> Trace {
        let n = (10.0 / dt_s).round() as usize;
        let mut segs = Vec::new();
        for k in 0..n {
            let (v0, v1) = (k as f64 * dt_s, (k + 1) as f64 * dt_s);
            segs.push((dt_s, v0, v1, 1100.0));
        }
        for _ in 0..n {
            segs.push((dt_s, 10.0, 10.0, 100.0));
        }
        for k in 0..n {
            let (v0, v1) = (10.0 - k as f64 * dt_s, 10.0 - (k + 1) as f64 * dt_s);
            segs.push((dt_s, v0, v1.max(0.0), -900.0));
        }
        trace(&segs)
    }
}

#[cfg(test)]
mod tests {
    use super::testing::trapezoid;
    use super::*;

    /// The field list is the record's keys, in order.
    #[test]
    fn the_field_list_is_the_records() {
        let r = size_route(&trapezoid(0.5), "t", &SizingSpec::default()).unwrap();
        let text = serde_json::to_string(&r).unwrap();
        let mut at = 0;
        for key in ROUTE_SIZING_FIELDS {
            let found = text[at..]
                .find(&format!("\"{key}\":"))
                .unwrap_or_else(|| panic!("{key}"));
            at += found;
        }
        let Ok(serde_json::Value::Object(map)) = serde_json::to_value(&r) else {
            panic!()
        };
        assert_eq!(map.len(), ROUTE_SIZING_FIELDS.len());
    }
}

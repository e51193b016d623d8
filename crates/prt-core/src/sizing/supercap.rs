//! The supercapacitor on a limited supply: the sequent-peak (mass-curve)
//! deficit, the capacitance it asks for, the braking energy it cannot
//! store, and the inverse, the smallest supply a given capacitance needs.
//!
//! The deficit d(t) is the energy the supercapacitor has given out since it
//! was full; it starts at 0 at the departure and never goes below 0. With
//! S the most the supply gives the DC link and η the converter's efficiency:
//! - while P_dc > S, dd/dt = (P_dc − S) / η (discharging);
//! - otherwise dd/dt = −(S − P_dc) η (charging), down to 0.
//!
//! P_dc is constant over a segment, so each segment is integrated exactly,
//! including the moment inside it where a charging deficit reaches 0. While
//! d > 0 or P_dc ≥ S the supply gives S; at d = 0 it gives max(P_dc, 0) and
//! a braking P_dc < 0 goes to the braking resistor. After the arrival the
//! supply keeps giving S until d is back to 0.

use serde::Serialize;

use super::spec::{SizingSpec, SupercapSpec};
use super::{Segments, dc_link_power_w};
use crate::error::{ErrorKind, Result, RouteId};

/// Relative slack of "the deficit fits the capacity", for rounding.
const FIT_SLACK: f64 = 1e-9;

/// The supercapacitor's figures for a route (None without one), and the
/// supply's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SupercapFigures {
    /// max d: the usable energy the route needs, J.
    pub sc_energy_j: Option<f64>,
    /// 2 sc_energy_j / (max_voltage_v² − min_voltage_v²), F.
    pub sc_capacitance_f: Option<f64>,
    /// The largest (P_dc − S) / converter_efficiency, where positive (else 0), W.
    pub sc_peak_power_w: Option<f64>,
    /// sc_peak_power_w / min_voltage_v, A.
    pub sc_current_at_min_voltage_a: Option<f64>,
    /// sc_peak_power_w ≤ min_voltage_v² / (4 esr_ohm): the ESR lets the peak out.
    pub esr_ok: Option<bool>,
    /// d at the arrival, recharged at the stop, J.
    pub sc_final_deficit_j: Option<f64>,
    /// The time the stop's recharge takes at S, s.
    pub recharge_time_s: Option<f64>,
    /// With capacitance_f given: the smallest supply.max_power_w for which
    /// max d ≤ ½ C (max_voltage_v² − min_voltage_v²), to 1 W.
    pub min_supply_power_w: Option<f64>,
    /// The braking energy that cannot be stored: ∫ −P_dc dt where d = 0 and
    /// P_dc < 0 (without a supercapacitor, all of the braking energy), J.
    pub resistor_energy_j: f64,
    /// The supply that covers the peak without a supercapacitor: max P_dc /
    /// supply.efficiency, W.
    pub no_sc_supply_power_w: f64,
}

/// One segment through the law of the deficit.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Step {
    /// The deficit at the segment's end, J.
    d1_j: f64,
    /// How long from its start the supply gives S (d > 0 or P_dc ≥ S); for
    /// the rest it gives max(P_dc, 0), s.
    at_limit_s: f64,
}

#[inline(always)]
fn step(d0_j: f64, p_dc_w: f64, dt_s: f64, s_w: f64, eta: f64) -> Step {
    if p_dc_w >= s_w {
        return Step {
            d1_j: d0_j + (p_dc_w - s_w) / eta * dt_s,
            at_limit_s: dt_s,
        };
    }
    let rate = (s_w - p_dc_w) * eta;
    if d0_j >= rate * dt_s {
        Step {
            d1_j: d0_j - rate * dt_s,
            at_limit_s: dt_s,
        }
    } else {
        // the deficit reaches 0 inside the segment, at d0 / rate
        Step {
            d1_j: 0.0,
            at_limit_s: d0_j / rate,
        }
    }
}

/// What one pass over a route's segments gives.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Pass {
    max_j: f64,
    final_j: f64,
    resistor_j: f64,
    peak_sc_w: f64,
    max_dc_w: f64,
    /// Where d first went above the capacity: (t from departure, s).
    exhausted: Option<(f64, f64)>,
}

fn pass(segments: &Segments<'_>, spec: &SizingSpec, sc: &SupercapSpec, s_w: f64) -> Pass {
    let eta = sc.converter_efficiency;
    let capacity = sc.capacity_j().map(|c| c * (1.0 + FIT_SLACK));
    let mut p = Pass {
        max_j: 0.0,
        final_j: 0.0,
        resistor_j: 0.0,
        peak_sc_w: 0.0,
        max_dc_w: 0.0,
        exhausted: None,
    };
    let mut d = 0.0;
    for seg in segments.iter() {
        let p_dc = dc_link_power_w(seg.power_traction_w, &spec.drive);
        p.max_dc_w = p.max_dc_w.max(p_dc);
        let st = step(d, p_dc, seg.dt_s, s_w, eta);
        if p_dc > s_w {
            p.peak_sc_w = p.peak_sc_w.max((p_dc - s_w) / eta);
            if let Some(cap) = capacity
                && p.exhausted.is_none()
                && st.d1_j > cap
            {
                let frac = ((cap - d) / (st.d1_j - d)).clamp(0.0, 1.0);
                p.exhausted = Some((seg.t0_s + frac * seg.dt_s, seg.s0_m + frac * seg.ds_m));
            }
        } else if p_dc < 0.0 {
            p.resistor_j -= p_dc * (seg.dt_s - st.at_limit_s);
        }
        d = st.d1_j;
        p.max_j = p.max_j.max(d);
    }
    p.final_j = d;
    p
}

/// Whether the deficit stays within `capacity_j` at S = `s_w`; stops at
/// the first segment where it does not.
fn fits(segments: &Segments<'_>, spec: &SizingSpec, eta: f64, s_w: f64, capacity_j: f64) -> bool {
    let cap = capacity_j * (1.0 + FIT_SLACK);
    let mut d = 0.0;
    for seg in segments.iter() {
        let p_dc = dc_link_power_w(seg.power_traction_w, &spec.drive);
        d = step(d, p_dc, seg.dt_s, s_w, eta).d1_j;
        if d > cap {
            return false;
        }
    }
    true
}

/// The smallest supply.max_power_w (to 1 W, by bisection) for which the
/// deficit stays within the given capacitance; None without a
/// supercapacitor or a capacitance. A supply of the peak P_dc always
/// fits (the deficit stays 0), so the bisection always has an answer.
pub fn min_supply_power_w(segments: &Segments<'_>, spec: &SizingSpec) -> Option<f64> {
    let sc = spec.supercapacitor.as_ref()?;
    let capacity_j = sc.capacity_j()?;
    let eta = sc.converter_efficiency;
    let eff = spec.supply.efficiency;
    let fits_at = |max_power_w: f64| fits(segments, spec, eta, max_power_w * eff, capacity_j);
    if fits_at(0.0) {
        return Some(0.0);
    }
    let max_dc_w = segments
        .iter()
        .map(|seg| dc_link_power_w(seg.power_traction_w, &spec.drive))
        .fold(0.0, f64::max);
    let (mut lo, mut hi) = (0.0, (max_dc_w / eff).ceil());
    while hi - lo > 1.0 {
        let mid = 0.5 * (lo + hi);
        if fits_at(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}

/// The supercapacitor's and the supply's figures of a route.
pub fn supercap_figures(segments: &Segments<'_>, spec: &SizingSpec) -> Result<SupercapFigures> {
    let eff = spec.supply.efficiency;
    let route = || RouteId::from(segments.route_id());
    let Some(sc) = &spec.supercapacitor else {
        let (mut max_dc, mut braking_j) = (0.0f64, 0.0);
        for seg in segments.iter() {
            let p_dc = dc_link_power_w(seg.power_traction_w, &spec.drive);
            max_dc = max_dc.max(p_dc);
            if p_dc < 0.0 {
                braking_j -= p_dc * seg.dt_s;
            }
        }
        return Ok(SupercapFigures {
            sc_energy_j: None,
            sc_capacitance_f: None,
            sc_peak_power_w: None,
            sc_current_at_min_voltage_a: None,
            esr_ok: None,
            sc_final_deficit_j: None,
            recharge_time_s: None,
            min_supply_power_w: None,
            resistor_energy_j: braking_j,
            no_sc_supply_power_w: max_dc / eff,
        });
    };
    let s_w = spec.supply.dc_link_power_w();
    let p = pass(segments, spec, sc, s_w);
    let capacitance_f = p.max_j / sc.usable_j_per_f();
    let min_supply = min_supply_power_w(segments, spec);
    if let (Some((t_s, s_m)), Some(c)) = (p.exhausted, sc.capacitance_f) {
        return Err(ErrorKind::SupercapExhausted {
            route: route(),
            t_s,
            s_m,
            capacitance_f: c,
            capacity_j: sc.capacity_j().unwrap_or(0.0),
            max_power_w: spec.supply.max_power_w,
            min_supply_power_w: min_supply.unwrap_or(f64::NAN),
            needed_capacitance_f: capacitance_f,
        }
        .into());
    }
    let recharge_time_s = if p.final_j > 0.0 {
        if !(s_w > 0.0) {
            return Err(ErrorKind::SupplyNeverRecharges {
                route: route(),
                max_power_w: spec.supply.max_power_w,
                deficit_j: p.final_j,
            }
            .into());
        }
        p.final_j / (s_w * sc.converter_efficiency)
    } else {
        0.0
    };
    let esr_limit_w = if sc.esr_ohm > 0.0 {
        sc.min_voltage_v * sc.min_voltage_v / (4.0 * sc.esr_ohm)
    } else {
        f64::INFINITY
    };
    Ok(SupercapFigures {
        sc_energy_j: Some(p.max_j),
        sc_capacitance_f: Some(capacitance_f),
        sc_peak_power_w: Some(p.peak_sc_w),
        sc_current_at_min_voltage_a: Some(p.peak_sc_w / sc.min_voltage_v),
        esr_ok: Some(p.peak_sc_w <= esr_limit_w),
        sc_final_deficit_j: Some(p.final_j),
        recharge_time_s: Some(recharge_time_s),
        min_supply_power_w: min_supply,
        resistor_energy_j: p.resistor_j,
        no_sc_supply_power_w: p.max_dc_w / eff,
    })
}

/// Calls `f(segment, t0_s, t1_s, power_w)` for each stretch of constant
/// power drawn from the supply (s(t) / supply.efficiency), from the
/// departure to the end of the stop's recharge, in order; `segment` is the
/// segment's index, and the number of segments for the recharge.
pub(super) fn for_each_draw(
    segments: &Segments<'_>,
    spec: &SizingSpec,
    mut f: impl FnMut(usize, f64, f64, f64),
) {
    let eff = spec.supply.efficiency;
    let Some(sc) = &spec.supercapacitor else {
        for (i, seg) in segments.iter().enumerate() {
            let p_dc = dc_link_power_w(seg.power_traction_w, &spec.drive);
            f(i, seg.t0_s, seg.t0_s + seg.dt_s, p_dc.max(0.0) / eff);
        }
        return;
    };
    let (s_w, eta) = (spec.supply.dc_link_power_w(), sc.converter_efficiency);
    let limit_w = s_w / eff;
    let mut d = 0.0;
    for (i, seg) in segments.iter().enumerate() {
        let p_dc = dc_link_power_w(seg.power_traction_w, &spec.drive);
        let st = step(d, p_dc, seg.dt_s, s_w, eta);
        let t1 = seg.t0_s + seg.dt_s;
        if st.at_limit_s > 0.0 {
            f(i, seg.t0_s, seg.t0_s + st.at_limit_s, limit_w);
        }
        if st.at_limit_s < seg.dt_s {
            f(i, seg.t0_s + st.at_limit_s, t1, p_dc.max(0.0) / eff);
        }
        d = st.d1_j;
    }
    if d > 0.0 && s_w > 0.0 {
        let arrival = segments.time_s();
        f(segments.len(), arrival, arrival + d / (s_w * eta), limit_w);
    }
}

/// The columns sizing adds to a route's trace, one value per row.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct TraceColumns {
    /// d at the row's time, J (0 throughout without a supercapacitor).
    pub sc_deficit_j: Vec<f64>,
    /// The mean power drawn from the supply over the row's segment,
    /// s(t) / supply.efficiency, W; on the arrival row, the stop's
    /// recharge draw (0 when there is none).
    pub supply_power_w: Vec<f64>,
}

/// The deficit and the supply's draw at each row of a route's trace.
pub fn trace_columns(segments: &Segments<'_>, spec: &SizingSpec) -> TraceColumns {
    let n = segments.len();
    let mut out = TraceColumns {
        sc_deficit_j: Vec::with_capacity(n + 1),
        supply_power_w: vec![0.0; n + 1],
    };
    out.sc_deficit_j.push(0.0);
    if let Some(sc) = &spec.supercapacitor {
        let (s_w, eta) = (spec.supply.dc_link_power_w(), sc.converter_efficiency);
        let mut d = 0.0;
        for seg in segments.iter() {
            let p_dc = dc_link_power_w(seg.power_traction_w, &spec.drive);
            d = step(d, p_dc, seg.dt_s, s_w, eta).d1_j;
            out.sc_deficit_j.push(d);
        }
    } else {
        out.sc_deficit_j.resize(n + 1, 0.0);
    }
    // each stretch's energy into its segment's row, as a mean over the segment
    for_each_draw(segments, spec, |row, t0, t1, power_w| {
        if row < n {
            out.supply_power_w[row] += power_w * (t1 - t0) / segments.get(row).dt_s;
        } else {
            out.supply_power_w[n] = power_w;
        }
    });
    out
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;

    use super::super::testing::trapezoid;
    use super::*;
    use crate::sizing::spec::SupplySpec;

    /// The hand trapezoid with supply.efficiency = 1, so S = max_power_w:
    /// P_T = 1100 vm on the ramp, 1000 W at cruise, −900 vm braking.
    fn spec(s_w: f64) -> SizingSpec {
        SizingSpec {
            supply: SupplySpec {
                max_power_w: s_w,
                efficiency: 1.0,
            },
            ..SizingSpec::default()
        }
    }

    fn figures(spec: &SizingSpec) -> SupercapFigures {
        let tr = trapezoid(0.01);
        supercap_figures(&Segments::of(&tr, "t").unwrap(), spec).unwrap()
    }

    /// S = 500 W, below the cruise's P_dc = 1000 / 0.9. With η_d = 0.9,
    /// η_r = 0.85, η = 0.95, v(t) = t on the ramp and 10 − τ braking:
    /// - ramp: ∫ from t* = 0.9 S / 1100 to 10 of (1100 t / 0.9 − S) / η dt;
    /// - cruise: (1000 / 0.9 − S) × 10 / η; the deficit peaks here;
    /// - braking: −η ∫ (S + 0.85 × 900 (10 − τ)) dτ over 10 s.
    #[test]
    fn deficit_by_hand_integral() {
        let s: f64 = 500.0;
        let (ed, er, eta) = (0.9, 0.85, 0.95);
        let k = 1100.0 / ed;
        let t_star = s / k;
        let ramp = (0.5 * k * (100.0 - t_star * t_star) - s * (10.0 - t_star)) / eta;
        let cruise = (1000.0 / ed - s) * 10.0 / eta;
        let braking = eta * (s * 10.0 + er * 900.0 * 50.0);
        let f = figures(&spec(s));
        let max = ramp + cruise;
        assert_relative_eq!(f.sc_energy_j.unwrap(), max, max_relative = 1e-4);
        assert_relative_eq!(
            f.sc_final_deficit_j.unwrap(),
            max - braking,
            max_relative = 1e-4
        );
        // the C formula, with the default 400 V and 200 V
        assert_relative_eq!(
            f.sc_capacitance_f.unwrap(),
            2.0 * f.sc_energy_j.unwrap() / (400.0f64.powi(2) - 200.0f64.powi(2)),
            max_relative = 1e-12
        );
        // the peak is at the ramp's last segment, vm = 9.995
        let peak = (1100.0 * 9.995 / ed - s) / eta;
        assert_relative_eq!(f.sc_peak_power_w.unwrap(), peak, max_relative = 1e-12);
        assert_relative_eq!(
            f.sc_current_at_min_voltage_a.unwrap(),
            peak / 200.0,
            max_relative = 1e-12
        );
        // 200² / (4 × 0.05) = 200 kW
        assert_eq!(f.esr_ok, Some(true));
        // never at d = 0 while braking: nothing for the resistor
        assert_eq!(f.resistor_energy_j, 0.0);
        assert_relative_eq!(
            f.recharge_time_s.unwrap(),
            (max - braking) / (s * eta),
            max_relative = 1e-4
        );
        assert_relative_eq!(
            f.no_sc_supply_power_w,
            1100.0 * 9.995 / ed,
            max_relative = 1e-12
        );
        let weak = SizingSpec {
            supercapacitor: Some(SupercapSpec {
                esr_ohm: 20.0,
                ..SupercapSpec::default()
            }),
            ..spec(s)
        };
        assert_eq!(figures(&weak).esr_ok, Some(false));
    }

    /// S = 2000 W, above the cruise: the charging deficit reaches 0 while
    /// braking, at τ from a quadratic, and the rest of the braking energy,
    /// 0.85 × 900 (10 − τ)² / 2, goes to the resistor.
    #[test]
    fn deficit_crossing_zero_and_the_resistor() {
        let s: f64 = 2000.0;
        let (ed, er, eta) = (0.9, 0.85, 0.95);
        let k = 1100.0 / ed;
        let t_star = s / k;
        let ramp = (0.5 * k * (100.0 - t_star * t_star) - s * (10.0 - t_star)) / eta;
        let after_cruise = ramp - (s - 1000.0 / ed) * 10.0 * eta;
        // η (S τ + c (10 τ − τ² / 2)) = after_cruise, c = 0.85 × 900
        let c = er * 900.0;
        let (qa, qb, qc) = (0.5 * c, -(s + 10.0 * c), after_cruise / eta);
        let tau = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
        let f = figures(&spec(s));
        assert_relative_eq!(f.sc_energy_j.unwrap(), ramp, max_relative = 1e-4);
        assert_eq!(f.sc_final_deficit_j, Some(0.0));
        assert_relative_eq!(
            f.resistor_energy_j,
            c * (10.0 - tau).powi(2) / 2.0,
            max_relative = 1e-4
        );
        // without a supercapacitor every braking joule is the resistor's
        let none = SizingSpec {
            supercapacitor: None,
            ..spec(s)
        };
        let f = figures(&none);
        assert_relative_eq!(f.resistor_energy_j, c * 50.0, max_relative = 1e-9);
        assert_eq!(f.sc_energy_j, None);
    }

    /// The capacitance needed at one supply, given back, needs that supply
    /// again (to the bisection's 1 W); less capacitance needs more supply.
    #[test]
    fn inverse_supply_round_trip() {
        let tr = trapezoid(0.01);
        let segs = Segments::of(&tr, "t").unwrap();
        for s in [500.0, 3000.0, 7000.5] {
            let forward = supercap_figures(&segs, &spec(s)).unwrap();
            let with_c = |c: f64| SizingSpec {
                supercapacitor: Some(SupercapSpec {
                    capacitance_f: Some(c),
                    ..SupercapSpec::default()
                }),
                ..spec(s)
            };
            let c = forward.sc_capacitance_f.unwrap();
            let back = min_supply_power_w(&segs, &with_c(c)).unwrap();
            assert!(back >= s - 1e-6 && back <= s + 1.0 + 1e-6, "{s}: {back}");
            // the same supply, the given capacitance: it fits, and min_supply is reported
            let f = supercap_figures(&segs, &with_c(c)).unwrap();
            assert_eq!(f.min_supply_power_w, Some(back));
            let smaller = min_supply_power_w(&segs, &with_c(0.5 * c)).unwrap();
            assert!(smaller > back + 10.0, "{smaller} vs {back}");
            // half the capacitance on the same supply runs out: an error that says where
            let err = supercap_figures(&segs, &with_c(0.5 * c)).unwrap_err();
            assert!(
                matches!(err.kind(), ErrorKind::SupercapExhausted { .. }),
                "{err}"
            );
            assert!(err.to_string().contains("runs out at t = "), "{err}");
            assert!(err.s_m().unwrap() > 0.0);
        }
    }

    #[test]
    fn no_supply_never_recharges() {
        let tr = trapezoid(0.1);
        let err = supercap_figures(&Segments::of(&tr, "t").unwrap(), &spec(0.0)).unwrap_err();
        assert!(
            matches!(err.kind(), ErrorKind::SupplyNeverRecharges { .. }),
            "{err}"
        );
        assert_eq!(err.route_id(), Some("t"));
    }

    /// The trace's columns: the deficit at each row as the figures have it,
    /// and the draw's energy that of the whole walk.
    #[test]
    fn trace_columns_hold_the_deficit_and_the_draw() {
        let tr = trapezoid(0.1);
        let segs = Segments::of(&tr, "t").unwrap();
        let sp = spec(500.0);
        let cols = trace_columns(&segs, &sp);
        let f = supercap_figures(&segs, &sp).unwrap();
        assert_eq!(cols.sc_deficit_j.len(), tr.t_s.len());
        let max = cols.sc_deficit_j.iter().copied().fold(0.0, f64::max);
        assert_relative_eq!(max, f.sc_energy_j.unwrap(), max_relative = 1e-12);
        assert_relative_eq!(
            *cols.sc_deficit_j.last().unwrap(),
            f.sc_final_deficit_j.unwrap()
        );
        let mut walked = 0.0;
        for_each_draw(&segs, &sp, |_, a, b, p| walked += p * (b - a));
        let n = segs.len();
        let rows: f64 = (0..n)
            .map(|i| cols.supply_power_w[i] * segs.get(i).dt_s)
            .sum::<f64>()
            + cols.supply_power_w[n] * f.recharge_time_s.unwrap();
        assert_relative_eq!(rows, walked, max_relative = 1e-9);
        // S the whole time but the first segment (P_dc = 1100 × 0.05 / 0.9 < S)
        assert_relative_eq!(cols.supply_power_w[5], 500.0, max_relative = 1e-12);
        assert_relative_eq!(cols.supply_power_w[n], 500.0, max_relative = 1e-12);
    }
}

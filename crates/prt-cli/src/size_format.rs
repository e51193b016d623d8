//! Pure formatting of `prt-energy size`: its CSV row (kN, kW and kJ, named
//! so), its JSON records (SI, the core's names), and the table for people.

use std::fmt::Write as _;

use prt_core::sizing::{
    BatchSizing, FleetFigures, LoadFigures, ROUTE_SIZING_FIELDS, RouteSizing, SizedRoute, Worst,
};
use serde::Serialize;
use serde_json::{Map, Value};

use crate::format::{error_row, for_terminal, opt, truncate};

/// One `--csv` row: a route's sizing in kN, kW and kJ, or its error.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct SizeRecord {
    pub route_id: String,
    pub time_s: Option<f64>,
    pub peak_motoring_force_kn: Option<f64>,
    pub peak_braking_force_kn: Option<f64>,
    pub peak_power_kw: Option<f64>,
    pub rms_force_kn: Option<f64>,
    pub max_moving_rms_force_kn: Option<f64>,
    pub rated_force_kn: Option<f64>,
    pub rated_power_kw: Option<f64>,
    pub base_speed_mps: Option<f64>,
    pub uncovered_segments: Option<usize>,
    pub first_uncovered_t_s: Option<f64>,
    pub sc_energy_kj: Option<f64>,
    pub sc_capacitance_f: Option<f64>,
    pub sc_peak_power_kw: Option<f64>,
    pub sc_current_at_min_voltage_a: Option<f64>,
    pub esr_ok: Option<bool>,
    pub sc_final_deficit_kj: Option<f64>,
    pub recharge_time_s: Option<f64>,
    pub min_supply_power_kw: Option<f64>,
    pub resistor_energy_kj: Option<f64>,
    pub no_sc_supply_power_kw: Option<f64>,
    pub error: String,
}

/// The `--csv` header, in order (a test holds it to the record's fields).
pub const SIZE_CSV_COLUMNS: [&str; 23] = [
    "route_id",
    "time_s",
    "peak_motoring_force_kn",
    "peak_braking_force_kn",
    "peak_power_kw",
    "rms_force_kn",
    "max_moving_rms_force_kn",
    "rated_force_kn",
    "rated_power_kw",
    "base_speed_mps",
    "uncovered_segments",
    "first_uncovered_t_s",
    "sc_energy_kj",
    "sc_capacitance_f",
    "sc_peak_power_kw",
    "sc_current_at_min_voltage_a",
    "esr_ok",
    "sc_final_deficit_kj",
    "recharge_time_s",
    "min_supply_power_kw",
    "resistor_energy_kj",
    "no_sc_supply_power_kw",
    "error",
];

impl SizeRecord {
    pub fn from_sizing(s: &RouteSizing) -> SizeRecord {
        let kilo = |x: f64| Some(x / 1000.0);
        let kilo_opt = |x: Option<f64>| x.map(|v| v / 1000.0);
        let (d, sc) = (&s.drive, &s.supercap);
        SizeRecord {
            route_id: s.route_id.clone(),
            time_s: Some(s.time_s),
            peak_motoring_force_kn: kilo(d.peak_motoring_force_n),
            peak_braking_force_kn: kilo(d.peak_braking_force_n),
            peak_power_kw: kilo(d.peak_power_w),
            rms_force_kn: kilo(d.rms_force_n),
            max_moving_rms_force_kn: kilo(d.max_moving_rms_force_n),
            rated_force_kn: kilo(d.rated_force_n),
            rated_power_kw: kilo(d.rated_power_w),
            base_speed_mps: d.base_speed_mps,
            uncovered_segments: Some(d.uncovered_segments),
            first_uncovered_t_s: d.first_uncovered_t_s,
            sc_energy_kj: kilo_opt(sc.sc_energy_j),
            sc_capacitance_f: sc.sc_capacitance_f,
            sc_peak_power_kw: kilo_opt(sc.sc_peak_power_w),
            sc_current_at_min_voltage_a: sc.sc_current_at_min_voltage_a,
            esr_ok: sc.esr_ok,
            sc_final_deficit_kj: kilo_opt(sc.sc_final_deficit_j),
            recharge_time_s: sc.recharge_time_s,
            min_supply_power_kw: kilo_opt(sc.min_supply_power_w),
            resistor_energy_kj: kilo(sc.resistor_energy_j),
            no_sc_supply_power_kw: kilo(sc.no_sc_supply_power_w),
            error: String::new(),
        }
    }

    pub fn from_error(route_id: &str, error: &str) -> SizeRecord {
        SizeRecord {
            route_id: route_id.to_owned(),
            error: error.to_owned(),
            ..SizeRecord::default()
        }
    }

    pub fn from_sized(s: &SizedRoute) -> SizeRecord {
        match &s.result {
            Ok(r) => SizeRecord::from_sizing(r),
            Err(e) => SizeRecord::from_error(&s.route_id, &e.to_string()),
        }
    }

    pub fn ok(&self) -> bool {
        self.error.is_empty()
    }
}

/// A route's `--json` record: `route_id`, the figures in SI under the
/// core's names, and `error` (null when it was sized); `refused` is an
/// error of the CLI's own (its trace file refused) that fails it.
pub fn json_record(s: &SizedRoute, refused: Option<&str>) -> Value {
    let mut map = Map::new();
    map.insert("route_id".into(), Value::String(s.route_id.clone()));
    let result = match refused {
        Some(why) => Err(why.to_owned()),
        None => s.result.as_ref().map_err(|e| e.to_string()),
    };
    match result {
        Ok(r) => {
            if let Ok(Value::Object(fields)) = serde_json::to_value(r) {
                for (k, v) in fields {
                    if k != "route_id" {
                        map.insert(k, v);
                    }
                }
            }
            map.insert("error".into(), Value::Null);
        }
        Err(e) => {
            for k in ROUTE_SIZING_FIELDS.iter().skip(1) {
                map.insert((*k).into(), Value::Null);
            }
            map.insert("error".into(), Value::String(e));
        }
    }
    Value::Object(map)
}

/// Up to this many routes the table has a row each; above it, the batch's worst.
pub const SIZE_TABLE_ROW_LIMIT: usize = 25;

const HEADER: [&str; 8] = [
    "route", "F_max_kN", "F_brk_kN", "P_max_kW", "F_rms_kN", "SC_kJ", "SC_F", "noSC_kW",
];

fn row(r: &SizeRecord) -> String {
    if !r.ok() {
        return error_row(&r.route_id, &r.error);
    }
    let id = truncate(&for_terminal(&r.route_id), 24);
    format!(
        "{id:<24} {:>9} {:>9} {:>9} {:>9} {:>9} {:>7} {:>8}\n",
        opt(r.peak_motoring_force_kn, 3),
        opt(r.peak_braking_force_kn, 3),
        opt(r.peak_power_kw, 2),
        opt(r.max_moving_rms_force_kn, 3),
        opt(r.sc_energy_kj, 1),
        opt(r.sc_capacitance_f, 2),
        opt(r.no_sc_supply_power_kw, 2),
    )
}

fn worst_line(out: &mut String, label: &str, w: &Option<Worst>, scale: f64, unit: &str) {
    if let Some(w) = w {
        let _ = writeln!(
            out,
            "  {label:<30} {:>12.3} {unit:<4} ({})",
            w.value / scale,
            for_terminal(&w.route_id)
        );
    }
}

fn fleet_value(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_owned(), |v| format!("{:.2}", v / 1000.0))
}

/// The table: a row per route (or none past [`SIZE_TABLE_ROW_LIMIT`]), the
/// batch's worst route of each figure, and the fleet's substation figures.
pub fn render_size_table(rows: &[SizeRecord], batch: &BatchSizing, fleet: &FleetFigures) -> String {
    let mut out = String::new();
    if batch.routes <= SIZE_TABLE_ROW_LIMIT {
        let _ = writeln!(
            out,
            "{:<24} {:>9} {:>9} {:>9} {:>9} {:>9} {:>7} {:>8}",
            HEADER[0], HEADER[1], HEADER[2], HEADER[3], HEADER[4], HEADER[5], HEADER[6], HEADER[7]
        );
        for r in rows {
            out.push_str(&row(r));
        }
    }
    let _ = writeln!(
        out,
        "batch: {} routes, {} sized, {} failed; worst route of each figure:",
        batch.routes,
        batch.routes - batch.failed,
        batch.failed
    );
    worst_line(
        &mut out,
        "peak motoring force",
        &batch.peak_motoring_force_n,
        1e3,
        "kN",
    );
    worst_line(
        &mut out,
        "peak braking force",
        &batch.peak_braking_force_n,
        1e3,
        "kN",
    );
    worst_line(&mut out, "peak power", &batch.peak_power_w, 1e3, "kW");
    worst_line(
        &mut out,
        "moving RMS force",
        &batch.max_moving_rms_force_n,
        1e3,
        "kN",
    );
    worst_line(&mut out, "SC energy", &batch.sc_energy_j, 1e3, "kJ");
    worst_line(
        &mut out,
        "SC capacitance",
        &batch.sc_capacitance_f,
        1.0,
        "F",
    );
    worst_line(&mut out, "SC peak power", &batch.sc_peak_power_w, 1e3, "kW");
    worst_line(
        &mut out,
        "min supply power",
        &batch.min_supply_power_w,
        1e3,
        "kW",
    );
    worst_line(
        &mut out,
        "supply without an SC",
        &batch.no_sc_supply_power_w,
        1e3,
        "kW",
    );
    worst_line(
        &mut out,
        "braking resistor energy",
        &batch.resistor_energy_j,
        1e3,
        "kJ",
    );
    if let Some(ok) = batch.esr_ok {
        let _ = writeln!(
            out,
            "  ESR lets every peak out: {}",
            if ok { "yes" } else { "no" }
        );
    }
    if batch.uncovered_segments > 0 {
        let _ = writeln!(
            out,
            "  segments the rating does not cover: {}",
            batch.uncovered_segments
        );
    }
    let f = &fleet.load;
    let _ = writeln!(
        out,
        "fleet: {} pods over {:.1} s; substation peak {}",
        f.pods,
        f.duration_s,
        load_figures(f)
    );
    // a line per section, and the draw in none, when any link has a section
    for (name, f) in &fleet.sections {
        let _ = writeln!(
            out,
            "  section {}: {} pods; peak {}",
            for_terminal(name),
            f.pods,
            load_figures(f)
        );
    }
    if let Some(f) = &fleet.unsectioned {
        let _ = writeln!(
            out,
            "  no section: {} pods; peak {}",
            f.pods,
            load_figures(f)
        );
    }
    out
}

/// A load's figures after "peak ": in kW, its energy in kWh per hour.
fn load_figures(f: &LoadFigures) -> String {
    format!(
        "{} kW, rolling means 1 s {} / 60 s {} / 600 s {} / 3600 s {} kW, RMS {} kW, load factor {}, {} kWh per hour",
        fleet_value(Some(f.peak_load_w)),
        fleet_value(f.rolling_mean_1s_w),
        fleet_value(f.rolling_mean_60s_w),
        fleet_value(f.rolling_mean_600s_w),
        fleet_value(f.rolling_mean_3600s_w),
        fleet_value(Some(f.rms_load_w)),
        f.load_factor
            .map_or_else(|| "-".to_owned(), |x| format!("{x:.3}")),
        format_args!("{:.3}", f.energy_per_hour_j / 3.6e6),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use prt_core::sizing::{SizingSpec, size_route};
    use prt_core::{Driving, Element, Route, Settings, evaluate_route};

    fn sized() -> SizedRoute {
        let route = Route::from_elements("a", vec![Element::line(100.0)]);
        let tr = evaluate_route(&route, &Settings::default(), &Driving::MinimumTime, true)
            .unwrap()
            .trace
            .unwrap();
        SizedRoute {
            index: 0,
            route_id: "a".into(),
            result: Ok(size_route(&tr, "a", &SizingSpec::default()).unwrap()),
            trace: None,
        }
    }

    /// The CSV header is the record's fields, and the JSON's keys the core's names.
    #[test]
    fn columns_are_the_records_fields() {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.serialize(SizeRecord::from_sized(&sized())).unwrap();
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert_eq!(text.lines().next().unwrap(), SIZE_CSV_COLUMNS.join(","));
        let Value::Object(map) = json_record(&sized(), None) else {
            panic!()
        };
        let keys: Vec<&str> = map.keys().map(String::as_str).collect();
        let mut want: Vec<&str> = ["error"].into_iter().chain(ROUTE_SIZING_FIELDS).collect();
        let mut got = keys.clone();
        want.sort_unstable();
        got.sort_unstable();
        assert_eq!(got, want);
        let r = SizeRecord::from_sized(&sized());
        let s = sized();
        let si = s.result.as_ref().unwrap();
        assert_eq!(r.peak_power_kw, Some(si.drive.peak_power_w / 1000.0));
        assert_eq!(r.sc_energy_kj, si.supercap.sc_energy_j.map(|e| e / 1000.0));
    }

    #[test]
    fn a_failed_route_is_its_error_with_null_figures() {
        let failed = SizedRoute {
            index: 3,
            route_id: "b".into(),
            result: Err(prt_core::ErrorKind::NoElements { route: "b".into() }.into()),
            trace: None,
        };
        let v = json_record(&failed, None);
        assert_eq!(v["peak_power_w"], Value::Null);
        assert_eq!(v["error"], "route \"b\": no elements given");
        let table = render_size_table(
            &[SizeRecord::from_sized(&failed)],
            &BatchSizing {
                routes: 1,
                failed: 1,
                ..BatchSizing::default()
            },
            &prt_core::sizing::FleetLoad::new(0.0).figures(),
        );
        assert!(
            table.contains("b                        error: route \"b\": no elements given"),
            "{table}"
        );
        assert!(
            table.contains("batch: 1 routes, 0 sized, 1 failed"),
            "{table}"
        );
    }
}

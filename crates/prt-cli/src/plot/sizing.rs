//! The sizing's figures (`prt-energy plot --sizing`), drawn from what
//! `prt_core::sizing` gives: the batch's F–v envelope with the suggested
//! characteristic, a route's supercapacitor deficit against time, and the
//! substation's load against time with its rolling means.
//!
//! Nothing here sizes anything: the envelope's bins, the deficit column and
//! the load's 0.1 s means come from the core as they are; the figures only
//! thin them for drawing and take the rolling means' curves from the load's
//! means (the core gives their largest values, which the legend quotes).

use plotters::prelude::SeriesLabelPosition;
use prt_core::sizing::{
    BatchSizing, EnvelopeRow, LOAD_BIN_S, LoadFigures, SupercapSpec, SupplySpec,
};

use super::okabe_ito::{BLACK, BLUE, GREEN, ORANGE, PURPLE, SKY_BLUE, VERMILLION};
use super::{LineChart, MAX_POINTS, Marker, Series, tick};

/// The suggested characteristic's colour in the envelope figure (the
/// tests look for it).
pub const CHARACTERISTIC: plotters::style::RGBColor = VERMILLION;

/// A stepped line over the envelope's bins: each bin's value held across
/// it, a new polyline after each bin without one.
fn steps(
    rows: &[EnvelopeRow],
    value_n: impl Fn(&EnvelopeRow) -> Option<f64>,
) -> Vec<Vec<(f64, f64)>> {
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    for r in rows {
        match value_n(r) {
            Some(f) => {
                let f_kn = f / 1e3;
                run.push((r.speed_bin_lo_mps, f_kn));
                run.push((r.speed_bin_hi_mps, f_kn));
            }
            None if !run.is_empty() => runs.push(std::mem::take(&mut run)),
            None => {}
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// Pushes each run of `runs` as a series of `color`, labelled on the first.
fn push_runs(
    c: &mut LineChart,
    label: &str,
    color: plotters::style::RGBColor,
    runs: Vec<Vec<(f64, f64)>>,
    dashed: bool,
) {
    for (k, run) in runs.into_iter().enumerate() {
        let s = Series::new(if k == 0 { label } else { "" }, color, run);
        c.series.push(if dashed { s.dashed() } else { s });
    }
}

/// The batch's force envelope over speed: per 0.5 m/s bin of the mean
/// speed, the largest and the 95th-percentile motoring force and the
/// strongest braking force over every segment of every route, with the
/// suggested characteristic F(v) = min(rated_force_n, rated_power_w / v)
/// of the batch's rating drawn over them.
pub fn envelope(rows: &[EnvelopeRow], batch: &BatchSizing) -> LineChart {
    let mut c = LineChart::new(
        format!(
            "F–v envelope of {}, with the suggested characteristic",
            counted(batch.routes - batch.failed, "route")
        ),
        "speed v (m/s)",
        "force F (kN)",
    );
    c.headroom = 0.3;
    push_runs(
        &mut c,
        "max motoring force",
        BLUE,
        steps(rows, |r| r.max_motoring_force_n),
        false,
    );
    push_runs(
        &mut c,
        "p95 motoring force",
        SKY_BLUE,
        steps(rows, |r| r.p95_motoring_force_n),
        true,
    );
    push_runs(
        &mut c,
        "max braking force",
        GREEN,
        steps(rows, |r| r.max_braking_force_n),
        false,
    );
    if let (Some(f), Some(p)) = (&batch.rated_force_n, &batch.rated_power_w)
        && f.value > 0.0
    {
        let (force_n, power_w) = (f.value, p.value);
        let v_end = rows.last().map_or(0.0, |r| r.speed_bin_hi_mps).max(1.0);
        let base_mps = power_w / force_n;
        let mut points: Vec<(f64, f64)> = vec![(0.0, force_n / 1e3)];
        if base_mps < v_end {
            points.push((base_mps, force_n / 1e3));
            const STEPS: usize = 200;
            points.extend((1..=STEPS).map(|k| {
                let v = base_mps + (v_end - base_mps) * k as f64 / STEPS as f64;
                (v, force_n.min(power_w / v) / 1e3)
            }));
        } else {
            points.push((v_end, force_n / 1e3));
        }
        c.series.push(Series::new(
            format!(
                "suggested F(v): {} kN to {} m/s, then {} kW",
                tick_3(force_n / 1e3),
                tick_3(base_mps),
                tick_3(power_w / 1e3)
            ),
            CHARACTERISTIC,
            points,
        ));
    }
    c
}

/// A route's supercapacitor deficit d(t) (the energy it has given out
/// since it was full) against time, its largest value marked, and the
/// capacity of a given capacitance as a line.
pub fn sc_deficit(
    route_id: &str,
    t_s: &[f64],
    deficit_j: &[f64],
    supply: &SupplySpec,
    sc: &SupercapSpec,
) -> LineChart {
    let mut c = LineChart::new(
        format!(
            "{route_id}: supercapacitor deficit, supply {} kW ({} kW to the DC link)",
            tick_3(supply.max_power_w / 1e3),
            tick_3(supply.dc_link_power_w() / 1e3)
        ),
        "time t (s)",
        "deficit d (kJ)",
    );
    c.y_from_zero = true;
    c.headroom = 0.25;
    c.legend_at = SeriesLabelPosition::UpperLeft;
    let points: Vec<(f64, f64)> = t_s
        .iter()
        .zip(deficit_j)
        .map(|(&t, &d)| (t, d / 1e3))
        .collect();
    let t_end = t_s.last().copied().unwrap_or(0.0);
    let peak = points.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1));
    c.series.push(Series::new("deficit d", BLUE, points));
    if let Some(cap_j) = sc.capacity_j() {
        c.series.push(
            Series::new(
                format!(
                    "capacity of {} F: {} kJ",
                    tick_3(sc.capacitance_f.unwrap_or(0.0)),
                    tick_3(cap_j / 1e3)
                ),
                VERMILLION,
                vec![(0.0, cap_j / 1e3), (t_end, cap_j / 1e3)],
            )
            .dashed(),
        );
    }
    if let Some((t, d_kj)) = peak
        && d_kj > 0.0
    {
        c.markers.push(Marker {
            at: (t, d_kj),
            note: format!("max {} kJ", tick_3(d_kj)),
            color: BLACK,
        });
    }
    c
}

/// A rolling mean's curve is drawn when its window is at least this share
/// of the series (about 3 px of the figure's width).
const NARROWEST_WINDOW_SHARE: f64 = 300.0;

/// The substation's load against time: its 0.1 s means (as a band of each
/// pixel's lowest and highest, so that no peak is thinned away), the
/// rolling means over the windows that fit in the series, centred on their
/// windows, the mean as a line and the peak marked.
pub fn load(rows: &[(f64, f64)], fleet: &LoadFigures) -> LineChart {
    let mut c = LineChart::new(
        format!("substation load of {}", counted(fleet.pods, "pod")),
        "time t (s)",
        "load (kW)",
    );
    c.y_from_zero = true;
    c.headroom = 0.55;
    // each bin's mean held across it: from its start to its end
    let held: Vec<(f64, f64)> = rows
        .iter()
        .flat_map(|&(t, w)| [(t, w / 1e3), (t + LOAD_BIN_S, w / 1e3)])
        .collect();
    let loads: Vec<f64> = rows.iter().map(|r| r.1).collect();
    let start = rows.first().map_or(fleet.start_s, |r| r.0);
    // a window narrower than a few pixels draws the 0.1 s means again:
    // its largest value is quoted with them instead
    let narrowest_s = fleet.duration_s / NARROWEST_WINDOW_SHARE;
    let mut quoted = Vec::new();
    let windows = [
        (1.0, fleet.rolling_mean_1s_w, ORANGE),
        (60.0, fleet.rolling_mean_60s_w, VERMILLION),
        (600.0, fleet.rolling_mean_600s_w, GREEN),
        (3600.0, fleet.rolling_mean_3600s_w, PURPLE),
    ];
    let mut drawn = Vec::new();
    for (window_s, largest_w, color) in windows {
        let Some(largest_w) = largest_w else { continue };
        if window_s < narrowest_s {
            quoted.push(format!(
                "{} s rolling max {} kW",
                tick(window_s),
                tick_3(largest_w / 1e3)
            ));
            continue;
        }
        let curve = rolling_mean(&loads, start, window_s);
        if curve.is_empty() {
            continue;
        }
        drawn.push(Series::new(
            format!(
                "{} s rolling mean (max {} kW)",
                tick(window_s),
                tick_3(largest_w / 1e3)
            ),
            color,
            curve,
        ));
    }
    let label = if quoted.is_empty() {
        "0.1 s mean".to_string()
    } else {
        format!("0.1 s mean ({})", quoted.join(", "))
    };
    c.series
        .push(Series::new(label, SKY_BLUE, band(held, MAX_POINTS)));
    c.series.extend(drawn);
    let t_end = start + fleet.duration_s;
    let mean_kw = fleet.mean_load_w / 1e3;
    c.series.push(
        Series::new(
            format!("mean {} kW", tick_3(mean_kw)),
            BLACK,
            vec![(start, mean_kw), (t_end, mean_kw)],
        )
        .dashed(),
    );
    if let Some(&(t, w)) = rows.iter().max_by(|a, b| a.1.total_cmp(&b.1))
        && w > 0.0
    {
        c.markers.push(Marker {
            at: (t + 0.5 * LOAD_BIN_S, w / 1e3),
            note: format!("peak {} kW", tick_3(w / 1e3)),
            color: BLACK,
        });
    }
    c
}

/// The mean of `loads_w` (0.1 s means from `start_s`) over each window of
/// `window_s` that fits, placed at the window's centre, in kW; at most
/// [`MAX_POINTS`] windows, evenly spaced.
fn rolling_mean(loads_w: &[f64], start_s: f64, window_s: f64) -> Vec<(f64, f64)> {
    let n = loads_w.len();
    let m = (window_s / LOAD_BIN_S).round() as usize;
    if m == 0 || m > n {
        return Vec::new();
    }
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    let mut sum = 0.0;
    for &w in loads_w {
        sum += w;
        prefix.push(sum);
    }
    let places = n - m + 1;
    let every = places.div_ceil(MAX_POINTS).max(1);
    let mut out: Vec<(f64, f64)> = (0..places)
        .step_by(every)
        .map(|k| {
            let t = start_s + (k as f64 + 0.5 * m as f64) * LOAD_BIN_S;
            (t, (prefix[k + m] - prefix[k]) / m as f64 / 1e3)
        })
        .collect();
    let last = places - 1;
    if !last.is_multiple_of(every) {
        let t = start_s + (last as f64 + 0.5 * m as f64) * LOAD_BIN_S;
        out.push((t, (prefix[last + m] - prefix[last]) / m as f64 / 1e3));
    }
    out
}

/// At most `max` points of a polyline that keep its extremes: past that,
/// each of `max / 2` runs of points gives its lowest and its highest, in
/// the order they come.
fn band(points: Vec<(f64, f64)>, max: usize) -> Vec<(f64, f64)> {
    if points.len() <= max || max < 4 {
        return points;
    }
    let per = points.len().div_ceil(max / 2);
    points
        .chunks(per)
        .flat_map(|run| {
            let lo = run
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.1.total_cmp(&b.1.1))
                .map(|(i, _)| i)
                .unwrap_or(0);
            let hi = run
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.1.total_cmp(&b.1.1))
                .map(|(i, _)| i)
                .unwrap_or(0);
            let (a, b) = (lo.min(hi), lo.max(hi));
            if a == b {
                vec![run[a]]
            } else {
                vec![run[a], run[b]]
            }
        })
        .collect()
}

/// "1 route", "2 routes".
fn counted(n: usize, what: &str) -> String {
    format!("{n} {what}{}", if n == 1 { "" } else { "s" })
}

/// A value for a legend: three significant figures.
fn tick_3(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return tick(v);
    }
    let digits = 3 - 1 - v.abs().log10().floor() as i32;
    let scale = 10f64.powi(digits);
    tick((v * scale).round() / scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_band_keeps_every_peak() {
        let mut pts: Vec<(f64, f64)> = (0..100_000).map(|i| (i as f64, 0.0)).collect();
        pts[12_345].1 = 9.0;
        pts[77_777].1 = -4.0;
        let b = band(pts, 1000);
        assert!(b.len() <= 1000);
        assert!(b.iter().any(|p| p == &(12_345.0, 9.0)));
        assert!(b.iter().any(|p| p == &(77_777.0, -4.0)));
        assert!(b.windows(2).all(|w| w[0].0 < w[1].0));
    }

    #[test]
    fn a_rolling_mean_of_a_constant_is_it_at_its_windows_centres() {
        let curve = rolling_mean(&[2000.0; 100], 5.0, 1.0);
        assert_eq!(curve.len(), 91);
        assert!((curve[0].0 - 5.5).abs() < 1e-9);
        assert!(curve.iter().all(|p| (p.1 - 2.0).abs() < 1e-12));
        assert!(rolling_mean(&[1.0; 5], 0.0, 1.0).is_empty());
        // thinned, the last window is still there
        let long = rolling_mean(&[1000.0; 100_000], 0.0, 1.0);
        assert!(long.len() <= MAX_POINTS + 1);
        assert!((long.last().unwrap().0 - (99_990.0 + 5.0) * 0.1).abs() < 1e-6);
    }

    #[test]
    fn legend_values_have_three_figures() {
        assert_eq!(tick_3(1234.5), "1230");
        assert_eq!(tick_3(7.2), "7.2");
        assert_eq!(tick_3(0.012345), "0.0123");
        assert_eq!(tick_3(0.0), "0");
    }
}

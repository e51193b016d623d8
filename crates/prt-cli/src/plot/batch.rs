//! A batch's figures: the loss map (Fig. 13), the spread of energy per km,
//! time against energy, and a network's links coloured by energy per km.

use std::collections::BTreeMap;

use anyhow::Result;
use plotters::prelude::*;
use prt_core::loss_map::LossMap;
use prt_core::power::Summary;

use super::okabe_ito::{BLACK, BLUE};
use super::route::{colour_bar, plan_chart};
use super::{LineChart, Series, bounds, chart_on, draw_svg, mesh, pad, viridis};

/// Fig. 13: P_D against speed, a curve per radius of the table; a stretch
/// that touches a cell the source left '-' (filled by the loss map's rule)
/// is dashed.
pub fn loss_map(map: &LossMap) -> LineChart {
    let mut c = LineChart::new(
        format!("loss map {}: P_D against speed", map.name()),
        "speed v (m/s)",
        "loss power P_D (kW)",
    );
    c.y_from_zero = true;
    c.legend_at = SeriesLabelPosition::UpperLeft;
    let speeds = map.speeds_mps();
    let mut any_filled = false;
    let radii = map.curvatures_per_m().len();
    for (j, &k) in map.curvatures_per_m().iter().enumerate() {
        // an ordered quantity, so an ordered scale (viridis short of its faint yellow)
        let color = viridis(0.88 * j as f64 / (radii.max(2) - 1) as f64);
        let label = if k > 0.0 {
            format!("R = {} m", super::tick(1.0 / k))
        } else {
            "straight".to_string()
        };
        let at = |i: usize| (speeds[i], map.cell_w(i, j) / 1e3);
        // runs of given stretches solid, of filled stretches dashed
        let mut labelled = false;
        let mut i = 0;
        while i + 1 < speeds.len() {
            let filled = |i: usize| !(map.cell_given(i, j) && map.cell_given(i + 1, j));
            let dashed = filled(i);
            let start = i;
            while i + 1 < speeds.len() && filled(i) == dashed {
                i += 1;
            }
            let points: Vec<(f64, f64)> = (start..=i).map(at).collect();
            let name = if labelled || dashed {
                String::new()
            } else {
                labelled = true;
                label.clone()
            };
            let s = Series::new(name, color, points);
            c.series.push(if dashed { s.dashed() } else { s });
            any_filled |= dashed;
        }
        if !labelled {
            // every stretch filled: name the curve on its first
            if let Some(s) = c
                .series
                .iter_mut()
                .rev()
                .find(|s| s.color == color && s.label.is_empty())
            {
                s.label = label;
            }
        }
    }
    if any_filled {
        c.series
            .push(Series::new("filled '-' cell (dashed)", BLACK, Vec::new()).dashed());
    }
    c
}

/// Energy per km of a route, kJ/km (the figures' unit).
fn kj_per_km(s: &Summary) -> f64 {
    if s.length_m > 0.0 {
        s.energy_net_j / s.length_m // J/m is kJ/km
    } else {
        f64::NAN
    }
}

/// The histogram of the routes' net energy per km.
pub fn energy_histogram(summaries: &[&Summary]) -> Result<String> {
    let values: Vec<f64> = summaries
        .iter()
        .map(|s| kj_per_km(s))
        .filter(|v| v.is_finite())
        .collect();
    let (lo, hi) = bounds(values.iter().copied(), false);
    let bins = ((values.len() as f64).sqrt().ceil() as usize).clamp(1, 30);
    let width = (hi - lo) / bins as f64;
    let mut counts = vec![0usize; bins];
    for v in &values {
        let b = (((v - lo) / width).floor() as usize).min(bins - 1);
        counts[b] += 1;
    }
    let top = counts.iter().copied().max().unwrap_or(0).max(1) as f64;
    let title = format!("net energy per km, {} routes", values.len());
    draw_svg(|root| {
        let mut chart = chart_on(root, &title, (lo, hi), pad(0.0, top, true, 0.08))?;
        mesh(&mut chart, "net energy per km (kJ/km)", "routes")?;
        chart.draw_series(counts.iter().enumerate().map(|(i, &n)| {
            let x0 = lo + i as f64 * width;
            Rectangle::new([(x0, 0.0), (x0 + width, n as f64)], BLUE.mix(0.8).filled())
        }))?;
        chart.draw_series(counts.iter().enumerate().map(|(i, &n)| {
            let x0 = lo + i as f64 * width;
            Rectangle::new([(x0, 0.0), (x0 + width, n as f64)], WHITE.stroke_width(1))
        }))?;
        Ok(())
    })
}

/// Time against net energy, a point per route.
pub fn time_energy(summaries: &[&Summary]) -> Result<String> {
    let points: Vec<(f64, f64)> = summaries
        .iter()
        .map(|s| (s.time_s, s.energy_net_j / 1e3))
        .collect();
    let (x0, x1) = bounds(points.iter().map(|p| p.0), true);
    let (y0, y1) = bounds(points.iter().map(|p| p.1), true);
    let title = format!("time against net energy, {} routes", points.len());
    draw_svg(|root| {
        let mut chart = chart_on(
            root,
            &title,
            pad(x0, x1, true, 0.05),
            pad(y0, y1, true, 0.08),
        )?;
        mesh(&mut chart, "time (s)", "net energy (kJ)")?;
        chart.draw_series(
            points
                .iter()
                .map(|&p| Circle::new(p, 4, BLUE.mix(0.75).filled())),
        )?;
        Ok(())
    })
}

/// A network link as the routes drove it: its plan polyline, and the net
/// energy per km of each route that used it.
#[derive(Default)]
pub struct LinkUse {
    pub points: Vec<(f64, f64)>,
    pub kj_per_km: Vec<f64>,
}

/// The network in plan: each link coloured by the mean net energy per km
/// of the routes over it, the stations (the routes' ends) marked.
pub fn network(links: &BTreeMap<String, LinkUse>, stations: &[(f64, f64)]) -> Result<String> {
    let means: Vec<(&LinkUse, f64)> = links
        .values()
        .map(|l| {
            (
                l,
                l.kj_per_km.iter().sum::<f64>() / l.kj_per_km.len().max(1) as f64,
            )
        })
        .collect();
    let (lo, hi) = bounds(means.iter().map(|m| m.1), false);
    let all = links
        .values()
        .flat_map(|l| l.points.iter().copied())
        .chain(stations.iter().copied());
    let points: Vec<(f64, f64)> = all.collect();
    draw_svg(|root| {
        let (main, bar) = root.split_horizontally(super::SIZE_PX.0 - 130);
        let title = format!(
            "network: {} links by the mean net energy per km of their routes",
            links.len()
        );
        let mut chart = plan_chart(&main, &title, points.iter().copied())?;
        mesh(&mut chart, "x (m)", "y (m)")?;
        for (l, mean) in &means {
            let c = viridis((mean - lo) / (hi - lo));
            chart.draw_series(std::iter::once(PathElement::new(
                l.points.clone(),
                c.stroke_width(4),
            )))?;
        }
        chart
            .draw_series(stations.iter().map(|&p| {
                EmptyElement::at(p)
                    + Circle::new((0, 0), 6, WHITE.filled())
                    + Circle::new((0, 0), 6, BLACK.stroke_width(2))
            }))?
            .label("station")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.stroke_width(2)));
        super::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        colour_bar(&bar, lo, hi, "net energy per km (kJ/km)")
    })
}

//! A route's figures, after the paper's Figs. 14–18: the plan coloured by
//! speed, the curvature, the speed limit against the driven speed, the
//! power components, the traction power against time, the grade and height
//! (where not flat), and a drive loop's reference against its speed.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use prt_core::Trace;
use prt_core::geometry::Track;
use prt_core::power::Summary;
use prt_core::profile::{self, Limits};

use super::okabe_ito::{BLACK, BLUE, GREEN, ORANGE, PURPLE, VERMILLION};
use super::{FONT, Figure, LineChart, Marker, Series, bounds, chart_on, draw_svg, mesh, viridis};

/// What a route's figures are drawn from.
pub struct RouteData<'a> {
    pub track: &'a Track,
    pub trace: &'a Trace,
    pub summary: &'a Summary,
    pub limits: &'a Limits,
}

/// A speed at or below this is a stop, m/s.
const STOPPED_MPS: f64 = 1e-3;

/// Every figure of the route, by kind: `plan`, `curvature`, `speed`,
/// `power`, `traction`, and `grade` and `reference` where they apply.
pub fn figures(d: &RouteData<'_>) -> Result<Vec<Figure>> {
    let mut out = vec![
        figure("plan", plan(d)?),
        figure("curvature", curvature(d).svg()?),
        figure("speed", speed(d).svg()?),
        figure("power", power(d).svg()?),
        figure("traction", traction(d).svg()?),
    ];
    if !is_flat(d.track) {
        out.push(figure("grade", grade(d)?));
    }
    if let Some(chart) = reference(d) {
        out.push(figure("reference", chart.svg()?));
    }
    Ok(out)
}

fn figure(name: &str, svg: String) -> Figure {
    Figure {
        name: name.into(),
        svg,
    }
}

fn zip(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter().copied().zip(y.iter().copied()).collect()
}

fn kw(x: &[f64], y_w: &[f64]) -> Vec<(f64, f64)> {
    x.iter().zip(y_w).map(|(&x, &y)| (x, y / 1e3)).collect()
}

/// Fig. 15: the signed curvature against s.
pub fn curvature(d: &RouteData<'_>) -> LineChart {
    let mut c = LineChart::new(
        format!("{}: curvature", d.summary.route_id),
        "s (m)",
        "curvature κ (1/m)",
    );
    c.series.push(Series::new(
        "",
        BLUE,
        zip(&d.track.s_m, &d.track.curvature_per_m),
    ));
    c
}

/// Fig. 16: the speed limit (the lower of the top speed and the lateral
/// limit √(a_lat/|κ|)), the top speed alone, and the driven speed, against s.
pub fn speed(d: &RouteData<'_>) -> LineChart {
    let t = d.track;
    let limit: Vec<f64> = profile::speed_limit_squared(t, d.limits)
        .iter()
        .map(|u| u.sqrt())
        .collect();
    // the top speed alone: the limits' and the zones', without curvature
    let mut top = t.clone();
    top.limit_curvature_per_m.iter_mut().for_each(|k| *k = 0.0);
    let top: Vec<f64> = profile::speed_limit_squared(&top, d.limits)
        .iter()
        .map(|u| u.sqrt())
        .collect();
    let mut c = LineChart::new(
        format!("{}: speed limit and driven speed", d.summary.route_id),
        "s (m)",
        "speed v (m/s)",
    );
    c.y_from_zero = true;
    c.headroom = 0.35;
    c.series.push(Series::new(
        "speed limit (top speed, lateral)",
        VERMILLION,
        zip(&t.s_m, &limit),
    ));
    c.series
        .push(Series::new("top speed", GREEN, zip(&t.s_m, &top)).dashed());
    c.series.push(Series::new(
        "driven speed",
        BLUE,
        zip(&d.trace.s_m, &d.trace.speed_mps),
    ));
    c
}

/// Fig. 17: P_K, P_V and P_D (and the grade's part where there is one) against s.
pub fn power(d: &RouteData<'_>) -> LineChart {
    let tr = d.trace;
    let mut c = LineChart::new(
        format!("{}: power components", d.summary.route_id),
        "s (m)",
        "power (kW)",
    );
    c.series.push(Series::new(
        "P_K kinetic",
        BLUE,
        kw(&tr.s_m, &tr.power_kinetic_w),
    ));
    c.series.push(Series::new(
        "P_V aerodynamic",
        ORANGE,
        kw(&tr.s_m, &tr.power_aero_w),
    ));
    c.series.push(Series::new(
        "P_D loss map",
        GREEN,
        kw(&tr.s_m, &tr.power_loss_w),
    ));
    if tr.power_grade_w.iter().any(|p| p.abs() > 1e-9) {
        c.series.push(Series::new(
            "P_D grade",
            PURPLE,
            kw(&tr.s_m, &tr.power_grade_w),
        ));
    }
    c
}

/// Fig. 18: P_T against t, its mean as a line and its peak marked.
pub fn traction(d: &RouteData<'_>) -> LineChart {
    let tr = d.trace;
    let s = d.summary;
    let mut c = LineChart::new(
        format!("{}: traction power", s.route_id),
        "time t (s)",
        "traction power P_T (kW)",
    );
    c.headroom = 0.2;
    c.series
        .push(Series::new("P_T", BLUE, kw(&tr.t_s, &tr.power_traction_w)));
    let t_end = tr.t_s.last().copied().unwrap_or(s.time_s);
    let mean_kw = s.mean_power_w / 1e3;
    c.series.push(
        Series::new(
            format!("mean {mean_kw:.2} kW"),
            VERMILLION,
            vec![(0.0, mean_kw), (t_end, mean_kw)],
        )
        .dashed(),
    );
    let peak = tr
        .t_s
        .iter()
        .zip(&tr.power_traction_w)
        .max_by(|a, b| a.1.total_cmp(b.1));
    if let Some((&t, &p)) = peak {
        c.markers.push(Marker {
            at: (t, p / 1e3),
            note: format!("peak {:.2} kW", p / 1e3),
            color: BLACK,
        });
    }
    c
}

/// A drive loop's reference speed and the speed it drove, against t.
pub fn reference(d: &RouteData<'_>) -> Option<LineChart> {
    let tr = d.trace;
    let reference = tr.extra.iter().find(|c| c.name == "reference_speed_mps")?;
    let mut c = LineChart::new(
        format!(
            "{}: drive loop, reference and driven speed",
            d.summary.route_id
        ),
        "time t (s)",
        "speed v (m/s)",
    );
    c.y_from_zero = true;
    c.headroom = 0.3;
    c.series.push(
        Series::new(
            "reference speed",
            VERMILLION,
            zip(&tr.t_s, &reference.values),
        )
        .dashed(),
    );
    c.series.push(Series::new(
        "driven speed",
        BLUE,
        zip(&tr.t_s, &tr.speed_mps),
    ));
    Some(c)
}

/// No grade anywhere and one height throughout.
pub fn is_flat(t: &Track) -> bool {
    let (lo, hi) = bounds(t.z_m.iter().copied(), false);
    let one_height = t.z_m.len() < 2 || t.z_m.iter().all(|&z| z == t.z_m[0]) || hi - lo < 1e-9;
    one_height && t.grade.iter().all(|g| g.abs() < 1e-9)
}

/// The grade (%) above the height (m), both against s.
pub fn grade(d: &RouteData<'_>) -> Result<String> {
    let t = d.track;
    let id = &d.summary.route_id;
    draw_svg(|root| {
        let (top, bottom) = root.split_vertically(super::SIZE_PX.1 / 2);
        let mut g = LineChart::new(format!("{id}: grade"), "s (m)", "grade (%)");
        g.series.push(Series::new(
            "",
            BLUE,
            t.s_m
                .iter()
                .zip(&t.grade)
                .map(|(&s, &g)| (s, g * 100.0))
                .collect(),
        ));
        g.draw(&top)?;
        let mut h = LineChart::new(format!("{id}: height"), "s (m)", "height z (m)");
        h.series.push(Series::new("", GREEN, zip(&t.s_m, &t.z_m)));
        h.draw(&bottom)
    })
}

/// The speed at `s` along a trace (linear between its samples).
fn speed_at(trace: &Trace, s: f64) -> f64 {
    let i = trace.s_m.partition_point(|&x| x < s);
    match (i.checked_sub(1), trace.s_m.get(i)) {
        (None, _) => trace.speed_mps.first().copied().unwrap_or(0.0),
        (Some(j), None) => trace.speed_mps.get(j).copied().unwrap_or(0.0),
        (Some(j), Some(&b)) => {
            let a = trace.s_m[j];
            let f = if b > a { (s - a) / (b - a) } else { 0.0 };
            trace.speed_mps[j] + f * (trace.speed_mps[i] - trace.speed_mps[j])
        }
    }
}

/// Fig. 14: the centerline in plan, coloured by the driven speed, with
/// its stops marked, and the speed's scale beside it.
pub fn plan(d: &RouteData<'_>) -> Result<String> {
    let t = d.track;
    let points: Vec<(f64, f64, f64)> = t
        .x_m
        .iter()
        .zip(&t.y_m)
        .zip(&t.s_m)
        .map(|((&x, &y), &s)| (x, y, speed_at(d.trace, s)))
        .collect();
    let v_max = points.iter().map(|p| p.2).fold(0.0, f64::max).max(1e-9);
    let stops: Vec<(f64, f64)> = {
        let mut stops = Vec::new();
        let mut was_stopped = false;
        for &(x, y, v) in &points {
            let stopped = v <= STOPPED_MPS;
            if stopped && !was_stopped {
                stops.push((x, y));
            }
            was_stopped = stopped;
        }
        stops
    };
    let title = format!("{}: plan, coloured by speed", d.summary.route_id);
    draw_svg(|root| {
        let (main, bar) = root.split_horizontally(super::SIZE_PX.0 - 120);
        let mut chart = plan_chart(&main, &title, points.iter().map(|p| (p.0, p.1)))?;
        mesh(&mut chart, "x (m)", "y (m)")?;
        let coloured: Vec<(f64, f64, f64)> = thin_3(points.clone(), 4000);
        chart.draw_series(coloured.windows(2).map(|w| {
            let c = viridis(0.5 * (w[0].2 + w[1].2) / v_max);
            PathElement::new(vec![(w[0].0, w[0].1), (w[1].0, w[1].1)], c.stroke_width(4))
        }))?;
        chart
            .draw_series(stops.iter().map(|&p| {
                EmptyElement::at(p)
                    + Circle::new((0, 0), 7, BLACK.stroke_width(2))
                    + Circle::new((0, 0), 3, BLACK.filled())
            }))?
            .label("stop")
            .legend(|(x, y)| Circle::new((x + 10, y), 5, BLACK.stroke_width(2)));
        super::legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        colour_bar(&bar, 0.0, v_max, "speed v (m/s)")
    })
}

fn thin_3(points: Vec<(f64, f64, f64)>, max: usize) -> Vec<(f64, f64, f64)> {
    if points.len() <= max {
        return points;
    }
    let k = points.len().div_ceil(max - 1);
    let last = points[points.len() - 1];
    let mut out: Vec<_> = points.into_iter().step_by(k).collect();
    if out.last() != Some(&last) {
        out.push(last);
    }
    out
}

/// A chart of plan coordinates with one scale on both axes (a metre is as
/// long across as up), fitted to the area's plotting box.
pub fn plan_chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: &str,
    points: impl Iterator<Item = (f64, f64)> + Clone,
) -> Result<super::Chart<'a, 'b>> {
    let (x0, x1) = bounds(points.clone().map(|p| p.0), false);
    let (y0, y1) = bounds(points.map(|p| p.1), false);
    let (w, h) = area.dim_in_pixel();
    // the plotting box: the area less the margins, label areas and caption of chart_on
    let box_w = (w as f64 - 2.0 * 14.0 - 72.0).max(10.0);
    let box_h = (h as f64 - 2.0 * 14.0 - 50.0 - 30.0).max(10.0);
    let (dx, dy) = ((x1 - x0) * 1.08, (y1 - y0) * 1.08);
    let scale = (dx / box_w).max(dy / box_h);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let (hw, hh) = (scale * box_w / 2.0, scale * box_h / 2.0);
    chart_on(area, title, (cx - hw, cx + hw), (cy - hh, cy + hh))
}

/// A vertical colour bar of viridis from `lo` to `hi`, labelled.
pub fn colour_bar(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    lo: f64,
    hi: f64,
    label: &str,
) -> Result<()> {
    let mut bar = ChartBuilder::on(area)
        .margin_top(50)
        .margin_bottom(64)
        .margin_right(8)
        .y_label_area_size(72)
        .build_cartesian_2d(0.0..1.0, lo..hi)?;
    bar.configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .disable_x_axis()
        .y_desc(label)
        .y_label_formatter(&|v| super::tick(*v))
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .draw()?;
    const STEPS: usize = 64;
    bar.draw_series((0..STEPS).map(|i| {
        let (a, b) = (i as f64 / STEPS as f64, (i + 1) as f64 / STEPS as f64);
        Rectangle::new(
            [(0.0, lo + a * (hi - lo)), (1.0, lo + b * (hi - lo))],
            viridis((a + b) / 2.0).filled(),
        )
    }))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::plot::thin;

    #[test]
    fn thin_keeps_the_ends() {
        let pts: Vec<(f64, f64)> = (0..10_000).map(|i| (i as f64, 0.0)).collect();
        let t = thin(pts, 100);
        assert!(t.len() <= 101);
        assert_eq!(t[0].0, 0.0);
        assert_eq!(t[t.len() - 1].0, 9999.0);
    }
}

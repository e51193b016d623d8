//! Figures as SVG text, drawn with plotters' SVG backend: one file per
//! figure kind ([`route`] for a route's Figs. 14–18, [`batch`] for the
//! loss map and the batch's spread, [`sizing`] for the envelope, the
//! supercapacitor's deficit and the substation's load), the shared chart
//! helpers here, and [`png`] for the optional PNG copy.
//!
//! Text: the SVG backend writes `<text>` elements with `font-family
//! "sans-serif"` and lays labels out by its own estimate of their width, so
//! drawing an SVG needs no font at all; the viewer's fonts show them. The
//! PNG copy renders the SVG with resvg and the DejaVu Sans file bundled in
//! `assets/` (nothing from the system). Colours are the Okabe–Ito palette,
//! safe for the common colour-vision deficiencies, and viridis for a scale.

pub mod batch;
pub mod png;
pub mod route;
pub mod sizing;

use anyhow::Result;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

/// One figure: its file name without the extension, and its SVG text.
pub struct Figure {
    pub name: String,
    pub svg: String,
}

/// Every figure's size in px.
pub const SIZE_PX: (u32, u32) = (900, 520);

/// The font family of every text; [`png`] maps it to the bundled font.
pub const FONT: &str = "sans-serif";

/// The Okabe–Ito palette (Okabe and Ito, 2008), in its usual order.
#[allow(dead_code)] // the palette whole, though not every colour is used yet
pub mod okabe_ito {
    use plotters::style::RGBColor;
    pub const BLACK: RGBColor = RGBColor(0, 0, 0);
    pub const ORANGE: RGBColor = RGBColor(230, 159, 0);
    pub const SKY_BLUE: RGBColor = RGBColor(86, 180, 233);
    pub const GREEN: RGBColor = RGBColor(0, 158, 115);
    #[allow(dead_code)] // faint on white: kept for completeness of the palette
    pub const YELLOW: RGBColor = RGBColor(240, 228, 66);
    pub const BLUE: RGBColor = RGBColor(0, 114, 178);
    pub const VERMILLION: RGBColor = RGBColor(213, 94, 0);
    pub const PURPLE: RGBColor = RGBColor(204, 121, 167);
    /// For series in turn (yellow last: it is faint on white).
    pub const CYCLE: [RGBColor; 7] = [BLUE, VERMILLION, GREEN, ORANGE, PURPLE, SKY_BLUE, BLACK];
}

/// Viridis at `f` in [0, 1] (clamped), linear between nine of its stops:
/// a scale that reads in grey and for colour-blind readers.
pub fn viridis(f: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 45, 123),
        (59, 82, 139),
        (44, 114, 142),
        (33, 145, 140),
        (40, 174, 128),
        (94, 201, 98),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let f = if f.is_finite() {
        f.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = f * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let t = x - i as f64;
    let mix = |a: u8, b: u8| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A tick label: integers without a point, others with at most four
/// significant decimals, no trailing zeros, never "-0".
pub fn tick(v: f64) -> String {
    if v.abs() < 1e-12 {
        return "0".into();
    }
    if (v - v.round()).abs() < 1e-9 * v.abs().max(1.0) {
        return format!("{:.0}", v.round());
    }
    let decimals = (4 - v.abs().log10().floor() as i32).clamp(1, 8) as usize;
    let s = format!("{v:.decimals$}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// At most `max` points of a polyline: every k-th, and always the last.
pub fn thin(points: Vec<(f64, f64)>, max: usize) -> Vec<(f64, f64)> {
    if points.len() <= max || max < 2 {
        return points;
    }
    let k = points.len().div_ceil(max - 1);
    let last = points[points.len() - 1];
    let mut out: Vec<(f64, f64)> = points.into_iter().step_by(k).collect();
    if out.last() != Some(&last) {
        out.push(last);
    }
    out
}

/// Points per drawn series: finer than the figure's pixels.
pub const MAX_POINTS: usize = 3000;

/// A curve of a line chart.
pub struct Series {
    pub label: String,
    pub color: RGBColor,
    pub points: Vec<(f64, f64)>,
    pub dashed: bool,
}

impl Series {
    pub fn new(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.into(),
            color,
            points: thin(points, MAX_POINTS),
            dashed: false,
        }
    }

    pub fn dashed(mut self) -> Series {
        self.dashed = true;
        self
    }
}

/// A point marked with a dot and a note beside it.
pub struct Marker {
    pub at: (f64, f64),
    pub note: String,
    pub color: RGBColor,
}

/// A line chart: title, axis labels (quantity and unit), curves, marks.
pub struct LineChart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub markers: Vec<Marker>,
    /// The y axis starts at 0 (or lower, if the data do).
    pub y_from_zero: bool,
    /// Room above the data, as a share of their span (for a legend to sit clear of them).
    pub headroom: f64,
    pub legend_at: SeriesLabelPosition,
}

impl LineChart {
    pub fn new(title: impl Into<String>, x_label: &str, y_label: &str) -> LineChart {
        LineChart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            markers: Vec::new(),
            y_from_zero: false,
            headroom: 0.08,
            legend_at: SeriesLabelPosition::UpperRight,
        }
    }

    /// The SVG of the chart alone.
    pub fn svg(&self) -> Result<String> {
        draw_svg(|root| self.draw(root))
    }

    /// Draws the chart on `area`.
    pub fn draw(&self, area: &DrawingArea<SVGBackend<'_>, Shift>) -> Result<()> {
        let points = || self.series.iter().flat_map(|s| s.points.iter());
        let marks = self.markers.iter().map(|m| &m.at);
        let (x0, x1) = bounds(points().chain(marks.clone()).map(|p| p.0), false);
        let (y0, y1) = bounds(points().chain(marks).map(|p| p.1), self.y_from_zero);
        let mut chart = chart_on(
            area,
            &self.title,
            (x0, x1),
            pad(y0, y1, self.y_from_zero, self.headroom),
        )?;
        mesh(&mut chart, &self.x_label, &self.y_label)?;
        for s in &self.series {
            let color = s.color;
            let style = color.stroke_width(2);
            let drawn = if s.dashed {
                chart.draw_series(DashedLineSeries::new(s.points.iter().copied(), 8, 5, style))?
            } else {
                chart.draw_series(LineSeries::new(s.points.iter().copied(), style))?
            };
            if !s.label.is_empty() {
                let dashed = s.dashed;
                drawn.label(s.label.as_str()).legend(move |(x, y)| {
                    let points = vec![(x, y), (x + 24, y)];
                    if dashed {
                        DashedPathElement::new(points, 6, 4, style).into_dyn()
                    } else {
                        PathElement::new(points, style).into_dyn()
                    }
                });
            }
        }
        for m in &self.markers {
            // the note to the right of the dot, or to its left near the right edge
            let (x_px, _) = chart.backend_coord(&m.at);
            let right_px = chart.plotting_area().get_pixel_range().0.end;
            let note_px = note_width_px(&m.note);
            let dx = if x_px + 8 + note_px > right_px {
                -8 - note_px
            } else {
                8
            };
            chart.draw_series(std::iter::once(
                EmptyElement::at(m.at)
                    + Circle::new((0, 0), 5, m.color.filled())
                    + Text::new(m.note.clone(), (dx, -18), (FONT, 15).into_font()),
            ))?;
        }
        if self.series.iter().any(|s| !s.label.is_empty()) {
            legend(&mut chart, self.legend_at.clone())?;
        }
        Ok(())
    }
}

/// About how wide a note of 15 px text is, px (the SVG backend's own
/// estimate is not at hand; a character is at most about 0.6 em).
fn note_width_px(note: &str) -> i32 {
    (note.chars().count() as f64 * 15.0 * 0.6).ceil() as i32
}

/// The chart type of every figure here: f64 against f64.
pub type Chart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// A chart with the house margins and label areas on `area`.
pub fn chart_on<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, Shift>,
    title: &str,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> Result<Chart<'a, 'b>> {
    Ok(ChartBuilder::on(area)
        .caption(title, (FONT, 21))
        .margin(14)
        .x_label_area_size(50)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)?)
}

/// Axes with their labels (quantity and unit) and a light grid.
pub fn mesh(chart: &mut Chart<'_, '_>, x_label: &str, y_label: &str) -> Result<()> {
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|v| tick(*v))
        .y_label_formatter(&|v| tick(*v))
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .bold_line_style(RGBColor(225, 225, 225))
        .light_line_style(RGBColor(245, 245, 245))
        .draw()?;
    Ok(())
}

/// The legend, on a white box with a border.
pub fn legend<'a, 'b: 'a>(chart: &mut Chart<'a, 'b>, at: SeriesLabelPosition) -> Result<()> {
    chart
        .configure_series_labels()
        .position(at)
        .background_style(WHITE.mix(0.9))
        .border_style(RGBColor(150, 150, 150))
        .label_font((FONT, 15))
        .margin(10)
        .draw()?;
    Ok(())
}

/// A new white SVG page of [`SIZE_PX`], drawn by `draw`.
pub fn draw_svg(
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> Result<()>,
) -> Result<String> {
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, SIZE_PX).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    Ok(text)
}

/// The smallest and largest finite value (0 included if `from_zero`); a
/// unit span around a single value; (0, 1) for none.
pub fn bounds(values: impl Iterator<Item = f64>, from_zero: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if from_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if lo > hi {
        // no finite value
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * hi.abs().max(1.0) {
        let half = (hi.abs() * 0.05).max(0.5);
        return (lo - half, hi + half);
    }
    (lo, hi)
}

/// A y range with room above (and below, unless it starts at 0) for the
/// curves not to touch the frame.
pub fn pad(lo: f64, hi: f64, from_zero: bool, headroom: f64) -> (f64, f64) {
    let room = (hi - lo) * 0.08;
    let lo = if from_zero && lo >= 0.0 {
        lo
    } else {
        lo - room
    };
    (lo, hi + (hi - lo) * headroom)
}

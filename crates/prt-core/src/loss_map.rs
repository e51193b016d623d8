//! The map of additional power loss P_D(v, R) (the paper's Tables 1 and 2).
//!
//! # File format
//!
//! A CSV file; lines starting with `#` are comments. The first row is the
//! header: `speed_mps`, then one column per curve radius in metres, the
//! first of them `inf` (or `straight`) for the straight track. Radii must strictly decrease
//! from left to right, so curvature 1/R strictly increases. Each further row
//! is one speed in m/s (strictly increasing) followed by the mean additional
//! power loss in **W** at that speed and radius. A cell of `-` is a
//! combination that was not simulated; an empty cell is an error (a
//! forgotten value must not pass for one not simulated). A file may be at
//! most [`MAX_LOSS_MAP_BYTES`]: a loss map is a few KB.
//!
//! # Axes and lookup
//!
//! Internally the axes are speed (m/s) and curvature κ = 1/R (1/m), so the
//! straight is the grid line κ = 0. A row of zeros at speed 0 is implied
//! (no speed, no loss) unless the file has a row for speed 0. The lookup is
//! bilinear in (speed, |κ|) and returns the table's value exactly at a grid
//! point.
//!
//! # Filling the '-' cells
//!
//! In the paper a '-' marks speeds whose centripetal acceleration v²/R
//! exceeds 1.5 m/s². A minimum-time profile stays below that limit at every
//! sample, but the segment between two samples may straddle an entry into a
//! curve, so the lookup may touch such cells. Each missing cell is filled
//! from its own speed row, linearly in curvature through the two given cells
//! of that row nearest to it in curvature (for the paper's map, always the
//! row's two largest feasible curvatures, so this is an extrapolation). A
//! result below zero would be a loss that drives the vehicle, so it is set to
//! zero (the shipped map never needs it). A row with a missing cell and fewer
//! than two values is an error.
//!
//! # Outside the map
//!
//! A speed above the largest row or a curvature above the largest column
//! (radius below the smallest) is an error naming the value, never a silent
//! clamp; [`OutOfRange::Extrapolate`] opts into linear extrapolation from the
//! edge cells instead.

use std::path::Path;

use crate::error::{Axis, Error, ErrorKind, IoCause, Num, Result, RouteId};
use crate::read::{Cancel, Expect};

const ECO_MOBILITY_CSV: &str = include_str!("../../../data/loss_maps/eco-mobility.csv");

/// The largest loss-map file read, bytes (by bytes actually read: a device
/// or a FIFO is read this far and refused). The paper's map is 1.3 KB.
pub const MAX_LOSS_MAP_BYTES: u64 = 16 << 20;

/// Names accepted by [`LossMap::preset`].
pub const LOSS_MAP_PRESETS: &str = "eco-mobility";

/// Relative slack at the map's top edges, so that rounding (1/3 computed one way or
/// another) does not push a 3 m arc outside a map whose smallest radius is 3 m.
const EDGE_TOLERANCE: f64 = 1e-9;

/// What a lookup outside the map does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OutOfRange {
    /// Refuse: the caller reports the route, the position and the value.
    #[default]
    Error,
    /// Extend the edge cells linearly (an explicit opt-in).
    Extrapolate,
}

/// What is wrong with one cell of a loss-map file (the error names its
/// line, column and text).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CellProblem {
    #[error("should be the header `speed_mps`")]
    NotTheHeader,
    #[error("is not a radius in m (a number, or `inf` for straight)")]
    RadiusNotANumber,
    #[error("must be a positive radius in m")]
    RadiusNotPositive,
    #[error(
        "breaks the order: radii must strictly decrease from left to right \
         (the column before is {})",
        radius_text(*previous_m)
    )]
    RadiiNotDecreasing { previous_m: f64 },
    #[error("should be `inf`: the first radius column is the straight")]
    FirstRadiusNotStraight,
    #[error("is not a speed in m/s")]
    SpeedNotANumber,
    #[error("must be a finite speed >= 0")]
    SpeedNotFinite,
    #[error(
        "breaks the order: speeds must strictly increase (the row before is {} m/s)",
        Num(*previous_mps)
    )]
    SpeedsNotIncreasing { previous_mps: f64 },
    #[error("is not a power loss in W (a number, or `-`)")]
    LossNotANumber,
    #[error("is empty: give a power loss in W, or `-` for a combination not simulated")]
    LossEmpty,
    #[error("must be a finite power loss >= 0 W")]
    LossNotFinite,
}

fn radius_text(radius_m: f64) -> String {
    if radius_m.is_infinite() {
        "the straight".to_owned()
    } else {
        format!("{} m", Num(radius_m))
    }
}

/// What is wrong with the table of a loss-map file as a whole.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableProblem {
    #[error("line {line} is not valid CSV: {message}")]
    NotCsv { line: u64, message: String },
    #[error("has no header row (`speed_mps,inf,150,...`)")]
    NoHeader,
    #[error("the header on line {line} has {count} radius column(s); at least 2 are needed")]
    TooFewRadii { line: u64, count: usize },
    #[error("line {line} has {cells} cells, the header has {expected}")]
    RowWidth {
        line: u64,
        cells: usize,
        expected: usize,
    },
    #[error("has no speed rows")]
    NoSpeedRows,
    #[error(
        "the row for speed {} m/s has {count} value(s); \
         at least 2 are needed to fill its '-' cells",
        Num(*speed_mps)
    )]
    TooFewValuesToFill { speed_mps: f64, count: usize },
    #[error(
        "the grid's {} axis must hold at least 2 finite values, strictly increasing from 0",
        axis.field()
    )]
    GridAxis { axis: Axis },
    #[error(
        "the grid has {cells} power cell(s) and {given} given flag(s) for \
         {speeds} speeds by {curvatures} curvatures"
    )]
    GridSize {
        cells: usize,
        given: usize,
        speeds: usize,
        curvatures: usize,
    },
    #[error(
        "the grid cell [{speed_index}, {curvature_index}] is {}, not a finite power loss >= 0 W",
        Num(*value_w)
    )]
    GridCell {
        speed_index: usize,
        curvature_index: usize,
        value_w: f64,
    },
}

/// A lookup outside the map: the axis it left, the value on that axis (the
/// speed, m/s, or the curvature, 1/m, either sign) and the map's bound there
/// (its largest speed or its largest curvature).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OutsideMap {
    pub axis: Axis,
    pub value: f64,
    pub bound: f64,
}

impl OutsideMap {
    /// The error for this lookup: at `s_m` on a route, or for a vehicle state (None).
    pub fn into_error(self, at: Option<(RouteId, f64)>) -> Error {
        let OutsideMap { axis, value, bound } = self;
        match (at, axis) {
            (None, axis) => ErrorKind::StateOutsideLossMap { axis, value, bound },
            (Some((route, s_m)), Axis::Speed) => ErrorKind::SpeedOutsideLossMap {
                route,
                s_m,
                speed_mps: value,
                max_speed_mps: bound,
            },
            (Some((route, s_m)), Axis::Curvature) => ErrorKind::CurvatureOutsideLossMap {
                route,
                s_m,
                radius_m: 1.0 / value.abs(),
                min_radius_m: 1.0 / bound,
            },
        }
        .into()
    }
}

impl From<OutsideMap> for Error {
    /// The error for a vehicle state.
    fn from(outside: OutsideMap) -> Error {
        outside.into_error(None)
    }
}

/// The loss map: a filled grid over (speed, curvature).
#[derive(Debug, Clone, PartialEq)]
pub struct LossMap {
    name: String,
    speeds_mps: Vec<f64>,
    curvatures_per_m: Vec<f64>,
    /// Row-major: `power_w[i * curvatures.len() + j]` at speed i, curvature j.
    power_w: Vec<f64>,
    /// Whether a cell was given in the source (false: filled by the rule above).
    given: Vec<bool>,
    out_of_range: OutOfRange,
}

/// Where a value falls on one axis: the lower grid index and the weight of the upper one.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Bracket {
    index: usize,
    weight: f64,
}

fn bracket(axis: &[f64], x: f64, policy: OutOfRange) -> Option<Bracket> {
    let n = axis.len();
    let (first, last) = (axis[0], axis[n - 1]);
    if x.is_nan() {
        return None;
    }
    if x > last || x < first {
        if x > last && x <= last * (1.0 + EDGE_TOLERANCE) {
            return Some(Bracket {
                index: n - 2,
                weight: 1.0,
            });
        }
        return match policy {
            OutOfRange::Error => None,
            OutOfRange::Extrapolate if x.is_finite() => {
                let index = if x > last { n - 2 } else { 0 };
                Some(Bracket {
                    index,
                    weight: (x - axis[index]) / (axis[index + 1] - axis[index]),
                })
            }
            OutOfRange::Extrapolate => None,
        };
    }
    // first index whose value is > x, minus one: axis[index] <= x < axis[index + 1]
    let upper = axis.partition_point(|&a| a <= x);
    let index = upper.saturating_sub(1).min(n - 2);
    let weight = (x - axis[index]) / (axis[index + 1] - axis[index]);
    Some(Bracket { index, weight })
}

impl LossMap {
    /// A shipped map by name (see `data/loss_maps/`).
    pub fn preset(name: &str) -> Result<LossMap> {
        match name {
            "eco-mobility" => {
                // parsed once: the parse is ~27 µs, more than the evaluation
                // of a short route, and Settings::default() asks for it
                // (a unit test reads the shipped file; were it broken, every
                // call would give its error, not a panic)
                static PARSED: std::sync::OnceLock<Result<LossMap>> = std::sync::OnceLock::new();
                PARSED
                    .get_or_init(|| LossMap::from_csv_str(ECO_MOBILITY_CSV, "eco-mobility"))
                    .clone()
            }
            _ => Err(ErrorKind::UnknownPreset {
                kind: "loss map",
                name: name.to_owned(),
                known: LOSS_MAP_PRESETS,
            }
            .into()),
        }
    }

    /// The paper's map (the "eco-mobility" preset).
    #[allow(clippy::expect_used)]
    pub fn eco_mobility() -> LossMap {
        // cannot fail: the preset's name is its own, and the unit tests
        // (every_table1_cell_at_its_grid_point and others) parse the shipped
        // file, which include_str! fixes at build time
        LossMap::preset("eco-mobility").expect("the shipped loss map is well formed")
    }

    /// Reads a map from a CSV file of the form described in the module docs,
    /// at most [`MAX_LOSS_MAP_BYTES`] of it.
    pub fn from_csv_path(path: impl AsRef<Path>) -> Result<LossMap> {
        LossMap::from_csv_path_cancellable(path, &Cancel::never())
    }

    /// [`LossMap::from_csv_path`], given up when `cancel` says so while the
    /// file (a FIFO, a device) blocks its open or read
    /// ([`ErrorKind::ReadCancelled`]); see [`crate::read`].
    pub fn from_csv_path_cancellable(path: impl AsRef<Path>, cancel: &Cancel) -> Result<LossMap> {
        let path = path.as_ref();
        let text = crate::read::read_text(path, MAX_LOSS_MAP_BYTES, Expect::Text, cancel).map_err(
            |e| {
                Error::from(e.into_kind(path, |bytes| IoCause::LossMapTooLarge {
                    bytes,
                    max_bytes: MAX_LOSS_MAP_BYTES,
                }))
            },
        )?;
        LossMap::from_csv_str(&text, &path.display().to_string())
    }

    /// Parses a map from CSV text; `source_name` names it in errors.
    pub fn from_csv_str(text: &str, source_name: &str) -> Result<LossMap> {
        let format_err = |line: u64, column: usize, value: &str, problem: CellProblem| {
            Error::from(ErrorKind::LossMapFormat {
                source_name: source_name.to_owned(),
                line,
                column,
                value: value.to_owned(),
                problem,
            })
        };
        let shape_err = |problem: TableProblem| {
            Error::from(ErrorKind::LossMapShape {
                source_name: source_name.to_owned(),
                problem,
            })
        };

        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .comment(Some(b'#'))
            .flexible(true)
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());

        let mut curvatures: Vec<f64> = Vec::new();
        let mut speeds: Vec<f64> = Vec::new();
        let mut cells: Vec<Option<f64>> = Vec::new();
        let mut header_seen = false;

        for record in reader.records() {
            let record = record.map_err(|e| {
                let line = e.position().map(|p| p.line()).unwrap_or(0);
                shape_err(TableProblem::NotCsv {
                    line,
                    message: e.to_string(),
                })
            })?;
            let line = record.position().map(|p| p.line()).unwrap_or(0);
            if record.iter().all(|c| c.is_empty()) {
                continue;
            }
            if !header_seen {
                header_seen = true;
                let first = record.get(0).unwrap_or("");
                if !first.eq_ignore_ascii_case("speed_mps") {
                    return Err(format_err(line, 1, first, CellProblem::NotTheHeader));
                }
                if record.len() < 3 {
                    return Err(shape_err(TableProblem::TooFewRadii {
                        line,
                        count: record.len() - 1,
                    }));
                }
                for (j, cell) in record.iter().enumerate().skip(1) {
                    let curvature = if cell.eq_ignore_ascii_case("inf")
                        || cell.eq_ignore_ascii_case("straight")
                    {
                        0.0
                    } else {
                        let radius: f64 = cell.parse().map_err(|_| {
                            format_err(line, j + 1, cell, CellProblem::RadiusNotANumber)
                        })?;
                        if !(radius.is_finite() && radius > 0.0) {
                            return Err(format_err(
                                line,
                                j + 1,
                                cell,
                                CellProblem::RadiusNotPositive,
                            ));
                        }
                        1.0 / radius
                    };
                    if let Some(&prev) = curvatures.last()
                        && curvature <= prev
                    {
                        return Err(format_err(
                            line,
                            j + 1,
                            cell,
                            CellProblem::RadiiNotDecreasing {
                                previous_m: 1.0 / prev,
                            },
                        ));
                    }
                    curvatures.push(curvature);
                }
                if curvatures.first() != Some(&0.0) {
                    return Err(format_err(
                        line,
                        2,
                        record.get(1).unwrap_or(""),
                        CellProblem::FirstRadiusNotStraight,
                    ));
                }
                continue;
            }
            let width = curvatures.len() + 1;
            if record.len() != width {
                return Err(shape_err(TableProblem::RowWidth {
                    line,
                    cells: record.len(),
                    expected: width,
                }));
            }
            let speed_cell = record.get(0).unwrap_or("");
            let speed: f64 = speed_cell
                .parse()
                .map_err(|_| format_err(line, 1, speed_cell, CellProblem::SpeedNotANumber))?;
            if !(speed.is_finite() && speed >= 0.0) {
                return Err(format_err(line, 1, speed_cell, CellProblem::SpeedNotFinite));
            }
            if let Some(&prev) = speeds.last()
                && speed <= prev
            {
                return Err(format_err(
                    line,
                    1,
                    speed_cell,
                    CellProblem::SpeedsNotIncreasing { previous_mps: prev },
                ));
            }
            if speeds.is_empty() && speed > 0.0 {
                // the implied row of zeros at standstill
                speeds.push(0.0);
                cells.extend(std::iter::repeat_n(Some(0.0), curvatures.len()));
            }
            speeds.push(speed);
            for (j, cell) in record.iter().enumerate().skip(1) {
                if cell.is_empty() {
                    return Err(format_err(line, j + 1, cell, CellProblem::LossEmpty));
                }
                if cell == "-" {
                    cells.push(None);
                    continue;
                }
                let value: f64 = cell
                    .parse()
                    .map_err(|_| format_err(line, j + 1, cell, CellProblem::LossNotANumber))?;
                if !(value.is_finite() && value >= 0.0) {
                    return Err(format_err(line, j + 1, cell, CellProblem::LossNotFinite));
                }
                cells.push(Some(value));
            }
        }
        if !header_seen {
            return Err(shape_err(TableProblem::NoHeader));
        }
        if speeds.len() < 2 {
            return Err(shape_err(TableProblem::NoSpeedRows));
        }

        let width = curvatures.len();
        let mut power_w = Vec::with_capacity(cells.len());
        let mut given = Vec::with_capacity(cells.len());
        for (i, row) in cells.chunks(width).enumerate() {
            let known: Vec<usize> = (0..width).filter(|&j| row[j].is_some()).collect();
            if known.len() < width && known.len() < 2 {
                return Err(shape_err(TableProblem::TooFewValuesToFill {
                    speed_mps: speeds[i],
                    count: known.len(),
                }));
            }
            for j in 0..width {
                given.push(row[j].is_some());
                let value = match row[j] {
                    Some(v) => v,
                    None => {
                        // the two given cells of the row nearest in curvature, and the line through them
                        let mut near = known.clone();
                        near.sort_by(|&a, &b| {
                            let (da, db) = (
                                (curvatures[a] - curvatures[j]).abs(),
                                (curvatures[b] - curvatures[j]).abs(),
                            );
                            da.total_cmp(&db).then(a.cmp(&b))
                        });
                        // (near holds at least 2 given cells: checked above)
                        let (Some(&a), Some(&b)) = (near.first(), near.get(1)) else {
                            return Err(shape_err(TableProblem::TooFewValuesToFill {
                                speed_mps: speeds[i],
                                count: known.len(),
                            }));
                        };
                        let (ka, kb) = (curvatures[a], curvatures[b]);
                        let (pa, pb) = (row[a].unwrap_or(0.0), row[b].unwrap_or(0.0));
                        (pa + (pb - pa) * (curvatures[j] - ka) / (kb - ka)).max(0.0)
                    }
                };
                power_w.push(value);
            }
        }

        Ok(LossMap {
            name: source_name.to_owned(),
            speeds_mps: speeds,
            curvatures_per_m: curvatures,
            power_w,
            given,
            out_of_range: OutOfRange::Error,
        })
    }

    /// A map from its filled grid, as [`LossMap::speeds_mps`],
    /// [`LossMap::curvatures_per_m`], [`LossMap::power_grid_w`] and
    /// [`LossMap::given_grid`] give it: what a copy in another process (a
    /// pickle) is rebuilt from, exactly, where its CSV would not round-trip
    /// the curvatures (1/R). The grid is checked as a file's is.
    pub fn from_grid(
        name: &str,
        speeds_mps: Vec<f64>,
        curvatures_per_m: Vec<f64>,
        power_w: Vec<f64>,
        given: Vec<bool>,
    ) -> Result<LossMap> {
        let shape_err = |problem: TableProblem| {
            Error::from(ErrorKind::LossMapShape {
                source_name: name.to_owned(),
                problem,
            })
        };
        let axis_ok = |axis: &[f64]| {
            axis.len() >= 2
                && axis[0] == 0.0
                && axis.iter().all(|x| x.is_finite())
                && axis.windows(2).all(|w| w[0] < w[1])
        };
        for (axis, values) in [
            (Axis::Speed, &speeds_mps),
            (Axis::Curvature, &curvatures_per_m),
        ] {
            if !axis_ok(values) {
                return Err(shape_err(TableProblem::GridAxis { axis }));
            }
        }
        let (rows, cols) = (speeds_mps.len(), curvatures_per_m.len());
        if power_w.len() != rows * cols || given.len() != rows * cols {
            return Err(shape_err(TableProblem::GridSize {
                cells: power_w.len(),
                given: given.len(),
                speeds: rows,
                curvatures: cols,
            }));
        }
        if let Some(k) = power_w.iter().position(|p| !(p.is_finite() && *p >= 0.0)) {
            return Err(shape_err(TableProblem::GridCell {
                speed_index: k / cols,
                curvature_index: k % cols,
                value_w: power_w[k],
            }));
        }
        Ok(LossMap {
            name: name.to_owned(),
            speeds_mps,
            curvatures_per_m,
            power_w,
            given,
            out_of_range: OutOfRange::Error,
        })
    }

    /// The filled grid, W, row-major: speed `i`, curvature `j` at
    /// `i * curvatures_per_m().len() + j` (see [`LossMap::cell_w`]).
    pub fn power_grid_w(&self) -> &[f64] {
        &self.power_w
    }

    /// Which cells the source gave, laid out as [`LossMap::power_grid_w`].
    pub fn given_grid(&self) -> &[bool] {
        &self.given
    }

    /// The same map with another policy for lookups outside it.
    pub fn with_out_of_range(mut self, policy: OutOfRange) -> LossMap {
        self.out_of_range = policy;
        self
    }

    pub fn out_of_range(&self) -> OutOfRange {
        self.out_of_range
    }

    /// The preset name or the path the map came from.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The speed axis, m/s, ascending, starting at 0.
    pub fn speeds_mps(&self) -> &[f64] {
        &self.speeds_mps
    }

    /// The curvature axis, 1/m, ascending (0 is the straight).
    pub fn curvatures_per_m(&self) -> &[f64] {
        &self.curvatures_per_m
    }

    /// The grid value at speed index `i`, curvature index `j`, W.
    pub fn cell_w(&self, i: usize, j: usize) -> f64 {
        self.power_w[i * self.curvatures_per_m.len() + j]
    }

    /// Whether that cell was given in the source (false: filled by the '-' rule).
    pub fn cell_given(&self, i: usize, j: usize) -> bool {
        self.given[i * self.curvatures_per_m.len() + j]
    }

    /// The largest speed of the map, m/s.
    pub fn max_speed_mps(&self) -> f64 {
        // a map has at least 2 rows (from_csv_str refuses fewer)
        self.speeds_mps.last().copied().unwrap_or(0.0)
    }

    /// The largest curvature of the map, 1/m.
    pub fn max_curvature_per_m(&self) -> f64 {
        // a map has at least 2 columns (from_csv_str refuses fewer)
        self.curvatures_per_m.last().copied().unwrap_or(0.0)
    }

    /// The smallest radius of the map, m.
    pub fn min_radius_m(&self) -> f64 {
        1.0 / self.max_curvature_per_m()
    }

    /// Additional power loss in W at `speed_mps` (≥ 0) on a curve of curvature
    /// `curvature_per_m` (either sign), bilinear. `Err(axis)` when the point is
    /// outside the map and the policy is [`OutOfRange::Error`].
    pub fn power_loss_w(&self, speed_mps: f64, curvature_per_m: f64) -> Result<f64, Axis> {
        let sb = bracket(&self.speeds_mps, speed_mps, self.out_of_range).ok_or(Axis::Speed)?;
        let cb = bracket(
            &self.curvatures_per_m,
            curvature_per_m.abs(),
            self.out_of_range,
        )
        .ok_or(Axis::Curvature)?;
        Ok(self.interpolate(sb, cb))
    }

    /// [`LossMap::power_loss_w`], an error naming the value and the map's
    /// bound when the point is outside: the lookup callers report.
    pub fn checked_loss_w(&self, speed_mps: f64, curvature_per_m: f64) -> Result<f64, OutsideMap> {
        self.power_loss_w(speed_mps, curvature_per_m)
            .map_err(|axis| self.outside(axis, speed_mps, curvature_per_m))
    }

    /// A lookup of (`speed_mps`, `curvature_per_m`) that left the map on `axis`.
    pub fn outside(&self, axis: Axis, speed_mps: f64, curvature_per_m: f64) -> OutsideMap {
        let (value, bound) = match axis {
            Axis::Speed => (speed_mps, self.max_speed_mps()),
            Axis::Curvature => (curvature_per_m, self.max_curvature_per_m()),
        };
        OutsideMap { axis, value, bound }
    }

    /// Whether a curvature (either sign) is inside the map, or the map extrapolates.
    pub fn covers_curvature(&self, curvature_per_m: f64) -> bool {
        let k = curvature_per_m.abs();
        match self.out_of_range {
            OutOfRange::Extrapolate => k.is_finite(),
            OutOfRange::Error => k <= self.max_curvature_per_m() * (1.0 + EDGE_TOLERANCE),
        }
    }

    /// A lookup that remembers where the last one fell: along a route speed
    /// and curvature change little from one segment to the next, so the
    /// bracket is usually the same cell or its neighbour. Same values as
    /// [`LossMap::power_loss_w`].
    pub fn cursor(&self) -> Cursor<'_> {
        Cursor {
            map: self,
            speed_index: 0,
            curvature_index: 0,
            last: None,
        }
    }

    #[inline(always)]
    fn interpolate(&self, sb: Bracket, cb: Bracket) -> f64 {
        let w = self.curvatures_per_m.len();
        let row = sb.index * w + cb.index;
        let (p00, p01) = (self.power_w[row], self.power_w[row + 1]);
        let (p10, p11) = (self.power_w[row + w], self.power_w[row + w + 1]);
        // (1 - t) a + t b is exact at t = 0 and t = 1, so grid points return the table
        let lerp = |a: f64, b: f64, t: f64| (1.0 - t) * a + t * b;
        lerp(
            lerp(p00, p01, cb.weight),
            lerp(p10, p11, cb.weight),
            sb.weight,
        )
    }
}

/// See [`LossMap::cursor`].
#[derive(Debug, Clone)]
pub struct Cursor<'a> {
    map: &'a LossMap,
    speed_index: usize,
    curvature_index: usize,
    /// The last lookup's point (as bits, so that a zero's sign never
    /// matches the other) and its power, if it found one: on a line or an
    /// arc driven at a steady speed the next segment asks the same again,
    /// and then gets the same value without the brackets' divisions.
    last: Option<(u64, u64, f64)>,
}

/// [`bracket`], trying the cell of the last lookup first.
#[inline(always)]
fn bracket_near(axis: &[f64], x: f64, policy: OutOfRange, hint: &mut usize) -> Option<Bracket> {
    let i = *hint;
    if axis[i] <= x && x < axis[i + 1] {
        return Some(Bracket {
            index: i,
            weight: (x - axis[i]) / (axis[i + 1] - axis[i]),
        });
    }
    let b = bracket(axis, x, policy)?;
    *hint = b.index;
    Some(b)
}

impl Cursor<'_> {
    /// [`Cursor::power_loss_w`] at each pair of `speeds_mps` and
    /// `curvatures_per_m` in turn, into `out`, up to the first pair outside
    /// the map: how many it gave.
    ///
    /// Along a route, speed and curvature stay in one cell of the map for
    /// many segments at a time. Eight pairs that all fall in the cursor's
    /// cell take its weights and corners in one straight run, with no
    /// branch, which the compiler turns into vector instructions; any other
    /// eight go one lookup at a time. Either way each value is the one
    /// lookup's (the same operations in the same order), bit for bit.
    #[inline(always)]
    pub(crate) fn losses_into(
        &mut self,
        speeds_mps: &[f64],
        curvatures_per_m: &[f64],
        out: &mut [f64],
    ) -> usize {
        const RUN: usize = 8;
        let n = out.len().min(speeds_mps.len()).min(curvatures_per_m.len());
        let m = self.map;
        let width = m.curvatures_per_m.len();
        let mut done = 0;
        while done < n {
            let end = (done + RUN).min(n);
            let (v, k) = (&speeds_mps[done..end], &curvatures_per_m[done..end]);
            let (i, j) = (self.speed_index, self.curvature_index);
            let (s0, s1) = (m.speeds_mps[i], m.speeds_mps[i + 1]);
            let (c0, c1) = (m.curvatures_per_m[j], m.curvatures_per_m[j + 1]);
            let inside = v.iter().zip(k).fold(true, |all, (&v, &k)| {
                all & (s0 <= v) & (v < s1) & (c0 <= k.abs()) & (k.abs() < c1)
            });
            if end - done == RUN && inside {
                let row = i * width + j;
                let (p00, p01) = (m.power_w[row], m.power_w[row + 1]);
                let (p10, p11) = (m.power_w[row + width], m.power_w[row + width + 1]);
                // `bracket_near` in the cursor's cells, then `interpolate`
                // written out: through `interpolate` itself the run is not
                // vectorised (0.4 µs more a dense route)
                let lerp = |a: f64, b: f64, t: f64| (1.0 - t) * a + t * b;
                for ((p, &v), &k) in out[done..end].iter_mut().zip(v).zip(k) {
                    let ws = (v - s0) / (s1 - s0);
                    let wc = (k.abs() - c0) / (c1 - c0);
                    *p = lerp(lerp(p00, p01, wc), lerp(p10, p11, wc), ws);
                }
                self.last = Some((
                    v[RUN - 1].to_bits(),
                    k[RUN - 1].abs().to_bits(),
                    out[end - 1],
                ));
            } else {
                for ((p, &v), &k) in out[done..end].iter_mut().zip(v).zip(k) {
                    match self.power_loss_w(v, k) {
                        Ok(x) => *p = x,
                        Err(_) => return done,
                    }
                    done += 1;
                }
                continue;
            }
            done = end;
        }
        n
    }

    /// As [`LossMap::power_loss_w`].
    #[inline(always)]
    pub fn power_loss_w(&mut self, speed_mps: f64, curvature_per_m: f64) -> Result<f64, Axis> {
        let key = (speed_mps.to_bits(), curvature_per_m.abs().to_bits());
        if let Some((speed, curvature, p)) = self.last
            && (speed, curvature) == key
        {
            return Ok(p);
        }
        let m = self.map;
        let sb = bracket_near(
            &m.speeds_mps,
            speed_mps,
            m.out_of_range,
            &mut self.speed_index,
        )
        .ok_or(Axis::Speed)?;
        let cb = bracket_near(
            &m.curvatures_per_m,
            curvature_per_m.abs(),
            m.out_of_range,
            &mut self.curvature_index,
        )
        .ok_or(Axis::Curvature)?;
        let p = m.interpolate(sb, cb);
        self.last = Some((key.0, key.1, p));
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn a_map_rebuilt_from_its_grid_is_equal() {
        let csv = "speed_mps,inf,7,3\n1,10,20,-\n2.5,30,40,55.5\n";
        let map = LossMap::from_csv_str(csv, "custom.csv")
            .unwrap()
            .with_out_of_range(OutOfRange::Extrapolate);
        let copy = LossMap::from_grid(
            map.name(),
            map.speeds_mps().to_vec(),
            map.curvatures_per_m().to_vec(),
            map.power_grid_w().to_vec(),
            map.given_grid().to_vec(),
        )
        .unwrap()
        .with_out_of_range(map.out_of_range());
        assert_eq!(copy, map);
        assert!(!copy.cell_given(1, 2));
    }

    #[test]
    fn a_grid_that_is_not_a_map_is_refused() {
        let map = LossMap::eco_mobility();
        let parts = || {
            (
                map.speeds_mps().to_vec(),
                map.curvatures_per_m().to_vec(),
                map.power_grid_w().to_vec(),
                map.given_grid().to_vec(),
            )
        };
        fn problem((s, c, p, g): (Vec<f64>, Vec<f64>, Vec<f64>, Vec<bool>)) -> TableProblem {
            let result = LossMap::from_grid("m", s, c, p, g);
            match result.map(|_| ()).map_err(Error::into_kind) {
                Err(ErrorKind::LossMapShape { problem, .. }) => problem,
                other => panic!("{other:?}"),
            }
        }
        let (mut s, c, p, g) = parts();
        s.swap(1, 2);
        assert_eq!(
            problem((s, c, p, g)),
            TableProblem::GridAxis { axis: Axis::Speed }
        );
        let (s, mut c, p, g) = parts();
        c[0] = 0.01;
        assert_eq!(
            problem((s, c, p, g)),
            TableProblem::GridAxis {
                axis: Axis::Curvature
            }
        );
        let (s, c, mut p, g) = parts();
        p.pop();
        assert!(matches!(
            problem((s, c, p, g)),
            TableProblem::GridSize { .. }
        ));
        let (s, c, mut p, g) = parts();
        let cols = c.len();
        p[cols + 1] = f64::NAN;
        assert_eq!(
            problem((s, c, p, g)).to_string(),
            "the grid cell [1, 1] is NaN, not a finite power loss >= 0 W"
        );
    }

    /// Table 1 as printed (kW), rows V = 0.1 ... 15 m/s, columns R = 3 ... 150 m, None for '-'.
    fn table1() -> Vec<(f64, [Option<f64>; 13])> {
        const D: Option<f64> = None;
        let s = |v: f64| Some(v);
        vec![
            (0.1, [s(0.01); 13]),
            (0.5, [s(0.05); 13]),
            (
                1.0,
                [
                    0.18, 0.16, 0.16, 0.15, 0.15, 0.15, 0.15, 0.15, 0.15, 0.15, 0.15, 0.15, 0.15,
                ]
                .map(Some),
            ),
            (
                1.5,
                [
                    0.39, 0.36, 0.35, 0.32, 0.31, 0.31, 0.31, 0.31, 0.30, 0.30, 0.30, 0.29, 0.29,
                ]
                .map(Some),
            ),
            (
                2.0,
                [
                    0.80, 0.69, 0.65, 0.61, 0.59, 0.58, 0.57, 0.56, 0.55, 0.54, 0.54, 0.51, 0.50,
                ]
                .map(Some),
            ),
            (
                2.5,
                [
                    D,
                    D,
                    s(1.18),
                    s(1.05),
                    s(0.98),
                    s(0.95),
                    s(0.92),
                    s(0.89),
                    s(0.86),
                    s(0.85),
                    s(0.84),
                    s(0.78),
                    s(0.77),
                ],
            ),
            (
                5.0,
                [
                    D,
                    D,
                    D,
                    D,
                    D,
                    D,
                    D,
                    s(4.01),
                    s(3.72),
                    s(3.57),
                    s(3.48),
                    s(3.29),
                    s(3.22),
                ],
            ),
            (
                7.5,
                [
                    D,
                    D,
                    D,
                    D,
                    D,
                    D,
                    D,
                    D,
                    D,
                    s(6.69),
                    s(6.36),
                    s(5.75),
                    s(5.52),
                ],
            ),
            (10.0, [D, D, D, D, D, D, D, D, D, D, D, s(8.34), s(7.81)]),
            (12.5, [D, D, D, D, D, D, D, D, D, D, D, D, s(10.50)]),
            (15.0, [D, D, D, D, D, D, D, D, D, D, D, D, s(13.70)]),
        ]
    }
    const RADII: [f64; 13] = [
        3.0, 4.0, 5.0, 7.5, 10.0, 12.5, 15.0, 20.0, 30.0, 40.0, 50.0, 100.0, 150.0,
    ];
    /// Table 2, column P_D (kW): the straight.
    const TABLE2_PD: [(f64, f64); 11] = [
        (0.1, 0.0148),
        (0.5, 0.0493),
        (1.0, 0.1506),
        (1.5, 0.3016),
        (2.0, 0.5043),
        (2.5, 0.7762),
        (5.0, 3.2222),
        (7.5, 5.5192),
        (10.0, 7.8112),
        (12.5, 10.5112),
        (15.0, 13.6770),
    ];

    #[test]
    fn every_table1_cell_at_its_grid_point() {
        let map = LossMap::eco_mobility();
        let (mut checked, mut filled) = (0, 0);
        for (v, row) in table1() {
            for (r, cell) in RADII.iter().zip(row) {
                let got = map.power_loss_w(v, 1.0 / r).unwrap();
                match cell {
                    Some(kw) => {
                        // the table's own value, to the floating-point digit
                        assert_relative_eq!(got, kw * 1000.0, max_relative = 1e-15);
                        checked += 1;
                    }
                    // a '-' cell: beyond the paper's 1.5 m/s^2, filled, by the line through
                    // the row's two largest given curvatures
                    None => {
                        assert!(v * v / r > 1.5, "V = {v}, R = {r}: '-' inside the limit");
                        let i = map.speeds_mps().iter().position(|&x| x == v).unwrap();
                        let j = map
                            .curvatures_per_m()
                            .iter()
                            .position(|&k| k == 1.0 / r)
                            .unwrap();
                        assert!(!map.cell_given(i, j));
                        let k = map.curvatures_per_m();
                        let last = (0..k.len()).rev().find(|&q| map.cell_given(i, q)).unwrap();
                        let (pa, pb) = (map.cell_w(i, last - 1), map.cell_w(i, last));
                        let want = pb + (pb - pa) / (k[last] - k[last - 1]) * (1.0 / r - k[last]);
                        assert_relative_eq!(got, want, max_relative = 1e-12);
                        assert!(got > 0.0);
                        filled += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 13 * 5 + 11 + 6 + 4 + 2 + 1 + 1);
        assert_eq!(checked + filled, 11 * 13);
    }

    #[test]
    fn table2_straight_column_at_its_grid_points() {
        let map = LossMap::eco_mobility();
        for (v, kw) in TABLE2_PD {
            // the file's cell, which is the table's kW value times 1000 to the last bit
            assert_relative_eq!(
                map.power_loss_w(v, 0.0).unwrap(),
                kw * 1000.0,
                max_relative = 1e-15
            );
            // curvature sign does not matter
            assert_eq!(
                map.power_loss_w(v, -0.0).unwrap(),
                map.power_loss_w(v, 0.0).unwrap()
            );
        }
    }

    #[test]
    fn dash_cells_follow_the_fill_rule() {
        let map = LossMap::eco_mobility();
        let k = map.curvatures_per_m().to_vec();
        // row V = 10 m/s (index 9: 0 is the implied zero row): given inf, 150, 100
        let i = map.speeds_mps().iter().position(|&v| v == 10.0).unwrap();
        assert!(map.cell_given(i, 2) && !map.cell_given(i, 3));
        let slope = (8340.0 - 7810.0) / (k[2] - k[1]);
        for j in 3..k.len() {
            assert_relative_eq!(
                map.cell_w(i, j),
                8340.0 + slope * (k[j] - k[2]),
                max_relative = 1e-12
            );
        }
        // row V = 12.5: only inf and 150 given, the loss falls with curvature there
        let i = map.speeds_mps().iter().position(|&v| v == 12.5).unwrap();
        let slope = (10500.0 - 10511.2) / (k[1] - k[0]);
        assert_relative_eq!(
            map.cell_w(i, k.len() - 1),
            10500.0 + slope * (1.0 / 3.0 - 1.0 / 150.0),
            max_relative = 1e-12
        );
    }

    #[test]
    fn the_cursor_gives_the_same_values_as_the_plain_lookup() {
        let map = LossMap::eco_mobility();
        let mut cursor = map.cursor();
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for k in 0..20_000 {
            // wander and jump, on and off grid points, in and out of range
            let v = if k % 7 == 0 {
                map.speeds_mps()[k % 12]
            } else {
                next() * 16.0
            };
            let c = if k % 5 == 0 {
                map.curvatures_per_m()[k % 14]
            } else {
                (next() - 0.5) * 0.7
            };
            // each point asked again at once, with the curvature's sign
            // flipped and once more: the cursor's remembered point each time
            for (v, c) in [(v, c), (v, c), (v, -c), (v, c)] {
                assert_eq!(
                    cursor.power_loss_w(v, c),
                    map.power_loss_w(v, c),
                    "v = {v}, k = {c}"
                );
            }
        }
    }

    #[test]
    fn implied_zero_row_and_bilinear_between() {
        let map = LossMap::eco_mobility();
        assert_eq!(map.power_loss_w(0.0, 0.1).unwrap(), 0.0);
        assert_relative_eq!(
            map.power_loss_w(0.05, 0.0).unwrap(),
            7.4,
            max_relative = 1e-12
        );
        // halfway between V = 2 and 2.5 on R = 10 and R = 7.5
        let (k0, k1) = (1.0 / 10.0, 1.0 / 7.5);
        let mid = map.power_loss_w(2.25, 0.5 * (k0 + k1)).unwrap();
        assert_relative_eq!(
            mid,
            (590.0 + 610.0 + 980.0 + 1050.0) / 4.0,
            max_relative = 1e-12
        );
    }

    #[test]
    fn outside_the_map_is_refused_or_extrapolated_on_request() {
        let map = LossMap::eco_mobility();
        assert_eq!(map.power_loss_w(15.01, 0.0), Err(Axis::Speed));
        assert_eq!(map.power_loss_w(5.0, 1.0 / 2.9), Err(Axis::Curvature));
        assert_eq!(map.power_loss_w(5.0, -1.0 / 2.9), Err(Axis::Curvature));
        assert_eq!(map.power_loss_w(-0.5, 0.0), Err(Axis::Speed));
        assert_eq!(map.power_loss_w(f64::NAN, 0.0), Err(Axis::Speed));
        assert_eq!(map.power_loss_w(1.0, f64::NAN), Err(Axis::Curvature));
        // a hair above 1/3 from rounding is inside
        assert!(map.power_loss_w(1.0, 1.0 / 3.0 * (1.0 + 1e-12)).is_ok());
        assert_eq!(map.min_radius_m(), 3.0);
        assert_eq!(map.max_speed_mps(), 15.0);

        let ext = map.clone().with_out_of_range(OutOfRange::Extrapolate);
        let p = ext.power_loss_w(16.0, 0.0).unwrap();
        let slope = (13677.0 - 10511.2) / 2.5;
        assert_relative_eq!(p, 13677.0 + slope, max_relative = 1e-12);
    }

    #[test]
    fn malformed_files_name_line_column_and_value() {
        let cases: [(&str, &str); 10] = [
            (
                "speed,inf,10\n1,2,3\n",
                "line 1, column 1: \"speed\" should be the header `speed_mps`",
            ),
            (
                "speed_mps,inf,10\n1,2,x\n",
                "line 2, column 3: \"x\" is not a power loss in W",
            ),
            (
                "speed_mps,inf,10\n1,2,-3\n",
                "line 2, column 3: \"-3\" must be a finite power loss >= 0 W",
            ),
            (
                "speed_mps,inf,10\n1,2\n",
                "line 2 has 2 cells, the header has 3",
            ),
            (
                "speed_mps,10,20\n1,2,3\n",
                "line 1, column 3: \"20\" breaks the order",
            ),
            (
                "speed_mps,inf,10\n2,2,3\n1,2,3\n",
                "line 3, column 1: \"1\" breaks the order",
            ),
            (
                "speed_mps,inf,0\n1,2,3\n",
                "line 1, column 3: \"0\" must be a positive radius",
            ),
            (
                "speed_mps,inf,10,5\n1,2,-,-\n",
                "the row for speed 1 m/s has 1 value(s)",
            ),
            ("# only a comment\n", "has no header row"),
            (
                "speed_mps,20,10\n1,2,3\n",
                "line 1, column 2: \"20\" should be `inf`",
            ),
        ];
        let err = |text: &str| LossMap::from_csv_str(text, "mine.csv").unwrap_err();
        assert!(matches!(
            err("speed_mps,inf,10\n2,2,3\n1,2,3\n").kind(),
            ErrorKind::LossMapFormat {
                line: 3,
                column: 1,
                problem: CellProblem::SpeedsNotIncreasing { previous_mps: 2.0 },
                ..
            }
        ));
        assert!(
            err("speed_mps,inf,10,10\n1,2,3,4\n")
                .to_string()
                .ends_with("(the column before is 10 m)")
        );
        assert!(matches!(
            err("speed_mps,inf,10,5\n1,2,-,-\n").kind(),
            ErrorKind::LossMapShape {
                problem: TableProblem::TooFewValuesToFill { count: 1, .. },
                ..
            }
        ));
        for (text, want) in cases {
            let err = LossMap::from_csv_str(text, "mine.csv")
                .unwrap_err()
                .to_string();
            assert!(err.starts_with("loss map mine.csv: "), "{err}");
            assert!(err.contains(want), "{text:?}: got {err:?}, want {want:?}");
        }
    }

    /// The checked lookup names the axis, the value and the bound, and
    /// turns into the state's or the route's error.
    #[test]
    fn the_checked_lookup_names_value_and_bound() {
        let map = LossMap::eco_mobility();
        assert_eq!(
            map.checked_loss_w(5.0, 0.05),
            Ok(map.power_loss_w(5.0, 0.05).unwrap())
        );
        let fast = map.checked_loss_w(16.0, 0.0).unwrap_err();
        assert_eq!(
            fast,
            OutsideMap {
                axis: Axis::Speed,
                value: 16.0,
                bound: 15.0
            }
        );
        assert_eq!(
            Error::from(fast).to_string(),
            "speed_mps = 16 is outside the loss map, whose largest speed is 15 m/s"
        );
        assert_eq!(
            Error::from(map.checked_loss_w(-1.0, 0.0).unwrap_err()).to_string(),
            "speed_mps = -1 is outside the loss map, whose smallest speed is 0 m/s"
        );
        let tight = map.checked_loss_w(5.0, -0.5).unwrap_err();
        assert_eq!(
            Error::from(tight).to_string(),
            format!(
                "curvature_per_m = -0.5 is outside the loss map, whose largest curvature is {} 1/m (radius 3 m)",
                1.0 / 3.0
            )
        );
        assert_eq!(
            tight
                .into_error(Some((RouteId::route("r"), 12.34)))
                .to_string(),
            "route \"r\": radius 2 m at s = 12.3 m is below the loss map's smallest radius 3 m"
        );
        assert_eq!(
            fast.into_error(Some((RouteId::route("r"), 5.0)))
                .to_string(),
            "route \"r\": speed 16 m/s at s = 5 m is above the loss map's largest speed 15 m/s"
        );
    }

    #[test]
    fn a_users_map_round_trips() {
        let text = "# mine\nspeed_mps,straight,20,10\n0,0,0,0\n5,100,200,-\n10,400,600,-\n";
        let map = LossMap::from_csv_str(text, "mine").unwrap();
        assert_eq!(map.speeds_mps(), &[0.0, 5.0, 10.0]);
        assert_eq!(map.power_loss_w(5.0, 0.05).unwrap(), 200.0);
        assert_eq!(map.power_loss_w(5.0, 0.1).unwrap(), 300.0); // extrapolated in the row
        assert_eq!(map.power_loss_w(10.0, 0.1).unwrap(), 800.0);
        assert_eq!(map.power_loss_w(10.0, 0.2).unwrap_err(), Axis::Curvature);
    }

    /// A block's losses are the cursor's lookups, one by one, bit for bit:
    /// runs of pairs in one cell (the straight run of eight), runs that
    /// cross cells, negative curvatures, points on grid values, past the
    /// last speed within the edge tolerance, extrapolated (with that
    /// policy), and the first pair outside the map ending the block there.
    #[test]
    fn block_losses_are_the_cursors_lookups() {
        let mut rng = crate::synth::Rng::new(11);
        let eco = LossMap::eco_mobility();
        for map in [eco.clone(), eco.with_out_of_range(OutOfRange::Extrapolate)] {
            let (v_max, k_max) = (map.max_speed_mps(), map.max_curvature_per_m());
            for case in 0..200 {
                let n = 1 + (rng.next_u64() % 140) as usize;
                let (mut v, mut k) = (rng.uniform(0.0, v_max), rng.uniform(-k_max, k_max));
                let mut speeds = vec![];
                let mut curvatures = vec![];
                for _ in 0..n {
                    // mostly small steps (runs in one cell), now and then a jump
                    if rng.uniform(0.0, 1.0) < 0.05 {
                        (v, k) = (rng.uniform(0.0, v_max), rng.uniform(-k_max, k_max));
                    } else {
                        v = (v + rng.uniform(-0.05, 0.1)).clamp(0.0, v_max);
                        k = (k + rng.uniform(-1e-3, 1e-3)).clamp(-k_max, k_max);
                    }
                    speeds.push(v);
                    curvatures.push(k);
                }
                if case % 4 == 1 {
                    speeds[n / 2] = map.speeds_mps()[1];
                    curvatures[n / 3] = -map.curvatures_per_m()[2];
                }
                if case % 4 == 2 {
                    // past the map: at the edge's tolerance, beyond it, NaN
                    let out = [v_max * (1.0 + 0.5 * EDGE_TOLERANCE), v_max * 1.5, f64::NAN];
                    speeds[n * 2 / 3] = out[case / 4 % 3];
                }
                let mut one = map.cursor();
                let expected: Vec<_> = speeds
                    .iter()
                    .zip(&curvatures)
                    .map_while(|(&v, &k)| one.power_loss_w(v, k).ok())
                    .collect();
                let mut block = map.cursor();
                let mut got = vec![f64::NAN; n];
                let count = block.losses_into(&speeds, &curvatures, &mut got);
                assert_eq!(count, expected.len(), "case {case}");
                for (i, (a, b)) in got.iter().zip(&expected).enumerate() {
                    assert_eq!(a.to_bits(), b.to_bits(), "case {case}, pair {i}");
                }
            }
        }
    }
}

//! `--parquet` and `--traces-parquet`: a batch's rows and its traces as
//! Parquet files with typed columns, for pandas, polars, DuckDB and Spark.
//!
//! Unlike the CSV (kJ, kW, for people), every figure is SI and its column
//! is named for its unit (`energy_net_j`, `peak_power_w`): the CSV's
//! columns, with `_kj` and `_kw` as `_j` and `_w`. Figures are float64,
//! null where the route failed (and `peak_factor` null where it has none,
//! as the CSV leaves it empty); `route_id` is a string; `error` a string,
//! null where the route ran.
//!
//! `--traces-parquet` holds every route's samples in one table, the
//! route's `route_id` first on each row, then the trace CSV's columns in
//! SI (`power_traction_w`), then [`EXTRA_TRACE_COLUMNS`], null on the rows
//! of a route whose driving has no such column.
//!
//! Both are written as the routes finish: a part of the batch's rows, or a
//! route's trace, is one record batch, and the writer puts out a row group
//! every [`ROW_GROUP_ROWS`] rows, so a file holds at most one row group in
//! memory however many routes it has. Both go to a temporary renamed into place
//! when complete ([`AtomicFile`]), so a file is whole or not there.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result};
use arrow_array::builder::{Float64Builder, StringBuilder};
use arrow_array::{ArrayRef, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::properties::WriterProperties;
use prt_core::Trace;
use prt_core::batch::Outcome;

use crate::format::Record;
use crate::output::AtomicFile;
use crate::stop::{self, Written};

/// The `--parquet` columns, in order: the CSV's, in SI.
pub const SUMMARY_COLUMNS: [&str; 16] = [
    "route_id",
    "length_m",
    "time_s",
    "mean_speed_mps",
    "max_speed_mps",
    "max_lateral_accel_mps2",
    "energy_net_j",
    "energy_motoring_j",
    "energy_braking_j",
    "energy_aero_j",
    "energy_loss_j",
    "energy_grade_j",
    "peak_power_w",
    "mean_power_w",
    "peak_factor",
    "error",
];

/// The `--traces-parquet` sample columns every route has, after `route_id`.
pub const TRACE_COLUMNS: [&str; 11] = [
    "s_m",
    "t_s",
    "speed_mps",
    "accel_mps2",
    "curvature_per_m",
    "grade",
    "power_kinetic_w",
    "power_aero_w",
    "power_loss_w",
    "power_grade_w",
    "power_traction_w",
];

/// The columns a driving may add to a trace (the drive loop's reference
/// speed and force), null for the routes without them.
pub const EXTRA_TRACE_COLUMNS: [&str; 2] = ["reference_speed_mps", "force_n"];

/// Rows a row group holds at most: about 15 MB of a trace's float64
/// columns before compression.
pub const ROW_GROUP_ROWS: usize = 128 * 1024;

/// Why `--parquet` or `--traces-parquet` cannot go to standard output.
pub fn not_stdout(flag: &str) -> String {
    format!(
        "{flag} needs a file (a Parquet reader starts from the file's end), not standard output"
    )
}

/// One Parquet output being written.
struct ParquetFile {
    path: PathBuf,
    schema: SchemaRef,
    writer: ArrowWriter<AtomicFile>,
}

impl ParquetFile {
    fn create(path: &Path, schema: Schema) -> Result<ParquetFile> {
        let schema = Arc::new(schema);
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_max_row_group_row_count(Some(ROW_GROUP_ROWS))
            .build();
        let writer = ArrowWriter::try_new(AtomicFile::create(path)?, schema.clone(), Some(props))
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok(ParquetFile {
            path: path.to_owned(),
            schema,
            writer,
        })
    }

    fn write(&mut self, columns: Vec<ArrayRef>) -> Result<()> {
        stop::check_io()?;
        let shown = || format!("cannot write {}", self.path.display());
        let batch = RecordBatch::try_new(self.schema.clone(), columns).with_context(shown)?;
        self.writer.write(&batch).with_context(shown)
    }

    /// Writes the last row group and the footer, and puts the file in place.
    fn finish(self) -> Result<()> {
        let file = self
            .writer
            .into_inner()
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        file.commit(Written::Output)
    }
}

fn field(name: &str, data_type: DataType, nullable: bool) -> Field {
    Field::new(name, data_type, nullable)
}

/// The `--parquet` file: one row per route.
pub struct SummaryParquet(ParquetFile);

impl SummaryParquet {
    pub fn create(path: &Path) -> Result<SummaryParquet> {
        let fields = SUMMARY_COLUMNS.iter().map(|&name| match name {
            "route_id" => field(name, DataType::Utf8, false),
            "error" => field(name, DataType::Utf8, true),
            _ => field(name, DataType::Float64, true),
        });
        Ok(SummaryParquet(ParquetFile::create(
            path,
            Schema::new(fields.collect::<Vec<_>>()),
        )?))
    }

    /// The rows of a part: `records` are its outcomes' rows (a route whose
    /// trace file was refused failed there, and fails here too).
    pub fn add(&mut self, outcomes: &[Outcome], records: &[Record]) -> Result<()> {
        let n = records.len();
        let mut ids = StringBuilder::with_capacity(n, n * 8);
        let mut errors = StringBuilder::new();
        let mut figures: Vec<Float64Builder> = (0..SUMMARY_COLUMNS.len() - 2)
            .map(|_| Float64Builder::with_capacity(n))
            .collect();
        for (o, r) in outcomes.iter().zip(records) {
            ids.append_value(&r.route_id);
            match (&o.result, r.ok()) {
                (Ok(eval), true) => {
                    let s = &eval.summary;
                    let values = [
                        s.length_m,
                        s.time_s,
                        s.mean_speed_mps,
                        s.max_speed_mps,
                        s.max_lateral_accel_mps2,
                        s.energy_net_j,
                        s.energy_motoring_j,
                        s.energy_braking_j,
                        s.energy_aero_j,
                        s.energy_loss_j,
                        s.energy_grade_j,
                        s.peak_power_w,
                        s.mean_power_w,
                    ];
                    for (b, v) in figures.iter_mut().zip(values) {
                        b.append_value(v);
                    }
                    let peak = s.peak_factor;
                    figures[values.len()].append_option(peak.is_finite().then_some(peak));
                    errors.append_null();
                }
                _ => {
                    for b in &mut figures {
                        b.append_null();
                    }
                    errors.append_value(&r.error);
                }
            }
        }
        let mut columns: Vec<ArrayRef> = vec![Arc::new(ids.finish())];
        columns.extend(figures.iter_mut().map(|b| Arc::new(b.finish()) as ArrayRef));
        columns.push(Arc::new(errors.finish()));
        self.0.write(columns)
    }

    pub fn finish(self) -> Result<()> {
        self.0.finish()
    }
}

/// The `--traces-parquet` file: every sample of every route that ran.
pub struct TraceParquet(ParquetFile);

impl TraceParquet {
    pub fn create(path: &Path) -> Result<TraceParquet> {
        let mut fields = vec![field("route_id", DataType::Utf8, false)];
        fields.extend(
            TRACE_COLUMNS
                .iter()
                .map(|&name| field(name, DataType::Float64, false)),
        );
        fields.extend(
            EXTRA_TRACE_COLUMNS
                .iter()
                .map(|&name| field(name, DataType::Float64, true)),
        );
        Ok(TraceParquet(ParquetFile::create(
            path,
            Schema::new(fields),
        )?))
    }

    /// The traces of a part's routes that ran (`records` say which: a
    /// route whose trace file was refused failed), a record batch a route:
    /// the part's traces are held already, and one route's copy at a time
    /// is all this adds.
    pub fn add(&mut self, outcomes: &[Outcome], records: &[Record]) -> Result<()> {
        for (o, r) in outcomes.iter().zip(records) {
            if let (Ok(eval), true) = (&o.result, r.ok())
                && let Some(trace) = &eval.trace
            {
                self.add_trace(&o.route_id, trace)?;
            }
        }
        Ok(())
    }

    fn add_trace(&mut self, id: &str, t: &Trace) -> Result<()> {
        if let Some(c) = t
            .extra
            .iter()
            .find(|c| !EXTRA_TRACE_COLUMNS.contains(&c.name))
        {
            anyhow::bail!(
                "cannot write {}: route {id:?} has a trace column {} that --traces-parquet does not hold",
                self.0.path.display(),
                c.name
            );
        }
        let n = t.len();
        let mut ids = StringBuilder::with_capacity(n, n * id.len());
        for _ in 0..n {
            ids.append_value(id);
        }
        let mut columns: Vec<ArrayRef> = vec![Arc::new(ids.finish())];
        columns.extend(
            [
                &t.s_m,
                &t.t_s,
                &t.speed_mps,
                &t.accel_mps2,
                &t.curvature_per_m,
                &t.grade,
                &t.power_kinetic_w,
                &t.power_aero_w,
                &t.power_loss_w,
                &t.power_grade_w,
                &t.power_traction_w,
            ]
            .map(|col| Arc::new(Float64Array::from(col.clone())) as ArrayRef),
        );
        for name in EXTRA_TRACE_COLUMNS {
            let column = match t.extra.iter().find(|c| c.name == name) {
                Some(c) => Float64Array::from(c.values.clone()),
                None => Float64Array::new_null(n),
            };
            columns.push(Arc::new(column));
        }
        self.0.write(columns)
    }

    pub fn finish(self) -> Result<()> {
        self.0.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_columns_are_the_csvs_in_si() {
        let csv = crate::format::CSV_COLUMNS;
        assert_eq!(csv.len(), SUMMARY_COLUMNS.len());
        for (c, p) in csv.iter().zip(SUMMARY_COLUMNS) {
            let si = c.replace("_kj", "_j").replace("_kw", "_w");
            assert_eq!(si, p);
        }
        for (c, p) in crate::format::TRACE_COLUMNS.iter().zip(TRACE_COLUMNS) {
            assert_eq!(c.replace("_kw", "_w"), p);
        }
    }
}

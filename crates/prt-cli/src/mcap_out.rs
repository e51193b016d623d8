//! The per-sample traces as one MCAP file: JSON messages with a JSON
//! schema, one topic per route (`/route/<id>`), log time = time along the
//! trip; each route's summary as an MCAP metadata record.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use mcap::records::{MessageHeader, Metadata};
use prt_core::Trace;
use prt_core::batch::Outcome;
use serde::Serialize;
use serde::ser::SerializeMap;

use crate::format::{self, Record, TRACE_COLUMNS};
use crate::output::AtomicFile;
use crate::stop::{Stoppable, Written};

/// JSON Schema of one trace message.
pub fn trace_schema() -> Result<String> {
    #[derive(Serialize)]
    struct Schema {
        title: &'static str,
        description: &'static str,
        #[serde(rename = "type")]
        kind: &'static str,
        properties: NumberProperties,
        required: [&'static str; TRACE_COLUMNS.len()],
        /// a driving's own columns (a drive loop's reference speed and force)
        #[serde(rename = "additionalProperties")]
        additional_properties: Number,
    }
    #[derive(Serialize)]
    struct Number {
        #[serde(rename = "type")]
        kind: &'static str,
    }
    /// `{"s_m": {"type": "number"}, ...}` in the columns' order.
    struct NumberProperties;
    impl Serialize for NumberProperties {
        fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
            let mut map = serializer.serialize_map(Some(TRACE_COLUMNS.len()))?;
            for c in TRACE_COLUMNS {
                map.serialize_entry(c, &Number { kind: "number" })?;
            }
            map.end()
        }
    }
    let schema = Schema {
        title: "prt_energy.TraceSample",
        description: "One sample of a route: powers in kW hold over the step to the next sample",
        kind: "object",
        properties: NumberProperties,
        required: TRACE_COLUMNS,
        additional_properties: Number { kind: "number" },
    };
    Ok(serde_json::to_string(&schema)?)
}

/// One trace message: the trace columns by name, a non-finite value as null.
struct TraceMessage<'a> {
    names: &'a [std::borrow::Cow<'static, str>],
    values: &'a [f64],
}

impl Serialize for TraceMessage<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.names.len()))?;
        for (name, value) in self.names.iter().zip(self.values) {
            // serde_json writes a non-finite f64 as null
            map.serialize_entry(name.as_ref(), value)?;
        }
        map.end()
    }
}

/// An MCAP file filled route by route.
pub struct McapSink<W: Write + Seek> {
    writer: mcap::Writer<W>,
    schema: u16,
    message: Vec<u8>,
}

impl<W: Write + Seek> McapSink<W> {
    pub fn new(out: W) -> Result<Self> {
        let mut writer = mcap::Writer::new(out)?;
        let schema = writer.add_schema(
            "prt_energy.TraceSample",
            "jsonschema",
            trace_schema()?.as_bytes(),
        )?;
        Ok(McapSink {
            writer,
            schema,
            message: Vec::with_capacity(512),
        })
    }

    /// Adds a successful route's trace and summary (failed routes have
    /// none). Every `rows_per_check` messages it looks at the interrupt flag,
    /// and stops with [`crate::stop::Interrupted`] once a signal came.
    pub fn add(&mut self, o: &Outcome, rows_per_check: usize) -> Result<()> {
        crate::stop::check_io()?;
        let Ok(eval) = &o.result else { return Ok(()) };
        let Some(trace) = &eval.trace else {
            return Ok(());
        };
        let summary = Record::from_summary(&eval.summary);
        self.add_trace(&o.route_id, o.index, trace, &summary, rows_per_check)
    }

    /// Adds a route's trace as the messages of its channel, its extra
    /// columns after the fixed ones as in its trace CSV, and `summary`'s
    /// fields (but `error`) as its metadata record. Interrupted as [`McapSink::add`].
    pub fn add_trace(
        &mut self,
        route_id: &str,
        route_index: usize,
        trace: &Trace,
        summary: &impl Serialize,
        rows_per_check: usize,
    ) -> Result<()> {
        crate::stop::check_io()?;
        let mut meta = BTreeMap::new();
        meta.insert("route_index".to_owned(), route_index.to_string());
        let channel =
            self.writer
                .add_channel(self.schema, &format!("/route/{route_id}"), "json", &meta)?;
        let names = format::trace_header(trace);
        let mut row = Vec::with_capacity(names.len());
        for i in 0..trace.len() {
            if i.is_multiple_of(rows_per_check.max(1)) {
                crate::stop::check_io()?;
            }
            format::trace_row_into(trace, i, &mut row);
            self.message.clear();
            serde_json::to_writer(
                &mut self.message,
                &TraceMessage {
                    names: &names,
                    values: &row,
                },
            )?;
            let log_time = (trace.t_s[i] * 1e9).round() as u64;
            self.writer.write_to_known_channel(
                &MessageHeader {
                    channel_id: channel,
                    sequence: i as u32,
                    log_time,
                    publish_time: log_time,
                },
                &self.message,
            )?;
        }
        let fields: BTreeMap<String, serde_json::Value> =
            serde_json::from_value(serde_json::to_value(summary)?)?;
        let metadata = fields
            .into_iter()
            .filter(|(k, _)| k != "error")
            .map(|(k, v)| (k, v.to_string()))
            .collect();
        self.writer.write_metadata(&Metadata {
            name: format!("summary/{route_id}"),
            metadata,
        })?;
        Ok(())
    }

    /// Writes the summary section and flushes; the output is complete after this.
    pub fn finish(mut self) -> Result<W> {
        self.writer.finish()?;
        let mut out = self.writer.into_inner();
        out.flush()?;
        Ok(out)
    }
}

/// An MCAP file has 16-bit channel ids. The mcap crate (0.26) numbers them
/// from 1 and steps past the one it hands out, which overflows after id
/// 65,535 (a panic in a debug build): so one fewer.
pub const MCAP_MAX_ROUTES: u64 = 65_534;

/// Why a batch of `routes` routes cannot go into one MCAP file, if it cannot.
pub fn past_room(routes: u64) -> Option<String> {
    (routes > MCAP_MAX_ROUTES).then(|| {
        format!(
            "--mcap holds at most {MCAP_MAX_ROUTES} routes (one channel each), this batch has {routes}; split it"
        )
    })
}

/// Why `--mcap` cannot go to standard output.
pub const MCAP_NOT_STDOUT: &str =
    "--mcap needs a file (MCAP is written with seeks), not standard output";

/// What the MCAP writer writes to: its own handle of the temporary file.
type McapOut = BufWriter<Stoppable<File>>;

/// The `--mcap` file of a run: written to a temporary beside it, put in
/// place by [`McapFile::finish`], removed if the run stops first.
pub struct McapFile {
    path: PathBuf,
    sink: McapSink<McapOut>,
    file: AtomicFile,
}

impl McapFile {
    pub fn create(path: &Path) -> Result<McapFile> {
        let mut file = AtomicFile::create(path)?;
        // the MCAP writer seeks, so it writes to its own handle of the
        // temporary file; a signal fails its writes, so that neither a
        // route's messages nor the writer's own finish on drop go on
        let handle = file
            .writer()?
            .get_ref()
            .as_file()
            .try_clone()
            .with_context(|| format!("cannot write {}", path.display()))?;
        let sink = McapSink::new(BufWriter::new(Stoppable(handle)))
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok(McapFile {
            path: path.to_owned(),
            sink,
            file,
        })
    }

    /// The sink, its errors named by the file.
    pub fn add(&mut self, add: impl FnOnce(&mut McapSink<McapOut>) -> Result<()>) -> Result<()> {
        add(&mut self.sink).with_context(|| format!("cannot write {}", self.path.display()))
    }

    /// Completes the file, and syncs it and puts it in place (`commit`).
    pub fn finish(self) -> Result<()> {
        let shown = || format!("cannot write {}", self.path.display());
        let written = self.sink.finish().with_context(shown)?;
        let (handle, _) = written.into_parts();
        // the handle is the temporary's own file (a second descriptor of
        // it), so `commit`'s sync takes what was written through it
        drop(handle);
        self.file.commit(Written::Output)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schema_names_every_trace_column_as_a_required_number() {
        let schema: serde_json::Value = serde_json::from_str(&trace_schema().unwrap()).unwrap();
        assert_eq!(schema["title"], "prt_energy.TraceSample");
        assert_eq!(schema["type"], "object");
        let required: Vec<&str> = schema["required"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c.as_str().unwrap())
            .collect();
        assert_eq!(required, TRACE_COLUMNS);
        for c in TRACE_COLUMNS {
            assert_eq!(schema["properties"][c]["type"], "number", "{c}");
        }
    }

    #[test]
    fn a_message_holds_each_column_bit_for_bit_and_non_finite_values_as_null() {
        let mut row = [0.0; TRACE_COLUMNS.len()];
        for (k, x) in row.iter_mut().enumerate() {
            *x = (k as f64 + 0.1) / 3.0 * 10f64.powi(k as i32 - 5);
        }
        row[4] = f64::NAN;
        row[7] = f64::INFINITY;
        let names: Vec<std::borrow::Cow<'static, str>> =
            TRACE_COLUMNS.iter().map(|&c| c.into()).collect();
        let text = serde_json::to_string(&TraceMessage {
            names: &names,
            values: &row,
        })
        .unwrap();
        let back: serde_json::Map<String, serde_json::Value> = serde_json::from_str(&text).unwrap();
        assert_eq!(back.len(), TRACE_COLUMNS.len());
        for (k, c) in TRACE_COLUMNS.iter().enumerate() {
            match k {
                4 | 7 => assert!(back[*c].is_null(), "{c}"),
                _ => assert_eq!(
                    back[*c].as_f64().unwrap().to_bits(),
                    row[k].to_bits(),
                    "{c}"
                ),
            }
        }
        // the keys stand in the columns' order
        let order: Vec<usize> = TRACE_COLUMNS
            .iter()
            .map(|c| text.find(&format!("\"{c}\":")).unwrap())
            .collect();
        assert!(order.windows(2).all(|w| w[0] < w[1]), "{text}");
    }
}

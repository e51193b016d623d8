//! The per-sample traces as one MCAP file: JSON messages with a JSON
//! schema, one topic per route (`/route/<id>`), log time = time along the
//! trip; each route's summary as an MCAP metadata record.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use anyhow::Result;
use mcap::records::{MessageHeader, Metadata};
use prt_core::batch::Outcome;

use crate::format::{self, Record, TRACE_COLUMNS};

/// JSON Schema of one trace message.
pub fn trace_schema() -> String {
    let props: Vec<String> = TRACE_COLUMNS
        .iter()
        .map(|c| format!("\"{c}\":{{\"type\":\"number\"}}"))
        .collect();
    format!(
        "{{\"title\":\"prt_energy.TraceSample\",\"description\":\"One sample of a route: powers in kW hold over the step to the next sample\",\"type\":\"object\",\"properties\":{{{}}},\"required\":[{}]}}",
        props.join(","),
        TRACE_COLUMNS
            .iter()
            .map(|c| format!("\"{c}\""))
            .collect::<Vec<_>>()
            .join(",")
    )
}

/// An MCAP file filled route by route.
pub struct McapSink<W: Write + Seek> {
    writer: mcap::Writer<W>,
    schema: u16,
    message: String,
}

impl<W: Write + Seek> McapSink<W> {
    pub fn new(out: W) -> Result<Self> {
        let mut writer = mcap::Writer::new(out)?;
        let schema = writer.add_schema(
            "prt_energy.TraceSample",
            "jsonschema",
            trace_schema().as_bytes(),
        )?;
        Ok(McapSink {
            writer,
            schema,
            message: String::with_capacity(512),
        })
    }

    /// Adds a successful route's trace and summary (failed routes have none).
    pub fn add(&mut self, o: &Outcome) -> Result<()> {
        let Ok(eval) = &o.result else { return Ok(()) };
        let Some(trace) = &eval.trace else {
            return Ok(());
        };
        let mut meta = BTreeMap::new();
        meta.insert("route_index".to_owned(), o.index.to_string());
        let channel = self.writer.add_channel(
            self.schema,
            &format!("/route/{}", o.route_id),
            "json",
            &meta,
        )?;
        let message = &mut self.message;
        for (i, row) in format::trace_rows(trace).enumerate() {
            message.clear();
            message.push('{');
            for (k, (name, value)) in TRACE_COLUMNS.iter().zip(row).enumerate() {
                if k > 0 {
                    message.push(',');
                }
                message.push('"');
                message.push_str(name);
                message.push_str("\":");
                message.push_str(&json_number(value));
            }
            message.push('}');
            let log_time = (trace.t_s[i] * 1e9).round() as u64;
            self.writer.write_to_known_channel(
                &MessageHeader {
                    channel_id: channel,
                    sequence: i as u32,
                    log_time,
                    publish_time: log_time,
                },
                message.as_bytes(),
            )?;
        }
        let record = Record::from_summary(&eval.summary);
        let fields = serde_json::to_value(&record)?;
        let metadata = fields
            .as_object()
            .expect("a record is an object")
            .iter()
            .filter(|(k, _)| k.as_str() != "error")
            .map(|(k, v)| (k.clone(), v.to_string()))
            .collect();
        self.writer.write_metadata(&Metadata {
            name: format!("summary/{}", o.route_id),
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

fn json_number(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "null".to_owned()
    }
}

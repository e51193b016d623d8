//! The `--csv` and `--json` files of a batch, written a record at a time as
//! the routes come in (through [`Out`]: whole or not at all, or a stream).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::Serialize;

use crate::output::Out;

/// A CSV file whose header is written when it is opened, so that a batch
/// with no routes still has one.
pub struct CsvSink {
    path: PathBuf,
    writer: csv::Writer<Out>,
}

impl CsvSink {
    pub fn create(path: &Path, header: &[&str]) -> Result<CsvSink> {
        let mut writer = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(Out::create(path)?);
        writer
            .write_record(header)
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok(CsvSink {
            path: path.to_owned(),
            writer,
        })
    }

    pub fn add(&mut self, record: &impl Serialize) -> Result<()> {
        self.writer
            .serialize(record)
            .with_context(|| format!("cannot write {}", self.path.display()))
    }

    pub fn finish(self) -> Result<()> {
        let out = self
            .writer
            .into_inner()
            .map_err(|e| anyhow::anyhow!("cannot write {}: {}", self.path.display(), e.error()))?;
        out.finish()
    }
}

/// A JSON array of records, a record a line apart, inside whatever the
/// command opens it with and closes it with.
pub struct JsonSink {
    path: PathBuf,
    out: Out,
    count: usize,
    pretty: bool,
}

impl JsonSink {
    /// `head` opens the array (and whatever holds it); `pretty` records
    /// are indented.
    pub fn create(path: &Path, head: &str, pretty: bool) -> Result<JsonSink> {
        let mut out = Out::create(path)?;
        out.write_all(head.as_bytes())
            .with_context(|| format!("cannot write {}", path.display()))?;
        Ok(JsonSink {
            path: path.to_owned(),
            out,
            count: 0,
            pretty,
        })
    }

    pub fn add(&mut self, record: &impl Serialize) -> Result<()> {
        let sep = if self.count == 0 { "\n" } else { ",\n" };
        let out = &mut self.out;
        out.write_all(sep.as_bytes())
            .and_then(|()| {
                if self.pretty {
                    serde_json::to_writer_pretty(&mut *out, record)?;
                } else {
                    serde_json::to_writer(&mut *out, record)?;
                }
                Ok(())
            })
            .with_context(|| format!("cannot write {}", self.path.display()))?;
        self.count += 1;
        Ok(())
    }

    /// Closes the array with `tail`, and puts the file in place.
    pub fn finish(mut self, tail: impl FnOnce(&mut dyn Write) -> Result<()>) -> Result<()> {
        tail(&mut self.out).with_context(|| format!("cannot write {}", self.path.display()))?;
        self.out.finish()
    }
}

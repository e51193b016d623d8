//! The `--traces` folder: a CSV per route and the index of them.
//!
//! A trace's file is its route id cleaned ([`format::trace_file_stem`]) and
//! `.csv`; when that name is taken (by an earlier route, the index, or an
//! input or another output in the folder), `~2`, `~3`, ... is added before
//! `.csv`. A cleaned id never holds `~`, so such a name is never what
//! another route's id would give. `index.csv` says which file is whose.
//! Every file is written to a temporary and put in place whole, and never
//! through a symbolic link.

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use prt_core::Trace;

use crate::clash::locations;
use crate::format;
use crate::output::AtomicFile;
use crate::stop::{self, ROWS_PER_CHECK, Written};

/// The index of the trace files, beside them: `route_id,file`, a row per trace.
pub const TRACE_INDEX: &str = "index.csv";

pub struct TraceFolder {
    dir: PathBuf,
    /// Names in the folder that no trace may take: the inputs and outputs there.
    reserved: HashSet<String>,
    /// Names taken by this run's traces.
    used: HashSet<String>,
    index: csv::Writer<AtomicFile>,
}

impl TraceFolder {
    /// Makes the folder and starts its index. `beside` are the inputs and
    /// the other outputs, each with what it is (`the input`, `--csv`): those
    /// in this folder keep their names. `Ok(Err(why))` when the folder
    /// cannot be used as asked (the index would replace one of them, or is
    /// not a regular file).
    pub fn open(dir: &Path, beside: &[(String, PathBuf)]) -> Result<Result<TraceFolder, String>> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the trace directory {}", dir.display()))?;
        let real_dir = std::fs::canonicalize(dir)
            .with_context(|| format!("cannot create the trace directory {}", dir.display()))?;
        let mut reserved: HashMap<String, String> = HashMap::new();
        for (what, path) in beside {
            for place in locations(path) {
                if place.parent() == Some(real_dir.as_path())
                    && let Some(name) = place.file_name()
                {
                    reserved
                        .entry(name.to_string_lossy().into_owned())
                        .or_insert_with(|| format!("{what} {}", path.display()));
                }
            }
        }
        if let Some(what) = reserved.get(TRACE_INDEX) {
            return Ok(Err(format!(
                "--traces {}: the trace index {} would replace {what}; give it another folder or name",
                dir.display(),
                dir.join(TRACE_INDEX).display()
            )));
        }
        let index_path = dir.join(TRACE_INDEX);
        let index = match AtomicFile::create_in_folder(&index_path)? {
            Ok(file) => file,
            Err(what) => {
                return Ok(Err(format!(
                    "cannot write the trace index {}: it is {what}",
                    index_path.display()
                )));
            }
        };
        let mut index = csv::Writer::from_writer(index);
        index
            .write_record(["route_id", "file"])
            .with_context(|| format!("cannot write {}", index_path.display()))?;
        let mut used = HashSet::new();
        used.insert(TRACE_INDEX.to_owned());
        Ok(Ok(TraceFolder {
            dir: dir.to_owned(),
            reserved: reserved.into_keys().collect(),
            used,
            index,
        }))
    }

    /// The file name of the next trace of `route_id`.
    fn name_for(&mut self, route_id: &str) -> String {
        let stem = format::trace_file_stem(route_id);
        let mut name = format!("{stem}.csv");
        let mut k = 1u64;
        while self.reserved.contains(&name) || !self.used.insert(name.clone()) {
            k += 1;
            name = format!("{stem}~{k}.csv");
        }
        name
    }

    /// Writes a route's trace, its extra columns after the fixed ones
    /// ([`format::trace_header`]): `Ok(Some(why))` when its file is refused
    /// (a symbolic link or another file that is not a regular file is in its
    /// place: not followed, not replaced), which is that route's error.
    pub fn write(&mut self, route_id: &str, trace: &Trace) -> Result<Option<String>> {
        let name = self.name_for(route_id);
        let path = self.dir.join(&name);
        let mut file = match AtomicFile::create_in_folder(&path)? {
            Ok(file) => file,
            Err(what) => {
                return Ok(Some(format!(
                    "trace: {} is {what}; the trace is not written",
                    path.display()
                )));
            }
        };
        let filled = (|| -> Result<()> {
            let mut csv = csv::Writer::from_writer(&mut file);
            csv.write_record(format::trace_header(trace).iter().map(|c| c.as_ref()))?;
            let mut row = Vec::new();
            for k in 0..trace.len() {
                if k.is_multiple_of(ROWS_PER_CHECK) {
                    stop::check_io()?;
                }
                format::trace_row_into(trace, k, &mut row);
                csv.write_record(row.iter().map(|x| x.to_string()))?;
            }
            csv.flush()?;
            Ok(())
        })();
        filled.with_context(|| format!("cannot write {}", path.display()))?;
        file.commit(Written::Trace)?;
        self.index
            .write_record([route_id, name.as_str()])
            .with_context(|| format!("cannot write {}", self.dir.join(TRACE_INDEX).display()))?;
        Ok(None)
    }

    /// Puts the index in place.
    pub fn finish(self) -> Result<()> {
        let shown = self.dir.join(TRACE_INDEX);
        let file = self
            .index
            .into_inner()
            .map_err(|e| anyhow::anyhow!("cannot write {}: {}", shown.display(), e.error()))?;
        file.commit(Written::Output)
    }
}

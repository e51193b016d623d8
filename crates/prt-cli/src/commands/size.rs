//! `prt-energy size FILE`: every route driven at minimum time and sized
//! (see `prt_core::sizing`), in parallel, a chunk at a time.
//!
//! The routes' rows are written as they are sized, in input order; the
//! batch's and the fleet's figures, the envelope and the load follow at the
//! end, once every route is in. Every output is written to a temporary and
//! put in place only when the whole run succeeds: a run that fails (a
//! departure naming a route the batch does not have) or is interrupted
//! leaves none of them. Exit codes are eval's: 0 every route sized, 1 some
//! failed, 2 the input or an output cannot be used, 130 interrupted.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use prt_core::Cancel;
use prt_core::Trace;
use prt_core::batch::{self, SettingsOverrides};
use prt_core::memory::held_parts;
use prt_core::network::RouteSource;
use prt_core::sizing::{SizedRoute, Sizer, SizingReport, TraceColumns};

use crate::cli::SizeArgs;
use crate::format;
use crate::output::{AtomicFile, Out, write_atomically};
use crate::size_format::{
    SIZE_CSV_COLUMNS, SIZE_TABLE_ROW_LIMIT, SizeRecord, json_record, render_size_table,
};
use crate::stop::{self, Written};
use crate::{EXIT_INTERRUPTED, EXIT_ROUTE_FAILED, EXIT_UNUSABLE, say};

/// Routes per chunk, as eval's: enough to keep every thread busy, few
/// enough to bound the traces in flight.
const CHUNK_ROUTES: usize = 4096;

pub fn run(args: SizeArgs) -> Result<u8> {
    let mut done = 0usize;
    let result = size(&args, &mut done);
    if stop::interrupted() {
        let removed = stop::remove_written();
        say!(
            "interrupted after {} routes: {}",
            format::thousands(done),
            removed.describe()
        );
        return Ok(EXIT_INTERRUPTED);
    }
    let (table, all_ok) = match result {
        Ok(Some(done)) => done,
        Ok(None) => return Ok(EXIT_UNUSABLE),
        Err(e) => {
            let removed = stop::remove_written();
            if e.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
            }) {
                return Err(e);
            }
            say!("error: {e:#}");
            if removed != stop::Removed::default() {
                say!("the run stopped: {}", removed.describe());
            }
            return Ok(EXIT_UNUSABLE);
        }
    };
    if !args.run.quiet {
        // an output on standard output keeps it to itself: the table goes to stderr then
        if outputs(&args).iter().any(|(_, p)| p == Path::new("-")) {
            crate::stderr_text(&table);
        } else {
            let mut stdout = std::io::stdout().lock();
            stdout.write_all(table.as_bytes())?;
            stdout.flush()?;
        }
    }
    Ok(if all_ok { 0 } else { EXIT_ROUTE_FAILED })
}

/// The outputs asked for, by flag.
fn outputs(args: &SizeArgs) -> Vec<(&'static str, PathBuf)> {
    [
        ("--traces", &args.traces),
        ("--csv", &args.files.csv),
        ("--json", &args.files.json),
        ("--envelope", &args.envelope),
        ("--load", &args.load),
    ]
    .into_iter()
    .filter_map(|(flag, p)| p.clone().map(|p| (flag, p)))
    .collect()
}

/// What a path is, to tell two names of one file apart from two files: the
/// real path of a file that is there, else its folder's real path and its name.
fn identity(path: &Path) -> PathBuf {
    if let Ok(real) = std::fs::canonicalize(path) {
        return real;
    }
    let parent = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let dir = std::fs::canonicalize(parent).unwrap_or_else(|_| parent.to_owned());
    match path.file_name() {
        Some(name) => dir.join(name),
        None => dir,
    }
}

/// An output on an input or on another output: refused, whatever the spelling.
fn check_outputs(
    outputs: &[(&'static str, PathBuf)],
    inputs: &[(&str, PathBuf)],
) -> std::result::Result<(), String> {
    let stdout: Vec<&str> = outputs
        .iter()
        .filter(|(_, p)| p == Path::new("-"))
        .map(|(f, _)| *f)
        .collect();
    if stdout.len() > 1 {
        return Err(format!(
            "{} all write to standard output; give each output its own file",
            stdout.join(" and ")
        ));
    }
    let files: Vec<_> = outputs
        .iter()
        .filter(|(_, p)| p != Path::new("-"))
        .map(|(f, p)| (*f, p, identity(p)))
        .collect();
    for (i, (fa, pa, ka)) in files.iter().enumerate() {
        for (fb, pb, kb) in &files[i + 1..] {
            if ka == kb {
                return Err(format!(
                    "{fa} {} and {fb} {} are the same file; give each output its own file",
                    pa.display(),
                    pb.display()
                ));
            }
        }
        for (what, input) in inputs {
            if std::fs::metadata(input).is_ok() && identity(input) == *ka {
                return Err(format!(
                    "{fa} {} is {what} {}: an output never replaces an input; give it another name",
                    pa.display(),
                    input.display()
                ));
            }
        }
    }
    Ok(())
}

/// The work of a run: `Ok(None)` when the input or an output cannot be
/// used (said on stderr, nothing written), else the table and whether
/// every route was sized. `done` counts the routes whose rows are written.
fn size(args: &SizeArgs, done: &mut usize) -> Result<Option<(String, bool)>> {
    let unusable = |message: &dyn std::fmt::Display| {
        say!("error: {message}");
        Ok(None)
    };
    let outs = outputs(args);
    let mut inputs = vec![("the input", args.files.input.clone())];
    if let Some(cfg) = &args.files.config {
        inputs.push(("--config", cfg.clone()));
    }
    if let Err(e) = check_outputs(&outs, &inputs) {
        return unusable(&e);
    }
    let pool = batch::thread_pool(args.run.threads);
    let cancel = Cancel::new(stop::interrupted);
    let open = || RouteSource::open_cancellable(&args.files.input, args.files.config.as_deref(), &cancel);
    let opened = match &pool {
        Ok(pool) => pool.install(open),
        Err(_) => open(),
    };
    let mut source = match opened {
        Ok(source) => source,
        Err(_) if stop::interrupted() => return Ok(None),
        Err(e) => return unusable(&e),
    };
    if let Some(map) = source.loss_map_path() {
        inputs.push(("the loss map", map.to_owned()));
        if let Err(e) = check_outputs(&outs, &inputs) {
            return unusable(&e);
        }
    }
    let overrides = SettingsOverrides {
        step_m: args.run.step,
        headwind_mps: args.run.headwind,
        driving_mode: args.run.driving,
        ..SettingsOverrides::default()
    };
    let settings = match source.settings.clone().with_overrides(overrides) {
        Ok(settings) => settings,
        Err(e) => return unusable(&e),
    };
    let pool = match pool {
        Ok(pool) => pool,
        Err(e) => return unusable(&format_args!("--threads: {e}")),
    };
    let spec = source.sizing.clone().unwrap_or_default();
    let mut sizer = match Sizer::new(spec, args.envelope.is_some()) {
        Ok(sizer) => sizer.with_traces(args.traces.is_some()),
        Err(e) => return unusable(&e),
    };
    let mut traces = match &args.traces {
        Some(dir) => match TraceFolder::open(dir, &outs, &inputs)? {
            Ok(folder) => Some(folder),
            Err(refused) => return unusable(&refused),
        },
        None => None,
    };
    let mut csv = match &args.files.csv {
        Some(p) => {
            let mut w = csv::WriterBuilder::new()
                .has_headers(false)
                .from_writer(Out::create(p)?);
            w.write_record(SIZE_CSV_COLUMNS)
                .with_context(|| format!("cannot write {}", p.display()))?;
            Some((p.clone(), w))
        }
        None => None,
    };
    let mut json = match &args.files.json {
        Some(p) => {
            let mut out = Out::create(p)?;
            out.write_all(b"{\"routes\": [")
                .with_context(|| format!("cannot write {}", p.display()))?;
            Some((p.clone(), out))
        }
        None => None,
    };
    let mut rows = Vec::new();
    let mut all_ok = true;
    let tick = || !stop::interrupted();
    loop {
        if stop::interrupted() {
            return Ok(None);
        }
        let chunk = source.next_chunk_until(CHUNK_ROUTES, &stop::interrupted)?;
        if chunk.is_empty() {
            break;
        }
        // with traces, parts whose traces together stay within the held bound
        let parts = held_parts(&chunk, settings.step_m, traces.is_some());
        let mut sized = Vec::with_capacity(chunk.len());
        // (route index, why) of traces refused: those routes fail with it
        let mut refused: Vec<(usize, String)> = Vec::new();
        for part in parts {
            let mut part = pool.install(|| sizer.size(&chunk[part], &settings, &tick));
            if stop::interrupted() {
                return Ok(None);
            }
            if let Some(folder) = &mut traces {
                for s in &mut part {
                    stop::check_io()?;
                    if let Some(why) = folder.write(s)? {
                        refused.push((s.index, why));
                    }
                    // written, or refused: not held past its part
                    s.trace = None;
                }
            }
            sized.extend(part);
        }
        for s in &sized {
            let refusal = refused
                .iter()
                .find(|(index, _)| *index == s.index)
                .map(|(_, why)| why.as_str());
            let record = match refusal {
                Some(why) => SizeRecord::from_error(&s.route_id, why),
                None => SizeRecord::from_sized(s),
            };
            if !record.ok() {
                all_ok = false;
                say!(
                    "{}",
                    format::error_line(&s.route_id, s.index, &record.error)
                );
            }
            if let Some((p, w)) = &mut csv {
                w.serialize(&record)
                    .with_context(|| format!("cannot write {}", p.display()))?;
            }
            if let Some((p, out)) = &mut json {
                let sep = if *done == 0 { "\n" } else { ",\n" };
                out.write_all(sep.as_bytes())
                    .and_then(|()| Ok(serde_json::to_writer(&mut *out, &json_record(s, refusal))?))
                    .with_context(|| format!("cannot write {}", p.display()))?;
            }
            if rows.len() <= SIZE_TABLE_ROW_LIMIT {
                rows.push(record);
            }
            *done += 1;
        }
    }
    let report = match sizer.finish() {
        Ok(report) => report,
        // the departures name a route the batch does not have: nothing is kept
        Err(e) => anyhow::bail!("{e}"),
    };
    if let Some((p, w)) = csv {
        let out = w
            .into_inner()
            .map_err(|e| anyhow::anyhow!("cannot write {}: {}", p.display(), e.error()))?;
        out.finish()?;
    }
    if let Some((p, mut out)) = json {
        write_tail(&mut out, &report).with_context(|| format!("cannot write {}", p.display()))?;
        out.finish()?;
    }
    if let Some(folder) = traces {
        folder.finish()?;
    }
    if let (Some(p), Some(rows)) = (&args.envelope, &report.envelope) {
        write_atomically(p, |out| {
            let mut w = csv::Writer::from_writer(out);
            for r in rows {
                w.serialize(r)?;
            }
            w.flush()?;
            Ok(())
        })?;
    }
    if let Some(p) = &args.load {
        write_atomically(p, |out| {
            let mut w = csv::Writer::from_writer(out);
            w.write_record(["t_s", "load_w"])?;
            for (t, load) in report.load.rows() {
                // the bin's start to the microsecond: no 0.30000000000000004
                let t = (t * 1e6).round() / 1e6;
                w.write_record([t.to_string(), load.to_string()])?;
            }
            w.flush()?;
            Ok(())
        })?;
    }
    Ok(Some((
        render_size_table(&rows, &report.batch, &report.fleet),
        all_ok,
    )))
}

/// The end of the JSON: the routes' array closed, the batch and the fleet.
fn write_tail(out: &mut dyn Write, report: &SizingReport) -> Result<()> {
    out.write_all(b"\n],\n\"batch\": ")?;
    serde_json::to_writer_pretty(&mut *out, &report.batch)?;
    out.write_all(b",\n\"fleet\": ")?;
    serde_json::to_writer_pretty(&mut *out, &report.fleet)?;
    out.write_all(b"\n}\n")?;
    Ok(())
}

/// The `--traces` folder: a CSV per route (eval's columns, and the
/// supercapacitor's deficit and the supply's draw), and `index.csv` saying
/// which file is whose. A name taken (by an earlier route, the index, or an
/// input or output in the folder) gets `~2`, `~3`, ... before `.csv`, as
/// eval's do; a trace file is never written through a symbolic link.
struct TraceFolder {
    dir: PathBuf,
    /// Names in the folder no trace may take, and those this run's took.
    taken: std::collections::HashSet<String>,
    index: csv::Writer<AtomicFile>,
}

impl TraceFolder {
    fn open(
        dir: &Path,
        outputs: &[(&'static str, PathBuf)],
        inputs: &[(&str, PathBuf)],
    ) -> Result<std::result::Result<TraceFolder, String>> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the trace directory {}", dir.display()))?;
        let real_dir = std::fs::canonicalize(dir)
            .with_context(|| format!("cannot create the trace directory {}", dir.display()))?;
        let mut taken = std::collections::HashSet::new();
        let files = outputs
            .iter()
            .filter(|(flag, p)| *flag != "--traces" && p != Path::new("-"))
            .map(|(_, p)| p)
            .chain(inputs.iter().map(|(_, p)| p));
        for path in files {
            let place = identity(path);
            if place.parent() == Some(real_dir.as_path())
                && let Some(name) = place.file_name()
            {
                taken.insert(name.to_string_lossy().into_owned());
            }
        }
        if taken.contains(TRACE_INDEX) {
            return Ok(Err(format!(
                "--traces {}: the trace index {} would replace an input or output; give it another folder",
                dir.display(),
                dir.join(TRACE_INDEX).display()
            )));
        }
        taken.insert(TRACE_INDEX.to_owned());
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
        Ok(Ok(TraceFolder {
            dir: dir.to_owned(),
            taken,
            index,
        }))
    }

    /// Writes a sized route's trace; `Ok(Some(why))` when its file is
    /// refused (a symbolic link in its place), which is then its error.
    fn write(&mut self, s: &SizedRoute) -> Result<Option<String>> {
        let (Ok(_), Some(traced)) = (&s.result, &s.trace) else {
            return Ok(None);
        };
        let (trace, columns): &(Trace, TraceColumns) = traced;
        let stem = format::trace_file_stem(&s.route_id);
        let mut name = format!("{stem}.csv");
        let mut k = 1u64;
        while !self.taken.insert(name.clone()) {
            k += 1;
            name = format!("{stem}~{k}.csv");
        }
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
            // the sizing's own columns follow eval's, named and scaled as a
            // trace's extra columns are (kJ, kW)
            let added = [
                ("sc_deficit_j", &columns.sc_deficit_j),
                ("supply_power_w", &columns.supply_power_w),
            ]
            .map(|(name, values)| (format::extra_column(name), values));
            let mut header = format::trace_header(trace);
            header.extend(added.iter().map(|((name, _), _)| name.clone()));
            csv.write_record(header.iter().map(|c| c.as_ref()))?;
            let mut row = Vec::with_capacity(header.len());
            for i in 0..trace.len() {
                if i % ROWS_PER_CHECK == 0 {
                    stop::check_io()?;
                }
                format::trace_row_into(trace, i, &mut row);
                row.extend(added.iter().map(|((_, scale), values)| values[i] * scale));
                csv.write_record(row.iter().map(|x| x.to_string()))?;
            }
            csv.flush()?;
            Ok(())
        })();
        filled.with_context(|| format!("cannot write {}", path.display()))?;
        file.commit(Written::Trace)?;
        self.index
            .write_record([s.route_id.as_str(), name.as_str()])
            .with_context(|| format!("cannot write {}", self.dir.join(TRACE_INDEX).display()))?;
        Ok(None)
    }

    fn finish(self) -> Result<()> {
        let shown = self.dir.join(TRACE_INDEX);
        let file = self
            .index
            .into_inner()
            .map_err(|e| anyhow::anyhow!("cannot write {}: {}", shown.display(), e.error()))?;
        file.commit(Written::Output)
    }
}

/// The index of the trace files, beside them, as eval's.
const TRACE_INDEX: &str = "index.csv";

/// Trace rows written between two looks at the interrupt flag.
const ROWS_PER_CHECK: usize = 4096;

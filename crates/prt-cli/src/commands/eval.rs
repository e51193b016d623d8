//! `prt-energy eval FILE`: every route of the file, in parallel.
//!
//! Routes go through in chunks: each chunk runs on the worker threads, and
//! its rows are written out, in input order, before the next is read. A JSON
//! Lines input is read a chunk at a time, and a network's station pairs are
//! made a chunk at a time ([`RouteSource`]), so a batch of millions of
//! routes runs in bounded memory.
//!
//! Before anything is read, every output is checked against the inputs and
//! the other outputs by what file it is (device and inode for a file that
//! exists, the real folder and the name for one that does not): an output
//! never replaces an input (the JSON, the `--config`, the loss map) or
//! another output. Trace files never take the name of an input or another
//! output in their folder, and are never written through a symbolic link.
//!
//! A signal stops every loop within a fraction of a second (see
//! [`crate::stop`]): what this run wrote is removed, and stderr says so.

use std::collections::{HashMap, HashSet};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use prt_core::Cancel;
use prt_core::Trace;
use prt_core::batch::{self, Outcome, SettingsOverrides};
use prt_core::memory::held_parts;
use prt_core::network::RouteSource;

use crate::cli::EvalArgs;
use crate::format::{self, ErrorsAt, JsonRecord, Record, TableStats};
use crate::mcap_out::McapSink;
use crate::output::{AtomicFile, Out, stale_partials, stale_trace_partials};
use crate::stop::{self, Stoppable, Written};
use crate::{EXIT_INTERRUPTED, EXIT_ROUTE_FAILED, EXIT_UNUSABLE, say};

/// Routes per chunk: enough to keep every thread busy, few enough to bound memory.
const CHUNK_ROUTES: usize = 4096;

/// The index of the trace files, beside them: `route_id,file`, a row per trace.
pub const TRACE_INDEX: &str = "index.csv";

/// Rows of a trace (or MCAP messages) written between two looks at the interrupt flag.
const ROWS_PER_CHECK: usize = 4096;

pub fn run(args: EvalArgs) -> Result<u8> {
    let mut done = 0usize;
    let result = evaluate(&args, &mut done);
    if stop::interrupted() {
        // whatever the work returned: nothing of this run stays
        let removed = stop::remove_written();
        say!(
            "interrupted after {} routes: {}",
            format::thousands(done),
            removed.describe()
        );
        return Ok(EXIT_INTERRUPTED);
    }
    let stats = match result {
        Ok(Some(stats)) => stats,
        Ok(None) => return Ok(EXIT_UNUSABLE),
        Err(e) => {
            // a run that did not finish leaves none of its files
            let removed = stop::remove_written();
            if e.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
            }) {
                // standard output closed under us: not a failure (see main)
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
        let errors_at = match (&args.files.csv, &args.files.json) {
            (Some(_), _) => ErrorsAt::Csv,
            (None, Some(_)) => ErrorsAt::Json,
            (None, None) => ErrorsAt::Stderr,
        };
        let table = stats.render(errors_at);
        // an output on standard output keeps it to itself: the table goes to stderr then
        if [&args.files.csv, &args.files.json]
            .iter()
            .any(|p| p.as_deref() == Some(Path::new("-")))
        {
            crate::stderr_text(&table);
        } else {
            let mut stdout = std::io::stdout().lock();
            stdout.write_all(table.as_bytes())?;
            stdout.flush()?;
        }
    }
    Ok(if stats.all_ok() { 0 } else { EXIT_ROUTE_FAILED })
}

/// The work of a run: `Ok(None)` when the input or an output cannot be
/// used (said on stderr, nothing written), else the table's figures.
/// `done` counts the routes whose rows are written.
fn evaluate(args: &EvalArgs, done: &mut usize) -> Result<Option<TableStats>> {
    let unusable = |message: &dyn std::fmt::Display| {
        say!("error: {message}");
        Ok(None)
    };
    let outputs = Outputs::of(args);
    if let Err(e) = outputs.check_against_each_other() {
        return unusable(&e);
    }
    let mut inputs = vec![("the input", args.files.input.clone())];
    if let Some(cfg) = &args.files.config {
        inputs.push(("--config", cfg.clone()));
    }
    if let Err(e) = outputs.check_against_inputs(&inputs) {
        return unusable(&e);
    }
    let pool = batch::thread_pool(args.run.threads);
    let cancel = Cancel::new(stop::interrupted);
    let open = || RouteSource::open_cancellable(&args.files.input, args.files.config.as_deref(), &cancel);
    // a JSON file's routes parse on the pool too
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
        if let Err(e) = outputs.check_against_inputs(&inputs[inputs.len() - 1..]) {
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
    let total = match (&args.mcap, source.len_hint()) {
        // an MCAP file has room for a bounded number of routes: count them
        // first rather than fail at the one past it (for JSON Lines that is
        // a read of the file, but no parsing)
        (Some(_), None) => match source.count_routes() {
            Ok(n) => Some(n),
            Err(e) => return unusable(&e),
        },
        (_, hint) => hint,
    };
    if args.mcap.is_some()
        && let Some(n) = total
        && n > MCAP_MAX_ROUTES
    {
        return unusable(&format_args!(
            "--mcap holds at most {MCAP_MAX_ROUTES} routes (one channel each), this batch has {n}; split it"
        ));
    }
    let with_trace = args.traces.is_some() || args.mcap.is_some();
    outputs.warn_of_stale_partials();
    let mut sinks = match Sinks::open(args, &inputs) {
        Ok(sinks) => sinks,
        Err(SinkError::Refused(message)) => return unusable(&message),
        Err(SinkError::Failed(e)) => return Err(e),
    };
    let mut stats = TableStats::default();
    let interrupted = || stop::interrupted();
    with_progress(total, |tick| -> Result<()> {
        loop {
            if interrupted() {
                return Ok(());
            }
            let chunk = source.next_chunk_until(CHUNK_ROUTES, &interrupted)?;
            if chunk.is_empty() {
                return Ok(());
            }
            for part in held_parts(&chunk, settings.step_m, with_trace) {
                let part = &chunk[part];
                let mut outcomes = pool.install(|| {
                    batch::evaluate_all_with_progress(part, &settings, with_trace, tick)
                });
                if interrupted() {
                    return Ok(());
                }
                for o in &mut outcomes {
                    o.index += *done;
                }
                let records = sinks.add(&outcomes)?;
                drop(outcomes);
                for r in &records {
                    if !r.ok() {
                        say!("{}", format::error_line(&r.route_id, *done, &r.error));
                    }
                    *done += 1;
                    stats.add(r);
                }
            }
        }
    })?;
    if interrupted() {
        return Ok(None);
    }
    sinks.finish()?;
    Ok(Some(stats))
}

/// What a path is, to tell two names of one file apart from two files.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
enum FileKey {
    /// A file that is there: its device and inode (through symbolic links,
    /// which is where an output is written).
    Existing { dev: u64, ino: u64 },
    /// A file that is not there yet: the real path of its folder, and its name.
    New(PathBuf),
}

fn file_key(path: &Path) -> FileKey {
    use std::os::unix::fs::MetadataExt;
    match std::fs::metadata(path) {
        Ok(meta) => FileKey::Existing {
            dev: meta.dev(),
            ino: meta.ino(),
        },
        Err(_) => FileKey::New(real_location(path)),
    }
}

/// The real path of `path`'s folder (symbolic links and `..` resolved), with its name.
fn real_location(path: &Path) -> PathBuf {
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

/// The folders and names a path may stand for in a folder: as spelled (its
/// folder resolved), and, if it is there, the file it really is.
fn locations(path: &Path) -> Vec<PathBuf> {
    let mut out = vec![real_location(path)];
    if let Ok(real) = std::fs::canonicalize(path)
        && !out.contains(&real)
    {
        out.push(real);
    }
    out
}

/// The outputs a run was asked for, by flag.
struct Outputs {
    /// `--csv`, `--json`, `--mcap` (not standard output), and `--traces`.
    named: Vec<(&'static str, PathBuf)>,
    stdout: Vec<&'static str>,
}

impl Outputs {
    fn of(args: &EvalArgs) -> Outputs {
        let mut named = Vec::new();
        let mut stdout = Vec::new();
        for (flag, path) in [
            ("--csv", &args.files.csv),
            ("--json", &args.files.json),
            ("--mcap", &args.mcap),
        ] {
            match path {
                Some(p) if p.as_path() == Path::new("-") => stdout.push(flag),
                Some(p) => named.push((flag, p.clone())),
                None => {}
            }
        }
        // a folder, even one named "-"
        if let Some(dir) = &args.traces {
            named.push(("--traces", dir.clone()));
        }
        Outputs { named, stdout }
    }

    /// Two outputs on one file (or both on standard output), and MCAP on
    /// standard output (it must seek).
    fn check_against_each_other(&self) -> std::result::Result<(), String> {
        if self.stdout.contains(&"--mcap") {
            return Err(
                "--mcap needs a file (MCAP is written with seeks), not standard output".into(),
            );
        }
        if let [a, b, ..] = self.stdout[..] {
            return Err(format!(
                "{a} and {b} both name -; give each output its own file"
            ));
        }
        let keys: Vec<FileKey> = self.named.iter().map(|(_, p)| file_key(p)).collect();
        for (i, (fa, pa)) in self.named.iter().enumerate() {
            for (j, (fb, pb)) in self.named.iter().enumerate().skip(i + 1) {
                if keys[i] == keys[j] {
                    let both = if pa == pb {
                        format!("both name {}", pa.display())
                    } else {
                        format!("both name one file ({} and {})", pa.display(), pb.display())
                    };
                    return Err(format!(
                        "{fa} and {fb} {both}; give each output its own file"
                    ));
                }
            }
        }
        Ok(())
    }

    /// An output on an input file: refused, whatever the spelling or link.
    fn check_against_inputs(&self, inputs: &[(&str, PathBuf)]) -> std::result::Result<(), String> {
        for (what, input) in inputs {
            // an input that is not there cannot be lost; reading it says so
            if std::fs::metadata(input).is_err() {
                continue;
            }
            let key = file_key(input);
            for (flag, output) in &self.named {
                if file_key(output) == key {
                    return Err(format!(
                        "{flag} {} is {what} {}: an output never replaces an input; give it another name",
                        output.display(),
                        input.display()
                    ));
                }
            }
        }
        Ok(())
    }

    /// Names on stderr the temporaries of an earlier run that was killed
    /// beside these outputs (they are not this run's to remove).
    fn warn_of_stale_partials(&self) {
        let mut stale = Vec::new();
        for (flag, path) in &self.named {
            if *flag == "--traces" {
                stale.extend(stale_trace_partials(path));
            } else {
                stale.extend(stale_partials(path));
            }
        }
        const SHOWN: usize = 10;
        for p in stale.iter().take(SHOWN) {
            say!(
                "warning: {} is a partial file left by an earlier run that was killed; it is not this run's, remove it",
                p.display()
            );
        }
        if stale.len() > SHOWN {
            say!(
                "warning: ... and {} more partial files like these",
                format::thousands(stale.len() - SHOWN)
            );
        }
    }
}

/// An MCAP file has 16-bit channel ids. The mcap crate (0.26) numbers them
/// from 1 and steps past the one it hands out, which overflows after id
/// 65,535 (a panic in a debug build): so one fewer.
const MCAP_MAX_ROUTES: u64 = 65_534;

/// Why the outputs could not be opened.
enum SinkError {
    /// The outputs cannot be used as asked (said as an error, exit 2).
    Refused(String),
    /// The system's error.
    Failed(anyhow::Error),
}

impl From<anyhow::Error> for SinkError {
    fn from(e: anyhow::Error) -> SinkError {
        SinkError::Failed(e)
    }
}

/// The outputs asked for, filled chunk by chunk.
struct Sinks {
    csv: Option<(PathBuf, csv::Writer<Out>)>,
    json: Option<(PathBuf, Out, usize)>,
    traces: Option<TraceFolder>,
    mcap: Option<(PathBuf, McapSink<McapOut>, AtomicFile)>,
}

/// What the MCAP writer writes to: its own handle of the temporary file.
type McapOut = BufWriter<Stoppable<File>>;

impl Sinks {
    fn open(args: &EvalArgs, inputs: &[(&str, PathBuf)]) -> std::result::Result<Sinks, SinkError> {
        // the trace folder first: the names it reserves may refuse the run
        let traces = match &args.traces {
            Some(dir) => Some(TraceFolder::open(dir, args, inputs)?),
            None => None,
        };
        let csv = match &args.files.csv {
            Some(p) => {
                // the header is written here, so that a batch with no routes still has one
                let mut w = csv::WriterBuilder::new()
                    .has_headers(false)
                    .from_writer(Out::create(p)?);
                w.write_record(format::CSV_COLUMNS)
                    .with_context(|| format!("cannot write {}", p.display()))?;
                Some((p.clone(), w))
            }
            None => None,
        };
        let json = match &args.files.json {
            Some(p) => {
                let mut out = Out::create(p)?;
                out.write_all(b"[")
                    .with_context(|| format!("cannot write {}", p.display()))?;
                Some((p.clone(), out, 0))
            }
            None => None,
        };
        let mcap = match &args.mcap {
            Some(p) => {
                let mut file = AtomicFile::create(p)?;
                // the MCAP writer seeks, so it writes to its own handle of the
                // temporary file; a signal fails its writes, so that neither
                // a route's messages nor the writer's own finish on drop go on
                let handle = file
                    .writer()?
                    .get_ref()
                    .as_file()
                    .try_clone()
                    .with_context(|| format!("cannot write {}", p.display()))?;
                let sink = McapSink::new(BufWriter::new(Stoppable(handle)))
                    .with_context(|| format!("cannot write {}", p.display()))?;
                Some((p.clone(), sink, file))
            }
            None => None,
        };
        Ok(Sinks {
            csv,
            json,
            traces,
            mcap,
        })
    }

    /// Writes a part's traces, rows and MCAP messages, and gives its records:
    /// a route whose trace file is refused (a symbolic link in its place)
    /// fails with that error.
    fn add(&mut self, outcomes: &[Outcome]) -> Result<Vec<Record>> {
        let mut records: Vec<Record> = outcomes.iter().map(Record::from_outcome).collect();
        if let Some(traces) = &mut self.traces {
            for (o, r) in outcomes.iter().zip(&mut records) {
                let Ok(eval) = &o.result else { continue };
                let Some(trace) = &eval.trace else { continue };
                stop::check_io()?;
                if let Some(refused) = traces.write(&o.route_id, trace)? {
                    *r = Record::from_error(&o.route_id, &refused);
                }
            }
        }
        if let Some((p, w)) = &mut self.csv {
            for r in &records {
                w.serialize(r)
                    .with_context(|| format!("cannot write {}", p.display()))?;
            }
        }
        if let Some((p, out, count)) = &mut self.json {
            for (o, r) in outcomes.iter().zip(&records) {
                let sep = if *count == 0 { "\n" } else { ",\n" };
                let record = JsonRecord::new(r, o);
                out.write_all(sep.as_bytes())
                    .and_then(|()| Ok(serde_json::to_writer_pretty(&mut *out, &record)?))
                    .with_context(|| format!("cannot write {}", p.display()))?;
                *count += 1;
            }
        }
        if let Some((p, sink, _)) = &mut self.mcap {
            for (o, r) in outcomes.iter().zip(&records) {
                if r.ok() {
                    sink.add(o, ROWS_PER_CHECK)
                        .with_context(|| format!("cannot write {}", p.display()))?;
                }
            }
        }
        Ok(records)
    }

    fn finish(self) -> Result<()> {
        if let Some((p, w)) = self.csv {
            let out = w
                .into_inner()
                .map_err(|e| anyhow::anyhow!("cannot write {}: {}", p.display(), e.error()))?;
            out.finish()?;
        }
        if let Some((p, mut out, _)) = self.json {
            out.write_all(b"\n]\n")
                .with_context(|| format!("cannot write {}", p.display()))?;
            out.finish()?;
        }
        if let Some((p, sink, file)) = self.mcap {
            let written = sink
                .finish()
                .with_context(|| format!("cannot write {}", p.display()))?;
            let (handle, _) = written.into_parts();
            handle
                .0
                .sync_all()
                .with_context(|| format!("cannot write {}", p.display()))?;
            drop(handle);
            file.commit(Written::Output)?;
        }
        if let Some(traces) = self.traces {
            traces.finish()?;
        }
        Ok(())
    }
}

/// The `--traces` folder: a CSV per route and the index of them.
///
/// A trace's file is its route id cleaned ([`format::trace_file_stem`]) and
/// `.csv`; when that name is taken (by an earlier route, the index, or an
/// input or another output in the folder), `~2`, `~3`, ... is added before
/// `.csv`. A cleaned id never holds `~`, so such a name is never what
/// another route's id would give. `index.csv` says which file is whose.
struct TraceFolder {
    dir: PathBuf,
    /// Names in the folder that no trace may take: the inputs and outputs there.
    reserved: HashSet<String>,
    /// Names taken by this run's traces.
    used: HashSet<String>,
    index: csv::Writer<AtomicFile>,
}

impl TraceFolder {
    fn open(
        dir: &Path,
        args: &EvalArgs,
        inputs: &[(&str, PathBuf)],
    ) -> std::result::Result<TraceFolder, SinkError> {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the trace directory {}", dir.display()))?;
        let real_dir = std::fs::canonicalize(dir)
            .with_context(|| format!("cannot create the trace directory {}", dir.display()))?;
        // every input and other output that lies in this folder keeps its name
        let mut reserved: HashMap<String, String> = HashMap::new();
        let others = [
            ("--csv", &args.files.csv),
            ("--json", &args.files.json),
            ("--mcap", &args.mcap),
        ];
        let named = inputs
            .iter()
            .map(|(what, p)| (what.to_string(), p.clone()))
            .chain(others.iter().filter_map(|(flag, p)| {
                p.as_ref()
                    .filter(|p| p.as_path() != Path::new("-"))
                    .map(|p| (flag.to_string(), p.clone()))
            }));
        for (what, path) in named {
            for place in locations(&path) {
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
            return Err(SinkError::Refused(format!(
                "--traces {}: the trace index {} would replace {what}; give it another folder or name",
                dir.display(),
                dir.join(TRACE_INDEX).display()
            )));
        }
        let index_path = dir.join(TRACE_INDEX);
        let index = match AtomicFile::create_in_folder(&index_path)? {
            Ok(file) => file,
            Err(what) => {
                return Err(SinkError::Refused(format!(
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
        Ok(TraceFolder {
            dir: dir.to_owned(),
            reserved: reserved.into_keys().collect(),
            used,
            index,
        })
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

    /// Writes a route's trace: `Ok(Some(why))` when its file is refused (a
    /// symbolic link or another file that is not a regular file is in its
    /// place: not followed, not replaced), which is that route's error.
    fn write(&mut self, route_id: &str, trace: &Trace) -> Result<Option<String>> {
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

    fn finish(self) -> Result<()> {
        let shown = self.dir.join(TRACE_INDEX);
        let file = self
            .index
            .into_inner()
            .map_err(|e| anyhow::anyhow!("cannot write {}: {}", shown.display(), e.error()))?;
        file.commit(Written::Output)
    }
}

/// Runs `work` with a progress bar on stderr that appears only if the work
/// takes longer than a second and stderr is a terminal.
/// The callback it gives `work` returns false once the run is interrupted.
fn with_progress<T>(total: Option<u64>, work: impl FnOnce(&(dyn Fn() -> bool + Sync)) -> T) -> T {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    use std::io::IsTerminal;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::time::{Duration, Instant};

    let bar = ProgressBar::with_draw_target(total, ProgressDrawTarget::hidden());
    let template = if total.is_some() {
        "{bar:40} {pos}/{len} routes, {per_sec}, {eta} left"
    } else {
        "{spinner} {pos} routes, {per_sec}"
    };
    if let Ok(style) = ProgressStyle::with_template(template) {
        bar.set_style(style);
    }
    let done = AtomicBool::new(false);
    let out = std::thread::scope(|scope| {
        if std::io::stderr().is_terminal() {
            scope.spawn(|| {
                let start = Instant::now();
                while !done.load(Ordering::Relaxed) {
                    if start.elapsed() >= Duration::from_secs(1) {
                        bar.set_draw_target(ProgressDrawTarget::stderr());
                        return;
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
            });
        }
        let out = work(&|| {
            bar.inc(1);
            !stop::interrupted()
        });
        done.store(true, Ordering::Relaxed);
        out
    });
    bar.finish_and_clear();
    out
}

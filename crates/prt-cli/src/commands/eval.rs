//! `prt-energy eval FILE`: every route of the file, in parallel.
//!
//! Routes go through in chunks: each chunk runs on the worker threads, and
//! its rows are written out, in input order, before the next is read. A JSON
//! Lines input is read a chunk at a time too, so a batch of millions of
//! routes runs in bounded memory.

use std::collections::HashSet;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use prt_core::batch::{self, Outcome, Settings, SettingsOverrides};
use prt_core::memory::held_parts;
use prt_core::network::{Input, LineRoutes, is_json_lines};
use prt_core::{Error, Route};

use crate::cli::EvalArgs;
use crate::format::{self, Record, TableStats};
use crate::mcap_out::McapSink;
use crate::output::{AtomicFile, Out, write_atomically};
use crate::{EXIT_ROUTE_FAILED, EXIT_UNUSABLE};

/// Routes per chunk: enough to keep every thread busy, few enough to bound memory.
const CHUNK_ROUTES: usize = 4096;

type Parsed = std::result::Result<Route, (String, Error)>;

/// Where the routes come from: a whole JSON file, or JSON Lines read as we go.
enum Source {
    Whole(std::vec::IntoIter<Parsed>),
    Lines(Box<LineRoutes>),
}

impl Source {
    fn next_chunk(&mut self) -> prt_core::Result<Vec<Parsed>> {
        match self {
            Source::Whole(routes) => Ok(routes.by_ref().take(CHUNK_ROUTES).collect()),
            Source::Lines(lines) => lines.next_chunk(CHUNK_ROUTES),
        }
    }
}

fn open(args: &EvalArgs) -> prt_core::Result<(Settings, Source, Option<u64>)> {
    if is_json_lines(&args.input) {
        let lines = LineRoutes::open(&args.input, args.config.as_deref())?;
        let settings = lines.settings.clone();
        // an MCAP file has room for a bounded number of routes: count them
        // first rather than fail at the one past it (the count needs a read
        // of the file, but no parsing)
        let total = match args.mcap {
            Some(_) => Some(lines.count_routes()?),
            None => None,
        };
        return Ok((settings, Source::Lines(Box::new(lines)), total));
    }
    let input = Input::from_path(&args.input, args.config.as_deref())?;
    let total = input.routes.len() as u64;
    Ok((
        input.settings,
        Source::Whole(input.routes.into_iter()),
        Some(total),
    ))
}

/// The outputs asked for, filled chunk by chunk.
struct Sinks {
    csv: Option<(PathBuf, csv::Writer<Out>)>,
    json: Option<(PathBuf, Out, usize)>,
    traces: Option<(PathBuf, HashSet<String>)>,
    mcap: Option<(PathBuf, McapSink<BufWriter<File>>, AtomicFile)>,
}

impl Sinks {
    fn open(args: &EvalArgs) -> Result<Sinks> {
        let csv = match &args.csv {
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
        let json = match &args.json {
            Some(p) => {
                let mut out = Out::create(p)?;
                out.write_all(b"[")
                    .with_context(|| format!("cannot write {}", p.display()))?;
                Some((p.clone(), out, 0))
            }
            None => None,
        };
        let traces = match &args.traces {
            Some(dir) => {
                std::fs::create_dir_all(dir).with_context(|| {
                    format!("cannot create the trace directory {}", dir.display())
                })?;
                Some((dir.clone(), HashSet::new()))
            }
            None => None,
        };
        let mcap = match &args.mcap {
            Some(p) => {
                let mut file = AtomicFile::create(p)?;
                // the MCAP writer seeks, so it writes to its own handle of the temporary file
                let handle = file
                    .writer()
                    .get_ref()
                    .as_file()
                    .try_clone()
                    .with_context(|| format!("cannot write {}", p.display()))?;
                let sink = McapSink::new(BufWriter::new(handle))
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

    fn add(&mut self, outcomes: &[Outcome], records: &[Record]) -> Result<()> {
        if let Some((p, w)) = &mut self.csv {
            for r in records {
                w.serialize(r)
                    .with_context(|| format!("cannot write {}", p.display()))?;
            }
        }
        if let Some((p, out, count)) = &mut self.json {
            for r in records {
                let sep = if *count == 0 { "\n" } else { ",\n" };
                out.write_all(sep.as_bytes())
                    .and_then(|()| Ok(serde_json::to_writer_pretty(&mut *out, r)?))
                    .with_context(|| format!("cannot write {}", p.display()))?;
                *count += 1;
            }
        }
        if let Some((dir, used)) = &mut self.traces {
            write_traces(dir, used, outcomes)?;
        }
        if let Some((p, sink, _)) = &mut self.mcap {
            for o in outcomes {
                sink.add(o)
                    .with_context(|| format!("cannot write {}", p.display()))?;
            }
        }
        Ok(())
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
            written
                .get_ref()
                .sync_all()
                .with_context(|| format!("cannot write {}", p.display()))?;
            drop(written);
            file.commit()?;
        }
        Ok(())
    }
}

pub fn run(args: EvalArgs) -> Result<u8> {
    let pool = batch::thread_pool(args.threads);
    // a JSON file's routes parse on the pool too
    let opened = match &pool {
        Ok(pool) => pool.install(|| open(&args)),
        Err(_) => open(&args),
    };
    let (settings, mut source, total) = match opened {
        Ok(opened) => opened,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(EXIT_UNUSABLE);
        }
    };
    let overrides = SettingsOverrides {
        step_m: args.step,
        headwind_mps: args.headwind,
        ..SettingsOverrides::default()
    };
    let settings = match settings.with_overrides(overrides) {
        Ok(settings) => settings,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(EXIT_UNUSABLE);
        }
    };
    let pool = match pool {
        Ok(pool) => pool,
        Err(e) => {
            eprintln!("error: --threads: {e}");
            return Ok(EXIT_UNUSABLE);
        }
    };
    let with_trace = args.traces.is_some() || args.mcap.is_some();
    if let Err(e) = check_outputs(&args, total) {
        eprintln!("error: {e}");
        return Ok(EXIT_UNUSABLE);
    }
    let mut sinks = Sinks::open(&args)?;
    let mut stats = TableStats::default();
    let mut first_index = 0usize;
    let interrupted = || crate::INTERRUPTED.load(std::sync::atomic::Ordering::SeqCst);
    with_progress(total, |tick| -> Result<()> {
        loop {
            if interrupted() {
                return Ok(());
            }
            let chunk = source.next_chunk().map_err(|e| anyhow::anyhow!("{e}"))?;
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
                    o.index += first_index;
                }
                first_index += part.len();
                let records: Vec<Record> = outcomes.iter().map(Record::from_outcome).collect();
                for (o, r) in outcomes.iter().zip(&records) {
                    if !r.ok() {
                        eprintln!("{}", format::error_line(&o.route_id, o.index, &r.error));
                    }
                    stats.add(r);
                }
                sinks.add(&outcomes, &records)?;
            }
        }
    })?;
    if interrupted() {
        // dropping the sinks removes their temporary files: no output is left half written
        drop(sinks);
        eprintln!("interrupted after {first_index} routes: no output file written");
        return Ok(crate::EXIT_INTERRUPTED);
    }
    sinks.finish()?;
    if !args.quiet {
        // an output on standard output keeps it to itself: the table goes to stderr then
        if [&args.csv, &args.json]
            .iter()
            .any(|p| p.as_deref() == Some(Path::new("-")))
        {
            eprint!("{}", stats.render());
        } else {
            let mut stdout = std::io::stdout().lock();
            stdout.write_all(stats.render().as_bytes())?;
            stdout.flush()?;
        }
    }
    Ok(if stats.all_ok() { 0 } else { EXIT_ROUTE_FAILED })
}

/// Refuses outputs that would collide: two flags naming one file, two on
/// standard output, MCAP on standard output (it must seek), or more routes
/// than an MCAP file has channels for.
fn check_outputs(args: &EvalArgs, total: Option<u64>) -> Result<(), String> {
    let named: Vec<(&str, &PathBuf)> = [
        ("--csv", &args.csv),
        ("--json", &args.json),
        ("--mcap", &args.mcap),
    ]
    .into_iter()
    .filter_map(|(flag, p)| p.as_ref().map(|p| (flag, p)))
    .collect();
    if args.mcap.as_deref() == Some(Path::new("-")) {
        return Err("--mcap needs a file (MCAP is written with seeks), not standard output".into());
    }
    let key = |p: &Path| {
        let parent = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::fs::canonicalize(parent)
            .unwrap_or_else(|_| parent.to_owned())
            .join(p.file_name().unwrap_or_default())
    };
    for (i, (fa, pa)) in named.iter().enumerate() {
        for (fb, pb) in &named[i + 1..] {
            if pa == pb || (pa.as_path() != Path::new("-") && key(pa) == key(pb)) {
                return Err(format!(
                    "{fa} and {fb} both name {}; give each output its own file",
                    pa.display()
                ));
            }
        }
    }
    if args.mcap.is_some()
        && let Some(n) = total
        && n > MCAP_MAX_ROUTES
    {
        return Err(format!(
            "--mcap holds at most {MCAP_MAX_ROUTES} routes (one channel each), this batch has {n}; split it"
        ));
    }
    Ok(())
}

/// An MCAP file has 16-bit channel ids. The mcap crate (0.26) numbers them
/// from 1 and steps past the one it hands out, which overflows after id
/// 65,535 (a panic in a debug build): so one fewer.
const MCAP_MAX_ROUTES: u64 = 65_534;

fn write_traces(dir: &Path, used: &mut HashSet<String>, outcomes: &[Outcome]) -> Result<()> {
    for o in outcomes {
        let Ok(eval) = &o.result else { continue };
        let Some(trace) = &eval.trace else { continue };
        let base = format::trace_file_stem(&o.route_id);
        let mut stem = base.clone();
        let mut k = 1;
        while !used.insert(stem.clone()) {
            k += 1;
            stem = format!("{base}-{k}");
        }
        write_atomically(&dir.join(format!("{stem}.csv")), |w| {
            let mut csv = csv::Writer::from_writer(w);
            csv.write_record(format::TRACE_COLUMNS)?;
            for row in format::trace_rows(trace) {
                csv.write_record(row.iter().map(|x| x.to_string()))?;
            }
            csv.flush()?;
            Ok(())
        })?;
    }
    Ok(())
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
            !crate::INTERRUPTED.load(Ordering::Relaxed)
        });
        done.store(true, Ordering::Relaxed);
        out
    });
    bar.finish_and_clear();
    out
}

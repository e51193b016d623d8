//! `prt-energy eval FILE`: every route of the file, in parallel.
//!
//! Routes go through in chunks: each chunk runs on the worker threads, and
//! its rows are written out, in input order, before the next is read. A JSON
//! Lines input is read a chunk at a time, and a network's station pairs are
//! made a chunk at a time
//! ([`RouteSource`](prt_core::network::RouteSource)), so a batch of
//! millions of routes runs in bounded memory.
//!
//! Before anything is read, every output is checked against the inputs and
//! the other outputs ([`crate::clash`]): an output never replaces an input
//! (the JSON, the `--config`, the loss map) or another output. Trace files
//! ([`crate::trace_folder`]) never take the name of an input or another
//! output in their folder, and are never written through a symbolic link.
//!
//! A signal stops every loop within a fraction of a second (see
//! [`crate::stop`]): what this run wrote is removed, and stderr says so.

use std::path::PathBuf;

use anyhow::Result;
use prt_core::batch::{self, Outcome};
use prt_core::memory::held_parts;

use crate::EXIT_ROUTE_FAILED;
use crate::clash::Outputs;
use crate::cli::EvalArgs;
use crate::format::{self, CSV_COLUMNS, ErrorsAt, JsonRecord, Record, TableStats};
use crate::mcap_out::{self, McapFile};
use crate::parquet_out::{self, SummaryParquet, TraceParquet};
use crate::record_sink::{CsvSink, JsonSink};
use crate::run::{self, CHUNK_ROUTES, Started};
use crate::say;
use crate::stop::{self, ROWS_PER_CHECK};
use crate::trace_folder::TraceFolder;

pub fn run(args: EvalArgs) -> Result<u8> {
    let mut done = 0usize;
    let result = evaluate(&args, &mut done);
    let stats = match run::settle(result, done)? {
        Ok(stats) => stats,
        Err(code) => return Ok(code),
    };
    let errors_at = match (&args.files.csv, &args.files.json) {
        (Some(_), _) => ErrorsAt::Csv,
        (None, Some(_)) => ErrorsAt::Json,
        (None, None) => ErrorsAt::Stderr,
    };
    run::print_table(&args.run, &outputs(&args), || stats.render(errors_at))?;
    Ok(if stats.all_ok() { 0 } else { EXIT_ROUTE_FAILED })
}

/// The outputs asked for, by flag.
fn outputs(args: &EvalArgs) -> Outputs {
    Outputs::new(
        [
            ("--csv", &args.files.csv),
            ("--json", &args.files.json),
            ("--mcap", &args.mcap),
            ("--parquet", &args.parquet),
            ("--traces-parquet", &args.traces_parquet),
        ],
        [("--traces", &args.traces)],
    )
}

/// The work of a run: `Ok(None)` when the input or an output cannot be
/// used (said on stderr, nothing written), else the table's figures.
/// `done` counts the routes whose rows are written.
fn evaluate(args: &EvalArgs, done: &mut usize) -> Result<Option<TableStats>> {
    let unusable = |message: &dyn std::fmt::Display| {
        say!("error: {message}");
        Ok(None)
    };
    let outputs = outputs(args);
    // MCAP is written with seeks
    if outputs.stdout.contains(&"--mcap") {
        return unusable(&mcap_out::MCAP_NOT_STDOUT);
    }
    for flag in ["--parquet", "--traces-parquet"] {
        if outputs.stdout.contains(&flag) {
            return unusable(&parquet_out::not_stdout(flag));
        }
    }
    if let Err(e) = outputs.check_against_each_other() {
        return unusable(&e);
    }
    let mut inputs = run::inputs(&args.files);
    if let Err(e) = outputs.check_against_inputs(&inputs) {
        return unusable(&e);
    }
    let Some(Started {
        mut source,
        settings,
        pool,
    }) = run::start(&args.files, &args.run, &outputs, &mut inputs)
    else {
        return Ok(None);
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
        && let Some(full) = total.and_then(mcap_out::past_room)
    {
        return unusable(&full);
    }
    let with_trace = args.traces.is_some() || args.mcap.is_some() || args.traces_parquet.is_some();
    outputs.warn_of_stale_partials();
    let mut sinks = match Sinks::open(args, &outputs, &inputs) {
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
    csv: Option<CsvSink>,
    json: Option<JsonSink>,
    traces: Option<TraceFolder>,
    mcap: Option<McapFile>,
    parquet: Option<SummaryParquet>,
    traces_parquet: Option<TraceParquet>,
}

impl Sinks {
    fn open(
        args: &EvalArgs,
        outputs: &Outputs,
        inputs: &[(&str, PathBuf)],
    ) -> std::result::Result<Sinks, SinkError> {
        // the trace folder first: the names it reserves may refuse the run
        let traces = match &args.traces {
            Some(dir) => {
                let beside = outputs.beside("--traces", inputs);
                Some(TraceFolder::open(dir, &beside)?.map_err(SinkError::Refused)?)
            }
            None => None,
        };
        let csv = match &args.files.csv {
            Some(p) => Some(CsvSink::create(p, &CSV_COLUMNS)?),
            None => None,
        };
        let json = match &args.files.json {
            Some(p) => Some(JsonSink::create(p, "[", true)?),
            None => None,
        };
        let mcap = match &args.mcap {
            Some(p) => Some(McapFile::create(p)?),
            None => None,
        };
        let parquet = match &args.parquet {
            Some(p) => Some(SummaryParquet::create(p)?),
            None => None,
        };
        let traces_parquet = match &args.traces_parquet {
            Some(p) => Some(TraceParquet::create(p)?),
            None => None,
        };
        Ok(Sinks {
            csv,
            json,
            traces,
            mcap,
            parquet,
            traces_parquet,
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
        if let Some(csv) = &mut self.csv {
            for r in &records {
                csv.add(r)?;
            }
        }
        if let Some(json) = &mut self.json {
            for (o, r) in outcomes.iter().zip(&records) {
                json.add(&JsonRecord::new(r, o))?;
            }
        }
        if let Some(mcap) = &mut self.mcap {
            for (o, r) in outcomes.iter().zip(&records) {
                if r.ok() {
                    mcap.add(|sink| sink.add(o, ROWS_PER_CHECK))?;
                }
            }
        }
        if let Some(parquet) = &mut self.parquet {
            parquet.add(outcomes, &records)?;
        }
        if let Some(traces) = &mut self.traces_parquet {
            traces.add(outcomes, &records)?;
        }
        Ok(records)
    }

    fn finish(self) -> Result<()> {
        if let Some(csv) = self.csv {
            csv.finish()?;
        }
        if let Some(json) = self.json {
            json.finish(|out| Ok(out.write_all(b"\n]\n")?))?;
        }
        if let Some(mcap) = self.mcap {
            mcap.finish()?;
        }
        if let Some(parquet) = self.parquet {
            parquet.finish()?;
        }
        if let Some(traces) = self.traces_parquet {
            traces.finish()?;
        }
        if let Some(traces) = self.traces {
            traces.finish()?;
        }
        Ok(())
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

//! `prt-energy eval FILE`: every route of the file, in parallel.

use std::collections::HashSet;
use std::io::Write;

use anyhow::{Context, Result, bail};
use prt_core::batch::{self, Outcome};
use prt_core::network::Input;

use crate::cli::EvalArgs;
use crate::format::{self, Record};
use crate::output::{write_atomically, write_file_atomically};
use crate::{EXIT_ROUTE_FAILED, EXIT_UNUSABLE};

pub fn run(args: EvalArgs) -> Result<u8> {
    let mut input = match Input::from_path(&args.input, args.config.as_deref()) {
        Ok(input) => input,
        Err(e) => {
            eprintln!("error: {e}");
            return Ok(EXIT_UNUSABLE);
        }
    };
    if let Some(step) = args.step {
        input.settings.step_m = step;
    }
    if let Some(wind) = args.headwind {
        if !wind.is_finite() {
            bail!("--headwind {wind} must be finite");
        }
        input.settings.headwind_mps = wind;
    }
    if let Some(dir) = &args.traces {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the trace directory {}", dir.display()))?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.unwrap_or(0))
        .build()
        .context("cannot start the worker threads")?;
    let with_trace = args.traces.is_some() || args.mcap.is_some();
    let outcomes = with_progress(input.routes.len() as u64, |tick| {
        pool.install(|| {
            batch::evaluate_all_with_progress(&input.routes, &input.settings, with_trace, tick)
        })
    });

    let records: Vec<Record> = outcomes.iter().map(Record::from_outcome).collect();
    for (o, r) in outcomes.iter().zip(&records) {
        if !r.ok() {
            eprintln!("route {:?} (#{}): {}", o.route_id, o.index, r.error);
        }
    }
    if let Some(path) = &args.csv {
        write_atomically(path, |w| {
            let mut csv = csv::Writer::from_writer(w);
            for r in &records {
                csv.serialize(r)?;
            }
            if records.is_empty() {
                csv.write_record(format::CSV_COLUMNS)?;
            }
            csv.flush()?;
            Ok(())
        })?;
    }
    if let Some(path) = &args.json {
        write_atomically(path, |w| {
            serde_json::to_writer_pretty(&mut *w, &records)?;
            writeln!(w)?;
            Ok(())
        })?;
    }
    if let Some(dir) = &args.traces {
        write_traces(dir, &outcomes)?;
    }
    if let Some(path) = &args.mcap {
        write_file_atomically(path, |w| crate::mcap_out::write(w, &outcomes))?;
    }
    if !args.quiet {
        let mut stdout = std::io::stdout().lock();
        stdout.write_all(format::render_table(&records).as_bytes())?;
        stdout.flush()?;
    }
    Ok(if records.iter().all(Record::ok) {
        0
    } else {
        EXIT_ROUTE_FAILED
    })
}

fn write_traces(dir: &std::path::Path, outcomes: &[Outcome]) -> Result<()> {
    let mut used = HashSet::new();
    for o in outcomes {
        let Ok(eval) = &o.result else { continue };
        let Some(trace) = &eval.trace else { continue };
        let mut stem = format::trace_file_stem(&o.route_id);
        if !used.insert(stem.clone()) {
            stem = format!("{stem}-{}", o.index);
            used.insert(stem.clone());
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
fn with_progress<T>(total: u64, work: impl FnOnce(&(dyn Fn() + Sync)) -> T) -> T {
    use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
    use std::io::IsTerminal;
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::time::{Duration, Instant};

    let bar = ProgressBar::with_draw_target(Some(total), ProgressDrawTarget::hidden());
    if let Ok(style) =
        ProgressStyle::with_template("{bar:40} {pos}/{len} routes, {per_sec}, {eta} left")
    {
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
        let out = work(&|| bar.inc(1));
        done.store(true, Ordering::Relaxed);
        out
    });
    bar.finish_and_clear();
    out
}

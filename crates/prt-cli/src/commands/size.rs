//! `prt-energy size FILE`: every route driven at minimum time and sized
//! (see `prt_core::sizing`), in parallel, a chunk at a time.
//!
//! The routes' rows are written as they are sized, in input order; the
//! batch's and the fleet's figures, the envelope and the load follow at the
//! end, once every route is in. `--load` is the whole's `t_s,load_w`;
//! `--section-loads` each section's over the same bins, a long CSV
//! `section,t_s,load_w`. `--traces` and `--mcap` are eval's, each trace with
//! the sizing's columns (`sc_deficit_kj`, `supply_power_kw`) after its own,
//! and each MCAP summary the route's `--csv` row.
//!
//! Every output is written to a temporary and put in place only when the
//! whole run succeeds: a run that fails (a departure naming a route the
//! batch does not have) or is interrupted leaves none of them. Exit codes
//! are eval's: 0 every route sized, 1 some failed, 2 the input or an output
//! cannot be used, 130 interrupted.

use std::io::Write;

use anyhow::Result;
use prt_core::memory::held_parts;
use prt_core::power::TraceColumn;
use prt_core::sizing::{Sizer, SizingReport};

use crate::clash::{Clash, Outputs};
use crate::cli::SizeArgs;
use crate::mcap_out::{self, McapFile};
use crate::output::write_atomically;
use crate::record_sink::{CsvSink, JsonSink};
use crate::run::{self, CHUNK_ROUTES, Started};
use crate::size_format::{
    SIZE_CSV_COLUMNS, SIZE_TABLE_ROW_LIMIT, SizeRecord, json_record, render_size_table,
};
use crate::stop::{self, ROWS_PER_CHECK};
use crate::trace_folder::TraceFolder;
use crate::{EXIT_ROUTE_FAILED, format, say};

pub fn run(args: SizeArgs) -> Result<u8> {
    let mut done = 0usize;
    let result = size(&args, &mut done);
    let (table, all_ok) = match run::settle(result, done)? {
        Ok(done) => done,
        Err(code) => return Ok(code),
    };
    run::print_table(&args.run, &outputs(&args), || table)?;
    Ok(if all_ok { 0 } else { EXIT_ROUTE_FAILED })
}

/// The outputs asked for, by flag.
fn outputs(args: &SizeArgs) -> Outputs {
    Outputs::new(
        [
            ("--csv", &args.files.csv),
            ("--json", &args.files.json),
            ("--envelope", &args.envelope),
            ("--load", &args.load),
            ("--section-loads", &args.section_loads),
            ("--mcap", &args.mcap),
        ],
        [("--traces", &args.traces)],
    )
}

/// A clash as size has always said it: two outputs on one file named by
/// their paths.
fn size_wording(clash: Clash) -> String {
    match clash {
        Clash::SharedStdout(flags) => format!(
            "{} all write to standard output; give each output its own file",
            flags.join(" and ")
        ),
        Clash::SameFile {
            a: (fa, pa),
            b: (fb, pb),
        } => format!(
            "{fa} {} and {fb} {} are the same file; give each output its own file",
            pa.display(),
            pb.display()
        ),
        other => other.to_string(),
    }
}

/// The work of a run: `Ok(None)` when the input or an output cannot be
/// used (said on stderr, nothing written), else the table and whether
/// every route was sized. `done` counts the routes whose rows are written.
fn size(args: &SizeArgs, done: &mut usize) -> Result<Option<(String, bool)>> {
    let unusable = |message: &dyn std::fmt::Display| {
        say!("error: {message}");
        Ok(None)
    };
    let outputs = outputs(args);
    if outputs.stdout.contains(&"--mcap") {
        return unusable(&mcap_out::MCAP_NOT_STDOUT);
    }
    let mut inputs = run::inputs(&args.files);
    if let Err(e) = outputs
        .check_against_each_other()
        .and_then(|()| outputs.check_against_inputs(&inputs))
    {
        return unusable(&size_wording(e));
    }
    let Some(Started {
        mut source,
        settings,
        pool,
    }) = run::start(&args.files, &args.run, &outputs, &mut inputs)
    else {
        return Ok(None);
    };
    if args.mcap.is_some() {
        // an MCAP file has room for a bounded number of routes: count them
        // first rather than fail at the one past it
        let routes = match source.len_hint() {
            Some(n) => n,
            None => match source.count_routes() {
                Ok(n) => n,
                Err(e) => return unusable(&e),
            },
        };
        if let Some(full) = mcap_out::past_room(routes) {
            return unusable(&full);
        }
    }
    let with_trace = args.traces.is_some() || args.mcap.is_some();
    let spec = source.sizing.clone().unwrap_or_default();
    let mut sizer = match Sizer::new(spec, args.envelope.is_some()) {
        Ok(sizer) => sizer.with_traces(with_trace),
        Err(e) => return unusable(&e),
    };
    let mut traces = match &args.traces {
        Some(dir) => {
            let beside = outputs.beside("--traces", &inputs);
            match TraceFolder::open(dir, &beside)? {
                Ok(folder) => Some(folder),
                Err(refused) => return unusable(&refused),
            }
        }
        None => None,
    };
    let mut mcap = match &args.mcap {
        Some(p) => Some(McapFile::create(p)?),
        None => None,
    };
    let mut csv = match &args.files.csv {
        Some(p) => Some(CsvSink::create(p, &SIZE_CSV_COLUMNS)?),
        None => None,
    };
    let mut json = match &args.files.json {
        Some(p) => Some(JsonSink::create(p, "{\"routes\": [", false)?),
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
        let parts = held_parts(&chunk, settings.step_m, with_trace);
        let mut sized = Vec::with_capacity(chunk.len());
        // (route index, why) of traces refused: those routes fail with it
        let mut refused: Vec<(usize, String)> = Vec::new();
        for part in parts {
            let mut part = pool.install(|| sizer.size(&chunk[part], &settings, &tick));
            if stop::interrupted() {
                return Ok(None);
            }
            for s in &mut part {
                // written, or refused: not held past its part
                let Some(traced) = s.trace.take() else {
                    continue;
                };
                let (mut trace, columns) = *traced;
                if s.result.is_err() {
                    continue;
                }
                stop::check_io()?;
                // the sizing's own columns follow eval's, as a trace's
                // extra columns (named and scaled so: kJ, kW)
                trace.extra.extend([
                    TraceColumn {
                        name: "sc_deficit_j",
                        values: columns.sc_deficit_j,
                    },
                    TraceColumn {
                        name: "supply_power_w",
                        values: columns.supply_power_w,
                    },
                ]);
                if let Some(folder) = &mut traces
                    && let Some(why) = folder.write(&s.route_id, &trace)?
                {
                    refused.push((s.index, why));
                    continue;
                }
                if let Some(mcap) = &mut mcap {
                    let summary = SizeRecord::from_sized(s);
                    mcap.add(|sink| {
                        sink.add_trace(&s.route_id, s.index, &trace, &summary, ROWS_PER_CHECK)
                    })?;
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
            if let Some(csv) = &mut csv {
                csv.add(&record)?;
            }
            if let Some(json) = &mut json {
                json.add(&json_record(s, refusal))?;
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
    if let Some(csv) = csv {
        csv.finish()?;
    }
    if let Some(json) = json {
        json.finish(|out| write_tail(out, &report))?;
    }
    if let Some(folder) = traces {
        folder.finish()?;
    }
    if let Some(mcap) = mcap {
        mcap.finish()?;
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
                w.write_record([bin_start(t), load.to_string()])?;
            }
            w.flush()?;
            Ok(())
        })?;
    }
    if let Some(p) = &args.section_loads {
        // section by section in name order, each over the whole's bins; the
        // draw in no section is --load's less these
        write_atomically(p, |out| {
            let mut w = csv::Writer::from_writer(out);
            w.write_record(["section", "t_s", "load_w"])?;
            let times: Vec<f64> = report.load.rows().into_iter().map(|(t, _)| t).collect();
            for name in report.load.sections.keys() {
                stop::check_io()?;
                let loads = report.load.section_loads_w(Some(name)).unwrap_or_default();
                for (t, load) in times.iter().zip(loads) {
                    w.write_record([name.clone(), bin_start(*t), load.to_string()])?;
                }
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

/// A bin's start to the microsecond: no 0.30000000000000004.
fn bin_start(t_s: f64) -> String {
    ((t_s * 1e6).round() / 1e6).to_string()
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

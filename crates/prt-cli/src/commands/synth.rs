//! `prt-energy synth`: random but plausible candidate routes, or a network
//! of stations whose pairs are the routes, for demos, tests and benchmarks.
//!
//! The output is written whole or not at all; a signal stops the writing
//! at the next route, removes the partial file and exits with 130.

use anyhow::Result;
use prt_core::network::RouteSpec;
use prt_core::synth::{self, SynthOptions};

use crate::cli::SynthArgs;
use crate::output::{stale_partials, write_atomically};
use crate::{EXIT_INTERRUPTED, format, say, stop};

pub fn run(args: SynthArgs) -> Result<u8> {
    warn_of_partials(&args);
    if let Some(stations) = args.network {
        return network(&args, stations);
    }
    let options = SynthOptions::with_lengths(args.min_length, args.max_length)?;
    let lines = prt_core::network::is_json_lines(&args.output);
    let written = write_atomically(&args.output, |w| {
        if !lines {
            writeln!(w, "{{\"routes\": [")?;
        }
        for k in 0..args.routes {
            stop::check_io()?;
            let spec = RouteSpec::from_route(&synth::route(k, args.seed, &options));
            let text = serde_json::to_string(&spec)?;
            if lines {
                // one route object per line, for `eval` to stream
                writeln!(w, "{text}")?;
            } else {
                let sep = if k + 1 < args.routes { "," } else { "" };
                writeln!(w, "{text}{sep}")?;
            }
        }
        if !lines {
            writeln!(w, "]}}")?;
        }
        stop::check_io()?;
        Ok(())
    });
    if stop::interrupted() {
        return Ok(interrupted());
    }
    written?;
    say!(
        "wrote {} routes (seed {}) to {}{}",
        args.routes,
        args.seed,
        args.output.display(),
        if lines { " as JSON Lines" } else { "" }
    );
    Ok(0)
}

/// The network of `stations` stations, as one JSON input (a network cannot
/// be JSON Lines: the lines are routes).
fn network(args: &SynthArgs, stations: usize) -> Result<u8> {
    if prt_core::network::is_json_lines(&args.output) {
        anyhow::bail!(
            "synth --network writes one JSON input, not JSON Lines: name {} without .jsonl or .ndjson",
            args.output.display()
        );
    }
    let net = synth::network::network(stations, args.seed)?;
    let written = write_atomically(&args.output, |w| {
        stop::check_io()?;
        serde_json::to_writer_pretty(&mut *w, &net)?;
        writeln!(w)?;
        stop::check_io()?;
        Ok(())
    });
    if stop::interrupted() {
        return Ok(interrupted());
    }
    written?;
    let pairs = stations * (stations - 1);
    say!(
        "wrote a network of {} stations, {} nodes and {} links (seed {}) to {}: {} station pairs",
        format::thousands(stations),
        format::thousands(net.nodes.len()),
        format::thousands(net.links.len()),
        args.seed,
        args.output.display(),
        format::thousands(pairs)
    );
    Ok(0)
}

fn warn_of_partials(args: &SynthArgs) {
    for p in stale_partials(&args.output) {
        say!(
            "warning: {} is a partial file left by an earlier run that was killed; it is not this run's, remove it",
            p.display()
        );
    }
}

/// A signal came: the temporary went with the error, and a file renamed
/// into place goes too.
fn interrupted() -> u8 {
    let removed = stop::remove_written();
    say!("interrupted: {}", removed.describe());
    EXIT_INTERRUPTED
}

//! `prt-energy synth`: random but plausible candidate routes, for demos,
//! tests and benchmarks.
//!
//! The output is written whole or not at all; a signal stops the writing
//! at the next route, removes the partial file and exits with 130.

use anyhow::Result;
use prt_core::network::RouteSpec;
use prt_core::synth::{self, SynthOptions};

use crate::cli::SynthArgs;
use crate::output::{stale_partials, write_atomically};
use crate::{EXIT_INTERRUPTED, say, stop};

pub fn run(args: SynthArgs) -> Result<u8> {
    let options = SynthOptions::with_lengths(args.min_length, args.max_length)?;
    for p in stale_partials(&args.output) {
        say!(
            "warning: {} is a partial file left by an earlier run that was killed; it is not this run's, remove it",
            p.display()
        );
    }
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
        // the temporary went with the error; a file renamed into place goes too
        let removed = stop::remove_written();
        say!("interrupted: {}", removed.describe());
        return Ok(EXIT_INTERRUPTED);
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

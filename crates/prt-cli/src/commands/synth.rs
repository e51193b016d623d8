//! `prt-energy synth`: random but plausible candidate routes, for demos,
//! tests and benchmarks.

use anyhow::Result;
use prt_core::network::RouteSpec;
use prt_core::synth::{self, SynthOptions};

use crate::cli::SynthArgs;
use crate::output::write_atomically;

pub fn run(args: SynthArgs) -> Result<u8> {
    let options = SynthOptions::with_lengths(args.min_length, args.max_length)?;
    if prt_core::network::is_json_lines(&args.output) {
        // one route object per line, for `eval` to stream
        write_atomically(&args.output, |w| {
            for k in 0..args.routes {
                let spec = RouteSpec::from_route(&synth::route(k, args.seed, &options));
                writeln!(w, "{}", serde_json::to_string(&spec)?)?;
            }
            Ok(())
        })?;
        eprintln!(
            "wrote {} routes (seed {}) to {} as JSON Lines",
            args.routes,
            args.seed,
            args.output.display()
        );
        return Ok(0);
    }
    write_atomically(&args.output, |w| {
        writeln!(w, "{{\"routes\": [")?;
        for k in 0..args.routes {
            let spec = RouteSpec::from_route(&synth::route(k, args.seed, &options));
            let sep = if k + 1 < args.routes { "," } else { "" };
            writeln!(w, "{}{sep}", serde_json::to_string(&spec)?)?;
        }
        writeln!(w, "]}}")?;
        Ok(())
    })?;
    eprintln!(
        "wrote {} routes (seed {}) to {}",
        args.routes,
        args.seed,
        args.output.display()
    );
    Ok(0)
}

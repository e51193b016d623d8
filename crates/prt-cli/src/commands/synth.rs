//! `prt-energy synth`: random but plausible candidate routes, for demos,
//! tests and benchmarks.

use anyhow::{Result, bail};
use prt_core::network::RouteSpec;
use prt_core::synth::{self, SynthOptions};

use crate::cli::SynthArgs;
use crate::output::write_atomically;

pub fn run(args: SynthArgs) -> Result<u8> {
    if !(args.min_length >= 10.0
        && args.max_length >= args.min_length
        && args.max_length.is_finite())
    {
        bail!(
            "--min-length {} and --max-length {} must satisfy 10 <= min <= max",
            args.min_length,
            args.max_length
        );
    }
    let options = SynthOptions {
        min_length_m: args.min_length,
        max_length_m: args.max_length,
        ..SynthOptions::default()
    };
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

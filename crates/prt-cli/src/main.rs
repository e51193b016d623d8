//! `prt-energy`: parse, dispatch, format. All physics lives in prt-core.

mod cli;
mod commands;
mod format;
mod mcap_out;
mod output;

use std::process::ExitCode;

use clap::Parser;

/// Exit codes: 0 every route succeeded, 1 some failed, 2 the input cannot be used.
pub const EXIT_ROUTE_FAILED: u8 = 1;
pub const EXIT_UNUSABLE: u8 = 2;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    let result = match cli.command {
        cli::Command::Eval(args) => commands::eval::run(args),
        cli::Command::Synth(args) => commands::synth::run(args),
    };
    match result {
        Ok(code) => ExitCode::from(code),
        Err(err) => {
            // a closed pipe (`prt-energy eval ... | head`) is not a failure
            if err.chain().any(|c| {
                c.downcast_ref::<std::io::Error>()
                    .is_some_and(|e| e.kind() == std::io::ErrorKind::BrokenPipe)
            }) {
                return ExitCode::SUCCESS;
            }
            eprintln!("error: {err:#}");
            ExitCode::from(EXIT_UNUSABLE)
        }
    }
}

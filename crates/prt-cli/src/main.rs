//! `prt-energy`: parse, dispatch, format. All physics lives in prt-core.

mod cli;
mod commands;
mod format;
mod mcap_out;
mod output;

use std::process::ExitCode;

use clap::Parser;

/// Exit codes: 0 every route succeeded, 1 some failed, 2 the input cannot be
/// used, 130 interrupted (SIGINT or SIGTERM; no output file is left behind).
pub const EXIT_ROUTE_FAILED: u8 = 1;
pub const EXIT_UNUSABLE: u8 = 2;
pub const EXIT_INTERRUPTED: u8 = 130;

/// Set by SIGINT or SIGTERM; long commands check it and stop cleanly.
pub static INTERRUPTED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    // a second signal while stopping ends the process at once
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, std::sync::atomic::Ordering::SeqCst) {
            std::process::exit(EXIT_INTERRUPTED as i32);
        }
    });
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

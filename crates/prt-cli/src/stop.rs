//! Stopping on SIGINT or SIGTERM, and what a stopped run leaves: nothing.
//!
//! The first signal sets [`INTERRUPTED`]; every long loop (reading,
//! station-pair expansion, evaluation per route, writing per route and every
//! few thousand rows) asks [`interrupted`] and stops within a fraction of a
//! second. The command then removes what it wrote and says so.
//!
//! Every file this run creates is in one process-wide registry: each
//! temporary (`.NAME.XXXXXX.partial`) while it is written, and each file
//! renamed into place (outputs, traces, the trace index). A second signal,
//! while the first is being honoured, removes all of them from the signal
//! handler's thread and exits at once with 130, so not even a `.partial`
//! file is left. Creating or renaming a file holds the registry's lock, so
//! the handler never misses one made as it runs.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::EXIT_INTERRUPTED;

/// Set by SIGINT or SIGTERM; long commands check it and stop cleanly.
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Whether a signal asked the run to stop.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

/// What a file in the registry is, for the message that counts them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Written {
    /// `--csv`, `--json`, `--mcap`, `synth -o`, the trace index.
    Output,
    /// One route's trace under `--traces`.
    Trace,
}

#[derive(Default)]
pub struct Registry {
    /// Temporaries being written.
    temporaries: Vec<PathBuf>,
    /// Files renamed into place by this run.
    committed: Vec<(PathBuf, Written)>,
}

impl Registry {
    pub fn add_temporary(&mut self, path: &Path) {
        self.temporaries.push(path.to_owned());
    }

    pub fn forget_temporary(&mut self, path: &Path) {
        if let Some(k) = self.temporaries.iter().rposition(|p| p == path) {
            self.temporaries.swap_remove(k);
        }
    }

    pub fn add_committed(&mut self, path: &Path, kind: Written) {
        self.committed.push((path.to_owned(), kind));
    }
}

static REGISTRY: Mutex<Option<Registry>> = Mutex::new(None);

/// Runs `f` on the registry, holding its lock (so the second-signal handler
/// waits for it).
pub fn with_registry<T>(f: impl FnOnce(&mut Registry) -> T) -> T {
    let mut guard = REGISTRY.lock().unwrap_or_else(|e| e.into_inner());
    f(guard.get_or_insert_with(Registry::default))
}

/// What [`remove_written`] removed.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct Removed {
    pub outputs: usize,
    pub traces: usize,
}

impl Removed {
    /// "removed the 3 output files and 1,204 traces written by this run",
    /// or "no output file written".
    pub fn describe(self) -> String {
        let plural = |n: usize, one: &str, many: &str| {
            format!(
                "{} {}",
                crate::format::thousands(n),
                if n == 1 { one } else { many }
            )
        };
        match (self.outputs, self.traces) {
            (0, 0) => "no output file written".to_owned(),
            (n, 0) => format!(
                "removed the {} written by this run",
                plural(n, "output file", "output files")
            ),
            (0, t) => format!(
                "removed the {} written by this run",
                plural(t, "trace", "traces")
            ),
            (n, t) => format!(
                "removed the {} and {} written by this run",
                plural(n, "output file", "output files"),
                plural(t, "trace", "traces")
            ),
        }
    }
}

/// Removes every temporary and every committed file of this run (a file
/// already gone is not counted), and empties the registry.
pub fn remove_written() -> Removed {
    with_registry(|r| {
        for t in r.temporaries.drain(..) {
            let _ = std::fs::remove_file(&t);
        }
        let mut removed = Removed::default();
        for (path, kind) in r.committed.drain(..) {
            if std::fs::remove_file(&path).is_ok() {
                match kind {
                    Written::Output => removed.outputs += 1,
                    Written::Trace => removed.traces += 1,
                }
            }
        }
        removed
    })
}

/// The handler for SIGINT and SIGTERM: the first sets [`INTERRUPTED`], a
/// second removes what this run wrote and exits with 130 at once.
pub fn install_handler() {
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            let removed = remove_written();
            // said from a thread of its own: a stderr that blocks (a full
            // pipe, or the main thread stuck writing to it) must not keep
            // the process from ending
            let line = format!("interrupted again: {}; stopped at once", removed.describe());
            let (said, heard) = std::sync::mpsc::channel();
            std::thread::spawn(move || {
                crate::stderr_line(&line);
                let _ = said.send(());
            });
            let _ = heard.recv_timeout(std::time::Duration::from_millis(200));
            std::process::exit(EXIT_INTERRUPTED as i32);
        }
    });
}

/// The error a loop returns when it stops for a signal.
#[derive(Debug, Clone, Copy)]
pub struct Interrupted;

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("interrupted")
    }
}

impl std::error::Error for Interrupted {}

/// Rows of a trace (or MCAP messages) written between two looks at the interrupt flag.
pub const ROWS_PER_CHECK: usize = 4096;

/// `Err(Interrupted)` once a signal came, as an I/O error (for writers).
/// Not of kind `io::ErrorKind::Interrupted`: that is EINTR, which writers
/// (`BufWriter`, `write_all`) retry for ever.
pub fn check_io() -> std::io::Result<()> {
    if interrupted() {
        Err(std::io::Error::other(Interrupted))
    } else {
        Ok(())
    }
}

/// A writer that fails every write once a signal came, so a long write
/// (the MCAP writer's, which also finishes itself when dropped) stops at once.
pub struct Stoppable<W>(pub W);

impl<W: std::io::Write> std::io::Write for Stoppable<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        check_io()?;
        self.0.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        check_io()?;
        self.0.flush()
    }
}

impl<W: std::io::Seek> std::io::Seek for Stoppable<W> {
    fn seek(&mut self, pos: std::io::SeekFrom) -> std::io::Result<u64> {
        self.0.seek(pos)
    }
}

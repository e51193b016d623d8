//! Long calls that a signal stops: the work runs on a worker thread with
//! the GIL released, while the calling thread wakes every [`SIGNAL_POLL`]
//! to run Python's signal handlers. When one raises (KeyboardInterrupt on
//! Ctrl-C), the work is asked to stop, waited for, and the exception
//! raised: nothing of the work is returned.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::thread::ScopedJoinHandle;
use std::time::Duration;

use pyo3::exceptions::PyRuntimeError;
use pyo3::panic::PanicException;
use pyo3::prelude::*;

/// How often the calling thread wakes to run Python's signal handlers.
pub const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// The worker's stack: as large as a main thread's, for the input's parse.
const WORKER_STACK_BYTES: usize = 8 << 20;

/// Set once the caller gives the work up; the work asks it (per route, and
/// while a read blocks) and stops.
#[derive(Clone, Default)]
pub struct Stop(Arc<AtomicBool>);

impl Stop {
    pub fn requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }

    fn request(&self) {
        self.0.store(true, Ordering::Relaxed);
    }

    /// The same flag as the core's [`prt_core::Cancel`] of a read.
    pub fn as_cancel(&self) -> prt_core::Cancel {
        let flag = Arc::clone(&self.0);
        prt_core::Cancel::new(move || flag.load(Ordering::Relaxed))
    }
}

/// Runs `work` on a worker thread with the GIL released, and returns what
/// it returns; raises what a signal handler raises, once the worker has
/// stopped, and a PanicException if the worker panicked (a bug).
pub fn run<T: Send>(py: Python<'_>, work: impl FnOnce(&Stop) -> T + Send) -> PyResult<T> {
    let stop = Stop::default();
    let (tx, mut rx) = mpsc::channel::<T>();
    std::thread::scope(|scope| {
        let worker_stop = stop.clone();
        let worker = std::thread::Builder::new()
            .name("prt-energy".to_owned())
            .stack_size(WORKER_STACK_BYTES)
            .spawn_scoped(scope, move || {
                // the caller may have given up: then no one wants the result
                let _ = tx.send(work(&worker_stop));
            })
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start a worker thread: {e}")))?;
        loop {
            let (got, back) = py.detach(move || (rx.recv_timeout(SIGNAL_POLL), rx));
            rx = back;
            match got {
                Ok(value) => {
                    join(py, worker)?;
                    return Ok(value);
                }
                Err(RecvTimeoutError::Timeout) => {
                    if let Err(err) = py.check_signals() {
                        stop.request();
                        // the worker's panic, if any, matters less than the signal
                        let _ = join(py, worker);
                        return Err(err);
                    }
                }
                Err(RecvTimeoutError::Disconnected) => {
                    // the worker ended without sending: it panicked
                    join(py, worker)?;
                    return Err(PanicException::new_err("the worker ended without a result"));
                }
            }
        }
    })
}

/// Waits for the worker with the GIL released; its panic as a PanicException.
fn join(py: Python<'_>, worker: ScopedJoinHandle<'_, ()>) -> PyResult<()> {
    py.detach(move || worker.join()).map_err(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".to_owned());
        PanicException::new_err(format!("a worker thread panicked (a bug): {message}"))
    })
}

//! How much memory a batch holds: the working memory of the routes in
//! flight, each thread's reused buffers, and the traces that wait to be
//! written.

use std::cell::RefCell;
use std::ops::Range;
use std::sync::{Condvar, Mutex};

use crate::error::Error;
use crate::geometry::{Route, Track};

/// The most working memory the routes of one batch call in flight hold
/// together. Routes of ordinary length never come near it (a 10 km route
/// takes ~5 MB for a summary); 1,000 km routes (~0.5 GB each, 1.7 GB with a
/// trace) wait for each other instead of multiplying with the threads. What
/// it counts is the sampled columns; the prepared geometry (~150 B a
/// waypoint), traces kept after their route is done, and each thread's
/// reused buffers (at most [`RETAINED_SAMPLES`] samples' worth, and the
/// spline lanes' 2.6 MB and up to 7.3 MB more: see `MAX_GRID_POINTS` in
/// `geometry/spline/lanes.rs`) come on top.
pub const WORKING_MEMORY_BYTES: u64 = 2 << 30;

/// Working memory per sample for a summary: five track columns and v².
const SUMMARY_BYTES_PER_SAMPLE: u64 = 6 * 8;
/// With a trace: eight track columns, the profile's two and the trace's eleven.
const TRACED_BYTES_PER_SAMPLE: u64 = 21 * 8;

/// The working memory of a route of `samples` samples, with or without its trace.
pub(crate) fn working_bytes(samples: u64, with_trace: bool) -> u64 {
    let per_sample = if with_trace {
        TRACED_BYTES_PER_SAMPLE
    } else {
        SUMMARY_BYTES_PER_SAMPLE
    };
    samples.saturating_mul(per_sample)
}

/// Bytes that routes take while they run and give back when done. Routes
/// are let in first come, first served: one that waits for a large share
/// is not overtaken by smaller ones behind it, so it cannot starve (it
/// holds them up instead, which bounds the memory either way).
pub(crate) struct MemoryBudget {
    total: u64,
    state: Mutex<BudgetState>,
    changed: Condvar,
}

struct BudgetState {
    free: u64,
    /// The next ticket to hand out, and the one whose turn it is.
    next: u64,
    serving: u64,
    /// Threads waiting on `changed`: a notify (a system call whether or not
    /// anyone waits) only when there are some.
    waiting: u32,
}

impl MemoryBudget {
    pub(crate) fn new(total: u64) -> MemoryBudget {
        MemoryBudget {
            total,
            state: Mutex::new(BudgetState {
                free: total,
                next: 0,
                serving: 0,
                waiting: 0,
            }),
            changed: Condvar::new(),
        }
    }

    /// Waits for its turn and for `bytes` (at most the whole budget, so a
    /// route larger than it runs alone) and holds them until the guard
    /// drops. No holder waits for anything, so every wait ends.
    pub(crate) fn take(&self, bytes: u64) -> Held<'_> {
        let bytes = bytes.min(self.total);
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        let ticket = state.next;
        state.next += 1;
        while state.serving != ticket || state.free < bytes {
            state.waiting += 1;
            state = self.changed.wait(state).unwrap_or_else(|e| e.into_inner());
            state.waiting -= 1;
        }
        state.free -= bytes;
        state.serving += 1;
        if state.waiting > 0 {
            self.changed.notify_all();
        }
        Held {
            budget: self,
            bytes,
        }
    }
}

/// Bytes taken from a [`MemoryBudget`], given back on drop.
pub(crate) struct Held<'a> {
    budget: &'a MemoryBudget,
    bytes: u64,
}

impl Drop for Held<'_> {
    fn drop(&mut self) {
        let mut state = self.budget.state.lock().unwrap_or_else(|e| e.into_inner());
        state.free += self.bytes;
        if state.waiting > 0 {
            self.budget.changed.notify_all();
        }
    }
}

/// A thread's buffers for summary-only evaluation, kept from route to route.
#[derive(Default)]
struct Scratch {
    track: Track,
    v2: Vec<f64>,
}

/// The most samples whose buffers a thread keeps for the next route (about
/// 100 km at the default step, some 50 MB).
pub const RETAINED_SAMPLES: usize = 1 << 20;

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::default();
}

/// Runs `work` with this thread's reused track and v² buffers; buffers grown
/// past [`RETAINED_SAMPLES`] go afterwards, rather than stay with the thread.
pub(crate) fn with_scratch<T>(work: impl FnOnce(&mut Track, &mut Vec<f64>) -> T) -> T {
    SCRATCH.with(|scratch| {
        let mut scratch = scratch.borrow_mut();
        let Scratch { track, v2 } = &mut *scratch;
        let out = work(track, v2);
        if v2.capacity() > RETAINED_SAMPLES {
            *scratch = Scratch::default();
        }
        out
    })
}

/// Traces are held until their chunk is written; this many samples of them
/// at most (~0.7 GB), unless one route alone has more.
pub const HELD_TRACE_SAMPLES: u64 = 8_000_000;

/// A chunk of routes cut into runs whose traces together stay within
/// [`HELD_TRACE_SAMPLES`] at `step_m` (by each route's approximate length,
/// so nothing is prepared twice); without traces, the chunk whole. A route
/// that did not parse counts as none. The runs cover the chunk in order.
pub fn held_parts(
    chunk: &[std::result::Result<Route, (String, Error)>],
    step_m: f64,
    with_trace: bool,
) -> Vec<Range<usize>> {
    if !with_trace {
        return std::iter::once(0..chunk.len()).collect();
    }
    let mut parts = Vec::new();
    let (mut start, mut held) = (0, 0u64);
    for (k, route) in chunk.iter().enumerate() {
        let samples = match route {
            Ok(r) => {
                let samples = r.approximate_length_m() / step_m + 1.0;
                if samples.is_finite() {
                    samples as u64
                } else {
                    0
                }
            }
            Err(_) => 0,
        };
        if k > start && held + samples > HELD_TRACE_SAMPLES {
            parts.push(start..k);
            (start, held) = (k, 0);
        }
        held += samples;
    }
    if start < chunk.len() {
        parts.push(start..chunk.len());
    }
    parts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ErrorKind;
    use crate::geometry::Element;

    /// What is held is never more than the budget: a second taker waits for
    /// the first to give back, and a taker of more than the whole gets the
    /// whole (so it runs, alone) rather than waiting forever.
    #[test]
    fn the_memory_budget_holds_what_it_promises() {
        use std::sync::atomic::{AtomicU64, Ordering};
        let budget = MemoryBudget::new(100);
        let (held_now, held_most) = (AtomicU64::new(0), AtomicU64::new(0));
        std::thread::scope(|scope| {
            for k in 0..8u64 {
                let (budget, held_now, held_most) = (&budget, &held_now, &held_most);
                scope.spawn(move || {
                    for round in 0..50u64 {
                        let want = [30, 60, 250][((k + round) % 3) as usize];
                        let held = budget.take(want);
                        let now = held_now.fetch_add(held.bytes, Ordering::SeqCst) + held.bytes;
                        held_most.fetch_max(now, Ordering::SeqCst);
                        std::thread::yield_now();
                        held_now.fetch_sub(held.bytes, Ordering::SeqCst);
                    }
                });
            }
        });
        assert!(held_most.load(Ordering::SeqCst) <= 100);
        let state = budget.state.lock().unwrap();
        assert_eq!((state.free, state.serving, state.next), (100, 400, 400));
    }

    /// First come, first served: a taker waiting for the whole budget is
    /// served before smaller takers that came after it.
    #[test]
    fn a_large_share_is_not_overtaken() {
        let budget = MemoryBudget::new(100);
        let events = Mutex::new(Vec::new());
        let first = budget.take(60);
        std::thread::scope(|scope| {
            scope.spawn(|| {
                let _all = budget.take(100);
                events.lock().unwrap().push("large");
            });
            // the large taker has its ticket before the small ones start
            while budget.state.lock().unwrap().next < 2 {
                std::thread::yield_now();
            }
            scope.spawn(|| {
                for _ in 0..100 {
                    let _some = budget.take(10);
                    events.lock().unwrap().push("small");
                }
            });
            std::thread::sleep(std::time::Duration::from_millis(20));
            drop(first);
        });
        let events = events.into_inner().unwrap();
        assert_eq!(events.len(), 101);
        assert_eq!(events[0], "large", "{events:?}");
    }

    /// Traced chunks are cut so that the traces held stay within the bound;
    /// a route over it goes alone; an unparsed route counts as none; the
    /// parts cover the chunk in order.
    #[test]
    fn traced_chunks_are_cut_by_samples_held() {
        let long = |id: &str, km: f64| Ok(Route::from_elements(id, vec![Element::line(km * 1e3)]));
        let chunk: Vec<std::result::Result<Route, (String, Error)>> = vec![
            long("a", 300.0),
            long("b", 300.0),
            long("c", 900.0),
            Err((
                "bad".into(),
                Error::from(ErrorKind::NoElements {
                    route: "bad".into(),
                }),
            )),
            long("d", 1.0),
        ];
        // at 0.1 m: 3 M, 3 M, 9 M, 0 and 10,001 samples against 8 M
        assert_eq!(held_parts(&chunk, 0.1, true), vec![0..2, 2..3, 3..5]);
        assert_eq!(held_parts(&chunk, 0.05, true), vec![0..1, 1..2, 2..3, 3..5]);
        assert_eq!(held_parts(&chunk, 1.0, true), vec![0..5]);
        assert_eq!(held_parts(&chunk, 0.1, false), vec![0..5]);
    }
}

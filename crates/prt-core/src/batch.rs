//! Evaluating routes under one set of settings.

use std::cell::RefCell;
use std::sync::{Condvar, Mutex};

use crate::error::Result;
use crate::geometry::{Route, Track};
use crate::loss_map::LossMap;
use crate::power::{self, Evaluation};
use crate::profile::{self, Limits, SpeedTrace};
use crate::vehicle::Vehicle;

/// Default sampling step along the track, m.
pub const DEFAULT_STEP_M: f64 = 0.1;

/// Everything but the route: vehicle, loss map, limits, wind, step.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub vehicle: Vehicle,
    pub loss_map: LossMap,
    pub limits: Limits,
    /// Head wind (positive against the direction of travel), m/s.
    pub headwind_mps: f64,
    pub step_m: f64,
}

impl Default for Settings {
    /// The paper's vehicle and map, default limits, no wind, 0.1 m step.
    fn default() -> Self {
        Settings {
            vehicle: Vehicle::eco_mobility(),
            loss_map: LossMap::eco_mobility(),
            limits: Limits::default(),
            headwind_mps: 0.0,
            step_m: DEFAULT_STEP_M,
        }
    }
}

impl Settings {
    /// Checks what applies to every route: step, head wind, limits, vehicle.
    /// A batch checks this once, so a bad setting is one error, not one per route.
    pub fn validate(&self) -> Result<()> {
        if !(self.step_m.is_finite() && self.step_m > 0.0) {
            return Err(crate::ErrorKind::InvalidSettingsStep { value: self.step_m }.into());
        }
        if !self.headwind_mps.is_finite() {
            return Err(crate::ErrorKind::InvalidParameter {
                field: "headwind_mps",
                value: self.headwind_mps,
            }
            .into());
        }
        self.limits.validate()?;
        self.vehicle.validate()
    }
}

/// How the route is driven.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Driving {
    /// The minimum-time ("strenuous") profile under the limits.
    #[default]
    MinimumTime,
    /// A given speed trace.
    Trace(SpeedTrace),
}

/// Samples the route, drives it and returns its summary (and trace if asked).
pub fn evaluate_route(
    route: &Route,
    settings: &Settings,
    driving: &Driving,
    with_trace: bool,
) -> Result<Evaluation> {
    evaluate_within(route, settings, driving, with_trace, None)
}

/// [`evaluate_route`], holding its working memory from `budget` while it runs.
fn evaluate_within(
    route: &Route,
    settings: &Settings,
    driving: &Driving,
    with_trace: bool,
    budget: Option<&MemoryBudget>,
) -> Result<Evaluation> {
    settings.validate()?;
    let prepared = route.prepare()?;
    let _held = match budget {
        Some(b) => {
            let samples = prepared.sample_count(settings.step_m)? as u64;
            let per_sample = if with_trace {
                TRACED_BYTES_PER_SAMPLE
            } else {
                SUMMARY_BYTES_PER_SAMPLE
            };
            Some(b.take(samples.saturating_mul(per_sample)))
        }
        None => None,
    };
    if !with_trace && *driving == Driving::MinimumTime {
        // the planning loop's case: the same numbers through reused buffers,
        // with only v² between the profile and the powers
        let summary = SCRATCH.with(|scratch| {
            let mut scratch = scratch.borrow_mut();
            let Scratch { track, v2 } = &mut *scratch;
            let summary = prepared
                .sample_for_summary_into(settings.step_m, track)
                .and_then(|()| profile::minimum_time_squared_into(track, &settings.limits, v2))
                .and_then(|()| {
                    power::evaluate_squared(
                        track,
                        v2,
                        &settings.vehicle,
                        &settings.loss_map,
                        settings.headwind_mps,
                    )
                });
            if v2.capacity() > RETAINED_SAMPLES {
                // a very long route's buffers go, rather than stay with the thread
                *scratch = Scratch::default();
            }
            summary
        })?;
        return Ok(Evaluation {
            summary,
            trace: None,
        });
    }
    let track = prepared.sample_without_positions(settings.step_m)?;
    let profile = match driving {
        Driving::MinimumTime => profile::minimum_time(&track, &settings.limits)?,
        Driving::Trace(trace) => profile::from_trace(&track, trace)?,
    };
    power::evaluate(
        &track,
        &profile,
        &settings.vehicle,
        &settings.loss_map,
        settings.headwind_mps,
        with_trace,
    )
}

/// The most working memory the routes of one batch call in flight hold
/// together. Routes of ordinary length never come near it (a 10 km route
/// takes ~5 MB for a summary); 1,000 km routes (~0.5 GB each, 1.7 GB with a
/// trace) wait for each other instead of multiplying with the threads. What
/// it counts is the sampled columns; the prepared geometry (~150 B a
/// waypoint), traces kept after their route is done, and each thread's
/// reused buffers (at most 2^20 samples' worth) come on top.
pub const WORKING_MEMORY_BYTES: u64 = 2 << 30;

/// Working memory per sample for a summary: five track columns and v².
const SUMMARY_BYTES_PER_SAMPLE: u64 = 6 * 8;
/// With a trace: eight track columns, the profile's two and the trace's eleven.
const TRACED_BYTES_PER_SAMPLE: u64 = 21 * 8;

/// Bytes that routes take while they run and give back when done. Routes
/// are let in first come, first served: one that waits for a large share
/// is not overtaken by smaller ones behind it, so it cannot starve (it
/// holds them up instead, which bounds the memory either way).
struct MemoryBudget {
    total: u64,
    state: Mutex<BudgetState>,
    changed: Condvar,
}

struct BudgetState {
    free: u64,
    /// The next ticket to hand out, and the one whose turn it is.
    next: u64,
    serving: u64,
}

impl MemoryBudget {
    fn new(total: u64) -> MemoryBudget {
        MemoryBudget {
            total,
            state: Mutex::new(BudgetState {
                free: total,
                next: 0,
                serving: 0,
            }),
            changed: Condvar::new(),
        }
    }

    /// Waits for its turn and for `bytes` (at most the whole budget, so a
    /// route larger than it runs alone) and holds them until the guard
    /// drops. No holder waits for anything, so every wait ends.
    fn take(&self, bytes: u64) -> Held<'_> {
        let bytes = bytes.min(self.total);
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        let ticket = state.next;
        state.next += 1;
        while state.serving != ticket || state.free < bytes {
            state = self.changed.wait(state).unwrap_or_else(|e| e.into_inner());
        }
        state.free -= bytes;
        state.serving += 1;
        self.changed.notify_all();
        Held {
            budget: self,
            bytes,
        }
    }
}

struct Held<'a> {
    budget: &'a MemoryBudget,
    bytes: u64,
}

impl Drop for Held<'_> {
    fn drop(&mut self) {
        let mut state = self.budget.state.lock().unwrap_or_else(|e| e.into_inner());
        state.free += self.bytes;
        self.budget.changed.notify_all();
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
const RETAINED_SAMPLES: usize = 1 << 20;

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::default();
}

/// One route's result in a batch: its place in the input, its id, and its
/// evaluation or the error that stopped it.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub index: usize,
    pub route_id: String,
    pub result: Result<Evaluation>,
}

/// Evaluates every route on the current rayon pool, in input order. A route
/// that failed to parse comes in as `Err((id, error))` and goes out as a
/// failed outcome; one bad route never stops the others.
pub fn evaluate_all(
    routes: &[std::result::Result<Route, (String, crate::Error)>],
    settings: &Settings,
    with_trace: bool,
) -> Vec<Outcome> {
    evaluate_all_with_progress(routes, settings, with_trace, &|| true)
}

/// [`evaluate_all`], calling `on_done` (from any worker thread) as each route
/// finishes. When it returns false the batch is being cancelled: the routes
/// not yet started are skipped, as [`Error::from(ErrorKind::Cancelled)`](Error::from(crate::ErrorKind::Cancelled)).
pub fn evaluate_all_with_progress(
    routes: &[std::result::Result<Route, (String, crate::Error)>],
    settings: &Settings,
    with_trace: bool,
    on_done: &(dyn Fn() -> bool + Sync),
) -> Vec<Outcome> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicBool, Ordering};
    let cancelled = AtomicBool::new(false);
    let budget = MemoryBudget::new(WORKING_MEMORY_BYTES);
    routes
        .par_iter()
        .enumerate()
        .map(|(index, route)| {
            let result = match route {
                _ if cancelled.load(Ordering::Relaxed) => Err(crate::ErrorKind::Cancelled.into()),
                Ok(route) => evaluate_guarded(route, settings, with_trace, &budget),
                Err((_, err)) => Err(err.clone()),
            };
            let route_id = match route {
                Ok(r) => r.id.clone(),
                Err((id, _)) => id.clone(),
            };
            if !on_done() {
                cancelled.store(true, Ordering::Relaxed);
            }
            Outcome {
                index,
                route_id,
                result,
            }
        })
        .collect()
}

/// A pool of `threads` workers (None or 0: one per core), at most 64 per core:
/// more only costs time to start them.
pub fn thread_pool(threads: Option<usize>) -> std::result::Result<rayon::ThreadPool, String> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let n = threads.unwrap_or(0);
    if n > 64 * cores {
        return Err(format!(
            "threads = {n}: at most {} on this machine of {cores} cores",
            64 * cores
        ));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| format!("cannot start {n} threads: {e}"))
}

/// [`evaluate_route`], with a panic (a bug) turned into this route's error,
/// so that it cannot take the rest of a batch down with it.
fn evaluate_guarded(
    route: &Route,
    settings: &Settings,
    with_trace: bool,
    budget: &MemoryBudget,
) -> Result<Evaluation> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        evaluate_within(
            route,
            settings,
            &Driving::MinimumTime,
            with_trace,
            Some(budget),
        )
    }))
    .unwrap_or_else(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into());
        Err(crate::ErrorKind::Panicked { message }.into())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth;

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

    #[test]
    fn batch_keeps_order_and_matches_one_by_one() {
        let settings = Settings::default();
        let mut routes: Vec<_> = synth::routes(40, 9, &Default::default())
            .into_iter()
            .map(Ok)
            .collect();
        routes[7] = Err((
            "bad".to_owned(),
            crate::Error::from(crate::ErrorKind::NoElements {
                route: "bad".into(),
            }),
        ));
        let out = evaluate_all(&routes, &settings, false);
        assert_eq!(out.len(), 40);
        for (k, o) in out.iter().enumerate() {
            assert_eq!(o.index, k);
            match &routes[k] {
                Ok(r) => {
                    let one = evaluate_route(r, &settings, &Driving::MinimumTime, false).unwrap();
                    assert_eq!(o.result.as_ref().unwrap().summary, one.summary);
                }
                Err(_) => assert!(o.result.is_err() && o.route_id == "bad"),
            }
        }
    }
}

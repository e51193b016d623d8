//! Evaluating routes under one set of settings.

use std::cell::RefCell;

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
            return Err(crate::Error::InvalidSettingsStep { value: self.step_m });
        }
        if !self.headwind_mps.is_finite() {
            return Err(crate::Error::InvalidParameter {
                field: "headwind_mps",
                value: self.headwind_mps,
            });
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
    settings.validate()?;
    if !with_trace && *driving == Driving::MinimumTime {
        // the planning loop's case: the same numbers through reused buffers,
        // with only v² between the profile and the powers
        let summary = SCRATCH.with(|scratch| {
            let mut scratch = scratch.borrow_mut();
            let Scratch { track, v2 } = &mut *scratch;
            let summary = route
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
    let track = route.sample_without_positions(settings.step_m)?;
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

/// A thread's buffers for summary-only evaluation, kept from route to route.
#[derive(Default)]
struct Scratch {
    track: Track,
    v2: Vec<f64>,
}

/// The most samples whose buffers a thread keeps for the next route (about
/// 100 km at the default step, some 60 MB).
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
/// not yet started are skipped, as [`Error::Cancelled`](crate::Error::Cancelled).
pub fn evaluate_all_with_progress(
    routes: &[std::result::Result<Route, (String, crate::Error)>],
    settings: &Settings,
    with_trace: bool,
    on_done: &(dyn Fn() -> bool + Sync),
) -> Vec<Outcome> {
    use rayon::prelude::*;
    use std::sync::atomic::{AtomicBool, Ordering};
    let cancelled = AtomicBool::new(false);
    routes
        .par_iter()
        .enumerate()
        .map(|(index, route)| {
            let result = match route {
                _ if cancelled.load(Ordering::Relaxed) => Err(crate::Error::Cancelled),
                Ok(route) => evaluate_guarded(route, settings, with_trace),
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
fn evaluate_guarded(route: &Route, settings: &Settings, with_trace: bool) -> Result<Evaluation> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        evaluate_route(route, settings, &Driving::MinimumTime, with_trace)
    }))
    .unwrap_or_else(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into());
        Err(crate::Error::Panicked { message })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth;

    #[test]
    fn batch_keeps_order_and_matches_one_by_one() {
        let settings = Settings::default();
        let mut routes: Vec<_> = synth::routes(40, 9, &Default::default())
            .into_iter()
            .map(Ok)
            .collect();
        routes[7] = Err((
            "bad".to_owned(),
            crate::Error::NoElements {
                route: "bad".into(),
            },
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

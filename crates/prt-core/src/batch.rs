//! Many routes at once: the worker pool, and every route of a batch
//! evaluated on it in input order, one failure never stopping the others.

use crate::driving::DrivingReport;
use crate::error::{ErrorKind, Result};
use crate::geometry::Route;
use crate::memory::MemoryBudget;
use crate::power::Evaluation;
use crate::sweep::{self, Sweep};

pub use crate::evaluate::{DEFAULT_STEP_M, Driving, Settings, SettingsOverrides, evaluate_route};
pub use crate::memory::WORKING_MEMORY_BYTES;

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
/// not yet started are skipped, as [`Error::from(ErrorKind::Cancelled)`](crate::Error::from(crate::ErrorKind::Cancelled)).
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
    // routes along links from one station go together (see `crate::sweep`),
    // in runs short enough that every thread has several
    let sweepable = |route: &Route| {
        !with_trace
            && matches!(
                Driving::of(route, &settings.driving).as_deref(),
                Ok(Driving::MinimumTime)
            )
    };
    let max_run = (routes.len() / (4 * rayon::current_num_threads())).max(32);
    let runs = sweep::runs(routes, sweepable, max_run);
    let evaluate = |index: usize, sweep: Option<&mut Sweep>| {
        let route = &routes[index];
        let result = match route {
            _ if cancelled.load(Ordering::Relaxed) => Err(ErrorKind::Cancelled.into()),
            Ok(route) => match sweep {
                Some(sweep) => swept_guarded(sweep, route, settings, &budget),
                None => evaluate_guarded(route, settings, with_trace, &budget),
            },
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
    };
    // a batch whose routes are each a run of their own (no two neighbours
    // that follow links share a first link) goes straight into the batch's
    // vector, in input order
    if runs.all_single() {
        return (0..routes.len())
            .into_par_iter()
            .map(|index| evaluate(index, None))
            .collect();
    }
    // each run's outcomes into its own slot (an indexed collect, written in
    // place), then one pass into a vector of the batch's length
    let by_run: Vec<RunOutcomes> = (0..runs.len())
        .into_par_iter()
        .map(|r| match runs.run(r) {
            [index] => RunOutcomes::One(evaluate(*index, None)),
            run => RunOutcomes::Many(sweep::with_sweep(|sweep| {
                run.iter()
                    .map(|&index| evaluate(index, Some(&mut *sweep)))
                    .collect()
            })),
        })
        .collect();
    let mut out = Vec::with_capacity(routes.len());
    for run in by_run {
        match run {
            RunOutcomes::One(outcome) => out.push(outcome),
            RunOutcomes::Many(outcomes) => out.extend(outcomes),
        }
    }
    out.sort_unstable_by_key(|o| o.index);
    out
}

/// A run's outcomes: most runs are one route, which needs no vector (and a
/// box would be the allocation a route this avoids).
#[allow(clippy::large_enum_variant)]
enum RunOutcomes {
    One(Outcome),
    Many(Vec<Outcome>),
}

/// A route of a run evaluated by `sweep`, with a panic turned into its
/// error as [`evaluate_guarded`] does; after one the sweep keeps nothing.
fn swept_guarded(
    sweep: &mut Sweep,
    route: &Route,
    settings: &Settings,
    budget: &MemoryBudget,
) -> Result<Evaluation> {
    let result = guarded(|| {
        sweep
            .summary(route, settings, Some(budget))
            .map(|summary| Evaluation {
                summary,
                trace: None,
                driving: DrivingReport::MinimumTime,
            })
    });
    if let Err(e) = &result
        && matches!(e.kind(), ErrorKind::Panicked { .. })
    {
        sweep.forget();
    }
    result
}

/// Why a worker pool could not be had.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ThreadPoolProblem {
    /// More threads than [`thread_pool`] allows on this machine.
    #[error("at most {max} on this machine of {cores} cores")]
    TooMany { max: usize, cores: usize },
    /// The operating system would not start them.
    #[error("the threads cannot start: {message}")]
    CannotStart { message: String },
}

/// A pool of `threads` workers (None or 0: one per core), at most 64 per core:
/// more only costs time to start them.
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let n = threads.unwrap_or(0);
    build_pool(n, n, rayon::ThreadPoolBuilder::new())
}

/// [`thread_pool`] for a process whose calling thread waits while the pool
/// works (the CLI's): where the pool has one worker, that worker is the
/// calling thread, so no thread starts and no work is handed across.
/// Installed work then runs on the caller, and the caller cannot build
/// another such pool: it stays registered as this pool's worker after the
/// pool is dropped, so build it once, for the life of the process, and
/// make no rayon call on the caller outside its `install`. A host that
/// calls in from threads of its own (Python, the C ABI) takes
/// [`thread_pool`].
pub fn thread_pool_on_caller(threads: Option<usize>) -> Result<rayon::ThreadPool> {
    let n = threads.unwrap_or(0);
    // counted here once, for rayon not to count again
    let workers = workers_of(threads, |name| std::env::var_os(name), cores);
    let builder = rayon::ThreadPoolBuilder::new();
    let builder = if workers == 1 {
        builder.use_current_thread()
    } else {
        builder
    };
    build_pool(n, workers, builder)
}

/// `builder` with `workers` workers (0: rayon's own count) for the flag's
/// `n` threads, which the bound of 64 a core holds and errors name.
fn build_pool(
    n: usize,
    workers: usize,
    builder: rayon::ThreadPoolBuilder,
) -> Result<rayon::ThreadPool> {
    let problem = |problem| ErrorKind::ThreadPool {
        threads: n,
        problem,
    };
    // 64 or fewer are within the bound on any machine, so only more ask
    // for the count of cores (which reads the cgroup's files)
    if n > 64 {
        let cores = cores();
        if n > 64 * cores {
            return Err(problem(ThreadPoolProblem::TooMany {
                max: 64 * cores,
                cores,
            })
            .into());
        }
    }
    builder.num_threads(workers).build().map_err(|e| {
        problem(ThreadPoolProblem::CannotStart {
            message: e.to_string(),
        })
        .into()
    })
}

/// The machine's cores as the process may use them.
fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The workers of a pool for `threads`, as rayon 1.13 counts them:
/// `threads` when above 0; else `RAYON_NUM_THREADS` when a number above 0,
/// the cores when 0; else the deprecated `RAYON_RS_NUM_CPUS` when a number
/// above 0; else the cores.
fn workers_of(
    threads: Option<usize>,
    env: impl Fn(&str) -> Option<std::ffi::OsString>,
    cores: impl FnOnce() -> usize,
) -> usize {
    let number = |name| env(name).and_then(|v| v.to_str()?.parse::<usize>().ok());
    match threads.filter(|&n| n > 0) {
        Some(n) => n,
        None => match number("RAYON_NUM_THREADS") {
            Some(n @ 1..) => n,
            Some(0) => cores(),
            None => match number("RAYON_RS_NUM_CPUS") {
                Some(n @ 1..) => n,
                _ => cores(),
            },
        },
    }
}

/// [`evaluate_route`], with a panic (a bug) turned into this route's error,
/// so that it cannot take the rest of a batch down with it.
fn evaluate_guarded(
    route: &Route,
    settings: &Settings,
    with_trace: bool,
    budget: &MemoryBudget,
) -> Result<Evaluation> {
    guarded(|| {
        let driving = Driving::of(route, &settings.driving)?;
        crate::evaluate::evaluate_within(route, settings, &driving, with_trace, Some(budget))
    })
}

/// `work`, with a panic (a bug) turned into its error, so that one route's
/// cannot take the rest of a batch down with it.
pub(crate) fn guarded<T>(work: impl FnOnce() -> Result<T>) -> Result<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(work)).unwrap_or_else(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into());
        Err(ErrorKind::Panicked { message }.into())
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

    /// A network's station pairs, among other routes and a route that
    /// failed to parse, come out in input order, each as evaluated alone,
    /// on two threads in runs of a few routes and in runs of all of them.
    #[test]
    fn swept_pairs_keep_their_order_and_their_numbers() {
        let net = synth::network::network(9, 4).unwrap();
        let text = serde_json::to_string(&net).unwrap();
        let input = crate::input::Input::from_json_str(&text, "net", std::path::Path::new("."));
        let mut routes = input.unwrap().routes;
        let others = synth::routes(3, 2, &Default::default());
        routes.insert(5, Ok(others[0].clone()));
        routes.insert(
            20,
            Err((
                "bad".to_owned(),
                crate::Error::from(crate::ErrorKind::NoElements {
                    route: "bad".into(),
                }),
            )),
        );
        routes.push(Ok(others[1].clone()));
        let settings = Settings::default();
        for (threads, with_trace) in [(2, false), (1, false), (2, true)] {
            let pool = thread_pool(Some(threads)).unwrap();
            let out = pool.install(|| evaluate_all(&routes, &settings, with_trace));
            assert_eq!(out.len(), routes.len());
            for (k, o) in out.iter().enumerate() {
                assert_eq!(o.index, k);
                match &routes[k] {
                    Ok(r) => {
                        let one = evaluate_route(r, &settings, &Driving::MinimumTime, with_trace)
                            .unwrap();
                        let got = o.result.as_ref().unwrap();
                        assert_eq!(o.route_id, r.id);
                        assert_eq!(
                            serde_json::to_string(&got.summary).unwrap(),
                            serde_json::to_string(&one.summary).unwrap(),
                            "{}",
                            r.id
                        );
                        assert_eq!(got.trace.is_some(), with_trace);
                    }
                    Err(_) => assert!(o.result.is_err() && o.route_id == "bad"),
                }
            }
        }
    }

    fn env<'a>(
        pairs: &'a [(&'a str, &'a str)],
    ) -> impl Fn(&str) -> Option<std::ffi::OsString> + 'a {
        move |name| {
            pairs
                .iter()
                .find(|(k, _)| *k == name)
                .map(|(_, v)| std::ffi::OsString::from(v))
        }
    }

    #[test]
    fn workers_are_counted_as_rayon_counts() {
        let rayon_says_four = env(&[("RAYON_NUM_THREADS", "4")]);
        // the flag decides when above zero
        assert_eq!(workers_of(Some(1), &rayon_says_four, || 8), 1);
        assert_eq!(workers_of(Some(2), env(&[]), || 1), 2);
        assert_eq!(
            workers_of(Some(0), env(&[("RAYON_NUM_THREADS", "1")]), || 8),
            1
        );
        assert_eq!(workers_of(None, &rayon_says_four, || 1), 4);
        // else rayon's variable, else the cores; 0 or no number is the cores
        assert_eq!(workers_of(None, env(&[]), || 1), 1);
        assert_eq!(workers_of(None, env(&[]), || 2), 2);
        assert_eq!(
            workers_of(None, env(&[("RAYON_NUM_THREADS", "0")]), || 2),
            2
        );
        assert_eq!(
            workers_of(None, env(&[("RAYON_NUM_THREADS", "x")]), || 1),
            1
        );
        // the deprecated variable, where rayon's is not a number
        let old = |v| [("RAYON_RS_NUM_CPUS", v)];
        assert_eq!(workers_of(None, env(&old("1")), || 8), 1);
        assert_eq!(workers_of(None, env(&old("4")), || 1), 4);
        assert_eq!(workers_of(None, env(&old("0")), || 1), 1);
        let both = [("RAYON_NUM_THREADS", "0"), ("RAYON_RS_NUM_CPUS", "1")];
        assert_eq!(workers_of(None, env(&both), || 2), 2);
    }

    /// One worker on the caller runs the batch there, as two workers do.
    #[test]
    fn a_pool_on_the_caller() {
        let settings = Settings::default();
        let routes: Vec<_> = ["a", "b", "c"]
            .iter()
            .map(|id| {
                Ok(Route::from_elements(
                    *id,
                    vec![crate::geometry::Element::line(80.0)],
                ))
            })
            .collect();
        // on a thread of its own: the test harness's may be in a pool already
        let (caller, on_pool, outcomes) = std::thread::spawn(move || {
            let pool = thread_pool_on_caller(Some(1)).unwrap();
            let caller = std::thread::current().id();
            let on_pool = pool.install(|| std::thread::current().id());
            let outcomes = pool.install(|| evaluate_all(&routes, &settings, false));
            (caller, on_pool, outcomes)
        })
        .join()
        .unwrap();
        assert_eq!(caller, on_pool);
        assert_eq!(outcomes.len(), 3);
        assert!(outcomes.iter().all(|o| o.result.is_ok()));
        assert_eq!(
            thread_pool_on_caller(Some(2))
                .unwrap()
                .current_num_threads(),
            2
        );
    }

    #[test]
    fn too_many_threads_is_named() {
        let err = thread_pool(Some(usize::MAX / 2)).unwrap_err();
        assert!(
            matches!(
                err.kind(),
                ErrorKind::ThreadPool {
                    problem: ThreadPoolProblem::TooMany { .. },
                    ..
                }
            ),
            "{err}"
        );
        assert!(
            err.to_string()
                .starts_with(&format!("threads = {}: at most ", usize::MAX / 2)),
            "{err}"
        );
    }
}

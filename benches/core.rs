//! Throughput of the core, in samples/s and routes/s (criterion).
//!
//! `cargo bench -p prt-core --bench core` (add `-- <filter>` for one group).
//! Fixtures are the synthesized routes the tests use (prt_core::synth), at
//! the default step of 0.1 m, summary-only unless the name says trace. The
//! drive loop reads in simulated steps/s.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use prt_core::batch::{Settings, evaluate_all};
use prt_core::comfort::{Comfort, comfort_profile};
use prt_core::drive_loop::{self, DriveLoop};
use prt_core::synth::{self, SynthOptions};
use prt_core::{
    Direction, Driving, Element, Geometry, Route, evaluate, evaluate_route, minimum_time,
};

const STEP_M: f64 = 0.1;

/// A route of about `length_m` from elements, and the same alignment as waypoints.
fn pair(length_m: f64, seed: u64) -> (Route, Route) {
    let mut rng = synth::Rng::new(seed);
    let elements = synth::elements(&mut rng, length_m);
    let by_elements = Route::from_elements(format!("elements-{length_m}"), elements);
    let track = by_elements.sample(1.0).unwrap();
    // waypoints every ~5 m, closer on tight curves (as synth does)
    let mut points = vec![[track.x_m[0], track.y_m[0], track.z_m[0]]];
    let mut last = 0.0;
    for i in 1..track.sample_count() {
        let k = track.limit_curvature_per_m[i];
        if track.s_m[i] - last >= 5.0f64.min(0.4 / k.max(1e-9)) || i + 1 == track.sample_count() {
            points.push([track.x_m[i], track.y_m[i], track.z_m[i]]);
            last = track.s_m[i];
        }
    }
    (
        by_elements,
        Route::from_waypoints(format!("waypoints-{length_m}"), points),
    )
}

fn samples(route: &Route) -> u64 {
    route
        .sample_without_positions(STEP_M)
        .unwrap()
        .sample_count() as u64
}

fn geometry(c: &mut Criterion) {
    let mut g = c.benchmark_group("geometry");
    for length in [150.0, 10_000.0] {
        let (el, wp) = pair(length, 7);
        g.throughput(Throughput::Elements(samples(&el)));
        g.bench_function(BenchmarkId::new("elements", length), |b| {
            b.iter(|| black_box(&el).sample_without_positions(STEP_M).unwrap())
        });
        g.throughput(Throughput::Elements(samples(&wp)));
        g.bench_function(BenchmarkId::new("waypoints", length), |b| {
            b.iter(|| black_box(&wp).sample_without_positions(STEP_M).unwrap())
        });
        g.bench_function(BenchmarkId::new("waypoints-with-positions", length), |b| {
            b.iter(|| black_box(&wp).sample(STEP_M).unwrap())
        });
    }
    g.finish();
}

fn profile_and_power(c: &mut Criterion) {
    let s = Settings::default();
    let (el, _) = pair(10_000.0, 7);
    let track = el.sample_without_positions(STEP_M).unwrap();
    let profile = minimum_time(&track, &s.limits).unwrap();
    let mut g = c.benchmark_group("stages");
    g.throughput(Throughput::Elements(track.sample_count() as u64));
    g.bench_function("minimum-time-profile/10000", |b| {
        b.iter(|| minimum_time(black_box(&track), &s.limits).unwrap())
    });
    g.bench_function("power-breakdown/10000", |b| {
        b.iter(|| {
            evaluate(
                black_box(&track),
                &profile,
                &s.vehicle,
                &s.loss_map,
                0.0,
                false,
            )
            .unwrap()
        })
    });
    g.bench_function("power-breakdown-with-trace/10000", |b| {
        b.iter(|| {
            evaluate(
                black_box(&track),
                &profile,
                &s.vehicle,
                &s.loss_map,
                0.0,
                true,
            )
            .unwrap()
        })
    });
    g.finish();
}

/// The comfort profile against the minimum-time profile on the same track,
/// per sample: its target is at most 3x.
fn comfort(c: &mut Criterion) {
    let s = Settings::default();
    let (el, _) = pair(10_000.0, 7);
    let track = el.sample_without_positions(STEP_M).unwrap();
    let comfort = Comfort::default();
    let mut g = c.benchmark_group("comfort");
    g.throughput(Throughput::Elements(track.sample_count() as u64));
    g.bench_function("minimum-time-profile/10000", |b| {
        b.iter(|| minimum_time(black_box(&track), &s.limits).unwrap())
    });
    g.bench_function("comfort-profile/10000", |b| {
        b.iter(|| {
            comfort_profile(
                black_box(&track),
                &s.limits,
                &comfort,
                s.vehicle.wheelbase_m,
            )
            .unwrap()
        })
    });
    g.finish();
}

fn whole_route(c: &mut Criterion) {
    let s = Settings::default();
    let mut g = c.benchmark_group("route");
    for length in [150.0, 10_000.0] {
        let (el, wp) = pair(length, 7);
        for (kind, route) in [("elements", &el), ("waypoints", &wp)] {
            g.throughput(Throughput::Elements(samples(route)));
            for trace in [false, true] {
                let name = format!("{kind}{}", if trace { "-trace" } else { "" });
                g.bench_function(BenchmarkId::new(name, length), |b| {
                    b.iter(|| {
                        evaluate_route(black_box(route), &s, &Driving::MinimumTime, trace).unwrap()
                    })
                });
            }
        }
    }
    // the paper's Fig. 8 track
    let fig8 = Route::from_elements(
        "fig8",
        vec![
            Element::arc(5.0 * std::f64::consts::PI, 5.0, Direction::Left),
            Element::arc(5.0 * std::f64::consts::PI, 5.0, Direction::Right),
        ],
    );
    g.throughput(Throughput::Elements(samples(&fig8)));
    g.bench_function("fig8", |b| {
        b.iter(|| evaluate_route(black_box(&fig8), &s, &Driving::MinimumTime, false).unwrap())
    });
    g.finish();
}

/// The Fig. 6b drive loop at dt_s 0.01 along the minimum-time profile of a
/// 1.5 km synthesized route, in simulated steps/s (the issue asks for at
/// least a million on one core).
fn drive_loop(c: &mut Criterion) {
    let s = Settings::default();
    let (el, _) = pair(1500.0, 7);
    let track = el.sample_without_positions(STEP_M).unwrap();
    let reference = minimum_time(&track, &s.limits).unwrap();
    let params = DriveLoop::default();
    let go = || {
        drive_loop::drive(
            black_box(&track),
            &reference,
            &s.vehicle,
            &s.loss_map,
            s.headwind_mps,
            &s.limits,
            &params,
        )
        .unwrap()
    };
    let steps = go().steps;
    let mut g = c.benchmark_group("drive_loop");
    g.throughput(Throughput::Elements(steps as u64));
    g.bench_function(BenchmarkId::new("steps", 1500), |b| b.iter(go));
    g.finish();
}

fn batch(c: &mut Criterion) {
    let s = Settings::default();
    let routes: Vec<_> = synth::routes(10_000, 1, &SynthOptions::default())
        .into_iter()
        .map(Ok)
        .collect();
    let total: u64 = routes.iter().map(|r| samples(r.as_ref().unwrap())).sum();
    let waypoint_share = routes
        .iter()
        .filter(|r| matches!(r.as_ref().unwrap().geometry, Geometry::Waypoints(_)))
        .count();
    eprintln!("batch: 10000 routes ({waypoint_share} from waypoints), {total} samples");
    let mut g = c.benchmark_group("batch-10000");
    g.sample_size(10);
    g.throughput(Throughput::Elements(routes.len() as u64));
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    for n in [1, threads] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap();
        g.bench_function(BenchmarkId::new("threads", n), |b| {
            b.iter(|| pool.install(|| evaluate_all(black_box(&routes), &s, false)))
        });
    }
    g.finish();
}

/// 10,000 pods on four 10 km routes stepping together, in pod-steps/s,
/// on one thread: `step` (an acceleration each, ±0.1 m/s² in turn) and
/// `advance` (positions and speeds given, worked out in the loop).
fn fleet(c: &mut Criterion) {
    use prt_core::fleet::Fleet;
    const PODS: usize = 10_000;
    let routes: Vec<Route> = (0..4)
        .map(|k| Route {
            id: format!("fleet-{k}"),
            ..pair(10_000.0, 11 + k).0
        })
        .collect();
    let mut fleet = Fleet::new(Settings::default(), routes.clone()).unwrap();
    fleet.set_parallel_min_pods(usize::MAX);
    let mut rng = synth::Rng::new(3);
    for k in 0..PODS {
        let (s, v) = (rng.uniform(0.0, 6000.0), rng.uniform(5.0, 9.0));
        fleet.add_at(&routes[k % 4].id, s, v).unwrap();
    }
    let (up, down) = (vec![0.1; PODS], vec![-0.1; PODS]);
    let mut g = c.benchmark_group("fleet");
    g.throughput(Throughput::Elements(PODS as u64));
    let mut flip = false;
    g.bench_function(BenchmarkId::new("step", PODS), |b| {
        b.iter(|| {
            flip = !flip;
            fleet.step(&[0.01], if flip { &up } else { &down }).unwrap()
        })
    });
    let dt = 0.01;
    let mut s: Vec<f64> = fleet.pods().iter().map(|p| p.s_m).collect();
    let v: Vec<f64> = fleet.pods().iter().map(|p| p.speed_mps).collect();
    g.bench_function(BenchmarkId::new("advance", PODS), |b| {
        b.iter(|| {
            for (s, v) in s.iter_mut().zip(&v) {
                *s += v * dt;
            }
            fleet.advance(&[dt], &s, &v).unwrap()
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    geometry,
    profile_and_power,
    whole_route,
    drive_loop,
    comfort,
    batch,
    fleet
);
criterion_main!(benches);

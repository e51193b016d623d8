//! Dense waypoints, as a GIS or CAD export gives them: the fixed cost of a
//! route of 151 waypoints 1 m apart (150 m), where the per-span setup, not
//! the samples, sets the cost (criterion).
//!
//! ```sh
//! cargo bench -p prt-core --bench dense_waypoints
//! ```
//!
//! - `dense/setup/150-spans`: the spline through the waypoints, its spans'
//!   arc lengths integrated (what every evaluation does first), in spans/s;
//! - `dense/evaluate/step-0.5`: the whole evaluation at step_m 0.5 (301
//!   samples), summary only, in routes/s;
//! - `dense/read/step-0.5`: the route's JSON text read into a route, in routes/s.
//!
//! The route is `benches/dense.sh`'s: 40 m straight, a 90° turn whose
//! curvature ramps up and down over 70 m, 40 m straight, rising 1.5 m.

use std::hint::black_box;
use std::path::Path;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use prt_core::network::Input;
use prt_core::{Driving, Route, Settings, evaluate_route};

/// `benches/dense.sh`'s waypoints: each 1 m of arc after the last.
fn dense_points() -> Vec<[f64; 3]> {
    let (mut x, mut y, mut h) = (0.0f64, 0.0f64, 0.0f64);
    let sub = 1000;
    (0..151)
        .map(|k| {
            let z = 1.5 * (0.5 * std::f64::consts::PI * k as f64 / 150.0).sin();
            let p = [x, y, z];
            for q in 0..sub {
                let s = k as f64 + (q as f64 + 0.5) / sub as f64;
                let t = ((s - 40.0) / 70.0).clamp(0.0, 1.0);
                h += std::f64::consts::FRAC_PI_2 / 70.0 * 6.0 * t * (1.0 - t) / sub as f64;
                x += h.cos() / sub as f64;
                y += h.sin() / sub as f64;
            }
            p
        })
        .collect()
}

fn dense(c: &mut Criterion) {
    let points = dense_points();
    let route = Route::from_waypoints("dense", points.clone());
    let mut g = c.benchmark_group("dense");
    g.throughput(Throughput::Elements(points.len() as u64 - 1));
    g.bench_function(BenchmarkId::new("setup", "150-spans"), |b| {
        b.iter(|| black_box(&route).length_m().unwrap())
    });
    let settings = Settings {
        step_m: 0.5,
        ..Settings::default()
    };
    g.throughput(Throughput::Elements(1));
    g.bench_function(BenchmarkId::new("evaluate", "step-0.5"), |b| {
        b.iter(|| {
            evaluate_route(black_box(&route), &settings, &Driving::MinimumTime, false).unwrap()
        })
    });
    let text = serde_json::json!({
        "step_m": 0.5,
        "routes": [{"id": "dense", "waypoints": points}],
    })
    .to_string();
    g.bench_function(BenchmarkId::new("read", "step-0.5"), |b| {
        b.iter(|| Input::from_json_str(black_box(&text), "dense.json", Path::new(".")).unwrap())
    });
    g.finish();
}

criterion_group!(benches, dense);
criterion_main!(benches);

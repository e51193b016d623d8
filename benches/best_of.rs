//! The best of N timings of one route, summary-only at 0.1 m, which on a
//! shared VM is steadier than a mean (a run is only ever slowed down):
//!
//! ```sh
//! cargo build --release -p prt-core --example best_of
//! target/release/examples/best_of waypoints 10000 50
//! ```
//!
//! `elements` or `waypoints`, the target length in m (default 10000), the
//! number of runs (default 50). The route is the criterion bench's: a
//! synthesized alignment (seed 7), or waypoints on it every ~5 m.

use prt_core::synth;
use prt_core::{Driving, Route, Settings, evaluate_route};
use std::time::Instant;
fn main() {
    let kind = std::env::args().nth(1).unwrap_or_else(|| "elements".into());
    let length: f64 = std::env::args()
        .nth(2)
        .map_or(10000.0, |c| c.parse().unwrap());
    let reps: usize = std::env::args().nth(3).map_or(50, |c| c.parse().unwrap());
    let mut rng = synth::Rng::new(7);
    let elements = synth::elements(&mut rng, length);
    let el = Route::from_elements("e", elements);
    let route = if kind == "elements" {
        el
    } else {
        let track = el.sample(1.0).unwrap();
        let mut points = vec![[track.x_m[0], track.y_m[0], track.z_m[0]]];
        let mut last = 0.0;
        for i in 1..track.sample_count() {
            let k = track.limit_curvature_per_m[i];
            if track.s_m[i] - last >= 5.0f64.min(0.4 / k.max(1e-9)) || i + 1 == track.sample_count()
            {
                points.push([track.x_m[i], track.y_m[i], track.z_m[i]]);
                last = track.s_m[i];
            }
        }
        Route::from_waypoints("w", points)
    };
    let settings = Settings::default();
    let mut best = f64::INFINITY;
    let mut n = 0;
    for _ in 0..reps {
        let t = Instant::now();
        let r = evaluate_route(&route, &settings, &Driving::MinimumTime, false).unwrap();
        best = best.min(t.elapsed().as_secs_f64());
        n = r.summary.sample_count;
    }
    println!(
        "{kind} {length} m: {n} samples, best {:.3} ms, {:.2} M samples/s",
        best * 1e3,
        n as f64 / best / 1e6
    );
}

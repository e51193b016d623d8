//! Any bytes as up to 64 waypoints (f64 triples): the spline either samples
//! and evaluates, or errors, without a panic or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;
use prt_core::{Driving, Route, Settings, evaluate_route};

fuzz_target!(|data: &[u8]| {
    let points: Vec<[f64; 3]> = data
        .chunks_exact(24)
        .take(64)
        .map(|c| {
            let f = |k: usize| f64::from_le_bytes(c[8 * k..8 * k + 8].try_into().unwrap());
            [f(0), f(1), f(2)]
        })
        .collect();
    let route = Route::from_waypoints("fuzz", points);
    let Ok(track) = route.sample_without_positions(10.0) else { return };
    if track.length_m > 20_000.0 {
        return;
    }
    let settings = Settings { step_m: 0.5, ..Settings::default() };
    let _ = evaluate_route(&route, &settings, &Driving::MinimumTime, false);
});

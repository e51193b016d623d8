//! Any bytes as the JSON input: parsing gives settings and routes or an
//! error, and every parsed route samples and evaluates, or errors, without
//! a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use prt_core::network::Input;
use prt_core::{Driving, evaluate_route};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(input) = Input::from_json_str(text, "fuzz.json", std::path::Path::new(".")) else { return };
    for route in input.routes.iter().flatten() {
        // keep each case quick: a coarse look at the length first
        let Ok(track) = route.sample_without_positions(10.0) else { continue };
        if track.length_m / input.settings.step_m > 200_000.0 {
            continue;
        }
        let _ = evaluate_route(route, &input.settings, &Driving::MinimumTime, true);
    }
});

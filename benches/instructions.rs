//! A fixed workload for counting instructions, which on a shared machine are
//! steadier than timings:
//!
//! ```sh
//! cargo build --release -p prt-core --example instructions
//! valgrind --tool=callgrind --toggle-collect='prt_core::evaluate::evaluate_route' \
//!     target/release/examples/instructions elements 40
//! valgrind --tool=callgrind --toggle-collect='prt_core::comfort::comfort_profile' \
//!     target/release/examples/instructions comfort
//! ```
//!
//! divides the collected count by the samples it prints. `elements` or
//! `waypoints`, then the number of synthesized routes (seed 3, default 40);
//! or `comfort` / `minimum-time`: that profile alone on the 10 km element
//! route of the criterion bench `comfort` (collect
//! `prt_core::profile::minimum_time` for the second).

use prt_core::comfort::{Comfort, comfort_profile};
use prt_core::synth::{self, SynthOptions};
use prt_core::{Driving, Route, Settings, evaluate_route, minimum_time};

fn main() {
    let kind = std::env::args().nth(1).unwrap_or_else(|| "elements".into());
    if kind == "comfort" || kind == "minimum-time" {
        return profile_only(&kind);
    }
    let count: usize = std::env::args()
        .nth(2)
        .map_or(40, |c| c.parse().expect("a route count"));
    let waypoint_share = if kind == "waypoints" { 1.0 } else { 0.0 };
    let routes = synth::routes(
        count,
        3,
        &SynthOptions {
            waypoint_share,
            ..SynthOptions::default()
        },
    );
    let settings = Settings::default();
    let samples: usize = routes
        .iter()
        .map(|r| {
            evaluate_route(r, &settings, &Driving::MinimumTime, false)
                .expect("synthesized routes evaluate")
                .summary
                .sample_count
        })
        .sum();
    println!("{kind}: {count} routes, {samples} samples");
}

/// One profile of the 10 km element route (seed 7, step 0.1 m).
fn profile_only(kind: &str) {
    let mut rng = synth::Rng::new(7);
    let route = Route::from_elements("elements-10000", synth::elements(&mut rng, 10_000.0));
    let track = route
        .sample_without_positions(0.1)
        .expect("a synthesized route samples");
    let s = Settings::default();
    let profile = if kind == "comfort" {
        comfort_profile(
            &track,
            &s.limits,
            &Comfort::default(),
            s.vehicle.wheelbase_m,
        )
    } else {
        minimum_time(&track, &s.limits)
    }
    .expect("a synthesized route has a profile");
    let time_s = profile.time_s.last().copied().unwrap_or(0.0);
    println!("{kind}: {} samples, {time_s:.3} s", track.sample_count());
}

//! A fixed workload for counting instructions, which on a shared machine are
//! steadier than timings:
//!
//! ```sh
//! cargo build --release -p prt-core --example instructions
//! valgrind --tool=callgrind --toggle-collect='prt_core::evaluate::evaluate_route' \
//!     target/release/examples/instructions elements 40
//! ```
//!
//! divides the collected count by the samples it prints. `elements` or
//! `waypoints`, then the number of synthesized routes (seed 3, default 40).

use prt_core::synth::{self, SynthOptions};
use prt_core::{Driving, Settings, evaluate_route};

fn main() {
    let kind = std::env::args().nth(1).unwrap_or_else(|| "elements".into());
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

//! A dense input's two stages inside one warm process, each the best of N:
//! reading the JSON into routes, then evaluating them on one thread. What
//! `benches/dense.sh` times beyond these two is the process itself (start,
//! first-touch page faults, exit) and the output file:
//!
//! ```sh
//! bash benches/dense.sh --write /tmp/dense.json
//! cargo build --release -p prt-core --example dense_stages
//! target/release/examples/dense_stages /tmp/dense.json 15
//! ```
//!
//! The input file, then the number of runs (default 15).

use prt_core::batch;
use prt_core::network::Input;
use std::path::Path;
use std::time::Instant;

fn main() {
    let path = std::env::args()
        .nth(1)
        .expect("an input file (bash benches/dense.sh --write FILE)");
    let runs: usize = std::env::args()
        .nth(2)
        .map_or(15, |r| r.parse().expect("a number of runs"));
    let text = std::fs::read_to_string(&path).expect("a readable UTF-8 file");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let (mut read_s, mut evaluate_s, mut routes) = (f64::INFINITY, f64::INFINITY, 0);
    for _ in 0..runs {
        let start = Instant::now();
        let input = Input::from_json_str(&text, &path, Path::new(".")).expect("the input reads");
        let read = start.elapsed().as_secs_f64();
        let start = Instant::now();
        let outcomes = pool.install(|| batch::evaluate_all(&input.routes, &input.settings, false));
        let evaluate = start.elapsed().as_secs_f64();
        assert!(
            outcomes.iter().all(|o| o.result.is_ok()),
            "every route runs"
        );
        (read_s, evaluate_s, routes) = (read_s.min(read), evaluate_s.min(evaluate), outcomes.len());
    }
    let per_route_us = |s: f64| s / routes as f64 * 1e6;
    println!(
        "{routes} routes, best of {runs}: read {:.2} ms ({:.1} µs a route), \
         evaluate on one thread {:.2} ms ({:.1} µs a route), together {:.1} µs a route",
        read_s * 1e3,
        per_route_us(read_s),
        evaluate_s * 1e3,
        per_route_us(evaluate_s),
        per_route_us(read_s + evaluate_s),
    );
}

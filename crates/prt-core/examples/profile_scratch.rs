use prt_core::synth::{self, SynthOptions};
use prt_core::*;
fn main() {
    let kind = std::env::args().nth(1).unwrap_or("elements".into());
    let share = if kind == "elements" { 0.0 } else { 1.0 };
    let routes = synth::routes(
        300,
        3,
        &SynthOptions {
            waypoint_share: share,
            ..Default::default()
        },
    );
    let s = Settings::default();
    let t0 = std::time::Instant::now();
    let mut samples = 0usize;
    for _ in 0..3 {
        for r in &routes {
            let e = evaluate_route(r, &s, &Driving::MinimumTime, false).unwrap();
            samples += e.summary.sample_count;
        }
    }
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "{kind}: {samples} samples in {dt:.3} s: {:.2} M samples/s",
        samples as f64 / dt / 1e6
    );
}

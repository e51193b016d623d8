//! Driving a route with a given speed trace that is its own minimum-time
//! profile reproduces the minimum-time results.

use prt_core::synth::{self, SynthOptions};
use prt_core::{
    Direction, Driving, Element, Evaluation, Route, Settings, SpeedTrace, Summary, evaluate_route,
};

fn routes() -> Vec<Route> {
    let mut out = vec![
        Route::from_waypoints_2d(
            "waypoints-2d",
            &[
                [0.0, 0.0],
                [40.0, 5.0],
                [80.0, -10.0],
                [120.0, 0.0],
                [160.0, 30.0],
                [175.0, 60.0],
            ],
        ),
        Route::from_waypoints(
            "waypoints-3d",
            vec![
                [0.0, 0.0, 0.0],
                [50.0, 0.0, 1.0],
                [90.0, 30.0, 2.5],
                [140.0, 40.0, 1.0],
                [200.0, 20.0, 0.0],
            ],
        ),
        Route::from_elements(
            "elements",
            vec![
                Element::line(30.0),
                Element::clothoid(15.0, None, Some(12.0), Direction::Left)
                    .with_grade_permille(20.0),
                Element::arc(20.0, 12.0, Direction::Left).with_grade_permille(20.0),
                Element::clothoid(15.0, Some(12.0), None, Direction::Left),
                Element::line(40.0).with_grade_permille(-15.0),
                Element::arc(25.0, 30.0, Direction::Right),
                Element::line(30.0),
            ],
        ),
        Route::from_elements(
            "elements-zoned",
            vec![
                Element::line(120.0),
                Element::arc(30.0, 20.0, Direction::Right),
                Element::line(80.0),
            ],
        )
        .with_max_speed_mps(7.5),
    ];
    out.extend(synth::routes(
        12,
        4,
        &SynthOptions {
            min_length_m: 40.0,
            max_length_m: 900.0,
            ..SynthOptions::default()
        },
    ));
    out
}

/// Every field of `have` against `want`: numbers to `rel` relative (the two
/// energies that are ~0 between two stops on a level route against the
/// motoring energy), the rest equal.
fn assert_summaries_agree(have: &Summary, want: &Summary, rel: f64, what: &str) {
    let (a, b) = (
        serde_json::to_value(have).unwrap(),
        serde_json::to_value(want).unwrap(),
    );
    let (a, b) = (a.as_object().unwrap(), b.as_object().unwrap());
    assert_eq!(a.len(), b.len());
    for (key, w) in b {
        let h = &a[key];
        let (Some(hv), Some(wv)) = (h.as_f64(), w.as_f64()) else {
            assert_eq!(h, w, "{what}: {key}");
            continue;
        };
        let scale = match key.as_str() {
            "energy_kinetic_j" | "energy_grade_j" => want.energy_motoring_j.abs(),
            _ => wv.abs(),
        };
        assert!(
            (hv - wv).abs() <= rel * scale,
            "{what}: {key} = {hv}, minimum time {wv}"
        );
    }
    assert!(want.time_s > 0.0 && want.energy_net_j != 0.0 && want.peak_power_w > 0.0);
}

fn minimum_time(route: &Route, settings: &Settings, with_trace: bool) -> Evaluation {
    evaluate_route(route, settings, &Driving::MinimumTime, with_trace).unwrap()
}

/// The minimum-time profile's speeds at its samples, fed back as speed
/// against distance, give the minimum-time summary (time, every energy,
/// peak and mean power, accelerations, lateral acceleration) to 1e-9
/// relative, against both the summary-only and the traced minimum-time
/// paths, and the same power trace sample by sample.
#[test]
fn minimum_time_profile_as_a_distance_trace_reproduces_its_summary() {
    let settings = Settings {
        headwind_mps: 2.0,
        ..Settings::default()
    };
    for route in routes() {
        let id = route.id.clone();
        let fast = minimum_time(&route, &settings, false).summary;
        let traced = minimum_time(&route, &settings, true);
        let tr = traced.trace.as_ref().unwrap();
        assert_eq!(tr.s_m[0], 0.0);
        assert_eq!(tr.speed_mps[0], 0.0);
        let driving = Driving::Trace(SpeedTrace::Distance {
            s_m: tr.s_m.clone(),
            speed_mps: tr.speed_mps.clone(),
        });
        for with_trace in [false, true] {
            let given = evaluate_route(&route, &settings, &driving, with_trace).unwrap();
            let what = format!("{id} (trace {with_trace})");
            assert_summaries_agree(
                &given.summary,
                &fast,
                1e-9,
                &format!("{what} vs summary-only"),
            );
            assert_summaries_agree(
                &given.summary,
                &traced.summary,
                1e-9,
                &format!("{what} vs traced"),
            );
            let Some(gt) = given.trace else {
                continue;
            };
            assert_eq!(gt.len(), tr.len(), "{id}");
            let peak = traced.summary.peak_power_w;
            for i in 0..tr.len() {
                assert_eq!(gt.s_m[i], tr.s_m[i], "{id}");
                assert!((gt.speed_mps[i] - tr.speed_mps[i]).abs() <= 1e-12 * tr.speed_mps[i]);
                assert!((gt.t_s[i] - tr.t_s[i]).abs() <= 1e-9 * tr.t_s[i].max(1.0));
                for (g, m) in [
                    (&gt.power_traction_w, &tr.power_traction_w),
                    (&gt.power_kinetic_w, &tr.power_kinetic_w),
                    (&gt.power_aero_w, &tr.power_aero_w),
                    (&gt.power_loss_w, &tr.power_loss_w),
                    (&gt.power_grade_w, &tr.power_grade_w),
                ] {
                    assert!(
                        (g[i] - m[i]).abs() <= 1e-9 * peak,
                        "{id}: s = {} m: {} W, minimum time {} W",
                        tr.s_m[i],
                        g[i],
                        m[i]
                    );
                }
            }
        }
    }
}

/// The same profile given against time (the distance is then the
/// trapezoidal integral of the speeds) also reproduces the summary.
#[test]
fn minimum_time_profile_as_a_time_trace_reproduces_its_summary() {
    let settings = Settings::default();
    for route in routes() {
        let fast = minimum_time(&route, &settings, false).summary;
        let traced = minimum_time(&route, &settings, true);
        let tr = traced.trace.as_ref().unwrap();
        let driving = Driving::Trace(SpeedTrace::Time {
            t_s: tr.t_s.clone(),
            speed_mps: tr.speed_mps.clone(),
        });
        let given = evaluate_route(&route, &settings, &driving, false).unwrap();
        assert_summaries_agree(&given.summary, &fast, 1e-9, &route.id);
    }
}

use super::*;
use crate::input::Input;
use crate::{Direction, Driving, Element, Limits, Route, Summary, evaluate_route, profile};
use approx::assert_relative_eq;

/// The summary's energies beside a pod's: (name, evaluate's, the fleet's).
fn energies(s: &Summary, p: &Pod) -> [(&'static str, f64, f64); 7] {
    [
        ("energy_net_j", s.energy_net_j, p.energy_net_j),
        (
            "energy_motoring_j",
            s.energy_motoring_j,
            p.energy_motoring_j,
        ),
        ("energy_braking_j", s.energy_braking_j, p.energy_braking_j),
        ("energy_kinetic_j", s.energy_kinetic_j, p.energy_kinetic_j),
        ("energy_aero_j", s.energy_aero_j, p.energy_aero_j),
        ("energy_loss_j", s.energy_loss_j, p.energy_loss_j),
        ("energy_grade_j", s.energy_grade_j, p.energy_grade_j),
    ]
}

fn relative(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

/// Feeds evaluate's minimum-time trace of `route` into `advance` sample
/// by sample; the worst relative difference of the seven energies, each
/// checked to 1e-9, and time and distance checked too.
fn identity(settings: &Settings, route: &Route) -> f64 {
    let evaluation = evaluate_route(route, settings, &Driving::MinimumTime, true).unwrap();
    let trace = evaluation.trace.unwrap();
    let mut fleet = Fleet::new(settings.clone(), vec![route.clone()]).unwrap();
    let pod = fleet.add(&route.id).unwrap();
    for i in 1..trace.len() {
        let dt = trace.t_s[i] - trace.t_s[i - 1];
        fleet
            .advance(&[dt], &[trace.s_m[i]], &[trace.speed_mps[i]])
            .unwrap();
        // the step's powers are the trace's row for the segment it drove
        let p = &fleet.pods()[pod];
        assert_eq!(p.power_traction_w, trace.power_traction_w[i - 1]);
        assert_eq!(p.power_loss_w, trace.power_loss_w[i - 1]);
    }
    let p = fleet.pods()[pod];
    let s = &evaluation.summary;
    assert_relative_eq!(p.time_s, s.time_s, max_relative = 1e-12);
    assert_relative_eq!(p.distance_m, s.length_m, max_relative = 1e-12);
    assert_eq!(p.steps as usize, trace.len() - 1);
    let mut worst = 0.0f64;
    for (name, want, got) in energies(s, &p) {
        let r = relative(want, got);
        assert!(r <= 1e-9, "{}: {name} {got} against {want}", route.id);
        worst = worst.max(r);
    }
    worst
}

fn curved() -> Route {
    Route::from_elements(
        "curved",
        vec![
            Element::line(20.0),
            Element::clothoid(12.0, None, Some(15.0), Direction::Left),
            Element::arc(15.0, 15.0, Direction::Left),
            Element::clothoid(12.0, Some(15.0), None, Direction::Left),
            Element::line(10.0),
            Element::arc(10.0, 8.0, Direction::Right),
            Element::line(25.0),
        ],
    )
}

fn graded() -> Route {
    Route::from_elements(
        "graded",
        vec![
            Element::line(30.0).with_grade_permille(40.0),
            Element::arc(20.0, 25.0, Direction::Right).with_grade_permille(-15.0),
            Element::line(40.0).with_grade_permille(-60.0),
            Element::line(15.0),
        ],
    )
}

fn waypoints() -> Route {
    Route::from_waypoints(
        "waypoints",
        vec![
            [0.0, 0.0, 0.0],
            [30.0, 8.0, 0.5],
            [55.0, -4.0, 1.5],
            [80.0, 10.0, 0.8],
            [120.0, 0.0, 0.0],
        ],
    )
}

fn network_input() -> Input {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/examples/network.json"
    );
    Input::from_path(path, None).unwrap()
}

#[test]
fn advancing_along_evaluates_trace_gives_its_energies() {
    let mut worst = 0.0f64;
    let windy = Settings {
        headwind_mps: 4.0,
        ..Settings::default()
    };
    for route in [curved(), graded(), waypoints()] {
        worst = worst.max(identity(&Settings::default(), &route));
        worst = worst.max(identity(&windy, &route));
    }
    // at another step, with a zone: a route's own top speed
    let coarse = Settings {
        step_m: 0.37,
        ..windy.clone()
    };
    worst = worst.max(identity(&coarse, &curved().with_max_speed_mps(6.0)));
    // network link chains: graded, curved, with link top speeds
    let input = network_input();
    let mut chains = 0;
    for route in input.routes.iter().flatten().take(12) {
        assert!(matches!(route.geometry, crate::Geometry::Chain(_)));
        worst = worst.max(identity(&input.settings, route));
        chains += 1;
    }
    assert_eq!(chains, 12);
    println!("worst relative difference {worst:e}");
    assert_eq!(worst, 0.0, "the same operations give the same bits");
}

/// Many pods at once, each fed its own trace (its own dt), in parallel:
/// the same energies as one at a time, whatever the threads.
#[test]
fn pods_side_by_side_in_parallel_each_get_their_route() {
    let settings = Settings::default();
    let routes = vec![curved(), graded(), waypoints()];
    let traces: Vec<_> = routes
        .iter()
        .map(|r| {
            let e = evaluate_route(r, &settings, &Driving::MinimumTime, true).unwrap();
            (e.summary, e.trace.unwrap())
        })
        .collect();
    let mut fleet = Fleet::new(settings, routes.clone()).unwrap();
    fleet.set_parallel_min_pods(1);
    let pods: Vec<usize> = (0..30)
        .map(|k| fleet.add(&routes[k % 3].id).unwrap())
        .collect();
    let longest = traces.iter().map(|(_, t)| t.len()).max().unwrap();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let (mut dt, mut s, mut v) = (vec![0.0; 30], vec![0.0; 30], vec![0.0; 30]);
    for i in 1..longest {
        for &p in &pods {
            let t = &traces[p % 3].1;
            // a pod that has arrived stands at the end
            let j = i.min(t.len() - 1);
            dt[p] = if i < t.len() {
                t.t_s[i] - t.t_s[i - 1]
            } else {
                0.1
            };
            (s[p], v[p]) = (t.s_m[j], t.speed_mps[j]);
        }
        pool.install(|| fleet.advance(&dt, &s, &v)).unwrap();
    }
    for &p in &pods {
        let summary = &traces[p % 3].0;
        for (name, want, got) in energies(summary, &fleet.pods()[p]) {
            assert_eq!(got, want, "pod {p}: {name}");
        }
    }
}

#[test]
fn stepping_accelerates_rests_and_stops_at_the_end() {
    let route = Route::from_elements("line", vec![Element::line(100.0)]);
    let mut fleet = Fleet::new(Settings::default(), vec![route]).unwrap();
    let (a, b) = (
        fleet.add("line").unwrap(),
        fleet.add_at("line", 90.0, 4.0).unwrap(),
    );
    fleet.step(&[2.0], &[1.0, 0.0]).unwrap();
    let (pa, pb) = (fleet.pods()[a], fleet.pods()[b]);
    assert_eq!((pa.s_m, pa.speed_mps), (2.0, 2.0));
    // kinetic part: ½ m k_W v² over the step; translational only on a line
    let m = fleet.settings().vehicle.effective_mass_kg();
    assert_relative_eq!(pa.energy_kinetic_j, 0.5 * m * 4.0, max_relative = 1e-12);
    assert_relative_eq!(
        pa.power_kinetic_w,
        0.5 * m * 4.0 / 2.0,
        max_relative = 1e-12
    );
    assert_eq!((pb.s_m, pb.speed_mps), (98.0, 4.0));
    // b reaches the end within the next step: stopped there, its kinetic
    // energy taken off as braking
    fleet.step(&[1.0], &[-1.0, 0.0]).unwrap();
    let (pa, pb) = (fleet.pods()[a], fleet.pods()[b]);
    assert_eq!((pa.s_m, pa.speed_mps), (3.5, 1.0));
    assert_eq!((pb.s_m, pb.speed_mps), (100.0, 0.0));
    assert!(pb.power_traction_w < 0.0);
    assert_relative_eq!(pb.energy_kinetic_j, -0.5 * m * 16.0, max_relative = 1e-12);
    // a braking pod comes to rest and stays there: it does not reverse
    fleet.step(&[5.0], &[-0.5, 1.0]).unwrap();
    let (pa, pb) = (fleet.pods()[a], fleet.pods()[b]);
    assert_eq!((pa.s_m, pa.speed_mps), (4.5, 0.0));
    assert_eq!((pb.s_m, pb.speed_mps), (100.0, 0.0));
    assert_eq!(pb.power_traction_w, 0.0);
    // between the two stops of pod a its kinetic energy nets to zero
    assert!(pa.energy_kinetic_j.abs() < 1e-9);
    assert_eq!(pa.time_s, 8.0);
    assert_eq!(pa.distance_m, 4.5);
    assert_eq!(fleet.steps(), 3);
}

/// A step is the evaluation's segment in another form: stepping a route
/// with the accelerations of its minimum-time profile lands on the
/// profile's samples, and gives its energies to rounding.
#[test]
fn stepping_with_the_profiles_accelerations_gives_its_energies() {
    let settings = Settings::default();
    let route = curved();
    let evaluation = evaluate_route(&route, &settings, &Driving::MinimumTime, true).unwrap();
    let trace = evaluation.trace.unwrap();
    let mut fleet = Fleet::new(settings, vec![route.clone()]).unwrap();
    let pod = fleet.add(&route.id).unwrap();
    for i in 0..trace.len() - 1 {
        let dt = trace.t_s[i + 1] - trace.t_s[i];
        fleet.step(&[dt], &[trace.accel_mps2[i]]).unwrap();
    }
    let p = fleet.pods()[pod];
    assert_relative_eq!(p.s_m, trace.s_m[trace.len() - 1], max_relative = 1e-9);
    for (name, want, got) in energies(&evaluation.summary, &p) {
        let scale = evaluation.summary.energy_motoring_j;
        assert!(
            (got - want).abs() <= 1e-6 * scale,
            "{name}: {got} against {want}"
        );
    }
}

/// Steps that cut segments anywhere converge to the evaluation's energies
/// as they shrink (the interpolated curvature, body curvature and height).
#[test]
fn finer_steps_between_samples_converge() {
    let settings = Settings::default();
    let route = graded();
    let evaluation = evaluate_route(&route, &settings, &Driving::MinimumTime, true).unwrap();
    let trace = evaluation.trace.unwrap();
    let want = evaluation.summary.energy_net_j;
    let mut errors = Vec::new();
    for stride in [7usize, 3, 1] {
        let mut fleet = Fleet::new(settings.clone(), vec![route.clone()]).unwrap();
        fleet.add(&route.id).unwrap();
        // from 0.45 of a step in, stride samples at a time, each at 0.45 past a sample
        let last = trace.len() - 1;
        let mut i = 0;
        let mut t_prev = 0.0;
        while i < last {
            let j = (i + stride).min(last);
            let (s, v, t) = if j == last {
                (trace.s_m[j], 0.0, trace.t_s[j])
            } else {
                let f = 0.45;
                let s = trace.s_m[j] + f * (trace.s_m[j + 1] - trace.s_m[j]);
                let (v0, v1) = (trace.speed_mps[j], trace.speed_mps[j + 1]);
                let v = ((1.0 - f) * v0 * v0 + f * v1 * v1).sqrt();
                let t = trace.t_s[j] + 2.0 * (s - trace.s_m[j]) / (v0 + v);
                (s, v, t)
            };
            fleet.advance(&[t - t_prev], &[s], &[v]).unwrap();
            t_prev = t;
            i = j;
        }
        let got = fleet.pods()[0].energy_net_j;
        errors.push((got - want).abs() / want.abs());
    }
    println!("relative errors by stride 7, 3, 1: {errors:?}");
    assert!(errors[2] < 1e-3, "{errors:?}");
    assert!(errors[0] < 0.02, "{errors:?}");
}

fn fleet_of_two() -> Fleet {
    let routes = vec![
        Route::from_elements("a", vec![Element::line(50.0)]),
        Route::from_elements(
            "tight",
            vec![Element::line(10.0), Element::arc(5.0, 2.0, Direction::Left)],
        ),
    ];
    let mut fleet = Fleet::new(Settings::default(), routes).unwrap();
    fleet.add("a").unwrap();
    fleet.add("a").unwrap();
    fleet.step(&[1.0], &[1.0]).unwrap();
    fleet
}

#[test]
fn a_bad_step_names_the_pod_and_changes_no_pod() {
    let mut fleet = fleet_of_two();
    let before = fleet.pods().to_vec();
    let cases: Vec<(Result<()>, &str)> = vec![
        (
            fleet.advance(&[0.5], &[1.0, 0.4], &[1.0]),
            "pod 1 (route \"a\"), step 1: s_m = 0.4 m goes back from s = 0.5 m",
        ),
        (
            fleet.advance(&[0.5], &[1.0, 50.5], &[1.0]),
            "pod 1 (route \"a\"), step 1: s_m = 50.5 m is past the end of the track at 50 m",
        ),
        (
            fleet.advance(&[0.5], &[1.0], &[-1.0, 1.0]),
            "pod 0 (route \"a\"), step 1: speed_mps = -1 must be finite and not negative",
        ),
        (
            fleet.advance(&[0.5, 0.0], &[1.0], &[1.0]),
            "pod 1 (route \"a\"), step 1: dt_s = 0 must be finite and positive",
        ),
        (
            fleet.step(&[f64::NAN], &[0.0]),
            "pod 0 (route \"a\"), step 1: dt_s = NaN must be finite and positive",
        ),
        (
            fleet.step(&[1.0], &[0.0, f64::INFINITY]),
            "pod 1 (route \"a\"), step 1: accel_mps2 = inf must be finite",
        ),
        (
            fleet.advance(&[1.0], &[20.0, 1.0], &[30.5, 1.0]),
            "pod 0 (route \"a\"), step 1: speed_mps = 15.75 (the step's mean speed, at s = 10.25 m) \
             is outside the loss map, whose largest is 15",
        ),
        (
            fleet.advance(&[0.5], &[1.0], &[1.0, 1.0, 1.0]),
            "fleet: s_m has 3 values for 2 pod(s)",
        ),
    ];
    for (result, want) in cases {
        let err = result.unwrap_err();
        if !want.starts_with("fleet") {
            assert_eq!(err.to_string(), want);
            assert_eq!(err.kind_name(), "PodStep");
            assert_eq!(err.route_id(), Some("a"));
        }
        assert_eq!(fleet.pods(), &before[..], "{want}");
        assert_eq!(fleet.steps(), 1);
    }
    // the error's accessors
    let err = fleet.advance(&[0.5], &[1.0, 0.4], &[1.0]).unwrap_err();
    assert_eq!(
        (err.field(), err.value(), err.s_m()),
        (Some("s_m"), Some(0.4), Some(0.4))
    );
    let err = fleet
        .advance(&[1.0], &[20.0, 1.0], &[30.5, 1.0])
        .unwrap_err();
    assert!(err.is_outside_loss_map());
    // and a good step still goes
    fleet.advance(&[0.5], &[1.0], &[1.0]).unwrap();
    assert_eq!(fleet.steps(), 2);
}

#[test]
fn a_curve_sharper_than_the_loss_map_is_refused_in_parallel_too() {
    let mut fleet = fleet_of_two();
    for _ in 0..5000 {
        fleet.add("a").unwrap();
    }
    let tight = fleet.add("tight").unwrap();
    fleet.set_parallel_min_pods(1);
    let before = fleet.pods().to_vec();
    let n = fleet.len();
    let mut s: Vec<f64> = fleet.pods().iter().map(|p| p.s_m).collect();
    s[tight] = 11.0;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let err = pool
        .install(|| fleet.advance(&[1.0], &s, &vec![1.0; n]))
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "pod {tight} (route \"tight\"), step 1: curvature_per_m = 0.5 (the step's sharpest \
             curvature, at s = 5.5 m) is outside the loss map, whose largest is {}",
            crate::error::Num(fleet.settings().loss_map.max_curvature_per_m())
        )
    );
    assert_eq!(fleet.pods(), &before[..]);
}

#[test]
fn routes_are_found_by_id_and_errors_say_which() {
    let mut fleet = fleet_of_two();
    assert_eq!(
        fleet.add("nope").unwrap_err().to_string(),
        "fleet: no route \"nope\" among its 2 route(s)"
    );
    assert_eq!(
        Fleet::new(
            Settings::default(),
            vec![
                Route::from_elements("a", vec![Element::line(5.0)]),
                Route::from_elements("a", vec![Element::line(6.0)]),
            ]
        )
        .unwrap_err()
        .to_string(),
        "fleet: route \"a\" is given twice"
    );
    assert_eq!(
        fleet.speed_limit_mps(7, 0.0).unwrap_err().to_string(),
        "fleet: no pod 7, it has 2"
    );
    assert!(
        fleet
            .add_at("a", 60.0, 0.0)
            .unwrap_err()
            .to_string()
            .starts_with("pod 2 (route \"a\"), step 1: s_m = 60 m is past the end")
    );
    // an input's unreadable route gives its own error when a pod is put on it
    let text = r#"{"routes": [{"id": "ok", "elements": [{"type": "line", "length_m": 20}]},
                              {"id": "bad", "elements": [{"type": "line", "length_m": -2}]}]}"#;
    let input = Input::from_json_str(text, "test", std::path::Path::new(".")).unwrap();
    let mut fleet = Fleet::from_input(input).unwrap();
    assert_eq!(fleet.add("ok").unwrap(), 0);
    assert!(
        fleet
            .add("bad")
            .unwrap_err()
            .to_string()
            .contains("length_m = -2")
    );
    assert_eq!(fleet.route_ids(), ["ok", "bad"]);
    assert_eq!(fleet.route_id(0).unwrap(), "ok");
    assert_eq!(fleet.length_m(0).unwrap(), 20.0);
}

#[test]
fn queries_read_the_limit_and_the_minimum_time_profile() {
    let settings = Settings {
        limits: Limits {
            max_speed_mps: 9.0,
            ..Limits::default()
        },
        ..Settings::default()
    };
    let route = curved().with_max_speed_mps(8.0);
    let mut fleet = Fleet::new(settings.clone(), vec![route.clone()]).unwrap();
    let pod = fleet.add(&route.id).unwrap();
    let track = fleet.track(pod).unwrap().clone();
    let limit2 = profile::speed_limit_squared(&track, &settings.limits);
    let min_time = profile::minimum_time(&track, &settings.limits).unwrap();
    for i in (0..track.sample_count()).step_by(7) {
        let s = track.s_at(i);
        assert_eq!(fleet.speed_limit_mps(pod, s).unwrap(), limit2[i].sqrt());
        assert_eq!(
            fleet.minimum_time_speed_mps(pod, s).unwrap(),
            min_time.speed_mps[i]
        );
    }
    // between samples: not above either neighbour's limit, and v² linear
    let (i, f) = (400, 0.3);
    let s = track.s_at(i) + f * track.step_m;
    let lim = fleet.speed_limit_mps(pod, s).unwrap();
    assert_eq!(lim, limit2[i].min(limit2[i + 1]).sqrt());
    let (v0, v1) = (min_time.speed_mps[i], min_time.speed_mps[i + 1]);
    assert_relative_eq!(
        fleet.minimum_time_speed_mps(pod, s).unwrap(),
        ((1.0 - f) * v0 * v0 + f * v1 * v1).sqrt(),
        max_relative = 1e-12
    );
    // the route's zone caps the top speed
    assert_eq!(fleet.speed_limit_mps(pod, 5.0).unwrap(), 8.0);
    // beyond the ends: clamped; the profile stops there
    assert_eq!(fleet.minimum_time_speed_mps(pod, 1e6).unwrap(), 0.0);
    let mut out = vec![0.0];
    fleet.speed_limits_mps(&[5.0], &mut out).unwrap();
    assert_eq!(out, [8.0]);
    fleet.minimum_time_speeds_mps(&[0.0], &mut out).unwrap();
    assert_eq!(out, [0.0]);
    assert!(fleet.speed_limit_mps(pod, f64::NAN).is_err());
}

#[test]
fn columns_read_into_caller_arrays() {
    let fleet = fleet_of_two();
    let mut out = vec![0.0; 2];
    for column in Column::ALL {
        fleet.column(column, &mut out).unwrap();
        assert_eq!(Column::from_name(column.name()), Some(column));
        for (k, pod) in fleet.pods().iter().enumerate() {
            assert_eq!(out[k], column.of(pod));
        }
    }
    fleet.column(Column::PositionM, &mut out).unwrap();
    assert_eq!(out, [0.5, 0.5]);
    let mut short = vec![0.0; 1];
    assert_eq!(
        fleet
            .column(Column::EnergyNetJ, &mut short)
            .unwrap_err()
            .to_string(),
        "fleet: energy_net_j has 1 values for 2 pod(s)"
    );
}

/// A step read from the pod's window gives the bits of the same step read
/// from the track: two fleets under the same steps (standing, short
/// steps inside a segment, long ones across many, steps onto samples and
/// to the end), one made to read the track every time.
#[test]
fn the_pods_window_gives_the_tracks_numbers() {
    let routes = vec![curved(), graded()];
    let mut cached = Fleet::new(Settings::default(), routes.clone()).unwrap();
    for k in 0..40 {
        let s = 0.37 * k as f64;
        cached
            .add_at(&routes[k % 2].id, s, 0.1 * (k % 9) as f64)
            .unwrap();
    }
    let mut fresh = cached.clone();
    let mut rng = crate::synth::Rng::new(7);
    let n = cached.len();
    for step in 0..3000 {
        fresh.forget_near();
        if step % 3 == 0 {
            let dt: Vec<f64> = (0..n).map(|_| rng.uniform(0.001, 0.05)).collect();
            let accel: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.2)).collect();
            cached.step(&dt, &accel).unwrap();
            fresh.step(&dt, &accel).unwrap();
        } else {
            let mut s = vec![0.0; n];
            let mut v = vec![0.0; n];
            for (k, pod) in cached.pods().iter().enumerate() {
                let length_m = cached.length_m(k).unwrap();
                let ds = match rng.uniform(0.0, 1.0) {
                    r if r < 0.1 => 0.0,
                    r if r < 0.2 => {
                        // onto the next sample
                        let step_m = cached.track(k).unwrap().step_m;
                        (pod.s_m / step_m).floor() * step_m + step_m - pod.s_m
                    }
                    r => 0.4 * r,
                };
                s[k] = (pod.s_m + ds.max(0.0)).min(length_m);
                v[k] = rng.uniform(0.0, 8.0);
            }
            cached.advance(&[0.02], &s, &v).unwrap();
            fresh.advance(&[0.02], &s, &v).unwrap();
        }
        assert_eq!(cached.pods(), fresh.pods(), "step {step}");
    }
    assert!(
        cached
            .pods()
            .iter()
            .any(|p| p.s_m == cached.length_m(0).unwrap())
    );
}

/// The lookup from the pod's last cell gives the map's bits, inside,
/// on the grid, at the edges and outside, from any cell it last fell in.
#[test]
fn the_pods_loss_map_cell_gives_the_maps_numbers() {
    let map = Settings::default().loss_map;
    let (speeds, curvatures) = (map.speeds_mps().to_vec(), map.curvatures_per_m().to_vec());
    let mut xs: Vec<f64> = speeds.clone();
    xs.extend(speeds.windows(2).map(|w| 0.3 * w[0] + 0.7 * w[1]));
    xs.extend([
        map.max_speed_mps() * (1.0 + 1e-12),
        map.max_speed_mps() * 1.1,
        f64::NAN,
    ]);
    let mut ks: Vec<f64> = curvatures.iter().flat_map(|&k| [k, -k]).collect();
    ks.extend(curvatures.windows(2).map(|w| 0.6 * w[0] + 0.4 * w[1]));
    ks.extend([map.max_curvature_per_m() * 1.5]);
    let mut hint = near::Hint::default();
    for round in 0..2 {
        for &x in &xs {
            for &k in &ks {
                let want = map.power_loss_w(x, k);
                let got = near::power_loss_w(&map, &mut hint, x, k);
                match (want, got) {
                    (Ok(a), Ok(b)) => assert_eq!(a.to_bits(), b.to_bits(), "{x} {k} {round}"),
                    (a, b) => assert_eq!(a, b, "{x} {k} {round}"),
                }
            }
        }
        xs.reverse();
    }
}

//! Physics checks of prt-core against closed forms and invariants over many
//! generated routes.

use approx::assert_relative_eq;
use prt_core::synth::{self, SynthOptions};
use prt_core::vehicle::GRAVITY_MPS2;
use prt_core::{
    Direction, Driving, Element, Limits, Route, Settings, evaluate_route, minimum_time, power,
};

fn summary(route: &Route, settings: &Settings) -> prt_core::Summary {
    evaluate_route(route, settings, &Driving::MinimumTime, false)
        .unwrap()
        .summary
}

#[test]
fn paper_fig8_two_opposite_semicircles_at_2_74_mps() {
    let r = 5.0;
    let half = std::f64::consts::PI * r;
    let route = Route::from_elements(
        "fig8",
        vec![
            Element::arc(half, r, Direction::Left),
            Element::arc(half, r, Direction::Right),
        ],
    );
    let track = route.sample(0.1).unwrap();
    let profile = minimum_time(&track, &Limits::default()).unwrap();
    let v_curve = (1.5f64 * r).sqrt();
    assert_eq!((v_curve * 100.0).round() / 100.0, 2.74);
    let n = track.segment_count();
    // up to speed in v²/2a = 3.75 m, then the whole curve at sqrt(a_lat R)
    let cruising: Vec<f64> = (0..=n)
        .filter(|&i| track.s_m[i] > 3.8 && track.s_m[i] < 2.0 * half - 3.8)
        .map(|i| profile.speed_mps[i])
        .collect();
    assert!(cruising.iter().all(|&v| (v - v_curve).abs() < 1e-12));
    let s = summary(&route, &Settings::default());
    assert_relative_eq!(s.max_speed_mps, v_curve, max_relative = 1e-12);
    assert_relative_eq!(s.max_lateral_accel_mps2, 1.5, max_relative = 1e-12);
    // trapezoid at v_curve with a = d = 1; the knee at 3.75 m falls between samples
    assert_relative_eq!(
        s.time_s,
        2.0 * half / v_curve + v_curve,
        max_relative = 1e-5
    );
}

#[test]
fn trapezoid_energy_on_a_flat_straight_in_closed_form() {
    // no yaw, no grade: energy = ∫ (W_V + F_R) ds with the straight loss row
    let route = Route::from_elements("s", vec![Element::line(500.0)]);
    let settings = Settings::default();
    let s = summary(&route, &settings);
    assert_relative_eq!(s.time_s, 60.0, max_relative = 1e-12);
    // 400 m cruising at 10 m/s: aero 1224.8 W and loss 7811.2 W for 40 s, plus the ramps
    let cruise_aero = power::aero_power_w(&settings.vehicle, 10.0, 0.0) * 40.0;
    assert!(s.energy_aero_j > cruise_aero && s.energy_aero_j < cruise_aero * 1.3);
    // the ramps: aero ∫ k v³ dt with v = t over 10 s, twice: 2 k 10⁴ / 4
    let k = settings.vehicle.drag_factor_kgpm();
    assert_relative_eq!(
        s.energy_aero_j,
        cruise_aero + 2.0 * k * 1e4 / 4.0,
        max_relative = 1e-5
    );
    // peak: accelerating at 10 m/s: m k_W a v + aero + loss
    let peak = settings.vehicle.effective_mass_kg() * 1.0 * 10.0 + 1224.8 + 7811.2;
    assert_relative_eq!(s.peak_power_w, peak, max_relative = 2e-3);
    assert!(s.energy_kinetic_j.abs() < 1e-6);
}

#[test]
fn grade_energy_is_m_g_dz() {
    let route = Route::from_elements(
        "g",
        vec![
            Element::line(300.0).with_grade_permille(30.0),
            Element::line(100.0).with_grade_permille(-10.0),
        ],
    );
    let settings = Settings::default();
    let s = summary(&route, &settings);
    assert_relative_eq!(
        s.energy_grade_j,
        settings.vehicle.mass_kg * GRAVITY_MPS2 * 8.0,
        max_relative = 1e-12
    );
}

#[test]
fn head_wind_costs_energy() {
    let route = Route::from_elements("w", vec![Element::line(300.0)]);
    let calm = summary(&route, &Settings::default());
    let windy = summary(
        &route,
        &Settings {
            headwind_mps: 25.0 / 3.6,
            ..Settings::default()
        },
    );
    assert!(windy.energy_aero_j > 2.0 * calm.energy_aero_j);
    assert_eq!(windy.energy_loss_j, calm.energy_loss_j);
}

fn generated(count: usize, seed: u64) -> Vec<Route> {
    synth::routes(
        count,
        seed,
        &SynthOptions {
            min_length_m: 40.0,
            max_length_m: 600.0,
            waypoint_share: 0.5,
        },
    )
}

#[test]
#[allow(clippy::needless_range_loop)] // the arrays of one sample are indexed together
fn invariants_over_generated_routes() {
    let settings = Settings::default();
    let lim = settings.limits;
    for route in generated(60, 11) {
        let id = route.id.clone();
        let track = route.sample(settings.step_m).unwrap();
        let profile = minimum_time(&track, &lim).unwrap();
        let eval = power::evaluate(
            &track,
            &profile,
            &settings.vehicle,
            &settings.loss_map,
            0.0,
            true,
        )
        .unwrap();
        let (s, tr) = (&eval.summary, eval.trace.as_ref().unwrap());
        let top = route
            .max_speed_mps
            .unwrap_or(lim.max_speed_mps)
            .min(lim.max_speed_mps);
        let v = &profile.speed_mps;
        assert_eq!(v[0], 0.0, "{id}");
        assert_eq!(*v.last().unwrap(), 0.0, "{id}");
        for i in 0..track.sample_count() {
            // no limit ever exceeded
            assert!(
                v[i] <= top * (1.0 + 1e-12),
                "{id}: speed {} at {}",
                v[i],
                track.s_m[i]
            );
            let lat = v[i] * v[i] * track.limit_curvature_per_m[i];
            assert!(
                lat <= lim.max_lateral_accel_mps2 * (1.0 + 1e-12),
                "{id}: lateral {lat} at {}",
                track.s_m[i]
            );
            // the parts sum to the total
            let sum = tr.power_kinetic_w[i]
                + tr.power_aero_w[i]
                + tr.power_loss_w[i]
                + tr.power_grade_w[i];
            assert!(
                (sum - tr.power_traction_w[i]).abs()
                    <= 1e-9 * tr.power_traction_w[i].abs().max(1.0),
                "{id}"
            );
        }
        for i in 0..track.segment_count() {
            let a = tr.accel_mps2[i];
            assert!(
                a <= lim.max_accel_mps2 * (1.0 + 1e-9) && -a <= lim.max_decel_mps2 * (1.0 + 1e-9),
                "{id}: accel {a}"
            );
        }
        assert!(s.max_lateral_accel_mps2 <= lim.max_lateral_accel_mps2 * (1.0 + 1e-12));
        // the trace holds the energy: Σ P (t[i+1] - t[i])
        let from_trace: f64 = (0..track.segment_count())
            .map(|i| tr.power_traction_w[i] * (tr.t_s[i + 1] - tr.t_s[i]))
            .sum();
        assert_relative_eq!(from_trace, s.energy_net_j, max_relative = 1e-9);
        // net kinetic energy is zero between two stops
        assert!(
            s.energy_kinetic_j.abs() <= 1e-9 * s.energy_motoring_j,
            "{id}: {}",
            s.energy_kinetic_j
        );
        // energy_net is the work of the resistance forces, computed here independently: Σ W(vm) ds
        let veh = &settings.vehicle;
        let mut work = 0.0;
        for i in 0..track.segment_count() {
            let vm = 0.5 * (v[i] + v[i + 1]);
            let drag = veh.drag_factor_kgpm() * vm * vm;
            let turn = settings
                .loss_map
                .power_loss_w(vm, track.segment_curvature_per_m[i])
                .unwrap()
                / vm;
            let slope =
                veh.mass_kg * GRAVITY_MPS2 * (track.z_m[i + 1] - track.z_m[i]) / track.step_m;
            work += (drag + turn + slope) * track.step_m;
        }
        assert_relative_eq!(s.energy_net_j, work, max_relative = 1e-9);
        assert!(s.energy_braking_j <= 0.0 && s.energy_motoring_j >= s.energy_net_j);
        assert_relative_eq!(
            s.energy_motoring_j + s.energy_braking_j,
            s.energy_net_j,
            max_relative = 1e-12
        );
        assert_relative_eq!(
            s.energy_net_j,
            s.energy_kinetic_j + s.energy_aero_j + s.energy_loss_j + s.energy_grade_j,
            max_relative = 1e-9
        );
    }
}

/// The summary-only path (reused buffers, v² straight into the powers) and
/// the traced path give the same summary.
#[test]
fn summary_only_agrees_with_the_traced_path() {
    let settings = Settings::default();
    let mut routes = generated(60, 12);
    routes.extend(synth::routes(
        4,
        13,
        &SynthOptions {
            min_length_m: 5000.0,
            max_length_m: 12000.0,
            waypoint_share: 0.5,
        },
    ));
    for route in &routes {
        let fast = evaluate_route(route, &settings, &Driving::MinimumTime, false)
            .unwrap()
            .summary;
        let traced = evaluate_route(route, &settings, &Driving::MinimumTime, true)
            .unwrap()
            .summary;
        let (a, b) = (
            serde_json::to_value(&fast).unwrap(),
            serde_json::to_value(&traced).unwrap(),
        );
        for (key, want) in b.as_object().unwrap() {
            let Some(want) = want.as_f64() else {
                assert_eq!(a[key], *want, "{}: {key}", route.id);
                continue;
            };
            let have = a[key].as_f64().unwrap();
            // the two nets that are ~0 between stops on a level route: against motoring
            let scale = match key.as_str() {
                "energy_kinetic_j" | "energy_grade_j" => traced.energy_motoring_j,
                _ => want.abs(),
            };
            // the traced path takes segment times as differences of arrival times
            // (t[i+1] - t[i], with t up to ~10³ s), which round at ~1e-13 s each
            assert!(
                (have - want).abs() <= 1e-10 * scale,
                "{}: {key} = {have}, traced {want}",
                route.id
            );
        }
    }
}

#[test]
fn halving_the_step_converges() {
    let settings = Settings::default();
    let fine = Settings {
        step_m: 0.05,
        ..Settings::default()
    };
    let mut worst = [0.0f64; 3];
    for route in generated(25, 5) {
        let a = summary(&route, &settings);
        let b = summary(&route, &fine);
        let rel = |x: f64, y: f64| ((x - y) / y).abs();
        let d = [
            rel(a.time_s, b.time_s),
            rel(a.energy_net_j, b.energy_net_j),
            rel(a.peak_power_w, b.peak_power_w),
        ];
        assert!(
            d[0] < 1e-3,
            "{}: time {} vs {}",
            route.id,
            a.time_s,
            b.time_s
        );
        assert!(
            d[1] < 1e-3,
            "{}: energy {} vs {}",
            route.id,
            a.energy_net_j,
            b.energy_net_j
        );
        assert!(
            d[2] < 1e-2,
            "{}: peak {} vs {}",
            route.id,
            a.peak_power_w,
            b.peak_power_w
        );
        for k in 0..3 {
            worst[k] = worst[k].max(d[k]);
        }
    }
    println!(
        "worst relative change 0.1 -> 0.05 m: time {:.2e}, energy {:.2e}, peak {:.2e}",
        worst[0], worst[1], worst[2]
    );
}

#[test]
fn yaw_power_at_a_curvature_jump_converges() {
    // a line straight into an R = 10 m arc, no transition
    let route = Route::from_elements(
        "jump",
        vec![
            Element::line(30.0),
            Element::arc(20.0, 10.0, Direction::Left),
            Element::line(30.0),
        ],
    );
    let peaks: Vec<f64> = [0.1, 0.05, 0.025, 0.0125]
        .iter()
        .map(|&step| {
            summary(
                &route,
                &Settings {
                    step_m: step,
                    ..Settings::default()
                },
            )
            .peak_power_w
        })
        .collect();
    for w in peaks.windows(2) {
        assert!(((w[0] - w[1]) / w[1]).abs() < 1e-2, "{peaks:?}");
    }
}

#[test]
fn outside_the_loss_map_names_route_position_and_value() {
    let route = Route::from_elements(
        "r17",
        vec![
            Element::line(34.2),
            Element::arc(5.0, 2.1, Direction::Right),
            Element::line(10.0),
        ],
    );
    let err =
        evaluate_route(&route, &Settings::default(), &Driving::MinimumTime, false).unwrap_err();
    assert_eq!(
        err.to_string(),
        "route \"r17\": radius 2.1 m at s = 34.2 m is below the loss map's smallest radius 3 m"
    );
    assert!(matches!(
        err.kind(),
        prt_core::ErrorKind::CurvatureOutsideLossMap { .. }
    ));

    let fast = Settings {
        limits: Limits {
            max_speed_mps: 20.0,
            ..Limits::default()
        },
        ..Settings::default()
    };
    let err = evaluate_route(
        &Route::from_elements("r18", vec![Element::line(500.0)]),
        &fast,
        &Driving::MinimumTime,
        false,
    )
    .unwrap_err();
    assert!(
        err.to_string().starts_with("route \"r18\": speed 15.0"),
        "{err}"
    );
    assert!(
        err.to_string()
            .ends_with("m is above the loss map's largest speed 15 m/s"),
        "{err}"
    );

    // the opt-in extrapolates instead
    let lenient = Settings {
        loss_map: prt_core::LossMap::eco_mobility()
            .with_out_of_range(prt_core::OutOfRange::Extrapolate),
        ..fast
    };
    let s = evaluate_route(
        &Route::from_elements("r18", vec![Element::line(500.0)]),
        &lenient,
        &Driving::MinimumTime,
        false,
    )
    .unwrap()
    .summary;
    assert_eq!(s.max_speed_mps, 20.0);
}

#[test]
fn short_sharp_elements_between_samples_are_seen() {
    // a 3 cm kink of R = 4 m lying between two samples
    let route = Route::from_elements(
        "kink",
        vec![
            Element::line(50.06),
            Element::arc(0.03, 4.0, Direction::Left),
            Element::line(50.0),
        ],
    );
    let s = summary(&route, &Settings::default());
    let v_kink = (1.5f64 * 4.0).sqrt();
    let track = route.sample(0.1).unwrap();
    let p = minimum_time(&track, &Limits::default()).unwrap();
    assert!(
        p.speed_mps[500] <= v_kink + 1e-12 && p.speed_mps[501] <= v_kink + 1e-12,
        "{} {}",
        p.speed_mps[500],
        p.speed_mps[501]
    );
    // up to v² = 2 a s and down to the kink: the peak is sqrt(a (L_kink + v_kink² / 2a))
    assert!(
        (s.max_speed_mps - (50.06f64 + 3.0).sqrt()).abs() < 0.05,
        "{}",
        s.max_speed_mps
    );
    assert!(s.max_lateral_accel_mps2 > 1.4);
    // and one of R = 2 m is outside the loss map, though no sample or middle lies on it
    let tight = Route::from_elements(
        "r2",
        vec![
            Element::line(50.06),
            Element::arc(0.03, 2.0, Direction::Left),
            Element::line(50.0),
        ],
    );
    let err =
        evaluate_route(&tight, &Settings::default(), &Driving::MinimumTime, false).unwrap_err();
    assert!(
        matches!(err.kind(), prt_core::ErrorKind::CurvatureOutsideLossMap { radius_m, .. } if *radius_m == 2.0),
        "{err}"
    );
}

/// |κ| of an element route at s, computed here from the elements themselves.
fn element_curvature(elements: &[Element], s: f64) -> (f64, f64) {
    use prt_core::ElementKind;
    let mut start = 0.0;
    let (mut left, mut right) = (None, None);
    for e in elements {
        let (k0, k1) = match e.kind {
            ElementKind::Line => (0.0, 0.0),
            ElementKind::Arc { radius_m, .. } => (1.0 / radius_m, 1.0 / radius_m),
            ElementKind::Clothoid {
                start_radius_m,
                end_radius_m,
                ..
            } => (
                start_radius_m.map_or(0.0, |r| 1.0 / r),
                end_radius_m.map_or(0.0, |r| 1.0 / r),
            ),
        };
        let end = start + e.length_m;
        if s >= start && s <= end {
            let k = k0 + (k1 - k0) * (s - start) / e.length_m;
            if s < end {
                right = right.or(Some(k));
            }
            if s > start {
                left = Some(k);
            }
            if s == start && left.is_none() {
                left = Some(k);
            }
        }
        start = end;
    }
    (left.unwrap_or(0.0), right.or(left).unwrap_or(0.0))
}

#[test]
fn lateral_limit_holds_between_samples_on_element_routes() {
    let settings = Settings::default();
    let a_lat = settings.limits.max_lateral_accel_mps2;
    let mut checked = 0;
    for route in synth::routes(
        80,
        21,
        &SynthOptions {
            min_length_m: 40.0,
            max_length_m: 500.0,
            waypoint_share: 0.0,
        },
    ) {
        let prt_core::Geometry::Elements { elements, .. } = &route.geometry else {
            unreachable!()
        };
        let track = route.sample(0.1).unwrap();
        let p = minimum_time(&track, &settings.limits).unwrap();
        let (v, ds) = (&p.speed_mps, track.step_m);
        let mut worst = 0.0f64;
        for i in 0..track.segment_count() {
            // v² is linear in s over a segment of constant acceleration
            for q in 0..=8 {
                let f = q as f64 / 8.0;
                let s = track.s_m[i] + f * ds;
                let v2 = (1.0 - f) * v[i] * v[i] + f * v[i + 1] * v[i + 1];
                let (kl, kr) = element_curvature(elements, s);
                worst = worst.max(v2 * kl.abs().max(kr.abs()));
            }
        }
        // where the curvature is continuous (clothoids) the samples bound it to second order
        assert!(
            worst <= a_lat * (1.0 + 2e-3),
            "{}: v^2 |k| reaches {worst}",
            route.id
        );
        checked += 1;
    }
    assert_eq!(checked, 80);
}

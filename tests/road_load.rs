//! Given speed traces against an independent road-load model: the kinetic,
//! aerodynamic and grade energies that prt-energy reports for a trace agree
//! with a plain time integration of the same trace, written here from the
//! definitions alone (no code of the crate's but the vehicle's numbers).

use prt_core::{
    Direction, Element, Route, Settings, SpeedTrace, Vehicle, driving::RouteDriving,
    evaluate_as_given,
};

/// A speed trace against time: up at `accel` to `top`, then cruising, then
/// down at `decel` to `end_speed` exactly at `length_m`, sampled every `dt`.
fn trace(length_m: f64, top: f64, accel: f64, decel: f64, end_speed: f64, dt: f64) -> SpeedTrace {
    let t_up = top / accel;
    let d_up = 0.5 * top * t_up;
    let t_down = (top - end_speed) / decel;
    let d_down = 0.5 * (top + end_speed) * t_down;
    let t_cruise = (length_m - d_up - d_down) / top;
    assert!(t_cruise > 0.0);
    let total = t_up + t_cruise + t_down;
    let speed = |t: f64| {
        if t < t_up {
            accel * t
        } else if t < t_up + t_cruise {
            top
        } else {
            (top - decel * (t - t_up - t_cruise)).max(end_speed)
        }
    };
    let n = (total / dt).ceil() as usize;
    let t_s: Vec<f64> = (0..=n).map(|k| (k as f64 * dt).min(total)).collect();
    let speed_mps = t_s.iter().map(|&t| speed(t)).collect();
    SpeedTrace::Time { t_s, speed_mps }
}

/// The independent model: a trapezoid in time of ρ S c_x (v + w)|v + w| v for
/// the aerodynamic energy, ½ m k_W v² at the ends for the kinetic (the route
/// ends straight, so no yaw), and m g Δz for the grade.
fn road_load(vehicle: &Vehicle, trace: &SpeedTrace, headwind_mps: f64, rise_m: f64) -> [f64; 3] {
    let SpeedTrace::Time { t_s, speed_mps } = trace else {
        unreachable!()
    };
    let rho_s_cx = vehicle.air_density_kgpm3 * vehicle.frontal_area_m2 * vehicle.drag_coefficient;
    let aero = |v: f64| rho_s_cx * (v + headwind_mps) * (v + headwind_mps).abs() * v;
    let mut aero_j = 0.0;
    for k in 1..t_s.len() {
        aero_j += 0.5 * (aero(speed_mps[k - 1]) + aero(speed_mps[k])) * (t_s[k] - t_s[k - 1]);
    }
    let m_kw = vehicle.mass_kg * vehicle.rotating_mass_factor;
    let (v0, v1) = (speed_mps[0], speed_mps[speed_mps.len() - 1]);
    let kinetic_j = 0.5 * m_kw * (v1 * v1 - v0 * v0);
    let grade_j = vehicle.mass_kg * 9.80665 * rise_m;
    [kinetic_j, aero_j, grade_j]
}

/// A graded route with a curve, driven by traces that end at rest and at
/// speed, with and without a head wind: each energy within 0.1 %.
#[test]
fn trace_energies_agree_with_an_independent_road_load_model() {
    let elements = vec![
        Element::line(60.0).with_grade_permille(25.0),
        Element::arc(40.0, 30.0, Direction::Left).with_grade_permille(25.0),
        Element::line(100.0).with_grade_permille(-10.0),
    ];
    let rise_m = 0.025 * 100.0 - 0.010 * 100.0;
    let length_m = 200.0;
    for (end_speed, headwind_mps) in [(0.0, 0.0), (3.0, 0.0), (0.0, 5.0), (4.0, -3.0)] {
        let given = trace(length_m, 8.0, 0.8, 0.7, end_speed, 0.001);
        let mut route = Route::from_elements("graded", elements.clone());
        route.driving = RouteDriving {
            spec: None,
            speed_trace: Some(given.clone()),
        };
        let settings = Settings {
            headwind_mps,
            step_m: 0.05,
            ..Settings::default()
        };
        let s = evaluate_as_given(&route, &settings, false).unwrap().summary;
        let [kinetic_j, aero_j, grade_j] =
            road_load(&settings.vehicle, &given, headwind_mps, rise_m);
        let case = format!("end {end_speed} m/s, wind {headwind_mps} m/s");
        let close = |ours: f64, theirs: f64, what: &str| {
            assert!(
                (ours - theirs).abs() <= 1e-3 * theirs.abs().max(1.0),
                "{case}: {what} {ours} vs {theirs}"
            );
        };
        close(s.energy_aero_j, aero_j, "aero");
        close(s.energy_grade_j, grade_j, "grade");
        if end_speed == 0.0 {
            // standstill to standstill: the net kinetic energy is zero
            assert!(
                s.energy_kinetic_j.abs() < 1e-6,
                "{case}: {}",
                s.energy_kinetic_j
            );
        } else {
            close(s.energy_kinetic_j, kinetic_j, "kinetic");
        }
    }
}

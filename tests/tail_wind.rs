//! A tail wind faster than the pod pushes it: the aerodynamic power
//! P_V = ρ S₀ c_x (v + v_w) |v + v_w| v (eq. 3 and 7, v_w the head wind)
//! turns negative once v_w < −v.

use prt_core::{
    Direction, Driving, Element, Route, Settings, SpeedTrace, Vehicle, VehicleState,
    evaluate_route, power_breakdown,
};

/// P_V from the vehicle's own ρ, S₀ and c_x, written out here.
fn closed_form_w(vehicle: &Vehicle, v: f64, headwind: f64) -> f64 {
    let rho_s_cx = vehicle.air_density_kgpm3 * vehicle.frontal_area_m2 * vehicle.drag_coefficient;
    rho_s_cx * (v + headwind) * (v + headwind).abs() * v
}

fn state(v: f64, headwind: f64) -> VehicleState {
    VehicleState {
        speed_mps: v,
        accel_mps2: 0.0,
        curvature_per_m: 0.0,
        curvature_rate_per_m_s: 0.0,
        grade: 0.0,
        headwind_mps: headwind,
    }
}

/// One vehicle state: 5 m/s with tail winds of 8, 12 and 5.5 m/s (head wind
/// −8, −12, −5.5) gives P_V < 0 equal to the closed form (−45, −245 and
/// −1.25 times ρ S₀ c_x); a tail wind as fast as the pod gives 0, a slower
/// one a positive P_V below the calm one. P_T adds P_V in with its sign.
#[test]
fn a_tail_wind_faster_than_the_pod_gives_negative_aero_power_for_a_state() {
    let settings = Settings::default();
    let (veh, map) = (&settings.vehicle, &settings.loss_map);
    let k = veh.air_density_kgpm3 * veh.frontal_area_m2 * veh.drag_coefficient;
    let v = 5.0;
    for (headwind, factor) in [(-8.0, -45.0), (-12.0, -245.0), (-5.5, -1.25)] {
        let p = power_breakdown(veh, map, &state(v, headwind)).unwrap();
        let want = closed_form_w(veh, v, headwind);
        assert!((want - factor * k).abs() <= 1e-12 * want.abs());
        assert!(p.power_aero_w < 0.0, "{headwind}: {}", p.power_aero_w);
        assert!(
            (p.power_aero_w - want).abs() <= 1e-12 * want.abs(),
            "head wind {headwind}: P_V {} W, closed form {want} W",
            p.power_aero_w
        );
        let sum = p.power_kinetic_w + p.power_aero_w + p.power_loss_w + p.power_grade_w;
        assert!((p.power_traction_w - sum).abs() <= 1e-12 * sum.abs());
        assert!(p.power_traction_w < p.power_loss_w);
    }
    let still = power_breakdown(veh, map, &state(v, -v)).unwrap();
    assert_eq!(still.power_aero_w, 0.0);
    let calm = power_breakdown(veh, map, &state(v, 0.0))
        .unwrap()
        .power_aero_w;
    let slower = power_breakdown(veh, map, &state(v, -2.0))
        .unwrap()
        .power_aero_w;
    assert!(slower > 0.0 && slower < calm);
    assert!((slower - closed_form_w(veh, v, -2.0)).abs() <= 1e-12 * slower);
}

/// Along a route driven at a constant 5 m/s with an 8 m/s tail wind: every
/// segment's P_V is the closed form (negative), and the summary's aero
/// energy is P_V times the trip time L / v (negative), whatever the
/// curves; the net energy is the loss-map energy plus that negative aero
/// energy (at constant speed on a level route that starts and ends on a
/// line, the kinetic energy, yaw included, ends where it began).
#[test]
fn a_tail_wind_faster_than_the_pod_gives_negative_aero_energy_along_a_route() {
    let (v, headwind) = (5.0, -8.0);
    let route = Route::from_elements(
        "tail",
        vec![
            Element::line(120.0),
            Element::arc(40.0, 25.0, Direction::Left),
            Element::line(40.0),
        ],
    );
    let settings = Settings {
        headwind_mps: headwind,
        ..Settings::default()
    };
    let length_m = route.length_m().unwrap();
    let driving = Driving::Trace(SpeedTrace::Distance {
        s_m: vec![0.0, length_m],
        speed_mps: vec![v, v],
    });
    let eval = evaluate_route(&route, &settings, &driving, true).unwrap();
    let (s, tr) = (&eval.summary, eval.trace.as_ref().unwrap());
    let p_v = closed_form_w(&settings.vehicle, v, headwind);
    assert!(p_v < 0.0);
    for i in 0..tr.len() - 1 {
        assert!(
            (tr.power_aero_w[i] - p_v).abs() <= 1e-12 * p_v.abs(),
            "s = {} m: P_V {} W, closed form {p_v} W",
            tr.s_m[i],
            tr.power_aero_w[i]
        );
    }
    let time_s = length_m / v;
    assert!((s.time_s - time_s).abs() <= 1e-12 * time_s);
    assert!(s.energy_aero_j < 0.0);
    assert!(
        (s.energy_aero_j - p_v * time_s).abs() <= 1e-9 * (p_v * time_s).abs(),
        "aero energy {} J, closed form {} J",
        s.energy_aero_j,
        p_v * time_s
    );
    // the wind's push is taken off the net energy
    assert!(s.energy_kinetic_j.abs() <= 1e-9 * s.energy_loss_j);
    assert!((s.energy_net_j - (s.energy_loss_j + s.energy_aero_j)).abs() <= 1e-9 * s.energy_loss_j);
    assert!(s.energy_net_j < s.energy_loss_j);

    // the same route in calm air: the aero energy changes sign, the rest stays
    let calm = evaluate_route(&route, &Settings::default(), &driving, false)
        .unwrap()
        .summary;
    assert!(calm.energy_aero_j > 0.0);
    assert_eq!(calm.energy_loss_j, s.energy_loss_j);
}

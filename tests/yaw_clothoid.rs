//! The yaw part of the kinetic power P_K on clothoids, driven at constant
//! speed so that P_K is all yaw (the translational m k_W v a is zero).
//!
//! P_K = Δ(m k_W v²/2 + J_Y ω²/2)/dt with ω = v (θ(s + w/2) − θ(s − w/2)) / w
//! (the window clipped to the route). On a clothoid θ is quadratic in s, so
//! where the window lies wholly inside one, its mean heading rate is exactly
//! κ at the window's centre, and so is the heading interpolated linearly
//! between samples (the interpolation errors at the two ends are equal and
//! cancel). At constant v the segment from sample i to i + 1 then has
//! dt = ds / v and
//!
//!   P_K = J_Y v² (κ(s_{i+1})² − κ(s_i)²) / (2 dt) = J_Y v³ κ(s_mid) dκ/ds,
//!
//! the closed form J_Y v³ κ κ' exactly, at the segment's middle.

use prt_core::{
    Direction, Driving, Element, ElementKind, Route, Settings, SpeedTrace, VehicleState,
    evaluate_route, power_breakdown,
};

/// Line, a clothoid into a left R = 20 m arc, the arc, a clothoid out of it,
/// a line, a clothoid into a right R = 25 m curve (ending there, a jump back
/// to the line), a line: 155 m.
fn elements() -> Vec<Element> {
    vec![
        Element::line(20.0),
        Element::clothoid(40.0, None, Some(20.0), Direction::Left),
        Element::arc(10.0, 20.0, Direction::Left),
        Element::clothoid(30.0, Some(20.0), None, Direction::Left),
        Element::line(10.0),
        Element::clothoid(25.0, None, Some(25.0), Direction::Right),
        Element::line(20.0),
    ]
}

/// One element along the route: where it starts, its heading and signed
/// curvature there, and dκ/ds; `clothoid` if it is one.
#[derive(Debug, Clone, Copy)]
struct Piece {
    start_m: f64,
    length_m: f64,
    theta0: f64,
    k0: f64,
    k_slope: f64,
    clothoid: bool,
}

/// The elements' exact heading and curvature, worked out here from their
/// definitions (left turns positive).
fn pieces(elements: &[Element]) -> Vec<Piece> {
    let sign = |d: Direction| match d {
        Direction::Left => 1.0,
        Direction::Right => -1.0,
    };
    let inv = |r: Option<f64>| r.map_or(0.0, |r| 1.0 / r);
    let (mut start_m, mut theta0) = (0.0, 0.0);
    let mut out = Vec::new();
    for e in elements {
        let (k0, k1, clothoid) = match e.kind {
            ElementKind::Line => (0.0, 0.0, false),
            ElementKind::Arc {
                radius_m,
                direction,
            } => {
                let k = sign(direction) / radius_m;
                (k, k, false)
            }
            ElementKind::Clothoid {
                start_radius_m,
                end_radius_m,
                direction,
            } => (
                sign(direction) * inv(start_radius_m),
                sign(direction) * inv(end_radius_m),
                true,
            ),
        };
        let p = Piece {
            start_m,
            length_m: e.length_m,
            theta0,
            k0,
            k_slope: (k1 - k0) / e.length_m,
            clothoid,
        };
        theta0 += e.length_m * (k0 + 0.5 * p.k_slope * e.length_m);
        start_m += e.length_m;
        out.push(p);
    }
    out
}

fn piece_at(pieces: &[Piece], s: f64) -> &Piece {
    pieces
        .iter()
        .rev()
        .find(|p| s >= p.start_m)
        .unwrap_or(&pieces[0])
}

/// θ(s), exact.
fn theta(pieces: &[Piece], s: f64) -> f64 {
    let p = piece_at(pieces, s);
    let u = s - p.start_m;
    p.theta0 + u * (p.k0 + 0.5 * p.k_slope * u)
}

/// κ(s), exact.
fn kappa(pieces: &[Piece], s: f64) -> f64 {
    let p = piece_at(pieces, s);
    p.k0 + p.k_slope * (s - p.start_m)
}

const SPEED_MPS: f64 = 8.0;

fn constant_speed(length_m: f64) -> Driving {
    Driving::Trace(SpeedTrace::Distance {
        s_m: vec![0.0, length_m],
        speed_mps: vec![SPEED_MPS, SPEED_MPS],
    })
}

/// Inside every clothoid, away from its ends by the half wheelbase and a
/// step, P_K at constant speed is J_Y v³ κ dκ/ds at the segment's middle, to
/// 1e-9 relative; it is not zero, it has the sign of κ κ' (positive where
/// |κ| grows, negative where it falls, for left and right curves alike), and
/// the state breakdown (ω = v κ, ε = v dκ/dt = v² κ') gives the same.
#[test]
fn constant_speed_clothoid_yaw_power_is_jy_v3_kappa_dkappa() {
    let els = elements();
    let pcs = pieces(&els);
    let route = Route::from_elements("clothoids", els);
    let settings = Settings::default();
    let length_m = route.length_m().unwrap();
    assert_eq!(length_m, 155.0);
    let eval = evaluate_route(&route, &settings, &constant_speed(length_m), true).unwrap();
    let tr = eval.trace.unwrap();
    let n = tr.len() - 1;
    assert_eq!(n, 1550);
    let ds = length_m / n as f64;
    let (j_y, half_w) = (
        settings.vehicle.yaw_inertia_kgm2,
        0.5 * settings.vehicle.wheelbase_m,
    );
    assert!(j_y > 0.0 && half_w > 0.0);
    let v = SPEED_MPS;

    let (mut checked, mut rising, mut falling, mut right_hand) = (0, 0, 0, 0);
    let (mut largest, mut worst) = (0.0f64, 0.0f64);
    for i in 0..n {
        assert_eq!(tr.speed_mps[i], v);
        // constant speed: no translational part, so P_K is the yaw part
        assert_eq!(tr.accel_mps2[i], 0.0);
        let (s0, s1) = (tr.s_m[i], tr.s_m[i + 1]);
        let p = piece_at(&pcs, 0.5 * (s0 + s1));
        // the windows of both samples, and the samples the heading is
        // interpolated between, inside this clothoid
        let margin = half_w + 1.5 * ds;
        if !(p.clothoid && s0 - margin >= p.start_m && s1 + margin <= p.start_m + p.length_m) {
            continue;
        }
        let k_mid = kappa(&pcs, 0.5 * (s0 + s1));
        let want = j_y * v.powi(3) * k_mid * p.k_slope;
        let yaw = tr.power_kinetic_w[i];
        assert!(
            (yaw - want).abs() <= 1e-9 * want.abs(),
            "s = {s0} m: yaw power {yaw} W, J_Y v³ κ κ' = {want} W"
        );
        // not zero, and signed as κ κ'
        assert!(want.abs() > 0.1, "s = {s0} m: {want} W");
        assert_eq!(yaw.signum(), (k_mid * p.k_slope).signum());

        // the state breakdown of the same motion
        let state = VehicleState {
            speed_mps: v,
            accel_mps2: 0.0,
            curvature_per_m: k_mid,
            curvature_rate_per_m_s: v * p.k_slope,
            grade: 0.0,
            headwind_mps: 0.0,
        };
        let b = power_breakdown(&settings.vehicle, &settings.loss_map, &state).unwrap();
        assert!(
            (b.power_kinetic_w - want).abs() <= 1e-12 * want.abs(),
            "s = {s0} m: breakdown {} W, closed form {want} W",
            b.power_kinetic_w
        );

        worst = worst.max((yaw - want).abs() / want.abs());
        checked += 1;
        largest = largest.max(yaw.abs());
        if k_mid * p.k_slope > 0.0 {
            rising += 1;
        } else {
            falling += 1;
        }
        if k_mid < 0.0 {
            right_hand += 1;
        }
    }
    println!("{checked} segments, worst relative error {worst:.1e}");
    // the three clothoids, each less the windows at its ends
    assert!(checked > 800, "{checked} segments checked");
    assert!(rising > 0 && falling > 0 && right_hand > 0);
    // out of the R = 20 m arc over 30 m: J_Y v³ (1/20) (1/20/30) = 76.8 W at
    // its start, less the window's margin
    assert!(largest > 72.0 && largest < 76.8, "{largest}");
}

/// Everywhere on the route (clothoids, arcs, lines, windows across the
/// joints, windows clipped at the route's ends), P_K at constant speed is
/// the discrete yaw energy rate J_Y v³ (f[i+1]² − f[i]²) / (2 ds) with
/// f = Δθ / (hi − lo) over the window [s − w/2, s + w/2] ∩ [0, L], θ the
/// exact heading interpolated linearly between the samples. On a line
/// before a clothoid, where the curvature under the vehicle is still zero,
/// the window already sees the curve: the yaw power there is not zero.
#[test]
fn constant_speed_yaw_power_follows_the_wheelbase_window() {
    let els = elements();
    let pcs = pieces(&els);
    let route = Route::from_elements("clothoids", els);
    let settings = Settings::default();
    let length_m = route.length_m().unwrap();
    let tr = evaluate_route(&route, &settings, &constant_speed(length_m), true)
        .unwrap()
        .trace
        .unwrap();
    let n = tr.len() - 1;
    let ds = length_m / n as f64;
    let (j_y, half_w) = (
        settings.vehicle.yaw_inertia_kgm2,
        0.5 * settings.vehicle.wheelbase_m,
    );
    let v = SPEED_MPS;
    let grid_theta = |x: f64| {
        let x = x.clamp(0.0, length_m);
        let k = ((x / ds).floor() as usize).min(n - 1);
        let t = x / ds - k as f64;
        let (a, b) = (k as f64 * ds, (k + 1) as f64 * ds);
        (1.0 - t) * theta(&pcs, a) + t * theta(&pcs, b.min(length_m))
    };
    let factor = |s: f64| {
        let (lo, hi) = ((s - half_w).max(0.0), (s + half_w).min(length_m));
        (grid_theta(hi) - grid_theta(lo)) / (hi - lo)
    };
    let want: Vec<f64> = (0..n)
        .map(|i| {
            let (f0, f1) = (factor(i as f64 * ds), factor((i + 1) as f64 * ds));
            0.5 * j_y * v.powi(3) * (f1 * f1 - f0 * f0) / ds
        })
        .collect();
    let scale = want.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    assert!(scale > 50.0, "{scale}");
    let mut worst = 0.0f64;
    for (i, &want) in want.iter().enumerate() {
        let yaw = tr.power_kinetic_w[i];
        worst = worst.max((yaw - want).abs() / scale);
        assert!(
            (yaw - want).abs() <= 1e-9 * scale,
            "s = {} m: yaw power {yaw} W, window model {want} W",
            tr.s_m[i]
        );
    }
    println!("worst error {worst:.1e} of the largest yaw power {scale:.3} W");
    // the last line segments before the first clothoid (at 20 m): κ = 0
    // under the vehicle, yet its front axle is on the clothoid
    let before: Vec<usize> = (0..n)
        .filter(|&i| tr.s_m[i + 1] < 20.0 && tr.s_m[i] > 20.0 - half_w)
        .collect();
    assert!(before.len() > 5);
    for &i in &before {
        assert_eq!(tr.curvature_per_m[i], 0.0);
        assert_eq!(tr.curvature_per_m[i + 1], 0.0);
        assert!(
            tr.power_kinetic_w[i] > 0.0,
            "s = {} m: {}",
            tr.s_m[i],
            tr.power_kinetic_w[i]
        );
    }
    // and on the first samples of the line, the window is clipped at s = 0
    // and sees nothing but the line
    for i in 0..10 {
        assert_eq!(tr.power_kinetic_w[i], 0.0, "s = {} m", tr.s_m[i]);
    }
}

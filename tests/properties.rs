//! Property tests: whatever the route, evaluation either returns a finite
//! result that meets every limit, or returns an error. It never panics.

use proptest::prelude::*;
use prt_core::{
    Direction, Driving, Element, ElementKind, Limits, Route, Settings, evaluate_route, minimum_time,
};

/// Any f64, weighted toward the awkward ones.
fn nasty() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.5f64..500.0,
        1 => -100.0f64..0.0,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(1e-12),
        1 => Just(1e12),
    ]
}

fn direction() -> impl Strategy<Value = Direction> {
    prop_oneof![Just(Direction::Left), Just(Direction::Right)]
}

fn element() -> impl Strategy<Value = Element> {
    let kind = prop_oneof![
        Just(ElementKind::Line),
        (nasty(), direction()).prop_map(|(radius_m, direction)| ElementKind::Arc {
            radius_m,
            direction
        }),
        (
            proptest::option::of(nasty()),
            proptest::option::of(nasty()),
            direction()
        )
            .prop_map(|(a, b, direction)| {
                ElementKind::Clothoid {
                    start_radius_m: a,
                    end_radius_m: b,
                    direction,
                }
            }),
    ];
    (
        kind,
        nasty(),
        prop_oneof![3 => -60.0f64..60.0, 1 => nasty()],
    )
        .prop_map(|(kind, length_m, grade_permille)| Element {
            kind,
            length_m,
            grade_permille,
        })
}

fn waypoint() -> impl Strategy<Value = [f64; 3]> {
    (
        prop_oneof![9 => -300.0f64..300.0, 1 => nasty()],
        prop_oneof![9 => -300.0f64..300.0, 1 => nasty()],
        -5.0f64..5.0,
    )
        .prop_map(|(x, y, z)| [x, y, z])
}

fn limits() -> impl Strategy<Value = Limits> {
    let pos = || prop_oneof![8 => 0.2f64..15.0, 1 => nasty()];
    (pos(), pos(), pos(), pos()).prop_map(|(a, b, c, d)| Limits {
        max_speed_mps: a,
        max_lateral_accel_mps2: b,
        max_accel_mps2: c,
        max_decel_mps2: d,
    })
}

fn check(route: &Route, settings: &Settings) -> Result<(), TestCaseError> {
    let Ok(eval) = evaluate_route(route, settings, &Driving::MinimumTime, false) else {
        return Ok(());
    };
    let s = eval.summary;
    let l = settings.limits;
    for (name, x) in [
        ("time_s", s.time_s),
        ("energy_net_j", s.energy_net_j),
        ("energy_motoring_j", s.energy_motoring_j),
        ("peak_power_w", s.peak_power_w),
        ("mean_power_w", s.mean_power_w),
    ] {
        prop_assert!(x.is_finite(), "{name} = {x}");
    }
    prop_assert!(s.time_s > 0.0);
    prop_assert!(s.max_speed_mps <= l.max_speed_mps * (1.0 + 1e-12));
    prop_assert!(s.max_lateral_accel_mps2 <= l.max_lateral_accel_mps2 * (1.0 + 1e-9));
    prop_assert!(s.max_accel_mps2 <= l.max_accel_mps2 * (1.0 + 1e-9));
    prop_assert!(s.max_decel_mps2 <= l.max_decel_mps2 * (1.0 + 1e-9));
    prop_assert!(s.energy_braking_j <= 0.0);
    // the profile itself: standstill at both ends
    let track = route.sample_without_positions(settings.step_m).unwrap();
    let p = minimum_time(&track, &l).unwrap();
    prop_assert_eq!(p.speed_mps[0], 0.0);
    prop_assert_eq!(*p.speed_mps.last().unwrap(), 0.0);
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn element_routes_never_panic(elements in proptest::collection::vec(element(), 0..6), lim in limits(), step in prop_oneof![4 => 0.05f64..2.0, 1 => nasty()]) {
        // cap the sampled length so a case stays quick: 1e12 m routes are refused by the segment bound anyway
        let route = Route::from_elements("p", elements);
        let settings = Settings { limits: lim, step_m: step, ..Settings::default() };
        check(&route, &settings)?;
    }

    #[test]
    fn waypoint_routes_never_panic(points in proptest::collection::vec(waypoint(), 0..12), step in 0.05f64..2.0) {
        let route = Route::from_waypoints("w", points);
        check(&route, &Settings { step_m: step, ..Settings::default() })?;
    }
}

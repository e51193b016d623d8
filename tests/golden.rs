//! Golden cases: `tests/golden/<case>/input.json` evaluated now must give
//! `expected.json` to 1e-9 relative in every figure.
//!
//! `expected.json` of `synth-300` comes from the straightforward
//! implementation (adaptive quadrature for the spline arc length, positions
//! at every sample, binary searches in the loss map), so this test holds the
//! optimised core to it within 1e-9. `expected.json` of `dense` (waypoints
//! 0.1–2 m apart, as GIS and CAD exports give them) is the output of the
//! build before the dense-waypoint setup was reworked (commit 3f18e00).
//! Regenerate only on purpose, with `PRT_BLESS=1 cargo test --test golden`,
//! and say why in the commit.

use std::path::Path;

use prt_core::batch::evaluate_all;
use prt_core::network::Input;

const TOLERANCE: f64 = 1e-9;

fn check(case: &str) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/golden")
        .join(case);
    let input = Input::from_path(dir.join("input.json"), None).unwrap();
    let outcomes = evaluate_all(&input.routes, &input.settings, false);
    let got: Vec<serde_json::Value> = outcomes
        .iter()
        .map(|o| match &o.result {
            Ok(e) => serde_json::to_value(&e.summary).unwrap(),
            Err(err) => serde_json::json!({"route_id": o.route_id, "error": err.to_string()}),
        })
        .collect();
    let expected_path = dir.join("expected.json");
    if std::env::var_os("PRT_BLESS").is_some() {
        std::fs::write(
            &expected_path,
            serde_json::to_string_pretty(&got).unwrap() + "\n",
        )
        .unwrap();
        return;
    }
    let expected: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(&expected_path).unwrap()).unwrap();
    assert_eq!(got.len(), expected.len());
    let mut worst = (0.0f64, String::new());
    for (g, e) in got.iter().zip(&expected) {
        let id = e["route_id"].as_str().unwrap();
        assert_eq!(g["route_id"], e["route_id"]);
        assert_eq!(g.get("error"), e.get("error"), "{id}");
        for (key, want) in e.as_object().unwrap() {
            let Some(want) = want.as_f64() else { continue };
            let have = g[key].as_f64().unwrap_or(f64::NAN);
            let rel = if want == 0.0 {
                have.abs()
            } else {
                ((have - want) / want).abs()
            };
            // energy_kinetic_j nets to ~0 between stops, and energy_grade_j (m g Δz)
            // on a route that ends at its start's height: where they are rounding
            // noise, compare them against the motoring energy instead
            let motoring = e["energy_motoring_j"].as_f64().unwrap();
            let rel = match key.as_str() {
                "energy_kinetic_j" => (have - want).abs() / motoring,
                "energy_grade_j" => (have - want).abs() / want.abs().max(motoring),
                _ => rel,
            };
            assert!(
                rel <= TOLERANCE,
                "{case}/{id}: {key} = {have}, expected {want} (relative {rel:e})"
            );
            if rel > worst.0 {
                worst = (rel, format!("{id}.{key}"));
            }
        }
    }
    println!(
        "{case}: worst relative difference {:e} at {}",
        worst.0, worst.1
    );
}

#[test]
fn synth_300_is_unchanged() {
    check("synth-300");
}

#[test]
fn shipped_examples_are_unchanged() {
    check("examples");
}

#[test]
fn dense_waypoints_are_unchanged() {
    check("dense");
}

//! The vehicle: mass, rotating masses, yaw inertia, aerodynamics.

use serde::{Deserialize, Serialize};

use crate::error::{ErrorKind, Result};

/// Standard gravity, m/s².
pub const GRAVITY_MPS2: f64 = 9.80665;

const ECO_MOBILITY_JSON: &str = include_str!("../../../data/vehicles/eco-mobility.json");

/// Names accepted by [`Vehicle::preset`].
pub const VEHICLE_PRESETS: &str = "eco-mobility";

/// The parameters of eq. (1)–(8) that belong to the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vehicle {
    /// m_p: the vehicle with its passengers (the paper: 1332 kg with four).
    pub mass_kg: f64,
    /// k_W: 1 + (equivalent mass of the rotating parts) / m_p (the paper: 1.062).
    pub rotating_mass_factor: f64,
    /// J_Y: moment of inertia about the vertical axis.
    pub yaw_inertia_kgm2: f64,
    /// Axle spacing; the yaw rate is the heading change across it.
    pub wheelbase_m: f64,
    /// S_0 in eq. (3).
    pub frontal_area_m2: f64,
    /// c_x in eq. (3).
    pub drag_coefficient: f64,
    /// ρ in eq. (3).
    pub air_density_kgpm3: f64,
}

/// A partial vehicle: the fields given override a preset's.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehiclePatch {
    pub mass_kg: Option<f64>,
    pub rotating_mass_factor: Option<f64>,
    pub yaw_inertia_kgm2: Option<f64>,
    pub wheelbase_m: Option<f64>,
    pub frontal_area_m2: Option<f64>,
    pub drag_coefficient: Option<f64>,
    pub air_density_kgpm3: Option<f64>,
}

#[derive(Deserialize)]
struct PresetFile {
    #[allow(dead_code)]
    name: String,
    #[allow(dead_code)]
    description: String,
    #[serde(flatten)]
    vehicle: Vehicle,
}

impl Vehicle {
    /// A shipped preset by name (see `data/vehicles/`).
    pub fn preset(name: &str) -> Result<Vehicle> {
        match name {
            "eco-mobility" => {
                // a unit test reads the shipped file; were it broken, this
                // would be its error, not a panic
                let file: PresetFile = serde_json::from_str(ECO_MOBILITY_JSON).map_err(|e| {
                    ErrorKind::InvalidJson {
                        source_name: "the eco-mobility vehicle preset".to_owned(),
                        // the position is in the message
                        line: 0,
                        column: 0,
                        message: e.to_string(),
                    }
                })?;
                Ok(file.vehicle)
            }
            _ => Err(ErrorKind::UnknownPreset {
                kind: "vehicle",
                name: name.to_owned(),
                known: VEHICLE_PRESETS,
            }
            .into()),
        }
    }

    /// The paper's vehicle (the "eco-mobility" preset).
    #[allow(clippy::expect_used)]
    pub fn eco_mobility() -> Vehicle {
        // cannot fail: the preset's name is its own, and its JSON, fixed at
        // build time by include_str!, is read by the unit tests
        Vehicle::preset("eco-mobility").expect("the shipped vehicle preset is valid")
    }

    /// This vehicle with the given fields replaced, validated.
    pub fn patched(&self, patch: &VehiclePatch) -> Result<Vehicle> {
        let v = Vehicle {
            mass_kg: patch.mass_kg.unwrap_or(self.mass_kg),
            rotating_mass_factor: patch
                .rotating_mass_factor
                .unwrap_or(self.rotating_mass_factor),
            yaw_inertia_kgm2: patch.yaw_inertia_kgm2.unwrap_or(self.yaw_inertia_kgm2),
            wheelbase_m: patch.wheelbase_m.unwrap_or(self.wheelbase_m),
            frontal_area_m2: patch.frontal_area_m2.unwrap_or(self.frontal_area_m2),
            drag_coefficient: patch.drag_coefficient.unwrap_or(self.drag_coefficient),
            air_density_kgpm3: patch.air_density_kgpm3.unwrap_or(self.air_density_kgpm3),
        };
        v.validate()?;
        Ok(v)
    }

    /// Checks every field's range; the message names the field and the value.
    pub fn validate(&self) -> Result<()> {
        let checks: [(&'static str, f64, f64, &'static str); 7] = [
            (
                "mass_kg",
                self.mass_kg,
                f64::MIN_POSITIVE,
                "must be finite and positive",
            ),
            (
                "rotating_mass_factor",
                self.rotating_mass_factor,
                1.0,
                "must be finite and at least 1",
            ),
            (
                "yaw_inertia_kgm2",
                self.yaw_inertia_kgm2,
                0.0,
                "must be finite and not negative",
            ),
            (
                "wheelbase_m",
                self.wheelbase_m,
                f64::MIN_POSITIVE,
                "must be finite and positive",
            ),
            (
                "frontal_area_m2",
                self.frontal_area_m2,
                0.0,
                "must be finite and not negative",
            ),
            (
                "drag_coefficient",
                self.drag_coefficient,
                0.0,
                "must be finite and not negative",
            ),
            (
                "air_density_kgpm3",
                self.air_density_kgpm3,
                0.0,
                "must be finite and not negative",
            ),
        ];
        for (field, value, min, reason) in checks {
            if !value.is_finite() || value < min {
                return Err(ErrorKind::InvalidVehicle {
                    field,
                    value,
                    reason,
                }
                .into());
            }
        }
        Ok(())
    }

    /// m_p · k_W: the mass that the traction force accelerates, eq. (1).
    pub fn effective_mass_kg(&self) -> f64 {
        self.mass_kg * self.rotating_mass_factor
    }

    /// ρ · S_0 · c_x: W_V = this · v², eq. (3), in N/(m/s)² = kg/m.
    pub fn drag_factor_kgpm(&self) -> f64 {
        self.air_density_kgpm3 * self.frontal_area_m2 * self.drag_coefficient
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn preset_matches_the_paper() {
        let v = Vehicle::eco_mobility();
        assert_eq!(v.mass_kg, 1332.0);
        // k_W = 1 + 82/1332 printed as 1.062
        assert_relative_eq!(v.rotating_mass_factor, 1.0 + 82.0 / 1332.0, epsilon = 5e-4);
        assert_eq!(v.frontal_area_m2, 2.70);
        assert_eq!(v.drag_coefficient, 0.37);
        assert_eq!(v.air_density_kgpm3, 1.226);
        // a 3.7 m x 1.6 m box of 1332 kg
        assert_relative_eq!(
            v.yaw_inertia_kgm2,
            1332.0 * (3.7f64.powi(2) + 1.6f64.powi(2)) / 12.0,
            epsilon = 5.0
        );
        v.validate().unwrap();
    }

    #[test]
    fn patch_overrides_only_given_fields() {
        let base = Vehicle::eco_mobility();
        let v = base
            .patched(&VehiclePatch {
                mass_kg: Some(1000.0),
                ..Default::default()
            })
            .unwrap();
        assert_eq!(v.mass_kg, 1000.0);
        assert_eq!(v.drag_coefficient, base.drag_coefficient);
    }

    #[test]
    fn bad_fields_are_named() {
        let base = Vehicle::eco_mobility();
        let err = base
            .patched(&VehiclePatch {
                rotating_mass_factor: Some(0.9),
                ..Default::default()
            })
            .unwrap_err();
        assert_eq!(
            err.to_string(),
            "vehicle: rotating_mass_factor = 0.9 must be finite and at least 1"
        );
        let err = base
            .patched(&VehiclePatch {
                mass_kg: Some(f64::NAN),
                ..Default::default()
            })
            .unwrap_err();
        assert!(err.to_string().contains("mass_kg = NaN"), "{err}");
        let err = Vehicle::preset("tesla").unwrap_err();
        assert_eq!(
            err.to_string(),
            "unknown vehicle preset \"tesla\"; known: eco-mobility"
        );
    }
}

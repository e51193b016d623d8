//! The `"sizing"` input object: the drive, the supply, the supercapacitor
//! and the fleet, each field with a default, and their checks.
//!
//! ```json
//! "sizing": {
//!   "drive":  {"efficiency": 0.90, "regen_efficiency": 0.85, "thermal_time_constant_s": 60, "margin": 1.0},
//!   "supply": {"max_power_w": 8000, "efficiency": 0.90},
//!   "supercapacitor": {"max_voltage_v": 400, "min_voltage_v": 200, "esr_ohm": 0.05,
//!                      "converter_efficiency": 0.95, "capacitance_f": null},
//!   "fleet":  {"headway_s": 30, "departures": null}
//! }
//! ```
//!
//! Every object and every field may be left out: a field given alone
//! overrides only itself (serde's container `default` fills the rest from
//! [`Default`]). `"supercapacitor": null` is a drive without one; left out,
//! it is the default supercapacitor. Unknown keys are errors, as everywhere
//! in the input.

use serde::{Deserialize, Serialize};

use crate::error::{ErrorKind, Result};

/// The whole `"sizing"` object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SizingSpec {
    pub drive: DriveSpec,
    pub supply: SupplySpec,
    /// None: no supercapacitor (`"supercapacitor": null`).
    pub supercapacitor: Option<SupercapSpec>,
    pub fleet: FleetSpec,
}

impl Default for SizingSpec {
    fn default() -> Self {
        SizingSpec {
            drive: DriveSpec::default(),
            supply: SupplySpec::default(),
            supercapacitor: Some(SupercapSpec::default()),
            fleet: FleetSpec::default(),
        }
    }
}

/// The electric drive between the DC link and the wheels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DriveSpec {
    /// DC link to wheels while motoring: P_dc = P_T / efficiency.
    pub efficiency: f64,
    /// Wheels to DC link while braking: P_dc = P_T × regen_efficiency.
    pub regen_efficiency: f64,
    /// The window of the moving RMS force, s: about the motor's thermal time constant.
    pub thermal_time_constant_s: f64,
    /// The suggested rating is this times the peaks.
    pub margin: f64,
}

impl Default for DriveSpec {
    fn default() -> Self {
        DriveSpec {
            efficiency: 0.90,
            regen_efficiency: 0.85,
            thermal_time_constant_s: 60.0,
            margin: 1.0,
        }
    }
}

/// The contactless (ICET) supply of one pod.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SupplySpec {
    /// The most the supply draws from the substation, W.
    pub max_power_w: f64,
    /// Substation to DC link.
    pub efficiency: f64,
}

impl Default for SupplySpec {
    fn default() -> Self {
        SupplySpec {
            max_power_w: 8000.0,
            efficiency: 0.90,
        }
    }
}

impl SupplySpec {
    /// S: the most the supply gives the DC link, W.
    pub fn dc_link_power_w(&self) -> f64 {
        self.max_power_w * self.efficiency
    }
}

/// The supercapacitor on the DC link, behind a bidirectional converter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SupercapSpec {
    /// Full, V.
    pub max_voltage_v: f64,
    /// The lowest it is discharged to, V.
    pub min_voltage_v: f64,
    pub esr_ohm: f64,
    /// Both ways through the converter.
    pub converter_efficiency: f64,
    /// A given capacitance, F: then the smallest supply it needs is found
    /// (the inverse), and a supply it cannot cover is the route's error.
    pub capacitance_f: Option<f64>,
}

impl Default for SupercapSpec {
    fn default() -> Self {
        SupercapSpec {
            max_voltage_v: 400.0,
            min_voltage_v: 200.0,
            esr_ohm: 0.05,
            converter_efficiency: 0.95,
            capacitance_f: None,
        }
    }
}

impl SupercapSpec {
    /// ½ (V_max² − V_min²): the usable energy per farad, J/F.
    pub fn usable_j_per_f(&self) -> f64 {
        0.5 * (self.max_voltage_v * self.max_voltage_v - self.min_voltage_v * self.min_voltage_v)
    }

    /// The usable energy of the given capacitance, J.
    pub fn capacity_j(&self) -> Option<f64> {
        self.capacitance_f.map(|c| c * self.usable_j_per_f())
    }
}

/// How pods are dispatched on the batch's routes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FleetSpec {
    /// Route k departs at k × headway_s (when no departures are given).
    pub headway_s: f64,
    /// Explicit departures instead: each names a route by id.
    pub departures: Option<Vec<Departure>>,
}

impl Default for FleetSpec {
    fn default() -> Self {
        FleetSpec {
            headway_s: 30.0,
            departures: None,
        }
    }
}

/// One pod leaving on a route.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Departure {
    pub route: String,
    pub t_s: f64,
}

/// What a field's value must be.
const EFFICIENCY: &str = "must be in (0, 1]";
const POSITIVE: &str = "must be finite and positive";
const NON_NEGATIVE: &str = "must be finite and not negative";

fn check(field: &'static str, value: f64, ok: bool, reason: &'static str) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(ErrorKind::InvalidSizing {
            field,
            value,
            reason,
        }
        .into())
    }
}

fn efficiency(field: &'static str, value: f64) -> Result<()> {
    check(field, value, value > 0.0 && value <= 1.0, EFFICIENCY)
}

fn positive(field: &'static str, value: f64) -> Result<()> {
    check(field, value, value.is_finite() && value > 0.0, POSITIVE)
}

fn non_negative(field: &'static str, value: f64) -> Result<()> {
    check(
        field,
        value,
        value.is_finite() && value >= 0.0,
        NON_NEGATIVE,
    )
}

impl SizingSpec {
    /// Checks every field; the error names the field (`supply.efficiency`)
    /// and its value. Departures naming routes not in the batch are found
    /// later, when the batch is known.
    pub fn validate(&self) -> Result<()> {
        let d = &self.drive;
        efficiency("drive.efficiency", d.efficiency)?;
        efficiency("drive.regen_efficiency", d.regen_efficiency)?;
        positive("drive.thermal_time_constant_s", d.thermal_time_constant_s)?;
        positive("drive.margin", d.margin)?;
        non_negative("supply.max_power_w", self.supply.max_power_w)?;
        efficiency("supply.efficiency", self.supply.efficiency)?;
        if let Some(sc) = &self.supercapacitor {
            // the current at the lowest voltage divides by it
            positive("supercapacitor.min_voltage_v", sc.min_voltage_v)?;
            positive("supercapacitor.max_voltage_v", sc.max_voltage_v)?;
            if !(sc.min_voltage_v < sc.max_voltage_v) {
                return Err(ErrorKind::SizingVoltages {
                    min_voltage_v: sc.min_voltage_v,
                    max_voltage_v: sc.max_voltage_v,
                }
                .into());
            }
            non_negative("supercapacitor.esr_ohm", sc.esr_ohm)?;
            efficiency(
                "supercapacitor.converter_efficiency",
                sc.converter_efficiency,
            )?;
            if let Some(c) = sc.capacitance_f {
                non_negative("supercapacitor.capacitance_f", c)?;
            }
        }
        non_negative("fleet.headway_s", self.fleet.headway_s)?;
        for (index, dep) in self.fleet.departures.iter().flatten().enumerate() {
            if !dep.t_s.is_finite() {
                return Err(ErrorKind::InvalidDeparture {
                    index,
                    route: dep.route.clone(),
                    value: dep.t_s,
                }
                .into());
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(json: &str) -> SizingSpec {
        serde_json::from_str(json).unwrap()
    }

    /// A field given alone overrides only itself; null is no supercapacitor.
    #[test]
    fn a_field_given_alone_overrides_only_itself() {
        assert_eq!(read("{}"), SizingSpec::default());
        let s = read(r#"{"supply": {"efficiency": 0.8}, "supercapacitor": {"capacitance_f": 12}}"#);
        assert_eq!(s.supply.max_power_w, 8000.0);
        assert_eq!(s.supply.efficiency, 0.8);
        let sc = s.supercapacitor.unwrap();
        assert_eq!(
            (sc.capacitance_f, sc.max_voltage_v, sc.esr_ohm),
            (Some(12.0), 400.0, 0.05)
        );
        assert_eq!(s.drive, DriveSpec::default());
        assert_eq!(read(r#"{"supercapacitor": null}"#).supercapacitor, None);
        let s = read(r#"{"fleet": {"departures": [{"route": "a", "t_s": 4}]}}"#);
        assert_eq!(s.fleet.headway_s, 30.0);
        assert_eq!(s.fleet.departures.unwrap()[0].t_s, 4.0);
        let err = serde_json::from_str::<SizingSpec>(r#"{"drive": {"efficency": 1}}"#).unwrap_err();
        assert!(
            err.to_string().contains("unknown field `efficency`"),
            "{err}"
        );
    }

    /// The input's top-level "sizing" reaches the route source; eval's keys are untouched.
    #[test]
    fn the_input_carries_its_sizing() {
        use crate::input::{InputSpec, RouteSource};
        let text = r#"{"step_m": 0.5, "sizing": {"supply": {"max_power_w": 6000}},
                       "routes": [{"id": "a", "elements": [{"type": "line", "length_m": 20}]}]}"#;
        let spec: InputSpec = serde_json::from_str(text).unwrap();
        let source = RouteSource::from_spec(spec, "t.json", std::path::Path::new(".")).unwrap();
        assert_eq!(source.settings.step_m, 0.5);
        let sizing = source.sizing.unwrap();
        assert_eq!(sizing.supply.max_power_w, 6000.0);
        assert_eq!(sizing.supply.efficiency, 0.9);
        let none: InputSpec = serde_json::from_str(r#"{"routes": []}"#).unwrap();
        assert_eq!(none.sizing, None);
        let typo = serde_json::from_str::<InputSpec>(r#"{"sizing": {"suply": {}}, "routes": []}"#);
        assert!(
            typo.unwrap_err()
                .to_string()
                .contains("unknown field `suply`")
        );
    }

    #[test]
    fn bad_values_are_named_with_their_field() {
        let err = |json: &str| read(json).validate().unwrap_err();
        let e = err(r#"{"drive": {"efficiency": 1.2}}"#);
        assert_eq!(
            e.to_string(),
            "sizing: drive.efficiency = 1.2 must be in (0, 1]"
        );
        assert_eq!(
            (e.field(), e.value()),
            (Some("drive.efficiency"), Some(1.2))
        );
        assert_eq!(
            err(r#"{"supply": {"efficiency": 0}}"#).to_string(),
            "sizing: supply.efficiency = 0 must be in (0, 1]"
        );
        assert_eq!(
            err(r#"{"supercapacitor": {"converter_efficiency": -0.5}}"#).field(),
            Some("supercapacitor.converter_efficiency")
        );
        let e = err(r#"{"supercapacitor": {"min_voltage_v": 400}}"#);
        assert_eq!(
            e.to_string(),
            "sizing: supercapacitor.min_voltage_v = 400 must be below max_voltage_v = 400"
        );
        assert_eq!(
            (e.field(), e.value()),
            (Some("supercapacitor.min_voltage_v"), Some(400.0))
        );
        assert_eq!(
            err(r#"{"supply": {"max_power_w": -1}}"#).to_string(),
            "sizing: supply.max_power_w = -1 must be finite and not negative"
        );
        assert_eq!(
            err(r#"{"supercapacitor": {"capacitance_f": -3}}"#).to_string(),
            "sizing: supercapacitor.capacitance_f = -3 must be finite and not negative"
        );
        assert_eq!(
            err(r#"{"supercapacitor": {"esr_ohm": -0.1}}"#).to_string(),
            "sizing: supercapacitor.esr_ohm = -0.1 must be finite and not negative"
        );
        // without a supercapacitor its fields are not read
        read(r#"{"supercapacitor": null}"#).validate().unwrap();
        SizingSpec::default().validate().unwrap();
    }
}

//! Evaluating routes under one set of settings.

use crate::error::Result;
use crate::geometry::Route;
use crate::loss_map::LossMap;
use crate::power::{self, Evaluation};
use crate::profile::{self, Limits, SpeedTrace};
use crate::vehicle::Vehicle;

/// Default sampling step along the track, m.
pub const DEFAULT_STEP_M: f64 = 0.1;

/// Everything but the route: vehicle, loss map, limits, wind, step.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub vehicle: Vehicle,
    pub loss_map: LossMap,
    pub limits: Limits,
    /// Head wind (positive against the direction of travel), m/s.
    pub headwind_mps: f64,
    pub step_m: f64,
}

impl Default for Settings {
    /// The paper's vehicle and map, default limits, no wind, 0.1 m step.
    fn default() -> Self {
        Settings {
            vehicle: Vehicle::eco_mobility(),
            loss_map: LossMap::eco_mobility(),
            limits: Limits::default(),
            headwind_mps: 0.0,
            step_m: DEFAULT_STEP_M,
        }
    }
}

/// How the route is driven.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Driving {
    /// The minimum-time ("strenuous") profile under the limits.
    #[default]
    MinimumTime,
    /// A given speed trace.
    Trace(SpeedTrace),
}

/// Samples the route, drives it and returns its summary (and trace if asked).
pub fn evaluate_route(route: &Route, settings: &Settings, driving: &Driving, with_trace: bool) -> Result<Evaluation> {
    settings.limits.validate()?;
    let track = route.sample(settings.step_m)?;
    let profile = match driving {
        Driving::MinimumTime => profile::minimum_time(&track, &settings.limits)?,
        Driving::Trace(trace) => profile::from_trace(&track, trace)?,
    };
    power::evaluate(&track, &profile, &settings.vehicle, &settings.loss_map, settings.headwind_mps, with_trace)
}

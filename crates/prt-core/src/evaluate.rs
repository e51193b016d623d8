//! Evaluating one route under one set of settings.

use crate::comfort;
use crate::drive_loop;
use crate::driving::{Against, BatchDriving, DrivingReport, DrivingSpec, Mode};
use crate::error::{ErrorKind, Result};
use crate::geometry::{Route, Spacing};
use crate::loss_map::LossMap;
use crate::memory::{self, MemoryBudget};
use crate::power::{self, Evaluation, TraceColumn};
use crate::profile::{self, Limits, Profile};

pub use crate::driving::Driving;
use crate::vehicle::Vehicle;

/// Default sampling step along the track, m.
pub const DEFAULT_STEP_M: f64 = 0.1;

/// Everything but the route: vehicle, loss map, limits, wind, step, driving.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    pub vehicle: Vehicle,
    pub loss_map: LossMap,
    pub limits: Limits,
    /// Head wind (positive against the direction of travel), m/s.
    pub headwind_mps: f64,
    pub step_m: f64,
    /// How the routes are driven, unless a route says otherwise (see [`crate::driving`]).
    pub driving: BatchDriving,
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
            driving: BatchDriving::default(),
        }
    }
}

/// Values that replace those of a [`Settings`], each where given: what a
/// command line or a Python call sets on top of a file or the defaults.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SettingsOverrides {
    pub vehicle: Option<Vehicle>,
    pub loss_map: Option<LossMap>,
    pub limits: Option<Limits>,
    pub headwind_mps: Option<f64>,
    pub step_m: Option<f64>,
    /// A mode for every route, with the file's parameters for it where the
    /// file's mode is the same, else its defaults (`--driving`).
    pub driving_mode: Option<Mode>,
    /// A mode and its parameters for every route (Python's `driving=`);
    /// given beside `driving_mode`, this one counts.
    pub driving: Option<DrivingSpec>,
}

impl Settings {
    /// Checks what applies to every route: step, head wind, limits, vehicle.
    /// A batch checks this once, so a bad setting is one error, not one per route.
    pub fn validate(&self) -> Result<()> {
        if !(self.step_m.is_finite() && self.step_m > 0.0) {
            return Err(ErrorKind::InvalidSettingsStep { value: self.step_m }.into());
        }
        power::check_headwind(self.headwind_mps)?;
        self.limits.validate()?;
        self.driving.spec.validate()?;
        self.vehicle.validate()
    }

    /// These settings with the overrides put in, then [validated](Settings::validate):
    /// an override is checked as the value it replaces would be.
    pub fn with_overrides(mut self, overrides: SettingsOverrides) -> Result<Settings> {
        let SettingsOverrides {
            vehicle,
            loss_map,
            limits,
            headwind_mps,
            step_m,
            driving_mode,
            driving,
        } = overrides;
        if let Some(vehicle) = vehicle {
            self.vehicle = vehicle;
        }
        if let Some(loss_map) = loss_map {
            self.loss_map = loss_map;
        }
        if let Some(limits) = limits {
            self.limits = limits;
        }
        if let Some(headwind_mps) = headwind_mps {
            self.headwind_mps = headwind_mps;
        }
        if let Some(step_m) = step_m {
            self.step_m = step_m;
        }
        if let Some(mode) = driving_mode {
            if self.driving.spec.mode() != mode {
                self.driving.spec = mode.default_spec();
            }
            self.driving.overrides_routes = true;
        }
        if let Some(spec) = driving {
            self.driving.spec = spec;
            self.driving.overrides_routes = true;
        }
        self.validate()?;
        Ok(self)
    }
}

/// Samples the route, drives it as `driving` says and returns its summary
/// (and trace if asked), with what the driving reports.
pub fn evaluate_route(
    route: &Route,
    settings: &Settings,
    driving: &Driving,
    with_trace: bool,
) -> Result<Evaluation> {
    evaluate_within(route, settings, driving, with_trace, None)
}

/// [`evaluate_route`], driven as the route and the settings say ([`Driving::of`]).
pub fn evaluate_as_given(
    route: &Route,
    settings: &Settings,
    with_trace: bool,
) -> Result<Evaluation> {
    let driving = Driving::of(route, &settings.driving)?;
    evaluate_within(route, settings, &driving, with_trace, None)
}

/// [`evaluate_route`], holding its working memory from `budget` while it runs.
pub(crate) fn evaluate_within(
    route: &Route,
    settings: &Settings,
    driving: &Driving,
    with_trace: bool,
    budget: Option<&MemoryBudget>,
) -> Result<Evaluation> {
    settings.validate()?;
    let prepared = route.prepare()?;
    let _held = match budget {
        Some(b) => {
            let samples = prepared.sample_count(settings.step_m)? as u64;
            Some(b.take(memory::working_bytes(samples, with_trace)))
        }
        None => None,
    };
    if !with_trace && *driving == Driving::MinimumTime {
        // the planning loop's case: the same numbers through reused buffers,
        // with only v² between the profile and the powers
        let summary = memory::with_scratch(|track, v2| {
            prepared
                .sample_for_summary_into(settings.step_m, prepared.minimum_time_spacing(), track)
                .and_then(|()| profile::minimum_time_squared_into(track, &settings.limits, v2))
                .and_then(|()| {
                    power::evaluate_squared(
                        track,
                        v2,
                        &settings.vehicle,
                        &settings.loss_map,
                        settings.headwind_mps,
                    )
                })
        })?;
        return Ok(Evaluation {
            summary,
            trace: None,
            driving: DrivingReport::MinimumTime,
        });
    }
    // the minimum-time driving's own spacing; the others step evenly
    let spacing = match driving {
        Driving::MinimumTime => prepared.minimum_time_spacing(),
        _ => Spacing::Even,
    };
    let track = prepared.sample_without_positions(settings.step_m, spacing)?;
    let powers = |profile: &Profile, with_trace: bool| {
        power::evaluate(
            &track,
            profile,
            &settings.vehicle,
            &settings.loss_map,
            settings.headwind_mps,
            with_trace,
        )
    };
    match driving {
        Driving::MinimumTime => powers(
            &profile::minimum_time(&track, &settings.limits)?,
            with_trace,
        ),
        Driving::Trace(trace) => {
            let profile = profile::from_trace(&track, trace)?;
            let mut evaluation = powers(&profile, with_trace)?;
            evaluation.driving = DrivingReport::SpeedTrace {
                samples_over_speed_limit: samples_over_speed_limit(
                    &track,
                    &settings.limits,
                    &profile,
                ),
            };
            Ok(evaluation)
        }
        Driving::DriveLoop { params, reference } => {
            let (reference_profile, reference_name) = match reference {
                Some(trace) => (profile::from_trace(&track, trace)?, "speed_trace"),
                None => (
                    profile::minimum_time(&track, &settings.limits)?,
                    "minimum_time",
                ),
            };
            let run = drive_loop::drive(
                &track,
                &reference_profile,
                &settings.vehicle,
                &settings.loss_map,
                settings.headwind_mps,
                &settings.limits,
                params,
            )?;
            let followed = powers(&reference_profile, false)?.summary;
            let mut evaluation = powers(&run.profile_on(&track)?, with_trace)?;
            if let Some(trace) = &mut evaluation.trace {
                let (reference_speed_mps, force_n) = run.reference_on(&track);
                trace.extra.push(TraceColumn {
                    name: "reference_speed_mps",
                    values: reference_speed_mps,
                });
                trace.extra.push(TraceColumn {
                    name: "force_n",
                    values: force_n,
                });
            }
            evaluation.driving = DrivingReport::DriveLoop {
                max_speed_error_mps: run.max_speed_error_mps,
                max_overspeed_mps: run.max_overspeed_mps,
                stop_error_m: run.stop_error_m,
                steps: run.steps,
                reference: reference_name,
                against: Against::of(&evaluation.summary, &followed),
            };
            Ok(evaluation)
        }
        Driving::Comfort(comfort) => {
            let wheelbase_m = settings.vehicle.wheelbase_m;
            let profile = comfort::comfort_profile(&track, &settings.limits, comfort, wheelbase_m)?;
            let fastest = powers(&profile::minimum_time(&track, &settings.limits)?, false)?.summary;
            let jerks = comfort::jerks(&track, &profile, wheelbase_m);
            let mut evaluation = powers(&profile, with_trace)?;
            evaluation.driving = DrivingReport::Comfort {
                max_jerk_mps3: jerks.max_jerk_mps3,
                max_lateral_jerk_mps3: jerks.max_lateral_jerk_mps3,
                against: Against::of(&evaluation.summary, &fastest),
            };
            Ok(evaluation)
        }
    }
}

/// A speed counts as above the limit beyond this relative margin on v²: a
/// trace written out and read back (or interpolated onto the samples) may
/// differ from the limit it rode by rounding.
const OVER_LIMIT_MARGIN: f64 = 1e-9;

/// How many samples of `profile` are above the speed limit there.
fn samples_over_speed_limit(
    track: &crate::geometry::Track,
    limits: &Limits,
    profile: &Profile,
) -> usize {
    profile::speed_limit_squared(track, limits)
        .iter()
        .zip(&profile.speed_mps)
        .filter(|&(&limit2, &v)| v * v > limit2 * (1.0 + OVER_LIMIT_MARGIN))
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An override replaces the value and is checked like it; no override
    /// leaves the settings as they were.
    #[test]
    fn overrides_replace_and_are_validated() {
        let base = Settings::default();
        assert_eq!(
            base.clone()
                .with_overrides(SettingsOverrides::default())
                .unwrap(),
            base
        );
        let s = base
            .clone()
            .with_overrides(SettingsOverrides {
                step_m: Some(0.5),
                headwind_mps: Some(-3.0),
                ..Default::default()
            })
            .unwrap();
        assert_eq!((s.step_m, s.headwind_mps), (0.5, -3.0));
        let err = |o: SettingsOverrides| base.clone().with_overrides(o).unwrap_err().to_string();
        assert_eq!(
            err(SettingsOverrides {
                step_m: Some(0.0),
                ..Default::default()
            }),
            "step_m = 0 must be finite and positive"
        );
        assert_eq!(
            err(SettingsOverrides {
                headwind_mps: Some(f64::INFINITY),
                ..Default::default()
            }),
            "headwind_mps = inf must be finite"
        );
        assert_eq!(
            err(SettingsOverrides {
                limits: Some(Limits {
                    max_accel_mps2: -1.0,
                    ..Limits::default()
                }),
                ..Default::default()
            }),
            "limits: max_accel_mps2 = -1 must be finite and positive"
        );
    }
}

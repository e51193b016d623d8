//! How a route is driven: the mode chosen for a batch or for one route, a
//! speed trace given with the route, and what each mode reports beside the
//! summary.
//!
//! Which driving a route gets, in order:
//! 1. a mode set from outside the file (`--driving`, Python's `driving=`)
//!    applies to every route. Its parameters are the route's own where the
//!    route names the same mode, else the file's, else the defaults. A
//!    drive loop follows the route's trace where it has one; the other
//!    modes make their own profile, so that one switch compares a whole
//!    batch on one footing;
//! 2. else the route's own `"driving"`: a drive loop follows its trace where
//!    it has one; the minimum-time and comfort modes beside a trace
//!    contradict it and are that route's error;
//! 3. else a trace given with the route is driven as it is, unless the
//!    file's mode is the drive loop, which follows it;
//! 4. else the file's `"driving"`, by default the minimum-time profile.

use std::borrow::Cow;

use serde::{Deserialize, Serialize};

use crate::comfort::Comfort;
use crate::drive_loop::DriveLoop;
use crate::error::{ErrorKind, Result, RouteId};
use crate::geometry::Route;
use crate::power::Summary;
use crate::speed_trace::SpeedTrace;

/// A driving mode as the input names it, with its parameters: the file's
/// `"driving"` object, or a route's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case", deny_unknown_fields)]
pub enum DrivingSpec {
    /// The minimum-time ("strenuous") profile under the limits. (Braces,
    /// so that serde refuses keys beside its mode as it does for the others.)
    MinimumTime {},
    /// The paper's Fig. 6b loop driving the pod along a reference: the
    /// minimum-time profile, or the route's trace ([`crate::drive_loop`]).
    DriveLoop(DriveLoop),
    /// The fastest profile that also keeps the jerk and the lateral jerk
    /// within their limits ([`crate::comfort`]).
    Comfort(Comfort),
}

/// The name of a driving mode, as `--driving` gives it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mode {
    MinimumTime,
    DriveLoop,
    Comfort,
}

impl Mode {
    /// Every mode, in the order the documentation lists them.
    pub const ALL: [Mode; 3] = [Mode::MinimumTime, Mode::DriveLoop, Mode::Comfort];

    /// The mode's name in the input and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Mode::MinimumTime => "minimum_time",
            Mode::DriveLoop => "drive_loop",
            Mode::Comfort => "comfort",
        }
    }

    /// The mode of `name`, or an error listing the modes.
    pub fn from_name(name: &str) -> Result<Mode> {
        Mode::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                ErrorKind::UnknownDrivingMode {
                    name: name.to_owned(),
                }
                .into()
            })
    }

    /// The mode with its default parameters.
    pub fn default_spec(self) -> DrivingSpec {
        match self {
            Mode::MinimumTime => DrivingSpec::MinimumTime {},
            Mode::DriveLoop => DrivingSpec::DriveLoop(DriveLoop::default()),
            Mode::Comfort => DrivingSpec::Comfort(Comfort::default()),
        }
    }
}

impl Default for DrivingSpec {
    fn default() -> Self {
        DrivingSpec::MinimumTime {}
    }
}

impl DrivingSpec {
    pub fn mode(&self) -> Mode {
        match self {
            DrivingSpec::MinimumTime {} => Mode::MinimumTime,
            DrivingSpec::DriveLoop(_) => Mode::DriveLoop,
            DrivingSpec::Comfort(_) => Mode::Comfort,
        }
    }

    /// Checks the mode's parameters; the error names the field and value.
    pub fn validate(&self) -> Result<()> {
        match self {
            DrivingSpec::MinimumTime {} => Ok(()),
            DrivingSpec::DriveLoop(p) => p.validate(),
            DrivingSpec::Comfort(c) => c.validate(),
        }
    }
}

/// How one route asks to be driven: its own mode, its own speed trace.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RouteDriving {
    pub spec: Option<DrivingSpec>,
    pub speed_trace: Option<SpeedTrace>,
}

impl RouteDriving {
    /// True when the route asks nothing of its own.
    pub fn is_empty(&self) -> bool {
        self.spec.is_none() && self.speed_trace.is_none()
    }
}

/// The driving of a batch: the file's mode, and whether it was set from
/// outside the file and so applies to every route (see the module's rules).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BatchDriving {
    pub spec: DrivingSpec,
    pub overrides_routes: bool,
}

/// How a route is driven, resolved.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Driving {
    /// The minimum-time ("strenuous") profile under the limits.
    #[default]
    MinimumTime,
    /// A given speed trace.
    Trace(SpeedTrace),
    /// The drive loop along the minimum-time profile, or along a trace.
    DriveLoop {
        params: DriveLoop,
        reference: Option<SpeedTrace>,
    },
    /// The jerk-limited comfort profile.
    Comfort(Comfort),
}

impl Driving {
    /// The driving of `route` under the batch's, by the module's rules;
    /// borrowed where nothing of the route's is needed.
    pub fn of<'a>(route: &'a Route, batch: &'a BatchDriving) -> Result<Cow<'a, Driving>> {
        const PLAIN: Driving = Driving::MinimumTime;
        let own = &route.driving;
        if own.is_empty() && matches!(batch.spec, DrivingSpec::MinimumTime {}) {
            return Ok(Cow::Borrowed(&PLAIN));
        }
        let spec = if batch.overrides_routes {
            let spec = match &own.spec {
                Some(s) if s.mode() == batch.spec.mode() => s,
                _ => &batch.spec,
            };
            if let (DrivingSpec::DriveLoop(_), Some(trace)) = (spec, &own.speed_trace) {
                return Driving::with_trace(route, spec, trace, false).map(Cow::Owned);
            }
            spec
        } else if let Some(s) = &own.spec {
            if let Some(trace) = &own.speed_trace {
                return Driving::with_trace(route, s, trace, true).map(Cow::Owned);
            }
            s
        } else if let Some(trace) = &own.speed_trace {
            return Driving::with_trace(route, &batch.spec, trace, false).map(Cow::Owned);
        } else {
            &batch.spec
        };
        spec.validate()?;
        Ok(Cow::Owned(match spec {
            DrivingSpec::MinimumTime {} => Driving::MinimumTime,
            DrivingSpec::DriveLoop(params) => Driving::DriveLoop {
                params: *params,
                reference: None,
            },
            DrivingSpec::Comfort(comfort) => Driving::Comfort(*comfort),
        }))
    }

    /// A route's trace under `spec`: followed by a drive loop, driven as it
    /// is under the file's other modes, and a contradiction beside the
    /// route's own mode that is not a drive loop.
    fn with_trace(
        route: &Route,
        spec: &DrivingSpec,
        trace: &SpeedTrace,
        routes_own: bool,
    ) -> Result<Driving> {
        spec.validate()?;
        match spec {
            DrivingSpec::MinimumTime {} | DrivingSpec::Comfort(_) if routes_own => {
                Err(ErrorKind::TraceBesideMode {
                    route: RouteId::route(route.id.as_str()),
                    mode: spec.mode().name(),
                }
                .into())
            }
            DrivingSpec::MinimumTime {} | DrivingSpec::Comfort(_) => {
                Ok(Driving::Trace(trace.clone()))
            }
            DrivingSpec::DriveLoop(params) => Ok(Driving::DriveLoop {
                params: *params,
                reference: Some(trace.clone()),
            }),
        }
    }

    pub fn mode_name(&self) -> &'static str {
        match self {
            Driving::MinimumTime => "minimum_time",
            Driving::Trace(_) => "speed_trace",
            Driving::DriveLoop { .. } => "drive_loop",
            Driving::Comfort(_) => "comfort",
        }
    }
}

/// What a driving reports beside the summary: the JSON record's and the
/// Python summary's figures of its mode.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum DrivingReport {
    #[default]
    MinimumTime,
    /// A given trace, whose limits are data, not enforced.
    SpeedTrace {
        /// Samples where the trace's speed is above the speed limit there
        /// (top speed, zone or centripetal).
        samples_over_speed_limit: usize,
    },
    /// The drive loop, against its reference (the minimum-time profile or
    /// the route's trace).
    DriveLoop {
        /// max |v − v_ref| over the loop's steps.
        max_speed_error_mps: f64,
        /// The most the pod went above the speed limit at its position.
        max_overspeed_mps: f64,
        /// Where the pod came to rest minus the route's length (negative: short of the end).
        stop_error_m: f64,
        /// The loop's time steps.
        steps: usize,
        /// What the loop follows: `"minimum_time"` or `"speed_trace"`.
        reference: &'static str,
        #[serde(flatten)]
        against: Against,
    },
    /// The comfort profile, against the minimum-time profile of the same track.
    Comfort {
        /// The largest |da/dt| ([`crate::comfort::jerks`]).
        max_jerk_mps3: f64,
        /// The largest |d(v² κ_body)/dt|.
        max_lateral_jerk_mps3: f64,
        /// Against the minimum-time profile (its time_ratio is at least 1).
        #[serde(flatten)]
        against: Against,
    },
}

/// A driving's time and energy against those of the profile it follows or
/// is compared with.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Against {
    pub reference_time_s: f64,
    pub reference_energy_net_j: f64,
    /// time_s / reference_time_s.
    pub time_ratio: f64,
    /// energy_net_j / reference_energy_net_j (NaN where the reference's is 0:
    /// a ratio to nothing is not infinite).
    pub energy_ratio: f64,
}

impl Against {
    /// The driven summary against the reference's.
    pub fn of(driven: &Summary, reference: &Summary) -> Against {
        let e = reference.energy_net_j;
        Against {
            reference_time_s: reference.time_s,
            reference_energy_net_j: e,
            time_ratio: driven.time_s / reference.time_s,
            energy_ratio: if e == 0.0 {
                f64::NAN
            } else {
                driven.energy_net_j / e
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Element;

    fn trace() -> SpeedTrace {
        SpeedTrace::Distance {
            s_m: vec![0.0, 50.0],
            speed_mps: vec![1.0, 1.0],
        }
    }

    fn route(spec: Option<DrivingSpec>, speed_trace: Option<SpeedTrace>) -> Route {
        let mut r = Route::from_elements("r", vec![Element::line(50.0)]);
        r.driving = RouteDriving { spec, speed_trace };
        r
    }

    /// The plain case borrows; a route's trace is driven under the file's
    /// minimum-time mode, and contradicts the route's own.
    #[test]
    fn the_rules_pick_the_driving() {
        let batch = BatchDriving::default();
        let plain = route(None, None);
        assert!(matches!(
            Driving::of(&plain, &batch).unwrap(),
            Cow::Borrowed(Driving::MinimumTime)
        ));
        let traced = route(None, Some(trace()));
        assert_eq!(
            *Driving::of(&traced, &batch).unwrap(),
            Driving::Trace(trace())
        );
        let both = route(Some(DrivingSpec::MinimumTime {}), Some(trace()));
        let e = Driving::of(&both, &batch).unwrap_err();
        assert_eq!(e.kind_name(), "TraceBesideMode");
        assert_eq!(
            e.to_string(),
            "route \"r\": has a speed_trace and its own driving mode minimum_time, \
             which makes its own profile; drop one, or use the drive_loop mode to follow the trace"
        );
        // a mode set from outside makes every route's own profile
        let forced = BatchDriving {
            spec: DrivingSpec::MinimumTime {},
            overrides_routes: true,
        };
        assert_eq!(*Driving::of(&both, &forced).unwrap(), Driving::MinimumTime);
        assert_eq!(
            *Driving::of(&traced, &forced).unwrap(),
            Driving::MinimumTime
        );
    }

    /// A drive loop follows a route's trace wherever it is chosen; the
    /// comfort mode drives a trace as given from the file, contradicts it in
    /// the route, and makes its own profile when set from outside.
    #[test]
    fn the_drive_loop_follows_traces_and_comfort_makes_its_own() {
        let traced = route(None, Some(trace()));
        let file_loop = BatchDriving {
            spec: Mode::DriveLoop.default_spec(),
            overrides_routes: false,
        };
        let follows = Driving::DriveLoop {
            params: DriveLoop::default(),
            reference: Some(trace()),
        };
        assert_eq!(*Driving::of(&traced, &file_loop).unwrap(), follows);
        let forced_loop = BatchDriving {
            overrides_routes: true,
            ..file_loop.clone()
        };
        assert_eq!(*Driving::of(&traced, &forced_loop).unwrap(), follows);
        let own_loop = route(Some(Mode::DriveLoop.default_spec()), Some(trace()));
        assert_eq!(
            *Driving::of(&own_loop, &BatchDriving::default()).unwrap(),
            follows
        );
        let file_comfort = BatchDriving {
            spec: Mode::Comfort.default_spec(),
            overrides_routes: false,
        };
        assert_eq!(
            *Driving::of(&traced, &file_comfort).unwrap(),
            Driving::Trace(trace())
        );
        let own_comfort = route(Some(Mode::Comfort.default_spec()), Some(trace()));
        assert_eq!(
            Driving::of(&own_comfort, &BatchDriving::default())
                .unwrap_err()
                .kind_name(),
            "TraceBesideMode"
        );
        let forced_comfort = BatchDriving {
            overrides_routes: true,
            ..file_comfort
        };
        assert_eq!(
            *Driving::of(&traced, &forced_comfort).unwrap(),
            Driving::Comfort(Comfort::default())
        );
        // a route's own parameters for the forced mode are kept
        let gentle = Comfort {
            max_jerk_mps3: 0.3,
            ..Comfort::default()
        };
        let own_gentle = route(Some(DrivingSpec::Comfort(gentle)), None);
        assert_eq!(
            *Driving::of(&own_gentle, &forced_comfort).unwrap(),
            Driving::Comfort(gentle)
        );
    }

    #[test]
    fn modes_are_named() {
        for m in Mode::ALL {
            assert_eq!(Mode::from_name(m.name()).unwrap(), m);
            assert_eq!(m.default_spec().mode(), m);
        }
        let e = Mode::from_name("fastest").unwrap_err();
        assert_eq!(e.kind_name(), "UnknownDrivingMode");
        assert!(e.to_string().contains("\"fastest\""), "{e}");
    }

    /// The JSON form: `{"mode": ...}` with the mode's own keys only.
    #[test]
    fn the_json_form_is_tagged_by_mode() {
        let spec: DrivingSpec = serde_json::from_str(r#"{"mode": "minimum_time"}"#).unwrap();
        assert_eq!(spec, DrivingSpec::MinimumTime {});
        assert!(serde_json::from_str::<DrivingSpec>(r#"{"mode": "fast"}"#).is_err());
        assert!(
            serde_json::from_str::<DrivingSpec>(r#"{"mode": "minimum_time", "dt_s": 1}"#).is_err()
        );
    }
}

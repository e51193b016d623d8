//! A batch sized on the worker pool: each route driven at minimum time,
//! sized, its pods' draws added to the substation's load, its segments to
//! the envelope; and the worst route of each figure.
//!
//! Routes come in a chunk at a time ([`Sizer::size`]), so that a batch of
//! any length is sized in the memory of one chunk and the load series; the
//! departures are checked against the batch's routes at the end
//! ([`Sizer::finish`]), when every id is known.

use std::collections::HashSet;

use serde::Serialize;

use super::drive::{Envelope, EnvelopeRow};
use super::duty::duty_cycle;
use super::fleet::{FleetFigures, LoadSeries, PodLoad, Schedule, pod_load};
use super::spec::SizingSpec;
use super::supercap::{TraceColumns, trace_columns};
use super::{RouteSizing, Segments, size_segments};
use crate::error::{ErrorKind, Result};
use crate::evaluate::{Driving, Settings, evaluate_within};
use crate::memory::{MemoryBudget, WORKING_MEMORY_BYTES};
use crate::network::ParsedRoute;
use crate::power::Trace;

/// One route's result in a batch: its place in the input, its id, and its
/// sizing or the error that stopped it.
#[derive(Debug, Clone)]
pub struct SizedRoute {
    pub index: usize,
    pub route_id: String,
    pub result: Result<RouteSizing>,
    /// When traces are asked for: the route's trace and the columns sizing adds to it.
    pub trace: Option<Box<(Trace, TraceColumns)>>,
}

/// The route with the worst value of a figure, and the value.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Worst {
    pub route_id: String,
    pub value: f64,
}

/// The worst route of each figure over the routes that were sized (the
/// largest; for peak_braking_force_n the most negative). A figure no route
/// has (the supercapacitor's, without one) is None.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct BatchSizing {
    pub routes: usize,
    pub failed: usize,
    pub peak_motoring_force_n: Option<Worst>,
    pub peak_braking_force_n: Option<Worst>,
    pub peak_power_w: Option<Worst>,
    pub rms_force_n: Option<Worst>,
    pub max_moving_rms_force_n: Option<Worst>,
    pub rated_force_n: Option<Worst>,
    pub rated_power_w: Option<Worst>,
    /// The batch's rating: its rated_power_w over its rated_force_n, m/s.
    pub base_speed_mps: Option<f64>,
    /// Summed over the routes.
    pub uncovered_segments: usize,
    pub sc_energy_j: Option<Worst>,
    pub sc_capacitance_f: Option<Worst>,
    pub sc_peak_power_w: Option<Worst>,
    pub sc_current_at_min_voltage_a: Option<Worst>,
    /// Whether every route's peak gets through the ESR.
    pub esr_ok: Option<bool>,
    pub sc_final_deficit_j: Option<Worst>,
    pub recharge_time_s: Option<Worst>,
    pub min_supply_power_w: Option<Worst>,
    pub resistor_energy_j: Option<Worst>,
    pub no_sc_supply_power_w: Option<Worst>,
}

/// Keeps `value` of `route_id` if it is worse (by `worse`) than the kept one;
/// the first of equal values stays.
fn keep(slot: &mut Option<Worst>, route_id: &str, value: Option<f64>, worse: fn(f64, f64) -> bool) {
    let Some(value) = value else { return };
    if slot.as_ref().is_none_or(|w| worse(value, w.value)) {
        *slot = Some(Worst {
            route_id: route_id.to_owned(),
            value,
        });
    }
}

impl BatchSizing {
    fn add(&mut self, result: &Result<RouteSizing>) {
        self.routes += 1;
        let r = match result {
            Ok(r) => r,
            Err(_) => {
                self.failed += 1;
                return;
            }
        };
        let id = r.route_id.as_str();
        let (d, sc) = (&r.drive, &r.supercap);
        let max = |a: f64, b: f64| a > b;
        keep(
            &mut self.peak_motoring_force_n,
            id,
            Some(d.peak_motoring_force_n),
            max,
        );
        keep(
            &mut self.peak_braking_force_n,
            id,
            Some(d.peak_braking_force_n),
            |a, b| a < b,
        );
        keep(&mut self.peak_power_w, id, Some(d.peak_power_w), max);
        keep(&mut self.rms_force_n, id, Some(d.rms_force_n), max);
        keep(
            &mut self.max_moving_rms_force_n,
            id,
            Some(d.max_moving_rms_force_n),
            max,
        );
        keep(&mut self.rated_force_n, id, Some(d.rated_force_n), max);
        keep(&mut self.rated_power_w, id, Some(d.rated_power_w), max);
        self.uncovered_segments += d.uncovered_segments;
        keep(&mut self.sc_energy_j, id, sc.sc_energy_j, max);
        keep(&mut self.sc_capacitance_f, id, sc.sc_capacitance_f, max);
        keep(&mut self.sc_peak_power_w, id, sc.sc_peak_power_w, max);
        keep(
            &mut self.sc_current_at_min_voltage_a,
            id,
            sc.sc_current_at_min_voltage_a,
            max,
        );
        if let Some(ok) = sc.esr_ok {
            self.esr_ok = Some(self.esr_ok.unwrap_or(true) && ok);
        }
        keep(&mut self.sc_final_deficit_j, id, sc.sc_final_deficit_j, max);
        keep(&mut self.recharge_time_s, id, sc.recharge_time_s, max);
        keep(&mut self.min_supply_power_w, id, sc.min_supply_power_w, max);
        keep(
            &mut self.resistor_energy_j,
            id,
            Some(sc.resistor_energy_j),
            max,
        );
        keep(
            &mut self.no_sc_supply_power_w,
            id,
            Some(sc.no_sc_supply_power_w),
            max,
        );
        self.base_speed_mps = match (&self.rated_force_n, &self.rated_power_w) {
            (Some(f), Some(p)) if f.value > 0.0 => Some(p.value / f.value),
            _ => None,
        };
    }
}

/// What a whole batch gives beside its routes.
#[derive(Debug, Clone)]
pub struct SizingReport {
    pub batch: BatchSizing,
    pub fleet: FleetFigures,
    pub load: LoadSeries,
    /// When asked for.
    pub envelope: Option<Vec<EnvelopeRow>>,
}

/// Sizes a batch chunk by chunk (see the module docs):
///
/// ```
/// use prt_core::sizing::{Sizer, SizingSpec};
/// use prt_core::{Element, Route, Settings};
///
/// let routes = vec![Ok(Route::from_elements("a", vec![Element::line(200.0)]))];
/// let mut sizer = Sizer::new(SizingSpec::default(), true)?;
/// let sized = sizer.size(&routes, &Settings::default(), &|| true);
/// let a = sized[0].result.as_ref().unwrap();
/// assert!(a.drive.peak_motoring_force_n > 0.0);
/// let report = sizer.finish()?;
/// assert_eq!(report.fleet.pods, 1);
/// # Ok::<(), prt_core::Error>(())
/// ```
pub struct Sizer {
    spec: SizingSpec,
    schedule: Schedule,
    load: LoadSeries,
    envelope: Option<Envelope>,
    batch: BatchSizing,
    /// The batch's route ids, when departures name routes.
    known: HashSet<String>,
    with_traces: bool,
    budget: MemoryBudget,
    next_index: usize,
}

/// What a worker gives for one route.
struct Worked {
    sized: SizedRoute,
    pods: Vec<PodLoad>,
    envelope: Option<Envelope>,
}

impl Sizer {
    /// A sizer for `spec`, checked here; with the envelope kept if asked.
    pub fn new(spec: SizingSpec, with_envelope: bool) -> Result<Sizer> {
        spec.validate()?;
        let schedule = Schedule::new(&spec.fleet);
        Ok(Sizer {
            load: LoadSeries::new(schedule.start_s()),
            schedule,
            spec,
            envelope: with_envelope.then(Envelope::default),
            batch: BatchSizing::default(),
            known: HashSet::new(),
            with_traces: false,
            budget: MemoryBudget::new(WORKING_MEMORY_BYTES),
            next_index: 0,
        })
    }

    /// Keeps each route's trace and the columns sizing adds to it in its [`SizedRoute`].
    pub fn with_traces(mut self, with_traces: bool) -> Sizer {
        self.with_traces = with_traces;
        self
    }

    pub fn spec(&self) -> &SizingSpec {
        &self.spec
    }

    /// Sizes the next routes of the batch on the current rayon pool, in
    /// input order (their indices follow the earlier calls'). `on_done` is
    /// called as each route finishes; once it returns false, the routes
    /// not yet started are skipped as [`ErrorKind::Cancelled`].
    pub fn size(
        &mut self,
        routes: &[ParsedRoute],
        settings: &Settings,
        on_done: &(dyn Fn() -> bool + Sync),
    ) -> Vec<SizedRoute> {
        use rayon::prelude::*;
        use std::sync::atomic::{AtomicBool, Ordering};
        let cancelled = AtomicBool::new(false);
        let first = self.next_index;
        let this = &*self;
        let worked: Vec<Worked> = routes
            .par_iter()
            .enumerate()
            .map(|(k, route)| {
                let index = first + k;
                let worked = match route {
                    _ if cancelled.load(Ordering::Relaxed) => {
                        this.failed(index, route, ErrorKind::Cancelled.into())
                    }
                    Ok(r) => this.size_one(index, r, settings),
                    Err((_, err)) => this.failed(index, route, err.clone()),
                };
                if !on_done() {
                    cancelled.store(true, Ordering::Relaxed);
                }
                worked
            })
            .collect();
        self.next_index += routes.len();
        let mut out = Vec::with_capacity(worked.len());
        for w in worked {
            self.batch.add(&w.sized.result);
            if self.schedule.names_routes() {
                self.known.insert(w.sized.route_id.clone());
            }
            for pod in &w.pods {
                self.load.add(pod);
            }
            if let (Some(mine), Some(theirs)) = (&mut self.envelope, w.envelope) {
                mine.merge(theirs);
            }
            out.push(w.sized);
        }
        out
    }

    fn failed(&self, index: usize, route: &ParsedRoute, err: crate::Error) -> Worked {
        let route_id = match route {
            Ok(r) => r.id.clone(),
            Err((id, _)) => id.clone(),
        };
        Worked {
            sized: SizedRoute {
                index,
                route_id,
                result: Err(err),
                trace: None,
            },
            pods: Vec::new(),
            envelope: None,
        }
    }

    fn size_one(&self, index: usize, route: &crate::Route, settings: &Settings) -> Worked {
        let spec = &self.spec;
        let worked = crate::batch::guarded(|| {
            // a full trace to be shown, or of a driving other than the
            // minimum-time profile; else the four columns sizing reads
            let driving = Driving::of(route, &settings.driving)?;
            let trace = if self.with_traces || *driving != Driving::MinimumTime {
                let eval = evaluate_within(route, settings, &driving, true, Some(&self.budget))?;
                let Some(trace) = eval.trace else {
                    return Err(ErrorKind::Panicked {
                        message: "an evaluation asked for its trace gave none".into(),
                    }
                    .into());
                };
                trace
            } else {
                duty_cycle(route, settings, Some(&self.budget))?
            };
            let segments = Segments::of(&trace, &route.id)?;
            let sizing = size_segments(&segments, spec)?;
            let start = self.schedule.start_s();
            let pods = self
                .schedule
                .departures(index, &route.id)
                .into_iter()
                .map(|t| pod_load(&segments, spec, t - start))
                .collect();
            let envelope = self.envelope.as_ref().map(|_| {
                let mut e = Envelope::default();
                e.add(&segments);
                e
            });
            let columns = self.with_traces.then(|| trace_columns(&segments, spec));
            Ok((
                sizing,
                pods,
                envelope,
                columns.map(|c| Box::new((trace, c))),
            ))
        });
        match worked {
            Ok((sizing, pods, envelope, trace)) => Worked {
                sized: SizedRoute {
                    index,
                    route_id: route.id.clone(),
                    result: Ok(sizing),
                    trace,
                },
                pods,
                envelope,
            },
            Err(err) => self.failed(index, &Ok(route.clone()), err),
        }
    }

    /// The batch's figures, the fleet's and the envelope; an error naming
    /// the first departure whose route the batch did not have.
    pub fn finish(self) -> Result<SizingReport> {
        self.schedule.check_routes(&self.known)?;
        Ok(SizingReport {
            batch: self.batch,
            fleet: self.load.figures(),
            load: self.load,
            envelope: self.envelope.map(Envelope::rows),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sizing::{Departure, FleetSpec, size_route};
    use crate::{Element, Route};

    fn routes() -> Vec<ParsedRoute> {
        vec![
            Ok(Route::from_elements("short", vec![Element::line(80.0)])),
            Err((
                "broken".into(),
                ErrorKind::NoElements {
                    route: "broken".into(),
                }
                .into(),
            )),
            Ok(Route::from_elements("long", vec![Element::line(400.0)])),
        ]
    }

    /// The batch is each route sized on its own, the worst of each figure
    /// its route's, and a bad route its error alone.
    #[test]
    fn a_batch_is_its_routes_one_by_one() {
        let settings = Settings::default();
        let mut sizer = Sizer::new(SizingSpec::default(), true).unwrap();
        let routes = routes();
        let sized = sizer.size(&routes[..2], &settings, &|| true);
        let more = sizer.size(&routes[2..], &settings, &|| true);
        assert_eq!(more[0].index, 2);
        assert!(sized[1].result.is_err());
        for (s, r) in sized.iter().chain(&more).zip(&routes) {
            let Ok(r) = r else { continue };
            let tr = crate::evaluate_route(r, &settings, &Driving::MinimumTime, true)
                .unwrap()
                .trace
                .unwrap();
            let (got, want) = (
                s.result.as_ref().unwrap(),
                &size_route(&tr, &r.id, &SizingSpec::default()).unwrap(),
            );
            // the batch's fast path and the full trace agree to rounding
            let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * b.abs().max(1.0);
            assert!(close(got.drive.rms_force_n, want.drive.rms_force_n));
            assert!(close(got.drive.peak_power_w, want.drive.peak_power_w));
            assert!(close(
                got.supercap.sc_energy_j.unwrap(),
                want.supercap.sc_energy_j.unwrap()
            ));
            assert_eq!(got.drive.uncovered_segments, want.drive.uncovered_segments);
        }
        let report = sizer.finish().unwrap();
        assert_eq!((report.batch.routes, report.batch.failed), (3, 1));
        // the long route cruises longer, so its RMS is lower but its energy higher
        let long = more[0].result.as_ref().unwrap();
        assert_eq!(report.batch.sc_energy_j.as_ref().unwrap().route_id, "long");
        assert_eq!(
            report.batch.sc_energy_j.as_ref().unwrap().value,
            long.supercap.sc_energy_j.unwrap()
        );
        // the two pods, at 0 and 60 s (index 2)
        assert_eq!(report.fleet.pods, 2);
        let env = report.envelope.unwrap();
        assert!(env.iter().map(|r| r.segments).sum::<usize>() > 1000);
    }

    #[test]
    fn departures_of_unknown_routes_fail_the_batch() {
        let spec = SizingSpec {
            fleet: FleetSpec {
                headway_s: 30.0,
                departures: Some(vec![
                    Departure {
                        route: "long".into(),
                        t_s: 10.0,
                    },
                    Departure {
                        route: "nowhere".into(),
                        t_s: 0.0,
                    },
                ]),
            },
            ..SizingSpec::default()
        };
        let mut sizer = Sizer::new(spec, false).unwrap();
        sizer.size(&routes(), &Settings::default(), &|| true);
        let err = sizer.finish().unwrap_err();
        assert!(
            matches!(
                err.kind(),
                ErrorKind::UnknownDepartureRoute { index: 1, .. }
            ),
            "{err}"
        );
        assert!(err.to_string().contains("\"nowhere\""), "{err}");
    }
}

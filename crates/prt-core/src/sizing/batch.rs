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
use super::fleet::{FleetFigures, FleetLoad, PodDraw, Schedule, SectionMap, pod_draw};
use super::spec::SizingSpec;
use super::supercap::{TraceColumns, trace_columns};
use super::{RouteSizing, Segments, size_segments};
use crate::error::{ErrorKind, Result};
use crate::evaluate::{Driving, Settings, evaluate_within};
use crate::geometry::Geometry;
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
    /// The substation's load, whole and per section.
    pub load: FleetLoad,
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
/// assert_eq!(report.fleet.load.pods, 1);
/// # Ok::<(), prt_core::Error>(())
/// ```
pub struct Sizer {
    spec: SizingSpec,
    schedule: Schedule,
    load: FleetLoad,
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
    pods: Vec<PodDraw>,
    envelope: Option<Envelope>,
}

impl Sizer {
    /// A sizer for `spec`, checked here; with the envelope kept if asked.
    pub fn new(spec: SizingSpec, with_envelope: bool) -> Result<Sizer> {
        spec.validate()?;
        let schedule = Schedule::new(&spec.fleet);
        Ok(Sizer {
            load: FleetLoad::new(schedule.start_s()),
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
            // the route's links' sections, if it follows links that have any
            let sections = match &route.geometry {
                Geometry::Chain(links) if links.iter().any(|l| l.section.is_some()) => route
                    .link_stretches()?
                    .and_then(|stretches| SectionMap::new(&stretches, &segments)),
                _ => None,
            };
            let start = self.schedule.start_s();
            let pods = self
                .schedule
                .departures(index, &route.id)
                .into_iter()
                .map(|t| pod_draw(&segments, spec, t - start, sections.as_ref()))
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
    use approx::assert_relative_eq;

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
        assert_eq!(report.fleet.load.pods, 2);
        let env = report.envelope.unwrap();
        assert!(env.iter().map(|r| r.segments).sum::<usize>() > 1000);
    }

    /// Two straight links, "west" then "east", and a third with no section.
    fn sectioned(routes: &str) -> Vec<ParsedRoute> {
        let text = format!(
            r#"{{"nodes": [{{"id": "a", "x": 0, "y": 0}}, {{"id": "b", "x": 120, "y": 0}},
                          {{"id": "c", "x": 300, "y": 0}}, {{"id": "d", "x": 400, "y": 0}}],
                "links": [{{"id": "ab", "from": "a", "to": "b", "waypoints": [[0, 0], [120, 0]], "section": "west"}},
                          {{"id": "bc", "from": "b", "to": "c", "waypoints": [[120, 0], [300, 0]], "section": "east"}},
                          {{"id": "cd", "from": "c", "to": "d", "waypoints": [[300, 0], [400, 0]]}}],
                "routes": {routes}}}"#
        );
        crate::network::Input::from_json_str(&text, "net.json", std::path::Path::new("."))
            .unwrap()
            .routes
    }

    fn sized_fleet(routes: &[ParsedRoute], headway_s: f64) -> SizingReport {
        let spec = SizingSpec {
            fleet: FleetSpec {
                headway_s,
                departures: None,
            },
            ..SizingSpec::default()
        };
        let mut sizer = Sizer::new(spec, false).unwrap();
        let sized = sizer.size(routes, &Settings::default(), &|| true);
        assert!(sized.iter().all(|s| s.result.is_ok()));
        sizer.finish().unwrap()
    }

    /// A route on "west" and one on "east", at a headway longer than each
    /// pod's trip and recharge: each section's peak is its own pod's, the
    /// whole's the larger; nothing is unsectioned.
    #[test]
    fn two_sections_at_disjoint_times_peak_with_their_own_pods() {
        let routes = sectioned(r#"[{"id": "w", "links": ["ab"]}, {"id": "e", "links": ["bc"]}]"#);
        let alone = |k: usize| sized_fleet(&routes[k..k + 1], 0.0).fleet;
        let (w, e) = (alone(0), alone(1));
        // alone, a pod's only section is the whole
        assert_eq!(w.sections.len(), 1);
        assert_eq!(w.sections["west"].peak_load_w, w.load.peak_load_w);
        let apart = (w.load.duration_s.max(e.load.duration_s) / 10.0).ceil() * 10.0 + 10.0;
        let f = sized_fleet(&routes, apart).fleet;
        assert_eq!(f.sections.keys().collect::<Vec<_>>(), ["east", "west"]);
        assert_relative_eq!(
            f.sections["west"].peak_load_w,
            w.load.peak_load_w,
            max_relative = 1e-9
        );
        assert_relative_eq!(
            f.sections["east"].peak_load_w,
            e.load.peak_load_w,
            max_relative = 1e-9
        );
        assert_relative_eq!(
            f.load.peak_load_w,
            w.load.peak_load_w.max(e.load.peak_load_w),
            max_relative = 1e-9
        );
        assert_eq!((f.sections["west"].pods, f.sections["east"].pods), (1, 1));
        let none = f.unsectioned.unwrap();
        assert_eq!((none.pods, none.peak_load_w), (0, 0.0));
        // each section spans the whole's time, so their energies add up to it
        for s in f.sections.values() {
            assert_eq!(s.duration_s, f.load.duration_s);
        }
        let hourly: f64 = f.sections.values().map(|s| s.energy_per_hour_j).sum();
        assert_relative_eq!(hourly, f.load.energy_per_hour_j, max_relative = 1e-12);
    }

    /// Pods that overlap, on routes over both sections, part over a link
    /// without one and not over links at all: in every 0.1 s bin the
    /// sections and the unsectioned draw add up to the whole load.
    #[test]
    fn the_sections_and_the_rest_are_the_whole_in_every_bin() {
        let routes = sectioned(
            r#"[{"id": "across", "links": ["ab", "bc"]}, {"id": "on", "links": ["bc", "cd"]},
                {"id": "plain", "waypoints": [[0, 0], [150, 0]]}, {"id": "off", "links": ["cd"]},
                {"id": "all", "links": ["ab", "bc", "cd"]}]"#,
        );
        // the unsectioned series starts past a route without sections
        for first in [0, 2] {
            let report = sized_fleet(&routes[first..], 4.0);
            let load = &report.load;
            let whole: Vec<f64> = load.rows().into_iter().map(|(_, w)| w).collect();
            let mut sum = vec![0.0; whole.len()];
            let names: Vec<Option<&str>> = [Some("west"), Some("east"), None].into();
            for name in names {
                let part = load.section_loads_w(name).unwrap();
                assert_eq!(part.len(), whole.len(), "{name:?}");
                assert!(part.iter().all(|&w| w >= 0.0));
                for (s, p) in sum.iter_mut().zip(&part) {
                    *s += p;
                }
            }
            for (k, (s, w)) in sum.iter().zip(&whole).enumerate() {
                assert!((s - w).abs() <= 1e-9 * w.max(1.0), "#{k}: {s} vs {w}");
            }
            let f = &report.fleet;
            let none = f.unsectioned.as_ref().unwrap();
            assert!(none.peak_load_w > 0.0);
            assert_eq!(none.pods, if first == 0 { 4 } else { 3 });
            assert_eq!(f.sections["east"].pods, if first == 0 { 3 } else { 1 });
        }
        // no section anywhere: none reported, the whole is unsectioned
        let report = sized_fleet(&routes[2..4], 4.0);
        assert!(report.fleet.sections.is_empty() && report.fleet.unsectioned.is_none());
        assert_eq!(
            report.load.section_loads_w(None).unwrap(),
            report
                .load
                .rows()
                .into_iter()
                .map(|(_, w)| w)
                .collect::<Vec<_>>()
        );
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

//! Pods that a traffic simulator steps: each on a sampled track, moved
//! either by the simulator ([`Fleet::advance`]: where it is now and how fast)
//! or by the library ([`Fleet::step`]: an acceleration over dt), with the
//! traction power over every step and the energies summed per pod.
//!
//! The power over a step is the evaluation's for one segment
//! ([`crate::power`]): constant acceleration between the two states; the
//! kinetic part energy-exact, ΔE / dt with E = ½ m k_W v² + ½ J_Y ω² and
//! ω = v κ_body (the yaw window's body curvature, linear between samples);
//! the aerodynamic part at the mean speed vm = (v0 + v1) / 2 with the head
//! wind; the loss map at vm and the curvature at the stretch's middle
//! (linear through the samples' and the segments' middle values); the grade
//! part m g (Δz / Δs) vm, z linear in s. A step from one sample to the next
//! reads exactly the columns the evaluation reads there, so feeding an
//! evaluation's trace (`t_s`, `s_m`, `speed_mps`) into [`Fleet::advance`]
//! sample by sample gives its energies, to the bit.
//!
//! Inputs are one value per pod, or one value for all of them (a slice of
//! length 1): struct-of-arrays, as a simulator, numpy or C hands them over.
//! A step is checked for every pod before any pod moves: an error names the
//! pod, its route, the fleet's step number and the value
//! ([`ErrorKind::PodStep`]), and leaves the fleet as it was. Above
//! [`PARALLEL_MIN_PODS`] pods the step runs on the rayon pool.
//!
//! ```
//! use prt_core::fleet::{Column, Fleet};
//! use prt_core::{Element, Route, Settings};
//!
//! let routes = vec![Route::from_elements("a", vec![Element::line(200.0)])];
//! let mut fleet = Fleet::new(Settings::default(), routes)?;
//! let (p, q) = (fleet.add("a")?, fleet.add("a")?);
//! // the library moves both pods: 0.5 m/s² and 1 m/s² for 2 s
//! fleet.step(&[2.0], &[0.5, 1.0])?;
//! assert_eq!(fleet.pods()[q].speed_mps, 2.0);
//! // the simulator moved them: where they are now, how fast
//! fleet.advance(&[1.0], &[1.5, 4.5], &[1.5, 3.0])?;
//! let mut energy_j = vec![0.0; fleet.len()];
//! fleet.column(Column::EnergyNetJ, &mut energy_j)?;
//! assert!(energy_j[p] > 0.0 && energy_j[q] > energy_j[p]);
//! # Ok::<(), prt_core::Error>(())
//! ```

mod near;
mod problem;
mod step;
mod track;

use std::collections::HashMap;

use rayon::prelude::*;

use crate::Settings;
use crate::error::{Error, ErrorKind, Result, RouteId};
use crate::geometry::{Route, Track};
use crate::input::Input;

use near::Near;
pub use problem::PodProblem;
use step::{Physics, accelerated, advanced};
use track::PodTrack;

/// How far a reported position may go back, or past the track's end,
/// and be taken as the pod's place or the end, m (a simulator's rounding).
pub const POSITION_TOLERANCE_M: f64 = 1e-6;

/// From this many pods on a step runs on the rayon pool (when it has more
/// than one thread), in chunks of at least [`PARALLEL_CHUNK_PODS`].
pub const PARALLEL_MIN_PODS: usize = 4096;
/// The fewest pods one worker of a parallel step takes.
pub const PARALLEL_CHUNK_PODS: usize = 1024;
/// How many pods ahead a step asks for the track rows a pod leaving its
/// segment reads: enough steps of arithmetic to cover a miss.
const PREFETCH_PODS: usize = 8;
/// How many pods ahead a step asks for the pods' own state.
const STREAM_PODS: usize = 16;

/// One pod: where it is, what its last step cost, and what it has cost.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pod {
    /// The route's index in the fleet ([`Fleet::route_id`] names it).
    pub route: usize,
    /// Arc length along the route, m.
    pub s_m: f64,
    pub speed_mps: f64,
    /// Time stepped, s.
    pub time_s: f64,
    /// Distance travelled, m.
    pub distance_m: f64,
    /// How many steps the pod has taken.
    pub steps: u64,
    /// ∫ P_T dt.
    pub energy_net_j: f64,
    /// ∫ max(P_T, 0) dt.
    pub energy_motoring_j: f64,
    /// ∫ min(P_T, 0) dt (not positive).
    pub energy_braking_j: f64,
    pub energy_kinetic_j: f64,
    pub energy_aero_j: f64,
    pub energy_loss_j: f64,
    pub energy_grade_j: f64,
    /// The last step's mean powers, W (zeros before the first).
    pub power_kinetic_w: f64,
    pub power_aero_w: f64,
    pub power_loss_w: f64,
    pub power_grade_w: f64,
    pub power_traction_w: f64,
    /// E = ½ m k_W v² + ½ J_Y ω² at the pod's state, J.
    kinetic_j: f64,
    /// The height at the pod's place, m (z linear between samples).
    z_m: f64,
    /// The index of the route's sampled track in the fleet.
    track: u32,
}

/// A per-pod quantity, to read into a caller's array ([`Fleet::column`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Column {
    /// `s_m`
    PositionM,
    SpeedMps,
    TimeS,
    DistanceM,
    EnergyNetJ,
    EnergyMotoringJ,
    EnergyBrakingJ,
    EnergyKineticJ,
    EnergyAeroJ,
    EnergyLossJ,
    EnergyGradeJ,
    PowerKineticW,
    PowerAeroW,
    PowerLossW,
    PowerGradeW,
    PowerTractionW,
}

impl Column {
    /// Every column, in the order of [`Column::name`]'s list.
    pub const ALL: [Column; 16] = [
        Column::PositionM,
        Column::SpeedMps,
        Column::TimeS,
        Column::DistanceM,
        Column::EnergyNetJ,
        Column::EnergyMotoringJ,
        Column::EnergyBrakingJ,
        Column::EnergyKineticJ,
        Column::EnergyAeroJ,
        Column::EnergyLossJ,
        Column::EnergyGradeJ,
        Column::PowerKineticW,
        Column::PowerAeroW,
        Column::PowerLossW,
        Column::PowerGradeW,
        Column::PowerTractionW,
    ];

    /// The field's name, as a trace and [`Pod`] have it: `s_m`, `energy_net_j`, ...
    pub fn name(self) -> &'static str {
        match self {
            Column::PositionM => "s_m",
            Column::SpeedMps => "speed_mps",
            Column::TimeS => "time_s",
            Column::DistanceM => "distance_m",
            Column::EnergyNetJ => "energy_net_j",
            Column::EnergyMotoringJ => "energy_motoring_j",
            Column::EnergyBrakingJ => "energy_braking_j",
            Column::EnergyKineticJ => "energy_kinetic_j",
            Column::EnergyAeroJ => "energy_aero_j",
            Column::EnergyLossJ => "energy_loss_j",
            Column::EnergyGradeJ => "energy_grade_j",
            Column::PowerKineticW => "power_kinetic_w",
            Column::PowerAeroW => "power_aero_w",
            Column::PowerLossW => "power_loss_w",
            Column::PowerGradeW => "power_grade_w",
            Column::PowerTractionW => "power_traction_w",
        }
    }

    /// The column of this name.
    pub fn from_name(name: &str) -> Option<Column> {
        Column::ALL.into_iter().find(|c| c.name() == name)
    }

    /// The pod's value.
    pub fn of(self, pod: &Pod) -> f64 {
        match self {
            Column::PositionM => pod.s_m,
            Column::SpeedMps => pod.speed_mps,
            Column::TimeS => pod.time_s,
            Column::DistanceM => pod.distance_m,
            Column::EnergyNetJ => pod.energy_net_j,
            Column::EnergyMotoringJ => pod.energy_motoring_j,
            Column::EnergyBrakingJ => pod.energy_braking_j,
            Column::EnergyKineticJ => pod.energy_kinetic_j,
            Column::EnergyAeroJ => pod.energy_aero_j,
            Column::EnergyLossJ => pod.energy_loss_j,
            Column::EnergyGradeJ => pod.energy_grade_j,
            Column::PowerKineticW => pod.power_kinetic_w,
            Column::PowerAeroW => pod.power_aero_w,
            Column::PowerLossW => pod.power_loss_w,
            Column::PowerGradeW => pod.power_grade_w,
            Column::PowerTractionW => pod.power_traction_w,
        }
    }
}

/// A route of the fleet: given, sampled on the first pod put on it, or
/// the error that kept it from being read.
#[derive(Debug, Clone)]
enum Slot {
    /// The route, and the index of its track once sampled.
    Route(Box<Route>, Option<u32>),
    Broken(Error),
}

/// Pods on routes, stepped together. See the [module](self).
#[derive(Debug, Clone)]
pub struct Fleet {
    settings: Settings,
    ids: Vec<String>,
    by_id: HashMap<String, usize>,
    slots: Vec<Slot>,
    /// The sampled tracks, in the order their first pods came.
    tracks: Vec<PodTrack>,
    pods: Vec<Pod>,
    /// The pods as the step in progress leaves them; swapped in when every
    /// pod's step is good.
    next: Vec<Pod>,
    /// Per pod, its segment's rows and its loss-map cell: a cache, kept
    /// out of [`Pod`] so that a failed step may leave it moved.
    near: Vec<Near>,
    steps: u64,
    parallel_min_pods: usize,
}

impl Fleet {
    /// A fleet with no pods on `routes`, under `settings` (their driving is
    /// not used: the simulator drives). Route ids must differ.
    pub fn new(settings: Settings, routes: Vec<Route>) -> Result<Fleet> {
        Fleet::with_slots(settings, routes.into_iter().map(Ok).collect())
    }

    /// A fleet on an input's routes and settings (the eval input format:
    /// [`Input::from_json_str`], [`Input::from_path`]). A route the input
    /// could not read is kept with its error, which [`Fleet::add`] gives.
    pub fn from_input(input: Input) -> Result<Fleet> {
        Fleet::with_slots(input.settings, input.routes)
    }

    fn with_slots(
        settings: Settings,
        routes: Vec<std::result::Result<Route, (String, Error)>>,
    ) -> Result<Fleet> {
        settings.validate()?;
        let mut fleet = Fleet {
            settings,
            ids: Vec::with_capacity(routes.len()),
            by_id: HashMap::with_capacity(routes.len()),
            slots: Vec::with_capacity(routes.len()),
            tracks: Vec::new(),
            pods: Vec::new(),
            next: Vec::new(),
            near: Vec::new(),
            steps: 0,
            parallel_min_pods: PARALLEL_MIN_PODS,
        };
        for route in routes {
            let (id, slot) = match route {
                Ok(route) => (route.id.clone(), Slot::Route(Box::new(route), None)),
                Err((id, error)) => (id, Slot::Broken(error)),
            };
            if fleet.by_id.contains_key(&id) {
                return Err(ErrorKind::DuplicateFleetRoute { route: id }.into());
            }
            fleet.by_id.insert(id.clone(), fleet.slots.len());
            fleet.ids.push(id);
            fleet.slots.push(slot);
        }
        Ok(fleet)
    }

    /// Puts a pod at the start of route `route_id`, at rest; its index.
    /// The route is sampled (at the settings' step) on its first pod.
    pub fn add(&mut self, route_id: &str) -> Result<usize> {
        self.add_at(route_id, 0.0, 0.0)
    }

    /// Puts a pod on route `route_id` at `s_m` with `speed_mps`; its index.
    pub fn add_at(&mut self, route_id: &str, s_m: f64, speed_mps: f64) -> Result<usize> {
        let route = *self
            .by_id
            .get(route_id)
            .ok_or_else(|| ErrorKind::UnknownFleetRoute {
                route: route_id.to_owned(),
                routes: self.ids.len(),
            })?;
        let track_index = self.track_of(route)?;
        let track = &self.tracks[track_index as usize];
        let pod_index = self.pods.len();
        let problem = if !(speed_mps.is_finite() && speed_mps >= 0.0) {
            Some(PodProblem::Negative {
                field: "speed_mps",
                value: speed_mps,
            })
        } else if !(s_m.is_finite() && (0.0..=track.length_m()).contains(&s_m)) {
            Some(PodProblem::PastEnd {
                s_m,
                length_m: track.length_m(),
            })
        } else {
            None
        };
        if let Some(problem) = problem {
            return Err(ErrorKind::PodStep {
                pod: pod_index,
                route: RouteId::from(route_id),
                step: self.steps,
                problem,
            }
            .into());
        }
        let physics = self.physics();
        let at = track.locate(s_m);
        let kinetic_j = physics.kinetic_j(&track.rows[..], at, speed_mps);
        let z_m = track.sample_value(at, |r| r.z_m);
        let mut near = Near::default();
        near.refill(track, at);
        self.near.push(near);
        self.pods.push(Pod {
            route,
            s_m,
            speed_mps,
            kinetic_j,
            z_m,
            track: track_index,
            ..Pod::default()
        });
        Ok(pod_index)
    }

    /// The index of the route's track, sampled on first use.
    fn track_of(&mut self, route: usize) -> Result<u32> {
        match &mut self.slots[route] {
            Slot::Broken(error) => Err(error.clone()),
            Slot::Route(_, Some(index)) => Ok(*index),
            Slot::Route(route, slot) => {
                let track = PodTrack::new(route, &self.settings)?;
                let index = u32::try_from(self.tracks.len()).map_err(|_| {
                    Error::from(ErrorKind::UnknownFleetRoute {
                        route: route.id.clone(),
                        routes: self.ids.len(),
                    })
                })?;
                self.tracks.push(track);
                *slot = Some(index);
                Ok(index)
            }
        }
    }

    fn physics(&self) -> Physics<'_> {
        let s = &self.settings;
        Physics::new(&s.vehicle, &s.loss_map, s.headwind_mps)
    }

    /// The simulator moved every pod: over `dt_s` it went to `s_m` and now
    /// goes at `speed_mps` (each one value per pod, or one for all).
    ///
    /// A position may go back, or past the track's end, by
    /// [`POSITION_TOLERANCE_M`] and is then held to the pod's place or the end.
    pub fn advance(&mut self, dt_s: &[f64], s_m: &[f64], speed_mps: &[f64]) -> Result<()> {
        let n = self.pods.len();
        for (field, column) in [("dt_s", dt_s), ("s_m", s_m), ("speed_mps", speed_mps)] {
            check_length(field, column, n)?;
        }
        self.run(|i, t, pod| advanced(t, pod, at(dt_s, i), at(s_m, i), at(speed_mps, i)))
    }

    /// The library moves every pod: `accel_mps2` for `dt_s` (each one value
    /// per pod, or one for all), under constant acceleration until the pod
    /// comes to rest (it does not reverse) or reaches the track's end,
    /// where it is stopped (the speed it had there is taken off at once, a
    /// braking energy: a controller brakes before the end).
    pub fn step(&mut self, dt_s: &[f64], accel_mps2: &[f64]) -> Result<()> {
        let n = self.pods.len();
        for (field, column) in [("dt_s", dt_s), ("accel_mps2", accel_mps2)] {
            check_length(field, column, n)?;
        }
        self.run(|i, t, pod| accelerated(t, pod, at(dt_s, i), at(accel_mps2, i)))
    }

    /// Every pod's motion checked and applied into `next`; swapped in only
    /// when all are good, else the first bad pod's error and no change.
    fn run<F>(&mut self, motion: F) -> Result<()>
    where
        F: Fn(usize, &PodTrack, &Pod) -> std::result::Result<step::Motion, PodProblem> + Sync,
    {
        let Fleet {
            settings,
            tracks,
            pods,
            next,
            near,
            parallel_min_pods,
            ..
        } = self;
        let physics = Physics::new(&settings.vehicle, &settings.loss_map, settings.headwind_mps);
        let tracks = &tracks[..];
        let one = |i: usize, pod: &Pod, out: &mut Pod, near: &mut Near| {
            let t = &tracks[pod.track as usize];
            motion(i, t, pod)
                .and_then(|m| physics.step(t, pod, &m, near))
                .map(|p| *out = p)
        };
        let chunk = |first: usize, pods: &[Pod], out: &mut [Pod], near: &mut [Near]| {
            for k in 0..pods.len() {
                if let (Some(p), Some(o), Some(n)) = (
                    pods.get(k + STREAM_PODS),
                    out.get(k + STREAM_PODS),
                    near.get(k + STREAM_PODS),
                ) {
                    near::prefetch_lines(p);
                    near::prefetch_lines(o);
                    near::prefetch_lines(n);
                }
                if let (Some(p), Some(n)) =
                    (pods.get(k + PREFETCH_PODS), near.get(k + PREFETCH_PODS))
                {
                    n.prefetch_next(&tracks[p.track as usize]);
                }
                if let Err(e) = one(first + k, &pods[k], &mut out[k], &mut near[k]) {
                    return Some((first + k, e));
                }
            }
            None
        };
        next.resize(pods.len(), Pod::default());
        let failed = if pods.len() >= *parallel_min_pods && rayon::current_num_threads() > 1 {
            next.par_chunks_mut(PARALLEL_CHUNK_PODS)
                .zip(pods.par_chunks(PARALLEL_CHUNK_PODS))
                .zip(near.par_chunks_mut(PARALLEL_CHUNK_PODS))
                .enumerate()
                .filter_map(|(g, ((out, pods), near))| {
                    chunk(g * PARALLEL_CHUNK_PODS, pods, out, near)
                })
                .min_by_key(|(i, _)| *i)
        } else {
            chunk(0, pods, next, near)
        };
        if let Some((pod, problem)) = failed {
            return Err(ErrorKind::PodStep {
                pod,
                route: RouteId::from(self.ids[self.pods[pod].route].as_str()),
                step: self.steps,
                problem,
            }
            .into());
        }
        std::mem::swap(&mut self.pods, &mut self.next);
        self.steps += 1;
        Ok(())
    }

    /// The number of pods.
    pub fn len(&self) -> usize {
        self.pods.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pods.is_empty()
    }

    /// The pods, by index.
    pub fn pods(&self) -> &[Pod] {
        &self.pods
    }

    /// How many advances and steps the fleet has applied (the step number
    /// an error names is this count before it).
    pub fn steps(&self) -> u64 {
        self.steps
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The routes' ids, by route index ([`Pod::route`]).
    pub fn route_ids(&self) -> &[String] {
        &self.ids
    }

    /// The id of pod `pod`'s route.
    pub fn route_id(&self, pod: usize) -> Result<&str> {
        Ok(&self.ids[self.pod(pod)?.route])
    }

    /// Pod `pod`'s sampled track.
    pub fn track(&self, pod: usize) -> Result<&Track> {
        Ok(&self.pod_track(pod)?.track)
    }

    /// The length of pod `pod`'s route, m.
    pub fn length_m(&self, pod: usize) -> Result<f64> {
        Ok(self.pod_track(pod)?.length_m())
    }

    /// Reads one value a pod into `out` (one place per pod).
    pub fn column(&self, column: Column, out: &mut [f64]) -> Result<()> {
        if out.len() != self.pods.len() {
            return Err(ErrorKind::FleetColumnLength {
                field: column.name(),
                len: out.len(),
                pods: self.pods.len(),
            }
            .into());
        }
        for (o, pod) in out.iter_mut().zip(&self.pods) {
            *o = column.of(pod);
        }
        Ok(())
    }

    /// The speed limit for pod `pod` at `s_m` on its route (clamped to it),
    /// m/s: [`crate::profile::speed_limit_squared`]'s at a sample (top speed,
    /// route and link zones, the lateral limit at the curvature there),
    /// between samples the lower of the two and no more than a zone there allows.
    pub fn speed_limit_mps(&self, pod: usize, s_m: f64) -> Result<f64> {
        let s = finite_s(s_m)?;
        Ok(self.pod_track(pod)?.speed_limit_mps(s))
    }

    /// The minimum-time profile's speed for pod `pod` at `s_m` (clamped to
    /// the route), m/s: the reference a controller may follow. Between
    /// samples v² is linear in s, as the profile accelerates.
    pub fn minimum_time_speed_mps(&self, pod: usize, s_m: f64) -> Result<f64> {
        let s = finite_s(s_m)?;
        Ok(self.pod_track(pod)?.minimum_time_speed_mps(s))
    }

    /// [`Fleet::speed_limit_mps`] for every pod at `s_m` (one per pod, or
    /// one for all), into `out`.
    pub fn speed_limits_mps(&self, s_m: &[f64], out: &mut [f64]) -> Result<()> {
        self.query(s_m, out, "speed_limit_mps", PodTrack::speed_limit_mps)
    }

    /// [`Fleet::minimum_time_speed_mps`] for every pod at `s_m` (one per
    /// pod, or one for all), into `out`.
    pub fn minimum_time_speeds_mps(&self, s_m: &[f64], out: &mut [f64]) -> Result<()> {
        self.query(
            s_m,
            out,
            "minimum_time_speed_mps",
            PodTrack::minimum_time_speed_mps,
        )
    }

    fn query(
        &self,
        s_m: &[f64],
        out: &mut [f64],
        name: &'static str,
        f: fn(&PodTrack, f64) -> f64,
    ) -> Result<()> {
        let n = self.pods.len();
        check_length("s_m", s_m, n)?;
        if out.len() != n {
            return Err(ErrorKind::FleetColumnLength {
                field: name,
                len: out.len(),
                pods: n,
            }
            .into());
        }
        for (i, o) in out.iter_mut().enumerate() {
            *o = f(self.pod_track(i)?, finite_s(at(s_m, i))?);
        }
        Ok(())
    }

    /// Sets from how many pods on a step runs in parallel (`usize::MAX`: never).
    pub fn set_parallel_min_pods(&mut self, pods: usize) {
        self.parallel_min_pods = pods;
    }

    /// Empties every pod's window, so that the next step reads the track.
    #[cfg(test)]
    fn forget_near(&mut self) {
        self.near.fill(Near::default());
    }

    fn pod(&self, pod: usize) -> Result<&Pod> {
        self.pods.get(pod).ok_or_else(|| {
            ErrorKind::UnknownPod {
                pod,
                pods: self.pods.len(),
            }
            .into()
        })
    }

    fn pod_track(&self, pod: usize) -> Result<&PodTrack> {
        Ok(&self.tracks[self.pod(pod)?.track as usize])
    }
}

fn finite_s(s_m: f64) -> Result<f64> {
    if s_m.is_finite() {
        Ok(s_m)
    } else {
        Err(ErrorKind::InvalidParameter {
            field: "s_m",
            value: s_m,
        }
        .into())
    }
}

/// An input column must have one value per pod, or one for all.
fn check_length(field: &'static str, column: &[f64], pods: usize) -> Result<()> {
    if column.len() == pods || column.len() == 1 {
        Ok(())
    } else {
        Err(ErrorKind::FleetColumnLength {
            field,
            len: column.len(),
            pods,
        }
        .into())
    }
}

/// Pod `i`'s value of a column of one value per pod, or of one for all.
#[inline(always)]
fn at(column: &[f64], i: usize) -> f64 {
    if column.len() == 1 {
        column[0]
    } else {
        column[i]
    }
}

#[cfg(test)]
mod tests;

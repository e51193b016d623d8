//! The fleet and its substation: pods dispatched on the batch's routes,
//! each drawing from its contactless supply, and the sum of their draws as
//! the substation's load.
//!
//! The load is kept as 0.1 s time-weighted means ([`LOAD_BIN_S`]) from the
//! first departure to the end of the last pod's recharge: each pod's
//! stretches of constant draw are spread over the bins they overlap, by
//! time, so the bins' energy is exact. A series of N bins covers N × 0.1 s;
//! past the last recharge inside its last bin the load is 0.
//!
//! With a network, a link may name the substation section that feeds it
//! (`"section": name`), and the load is also kept per section
//! ([`FleetLoad`]). A pod draws in the section of the link it is on: each
//! segment of its trip counts whole in the link that holds the segment's
//! middle (a segment is one step, 0.1 m by default; the model's draw is a
//! segment's mean, so there is no finer place to split it at), and its
//! recharge after arrival in its last link's. Draws on a link without a
//! section, and on routes that do not follow links, are in no section
//! (`unsectioned`). Every section's series spans the whole's bins, so in
//! each bin the sections and the unsectioned draw add up to the whole.

use std::collections::{BTreeMap, HashMap, HashSet};

use serde::Serialize;

use super::Segments;
use super::spec::{FleetSpec, SizingSpec};
use super::supercap::for_each_draw;
use crate::error::{ErrorKind, Result};
use crate::geometry::LinkStretch;

/// The width of the load's time-weighted means, s.
pub const LOAD_BIN_S: f64 = 0.1;

/// A stretch that ends this close to a bin's start (as a fraction of a bin)
/// ends at it: rounding must not add an empty bin to the series.
const EDGE_SLACK: f64 = 1e-9;

/// The windows of the rolling means, s.
const ROLLING_WINDOWS_S: [f64; 4] = [1.0, 60.0, 600.0, 3600.0];

/// When pods depart: route k at k × headway_s, or the given departures.
#[derive(Debug, Clone, PartialEq)]
pub enum Schedule {
    Headway {
        headway_s: f64,
    },
    Given {
        /// Each route's departure times, s.
        by_route: HashMap<String, Vec<f64>>,
        /// The routes in the order the departures name them, for the error
        /// that names the first unknown one.
        order: Vec<String>,
        start_s: f64,
    },
}

impl Schedule {
    pub fn new(fleet: &FleetSpec) -> Schedule {
        let Some(departures) = &fleet.departures else {
            return Schedule::Headway {
                headway_s: fleet.headway_s,
            };
        };
        let mut by_route: HashMap<String, Vec<f64>> = HashMap::new();
        for d in departures {
            by_route.entry(d.route.clone()).or_default().push(d.t_s);
        }
        let start_s = departures
            .iter()
            .map(|d| d.t_s)
            .reduce(f64::min)
            .unwrap_or(0.0);
        Schedule::Given {
            by_route,
            order: departures.iter().map(|d| d.route.clone()).collect(),
            start_s,
        }
    }

    /// The first departure, s: where the load series starts.
    pub fn start_s(&self) -> f64 {
        match self {
            Schedule::Headway { .. } => 0.0,
            Schedule::Given { start_s, .. } => *start_s,
        }
    }

    /// The departures, s, of the route at `index` in the batch with id `route_id`.
    pub fn departures(&self, index: usize, route_id: &str) -> Vec<f64> {
        match self {
            Schedule::Headway { headway_s } => vec![index as f64 * headway_s],
            Schedule::Given { by_route, .. } => by_route.get(route_id).cloned().unwrap_or_default(),
        }
    }

    /// Whether departures name routes, so the batch's ids must be kept to check them.
    pub fn names_routes(&self) -> bool {
        matches!(self, Schedule::Given { .. })
    }

    /// An error naming the first departure whose route is not among `known`.
    pub fn check_routes(&self, known: &HashSet<String>) -> Result<()> {
        if let Schedule::Given { order, .. } = self
            && let Some((index, route)) =
                order.iter().enumerate().find(|(_, r)| !known.contains(*r))
        {
            return Err(ErrorKind::UnknownDepartureRoute {
                index,
                route: route.clone(),
            }
            .into());
        }
        Ok(())
    }
}

/// One pod's draw from the supply, as energy per bin of the series, from
/// the bin it departs in.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PodLoad {
    pub first_bin: usize,
    pub energy_j: Vec<f64>,
    /// The end of its recharge, s from the series' start.
    pub end_s: f64,
}

#[cfg(test)]
impl PodLoad {
    /// Adds `power_w` from `x0_s` to `x1_s` (from the series' start), found
    /// by its bins: the tests' reference for [`pod_load`]'s one pass.
    fn add(&mut self, x0_s: f64, x1_s: f64, power_w: f64) {
        if !(x1_s > x0_s) || power_w == 0.0 {
            return;
        }
        let w = LOAD_BIN_S;
        let k0 = ((x0_s / w).floor() as usize).max(self.first_bin);
        let mut k1 = ((x1_s / w).floor() as usize).max(k0);
        if k1 > k0 && x1_s - k1 as f64 * w <= EDGE_SLACK * w {
            k1 -= 1;
        }
        let need = k1 + 1 - self.first_bin;
        if self.energy_j.len() < need {
            self.energy_j.resize(need, 0.0);
        }
        let bins = &mut self.energy_j[k0 - self.first_bin..need];
        if k0 == k1 {
            bins[0] += power_w * (x1_s - x0_s);
            return;
        }
        let last = bins.len() - 1;
        bins[0] += power_w * ((k0 + 1) as f64 * w - x0_s);
        for b in &mut bins[1..last] {
            *b += power_w * w;
        }
        bins[last] += power_w * (x1_s - k1 as f64 * w).min(w);
    }
}

/// The draw of a pod departing `departure_s` after the series' start on a
/// route of `segments`: s(t) / supply.efficiency over the trip, then the
/// stop's recharge.
pub fn pod_load(segments: &Segments<'_>, spec: &SizingSpec, departure_s: f64) -> PodLoad {
    pod_load_of(segments, spec, departure_s, |_| true)
}

/// [`pod_load`] of only the segments `keep` takes, by index (the recharge
/// after arrival is index `segments.len()`); the bins past the others are 0.
fn pod_load_of(
    segments: &Segments<'_>,
    spec: &SizingSpec,
    departure_s: f64,
    keep: impl Fn(usize) -> bool,
) -> PodLoad {
    let departure_s = departure_s.max(0.0);
    let first_bin = (departure_s / LOAD_BIN_S).floor() as usize;
    let mut bins = Binner {
        energy_j: Vec::with_capacity((segments.time_s() / LOAD_BIN_S) as usize + 2),
        bin: first_bin,
        edge_s: (first_bin + 1) as f64 * LOAD_BIN_S,
        sum_j: 0.0,
    };
    let mut end_s = departure_s + segments.time_s();
    // the stretches come in order and mostly inside one bin: each is split
    // at the bins' edges as it passes them, no lookup per stretch
    for_each_draw(segments, spec, |i, a, b, p| {
        if !keep(i) {
            return;
        }
        let (mut x0, x1) = (departure_s + a, departure_s + b);
        while x1 > bins.edge_s + EDGE_SLACK * LOAD_BIN_S {
            if x0 < bins.edge_s {
                bins.sum_j += p * (bins.edge_s - x0);
                x0 = bins.edge_s;
            }
            bins.close();
        }
        if x1 > x0 {
            bins.sum_j += p * (x1 - x0);
        }
        end_s = end_s.max(x1);
    });
    bins.energy_j.push(bins.sum_j);
    // no bin past the last one holding any of the pod's time
    while bins.energy_j.len() > 1
        && bins.energy_j.last() == Some(&0.0)
        && (first_bin + bins.energy_j.len() - 1) as f64 * LOAD_BIN_S
            >= end_s - EDGE_SLACK * LOAD_BIN_S
    {
        bins.energy_j.pop();
    }
    PodLoad {
        first_bin,
        energy_j: bins.energy_j,
        end_s,
    }
}

/// The section each segment of a route's trip draws in (see the module
/// docs), and its recharge after arrival.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionMap {
    names: Vec<String>,
    /// Per segment, then the recharge: a place in `names`, or [`NO_SECTION`].
    of_draw: Vec<u32>,
}

const NO_SECTION: u32 = u32::MAX;

impl SectionMap {
    /// The sections of `segments` on a route whose links lie along
    /// `stretches`; `None` when no link has a section (all is unsectioned).
    pub fn new(stretches: &[LinkStretch], segments: &Segments<'_>) -> Option<SectionMap> {
        if stretches.iter().all(|l| l.section.is_none()) {
            return None;
        }
        let mut names: Vec<String> = Vec::new();
        let codes: Vec<u32> = stretches
            .iter()
            .map(|l| match &l.section {
                None => NO_SECTION,
                Some(name) => match names.iter().position(|n| n == name) {
                    Some(k) => k as u32,
                    None => {
                        names.push(name.clone());
                        (names.len() - 1) as u32
                    }
                },
            })
            .collect();
        let mut of_draw = Vec::with_capacity(segments.len() + 1);
        let mut link = 0;
        for seg in segments.iter() {
            let middle_m = seg.s0_m + 0.5 * seg.ds_m;
            // the segments come in order along s: the link only moves on
            while link + 1 < stretches.len() && middle_m >= stretches[link].end_m {
                link += 1;
            }
            of_draw.push(codes[link]);
        }
        of_draw.push(codes.last().copied().unwrap_or(NO_SECTION));
        Some(SectionMap { names, of_draw })
    }

    /// The sections in the order the route meets them.
    pub fn names(&self) -> &[String] {
        &self.names
    }
}

/// One pod's draw, and the same split by section when its route has any.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PodDraw {
    pub whole: PodLoad,
    /// Each section the pod passes (`None`: links with no section) and its
    /// draw there; empty when its route has no section, all of it unsectioned.
    pub by_section: Vec<(Option<String>, PodLoad)>,
}

/// A pod's draw ([`pod_load`]), split by `sections` when given.
pub fn pod_draw(
    segments: &Segments<'_>,
    spec: &SizingSpec,
    departure_s: f64,
    sections: Option<&SectionMap>,
) -> PodDraw {
    let whole = pod_load(segments, spec, departure_s);
    let Some(map) = sections else {
        return PodDraw {
            whole,
            by_section: Vec::new(),
        };
    };
    let codes = (0..map.names.len() as u32).chain([NO_SECTION]);
    let by_section = codes
        .filter(|c| map.of_draw.contains(c))
        .map(|c| {
            let part = pod_load_of(segments, spec, departure_s, |i| map.of_draw[i] == c);
            let name = map.names.get(c as usize).cloned();
            (name, part)
        })
        .collect();
    PodDraw { whole, by_section }
}

/// A pod's bins, filled in time order.
struct Binner {
    energy_j: Vec<f64>,
    /// The bin being filled, its end, and its energy so far.
    bin: usize,
    edge_s: f64,
    sum_j: f64,
}

impl Binner {
    #[inline(always)]
    fn close(&mut self) {
        self.energy_j.push(self.sum_j);
        self.sum_j = 0.0;
        self.bin += 1;
        self.edge_s = (self.bin + 1) as f64 * LOAD_BIN_S;
    }
}

/// The substation's load: the pods' draws summed, per bin.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LoadSeries {
    /// The first departure, s.
    pub start_s: f64,
    energy_j: Vec<f64>,
    end_s: f64,
    pods: usize,
}

/// The substation's figures: the whole load's, and each section's.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FleetFigures {
    #[serde(flatten)]
    pub load: LoadFigures,
    /// Each section's load by its name, over the whole's time ({} when no
    /// link has a section).
    pub sections: BTreeMap<String, LoadFigures>,
    /// The draw on links without a section and on routes that do not follow
    /// links; None when no link has a section (then it is the whole).
    pub unsectioned: Option<LoadFigures>,
}

/// The figures of a load, under the names the output gives them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoadFigures {
    /// The pods that drew in it.
    pub pods: usize,
    /// The first departure, s.
    pub start_s: f64,
    /// From the first departure to the end of the last recharge, in whole bins, s.
    pub duration_s: f64,
    /// The largest 0.1 s mean, W.
    pub peak_load_w: f64,
    /// The largest rolling mean over each window; None when the window is
    /// longer than the series, W.
    pub rolling_mean_1s_w: Option<f64>,
    pub rolling_mean_60s_w: Option<f64>,
    pub rolling_mean_600s_w: Option<f64>,
    pub rolling_mean_3600s_w: Option<f64>,
    /// The RMS of the 0.1 s means, W.
    pub rms_load_w: f64,
    pub mean_load_w: f64,
    /// mean / peak; None without a load.
    pub load_factor: Option<f64>,
    /// The mean load × 3600 s, J.
    pub energy_per_hour_j: f64,
}

impl LoadSeries {
    pub fn new(start_s: f64) -> LoadSeries {
        LoadSeries {
            start_s,
            ..LoadSeries::default()
        }
    }

    /// Adds a pod's draw.
    pub fn add(&mut self, pod: &PodLoad) {
        let need = pod.first_bin + pod.energy_j.len();
        if self.energy_j.len() < need {
            self.energy_j.resize(need, 0.0);
        }
        for (mine, e) in self.energy_j[pod.first_bin..need]
            .iter_mut()
            .zip(&pod.energy_j)
        {
            *mine += e;
        }
        self.end_s = self.end_s.max(pod.end_s);
        self.pods += 1;
    }

    /// The series' energy per bin, from the first departure to the bin of
    /// the last recharge's end.
    fn bins(&self) -> Vec<f64> {
        self.bins_until(self.end_s)
    }

    /// The same to the bin of `end_s` at least, s from the series' start.
    fn bins_until(&self, end_s: f64) -> Vec<f64> {
        let end_s = end_s.max(self.end_s);
        let n = (end_s / LOAD_BIN_S - EDGE_SLACK).ceil().max(0.0) as usize;
        let mut e = self.energy_j.clone();
        e.resize(n.max(e.len()), 0.0);
        e
    }

    /// `(t_s, load_w)` of each bin, the time at its start.
    pub fn rows(&self) -> Vec<(f64, f64)> {
        self.bins()
            .iter()
            .enumerate()
            .map(|(k, e)| (self.start_s + k as f64 * LOAD_BIN_S, e / LOAD_BIN_S))
            .collect()
    }

    pub fn figures(&self) -> LoadFigures {
        self.figures_until(self.end_s)
    }

    /// The figures over the bins to `end_s` at least (a section's over the whole's).
    fn figures_until(&self, end_s: f64) -> LoadFigures {
        let loads: Vec<f64> = self
            .bins_until(end_s)
            .iter()
            .map(|e| e / LOAD_BIN_S)
            .collect();
        load_figures(&loads, self.start_s, self.pods)
    }
}

/// The substation's load, whole and per section (see the module docs).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FleetLoad {
    pub whole: LoadSeries,
    pub sections: BTreeMap<String, LoadSeries>,
    /// The draw in no section; kept from the first pod that draws in a
    /// section (before it, all of the whole), None while none has.
    pub unsectioned: Option<LoadSeries>,
}

impl FleetLoad {
    pub fn new(start_s: f64) -> FleetLoad {
        FleetLoad {
            whole: LoadSeries::new(start_s),
            ..FleetLoad::default()
        }
    }

    /// Adds a pod's draw, to the whole and to the sections it passes.
    pub fn add(&mut self, pod: &PodDraw) {
        if !pod.by_section.is_empty() && self.unsectioned.is_none() {
            self.unsectioned = Some(self.whole.clone());
        }
        self.whole.add(&pod.whole);
        if pod.by_section.is_empty() {
            if let Some(none) = &mut self.unsectioned {
                none.add(&pod.whole);
            }
            return;
        }
        let start_s = self.whole.start_s;
        for (name, part) in &pod.by_section {
            let series = match name {
                Some(name) => self
                    .sections
                    .entry(name.clone())
                    .or_insert_with(|| LoadSeries::new(start_s)),
                None => self
                    .unsectioned
                    .get_or_insert_with(|| LoadSeries::new(start_s)),
            };
            series.add(part);
        }
    }

    /// `(t_s, load_w)` of each bin of the whole.
    pub fn rows(&self) -> Vec<(f64, f64)> {
        self.whole.rows()
    }

    /// `load_w` of each bin of the whole (as [`FleetLoad::rows`] has them)
    /// in the section `name` (None: in no section); None for a section no
    /// pod passed.
    pub fn section_loads_w(&self, name: Option<&str>) -> Option<Vec<f64>> {
        let series = match name {
            Some(name) => self.sections.get(name)?,
            None => match &self.unsectioned {
                Some(series) => series,
                None => &self.whole,
            },
        };
        Some(
            series
                .bins_until(self.whole.end_s)
                .iter()
                .map(|e| e / LOAD_BIN_S)
                .collect(),
        )
    }

    pub fn figures(&self) -> FleetFigures {
        let end_s = self.whole.end_s;
        FleetFigures {
            load: self.whole.figures(),
            sections: self
                .sections
                .iter()
                .map(|(name, series)| (name.clone(), series.figures_until(end_s)))
                .collect(),
            unsectioned: self.unsectioned.as_ref().map(|s| s.figures_until(end_s)),
        }
    }
}

/// The figures of a load given as 0.1 s means.
fn load_figures(loads_w: &[f64], start_s: f64, pods: usize) -> LoadFigures {
    let n = loads_w.len();
    let peak = loads_w.iter().copied().fold(0.0, f64::max);
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    let (mut sum, mut squares) = (0.0, 0.0);
    for &p in loads_w {
        sum += p;
        squares += p * p;
        prefix.push(sum);
    }
    let rolling = |window_s: f64| {
        let m = (window_s / LOAD_BIN_S).round() as usize;
        (m <= n).then(|| {
            (0..=n - m)
                .map(|k| prefix[k + m] - prefix[k])
                .fold(f64::NEG_INFINITY, f64::max)
                / m as f64
        })
    };
    let [r1, r60, r600, r3600] = ROLLING_WINDOWS_S.map(rolling);
    let mean = if n > 0 { sum / n as f64 } else { 0.0 };
    LoadFigures {
        pods,
        start_s,
        duration_s: n as f64 * LOAD_BIN_S,
        peak_load_w: peak,
        rolling_mean_1s_w: r1,
        rolling_mean_60s_w: r60,
        rolling_mean_600s_w: r600,
        rolling_mean_3600s_w: r3600,
        rms_load_w: if n > 0 {
            (squares / n as f64).sqrt()
        } else {
            0.0
        },
        mean_load_w: mean,
        load_factor: (peak > 0.0).then(|| mean / peak),
        energy_per_hour_j: mean * 3600.0,
    }
}

#[cfg(test)]
mod tests {
    use approx::assert_relative_eq;

    use super::super::testing::trapezoid;
    use super::*;
    use crate::sizing::spec::SupplySpec;
    use crate::sizing::{Departure, supercap_figures};

    #[test]
    fn rolling_means_of_a_constant_are_it() {
        // 100 s of 7 W
        let f = load_figures(&[7.0; 1000], 0.0, 1);
        assert_relative_eq!(f.peak_load_w, 7.0);
        assert_relative_eq!(f.rolling_mean_1s_w.unwrap(), 7.0, max_relative = 1e-12);
        assert_relative_eq!(f.rolling_mean_60s_w.unwrap(), 7.0, max_relative = 1e-12);
        assert_eq!(
            (f.rolling_mean_600s_w, f.rolling_mean_3600s_w),
            (None, None)
        );
        assert_relative_eq!(f.rms_load_w, 7.0, max_relative = 1e-12);
        assert_relative_eq!(f.load_factor.unwrap(), 1.0, max_relative = 1e-12);
        assert_relative_eq!(f.energy_per_hour_j, 7.0 * 3600.0, max_relative = 1e-12);
        assert_relative_eq!(f.duration_s, 100.0, max_relative = 1e-12);
        // a window the series' length has one place
        let f = load_figures(&[7.0; 6000], 0.0, 1);
        assert_relative_eq!(f.rolling_mean_600s_w.unwrap(), 7.0, max_relative = 1e-12);
        // a rise inside the series: the 1 s window finds the loaded second
        let mut loads = vec![1.0; 100];
        loads[40..50].fill(11.0);
        let f = load_figures(&loads, 0.0, 1);
        assert_relative_eq!(f.rolling_mean_1s_w.unwrap(), 11.0, max_relative = 1e-12);
        assert_eq!(f.rolling_mean_60s_w, None);
    }

    #[test]
    fn a_stretch_spreads_over_its_bins_by_time() {
        let mut pod = PodLoad {
            first_bin: 2,
            ..PodLoad::default()
        };
        pod.add(0.25, 0.55, 10.0);
        assert_eq!(pod.energy_j.len(), 4);
        for (got, want) in pod.energy_j.iter().zip([0.5, 1.0, 1.0, 0.5]) {
            assert_relative_eq!(*got, want, max_relative = 1e-9);
        }
        // ending on a bin's edge adds no bin
        pod.add(0.55, 0.6, 10.0);
        assert_eq!(pod.energy_j.len(), 4);
        assert_relative_eq!(pod.energy_j[3], 1.0, max_relative = 1e-9);
    }

    /// The hand trapezoid with S = 500 W (efficiency 1): a pod draws S from
    /// 0.4 s (where P_dc passes S) through braking and the recharge, so its
    /// peak is S; trips apart the fleet's peak is one pod's, overlapping it is two.
    #[test]
    fn headway_overlap_peak_loads() {
        let spec = |headway_s: f64| SizingSpec {
            supply: SupplySpec {
                max_power_w: 500.0,
                efficiency: 1.0,
            },
            fleet: FleetSpec {
                headway_s,
                departures: None,
            },
            ..SizingSpec::default()
        };
        let tr = trapezoid(0.1);
        let segs = Segments::of(&tr, "t").unwrap();
        let sc = supercap_figures(&segs, &spec(0.0)).unwrap();
        let busy_s = 30.0 + sc.recharge_time_s.unwrap();
        let fleet = |headway_s: f64, pods: usize| {
            let sp = spec(headway_s);
            let schedule = Schedule::new(&sp.fleet);
            let mut series = LoadSeries::new(schedule.start_s());
            for k in 0..pods {
                for dep in schedule.departures(k, "t") {
                    series.add(&pod_load(&segs, &sp, dep - schedule.start_s()));
                }
            }
            series.figures()
        };
        let one = fleet(0.0, 1);
        assert_relative_eq!(one.peak_load_w, 500.0, max_relative = 1e-9);
        let apart = fleet((busy_s / 10.0).ceil() * 10.0 + 10.0, 4);
        assert_eq!(apart.pods, 4);
        assert_relative_eq!(apart.peak_load_w, one.peak_load_w, max_relative = 1e-9);
        let overlapping = fleet(5.0, 2);
        assert_relative_eq!(
            overlapping.peak_load_w,
            2.0 * one.peak_load_w,
            max_relative = 1e-9
        );
        // the energy is each pod's, however they overlap
        let per_pod = one.mean_load_w * one.duration_s;
        assert_relative_eq!(
            overlapping.mean_load_w * overlapping.duration_s,
            2.0 * per_pod,
            max_relative = 1e-9
        );
        assert_relative_eq!(
            one.duration_s,
            (busy_s / 0.1).ceil() * 0.1,
            max_relative = 1e-9
        );
        // without a supercapacitor the pod draws max(P_dc, 0): the peak P_dc
        let none = SizingSpec {
            supercapacitor: None,
            ..spec(0.0)
        };
        let mut series = LoadSeries::new(0.0);
        series.add(&pod_load(&segs, &none, 0.0));
        let f = series.figures();
        // the ramp's last segment, 1100 × 9.95 / 0.9, is 0.1 s: one bin
        assert_relative_eq!(f.peak_load_w, 1100.0 * 9.95 / 0.9, max_relative = 1e-9);
    }

    /// The one-pass binning is the stretches added one by one, each by its
    /// bins, for departures on and off the bins' grid, with and without a
    /// supercapacitor.
    #[test]
    fn pod_load_is_its_stretches_binned() {
        let tr = trapezoid(0.03);
        let segs = Segments::of(&tr, "t").unwrap();
        for spec in [
            SizingSpec::default(),
            SizingSpec {
                supercapacitor: None,
                ..SizingSpec::default()
            },
        ] {
            for dep in [0.0, 0.1, 3.37, 12.05] {
                let fast = pod_load(&segs, &spec, dep);
                let mut slow = PodLoad {
                    first_bin: (dep / LOAD_BIN_S).floor() as usize,
                    energy_j: Vec::new(),
                    end_s: 0.0,
                };
                for_each_draw(&segs, &spec, |_, a, b, p| slow.add(dep + a, dep + b, p));
                assert_eq!(fast.first_bin, slow.first_bin);
                // the reference adds no bins for a draw of 0 (braking without an SC)
                let n = fast.energy_j.len().max(slow.energy_j.len());
                let bin = |e: &[f64], k: usize| e.get(k).copied().unwrap_or(0.0);
                for k in 0..n {
                    let (f, s) = (bin(&fast.energy_j, k), bin(&slow.energy_j, k));
                    assert!(
                        (f - s).abs() <= 1e-9 * s.abs().max(1.0),
                        "{dep} #{k}: {f} vs {s}"
                    );
                }
                // and none past the pod's end
                assert!(
                    (fast.first_bin + fast.energy_j.len()) as f64 * LOAD_BIN_S
                        < fast.end_s + LOAD_BIN_S + 1e-9
                );
                let total = |e: &[f64]| e.iter().sum::<f64>();
                assert_relative_eq!(
                    total(&fast.energy_j),
                    total(&slow.energy_j),
                    max_relative = 1e-12
                );
            }
        }
    }

    fn stretch(section: Option<&str>, start_m: f64, end_m: f64) -> LinkStretch {
        LinkStretch {
            link_id: format!("{start_m}"),
            section: section.map(str::to_owned),
            start_m,
            end_m,
        }
    }

    /// The trapezoid (50 m of ramp from s = 0, 100 m of cruise, 50 m of
    /// braking) on three links: "a" to 50.25 m, none to 150 m, "b" after.
    /// A segment counts where its middle is, the recharge in the last link's
    /// section, and the parts add up to the pod's draw in every bin.
    #[test]
    fn a_pod_draws_in_the_section_of_each_segments_middle() {
        let tr = trapezoid(0.1);
        let segs = Segments::of(&tr, "t").unwrap();
        let links = [
            stretch(Some("a"), 0.0, 50.25),
            stretch(None, 50.25, 150.0),
            stretch(Some("b"), 150.0, 200.0),
        ];
        let map = SectionMap::new(&links, &segs).unwrap();
        assert_eq!(map.names(), ["a", "b"]);
        assert_eq!(map.of_draw.len(), segs.len() + 1);
        // the first cruise segment [50, 51) has its middle in the unsectioned link
        let first_cruise = 100;
        assert_relative_eq!(segs.get(first_cruise).s0_m, 50.0, max_relative = 1e-9);
        assert_eq!(map.of_draw[first_cruise - 1], 0);
        assert_eq!(map.of_draw[first_cruise], NO_SECTION);
        assert_eq!(map.of_draw[segs.len()], 1);
        // no section at all: none to keep
        let plain = [stretch(None, 0.0, 100.0), stretch(None, 100.0, 200.0)];
        assert_eq!(SectionMap::new(&plain, &segs), None);

        // S = 500 W: the pod draws its limit from 0.4 s to past arrival
        let spec = SizingSpec {
            supply: SupplySpec {
                max_power_w: 500.0,
                efficiency: 1.0,
            },
            ..SizingSpec::default()
        };
        let pod = pod_draw(&segs, &spec, 3.37, Some(&map));
        let names: Vec<Option<&str>> = pod.by_section.iter().map(|(n, _)| n.as_deref()).collect();
        assert_eq!(names, [Some("a"), Some("b"), None]);
        let bin = |e: &[f64], k: usize| e.get(k).copied().unwrap_or(0.0);
        for k in 0..pod.whole.energy_j.len() {
            let parts: f64 = pod
                .by_section
                .iter()
                .map(|(_, p)| {
                    assert_eq!(p.first_bin, pod.whole.first_bin);
                    bin(&p.energy_j, k)
                })
                .sum();
            let whole = pod.whole.energy_j[k];
            assert!(
                (parts - whole).abs() <= 1e-9 * whole.max(1.0),
                "#{k}: {parts} vs {whole}"
            );
        }
        // "a" is the ramp's 10 s: P_dc = 1100 vm / 0.9 up to 0.4 s, where it
        // passes S, then S; "b" the braking from 20 s, the deficit still
        // above 0, and the recharge, at S
        let energy = |e: &[f64]| e.iter().sum::<f64>();
        let sc = supercap_figures(&segs, &spec).unwrap();
        let busy_s = 30.0 + sc.recharge_time_s.unwrap();
        let in_a = energy(&pod.by_section[0].1.energy_j);
        let below_s_j = 1100.0 * (0.05 + 0.15 + 0.25 + 0.35) / 0.9 * 0.1;
        assert_relative_eq!(in_a, below_s_j + 500.0 * 9.6, max_relative = 1e-9);
        let in_b = energy(&pod.by_section[1].1.energy_j);
        assert_relative_eq!(in_b, 500.0 * (busy_s - 20.0), max_relative = 1e-9);
        assert_relative_eq!(
            energy(&pod.by_section[2].1.energy_j),
            500.0 * 10.0,
            max_relative = 1e-9
        );
    }

    #[test]
    fn departures_name_known_routes() {
        let fleet = FleetSpec {
            headway_s: 30.0,
            departures: Some(vec![
                Departure {
                    route: "a".into(),
                    t_s: 5.0,
                },
                Departure {
                    route: "b".into(),
                    t_s: 2.0,
                },
                Departure {
                    route: "a".into(),
                    t_s: 9.0,
                },
            ]),
        };
        let s = Schedule::new(&fleet);
        assert_eq!(s.start_s(), 2.0);
        assert_eq!(s.departures(0, "a"), vec![5.0, 9.0]);
        assert_eq!(s.departures(0, "c"), Vec::<f64>::new());
        let known: HashSet<String> = ["a".to_owned()].into();
        let err = s.check_routes(&known).unwrap_err();
        assert_eq!(
            err.to_string(),
            "sizing: fleet.departures[1]: route \"b\" is not a route of the batch"
        );
        assert_eq!(err.field(), Some("fleet.departures"));
    }
}

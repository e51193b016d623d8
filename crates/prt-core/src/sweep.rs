//! Routes that share a start, evaluated one after another so that each goes
//! on from the work of the one before.
//!
//! The routes from one station of a network all begin along its
//! shortest-path tree. Spaced from the start ([`Spacing::FromStart`]), their
//! samples are the same up to where their paths part, and so are the speed
//! limit there, the minimum-time profile's forward pass, its backward pass
//! short of the braking before the earlier route's end, and the power
//! loop's sums. A batch therefore sorts a station's routes by their links
//! (the tree depth first, so each route follows one that shares much with
//! it) and, for each route:
//!
//! - keeps the previous route's samples up to the last one before its
//!   first link of its own, and samples only from there
//!   ([`Sampled`] says why that gives the same columns);
//! - goes on with the forward pass from there;
//! - runs the backward pass from its own end until a value comes out equal,
//!   bit for bit, to the previous profile's at a sample where the forward
//!   pass is shared: from there down the recursion gives the previous
//!   values again;
//! - restarts the power loop from the running values saved at the start of
//!   the last block before any of that (and before the yaw window reaches
//!   either route's end).
//!
//! Every number is formed by the same operations in the same order as
//! evaluating the route alone, so the summary is the same bit for bit (a
//! test holds every station pair of generated networks to that); only less
//! of it is computed.

use std::cell::RefCell;
use std::sync::Arc;

use crate::error::Result;
use crate::evaluate::Settings;
use crate::geometry::{Geometry, Link, Route, Sampled, Spacing, Track};
use crate::memory::{self, MemoryBudget, RETAINED_SAMPLES};
use crate::power::{self, BLOCK, Loop, Running, Summary};
use crate::profile;

/// A route longer than this many samples is evaluated on its own: the
/// sweep's columns (some ten a sample, kept while a run lasts) would grow
/// to its size, and the stretch it shares with another route is a small
/// part of it.
pub(crate) const MAX_SWEPT_SAMPLES: usize = RETAINED_SAMPLES / 4;

/// What the sweep keeps from route to route, each column overwritten from
/// where the next route differs: the track, what its sampling left, the
/// squared speed limits, the forward pass, the profile, and the power
/// loop's running values at each block's start.
#[derive(Default)]
pub(crate) struct Sweep {
    track: Track,
    sampled: Sampled,
    limit2: Vec<f64>,
    forward: Vec<f64>,
    v2: Vec<f64>,
    at_blocks: Vec<Running>,
    /// The previous route's links and top speed.
    links: Vec<Arc<Link>>,
    max_speed_mps: Option<f64>,
    /// Whether all of that is there (false at the start, and after a route
    /// that failed before its profile was done).
    kept: bool,
    /// Segments the power loop ran, and segments of the routes swept.
    #[cfg(test)]
    run_segments: usize,
    #[cfg(test)]
    all_segments: usize,
}

impl Sweep {
    /// Forgets the previous route: the next one is evaluated whole.
    pub(crate) fn forget(&mut self) {
        self.kept = false;
        self.sampled.clear();
        self.at_blocks.clear();
    }

    /// The summary of `route` driven in minimum time, as
    /// [`crate::evaluate_route`] gives it, bit for bit.
    pub(crate) fn summary(
        &mut self,
        route: &Route,
        settings: &Settings,
        budget: Option<&MemoryBudget>,
    ) -> Result<Summary> {
        settings.validate()?;
        let links: &[Arc<Link>] = match &route.geometry {
            Geometry::Chain(links) => links,
            _ => &[],
        };
        let spacing = route.minimum_time_spacing();
        // the parts the previous route began with too
        let same_start = self.kept
            && spacing == Spacing::FromStart
            && route.max_speed_mps.map(f64::to_bits) == self.max_speed_mps.map(f64::to_bits);
        let shared_links = if same_start {
            links
                .iter()
                .zip(&self.links)
                // the same link, not only the same id: a batch may hold
                // routes of several networks
                .take_while(|(a, b)| Arc::ptr_eq(a, b) || a == b)
                .count()
        } else {
            0
        };
        let prepared = self.sampled.prepare(route, shared_links)?;
        let samples = prepared.sample_count(settings.step_m)?;
        if samples > MAX_SWEPT_SAMPLES {
            self.forget();
            let driving = crate::Driving::MinimumTime;
            return crate::evaluate::evaluate_within(route, settings, &driving, false, budget)
                .map(|e| e.summary);
        }
        let _held = budget.map(|b| b.take(memory::working_bytes(samples as u64, false)));
        // from here the previous route's columns are being overwritten
        self.kept = false;
        let n_prev = self.sampled.segments();
        if let Err(e) = prepared.sample_for_summary_keeping(
            settings.step_m,
            spacing,
            &mut self.track,
            &mut self.sampled,
            shared_links,
        ) {
            self.forget();
            return Err(e);
        }
        self.sampled.keep_parts(prepared);
        // samples before `unchanged` and the segments between them are the
        // previous route's, and so are their squared speed limits
        let unchanged = self.sampled.unchanged();
        self.links.truncate(shared_links);
        self.links.extend(links[shared_links..].iter().cloned());
        self.max_speed_mps = route.max_speed_mps;
        let limits = &settings.limits;
        limits.validate()?;
        let track = &self.track;
        profile::speed_limit_squared_from(track, limits, &mut self.limit2, unchanged);
        let n = track.segment_count();
        let n_prev = if unchanged > 0 { n_prev } else { 0 };
        let first_new_v2 = profile::minimum_time_after(
            track,
            &self.limit2,
            limits,
            unchanged.min(n_prev).min(n),
            &mut self.forward,
            &mut self.v2,
        );
        self.kept = true;

        let k = Loop::new(
            track,
            &settings.vehicle,
            &settings.loss_map,
            settings.headwind_mps,
        )
        .inspect_err(|_| self.at_blocks.clear())?;
        // the segments whose every input is the previous route's: both
        // speeds, both elevations, the curvatures, and the yaw window's
        // headings, away from either route's end where the window is clipped
        let reach = k.yaw_reach();
        let same = [
            first_new_v2.saturating_sub(1),
            unchanged.saturating_sub(reach + 2),
            n.saturating_sub(reach + 2),
            n_prev.saturating_sub(reach + 2),
        ]
        .into_iter()
        .min()
        .unwrap_or(0);
        let block = (same / BLOCK).min(self.at_blocks.len().saturating_sub(1));
        let resume = if block > 0 {
            let at = self.at_blocks[block];
            self.at_blocks.truncate(block);
            Some((block * BLOCK, at))
        } else {
            self.at_blocks.clear();
            None
        };
        #[cfg(test)]
        {
            self.all_segments += n;
            self.run_segments += n - resume.map_or(0, |(first, _)| first);
        }
        power::evaluate_squared_from(&k, &self.v2[..n + 1], resume, &mut self.at_blocks)
    }
}

thread_local! {
    static SWEEP: RefCell<Sweep> = RefCell::default();
}

/// The most samples whose columns a thread's sweep keeps after a run
/// (about 6 km at the default step, some 5 MB): a run's last route is not
/// needed after it, and a thread that swept long routes once should not
/// hold their columns for good.
const KEPT_AFTER_RUN_SAMPLES: usize = RETAINED_SAMPLES / 16;

/// Runs `work` with this thread's sweep, forgotten before and after (so
/// the last route's prepared links go); its buffers go too if they grew
/// past [`KEPT_AFTER_RUN_SAMPLES`].
pub(crate) fn with_sweep<T>(work: impl FnOnce(&mut Sweep) -> T) -> T {
    SWEEP.with(|sweep| {
        let mut sweep = sweep.borrow_mut();
        sweep.forget();
        let out = work(&mut sweep);
        sweep.forget();
        if sweep.v2.capacity() > KEPT_AFTER_RUN_SAMPLES {
            *sweep = Sweep::default();
        }
        out
    })
}

/// The key a route is swept by: its links' ids, if it follows links.
fn links_of(route: &Route) -> Option<Vec<&str>> {
    match &route.geometry {
        Geometry::Chain(links) => Some(links.iter().map(|l| l.id.as_str()).collect()),
        _ => None,
    }
}

/// The order a batch evaluates `routes` in: runs of indices, each run
/// evaluated in order on one thread. Routes that `sweepable` admits and that
/// follow links are grouped by their first link (as they come: a station's
/// pairs come together), sorted by their links within a group, and cut
/// into runs of at most `max_run`; every other route is a run of its own.
pub(crate) fn runs(
    routes: &[std::result::Result<Route, (String, crate::Error)>],
    sweepable: impl Fn(&Route) -> bool,
    max_run: usize,
) -> Runs {
    let keys: Vec<Option<Vec<&str>>> = routes
        .iter()
        .map(|r| match r {
            Ok(route) if sweepable(route) => links_of(route).filter(|k| !k.is_empty()),
            _ => None,
        })
        .collect();
    let mut out = Runs {
        order: Vec::with_capacity(routes.len()),
        ends: Vec::new(),
    };
    let mut k = 0;
    while k < routes.len() {
        let Some(first) = keys[k].as_ref().map(|key| key[0]) else {
            out.order.push(k);
            out.ends.push(out.order.len());
            k += 1;
            continue;
        };
        let end = (k..routes.len())
            .find(|&j| keys[j].as_ref().is_none_or(|key| key[0] != first))
            .unwrap_or(routes.len());
        let from = out.order.len();
        out.order.extend(k..end);
        // depth first over the links: each route after the one it shares most with
        out.order[from..].sort_by(|&a, &b| keys[a].cmp(&keys[b]));
        let run = max_run.max(1);
        out.ends.extend(
            (from.saturating_add(run)..out.order.len())
                .step_by(run)
                .chain([out.order.len()]),
        );
        k = end;
    }
    out
}

/// A batch's runs ([`runs`]): every route's index once, in the order the
/// runs take them, and where each run ends in that order.
pub(crate) struct Runs {
    order: Vec<usize>,
    ends: Vec<usize>,
}

impl Runs {
    /// How many runs there are.
    pub(crate) fn len(&self) -> usize {
        self.ends.len()
    }

    /// Run `r`'s indices, in its order.
    pub(crate) fn run(&self, r: usize) -> &[usize] {
        let start = if r == 0 { 0 } else { self.ends[r - 1] };
        &self.order[start..self.ends[r]]
    }

    /// Each run's indices, in turn.
    #[cfg(test)]
    pub(crate) fn iter(&self) -> impl Iterator<Item = &[usize]> {
        (0..self.len()).map(|r| self.run(r))
    }

    /// Whether every run is a route of its own.
    pub(crate) fn all_single(&self) -> bool {
        self.ends.len() == self.order.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evaluate::evaluate_route;
    use crate::geometry::{Direction, Element, Pose};
    use crate::input::Input;
    use crate::loss_map::LossMap;
    use crate::synth::Rng;
    use crate::synth::network::network;
    use crate::{Driving, Limits, Vehicle};

    type Parsed = std::result::Result<Route, (String, crate::Error)>;

    /// Each run's indices as a vector of its own.
    fn as_vecs(runs: &Runs) -> Vec<Vec<usize>> {
        runs.iter().map(<[usize]>::to_vec).collect()
    }

    /// The station pairs of a generated network, every third link with a
    /// top speed of its own when `zones`, and its straight links given as
    /// waypoints (a spline) when `waypoints`.
    fn pairs(stations: usize, seed: u64, zones: bool, waypoints: bool) -> Vec<Parsed> {
        let mut net = serde_json::to_value(network(stations, seed).unwrap()).unwrap();
        let nodes: std::collections::HashMap<String, [f64; 3]> = net["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| {
                let at = |k: &str| n[k].as_f64().unwrap();
                (
                    n["id"].as_str().unwrap().to_owned(),
                    [at("x_m"), at("y_m"), at("z_m")],
                )
            })
            .collect();
        for (k, link) in net["links"].as_array_mut().unwrap().iter_mut().enumerate() {
            if zones && k % 3 == 0 {
                link["max_speed_mps"] = serde_json::json!(4.0 + (k % 5) as f64);
            }
            let line = &link["elements"][0];
            if waypoints
                && link["elements"].as_array().unwrap().len() == 1
                && line["type"] == "line"
            {
                let [x, y, z] = nodes[link["from"].as_str().unwrap()];
                let heading = link["start"]["heading_deg"].as_f64().unwrap().to_radians();
                let (len, grade) = (
                    line["length_m"].as_f64().unwrap(),
                    line["grade_permille"].as_f64().unwrap() / 1000.0,
                );
                // unevenly along the line: the spline is the line again
                let points: Vec<[f64; 3]> = [0.0, 0.3, 0.55, 0.8, 1.0]
                    .iter()
                    .map(|f| {
                        let d = f * len;
                        [x + d * heading.cos(), y + d * heading.sin(), z + d * grade]
                    })
                    .collect();
                let object = link.as_object_mut().unwrap();
                object.remove("start");
                object.remove("elements");
                object.insert("waypoints".into(), serde_json::json!(points));
            }
        }
        let input = Input::from_json_str(&net.to_string(), "net", std::path::Path::new("."));
        input.unwrap().routes
    }

    /// What a route gives alone, and what it gives swept, as comparable
    /// text: every figure's exact value, or the error.
    fn text(result: Result<Summary>) -> String {
        match result {
            Ok(s) => serde_json::to_string(&s).unwrap(),
            Err(e) => format!("error: {e}"),
        }
    }

    /// Sweeps `routes` in the order given, as one run, and holds every
    /// summary (or error) to the route's own evaluation, bit for bit.
    fn in_order_matches_alone(routes: &[Parsed], settings: &Settings) {
        let mut sweep = Sweep::default();
        for route in routes.iter().flatten() {
            let swept = text(sweep.summary(route, settings, None));
            let alone = text(
                evaluate_route(route, settings, &Driving::MinimumTime, false).map(|e| e.summary),
            );
            assert_eq!(swept, alone, "{} at step {}", route.id, settings.step_m);
        }
    }

    /// Routes A-C, A-D, A-E, C beginning on an arc right after A's line (a
    /// jump in curvature between two samples): A-D goes on from A-C's
    /// samples and A-E from A-D's; the speed-limit curvature of the last
    /// sample they share must be A's own, not A-C's with its joint.
    #[test]
    fn a_joint_of_the_route_two_before_does_not_come_back() {
        let json = r#"{
          "nodes": [{"id": "a", "x_m": 0, "y_m": 0}, {"id": "b", "x_m": 10.2, "y_m": 0},
                    {"id": "c", "x_m": 16.312095996447304, "y_m": 33.64190079145082},
                    {"id": "d", "x_m": 40, "y_m": 0}, {"id": "e", "x_m": 45, "y_m": 0}],
          "links": [
            {"id": "A", "from": "a", "to": "b", "waypoints": [[0, 0], [10.2, 0]]},
            {"id": "C", "from": "b", "to": "c", "start": {"heading_deg": 0}, "elements": [
               {"type": "arc", "length_m": 6, "radius_m": 4, "direction": "left"},
               {"type": "line", "length_m": 30}]},
            {"id": "D", "from": "b", "to": "d", "waypoints": [[10.2, 0], [40, 0]]},
            {"id": "E", "from": "b", "to": "e", "waypoints": [[10.2, 0], [45, 0]]}],
          "routes": [{"id": "AC", "links": ["A", "C"]}, {"id": "AD", "links": ["A", "D"]},
                     {"id": "AE", "links": ["A", "E"]}]
        }"#;
        let input = Input::from_json_str(json, "net", std::path::Path::new("."));
        let routes = input.unwrap().routes;
        assert_eq!(as_vecs(&runs(&routes, |_| true, 100)), vec![vec![0, 1, 2]]);
        for step_m in [0.5, 0.3] {
            let settings = Settings {
                step_m,
                ..Settings::default()
            };
            in_order_matches_alone(&routes, &settings);
        }
    }

    fn link(id: &str, start: Pose, elements: Vec<Element>) -> Arc<Link> {
        Arc::new(Link {
            id: id.into(),
            geometry: Geometry::Elements { start, elements },
            max_speed_mps: None,
            section: None,
        })
    }

    fn chain(id: &str, links: Vec<Arc<Link>>) -> Parsed {
        Ok(Route {
            id: id.into(),
            geometry: Geometry::Chain(links),
            max_speed_mps: None,
            driving: Default::default(),
        })
    }

    /// Two routes whose first links have one id but not one geometry (from
    /// two networks in one batch): the second shares nothing with the first.
    #[test]
    fn links_of_one_id_but_another_geometry_are_not_shared() {
        let straight = link("A", Pose::default(), vec![Element::line(30.0)]);
        let curved = link(
            "A",
            Pose::default(),
            vec![
                Element::line(10.0),
                Element::arc(20.0, 8.0, Direction::Left),
            ],
        );
        let b = link(
            "B",
            Pose {
                x_m: 30.0,
                ..Pose::default()
            },
            vec![Element::line(40.0)],
        );
        let turned = 20.0f64 / 8.0;
        let c_start = Pose {
            x_m: 10.0 + 8.0 * turned.sin(),
            y_m: 8.0 * (1.0 - turned.cos()),
            z_m: 0.0,
            heading_rad: turned,
        };
        let c = link("C", c_start, vec![Element::line(40.0)]);
        let routes = vec![
            chain("first", vec![straight, b]),
            chain("second", vec![curved, c]),
        ];
        assert_eq!(as_vecs(&runs(&routes, |_| true, 100)), vec![vec![0, 1]]);
        in_order_matches_alone(&routes, &Settings::default());
    }

    /// The end pose of a link: its last sample's (the end is always one).
    fn end_pose(g: &Geometry) -> Pose {
        let r = Route {
            id: "x".into(),
            geometry: g.clone(),
            max_speed_mps: None,
            driving: Default::default(),
        };
        let t = r.sample((r.approximate_length_m() / 4.0).min(1.0)).unwrap();
        let last = |c: &[f64]| *c.last().unwrap();
        Pose {
            x_m: last(&t.x_m),
            y_m: last(&t.y_m),
            z_m: last(&t.z_m),
            heading_rad: last(&t.heading_rad),
        }
    }

    /// A random link from `at`: a straight or curved spline, or one to three
    /// elements (lines, arcs, clothoids, some graded), some shorter than a
    /// step, some a whole number of half steps long or 1e-10 or 3e-9 off it.
    fn random_link(rng: &mut Rng, at: Pose, step_m: f64) -> Geometry {
        let u = rng.unit();
        let side = |rng: &mut Rng| {
            if rng.unit() < 0.5 {
                Direction::Left
            } else {
                Direction::Right
            }
        };
        if u < 0.15 {
            let len = if rng.unit() < 0.5 {
                rng.uniform(0.02, 0.7)
            } else {
                rng.uniform(1.0, 30.0)
            };
            let (c, s) = (at.heading_rad.cos(), at.heading_rad.sin());
            return Geometry::Waypoints(vec![
                [at.x_m, at.y_m, at.z_m],
                [at.x_m + len * c, at.y_m + len * s, at.z_m],
            ]);
        }
        if u < 0.25 {
            let (r, turn) = (rng.uniform(15.0, 80.0), rng.uniform(0.1, 0.6));
            let sign = if rng.unit() < 0.5 { 1.0 } else { -1.0 };
            let h0 = at.heading_rad;
            let (cx, cy) = (at.x_m - sign * r * h0.sin(), at.y_m + sign * r * h0.cos());
            let points = (0..=8)
                .map(|q| {
                    let a = h0 + sign * turn * f64::from(q) / 8.0;
                    [cx + sign * r * a.sin(), cy - sign * r * a.cos(), at.z_m]
                })
                .collect();
            return Geometry::Waypoints(points);
        }
        let count = 1 + (rng.unit() * 3.0) as usize;
        let elements = (0..count)
            .map(|_| {
                let v = rng.unit();
                let len = if rng.unit() < 0.2 {
                    rng.uniform(0.02, 0.8)
                } else if rng.unit() < 0.3 {
                    let halves = rng.uniform(2.0, 60.0).round() * 0.5 * step_m;
                    halves + [0.0, 1e-10, -1e-10, 3e-9][(rng.unit() * 4.0) as usize]
                } else {
                    rng.uniform(2.0, 40.0)
                };
                let grade = if rng.unit() < 0.3 {
                    rng.uniform(-30.0, 30.0)
                } else {
                    0.0
                };
                let e = if v < 0.4 {
                    Element::line(len)
                } else if v < 0.7 {
                    let r = if rng.unit() < 0.05 {
                        2.5
                    } else {
                        rng.uniform(4.0, 60.0)
                    };
                    Element::arc(len, r, side(rng))
                } else {
                    let r = rng.uniform(5.0, 60.0);
                    if rng.unit() < 0.5 {
                        Element::clothoid(len, None, Some(r), side(rng))
                    } else {
                        Element::clothoid(len, Some(r), None, side(rng))
                    }
                };
                e.with_grade_permille(grade)
            })
            .collect();
        Geometry::Elements {
            start: at,
            elements,
        }
    }

    /// Routes over a random tree of links, one to each link's end, in the
    /// tree's order: some links kinked (their routes fail), some with a top
    /// speed, some routes with one of their own, some given twice.
    fn random_tree(seed: u64, step_m: f64) -> Vec<Parsed> {
        let mut rng = Rng::new(seed);
        let mut routes = Vec::new();
        let mut frontier: Vec<(Pose, Vec<Arc<Link>>)> = vec![(Pose::default(), Vec::new())];
        let depth = 3 + (rng.unit() * 4.0) as usize;
        let mut next_id = 0;
        for _ in 0..depth {
            let mut next = Vec::new();
            for (pose, links) in &frontier {
                for _ in 0..1 + (rng.unit() * 2.6) as usize {
                    let mut at = *pose;
                    if rng.unit() < 0.04 {
                        at.heading_rad += 0.1;
                    }
                    let geometry = if rng.unit() < 0.1 {
                        let len = rng.uniform(150.0, 400.0);
                        Geometry::Elements {
                            start: at,
                            elements: vec![Element::line(len)],
                        }
                    } else {
                        random_link(&mut rng, at, step_m)
                    };
                    let end = end_pose(&geometry);
                    let mut path = links.clone();
                    path.push(Arc::new(Link {
                        id: format!("L{next_id:03}"),
                        geometry,
                        max_speed_mps: (rng.unit() < 0.2).then(|| rng.uniform(3.0, 9.0)),
                        section: None,
                    }));
                    next_id += 1;
                    let max_speed_mps = (rng.unit() < 0.15).then_some(6.5);
                    let copies = if rng.unit() < 0.1 { 2 } else { 1 };
                    for _ in 0..copies {
                        routes.push(Ok(Route {
                            id: format!("r{}", routes.len()),
                            geometry: Geometry::Chain(path.clone()),
                            max_speed_mps,
                            driving: Default::default(),
                        }));
                    }
                    next.push((end, path));
                }
            }
            frontier = next;
            frontier.truncate(40);
        }
        routes
    }

    /// Random trees of links, swept in the batch's order and shuffled, are
    /// the routes alone bit for bit: spline and element links, links shorter
    /// than a step, lengths on and just off the grid, kinks, top speeds,
    /// repeated routes, and speeds beyond the loss map.
    #[test]
    fn random_trees_swept_are_the_routes_alone() {
        let map = LossMap::eco_mobility();
        let (mut all, mut failures) = (0, 0);
        for seed in 0..10 {
            for (k, step_m) in [0.5, 0.37, 1.3, 0.1].into_iter().enumerate() {
                let mut routes = random_tree(1000 + seed, step_m);
                let settings = match (seed as usize + k) % 3 {
                    0 => Settings {
                        step_m,
                        ..Settings::default()
                    },
                    1 => Settings {
                        step_m,
                        vehicle: Vehicle {
                            wheelbase_m: 9.1,
                            ..Vehicle::eco_mobility()
                        },
                        headwind_mps: 3.0,
                        ..Settings::default()
                    },
                    _ => Settings {
                        step_m,
                        limits: Limits {
                            max_speed_mps: map.max_speed_mps() * 1.05,
                            max_accel_mps2: 0.4,
                            ..Limits::default()
                        },
                        ..Settings::default()
                    },
                };
                let (_, failed) = sweep_matches_alone(&routes, &settings, usize::MAX);
                (all, failures) = (all + routes.len(), failures + failed);
                let mut state = seed + 17;
                for j in (1..routes.len()).rev() {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    routes.swap(j, (state >> 33) as usize % (j + 1));
                }
                in_order_matches_alone(&routes, &settings);
            }
        }
        // kinks, tight radii and speeds beyond the map fail some, not most
        assert!(
            failures > 0 && failures < all / 2,
            "{failures} of {all} failed"
        );
    }

    /// Sweeps `routes` in the batch's order and holds every summary to the
    /// route's own evaluation bit for bit; returns the share of segments
    /// the power loop ran, and how many routes failed.
    fn sweep_matches_alone(routes: &[Parsed], settings: &Settings, max_run: usize) -> (f64, usize) {
        let runs = as_vecs(&runs(routes, |_| true, max_run));
        let mut order: Vec<usize> = runs.iter().flatten().copied().collect();
        order.sort_unstable();
        assert_eq!(
            order,
            (0..routes.len()).collect::<Vec<_>>(),
            "every route once"
        );
        let mut sweep = Sweep::default();
        let mut failed = 0;
        for run in &runs {
            sweep.forget();
            for &k in run {
                let Ok(route) = &routes[k] else { continue };
                let swept = text(sweep.summary(route, settings, None));
                let alone = text(
                    evaluate_route(route, settings, &Driving::MinimumTime, false)
                        .map(|e| e.summary),
                );
                assert_eq!(swept, alone, "{} at step {}", route.id, settings.step_m);
                failed += usize::from(alone.starts_with("error"));
            }
        }
        (
            sweep.run_segments as f64 / sweep.all_segments as f64,
            failed,
        )
    }

    /// The runs, cut from one order, are those of vectors cut one by one
    /// (each group sorted, then cut into runs of at most `max_run`, every
    /// other route alone), for short, long and unbounded runs, routes that
    /// follow links and routes that do not, and routes out of order.
    #[test]
    fn runs_are_the_groups_cut_to_length() {
        fn one_by_one(routes: &[Parsed], max_run: usize) -> Vec<Vec<usize>> {
            let keys: Vec<Option<Vec<&str>>> = routes
                .iter()
                .map(|r| r.as_ref().ok().and_then(links_of).filter(|k| !k.is_empty()))
                .collect();
            let (mut out, mut k) = (Vec::new(), 0);
            while k < routes.len() {
                let Some(first) = keys[k].as_ref().map(|key| key[0]) else {
                    out.push(vec![k]);
                    k += 1;
                    continue;
                };
                let end = (k..routes.len())
                    .find(|&j| keys[j].as_ref().is_none_or(|key| key[0] != first))
                    .unwrap_or(routes.len());
                let mut group: Vec<usize> = (k..end).collect();
                group.sort_by(|&a, &b| keys[a].cmp(&keys[b]));
                out.extend(group.chunks(max_run.max(1)).map(<[usize]>::to_vec));
                k = end;
            }
            out
        }
        let mut routes = pairs(12, 3, false, false);
        let n = routes.len();
        // a route of waypoints, alone, between two of a station's pairs
        routes.insert(
            n / 3,
            Ok(Route::from_waypoints_2d(
                "alone",
                &[[0.0, 0.0], [30.0, 0.0]],
            )),
        );
        let mut shuffled = routes.clone();
        let mut rng = Rng::new(4);
        for i in (1..shuffled.len()).rev() {
            shuffled.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
        }
        for routes in [&routes, &shuffled] {
            for max_run in [0, 1, 7, 11, 50, usize::MAX] {
                let runs = runs(routes, |_| true, max_run);
                assert_eq!(
                    as_vecs(&runs),
                    one_by_one(routes, max_run),
                    "max_run {max_run}"
                );
                let single = runs.iter().all(|run| run.len() == 1);
                assert_eq!(runs.all_single(), single, "max_run {max_run}");
                // with runs of two allowed, a group of two or more is one
                if single && max_run >= 2 {
                    assert!(runs.iter().flatten().copied().eq(0..routes.len()));
                }
            }
        }
        let alone: Vec<Parsed> = (0..5)
            .map(|k| {
                Ok(Route::from_waypoints_2d(
                    format!("w{k}"),
                    &[[0.0, 0.0], [9.0, 1.0]],
                ))
            })
            .collect();
        let runs = runs(&alone, |_| true, 32);
        assert!(runs.all_single());
        assert_eq!(as_vecs(&runs), (0..5).map(|k| vec![k]).collect::<Vec<_>>());
        assert!(!self::runs(&routes, |_| true, 32).all_single());
    }

    /// Every station pair of generated networks, swept, is the same bit for
    /// bit as evaluated alone: at several steps, with link top speeds, a
    /// long and a short wheelbase, head wind, short runs, shuffled routes,
    /// and speeds beyond the loss map that fail some routes part way along
    /// what they share with others.
    #[test]
    fn a_swept_route_is_the_route_alone_bit_for_bit() {
        let map = LossMap::eco_mobility();
        let mut failures = 0;
        for (stations, seed, zones, waypoints) in [
            (12, 3, false, false),
            (20, 7, true, false),
            (12, 5, true, true),
        ] {
            let routes = pairs(stations, seed, zones, waypoints);
            for step_m in [0.5, 0.37, 1.3] {
                let settings = Settings {
                    step_m,
                    ..Settings::default()
                };
                let (share, failed) = sweep_matches_alone(&routes, &settings, usize::MAX);
                assert!(
                    failed < routes.len() / 10,
                    "{failed} of {} failed",
                    routes.len()
                );
                // the tree once, and each route from the block before it
                // parts from the previous one (a block is 128 steps)
                eprintln!("{stations} stations at {step_m} m: {share:.3} of the segments run");
                assert!(share < 0.6, "{stations} stations at {step_m} m: {share}");
            }
            let variants = [
                Settings {
                    vehicle: Vehicle {
                        wheelbase_m: 9.1,
                        ..Vehicle::eco_mobility()
                    },
                    headwind_mps: 3.0,
                    ..Settings::default()
                },
                Settings {
                    vehicle: Vehicle {
                        wheelbase_m: 0.7,
                        ..Vehicle::eco_mobility()
                    },
                    step_m: 0.25,
                    ..Settings::default()
                },
                Settings {
                    limits: Limits {
                        max_speed_mps: map.max_speed_mps() * 1.05,
                        max_accel_mps2: 0.4,
                        ..Limits::default()
                    },
                    ..Settings::default()
                },
            ];
            for settings in &variants {
                failures += sweep_matches_alone(&routes, settings, 7).1;
            }
            let mut shuffled = routes.clone();
            let mut state = seed;
            for k in (1..shuffled.len()).rev() {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                shuffled.swap(k, (state >> 33) as usize % (k + 1));
            }
            sweep_matches_alone(&shuffled, &Settings::default(), 50);
        }
        // the speeds beyond the map failed routes, so errors were compared too
        assert!(failures > 10, "{failures}");
    }
}

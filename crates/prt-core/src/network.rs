//! The guideway network: nodes, one-way links between them (a directed
//! graph) and stations at nodes, from the input's `"nodes"`, `"links"`,
//! `"stations"` and `"station_pairs"` (see [`crate::input`]). A route may
//! follow links by id, and each station pair becomes the route along the
//! shortest path (by length) between its two stations.
//!
//! # Station pairs, as they are needed
//!
//! `"all"` pairs of N stations are N (N − 1) routes, each holding the links
//! of its path: 1,500 stations on a ring are 2.25 million routes of some
//! 750 links each, far more than memory holds. [`PairRoutes`] therefore
//! makes them one at a time, in pair order, as they are asked for (by
//! [`RouteSource::next_chunk`] a chunk at a time), and searches the
//! shortest paths from each from-station once, as one tree to every node:
//! `"all"` pairs come from-major, so one tree at a time serves them, and a
//! list's pairs in any order share the trees kept for them (up to
//! [`MAX_TREE_BYTES`]). Stations are found by id in a hash map.
//!
//! # Ties
//!
//! Of paths of equal length, the one whose link into each node is listed
//! first in `"links"` is taken, from the destination back: two links
//! between the same nodes give the first listed, and two paths that part
//! anywhere give the one that enters their meeting node by the earlier
//! link. The result does not depend on node ids or the search's order.
//!
//! # Errors
//!
//! A network that cannot be built refuses the whole input: a node
//! coordinate that is not finite ([`ErrorKind::NonFiniteNode`]), a node,
//! link or station id used twice ([`ErrorKind::DuplicateId`]), and
//! `"station_pairs"` that is neither `"all"` nor a list
//! ([`ErrorKind::UnknownStationPairs`]).
//!
//! A bad link is kept with its error, so that only the routes over it fail,
//! each with [`ErrorKind::BrokenLink`] holding the link's error: a node that
//! is not in `"nodes"` ([`ErrorKind::UnknownNode`]), geometry that does not
//! begin at its from-node or end at its to-node ([`ErrorKind::LinkOffNode`]),
//! elements with a start position of their own ([`ErrorKind::StartOnLink`]),
//! or any error of its geometry or its elements, named `link "id"`.
//!
//! A route over the network fails on its own when it names no links
//! ([`ErrorKind::NoLinks`]) or one that is not in `"links"`
//! ([`ErrorKind::UnknownLink`]), has links and geometry of its own
//! ([`ErrorKind::LinksAndGeometry`]), follows links in an input without them
//! ([`ErrorKind::NoNetwork`]), or takes a link that does not start at the
//! node where the one before ends ([`ErrorKind::LinksNotJoined`]); links
//! that share a node but do not meet there in position and heading are
//! [`ErrorKind::LinkJoint`] when the route is sampled. A station pair fails
//! on a station that is not in `"stations"` ([`ErrorKind::UnknownStation`])
//! or is at a node that is not in `"nodes"`
//! ([`ErrorKind::StationAtUnknownNode`]), on two stations at one node
//! ([`ErrorKind::SameNode`]), and on stations with no path between them along
//! the one-way links ([`ErrorKind::NoPath`], with the broken links that
//! might have been on the way).

// no unwrap or expect outside the tests: every failure here is an input's error
#![cfg_attr(not(test), deny(clippy::unwrap_used, clippy::expect_used))]

use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};
use std::sync::Arc;

use crate::error::{Error, ErrorKind, IdKind, LinkEnd, Result, RouteId};
use crate::geometry::{Geometry, JOINT_GAP_TOLERANCE_M, Link, Route, link_ends};
use crate::input::geometry_of;

// The input's items are also named here, where the CLI, the bindings and
// the tests name them.
#[doc(no_inline)]
pub use crate::input::{
    ElementSpec, Input, InputSpec, LineRoutes, LinkSpec, MAX_JSON_BYTES, MAX_LINE_BYTES, NodeSpec,
    RouteSource, RouteSpec, SettingsSpec, StartSpec, StationPairs, StationSpec, VehicleSpec,
    is_json_lines,
};

/// A route of an input, or the error that keeps it from running, with the
/// id to report it under.
pub type ParsedRoute = std::result::Result<Route, (String, Error)>;

/// The most geometry one chunk of station-pair routes holds (links, and
/// the waypoints and elements in them, about 100 B each: some 100 MB),
/// unless a single route has more: a chunk of routes of a few links has
/// thousands of them, one of routes around a long ring only hundreds.
pub const MAX_CHUNK_GEOMETRY: usize = 1 << 20;

/// A link ready to drive: its geometry, ends and length.
#[derive(Debug, Clone)]
struct ResolvedLink {
    link: Arc<Link>,
    from: String,
    to: String,
    /// The places of its from-node and to-node in `"nodes"`.
    from_node: usize,
    to_node: usize,
    length_m: f64,
    /// The link's place in `"links"`, which decides between equal paths.
    order: usize,
}

/// A station and its node (and the node's place in `"nodes"`, if it is
/// there: a station at an unknown node fails only the pairs that name it).
#[derive(Debug, Clone)]
struct Station {
    id: String,
    node: String,
    node_index: Option<usize>,
}

/// The guideway network: nodes, one-way links (a directed graph), stations.
#[derive(Debug, Clone, Default)]
pub struct Network {
    /// Every link, in input order: ready, or its error.
    links: Vec<Result<ResolvedLink>>,
    /// A link's place in `links`, by id.
    link_at: HashMap<String, usize>,
    /// Per node (by its place in `"nodes"`): the usable links leaving it, in input order.
    outgoing: Vec<Vec<usize>>,
    /// The broken links ordered by id: their place in `links`, and their
    /// from-node's place in `"nodes"` if it is there.
    broken: Vec<(usize, Option<usize>)>,
    /// The node ids, in input order.
    nodes: Vec<String>,
    stations: Vec<Station>,
    /// A station's place in `stations`, by id.
    station_at: HashMap<String, usize>,
}

impl Network {
    /// Checks every link (known nodes, geometry that starts at its from-node
    /// and ends at its to-node); a bad link is kept with its error, so only
    /// the routes that use it fail.
    pub fn new(
        nodes: &[NodeSpec],
        links: &[LinkSpec],
        stations: &[StationSpec],
    ) -> Result<Network> {
        let mut node_at: HashMap<&str, (usize, [f64; 3])> = HashMap::new();
        for (k, n) in nodes.iter().enumerate() {
            for (field, value) in [("x_m", n.x_m), ("y_m", n.y_m), ("z_m", n.z_m)] {
                if !value.is_finite() {
                    return Err(ErrorKind::NonFiniteNode {
                        node: n.id.clone(),
                        index: k,
                        field,
                        value,
                    }
                    .into());
                }
            }
            if node_at
                .insert(n.id.as_str(), (k, [n.x_m, n.y_m, n.z_m]))
                .is_some()
            {
                return Err(duplicate(IdKind::Node, &n.id));
            }
        }
        let mut net = Network {
            nodes: nodes.iter().map(|n| n.id.clone()).collect(),
            outgoing: vec![Vec::new(); nodes.len()],
            ..Network::default()
        };
        for (order, l) in links.iter().enumerate() {
            if net.link_at.insert(l.id.clone(), order).is_some() {
                return Err(duplicate(IdKind::Link, &l.id));
            }
            let resolved = resolve_link(l, &node_at).map(|r| ResolvedLink { order, ..r });
            match &resolved {
                Ok(r) => net.outgoing[r.from_node].push(order),
                Err(_) => net
                    .broken
                    .push((order, node_at.get(l.from.as_str()).map(|&(k, _)| k))),
            }
            net.links.push(resolved);
        }
        net.broken.sort_by(|x, y| links[x.0].id.cmp(&links[y.0].id));
        for st in stations {
            if net
                .station_at
                .insert(st.id.clone(), net.stations.len())
                .is_some()
            {
                return Err(duplicate(IdKind::Station, &st.id));
            }
            net.stations.push(Station {
                id: st.id.clone(),
                node: st.node.clone(),
                node_index: node_at.get(st.node.as_str()).map(|&(k, _)| k),
            });
        }
        Ok(net)
    }

    /// The links with these ids, in order, for `route` (at `index` in the
    /// input), which the errors name.
    pub fn chain(
        &self,
        route: &RouteId,
        index: Option<usize>,
        ids: &[String],
    ) -> Result<Vec<Arc<Link>>> {
        if ids.is_empty() {
            return Err(ErrorKind::NoLinks {
                route: route.clone(),
                index,
            }
            .into());
        }
        let mut out = Vec::with_capacity(ids.len());
        let mut prev: Option<(&str, &ResolvedLink)> = None;
        for id in ids {
            let link = match self.link_at.get(id).map(|&k| &self.links[k]) {
                None => {
                    return Err(ErrorKind::UnknownLink {
                        route: route.clone(),
                        index,
                        link: id.clone(),
                    }
                    .into());
                }
                Some(Err(e)) => {
                    return Err(ErrorKind::BrokenLink {
                        route: route.clone(),
                        index,
                        link: id.clone(),
                        link_error: e.clone(),
                    }
                    .into());
                }
                Some(Ok(l)) => l,
            };
            if let Some((prev_id, prev)) = prev
                && prev.to != link.from
            {
                return Err(ErrorKind::LinksNotJoined {
                    route: route.clone(),
                    index,
                    from_link: prev_id.to_owned(),
                    end_node: prev.to.clone(),
                    to_link: id.clone(),
                    start_node: link.from.clone(),
                }
                .into());
            }
            out.push(link.link.clone());
            prev = Some((id, link));
        }
        Ok(out)
    }

    /// The ordered station pairs to evaluate, as a list. `"all"` pairs of
    /// many stations are many: [`PairRoutes`] makes their routes without
    /// holding the list.
    pub fn pairs(&self, pairs: &StationPairs) -> Result<Vec<(String, String)>> {
        let order = PairOrder::of(pairs.clone())?;
        Ok((0..order.len(self))
            .filter_map(|k| order.at(self, k))
            .map(|(a, b)| (a.to_owned(), b.to_owned()))
            .collect())
    }

    /// The route `"a->b"` (at `index` in the input) along the shortest path
    /// from station `a` to station `b`.
    pub fn pair_route(&self, a: &str, b: &str, index: usize) -> Result<Route> {
        self.pair_route_from(a, b, index, &mut Trees::one())
    }

    /// [`Network::pair_route`], with the shortest paths from `a`'s node
    /// taken from `trees` when they are there, and left there for the next pairs.
    fn pair_route_from(&self, a: &str, b: &str, index: usize, trees: &mut Trees) -> Result<Route> {
        let id = format!("{a}->{b}");
        let route = RouteId::route(id.as_str());
        let path = self.path(&route, Some(index), a, b, trees)?;
        // the links of a path are usable and joined, by how it was found
        let links = path
            .iter()
            .filter_map(|&k| self.links[k].as_ref().ok())
            .map(|l| l.link.clone())
            .collect();
        Ok(Route {
            geometry: Geometry::Chain(links),
            id,
            max_speed_mps: None,
            driving: Default::default(),
        })
    }

    /// The shortest path (by length) from station `a` to station `b`, as
    /// link ids, for `route` (at `index` in the input), which the errors name.
    pub fn shortest_path(
        &self,
        route: &RouteId,
        index: Option<usize>,
        a: &str,
        b: &str,
    ) -> Result<Vec<String>> {
        let path = self.path(route, index, a, b, &mut Trees::one())?;
        Ok(path
            .iter()
            .filter_map(|&k| self.links[k].as_ref().ok())
            .map(|l| l.link.id.clone())
            .collect())
    }

    /// The shortest path from station `a` to station `b` as places in
    /// `links`, through the shortest-path tree of `a`'s node (made, and left
    /// in `trees`, unless it is there already).
    fn path(
        &self,
        route: &RouteId,
        index: Option<usize>,
        a: &str,
        b: &str,
        trees: &mut Trees,
    ) -> Result<Vec<usize>> {
        let node = |id: &str| match self.station_at.get(id).map(|&k| &self.stations[k]) {
            None => Err(Error::from(ErrorKind::UnknownStation {
                route: route.clone(),
                index,
                station: id.to_owned(),
            })),
            Some(s) => s.node_index.ok_or_else(|| {
                ErrorKind::StationAtUnknownNode {
                    route: route.clone(),
                    index,
                    station: s.id.clone(),
                    node: s.node.clone(),
                }
                .into()
            }),
        };
        let (start, goal) = (node(a)?, node(b)?);
        if start == goal {
            return Err(ErrorKind::SameNode {
                route: route.clone(),
                index,
                from_station: a.to_owned(),
                to_station: b.to_owned(),
                node: self.nodes[start].clone(),
            }
            .into());
        }
        let tree = trees.get(self, start);
        if tree.via[goal].is_none() {
            // the broken links that would have been on the way: those leaving a node it reached
            let unusable = self
                .broken
                .iter()
                .filter(|(_, from)| from.is_some_and(|n| tree.dist[n].is_finite()))
                .filter_map(|&(k, _)| self.links[k].as_ref().err().cloned())
                .collect();
            return Err(ErrorKind::NoPath {
                route: route.clone(),
                index,
                from_station: a.to_owned(),
                from_node: self.nodes[start].clone(),
                to_station: b.to_owned(),
                to_node: self.nodes[goal].clone(),
                unusable,
            }
            .into());
        }
        let mut path = Vec::new();
        let mut n = goal;
        while n != start {
            let Some(k) = tree.via[n] else { break };
            let Ok(link) = &self.links[k] else { break };
            path.push(k);
            n = link.from_node;
        }
        path.reverse();
        Ok(path)
    }

    /// The shortest paths from node `start` to every node it reaches.
    ///
    /// Dijkstra over nodes. Of equal-length ways into a node, the link
    /// listed first in "links" is kept: every way into a node is relaxed
    /// before the node is settled (links are longer than zero), so the rule
    /// holds at every node, a node's way in is final once it is settled,
    /// and the paths do not depend on the order the heap settles nodes of
    /// equal distance. A search to one goal would stop at the goal; this one
    /// goes on to every node, which changes no way into a node settled
    /// before, so each path is the one a search to its goal finds.
    fn tree_from(&self, start: usize) -> PathTree {
        let mut dist = vec![f64::INFINITY; self.nodes.len()];
        let mut via: Vec<Option<usize>> = vec![None; self.nodes.len()];
        let mut heap = BinaryHeap::new();
        dist[start] = 0.0;
        heap.push(Reverse((OrderedF64(0.0), start)));
        while let Some(Reverse((OrderedF64(d), n))) = heap.pop() {
            if d > dist[n] {
                continue;
            }
            for &k in &self.outgoing[n] {
                let Ok(link) = &self.links[k] else { continue };
                let to = link.to_node;
                let nd = d + link.length_m;
                if nd > dist[to] {
                } else if nd == dist[to] {
                    if via[to].is_some_and(|old| link.order < old) {
                        via[to] = Some(k);
                    }
                } else {
                    dist[to] = nd;
                    via[to] = Some(k);
                    heap.push(Reverse((OrderedF64(nd), to)));
                }
            }
        }
        PathTree { dist, via }
    }
}

/// The shortest paths from one node: per node, its distance (infinite if
/// not reached) and the link it is entered by (a place in `links`, which is
/// also the link's order).
#[derive(Debug, Clone)]
struct PathTree {
    dist: Vec<f64>,
    via: Vec<Option<usize>>,
}

/// The most memory the shortest-path trees kept for a list of station
/// pairs take, bytes (a tree is some 24 B a node: 2,700 trees of a
/// 1,000-node network). Past it they are all dropped and made again as
/// needed, so memory stays bounded whatever the list.
pub const MAX_TREE_BYTES: usize = 64 << 20;

/// The shortest-path trees kept between pairs: one per from-node, so that
/// each is searched once however the pairs come. `"all"` pairs come
/// from-major and need only the current one.
#[derive(Debug, Clone)]
struct Trees {
    by_start: HashMap<usize, PathTree>,
    /// At most this many trees at once.
    max_trees: usize,
    /// How many searches were made.
    searches: usize,
}

impl Trees {
    /// Room for the current from-node's tree only.
    fn one() -> Trees {
        Trees {
            by_start: HashMap::new(),
            max_trees: 1,
            searches: 0,
        }
    }

    /// Room for as many trees of `net` as [`MAX_TREE_BYTES`] holds.
    fn many(net: &Network) -> Trees {
        let per_tree = net.nodes.len().max(1) * size_of::<(f64, Option<usize>)>();
        Trees {
            max_trees: (MAX_TREE_BYTES / per_tree).max(1),
            ..Trees::one()
        }
    }

    /// The tree from node `start`: kept, or searched now (and kept).
    fn get(&mut self, net: &Network, start: usize) -> &PathTree {
        if !self.by_start.contains_key(&start) {
            if self.by_start.len() >= self.max_trees {
                self.by_start.clear();
            }
            self.searches += 1;
            self.by_start.insert(start, net.tree_from(start));
        }
        &self.by_start[&start]
    }
}

/// Which station pairs, in order, without the list of `"all"` of them.
#[derive(Debug, Clone)]
enum PairOrder {
    /// Each station to every other, in the order of `"stations"`, from-major.
    All,
    List(Vec<[String; 2]>),
}

impl PairOrder {
    fn of(pairs: StationPairs) -> Result<PairOrder> {
        match pairs {
            StationPairs::All(word) if word == "all" => Ok(PairOrder::All),
            StationPairs::All(word) => Err(ErrorKind::UnknownStationPairs { found: word }.into()),
            StationPairs::List(list) => Ok(PairOrder::List(list)),
        }
    }

    fn len(&self, net: &Network) -> usize {
        match self {
            PairOrder::All => {
                let n = net.stations.len();
                n.saturating_mul(n.saturating_sub(1))
            }
            PairOrder::List(list) => list.len(),
        }
    }

    /// The `k`-th pair's stations.
    fn at<'a>(&'a self, net: &'a Network, k: usize) -> Option<(&'a str, &'a str)> {
        match self {
            PairOrder::All => {
                let others = net.stations.len().checked_sub(1)?;
                let (a, j) = (k.checked_div(others)?, k.checked_rem(others)?);
                // every station but `a`, in order
                let b = if j < a { j } else { j + 1 };
                Some((
                    net.stations.get(a)?.id.as_str(),
                    net.stations.get(b)?.id.as_str(),
                ))
            }
            PairOrder::List(list) => list.get(k).map(|[a, b]| (a.as_str(), b.as_str())),
        }
    }
}

/// A network's station-pair routes, made one at a time in pair order, as
/// they are asked for: as an iterator, or a chunk at a time. Each is the
/// route `"FROM->TO"` along the shortest path, or that pair's error, with
/// its index in the input (the pairs follow the input's routes). Each
/// from-station's shortest paths are searched once: for `"all"`, one tree
/// at a time; for a list, in any order, the trees of up to
/// [`MAX_TREE_BYTES`]. Memory stays flat in the number of pairs: what is
/// held is the network, those trees, and for a list of pairs the list.
#[derive(Debug, Clone)]
pub struct PairRoutes {
    net: Arc<Network>,
    order: PairOrder,
    len: usize,
    next: usize,
    first_index: usize,
    trees: Trees,
}

impl PairRoutes {
    /// The routes of `pairs` over `net`, the first at index `first_index`
    /// in the input. `"station_pairs"` other than `"all"` or a list is the
    /// input's error ([`ErrorKind::UnknownStationPairs`]).
    pub fn new(
        net: impl Into<Arc<Network>>,
        pairs: StationPairs,
        first_index: usize,
    ) -> Result<PairRoutes> {
        let net = net.into();
        let order = PairOrder::of(pairs)?;
        let trees = match order {
            PairOrder::All => Trees::one(),
            PairOrder::List(_) => Trees::many(&net),
        };
        Ok(PairRoutes {
            len: order.len(&net),
            net,
            order,
            next: 0,
            first_index,
            trees,
        })
    }

    /// How many shortest-path searches the routes made so far have taken:
    /// at most one per from-station.
    pub fn searches(&self) -> usize {
        self.trees.searches
    }

    /// How many pairs in all.
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// How many pairs are still to come.
    pub fn remaining(&self) -> usize {
        self.len - self.next
    }

    /// The index in the input of the first pair's route (the routes before
    /// it are the input's own, or its JSON Lines).
    pub fn set_first_index(&mut self, first_index: usize) {
        self.first_index = first_index;
    }

    /// The next routes: at most `max` (at least one), fewer when they hold
    /// more than [`MAX_CHUNK_GEOMETRY`] between them, and fewer when
    /// `cancelled` returns true (it is asked before each route); empty at
    /// the end, or when cancelled before the first.
    pub fn next_chunk(&mut self, max: usize, cancelled: &dyn Fn() -> bool) -> Vec<ParsedRoute> {
        let mut out = Vec::with_capacity(max.clamp(1, 4096).min(self.remaining()));
        let mut held = 0usize;
        while out.len() < max.max(1) && held < MAX_CHUNK_GEOMETRY && !cancelled() {
            let Some(route) = self.next() else { break };
            if let Ok(r) = &route {
                held = held.saturating_add(self.weight(r));
            }
            out.push(route);
        }
        out
    }

    /// How much geometry a pair's route holds, as [`MAX_CHUNK_GEOMETRY`] counts it.
    fn weight(&self, route: &Route) -> usize {
        match &route.geometry {
            Geometry::Chain(links) => links.iter().map(|l| 1 + geometry_items(&l.geometry)).sum(),
            other => 1 + geometry_items(other),
        }
    }
}

/// The waypoints or elements of a geometry (a chain's links, and theirs).
fn geometry_items(g: &Geometry) -> usize {
    match g {
        Geometry::Waypoints(points) => points.len(),
        Geometry::Elements { elements, .. } => elements.len(),
        Geometry::Chain(links) => links.iter().map(|l| 1 + geometry_items(&l.geometry)).sum(),
    }
}

impl Iterator for PairRoutes {
    type Item = ParsedRoute;

    fn next(&mut self) -> Option<ParsedRoute> {
        if self.next >= self.len {
            return None;
        }
        let k = self.next;
        self.next += 1;
        let index = self.first_index + k;
        let (a, b) = self.order.at(&self.net, k)?;
        let route = self
            .net
            .pair_route_from(a, b, index, &mut self.trees)
            .map_err(|e| (format!("{a}->{b}"), e));
        Some(route)
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.remaining(), Some(self.remaining()))
    }
}

impl ExactSizeIterator for PairRoutes {}

fn duplicate(kind: IdKind, id: &str) -> Error {
    ErrorKind::DuplicateId {
        kind,
        id: id.to_owned(),
    }
    .into()
}

/// A path length in the heap: lengths are finite, and `total_cmp` orders them.
#[derive(Debug, Clone, Copy, PartialEq)]
struct OrderedF64(f64);
impl Eq for OrderedF64 {}
impl PartialOrd for OrderedF64 {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for OrderedF64 {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// The link ready to drive, or the error that keeps it from being driven.
fn resolve_link(l: &LinkSpec, node_at: &HashMap<&str, (usize, [f64; 3])>) -> Result<ResolvedLink> {
    let who = RouteId::link(&l.id);
    let node = |end: LinkEnd, id: &str| {
        node_at.get(id).copied().ok_or_else(|| {
            Error::from(ErrorKind::UnknownNode {
                link: l.id.clone(),
                end,
                node: id.to_owned(),
            })
        })
    };
    let (from_node, from) = node(LinkEnd::From, &l.from)?;
    let (to_node, to) = node(LinkEnd::To, &l.to)?;
    if let Some(v) = l.max_speed_mps
        && !(v.is_finite() && v > 0.0)
    {
        return Err(ErrorKind::InvalidRouteSpeed {
            route: who,
            value: v,
        }
        .into());
    }
    let elements = match &l.elements {
        Some(items) => Some(
            items
                .iter()
                .enumerate()
                .map(|(k, v)| ElementSpec::from_value(v.clone(), &who, None, k))
                .collect::<Result<Vec<_>>>()?,
        ),
        None => None,
    };
    let geometry = geometry_of(
        &who,
        None,
        l.waypoints.as_deref(),
        elements.as_deref(),
        l.start,
        Some(from),
    )?;
    let link = Link {
        id: l.id.clone(),
        geometry,
        max_speed_mps: l.max_speed_mps,
        section: l.section.clone(),
    };
    let (start, end, length_m) = link_ends(&link)?;
    let far = |p: [f64; 3], q: [f64; 3]| (p[0] - q[0]).hypot(p[1] - q[1]).hypot(p[2] - q[2]);
    for (end, geometry_at, node, node_at) in [
        (LinkEnd::From, start, &l.from, from),
        (LinkEnd::To, end, &l.to, to),
    ] {
        let gap_m = far(geometry_at, node_at);
        if gap_m > JOINT_GAP_TOLERANCE_M {
            return Err(ErrorKind::LinkOffNode {
                link: l.id.clone(),
                end,
                node: node.clone(),
                geometry_at,
                node_at,
                gap_m,
            }
            .into());
        }
    }
    Ok(ResolvedLink {
        link: Arc::new(link),
        from: l.from.clone(),
        to: l.to.clone(),
        from_node,
        to_node,
        length_m,
        order: 0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// A 100 m x 60 m one-way loop, counter-clockwise, corners of R = 10 m,
    /// with nodes where each straight begins and ends; stations on three of them.
    fn loop_network(extra: &str) -> String {
        let q = std::f64::consts::FRAC_PI_2 * 10.0;
        format!(
            r#"{{"nodes": [{{"id": "a", "x": 0, "y": 0}}, {{"id": "b", "x": 80, "y": 0}},
                          {{"id": "c", "x": 90, "y": 10}}, {{"id": "d", "x": 90, "y": 50}},
                          {{"id": "e", "x": 80, "y": 60}}, {{"id": "f", "x": 0, "y": 60}},
                          {{"id": "g", "x": -10, "y": 50}}, {{"id": "h", "x": -10, "y": 10}}],
                "links": [
                  {{"id": "ab", "from": "a", "to": "b", "waypoints": [[0, 0], [80, 0]], "max_speed_mps": 6}},
                  {{"id": "bc", "from": "b", "to": "c", "start": {{"heading_deg": 0}}, "elements": [{{"type": "arc", "length_m": {q}, "radius_m": 10, "direction": "left"}}]}},
                  {{"id": "cd", "from": "c", "to": "d", "waypoints": [[90, 10], [90, 50]]}},
                  {{"id": "de", "from": "d", "to": "e", "start": {{"heading_deg": 90}}, "elements": [{{"type": "arc", "length_m": {q}, "radius_m": 10, "direction": "left"}}]}},
                  {{"id": "ef", "from": "e", "to": "f", "start": {{"heading_deg": 180}}, "elements": [{{"type": "line", "length_m": 80}}]}},
                  {{"id": "fg", "from": "f", "to": "g", "start": {{"heading_deg": 180}}, "elements": [{{"type": "arc", "length_m": {q}, "radius_m": 10, "direction": "left"}}]}},
                  {{"id": "gh", "from": "g", "to": "h", "waypoints": [[-10, 50], [-10, 10]]}},
                  {{"id": "ha", "from": "h", "to": "a", "start": {{"heading_deg": 270}}, "elements": [{{"type": "arc", "length_m": {q}, "radius_m": 10, "direction": "left"}}]}}
                  {extra}],
                "stations": [{{"id": "S1", "node": "a"}}, {{"id": "S2", "node": "c"}}, {{"id": "S3", "node": "e"}}],
                "station_pairs": "all"}}"#
        )
    }

    /// A link's section reaches the routes over it, station pairs' and
    /// given chains' alike, with the link's stretch of s; a route that is
    /// not a chain has no stretches.
    #[test]
    fn a_links_section_goes_with_it_into_every_route() {
        let text = loop_network("")
            .replace(
                r#""max_speed_mps": 6}"#,
                r#""max_speed_mps": 6, "section": "south"}"#,
            )
            .replace(
                r#""elements": [{"type": "line", "length_m": 80}]}"#,
                r#""elements": [{"type": "line", "length_m": 80}], "section": "north"}"#,
            )
            .replace(
                r#""station_pairs": "all"}"#,
                r#""station_pairs": "all", "routes": [{"id": "r", "links": ["ef", "fg"]},
                   {"id": "w", "waypoints": [[0, 0], [9, 0]]}]}"#,
            );
        let input = Input::from_json_str(&text, "net.json", Path::new(".")).unwrap();
        let route = |id: &str| {
            input
                .routes
                .iter()
                .map(|r| r.as_ref().unwrap())
                .find(|r| r.id == id)
                .unwrap()
        };
        let q = std::f64::consts::FRAC_PI_2 * 10.0;
        let s1s2 = route("S1->S2").link_stretches().unwrap().unwrap();
        let got: Vec<(&str, Option<&str>)> = s1s2
            .iter()
            .map(|l| (l.link_id.as_str(), l.section.as_deref()))
            .collect();
        assert_eq!(got, [("ab", Some("south")), ("bc", None)]);
        assert_eq!(s1s2[0].start_m, 0.0);
        assert!((s1s2[0].end_m - 80.0).abs() < 1e-9, "{}", s1s2[0].end_m);
        assert_eq!(s1s2[1].start_m, s1s2[0].end_m);
        let track = route("S1->S2").sample(0.1).unwrap();
        assert!((s1s2[1].end_m - (80.0 + q)).abs() < 1e-9);
        assert_eq!(s1s2[1].end_m, track.length_m);
        let r = route("r").link_stretches().unwrap().unwrap();
        assert_eq!(r[0].section.as_deref(), Some("north"));
        assert_eq!(r[1].section, None);
        assert_eq!(route("w").link_stretches().unwrap(), None);
    }

    #[test]
    fn station_pairs_follow_the_shortest_one_way_path() {
        let input = Input::from_json_str(&loop_network(""), "net.json", Path::new(".")).unwrap();
        assert_eq!(input.routes.len(), 6);
        let ids: Vec<&str> = input
            .routes
            .iter()
            .map(|r| r.as_ref().unwrap().id.as_str())
            .collect();
        assert_eq!(
            ids,
            ["S1->S2", "S1->S3", "S2->S1", "S2->S3", "S3->S1", "S3->S2"]
        );
        let s1s2 = input.routes[0].as_ref().unwrap();
        let Geometry::Chain(links) = &s1s2.geometry else {
            panic!()
        };
        assert_eq!(
            links.iter().map(|l| l.id.as_str()).collect::<Vec<_>>(),
            ["ab", "bc"]
        );
        // S2 -> S1 goes the long way round: the links are one-way
        let s2s1 = input.routes[2].as_ref().unwrap();
        let Geometry::Chain(links) = &s2s1.geometry else {
            panic!()
        };
        assert_eq!(links.len(), 6);
        // round the counter-clockwise loop the heading only grows, by three quarter turns in all,
        // across joints of splines (headings in (-pi, pi]) and elements (headings from the input)
        let t = s2s1.sample(0.1).unwrap();
        for w in t.heading_rad.windows(2) {
            assert!(
                w[1] - w[0] >= -1e-12 && w[1] - w[0] <= 0.1 * t.step_m + 1e-12,
                "heading jumps {} -> {}",
                w[0],
                w[1]
            );
        }
        let turned = t.heading_rad.last().unwrap() - t.heading_rad[0];
        assert!(
            (turned - 1.5 * std::f64::consts::PI).abs() < 1e-9,
            "{turned}"
        );
        let track = s1s2.sample(0.1).unwrap();
        let q = std::f64::consts::FRAC_PI_2 * 10.0;
        assert!((track.length_m - (80.0 + q)).abs() < 1e-9);
        // the joint at s = 80: the arc begins there, and the heading is continuous
        assert_eq!(track.limit_curvature_per_m[800], 0.1);
        assert!((track.heading_rad.last().unwrap() - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
        assert!(
            (track.x_m.last().unwrap() - 90.0).abs() < 1e-6
                && (track.y_m.last().unwrap() - 10.0).abs() < 1e-6
        );
        // link ab keeps its own 6 m/s
        let p = crate::minimum_time(&track, &crate::Limits::default()).unwrap();
        assert!(p.speed_mps[..800].iter().all(|&v| v <= 6.0 + 1e-12));
        assert_eq!(p.speed_mps[400], 6.0);
    }

    #[test]
    fn bad_links_fail_only_the_routes_that_use_them() {
        // a link that misses its to-node; a route through it, and a route naming a missing link
        let extra = r#", {"id": "ax", "from": "a", "to": "c", "waypoints": [[0, 0], [50, 5]]}"#;
        let text = loop_network(extra).replace(
            r#""station_pairs": "all""#,
            r#""station_pairs": [["S1", "S2"]], "routes": [{"id": "r1", "links": ["ax"]}, {"id": "r2", "links": ["ab", "zz"]}, {"id": "r3", "links": ["ab", "cd"]}]"#,
        );
        let input = Input::from_json_str(&text, "net.json", Path::new(".")).unwrap();
        let err = |k: usize| input.routes[k].as_ref().unwrap_err().1.to_string();
        assert!(
            err(0).starts_with(
                "route \"r1\" (#0): link \"ax\": its geometry ends at (50.000, 5.000, 0.000)"
            ),
            "{}",
            err(0)
        );
        assert!(err(0).contains("from its to-node \"c\""), "{}", err(0));
        assert_eq!(err(1), "route \"r2\" (#1): link \"zz\" is not in \"links\"");
        assert_eq!(
            err(2),
            "route \"r3\" (#2): link \"ab\" ends at node \"b\", but the next link \"cd\" starts at node \"c\""
        );
        assert!(input.routes[3].is_ok(), "the station pair still runs");
    }

    #[test]
    fn a_kink_between_links_is_named() {
        // d -> e drawn heading west instead of north: a 90° kink after c -> d
        let text = loop_network("").replace(
            r#""start": {"heading_deg": 90}"#,
            r#""start": {"heading_deg": 180}"#,
        );
        let input = Input::from_json_str(&text, "net.json", Path::new(".")).unwrap();
        // the link itself no longer reaches e, so its routes fail there first
        let failed: Vec<String> = input
            .routes
            .iter()
            .filter_map(|r| r.as_ref().err())
            .map(|e| e.1.to_string())
            .collect();
        assert!(
            failed.iter().all(|e| e.contains("link \"de\"")),
            "{failed:?}"
        );
        // a kink proper: two links that meet at a node at an angle
        let kinked = r#"{"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 10, "y": 0}, {"id": "c", "x": 10, "y": 10}],
            "links": [{"id": "ab", "from": "a", "to": "b", "waypoints": [[0, 0], [10, 0]]},
                      {"id": "bc", "from": "b", "to": "c", "waypoints": [[10, 0], [10, 10]]}],
            "routes": [{"id": "k", "links": ["ab", "bc"]}]}"#;
        let input = Input::from_json_str(kinked, "k.json", Path::new(".")).unwrap();
        let route = input.routes[0].as_ref().unwrap();
        let err = route.sample(0.1).unwrap_err().to_string();
        assert_eq!(
            err,
            "route \"k\": link \"ab\" ends 0 m and 90° away from where link \"bc\" begins (at most 0.05 m and 3°)"
        );
    }

    #[test]
    fn unreachable_and_unknown_stations_are_per_route_errors() {
        let text = r#"{"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 50, "y": 0}],
            "links": [{"id": "ab", "from": "a", "to": "b", "waypoints": [[0, 0], [50, 0]]}],
            "stations": [{"id": "A", "node": "a"}, {"id": "B", "node": "b"}, {"id": "Z", "node": "nowhere"}],
            "station_pairs": [["A", "B"], ["B", "A"], ["A", "Z"], ["A", "Q"]]}"#;
        let input = Input::from_json_str(text, "n.json", Path::new(".")).unwrap();
        assert!(input.routes[0].is_ok());
        let err = |k: usize| input.routes[k].as_ref().unwrap_err().1.to_string();
        assert!(
            err(1).contains("no path along the one-way links from station \"B\""),
            "{}",
            err(1)
        );
        assert!(
            err(2).contains("station \"Z\" is at node \"nowhere\", which is not in \"nodes\""),
            "{}",
            err(2)
        );
        assert!(
            err(3).contains("station \"Q\" is not in \"stations\""),
            "{}",
            err(3)
        );
    }

    /// The input's error, or route `k`'s.
    fn input_err(text: &str) -> Error {
        Input::from_json_str(text, "n.json", Path::new(".")).unwrap_err()
    }

    fn route_err(text: &str, k: usize) -> Error {
        let input = Input::from_json_str(text, "n.json", Path::new(".")).unwrap();
        input.routes[k].as_ref().unwrap_err().1.clone()
    }

    /// Two nodes 50 m apart and the straight link between them, then `rest`.
    fn line(rest: &str) -> String {
        format!(
            r#"{{"nodes": [{{"id": "a", "x": 0, "y": 0}}, {{"id": "b", "x": 50, "y": 0}}],
                "links": [{{"id": "ab", "from": "a", "to": "b", "waypoints": [[0, 0], [50, 0]]}}]{rest}}}"#
        )
    }

    #[test]
    fn a_network_that_cannot_be_built_refuses_the_input() {
        let nan = NodeSpec {
            id: "a".into(),
            x_m: 0.0,
            y_m: f64::NAN,
            z_m: 0.0,
        };
        let err = Network::new(&[nan], &[], &[]).unwrap_err();
        assert!(matches!(
            err.kind(),
            ErrorKind::NonFiniteNode { node, index: 0, field: "y_m", value } if node == "a" && value.is_nan()
        ));
        assert_eq!(
            err.to_string(),
            "network: node \"a\" (#0): y_m = NaN must be finite"
        );
        assert_eq!((err.field(), err.is_network()), (Some("y_m"), true));

        let err = input_err(
            r#"{"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "a", "x": 1, "y": 0}], "links": []}"#,
        );
        assert!(matches!(
            err.kind(),
            ErrorKind::DuplicateId { kind: IdKind::Node, id } if id == "a"
        ));
        assert_eq!(err.to_string(), "network: node id \"a\" is used twice");
        let err = input_err(
            r#"{"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 50, "y": 0}],
                "links": [{"id": "l", "from": "a", "to": "b", "waypoints": [[0, 0], [50, 0]]},
                          {"id": "l", "from": "b", "to": "a", "waypoints": [[50, 0], [0, 0]]}]}"#,
        );
        assert!(matches!(
            err.kind(),
            ErrorKind::DuplicateId { kind: IdKind::Link, id } if id == "l"
        ));
        assert_eq!(err.to_string(), "network: link id \"l\" is used twice");
        let err = input_err(&line(
            r#", "stations": [{"id": "S", "node": "a"}, {"id": "S", "node": "b"}]"#,
        ));
        assert!(matches!(
            err.kind(),
            ErrorKind::DuplicateId { kind: IdKind::Station, id } if id == "S"
        ));
        assert_eq!(err.to_string(), "network: station id \"S\" is used twice");

        let err = input_err(&line(r#", "station_pairs": "every""#));
        assert!(matches!(
            err.kind(),
            ErrorKind::UnknownStationPairs { found } if found == "every"
        ));
        assert_eq!(
            err.to_string(),
            "network: station_pairs = \"every\": expected \"all\" or a list of [from, to] pairs"
        );
    }

    #[test]
    fn a_bad_link_is_the_error_of_the_routes_over_it() {
        let over = |link: &str| {
            route_err(
                &line(r#", "routes": [{"id": "r", "links": ["x"]}]"#)
                    .replace(r#"]}], "routes""#, &format!(r#"]}}, {link}], "routes""#)),
                0,
            )
        };
        let link_error = |err: &Error| match err.kind() {
            ErrorKind::BrokenLink {
                route,
                index: Some(0),
                link,
                link_error,
            } if route.id == "r" && link == "x" => link_error.clone(),
            other => panic!("{other:?}"),
        };

        let err = over(r#"{"id": "x", "from": "b", "to": "q", "waypoints": [[50, 0], [90, 0]]}"#);
        assert_eq!(
            err.to_string(),
            "route \"r\" (#0): link \"x\": to-node \"q\" is not in \"nodes\""
        );
        assert!(matches!(
            link_error(&err).kind(),
            ErrorKind::UnknownNode { link, end: LinkEnd::To, node } if link == "x" && node == "q"
        ));
        assert_eq!(
            (err.route_id(), err.link_id(), err.field(), err.is_network()),
            (Some("r"), Some("x"), Some("to"), true)
        );
        let err = over(r#"{"id": "x", "from": "p", "to": "a", "waypoints": [[50, 0], [0, 0]]}"#);
        assert!(matches!(
            link_error(&err).kind(),
            ErrorKind::UnknownNode { end: LinkEnd::From, node, .. } if node == "p"
        ));
        assert!(
            err.to_string()
                .ends_with("link \"x\": from-node \"p\" is not in \"nodes\"")
        );

        let err = over(r#"{"id": "x", "from": "b", "to": "a", "waypoints": [[52, 0], [0, 0]]}"#);
        assert!(matches!(
            link_error(&err).kind(),
            ErrorKind::LinkOffNode { end: LinkEnd::From, gap_m, .. } if (gap_m - 2.0).abs() < 1e-12
        ));
        assert_eq!(
            err.to_string(),
            "route \"r\" (#0): link \"x\": its geometry starts at (52, 0, 0), 2.000 m from its from-node \"b\" at (50, 0, 0)"
        );
        assert_eq!(err.value(), Some(2.0));
        let err = over(
            r#"{"id": "x", "from": "b", "to": "a", "start": {"heading_deg": 180}, "elements": [{"type": "line", "length_m": 45}]}"#,
        );
        assert!(matches!(
            link_error(&err).kind(),
            ErrorKind::LinkOffNode { end: LinkEnd::To, node, .. } if node == "a"
        ));
        assert!(
            err.to_string().ends_with(
                "link \"x\": its geometry ends at (5.000, 0.000, 0.000), 5.000 m from its to-node \"a\" at (0, 0, 0)"
            ),
            "{err}"
        );

        let err = over(
            r#"{"id": "x", "from": "b", "to": "a", "start": {"x_m": 50, "heading_deg": 180}, "elements": [{"type": "line", "length_m": 50}]}"#,
        );
        assert!(matches!(
            link_error(&err).kind(),
            ErrorKind::StartOnLink { link } if link == "x"
        ));
        assert_eq!(
            err.to_string(),
            "route \"r\" (#0): link \"x\": a link's elements start at its from-node; give only start.heading_deg"
        );

        // an element of the link's is its error too, named by the link
        let err = over(
            r#"{"id": "x", "from": "b", "to": "a", "start": {"heading_deg": 180}, "elements": [{"type": "line", "length_m": 50, "radius_m": 4}]}"#,
        );
        assert!(matches!(
            link_error(&err).kind(),
            ErrorKind::ForeignElementField { route, index: None, element: 0, field: "radius_m", .. } if route.id == "x"
        ));
        assert!(
            err.to_string()
                .starts_with("route \"r\" (#0): link \"x\": element 0: line has no field radius_m"),
            "{err}"
        );
        assert_eq!(err.field(), Some("radius_m"));
        // ... but an element of no element's form refuses the input, as any key out of its form
        let text = line(r#", "routes": [{"id": "r", "links": ["ab"]}]"#).replace(
            r#""waypoints": [[0, 0], [50, 0]]}"#,
            r#""elements": [{"type": "line", "lenght_m": 50}]}"#,
        );
        let err = input_err(&text);
        assert!(matches!(err.kind(), ErrorKind::InvalidJson { .. }));
        assert!(
            err.to_string().contains("unknown field `lenght_m`"),
            "{err}"
        );
    }

    #[test]
    fn a_route_over_links_names_what_it_lacks() {
        let routes = r#", "routes": [{"id": "none", "links": []}, {"id": "zz", "links": ["ab", "zz"]},
                                     {"id": "own", "links": ["ab"], "waypoints": [[0, 0], [9, 0]]},
                                     {"id": "twice", "links": ["ab", "ab"]}]"#;
        let text = line(routes);
        let err = route_err(&text, 0);
        assert!(
            matches!(err.kind(), ErrorKind::NoLinks { route, index: Some(0) } if route.id == "none")
        );
        assert_eq!(err.to_string(), "route \"none\" (#0): links is empty");
        let err = route_err(&text, 1);
        assert!(matches!(err.kind(), ErrorKind::UnknownLink { link, .. } if link == "zz"));
        assert_eq!(
            err.to_string(),
            "route \"zz\" (#1): link \"zz\" is not in \"links\""
        );
        assert_eq!(
            (err.route_id(), err.link_id(), err.field()),
            (Some("zz"), Some("zz"), Some("links"))
        );
        let err = route_err(&text, 2);
        assert!(matches!(
            err.kind(),
            ErrorKind::LinksAndGeometry { index: Some(2), .. }
        ));
        assert_eq!(
            err.to_string(),
            "route \"own\" (#2): has links and its own geometry; give one"
        );
        let err = route_err(&text, 3);
        assert!(matches!(
            err.kind(),
            ErrorKind::LinksNotJoined { from_link, end_node, to_link, start_node, .. }
                if from_link == "ab" && end_node == "b" && to_link == "ab" && start_node == "a"
        ));
        assert_eq!(
            err.to_string(),
            "route \"twice\" (#3): link \"ab\" ends at node \"b\", but the next link \"ab\" starts at node \"a\""
        );

        let err = route_err(r#"{"routes": [{"id": "r", "links": ["ab"]}]}"#, 0);
        assert!(matches!(err.kind(), ErrorKind::NoNetwork { route, .. } if route.id == "r"));
        assert_eq!(
            err.to_string(),
            "route \"r\" (#0): follows links, but the input has no \"links\""
        );
    }

    #[test]
    fn station_pairs_name_the_stations_they_cannot_join() {
        let text = line(
            r#", "stations": [{"id": "A", "node": "a"}, {"id": "B", "node": "b"}, {"id": "A2", "node": "a"},
                              {"id": "Z", "node": "nowhere"}],
                "station_pairs": [["A", "Q"], ["A", "Z"], ["A", "A2"], ["B", "A"]]"#,
        );
        let err = route_err(&text, 0);
        assert!(matches!(
            err.kind(),
            ErrorKind::UnknownStation { route, index: Some(0), station } if route.id == "A->Q" && station == "Q"
        ));
        assert_eq!(
            err.to_string(),
            "route \"A->Q\" (#0): station \"Q\" is not in \"stations\""
        );
        let err = route_err(&text, 1);
        assert!(matches!(
            err.kind(),
            ErrorKind::StationAtUnknownNode { station, node, .. } if station == "Z" && node == "nowhere"
        ));
        assert_eq!(
            err.to_string(),
            "route \"A->Z\" (#1): station \"Z\" is at node \"nowhere\", which is not in \"nodes\""
        );
        let err = route_err(&text, 2);
        assert!(matches!(
            err.kind(),
            ErrorKind::SameNode { from_station, to_station, node, .. }
                if from_station == "A" && to_station == "A2" && node == "a"
        ));
        assert_eq!(
            err.to_string(),
            "route \"A->A2\" (#2): stations \"A\" and \"A2\" are at the same node \"a\""
        );
        let err = route_err(&text, 3);
        assert!(matches!(
            err.kind(),
            ErrorKind::NoPath { from_station, from_node, to_station, to_node, unusable, .. }
                if from_station == "B" && from_node == "b" && to_station == "A" && to_node == "a" && unusable.is_empty()
        ));
        assert_eq!(
            err.to_string(),
            "route \"B->A\" (#3): no path along the one-way links from station \"B\" (node \"b\") to station \"A\" (node \"a\")"
        );
        assert_eq!(
            (err.kind_name(), err.route_id(), err.is_network()),
            ("NoPath", Some("B->A"), true)
        );

        // a broken link leaving a node the search reached is named
        let text = text.replace(
            r#"[[0, 0], [50, 0]]}]"#,
            r#"[[0, 0], [50, 0]]}, {"id": "ba", "from": "b", "to": "a", "waypoints": [[50, 0], [0, 3]]}]"#,
        );
        let err = route_err(&text, 3);
        let ErrorKind::NoPath { unusable, .. } = err.kind() else {
            panic!("{err:?}")
        };
        assert!(matches!(
            unusable[..],
            [ref e] if matches!(e.kind(), ErrorKind::LinkOffNode { link, end: LinkEnd::To, .. } if link == "ba")
        ));
        assert!(
            err.to_string().ends_with(
                "(node \"a\"); unusable: link \"ba\": its geometry ends at (0.000, 3.000, 0.000), 3.000 m from its to-node \"a\" at (0, 0, 0)"
            ),
            "{err}"
        );
    }

    /// The network of an input text and its station pairs.
    fn network_of(text: &str) -> (Network, StationPairs) {
        let spec: InputSpec = serde_json::from_str(text).unwrap();
        (
            spec.network().unwrap().unwrap(),
            spec.station_pairs.clone().unwrap(),
        )
    }

    /// Each route as the one-pair-at-a-time API gives it (a search per pair).
    fn one_by_one(net: &Network, pairs: &[(String, String)], first: usize) -> Vec<ParsedRoute> {
        pairs
            .iter()
            .enumerate()
            .map(|(k, (a, b))| {
                net.pair_route(a, b, first + k)
                    .map_err(|e| (format!("{a}->{b}"), e))
            })
            .collect()
    }

    fn same(x: &[ParsedRoute], y: &[ParsedRoute]) {
        assert_eq!(x.len(), y.len());
        for (a, b) in x.iter().zip(y) {
            match (a, b) {
                (Ok(a), Ok(b)) => assert_eq!(a, b),
                (Err((ia, ea)), Err((ib, eb))) => {
                    assert_eq!(ia, ib);
                    assert_eq!(ea.to_string(), eb.to_string());
                }
                _ => panic!("{a:?} vs {b:?}"),
            }
        }
    }

    #[test]
    fn pair_routes_stream_what_a_search_per_pair_gives() {
        // a broken link and a dead end: errors per pair too
        let extra = r#", {"id": "ax", "from": "a", "to": "c", "waypoints": [[0, 0], [50, 5]]},
                        {"id": "gz", "from": "g", "to": "z", "waypoints": [[-10, 50], [-40, 50]]}"#;
        let text = loop_network(extra)
            .replace(r#"{"id": "h", "x": -10, "y": 10}"#, r#"{"id": "h", "x": -10, "y": 10}, {"id": "z", "x": -40, "y": 50}"#)
            .replace(r#"{"id": "S3", "node": "e"}"#, r#"{"id": "S3", "node": "e"}, {"id": "Z", "node": "z"}, {"id": "Q", "node": "nowhere"}"#);
        let (net, all) = network_of(&text);
        let pairs = net.pairs(&all).unwrap();
        assert_eq!(pairs.len(), 5 * 4);
        let mut stream = PairRoutes::new(net.clone(), all, 7).unwrap();
        assert_eq!((stream.len(), stream.remaining()), (20, 20));
        // in chunks of 3, as a batch reads them
        let mut got = Vec::new();
        loop {
            let chunk = stream.next_chunk(3, &|| false);
            if chunk.is_empty() {
                break;
            }
            assert!(chunk.len() <= 3);
            got.extend(chunk);
        }
        assert_eq!(stream.remaining(), 0);
        same(&got, &one_by_one(&net, &pairs, 7));
        // one search per from-station (Q's node is unknown: its pairs fail before one)
        assert_eq!(stream.searches(), 4);
        assert!(got.iter().any(|r| r.is_err()) && got.iter().any(|r| r.is_ok()));
        let ids: Vec<String> = got
            .iter()
            .map(|r| match r {
                Ok(r) => r.id.clone(),
                Err((id, _)) => id.clone(),
            })
            .collect();
        let expected: Vec<String> = pairs.iter().map(|(a, b)| format!("{a}->{b}")).collect();
        assert_eq!(ids, expected);
        // the index of each pair's error follows the first
        let Err((_, e)) = &got[got.iter().position(|r| r.is_err()).unwrap()] else {
            unreachable!()
        };
        assert!(e.to_string().contains("(#"), "{e}");

        // a list whose from-station changes back and forth: still one search per from-station
        let list: Vec<[String; 2]> = [
            ["S1", "S2"],
            ["S2", "S1"],
            ["S1", "S3"],
            ["S1", "Q"],
            ["Z", "S1"],
            ["S1", "Z"],
            ["S2", "S3"],
        ]
        .iter()
        .map(|[a, b]| [a.to_string(), b.to_string()])
        .collect();
        let listed: Vec<(String, String)> =
            list.iter().map(|[a, b]| (a.clone(), b.clone())).collect();
        let mut stream = PairRoutes::new(net.clone(), StationPairs::List(list), 0).unwrap();
        same(
            &stream.by_ref().collect::<Vec<_>>(),
            &one_by_one(&net, &listed, 0),
        );
        assert_eq!(stream.searches(), 3, "S1, S2 and Z");
    }

    #[test]
    fn kept_trees_are_bounded_and_the_same_as_new_ones() {
        let (net, _) = network_of(&loop_network(""));
        let mut trees = Trees {
            max_trees: 2,
            ..Trees::one()
        };
        for start in [0, 1, 0, 2, 0, 1] {
            let fresh = net.tree_from(start);
            let kept = trees.get(&net, start);
            assert_eq!((&kept.dist, &kept.via), (&fresh.dist, &fresh.via));
            assert!(trees.by_start.len() <= 2);
        }
        // 0 and 1 searched, 0 kept; 2 drops both; 0 again; 1 drops 2 and 0
        assert_eq!(trees.searches, 5);
        assert!(Trees::many(&net).max_trees > 1000);
    }

    #[test]
    fn pair_routes_stop_when_cancelled() {
        let (net, all) = network_of(&loop_network(""));
        let mut stream = PairRoutes::new(net, all, 0).unwrap();
        assert!(stream.next_chunk(10, &|| true).is_empty());
        assert_eq!(stream.remaining(), 6);
        let asked = std::cell::Cell::new(0);
        let chunk = stream.next_chunk(10, &|| {
            asked.set(asked.get() + 1);
            asked.get() > 2
        });
        assert_eq!(chunk.len(), 2);
        assert_eq!(stream.remaining(), 4);
        // "all" pairs of one station, or of none, are none
        let one = line(r#", "stations": [{"id": "A", "node": "a"}], "station_pairs": "all""#);
        let (net, all) = network_of(&one);
        assert!(PairRoutes::new(net, all, 0).unwrap().is_empty());
    }
}

//! A synthetic guideway network, deterministic for a seed: for station-pair
//! studies and for benchmarks of all pairs at city scale.
//!
//! # The layout
//!
//! A grid of one-way lines, R rows by C columns (both even), whose
//! directions alternate as Manhattan's streets do: row 0 runs east, row 1
//! west, and so on; column 0 runs south, column 1 north. The outermost
//! lines then form a counter-clockwise loop around the grid, and every
//! second block inside is a counter-clockwise loop of its own, so every
//! station reaches every other along the one-way links.
//!
//! - Row and column spacings are drawn between [`MIN_BLOCK_M`] and
//!   [`MAX_BLOCK_M`] (to 0.1 m).
//! - At every crossing a pod may go straight on or turn into the crossing
//!   line, in that line's direction. A turn is a clothoid from the straight
//!   to a radius of 12–25 m (drawn per crossing; the clothoid is half the
//!   radius long), a circular arc and a clothoid back: 90° in all,
//!   symmetric, so it leaves its line one tangent length T before the
//!   crossing and joins the other line T after it. Each line therefore has
//!   a node T before each crossing (where turns leave it) and T after (where
//!   they join), and the crossing itself is taken as grade-separated.
//! - The ground is a gentle terrain: a tilt of up to 10 ‰ each way and one
//!   hill of 2–5 m over 1–2 km wavelengths. Every node is on the ground and
//!   every link climbs or falls at the one grade that joins its nodes, at
//!   most about 41 ‰.
//! - A station stands in the middle of a block (a stretch of line between
//!   two crossings), at a node of its own name, and splits the block's link
//!   in two. The grid is the smallest (near square) with at least as many
//!   blocks as stations; the blocks that get one are drawn by the seed.
//!
//! Radii of 12 m and more are inside the loss map's range (3 m and up) at
//! every speed the default limits allow, so every route between two
//! stations evaluates under the default vehicle, loss map and limits (a
//! test holds it).
//!
//! Link ids are `FROM>TO` (node ids). Node ids name where they are: `S017`
//! for a station, `r3c4-ho` for row 3's node after (`o`, out) the crossing
//! with column 4 on the horizontal line (`h`), `r3c4-vi` for column 4's node
//! before it (`i`, in) on the vertical line.

use std::collections::HashMap;

use serde::Serialize;

use super::{Rng, SynthProblem, invalid};
use crate::error::Result;
use crate::geometry::{Direction, Element, ElementKind, Geometry, Link, Pose, link_ends};

/// The fewest stations a network has: one pair.
pub const MIN_STATIONS: usize = 2;
/// The most stations a network has. Its all pairs are then 10^10 routes.
pub const MAX_STATIONS: usize = 100_000;
/// The shortest spacing of rows and of columns, m.
pub const MIN_BLOCK_M: f64 = 120.0;
/// The longest spacing of rows and of columns, m.
pub const MAX_BLOCK_M: f64 = 240.0;

/// The network, in the shape of the input's network keys: it serializes to
/// an input that `prt-energy eval` reads, with `"station_pairs": "all"`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SynthNetwork {
    pub description: String,
    pub nodes: Vec<SynthNode>,
    pub links: Vec<SynthLink>,
    pub stations: Vec<SynthStation>,
    /// Always `"all"`.
    pub station_pairs: &'static str,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SynthNode {
    pub id: String,
    pub x_m: f64,
    pub y_m: f64,
    pub z_m: f64,
}

/// A link given by elements, starting at its from-node.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SynthLink {
    pub id: String,
    pub from: String,
    pub to: String,
    pub start: SynthStart,
    pub elements: Vec<SynthElement>,
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SynthStart {
    pub heading_deg: f64,
}

/// An element in the input's form (`null` for a clothoid's straight end).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum SynthElement {
    Line {
        length_m: f64,
        grade_permille: f64,
    },
    Arc {
        length_m: f64,
        radius_m: f64,
        direction: Direction,
        grade_permille: f64,
    },
    Clothoid {
        length_m: f64,
        start_radius_m: Option<f64>,
        end_radius_m: Option<f64>,
        direction: Direction,
        grade_permille: f64,
    },
}

impl From<&Element> for SynthElement {
    fn from(e: &Element) -> SynthElement {
        let (length_m, grade_permille) = (e.length_m, e.grade_permille);
        match e.kind {
            ElementKind::Line => SynthElement::Line {
                length_m,
                grade_permille,
            },
            ElementKind::Arc {
                radius_m,
                direction,
            } => SynthElement::Arc {
                length_m,
                radius_m,
                direction,
                grade_permille,
            },
            ElementKind::Clothoid {
                start_radius_m,
                end_radius_m,
                direction,
            } => SynthElement::Clothoid {
                length_m,
                start_radius_m,
                end_radius_m,
                direction,
                grade_permille,
            },
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SynthStation {
    pub id: String,
    pub node: String,
}

/// The grid's rows and columns for `stations` stations: both even (so the
/// outer lines close into a loop), near square, with the fewest blocks that
/// hold them.
pub fn grid_for(stations: usize) -> (usize, usize) {
    let blocks = |r: usize, c: usize| r * (c - 1) + c * (r - 1);
    let mut best: Option<(usize, usize)> = None;
    let mut rows = 2;
    loop {
        for cols in [rows, rows + 2] {
            if blocks(rows, cols) >= stations
                && best.is_none_or(|(r, c)| blocks(rows, cols) < blocks(r, c))
            {
                best = Some((rows, cols));
            }
        }
        if let Some(found) = best
            && blocks(rows, rows) >= stations
        {
            return found;
        }
        rows += 2;
    }
}

/// The gentle ground every node stands on.
#[derive(Debug, Clone, Copy)]
struct Terrain {
    tilt_x: f64,
    tilt_y: f64,
    hill_m: f64,
    kx: f64,
    ky: f64,
    phase_x: f64,
    phase_y: f64,
}

impl Terrain {
    fn draw(rng: &mut Rng) -> Terrain {
        let wave = |rng: &mut Rng| std::f64::consts::TAU / rng.uniform(1000.0, 2000.0);
        Terrain {
            tilt_x: rng.uniform(-0.01, 0.01),
            tilt_y: rng.uniform(-0.01, 0.01),
            hill_m: rng.uniform(2.0, 5.0),
            kx: wave(rng),
            ky: wave(rng),
            phase_x: rng.uniform(0.0, std::f64::consts::TAU),
            phase_y: rng.uniform(0.0, std::f64::consts::TAU),
        }
    }

    fn z_m(&self, x: f64, y: f64) -> f64 {
        self.tilt_x * x
            + self.tilt_y * y
            + self.hill_m * (self.kx * x + self.phase_x).sin() * (self.ky * y + self.phase_y).sin()
    }
}

/// A 90° turn's elements, level, to the left or right: clothoid, arc,
/// clothoid, with the clothoids half the radius long.
fn turn_elements(radius_m: f64, direction: Direction) -> Vec<Element> {
    let spiral_m = radius_m / 2.0;
    let arc_m = radius_m * std::f64::consts::FRAC_PI_2 - spiral_m;
    vec![
        Element::clothoid(spiral_m, None, Some(radius_m), direction),
        Element::arc(arc_m, radius_m, direction),
        Element::clothoid(spiral_m, Some(radius_m), None, direction),
    ]
}

/// A turn's tangent length: how far before the crossing it leaves its line
/// (and after it, joins the other), from the core's own integration of it.
fn tangent_length_m(radius_m: f64) -> Result<f64> {
    let link = Link {
        id: "turn".into(),
        geometry: Geometry::Elements {
            start: Pose::default(),
            elements: turn_elements(radius_m, Direction::Left),
        },
        max_speed_mps: None,
        section: None,
    };
    let (_, end, _) = link_ends(&link)?;
    // symmetric, so the same along the first line and across it
    Ok((end[0] + end[1]) / 2.0)
}

/// To 0.1 mm: short to print, and far inside the 0.05 m a link may miss its node by.
fn tenth_mm(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

/// The network of `stations` stations for `seed`.
pub fn network(stations: usize, seed: u64) -> Result<SynthNetwork> {
    if stations < MIN_STATIONS {
        return Err(invalid(
            "stations",
            stations as f64,
            SynthProblem::TooFewStations { min: MIN_STATIONS },
        ));
    }
    if stations > MAX_STATIONS {
        return Err(invalid(
            "stations",
            stations as f64,
            SynthProblem::TooManyStations { max: MAX_STATIONS },
        ));
    }
    let (rows, cols) = grid_for(stations);
    let mut rng = Rng::new(seed);
    let spacing = |rng: &mut Rng, n: usize| {
        let mut at = vec![0.0];
        for _ in 1..n {
            let step = (rng.uniform(MIN_BLOCK_M, MAX_BLOCK_M) * 10.0).round() / 10.0;
            at.push(at[at.len() - 1] + step);
        }
        at
    };
    let xs = spacing(&mut rng, cols);
    let ys = spacing(&mut rng, rows);
    let terrain = Terrain::draw(&mut rng);
    let mut radius_m = Vec::with_capacity(rows * cols);
    let mut tangent_m = Vec::with_capacity(rows * cols);
    for _ in 0..rows * cols {
        let r = (rng.uniform(12.0, 25.0) * 10.0).round() / 10.0;
        radius_m.push(r);
        tangent_m.push(tangent_length_m(r)?);
    }
    let mut net = Builder {
        terrain,
        nodes: Vec::new(),
        node_at: HashMap::new(),
        links: Vec::new(),
    };
    // directions: +1 east / north, -1 west / south
    let east = |r: usize| if r.is_multiple_of(2) { 1.0 } else { -1.0 };
    let north = |c: usize| if c.is_multiple_of(2) { -1.0 } else { 1.0 };
    // a line's nodes around a crossing exist where the line goes on that way
    let h_in = |r: usize, c: usize| if east(r) > 0.0 { c > 0 } else { c + 1 < cols };
    let h_out = |r: usize, c: usize| if east(r) > 0.0 { c + 1 < cols } else { c > 0 };
    let v_in = |r: usize, c: usize| if north(c) > 0.0 { r > 0 } else { r + 1 < rows };
    let v_out = |r: usize, c: usize| if north(c) > 0.0 { r + 1 < rows } else { r > 0 };
    let id = |r: usize, c: usize, end: &str| format!("r{r}c{c}-{end}");
    for r in 0..rows {
        for c in 0..cols {
            let t = tangent_m[r * cols + c];
            let (x, y, ex, ny) = (xs[c], ys[r], east(r), north(c));
            if h_in(r, c) {
                net.node(id(r, c, "hi"), x - t * ex, y);
            }
            if h_out(r, c) {
                net.node(id(r, c, "ho"), x + t * ex, y);
            }
            if v_in(r, c) {
                net.node(id(r, c, "vi"), x, y - t * ny);
            }
            if v_out(r, c) {
                net.node(id(r, c, "vo"), x, y + t * ny);
            }
        }
    }
    // the crossings: straight on, then the turns
    let h_heading = |r: usize| if east(r) > 0.0 { 0.0 } else { 180.0 };
    let v_heading = |c: usize| if north(c) > 0.0 { 90.0 } else { 270.0 };
    for r in 0..rows {
        for c in 0..cols {
            let (radius, h, v) = (radius_m[r * cols + c], h_heading(r), v_heading(c));
            // a turn from heading a to heading b goes left when b is 90° counter-clockwise of a
            let side = |a: f64, b: f64| {
                if (b - a).rem_euclid(360.0) == 90.0 {
                    Direction::Left
                } else {
                    Direction::Right
                }
            };
            if h_in(r, c) && h_out(r, c) {
                net.straight(id(r, c, "hi"), id(r, c, "ho"), h);
            }
            if v_in(r, c) && v_out(r, c) {
                net.straight(id(r, c, "vi"), id(r, c, "vo"), v);
            }
            if h_in(r, c) && v_out(r, c) {
                let els = turn_elements(radius, side(h, v));
                net.link(id(r, c, "hi"), id(r, c, "vo"), h, els);
            }
            if v_in(r, c) && h_out(r, c) {
                let els = turn_elements(radius, side(v, h));
                net.link(id(r, c, "vi"), id(r, c, "ho"), v, els);
            }
        }
    }
    // the blocks, each from one crossing's out-node to the next one's in-node
    let mut blocks: Vec<Block> = Vec::new();
    for r in 0..rows {
        for c in 0..cols - 1 {
            let (a, b) = if east(r) > 0.0 {
                (c, c + 1)
            } else {
                (c + 1, c)
            };
            blocks.push(Block {
                from: id(r, a, "ho"),
                to: id(r, b, "hi"),
                heading_deg: h_heading(r),
            });
        }
    }
    for c in 0..cols {
        for r in 0..rows - 1 {
            let (a, b) = if north(c) > 0.0 {
                (r, r + 1)
            } else {
                (r + 1, r)
            };
            blocks.push(Block {
                from: id(a, c, "vo"),
                to: id(b, c, "vi"),
                heading_deg: v_heading(c),
            });
        }
    }
    // which blocks get a station: the first `stations` of a shuffle, in block order
    let mut order: Vec<usize> = (0..blocks.len()).collect();
    for k in 0..stations {
        let j = k + (rng.next_u64() % (order.len() - k) as u64) as usize;
        order.swap(k, j);
    }
    let mut chosen = order[..stations].to_vec();
    chosen.sort_unstable();
    let mut has_station = vec![None; blocks.len()];
    let width = stations.to_string().len();
    let mut station_list = Vec::with_capacity(stations);
    for (n, &b) in chosen.iter().enumerate() {
        let name = format!("S{:0width$}", n + 1);
        has_station[b] = Some(name.clone());
        station_list.push(SynthStation {
            id: name.clone(),
            node: name,
        });
    }
    for (block, station) in blocks.iter().zip(has_station) {
        match station {
            None => net.straight(block.from.clone(), block.to.clone(), block.heading_deg),
            Some(name) => {
                let (p, q) = (net.at(&block.from), net.at(&block.to));
                net.node(name.clone(), (p.0 + q.0) / 2.0, (p.1 + q.1) / 2.0);
                net.straight(block.from.clone(), name.clone(), block.heading_deg);
                net.straight(name, block.to.clone(), block.heading_deg);
            }
        }
    }
    Ok(SynthNetwork {
        description: format!(
            "prt-energy synth --network {stations} --seed {seed}: a grid of {rows} x {cols} one-way lines \
             (rows and columns {MIN_BLOCK_M}-{MAX_BLOCK_M} m apart) whose blocks loop counter-clockwise, \
             clothoid turns of R = 12-25 m at every crossing, links graded with the terrain, \
             {stations} stations mid-block; every ordered station pair is a route"
        ),
        nodes: net.nodes,
        links: net.links,
        stations: station_list,
        station_pairs: "all",
    })
}

/// A stretch of line between two crossings.
struct Block {
    from: String,
    to: String,
    heading_deg: f64,
}

/// The nodes and links as they are made.
struct Builder {
    terrain: Terrain,
    nodes: Vec<SynthNode>,
    /// A node's place in `nodes`, by id.
    node_at: HashMap<String, usize>,
    links: Vec<SynthLink>,
}

impl Builder {
    fn node(&mut self, id: String, x: f64, y: f64) {
        let z = self.terrain.z_m(x, y);
        self.node_at.insert(id.clone(), self.nodes.len());
        self.nodes.push(SynthNode {
            id,
            x_m: tenth_mm(x),
            y_m: tenth_mm(y),
            z_m: tenth_mm(z),
        });
    }

    /// A node's place as printed: x, y, z. Every node is made before the
    /// links that name it.
    fn at(&self, id: &str) -> (f64, f64, f64) {
        let n = &self.nodes[self.node_at[id]];
        (n.x_m, n.y_m, n.z_m)
    }

    fn straight(&mut self, from: String, to: String, heading_deg: f64) {
        let (p, q) = (self.at(&from), self.at(&to));
        let length = (q.0 - p.0).hypot(q.1 - p.1);
        self.link(from, to, heading_deg, vec![Element::line(length)]);
    }

    /// A link of these level elements, all given the grade that joins its nodes.
    fn link(&mut self, from: String, to: String, heading_deg: f64, elements: Vec<Element>) {
        let (p, q) = (self.at(&from), self.at(&to));
        let length: f64 = elements.iter().map(|e| e.length_m).sum();
        let grade_permille = (q.2 - p.2) / length * 1000.0;
        self.links.push(SynthLink {
            id: format!("{from}>{to}"),
            from,
            to,
            start: SynthStart { heading_deg },
            elements: elements
                .iter()
                .map(|e| SynthElement::from(&e.with_grade_permille(grade_permille)))
                .collect(),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::evaluate_all;
    use crate::error::ErrorKind;
    use crate::network::Input;

    fn input_of(net: &SynthNetwork) -> Input {
        let text = serde_json::to_string(net).unwrap();
        Input::from_json_str(&text, "synth", std::path::Path::new(".")).unwrap()
    }

    #[test]
    fn the_grid_is_even_near_square_and_the_smallest_that_holds_the_stations() {
        let blocks = |(r, c): (usize, usize)| r * (c - 1) + c * (r - 1);
        for n in [2, 4, 5, 24, 25, 100, 480, 481, 500, 4_000] {
            let (r, c) = grid_for(n);
            assert!(
                r % 2 == 0 && c % 2 == 0 && (c == r || c == r + 2),
                "{n}: {r} x {c}"
            );
            assert!(blocks((r, c)) >= n, "{n}");
            // no smaller even grid of either shape holds them
            for rows in (2..r).step_by(2) {
                assert!(blocks((rows, rows + 2)) < n, "{n}: {rows} x {}", rows + 2);
            }
            if c == r + 2 {
                assert!(blocks((r, r)) < n);
            }
        }
        assert_eq!(grid_for(2), (2, 2));
        assert_eq!(grid_for(500), (16, 18));
    }

    #[test]
    fn deterministic_for_a_seed_and_varied_by_it() {
        let a = network(30, 7).unwrap();
        assert_eq!(a, network(30, 7).unwrap());
        let b = network(30, 8).unwrap();
        assert_ne!(a.nodes, b.nodes);
        // the blocks that hold a station: where each station's in-link comes from
        let places = |n: &SynthNetwork| -> Vec<String> {
            n.stations
                .iter()
                .map(|s| {
                    n.links
                        .iter()
                        .find(|l| l.to == s.node)
                        .unwrap()
                        .from
                        .clone()
                })
                .collect()
        };
        assert_ne!(places(&a), places(&b));
        assert_eq!(a.stations.len(), 30);
        assert_eq!(a.stations[0].id, "S01");
        assert_eq!(a.station_pairs, "all");
        // ids are unique, and every link joins two nodes of the network
        let nodes: std::collections::HashSet<&str> =
            a.nodes.iter().map(|n| n.id.as_str()).collect();
        assert_eq!(nodes.len(), a.nodes.len());
        let links: std::collections::HashSet<&str> =
            a.links.iter().map(|l| l.id.as_str()).collect();
        assert_eq!(links.len(), a.links.len());
        assert!(
            a.links
                .iter()
                .all(|l| nodes.contains(l.from.as_str()) && nodes.contains(l.to.as_str()))
        );
        assert!(a.stations.iter().all(|s| nodes.contains(s.node.as_str())));
    }

    #[test]
    fn links_are_graded_and_turns_are_clothoid_arc_clothoid() {
        let net = network(60, 3).unwrap();
        let grades: Vec<f64> = net
            .links
            .iter()
            .flat_map(|l| &l.elements)
            .map(|e| match *e {
                SynthElement::Line { grade_permille, .. }
                | SynthElement::Arc { grade_permille, .. }
                | SynthElement::Clothoid { grade_permille, .. } => grade_permille,
            })
            .collect();
        assert!(grades.iter().all(|g| g.abs() <= 42.0), "{grades:?}");
        assert!(grades.iter().filter(|g| g.abs() > 1.0).count() > grades.len() / 2);
        let turns: Vec<&SynthLink> = net.links.iter().filter(|l| l.elements.len() == 3).collect();
        assert!(!turns.is_empty());
        for t in turns {
            let [
                SynthElement::Clothoid {
                    start_radius_m: None,
                    end_radius_m: Some(r0),
                    ..
                },
                SynthElement::Arc { radius_m, .. },
                SynthElement::Clothoid {
                    start_radius_m: Some(r1),
                    end_radius_m: None,
                    ..
                },
            ] = t.elements[..]
            else {
                panic!("{t:?}")
            };
            assert!(r0 == radius_m && r1 == radius_m && (12.0..=25.0).contains(&radius_m));
        }
    }

    #[test]
    fn every_pair_evaluates_under_the_defaults() {
        for (stations, seed) in [(2, 1), (9, 2), (20, 5)] {
            let input = input_of(&network(stations, seed).unwrap());
            assert_eq!(input.routes.len(), stations * (stations - 1));
            let routes: Vec<_> = input.routes.into_iter().collect();
            for outcome in evaluate_all(&routes, &input.settings, false) {
                match outcome.result {
                    Ok(r) => assert!(r.summary.length_m > 60.0, "{}", outcome.route_id),
                    Err(e) => panic!(
                        "{stations} stations, seed {seed}: {}: {e}",
                        outcome.route_id
                    ),
                }
            }
        }
    }

    #[test]
    fn station_counts_are_bounded() {
        for (n, min_or_max) in [(0, false), (1, false), (MAX_STATIONS + 1, true)] {
            let err = network(n, 1).unwrap_err();
            assert!(
                matches!(
                    err.kind(),
                    ErrorKind::InvalidSynthOption {
                        field: "stations",
                        ..
                    }
                ),
                "{err:?}"
            );
            let expected = if min_or_max {
                "at most 100000"
            } else {
                "at least 2"
            };
            assert!(err.to_string().contains(expected), "{err}");
        }
    }
}

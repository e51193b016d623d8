//! Station-pair routes through a network: the shortest path by length is
//! taken, also over parallel links, and equal-length ties come out the
//! same every time. The networks are JSON input files read as the CLI
//! reads them.

use std::f64::consts::PI;

use prt_core::network::Input;
use prt_core::{Driving, Geometry, Route, evaluate_route};

/// Writes `json` to a file of its own in the temp folder and reads it back
/// as an input, as `prt eval <file>` does.
fn load(json: &str, name: &str) -> Input {
    let path = std::env::temp_dir().join(format!(
        "prt-core-network-paths-{}-{name}.json",
        std::process::id()
    ));
    std::fs::write(&path, json).unwrap();
    let input = Input::from_path(&path, None);
    std::fs::remove_file(&path).unwrap();
    input.unwrap()
}

/// The route with this id: its link ids.
fn route<'a>(input: &'a Input, id: &str) -> &'a Route {
    input
        .routes
        .iter()
        .map(|r| r.as_ref().unwrap_or_else(|(id, e)| panic!("{id}: {e}")))
        .find(|r| r.id == id)
        .unwrap_or_else(|| panic!("no route {id}"))
}

fn links(route: &Route) -> Vec<&str> {
    let Geometry::Chain(links) = &route.geometry else {
        panic!("{} does not follow links", route.id)
    };
    links.iter().map(|l| l.id.as_str()).collect()
}

/// A network input from its link objects (JSON text, in order).
fn network(nodes: &str, links: &[&str], stations: &str, pairs: &str, routes: &str) -> String {
    format!(
        r#"{{"nodes": [{nodes}], "links": [{}], "stations": [{stations}], "station_pairs": {pairs}{routes}}}"#,
        links.join(", ")
    )
}

const LINE_NODES: &str = r#"{"id": "a", "x_m": 0, "y_m": 0}, {"id": "p", "x_m": 40, "y_m": 0},
    {"id": "b", "x_m": 100, "y_m": 0}"#;
const DETOUR: &str =
    r#"{"id": "a>b-detour", "from": "a", "to": "b", "waypoints": [[0, 0], [50, -40], [100, 0]]}"#;
const A_P: &str = r#"{"id": "a>p", "from": "a", "to": "p", "start": {"heading_deg": 0},
    "elements": [{"type": "line", "length_m": 40}]}"#;
const P_B_BOW: &str =
    r#"{"id": "p>b-bow", "from": "p", "to": "b", "waypoints": [[40, 0], [70, 10], [100, 0]]}"#;
const P_B: &str = r#"{"id": "p>b", "from": "p", "to": "b", "start": {"heading_deg": 0},
    "elements": [{"type": "line", "length_m": 60}]}"#;

/// a to b: directly by a 40 m deep detour (one link, found first), or via p
/// (40 m, then 60 m straight or a bowed parallel link). The route A->B is
/// a>p then the straight p>b, 100 m; P->B takes the straight of the two
/// parallel links; in either input order of the links, the longer
/// alternatives listed first or last.
#[test]
fn the_shortest_path_and_the_shorter_parallel_link_are_taken() {
    let stations =
        r#"{"id": "A", "node": "a"}, {"id": "P", "node": "p"}, {"id": "B", "node": "b"}"#;
    let pairs = r#"[["A", "B"], ["P", "B"]]"#;
    // the alternatives as routes of their own, to know their lengths
    let own = r#", "routes": [{"id": "detour", "links": ["a>b-detour"]}, {"id": "bow", "links": ["p>b-bow"]}]"#;
    let forward = [DETOUR, A_P, P_B_BOW, P_B];
    let mut backward = forward;
    backward.reverse();
    for (name, order) in [("forward", forward), ("backward", backward)] {
        let input = load(
            &network(LINE_NODES, &order, stations, pairs, own),
            &format!("shortest-{name}"),
        );
        let (detour, bow) = (
            route(&input, "detour").length_m().unwrap(),
            route(&input, "bow").length_m().unwrap(),
        );
        // the alternatives are genuinely longer
        assert!(detour > 120.0 && detour < 140.0, "{detour}");
        assert!(bow > 62.0 && bow < 66.0, "{bow}");

        let ab = route(&input, "A->B");
        assert_eq!(links(ab), ["a>p", "p>b"], "{name}");
        let pb = route(&input, "P->B");
        assert_eq!(links(pb), ["p>b"], "{name}");
        // the chosen routes drive, and are as long as their links
        for (r, want) in [(ab, 100.0), (pb, 60.0)] {
            let s = evaluate_route(r, &input.settings, &Driving::MinimumTime, false)
                .unwrap()
                .summary;
            assert!((s.length_m - want).abs() < 1e-9, "{}: {}", r.id, s.length_m);
            assert!((r.length_m().unwrap() - want).abs() < 1e-9);
        }
    }
}

/// Two parallel links of the same length (two 50 m straights from a to b):
/// the one listed first is taken, whichever that is. This is the rule the
/// network code gives (its outgoing links in input order, a path replaced
/// only by a strictly shorter one).
#[test]
fn of_equal_parallel_links_the_first_listed_is_taken() {
    let nodes = r#"{"id": "a", "x_m": 0, "y_m": 0}, {"id": "b", "x_m": 50, "y_m": 0}"#;
    let link = |id: &str| {
        format!(
            r#"{{"id": "{id}", "from": "a", "to": "b", "start": {{"heading_deg": 0}},
                "elements": [{{"type": "line", "length_m": 50}}]}}"#
        )
    };
    let stations = r#"{"id": "A", "node": "a"}, {"id": "B", "node": "b"}"#;
    let (one, two) = (link("one"), link("two"));
    for (order, want) in [([&one, &two], "one"), ([&two, &one], "two")] {
        let order = order.map(String::as_str);
        let input = load(
            &network(nodes, &order, stations, r#"[["A", "B"]]"#, ""),
            &format!("parallel-{want}"),
        );
        let ab = route(&input, "A->B");
        assert_eq!(links(ab), [want]);
        assert_eq!(ab.length_m().unwrap(), 50.0);
    }
}

/// a to b over one of two mirror-image S-bends of the same length, via u
/// (left of the axis) or d (right): the route takes the one whose link into
/// b is listed first in "links" (the documented tie rule), whole, as long as
/// the tie, and the same path every time the input is read.
#[test]
fn an_equal_length_tie_through_different_nodes_is_one_whole_path_and_stable() {
    // arcs of R = 50 m turning 30°: left-right to u, right-left from u to b
    let (r, turn) = (50.0, PI / 6.0);
    let arc = r * turn;
    let y = 2.0 * r * (1.0 - turn.cos());
    let nodes = format!(
        r#"{{"id": "a", "x_m": 0, "y_m": 0}}, {{"id": "b", "x_m": {x}, "y_m": 0}},
           {{"id": "u", "x_m": {h}, "y_m": {y}}}, {{"id": "d", "x_m": {h}, "y_m": {ny}}}"#,
        x = 4.0 * r * turn.sin(),
        h = 2.0 * r * turn.sin(),
        ny = -y
    );
    let bend = |id: &str, from: &str, to: &str, first: &str, second: &str| {
        format!(
            r#"{{"id": "{id}", "from": "{from}", "to": "{to}", "start": {{"heading_deg": 0}},
                "elements": [{{"type": "arc", "length_m": {arc}, "radius_m": {r}, "direction": "{first}"}},
                             {{"type": "arc", "length_m": {arc}, "radius_m": {r}, "direction": "{second}"}}]}}"#
        )
    };
    let au = bend("a>u", "a", "u", "left", "right");
    let ub = bend("u>b", "u", "b", "right", "left");
    let ad = bend("a>d", "a", "d", "right", "left");
    let db = bend("d>b", "d", "b", "left", "right");
    let stations = r#"{"id": "A", "node": "a"}, {"id": "B", "node": "b"}"#;
    let own = r#", "routes": [{"id": "via-u", "links": ["a>u", "u>b"]}, {"id": "via-d", "links": ["a>d", "d>b"]}]"#;
    let tie = 4.0 * arc;
    let (u, d) = (["a>u", "u>b"], ["a>d", "d>b"]);
    for (name, order, want) in [
        ("u-first", [&au, &ub, &ad, &db], u),
        ("d-first", [&ad, &db, &au, &ub], d),
        ("d>b first", [&db, &au, &ub, &ad], d),
        ("u>b first", [&ad, &ub, &db, &au], u),
    ] {
        let text = network(
            &nodes,
            &order.map(String::as_str),
            stations,
            r#"[["A", "B"]]"#,
            own,
        );
        let input = load(&text, &format!("tie-{name}"));
        // a genuine tie: both paths drive and are equally long
        let (via_u, via_d) = (route(&input, "via-u"), route(&input, "via-d"));
        assert_eq!(via_u.length_m().unwrap(), via_d.length_m().unwrap());
        assert!((via_u.length_m().unwrap() - tie).abs() < 1e-9);

        let ab = route(&input, "A->B");
        let chosen = links(ab);
        assert_eq!(chosen, want, "{name}");
        assert_eq!(ab.length_m().unwrap(), via_u.length_m().unwrap());
        let s = evaluate_route(ab, &input.settings, &Driving::MinimumTime, false)
            .unwrap()
            .summary;
        assert!((s.length_m - tie).abs() < 1e-9, "{}", s.length_m);
        // read again: the same path
        for _ in 0..3 {
            let again = load(&text, &format!("tie-{name}-again"));
            assert_eq!(links(route(&again, "A->B")), chosen, "{name}");
        }
    }
}

#[test]
fn a_list_of_pairs_in_any_order_takes_the_paths_of_all_pairs() {
    // a synthesized grid: many near-equal paths, several links into most nodes
    let net = prt_core::synth::network::network(24, 9).unwrap();
    let text = serde_json::to_string(&net).unwrap();
    let all = load(&text, "synth-all");
    assert_eq!(all.routes.len(), 24 * 23);
    // the same pairs listed in a scrambled order, every from-station coming back often
    let mut ids: Vec<String> = all
        .routes
        .iter()
        .map(|r| r.as_ref().unwrap().id.clone())
        .collect();
    let n = ids.len();
    ids = (0..n).map(|k| ids[(k * 97) % n].clone()).collect();
    let list: Vec<[&str; 2]> = ids
        .iter()
        .map(|id| {
            let (a, b) = id.split_once("->").unwrap();
            [a, b]
        })
        .collect();
    let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
    value["station_pairs"] = serde_json::json!(list);
    let listed = load(&value.to_string(), "synth-list");
    assert_eq!(listed.routes.len(), n);
    for (id, r) in ids.iter().zip(&listed.routes) {
        let r = r.as_ref().unwrap();
        assert_eq!(&r.id, id);
        assert_eq!(r, route(&all, id), "{id}");
    }
}

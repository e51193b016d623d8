//! `prt-energy synth --network N` and the station pairs of the network it
//! writes, through the real binary: what a user sees.

use std::path::Path;

mod cli_support;
use cli_support::{bin, run};

#[test]
fn a_synthesized_network_is_deterministic_and_every_pair_runs() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        dir.path().join("a.json"),
        dir.path().join("b.json"),
        dir.path().join("c.json"),
    );
    for (path, seed) in [(&a, "4"), (&b, "4"), (&c, "5")] {
        let (code, _, err) = run(bin()
            .args(["synth", "--network", "16", "--seed", seed, "-o"])
            .arg(path));
        assert_eq!(code, 0, "{err}");
        assert!(
            err.contains("a network of 16 stations") && err.contains("240 station pairs"),
            "{err}"
        );
    }
    let read = |p: &Path| std::fs::read_to_string(p).unwrap();
    assert_eq!(read(&a), read(&b));
    assert_ne!(read(&a), read(&c));

    let csv = dir.path().join("pairs.csv");
    let (code, _, err) = run(bin().arg("eval").arg(&a).args(["-q", "--csv"]).arg(&csv));
    assert_eq!(code, 0, "every pair runs: {err}");
    let text = read(&csv);
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), 16 * 15);
    // "all" pairs in their order: each station to every other, from-major
    let ids: Vec<&str> = rows.iter().map(|r| r.split(',').next().unwrap()).collect();
    let mut expected = Vec::new();
    for i in 1..=16 {
        for j in (1..=16).filter(|&j| j != i) {
            expected.push(format!("S{i:02}->S{j:02}"));
        }
    }
    assert_eq!(ids, expected);
    // no error column filled
    assert!(rows.iter().all(|r| r.ends_with(',')), "{text}");
}

#[test]
fn synth_network_refuses_what_it_cannot_write() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("net.jsonl");
    let (code, _, err) = run(bin().args(["synth", "--network", "8", "-o"]).arg(&out));
    assert_eq!(code, 2);
    assert!(err.contains("not JSON Lines"), "{err}");
    assert!(!out.exists());

    let out = dir.path().join("net.json");
    let (code, _, err) = run(bin().args(["synth", "--network", "1", "-o"]).arg(&out));
    assert_eq!(code, 2);
    assert!(
        err.contains("synth: stations = 1 must be at least 2 stations"),
        "{err}"
    );
    assert!(!out.exists());

    // routes and a network are two different outputs
    let (code, _, err) = run(bin()
        .args(["synth", "--network", "8", "--routes", "5", "-o"])
        .arg(&out));
    assert_eq!(code, 2);
    assert!(err.contains("cannot be used with"), "{err}");
    assert!(!out.exists());
}

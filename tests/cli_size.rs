//! `prt-energy size` as a user runs it: the table, the CSV, JSON, envelope
//! and load files, bad sizing input, exit codes.

mod cli_support;
use cli_support::{bin, example, run, write};

/// Two straights, one of them twice as long, and a route that cannot run.
const ROUTES: &str = r#"[
    {"id": "short", "elements": [{"type": "line", "length_m": 100}]},
    {"id": "long", "elements": [{"type": "line", "length_m": 300}]}
]"#;

fn input(sizing: &str) -> String {
    format!(r#"{{"sizing": {sizing}, "routes": {ROUTES}}}"#)
}

#[test]
fn size_prints_the_table_and_writes_every_file() {
    let dir = tempfile::tempdir().unwrap();
    let inp = write(
        dir.path(),
        "in.json",
        &input(r#"{"fleet": {"headway_s": 5}}"#),
    );
    let (csv, json, env, load) = (
        dir.path().join("s.csv"),
        dir.path().join("s.json"),
        dir.path().join("env.csv"),
        dir.path().join("load.csv"),
    );
    let (code, out, err) = run(bin()
        .arg("size")
        .arg(&inp)
        .arg("--csv")
        .arg(&csv)
        .arg("--json")
        .arg(&json)
        .arg("--envelope")
        .arg(&env)
        .arg("--load")
        .arg(&load));
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("route "), "{out}");
    assert!(out.contains("batch: 2 routes, 2 sized, 0 failed"), "{out}");
    assert!(out.contains("fleet: 2 pods"), "{out}");

    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("route_id,time_s,peak_motoring_force_kn,"),
        "{header}"
    );
    assert!(header.contains(",sc_energy_kj,sc_capacitance_f,") && header.ends_with(",error"));
    assert_eq!(lines.count(), 2);

    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let routes = v["routes"].as_array().unwrap();
    assert_eq!(routes.len(), 2);
    assert_eq!(routes[1]["route_id"], "long");
    assert!(routes[1]["error"].is_null());
    let long_energy = routes[1]["sc_energy_j"].as_f64().unwrap();
    assert!(long_energy > routes[0]["sc_energy_j"].as_f64().unwrap());
    // the CSV's kJ are the JSON's J
    let csv_row = text.lines().nth(2).unwrap();
    let col = header.split(',').position(|c| c == "sc_energy_kj").unwrap();
    let kj: f64 = csv_row.split(',').nth(col).unwrap().parse().unwrap();
    assert!((kj * 1000.0 - long_energy).abs() <= 1e-9 * long_energy);
    assert_eq!(v["batch"]["sc_energy_j"]["route_id"], "long");
    assert_eq!(v["fleet"]["pods"], 2);
    for key in [
        "peak_load_w",
        "rolling_mean_1s_w",
        "rolling_mean_60s_w",
        "rolling_mean_600s_w",
        "rolling_mean_3600s_w",
        "rms_load_w",
        "load_factor",
        "energy_per_hour_j",
    ] {
        assert!(v["fleet"].get(key).is_some(), "{key}: {}", v["fleet"]);
    }
    // a trip of tens of seconds: no hour to roll over
    assert!(v["fleet"]["rolling_mean_3600s_w"].is_null());

    let env = std::fs::read_to_string(&env).unwrap();
    assert!(env.starts_with(
        "speed_bin_lo_mps,speed_bin_hi_mps,max_motoring_force_n,max_braking_force_n,p95_motoring_force_n,segments\n0.0,0.5,"
    ), "{env}");
    let load = std::fs::read_to_string(&load).unwrap();
    let mut rows = load.lines();
    assert_eq!(rows.next(), Some("t_s,load_w"));
    assert!(rows.next().unwrap().starts_with("0,"));
    assert!(rows.next().unwrap().starts_with("0.1,"));
}

#[test]
fn no_supercapacitor_draws_the_peak() {
    let dir = tempfile::tempdir().unwrap();
    let inp = write(dir.path(), "in.json", &input(r#"{"supercapacitor": null}"#));
    let json = dir.path().join("s.json");
    let (code, _, err) = run(bin()
        .arg("size")
        .arg(&inp)
        .arg("--json")
        .arg(&json)
        .arg("-q"));
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let r = &v["routes"][0];
    assert!(r["sc_energy_j"].is_null() && r["esr_ok"].is_null());
    // the pods at 0 and 30 s do not overlap: the substation's peak is the larger no-SC supply
    let no_sc = v["routes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["no_sc_supply_power_w"].as_f64().unwrap())
        .fold(0.0, f64::max);
    let peak = v["fleet"]["peak_load_w"].as_f64().unwrap();
    assert!(
        peak <= no_sc * (1.0 + 1e-9) && peak > 0.5 * no_sc,
        "{peak} vs {no_sc}"
    );
}

#[test]
fn bad_sizing_is_named_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("s.csv");
    for (sizing, message) in [
        (
            r#"{"drive": {"efficiency": 1.5}}"#,
            "sizing: drive.efficiency = 1.5 must be in (0, 1]",
        ),
        (
            r#"{"supply": {"efficiency": 0}}"#,
            "sizing: supply.efficiency = 0 must be in (0, 1]",
        ),
        (
            r#"{"supercapacitor": {"min_voltage_v": 500}}"#,
            "sizing: supercapacitor.min_voltage_v = 500 must be below max_voltage_v = 400",
        ),
        (
            r#"{"supply": {"max_power_w": -5}}"#,
            "sizing: supply.max_power_w = -5 must be finite and not negative",
        ),
        (
            r#"{"supercapacitor": {"capacitance_f": -1}}"#,
            "sizing: supercapacitor.capacitance_f = -1 must be finite and not negative",
        ),
        (
            r#"{"supercapacitor": {"esr_ohm": -0.01}}"#,
            "sizing: supercapacitor.esr_ohm = -0.01 must be finite and not negative",
        ),
        (
            r#"{"fleet": {"departures": [{"route": "long", "t_s": 3}, {"route": "elsewhere", "t_s": 0}]}}"#,
            "sizing: fleet.departures[1]: route \"elsewhere\" is not a route of the batch",
        ),
        (
            r#"{"drive": {"eficiency": 0.9}}"#,
            "unknown field `eficiency`",
        ),
    ] {
        let inp = write(dir.path(), "in.json", &input(sizing));
        let (code, out, err) = run(bin().arg("size").arg(&inp).arg("--csv").arg(&csv));
        assert_eq!(code, 2, "{sizing}: {out}{err}");
        assert!(err.contains(message), "{sizing}: {err}");
        assert!(!csv.exists(), "{sizing}");
    }
}

#[test]
fn a_route_the_supply_cannot_cover_is_its_error_and_exit_1() {
    let dir = tempfile::tempdir().unwrap();
    // 0.01 F holds 600 J: far too little for a 300 m run on 2 kW
    let inp = write(
        dir.path(),
        "in.json",
        &input(r#"{"supply": {"max_power_w": 2000}, "supercapacitor": {"capacitance_f": 0.01}}"#),
    );
    let json = dir.path().join("s.json");
    let (code, out, err) = run(bin().arg("size").arg(&inp).arg("--json").arg(&json));
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        err.contains("route \"long\" (#1): the supercapacitor of 0.01 F"),
        "{err}"
    );
    assert!(err.contains("runs out at t = "), "{err}");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(
        v["routes"][1]["error"]
            .as_str()
            .unwrap()
            .contains("needs supply.max_power_w of at least")
    );
    assert!(v["routes"][1]["peak_power_w"].is_null());
    assert_eq!(v["batch"]["failed"], 2);
}

#[test]
fn outputs_never_replace_inputs_or_each_other() {
    let dir = tempfile::tempdir().unwrap();
    let inp = write(dir.path(), "in.json", &input("{}"));
    let (code, _, err) = run(bin().arg("size").arg(&inp).arg("--csv").arg(&inp));
    assert_eq!(code, 2);
    assert!(err.contains("an output never replaces an input"), "{err}");
    let out = dir.path().join("x.csv");
    let (code, _, err) = run(bin()
        .arg("size")
        .arg(&inp)
        .arg("--csv")
        .arg(&out)
        .arg("--load")
        .arg(&out));
    assert_eq!(code, 2);
    assert!(err.contains("are the same file"), "{err}");
    assert!(!out.exists());
}

#[test]
fn the_examples_size_with_the_defaults() {
    let (code, out, err) = run(bin().arg("size").arg(example("paper-test-section.json")));
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("paper-test-section"), "{out}");
    assert!(out.contains("fleet: 1 pods"), "{out}");
}

#[test]
fn traces_add_the_deficit_and_the_draw() {
    let dir = tempfile::tempdir().unwrap();
    let inp = write(dir.path(), "in.json", &input("{}"));
    let (traces, json) = (dir.path().join("traces"), dir.path().join("s.json"));
    let (code, _, err) = run(bin()
        .arg("size")
        .arg(&inp)
        .arg("--traces")
        .arg(&traces)
        .arg("--json")
        .arg(&json)
        .arg("-q"));
    assert_eq!(code, 0, "{err}");
    let index = std::fs::read_to_string(traces.join("index.csv")).unwrap();
    assert_eq!(index, "route_id,file\nshort,short.csv\nlong,long.csv\n");
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let text = std::fs::read_to_string(traces.join("long.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[header.len() - 2..],
        ["sc_deficit_kj", "supply_power_kw"]
    );
    assert_eq!(header[10], "power_traction_kw");
    let deficits: Vec<f64> = lines
        .map(|l| l.split(',').nth(11).unwrap().parse::<f64>().unwrap() * 1000.0)
        .collect();
    let max = deficits.iter().copied().fold(0.0, f64::max);
    let want = v["routes"][1]["sc_energy_j"].as_f64().unwrap();
    assert!((max - want).abs() <= 1e-9 * want, "{max} vs {want}");
    assert_eq!(deficits[0], 0.0);
}

/// `--mcap` is eval's layout (a topic per route, a message per sample,
/// keyed as the trace CSV's header) with the sizing's columns in each
/// message, equal to the `--traces` files.
#[test]
fn the_mcap_of_a_sizing_carries_the_deficit_and_the_draw() {
    let dir = tempfile::tempdir().unwrap();
    let inp = write(dir.path(), "in.json", &input("{}"));
    let (mcap_path, traces, json) = (
        dir.path().join("s.mcap"),
        dir.path().join("traces"),
        dir.path().join("s.json"),
    );
    let (code, _, err) = run(bin()
        .arg("size")
        .arg(&inp)
        .arg("--mcap")
        .arg(&mcap_path)
        .arg("--traces")
        .arg(&traces)
        .arg("--json")
        .arg(&json)
        .arg("-q"));
    assert_eq!(code, 0, "{err}");
    let bytes = std::fs::read(&mcap_path).unwrap();
    let mut per_topic: std::collections::BTreeMap<String, Vec<serde_json::Value>> =
        Default::default();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        per_topic
            .entry(m.channel.topic.clone())
            .or_default()
            .push(serde_json::from_slice(&m.data).unwrap());
    }
    assert_eq!(
        per_topic.keys().collect::<Vec<_>>(),
        ["/route/long", "/route/short"]
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for (topic, file, k) in [
        ("/route/short", "short.csv", 0),
        ("/route/long", "long.csv", 1),
    ] {
        let mut reader = csv::Reader::from_path(traces.join(file)).unwrap();
        let header: Vec<String> = reader
            .headers()
            .unwrap()
            .iter()
            .map(str::to_owned)
            .collect();
        assert_eq!(
            &header[header.len() - 2..],
            ["sc_deficit_kj", "supply_power_kw"]
        );
        let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
        let messages = &per_topic[topic];
        assert_eq!(messages.len(), rows.len(), "{topic}");
        for (m, r) in messages.iter().zip(&rows) {
            assert_eq!(m.as_object().unwrap().len(), header.len());
            for (j, name) in header.iter().enumerate() {
                assert_eq!(
                    m[name].as_f64().unwrap(),
                    r[j].parse::<f64>().unwrap(),
                    "{topic} {name}"
                );
            }
        }
        // the largest deficit in the messages is the route's sc_energy_j
        let max = messages
            .iter()
            .map(|m| m["sc_deficit_kj"].as_f64().unwrap() * 1000.0)
            .fold(0.0, f64::max);
        let want = v["routes"][k]["sc_energy_j"].as_f64().unwrap();
        assert!(
            (max - want).abs() <= 1e-9 * want,
            "{topic}: {max} vs {want}"
        );
    }
    // standard output cannot take it
    let (code, _, err) = run(bin().arg("size").arg(&inp).args(["--mcap", "-"]));
    assert_eq!(code, 2);
    assert!(err.contains("--mcap needs a file"), "{err}");
}

/// Two straight links on sections "west" and "east" and one on none.
fn sectioned_input(routes: &str) -> String {
    format!(
        r#"{{"sizing": {{"fleet": {{"headway_s": 4}}}},
            "nodes": [{{"id": "a", "x_m": 0, "y_m": 0}}, {{"id": "b", "x_m": 120, "y_m": 0}},
                      {{"id": "c", "x_m": 300, "y_m": 0}}, {{"id": "d", "x_m": 400, "y_m": 0}}],
            "links": [{{"id": "ab", "from": "a", "to": "b", "waypoints": [[0, 0], [120, 0]], "section": "west"}},
                      {{"id": "bc", "from": "b", "to": "c", "waypoints": [[120, 0], [300, 0]], "section": "east"}},
                      {{"id": "cd", "from": "c", "to": "d", "waypoints": [[300, 0], [400, 0]]}}],
            "routes": {routes}}}"#
    )
}

/// With links on sections, the JSON's fleet, the table and
/// `--section-loads` give the load per section; over links that all have a
/// section, the sections' rows add up to `--load`'s in every bin.
#[test]
fn the_load_is_reported_per_section() {
    let dir = tempfile::tempdir().unwrap();
    let inp = write(
        dir.path(),
        "net.json",
        &sectioned_input(
            r#"[{"id": "across", "links": ["ab", "bc"]}, {"id": "east", "links": ["bc"]},
                {"id": "west", "links": ["ab"]}]"#,
        ),
    );
    let (json, load, sections) = (
        dir.path().join("s.json"),
        dir.path().join("load.csv"),
        dir.path().join("sections.csv"),
    );
    let (code, out, err) = run(bin()
        .arg("size")
        .arg(&inp)
        .arg("--json")
        .arg(&json)
        .arg("--load")
        .arg(&load)
        .arg("--section-loads")
        .arg(&sections));
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("\n  section east: 2 pods; peak "), "{out}");
    assert!(out.contains("\n  section west: 2 pods; peak "), "{out}");
    assert!(
        out.contains("\n  no section: 0 pods; peak 0.00 kW"),
        "{out}"
    );
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let fleet = &v["fleet"];
    let names: Vec<&String> = fleet["sections"].as_object().unwrap().keys().collect();
    assert_eq!(names, ["east", "west"]);
    for name in ["east", "west"] {
        let s = &fleet["sections"][name];
        for key in [
            "peak_load_w",
            "rolling_mean_1s_w",
            "rms_load_w",
            "load_factor",
            "energy_per_hour_j",
        ] {
            assert!(s[key].as_f64().unwrap() > 0.0, "{name} {key}");
        }
        assert!(s["peak_load_w"].as_f64() <= fleet["peak_load_w"].as_f64());
        assert_eq!(s["duration_s"], fleet["duration_s"]);
    }
    assert_eq!(fleet["unsectioned"]["peak_load_w"], 0.0);

    let rows = |path: &std::path::Path| -> Vec<csv::StringRecord> {
        csv::Reader::from_path(path)
            .unwrap()
            .records()
            .map(Result::unwrap)
            .collect()
    };
    let whole = rows(&load);
    let parts = rows(&sections);
    assert_eq!(
        csv::Reader::from_path(&sections)
            .unwrap()
            .headers()
            .unwrap(),
        vec!["section", "t_s", "load_w"]
    );
    assert_eq!(parts.len(), 2 * whole.len());
    let (east, west) = parts.split_at(whole.len());
    for ((w, e), x) in whole.iter().zip(east).zip(west) {
        assert_eq!((&e[0], &x[0]), ("east", "west"));
        assert_eq!((&e[1], &x[1]), (&w[0], &w[0]));
        let f = |r: &csv::StringRecord, k: usize| r[k].parse::<f64>().unwrap();
        let (sum, all) = (f(e, 2) + f(x, 2), f(w, 1));
        assert!(
            (sum - all).abs() <= 1e-9 * all.max(1.0),
            "{}: {sum} vs {all}",
            &w[0]
        );
    }
}

/// Without links on sections there are none: `{}` and a null unsectioned
/// in the JSON, no line in the table, and a `--section-loads` of its header.
#[test]
fn routes_without_sections_report_none() {
    let dir = tempfile::tempdir().unwrap();
    let (json, sections) = (dir.path().join("s.json"), dir.path().join("sections.csv"));
    for inp in [
        write(dir.path(), "in.json", &input("{}")),
        write(
            dir.path(),
            "net.json",
            &sectioned_input(r#"[{"id": "off", "links": ["cd"]}]"#),
        ),
    ] {
        let (code, out, err) = run(bin()
            .arg("size")
            .arg(&inp)
            .arg("--json")
            .arg(&json)
            .arg("--section-loads")
            .arg(&sections));
        assert_eq!(code, 0, "{err}");
        assert!(!out.contains("section"), "{out}");
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        assert_eq!(v["fleet"]["sections"], serde_json::json!({}));
        assert!(v["fleet"]["unsectioned"].is_null());
        assert!(v["fleet"]["peak_load_w"].as_f64().unwrap() > 0.0);
        assert_eq!(
            std::fs::read_to_string(&sections).unwrap(),
            "section,t_s,load_w\n"
        );
    }
}

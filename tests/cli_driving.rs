//! The driving modes and given speed traces through `prt-energy eval`: the
//! three forms of a trace, its errors naming the route and the sample, the
//! JSON record's per-mode figures, and `--driving` over the file.

mod cli_support;

use cli_support::{bin, run, write};
use serde_json::{Value, json};

/// The minimum-time trace of a 100 m straight, as the CLI writes it.
fn minimum_time_trace(dir: &std::path::Path) -> (Vec<f64>, Vec<f64>) {
    let input = write(
        dir,
        "plain.json",
        r#"{"routes": [{"id": "r", "elements": [{"type": "line", "length_m": 100}]}]}"#,
    );
    let traces = dir.join("traces");
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(&input)
        .arg("--traces")
        .arg(&traces)
        .arg("-q"));
    assert_eq!(code, 0, "{err}");
    let mut reader = csv::Reader::from_path(traces.join("r.csv")).unwrap();
    let headers = reader.headers().unwrap().clone();
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let (t, v) = (col("t_s"), col("speed_mps"));
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            (r[t].parse::<f64>().unwrap(), r[v].parse::<f64>().unwrap())
        })
        .unzip()
}

/// `prt-energy eval INPUT --json OUT -q ARGS...`: its exit code, its
/// standard error and the records it wrote.
fn eval_json(
    dir: &std::path::Path,
    input: &std::path::Path,
    args: &[&str],
) -> (i32, String, Vec<Value>) {
    let out = dir.join("out.json");
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(input)
        .arg("--json")
        .arg(&out)
        .arg("-q")
        .args(args));
    let recs = if out.exists() {
        records(&out)
    } else {
        Vec::new()
    };
    (code, err, recs)
}

fn records(path: &std::path::Path) -> Vec<Value> {
    serde_json::from_str::<Value>(&std::fs::read_to_string(path).unwrap())
        .unwrap()
        .as_array()
        .unwrap()
        .clone()
}

fn by_id<'a>(records: &'a [Value], id: &str) -> &'a Value {
    records.iter().find(|r| r["route_id"] == id).unwrap()
}

/// A trace in the JSON, against time or distance, or in a CSV beside the
/// input, gives the summary of the minimum-time profile it was taken from.
#[test]
fn the_three_trace_forms_reproduce_the_minimum_time_summary() {
    let dir = tempfile::tempdir().unwrap();
    let (t_s, speed_mps) = minimum_time_trace(dir.path());
    let mut csv = String::from("t_s,speed_mps\n");
    for (t, v) in t_s.iter().zip(&speed_mps) {
        csv.push_str(&format!("{t:e},{v:e}\n"));
    }
    std::fs::create_dir(dir.path().join("logs")).unwrap();
    write(&dir.path().join("logs"), "r.csv", &csv);
    let line = json!([{"type": "line", "length_m": 100}]);
    let input = json!({"routes": [
        {"id": "plain", "elements": line},
        {"id": "json", "elements": line, "speed_trace": {"t_s": t_s, "speed_mps": speed_mps}},
        {"id": "csv", "elements": line, "speed_trace": "logs/r.csv"},
    ]});
    let path = write(dir.path(), "in.json", &input.to_string());
    let (code, err, recs) = eval_json(dir.path(), &path, &[]);
    assert_eq!(code, 0, "{err}");
    let plain = by_id(&recs, "plain");
    assert_eq!(plain["mode"], "minimum_time");
    for id in ["json", "csv"] {
        let r = by_id(&recs, id);
        assert_eq!(r["mode"], "speed_trace", "{id}");
        assert_eq!(r["samples_over_speed_limit"], 0, "{id}");
        for key in ["time_s", "energy_net_kj", "energy_aero_kj", "peak_power_kw"] {
            let (a, b) = (r[key].as_f64().unwrap(), plain[key].as_f64().unwrap());
            assert!((a - b).abs() <= 1e-6 * b.abs(), "{id} {key}: {a} vs {b}");
        }
    }
}

/// The limits are counted on a trace, not enforced: 12 m/s against a top
/// speed of 10 m/s is reported, and the trace still runs.
#[test]
fn a_trace_over_the_limits_runs_and_is_counted() {
    let dir = tempfile::tempdir().unwrap();
    let input = json!({"routes": [{
        "id": "fast", "elements": [{"type": "line", "length_m": 120}],
        "speed_trace": {"s_m": [0, 10, 110, 120], "speed_mps": [0, 12, 12, 0]}
    }]});
    let path = write(dir.path(), "in.json", &input.to_string());
    let (code, err, recs) = eval_json(dir.path(), &path, &[]);
    assert_eq!(code, 0, "{err}");
    let r = &recs[0];
    assert!((r["max_speed_mps"].as_f64().unwrap() - 12.0).abs() < 1e-9);
    // samples at 0.1 m: the speed passes 10 m/s at s = 10·10/12 m and falls
    // below it again at 120 − 10·10/12 m
    let over = r["samples_over_speed_limit"].as_u64().unwrap();
    assert!((1031..=1035).contains(&over), "{over}");
}

/// Each bad trace fails its own route, named with the sample or the lengths;
/// the others run, and the exit code says some failed.
#[test]
fn bad_traces_fail_their_route_only() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "header.csv", "time,v\n0,0\n");
    let line = json!([{"type": "line", "length_m": 100}]);
    let input = json!({"routes": [
        {"id": "ok", "elements": line},
        {"id": "back", "elements": line, "speed_trace": {"t_s": [0, 2, 1], "speed_mps": [0, 1, 1]}},
        {"id": "neg", "elements": line, "speed_trace": {"s_m": [0, 100], "speed_mps": [1, -1]}},
        {"id": "one", "elements": line, "speed_trace": {"s_m": [0], "speed_mps": [1]}},
        {"id": "far", "elements": line, "speed_trace": {"s_m": [0, 98.5], "speed_mps": [1, 1]}},
        {"id": "header", "elements": line, "speed_trace": "header.csv"},
        {"id": "missing", "elements": line, "speed_trace": "none.csv"},
        {"id": "both", "elements": line, "driving": {"mode": "minimum_time"},
         "speed_trace": {"s_m": [0, 100], "speed_mps": [1, 1]}},
    ]});
    let path = write(dir.path(), "in.json", &input.to_string());
    let (code, _, recs) = eval_json(dir.path(), &path, &[]);
    assert_eq!(code, 1);
    assert_eq!(by_id(&recs, "ok")["error"], "");
    let error = |id: &str| by_id(&recs, id)["error"].as_str().unwrap().to_owned();
    assert_eq!(
        error("back"),
        "route \"back\": speed trace: t_s[2] = 1 does not increase from 2"
    );
    assert_eq!(
        error("neg"),
        "route \"neg\": speed trace: speed_mps[1] = -1 must be finite and not negative"
    );
    assert_eq!(
        error("one"),
        "route \"one\": speed trace: 1 point(s) given, at least 2 are needed"
    );
    assert_eq!(
        error("far"),
        "route \"far\": speed trace: it covers 98.500 m, the route is 100.000 m long (at most 1.000 m apart)"
    );
    assert!(error("header").contains("header.csv, line 1: the header is \"time,v\""));
    assert!(error("missing").starts_with("route \"missing\": speed_trace file "));
    assert!(error("both").contains("has a speed_trace and its own driving mode minimum_time"));
}

/// `--driving` drives every route one way, given traces or not; an unknown
/// mode, on the command line or in the file, is refused with the modes.
#[test]
fn driving_on_the_command_line_overrides_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let line = json!([{"type": "line", "length_m": 100}]);
    let input = json!({"routes": [
        {"id": "traced", "elements": line, "speed_trace": {"s_m": [0, 100], "speed_mps": [5, 5]}},
    ]});
    let path = write(dir.path(), "in.json", &input.to_string());
    let (code, err, recs) = eval_json(dir.path(), &path, &["--driving", "minimum_time"]);
    assert_eq!(code, 0, "{err}");
    let r = &recs[0];
    assert_eq!(r["mode"], "minimum_time");
    assert!((r["time_s"].as_f64().unwrap() - 20.0).abs() < 1e-9);

    let (code, _, err) = run(bin().arg("eval").arg(&path).args(["--driving", "fastest"]));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("unknown mode \"fastest\"; the modes are minimum_time"),
        "{err}"
    );

    let bad = write(
        dir.path(),
        "bad.json",
        &json!({"driving": {"mode": "fastest"}, "routes": [{"id": "a", "elements": line}]})
            .to_string(),
    );
    let (code, _, err) = run(bin().arg("eval").arg(&bad));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("unknown variant `fastest`"), "{err}");
}

/// The drive loop on the paper's test section with the defaults tracks the
/// minimum-time profile within 0.1 m/s and stops within 0.05 m of the end;
/// its trace carries the reference speed and the force.
#[test]
fn the_drive_loop_tracks_and_stops_on_the_test_section() {
    let dir = tempfile::tempdir().unwrap();
    let traces = dir.path().join("traces");
    let traces_arg = traces.to_str().unwrap();
    let (code, err, recs) = eval_json(
        dir.path(),
        &cli_support::example("paper-test-section.json"),
        &["--driving", "drive_loop", "--traces", traces_arg],
    );
    assert_eq!(code, 0, "{err}");
    let r = &recs[0];
    assert_eq!(r["mode"], "drive_loop");
    assert_eq!(r["reference"], "minimum_time");
    let f = |k: &str| r[k].as_f64().unwrap();
    assert!(f("max_speed_error_mps") < 0.1, "{r}");
    assert!(f("stop_error_m").abs() < 0.05, "{r}");
    assert!((f("time_s") / f("reference_time_s") - f("time_ratio")).abs() < 1e-12);
    assert!((f("time_ratio") - 1.0).abs() < 1e-3, "{r}");
    assert!((f("energy_ratio") - 1.0).abs() < 1e-2, "{r}");
    let mut reader = csv::Reader::from_path(traces.join("paper-test-section.csv")).unwrap();
    let header: Vec<String> = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_owned)
        .collect();
    assert_eq!(
        header[header.len() - 2..],
        ["reference_speed_mps", "force_n"]
    );
    let (v, v_ref) = (
        header.iter().position(|h| h == "speed_mps").unwrap(),
        header.len() - 2,
    );
    for row in reader.records() {
        let row = row.unwrap();
        let (a, b): (f64, f64) = (row[v].parse().unwrap(), row[v_ref].parse().unwrap());
        assert!((a - b).abs() < 0.1, "{a} vs {b}");
    }
}

/// A drive loop in a route follows the route's trace; its parameters are
/// checked, and each bad one names its field and value.
#[test]
fn a_routes_drive_loop_follows_its_trace_and_bad_parameters_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let line = json!([{"type": "line", "length_m": 100}]);
    let input = json!({"routes": [
        {"id": "follow", "elements": line, "driving": {"mode": "drive_loop"},
         "speed_trace": {"s_m": [0, 10, 90, 100], "speed_mps": [0, 4, 4, 0]}},
        {"id": "lag", "elements": line, "driving": {"mode": "drive_loop", "motor_lag_s": 0}},
        {"id": "step", "elements": line, "driving": {"mode": "drive_loop", "dt_s": 0.6}},
        {"id": "typo", "elements": line, "driving": {"mode": "drive_loop", "dt": 0.01}},
    ]});
    let path = write(dir.path(), "in.json", &input.to_string());
    let (code, _, recs) = eval_json(dir.path(), &path, &[]);
    assert_eq!(code, 1);
    let follow = by_id(&recs, "follow");
    assert_eq!(follow["reference"], "speed_trace", "{follow}");
    assert!(follow["max_speed_error_mps"].as_f64().unwrap() < 0.1);
    assert!((follow["max_speed_mps"].as_f64().unwrap() - 4.0).abs() < 0.05);
    let error = |id: &str| by_id(&recs, id)["error"].as_str().unwrap().to_owned();
    assert_eq!(
        error("lag"),
        "route \"lag\": drive loop: motor_lag_s = 0 must be finite and positive"
    );
    assert_eq!(
        error("step"),
        "route \"step\": drive loop: dt_s = 0.6 must be at most 100 × motor_lag_s = 0.5 s"
    );
    assert!(
        error("typo").contains("unknown field `dt`"),
        "{}",
        error("typo")
    );
}

/// Comfort mode on the Fig. 8 track keeps its jerk limits, is slower than
/// the minimum-time profile, and says by how much; a negative jerk limit is
/// refused with its field and value.
#[test]
fn comfort_on_fig8_keeps_its_jerk_limits() {
    let dir = tempfile::tempdir().unwrap();
    let fig8: Value =
        serde_json::from_str(&std::fs::read_to_string(cli_support::example("fig8.json")).unwrap())
            .unwrap();
    for (jerk, lateral) in [(1.0, 0.5), (0.4, 0.2), (2.0, 1.5)] {
        let mut input = fig8.clone();
        input["driving"] =
            json!({"mode": "comfort", "max_jerk_mps3": jerk, "max_lateral_jerk_mps3": lateral});
        let path = write(dir.path(), "fig8.json", &input.to_string());
        let (code, err, recs) = eval_json(dir.path(), &path, &[]);
        assert_eq!(code, 0, "{err}");
        let r = &recs[0];
        assert_eq!(r["mode"], "comfort");
        let f = |k: &str| r[k].as_f64().unwrap();
        assert!(f("max_jerk_mps3") <= jerk * (1.0 + 1e-9), "{r}");
        assert!(f("max_lateral_jerk_mps3") <= lateral * (1.0 + 1e-9), "{r}");
        assert!(f("time_ratio") >= 1.0, "{r}");
        assert!((f("time_s") / f("reference_time_s") - f("time_ratio")).abs() < 1e-12);
    }
    let mut input = fig8.clone();
    input["driving"] = json!({"mode": "comfort", "max_jerk_mps3": -1.0});
    let path = write(dir.path(), "bad.json", &input.to_string());
    let (code, _, err) = run(bin().arg("eval").arg(&path));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("max_jerk_mps3 = -1 must be finite and positive"),
        "{err}"
    );
}

/// In MCAP, a drive loop's messages carry its reference speed and force
/// beside the fixed columns, equal to the trace CSV's.
#[test]
fn the_mcap_of_a_drive_loop_carries_the_reference_and_the_force() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        dir.path(),
        "in.json",
        r#"{"step_m": 0.5, "driving": {"mode": "drive_loop"},
            "routes": [{"id": "a", "elements": [{"type": "line", "length_m": 60}]}]}"#,
    );
    let (mcap_path, traces) = (dir.path().join("t.mcap"), dir.path().join("traces"));
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(&input)
        .arg("--mcap")
        .arg(&mcap_path)
        .arg("--traces")
        .arg(&traces)
        .arg("-q"));
    assert_eq!(code, 0, "{err}");
    let bytes = std::fs::read(&mcap_path).unwrap();
    let messages: Vec<Value> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| serde_json::from_slice(&m.unwrap().data).unwrap())
        .collect();
    let mut reader = csv::Reader::from_path(traces.join("a.csv")).unwrap();
    let header: Vec<String> = reader
        .headers()
        .unwrap()
        .iter()
        .map(str::to_owned)
        .collect();
    let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    assert_eq!(messages.len(), rows.len());
    assert_eq!(messages.len(), 121);
    for (m, r) in messages.iter().zip(&rows) {
        for (k, name) in header.iter().enumerate() {
            assert_eq!(
                m[name].as_f64().unwrap(),
                r[k].parse::<f64>().unwrap(),
                "{name}"
            );
        }
        assert!(m["force_n"].as_f64().unwrap().abs() < 5000.0);
    }
}

/// `size` sizes the driving a route gets: the comfort profile's gentler
/// duty cycle needs a smaller peak force than the minimum-time profile's,
/// and the drive loop's is within a per cent of the one it follows.
#[test]
fn size_follows_the_driving() {
    let dir = tempfile::tempdir().unwrap();
    let peak = |mode: &str| -> Value {
        let out = dir.path().join(format!("{mode}.json"));
        let (code, _, err) = run(bin()
            .arg("size")
            .arg(cli_support::example("paper-test-section.json"))
            .args(["--driving", mode, "-q", "--json"])
            .arg(&out));
        assert_eq!(code, 0, "{mode}: {err}");
        let v: Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        v["routes"][0].clone()
    };
    let (fastest, looped, gentle) = (peak("minimum_time"), peak("drive_loop"), peak("comfort"));
    let f = |r: &Value, k: &str| r[k].as_f64().unwrap();
    let force = "peak_motoring_force_n";
    assert!(
        f(&gentle, force) < f(&fastest, force),
        "{gentle} vs {fastest}"
    );
    assert!((f(&looped, force) / f(&fastest, force) - 1.0).abs() < 0.01);
    assert!(f(&gentle, "time_s") > f(&fastest, "time_s"));
}

//! The `prt-energy` binary as a careless or hostile user drives it: outputs
//! named like inputs, symbolic links in the trace folder, all station pairs
//! of a large network, signals at the worst moment, closed and full
//! streams, control characters in ids.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};

mod cli_support;
use cli_support::{bin, example, run, write};

/// The names in a folder, sorted (hidden ones too).
fn entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// How many trace files `dir` holds so far (none while it does not exist).
fn traces_written(dir: &Path) -> usize {
    if !dir.exists() {
        return 0;
    }
    entries(dir).iter().filter(|n| n.ends_with(".csv")).count()
}

const GOOD: &str = r#"{"id": "good", "elements": [{"type": "line", "length_m": 60}]}"#;

fn one_route() -> String {
    format!(r#"{{"routes": [{GOOD}]}}"#)
}

// ---------------------------------------------------------------------------
// 1. An output never replaces an input or another output

#[test]
fn an_output_on_the_input_is_refused_by_every_spelling() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "in.json", &one_route());
    let original = std::fs::read(&input).unwrap();
    std::fs::create_dir(dir.path().join("sub")).unwrap();
    std::os::unix::fs::symlink(&input, dir.path().join("link.json")).unwrap();
    std::fs::hard_link(&input, dir.path().join("hard.json")).unwrap();
    let spellings = [
        "in.json",
        "./in.json",
        "sub/../in.json",
        "link.json",
        "hard.json",
    ];
    for flag in ["--csv", "--json", "--mcap"] {
        for spelling in spellings {
            let (code, out, err) = run(bin()
                .current_dir(dir.path())
                .args(["eval", "in.json", flag, spelling]));
            assert_eq!(code, 2, "{flag} {spelling}: {out}{err}");
            assert!(
                err.starts_with(&format!("error: {flag} {spelling} is the input in.json")),
                "{flag} {spelling}: {err}"
            );
            assert!(err.contains("an output never replaces an input"), "{err}");
            assert_eq!(
                std::fs::read(&input).unwrap(),
                original,
                "{flag} {spelling}"
            );
        }
    }
    // nothing else was written
    assert_eq!(
        entries(dir.path()),
        ["hard.json", "in.json", "link.json", "sub"]
    );
}

#[test]
fn an_output_on_the_config_or_the_loss_map_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("data");
    std::fs::create_dir(&data).unwrap();
    let map_text = "speed_mps,inf,20\n0,0,0\n5,100,200\n10,400,600\n30,900,1200\n";
    let map = write(&data, "map.csv", map_text);
    // the loss map is relative to the JSON file, not to the working folder
    write(
        &data,
        "in.json",
        &format!(r#"{{"loss_map": "map.csv", "routes": [{GOOD}]}}"#),
    );
    let config = write(dir.path(), "cfg.json", r#"{"step_m": 0.5}"#);
    let cfg_text = std::fs::read(&config).unwrap();
    std::os::unix::fs::symlink(&map, dir.path().join("map-link.csv")).unwrap();
    for (flag, target) in [
        ("--csv", "data/map.csv"),
        ("--json", "map-link.csv"),
        ("--mcap", "data/../data/map.csv"),
    ] {
        let (code, _, err) =
            run(bin()
                .current_dir(dir.path())
                .args(["eval", "data/in.json", flag, target]));
        assert_eq!(code, 2, "{flag} {target}: {err}");
        assert!(
            err.contains(&format!("{flag} {target} is the loss map ")) && err.contains("map.csv"),
            "{err}"
        );
        assert_eq!(std::fs::read_to_string(&map).unwrap(), map_text);
    }
    for flag in ["--csv", "--json", "--mcap"] {
        let (code, _, err) = run(bin().current_dir(dir.path()).args([
            "eval",
            "data/in.json",
            "--config",
            "cfg.json",
            flag,
            "./cfg.json",
        ]));
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains(&format!("{flag} ./cfg.json is --config cfg.json")),
            "{err}"
        );
        assert_eq!(std::fs::read(&config).unwrap(), cfg_text);
    }
    assert_eq!(entries(&data), ["in.json", "map.csv"]);
    // the same map, not in the way: the run goes
    let (code, _, err) =
        run(bin()
            .current_dir(dir.path())
            .args(["eval", "data/in.json", "--csv", "out.csv", "-q"]));
    assert_eq!(code, 0, "{err}");
}

#[test]
fn two_outputs_on_one_file_are_refused_by_every_spelling() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "in.json", &one_route());
    let kept = write(dir.path(), "kept.out", "keep me");
    std::os::unix::fs::symlink(&kept, dir.path().join("kept-link.out")).unwrap();
    std::fs::hard_link(&kept, dir.path().join("kept-hard.out")).unwrap();
    for (a, b) in [
        // an existing file through a link and a hard link
        ("kept.out", "kept-link.out"),
        ("kept-hard.out", "./kept.out"),
        // a new file, by two spellings
        ("new.out", "./new.out"),
        ("new.out", "sub/../new.out"),
    ] {
        std::fs::create_dir_all(dir.path().join("sub")).unwrap();
        let (code, _, err) = run(bin().current_dir(dir.path()).args([
            "eval",
            input.to_str().unwrap(),
            "--csv",
            a,
            "--json",
            b,
        ]));
        assert_eq!(code, 2, "{a} {b}: {err}");
        assert!(
            err.contains("--csv and --json both name one file")
                && err.contains(a)
                && err.contains(b),
            "{err}"
        );
        assert!(!dir.path().join("new.out").exists());
        assert_eq!(std::fs::read_to_string(&kept).unwrap(), "keep me");
    }
    // an output named as the trace folder
    let (code, _, err) = run(bin()
        .current_dir(dir.path())
        .args(["eval", "in.json", "--csv", "t", "--traces", "./t"]));
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--csv and --traces both name one file"),
        "{err}"
    );
    assert!(!dir.path().join("t").exists());
}

#[test]
fn traces_never_take_the_name_of_an_input_or_another_output() {
    let dir = tempfile::tempdir().unwrap();
    let map_text = "speed_mps,inf,20\n0,0,0\n5,100,200\n10,400,600\n30,900,1200\n";
    // the loss map is r.csv, the CSV output s.csv, both in the trace folder,
    // and routes "r" and "s" would have those names
    let map = write(dir.path(), "r.csv", map_text);
    let input = write(
        dir.path(),
        "in.json",
        r#"{"loss_map": "r.csv", "step_m": 1, "routes": [
            {"id": "r", "elements": [{"type": "line", "length_m": 30}]},
            {"id": "s", "elements": [{"type": "line", "length_m": 40}]},
            {"id": "r", "elements": [{"type": "line", "length_m": 50}]}]}"#,
    );
    let csv = dir.path().join("s.csv");
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(&input)
        .arg("--csv")
        .arg(&csv)
        .arg("--traces")
        .arg(dir.path())
        .arg("-q"));
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(&map).unwrap(), map_text);
    let summary = std::fs::read_to_string(&csv).unwrap();
    assert!(summary.starts_with("route_id,length_m,"), "{summary}");
    assert_eq!(summary.lines().count(), 4, "{summary}");
    let index = std::fs::read_to_string(dir.path().join("index.csv")).unwrap();
    assert_eq!(index, "route_id,file\nr,r~2.csv\ns,s~2.csv\nr,r~3.csv\n");
    let last_s = |name: &str| {
        let text = std::fs::read_to_string(dir.path().join(name)).unwrap();
        text.lines()
            .last()
            .unwrap()
            .split(',')
            .next()
            .unwrap()
            .to_owned()
    };
    assert_eq!(
        [last_s("r~2.csv"), last_s("s~2.csv"), last_s("r~3.csv")],
        ["30", "40", "50"]
    );

    // the index itself never replaces an input or an output
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(&input)
        .arg("--csv")
        .arg(dir.path().join("index.csv"))
        .arg("--traces")
        .arg(dir.path()));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("the trace index"), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.path().join("index.csv")).unwrap(),
        index
    );
}

// ---------------------------------------------------------------------------
// 2. Traces never write through a symbolic link

#[test]
fn a_symbolic_link_in_the_trace_folder_is_never_followed() {
    let dir = tempfile::tempdir().unwrap();
    let victim = write(dir.path(), "victim.txt", "precious");
    let traces = dir.path().join("t");
    std::fs::create_dir(&traces).unwrap();
    std::os::unix::fs::symlink(&victim, traces.join("a.csv")).unwrap();
    std::os::unix::fs::symlink(dir.path().join("nowhere"), traces.join("d.csv")).unwrap();
    std::fs::create_dir(traces.join("c.csv")).unwrap();
    let input = write(
        dir.path(),
        "in.json",
        r#"{"step_m": 1, "routes": [
            {"id": "a", "elements": [{"type": "line", "length_m": 30}]},
            {"id": "b", "elements": [{"type": "line", "length_m": 40}]},
            {"id": "c", "elements": [{"type": "line", "length_m": 50}]},
            {"id": "d", "elements": [{"type": "line", "length_m": 60}]}]}"#,
    );
    let csv = dir.path().join("out.csv");
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(&input)
        .arg("--csv")
        .arg(&csv)
        .arg("--traces")
        .arg(&traces)
        .arg("-q"));
    // the routes whose trace cannot be written fail; the others go on
    assert_eq!(code, 1, "{err}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert!(
        std::fs::symlink_metadata(traces.join("a.csv"))
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(!dir.path().join("nowhere").exists());
    assert!(
        err.contains("route \"a\" (#0): trace: ")
            && err.contains(
                "a.csv is a symbolic link, which is not followed; the trace is not written"
            ),
        "{err}"
    );
    assert!(
        err.contains("route \"c\" (#2): trace: ") && err.contains("c.csv is a directory"),
        "{err}"
    );
    assert!(
        err.contains("route \"d\" (#3): trace: ") && err.contains("d.csv is a symbolic link"),
        "{err}"
    );
    let rows = std::fs::read_to_string(&csv).unwrap();
    assert!(rows.lines().nth(1).unwrap().starts_with("a,,"), "{rows}");
    assert!(rows.lines().nth(2).unwrap().starts_with("b,40"), "{rows}");
    assert_eq!(
        std::fs::read_to_string(traces.join("index.csv")).unwrap(),
        "route_id,file\nb,b.csv\n"
    );

    // a link where the index goes refuses the run before any work
    std::fs::remove_file(traces.join("b.csv")).unwrap();
    std::fs::remove_file(traces.join("index.csv")).unwrap();
    std::os::unix::fs::symlink(&victim, traces.join("index.csv")).unwrap();
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(&input)
        .arg("--traces")
        .arg(&traces)
        .arg("-q"));
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("index.csv: it is a symbolic link"), "{err}");
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    assert!(!traces.join("b.csv").exists());
}

// ---------------------------------------------------------------------------
// 3. All station pairs of a network stream

/// A one-way ring of `stations` stations (as scripts/ring_network.py): per
/// station a 10 m straight and a 5 m left arc to the next station; with
/// `pairs`, "station_pairs": "all", else `routes` as given.
fn ring(stations: usize, step_m: f64, pairs: bool, routes: &str) -> String {
    let turn = 2.0 * std::f64::consts::PI / stations as f64;
    let radius = 5.0 / turn;
    let (mut x, mut y) = (0.0f64, 0.0f64);
    let (mut nodes, mut links) = (Vec::new(), Vec::new());
    for i in 0..stations {
        let heading = i as f64 * turn;
        nodes.push(format!(r#"{{"id": "n{}", "x_m": {x}, "y_m": {y}}}"#, 2 * i));
        x += 10.0 * heading.cos();
        y += 10.0 * heading.sin();
        nodes.push(format!(
            r#"{{"id": "n{}", "x_m": {x}, "y_m": {y}}}"#,
            2 * i + 1
        ));
        let chord = 2.0 * radius * (turn / 2.0).sin();
        x += chord * (heading + turn / 2.0).cos();
        y += chord * (heading + turn / 2.0).sin();
        let deg = heading.to_degrees();
        links.push(format!(
            r#"{{"id": "l{}", "from": "n{}", "to": "n{}", "start": {{"heading_deg": {deg}}}, "elements": [{{"type": "line", "length_m": 10}}]}}"#,
            2 * i,
            2 * i,
            2 * i + 1
        ));
        links.push(format!(
            r#"{{"id": "l{}", "from": "n{}", "to": "n{}", "start": {{"heading_deg": {deg}}}, "elements": [{{"type": "arc", "length_m": 5, "radius_m": {radius}, "direction": "left"}}]}}"#,
            2 * i + 1,
            2 * i + 1,
            (2 * i + 2) % (2 * stations)
        ));
    }
    let station_list: Vec<String> = (0..stations)
        .map(|i| format!(r#"{{"id": "S{i}", "node": "n{}"}}"#, 2 * i))
        .collect();
    let tail = if pairs {
        r#""station_pairs": "all""#.to_owned()
    } else {
        format!(r#""routes": [{routes}]"#)
    };
    format!(
        r#"{{"step_m": {step_m}, "nodes": [{}], "links": [{}], "stations": [{}], {tail}}}"#,
        nodes.join(", "),
        links.join(", "),
        station_list.join(", ")
    )
}

#[test]
fn all_station_pairs_of_a_ring_stream_in_order_as_an_explicit_list_gives_them() {
    // 70 stations: 4,830 pairs, more than one chunk
    let n = 70;
    let dir = tempfile::tempdir().unwrap();
    let pairs = write(dir.path(), "pairs.json", &ring(n, 5.0, true, ""));
    // the same routes, each given by its links: from station i the way
    // round the one-way ring to station j
    let mut explicit = Vec::new();
    for i in 0..n {
        for j in (0..n).filter(|&j| j != i) {
            let hops = (2 * (j + n - i)) % (2 * n);
            let links: Vec<String> = (0..hops)
                .map(|k| format!("\"l{}\"", (2 * i + k) % (2 * n)))
                .collect();
            explicit.push(format!(
                r#"{{"id": "S{i}->S{j}", "links": [{}]}}"#,
                links.join(", ")
            ));
        }
    }
    let listed = write(
        dir.path(),
        "listed.json",
        &ring(n, 5.0, false, &explicit.join(",\n")),
    );
    let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    let (code, out, err) = run(bin().arg("eval").arg(&pairs).arg("--csv").arg(&a));
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains(&format!("total: {} routes, {0} ok, 0 failed", n * (n - 1))),
        "{out}"
    );
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(&listed)
        .arg("--csv")
        .arg(&b)
        .arg("-q"));
    assert_eq!(code, 0, "{err}");
    let (ta, tb) = (
        std::fs::read_to_string(&a).unwrap(),
        std::fs::read_to_string(&b).unwrap(),
    );
    assert_eq!(ta.lines().count(), 1 + n * (n - 1));
    // every row in order (each station in turn, to every other), identical
    let ids: Vec<&str> = ta
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    let expected: Vec<String> = (0..n)
        .flat_map(|i| {
            (0..n)
                .filter(move |&j| j != i)
                .map(move |j| format!("S{i}->S{j}"))
        })
        .collect();
    assert_eq!(ids, expected);
    assert!(
        ta == tb,
        "the streamed pairs differ from the explicit routes"
    );
}

#[test]
fn a_signal_stops_the_expansion_of_a_large_network() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // 400 stations: 159,600 pairs of some 400 links each
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "ring.json", &ring(400, 5.0, true, ""));
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let mut child = bin()
        .arg("eval")
        .arg(&input)
        .arg("--csv")
        .arg(out.join("pairs.csv"))
        .arg("-q")
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let (status, stopped_in, err) = stop(&mut child, "INT");
    assert_eq!(status.and_then(|s| s.code()), Some(130), "{err}");
    assert!(stopped_in < LATENCY, "stopping took {stopped_in:?}");
    assert!(err.contains("interrupted after "), "{err}");
    assert_eq!(entries(&out), Vec::<String>::new());
}

// ---------------------------------------------------------------------------
// 4. Signals

/// The signal tests run one at a time, so that none slows another's stop.
static SERIAL: Mutex<()> = Mutex::new(());

/// How long a stop may take from the signal to the exit.
const LATENCY: Duration = Duration::from_millis(1500);

/// Sends `signal` to `child` (which may have ended already: then nothing).
fn send(child: &Child, signal: &str) {
    let _ = Command::new("kill")
        .arg(format!("-{signal}"))
        .arg(child.id().to_string())
        .stderr(Stdio::null())
        .status()
        .unwrap();
}

/// Waits for `child` to end, at most `limit` (then kills it): its status,
/// if it ended by itself.
fn wait_at_most(child: &mut Child, limit: Duration) -> Option<ExitStatus> {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return Some(status);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// Sends `signal`, then waits (at most 10 s): the status, the time from the
/// signal to the exit, and stderr.
fn stop(child: &mut Child, signal: &str) -> (Option<ExitStatus>, Duration, String) {
    send(child, signal);
    let sent = Instant::now();
    let status = wait_at_most(child, Duration::from_secs(10));
    let stopped_in = sent.elapsed();
    let mut err = String::new();
    if let Some(mut stderr) = child.stderr.take() {
        std::io::Read::read_to_string(&mut stderr, &mut err).unwrap();
    }
    (status, stopped_in, err)
}

/// Waits (at most 120 s) until `ready` says the run is where the test wants it.
fn wait_until(child: &mut Child, ready: impl Fn() -> bool) {
    let start = Instant::now();
    while !ready() {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before the moment to stop it"
        );
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "never got there"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The 2,000-route example at a 1 m step: its evaluation takes a few
/// seconds in a debug build, its traces many more.
fn synth_2000(out_flags: &[&std::ffi::OsStr]) -> Child {
    bin()
        .arg("eval")
        .arg(example("synth-2000.json"))
        .args(["--step", "1", "-q"])
        .args(out_flags)
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn a_signal_while_traces_are_written_stops_at_once_and_removes_them() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let traces = dir.path().join("t");
    let csv = dir.path().join("r.csv");
    let mut child = synth_2000(&[
        "--traces".as_ref(),
        traces.as_os_str(),
        "--csv".as_ref(),
        csv.as_os_str(),
    ]);
    // once some traces are in place
    wait_until(&mut child, || traces_written(&traces) > 20);
    let (status, stopped_in, err) = stop(&mut child, "INT");
    assert_eq!(status.and_then(|s| s.code()), Some(130), "{err}");
    assert!(stopped_in < LATENCY, "stopping took {stopped_in:?}");
    assert!(
        err.contains("interrupted after 0 routes: removed the ")
            && err.contains(" traces written by this run"),
        "{err}"
    );
    assert_eq!(entries(&traces), Vec::<String>::new());
    assert_eq!(entries(dir.path()), ["t"]);
}

#[test]
fn a_signal_while_mcap_is_written_stops_at_once() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("r.mcap");
    let mut child = synth_2000(&["--mcap".as_ref(), mcap.as_os_str()]);
    // once the messages are being written: the temporary grows
    let written = || {
        std::fs::read_dir(dir.path())
            .unwrap()
            .filter_map(|e| e.ok())
            .any(|e| e.metadata().is_ok_and(|m| m.len() > 2_000_000))
    };
    wait_until(&mut child, written);
    let (status, stopped_in, err) = stop(&mut child, "TERM");
    assert_eq!(status.and_then(|s| s.code()), Some(130), "{err}");
    assert!(stopped_in < LATENCY, "stopping took {stopped_in:?}");
    assert!(
        err.contains("interrupted after 0 routes: no output file written"),
        "{err}"
    );
    assert_eq!(entries(dir.path()), Vec::<String>::new());
}

#[test]
fn a_signal_while_csv_is_written_stops_at_once() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let dir = tempfile::tempdir().unwrap();
    let mut child = bin()
        .arg("eval")
        .arg(example("synth-2000.json"))
        .arg("--csv")
        .arg(dir.path().join("r.csv"))
        .arg("--json")
        .arg(dir.path().join("r.json"))
        // a fine step, so that the run (0.3 s at the file's step in a
        // release build) is still under way when the signal comes
        .args(["--step", "0.01"])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1000));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the run ended before the moment to stop it"
    );
    let (status, stopped_in, err) = stop(&mut child, "INT");
    assert_eq!(status.and_then(|s| s.code()), Some(130), "{err}");
    assert!(stopped_in < LATENCY, "stopping took {stopped_in:?}");
    // how many routes were done by then depends on the build and the machine
    let done = err
        .split_once("interrupted after ")
        .and_then(|(_, rest)| rest.split_once(" routes: no output file written"));
    assert!(
        done.is_some_and(|(count, _)| count.replace(',', "").parse::<usize>().is_ok()),
        "{err}"
    );
    assert_eq!(entries(dir.path()), Vec::<String>::new());
}

#[test]
fn a_second_signal_leaves_no_partial_file_either() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // 100 ms apart, and at once (the second then finds the first's cleanup
    // under way, and cleans up itself)
    for gap in [100, 0] {
        let dir = tempfile::tempdir().unwrap();
        let traces = dir.path().join("t");
        let mcap = dir.path().join("r.mcap");
        let mut child = synth_2000(&[
            "--traces".as_ref(),
            traces.as_os_str(),
            "--mcap".as_ref(),
            mcap.as_os_str(),
        ]);
        wait_until(&mut child, || traces_written(&traces) > 5);
        send(&child, "INT");
        std::thread::sleep(Duration::from_millis(gap));
        let (status, stopped_in, err) = stop(&mut child, "INT");
        assert_eq!(status.and_then(|s| s.code()), Some(130), "{gap} ms: {err}");
        assert!(
            stopped_in < LATENCY,
            "{gap} ms: stopping took {stopped_in:?}"
        );
        assert!(err.contains("interrupted"), "{err}");
        assert_eq!(entries(dir.path()), ["t"], "{gap} ms: {err}");
        assert_eq!(entries(&traces), Vec::<String>::new(), "{gap} ms: {err}");
    }
}

#[test]
fn synth_honours_sigint_and_sigterm() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    for (signal, name) in [("INT", "big.json"), ("TERM", "big.jsonl")] {
        let dir = tempfile::tempdir().unwrap();
        let mut child = bin()
            .args(["synth", "--routes", "2000000", "-o"])
            .arg(dir.path().join(name))
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(Duration::from_millis(1000));
        let (status, stopped_in, err) = stop(&mut child, signal);
        assert_eq!(
            status.and_then(|s| s.code()),
            Some(130),
            "SIG{signal}: {err}"
        );
        assert!(
            stopped_in < LATENCY,
            "SIG{signal}: stopping took {stopped_in:?}"
        );
        assert!(err.contains("interrupted: no output file written"), "{err}");
        assert_eq!(entries(dir.path()), Vec::<String>::new(), "SIG{signal}");
    }
}

#[test]
fn a_partial_file_left_by_a_killed_run_is_named_by_the_next() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "in.json", &one_route());
    let stale = write(dir.path(), ".out.csv.Ab3xYz.partial", "half");
    // another output's partial file is not this output's
    let other = write(dir.path(), ".other.csv.Ab3xYz.partial", "half");
    let traces = dir.path().join("t");
    std::fs::create_dir(&traces).unwrap();
    let stale_trace = write(&traces, ".good.csv.q1W2e3.partial", "half");
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(&input)
        .arg("--csv")
        .arg(dir.path().join("out.csv"))
        .arg("--traces")
        .arg(&traces)
        .arg("-q"));
    assert_eq!(code, 0, "{err}");
    for p in [&stale, &stale_trace] {
        assert!(
            err.contains(&format!(
                "warning: {} is a partial file left by an earlier run that was killed",
                p.display()
            )),
            "{err}"
        );
        // named, not removed: it may be another run's
        assert!(p.exists());
    }
    assert!(!err.contains(".other.csv"), "{err}");
    assert!(other.exists());
    let (code, _, err) = run(bin()
        .args(["synth", "--routes", "2", "-o"])
        .arg(dir.path().join("out.csv")));
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains(".out.csv.Ab3xYz.partial is a partial file"),
        "{err}"
    );
}

// ---------------------------------------------------------------------------
// 5. Writing to a closed or full stream never panics

/// Routes that fail, so that there are error lines to write, and ones that run.
fn mixed(dir: &Path) -> PathBuf {
    let routes: Vec<String> = (0..40)
        .map(|k| {
            let len = if k % 2 == 0 { 20.0 } else { -1.0 };
            format!(r#"{{"id": "r{k}", "elements": [{{"type": "line", "length_m": {len}}}]}}"#)
        })
        .collect();
    write(
        dir,
        "mixed.json",
        &format!(r#"{{"step_m": 1, "routes": [{}]}}"#, routes.join(", ")),
    )
}

#[test]
fn a_closed_stdout_and_stderr_never_panic_and_the_csv_is_whole() {
    let dir = tempfile::tempdir().unwrap();
    let input = mixed(dir.path());
    let csv = dir.path().join("c.csv");
    // `prt-energy eval ... 2>&1 | head -c1`: both ends closed at once
    let mut child = bin()
        .arg("eval")
        .arg(&input)
        .arg("--csv")
        .arg(&csv)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    drop(child.stderr.take());
    let status = wait_at_most(&mut child, Duration::from_secs(60)).unwrap();
    assert_ne!(status.code(), Some(101), "a panic");
    assert!(matches!(status.code(), Some(0 | 1)), "{status:?}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 41, "{text}");
    assert!(text.lines().last().unwrap().starts_with("r39,"), "{text}");
}

#[test]
fn a_full_stderr_never_panics_and_the_csv_is_whole() {
    let dir = tempfile::tempdir().unwrap();
    let input = mixed(dir.path());
    let csv = dir.path().join("c.csv");
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let output = bin()
        .arg("eval")
        .arg(&input)
        .arg("--csv")
        .arg(&csv)
        .arg("-q")
        .stderr(Stdio::from(full))
        .output()
        .unwrap();
    assert_eq!(output.status.code(), Some(1), "{output:?}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 41, "{text}");
    // and a warning-only run on a full stderr
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let status = bin()
        .args(["synth", "--routes", "3", "-o"])
        .arg(dir.path().join("s.json"))
        .stderr(Stdio::from(full))
        .status()
        .unwrap();
    assert_eq!(status.code(), Some(0));
}

// ---------------------------------------------------------------------------
// 6. What the terminal is shown

#[test]
fn the_table_says_where_the_errors_are_that_it_does_not_show() {
    let dir = tempfile::tempdir().unwrap();
    let input = mixed(dir.path());
    let (code, out, _) = run(bin().arg("eval").arg(&input));
    assert_eq!(code, 1);
    assert!(
        out.contains("... and 15 more failed routes (see their error lines on stderr)"),
        "{out}"
    );
    assert!(!out.contains("CSV"), "{out}");
    let (_, out, _) = run(bin()
        .arg("eval")
        .arg(&input)
        .arg("--json")
        .arg(dir.path().join("r.json")));
    assert!(out.contains("(see the JSON's error field)"), "{out}");
    let (_, out, _) = run(bin()
        .arg("eval")
        .arg(&input)
        .arg("--csv")
        .arg(dir.path().join("r.csv")));
    assert!(out.contains("(see the CSV's error column)"), "{out}");
}

#[test]
fn control_characters_in_ids_never_reach_the_terminal() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(
        dir.path(),
        "in.json",
        r#"{"routes": [
            {"id": "\u001b]0;owned\u0007\u001b[2J", "elements": [{"type": "line", "length_m": 30}]},
            {"id": "bad\r\u001b[31m\u202e", "elements": [{"type": "line", "length_m": -1}]},
            {"id": "ok", "elements": [{"type": "line", "lenght_m\u001b[1m": 5}]}]}"#,
    );
    let csv = dir.path().join("out.csv");
    let (code, out, err) = run(bin().arg("eval").arg(&input).arg("--csv").arg(&csv));
    assert_eq!(code, 1, "{err}");
    for text in [&out, &err] {
        assert!(
            !text
                .chars()
                .any(|c| c.is_control() && c != '\n' || c == '\u{202e}'),
            "{text:?}"
        );
    }
    assert!(out.contains("\\u{1b}]0;owned\\u{7}"), "{out}");
    assert!(
        err.contains("route \"bad\\r\\u{1b}[31m\\u{202e}\" (#1)"),
        "{err}"
    );
    assert!(err.contains("lenght_m\\u{1b}[1m"), "{err}");
    // the files keep the ids exactly
    let mut reader = csv::Reader::from_path(&csv).unwrap();
    let ids: Vec<String> = reader.records().map(|r| r.unwrap()[0].to_owned()).collect();
    assert_eq!(
        ids,
        [
            "\u{1b}]0;owned\u{7}\u{1b}[2J",
            "bad\r\u{1b}[31m\u{202e}",
            "ok"
        ]
    );
}

//! The input as a hostile or careless user gives it (issue 18): every read
//! bounded by bytes actually read and interruptible when it blocks; one bad
//! route never costing the others; a key never given twice; no empty
//! loss-map cell; numbers in messages short and telling; grades bounded.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use prt_core::error::{GradeAt, IoCause};
use prt_core::loss_map::{CellProblem, LossMap};
use prt_core::network::{Input, LineRoutes};
use prt_core::{
    Cancel, Direction, Driving, Element, ErrorKind, Limits, Route, Settings, evaluate_route,
};

fn parse(text: &str) -> Input {
    Input::from_json_str(text, "test.json", Path::new(".")).unwrap()
}

fn route_error(input: &Input, k: usize) -> (&str, &prt_core::Error) {
    let (id, e) = input.routes[k].as_ref().unwrap_err();
    (id.as_str(), e)
}

const GOOD: &str = r#"{"id": "good", "elements": [{"type": "line", "length_m": 60}]}"#;

/// A FIFO in a fresh folder (mkfifo is POSIX).
fn fifo(dir: &Path, name: &str) -> PathBuf {
    let path = dir.join(name);
    let status = std::process::Command::new("mkfifo")
        .arg(&path)
        .status()
        .unwrap();
    assert!(status.success());
    path
}

/// Writes `chunks` of `chunk` after `head` into the FIFO, then closes it.
fn feed(
    path: PathBuf,
    head: Vec<u8>,
    chunk: Vec<u8>,
    chunks: usize,
) -> std::thread::JoinHandle<()> {
    std::thread::spawn(move || {
        let Ok(mut w) = std::fs::OpenOptions::new().write(true).open(&path) else {
            return;
        };
        if w.write_all(&head).is_err() {
            return;
        }
        for _ in 0..chunks {
            if w.write_all(&chunk).is_err() {
                return; // the reader stopped: it refused the file
            }
        }
    })
}

/// Opens the FIFO for writing and closes it: a reader blocked in its open
/// (a helper thread given up on) then reads an empty file and ends.
fn release(path: &Path) {
    drop(std::fs::OpenOptions::new().write(true).open(path));
}

// 1. Every read is bounded by bytes actually read, and interruptible.

#[test]
fn devices_are_refused_at_their_first_bytes_or_at_the_limit() {
    let start = Instant::now();
    for device in ["/dev/zero", "/dev/urandom"] {
        let err = Input::from_path(device, None).unwrap_err();
        assert!(
            matches!(err.kind(), ErrorKind::InputNotObject { .. })
                || matches!(
                    err.kind(),
                    ErrorKind::Io {
                        cause: IoCause::NotUtf8,
                        ..
                    }
                ),
            "{device}: {err}"
        );
        // as a config
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("in.json");
        std::fs::write(&input, format!("{{\"routes\": [{GOOD}]}}")).unwrap();
        let err = Input::from_path(&input, Some(Path::new(device))).unwrap_err();
        assert!(err.to_string().starts_with(device), "{err}");
    }
    // a loss map of /dev/zero: read to its limit, not to the end of memory
    let err = LossMap::from_csv_path("/dev/zero").unwrap_err();
    assert!(
        matches!(
            err.kind(),
            ErrorKind::Io {
                cause: IoCause::LossMapTooLarge {
                    bytes: None,
                    max_bytes: prt_core::loss_map::MAX_LOSS_MAP_BYTES
                },
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("16 MiB"), "{err}");
    assert!(start.elapsed() < Duration::from_secs(20));
}

#[test]
fn a_stream_past_the_json_limit_is_refused_by_bytes_read() {
    let dir = tempfile::tempdir().unwrap();
    let path = fifo(dir.path(), "big.json");
    // "{" and 300 MB of blanks: no size to look at, so it is counted as read
    let writer = feed(path.clone(), b"{".to_vec(), vec![b' '; 1 << 20], 300);
    let err = Input::from_path(&path, None).unwrap_err();
    assert!(
        matches!(
            err.kind(),
            ErrorKind::Io {
                cause: IoCause::JsonStreamTooLarge {
                    max_bytes: prt_core::network::MAX_JSON_BYTES
                },
                ..
            }
        ),
        "{err}"
    );
    assert!(
        err.to_string()
            .contains("a JSON input is read whole, so above 256 MB give JSON Lines"),
        "{err}"
    );
    writer.join().unwrap();
}

#[test]
fn a_loss_map_stream_past_its_limit_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = fifo(dir.path(), "map.csv");
    // a well-formed map of 20 MB: rows of increasing speed
    let mut rows = b"speed_mps,inf,10\n".to_vec();
    for i in 1..2_500_000u64 {
        rows.extend_from_slice(format!("{i},1,2\n").as_bytes());
    }
    assert!(rows.len() > 17 << 20);
    let writer = feed(path.clone(), rows, Vec::new(), 0);
    let err = LossMap::from_csv_path(&path).unwrap_err();
    assert!(
        matches!(
            err.kind(),
            ErrorKind::Io {
                cause: IoCause::LossMapTooLarge { bytes: None, .. },
                ..
            }
        ),
        "{err}"
    );
    writer.join().unwrap();
    // a regular file is refused by its size, before it is read
    let file = dir.path().join("big.csv");
    std::fs::File::create(&file)
        .unwrap()
        .set_len(20 << 20)
        .unwrap();
    let err = LossMap::from_csv_path(&file).unwrap_err();
    assert!(
        matches!(
            err.kind(),
            ErrorKind::Io {
                cause: IoCause::LossMapTooLarge {
                    bytes: Some(20_971_520),
                    ..
                },
                ..
            }
        ),
        "{err}"
    );
}

/// A cancel that says so `after` from now.
fn cancel_after(after: Duration) -> Cancel {
    let flag = Arc::new(AtomicBool::new(false));
    let set = flag.clone();
    std::thread::spawn(move || {
        std::thread::sleep(after);
        set.store(true, Ordering::SeqCst);
    });
    Cancel::new(move || flag.load(Ordering::SeqCst))
}

fn assert_cancelled(result: prt_core::Result<impl std::fmt::Debug>, path: &Path, start: Instant) {
    let err = result.unwrap_err();
    assert!(
        matches!(err.kind(), ErrorKind::ReadCancelled { path: p } if p == path),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        format!("reading {} was interrupted before it ended", path.display())
    );
    // given up within a poll of the cancel, not when a writer comes
    assert!(
        start.elapsed() < Duration::from_secs(2),
        "{:?}",
        start.elapsed()
    );
}

#[test]
fn a_fifo_with_no_writer_is_given_up_on_cancel() {
    let dir = tempfile::tempdir().unwrap();
    let input = fifo(dir.path(), "in.json");
    let start = Instant::now();
    let result =
        Input::from_path_cancellable(&input, None, &cancel_after(Duration::from_millis(200)));
    assert_cancelled(result, &input, start);
    release(&input);

    // as a config, and as a loss map
    let config = fifo(dir.path(), "config.json");
    let good = dir.path().join("good.json");
    std::fs::write(&good, format!("{{\"routes\": [{GOOD}]}}")).unwrap();
    let start = Instant::now();
    let result = Input::from_path_cancellable(
        &good,
        Some(&config),
        &cancel_after(Duration::from_millis(200)),
    );
    assert_cancelled(result, &config, start);
    release(&config);
    let map = fifo(dir.path(), "map.csv");
    let with_map = dir.path().join("with_map.json");
    std::fs::write(
        &with_map,
        format!("{{\"loss_map\": \"map.csv\", \"routes\": [{GOOD}]}}"),
    )
    .unwrap();
    let start = Instant::now();
    let result =
        Input::from_path_cancellable(&with_map, None, &cancel_after(Duration::from_millis(200)));
    assert_cancelled(result, &map, start);
    release(&map);

    // JSON Lines: the open, and a read that waits on an idle writer
    let lines = fifo(dir.path(), "in.jsonl");
    let start = Instant::now();
    let result =
        LineRoutes::open_cancellable(&lines, None, &cancel_after(Duration::from_millis(200)));
    assert_cancelled(result.map(|_| ()), &lines, start);
    release(&lines);
    let writer = {
        let lines = lines.clone();
        std::thread::spawn(move || {
            let mut w = std::fs::OpenOptions::new()
                .write(true)
                .open(&lines)
                .unwrap();
            writeln!(w, "{GOOD}").unwrap();
            w.flush().unwrap();
            // holds the FIFO open, writing nothing more, for a while
            std::thread::sleep(Duration::from_secs(3));
        })
    };
    let flag = Arc::new(AtomicBool::new(false));
    let seen = flag.clone();
    let mut routes = LineRoutes::open_cancellable(
        &lines,
        None,
        &Cancel::new(move || seen.load(Ordering::SeqCst)),
    )
    .unwrap();
    let first = routes.next_chunk(1).unwrap();
    assert_eq!(first.len(), 1);
    assert!(first[0].is_ok());
    flag.store(true, Ordering::SeqCst);
    let start = Instant::now();
    assert_cancelled(routes.next_chunk(10), &lines, start);
    writer.join().unwrap();
}

#[test]
fn a_fifo_that_is_written_is_read_whole() {
    let dir = tempfile::tempdir().unwrap();
    let input = fifo(dir.path(), "in.json");
    let writer = feed(
        input.clone(),
        format!("{{\"routes\": [{GOOD}]}}").into_bytes(),
        Vec::new(),
        0,
    );
    let read = Input::from_path_cancellable(&input, None, &Cancel::new(|| false)).unwrap();
    assert_eq!(read.routes.len(), 1);
    assert!(read.routes[0].is_ok());
    writer.join().unwrap();
    let lines = fifo(dir.path(), "in.jsonl");
    let writer = feed(
        lines.clone(),
        format!("{GOOD}\n\n{GOOD}\n").into_bytes(),
        Vec::new(),
        0,
    );
    let read = Input::from_path(&lines, None).unwrap();
    assert_eq!(read.routes.len(), 2);
    writer.join().unwrap();
}

// 2. One bad route never costs the others, in JSON and in JSON Lines.

#[test]
fn a_route_serde_json_cannot_hold_fails_alone_under_its_id() {
    let deep = |levels: usize| format!("{}{}", "[".repeat(levels), "]".repeat(levels));
    let input = parse(&format!(
        r#"{{"routes": [{GOOD},
            {{"id": "big", "elements": [{{"type": "line", "length_m": 1e309}}]}},
            {{"id": "deep", "waypoints": {}}},
            {},
            {{"waypoints": [[0, 0], [-1e400, 0]]}},
            {GOOD}]}}"#,
        deep(200),
        deep(100_000)
    ));
    assert_eq!(input.routes.len(), 6);
    assert!(input.routes[0].is_ok() && input.routes[5].is_ok());
    let (id, err) = route_error(&input, 1);
    assert_eq!(id, "big");
    assert!(
        matches!(
            err.kind(),
            ErrorKind::InvalidRouteText {
                index: 1,
                line: 1,
                ..
            }
        ),
        "{err:?}"
    );
    assert!(
        err.to_string()
            .starts_with("route \"big\" (#1): number out of range at line 1 column ")
            && err.to_string().ends_with("(in routes[1]'s own text)"),
        "{err}"
    );
    assert_eq!(err.route_id(), Some("big"));
    let (id, err) = route_error(&input, 2);
    assert_eq!(id, "deep");
    assert!(
        err.to_string()
            .starts_with("route \"deep\" (#2): recursion limit exceeded"),
        "{err}"
    );
    let (id, err) = route_error(&input, 3);
    assert_eq!(id, "#3");
    assert!(
        err.to_string().contains("recursion limit exceeded"),
        "{err}"
    );
    assert_eq!(route_error(&input, 4).0, "#4");
    // a bad settings value is still the whole input's
    let err = Input::from_json_str(
        &format!(r#"{{"step_m": 1e309, "routes": [{GOOD}]}}"#),
        "test.json",
        Path::new("."),
    )
    .unwrap_err();
    assert!(matches!(err.kind(), ErrorKind::InvalidJson { .. }), "{err}");
    assert!(err.to_string().contains("number out of range"), "{err}");
}

#[test]
fn a_json_lines_line_serde_json_cannot_hold_fails_alone_under_its_id() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("in.jsonl");
    let text = format!(
        "{GOOD}\n{{\"id\": \"big\", \"waypoints\": [[0, 0], [1e999, 0]]}}\n\
         {{\"id\": \"deep\", \"x\": {}{}}}\n\
         {{\"id\": \"twice\", \"start\": {{\"x_m\": 1, \"x_m\": 2}}, \"elements\": []}}\n{GOOD}\n",
        "[".repeat(100_000),
        "]".repeat(100_000)
    );
    std::fs::write(&path, text).unwrap();
    let input = Input::from_path(&path, None).unwrap();
    assert_eq!(input.routes.len(), 5);
    assert!(input.routes[0].is_ok() && input.routes[4].is_ok());
    let (id, err) = route_error(&input, 1);
    assert_eq!(id, "big");
    assert!(
        err.to_string()
            .starts_with("route \"big\" (#1): line 2: number out of range at column"),
        "{err}"
    );
    let (id, err) = route_error(&input, 2);
    assert_eq!(id, "deep");
    assert!(
        err.to_string().contains("line 3: recursion limit exceeded"),
        "{err}"
    );
    let (id, err) = route_error(&input, 3);
    assert_eq!(id, "twice");
    assert_eq!(
        err.to_string(),
        "route \"twice\" (#3): line 4: duplicate key \"x_m\" in start: each key may be given once"
    );
}

#[test]
fn an_endless_json_lines_line_ends_the_read() {
    // /dev/zero as JSON Lines: one line that never ends, read so far and no further
    let dir = tempfile::tempdir().unwrap();
    let link = dir.path().join("zero.jsonl");
    std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
    let err = match LineRoutes::open(&link, None).unwrap().next_chunk(10) {
        Ok(_) => panic!("an endless line was read"),
        Err(e) => e,
    };
    assert!(
        matches!(
            err.kind(),
            ErrorKind::ReadLine {
                line: 1,
                cause: IoCause::EndlessLine { .. },
                ..
            }
        ),
        "{err}"
    );
}

// 3. A key given twice, anywhere in a route or in the settings' objects.

#[test]
fn a_key_twice_in_a_route_fails_that_route_naming_the_key() {
    let input = parse(&format!(
        r#"{{"routes": [
            {{"id": "top", "max_speed_mps": 5, "max_speed_mps": 6, "elements": [{{"type": "line", "length_m": 60}}]}},
            {{"id": "el", "elements": [{{"type": "line", "length_m": 60, "length_m": 70}}]}},
            {{"id": "start", "start": {{"heading_deg": 1, "heading_deg": 2}}, "elements": [{{"type": "line", "length_m": 6}}]}},
            {{"id": "pt", "waypoints": [[0, 0], [10, 0]], "waypoints": [[0, 0], [20, 0]]}},
            {{"id": "a", "id": "b", "waypoints": [[0, 0], [10, 0]]}},
            {GOOD}]}}"#
    ));
    assert!(input.routes[5].is_ok());
    let want = [
        (
            "top",
            "route \"top\" (#0): duplicate key \"max_speed_mps\": each key may be given once",
        ),
        (
            "el",
            "route \"el\" (#1): duplicate key \"length_m\" in elements[0]: each key may be given once",
        ),
        (
            "start",
            "route \"start\" (#2): duplicate key \"heading_deg\" in start: each key may be given once",
        ),
        (
            "pt",
            "route \"pt\" (#3): duplicate key \"waypoints\": each key may be given once",
        ),
        // an id given twice is no id
        (
            "#4",
            "route \"#4\" (#4): duplicate key \"id\": each key may be given once",
        ),
    ];
    for (k, (id, message)) in want.into_iter().enumerate() {
        let (got_id, err) = route_error(&input, k);
        assert_eq!(got_id, id);
        assert_eq!(err.to_string(), message);
        assert!(matches!(err.kind(), ErrorKind::DuplicateKey { index, .. } if *index == k));
        assert_eq!(err.kind_name(), "DuplicateKey");
    }
    assert_eq!(route_error(&input, 1).1.field(), Some("length_m"));
}

#[test]
fn a_key_twice_in_the_settings_or_the_network_refuses_the_input() {
    let cases = [
        (
            r#""vehicle": {"mass_kg": 1400, "mass_kg": 1500}"#,
            "duplicate field `mass_kg`",
        ),
        (
            r#""vehicle": {"preset": "eco-mobility", "preset": "eco-mobility"}"#,
            "duplicate field `preset`",
        ),
        (
            r#""limits": {"max_speed_mps": 5, "max_speed_mps": 6}"#,
            "duplicate field `max_speed_mps`",
        ),
        (
            r#""nodes": [{"id": "a", "x": 0, "y": 0, "y": 1}], "links": []"#,
            "duplicate field `y_m`",
        ),
        (
            r#""nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 10, "y": 0}],
               "links": [{"id": "ab", "from": "a", "to": "b",
                          "elements": [{"type": "line", "length_m": 10, "length_m": 11}]}]"#,
            "duplicate field `length_m`",
        ),
        (
            r#""nodes": [{"id": "a", "x": 0, "y": 0}], "links": [],
               "stations": [{"id": "A", "node": "a", "node": "a"}]"#,
            "duplicate field `node`",
        ),
    ];
    for (settings, message) in cases {
        let text = format!(r#"{{{settings}, "routes": [{GOOD}]}}"#);
        match Input::from_json_str(&text, "test.json", Path::new(".")) {
            Ok(_) => panic!("{settings}: accepted"),
            Err(err) => assert!(err.to_string().contains(message), "{settings}: {err}"),
        }
    }
}

// 4. An empty loss-map cell.

#[test]
fn an_empty_loss_map_cell_is_an_error_naming_its_place() {
    for (text, line, column) in [
        ("speed_mps,inf,10\n1,2,\n", 2, 3),
        ("speed_mps,inf,10\n1,2,3\n2, ,4\n", 3, 2),
    ] {
        let err = LossMap::from_csv_str(text, "mine.csv").unwrap_err();
        assert!(
            matches!(
                err.kind(),
                ErrorKind::LossMapFormat { line: l, column: c, problem: CellProblem::LossEmpty, .. }
                    if *l == line && *c == column
            ),
            "{text:?}: {err}"
        );
        assert!(
            err.to_string().starts_with(&format!(
                "loss map mine.csv: line {line}, column {column}: \"\" is empty: give a power loss in W, or `-`"
            )),
            "{err}"
        );
    }
    // '-' is still a combination not simulated
    assert!(LossMap::from_csv_str("speed_mps,inf,10,5\n1,2,3,-\n", "mine.csv").is_ok());
}

// 5. Numbers in messages.

#[test]
fn numbers_in_messages_are_short_and_differ_from_their_bound() {
    let route = Route::from_elements("huge", vec![Element::arc(10.0, -1e308, Direction::Left)]);
    let err =
        evaluate_route(&route, &Settings::default(), &Driving::MinimumTime, false).unwrap_err();
    assert_eq!(
        err.to_string(),
        "route \"huge\": element 0 (arc): radius_m = -1e308 must be finite and positive"
    );
    let tiny = Route::from_elements("tiny", vec![Element::line(2.5e-12)]);
    let err =
        evaluate_route(&tiny, &Settings::default(), &Driving::MinimumTime, false).unwrap_err();
    assert!(err.to_string().contains("(route length 0.000 m)"), "{err}");
    let mut settings = Settings::default();
    settings.vehicle.mass_kg = -1e300;
    assert_eq!(
        settings.validate().unwrap_err().to_string(),
        "vehicle: mass_kg = -1e300 must be finite and positive"
    );
    settings = Settings::default();
    settings.limits = Limits {
        max_speed_mps: 2e-320,
        ..Limits::default()
    };
    assert!(
        settings
            .validate()
            .map(|()| settings.limits.validate())
            .is_ok()
    );

    // a speed a hair above the loss map's largest is printed as above it
    let mut fast = Settings::default();
    fast.limits.max_speed_mps = 15.0000001;
    let long = Route::from_elements("long", vec![Element::line(2000.0)]);
    let err = evaluate_route(&long, &fast, &Driving::MinimumTime, false).unwrap_err();
    let text = err.to_string();
    assert!(
        text.starts_with("route \"long\": speed 15.0000000")
            && !text.contains("speed 15 m/s at")
            && text.ends_with("is above the loss map's largest speed 15 m/s"),
        "{text}"
    );
    // a radius a hair below its smallest, as below it
    let tight = Route::from_elements("tight", vec![Element::arc(5.0, 2.9999999, Direction::Left)]);
    let err =
        evaluate_route(&tight, &Settings::default(), &Driving::MinimumTime, false).unwrap_err();
    let text = err.to_string();
    assert!(
        text.starts_with("route \"tight\": radius 2.9999999 m at s = ")
            && text.ends_with("is below the loss map's smallest radius 3 m"),
        "{text}"
    );
    // no message of a thousand routes of hostile numbers is long
    let input = parse(
        r#"{"routes": [
            {"id": "a", "waypoints": [[0, 0], [1e300, 1e-300]]},
            {"id": "b", "elements": [{"type": "line", "length_m": 1e308}]},
            {"id": "c", "elements": [{"type": "arc", "length_m": 1e-300, "radius_m": 1e-300, "direction": "left"}]},
            {"id": "d", "elements": [{"type": "line", "length_m": 10}], "max_speed_mps": -1e308},
            {"id": "e", "waypoints": [[0, 0, 0], [1e-300, 0, 0]]}]}"#,
    );
    let outcomes = prt_core::batch::evaluate_all(&input.routes, &Settings::default(), false);
    for o in outcomes {
        let text = o.result.unwrap_err().to_string();
        assert!(
            text.len() < 160,
            "{}: {} chars: {text}",
            o.route_id,
            text.len()
        );
    }
}

// 6. A bound on grades.

#[test]
fn grades_beyond_45_degrees_are_refused_by_name() {
    let steep = |g: f64| {
        let route = Route::from_elements(
            "steep",
            vec![
                Element::line(20.0),
                Element::line(20.0).with_grade_permille(g),
            ],
        );
        evaluate_route(&route, &Settings::default(), &Driving::MinimumTime, false)
    };
    assert!(steep(1000.0).is_ok());
    assert!(steep(-1000.0).is_ok());
    for g in [1e6, 1000.0001, -1001.0] {
        let err = steep(g).unwrap_err();
        assert!(
            matches!(
                err.kind(),
                ErrorKind::GradeTooSteep {
                    at: GradeAt::Element {
                        index: 1,
                        kind: "line"
                    },
                    max_permille: 1000.0,
                    ..
                }
            ),
            "{err}"
        );
        assert_eq!(err.value(), Some(g));
        assert_eq!(err.field(), Some("grade_permille"));
    }
    assert_eq!(
        steep(1e6).unwrap_err().to_string(),
        "route \"steep\": element 1 (line): grade 1000000 ‰ is steeper than the ±1000 ‰ (45°) accepted"
    );
    assert_eq!(
        steep(1000.0001).unwrap_err().to_string(),
        "route \"steep\": element 1 (line): grade 1000.0001 ‰ is steeper than the ±1000 ‰ (45°) accepted"
    );

    // waypoints: the rise between two over their distance in plan
    let climb = Route::from_waypoints(
        "climb",
        vec![[0.0, 0.0, 0.0], [10.0, 0.0, 5.0], [20.0, 0.0, 25.0]],
    );
    let err =
        evaluate_route(&climb, &Settings::default(), &Driving::MinimumTime, false).unwrap_err();
    assert!(
        matches!(
            err.kind(),
            ErrorKind::GradeTooSteep {
                at: GradeAt::Waypoints { from: 1 },
                ..
            }
        ),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        "route \"climb\": waypoints 1 to 2: grade 2000 ‰ is steeper than the ±1000 ‰ (45°) accepted"
    );
    let ok = Route::from_waypoints("ok", vec![[0.0, 0.0, 0.0], [10.0, 0.0, 5.0]]);
    assert!(evaluate_route(&ok, &Settings::default(), &Driving::MinimumTime, false).is_ok());

    // a network link between nodes 100 m apart in height over 10 m
    let input = parse(
        r#"{"nodes": [{"id": "a", "x": 0, "y": 0}, {"id": "b", "x": 10, "y": 0, "z": 100},
                      {"id": "c", "x": 20, "y": 0, "z": 100}],
            "links": [{"id": "ab", "from": "a", "to": "b", "waypoints": [[0, 0, 0], [10, 0, 100]]},
                      {"id": "bc", "from": "b", "to": "c", "waypoints": [[10, 0, 100], [20, 0, 100]]}],
            "routes": [{"id": "up", "links": ["ab", "bc"]}, {"id": "flat", "links": ["bc"]}]}"#,
    );
    assert!(input.routes[1].is_ok(), "{:?}", input.routes[1]);
    let outcomes = prt_core::batch::evaluate_all(&input.routes, &Settings::default(), false);
    let err = outcomes[0].result.as_ref().unwrap_err();
    assert!(
        err.to_string().contains("grade 10000 ‰ is steeper"),
        "{err}"
    );
    assert!(outcomes[1].result.is_ok(), "{:?}", outcomes[1].result);
}

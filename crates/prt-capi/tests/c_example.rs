//! examples/step_fleet.c compiled with the system C compiler against the
//! committed header and the static library, run, its numbers checked
//! against the same run through prt_core, and run again under valgrind.
//!
//! The static library is the one `cargo test` built beside this test (the
//! package's lib target has crate-type staticlib, and cargo puts it in the
//! profile directory, the parent of this test's `deps/`): linking it
//! statically needs no rpath or LD_LIBRARY_PATH. `CC` names another compiler.

use std::path::{Path, PathBuf};
use std::process::Command;

use prt_core::fleet::{Column, Fleet};
use prt_core::input::Input;

fn crate_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The profile directory this test runs from (target/debug).
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.parent().and_then(Path::parent).unwrap().to_path_buf()
}

/// libprt_capi.a: in the profile directory, else the newest in deps/.
fn static_library() -> PathBuf {
    let profile = profile_dir();
    let uplifted = profile.join("libprt_capi.a");
    if uplifted.is_file() {
        return uplifted;
    }
    std::fs::read_dir(profile.join("deps"))
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("libprt_capi") && n.ends_with(".a"))
        })
        .max_by_key(|p| p.metadata().and_then(|m| m.modified()).ok())
        .unwrap_or_else(|| panic!("no libprt_capi.a under {}", profile.display()))
}

fn compile() -> PathBuf {
    let out = profile_dir().join("step_fleet_c");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_owned());
    let status = Command::new(&cc)
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-g", "-I"])
        .arg(crate_dir().join("include"))
        .arg(crate_dir().join("examples/step_fleet.c"))
        .arg(static_library())
        .args(["-lpthread", "-ldl", "-lm", "-o"])
        .arg(&out)
        .status()
        .unwrap_or_else(|e| panic!("{cc}: {e}"));
    assert!(status.success(), "{cc} failed on examples/step_fleet.c");
    out
}

fn input_path() -> PathBuf {
    crate_dir().join("examples/step_fleet.json")
}

fn run(program: &mut Command) -> String {
    let out = program.output().unwrap();
    let stdout = String::from_utf8(out.stdout).unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stdout}\n{stderr}");
    stdout
}

/// The example's run through prt_core: each pod's printed columns.
fn through_the_core() -> Vec<Vec<f64>> {
    let mut fleet = Fleet::from_input(Input::from_path(input_path(), None).unwrap()).unwrap();
    fleet.add("loop").unwrap();
    fleet.add("hill").unwrap();
    fleet.add_at("loop", 10.0, 5.0).unwrap();
    let n = fleet.len();
    let col = |fleet: &Fleet, c: Column| {
        let mut out = vec![0.0; n];
        fleet.column(c, &mut out).unwrap();
        out
    };
    let dt = 0.1;
    for _ in 0..150 {
        let (s, v) = (
            col(&fleet, Column::PositionM),
            col(&fleet, Column::SpeedMps),
        );
        let ahead: Vec<f64> = s.iter().zip(&v).map(|(s, v)| s + 2.0 * v + 1.0).collect();
        let (mut reference, mut limit) = (vec![0.0; n], vec![0.0; n]);
        fleet
            .minimum_time_speeds_mps(&ahead, &mut reference)
            .unwrap();
        fleet.speed_limits_mps(&s, &mut limit).unwrap();
        let accel: Vec<f64> = (0..n)
            .map(|i| {
                // the C's fmax(-1, fmin(0.8, x)), for a finite x
                ((reference[i].min(limit[i]) - v[i]) / 2.0).clamp(-1.0, 0.8)
            })
            .collect();
        fleet.step(&[dt], &accel).unwrap();
    }
    let length: Vec<f64> = (0..n).map(|i| fleet.length_m(i).unwrap()).collect();
    for _ in 0..30 {
        let (mut s, mut v) = (
            col(&fleet, Column::PositionM),
            col(&fleet, Column::SpeedMps),
        );
        for i in 0..n {
            s[i] += v[i] * dt;
            if s[i] >= length[i] {
                (s[i], v[i]) = (length[i], 0.0);
            }
        }
        fleet.advance(&[dt], &s, &v).unwrap();
    }
    let columns = [
        Column::PositionM,
        Column::SpeedMps,
        Column::TimeS,
        Column::EnergyNetJ,
        Column::EnergyMotoringJ,
        Column::EnergyBrakingJ,
        Column::EnergyKineticJ,
        Column::EnergyAeroJ,
        Column::EnergyLossJ,
        Column::EnergyGradeJ,
    ];
    (0..n)
        .map(|i| columns.iter().map(|&c| col(&fleet, c)[i]).collect())
        .collect()
}

fn check_output(stdout: &str) {
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(
        lines[0],
        format!("prt-energy {}", env!("CARGO_PKG_VERSION"))
    );
    assert_eq!(lines[1], "pods 3");
    // pod 1 sent 1 m back: named, with the step (150 + 30 applied before)
    let bad = lines[2];
    assert!(
        bad.starts_with("bad step: status 20, pod 1: pod 1 (route \"hill\"), step 180: s_m = ")
            && bad.contains(" m goes back from s = "),
        "{stdout}"
    );
    assert_eq!(lines[3], "unchanged: yes");
    assert_eq!(lines[4], "short array: status 3");
    assert_eq!(
        lines[5],
        "unknown route: status 11: fleet: no route \"nope\" among its 2 route(s)"
    );
    assert_eq!(lines[6], "null fleet: status 1");
    assert_eq!(lines[7], "steps 180");
    let want = through_the_core();
    for (i, pod) in want.iter().enumerate() {
        let line = lines[8 + i];
        let got: Vec<f64> = line
            .split(' ')
            .skip(3)
            .step_by(2)
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(&got, pod, "pod {i}: {line}");
    }
    // the pods went somewhere and cost something
    assert!(want.iter().all(|p| p[0] > 20.0 && p[3] > 0.0), "{want:?}");
    assert_eq!(lines[11], "done");
    assert_eq!(lines.len(), 12, "{stdout}");
}

#[test]
fn the_c_example_runs_and_agrees_with_the_core() {
    let program = compile();
    let stdout = run(Command::new(&program).arg(input_path()));
    print!("{stdout}");
    check_output(&stdout);

    let valgrind = Command::new("valgrind").arg("--version").output();
    if valgrind.is_err() {
        eprintln!(
            "valgrind is not installed: the run under it is skipped (scripts/test-all.sh installs it)"
        );
        return;
    }
    let under = run(Command::new("valgrind")
        .args(["--error-exitcode=1", "--leak-check=full", "--quiet"])
        .arg(&program)
        .arg(input_path()));
    assert_eq!(under, stdout, "the same output under valgrind");
}

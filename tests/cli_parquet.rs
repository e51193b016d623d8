//! `--parquet` and `--traces-parquet`, read back with the parquet crate:
//! the CSV's rows in SI with typed columns, every trace in one table, row
//! groups as routes finish, and the same refusals as the other outputs.

use std::fs::File;
use std::path::Path;

use arrow_array::{Array, Float64Array, RecordBatch, StringArray};
use arrow_schema::DataType;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;

mod cli_support;
use cli_support::{bin, example, run, write};

/// Every row of a Parquet file as one batch, and its row-group count.
fn read(path: &Path) -> (RecordBatch, usize) {
    let builder = ParquetRecordBatchReaderBuilder::try_new(File::open(path).unwrap()).unwrap();
    let groups = builder.metadata().num_row_groups();
    let schema = builder.schema().clone();
    let batches: Vec<RecordBatch> = builder.build().unwrap().collect::<Result<_, _>>().unwrap();
    (concat(&schema, &batches), groups)
}

/// The batches as one (by column, without arrow's compute kernels).
fn concat(schema: &arrow_schema::SchemaRef, batches: &[RecordBatch]) -> RecordBatch {
    let columns = (0..schema.fields().len())
        .map(|k| -> arrow_array::ArrayRef {
            let field = schema.field(k);
            match field.data_type() {
                DataType::Float64 => std::sync::Arc::new(Float64Array::from_iter(
                    batches
                        .iter()
                        .flat_map(|b| floats(b, k).iter().collect::<Vec<_>>()),
                )),
                DataType::Utf8 => {
                    std::sync::Arc::new(StringArray::from_iter(batches.iter().flat_map(|b| {
                        strings(b, k)
                            .iter()
                            .map(|s| s.map(str::to_owned))
                            .collect::<Vec<_>>()
                    })))
                }
                other => panic!("column {} is {other}", field.name()),
            }
        })
        .collect();
    RecordBatch::try_new(schema.clone(), columns).unwrap()
}

fn floats(b: &RecordBatch, k: usize) -> &Float64Array {
    b.column(k).as_any().downcast_ref().unwrap()
}

fn strings(b: &RecordBatch, k: usize) -> &StringArray {
    b.column(k).as_any().downcast_ref().unwrap()
}

fn column<'a>(b: &'a RecordBatch, name: &str) -> &'a dyn Array {
    b.column(b.schema().index_of(name).unwrap()).as_ref()
}

fn f64s(b: &RecordBatch, name: &str) -> Vec<Option<f64>> {
    column(b, name)
        .as_any()
        .downcast_ref::<Float64Array>()
        .unwrap()
        .iter()
        .collect()
}

fn strs(b: &RecordBatch, name: &str) -> Vec<Option<String>> {
    column(b, name)
        .as_any()
        .downcast_ref::<StringArray>()
        .unwrap()
        .iter()
        .map(|s| s.map(str::to_owned))
        .collect()
}

const ROUTES: &str = r#"{"routes": [
    {"id": "a", "waypoints": [[0, 0], [120, 30], [260, 0]]},
    {"id": "bad", "elements": [{"type": "arc", "length_m": 5, "direction": "left"}]},
    {"id": "loop", "elements": [{"type": "line", "length_m": 150}], "driving": {"mode": "drive_loop"}}
]}"#;

#[test]
fn the_rows_are_the_csvs_in_si_with_typed_columns() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "in.json", ROUTES);
    let (csv, pq) = (dir.path().join("out.csv"), dir.path().join("out.parquet"));
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(&input)
        .arg("--csv")
        .arg(&csv)
        .arg("--parquet")
        .arg(&pq)
        .arg("-q"));
    assert_eq!(code, 1, "{err}");
    let (batch, _) = read(&pq);
    let schema = batch.schema();
    let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
    let csv_text = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<String> = csv_text
        .lines()
        .next()
        .unwrap()
        .split(',')
        .map(|c| c.replace("_kj", "_j").replace("_kw", "_w"))
        .collect();
    assert_eq!(names, header);
    for f in schema.fields() {
        let want = match f.name().as_str() {
            "route_id" | "error" => DataType::Utf8,
            _ => DataType::Float64,
        };
        assert_eq!(f.data_type(), &want, "{}", f.name());
        assert_eq!(f.is_nullable(), f.name() != "route_id", "{}", f.name());
    }
    assert_eq!(batch.num_rows(), 3);
    let ids = strs(&batch, "route_id");
    assert_eq!(
        ids,
        [Some("a".into()), Some("bad".into()), Some("loop".into())]
    );
    let errors = strs(&batch, "error");
    assert_eq!(errors[0], None);
    assert_eq!(errors[2], None);
    assert_eq!(
        errors[1].as_deref(),
        Some("route \"bad\" (#1): element 0: arc needs radius_m")
    );
    // each figure is the CSV's, in SI: the CSV prints kJ and kW, x / 1000
    let rows: Vec<Vec<&str>> = csv_text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    for (k, name) in names.iter().enumerate().take(15).skip(1) {
        let scale = if header[k].ends_with("_j") || header[k].ends_with("_w") {
            1000.0
        } else {
            1.0
        };
        let got = f64s(&batch, name);
        for (r, row) in rows.iter().enumerate() {
            match got[r] {
                Some(v) => assert_eq!(Ok(v / scale), row[k].parse(), "{name} of row {r}"),
                None => assert_eq!(row[k], "", "{name} of row {r}"),
            }
        }
    }
    assert!(f64s(&batch, "energy_net_j")[0].unwrap() > 10_000.0);
    assert_eq!(f64s(&batch, "length_m")[1], None);
}

#[test]
fn every_trace_is_one_table_with_its_route_id() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "in.json", ROUTES);
    let traces = dir.path().join("traces");
    let pq = dir.path().join("traces.parquet");
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(&input)
        .arg("--traces")
        .arg(&traces)
        .arg("--traces-parquet")
        .arg(&pq)
        .arg("-q"));
    assert_eq!(code, 1, "{err}");
    let (batch, _) = read(&pq);
    let ids = strs(&batch, "route_id");
    let mut total = 0;
    for id in ["a", "loop"] {
        // the route's samples, in order, are its trace CSV's rows in SI
        let text = std::fs::read_to_string(traces.join(format!("{id}.csv"))).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let rows: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
            .collect();
        let at: Vec<usize> = (0..ids.len())
            .filter(|&i| ids[i].as_deref() == Some(id))
            .collect();
        assert_eq!(at.len(), rows.len(), "{id}");
        assert!(
            at.windows(2).all(|w| w[1] == w[0] + 1),
            "{id}'s rows are together"
        );
        for (c, name) in header.iter().enumerate() {
            let (pq_name, scale) = match name.strip_suffix("_kw") {
                Some(stem) => (format!("{stem}_w"), 1000.0),
                None => (name.to_string(), 1.0),
            };
            let col = f64s(&batch, &pq_name);
            for (r, row) in rows.iter().enumerate() {
                let v = col[at[r]].unwrap();
                assert_eq!(v / scale, row[c], "{id} {pq_name} sample {r}");
            }
        }
        total += rows.len();
    }
    assert_eq!(batch.num_rows(), total, "the failed route has no rows");
    // the drive loop's own columns: on its rows, null on the others'
    let reference = f64s(&batch, "reference_speed_mps");
    for (i, id) in ids.iter().enumerate() {
        assert_eq!(
            reference[i].is_some(),
            id.as_deref() == Some("loop"),
            "row {i}"
        );
    }
}

#[test]
fn a_big_batch_is_written_a_row_group_at_a_time() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("synth.json");
    let (code, _, err) = run(bin()
        .args([
            "synth",
            "--routes",
            "40",
            "--min-length",
            "1000",
            "--max-length",
            "1500",
            "-o",
        ])
        .arg(&input));
    assert_eq!(code, 0, "{err}");
    let pq = dir.path().join("t.parquet");
    let summary = dir.path().join("s.parquet");
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(&input)
        .arg("--traces-parquet")
        .arg(&pq)
        .arg("--parquet")
        .arg(&summary)
        .arg("-q"));
    assert_eq!(code, 0, "{err}");
    let (batch, groups) = read(&pq);
    // 40 routes of 1 to 1.5 km at 0.1 m: over 400,000 samples
    assert!(batch.num_rows() > 400_000, "{}", batch.num_rows());
    assert_eq!(groups, batch.num_rows().div_ceil(128 * 1024), "{groups}");
    let (rows, _) = read(&summary);
    assert_eq!(rows.num_rows(), 40);
    // the samples of each route add up to its length
    let ids = strs(&batch, "route_id");
    let s = f64s(&batch, "s_m");
    let lengths = f64s(&rows, "length_m");
    for (k, id) in strs(&rows, "route_id").iter().enumerate() {
        let last = (0..ids.len()).rev().find(|&i| ids[i] == *id).unwrap();
        assert!(
            (s[last].unwrap() - lengths[k].unwrap()).abs() < 1e-6,
            "{id:?}"
        );
    }
}

#[test]
fn parquet_outputs_never_replace_an_input_or_another_output() {
    let dir = tempfile::tempdir().unwrap();
    let input = write(dir.path(), "in.json", ROUTES);
    let other = dir.path().join("o.parquet");
    for (flags, says) in [
        (vec!["--parquet", "IN"], "--parquet"),
        (vec!["--traces-parquet", "IN"], "--traces-parquet"),
        (vec!["--parquet", "O", "--csv", "O"], "both name"),
        (vec!["--parquet", "O", "--traces-parquet", "O"], "both name"),
        (vec!["--parquet", "-"], "--parquet needs a file"),
        (
            vec!["--traces-parquet", "-"],
            "--traces-parquet needs a file",
        ),
    ] {
        let mut cmd = bin();
        cmd.arg("eval").arg(&input).arg("-q");
        for f in &flags {
            match *f {
                "IN" => cmd.arg(&input),
                "O" => cmd.arg(&other),
                f => cmd.arg(f),
            };
        }
        let (code, _, err) = run(&mut cmd);
        assert_eq!(code, 2, "{flags:?}: {err}");
        assert!(err.contains(says), "{flags:?}: {err}");
        assert_eq!(std::fs::read_to_string(&input).unwrap(), ROUTES);
        assert!(!other.exists(), "{flags:?}");
    }
    // nothing but the input is left: no temporaries
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["in.json"]);
}

#[test]
fn a_run_that_stops_leaves_no_parquet_file() {
    let dir = tempfile::tempdir().unwrap();
    let pq = dir.path().join("gone.parquet");
    // the input cannot be read: no output at all
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(dir.path().join("missing.json"))
        .arg("--parquet")
        .arg(&pq));
    assert_eq!(code, 2, "{err}");
    assert!(!pq.exists());
    // an earlier file stays as it was until a run completes one
    std::fs::write(&pq, "old").unwrap();
    let (code, _, _) = run(bin()
        .arg("eval")
        .arg(dir.path().join("missing.json"))
        .arg("--parquet")
        .arg(&pq));
    assert_eq!(code, 2);
    assert_eq!(std::fs::read_to_string(&pq).unwrap(), "old");
    let (code, _, err) = run(bin()
        .arg("eval")
        .arg(example("paper-test-section.json"))
        .arg("--parquet")
        .arg(&pq)
        .arg("-q"));
    assert_eq!(code, 0, "{err}");
    assert_eq!(read(&pq).0.num_rows(), 1);
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["gone.parquet"]);
}

#[test]
fn an_interrupted_run_leaves_no_parquet_file_even_after_row_groups_went_out() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let mut child = bin()
        .arg("eval")
        .arg(example("synth-2000.json"))
        .args(["--threads", "1", "-q", "--parquet"])
        .arg(out.join("rows.parquet"))
        .arg("--traces-parquet")
        .arg(out.join("traces.parquet"))
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // long enough for the first parts' rows to be in the temporaries
    let started = std::time::Instant::now();
    let partial = loop {
        let names: Vec<String> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        let big = names.iter().any(|n| {
            n.starts_with(".traces.parquet.")
                && std::fs::metadata(out.join(n)).is_ok_and(|m| m.len() > 1_000_000)
        });
        if big || started.elapsed().as_secs() > 60 {
            break names;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    };
    assert!(
        partial.iter().any(|n| n.ends_with(".partial")),
        "{partial:?}"
    );
    let killed = std::process::Command::new("kill")
        .arg("-INT")
        .arg(child.id().to_string())
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    let mut err = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(130), "{err}");
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert!(left.is_empty(), "left {left:?}");
}

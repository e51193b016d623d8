//! A route's `"speed_trace"` as the input gives it: columns in the JSON, or
//! the path of a CSV file beside it.
//!
//! ```json
//! "speed_trace": {"t_s": [0, 1, 2], "speed_mps": [0, 1, 2]}
//! "speed_trace": {"s_m": [0, 0.5, 2], "speed_mps": [0, 1, 2]}
//! "speed_trace": "traces/r17.csv"
//! ```
//!
//! A CSV has the header `t_s,speed_mps` or `s_m,speed_mps` and one sample
//! a row; its path is relative to the file that names it.

use std::path::Path;

use serde_json::Value;

use crate::error::{Error, ErrorKind, IoCause, Result, RouteId};
use crate::read::{Cancel, Expect};
use crate::speed_trace::{SpeedTrace, axis_of_keys};

/// The largest speed-trace CSV read, bytes: a day of samples at 100 Hz is
/// about 200 MB, and a trip between two stops takes minutes.
pub const MAX_TRACE_BYTES: u64 = 64 << 20;

/// The trace a route's `"speed_trace"` value gives; a path is read from `dir`.
pub(super) fn speed_trace_of(value: &Value, route: &RouteId, dir: &Path) -> Result<SpeedTrace> {
    let form = |problem: String| {
        Error::from(ErrorKind::TraceForm {
            route: route.clone(),
            problem,
        })
    };
    match value {
        Value::String(path) => from_csv_path(&dir.join(path), route),
        Value::Object(map) => {
            let column = |key: &str| -> Result<Vec<f64>> {
                let Some(items) = map.get(key).and_then(Value::as_array) else {
                    return Err(form(format!("{key} must be an array of numbers")));
                };
                items
                    .iter()
                    .enumerate()
                    .map(|(k, item)| {
                        item.as_f64()
                            .ok_or_else(|| form(format!("{key}[{k}] = {item} is not a number")))
                    })
                    .collect()
            };
            let axis = axis_of_keys(map.keys().map(String::as_str)).map_err(form)?;
            let speed_mps = column("speed_mps")?;
            Ok(SpeedTrace::from_columns(axis, column(axis)?, speed_mps))
        }
        other => Err(form(format!(
            "expected {{\"t_s\" or \"s_m\": [...], \"speed_mps\": [...]}} or a CSV path, found {other}"
        ))),
    }
}

/// Reads a speed-trace CSV, naming the route and the file in errors.
pub fn from_csv_path(path: &Path, route: &RouteId) -> Result<SpeedTrace> {
    let text = crate::read::read_text(path, MAX_TRACE_BYTES, Expect::Text, &Cancel::never())
        .map_err(|e| {
            let kind = e.into_kind(path, |bytes| IoCause::TraceTooLarge {
                bytes,
                max_bytes: MAX_TRACE_BYTES,
            });
            match kind {
                ErrorKind::Io { path, cause } => Error::from(ErrorKind::TraceFile {
                    route: route.clone(),
                    path,
                    cause,
                }),
                other => Error::from(other),
            }
        })?;
    from_csv_str(&text, path, route)
}

/// Parses a speed-trace CSV: the header `t_s,speed_mps` or `s_m,speed_mps`,
/// then one sample a row.
pub fn from_csv_str(text: &str, path: &Path, route: &RouteId) -> Result<SpeedTrace> {
    let fault = |line: u64, problem: String| {
        Error::from(ErrorKind::TraceCsv {
            route: route.clone(),
            path: path.to_owned(),
            line,
            problem,
        })
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| fault(1, e.to_string()))?
        .iter()
        .collect::<Vec<_>>()
        .join(",");
    let time = match header.as_str() {
        "t_s,speed_mps" => true,
        "s_m,speed_mps" => false,
        _ => {
            return Err(fault(
                1,
                format!("the header is {header:?}; it must be t_s,speed_mps or s_m,speed_mps"),
            ));
        }
    };
    let (mut axis, mut speed) = (Vec::new(), Vec::new());
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            fault(line, e.to_string())
        })?;
        let line = record.position().map_or(0, |p| p.line());
        let cell = |k: usize| -> Result<f64> {
            let text = record.get(k).unwrap_or("");
            text.parse::<f64>()
                .map_err(|_| fault(line, format!("{text:?} is not a number")))
        };
        axis.push(cell(0)?);
        speed.push(cell(1)?);
    }
    Ok(SpeedTrace::from_columns(
        if time { "t_s" } else { "s_m" },
        axis,
        speed,
    ))
}

/// The JSON form of a trace, as [`speed_trace_of`] reads it back.
pub(super) fn to_value(trace: &SpeedTrace) -> Value {
    let (axis, x, v) = trace.columns();
    let mut map = serde_json::Map::new();
    map.insert(axis.to_owned(), Value::from(x.to_vec()));
    map.insert("speed_mps".to_owned(), Value::from(v.to_vec()));
    Value::Object(map)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn route() -> RouteId {
        RouteId::route("r")
    }

    fn of(json: &str, dir: &Path) -> Result<SpeedTrace> {
        speed_trace_of(&serde_json::from_str(json).unwrap(), &route(), dir)
    }

    #[test]
    fn the_three_forms_read_alike() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("t.csv"), "t_s,speed_mps\n0,0\n1, 2\n2,4\n").unwrap();
        let from_json = of(r#"{"t_s": [0, 1, 2], "speed_mps": [0, 2, 4]}"#, dir.path()).unwrap();
        let from_csv = of(r#""t.csv""#, dir.path()).unwrap();
        assert_eq!(from_json, from_csv);
        assert_eq!(
            from_json,
            SpeedTrace::Time {
                t_s: vec![0.0, 1.0, 2.0],
                speed_mps: vec![0.0, 2.0, 4.0]
            }
        );
        let back = speed_trace_of(&to_value(&from_json), &route(), dir.path()).unwrap();
        assert_eq!(back, from_json);
        let s = of(r#"{"s_m": [0, 5], "speed_mps": [1, 1]}"#, dir.path()).unwrap();
        assert!(matches!(s, SpeedTrace::Distance { .. }));
    }

    #[test]
    fn bad_forms_and_files_are_named() {
        let dir = tempfile::tempdir().unwrap();
        let err = |json: &str| of(json, dir.path()).unwrap_err().to_string();
        assert_eq!(
            err(r#"{"t_s": [0, 1], "s_m": [0, 1], "speed_mps": [0, 1]}"#),
            "route \"r\": speed_trace: give exactly one of t_s (against time) and s_m (against distance)"
        );
        assert_eq!(
            err(r#"{"t_s": [0, "1"], "speed_mps": [0, 1]}"#),
            "route \"r\": speed_trace: t_s[1] = \"1\" is not a number"
        );
        assert_eq!(
            err(r#"{"t_s": [0, 1], "speed": [0, 1]}"#),
            "route \"r\": speed_trace: unknown key \"speed\"; the keys are t_s or s_m, and speed_mps"
        );
        assert!(err("3").contains("or a CSV path, found 3"));
        let missing = of(r#""nope.csv""#, dir.path()).unwrap_err();
        assert_eq!(missing.kind_name(), "TraceFile");
        assert_eq!(missing.route_id(), Some("r"));
        assert!(missing.to_string().contains("nope.csv"), "{missing}");
        std::fs::write(dir.path().join("h.csv"), "time,speed\n0,0\n").unwrap();
        assert!(err(r#""h.csv""#).contains(
            "line 1: the header is \"time,speed\"; it must be t_s,speed_mps or s_m,speed_mps"
        ));
        std::fs::write(dir.path().join("n.csv"), "s_m,speed_mps\n0,0\n1,fast\n").unwrap();
        assert!(
            err(r#""n.csv""#).ends_with("line 3: \"fast\" is not a number"),
            "{}",
            err(r#""n.csv""#)
        );
    }
}

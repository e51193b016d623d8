//! JSON Lines input: one route object per line, read a chunk at a time.

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::spec::{InputSpec, RouteSpec};
use super::{read_config, split_json_error};
use crate::Settings;
use crate::error::{Error, ErrorKind, IoCause, Result, RouteId};
use crate::geometry::Route;
use crate::network::Network;

/// The longest JSON Lines line read, bytes (a route of about a million waypoints).
pub const MAX_LINE_BYTES: u64 = 64 << 20;

/// JSON Lines input read a chunk at a time, so a batch of millions of routes
/// runs in bounded memory: one route object per line, settings (and a
/// network, whose station pairs come after the lines) from a config.
pub struct LineRoutes {
    pub settings: Settings,
    network: Option<Network>,
    reader: std::io::BufReader<std::fs::File>,
    path: PathBuf,
    line_no: usize,
    index: usize,
    pairs: Option<Vec<(String, String)>>,
    /// 0 while lines remain; then 1 + the next station pair to emit.
    pairs_next: usize,
    buf: Vec<u8>,
}

impl LineRoutes {
    /// Opens `path`; settings and a network come from `config` (a JSON file without routes).
    pub fn open(path: &Path, config: Option<&Path>) -> Result<LineRoutes> {
        let (spec, base_dir) = match config {
            Some(cfg) => read_config(cfg)?,
            None => (InputSpec::default(), PathBuf::from(".")),
        };
        LineRoutes::from_spec(path, spec, &base_dir)
    }

    pub(super) fn from_spec(path: &Path, spec: InputSpec, base_dir: &Path) -> Result<LineRoutes> {
        let io = |cause: IoCause| {
            Error::from(ErrorKind::Io {
                path: path.to_owned(),
                cause,
            })
        };
        let meta = std::fs::metadata(path).map_err(|e| io(e.into()))?;
        if meta.is_dir() {
            return Err(io(IoCause::IsDirectory));
        }
        let settings = spec.settings().resolve(base_dir)?;
        let network = spec.network()?;
        let pairs = match (&network, &spec.station_pairs) {
            (Some(net), Some(p)) => Some(net.pairs(p)?),
            _ => None,
        };
        let file = std::fs::File::open(path).map_err(|e| io(e.into()))?;
        Ok(LineRoutes {
            settings,
            network,
            reader: std::io::BufReader::with_capacity(1 << 20, file),
            path: path.to_owned(),
            line_no: 0,
            index: 0,
            pairs,
            pairs_next: 0,
            buf: Vec::new(),
        })
    }

    /// The next routes (at most `max`), each parsed or with the error that
    /// keeps it from running; empty at the end of the input.
    pub fn next_chunk(
        &mut self,
        max: usize,
    ) -> Result<Vec<std::result::Result<Route, (String, Error)>>> {
        let mut out = Vec::with_capacity(max.min(65_536));
        while out.len() < max && self.pairs_next == 0 {
            let line = next_line(&mut self.reader, &mut self.buf).map_err(|e| {
                Error::from(ErrorKind::ReadLine {
                    path: self.path.clone(),
                    line: self.line_no + 1,
                    cause: e.into(),
                })
            })?;
            let Some(too_long) = line else {
                // the lines are done; the station pairs of the config's network follow
                self.pairs_next = 1;
                break;
            };
            self.line_no += 1;
            let (index, line_no) = (self.index, self.line_no);
            if too_long {
                self.index += 1;
                out.push(line_error(index, |route| ErrorKind::LineTooLong {
                    route,
                    index,
                    line: line_no,
                    max_bytes: MAX_LINE_BYTES,
                }));
                continue;
            }
            let line = match std::str::from_utf8(&self.buf) {
                Ok(text) => text.trim(),
                Err(utf8_error) => {
                    self.index += 1;
                    out.push(line_error(index, |route| ErrorKind::LineNotUtf8 {
                        route,
                        index,
                        line: line_no,
                        utf8_error,
                    }));
                    continue;
                }
            };
            if line.is_empty() {
                continue;
            }
            self.index += 1;
            let route = match serde_json::from_str::<Value>(line) {
                Ok(v) if v.is_object() => parse_route(v, index, self.network.as_ref()),
                Ok(_) => line_error(index, |route| ErrorKind::LineNotObject {
                    route,
                    index,
                    line: line_no,
                }),
                Err(e) => line_error(index, |route| {
                    let (_, column, message) = split_json_error(&e);
                    ErrorKind::InvalidLineJson {
                        route,
                        index,
                        line: line_no,
                        column,
                        message,
                    }
                }),
            };
            out.push(route);
        }
        if let (Some(net), Some(pairs)) = (&self.network, &self.pairs) {
            // the station pairs, a chunk at a time like the lines
            while out.len() < max && self.pairs_next > 0 && self.pairs_next <= pairs.len() {
                let (a, b) = &pairs[self.pairs_next - 1];
                let index = self.index;
                self.index += 1;
                self.pairs_next += 1;
                out.push(pair_route(net, a, b, index));
            }
        }
        Ok(out)
    }

    /// How many routes the input holds: its lines that are not blank, and
    /// the config's station pairs. Reads the file through once more (the
    /// lines are not parsed), for outputs that must know the count up front.
    pub fn count_routes(&self) -> Result<u64> {
        let io = |cause: IoCause| {
            Error::from(ErrorKind::Io {
                path: self.path.clone(),
                cause,
            })
        };
        // a pipe read here would be empty for the run itself
        if !std::fs::metadata(&self.path)
            .map_err(|e| io(e.into()))?
            .is_file()
        {
            return Err(io(IoCause::NotRegularFile));
        }
        let file = std::fs::File::open(&self.path).map_err(|e| io(e.into()))?;
        let mut reader = std::io::BufReader::with_capacity(1 << 20, file);
        let (mut buf, mut count) = (Vec::new(), 0u64);
        while let Some(too_long) = next_line(&mut reader, &mut buf).map_err(|e| io(e.into()))? {
            if too_long || !is_blank(&buf) {
                count += 1;
            }
        }
        Ok(count + self.pairs.as_ref().map_or(0, |p| p.len() as u64))
    }
}

/// Reads the next line into `buf`, at most [`MAX_LINE_BYTES`] of it (the rest
/// of a longer one is skipped): `None` at the end, else whether it was cut.
fn next_line(
    reader: &mut impl std::io::BufRead,
    buf: &mut Vec<u8>,
) -> std::io::Result<Option<bool>> {
    use std::io::{BufRead, Read};
    buf.clear();
    let read = (&mut *reader)
        .take(MAX_LINE_BYTES + 1)
        .read_until(b'\n', buf)?;
    if read == 0 {
        return Ok(None);
    }
    let too_long = buf.len() as u64 > MAX_LINE_BYTES && buf.last() != Some(&b'\n');
    if too_long {
        let mut rest = Vec::new();
        loop {
            rest.clear();
            let n = (&mut *reader).take(1 << 20).read_until(b'\n', &mut rest)?;
            if n == 0 || rest.last() == Some(&b'\n') {
                break;
            }
        }
    }
    Ok(Some(too_long))
}

/// Whether a line holds nothing but white space (text that is not UTF-8 is
/// not blank): the lines `next_chunk` skips.
fn is_blank(line: &[u8]) -> bool {
    std::str::from_utf8(line).is_ok_and(|text| text.trim().is_empty())
}

/// A line that is not a route object: the error of the route "#index".
fn line_error(
    index: usize,
    kind: impl FnOnce(RouteId) -> ErrorKind,
) -> std::result::Result<Route, (String, Error)> {
    let id = format!("#{index}");
    let route = RouteId::route(id.as_str());
    Err((id, kind(route).into()))
}

/// One route object of the input, or the error that keeps it from running
/// with the id to report it under (its own if readable, else its index).
pub(super) fn parse_route(
    value: Value,
    index: usize,
    network: Option<&Network>,
) -> std::result::Result<Route, (String, Error)> {
    let id = value
        .get("id")
        .and_then(Value::as_str)
        .filter(|s| !s.is_empty())
        .map_or_else(|| format!("#{index}"), str::to_owned);
    RouteSpec::from_value(value, index)
        .and_then(|r| r.to_route(index, network))
        .map_err(|e| (id, e))
}

/// The route between two stations along the shortest path, or the error
/// that keeps it from running with its id.
pub(super) fn pair_route(
    net: &Network,
    a: &str,
    b: &str,
    index: usize,
) -> std::result::Result<Route, (String, Error)> {
    net.pair_route(a, b, index)
        .map_err(|e| (format!("{a}->{b}"), e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_that_is_not_a_route_is_that_routes_error() {
        let lines =
            std::env::temp_dir().join(format!("prt-core-jsonl-{}.jsonl", std::process::id()));
        let mut bytes = b"[1]\n{\"id\": \n".to_vec();
        bytes.extend_from_slice(b"\xff\n");
        std::fs::write(&lines, bytes).unwrap();
        let routes = LineRoutes::open(&lines, None)
            .unwrap()
            .next_chunk(10)
            .unwrap();
        assert_eq!(routes.len(), 3);
        let err = |k: usize| routes[k].as_ref().unwrap_err();
        assert_eq!(err(0).0, "#0");
        assert!(matches!(
            err(0).1.kind(),
            ErrorKind::LineNotObject {
                index: 0,
                line: 1,
                ..
            }
        ));
        assert_eq!(
            err(0).1.to_string(),
            "route \"#0\" (#0): line 1: not a JSON object"
        );
        assert!(
            matches!(
                err(1).1.kind(),
                ErrorKind::InvalidLineJson {
                    line: 2,
                    column: 6,
                    ..
                }
            ),
            "{:?}",
            err(1).1
        );
        assert_eq!(
            err(1).1.to_string(),
            "route \"#1\" (#1): line 2: EOF while parsing a value at column 6"
        );
        assert!(matches!(
            err(2).1.kind(),
            ErrorKind::LineNotUtf8 { line: 3, .. }
        ));
        assert!(
            err(2)
                .1
                .to_string()
                .starts_with("route \"#2\" (#2): line 3: not UTF-8 text (")
        );
        std::fs::remove_file(&lines).unwrap();
    }
}

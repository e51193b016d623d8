//! JSON Lines input: one route object per line, read a chunk at a time.
//!
//! A regular file is read on the caller's thread. Anything else (a FIFO, a
//! device) is opened on a helper thread and read by a feeder thread a chunk
//! at a time, so that a blocked open or read is given up when the
//! [`Cancel`] given at the open says so (see [`crate::read`]).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::sync::mpsc;

use serde_json::Value;

use super::spec::{InputSpec, RouteSpec};
use super::{read_config, route_from_text};
use crate::Settings;
use crate::error::{Error, ErrorKind, IoCause, Result, RouteId};
use crate::geometry::Route;
use crate::network::{Network, PairRoutes};
use crate::read::{CANCEL_POLL, Cancel, ReadError};

/// The longest JSON Lines line read, bytes (a route of about a million waypoints).
pub const MAX_LINE_BYTES: u64 = 64 << 20;

/// How far a line longer than [`MAX_LINE_BYTES`] is skipped to its end,
/// bytes: a line running on past this is no JSON Lines (`/dev/zero`), and
/// the read stops there with [`IoCause::EndlessLine`].
pub const MAX_SKIPPED_LINE_BYTES: u64 = 1 << 30;

/// JSON Lines input read a chunk at a time, so a batch of millions of routes
/// runs in bounded memory: one route object per line, settings (and a
/// network, whose station pairs come after the lines) from a config.
pub struct LineRoutes {
    pub settings: Settings,
    network: Option<Network>,
    reader: std::io::BufReader<Source>,
    path: PathBuf,
    /// The directory of the file, which speed-trace paths are relative to.
    dir: PathBuf,
    line_no: usize,
    index: usize,
    /// The config network's station pairs, made after the last line.
    pairs: Option<PairRoutes>,
    /// Whether the lines are read to the end.
    lines_done: bool,
    buf: Vec<u8>,
}

impl LineRoutes {
    /// Opens `path`; settings and a network come from `config` (a JSON file without routes).
    pub fn open(path: &Path, config: Option<&Path>) -> Result<LineRoutes> {
        LineRoutes::open_cancellable(path, config, &Cancel::never())
    }

    /// [`LineRoutes::open`], whose reads (the config's, the loss map's, the
    /// open of `path` and every later read of it in [`LineRoutes::next_chunk`])
    /// are given up as [`ErrorKind::ReadCancelled`] once `cancel` says so
    /// while they block: `path` a FIFO with no writer, or one that writes
    /// nothing.
    pub fn open_cancellable(
        path: &Path,
        config: Option<&Path>,
        cancel: &Cancel,
    ) -> Result<LineRoutes> {
        let (spec, base_dir) = match config {
            Some(cfg) => read_config(cfg, cancel)?,
            None => (InputSpec::default(), PathBuf::from(".")),
        };
        LineRoutes::from_spec(path, spec, &base_dir, cancel)
    }

    pub(super) fn from_spec(
        path: &Path,
        spec: InputSpec,
        base_dir: &Path,
        cancel: &Cancel,
    ) -> Result<LineRoutes> {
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
        let settings = spec.settings().resolve_cancellable(base_dir, cancel)?;
        let network = spec.network()?;
        let pairs = match (&network, &spec.station_pairs) {
            (Some(net), Some(p)) => Some(PairRoutes::new(net.clone(), p.clone(), 0)?),
            _ => None,
        };
        let source = if meta.is_file() {
            Source::File(std::fs::File::open(path).map_err(|e| io(e.into()))?)
        } else {
            // a FIFO's open waits for a writer: on a helper, given up on cancel
            let owned = path.to_owned();
            let file = crate::read::on_helper(cancel, move || {
                std::fs::File::open(&owned).map_err(ReadError::from)
            })
            .map_err(|e| {
                Error::from(e.into_kind(path, |_| IoCause::EndlessLine {
                    max_bytes: MAX_SKIPPED_LINE_BYTES,
                }))
            })?;
            Source::Feed(Feed::start(file, cancel.clone()).map_err(|e| io(e.into()))?)
        };
        Ok(LineRoutes {
            settings,
            network,
            reader: std::io::BufReader::with_capacity(1 << 20, source),
            path: path.to_owned(),
            dir: path
                .parent()
                .map_or_else(|| PathBuf::from("."), Path::to_path_buf),
            line_no: 0,
            index: 0,
            pairs,
            lines_done: false,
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
        while out.len() < max && !self.lines_done {
            let line = next_line(&mut self.reader, &mut self.buf).map_err(|e| {
                Error::from(match e {
                    LineFault::Cancelled => ErrorKind::ReadCancelled {
                        path: self.path.clone(),
                    },
                    e => ErrorKind::ReadLine {
                        path: self.path.clone(),
                        line: self.line_no + 1,
                        cause: e.cause(),
                    },
                })
            })?;
            let Some(too_long) = line else {
                // the lines are done; the station pairs of the config's network follow
                self.lines_done = true;
                if let Some(pairs) = &mut self.pairs {
                    pairs.set_first_index(self.index);
                }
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
            // as a `routes` entry is: one that cannot be read, or gives a
            // key twice, fails alone, under its id where that can be read
            out.push(route_from_text(
                line,
                index,
                Some(line_no),
                self.network.as_ref(),
                &self.dir,
            ));
        }
        if let Some(pairs) = &mut self.pairs
            && self.lines_done
            && out.len() < max
        {
            // the station pairs, a chunk at a time like the lines
            let chunk = pairs.next_chunk(max - out.len(), &|| false);
            self.index += chunk.len();
            out.extend(chunk);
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
        while let Some(too_long) = next_line(&mut reader, &mut buf).map_err(|e| io(e.cause()))? {
            if too_long || !is_blank(&buf) {
                count += 1;
            }
        }
        Ok(count + self.pairs.as_ref().map_or(0, |p| p.len() as u64))
    }
}

/// Why the next line could not be had.
#[derive(Debug)]
enum LineFault {
    Io(std::io::Error),
    /// Past [`MAX_SKIPPED_LINE_BYTES`] with no line end.
    Endless,
    /// The [`Cancel`] said so while a read was blocked.
    Cancelled,
}

impl LineFault {
    fn cause(self) -> IoCause {
        match self {
            LineFault::Io(e) => e.into(),
            LineFault::Endless => IoCause::EndlessLine {
                max_bytes: MAX_SKIPPED_LINE_BYTES,
            },
            LineFault::Cancelled => IoCause::Os {
                kind: std::io::ErrorKind::Interrupted,
                code: None,
            },
        }
    }
}

impl From<std::io::Error> for LineFault {
    fn from(e: std::io::Error) -> LineFault {
        if e.get_ref()
            .is_some_and(|inner| inner.is::<ReadWasCancelled>())
        {
            LineFault::Cancelled
        } else {
            LineFault::Io(e)
        }
    }
}

/// Reads the next line into `buf`, at most [`MAX_LINE_BYTES`] of it (the rest
/// of a longer one is skipped, up to [`MAX_SKIPPED_LINE_BYTES`]): `None` at
/// the end, else whether it was cut.
fn next_line(
    reader: &mut impl std::io::BufRead,
    buf: &mut Vec<u8>,
) -> std::result::Result<Option<bool>, LineFault> {
    use std::io::BufRead;
    buf.clear();
    let read = (&mut *reader)
        .take(MAX_LINE_BYTES + 1)
        .read_until(b'\n', buf)?;
    if read == 0 {
        return Ok(None);
    }
    let too_long = buf.len() as u64 > MAX_LINE_BYTES && buf.last() != Some(&b'\n');
    if too_long {
        let (mut rest, mut skipped) = (Vec::new(), buf.len() as u64);
        loop {
            rest.clear();
            let n = (&mut *reader).take(1 << 20).read_until(b'\n', &mut rest)?;
            skipped += n as u64;
            if n == 0 || rest.last() == Some(&b'\n') {
                break;
            }
            if skipped > MAX_SKIPPED_LINE_BYTES {
                return Err(LineFault::Endless);
            }
        }
    }
    Ok(Some(too_long))
}

/// What a JSON Lines file is read from.
enum Source {
    /// A regular file, read where it is asked for.
    File(std::fs::File),
    /// Anything else, read by a feeder thread.
    Feed(Feed),
}

impl Read for Source {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        match self {
            Source::File(f) => f.read(buf),
            Source::Feed(f) => f.read(buf),
        }
    }
}

/// A FIFO or a device read by a feeder thread, a chunk at a time (at most
/// two chunks ahead), each wait for the next chunk given up when `cancel`
/// says so. The feeder ends at the end of the file, at an error, or at its
/// next chunk once this is dropped.
struct Feed {
    chunks: mpsc::Receiver<std::io::Result<Vec<u8>>>,
    chunk: Vec<u8>,
    at: usize,
    cancel: Cancel,
    done: bool,
}

/// The error a [`Feed`]'s read gives when it is cancelled.
#[derive(Debug)]
struct ReadWasCancelled;

impl std::fmt::Display for ReadWasCancelled {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the read was cancelled")
    }
}

impl std::error::Error for ReadWasCancelled {}

impl Feed {
    fn start(mut file: std::fs::File, cancel: Cancel) -> std::io::Result<Feed> {
        let (tx, chunks) = mpsc::sync_channel(2);
        std::thread::Builder::new()
            .name("prt-core-feed".to_owned())
            .spawn(move || {
                let mut buf = vec![0u8; 256 << 10];
                loop {
                    let sent = match file.read(&mut buf) {
                        Ok(0) => break,
                        Ok(n) => tx.send(Ok(buf[..n].to_vec())),
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                        Err(e) => {
                            let _ = tx.send(Err(e));
                            break;
                        }
                    };
                    if sent.is_err() {
                        break; // the reader is gone
                    }
                }
            })?;
        Ok(Feed {
            chunks,
            chunk: Vec::new(),
            at: 0,
            cancel,
            done: false,
        })
    }
}

impl Read for Feed {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        while self.at == self.chunk.len() {
            if self.done {
                return Ok(0);
            }
            match self.chunks.recv_timeout(CANCEL_POLL) {
                Ok(Ok(chunk)) => {
                    self.chunk = chunk;
                    self.at = 0;
                }
                Ok(Err(e)) => {
                    self.done = true;
                    return Err(e);
                }
                Err(mpsc::RecvTimeoutError::Timeout) => {
                    if self.cancel.is_cancelled() {
                        return Err(std::io::Error::other(ReadWasCancelled));
                    }
                }
                // the feeder is done: the end of the file
                Err(mpsc::RecvTimeoutError::Disconnected) => self.done = true,
            }
        }
        let n = buf.len().min(self.chunk.len() - self.at);
        buf[..n].copy_from_slice(&self.chunk[self.at..self.at + n]);
        self.at += n;
        Ok(n)
    }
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
    dir: &Path,
) -> std::result::Result<Route, (String, Error)> {
    let id = value
        .get("id")
        .and_then(Value::as_str)
        .filter(|s| !s.is_empty())
        .map_or_else(|| format!("#{index}"), str::to_owned);
    RouteSpec::from_value(value, index)
        .and_then(|r| r.to_route(index, network, dir))
        .map_err(|e| (id, e))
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

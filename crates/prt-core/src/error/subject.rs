//! What an error is about, and why a file could not be read.

use std::fmt;

/// Which of the two loss-map axes a lookup left.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    Speed,
    Curvature,
}

impl Axis {
    /// The name of the quantity on this axis, as a vehicle state has it.
    pub fn field(self) -> &'static str {
        match self {
            Axis::Speed => "speed_mps",
            Axis::Curvature => "curvature_per_m",
        }
    }
}

/// What an error is about, displayed as `route "r17"` or `link "L3"`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RouteId {
    /// "route" or "link".
    pub kind: &'static str,
    pub id: String,
}

impl RouteId {
    pub fn route(id: impl Into<String>) -> RouteId {
        RouteId {
            kind: "route",
            id: id.into(),
        }
    }

    pub fn link(id: impl Into<String>) -> RouteId {
        RouteId {
            kind: "link",
            id: id.into(),
        }
    }
}

impl fmt::Display for RouteId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {:?}", self.kind, self.id)
    }
}

impl From<&str> for RouteId {
    fn from(s: &str) -> Self {
        RouteId::route(s)
    }
}

impl From<String> for RouteId {
    fn from(s: String) -> Self {
        RouteId::route(s)
    }
}

/// Which end of a network link: its from-node or its to-node.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkEnd {
    From,
    To,
}

impl LinkEnd {
    /// The link's key that names this end's node: `"from"` or `"to"`.
    pub fn key(self) -> &'static str {
        match self {
            LinkEnd::From => "from",
            LinkEnd::To => "to",
        }
    }
}

impl fmt::Display for LinkEnd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}-node", self.key())
    }
}

/// What a network id names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IdKind {
    Node,
    Link,
    Station,
}

impl fmt::Display for IdKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            IdKind::Node => "node",
            IdKind::Link => "link",
            IdKind::Station => "station",
        })
    }
}

/// Where a grade too steep was given: an element, or the span between two
/// waypoints (`from` and `from + 1`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GradeAt {
    Element { index: usize, kind: &'static str },
    Waypoints { from: usize },
}

impl fmt::Display for GradeAt {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            GradeAt::Element { index, kind } => write!(f, "element {index} ({kind})"),
            GradeAt::Waypoints { from } => write!(f, "waypoints {from} to {}", from + 1),
        }
    }
}

/// Why a file could not be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum IoCause {
    /// The operating system's error, with its code where it gave one (its
    /// text is the system's message for that code).
    Os {
        kind: std::io::ErrorKind,
        code: Option<i32>,
    },
    /// Text that is not UTF-8.
    NotUtf8,
    /// The path names a directory.
    IsDirectory,
    /// A pipe or a device: JSON Lines whose routes must be counted before
    /// the run are read twice, which only a regular file allows.
    NotRegularFile,
    /// A JSON (not JSON Lines) input above [`crate::input::MAX_JSON_BYTES`].
    JsonTooLarge { bytes: u64, max_bytes: u64 },
    /// A JSON input that is not a regular file (a FIFO, a device) and gave
    /// more than [`crate::input::MAX_JSON_BYTES`]: it was read that far.
    JsonStreamTooLarge { max_bytes: u64 },
    /// A loss map above [`crate::loss_map::MAX_LOSS_MAP_BYTES`]: its size if
    /// it is a regular file, else read that far.
    LossMapTooLarge { bytes: Option<u64>, max_bytes: u64 },
    /// A speed trace's CSV above [`crate::input::MAX_TRACE_BYTES`]: its size
    /// if it is a regular file, else read that far.
    TraceTooLarge { bytes: Option<u64>, max_bytes: u64 },
    /// A JSON Lines line that ran on past `max_bytes` with no line end: the
    /// file is not JSON Lines (`/dev/zero`), and is not read further.
    EndlessLine { max_bytes: u64 },
}

impl From<std::io::Error> for IoCause {
    fn from(e: std::io::Error) -> IoCause {
        match (e.kind(), e.raw_os_error()) {
            // the crate reads files as text with `read_to_string`, whose one
            // error of its own is `InvalidData` for text that is not UTF-8
            (std::io::ErrorKind::InvalidData, None) => IoCause::NotUtf8,
            (kind, code) => IoCause::Os { kind, code },
        }
    }
}

impl fmt::Display for IoCause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            IoCause::Os {
                code: Some(code), ..
            } => write!(f, "{}", std::io::Error::from_raw_os_error(code)),
            IoCause::Os { kind, code: None } => write!(f, "{kind}"),
            IoCause::NotUtf8 => f.write_str("stream did not contain valid UTF-8"),
            IoCause::IsDirectory => f.write_str("is a directory, not a file"),
            IoCause::NotRegularFile => {
                f.write_str("is not a regular file, and its routes must be counted before the run")
            }
            IoCause::JsonTooLarge { bytes, max_bytes } => write!(
                f,
                "is {} MB; a JSON input is read whole, so above {} MB give JSON Lines \
                 (.jsonl, one route per line), which is streamed",
                bytes / 1_000_000,
                max_bytes / 1_000_000
            ),
            IoCause::JsonStreamTooLarge { max_bytes } => write!(
                f,
                "gave more than {} MB (it is not a regular file, so it was read that far); \
                 a JSON input is read whole, so above {} MB give JSON Lines \
                 (.jsonl, one route per line), which is streamed",
                max_bytes / 1_000_000,
                max_bytes / 1_000_000
            ),
            IoCause::LossMapTooLarge {
                bytes: Some(bytes),
                max_bytes,
            } => write!(
                f,
                "is {bytes} bytes, more than the {} MiB a loss map may have (one is a few KB)",
                max_bytes >> 20
            ),
            IoCause::LossMapTooLarge {
                bytes: None,
                max_bytes,
            } => write!(
                f,
                "gave more than the {} MiB a loss map may have (one is a few KB; \
                 it is not a regular file, so it was read that far)",
                max_bytes >> 20
            ),
            IoCause::TraceTooLarge { bytes, max_bytes } => {
                match bytes {
                    Some(bytes) => write!(f, "is {bytes} bytes"),
                    None => f.write_str("is not a regular file and gave"),
                }?;
                write!(
                    f,
                    " more than the {} MiB a speed trace may have",
                    max_bytes >> 20
                )
            }
            IoCause::EndlessLine { max_bytes } => write!(
                f,
                "a line runs on past {} MiB without a line end: this is not JSON Lines",
                max_bytes >> 20
            ),
        }
    }
}

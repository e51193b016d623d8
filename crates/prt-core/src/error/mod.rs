//! The one error type of the crate.
//!
//! Every kind carries what a user needs to find and fix the input: the
//! route id, the index of the waypoint or element, the field and the value.
//! The `Display` text is the message the CLI and the Python bindings show;
//! the accessors of [`Error`] give the same data to programs.
//!
//! - `kind`: [`ErrorKind`], every kind with its message;
//! - `subject`: what an error is about ([`RouteId`], [`Axis`], [`LinkEnd`],
//!   [`IdKind`]) and why a file could not be read ([`IoCause`]);
//! - `named`: the accessors (`route_id`, `field`, `value`, `s_m`, ...).

use std::fmt;

mod kind;
mod named;
mod subject;

pub use kind::ErrorKind;
pub(crate) use kind::Num;
pub use subject::{Axis, GradeAt, IdKind, IoCause, LinkEnd, RouteId};

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Everything that can go wrong in prt-core: a [`ErrorKind`] behind one
/// pointer, so that a `Result` stays two words wide on the hot paths and in
/// the batch's `(id, Error)` values.
#[derive(Clone, PartialEq)]
pub struct Error(Box<ErrorKind>);

impl Error {
    /// What went wrong, with its data.
    pub fn kind(&self) -> &ErrorKind {
        &self.0
    }

    /// The kind by value, to take its data apart.
    pub fn into_kind(self) -> ErrorKind {
        *self.0
    }
}

impl From<ErrorKind> for Error {
    fn from(kind: ErrorKind) -> Error {
        Error(Box::new(kind))
    }
}

impl fmt::Debug for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl std::error::Error for Error {}

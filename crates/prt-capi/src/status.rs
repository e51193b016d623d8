//! The status every fallible function returns, the thread's last error,
//! the panic boundary every entry runs in, and the checks of what a caller
//! hands over (null pointers, (pointer, length) arrays, C strings).

use std::cell::RefCell;
use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

use prt_core::{Error, ErrorKind};

/// What a call did: `PRT_STATUS_OK`, or why not (the message:
/// `prt_last_error_message`). Grouped by what the caller can do about it.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum prt_status {
    PRT_STATUS_OK = 0,
    // the call itself is wrong
    /// A pointer that must not be NULL was.
    PRT_STATUS_NULL_PARAMETER = 1,
    /// A string is not UTF-8.
    PRT_STATUS_INVALID_UTF8 = 2,
    /// An array has the wrong length: an input one value per pod or one
    /// for all, an output one place per pod.
    PRT_STATUS_BAD_LENGTH = 3,
    /// No column has this number (see `prt_column`).
    PRT_STATUS_UNKNOWN_COLUMN = 4,
    /// No pod has this index.
    PRT_STATUS_UNKNOWN_POD = 5,
    // the input
    /// The input (JSON text or file) could not be read, or its settings are wrong.
    PRT_STATUS_INVALID_INPUT = 10,
    /// The input has no route of this id.
    PRT_STATUS_UNKNOWN_ROUTE = 11,
    /// The route could not be read or sampled (its own error).
    PRT_STATUS_INVALID_ROUTE = 12,
    // a step
    /// A pod's step cannot be applied (a position back or past the end, a
    /// negative or non-finite speed or dt, a speed or curvature outside the
    /// loss map): no pod was moved. `prt_last_error_pod` gives the pod.
    PRT_STATUS_BAD_STEP = 20,
    /// A panic inside the library, caught at the boundary (a bug: please report it).
    PRT_STATUS_PANIC = 255,
}

/// A failed call: its status, message and pod.
#[derive(Debug)]
pub(crate) struct Failure {
    pub status: prt_status,
    pub message: String,
    pub pod: Option<usize>,
}

impl Failure {
    pub fn new(status: prt_status, message: impl Into<String>) -> Failure {
        Failure {
            status,
            message: message.into(),
            pod: None,
        }
    }

    /// A core error; `otherwise` the status of kinds that are not a step's,
    /// a route's lookup, an array's length or a pod's index.
    pub fn of(error: Error, otherwise: prt_status) -> Failure {
        use prt_status::*;
        let (status, pod) = match error.kind() {
            ErrorKind::PodStep { pod, .. } => (PRT_STATUS_BAD_STEP, Some(*pod)),
            ErrorKind::UnknownFleetRoute { .. } => (PRT_STATUS_UNKNOWN_ROUTE, None),
            ErrorKind::FleetColumnLength { .. } => (PRT_STATUS_BAD_LENGTH, None),
            ErrorKind::UnknownPod { .. } => (PRT_STATUS_UNKNOWN_POD, None),
            _ => (otherwise, None),
        };
        Failure {
            status,
            message: error.to_string(),
            pod,
        }
    }
}

struct LastError {
    message: CString,
    pod: Option<usize>,
}

thread_local! {
    static LAST_ERROR: RefCell<LastError> = RefCell::new(LastError {
        message: CString::default(),
        pod: None,
    });
}

fn set_last(message: &str, pod: Option<usize>) {
    // a message with a NUL in it (from a route id) is cut there
    let cut = message.split('\0').next().unwrap_or_default();
    let message = CString::new(cut).unwrap_or_default();
    LAST_ERROR.with(|last| *last.borrow_mut() = LastError { message, pod });
}

/// The last error's message on this thread, for `prt_last_error_message`.
pub(crate) fn last_message() -> *const c_char {
    LAST_ERROR.with(|last| last.borrow().message.as_ptr())
}

pub(crate) fn last_pod() -> Option<usize> {
    LAST_ERROR.with(|last| last.borrow().pod)
}

/// Runs an entry's body: its status, the thread's last error set (or
/// cleared on success), and a panic caught as `PRT_STATUS_PANIC`.
pub(crate) fn boundary(body: impl FnOnce() -> Result<(), Failure>) -> prt_status {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => {
            set_last("", None);
            prt_status::PRT_STATUS_OK
        }
        Ok(Err(failure)) => {
            set_last(&failure.message, failure.pod);
            failure.status
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_default();
            set_last(&format!("a panic inside prt-energy: {what}"), None);
            prt_status::PRT_STATUS_PANIC
        }
    }
}

/// [`boundary`] for an entry that returns a value, `fallback` on a panic;
/// the last error is left as it was.
pub(crate) fn boundary_or<T>(fallback: T, body: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(body)).unwrap_or(fallback)
}

fn null(name: &str) -> Failure {
    Failure::new(
        prt_status::PRT_STATUS_NULL_PARAMETER,
        format!("{name} is NULL"),
    )
}

/// `*p`, or the failure naming `name` when it is NULL.
///
/// # Safety
/// `p` is NULL or points to a valid `T` that nothing else uses for `'a`.
pub(crate) unsafe fn try_mut<'a, T>(p: *mut T, name: &str) -> Result<&'a mut T, Failure> {
    // SAFETY: the caller's promise
    unsafe { p.as_mut() }.ok_or_else(|| null(name))
}

/// `*p`, or the failure naming `name` when it is NULL.
///
/// # Safety
/// `p` is NULL or points to a valid `T` for `'a`.
pub(crate) unsafe fn try_ref<'a, T>(p: *const T, name: &str) -> Result<&'a T, Failure> {
    // SAFETY: the caller's promise
    unsafe { p.as_ref() }.ok_or_else(|| null(name))
}

/// The caller's array of `len` values (NULL allowed when `len` is 0).
///
/// # Safety
/// `p` points to `len` readable `f64`s, or `len` is 0.
pub(crate) unsafe fn array<'a>(
    p: *const f64,
    len: usize,
    name: &str,
) -> Result<&'a [f64], Failure> {
    if len == 0 {
        return Ok(&[]);
    }
    if p.is_null() {
        return Err(null(name));
    }
    // SAFETY: the caller's promise, and p is not NULL
    Ok(unsafe { std::slice::from_raw_parts(p, len) })
}

/// The caller's array of `len` places to write (NULL allowed when `len` is 0).
///
/// # Safety
/// `p` points to `len` writable `f64`s that nothing else uses, or `len` is 0.
pub(crate) unsafe fn array_mut<'a>(
    p: *mut f64,
    len: usize,
    name: &str,
) -> Result<&'a mut [f64], Failure> {
    if len == 0 {
        return Ok(&mut []);
    }
    if p.is_null() {
        return Err(null(name));
    }
    // SAFETY: the caller's promise, and p is not NULL
    Ok(unsafe { std::slice::from_raw_parts_mut(p, len) })
}

/// A NUL-terminated UTF-8 string of the caller's.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string.
pub(crate) unsafe fn text<'a>(p: *const c_char, name: &str) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(null(name));
    }
    // SAFETY: the caller's promise, and p is not NULL
    unsafe { CStr::from_ptr(p) }.to_str().map_err(|e| {
        Failure::new(
            prt_status::PRT_STATUS_INVALID_UTF8,
            format!("{name} is not UTF-8: {e}"),
        )
    })
}

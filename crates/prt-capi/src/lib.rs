//! # prt-capi
//!
//! The C ABI of [`prt_core::fleet::Fleet`]: pods that a traffic simulator
//! steps, with the traction power of every step. The header is
//! `include/prt_energy.h` (cbindgen, checked current by `tests/header.rs`);
//! `examples/step_fleet.c` shows a whole run.
//!
//! - A fleet is an opaque `prt_fleet *`, made by `prt_fleet_from_json` or
//!   `prt_fleet_from_path` (the eval input format: settings and routes) and
//!   freed by `prt_fleet_free`.
//! - Pods are put on routes by id (`prt_fleet_add`) and numbered from 0.
//! - Steps take caller-owned arrays as (pointer, length) pairs: one value
//!   per pod, or one value for all (length 1). `prt_fleet_advance` (the
//!   simulator moved the pods), `prt_fleet_step` (the library moves them).
//! - Results are read into caller arrays of one place per pod
//!   (`prt_fleet_read` with a `prt_column`).
//! - Every fallible function returns a `prt_status`; the message of the
//!   last call on the thread is `prt_last_error_message`. A step that fails
//!   moves no pod. No panic crosses the boundary: every entry catches them
//!   (`PRT_STATUS_PANIC`).
//!
//! Everything is SI: m, s, m/s, m/s², W, J.

#![allow(non_camel_case_types)]
#![deny(clippy::unwrap_used, clippy::expect_used)]

mod status;

use std::ffi::c_char;
use std::path::Path;

use prt_core::fleet::{Column, Fleet};
use prt_core::input::Input;

pub use status::prt_status;
use status::{Failure, array, array_mut, boundary, boundary_or, text, try_mut, try_ref};

/// A fleet of pods (opaque): made by `prt_fleet_from_json` or
/// `prt_fleet_from_path`, freed by `prt_fleet_free`. One thread at a time.
pub struct prt_fleet(Fleet);

/// A per-pod quantity to read with `prt_fleet_read` (pass its value).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum prt_column {
    /// Arc length along the route, m.
    PRT_COLUMN_S_M = 0,
    PRT_COLUMN_SPEED_MPS = 1,
    /// Time stepped, s.
    PRT_COLUMN_TIME_S = 2,
    /// Distance travelled, m.
    PRT_COLUMN_DISTANCE_M = 3,
    /// ∫ P_T dt, J.
    PRT_COLUMN_ENERGY_NET_J = 4,
    /// ∫ max(P_T, 0) dt, J.
    PRT_COLUMN_ENERGY_MOTORING_J = 5,
    /// ∫ min(P_T, 0) dt, J (not positive).
    PRT_COLUMN_ENERGY_BRAKING_J = 6,
    PRT_COLUMN_ENERGY_KINETIC_J = 7,
    PRT_COLUMN_ENERGY_AERO_J = 8,
    PRT_COLUMN_ENERGY_LOSS_J = 9,
    PRT_COLUMN_ENERGY_GRADE_J = 10,
    /// The last step's mean powers, W.
    PRT_COLUMN_POWER_KINETIC_W = 11,
    PRT_COLUMN_POWER_AERO_W = 12,
    PRT_COLUMN_POWER_LOSS_W = 13,
    PRT_COLUMN_POWER_GRADE_W = 14,
    PRT_COLUMN_POWER_TRACTION_W = 15,
}

/// The core's column of a `prt_column` value (the same order).
fn column_of(value: u32) -> Result<Column, Failure> {
    Column::ALL.get(value as usize).copied().ok_or_else(|| {
        Failure::new(
            prt_status::PRT_STATUS_UNKNOWN_COLUMN,
            format!("column {value} is not a prt_column"),
        )
    })
}

fn give(fleet: Fleet, out: *mut *mut prt_fleet) -> Result<(), Failure> {
    // SAFETY: the entry's caller promised `out` is NULL or writable
    let out = unsafe { try_mut(out, "fleet_out") }?;
    *out = Box::into_raw(Box::new(prt_fleet(fleet)));
    Ok(())
}

thread_local! {
    /// A rayon pool of one: the thread itself (None where it cannot be:
    /// the thread is already a worker of a pool).
    static OWN_POOL: Option<rayon::ThreadPool> = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .use_current_thread()
        .build()
        .ok();
}

/// A fleet from the input `read` gives, read on the caller's thread: the
/// input's routes parse on the current rayon pool, and here that is a pool
/// of the caller's thread alone, so no threads are started that outlive
/// the call.
fn fleet_of(read: impl FnOnce() -> prt_core::Result<Input> + Send) -> Result<Fleet, Failure> {
    let invalid = prt_status::PRT_STATUS_INVALID_INPUT;
    let input = OWN_POOL
        .with(|pool| match pool {
            Some(pool) => pool.install(read),
            None => read(),
        })
        .map_err(|e| Failure::of(e, invalid))?;
    Fleet::from_input(input).map_err(|e| Failure::of(e, invalid))
}

/// Makes a fleet, with no pods, from the eval input format given as JSON
/// text (settings and routes; a loss-map path in it is relative to the
/// current directory) into `*fleet_out`.
///
/// # Safety
/// `json` is a NUL-terminated string; `fleet_out` points to a writable
/// `prt_fleet *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_fleet_from_json(
    json: *const c_char,
    fleet_out: *mut *mut prt_fleet,
) -> prt_status {
    boundary(|| {
        // SAFETY: the caller's promise
        let json = unsafe { text(json, "json") }?;
        give(
            fleet_of(|| Input::from_json_str(json, "json", Path::new(".")))?,
            fleet_out,
        )
    })
}

/// Makes a fleet, with no pods, from an input file (JSON, or JSON Lines
/// when its name ends in .jsonl) into `*fleet_out`.
///
/// # Safety
/// `path` is a NUL-terminated string; `fleet_out` points to a writable
/// `prt_fleet *`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_fleet_from_path(
    path: *const c_char,
    fleet_out: *mut *mut prt_fleet,
) -> prt_status {
    boundary(|| {
        // SAFETY: the caller's promise
        let path = unsafe { text(path, "path") }?;
        give(fleet_of(|| Input::from_path(path, None))?, fleet_out)
    })
}

/// Frees a fleet made by `prt_fleet_from_json` or `prt_fleet_from_path`
/// (NULL is ignored).
///
/// # Safety
/// `fleet` is NULL or a fleet of this library not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_fleet_free(fleet: *mut prt_fleet) {
    boundary_or((), || {
        if !fleet.is_null() {
            // SAFETY: made by Box::into_raw in `give`, and not yet freed
            drop(unsafe { Box::from_raw(fleet) });
        }
    })
}

/// Puts a pod at the start of route `route_id`, at rest; its index into
/// `*pod_out`. The route is sampled on its first pod.
///
/// # Safety
/// `fleet` is a fleet of this library; `route_id` a NUL-terminated string;
/// `pod_out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_fleet_add(
    fleet: *mut prt_fleet,
    route_id: *const c_char,
    pod_out: *mut usize,
) -> prt_status {
    // SAFETY: the caller's promise
    unsafe { prt_fleet_add_at(fleet, route_id, 0.0, 0.0, pod_out) }
}

/// Puts a pod on route `route_id` at `s_m` going `speed_mps`; its index
/// into `*pod_out` (when not NULL).
///
/// # Safety
/// `fleet` is a fleet of this library; `route_id` a NUL-terminated string;
/// `pod_out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_fleet_add_at(
    fleet: *mut prt_fleet,
    route_id: *const c_char,
    s_m: f64,
    speed_mps: f64,
    pod_out: *mut usize,
) -> prt_status {
    boundary(|| {
        // SAFETY: the caller's promise
        let fleet = unsafe { try_mut(fleet, "fleet") }?;
        // SAFETY: the caller's promise
        let route_id = unsafe { text(route_id, "route_id") }?;
        let pod = fleet
            .0
            .add_at(route_id, s_m, speed_mps)
            .map_err(|e| Failure::of(e, prt_status::PRT_STATUS_INVALID_ROUTE))?;
        // SAFETY: the caller's promise
        if let Some(out) = unsafe { pod_out.as_mut() } {
            *out = pod;
        }
        Ok(())
    })
}

/// The number of pods (0 for NULL).
///
/// # Safety
/// `fleet` is NULL or a fleet of this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_fleet_len(fleet: *const prt_fleet) -> usize {
    // SAFETY: the caller's promise
    boundary_or(0, || unsafe { fleet.as_ref() }.map_or(0, |f| f.0.len()))
}

/// How many advances and steps the fleet has applied (0 for NULL).
///
/// # Safety
/// `fleet` is NULL or a fleet of this library.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_fleet_steps(fleet: *const prt_fleet) -> u64 {
    // SAFETY: the caller's promise
    boundary_or(0, || unsafe { fleet.as_ref() }.map_or(0, |f| f.0.steps()))
}

/// The simulator moved every pod: over `dt_s` it went to `s_m` and now
/// goes at `speed_mps`. Each array has one value per pod, or one for all
/// (length 1). A position may go back, or past the end, by 1e-6 m and is
/// then held to the pod's place or the end. On an error no pod moves.
///
/// # Safety
/// `fleet` is a fleet of this library; each array points to its length of
/// doubles (or its length is 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_fleet_advance(
    fleet: *mut prt_fleet,
    dt_s: *const f64,
    dt_s_len: usize,
    s_m: *const f64,
    s_m_len: usize,
    speed_mps: *const f64,
    speed_mps_len: usize,
) -> prt_status {
    boundary(|| {
        // SAFETY (all four): the caller's promise
        let fleet = unsafe { try_mut(fleet, "fleet") }?;
        let dt_s = unsafe { array(dt_s, dt_s_len, "dt_s") }?;
        let s_m = unsafe { array(s_m, s_m_len, "s_m") }?;
        let speed_mps = unsafe { array(speed_mps, speed_mps_len, "speed_mps") }?;
        fleet
            .0
            .advance(dt_s, s_m, speed_mps)
            .map_err(|e| Failure::of(e, prt_status::PRT_STATUS_BAD_STEP))
    })
}

/// The library moves every pod: `accel_mps2` for `dt_s` (each one value
/// per pod, or one for all), under constant acceleration until it comes to
/// rest (it does not reverse) or reaches the route's end, where it is
/// stopped. On an error no pod moves.
///
/// # Safety
/// `fleet` is a fleet of this library; each array points to its length of
/// doubles (or its length is 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_fleet_step(
    fleet: *mut prt_fleet,
    dt_s: *const f64,
    dt_s_len: usize,
    accel_mps2: *const f64,
    accel_mps2_len: usize,
) -> prt_status {
    boundary(|| {
        // SAFETY (all three): the caller's promise
        let fleet = unsafe { try_mut(fleet, "fleet") }?;
        let dt_s = unsafe { array(dt_s, dt_s_len, "dt_s") }?;
        let accel = unsafe { array(accel_mps2, accel_mps2_len, "accel_mps2") }?;
        fleet
            .0
            .step(dt_s, accel)
            .map_err(|e| Failure::of(e, prt_status::PRT_STATUS_BAD_STEP))
    })
}

/// Reads one value a pod into `out` (`out_len` must be the number of
/// pods): `column` is a `prt_column`.
///
/// # Safety
/// `fleet` is a fleet of this library; `out` points to `out_len` writable
/// doubles (or `out_len` is 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_fleet_read(
    fleet: *const prt_fleet,
    column: u32,
    out: *mut f64,
    out_len: usize,
) -> prt_status {
    boundary(|| {
        // SAFETY (both): the caller's promise
        let fleet = unsafe { try_ref(fleet, "fleet") }?;
        let out = unsafe { array_mut(out, out_len, "out") }?;
        fleet
            .0
            .column(column_of(column)?, out)
            .map_err(|e| Failure::of(e, prt_status::PRT_STATUS_BAD_LENGTH))
    })
}

/// The length of each pod's route, m, into `out` (one place per pod).
///
/// # Safety
/// `fleet` is a fleet of this library; `out` points to `out_len` writable
/// doubles (or `out_len` is 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_fleet_route_lengths(
    fleet: *const prt_fleet,
    out: *mut f64,
    out_len: usize,
) -> prt_status {
    boundary(|| {
        // SAFETY (both): the caller's promise
        let fleet = unsafe { try_ref(fleet, "fleet") }?;
        let out = unsafe { array_mut(out, out_len, "out") }?;
        let fleet = &fleet.0;
        if out.len() != fleet.len() {
            return Err(Failure::new(
                prt_status::PRT_STATUS_BAD_LENGTH,
                format!(
                    "fleet: out has {} values for {} pod(s)",
                    out.len(),
                    fleet.len()
                ),
            ));
        }
        for (pod, o) in out.iter_mut().enumerate() {
            *o = fleet
                .length_m(pod)
                .map_err(|e| Failure::of(e, prt_status::PRT_STATUS_UNKNOWN_POD))?;
        }
        Ok(())
    })
}

/// A query of the pods' routes at positions (one per pod, or one for all)
/// into `out`, one place per pod: the arrays checked, the core's error a
/// bad-step status.
///
/// # Safety
/// As the entries that call it: `fleet` is a fleet of this library; the
/// arrays point to their lengths of doubles (or their lengths are 0).
unsafe fn position_query(
    fleet: *const prt_fleet,
    s_m: *const f64,
    s_m_len: usize,
    out: *mut f64,
    out_len: usize,
    query: fn(&Fleet, &[f64], &mut [f64]) -> prt_core::Result<()>,
) -> prt_status {
    boundary(|| {
        // SAFETY (all three): the caller's promise
        let fleet = unsafe { try_ref(fleet, "fleet") }?;
        let s_m = unsafe { array(s_m, s_m_len, "s_m") }?;
        let out = unsafe { array_mut(out, out_len, "out") }?;
        query(&fleet.0, s_m, out).map_err(|e| Failure::of(e, prt_status::PRT_STATUS_BAD_STEP))
    })
}

/// The speed limit of each pod's route at `s_m` (one per pod, or one for
/// all; clamped to the route), m/s, into `out` (one place per pod): the
/// top speed, the route's and links' zones, and the lateral limit.
///
/// # Safety
/// `fleet` is a fleet of this library; the arrays point to their lengths
/// of doubles (or their lengths are 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_fleet_speed_limits(
    fleet: *const prt_fleet,
    s_m: *const f64,
    s_m_len: usize,
    out: *mut f64,
    out_len: usize,
) -> prt_status {
    // SAFETY: the caller's promise, passed on
    unsafe { position_query(fleet, s_m, s_m_len, out, out_len, Fleet::speed_limits_mps) }
}

/// The minimum-time profile's speed on each pod's route at `s_m` (one per
/// pod, or one for all; clamped to the route), m/s, into `out` (one place
/// per pod): a reference a controller may follow.
///
/// # Safety
/// `fleet` is a fleet of this library; the arrays point to their lengths
/// of doubles (or their lengths are 0).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_fleet_minimum_time_speeds(
    fleet: *const prt_fleet,
    s_m: *const f64,
    s_m_len: usize,
    out: *mut f64,
    out_len: usize,
) -> prt_status {
    // SAFETY: the caller's promise, passed on
    unsafe {
        position_query(
            fleet,
            s_m,
            s_m_len,
            out,
            out_len,
            Fleet::minimum_time_speeds_mps,
        )
    }
}

/// The message of the last call on this thread that returned a status:
/// empty if it succeeded. Valid until the next such call on this thread;
/// never NULL.
#[unsafe(no_mangle)]
pub extern "C" fn prt_last_error_message() -> *const c_char {
    boundary_or(c"".as_ptr(), status::last_message)
}

/// The pod the last failed step on this thread was about, into
/// `*pod_out`; false (and `*pod_out` untouched) if it named none.
///
/// # Safety
/// `pod_out` is NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn prt_last_error_pod(pod_out: *mut usize) -> bool {
    boundary_or(false, || match status::last_pod() {
        // SAFETY: the caller's promise
        Some(pod) => unsafe { pod_out.as_mut() }.map(|out| *out = pod).is_some(),
        None => false,
    })
}

/// The library's version, as "0.1.0" (static, never NULL).
#[unsafe(no_mangle)]
pub extern "C" fn prt_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each `prt_column` reads the core's column of its name.
    #[test]
    fn columns_match_the_cores() {
        use prt_column::*;
        let named = [
            (PRT_COLUMN_S_M, "s_m"),
            (PRT_COLUMN_SPEED_MPS, "speed_mps"),
            (PRT_COLUMN_TIME_S, "time_s"),
            (PRT_COLUMN_DISTANCE_M, "distance_m"),
            (PRT_COLUMN_ENERGY_NET_J, "energy_net_j"),
            (PRT_COLUMN_ENERGY_MOTORING_J, "energy_motoring_j"),
            (PRT_COLUMN_ENERGY_BRAKING_J, "energy_braking_j"),
            (PRT_COLUMN_ENERGY_KINETIC_J, "energy_kinetic_j"),
            (PRT_COLUMN_ENERGY_AERO_J, "energy_aero_j"),
            (PRT_COLUMN_ENERGY_LOSS_J, "energy_loss_j"),
            (PRT_COLUMN_ENERGY_GRADE_J, "energy_grade_j"),
            (PRT_COLUMN_POWER_KINETIC_W, "power_kinetic_w"),
            (PRT_COLUMN_POWER_AERO_W, "power_aero_w"),
            (PRT_COLUMN_POWER_LOSS_W, "power_loss_w"),
            (PRT_COLUMN_POWER_GRADE_W, "power_grade_w"),
            (PRT_COLUMN_POWER_TRACTION_W, "power_traction_w"),
        ];
        assert_eq!(named.len(), Column::ALL.len());
        for (c, name) in named {
            assert_eq!(column_of(c as u32).map(Column::name).ok(), Some(name));
        }
        assert!(column_of(16).is_err());
    }
}

//! The C ABI called from Rust: statuses, the last error, NULL and bad
//! arguments, and a failed step that moves no pod.

use std::ffi::{CStr, c_char};
use std::ptr::{null, null_mut};

use prt_capi::prt_status::*;
use prt_capi::*;

fn last() -> String {
    unsafe { CStr::from_ptr(prt_last_error_message()) }
        .to_str()
        .unwrap()
        .to_owned()
}

fn example_path() -> String {
    format!("{}/examples/step_fleet.json\0", env!("CARGO_MANIFEST_DIR"))
}

fn from_path(path: &str) -> (prt_status, *mut prt_fleet) {
    let mut fleet = null_mut();
    let status = unsafe { prt_fleet_from_path(path.as_ptr().cast(), &mut fleet) };
    (status, fleet)
}

#[test]
fn a_fleet_from_a_file_steps_and_reads() {
    let (status, fleet) = from_path(&example_path());
    assert_eq!(status, PRT_STATUS_OK, "{}", last());
    assert_eq!(last(), "");
    let mut pod = 99;
    unsafe {
        assert_eq!(
            prt_fleet_add(fleet, c"hill".as_ptr(), &mut pod),
            PRT_STATUS_OK
        );
        assert_eq!(pod, 0);
        assert_eq!(
            prt_fleet_add_at(fleet, c"loop".as_ptr(), 5.0, 2.0, &mut pod),
            PRT_STATUS_OK
        );
        assert_eq!((pod, prt_fleet_len(fleet)), (1, 2));
        let (dt, accel) = ([0.5], [1.0, 0.0]);
        assert_eq!(
            prt_fleet_step(fleet, dt.as_ptr(), 1, accel.as_ptr(), 2),
            PRT_STATUS_OK
        );
        let mut s = [0.0; 2];
        let column = prt_column::PRT_COLUMN_S_M as u32;
        assert_eq!(
            prt_fleet_read(fleet, column, s.as_mut_ptr(), 2),
            PRT_STATUS_OK
        );
        assert_eq!(s, [0.125, 6.0]);
        let mut lengths = [0.0; 2];
        assert_eq!(
            prt_fleet_route_lengths(fleet, lengths.as_mut_ptr(), 2),
            PRT_STATUS_OK
        );
        assert!(lengths[1] > 99.0 && lengths[1] < 101.0, "{lengths:?}");

        // a failed step: its status, message and pod, and no pod moved
        let (s_bad, v) = ([0.2, 5.0], [1.0, 2.0]);
        let status = prt_fleet_advance(fleet, dt.as_ptr(), 1, s_bad.as_ptr(), 2, v.as_ptr(), 2);
        assert_eq!(status, PRT_STATUS_BAD_STEP);
        assert_eq!(
            last(),
            "pod 1 (route \"loop\"), step 1: s_m = 5 m goes back from s = 6 m"
        );
        let mut bad = 0;
        assert!(prt_last_error_pod(&mut bad));
        assert_eq!(bad, 1);
        assert_eq!(
            prt_fleet_read(fleet, column, s.as_mut_ptr(), 2),
            PRT_STATUS_OK
        );
        assert_eq!(s, [0.125, 6.0]);
        assert_eq!(prt_fleet_steps(fleet), 1);
        // the success clears it
        assert_eq!(last(), "");
        assert!(!prt_last_error_pod(&mut bad));

        // the call's own mistakes
        assert_eq!(
            prt_fleet_read(fleet, 16, s.as_mut_ptr(), 2),
            PRT_STATUS_UNKNOWN_COLUMN
        );
        assert_eq!(
            prt_fleet_read(fleet, column, s.as_mut_ptr(), 1),
            PRT_STATUS_BAD_LENGTH
        );
        assert_eq!(last(), "fleet: s_m has 1 values for 2 pod(s)");
        assert_eq!(
            prt_fleet_read(fleet, column, null_mut(), 2),
            PRT_STATUS_NULL_PARAMETER
        );
        assert_eq!(last(), "out is NULL");
        assert_eq!(
            prt_fleet_step(fleet, null(), 1, accel.as_ptr(), 2),
            PRT_STATUS_NULL_PARAMETER
        );
        // an empty array is a wrong length, not a NULL
        assert_eq!(
            prt_fleet_step(fleet, null(), 0, accel.as_ptr(), 2),
            PRT_STATUS_BAD_LENGTH
        );
        assert_eq!(
            prt_fleet_add(fleet, c"nope".as_ptr(), null_mut()),
            PRT_STATUS_UNKNOWN_ROUTE
        );
        assert_eq!(
            prt_fleet_add(fleet, null(), null_mut()),
            PRT_STATUS_NULL_PARAMETER
        );
        let not_utf8: &[u8] = b"\xff\xfe\0";
        assert_eq!(
            prt_fleet_add(fleet, not_utf8.as_ptr().cast::<c_char>(), null_mut()),
            PRT_STATUS_INVALID_UTF8
        );
        assert_eq!(prt_fleet_len(null()), 0);
        prt_fleet_free(fleet);
        prt_fleet_free(null_mut());
    }
}

#[test]
fn bad_input_is_named() {
    let (status, fleet) = from_path("/nonexistent/prt-input.json\0");
    assert_eq!(status, PRT_STATUS_INVALID_INPUT);
    assert!(fleet.is_null());
    assert!(last().contains("/nonexistent/prt-input.json"), "{}", last());
    let mut fleet = null_mut();
    let json = c"{\"routes\": [{\"id\": \"a\", \"elements\": [{\"type\": \"line\", \"length_m\": 1}]}], \"step_m\": 0.1, \"headwind_mps\": 1e999}";
    let status = unsafe { prt_fleet_from_json(json.as_ptr(), &mut fleet) };
    assert_eq!(status, PRT_STATUS_INVALID_INPUT, "{}", last());
    let json =
        c"{\"routes\": [{\"id\": \"a\", \"elements\": [{\"type\": \"line\", \"length_m\": 0.1}]}]}";
    let status = unsafe { prt_fleet_from_json(json.as_ptr(), &mut fleet) };
    assert_eq!(status, PRT_STATUS_OK, "{}", last());
    // the route's own error when a pod is put on it: too short for the step
    let status = unsafe { prt_fleet_add(fleet, c"a".as_ptr(), null_mut()) };
    assert_eq!(status, PRT_STATUS_INVALID_ROUTE);
    assert!(last().contains("step_m = 0.1"), "{}", last());
    unsafe { prt_fleet_free(fleet) };
    assert_eq!(
        unsafe { prt_fleet_from_json(null(), &mut fleet) },
        PRT_STATUS_NULL_PARAMETER
    );
    assert_eq!(
        unsafe { prt_fleet_from_json(json.as_ptr(), null_mut()) },
        PRT_STATUS_NULL_PARAMETER
    );
}

//! A panic inside an exported function is caught at the boundary and becomes
//! `COOK_TORRANCE_STATUS_PANIC` with a last-error message; the library keeps working.
//! Needs the `test-hooks` feature (`make test` enables it).
#![cfg(feature = "test-hooks")]

use cook_torrance::ffi::test_hooks::panic_on_next_call;
use cook_torrance::ffi::*;
use std::ffi::{CStr, c_char};

#[test]
fn a_panic_becomes_a_status_and_a_message() {
    let mut m = unsafe { std::mem::zeroed::<cook_torrance_material>() };
    assert_eq!(
        unsafe { cook_torrance_material_default(&mut m) },
        cook_torrance_status::Ok
    );
    let n = cook_torrance_vec3 {
        x: 0.0,
        y: 0.0,
        z: 1.0,
    };
    let mut out = cook_torrance_rgb {
        r: -1.0,
        g: -1.0,
        b: -1.0,
    };

    panic_on_next_call();
    let status = unsafe { cook_torrance_eval(&m, n, n, n, &mut out) };
    assert_eq!(status, cook_torrance_status::Panic);
    assert_eq!(status as u32, 5);
    assert_eq!(out.r, -1.0, "nothing written");
    let mut buf = [0 as c_char; 200];
    unsafe { cook_torrance_last_error(buf.as_mut_ptr(), buf.len()) };
    let message = unsafe { CStr::from_ptr(buf.as_ptr()) }.to_str().unwrap();
    assert!(
        message.starts_with("cook_torrance_eval: internal error"),
        "{message}"
    );

    // The next call works again.
    assert_eq!(
        unsafe { cook_torrance_eval(&m, n, n, n, &mut out) },
        cook_torrance_status::Ok
    );
    assert!(out.r > 0.0);
}

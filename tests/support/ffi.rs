//! Calling the C ABI from Rust tests: the last-error message and status expectations.

use cook_torrance::ffi::{cook_torrance_last_error, cook_torrance_status as S};
use std::ffi::{CStr, c_char};
use std::ptr::null_mut;

/// This thread's last-error message.
pub fn last_error() -> String {
    let len = unsafe { cook_torrance_last_error(null_mut(), 0) };
    let mut buf = vec![0 as c_char; len + 1];
    let written = unsafe { cook_torrance_last_error(buf.as_mut_ptr(), buf.len()) };
    assert_eq!(written, len);
    unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_str()
        .expect("UTF-8 message")
        .to_owned()
}

/// Asserts the status and that the last error names `function` and every one of `words`.
#[track_caller]
pub fn expect(status: S, want: S, function: &str, words: &[&str]) {
    assert_eq!(
        status,
        want,
        "status of {function}; last error: {}",
        last_error()
    );
    let message = last_error();
    assert!(
        message.starts_with(&format!("{function}: ")),
        "{message:?} should name {function}"
    );
    for w in words {
        assert!(message.contains(w), "{message:?} should mention {w:?}");
    }
}

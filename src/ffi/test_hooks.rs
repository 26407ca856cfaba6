//! Test-only hooks (feature `test-hooks`): a way to make the next FFI call on this thread
//! panic inside its boundary, to prove that the panic is caught.

use std::cell::Cell;

thread_local! {
    static PANIC_NEXT_CALL: Cell<bool> = const { Cell::new(false) };
}

/// Makes the next status-returning FFI call on this thread panic inside its boundary.
pub fn panic_on_next_call() {
    PANIC_NEXT_CALL.with(|p| p.set(true));
}

/// Panics if [`panic_on_next_call`] was called since the last call.
pub(crate) fn maybe_panic() {
    if PANIC_NEXT_CALL.with(|p| p.replace(false)) {
        panic!("panic injected by cook_torrance::ffi::test_hooks");
    }
}

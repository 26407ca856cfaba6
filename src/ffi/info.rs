//! Versions, status texts and the last-error message.

use super::boundary::ffi_boundary;
use super::error;
use super::types::{COOK_TORRANCE_ABI_VERSION, cook_torrance_status};
use crate::batch::kernel;
use std::ffi::CStr;
use std::os::raw::c_char;

const VERSION: &CStr =
    match CStr::from_bytes_with_nul(concat!(env!("CARGO_PKG_VERSION"), "\0").as_bytes()) {
        Ok(s) => s,
        Err(_) => panic!("the package version contains a NUL byte"),
    };

/// The ABI version of the loaded library. Compare it with `COOK_TORRANCE_ABI_VERSION` from the
/// header the caller was compiled with: they differ only when the program runs against a
/// library built from an incompatible header.
#[unsafe(no_mangle)]
pub extern "C" fn cook_torrance_abi_version() -> u32 {
    ffi_boundary!("cook_torrance_abi_version", on_panic = 0, {
        COOK_TORRANCE_ABI_VERSION
    })
}

/// The version of the loaded library, `"MAJOR.MINOR.PATCH"`, as in `Cargo.toml`. Static
/// storage: never freed, never NULL.
#[unsafe(no_mangle)]
pub extern "C" fn cook_torrance_version_string() -> *const c_char {
    ffi_boundary!(
        "cook_torrance_version_string",
        on_panic = VERSION.as_ptr(),
        { VERSION.as_ptr() }
    )
}

/// A static English text for a status code (`"ok"`, `"null pointer"`, …); unknown values get
/// `"unknown status"`. Never NULL, never freed.
#[unsafe(no_mangle)]
pub extern "C" fn cook_torrance_status_str(status: u32) -> *const c_char {
    const UNKNOWN: &CStr = c"unknown status";
    ffi_boundary!("cook_torrance_status_str", on_panic = UNKNOWN.as_ptr(), {
        let text: &CStr = match status {
            s if s == cook_torrance_status::Ok as u32 => c"ok",
            s if s == cook_torrance_status::NullPointer as u32 => c"null pointer",
            s if s == cook_torrance_status::InvalidArgument as u32 => c"invalid argument",
            s if s == cook_torrance_status::InvalidMaterial as u32 => c"invalid material",
            s if s == cook_torrance_status::Io as u32 => c"input/output error",
            s if s == cook_torrance_status::Panic as u32 => c"internal error (panic)",
            _ => UNKNOWN,
        };
        text.as_ptr()
    })
}

/// The message of the last failing call on this thread (`"function: what was wrong"`, naming
/// the argument), or `""` if none failed yet. Returns its length in bytes without the NUL.
/// When `buf` is not NULL and `len > 0`, writes a NUL-terminated copy cut to `len − 1` bytes;
/// call with `buf = NULL` first to size the buffer. Successful calls leave the message as it is.
///
/// # Safety
/// `buf`, when not NULL, points to `len` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cook_torrance_last_error(buf: *mut c_char, len: usize) -> usize {
    ffi_boundary!("cook_torrance_last_error", on_panic = 0, {
        let buf = (!buf.is_null() && len > 0).then(|| {
            // SAFETY: the caller promises `len` writable bytes at `buf`; u8 has alignment 1.
            unsafe { std::slice::from_raw_parts_mut(buf.cast::<u8>(), len) }
        });
        error::copy_last_error(buf)
    })
}

/// The instruction set the batch functions run on in this process: `"avx512"`, `"avx2"` or
/// `"portable"` (baseline x86-64). It is the fastest the CPU supports, unless the environment
/// variable `COOK_TORRANCE_ISA` names another supported one when the first batch call is made;
/// it does not change afterwards. Static storage, never NULL. Results are the same, bit for
/// bit, on every path.
#[unsafe(no_mangle)]
pub extern "C" fn cook_torrance_isa_name() -> *const c_char {
    ffi_boundary!(
        "cook_torrance_isa_name",
        on_panic = kernel::Isa::Portable.c_name().as_ptr(),
        { kernel::active().c_name().as_ptr() }
    )
}

//! Picture output.

use super::boundary::{checked, ffi_boundary, slice, span};
use super::error::Failure;
use super::types::cook_torrance_status;
use crate::picture::{self, PictureError};
use std::ffi::{CStr, c_char};
use std::os::raw::c_float;
use std::path::Path;

/// Writes a `width × height` picture of linear RGB triples `rgb` (row-major, top row first,
/// `width * height * 3` floats), scaled by `2^exposure`, to the file `path`. The format comes
/// from the extension, in any case: `.png` is sRGB-encoded (the IEC 61966-2-1 curve) 8-bit,
/// clamped to [0, 1] after exposure; `.exr` (OpenEXR, 32-bit float) and `.hdr` (Radiance RGBE)
/// are linear. Every format stores the correctly rounded value of each pixel times
/// `2^exposure` (formed in double precision), or the nearest value it holds: EXR saturates at
/// `±FLT_MAX`; HDR stores 0 for negative values and below its range (`2^-136`), and its largest
/// value (`255·2^119`) above it. NaN pixels are stored as 0 and `±∞` as `±FLT_MAX`, in every
/// format.
///
/// Errors: NULL `path` or `rgb` (`COOK_TORRANCE_STATUS_NULL_POINTER`); zero or overflowing
/// dimensions, an unknown extension, a path that is not UTF-8, a non-finite exposure, a picture
/// the encoder refuses (`COOK_TORRANCE_STATUS_INVALID_ARGUMENT`); a file that cannot be created
/// or written, whatever the reason (`COOK_TORRANCE_STATUS_IO`, with the system's message in the
/// last error). The file is written under a short temporary name beside it and renamed, so a
/// failure leaves no partial file.
///
/// # Safety
/// `path` is NULL or a NUL-terminated string; `rgb` is NULL or points to
/// `width * height * 3` readable floats.
#[must_use]
#[unsafe(no_mangle)]
pub unsafe extern "C" fn cook_torrance_image_write(
    path: *const c_char,
    rgb: *const c_float,
    width: u32,
    height: u32,
    exposure: c_float,
) -> cook_torrance_status {
    ffi_boundary!("cook_torrance_image_write", {
        let path = checked(path.cast_mut(), "path")?;
        checked(rgb.cast_mut(), "rgb")?;
        let count = picture::float_count(width, height).map_err(from_picture)?;
        span(rgb, count, "rgb")?;
        // SAFETY: non-NULL; NUL-terminated by the caller's promise.
        let path = unsafe { CStr::from_ptr(path) }
            .to_str()
            .map_err(|_| Failure::Argument("path", "is not valid UTF-8"))?;
        // SAFETY: checked by `span`; readable by the caller's promise.
        let rgb = unsafe { slice(rgb, count) };
        picture::write(Path::new(path), rgb, width, height, exposure).map_err(from_picture)
    })
}

fn from_picture(e: PictureError) -> Failure {
    match e {
        PictureError::Io(..) => Failure::Io(e),
        other => Failure::Picture(other),
    }
}

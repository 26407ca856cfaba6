//! Writing linear RGB pictures: PNG (sRGB-encoded, 8 bits, clamped after exposure) and
//! OpenEXR / Radiance HDR (linear float), chosen by the file's extension.
//!
//! Every format stores, for every finite pixel and exposure, the correctly rounded value of
//! `pixel · 2^exposure` (formed in `f64`, where it is exact), or the nearest value the format
//! holds: PNG clamps to [0, 1] before its sRGB curve; EXR keeps 32-bit floats, subnormals and
//! negatives included, and saturates at `±FLT_MAX`; HDR ([`rgbe`]) stores 0 for negatives and
//! below its range and its largest value above it. Non-finite pixels are treated alike in all
//! three: NaN as 0, `±∞` as `±FLT_MAX`.
//!
//! The picture is encoded in memory, then written beside its destination under a short
//! temporary name and renamed into place: a failure leaves no partial file behind, every
//! failure to write is an I/O error, and the temporary name fits wherever the destination's
//! does.

pub mod rgbe;

use image::{ColorType, ImageFormat};
use std::fmt;
use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// Why a picture could not be written.
#[derive(Debug)]
pub enum PictureError {
    /// The extension is not `.png`, `.exr` or `.hdr` (in any case).
    UnknownExtension,
    /// A dimension is zero, or `width × height × 3` does not fit the address space.
    BadSize,
    /// The pixel slice does not hold `width × height × 3` floats.
    WrongLength {
        /// How many floats the dimensions call for.
        expected: usize,
        /// How many were given.
        actual: usize,
    },
    /// The exposure is not finite.
    BadExposure,
    /// The encoder refused the picture (for example a dimension beyond the format's limit).
    Encoding(image::ImageError),
    /// The file could not be created or written.
    Io(PathBuf, io::Error),
}

impl fmt::Display for PictureError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PictureError::UnknownExtension => {
                write!(f, "path has an unknown extension (use .png, .exr or .hdr)")
            }
            PictureError::BadSize => write!(f, "width and height must be > 0 and not overflow"),
            PictureError::WrongLength { expected, actual } => {
                write!(
                    f,
                    "rgb holds {actual} floats, width × height × 3 = {expected}"
                )
            }
            PictureError::BadExposure => write!(f, "exposure is not finite"),
            PictureError::Encoding(e) => write!(f, "the encoder refused the picture: {e}"),
            PictureError::Io(path, e) => write!(f, "cannot write {}: {e}", path.display()),
        }
    }
}

impl std::error::Error for PictureError {}

/// The format of `path`, from its extension.
///
/// # Errors
/// [`PictureError::UnknownExtension`].
pub fn format_of(path: &Path) -> Result<ImageFormat, PictureError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "png" => Ok(ImageFormat::Png),
        "exr" => Ok(ImageFormat::OpenExr),
        "hdr" => Ok(ImageFormat::Hdr),
        _ => Err(PictureError::UnknownExtension),
    }
}

/// The number of floats of a `width × height` RGB picture.
///
/// # Errors
/// [`PictureError::BadSize`] for a zero or overflowing size.
pub fn float_count(width: u32, height: u32) -> Result<usize, PictureError> {
    let pixels = (width as usize)
        .checked_mul(height as usize)
        .filter(|&p| p > 0);
    pixels
        .and_then(|p| p.checked_mul(3))
        .filter(|&n| n <= isize::MAX as usize / 4)
        .ok_or(PictureError::BadSize)
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value in `[0, 1]`.
#[inline]
#[must_use]
pub fn srgb_encode(linear: f32) -> f32 {
    if linear <= 0.003_130_8 {
        12.92 * linear
    } else {
        1.055 * linear.powf(1.0 / 2.4) - 0.055
    }
}

/// A linear value clamped to `[0, 1]` (NaN to 0), sRGB-encoded to 8 bits.
#[inline]
#[must_use]
pub fn to_srgb8(linear: f32) -> u8 {
    let x = if linear.is_nan() {
        0.0
    } else {
        linear.clamp(0.0, 1.0)
    };
    (srgb_encode(x) * 255.0).round() as u8
}

/// `x · scale` rounded once to `f32`, with the treatment of the module documentation: NaN is 0,
/// `±∞` is `±FLT_MAX`, and results beyond `f32` saturate at `±FLT_MAX`.
#[inline]
#[must_use]
pub fn exposed(x: f32, scale: f64) -> f32 {
    let x = if x.is_nan() {
        0.0
    } else {
        x.clamp(-f32::MAX, f32::MAX)
    };
    if x == 0.0 {
        // 0 · ∞ (an exposure beyond f64) is still 0.
        return 0.0;
    }
    let max = f64::from(f32::MAX);
    (f64::from(x) * scale).clamp(-max, max) as f32
}

/// Writes the `width × height` linear RGB picture `rgb` (row-major, top row first), scaled by
/// `2^exposure`, to `path`.
///
/// # Errors
/// See [`PictureError`]; on error no file is left at `path` or beside it.
pub fn write(
    path: &Path,
    rgb: &[f32],
    width: u32,
    height: u32,
    exposure: f32,
) -> Result<(), PictureError> {
    let format = format_of(path)?;
    let expected = float_count(width, height)?;
    if rgb.len() != expected {
        return Err(PictureError::WrongLength {
            expected,
            actual: rgb.len(),
        });
    }
    if !exposure.is_finite() {
        return Err(PictureError::BadExposure);
    }
    let scale = f64::from(exposure).exp2();
    let exposed: Vec<f32> = rgb.iter().map(|&x| exposed(x, scale)).collect();
    let bytes = encode(format, &exposed, width, height)?;
    let io_error = |e| PictureError::Io(path.into(), e);
    let temporary = temporary_path(path);
    let result = write_file(&temporary, &bytes)
        .and_then(|()| std::fs::rename(&temporary, path))
        .map_err(io_error);
    if result.is_err() {
        // Nothing to report if the temporary file was never created.
        let _ = std::fs::remove_file(&temporary);
    }
    result
}

/// The file's bytes in `format` (an in-memory encoding can fail only for the picture itself).
fn encode(
    format: ImageFormat,
    exposed: &[f32],
    width: u32,
    height: u32,
) -> Result<Vec<u8>, PictureError> {
    if format == ImageFormat::Hdr {
        return Ok(rgbe::file(exposed, width, height));
    }
    let mut out = io::Cursor::new(Vec::new());
    let encoded = if format == ImageFormat::Png {
        let bytes: Vec<u8> = exposed.iter().map(|&x| to_srgb8(x)).collect();
        image::write_buffer_with_format(&mut out, &bytes, width, height, ColorType::Rgb8, format)
    } else {
        let bytes: Vec<u8> = exposed.iter().flat_map(|x| x.to_ne_bytes()).collect();
        image::write_buffer_with_format(&mut out, &bytes, width, height, ColorType::Rgb32F, format)
    };
    encoded.map_err(PictureError::Encoding)?;
    Ok(out.into_inner())
}

/// Creates `path` and writes `bytes` to it, durably.
fn write_file(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut file = File::create(path)?;
    file.write_all(bytes)?;
    file.sync_all()
}

/// A name beside `path`, unique to this process and call, and short (at most 30 bytes), so that
/// it fits wherever `path` does.
fn temporary_path(path: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let unique = NEXT.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".ct-{:x}-{unique:x}.tmp", std::process::id()))
}

//! Writing linear RGB pictures: PNG (sRGB-encoded, 8 bits, clamped after exposure) and
//! OpenEXR / Radiance HDR (linear float), chosen by the file's extension.
//!
//! The file is written beside its destination under a temporary name and renamed into place,
//! so that a failure leaves no partial file behind.

use image::{ColorType, ImageFormat};
use std::fmt;
use std::fs::File;
use std::io::{self, BufWriter, Write};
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

/// A linear value scaled by `scale`, clamped to `[0, 1]` (NaN to 0), sRGB-encoded to 8 bits.
#[inline]
#[must_use]
pub fn to_srgb8(linear: f32, scale: f32) -> u8 {
    let x = linear * scale;
    let x = if x.is_nan() { 0.0 } else { x.clamp(0.0, 1.0) };
    (srgb_encode(x) * 255.0).round() as u8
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
    let scale = exposure.exp2();
    let temporary = temporary_path(path);
    let result = encode(&temporary, path, format, rgb, width, height, scale).and_then(|()| {
        std::fs::rename(&temporary, path).map_err(|e| PictureError::Io(path.into(), e))
    });
    if result.is_err() {
        // Nothing to report if the temporary file was never created.
        let _ = std::fs::remove_file(&temporary);
    }
    result
}

/// Writes the picture to `temporary`; errors name `destination`, the file the caller asked for.
fn encode(
    temporary: &Path,
    destination: &Path,
    format: ImageFormat,
    rgb: &[f32],
    width: u32,
    height: u32,
    scale: f32,
) -> Result<(), PictureError> {
    let io_error = |e| PictureError::Io(destination.into(), e);
    let mut file = BufWriter::new(File::create(temporary).map_err(io_error)?);
    let encoded = if format == ImageFormat::Png {
        let bytes: Vec<u8> = rgb.iter().map(|&x| to_srgb8(x, scale)).collect();
        image::write_buffer_with_format(&mut file, &bytes, width, height, ColorType::Rgb8, format)
    } else {
        let floats: Vec<f32> = rgb.iter().map(|&x| x * scale).collect();
        let bytes: Vec<u8> = floats.iter().flat_map(|x| x.to_ne_bytes()).collect();
        image::write_buffer_with_format(&mut file, &bytes, width, height, ColorType::Rgb32F, format)
    };
    encoded.map_err(|e| match e {
        image::ImageError::IoError(e) => io_error(e),
        other => PictureError::Encoding(other),
    })?;
    file.flush().map_err(io_error)?;
    file.get_ref().sync_all().map_err(io_error)
}

/// A name beside `path`, unique to this process and call.
fn temporary_path(path: &Path) -> PathBuf {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let unique = NEXT.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.{}.{unique}.partial", std::process::id()))
}

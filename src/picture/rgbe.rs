//! Radiance HDR (`.hdr`): RGBE pixels, a byte of mantissa per channel and a shared exponent
//! byte, value `m · 2^(E − 136)` (Ward, "Real Pixels", Graphics Gems II, 1991; the decoders of
//! Radiance and of the `image` crate). Written here rather than by a library so that every
//! value is stored correctly rounded: the mantissas are rounded to nearest, not truncated;
//! values below the format's range become 0 (`E = 1` holds the smallest, `k · 2^-135`), and
//! values above it its largest, `255 · 2^119`.

/// The smallest exponent byte (0 means a black pixel).
const MIN_E: i32 = 1;
/// The largest exponent byte.
const MAX_E: i32 = 255;
/// Value of a mantissa step at exponent byte `e`: `2^(e − 136)`.
#[inline]
fn step(e: i32) -> f64 {
    (f64::from(e) - 136.0).exp2()
}

/// The RGBE bytes nearest to the linear pixel `rgb` (negative channels are 0, the nearest the
/// format holds).
#[must_use]
pub fn encode(rgb: [f32; 3]) -> [u8; 4] {
    let c = rgb.map(|x| f64::from(x.max(0.0)));
    let max = c[0].max(c[1]).max(c[2]);
    // (NaN channels were made 0 by `max(0.0)`.)
    if max <= 0.0 {
        return [0; 4];
    }
    // The exponent whose mantissa range [128, 256) holds the largest channel: max = f·2^x,
    // f in [0.5, 1), E = x + 128; clamped to the format's range.
    // (The clamp only keeps the conversion defined: an infinite channel saturates below.)
    let x = max.log2().floor().clamp(-400.0, 400.0) as i32 + 1;
    let mut e = (x + 128).clamp(MIN_E, MAX_E);
    let mantissa = |v: f64, e: i32| (v / step(e)).round();
    // Rounding can carry the largest mantissa to 256: the next exponent holds it exactly.
    if mantissa(max, e) >= 256.0 && e < MAX_E {
        e += 1;
    }
    let m = c.map(|v| mantissa(v, e).min(255.0) as u8);
    if m == [0, 0, 0] {
        return [0; 4];
    }
    [m[0], m[1], m[2], e as u8]
}

/// A whole `.hdr` file: the header, then each row run-length encoded as Radiance writes it
/// (only literal runs) when the width allows that (8 to 32767 pixels), else flat.
#[must_use]
pub fn file(rgb: &[f32], width: u32, height: u32) -> Vec<u8> {
    let mut out =
        format!("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {height} +X {width}\n").into_bytes();
    let row_pixels = width as usize;
    let encoded = (8..=0x7fff).contains(&width);
    for row in rgb.chunks_exact(3 * row_pixels) {
        let pixels: Vec<[u8; 4]> = row
            .chunks_exact(3)
            .map(|p| encode([p[0], p[1], p[2]]))
            .collect();
        if encoded {
            out.extend([2, 2, (width >> 8) as u8, width as u8]);
            for channel in 0..4 {
                let bytes: Vec<u8> = pixels.iter().map(|p| p[channel]).collect();
                for literal in bytes.chunks(128) {
                    out.push(literal.len() as u8);
                    out.extend_from_slice(literal);
                }
            }
        } else {
            for p in pixels {
                // In a flat row, (1, 1, 1, n) means "repeat the last pixel": such a value (a
                // few 2^-135) is stored as black, the nearest pixel that is not a marker.
                out.extend(if p[..3] == [1, 1, 1] { [0; 4] } else { p });
            }
        }
    }
    out
}

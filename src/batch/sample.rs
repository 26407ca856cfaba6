//! Importance sampling and its density over slices, element by element like
//! [`super::eval_aos`]: an element with a zero or non-finite vector, or a number outside
//! [0, 1], gets a failed sample (or a density of 0), the others are still computed, and the
//! first bad element is reported. Nothing allocates.

use super::{InvalidElements, assert_lengths, invalid_direction, report};
use crate::model::{self, Lobe, Material, Sample, is_valid_direction};
use glam::Vec3;

/// What an invalid element of a sample batch gets: all zero.
const INVALID_SAMPLE: Sample = Sample {
    l: Vec3::ZERO,
    weight: Vec3::ZERO,
    pdf: 0.0,
    lobe: Lobe::Diffuse,
};

/// Which input of a sample element is invalid first, if any.
#[inline]
fn invalid_sample_input(n: Vec3, v: Vec3, u: [f32; 3]) -> Option<&'static str> {
    if !is_valid_direction(n) {
        Some("n")
    } else if !is_valid_direction(v) {
        Some("v")
    } else if !model::is_valid_u(u) {
        Some("u")
    } else {
        None
    }
}

/// `out[i] = sample(material, n[i], v[i], u[i])`. `material` must be valid.
///
/// # Errors
/// The invalid elements, which get an all-zero sample while the others are sampled.
///
/// # Panics
/// If the slices differ in length.
pub fn sample_aos(
    material: &Material,
    n: &[Vec3],
    v: &[Vec3],
    u: &[[f32; 3]],
    out: &mut [Sample],
) -> Result<(), InvalidElements> {
    assert_lengths(&[n.len(), v.len(), u.len(), out.len()]);
    per_element(
        out,
        INVALID_SAMPLE,
        |i| invalid_sample_input(n[i], v[i], u[i]),
        |i| model::sample(material, n[i], v[i], u[i]),
    )
}

/// `out[i] = pdf(material, n[i], l[i], v[i])`. `material` must be valid.
///
/// # Errors
/// The invalid elements, which get 0 while the others are computed.
///
/// # Panics
/// If the slices differ in length.
pub fn pdf_aos(
    material: &Material,
    n: &[Vec3],
    l: &[Vec3],
    v: &[Vec3],
    out: &mut [f32],
) -> Result<(), InvalidElements> {
    assert_lengths(&[n.len(), l.len(), v.len(), out.len()]);
    per_element(
        out,
        0.0,
        |i| invalid_direction(n[i], l[i], v[i]),
        |i| model::pdf(material, n[i], l[i], v[i]),
    )
}

/// `out[i] = value(i)`, or `invalid` where `why(i)` names a bad input; the invalid elements
/// reported.
fn per_element<T: Copy>(
    out: &mut [T],
    invalid: T,
    why: impl Fn(usize) -> Option<&'static str>,
    value: impl Fn(usize) -> T,
) -> Result<(), InvalidElements> {
    let mut count = 0;
    for (i, o) in out.iter_mut().enumerate() {
        *o = if why(i).is_some() {
            count += 1;
            invalid
        } else {
            value(i)
        };
    }
    report(count, out.len(), why)
}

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
    let count = assert_lengths(&[n.len(), v.len(), u.len(), out.len()]);
    let mut invalid = 0;
    for (i, o) in out.iter_mut().enumerate() {
        *o = match invalid_sample_input(n[i], v[i], u[i]) {
            None => model::sample(material, n[i], v[i], u[i]),
            Some(_) => {
                invalid += 1;
                INVALID_SAMPLE
            }
        };
    }
    report(invalid, count, |i| invalid_sample_input(n[i], v[i], u[i]))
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
    let count = assert_lengths(&[n.len(), l.len(), v.len(), out.len()]);
    let mut invalid = 0;
    for (i, o) in out.iter_mut().enumerate() {
        *o = match invalid_direction(n[i], l[i], v[i]) {
            None => model::pdf(material, n[i], l[i], v[i]),
            Some(_) => {
                invalid += 1;
                0.0
            }
        };
    }
    report(invalid, count, |i| invalid_direction(n[i], l[i], v[i]))
}
